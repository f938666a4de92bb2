// compressor_map.cpp - evaluation of the analytic compressor map (maps.hpp).
#include <cmath>

#include "maps.hpp"

namespace eng {
namespace {
inline double pr_shape(const CompressorMapData& m, double n, double beta) {
    // beta|beta| keeps the curve monotone when Newton steps past the surge line.
    return std::pow(n, m.pr_exp) * (1.0 - m.pr_drop * beta * std::fabs(beta));
}
inline double eff_shape(const CompressorMapData& m, double n, double beta) {
    const double dn = n - m.n_peak, db = beta - m.beta_peak;
    return 1.0 - m.eff_curv_n * dn * dn - m.eff_curv_beta * db * db;
}
}  // namespace

CompressorMapPoint compressor_map_eval(const CompressorMapData& m, double n, double beta,
                                       double pr_design, double eff_design) {
    const double width = m.width0 + m.width_slope * (1.0 - n);
    const double bd = m.beta_design;
    CompressorMapPoint p;
    p.wc_rel = std::pow(n, m.flow_exp) * (1.0 + width * (beta - bd));
    const double norm = pr_shape(m, 1.0, bd);
    p.pr = 1.0 + (pr_design - 1.0) * pr_shape(m, n, beta) / norm;
    p.pr_surge = 1.0 + (pr_design - 1.0) * pr_shape(m, n, 0.0) / norm;
    p.eff = eff_design * eff_shape(m, n, beta) / eff_shape(m, 1.0, bd);
    return p;
}

}  // namespace eng
