/* Convergence over the envelopes: every one of N random points per phase
 * (default 10,000; JETFDI_CONVERGENCE_POINTS overrides, e.g. under
 * sanitizers) must solve, healthy and with each of the eight faults at a
 * severity drawn uniformly in [1, 5] %, and at 10 % on a tenth as many. Points are warm-started from the
 * previous one, as engine_sim runs them. The reference model runs N points,
 * every other model (over its own envelopes) N/2, as does the engine file
 * that flies the NPSS high-bypass turbofan maps (libengine/engines). */
#include <math.h>
#include <string.h>

#include "engine.h"
#include "test_util.h"

/* sev_lo..sev_hi: severity range (percent) drawn for the faulty states.
 * off_map_ok: a point that converges off a map counts as solved (the map's
 * limits, not the solver's), and the share is printed. */
static void converge_where(const char *model, engine_phase phase, long n, double sev_lo,
                           double sev_hi, int off_map_ok) {
    engine eng;
    init_engine_named(&eng, model);
    long failures[ENGINE_FAULT_COUNT] = {0};
    long worst_iters = 0, off_map = 0;
    for (int f = 0; f < ENGINE_FAULT_COUNT; ++f) {
        engine_rng rng;
        engine_rng_seed(&rng, 1000u + (unsigned)(phase * 100 + f));
        for (long i = 0; i < n; ++i) {
            engine_conditions c;
            engine_envelope_sample(&eng, phase, &rng, &c);
            engine_health h;
            memset(&h, 0, sizeof h);
            if (f > 0) h.severity_pct[f] = sev_lo + (sev_hi - sev_lo) * engine_rng_uniform(&rng);
            engine_point p;
            const engine_status s = engine_solve(&eng, &c, &h, &p);
            if (s == ENGINE_ERR_OFF_MAP && off_map_ok) {
                ++off_map;
            } else if (s != ENGINE_OK) {
                if (failures[f] < 5)
                    print_error("%s %s %s %.2f%%: H=%.1f M=%.4f T=%.2f Wf=%.4f -> %s\n",
                                model, engine_phase_name(phase), engine_fault_name((engine_fault)f),
                                h.severity_pct[f], c.alt_m, c.mach, c.tamb_K, c.wf_kgps,
                                engine_status_str(s));
                ++failures[f];
            } else if (p.iterations > worst_iters) {
                worst_iters = p.iterations;
            }
        }
    }
    long total = 0;
    for (int f = 0; f < ENGINE_FAULT_COUNT; ++f) total += failures[f];
    printf("%s %s, faults %g-%g %%: %ld points x %d health states, %ld failures, worst %ld "
           "iterations",
           model, engine_phase_name(phase), sev_lo, sev_hi, n, ENGINE_FAULT_COUNT, total,
           worst_iters);
    if (off_map_ok) printf(", %ld converged off a map", off_map);
    printf("\n");
    assert_int_equal(total, 0);
}

static void converge_everywhere(const char *model, engine_phase phase, long n, double sev_lo,
                                double sev_hi) {
    converge_where(model, phase, n, sev_lo, sev_hi, 0);
}

static const char *const kNpssHbtf = "libengine/engines/npss_hbtf.engine";

static long points(void) { return env_long("JETFDI_CONVERGENCE_POINTS", 10000); }

/* The start table changes where Newton starts, not where it ends: every
 * sensor equals the one solved from the design point (start table off,
 * warm start reset) to 1e-9, healthy and faulty, and fewer residual
 * evaluations are spent. */
static void start_does_not_change_the_answer(const char *model, engine_phase phase, long n,
                                              int off_map_ok) {
    engine tab, cold;
    init_engine_named(&tab, model);
    init_engine_named(&cold, model);
    cold.options.start_table = 0;
    engine_rng rng;
    engine_rng_seed(&rng, 77u + (unsigned)phase);
    long evals_tab = 0, evals_cold = 0;
    double worst = 0.0;
    for (long i = 0; i < n; ++i) {
        engine_conditions c;
        engine_envelope_sample(&tab, phase, &rng, &c);
        engine_health h;
        memset(&h, 0, sizeof h);
        const int f = (int)(i % ENGINE_FAULT_COUNT);
        if (f > 0) h.severity_pct[f] = 10.0 * engine_rng_uniform(&rng);
        engine_point a, b;
        engine_reset_warm_start(&cold);
        const engine_status sa = engine_solve(&tab, &c, &h, &a);
        assert_int_equal(sa, engine_solve(&cold, &c, &h, &b));
        if (sa == ENGINE_ERR_OFF_MAP && off_map_ok) continue;  /* both off, the same way */
        assert_int_equal(sa, ENGINE_OK);
        evals_tab += a.residual_evals;
        evals_cold += b.residual_evals;
        const double *va = &a.sensors.wf_kgps, *vb = &b.sensors.wf_kgps;
        for (int k = 0; k < (int)(sizeof a.sensors / sizeof(double)); ++k) {
            const double d = fabs(va[k] - vb[k]) / fabs(vb[k]);
            if (d > worst) worst = d;
        }
    }
    printf("%s %s: %ld points, from the start table %.2f evaluations per point, from the "
           "design point %.2f; largest sensor difference %.2g\n",
           model, engine_phase_name(phase), n, (double)evals_tab / n, (double)evals_cold / n,
           worst);
    assert_true(worst <= 1e-9);
    assert_true(evals_tab < evals_cold);
}

static void start_table_answers_equal_cold_ones(void **state) {
    (void)state;
    const long n = points() / 20 > 50 ? points() / 20 : 50;
    for (int m = 0; m < engine_model_count(); ++m)
        for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph)
            start_does_not_change_the_answer(engine_model_at(m), (engine_phase)ph, n, 0);
    for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph)  /* faults to 10 %: some off the map */
        start_does_not_change_the_answer(kNpssHbtf, (engine_phase)ph, n, 1);
}

static void takeoff_converges(void **state) {
    (void)state;
    converge_everywhere("reference", ENGINE_PHASE_TAKEOFF, points(), 1.0, 5.0);
}

static void cruise_converges(void **state) {
    (void)state;
    converge_everywhere("reference", ENGINE_PHASE_CRUISE, points(), 1.0, 5.0);
}

/* The largest severity the API accepts, on a tenth of the points. */
static void severe_faults_converge(void **state) {
    (void)state;
    converge_everywhere("reference", ENGINE_PHASE_TAKEOFF, points() / 10, 10.0, 10.0);
    converge_everywhere("reference", ENGINE_PHASE_CRUISE, points() / 10, 10.0, 10.0);
}

/* The regional model over its own envelopes (hot-and-high take-offs). */
static void regional_takeoff_converges(void **state) {
    (void)state;
    converge_everywhere("regional", ENGINE_PHASE_TAKEOFF, points() / 2, 1.0, 5.0);
}

static void regional_cruise_converges(void **state) {
    (void)state;
    converge_everywhere("regional", ENGINE_PHASE_CRUISE, points() / 2, 1.0, 5.0);
}

static void regional_severe_faults_converge(void **state) {
    (void)state;
    converge_everywhere("regional", ENGINE_PHASE_TAKEOFF, points() / 20, 10.0, 10.0);
    converge_everywhere("regional", ENGINE_PHASE_CRUISE, points() / 20, 10.0, 10.0);
}

/* Map tables: the NPSS high-bypass turbofan example's maps flown. */
static void npss_maps_takeoff_converges(void **state) {
    (void)state;
    converge_everywhere(kNpssHbtf, ENGINE_PHASE_TAKEOFF, points() / 2, 1.0, 5.0);
}

static void npss_maps_cruise_converges(void **state) {
    (void)state;
    converge_everywhere(kNpssHbtf, ENGINE_PHASE_CRUISE, points() / 2, 1.0, 5.0);
}

/* At 10 % some faults drive the NPSS booster past its stall line (a real one
 * would open its bleed valves): off the map, and said so, but never a failure
 * to converge. */
static void npss_maps_severe_faults_converge(void **state) {
    (void)state;
    converge_where(kNpssHbtf, ENGINE_PHASE_TAKEOFF, points() / 20, 10.0, 10.0, 1);
    converge_where(kNpssHbtf, ENGINE_PHASE_CRUISE, points() / 20, 10.0, 10.0, 1);
}

/* Signatures on the NPSS maps at 8 %: a point where the faulty engine runs
 * off its maps is drawn again, as generate draws it (signatures stopped
 * there); at 10 % some fault is off at every point, and that is the status. */
static void npss_maps_signatures_redraw_off_map_points(void **state) {
    (void)state;
    engine eng;
    init_engine_named(&eng, kNpssHbtf);
    double sig[ENGINE_FAULT_COUNT - 1][ENGINE_SENSOR_COUNT];
    for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
        assert_int_equal(engine_signatures(&eng, (engine_phase)ph, 8.0, 100, 1, sig), ENGINE_OK);
        assert_true(sig[ENGINE_FAULT_HT_EFF - 1][ENGINE_SENSOR_COUNT - 2] > 0.0); /* EGT up */
        assert_int_equal(engine_signatures(&eng, (engine_phase)ph, 10.0, 100, 1, sig),
                         ENGINE_ERR_OFF_MAP);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(takeoff_converges),
        cmocka_unit_test(cruise_converges),
        cmocka_unit_test(severe_faults_converge),
        cmocka_unit_test(regional_takeoff_converges),
        cmocka_unit_test(regional_cruise_converges),
        cmocka_unit_test(regional_severe_faults_converge),
        cmocka_unit_test(npss_maps_takeoff_converges),
        cmocka_unit_test(npss_maps_cruise_converges),
        cmocka_unit_test(npss_maps_severe_faults_converge),
        cmocka_unit_test(npss_maps_signatures_redraw_off_map_points),
        cmocka_unit_test(start_table_answers_equal_cold_ones),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
