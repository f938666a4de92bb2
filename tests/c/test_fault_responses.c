/* Fault responses against what the references say (libengine/README.md,
 * "Fault responses and their references"): per fault, 1 % at the middle of
 * each model's flyable take-off and cruise envelopes (engine_envelope_point
 * at u = 0.5), fuel flow held, the sign of
 * the changes of N1, N2, fan exit pressure (P13) and EGT that gas-path
 * physics at fixed fuel flow gives, and the magnitudes the thesis's EGT
 * detection needs: every fault moves EGT by at least 0.3 K per 1 % (the
 * thesis detects every one from EGT at 3 % or less against a 1.9 K
 * threshold, Table 3.7), HT_eff moves it most and HC_eff is among the three
 * that move it most (both detected at 0.1 %; here LT_eff moves EGT a little
 * more than HC_eff at the reference's take-off, 5.3 against 4.6 K, where
 * the thesis's GSP engine needed 1 % of LT_eff: a documented difference),
 * and no response exceeds 2 % per 1 % of fault. The engine file flying the
 * NPSS maps (libengine/engines/npss_hbtf.engine) is held to the same, but
 * for HT_eff's first place (below). */
#include <math.h>
#include <string.h>

#include "engine.h"
#include "test_util.h"

typedef struct {
    double n1, n2, p13, egt_pct, egt_K;
} response;

/* +1 / -1: the sign required; 0: not required (a response of either sign is
 * physical, or under 0.02 % per 1 %). Columns N1, N2, P13, EGT. */
static const int kSigns[ENGINE_FAULT_COUNT - 1][4] = {
    /* LC_eff: the booster takes more LP power for its work: N1 and fan pressure fall, EGT rises */
    {-1, 0, -1, +1},
    /* LC_flow: the booster passes less core flow: the core runs hotter */
    {0, 0, 0, +1},
    /* HC_eff: the HP spool slows, EGT rises */
    {0, -1, 0, +1},
    /* HC_flow: the HPC runs faster to pass the flow */
    {0, +1, 0, +1},
    /* HT_eff: the HP spool slows, EGT rises */
    {0, -1, 0, +1},
    /* HT_flow: the HPT passes more (a loss of its capacity acts through
     * the core's re-matching: the HP spool speeds up, T45 and EGT fall) */
    {0, +1, 0, -1},
    /* LT_eff: the LP spool slows, fan pressure falls, EGT rises */
    {-1, 0, -1, +1},
    /* LT_flow: the LP spool speeds up, fan pressure rises, the HP spool slows */
    {+1, -1, +1, 0},
};

static response respond(engine *eng, const engine_conditions *c, int fault) {
    engine_health h;
    memset(&h, 0, sizeof h);
    engine_point b, p;
    assert_int_equal(engine_solve(eng, c, &h, &b), ENGINE_OK);
    h.severity_pct[fault] = 1.0;
    assert_int_equal(engine_solve(eng, c, &h, &p), ENGINE_OK);
    response r;
    r.n1 = 100.0 * (p.sensors.n1_rpm / b.sensors.n1_rpm - 1.0);
    r.n2 = 100.0 * (p.sensors.n2_rpm / b.sensors.n2_rpm - 1.0);
    r.p13 = 100.0 * (p.st[ENGINE_ST_13].pt_Pa / b.st[ENGINE_ST_13].pt_Pa - 1.0);
    r.egt_pct = 100.0 * (p.sensors.t_lpt_K / b.sensors.t_lpt_K - 1.0);
    r.egt_K = p.sensors.t_lpt_K - b.sensors.t_lpt_K;
    return r;
}

static void check_model(const char *model, int ht_first) {
    engine eng;
    init_engine_named(&eng, model);
    for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
        const double middle[4] = {0.5, 0.5, 0.5, 0.5};
        engine_conditions c;
        assert_int_equal(engine_envelope_point(&eng, (engine_phase)ph, middle, &c), ENGINE_OK);
        response r[ENGINE_FAULT_COUNT - 1];
        printf("%s %s, 1 %% of each fault (%% per %%; EGT also in K):\n", model,
               engine_phase_name((engine_phase)ph));
        for (int f = 1; f < ENGINE_FAULT_COUNT; ++f) {
            const response x = respond(&eng, &c, f);
            r[f - 1] = x;
            printf("  %-8s N1 %+.3f  N2 %+.3f  P13 %+.3f  EGT %+.3f (%+.2f K)\n",
                   engine_fault_name((engine_fault)f), x.n1, x.n2, x.p13, x.egt_pct, x.egt_K);
            const double v[4] = {x.n1, x.n2, x.p13, x.egt_pct};
            for (int k = 0; k < 4; ++k) {
                const int want = kSigns[f - 1][k];
                if (want != 0 && !(want * v[k] > 0.02)) {
                    print_error("%s %s %s: column %d is %+.4f %%, sign %+d required\n", model,
                                engine_phase_name((engine_phase)ph),
                                engine_fault_name((engine_fault)f), k, v[k], want);
                    fail();
                }
                assert_true(fabs(v[k]) <= 2.0);
            }
            if (!(fabs(x.egt_K) >= 0.3)) {
                print_error("%s %s %s: EGT moves %.3f K per 1 %% (at least 0.3 K)\n", model,
                            engine_phase_name((engine_phase)ph), engine_fault_name((engine_fault)f),
                            x.egt_K);
                fail();
            }
        }
        /* HT_eff moves EGT most (ht_first), or at least is among the three
         * that move it most; HC_eff is among those three */
        int above_hc = 0, above_ht = 0;
        for (int f = 0; f < ENGINE_FAULT_COUNT - 1; ++f) {
            above_ht += fabs(r[f].egt_K) > fabs(r[ENGINE_FAULT_HT_EFF - 1].egt_K);
            above_hc += fabs(r[f].egt_K) > fabs(r[ENGINE_FAULT_HC_EFF - 1].egt_K);
        }
        assert_true(above_ht <= (ht_first ? 0 : 2));
        assert_true(above_hc <= 2);
    }
}

static void reference_responses(void **state) {
    (void)state;
    check_model("reference", 1);
}

static void regional_responses(void **state) {
    (void)state;
    check_model("regional", 1);
}

/* The same physics on tables: the NPSS high-bypass turbofan example's maps.
 * HT_eff first is the thesis's GSP engine's ranking; on these maps LT_eff
 * moves EGT more at cruise (6.3 against 4.7 K), so HT_eff is held to the
 * three that move it most. */
static void npss_map_responses(void **state) {
    (void)state;
    check_model("libengine/engines/npss_hbtf.engine", 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(reference_responses),
        cmocka_unit_test(regional_responses),
        cmocka_unit_test(npss_map_responses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
