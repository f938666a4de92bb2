// turbine_map.cpp - evaluation of the turbine map (maps.hpp).
//
// Flow capacity: the turbine's pressure ratio is mapped linearly (in PR - 1)
// onto the pressure ratio x of an equivalent isentropic throat (gamma 1.33)
// so that the throat reaches its critical ratio where the turbine chokes.
// The throat's mass-flow function has zero slope at the critical ratio, so
// the capacity is smooth (C1) through choking and constant beyond it.
#include <cmath>

#include "maps.hpp"

namespace eng {
namespace {
constexpr double kG = 1.33;
const double kXcrit = std::pow((kG + 1.0) / 2.0, kG / (kG - 1.0));  // ~1.85

inline double throat_flow(double x) {  // normalised so throat_flow(kXcrit) = 1
    auto q = [](double r) {
        const double v = std::pow(r, -2.0 / kG) - std::pow(r, -(kG + 1.0) / kG);
        return std::sqrt(v > 0.0 ? v : 0.0);
    };
    static const double qc = q(kXcrit);
    if (x >= kXcrit) return 1.0;
    if (x <= 1.0) return (x - 1.0) * 1e-3;  // reverse/zero flow: keep monotone for Newton
    return q(x) / qc;
}

inline double throat_ratio(const TurbineMapData& m, double pr, double pr_design) {
    const double pr_choke_m1 = m.choke_frac * (pr_design - 1.0);
    return 1.0 + (kXcrit - 1.0) * (pr - 1.0) / pr_choke_m1;
}
}  // namespace

double turbine_map_flow(const TurbineMapData& m, double n, double pr, double pr_design) {
    const double f = throat_flow(throat_ratio(m, pr, pr_design));
    const double fd = throat_flow(throat_ratio(m, pr_design, pr_design));
    const double dn = n - 1.0;
    return f / fd * (1.0 - m.speed_flow * dn * dn);
}

double turbine_map_eff(const TurbineMapData& m, double nu, double eff_design) {
    const double d = nu - 1.0;
    return eff_design * (1.0 - m.eff_curv * d * d);
}

}  // namespace eng
