/* libengine solve tests: design point, conservation, physics trends, fault
 * signature signs, bad input, warm/cold agreement, determinism; the engine
 * models (names, API version, bad names).
 *
 * The model-independent tests run once per engine model (one cmocka group
 * each, g_eng is that model's engine). Their fuel flows are the reference
 * engine's, scaled for another model by the ratio of design fuel flows
 * (exactly 1 for the reference), so a point sits at the same fraction of
 * design power in every model. */
#include <string.h>

#include "engine.h"
#include "test_util.h"

static engine g_eng;
static const char *g_name;  /* as setup_model was given it */
static double g_wf_scale = 1.0;
static const engine_health k_healthy = {{0}};

static double wf_of(double wf_reference) { return wf_reference * g_wf_scale; }

static int setup_model(const char *name) {
    engine ref;
    if (engine_init(&ref) != ENGINE_OK) return -1;
    init_engine_named(&g_eng, name);
    g_name = name;
    g_wf_scale = g_eng.design.wf_kgps / ref.design.wf_kgps;
    return 0;
}

static int setup_reference(void **state) {
    (void)state;
    return setup_model("reference");
}

static int setup_regional(void **state) {
    (void)state;
    return setup_model("regional");
}

/* An engine file flying map tables (the NPSS high-bypass turbofan's). */
static int setup_npss_maps(void **state) {
    (void)state;
    return setup_model("libengine/engines/npss_hbtf.engine");
}

static engine_point solve_ok(const engine_conditions *c, const engine_health *h) {
    engine_point p;
    const engine_status s = engine_solve(&g_eng, c, h, &p);
    if (s != ENGINE_OK) {
        print_error("solve H=%g M=%g T=%g Wf=%g: %s\n", c->alt_m, c->mach, c->tamb_K, c->wf_kgps,
                    engine_status_str(s));
        fail();
    }
    return p;
}

static engine_health one_fault(engine_fault f, double pct) {
    engine_health h = k_healthy;
    h.severity_pct[f] = pct;
    return h;
}

/* The design specification (sea-level static ISA take-off) and its sizing. */
static void design_point_is_documented_engine(void **state) {
    (void)state;
    const engine_design *d = &g_eng.design;
    assert_rel(d->opr, d->fan_pr * d->lpc_pr * d->hpc_pr, 1e-12);
    assert_between(d->bpr, 4.0, 6.0);
    assert_between(d->opr, 25.0, 32.0);
    assert_between(d->wf_kgps, 2.0, 2.49); /* thesis: combustor max 2.49 kg/s */
    assert_between(d->t4_K, 1500.0, 1700.0);
    assert_between(d->thrust_N, 1.5e5, 2.5e5);
    assert_true(d->inertia_lp_kgm2 > 0 && d->inertia_hp_kgm2 > 0);
}

/* The regional model: a smaller, lower-bypass engine with faster spools. */
static void design_point_is_regional_engine(void **state) {
    (void)state;
    const engine_design *d = &g_eng.design;
    assert_string_equal(engine_model_name(&g_eng), "regional");
    assert_rel(d->opr, d->fan_pr * d->lpc_pr * d->hpc_pr, 1e-12);
    assert_between(d->w2_kgps, 120.0, 150.0);
    assert_between(d->bpr, 2.5, 3.0);
    assert_between(d->fan_pr, 1.7, 1.8);
    assert_between(d->lpc_pr, 1.4, 1.6);
    assert_between(d->hpc_pr, 7.0, 9.0);
    assert_between(d->t4_K, 1450.0, 1500.0);
    assert_between(d->n1_rpm, 7000.0, 8000.0);
    assert_between(d->n2_rpm, 15000.0, 19000.0);
    assert_between(d->wf_kgps, 0.6, 0.9);
    assert_between(d->thrust_N, 4.0e4, 7.0e4);
    /* a smaller engine than the reference in every size, faster in both spools */
    engine ref;
    assert_int_equal(engine_init(&ref), ENGINE_OK);
    assert_true(d->w2_kgps < 0.3 * ref.design.w2_kgps);
    assert_true(d->a_core_m2 < ref.design.a_core_m2 && d->a_bypass_m2 < ref.design.a_bypass_m2);
    assert_true(d->thrust_N < ref.design.thrust_N && d->wf_kgps < ref.design.wf_kgps);
    assert_true(d->n1_rpm > ref.design.n1_rpm && d->n2_rpm > ref.design.n2_rpm);
    /* higher specific thrust, as a lower bypass ratio gives */
    assert_true(d->thrust_N / d->w2_kgps > ref.design.thrust_N / ref.design.w2_kgps);
    assert_true(d->t3_K < d->t4_K && d->t5_K < d->t45_K && d->t45_K < d->t4_K);
    assert_true(d->inertia_lp_kgm2 > 0 && d->inertia_hp_kgm2 > 0);
}

/* Off-design at the design condition and fuel flow reproduces the design. */
static void off_design_reproduces_design(void **state) {
    (void)state;
    const engine_design *d = &g_eng.design;
    engine_reset_warm_start(&g_eng);
    const engine_conditions c = {0.0, 0.0, 288.15, d->wf_kgps};
    const engine_point p = solve_ok(&c, &k_healthy);
    assert_rel(p.sensors.n1_rpm, d->n1_rpm, 1e-9);
    assert_rel(p.sensors.n2_rpm, d->n2_rpm, 1e-9);
    assert_rel(p.sensors.t_lpt_K, d->t5_K, 1e-9);
    assert_rel(p.st[ENGINE_ST_4].tt_K, d->t4_K, 1e-9);
    assert_rel(p.bpr, d->bpr, 1e-9);
    assert_rel(p.thrust_N, d->thrust_N, 1e-8);
}

/* Mass, energy and shaft-power closure recomputed from the station data. */
static void check_conservation(const engine_point *p) {
    const engine_station *st = p->st;
    const double rel = 1e-8;
    /* mass: fan splits, combustor adds fuel */
    assert_rel(st[ENGINE_ST_2].w_kgps, st[ENGINE_ST_13].w_kgps + st[ENGINE_ST_21].w_kgps, rel);
    assert_rel(st[ENGINE_ST_4].w_kgps, st[ENGINE_ST_3].w_kgps + p->sensors.wf_kgps, rel);
    assert_rel(st[ENGINE_ST_5].w_kgps, st[ENGINE_ST_4].w_kgps, rel);
    /* matching: flow the maps pass = flow through the station */
    const double phys_lpc = p->lpc.wc_kgps * (st[ENGINE_ST_21].pt_Pa / 101325.0) /
                            sqrt(st[ENGINE_ST_21].tt_K / 288.15);
    assert_rel(phys_lpc, st[ENGINE_ST_21].w_kgps, rel);
    assert_rel(st[ENGINE_ST_24].w_kgps, st[ENGINE_ST_21].w_kgps, rel);
    const double phys_hpc = p->hpc.wc_kgps * (st[ENGINE_ST_25].pt_Pa / 101325.0) /
                            sqrt(st[ENGINE_ST_25].tt_K / 288.15);
    assert_rel(phys_hpc, st[ENGINE_ST_25].w_kgps, rel);
    const double phys_hpt = p->hpt.wc_kgps * (st[ENGINE_ST_4].pt_Pa / 101325.0) /
                            sqrt(st[ENGINE_ST_4].tt_K / 288.15);
    assert_rel(phys_hpt, st[ENGINE_ST_4].w_kgps, rel);
    const double phys_lpt = p->lpt.wc_kgps * (st[ENGINE_ST_45].pt_Pa / 101325.0) /
                            sqrt(st[ENGINE_ST_45].tt_K / 288.15);
    assert_rel(phys_lpt, st[ENGINE_ST_45].w_kgps, rel);
    /* enthalpy recomputed from the station temperatures */
    double h[ENGINE_STATION_COUNT];
    for (int i = 0; i < ENGINE_STATION_COUNT; ++i) {
        h[i] = engine_gas_h(st[i].tt_K, st[i].far);
        assert_rel(h[i] + 1e6, st[i].ht_Jpkg + 1e6, 1e-10);
    }
    /* combustor energy balance, efficiency 0.995, LHV */
    assert_rel(st[ENGINE_ST_4].w_kgps * h[ENGINE_ST_4],
               st[ENGINE_ST_3].w_kgps * h[ENGINE_ST_3] +
                   p->sensors.wf_kgps * ENGINE_FUEL_LHV * 0.995,
               rel);
    /* shafts, mechanical efficiency 0.99 */
    const double p_hpc = st[ENGINE_ST_25].w_kgps * (h[ENGINE_ST_3] - h[ENGINE_ST_25]);
    const double p_hpt = st[ENGINE_ST_4].w_kgps * (h[ENGINE_ST_4] - h[ENGINE_ST_45]);
    const double p_fan = st[ENGINE_ST_2].w_kgps * (h[ENGINE_ST_21] - h[ENGINE_ST_2]);
    const double p_lpc = st[ENGINE_ST_21].w_kgps * (h[ENGINE_ST_24] - h[ENGINE_ST_21]);
    const double p_lpt = st[ENGINE_ST_45].w_kgps * (h[ENGINE_ST_45] - h[ENGINE_ST_5]);
    assert_rel(0.99 * p_hpt, p_hpc, rel);
    assert_rel(0.99 * p_lpt, p_fan + p_lpc, rel);
    assert_rel(p->power_lpc_W, p_lpc, rel);
    assert_true(p->residual_norm <= 1e-10);
}

static void conservation_at_design(void **state) {
    (void)state;
    const engine_conditions c = {0.0, 0.0, 288.15, g_eng.design.wf_kgps};
    const engine_point p = solve_ok(&c, &k_healthy);
    check_conservation(&p);
}

static void conservation_off_design(void **state) {
    (void)state;
    engine_rng rng;
    engine_rng_seed(&rng, 7);
    for (int phase = 0; phase < ENGINE_PHASE_COUNT; ++phase) {
        for (int i = 0; i < 300; ++i) {
            engine_conditions c;
            engine_envelope_sample(&g_eng, (engine_phase)phase, &rng, &c);
            engine_health h = k_healthy;
            const int f = 1 + (int)(engine_rng_uniform(&rng) * 8.0);
            h.severity_pct[f] = 5.0 * engine_rng_uniform(&rng);
            const engine_point p = solve_ok(&c, &h);
            check_conservation(&p);
        }
    }
}

/* EGT, spool speeds and thrust rise with fuel flow; efficiencies stay < 1. */
static void trends_with_fuel_flow(void **state) {
    (void)state;
    engine_point prev;
    memset(&prev, 0, sizeof prev);
    for (double wf = 1.0; wf <= 2.3001; wf += 0.1) {
        const engine_conditions c = {500.0, 0.5, 298.15, wf_of(wf)};
        const engine_point p = solve_ok(&c, &k_healthy);
        if (wf > 1.0) {
            assert_true(p.sensors.t_lpt_K > prev.sensors.t_lpt_K);
            assert_true(p.sensors.n1_rpm > prev.sensors.n1_rpm);
            assert_true(p.sensors.n2_rpm > prev.sensors.n2_rpm);
            assert_true(p.sensors.p_hpc_Pa > prev.sensors.p_hpc_Pa);
            assert_true(p.thrust_N > prev.thrust_N);
        }
        const engine_map_point *m[] = {&p.fan, &p.hpc, &p.hpt, &p.lpt};
        for (int k = 0; k < 4; ++k) assert_between(m[k]->eff, 0.5, 0.999);
        /* temperatures rise through compressors and fall through turbines */
        assert_true(p.sensors.t_hpc_K > p.sensors.t_lpc_K);
        assert_true(p.sensors.t_hpt_K < p.st[ENGINE_ST_4].tt_K);
        assert_true(p.sensors.t_lpt_K < p.sensors.t_hpt_K);
        prev = p;
    }
}

/* EGT at a fixed fuel flow is higher on a hot day (corrected fuel flow falls,
 * but the gas is hotter at the same physical fuel flow: EGT/theta falls less). */
static void hotter_day_raises_egt(void **state) {
    (void)state;
    const engine_conditions cold = {500.0, 0.5, 290.0, wf_of(1.8)};
    const engine_conditions hot = {500.0, 0.5, 305.0, wf_of(1.8)};
    const engine_point a = solve_ok(&cold, &k_healthy), b = solve_ok(&hot, &k_healthy);
    assert_true(b.sensors.t_lpt_K > a.sensors.t_lpt_K);
    assert_true(b.sensors.t_lpc_K > a.sensors.t_lpc_K);
}

/* Signs of the main fault signatures at fixed fuel flow (take-off, 2 %), as the
 * gas-path literature gives them (e.g. Saravanamuttoo et al., Gas Turbine
 * Theory, ch. on diagnostics; Volponi's fingerprint tables): efficiency losses
 * in any component raise EGT; HP component efficiency losses slow the HP spool;
 * fan efficiency loss slows the LP spool; an HPT flow capacity loss backs up
 * the HPC (P3 up); an HPC flow capacity loss speeds up the HP spool. */
static void fault_signature_signs(void **state) {
    (void)state;
    const engine_conditions c = {500.0, 0.5, 298.15, wf_of(1.8)};
    const engine_point b = solve_ok(&c, &k_healthy);
    engine_health h;
    engine_point p;

    h = one_fault(ENGINE_FAULT_HT_EFF, 2.0);
    p = solve_ok(&c, &h);
    assert_true(p.sensors.t_lpt_K > b.sensors.t_lpt_K * 1.005);
    assert_true(p.sensors.n2_rpm < b.sensors.n2_rpm);
    assert_true(p.hpt.eff < b.hpt.eff);

    h = one_fault(ENGINE_FAULT_HC_EFF, 2.0);
    p = solve_ok(&c, &h);
    assert_true(p.sensors.t_lpt_K > b.sensors.t_lpt_K);
    assert_true(p.sensors.n2_rpm < b.sensors.n2_rpm);
    assert_true(p.sensors.p_hpc_Pa < b.sensors.p_hpc_Pa);

    h = one_fault(ENGINE_FAULT_LC_EFF, 2.0);
    p = solve_ok(&c, &h);
    assert_true(p.sensors.t_lpt_K > b.sensors.t_lpt_K);
    assert_true(p.sensors.n1_rpm < b.sensors.n1_rpm);

    h = one_fault(ENGINE_FAULT_LT_EFF, 2.0);
    p = solve_ok(&c, &h);
    assert_true(p.sensors.t_lpt_K > b.sensors.t_lpt_K);
    assert_true(p.sensors.n1_rpm < b.sensors.n1_rpm);

    h = one_fault(ENGINE_FAULT_HT_FLOW, 2.0);
    p = solve_ok(&c, &h);
    assert_true(p.sensors.p_hpc_Pa > b.sensors.p_hpc_Pa);

    h = one_fault(ENGINE_FAULT_HC_FLOW, 2.0);
    p = solve_ok(&c, &h);
    assert_true(p.sensors.n2_rpm > b.sensors.n2_rpm);

    /* larger fault, larger effect */
    h = one_fault(ENGINE_FAULT_HT_EFF, 4.0);
    engine_point p4 = solve_ok(&c, &h);
    h = one_fault(ENGINE_FAULT_HT_EFF, 2.0);
    engine_point p2 = solve_ok(&c, &h);
    assert_true(p4.sensors.t_lpt_K - b.sensors.t_lpt_K > 1.8 * (p2.sensors.t_lpt_K - b.sensors.t_lpt_K));
}

/* A flow-capacity fault changes the map flow by exactly its severity at fixed
 * map coordinates: the fault enters where the thesis puts it. */
static void fault_scales_the_right_quantity(void **state) {
    (void)state;
    const engine_conditions c = {500.0, 0.5, 298.15, wf_of(1.8)};
    const engine_point b = solve_ok(&c, &k_healthy);
    engine_health h = one_fault(ENGINE_FAULT_HC_EFF, 3.0);
    engine_point p = solve_ok(&c, &h);
    /* efficiency scaled by 0.97 relative to the map value at the new point;
     * the new point is close, so the ratio is close to 0.97 */
    assert_between(p.hpc.eff / b.hpc.eff, 0.96, 0.98);
    h = one_fault(ENGINE_FAULT_LT_EFF, 3.0);
    p = solve_ok(&c, &h);
    assert_between(p.lpt.eff / b.lpt.eff, 0.96, 0.98);
}

static void choked_core_nozzle_at_takeoff(void **state) {
    (void)state;
    const engine_conditions c = {0.0, 0.5, 298.15, wf_of(2.0)};
    const engine_point p = solve_ok(&c, &k_healthy);
    assert_true(p.core_nozzle_choked == 1.0);
    const engine_conditions low = {0.0, 0.0, 288.15, wf_of(0.6)};
    const engine_point q = solve_ok(&low, &k_healthy);
    assert_true(q.core_nozzle_choked == 0.0);
    assert_true(q.bypass_nozzle_choked == 0.0);
    /* HPT inlet corrected flow is fixed by the choked NGV: nearly constant
     * between these power settings (only the small speed effect remains) */
    assert_rel(p.hpt.wc_kgps, q.hpt.wc_kgps, 0.01);
}

static void bad_input_gives_status(void **state) {
    (void)state;
    engine_point p;
    memset(&p, 0x5a, sizeof p);
    const engine_conditions good = {500.0, 0.5, 298.15, wf_of(1.8)};
    engine_conditions c = good;
    c.alt_m = NAN;
    assert_int_equal(engine_solve(&g_eng, &c, &k_healthy, &p), ENGINE_ERR_INVALID_INPUT);
    assert_true(p.sensors.t_lpt_K == 0.0); /* output zeroed, never a number */
    c = good;
    c.wf_kgps = -1.0;
    assert_int_equal(engine_solve(&g_eng, &c, &k_healthy, &p), ENGINE_ERR_INVALID_INPUT);
    c.wf_kgps = 0.0;
    assert_int_equal(engine_solve(&g_eng, &c, &k_healthy, &p), ENGINE_ERR_INVALID_INPUT);
    c = good;
    c.mach = 3.0;
    assert_int_equal(engine_solve(&g_eng, &c, &k_healthy, &p), ENGINE_ERR_INVALID_INPUT);
    c = good;
    c.tamb_K = INFINITY;
    assert_int_equal(engine_solve(&g_eng, &c, &k_healthy, &p), ENGINE_ERR_INVALID_INPUT);
    c = good;
    c.alt_m = 25000.0;
    assert_int_equal(engine_solve(&g_eng, &c, &k_healthy, &p), ENGINE_ERR_INVALID_INPUT);
    engine_health h = one_fault(ENGINE_FAULT_HT_EFF, 50.0);
    assert_int_equal(engine_solve(&g_eng, &good, &h, &p), ENGINE_ERR_INVALID_INPUT);
    h = one_fault(ENGINE_FAULT_LC_FLOW, ENGINE_MIN_SEVERITY_PCT - 1.0); /* a gain beyond -5 % */
    assert_int_equal(engine_solve(&g_eng, &good, &h, &p), ENGINE_ERR_INVALID_INPUT);
    h = one_fault(ENGINE_FAULT_LC_FLOW, NAN);
    assert_int_equal(engine_solve(&g_eng, &good, &h, &p), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_solve(NULL, &good, &k_healthy, &p), ENGINE_ERR_NULL);
    assert_int_equal(engine_solve(&g_eng, NULL, &k_healthy, &p), ENGINE_ERR_NULL);
    assert_int_equal(engine_solve(&g_eng, &good, NULL, &p), ENGINE_ERR_NULL);
    assert_int_equal(engine_solve(&g_eng, &good, &k_healthy, NULL), ENGINE_ERR_NULL);
    engine raw;
    memset(&raw, 0, sizeof raw);
    assert_int_equal(engine_solve(&raw, &good, &k_healthy, &p), ENGINE_ERR_NOT_INITIALISED);
    /* a failed solve leaves the engine usable */
    p = solve_ok(&good, &k_healthy);
    assert_true(p.sensors.t_lpt_K > 500.0);
}

/* A point the engine cannot run at (far too little fuel for a flight
 * condition) is reported, not returned as a number. */
static void unflyable_point_is_reported(void **state) {
    (void)state;
    engine_point p;
    const engine_conditions c = {0.0, 0.5, 298.15, wf_of(0.05)};
    const engine_status s = engine_solve(&g_eng, &c, &k_healthy, &p);
    assert_true(s != ENGINE_OK);
    assert_true(p.sensors.t_lpt_K == 0.0);
}

static void warm_and_cold_agree(void **state) {
    (void)state;
    engine_rng rng;
    engine_rng_seed(&rng, 99);
    for (int i = 0; i < 50; ++i) {
        engine_conditions c;
        engine_envelope_sample(&g_eng, (engine_phase)(i % 2), &rng, &c);
        const engine_point warm = solve_ok(&c, &k_healthy);
        engine_reset_warm_start(&g_eng);
        const engine_point cold = solve_ok(&c, &k_healthy);
        assert_rel(warm.sensors.t_lpt_K, cold.sensors.t_lpt_K, 1e-9);
        assert_rel(warm.sensors.n1_rpm, cold.sensors.n1_rpm, 1e-9);
        assert_rel(warm.sensors.p_hpc_Pa, cold.sensors.p_hpc_Pa, 1e-9);
    }
}

static void ambient_as_isa_offset(void **state) {
    (void)state;
    engine_conditions c;
    assert_int_equal(engine_conditions_isa(11000.0, 0.8, -5.0, 0.6, &c), ENGINE_OK);
    assert_rel(c.tamb_K, 216.65 - 5.0, 1e-12);
    assert_true(c.alt_m == 11000.0 && c.mach == 0.8 && c.wf_kgps == 0.6);
    assert_int_equal(engine_conditions_isa(40000.0, 0.8, 0.0, 0.6, &c), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_conditions_isa(1000.0, 0.8, NAN, 0.6, &c), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_conditions_isa(1000.0, 0.8, 0.0, 0.6, NULL), ENGINE_ERR_NULL);
}

static void faults_and_status_names(void **state) {
    (void)state;
    assert_string_equal(engine_fault_name(ENGINE_FAULT_HT_EFF), "HT_eff");
    assert_int_equal(engine_fault_from_name("LT_flow"), ENGINE_FAULT_LT_FLOW);
    assert_int_equal(engine_fault_from_name("bogus"), ENGINE_FAULT_COUNT);
    assert_null(engine_fault_name(ENGINE_FAULT_COUNT));
    assert_int_equal(engine_phase_from_name("cruise"), ENGINE_PHASE_CRUISE);
    assert_int_equal(engine_phase_from_name("landing"), ENGINE_PHASE_COUNT);
    for (int s = ENGINE_OK; s <= ENGINE_ERR_NOT_INITIALISED; ++s)
        assert_true(strlen(engine_status_str((engine_status)s)) > 1);
}

/* Envelope sampling stays inside the model's own stated ranges where the
 * engine can fly them and inside the flyable band always. */
static void envelope_samples_within_limits(void **state) {
    (void)state;
    engine_rng rng;
    engine_rng_seed(&rng, 3);
    for (int phase = 0; phase < ENGINE_PHASE_COUNT; ++phase) {
        engine_envelope e;
        assert_int_equal(engine_envelope_of(&g_eng, (engine_phase)phase, &e), ENGINE_OK);
        for (int i = 0; i < 5000; ++i) {
            engine_conditions c;
            assert_int_equal(engine_envelope_sample(&g_eng, (engine_phase)phase, &rng, &c),
                             ENGINE_OK);
            assert_between(c.alt_m, e.alt_min_m, e.alt_max_m);
            assert_between(c.mach, e.mach_min, e.mach_max);
            double T, P;
            engine_isa(c.alt_m, &T, &P);
            assert_between(c.tamb_K - T, e.isa_dev_min_K - 1e-9, e.isa_dev_max_K + 1e-9);
            if (phase == ENGINE_PHASE_TAKEOFF) {
                assert_between(c.tamb_K, e.tamb_min_K, e.tamb_max_K);
                assert_between(c.wf_kgps, e.wf_min_kgps, e.wf_max_kgps);
            }
            assert_true(c.wf_kgps > 0.0);
        }
    }
    engine_conditions c;
    assert_int_equal(engine_envelope_sample(&g_eng, ENGINE_PHASE_COUNT, &rng, &c),
                     ENGINE_ERR_INVALID_INPUT);
}

/* Same seed, same bytes; different seed, different rows. */
static void sampler_is_deterministic(void **state) {
    (void)state;
    enum { N = 200 };
    static engine_sample a[N], b[N], c[N];
    engine_sampler s;
    assert_int_equal(engine_sampler_init(&s, ENGINE_PHASE_CRUISE, ENGINE_FAULT_LT_EFF, 2.0, 100, 1, 42),
                     ENGINE_OK);
    assert_int_equal(engine_sampler_fill(&g_eng, &s, a, N, NULL), ENGINE_OK);
    engine eng2;
    init_engine_named(&eng2, g_name);
    assert_int_equal(engine_sampler_init(&s, ENGINE_PHASE_CRUISE, ENGINE_FAULT_LT_EFF, 2.0, 100, 1, 42),
                     ENGINE_OK);
    assert_int_equal(engine_sampler_fill(&eng2, &s, b, N, NULL), ENGINE_OK);
    assert_memory_equal(a, b, sizeof a);
    assert_int_equal(engine_sampler_init(&s, ENGINE_PHASE_CRUISE, ENGINE_FAULT_LT_EFF, 2.0, 100, 1, 43),
                     ENGINE_OK);
    assert_int_equal(engine_sampler_fill(&eng2, &s, c, N, NULL), ENGINE_OK);
    assert_true(memcmp(a, c, sizeof a) != 0);
    /* onset: healthy rows first, then the fault */
    assert_int_equal(a[99].fault, ENGINE_FAULT_NONE);
    assert_true(a[99].severity_pct == 0.0);
    assert_int_equal(a[100].fault, ENGINE_FAULT_LT_EFF);
    assert_true(a[100].severity_pct == 2.0);
    /* noise is present and small */
    assert_true(a[0].measured.t_lpt_K != a[0].clean.t_lpt_K);
    assert_rel(a[0].measured.t_lpt_K, a[0].clean.t_lpt_K, 0.05);
    /* bad sampler settings */
    assert_int_equal(engine_sampler_init(&s, ENGINE_PHASE_TAKEOFF, ENGINE_FAULT_NONE, 2.0, 0, 1, 1),
                     ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_sampler_init(&s, ENGINE_PHASE_TAKEOFF, ENGINE_FAULT_HT_EFF, 11.0, 0, 1, 1),
                     ENGINE_ERR_INVALID_INPUT);
}

/* The generator's stream is fixed: these values were produced by this
 * implementation once and must never change (the CSV of a seed depends on it). */
static void rng_stream_is_fixed(void **state) {
    (void)state;
    engine_rng r;
    /* xoshiro256** seeded by splitmix64(1): the first outputs, computed by an
     * independent implementation of the published algorithms (Python, exact
     * 64-bit arithmetic), so a change of the stream on any platform fails */
    const uint64_t expected[3] = {0xb3f2af6d0fc710c5ULL, 0x853b559647364ceaULL,
                                  0x92f89756082a4514ULL};
    engine_rng_seed(&r, 1);
    for (int i = 0; i < 3; ++i) assert_true(engine_rng_next(&r) == expected[i]);
    engine_rng_seed(&r, 1);
    assert_true(engine_rng_next(&r) == expected[0]);
    /* moments of the normal deviates */
    engine_rng_seed(&r, 2024);
    double sum = 0, sum2 = 0, sum4 = 0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
        const double z = engine_rng_normal(&r);
        sum += z;
        sum2 += z * z;
        sum4 += z * z * z * z;
    }
    const double mean = sum / n, var = sum2 / n - mean * mean;
    assert_between(mean, -0.005, 0.005);
    assert_between(var, 0.99, 1.01);
    assert_between(sum4 / n, 2.95, 3.05); /* kurtosis of a normal */
    for (int i = 0; i < 1000; ++i) {
        const double u = engine_rng_uniform(&r);
        assert_true(u >= 0.0 && u < 1.0);
    }
}

static void signatures_match_individual_solves(void **state) {
    (void)state;
    double sig[ENGINE_FAULT_COUNT - 1][ENGINE_SENSOR_COUNT];
    assert_int_equal(engine_signatures(&g_eng, ENGINE_PHASE_TAKEOFF, 2.0, 20, 5, sig), ENGINE_OK);
    /* fuel flow is an input: no change */
    for (int f = 0; f < ENGINE_FAULT_COUNT - 1; ++f) assert_true(fabs(sig[f][0]) < 1e-9);
    /* HT_eff raises EGT (column 9) and lowers N2 (column 2) */
    assert_true(sig[ENGINE_FAULT_HT_EFF - 1][9] > 0.5);
    assert_true(sig[ENGINE_FAULT_HT_EFF - 1][2] < 0.0);
    assert_int_equal(engine_signatures(&g_eng, ENGINE_PHASE_TAKEOFF, 20.0, 20, 5, sig),
                     ENGINE_ERR_INVALID_INPUT);
}

/* Models by name: the list, the default, the API version, unknown names. */
static void engine_models_by_name(void **state) {
    (void)state;
    assert_int_equal(engine_api_version(), ENGINE_API_VERSION);
    assert_int_equal(ENGINE_API_VERSION, 5);
    assert_int_equal(engine_model_count(), 2);
    assert_string_equal(engine_model_at(0), "reference");
    assert_string_equal(engine_model_at(1), "regional");
    assert_null(engine_model_at(-1));
    assert_null(engine_model_at(engine_model_count()));

    /* engine_init is the reference model, byte for byte */
    engine a, b;
    assert_int_equal(engine_init(&a), ENGINE_OK);
    assert_int_equal(engine_init_model(&b, "reference"), ENGINE_OK);
    assert_memory_equal(&a, &b, sizeof a);
    assert_string_equal(engine_model_name(&a), "reference");
    engine_envelope ea, eb;
    for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
        assert_int_equal(engine_envelope_of(&a, (engine_phase)ph, &ea), ENGINE_OK);
        assert_int_equal(engine_envelope_get((engine_phase)ph, &eb), ENGINE_OK);
        assert_memory_equal(&ea, &eb, sizeof ea);
    }
    /* another model: another design and other envelopes */
    assert_int_equal(engine_init_model(&b, "regional"), ENGINE_OK);
    assert_string_equal(engine_model_name(&b), "regional");
    assert_true(b.design.w2_kgps != a.design.w2_kgps && b.design.bpr != a.design.bpr);
    for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
        assert_int_equal(engine_envelope_of(&a, (engine_phase)ph, &ea), ENGINE_OK);
        assert_int_equal(engine_envelope_of(&b, (engine_phase)ph, &eb), ENGINE_OK);
        assert_true(ea.alt_max_m != eb.alt_max_m && ea.wf_max_kgps != eb.wf_max_kgps);
    }
    assert_int_equal(engine_envelope_of(&b, ENGINE_PHASE_COUNT, &eb), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_envelope_of(&b, ENGINE_PHASE_CRUISE, NULL), ENGINE_ERR_NULL);
    assert_int_equal(engine_envelope_of(NULL, ENGINE_PHASE_CRUISE, &eb), ENGINE_ERR_NULL);

    /* unknown names: invalid input, and the engine is left not initialised
     * (even one that was initialised before) */
    assert_int_equal(engine_init_model(&b, "nope"), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_init_model(&b, ""), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_init_model(&b, "Reference"), ENGINE_ERR_INVALID_INPUT);
    assert_null(engine_model_name(&b));
    engine_point p;
    const engine_conditions c = {500.0, 0.5, 298.15, 1.8};
    assert_int_equal(engine_solve(&b, &c, &k_healthy, &p), ENGINE_ERR_NOT_INITIALISED);
    engine_rng rng;
    engine_rng_seed(&rng, 1);
    engine_conditions drawn;
    assert_int_equal(engine_envelope_sample(&b, ENGINE_PHASE_TAKEOFF, &rng, &drawn),
                     ENGINE_ERR_NOT_INITIALISED);
    assert_int_equal(engine_envelope_of(&b, ENGINE_PHASE_TAKEOFF, &eb), ENGINE_ERR_NOT_INITIALISED);
    engine_sampler sampler;
    engine_sample row;
    assert_int_equal(engine_sampler_init(&sampler, ENGINE_PHASE_TAKEOFF, ENGINE_FAULT_NONE, 0.0, 0,
                                         0, 1),
                     ENGINE_OK);
    assert_int_equal(engine_sampler_fill(&b, &sampler, &row, 1, NULL), ENGINE_ERR_NOT_INITIALISED);
    assert_int_equal(engine_init_model(&b, NULL), ENGINE_ERR_NULL);
    assert_int_equal(engine_init_model(NULL, "regional"), ENGINE_ERR_NULL);
    assert_null(engine_model_name(NULL));
    /* a struct with a model index out of range is not an engine */
    assert_int_equal(engine_init_model(&b, "regional"), ENGINE_OK);
    b.model = 99;
    assert_null(engine_model_name(&b));
    assert_int_equal(engine_envelope_sample(&b, ENGINE_PHASE_TAKEOFF, &rng, &drawn),
                     ENGINE_ERR_NOT_INITIALISED);
}

/* The two models' signature matrices (mean over each one's own take-off and
 * cruise envelopes) have the same sign wherever either entry is 0.15 % or
 * more: the fault patterns carry over, the magnitudes differ. Only entries
 * of a few hundredths of a percent (LC_flow off N1, LT_eff on P_lpt) differ
 * in sign (libengine/README.md, "Faults"). */
static void signature_signs_agree_across_models(void **state) {
    (void)state;
    engine ref, reg;
    assert_int_equal(engine_init(&ref), ENGINE_OK);
    assert_int_equal(engine_init_model(&reg, "regional"), ENGINE_OK);
    for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
        double a[ENGINE_FAULT_COUNT - 1][ENGINE_SENSOR_COUNT];
        double b[ENGINE_FAULT_COUNT - 1][ENGINE_SENSOR_COUNT];
        assert_int_equal(engine_signatures(&ref, (engine_phase)ph, 2.0, 20, 1, a), ENGINE_OK);
        assert_int_equal(engine_signatures(&reg, (engine_phase)ph, 2.0, 20, 1, b), ENGINE_OK);
        int compared = 0;
        for (int f = 0; f < ENGINE_FAULT_COUNT - 1; ++f)
            for (int i = 1; i < ENGINE_SENSOR_COUNT; ++i) {
                if (fmax(fabs(a[f][i]), fabs(b[f][i])) < 0.15) continue;
                ++compared;
                if ((a[f][i] > 0) != (b[f][i] > 0)) {
                    print_error("%s %s sensor %d: reference %+.3f %%, regional %+.3f %%\n",
                                engine_phase_name((engine_phase)ph),
                                engine_fault_name((engine_fault)(f + 1)), i, a[f][i], b[f][i]);
                    fail();
                }
            }
        assert_true(compared >= 50); /* most of the 80 entries */
    }
}

int main(void) {
    /* every model */
#define MODEL_TESTS                                              \
    cmocka_unit_test(off_design_reproduces_design),              \
        cmocka_unit_test(conservation_at_design),                \
        cmocka_unit_test(conservation_off_design),               \
        cmocka_unit_test(trends_with_fuel_flow),                 \
        cmocka_unit_test(hotter_day_raises_egt),                 \
        cmocka_unit_test(fault_signature_signs),                 \
        cmocka_unit_test(fault_scales_the_right_quantity),       \
        cmocka_unit_test(choked_core_nozzle_at_takeoff),         \
        cmocka_unit_test(bad_input_gives_status),                \
        cmocka_unit_test(unflyable_point_is_reported),           \
        cmocka_unit_test(warm_and_cold_agree),                   \
        cmocka_unit_test(envelope_samples_within_limits),        \
        cmocka_unit_test(sampler_is_deterministic),              \
        cmocka_unit_test(signatures_match_individual_solves)
    const struct CMUnitTest reference[] = {
        cmocka_unit_test(design_point_is_documented_engine),
        MODEL_TESTS,
        cmocka_unit_test(ambient_as_isa_offset),
        cmocka_unit_test(faults_and_status_names),
        cmocka_unit_test(rng_stream_is_fixed),
        cmocka_unit_test(engine_models_by_name),
        cmocka_unit_test(signature_signs_agree_across_models),
    };
    const struct CMUnitTest regional[] = {
        cmocka_unit_test(design_point_is_regional_engine),
        MODEL_TESTS,
    };
    const struct CMUnitTest npss_maps[] = {MODEL_TESTS};
#undef MODEL_TESTS
    int failed = cmocka_run_group_tests_name("reference", reference, setup_reference, NULL);
    failed += cmocka_run_group_tests_name("regional", regional, setup_regional, NULL);
    failed += cmocka_run_group_tests_name("npss_hbtf.engine", npss_maps, setup_npss_maps, NULL);
    return failed;
}
