// models.cpp - the catalogue of engine models: design specifications and
// flight envelopes (the columns of engine_envelope: H, Mach, thesis/operator
// Tamb range, flyable ISA deviation band, fuel-flow range, flyable corrected
// fuel-flow band / design; the sampling rule is in envelope.cpp).
#include "models.hpp"

#include <cstring>

namespace eng {

const EngineModel kModels[] = {
    // The jetfdi reference engine: a large high-bypass turbofan (CF6 / PW4000
    // class) sized so that take-off fuel flow spans the thesis's 1.6-2.0 kg/s.
    // Fan, a booster LPC and HPC share the overall pressure ratio 28.05 as
    // 1.65 x 1.9 x 8.95: the booster's ratio is about that at which the NPSS
    // high-bypass example runs its LPC (1.935, at its map's design point), so
    // the LPC faults move the core as a real booster's do (libengine/README.md,
    // "Faults").
    {"reference",
     {530.0, 5.0, 1.65, 1.9, 17.0 / 1.9, 1600.0, 0.89, 0.88, 0.855, 0.895, 0.915, 3600.0, 10400.0,
      300.0, 40.0},
     {
         // take-off (thesis Table 3.3)
         {0.0, 1000.0, 0.42, 0.56, 296.15, 301.15, -30.0, 35.0, 1.6, 2.0, 0.35, 1.0},
         // cruise (thesis Table 3.9)
         {3000.0, 14000.0, 0.55, 0.95, 229.15, 307.15, -30.0, 35.0, 0.9, 1.55, 0.35, 1.0},
     },
     nullptr},
    // A regional-jet class engine (Tay / BR710 size): a third of the airflow,
    // lower bypass ratio, higher fan pressure ratio, faster spools; fan x LPC x
    // HPC = 1.75 x 1.5 x 8 = 21.
    {"regional",
     {135.0, 2.8, 1.75, 1.5, 8.0, 1480.0, 0.88, 0.875, 0.85, 0.885, 0.905, 7600.0, 17200.0, 12.0,
      3.0},
     {
         // take-off, including hot-and-high airports
         {0.0, 2500.0, 0.30, 0.45, 258.15, 318.15, -30.0, 35.0, 0.55, 0.75, 0.35, 1.0},
         // cruise
         {6000.0, 12500.0, 0.60, 0.82, 203.15, 283.15, -30.0, 35.0, 0.15, 0.40, 0.35, 1.0},
     },
     nullptr},
};
const int kModelCount = sizeof kModels / sizeof kModels[0];

int model_index(const char* name) {
    if (name)
        for (int i = 0; i < kModelCount; ++i)
            if (std::strcmp(name, kModels[i].name) == 0) return i;
    return -1;
}

const EngineModel* model_of(const engine* eng) {
    if (!eng || eng->magic != kMagic || eng->model < 0) return nullptr;
    if (eng->model >= kModelCount) return file_model(eng->model - kModelCount);
    return &kModels[eng->model];
}

const MapSet& maps_of(const engine* eng) {
    const EngineModel* m = model_of(eng);
    return m && m->maps ? *m->maps : analytic_maps();
}

void design_from_spec(const DesignSpec& s, engine_design& d) {
    d = engine_design{};
    d.w2_kgps = s.w2_kgps;
    d.bpr = s.bpr;
    d.fan_pr = s.fan_pr;
    d.lpc_pr = s.lpc_pr;
    d.hpc_pr = s.hpc_pr;
    d.t4_K = s.t4_K;
    d.eff_fan = s.eff_fan;
    d.eff_lpc = s.eff_lpc;
    d.eff_hpc = s.eff_hpc;
    d.eff_hpt = s.eff_hpt;
    d.eff_lpt = s.eff_lpt;
    d.n1_rpm = s.n1_rpm;
    d.n2_rpm = s.n2_rpm;
    d.inertia_lp_kgm2 = s.inertia_lp_kgm2;
    d.inertia_hp_kgm2 = s.inertia_hp_kgm2;
}

}  // namespace eng

extern "C" {

int engine_model_count(void) { return eng::kModelCount; }

const char* engine_model_at(int index) {
    return (index >= 0 && index < eng::kModelCount) ? eng::kModels[index].name : nullptr;
}

const char* engine_model_name(const engine* e) {
    const eng::EngineModel* m = eng::model_of(e);
    return m ? m->name : nullptr;
}

}  // extern "C"
