// atmosphere.cpp - see atmosphere.hpp.
#include "atmosphere.hpp"

#include <cmath>

namespace eng {

bool isa(double h, double& T, double& P) {
    if (!(h >= kAltMin && h <= kAltMax)) return false;
    constexpr double g0 = 9.80665, R = 287.05287;
    constexpr double T0 = 288.15, P0 = 101325.0;
    constexpr double L0 = -0.0065, h1 = 11000.0, h2 = 20000.0, L2 = 0.001;
    const double T1 = T0 + L0 * h1;                        // 216.65 K
    const double P1 = P0 * std::pow(T1 / T0, -g0 / (R * L0));
    const double P2 = P1 * std::exp(-g0 * (h2 - h1) / (R * T1));
    if (h <= h1) {
        T = T0 + L0 * h;
        P = P0 * std::pow(T / T0, -g0 / (R * L0));
    } else if (h <= h2) {
        T = T1;
        P = P1 * std::exp(-g0 * (h - h1) / (R * T1));
    } else {
        T = T1 + L2 * (h - h2);
        P = P2 * std::pow(T / T1, -g0 / (R * L2));
    }
    return true;
}

}  // namespace eng
