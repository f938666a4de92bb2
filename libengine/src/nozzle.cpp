// nozzle.cpp - convergent nozzle with variable gas properties. Unchoked: the
// flow expands isentropically (entropy function) to ambient pressure. Choked:
// the throat is sonic, 2 (ht - h(Ts)) = gamma(Ts) R Ts, solved for Ts.
// The mass flux has zero slope in exit pressure at Mach 1, so the capacity
// is smooth through choking.
#include <cmath>

#include "elements.hpp"
#include "gas.hpp"

namespace eng {

Nozzle::Result Nozzle::run(const Station& in, double P_amb) const {
    Result r;
    const double phi_t = gas_phi(in.Tt, in.far);
    // Try full expansion to ambient.
    const double Ts = gas_T_from_phi(phi_t - kR * std::log(in.Pt / P_amb), in.far,
                                     in.Tt * std::pow(P_amb / in.Pt, 0.25));
    const double dh = in.ht - gas_h(Ts, in.far);
    const double a2 = gas_gamma(Ts, in.far) * kR * Ts;
    if (2.0 * dh <= a2) {
        // Subsonic (or reversed: dh < 0 gives a negative flow, which keeps
        // the balance monotone while Newton passes through it).
        const double V = dh >= 0.0 ? std::sqrt(2.0 * dh) : -std::sqrt(-2.0 * dh);
        r.W_capacity = P_amb / (kR * Ts) * V * area;
        r.gross_thrust = r.W_capacity * V;
        r.choked = false;
        return r;
    }
    // Sonic throat: Newton on g(T) = 2 (ht - h(T)) - gamma(T) R T.
    double T = in.Tt / (0.5 * (gas_gamma(in.Tt, in.far) + 1.0));
    for (int it = 0; it < 30; ++it) {
        const double g = 2.0 * (in.ht - gas_h(T, in.far)) - gas_gamma(T, in.far) * kR * T;
        const double dg = -2.0 * gas_cp(T, in.far) - gas_gamma(T, in.far) * kR;
        const double step = g / dg;
        T -= step;
        if (std::fabs(step) < 1e-12 * T) break;
    }
    const double Ps = in.Pt * std::exp((gas_phi(T, in.far) - phi_t) / kR);
    const double V = std::sqrt(gas_gamma(T, in.far) * kR * T);
    r.W_capacity = Ps / (kR * T) * V * area;
    r.gross_thrust = r.W_capacity * V + (Ps - P_amb) * area;
    r.choked = true;
    return r;
}

}  // namespace eng
