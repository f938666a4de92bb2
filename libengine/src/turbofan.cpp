// turbofan.cpp - cycle assembly, design-point sizing and the balances.
#include "turbofan.hpp"

#include <cmath>

#include "atmosphere.hpp"
#include "gas.hpp"

namespace eng {

const Unknown kUnknowns[kN] = {
    {"N1/N1d", 0.15, 1.6},       {"N2/N2d", 0.3, 1.4},        {"beta_fan", -1.5, 2.5},
    {"beta_lpc", -1.5, 2.5},     {"beta_hpc", -1.5, 2.5},     {"BPR/BPRd", 0.2, 5.0},
    {"PR_HPT/PR_HPTd", 0.26, 3.0}, {"PR_LPT/PR_LPTd", 0.2, 3.0},
};

namespace {
// Fixed losses (design values), the same for every engine model.
constexpr double kInletRecovery = 0.995;
constexpr double kLossDuct24 = 0.015, kLossBurner = 0.05, kLossDuct5 = 0.01, kLossDuct13 = 0.02;
constexpr double kBurnerEff = 0.995, kMechEff = 0.99;
constexpr double kDesignAlt = 0.0, kDesignMach = 0.0;
}  // namespace

Turbofan::Turbofan(const engine_design& d, const MapSet& maps) : d_(d), maps_(maps) {
    inlet_.duct_recovery = kInletRecovery;
    fan_ = {&maps.fan, d.fan_pr, d.eff_fan, d.wc_fan, d.ncd_fan};
    lpc_ = {&maps.lpc, d.lpc_pr, d.eff_lpc, d.wc_lpc, d.ncd_lpc};
    hpc_ = {&maps.hpc, d.hpc_pr, d.eff_hpc, d.wc_hpc, d.ncd_hpc};
    duct24_ = {kLossDuct24, d.wc_duct24};
    duct5_ = {kLossDuct5, d.wc_duct5};
    duct13_ = {kLossDuct13, d.wc_duct13};
    burner_.eff = kBurnerEff;
    burner_.loss = {kLossBurner, d.wc_burner};
    hpt_ = {&maps.hpt, d.hpt_pr, d.eff_hpt, d.wc_hpt, d.ncd_hpt, d.dh_hpt};
    lpt_ = {&maps.lpt, d.lpt_pr, d.eff_lpt, d.wc_lpt, d.ncd_lpt, d.dh_lpt};
    core_nozzle_.area = d.a_core_m2;
    bypass_nozzle_.area = d.a_bypass_m2;
    lp_shaft_ = {kMechEff, d.inertia_lp_kgm2};
    hp_shaft_ = {kMechEff, d.inertia_hp_kgm2};
    w21_d_ = d.w2_kgps / (1.0 + d.bpr);
    w13_d_ = d.w2_kgps - w21_d_;
    w4_d_ = w21_d_ + d.wf_kgps;
    // Scales of the shaft balances: the order of the design powers (fan ~1e5,
    // HPC ~4e5 J per kg of its flow), so the balances are O(1) like the rest.
    p_fan_d_ = d.w2_kgps * 1.0e5;
    p_hpc_d_ = w21_d_ * 4.0e5;
}

Vec Turbofan::design_x() const {
    Vec x;
    x << 1.0, 1.0, maps_.fan.beta_design(), maps_.lpc.beta_design(), maps_.hpc.beta_design(), 1.0,
        1.0, 1.0;
    return x;
}

bool Turbofan::residual(const Vec& x, const OperatingInput& in, Vec& r, engine_point* out) const {
    Station st[ENGINE_STATION_COUNT];
    const double N1 = x[0] * d_.n1_rpm, N2 = x[1] * d_.n2_rpm;
    const double bpr = x[5] * d_.bpr;
    const double pr_hpt = x[6] * d_.hpt_pr, pr_lpt = x[7] * d_.lpt_pr;

    const double V0 = inlet_.run(in.T_amb, in.P_amb, in.mach, st[ENGINE_ST_0], st[ENGINE_ST_2]);

    // Fan: both streams leave at the same total conditions. It carries no
    // fault: the thesis's LPC faults are the booster's (below).
    Station fan_out;
    Station& s2 = st[ENGINE_ST_2];
    s2.W = 1.0;  // the map sets the flow; run with unit flow, scale powers after
    const Compressor::Result fan = fan_.run(s2, N1, x[2], 1.0, 1.0, fan_out);
    const double W2 = fan.W;
    s2.W = W2;
    st[ENGINE_ST_0].W = W2;
    const double W21 = W2 / (1.0 + bpr), W13 = W2 - W21;
    st[ENGINE_ST_21] = fan_out;
    st[ENGINE_ST_21].W = W21;
    st[ENGINE_ST_13] = fan_out;
    st[ENGINE_ST_13].W = W13;
    const double p_fan = W2 * (fan_out.ht - s2.ht);

    const Compressor::Result lpc =
        lpc_.run(st[ENGINE_ST_21], N1, x[3], in.flow_mult[0], in.eff_mult[0], st[ENGINE_ST_24]);
    st[ENGINE_ST_24].W = W21;  // the core flow; the map's flow is balanced against it
    duct24_.run(st[ENGINE_ST_24], st[ENGINE_ST_25]);
    const Compressor::Result hpc =
        hpc_.run(st[ENGINE_ST_25], N2, x[4], in.flow_mult[1], in.eff_mult[1], st[ENGINE_ST_3]);

    burner_.run(st[ENGINE_ST_3], in.Wf, st[ENGINE_ST_4]);
    const Turbine::Result hpt =
        hpt_.run(st[ENGINE_ST_4], N2, pr_hpt, in.flow_mult[2], in.eff_mult[2], st[ENGINE_ST_45]);
    const Turbine::Result lpt =
        lpt_.run(st[ENGINE_ST_45], N1, pr_lpt, in.flow_mult[3], in.eff_mult[3], st[ENGINE_ST_5]);
    duct5_.run(st[ENGINE_ST_5], st[ENGINE_ST_8]);
    const Nozzle::Result core = core_nozzle_.run(st[ENGINE_ST_8], in.P_amb);
    duct13_.run(st[ENGINE_ST_13], st[ENGINE_ST_18]);
    const Nozzle::Result byp = bypass_nozzle_.run(st[ENGINE_ST_18], in.P_amb);

    const double W4 = st[ENGINE_ST_4].W;
    const double p_lpc = W21 * (st[ENGINE_ST_24].ht - st[ENGINE_ST_21].ht);
    r[0] = (lpc.W - W21) / w21_d_;
    r[1] = (hpc.W - W21) / w21_d_;
    r[2] = (hpt.W_capacity - W4) / w4_d_;
    r[3] = (lpt.W_capacity - st[ENGINE_ST_45].W) / w4_d_;
    r[4] = (core.W_capacity - st[ENGINE_ST_8].W) / w4_d_;
    r[5] = (byp.W_capacity - st[ENGINE_ST_18].W) / w13_d_;
    r[6] = hp_shaft_.balance(hpt.power, hpc.power) / p_hpc_d_;
    r[7] = lp_shaft_.balance(lpt.power, p_fan + p_lpc) / p_fan_d_;
    if (!r.allFinite()) return false;
    if (!out) return true;

    engine_point& p = *out;
    for (int i = 0; i < ENGINE_STATION_COUNT; ++i)
        p.st[i] = {st[i].W, st[i].Tt, st[i].Pt, st[i].far, st[i].ht};
    p.pamb_Pa = in.P_amb;
    p.bpr = bpr;
    p.fan = {fan.nc_rel, x[2], fan.wc, fan.pr, fan.eff, (fan.pr_surge - fan.pr) / fan.pr};
    p.lpc = {lpc.nc_rel, x[3], lpc.wc, lpc.pr, lpc.eff, (lpc.pr_surge - lpc.pr) / lpc.pr};
    p.hpc = {hpc.nc_rel, x[4], hpc.wc, hpc.pr, hpc.eff, (hpc.pr_surge - hpc.pr) / hpc.pr};
    p.hpt = {hpt.nc_rel, x[6], hpt.wc, pr_hpt, hpt.eff, 0.0};
    p.lpt = {lpt.nc_rel, x[7], lpt.wc, pr_lpt, lpt.eff, 0.0};
    p.power_fan_W = p_fan;
    p.power_lpc_W = p_lpc;
    p.power_hpc_W = hpc.power;
    p.power_hpt_W = hpt.power;
    p.power_lpt_W = lpt.power;
    p.thrust_N = core.gross_thrust + byp.gross_thrust - W2 * V0;
    p.core_nozzle_choked = core.choked ? 1.0 : 0.0;
    p.bypass_nozzle_choked = byp.choked ? 1.0 : 0.0;
    engine_snapshot& s = p.sensors;
    s.wf_kgps = in.Wf;
    s.n1_rpm = N1;
    s.n2_rpm = N2;
    s.t_lpc_K = st[ENGINE_ST_24].Tt;
    s.p_lpc_Pa = st[ENGINE_ST_24].Pt;
    s.t_hpc_K = st[ENGINE_ST_3].Tt;
    s.p_hpc_Pa = st[ENGINE_ST_3].Pt;
    s.t_hpt_K = st[ENGINE_ST_45].Tt;
    s.p_hpt_Pa = st[ENGINE_ST_45].Pt;
    s.t_lpt_K = st[ENGINE_ST_5].Tt;
    s.p_lpt_Pa = st[ENGINE_ST_5].Pt;
    return true;
}

bool Turbofan::on_map(const engine_point& p) const {
    auto comp_ok = [](const engine_map_point& m, const CompressorMap& c) {
        return c.on_map(m.nc_rel, m.beta, m.eff);
    };
    auto turb_ok = [](const engine_map_point& m, const TurbineMap& t, double pr_design) {
        return t.on_map(m.nc_rel, m.pr, pr_design, m.eff);
    };
    const double t4 = p.st[ENGINE_ST_4].tt_K;
    return comp_ok(p.fan, maps_.fan) && comp_ok(p.lpc, maps_.lpc) && comp_ok(p.hpc, maps_.hpc) &&
           turb_ok(p.hpt, maps_.hpt, d_.hpt_pr) && turb_ok(p.lpt, maps_.lpt, d_.lpt_pr) &&
           t4 > 0.0 && t4 < 2100.0 && p.st[ENGINE_ST_8].pt_Pa > p.pamb_Pa &&
           p.st[ENGINE_ST_18].pt_Pa > p.pamb_Pa;
}

namespace {
// Compressor design: map scalars so that (n = 1, beta = beta_d) is the design
// point at the inlet `in` (its flow W), and the exit state there.
Compressor::Result size_compressor(const CompressorMap& map, double pr, double eff, double N,
                                   const Station& in, double& wc, double& ncd, Station& out) {
    const Compressor c{&map, pr, eff, corrected_flow(in.W, in), corrected_speed(N, in)};
    wc = c.wc_design;
    ncd = c.nc_design;
    return c.run(in, N, map.beta_design(), 1.0, 1.0, out);
}

// Turbine design: the work is given by the shaft; find exit state and PR.
void size_turbine(const Station& in, double power, double eff, double& pr, Station& out,
                  double& loading) {
    const double dh = power / in.W;
    out = in;
    out.ht = in.ht - dh;
    out.Tt = gas_T_from_h(out.ht, in.far, in.Tt - dh / 1200.0);
    const double h_is = in.ht - dh / eff;
    const double T_is = gas_T_from_h(h_is, in.far, out.Tt);
    pr = std::exp((gas_phi(in.Tt, in.far) - gas_phi(T_is, in.far)) / kR);
    out.Pt = in.Pt / pr;
    loading = (dh / eff) / in.Tt;
}
}  // namespace

bool Turbofan::size(engine_design& d, const MapSet& maps) {
    double T0, P0;
    isa(kDesignAlt, T0, P0);
    Inlet inlet;
    inlet.duct_recovery = kInletRecovery;
    Station s0, s2;
    inlet.run(T0, P0, kDesignMach, s0, s2);
    s2.W = d.w2_kgps;

    // Fan (both streams), then its core side through the LPC (booster), the
    // core duct and the HPC.
    Station s21;
    const Compressor::Result fr =
        size_compressor(maps.fan, d.fan_pr, d.eff_fan, d.n1_rpm, s2, d.wc_fan, d.ncd_fan, s21);
    const double W21 = d.w2_kgps / (1.0 + d.bpr), W13 = d.w2_kgps - W21;
    Station s13 = s21;
    s13.W = W13;
    s21.W = W21;

    Station s24;
    const Compressor::Result lr =
        size_compressor(maps.lpc, d.lpc_pr, d.eff_lpc, d.n1_rpm, s21, d.wc_lpc, d.ncd_lpc, s24);
    d.wc_duct24 = corrected_flow(W21, s24);
    Station s25;
    Duct{kLossDuct24, d.wc_duct24}.run(s24, s25);
    Station s3;
    const Compressor::Result hr =
        size_compressor(maps.hpc, d.hpc_pr, d.eff_hpc, d.n2_rpm, s25, d.wc_hpc, d.ncd_hpc, s3);

    // Fuel flow for the design turbine entry temperature (fixed point on FAR).
    d.wc_burner = corrected_flow(W21, s3);
    Burner burner;
    burner.eff = kBurnerEff;
    burner.loss = {kLossBurner, d.wc_burner};
    double far = 0.02;
    for (int it = 0; it < 60; ++it) {
        const double h4 = gas_h(d.t4_K, far);
        far = (h4 - s3.ht) / (kLHV * kBurnerEff - h4);
    }
    d.wf_kgps = far * W21;
    Station s4;
    burner.run(s3, d.wf_kgps, s4);

    Station s45, s5;
    double load_h, load_l;
    size_turbine(s4, hr.power / kMechEff, d.eff_hpt, d.hpt_pr, s45, load_h);
    d.wc_hpt = corrected_flow(s4.W, s4);
    d.ncd_hpt = corrected_speed(d.n2_rpm, s4);
    d.dh_hpt = load_h;
    // the LPT drives the fan (its power per unit flow, on the whole flow) and the LPC
    const double p_lp = fr.power + lr.power;
    size_turbine(s45, p_lp / kMechEff, d.eff_lpt, d.lpt_pr, s5, load_l);
    d.wc_lpt = corrected_flow(s45.W, s45);
    d.ncd_lpt = corrected_speed(d.n1_rpm, s45);
    d.dh_lpt = load_l;

    d.wc_duct5 = corrected_flow(s5.W, s5);
    Station s8, s18;
    Duct{kLossDuct5, d.wc_duct5}.run(s5, s8);
    d.wc_duct13 = corrected_flow(W13, s13);
    Duct{kLossDuct13, d.wc_duct13}.run(s13, s18);
    if (!(s8.Pt > P0 * 1.05 && s18.Pt > P0 * 1.05)) return false;

    // Nozzle areas: the area that passes the design flow (flow is linear in area).
    Nozzle unit{1.0};
    const Nozzle::Result cu = unit.run(s8, P0), bu = unit.run(s18, P0);
    d.a_core_m2 = s8.W / cu.W_capacity;
    d.a_bypass_m2 = s18.W / bu.W_capacity;

    d.opr = d.fan_pr * d.lpc_pr * d.hpc_pr;
    d.t3_K = s3.Tt;
    d.t45_K = s45.Tt;
    d.t5_K = s5.Tt;
    // Flow and gross thrust (momentum + pressure term) are both linear in area.
    d.thrust_N = cu.gross_thrust * d.a_core_m2 + bu.gross_thrust * d.a_bypass_m2;
    return std::isfinite(d.thrust_N) && d.wf_kgps > 0.0;
}

}  // namespace eng
