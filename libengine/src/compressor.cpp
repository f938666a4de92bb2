// compressor.cpp - map-driven compressor (fan/LPC or HPC).
#include <cmath>

#include "elements.hpp"
#include "gas.hpp"

namespace eng {

Compressor::Result Compressor::run(const Station& in, double N, double beta, double flow_mult,
                                   double eff_mult, Station& out) const {
    Result r;
    r.nc_rel = corrected_speed(N, in) / nc_design;
    const CompressorMapPoint mp = map->eval(r.nc_rel, beta, pr_design, eff_design);
    r.wc = mp.wc_rel * wc_design * flow_mult;
    r.pr = mp.pr;
    r.pr_surge = mp.pr_surge;
    r.eff = mp.eff * eff_mult;
    r.W = physical_flow(r.wc, in);
    const double T_is = gas_T_isentropic(in.Tt, in.far, r.pr, in.Tt * std::pow(r.pr, 0.2857));
    const double dh = (gas_h(T_is, in.far) - in.ht) / r.eff;
    out.far = in.far;
    out.ht = in.ht + dh;
    out.Tt = gas_T_from_h(out.ht, in.far, T_is + (T_is - in.Tt) * (1.0 / r.eff - 1.0));
    out.Pt = in.Pt * r.pr;
    out.W = in.W;
    r.power = in.W * dh;
    return r;
}

}  // namespace eng
