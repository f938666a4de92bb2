// envelope.cpp - the sampling rule that keeps every point of an engine
// model's flight envelope (models.cpp; the reference model's are the thesis's
// Tables 3.3, 3.9) flyable:
//  - ambient temperature: uniform over the stated range intersected with the
//    band ISA-30 K .. ISA+35 K at the sampled altitude (34 C at 14 km, say,
//    is 90 K above ISA and never occurs);
//  - fuel flow: uniform over the stated range intersected with the corrected
//    fuel-flow band wfc_min..wfc_max x design, Wfc = Wf / (delta2 sqrt(theta2))
//    with the inlet total conditions at gamma = 1.4; where the stated range
//    lies wholly outside that band (high cruise altitudes, where 0.9 kg/s is
//    more than the reference engine can burn), the whole flyable band is used
//    instead.
#include <cmath>
#include <cstring>

#include "atmosphere.hpp"
#include "engine.h"
#include "models.hpp"

namespace {
const char* const kPhaseNames[ENGINE_PHASE_COUNT] = {"takeoff", "cruise"};
}  // namespace

extern "C" {

const char* engine_phase_name(engine_phase p) {
    return (p >= 0 && p < ENGINE_PHASE_COUNT) ? kPhaseNames[p] : nullptr;
}

engine_phase engine_phase_from_name(const char* name) {
    if (name)
        for (int i = 0; i < ENGINE_PHASE_COUNT; ++i)
            if (std::strcmp(name, kPhaseNames[i]) == 0) return static_cast<engine_phase>(i);
    return ENGINE_PHASE_COUNT;
}

engine_status engine_envelope_get(engine_phase phase, engine_envelope* env) {
    if (!env) return ENGINE_ERR_NULL;
    if (phase < 0 || phase >= ENGINE_PHASE_COUNT) return ENGINE_ERR_INVALID_INPUT;
    *env = eng::kModels[0].envelope[phase];
    return ENGINE_OK;
}

engine_status engine_envelope_of(const engine* eng, engine_phase phase, engine_envelope* env) {
    if (!eng || !env) return ENGINE_ERR_NULL;
    const eng::EngineModel* m = eng::model_of(eng);
    if (!m) return ENGINE_ERR_NOT_INITIALISED;
    if (phase < 0 || phase >= ENGINE_PHASE_COUNT) return ENGINE_ERR_INVALID_INPUT;
    *env = m->envelope[phase];
    return ENGINE_OK;
}

engine_status engine_envelope_sample(const engine* eng, engine_phase phase, engine_rng* rng,
                                     engine_conditions* out) {
    if (!eng || !rng || !out) return ENGINE_ERR_NULL;
    double u[4];
    for (double& v : u) v = engine_rng_uniform(rng);
    return engine_envelope_point(eng, phase, u, out);
}

engine_status engine_envelope_point(const engine* eng, engine_phase phase, const double u[4],
                                    engine_conditions* out) {
    if (!eng || !u || !out) return ENGINE_ERR_NULL;
    const eng::EngineModel* m = eng::model_of(eng);
    if (!m) return ENGINE_ERR_NOT_INITIALISED;
    if (phase < 0 || phase >= ENGINE_PHASE_COUNT) return ENGINE_ERR_INVALID_INPUT;
    for (int i = 0; i < 4; ++i)
        if (!(u[i] >= 0.0 && u[i] <= 1.0)) return ENGINE_ERR_INVALID_INPUT;
    const engine_envelope& e = m->envelope[phase];
    const double u_alt = u[0], u_mach = u[1], u_t = u[2], u_wf = u[3];

    out->alt_m = e.alt_min_m + u_alt * (e.alt_max_m - e.alt_min_m);
    out->mach = e.mach_min + u_mach * (e.mach_max - e.mach_min);
    double T_isa, P;
    eng::isa(out->alt_m, T_isa, P);
    double tlo = std::fmax(e.tamb_min_K, T_isa + e.isa_dev_min_K);
    double thi = std::fmin(e.tamb_max_K, T_isa + e.isa_dev_max_K);
    if (tlo > thi) {
        tlo = T_isa + e.isa_dev_min_K;
        thi = T_isa + e.isa_dev_max_K;
    }
    out->tamb_K = tlo + u_t * (thi - tlo);

    const double ram = 1.0 + 0.2 * out->mach * out->mach;
    const double theta2 = out->tamb_K * ram / 288.15;
    const double delta2 = P * std::pow(ram, 3.5) / 101325.0;
    const double scale = eng->design.wf_kgps * delta2 * std::sqrt(theta2);
    const double fmin = e.wfc_min_rel * scale, fmax = e.wfc_max_rel * scale;
    double lo = std::fmax(e.wf_min_kgps, fmin), hi = std::fmin(e.wf_max_kgps, fmax);
    if (lo > hi) {
        lo = fmin;
        hi = fmax;
    }
    out->wf_kgps = lo + u_wf * (hi - lo);
    return ENGINE_OK;
}

}  // extern "C"
