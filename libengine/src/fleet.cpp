// fleet.cpp - a fleet over its life (engine.h, "a fleet over its life";
// libengine/README.md, "Fleet"): per engine a scatter of its eight health
// parameters, a deterioration path with optional compressor washes and at
// most one fault from a random flight on (a component fault, or a bias or a
// drift on one measured sensor); per flight and phase one snapshot, solved by
// engine_solve at conditions drawn by engine_envelope_sample, with the noise
// of engine_add_noise.
//
// Every draw comes from a stream keyed by what it belongs to: an engine's
// scatter, rates and fault from (seed, engine), a row's operating point and
// noise from (seed, engine, flight, phase). Nothing depends on the order in
// which engines, flights or phases are asked for.
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "engine.h"
#include "rng.hpp"

namespace {

// Stream tags (ASCII): each family of draws of an engine has its own stream.
constexpr uint64_t kTagScatter = 0x73636174746572ULL;  // "scatter"
constexpr uint64_t kTagRates = 0x7261746573ULL;        // "rates"
constexpr uint64_t kTagFault = 0x6661756c74ULL;        // "fault"
constexpr uint64_t kTagPoint = 0x706f696e74ULL;        // "point"
constexpr uint64_t kTagNoise = 0x6e6f697365ULL;        // "noise"

constexpr long long kMaxFlights = 10000000LL;
constexpr int kParams = ENGINE_FAULT_COUNT - 1;   // health parameters 1 .. 8
constexpr int kFirstFaultySensor = 1;             // N1_rpm: every sensor after Wf
constexpr int kScatterTries = 100;                // redraws beyond the clip (then 0)

// The compressors' parameters (LPC, HPC): the ones fouling and washes act on.
bool is_compressor(int f) {
    return f == ENGINE_FAULT_LC_EFF || f == ENGINE_FAULT_LC_FLOW || f == ENGINE_FAULT_HC_EFF ||
           f == ENGINE_FAULT_HC_FLOW;
}

uint64_t engine_key(uint64_t seed, long long index) {
    return eng::mix64(eng::mix64(seed) ^ static_cast<uint64_t>(index));
}

void seed_stream(engine_rng* r, uint64_t key, uint64_t tag, uint64_t n) {
    engine_rng_seed(r, eng::mix64(eng::mix64(key ^ tag) ^ n));
}

// An integer in [lo, hi] from a uniform in [0, 1).
long long pick(double u, long long lo, long long hi) {
    long long k = lo + static_cast<long long>(u * static_cast<double>(hi - lo + 1));
    return k > hi ? hi : k;
}

// a^n by squaring: only correctly rounded products, so the same on every
// IEEE-754 target (the C library's pow may differ in the last bit).
double power(double a, long long n) {
    double r = 1.0;
    while (n > 0) {
        if (n & 1) r *= a;
        a *= a;
        n >>= 1;
    }
    return r;
}

bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// One line "FIELD: what is wrong" into err; returns false (the check failed).
bool say(char* err, unsigned long len, const char* fmt, ...) {
    if (err && len > 0) {
        va_list ap;
        va_start(ap, fmt);
        std::vsnprintf(err, len, fmt, ap);
        va_end(ap);
    }
    return false;
}

bool check(const engine_fleet_config& c, char* err, unsigned long len) {
    struct Share {
        const char* name;
        double v;
    };
    if (c.flights < 1 || c.flights > kMaxFlights)
        return say(err, len, "flights: %lld is outside [1, %lld]", c.flights, kMaxFlights);
    if (c.noise != 0 && c.noise != 1) return say(err, len, "noise: must be 0 or 1 (got %d)", c.noise);
    if (!in_range(c.scatter_sd_pct, 0.0, 2.0))
        return say(err, len, "scatter_sd_pct: %g is outside [0, 2] %%", c.scatter_sd_pct);
    if (!in_range(c.scatter_clip_sd, 0.5, 10.0))
        return say(err, len, "scatter_clip_sd: %g is outside [0.5, 10]", c.scatter_clip_sd);
    if (!in_range(c.scatter_scale, 0.0, 10.0))
        return say(err, len, "scatter_scale: %g is outside [0, 10]", c.scatter_scale);
    for (int f = 1; f <= kParams; ++f)
        if (!in_range(c.deterioration_pct_per_1000[f], 0.0, 100.0))
            return say(err, len, "deterioration_pct_per_1000[%s]: %g is outside [0, 100] %%",
                       engine_fault_name(static_cast<engine_fault>(f)),
                       c.deterioration_pct_per_1000[f]);
    if (!in_range(c.deterioration_scale, 0.0, 100.0))
        return say(err, len, "deterioration_scale: %g is outside [0, 100]", c.deterioration_scale);
    const Share shares[] = {
        {"deterioration_spread", c.deterioration_spread}, {"fouling_share", c.fouling_share},
        {"wash_recovery", c.wash_recovery},               {"fault_share", c.fault_share},
        {"sensor_fault_share", c.sensor_fault_share},     {"drift_share", c.drift_share},
    };
    for (const Share& s : shares)
        if (!in_range(s.v, 0.0, 1.0)) return say(err, len, "%s: %g is outside [0, 1]", s.name, s.v);
    if (c.wash_every < 0 || c.wash_every > c.flights)
        return say(err, len, "wash_every: %lld is outside [0, %lld] (0: no washes; at most flights)",
                   c.wash_every, c.flights);
    if (c.first_onset < 0 || (c.fault_share > 0.0 && c.first_onset >= c.flights))
        return say(err, len,
                   "first_onset: %lld must be in [0, %lld]: a fault starts at a flight of the "
                   "life (flights %lld)",
                   c.first_onset, c.flights - 1, c.flights);
    if (!(in_range(c.severity_min_pct, 0.0, ENGINE_MAX_SEVERITY_PCT) && c.severity_min_pct > 0.0))
        return say(err, len, "severity_min_pct: %g is outside (0, %g] %%", c.severity_min_pct,
                   ENGINE_MAX_SEVERITY_PCT);
    if (!in_range(c.severity_max_pct, c.severity_min_pct, ENGINE_MAX_SEVERITY_PCT))
        return say(err, len, "severity_max_pct: %g is outside [severity_min_pct %g, %g] %%",
                   c.severity_max_pct, c.severity_min_pct, ENGINE_MAX_SEVERITY_PCT);
    if (!(in_range(c.sensor_sigmas_min, 0.0, 100.0) && c.sensor_sigmas_min > 0.0))
        return say(err, len, "sensor_sigmas_min: %g is outside (0, 100]", c.sensor_sigmas_min);
    if (!in_range(c.sensor_sigmas_max, c.sensor_sigmas_min, 100.0))
        return say(err, len, "sensor_sigmas_max: %g is outside [sensor_sigmas_min %g, 100]",
                   c.sensor_sigmas_max, c.sensor_sigmas_min);
    if (c.drift_flights < 1 || c.drift_flights > kMaxFlights)
        return say(err, len, "drift_flights: %lld is outside [1, %lld]", c.drift_flights,
                   kMaxFlights);
    // The worst case of every parameter stays inside engine_solve's health range.
    const double scatter = c.scatter_clip_sd * c.scatter_sd_pct * c.scatter_scale;
    if (-scatter < ENGINE_MIN_SEVERITY_PCT)
        return say(err, len,
                   "scatter_scale: %g gives a scatter of up to %.3g %% (clip %g sd of %g %%), "
                   "beyond the %g %% gain engine_solve accepts",
                   c.scatter_scale, scatter, c.scatter_clip_sd, c.scatter_sd_pct,
                   -ENGINE_MIN_SEVERITY_PCT);
    const bool component = c.fault_share > 0.0 && c.sensor_fault_share < 1.0;
    const double fault = component ? c.severity_max_pct : 0.0;
    int worst_f = 1;  // the parameter that goes furthest
    double worst = -1.0, worst_det = 0.0;
    for (int f = 1; f <= kParams; ++f) {
        const double det = c.deterioration_scale * c.deterioration_pct_per_1000[f] *
                           (1.0 + c.deterioration_spread) * static_cast<double>(c.flights - 1) /
                           1000.0;
        if (scatter + det + fault > worst) worst = scatter + det + fault, worst_det = det, worst_f = f;
    }
    if (worst > ENGINE_MAX_SEVERITY_PCT)
        return say(err, len,
                   "deterioration_scale: %g over %lld flights could take %s to %.6g %% "
                   "(scatter %.3g + deterioration %.3g + fault %.3g), above the %g %% "
                   "engine_solve accepts: lower it or the flights",
                   c.deterioration_scale, c.flights,
                   engine_fault_name(static_cast<engine_fault>(worst_f)), worst, scatter,
                   worst_det, fault, ENGINE_MAX_SEVERITY_PCT);
    return true;
}

// A life engine_fleet_engine_draw could have drawn (its indices usable).
bool valid_life(const engine_fleet_life& l) {
    if (l.index < 0 || l.fault_kind < 0 || l.fault_kind >= ENGINE_FLEET_FAULT_KIND_COUNT)
        return false;
    for (int f = 1; f <= kParams; ++f)
        if (!std::isfinite(l.scatter_pct[f]) || !std::isfinite(l.erosion_pct_per_flight[f]) ||
            !std::isfinite(l.fouling_pct_per_flight[f]))
            return false;
    switch (l.fault_kind) {
        case ENGINE_FLEET_NO_FAULT: return true;
        case ENGINE_FLEET_COMPONENT:
            return l.onset_flight >= 0 && l.fault >= 1 && l.fault <= kParams &&
                   in_range(l.severity_pct, 0.0, ENGINE_MAX_SEVERITY_PCT);
        default:
            return l.onset_flight >= 0 && l.sensor >= 0 && l.sensor < ENGINE_SENSOR_COUNT &&
                   std::isfinite(l.sensor_sigmas);
    }
}

void deterioration_at(const engine_fleet_config& c, const engine_fleet_life& l, long long flight,
                      double out[ENGINE_FAULT_COUNT]) {
    // Fouling grows at its rate between washes; a wash after flight nK - 1
    // removes wash_recovery of it, so just after wash n what is left is
    // q K S_n with S_n = sum_{j=1..n} a^j, a = 1 - recovery.
    const long long k = c.wash_every;
    const long long n = k > 0 ? flight / k : 0;
    const double a = 1.0 - c.wash_recovery;
    double s = 0.0;
    if (n > 0 && a > 0.0) s = a < 1.0 ? a * (1.0 - power(a, n)) / (1.0 - a) : double(n);
    const double fouled = double(flight - n * k) + double(k) * s;  // flights' worth of fouling
    out[0] = 0.0;
    for (int f = 1; f <= kParams; ++f)
        out[f] = l.erosion_pct_per_flight[f] * double(flight) + l.fouling_pct_per_flight[f] * fouled;
}

#define ENGINE_FLEET_KIND_LABEL_(e, label) label,
const char* const kKindNames[ENGINE_FLEET_FAULT_KIND_COUNT] = {
    ENGINE_FLEET_FAULT_KINDS(ENGINE_FLEET_KIND_LABEL_)};
#undef ENGINE_FLEET_KIND_LABEL_

}  // namespace

extern "C" {

const char* engine_fleet_fault_kind_name(engine_fleet_fault_kind k) {
    return (k >= 0 && k < ENGINE_FLEET_FAULT_KIND_COUNT) ? kKindNames[k] : nullptr;
}

void engine_fleet_config_default(engine_fleet_config* c) {
    if (!c) return;
    std::memset(c, 0, sizeof *c);
    c->seed = 0;
    c->flights = 3000;
    c->noise = 1;
    c->scatter_sd_pct = 0.25;
    c->scatter_clip_sd = 3.0;
    c->scatter_scale = 1.0;
    // Mean loss per 1000 flights; the HPT's efficiency the fastest (our choice).
    const double rates[ENGINE_FAULT_COUNT] = {0.0, 0.25, 0.35, 0.35, 0.45, 0.6, 0.25, 0.2, 0.1};
    for (int f = 0; f < ENGINE_FAULT_COUNT; ++f) c->deterioration_pct_per_1000[f] = rates[f];
    c->deterioration_spread = 0.5;
    c->deterioration_scale = 1.0;
    c->fouling_share = 0.5;
    c->wash_every = 0;
    c->wash_recovery = 0.8;
    c->fault_share = 0.5;
    c->sensor_fault_share = 1.0 / 3.0;
    c->first_onset = 100;
    c->severity_min_pct = 1.0;
    c->severity_max_pct = 5.0;
    c->sensor_sigmas_min = 3.0;
    c->sensor_sigmas_max = 5.0;
    c->drift_share = 0.5;
    c->drift_flights = 50;
}

engine_status engine_fleet_config_check(const engine_fleet_config* cfg, char* err,
                                        unsigned long err_len) {
    if (err && err_len > 0) err[0] = '\0';
    if (!cfg) return ENGINE_ERR_NULL;
    return check(*cfg, err, err_len) ? ENGINE_OK : ENGINE_ERR_INVALID_INPUT;
}

engine_status engine_fleet_engine_draw(const engine_fleet_config* cfg, long long index,
                                       engine_fleet_life* life) {
    if (!cfg || !life) return ENGINE_ERR_NULL;
    std::memset(life, 0, sizeof *life);
    if (index < 0 || !check(*cfg, nullptr, 0)) return ENGINE_ERR_INVALID_INPUT;
    const engine_fleet_config& c = *cfg;
    engine_fleet_life& l = *life;
    l.index = index;
    l.key = engine_key(c.seed, index);
    l.sensor = -1;
    l.onset_flight = -1;

    engine_rng r;
    // scatter: N(0, sd), redrawn beyond the clip (a truncated normal)
    seed_stream(&r, l.key, kTagScatter, 0);
    const double sd = c.scatter_sd_pct * c.scatter_scale;
    for (int f = 1; f <= kParams; ++f) {
        double z = 0.0;
        for (int t = 0; t < kScatterTries; ++t) {
            z = engine_rng_normal(&r);
            if (std::fabs(z) <= c.scatter_clip_sd) break;
            z = 0.0;
        }
        l.scatter_pct[f] = sd * z + 0.0;  // + 0.0: never a -0 (sd 0)
    }
    // deterioration rates: the mean times U(1 - spread, 1 + spread), per flight
    seed_stream(&r, l.key, kTagRates, 0);
    for (int f = 1; f <= kParams; ++f) {
        const double u = engine_rng_uniform(&r);
        const double rate = c.deterioration_scale * c.deterioration_pct_per_1000[f] / 1000.0 *
                            (1.0 + c.deterioration_spread * (2.0 * u - 1.0));
        const double foul = is_compressor(f) ? c.fouling_share : 0.0;
        l.fouling_pct_per_flight[f] = rate * foul;
        l.erosion_pct_per_flight[f] = rate - l.fouling_pct_per_flight[f];
    }
    // the fault: always the same 7 draws, so one setting does not move another's
    seed_stream(&r, l.key, kTagFault, 0);
    double u[7];
    for (double& v : u) v = engine_rng_uniform(&r);
    if (u[0] < c.fault_share) {
        l.onset_flight = pick(u[1], c.first_onset, c.flights - 1);
        if (u[2] < c.sensor_fault_share) {
            l.fault_kind = u[6] < c.drift_share ? ENGINE_FLEET_SENSOR_DRIFT : ENGINE_FLEET_SENSOR_BIAS;
            l.sensor = static_cast<int>(pick(u[3], kFirstFaultySensor, ENGINE_SENSOR_COUNT - 1));
            const double size = c.sensor_sigmas_min + u[4] * (c.sensor_sigmas_max - c.sensor_sigmas_min);
            l.sensor_sigmas = u[5] < 0.5 ? -size : size;
        } else {
            l.fault_kind = ENGINE_FLEET_COMPONENT;
            l.fault = static_cast<int>(pick(u[3], 1, kParams));
            l.severity_pct = c.severity_min_pct + u[4] * (c.severity_max_pct - c.severity_min_pct);
        }
    }
    return ENGINE_OK;
}

engine_status engine_fleet_deterioration(const engine_fleet_config* cfg,
                                         const engine_fleet_life* life, long long flight,
                                         double out[ENGINE_FAULT_COUNT]) {
    if (!cfg || !life || !out) return ENGINE_ERR_NULL;
    if (!check(*cfg, nullptr, 0) || !valid_life(*life) || flight < 0 || flight >= cfg->flights)
        return ENGINE_ERR_INVALID_INPUT;
    deterioration_at(*cfg, *life, flight, out);
    return ENGINE_OK;
}

engine_status engine_fleet_row(engine* eng, const engine_fleet_config* cfg,
                               const engine_fleet_life* life, long long flight, engine_phase phase,
                               engine_fleet_sample* row) {
    if (!eng || !cfg || !life || !row) return ENGINE_ERR_NULL;
    std::memset(row, 0, sizeof *row);
    if (!check(*cfg, nullptr, 0) || !valid_life(*life) || flight < 0 || flight >= cfg->flights ||
        phase < 0 || phase >= ENGINE_PHASE_COUNT)
        return ENGINE_ERR_INVALID_INPUT;
    const engine_fleet_config& c = *cfg;
    const engine_fleet_life& l = *life;
    engine_fleet_sample o;
    std::memset(&o, 0, sizeof o);
    o.engine = l.index;
    o.flight = flight;
    o.phase = phase;
    o.onset_flight = l.onset_flight;
    o.wash = c.wash_every > 0 && flight > 0 && flight % c.wash_every == 0;
    o.sensor = -1;
    std::memcpy(o.scatter_pct, l.scatter_pct, sizeof o.scatter_pct);
    deterioration_at(c, l, flight, o.deterioration_pct);

    const bool faulty = l.fault_kind != ENGINE_FLEET_NO_FAULT && flight >= l.onset_flight;
    engine_health h;
    std::memset(&h, 0, sizeof h);
    for (int f = 1; f <= kParams; ++f) h.severity_pct[f] = o.scatter_pct[f] + o.deterioration_pct[f];
    if (faulty) {
        o.fault_kind = l.fault_kind;
        if (l.fault_kind == ENGINE_FLEET_COMPONENT) {
            o.fault = l.fault;
            o.severity_pct = l.severity_pct;
            h.severity_pct[l.fault] += l.severity_pct;
        } else {
            o.sensor = l.sensor;
            double grown = 1.0;  // a drift: 1/D at its onset, all of it from D - 1 flights on
            if (l.fault_kind == ENGINE_FLEET_SENSOR_DRIFT) {
                grown = double(flight - l.onset_flight + 1) / double(c.drift_flights);
                if (grown > 1.0) grown = 1.0;
            }
            o.sensor_sigmas = l.sensor_sigmas * grown;
        }
    }

    // The row's own streams; a fresh start, so nothing before matters.
    engine_reset_warm_start(eng);
    const uint64_t n = static_cast<uint64_t>(flight) * ENGINE_PHASE_COUNT + uint64_t(phase);
    engine_rng point_rng, noise_rng;
    seed_stream(&point_rng, l.key, kTagPoint, n);
    seed_stream(&noise_rng, l.key, kTagNoise, n);
    engine_point p;
    engine_status s = ENGINE_ERR_MAX_ITER;
    for (int k = 0; k < ENGINE_SAMPLER_MAX_REDRAWS; ++k) {
        s = engine_envelope_sample(eng, phase, &point_rng, &o.cond);
        if (s != ENGINE_OK) return s;
        s = engine_solve(eng, &o.cond, &h, &p);
        if (s == ENGINE_OK) break;
        ++o.redraws;
    }
    if (s != ENGINE_OK) return s;
    o.clean = p.sensors;
    o.measured = p.sensors;
    engine_noise noise;
    engine_noise_default(&noise);
    if (c.noise) engine_add_noise(&p.sensors, &noise, &noise_rng, &o.measured);
    if (o.sensor >= 0) {
        double* m = &o.measured.wf_kgps;
        const double* sigma = &noise.wf;
        m[o.sensor] *= 1.0 + o.sensor_sigmas * sigma[o.sensor];
    }
    *row = o;
    return ENGINE_OK;
}

engine_status engine_fleet_fill(engine* eng, const engine_fleet_config* cfg,
                                long long first_engine, long long n_engines,
                                engine_fleet_sample* out, long long* done) {
    if (done) *done = 0;
    if (!eng || !cfg || (!out && n_engines > 0)) return ENGINE_ERR_NULL;
    if (first_engine < 0 || n_engines < 0 || !check(*cfg, nullptr, 0) ||
        n_engines > (1LL << 62) / (cfg->flights * ENGINE_PHASE_COUNT) ||
        first_engine > (1LL << 62) - n_engines)
        return ENGINE_ERR_INVALID_INPUT;
    long long written = 0;
    for (long long e = first_engine; e < first_engine + n_engines; ++e) {
        engine_fleet_life life;
        engine_status s = engine_fleet_engine_draw(cfg, e, &life);
        if (s != ENGINE_OK) return s;
        for (long long f = 0; f < cfg->flights; ++f)
            for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
                s = engine_fleet_row(eng, cfg, &life, f, static_cast<engine_phase>(ph), &out[written]);
                if (s != ENGINE_OK) return s;
                ++written;
                if (done) *done = written;
            }
    }
    return ENGINE_OK;
}

const char* engine_fleet_fault_label(const engine_fleet_sample* row) {
    if (!row) return nullptr;
    if (row->sensor >= 0) return engine_sensor_name(row->sensor);
    return engine_fault_name(static_cast<engine_fault>(row->fault));
}

}  // extern "C"
