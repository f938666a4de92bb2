// station.hpp - a gas-path station: total conditions and mass flow, SI.
#pragma once

#include <cmath>

namespace eng {

constexpr double kTstd = 288.15, kPstd = 101325.0;

struct Station {
    double W = 0.0;    // kg/s
    double Tt = 0.0;   // K
    double Pt = 0.0;   // Pa
    double far = 0.0;  // fuel-air ratio
    double ht = 0.0;   // J/kg
};

// Corrected flow W sqrt(theta)/delta and corrected speed N/sqrt(theta).
inline double corrected_flow(double W, const Station& s) {
    return W * std::sqrt(s.Tt / kTstd) / (s.Pt / kPstd);
}
inline double physical_flow(double Wc, const Station& s) {
    return Wc * (s.Pt / kPstd) / std::sqrt(s.Tt / kTstd);
}
inline double corrected_speed(double N, const Station& s) { return N / std::sqrt(s.Tt); }

}  // namespace eng
