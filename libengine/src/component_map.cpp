// component_map.cpp - the maps the compressor and turbine elements fly
// (maps.hpp): an analytic map, or a table from a map file scaled to the
// element's design point.
#include <cmath>

#include "map_table.hpp"
#include "maps.hpp"

namespace eng {

CompressorMap CompressorMap::of(const CompressorMapData& m) {
    CompressorMap c;
    c.analytic = &m;
    return c;
}

CompressorMap CompressorMap::of(const engine_map& t, double speed_d, double beta_d) {
    CompressorMap c;
    c.table = &t;
    c.speed_d = speed_d;
    c.beta_d = beta_d;
    const MapValue v = map_table_eval(t, speed_d, beta_d);
    c.wc_d = v.wc;
    c.pr_d = v.pr;
    c.eff_d = v.eff;
    return c;
}

double CompressorMap::beta_design() const {
    if (analytic) return analytic->beta_design;
    const double b0 = table->beta[0], b1 = table->beta[table->n_betas - 1];
    return (beta_d - b0) / (b1 - b0);
}

CompressorMapPoint CompressorMap::eval(double n, double beta, double pr_design,
                                       double eff_design) const {
    if (analytic) return compressor_map_eval(*analytic, n, beta, pr_design, eff_design);
    const engine_map& t = *table;
    const double b0 = t.beta[0], b1 = t.beta[t.n_betas - 1];
    const double speed = n * speed_d;
    const MapValue v = map_table_eval(t, speed, b0 + beta * (b1 - b0));
    const double pr_scale = (pr_design - 1.0) / (pr_d - 1.0);
    CompressorMapPoint p;
    p.wc_rel = v.wc / wc_d;
    p.pr = 1.0 + (v.pr - 1.0) * pr_scale;
    p.eff = eff_design * v.eff / eff_d;
    p.pr_surge = 1.0 + (map_table_surge_pr(t, speed) - 1.0) * pr_scale;
    return p;
}

bool CompressorMap::on_map(double n, double beta, double eff) const {
    const double n_min = analytic ? analytic->n_min : table->speed[0] / speed_d;
    const double n_max = analytic ? analytic->n_max : table->speed[table->n_speeds - 1] / speed_d;
    return beta >= 0.0 && beta <= 1.0 && n >= n_min && n <= n_max && eff > 0.0 && eff < 1.0;
}

TurbineMap TurbineMap::of(const TurbineMapData& m) {
    TurbineMap c;
    c.analytic = &m;
    return c;
}

TurbineMap TurbineMap::of(const engine_map& t, double speed_d, double pr_map_d) {
    TurbineMap c;
    c.table = &t;
    c.speed_d = speed_d;
    c.pr_map_d = pr_map_d;
    const MapValue v = map_table_eval(t, speed_d, map_table_turbine_beta(t, speed_d, pr_map_d));
    c.wc_d = v.wc;
    c.eff_d = v.eff;
    return c;
}

namespace {
// The table's pressure ratio for the cycle's (PR - 1 scaled to design).
inline double table_pr(const TurbineMap& m, double pr, double pr_design) {
    return 1.0 + (pr - 1.0) * (m.pr_map_d - 1.0) / (pr_design - 1.0);
}
}  // namespace

TurbineMap::Point TurbineMap::eval(double n, double pr, double nu, double pr_design,
                                   double eff_design) const {
    if (analytic)
        return {turbine_map_flow(*analytic, n, pr, pr_design),
                turbine_map_eff(*analytic, nu, eff_design)};
    const double speed = n * speed_d;
    const MapValue v = map_table_eval(
        *table, speed, map_table_turbine_beta(*table, speed, table_pr(*this, pr, pr_design)));
    return {v.wc / wc_d, eff_design * v.eff / eff_d};
}

bool TurbineMap::on_map(double n, double pr, double pr_design, double eff) const {
    if (!(eff > 0.0 && eff < 1.0)) return false;
    if (analytic) return n >= analytic->n_min && n <= analytic->n_max && pr >= analytic->pr_min;
    const engine_map& t = *table;
    const double speed = n * speed_d;
    const double b = map_table_turbine_beta(t, speed, table_pr(*this, pr, pr_design));
    return speed >= t.speed[0] && speed <= t.speed[t.n_speeds - 1] && b >= t.beta[0] &&
           b <= t.beta[t.n_betas - 1];
}

const MapSet& analytic_maps() {
    static const MapSet kAnalytic = {CompressorMap::of(kFanMap), CompressorMap::of(kLpcMap),
                                     CompressorMap::of(kHpcMap), TurbineMap::of(kHptMap),
                                     TurbineMap::of(kLptMap)};
    return kAnalytic;
}

}  // namespace eng
