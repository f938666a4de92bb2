// generate.cpp - snapshot streams and fault signatures over an envelope; the
// one implementation behind `engine_sim generate|signatures` and the Python
// binding.
#include <cmath>
#include <cstring>

#include "engine.h"

namespace {

engine_status solve_drawn(engine* eng, engine_phase phase, engine_rng* rng, const engine_health& h,
                          engine_conditions& c, engine_point& p, long long& redraws) {
    engine_status s = ENGINE_ERR_MAX_ITER;
    for (int k = 0; k < ENGINE_SAMPLER_MAX_REDRAWS; ++k) {
        s = engine_envelope_sample(eng, phase, rng, &c);
        if (s != ENGINE_OK) return s;
        s = engine_solve(eng, &c, &h, &p);
        if (s == ENGINE_OK) return s;
        ++redraws;
    }
    return s;
}

// A point where the healthy and the faulty engine both solve: drawn again
// (at most ENGINE_SAMPLER_MAX_REDRAWS times) where either does not, as a
// severe fault can take a map-table engine off its maps where the healthy
// one is on them. An engine that solves every point draws as before.
engine_status solve_pair_drawn(engine* eng, engine_phase phase, engine_rng* rng,
                               const engine_health& healthy, const engine_health& faulty,
                               engine_point& base, engine_point& p, long long& redraws) {
    engine_status s = ENGINE_ERR_MAX_ITER;
    for (int k = 0; k < ENGINE_SAMPLER_MAX_REDRAWS; ++k) {
        engine_conditions c;
        s = engine_envelope_sample(eng, phase, rng, &c);
        if (s != ENGINE_OK) return s;
        s = engine_solve(eng, &c, &healthy, &base);
        if (s == ENGINE_OK) s = engine_solve(eng, &c, &faulty, &p);
        if (s == ENGINE_OK) return s;
        ++redraws;
    }
    return s;
}

}  // namespace

extern "C" {

engine_status engine_sampler_init(engine_sampler* s, engine_phase phase, engine_fault fault,
                                  double severity_pct, long long onset, int noise_on,
                                  uint64_t seed) {
    if (!s) return ENGINE_ERR_NULL;
    std::memset(s, 0, sizeof *s);
    if (phase < 0 || phase >= ENGINE_PHASE_COUNT || fault < 0 || fault >= ENGINE_FAULT_COUNT ||
        !std::isfinite(severity_pct) || severity_pct < 0.0 ||
        severity_pct > ENGINE_MAX_SEVERITY_PCT || onset < 0 ||
        (fault == ENGINE_FAULT_NONE && severity_pct != 0.0))
        return ENGINE_ERR_INVALID_INPUT;
    s->phase = phase;
    s->fault = fault;
    s->severity_pct = severity_pct;
    s->onset = onset;
    s->noise_on = noise_on ? 1 : 0;
    engine_noise_default(&s->noise);
    engine_rng_seed(&s->rng, seed);
    // An independent stream: seeding splitmix64 from a different start.
    engine_rng_seed(&s->noise_rng, seed ^ 0x6e6f697365ULL /* "noise" */);
    return ENGINE_OK;
}

engine_status engine_sampler_fill(engine* eng, engine_sampler* s, engine_sample* out, long long n,
                                  long long* done) {
    if (done) *done = 0;
    if (!eng || !s || (!out && n > 0)) return ENGINE_ERR_NULL;
    // A converged point depends on its starting guess in the last bits; a
    // stream starts from the design point so its bytes depend on the seed alone.
    if (s->row == 0) engine_reset_warm_start(eng);
    for (long long i = 0; i < n; ++i) {
        engine_health h;
        std::memset(&h, 0, sizeof h);
        const bool faulty = s->fault != ENGINE_FAULT_NONE && s->row >= s->onset;
        if (faulty) h.severity_pct[s->fault] = s->severity_pct;
        engine_sample& o = out[i];
        engine_point p;
        const engine_status st = solve_drawn(eng, s->phase, &s->rng, h, o.cond, p, s->redraws);
        if (st != ENGINE_OK) return st;
        o.clean = p.sensors;
        o.measured = p.sensors;
        if (s->noise_on) engine_add_noise(&p.sensors, &s->noise, &s->noise_rng, &o.measured);
        o.fault = faulty ? s->fault : ENGINE_FAULT_NONE;
        o.severity_pct = faulty ? s->severity_pct : 0.0;
        ++s->row;
        if (done) *done = i + 1;
    }
    return ENGINE_OK;
}

engine_status engine_signatures(engine* eng, engine_phase phase, double severity_pct, long long n,
                                uint64_t seed,
                                double out[ENGINE_FAULT_COUNT - 1][ENGINE_SENSOR_COUNT]) {
    if (!eng || !out) return ENGINE_ERR_NULL;
    if (phase < 0 || phase >= ENGINE_PHASE_COUNT || !std::isfinite(severity_pct) ||
        severity_pct < 0.0 || severity_pct > ENGINE_MAX_SEVERITY_PCT || n < 1)
        return ENGINE_ERR_INVALID_INPUT;
    for (int f = 1; f < ENGINE_FAULT_COUNT; ++f) {
        engine_reset_warm_start(eng);  // each fault's pass is independent of history
        double sum[ENGINE_SENSOR_COUNT] = {0};
        engine_rng rng;
        engine_rng_seed(&rng, seed);
        long long redraws = 0;
        for (long long k = 0; k < n; ++k) {
            engine_health healthy, faulty;
            std::memset(&healthy, 0, sizeof healthy);
            faulty = healthy;
            faulty.severity_pct[f] = severity_pct;
            engine_point base, p;
            const engine_status st =
                solve_pair_drawn(eng, phase, &rng, healthy, faulty, base, p, redraws);
            if (st != ENGINE_OK) return st;
            const double* a = &base.sensors.wf_kgps;
            const double* b = &p.sensors.wf_kgps;
            for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) sum[i] += 100.0 * (b[i] / a[i] - 1.0);
        }
        for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) out[f - 1][i] = sum[i] / double(n);
    }
    return ENGINE_OK;
}

unsigned long engine_abi_sizeof(const char* name) {
    if (!name) return 0;
    struct Entry {
        const char* name;
        unsigned long size;
    };
    static const Entry kSizes[] = {
        {"engine", sizeof(engine)},
        {"engine_conditions", sizeof(engine_conditions)},
        {"engine_health", sizeof(engine_health)},
        {"engine_snapshot", sizeof(engine_snapshot)},
        {"engine_station", sizeof(engine_station)},
        {"engine_map_point", sizeof(engine_map_point)},
        {"engine_point", sizeof(engine_point)},
        {"engine_design", sizeof(engine_design)},
        {"engine_rng", sizeof(engine_rng)},
        {"engine_noise", sizeof(engine_noise)},
        {"engine_envelope", sizeof(engine_envelope)},
        {"engine_sample", sizeof(engine_sample)},
        {"engine_sampler", sizeof(engine_sampler)},
        {"engine_fleet_config", sizeof(engine_fleet_config)},
        {"engine_fleet_life", sizeof(engine_fleet_life)},
        {"engine_fleet_sample", sizeof(engine_fleet_sample)},
    };
    for (const Entry& e : kSizes)
        if (std::strcmp(e.name, name) == 0) return e.size;
    return 0;
}

}  // extern "C"
