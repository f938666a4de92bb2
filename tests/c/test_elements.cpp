// Element-level and solver tests (C++, inside the simulator): nozzle and
// turbine choking, compressor map shape, isentropic steps, property
// inversions, the Newton solver's stopping tests, and that a solve never
// touches the heap.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "elements.hpp"
#include "engine.h"
#include "gas.hpp"
#include "maps.hpp"
#include "newton.hpp"
#include "rng.hpp"

// cmocka defines a fail() macro: include it after the C++ headers.
extern "C" {
#include "test_util.h"
}

// ---- heap accounting: malloc family wrapped at link time, operator new replaced
static long g_allocs = 0;
extern "C" {
void* __real_malloc(size_t);
void* __real_calloc(size_t, size_t);
void* __real_realloc(void*, size_t);
void* __wrap_malloc(size_t n) {
    ++g_allocs;
    return __real_malloc(n);
}
void* __wrap_calloc(size_t n, size_t m) {
    ++g_allocs;
    return __real_calloc(n, m);
}
void* __wrap_realloc(void* p, size_t n) {
    ++g_allocs;
    return __real_realloc(p, n);
}
}
void* operator new(size_t n) {
    ++g_allocs;
    void* p = __real_malloc(n ? n : 1);
    if (!p) throw std::bad_alloc();
    return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

using namespace eng;

static Station gas_station(double W, double Tt, double Pt, double far) {
    Station s;
    s.W = W;
    s.Tt = Tt;
    s.Pt = Pt;
    s.far = far;
    s.ht = gas_h(Tt, far);
    return s;
}

static void property_inversions_are_exact(void**) {
    for (double T = 200.0; T <= 2200.0; T += 37.0) {
        for (double far : {0.0, 0.02, 0.04}) {
            assert_rel(gas_T_from_h(gas_h(T, far), far, 700.0), T, 1e-12);
            assert_rel(gas_T_from_phi(gas_phi(T, far), far, 700.0), T, 1e-12);
        }
    }
}

// The inversions' tabulated starts: within 0.002 K (h) and 0.15 K (phi) of
// the answer over 160-2390 K and every fuel-air ratio up to 0.052, present
// from 200 to 2200 K (ambient is above 180 K, T4 below 2100 K), absent (NaN)
// beyond the tables' edges, where the callers' guess is used.
static void inversion_starts_are_close(void**) {
    double worst[2] = {0.0, 0.0};
    for (int w = 0; w < 2; ++w)
        for (double T = 160.0; T < 2390.0; T += 3.7)
            for (double far = 0.0; far <= 0.052; far += 0.0013) {
                const double e = std::fabs(gas_T_start_error(T, far, w));
                assert_true(std::isfinite(e) || T < 200.0 || T > 2200.0);
                if (std::isfinite(e)) worst[w] = std::fmax(worst[w], e);
            }
    std::printf("inversion starts: worst %.2g K (h), %.2g K (phi)\n", worst[0], worst[1]);
    assert_true(worst[0] < 0.002 && worst[1] < 0.15);  // measured 0.00067 and 0.075
    assert_true(std::isnan(gas_T_start_error(1000.0, 0.08, 0)));
}

static void nozzle_chokes(void**) {
    const Station in = gas_station(100.0, 800.0, 3.0e5, 0.02);
    const Nozzle noz{0.3};
    // Far below the critical pressure: flow independent of ambient pressure.
    const Nozzle::Result a = noz.run(in, 1.0e5), b = noz.run(in, 0.5e5);
    assert_true(a.choked && b.choked);
    assert_rel(a.W_capacity, b.W_capacity, 1e-12);
    // Pressure thrust grows as ambient pressure falls.
    assert_true(b.gross_thrust > a.gross_thrust);
    // Constant-gamma check of the choked flux with gamma at the throat.
    const double g = gas_gamma(800.0 / 1.16, 0.02);
    const double flux = in.Pt / std::sqrt(kR * in.Tt) * std::sqrt(g) *
                        std::pow(2.0 / (g + 1.0), (g + 1.0) / (2.0 * (g - 1.0)));
    assert_rel(a.W_capacity, flux * noz.area, 5e-3);
    // Unchoked: flow rises monotonically as ambient pressure falls, and meets
    // the choked value continuously.
    double prev = 0.0;
    bool seen_unchoked = false;
    for (double pa = 2.95e5; pa > 1.0e5; pa -= 0.01e5) {
        const Nozzle::Result r = noz.run(in, pa);
        assert_true(r.W_capacity >= prev - 1e-9 * a.W_capacity);
        if (!r.choked) seen_unchoked = true;
        prev = r.W_capacity;
    }
    assert_true(seen_unchoked);
    // Bracket the critical ratio and compare both sides.
    double lo = 1.0e5, hi = 2.9e5;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (noz.run(in, mid).choked ? lo : hi) = mid;
    }
    assert_rel(noz.run(in, lo).W_capacity, noz.run(in, hi).W_capacity, 1e-6);
    assert_between(in.Pt / lo, 1.80, 1.90);  // critical ratio for gamma ~1.34
}

static void turbine_capacity_chokes(void**) {
    const TurbineMapData& m = kHptMap;
    const double pr_d = 4.0;
    const double pr_choke = 1.0 + m.choke_frac * (pr_d - 1.0);
    // Constant above the choking ratio.
    assert_rel(turbine_map_flow(m, 1.0, pr_choke * 1.01, pr_d),
               turbine_map_flow(m, 1.0, pr_choke * 1.5, pr_d), 1e-15);
    // Monotone and smooth below it.
    double prev = 0.0;
    for (double pr = 1.05; pr < pr_choke; pr += 0.01) {
        const double f = turbine_map_flow(m, 1.0, pr, pr_d);
        assert_true(f > prev);
        prev = f;
    }
    assert_rel(turbine_map_flow(m, 1.0, pr_choke * (1 - 1e-7), pr_d),
               turbine_map_flow(m, 1.0, pr_choke, pr_d), 1e-9);
    // The LPT map is unchoked at its design ratio.
    assert_true(turbine_map_flow(kLptMap, 1.0, 2.8, 3.0) < 1.0);
    // Efficiency peaks at the design velocity ratio.
    assert_rel(turbine_map_eff(m, 1.0, 0.9), 0.9, 1e-15);
    assert_true(turbine_map_eff(m, 0.8, 0.9) < 0.9 && turbine_map_eff(m, 1.2, 0.9) < 0.9);
}

static void compressor_map_shape(void**) {
    for (const CompressorMapData* m : {&kFanMap, &kHpcMap}) {
        const CompressorMapPoint d = compressor_map_eval(*m, 1.0, m->beta_design, 1.7, 0.88);
        assert_rel(d.wc_rel, 1.0, 1e-14);
        assert_rel(d.pr, 1.7, 1e-14);
        assert_rel(d.eff, 0.88, 1e-14);
        double best_eff = 0.0, best_n = 0.0, prev_surge = 1.0;
        for (double n = m->n_min; n <= m->n_max + 1e-9; n += 0.05) {
            CompressorMapPoint prev = compressor_map_eval(*m, n, 0.0, 1.7, 0.88);
            assert_true(prev.pr_surge > prev_surge);  // surge line rises with speed
            prev_surge = prev.pr_surge;
            assert_rel(prev.pr, prev.pr_surge, 1e-14);  // beta 0 is the surge line
            for (double b = 0.05; b <= 1.0 + 1e-9; b += 0.05) {
                const CompressorMapPoint p = compressor_map_eval(*m, n, b, 1.7, 0.88);
                assert_true(p.wc_rel > prev.wc_rel);  // towards choke: more flow,
                assert_true(p.pr < prev.pr);          // less pressure rise
                assert_true(p.eff < 1.0 && p.eff > 0.3);
                if (p.eff > best_eff) {
                    best_eff = p.eff;
                    best_n = n;
                }
                prev = p;
            }
        }
        // the island's peak is inside the map, just below design speed
        assert_between(best_n, m->n_peak - 0.06, m->n_peak + 0.06);
    }
}

static void compressor_and_turbine_steps(void**) {
    const Station in = gas_station(50.0, 300.0, 1.0e5, 0.0);
    Compressor c{&analytic_maps().hpc, 10.0, 0.85, 50.0, 600.0 / std::sqrt(300.0)};
    Station out;
    // eff_mult chosen so the efficiency is exactly 1 at the design point:
    const Compressor::Result r = c.run(in, 600.0, kHpcMap.beta_design, 1.0, 1.0 / 0.85, out);
    assert_rel(r.eff, 1.0, 1e-14);
    assert_rel(gas_phi(out.Tt, 0.0) - gas_phi(in.Tt, 0.0), kR * std::log(r.pr), 1e-10);
    const Compressor::Result r2 = c.run(in, 600.0, kHpcMap.beta_design, 1.0, 1.0, out);
    assert_rel(r2.power, in.W * (gas_h(out.Tt, 0.0) - in.ht), 1e-10);
    assert_true(out.Tt > 300.0 * std::pow(10.0, 0.2857));  // lossy: hotter than isentropic

    const Station hot = gas_station(50.0, 1500.0, 2.0e6, 0.025);
    Turbine t{&analytic_maps().hpt, 4.0, 0.9, 10.0, 1.0, 1.0};
    Station tout;
    const Turbine::Result tr = t.run(hot, 1.0 * std::sqrt(1500.0), 4.0, 1.0, 1.0, tout);
    assert_rel(tr.power, hot.W * (hot.ht - gas_h(tout.Tt, 0.025)), 1e-10);
    assert_rel(tout.Pt, hot.Pt / 4.0, 1e-15);
    assert_true(tout.Tt < 1500.0 && tr.eff < 1.0);
}

// ---- Newton solver on known systems
namespace {
using V3 = Eigen::Matrix<double, 3, 1>;
using M3 = Eigen::Matrix<double, 3, 3>;
}  // namespace

static void newton_finds_known_root(void**) {
    // roots: x = (1, 2, 3)
    auto f = [](const V3& x, V3& r) {
        r[0] = x[0] * x[0] * x[0] - 1.0 + 0.1 * (x[1] - 2.0);
        r[1] = std::exp(x[1] - 2.0) - 1.0 + (x[0] - 1.0) * (x[2] - 3.0);
        r[2] = x[2] * x[2] - 9.0 + std::sin(x[0] - 1.0);
        return true;
    };
    V3 x(2.0, 0.5, 5.0), lo(-10, -10, 0.1), hi(10, 10, 10);
    M3 J;
    bool jv = false;
    NewtonOptions opt;
    NewtonSummary s = newton_solve<3>(f, x, J, jv, lo, hi, opt);
    assert_true(s.status == NewtonStatus::Converged);
    assert_rel(x[0], 1.0, 1e-10);
    assert_rel(x[1], 2.0, 1e-10);
    assert_rel(x[2], 3.0, 1e-10);
    // warm restart from the root with the kept Jacobian: zero iterations
    s = newton_solve<3>(f, x, J, jv, lo, hi, opt);
    assert_true(s.status == NewtonStatus::Converged && s.iterations == 0);
}

static void newton_reports_each_stop(void**) {
    V3 lo(-10, -10, -10), hi(10, 10, 10);
    M3 J;
    bool jv = false;
    NewtonOptions opt;
    // singular: two equal equations
    auto sing = [](const V3& x, V3& r) {
        r[0] = x[0] + x[1] - 1.0;
        r[1] = 2.0 * (x[0] + x[1]) - 2.0;
        r[2] = x[2];
        return true;
    };
    V3 x(3.0, 3.0, 1.0);
    assert_true(newton_solve<3>(sing, x, J, jv, lo, hi, opt).status == NewtonStatus::SingularJacobian);
    // not evaluable
    auto bad = [](const V3&, V3& r) {
        r.setConstant(NAN);
        return true;
    };
    x.setOnes();
    jv = false;
    assert_true(newton_solve<3>(bad, x, J, jv, lo, hi, opt).status == NewtonStatus::NonFiniteResidual);
    // no root (x^2 + 1 = 0): the line search stalls
    auto none = [](const V3& v, V3& r) {
        r[0] = v[0] * v[0] + 1.0;
        r[1] = v[1];
        r[2] = v[2];
        return true;
    };
    x = V3(0.5, 0.0, 0.0);
    jv = false;
    const NewtonStatus st = newton_solve<3>(none, x, J, jv, lo, hi, opt).status;
    assert_true(st == NewtonStatus::LineSearchFailed || st == NewtonStatus::SingularJacobian ||
                st == NewtonStatus::MaxIterations);
    // iteration budget
    auto slow = [](const V3& v, V3& r) {
        r[0] = std::atan(v[0] - 7.0);
        r[1] = v[1];
        r[2] = v[2];
        return true;
    };
    x = V3(-9.0, 0.0, 0.0);
    jv = false;
    opt.max_iterations = 1;
    assert_true(newton_solve<3>(slow, x, J, jv, lo, hi, opt).status == NewtonStatus::MaxIterations);
}

// ---- the whole solve allocates nothing (nor does sizing), for every model
static void solve_allocates_nothing(void**) {
    const long before = g_allocs;
    for (int m = 0; m < engine_model_count(); ++m) {
        engine e;
        assert_int_equal(engine_init_model(&e, engine_model_at(m)), ENGINE_OK);
        engine_health h{};
        engine_point p;
        engine_rng rng;
        engine_rng_seed(&rng, 11);
        for (int i = 0; i < 200; ++i) {
            engine_conditions c;
            engine_envelope_sample(&e, (engine_phase)(i % 2), &rng, &c);
            if (i % 7 == 0) engine_reset_warm_start(&e);  // cold starts and continuation too
            h.severity_pct[1 + i % 8] = (i % 5);
            assert_int_equal(engine_solve(&e, &c, &h, &p), ENGINE_OK);
            h.severity_pct[1 + i % 8] = 0.0;
        }
    }
    assert_int_equal(g_allocs - before, 0);
    // sanity: the counter does count (through a volatile pointer, since the
    // compiler may elide a visible malloc/free pair)
    static void* (*volatile malloc_fn)(size_t) = std::malloc;
    void* q = malloc_fn(16);
    assert_true(g_allocs == before + 1);
    std::free(q);
}

static void portable_log_matches_libm(void**) {
    for (double x = 1e-12; x < 1.0; x *= 1.37) assert_rel(portable_log(x), std::log(x), 4e-16);
    for (double x = 1.0001; x < 1e6; x *= 2.91) assert_rel(portable_log(x), std::log(x), 4e-16);
    assert_true(portable_log(1.0) == 0.0);
}

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(property_inversions_are_exact),
        cmocka_unit_test(inversion_starts_are_close),
        cmocka_unit_test(nozzle_chokes),
        cmocka_unit_test(turbine_capacity_chokes),
        cmocka_unit_test(compressor_map_shape),
        cmocka_unit_test(compressor_and_turbine_steps),
        cmocka_unit_test(newton_finds_known_root),
        cmocka_unit_test(newton_reports_each_stop),
        cmocka_unit_test(solve_allocates_nothing),
        cmocka_unit_test(portable_log_matches_libm),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
