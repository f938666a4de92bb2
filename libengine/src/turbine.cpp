// turbine.cpp - map-driven turbine (HPT or LPT); the cycle supplies the
// pressure ratio, the map gives flow capacity and efficiency.
#include <cmath>

#include "elements.hpp"
#include "gas.hpp"

namespace eng {

Turbine::Result Turbine::run(const Station& in, double N, double pr, double flow_mult,
                             double eff_mult, Station& out) const {
    Result r;
    r.nc_rel = corrected_speed(N, in) / nc_design;
    const double T_is = gas_T_isentropic(in.Tt, in.far, 1.0 / pr, in.Tt * std::pow(pr, -0.25));
    const double dh_is = in.ht - gas_h(T_is, in.far);
    const double loading = dh_is / in.Tt;
    const double nu = loading > 0.0 ? r.nc_rel * std::sqrt(loading_design / loading) : r.nc_rel;
    const TurbineMap::Point mp = map->eval(r.nc_rel, pr, nu, pr_design, eff_design);
    r.wc = mp.wc_rel * wc_design * flow_mult;
    r.W_capacity = physical_flow(r.wc, in);
    r.eff = mp.eff * eff_mult;
    const double dh = r.eff * dh_is;
    out.far = in.far;
    out.W = in.W;
    out.ht = in.ht - dh;
    out.Tt = gas_T_from_h(out.ht, in.far, in.Tt - r.eff * (in.Tt - T_is));
    out.Pt = in.Pt / pr;
    r.power = in.W * dh;
    return r;
}

}  // namespace eng
