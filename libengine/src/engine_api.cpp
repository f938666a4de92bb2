// engine_api.cpp - the C API (engine.h) over the C++ cycle.
#include <cmath>
#include <cstring>
#include <mutex>

#include "atmosphere.hpp"
#include "engine.h"
#include "gas.hpp"
#include "models.hpp"
#include "newton.hpp"
#include "start_table.hpp"
#include "turbofan.hpp"

using namespace eng;

namespace {

// Validity ranges of the inputs (engine.h documents the same numbers).
constexpr double kAltLo = ENGINE_ALT_MIN_M, kAltHi = ENGINE_ALT_MAX_M;
constexpr double kMachLo = ENGINE_MACH_MIN, kMachHi = ENGINE_MACH_MAX;
constexpr double kTambLo = ENGINE_TAMB_MIN_K, kTambHi = ENGINE_TAMB_MAX_K;
constexpr double kWfHi = ENGINE_WF_MAX_KGPS;

engine_status from_newton(NewtonStatus s) {
    switch (s) {
        case NewtonStatus::Converged: return ENGINE_OK;
        case NewtonStatus::MaxIterations: return ENGINE_ERR_MAX_ITER;
        case NewtonStatus::LineSearchFailed: return ENGINE_ERR_STALLED;
        case NewtonStatus::SingularJacobian: return ENGINE_ERR_SINGULAR;
        case NewtonStatus::NonFiniteResidual: return ENGINE_ERR_NONFINITE;
    }
    return ENGINE_ERR_NONFINITE;
}

bool finite_in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

bool valid_inputs(const engine_conditions& c, const engine_health& h) {
    if (!finite_in(c.alt_m, kAltLo, kAltHi) || !finite_in(c.mach, kMachLo, kMachHi) ||
        !finite_in(c.tamb_K, kTambLo, kTambHi) || !finite_in(c.wf_kgps, 0.0, kWfHi) ||
        !(c.wf_kgps > 0.0))
        return false;
    for (int i = 1; i < ENGINE_FAULT_COUNT; ++i)
        if (!finite_in(h.severity_pct[i], ENGINE_MIN_SEVERITY_PCT, ENGINE_MAX_SEVERITY_PCT))
            return false;
    return true;
}

OperatingInput make_input(const engine_conditions& c, const engine_health& h) {
    OperatingInput in;
    double T_isa;
    isa(c.alt_m, T_isa, in.P_amb);
    in.T_amb = c.tamb_K;
    in.mach = c.mach;
    in.Wf = c.wf_kgps;
    // Per component (LC, HC, HT, LT) its efficiency fault, then its flow fault.
    static_assert(ENGINE_FAULT_LC_FLOW == ENGINE_FAULT_LC_EFF + 1 &&
                      ENGINE_FAULT_HC_EFF == ENGINE_FAULT_LC_EFF + 2 &&
                      ENGINE_FAULT_HC_FLOW == ENGINE_FAULT_LC_EFF + 3 &&
                      ENGINE_FAULT_HT_EFF == ENGINE_FAULT_LC_EFF + 4 &&
                      ENGINE_FAULT_HT_FLOW == ENGINE_FAULT_LC_EFF + 5 &&
                      ENGINE_FAULT_LT_EFF == ENGINE_FAULT_LC_EFF + 6 &&
                      ENGINE_FAULT_LT_FLOW == ENGINE_FAULT_LC_EFF + 7,
                  "ENGINE_FAULTS lists each component's efficiency then flow fault, LC HC HT LT");
    for (int comp = 0; comp < 4; ++comp) {
        in.eff_mult[comp] = 1.0 - h.severity_pct[ENGINE_FAULT_LC_EFF + 2 * comp] / 100.0;
        in.flow_mult[comp] = 1.0 - h.severity_pct[ENGINE_FAULT_LC_FLOW + 2 * comp] / 100.0;
    }
    return in;
}

struct Attempt {
    NewtonSummary summary;
    Vec x;
    Mat J;
    bool J_valid;
};

// `out`, when given, holds the point of the last evaluation: at the answer
// when it converges (newton_solve returns right after evaluating it), so
// the caller needs no evaluation of its own.
Attempt run_newton(const Turbofan& tf, const OperatingInput& in, const Vec& x0, const Mat& J0,
                   bool J_valid, const NewtonOptions& opt, engine_point* out = nullptr) {
    Attempt a{{}, x0, J0, J_valid};
    Vec lo, hi;
    for (int i = 0; i < kN; ++i) {
        lo[i] = kUnknowns[i].lo;
        hi[i] = kUnknowns[i].hi;
    }
    auto f = [&](const Vec& x, Vec& r) { return tf.residual(x, in, r, out); };
    a.summary = newton_solve<kN>(f, a.x, a.J, a.J_valid, lo, hi, opt);
    return a;
}

// Blend of the design condition and the target, t in [0, 1].
OperatingInput blend(const engine_design& d, const OperatingInput& target, double t) {
    OperatingInput in = target;
    double T0, P0;
    isa(0.0, T0, P0);
    in.T_amb = T0 + t * (target.T_amb - T0);
    in.P_amb = P0 + t * (target.P_amb - P0);
    in.mach = t * target.mach;
    in.Wf = d.wf_kgps + t * (target.Wf - d.wf_kgps);
    for (int i = 0; i < 4; ++i) {
        in.flow_mult[i] = 1.0 + t * (target.flow_mult[i] - 1.0);
        in.eff_mult[i] = 1.0 + t * (target.eff_mult[i] - 1.0);
    }
    return in;
}

// The robust path of one solve: from `start` when given, then from the
// design point, then by continuation from the design condition in 8 and 32
// steps. Adds its iterations and evaluations to the counts.
Attempt solve_robust(const Turbofan& tf, const engine_design& d, const OperatingInput& in,
                     const Attempt* start, const NewtonOptions& opt, int& iterations, int& evals,
                     bool& done, engine_point* out) {
    auto account = [&](const Attempt& t) {
        iterations += t.summary.iterations;
        evals += t.summary.evals;
        return t.summary.status == NewtonStatus::Converged;
    };
    Attempt a;
    done = false;
    if (start) {
        a = run_newton(tf, in, start->x, start->J, start->J_valid, opt, out);
        done = account(a);
    }
    if (!done) {
        a = run_newton(tf, in, tf.design_x(), Mat::Zero(), false, opt, out);
        done = account(a);
    }
    for (int steps = 8; !done && steps <= 64; steps *= 4) {
        Attempt c{{}, tf.design_x(), Mat::Zero(), false};
        bool path_ok = true;
        for (int k = 1; k <= steps && path_ok; ++k) {
            const OperatingInput step_in = blend(d, in, double(k) / steps);
            c = run_newton(tf, step_in, c.x, c.J, c.J_valid, opt, out);
            path_ok = account(c);
        }
        a = c;
        done = path_ok;
    }
    return a;
}

// The start table's Jacobian at a converged x: the same difference Newton forms.
bool fd_jacobian(const Turbofan& tf, const OperatingInput& in, const Vec& x, Mat& J) {
    auto f = [&](const Vec& xv, Vec& rv) { return tf.residual(xv, in, rv, nullptr) && rv.allFinite(); };
    Vec r;
    return f(x, r) && forward_difference_jacobian<kN>(f, x, r, NewtonOptions{}.fd_step, J) &&
           J.allFinite();
}

// Per temperature, each Mach column is marched from the node nearest q = 1
// (solved on the robust path) up and then down in q, each node from its
// neighbour; the Jacobian is kept at the middle temperature.
void build_start_table(const engine_design& d, const MapSet& maps, StartTable& t) {
    const Turbofan tf(d, maps);
    const NewtonOptions opt;
    const int i1 = static_cast<int>(std::lround((1.0 - kStartQlo) / (kStartQhi - kStartQlo) *
                                                (kStartQ - 1)));
    for (int i = 0; i < kStartQ; ++i)
        for (int j = 0; j < kStartM; ++j) t.ok[i][j] = true;
    for (int k = 0; k < kStartT; ++k) {
        for (int j = 0; j < kStartM; ++j) {
            Attempt up{};
            for (int pass = 0; pass < 2; ++pass) {
                Attempt prev{};
                bool have = false;
                const int first = pass == 0 ? i1 : i1 - 1, last = pass == 0 ? kStartQ : -1;
                const int dir = pass == 0 ? 1 : -1;
                if (pass == 1 && up.J_valid) {
                    prev = up;  // the column's first node
                    have = true;
                }
                for (int i = first; i != last; i += dir) {
                    const OperatingInput in = start_node_input(d, i, j, k);
                    int it = 0, ev = 0;
                    bool done = false;
                    engine_point p;
                    const Attempt a =
                        solve_robust(tf, d, in, have ? &prev : nullptr, opt, it, ev, done, &p);
                    Mat J;
                    const bool ok = done && tf.on_map(p) && fd_jacobian(tf, in, a.x, J);
                    t.ok[i][j] = t.ok[i][j] && ok;
                    if (!ok) continue;
                    table_store(t, in, i, j, k, a.x, k == kStartT / 2 ? &J : nullptr);
                    prev = {{}, a.x, J, true};
                    if (i == i1) up = prev;
                    have = true;
                }
            }
        }
    }
}

constexpr int kMaxTables = 16;  // engine models with a start table (built-in and from files)

// The model's start table, solved on first use (once per process; static).
const StartTable* start_table(int model, const engine_design& d, const MapSet& maps) {
    static StartTable tables[kMaxTables];
    static std::once_flag once[kMaxTables];
    if (model < 0 || model >= kMaxTables) return nullptr;
    std::call_once(once[model], [&] { build_start_table(d, maps, tables[model]); });
    return &tables[model];
}

}  // namespace

extern "C" {

const char* engine_status_str(engine_status s) {
    switch (s) {
        case ENGINE_OK: return "ok";
        case ENGINE_ERR_NULL: return "null pointer";
        case ENGINE_ERR_INVALID_INPUT: return "invalid input";
        case ENGINE_ERR_MAX_ITER: return "not converged (iteration limit)";
        case ENGINE_ERR_STALLED: return "not converged (line search stalled)";
        case ENGINE_ERR_SINGULAR: return "not converged (singular Jacobian)";
        case ENGINE_ERR_NONFINITE: return "not converged (non-finite residual)";
        case ENGINE_ERR_OFF_MAP: return "off the component maps";
        case ENGINE_ERR_NOT_INITIALISED: return "engine not initialised";
    }
    return "unknown status";
}

#define ENGINE_FAULT_LABEL_(e, label) label,
static const char* const kFaultNames[ENGINE_FAULT_COUNT] = {ENGINE_FAULTS(ENGINE_FAULT_LABEL_)};
#undef ENGINE_FAULT_LABEL_

const char* engine_fault_name(engine_fault f) {
    return (f >= 0 && f < ENGINE_FAULT_COUNT) ? kFaultNames[f] : nullptr;
}

engine_fault engine_fault_from_name(const char* name) {
    if (name)
        for (int i = 0; i < ENGINE_FAULT_COUNT; ++i)
            if (std::strcmp(name, kFaultNames[i]) == 0) return static_cast<engine_fault>(i);
    return ENGINE_FAULT_COUNT;
}

int engine_api_version(void) { return ENGINE_API_VERSION; }

engine_status engine_init_model(engine* eng, const char* model_name) {
    if (!eng) return ENGINE_ERR_NULL;
    std::memset(eng, 0, sizeof *eng);
    if (!model_name) return ENGINE_ERR_NULL;
    const int m = model_index(model_name);
    if (m < 0) return ENGINE_ERR_INVALID_INPUT;
    design_from_spec(kModels[m].spec, eng->design);
    if (!Turbofan::size(eng->design, analytic_maps())) {
        std::memset(eng, 0, sizeof *eng);
        return ENGINE_ERR_INVALID_INPUT;
    }
    eng->options.max_iterations = 40;
    eng->options.tolerance = 1e-11;
    eng->options.warm_start = 1;
    eng->options.start_table = 1;
    eng->model = m;
    eng->magic = kMagic;
    return ENGINE_OK;
}

engine_status engine_init(engine* eng) { return engine_init_model(eng, kModels[0].name); }

void engine_reset_warm_start(engine* eng) {
    if (!eng) return;
    eng->warm_valid = 0;
    eng->jac_valid = 0;
}

engine_status engine_solve(engine* eng, const engine_conditions* cond, const engine_health* health,
                           engine_point* out) {
    if (!eng || !cond || !health || !out) return ENGINE_ERR_NULL;
    std::memset(out, 0, sizeof *out);
    if (eng->magic != kMagic) return ENGINE_ERR_NOT_INITIALISED;
    if (!valid_inputs(*cond, *health)) return ENGINE_ERR_INVALID_INPUT;

    const MapSet& maps = maps_of(eng);
    const Turbofan tf(eng->design, maps);
    const OperatingInput in = make_input(*cond, *health);
    NewtonOptions opt;
    opt.max_iterations = eng->options.max_iterations > 0 ? eng->options.max_iterations : 40;
    opt.tolerance = eng->options.tolerance > 0.0 ? eng->options.tolerance : 1e-11;

    int iterations = 0, evals = 0;
    Attempt a;
    bool done = false;
    // 1. from the start table (this corrected fuel flow and Mach), else from
    //    the last converged point and its Jacobian; then the robust path
    Attempt start{};
    bool have = false;
    const StartTable* table =
        eng->options.start_table ? start_table(eng->model, eng->design, maps) : nullptr;
    if (table && table_start(*table, eng->design, in, start.x, start.J)) {
        start.J_valid = true;
        have = true;
    } else if (eng->options.warm_start && eng->warm_valid) {
        start = {{}, Eigen::Map<const Vec>(eng->warm_x), Eigen::Map<const Mat>(eng->warm_jac),
                 eng->jac_valid != 0};
        have = true;
    }
    a = solve_robust(tf, eng->design, in, have ? &start : nullptr, opt, iterations, evals, done,
                     out);
    if (!done) {
        std::memset(out, 0, sizeof *out);
        return from_newton(a.summary.status);
    }
    out->iterations = iterations;
    out->residual_evals = evals;
    out->residual_norm = a.summary.norm;
    if (!tf.on_map(*out)) {
        std::memset(out, 0, sizeof *out);
        return ENGINE_ERR_OFF_MAP;
    }
    Eigen::Map<Vec>(eng->warm_x) = a.x;
    Eigen::Map<Mat>(eng->warm_jac) = a.J;
    eng->warm_valid = 1;
    eng->jac_valid = a.J_valid ? 1 : 0;
    return ENGINE_OK;
}

engine_status engine_solve_many(engine* eng, const engine_conditions* cond,
                                const engine_health* health, long long n, engine_snapshot* out,
                                int* status) {
    if (!eng || !health || ((!cond || !out || !status) && n > 0)) return ENGINE_ERR_NULL;
    engine_reset_warm_start(eng);
    engine_status first = ENGINE_OK;
    for (long long i = 0; i < n; ++i) {
        engine_point p;
        const engine_status s = engine_solve(eng, &cond[i], health, &p);
        status[i] = s;
        out[i] = p.sensors;  // zeroed by engine_solve on failure
        if (s != ENGINE_OK && first == ENGINE_OK) first = s;
    }
    return first;
}

engine_status engine_isa(double alt_m, double* t_K, double* p_Pa) {
    if (!t_K || !p_Pa) return ENGINE_ERR_NULL;
    return isa(alt_m, *t_K, *p_Pa) ? ENGINE_OK : ENGINE_ERR_INVALID_INPUT;
}

engine_status engine_conditions_isa(double alt_m, double mach, double isa_dev_K, double wf_kgps,
                                    engine_conditions* out) {
    if (!out) return ENGINE_ERR_NULL;
    double T, P;
    if (!std::isfinite(isa_dev_K) || !isa(alt_m, T, P)) return ENGINE_ERR_INVALID_INPUT;
    *out = {alt_m, mach, T + isa_dev_K, wf_kgps};
    return ENGINE_OK;
}

double engine_gas_cp(double t_K, double far) { return gas_cp(t_K, far); }
double engine_gas_h(double t_K, double far) { return gas_h(t_K, far); }
double engine_gas_phi(double t_K, double far) { return gas_phi(t_K, far); }

}  // extern "C"
