// inlet.cpp - free stream to fan face.
#include <cmath>

#include "elements.hpp"
#include "gas.hpp"

namespace eng {

double Inlet::run(double T_amb, double P_amb, double mach, Station& st0, Station& st2) const {
    const double V0 = mach * std::sqrt(gas_gamma(T_amb, 0.0) * kR * T_amb);
    const double hs = gas_h(T_amb, 0.0);
    st0.far = 0.0;
    st0.ht = hs + 0.5 * V0 * V0;
    st0.Tt = gas_T_from_h(st0.ht, 0.0, T_amb * (1.0 + 0.2 * mach * mach));
    st0.Pt = P_amb * std::exp((gas_phi(st0.Tt, 0.0) - gas_phi(T_amb, 0.0)) / kR);
    const double ram = mach <= 1.0 ? 1.0 : 1.0 - 0.075 * std::pow(mach - 1.0, 1.35);
    st2 = st0;
    st2.Pt = st0.Pt * duct_recovery * ram;
    return V0;
}

}  // namespace eng
