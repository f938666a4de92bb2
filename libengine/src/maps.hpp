// maps.hpp - component maps. A map is data (the parameters below, kept in
// map_data.cpp) apart from the code that evaluates it (compressor_map.cpp,
// turbine_map.cpp). Maps are normalised: relative corrected speed n = 1 and
// the design map coordinate give corrected flow, pressure rise and
// efficiency equal to their design values; the design-point sizing supplies
// the scalars (pyCycle's map scalars).
#pragma once

#include "engine.h"

namespace eng {

// Analytic compressor map on beta lines. beta = 0 is the surge line, beta = 1
// the choke side. Along a speed line the flow rises linearly with beta and
// the pressure rise falls as beta|beta|: the line is flat at the surge end
// and steep towards choke, as on real maps. Efficiency is an elliptic island.
struct CompressorMapData {
    const char* name;
    double beta_design;   // design point's beta
    double flow_exp;      // choke-to-surge mean flow ~ n^flow_exp
    double width0;        // flow span per unit beta at n = 1, relative
    double width_slope;   // extra span per unit (1 - n): low speed lines are wider
    double pr_exp;        // (PR - 1) ~ n^pr_exp along the surge line
    double pr_drop;       // fraction of the pressure rise lost from beta 0 to 1
    double n_peak, beta_peak;     // centre of the efficiency island
    double eff_curv_n, eff_curv_beta; // island curvature
    double n_min, n_max;  // valid corrected-speed range
};

struct CompressorMapPoint {
    double wc_rel;   // corrected flow / design corrected flow
    double pr;       // total pressure ratio
    double eff;      // isentropic efficiency
    double pr_surge; // pressure ratio on the surge line at this speed
};

CompressorMapPoint compressor_map_eval(const CompressorMapData& m, double n, double beta,
                                       double pr_design, double eff_design);

// Turbine map: flow capacity of a nozzle-like throat that chokes, with a
// weak speed effect; efficiency falls off with the velocity ratio
// U/C ~ n / sqrt(loading) away from its design value.
struct TurbineMapData {
    const char* name;
    double choke_frac;    // chokes at PR - 1 = choke_frac (PR_design - 1)
    double speed_flow;    // capacity change ~ speed_flow (n - 1)^2
    double eff_curv;      // eff = eff_d (1 - eff_curv (nu - 1)^2)
    double n_min, n_max;  // valid corrected-speed range
    double pr_min;        // lowest valid pressure ratio
};

// Relative flow capacity (1 at the design PR and speed; constant once choked).
double turbine_map_flow(const TurbineMapData& m, double n, double pr, double pr_design);
// Efficiency from the relative velocity ratio nu = n sqrt(loading_d / loading).
double turbine_map_eff(const TurbineMapData& m, double nu, double eff_design);

// The map a compressor element flies: the analytic one above, or a table
// (engine_map, read from a map file) scaled as pyCycle scales its maps: the
// table's design coordinates (speed_d, beta_d, in table units) give the
// element's design flow and efficiency by ratio, and its design pressure ratio
// on PR - 1. The cycle's beta runs from 0 on the table's first beta line (the
// surge side) to 1 on its last (the choke side), so the analytic maps' beta
// and on-map rule (0 <= beta <= 1) hold for both.
struct CompressorMap {
    const CompressorMapData* analytic = nullptr;
    const engine_map* table = nullptr;
    double speed_d = 0, beta_d = 0;   // table design coordinates
    double wc_d = 0, pr_d = 0, eff_d = 0;  // the table's values there

    static CompressorMap of(const CompressorMapData& m);
    static CompressorMap of(const engine_map& t, double speed_d, double beta_d);
    double beta_design() const;  // the cycle's beta at the design point
    CompressorMapPoint eval(double n, double beta, double pr_design, double eff_design) const;
    // A converged point's speed, beta and efficiency inside the map.
    bool on_map(double n, double beta, double eff) const;
};

// The map a turbine element flies, analytic or a table scaled likewise; a
// table turbine's design coordinates are its speed and pressure ratio, and the
// cycle's pressure ratio maps onto the table's on PR - 1 (its beta follows from
// the table's min and max pressure ratio at that speed).
struct TurbineMap {
    const TurbineMapData* analytic = nullptr;
    const engine_map* table = nullptr;
    double speed_d = 0, pr_map_d = 0;  // table design coordinates
    double wc_d = 0, eff_d = 0;        // the table's values there

    static TurbineMap of(const TurbineMapData& m);
    static TurbineMap of(const engine_map& t, double speed_d, double pr_map_d);
    struct Point {
        double wc_rel, eff;
    };
    // nu: velocity ratio relative to design (the analytic map's efficiency
    // coordinate); a table's efficiency is a function of speed and PR.
    Point eval(double n, double pr, double nu, double pr_design, double eff_design) const;
    bool on_map(double n, double pr, double pr_design, double eff) const;
};

// The five maps of an engine model.
struct MapSet {
    CompressorMap fan, lpc, hpc;
    TurbineMap hpt, lpt;
};
// The analytic maps (the built-in models').
const MapSet& analytic_maps();

extern const CompressorMapData kFanMap;
extern const CompressorMapData kLpcMap;
extern const CompressorMapData kHpcMap;
extern const TurbineMapData kHptMap;
extern const TurbineMapData kLptMap;

}  // namespace eng
