// elements.hpp - the engine's component elements. Each element takes its
// inlet Station (plus its own inputs) and produces its outlet Station and the
// quantities the cycle balances; elements know nothing of the solver
// (pyCycle / GSP style). One .cpp per element.
#pragma once

#include "maps.hpp"
#include "station.hpp"

namespace eng {

// Inlet: free stream to fan face. Ram rise through the entropy function;
// pressure recovery = duct loss x MIL-E-5008B ram recovery (1 below Mach 1).
struct Inlet {
    double duct_recovery = 0.995;
    // Fills free-stream total st0 and fan-face st2 (W left 0); returns V0.
    double run(double T_amb, double P_amb, double mach, Station& st0, Station& st2) const;
};

// Fan/LPC and HPC: a map, design scalars, and fault multipliers.
struct Compressor {
    const CompressorMap* map = nullptr;
    double pr_design = 0, eff_design = 0;  // map normalisation
    double wc_design = 0;                  // design corrected flow, kg/s
    double nc_design = 0;                  // design corrected speed N/sqrt(Tt)
    struct Result {
        double W;      // flow the map passes at this speed and beta
        double power;  // absorbed power, W (for flow W)
        double nc_rel, wc, pr, eff, pr_surge;
    };
    // flow_mult, eff_mult: (1 - severity) health multipliers.
    Result run(const Station& in, double N, double beta, double flow_mult, double eff_mult,
               Station& out) const;
};

// Duct or combustor liner pressure loss dP/P = loss_design (Wc/Wc_design)^2.
struct Duct {
    double loss_design = 0;
    double wc_design = 0;
    void run(const Station& in, Station& out) const;
};

// Combustor: energy balance W3 h3 + Wf LHV eta = W4 h4, then pressure loss.
struct Burner {
    double eff = 0.995;
    Duct loss;
    void run(const Station& in, double Wf, Station& out) const;
};

struct Turbine {
    const TurbineMap* map = nullptr;
    double pr_design = 0, eff_design = 0;
    double wc_design = 0;       // design corrected flow (inlet)
    double nc_design = 0;       // design corrected speed
    double loading_design = 0;  // design dh_is / Tt_in, J/(kg K)
    struct Result {
        double W_capacity;  // flow the turbine passes at this PR and speed
        double power;       // delivered power for the inlet flow, W
        double nc_rel, wc, eff;
    };
    Result run(const Station& in, double N, double pr, double flow_mult, double eff_mult,
               Station& out) const;
};

// Convergent nozzle of fixed throat area.
struct Nozzle {
    double area = 0;  // m^2
    struct Result {
        double W_capacity;  // flow the throat passes at these conditions
        double gross_thrust;
        bool choked;
    };
    Result run(const Station& in, double P_amb) const;
};

// Shaft: steady power balance eta_mech * P_turbine = P_compressors.
struct Shaft {
    double eff_mech = 0.99;
    double inertia = 0;  // kg m^2, for transients (not used in steady state)
    double balance(double p_turbine, double p_compressor) const {
        return eff_mech * p_turbine - p_compressor;
    }
};

}  // namespace eng
