// turbofan.hpp - the two-spool separate-flow turbofan cycle: the elements in
// flow order, the unknowns and the balances (unknown, lhs, rhs) that one
// Newton solve drives to zero.
//
//   inlet -> fan -+-> bypass duct -> bypass nozzle
//                 +-> LPC (booster) -> core duct -> HPC -> burner -> HPT -> LPT -> duct -> core nozzle
//   LP shaft: fan + LPC <- LPT       HP shaft: HPC <- HPT
//
// Unknowns (all scaled to ~1 at design): N1/N1d, N2/N2d, fan beta, LPC beta,
// HPC beta, BPR/BPRd, PR_HPT/PR_HPTd, PR_LPT/PR_LPTd.
// Balances (each divided by its design value):
//   LPC map flow       = core flow (the fan's core side)
//   HPC map flow       = core flow
//   HPT flow capacity  = combustor exit flow
//   LPT flow capacity  = HPT exit flow
//   core nozzle cap.   = LPT exit flow
//   bypass nozzle cap. = bypass flow
//   eta_m P_HPT        = P_HPC
//   eta_m P_LPT        = P_fan + P_LPC
#pragma once

#include <Eigen/Dense>

#include "elements.hpp"
#include "engine.h"

namespace eng {

constexpr int kN = ENGINE_UNKNOWNS;
using Vec = Eigen::Matrix<double, kN, 1>;
using Mat = Eigen::Matrix<double, kN, kN>;

struct Unknown {
    const char* name;
    double lo, hi;  // box the Newton iterates stay in
};
extern const Unknown kUnknowns[kN];

// Flight condition and health of one solve, in the form the cycle uses.
struct OperatingInput {
    double T_amb, P_amb, mach, Wf;
    double flow_mult[4];  // fan, HPC, HPT, LPT: 1 - severity
    double eff_mult[4];
};

class Turbofan {
public:
    // d: a sized design; maps: the model's (both outlive the Turbofan).
    Turbofan(const engine_design& d, const MapSet& maps);

    // Evaluate all balances at x. If out != nullptr, also fill the point.
    // Returns false if a value became non-finite.
    bool residual(const Vec& x, const OperatingInput& in, Vec& r, engine_point* out) const;

    // The design point's unknowns (x = design).
    Vec design_x() const;

    // Valid-map check of a converged point.
    bool on_map(const engine_point& p) const;

    // Size an engine on these maps: fills the design results of d from its
    // specification. Returns false if the specification cannot be met.
    static bool size(engine_design& d, const MapSet& maps);

private:
    const engine_design& d_;
    const MapSet& maps_;
    Inlet inlet_;
    Compressor fan_, lpc_, hpc_;
    Duct duct24_, duct5_, duct13_;
    Burner burner_;
    Turbine hpt_, lpt_;
    Nozzle core_nozzle_, bypass_nozzle_;
    Shaft lp_shaft_, hp_shaft_;
    double w21_d_, w4_d_, w13_d_, p_hpc_d_, p_fan_d_;
};

}  // namespace eng
