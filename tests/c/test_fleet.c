/* The fleet (engine.h, "a fleet over its life"; libengine/README.md,
 * "Fleet"): the health range that lets scatter be a gain, determinism and
 * order independence, the checks of every setting, faults from their onset
 * on, sensor faults sized in noise sigmas, deterioration with washes, and
 * the statistics of scatter and faults over many engines. */
#include <string.h>

#include "engine.h"
#include "test_util.h"

static engine g_eng;

static int setup(void **state) {
    (void)state;
    return engine_init(&g_eng) == ENGINE_OK ? 0 : -1;
}

/* A short life for the tests that solve rows. */
static engine_fleet_config small_fleet(long long flights) {
    engine_fleet_config c;
    engine_fleet_config_default(&c);
    c.seed = 11;
    c.flights = flights;
    c.first_onset = 1;
    return c;
}

static engine_fleet_life draw(const engine_fleet_config *c, long long e) {
    engine_fleet_life l;
    assert_int_equal(engine_fleet_engine_draw(c, e, &l), ENGINE_OK);
    return l;
}

static engine_fleet_sample row_of(engine *eng, const engine_fleet_config *c,
                                  const engine_fleet_life *l, long long f, int phase) {
    engine_fleet_sample r;
    memset(&r, 0x5a, sizeof r);
    const engine_status s = engine_fleet_row(eng, c, l, f, (engine_phase)phase, &r);
    if (s != ENGINE_OK) print_error("engine %lld flight %lld: %s\n", l->index, f, engine_status_str(s));
    assert_int_equal(s, ENGINE_OK);
    return r;
}

/* The health of a row without its fault: scatter + deterioration. */
static engine_health aged(const engine_fleet_sample *r) {
    engine_health h;
    memset(&h, 0, sizeof h);
    for (int f = 1; f < ENGINE_FAULT_COUNT; ++f)
        h.severity_pct[f] = r->scatter_pct[f] + r->deterioration_pct[f];
    return h;
}

/* ---- the health range --------------------------------------------------- */

/* A health value may be a gain down to ENGINE_MIN_SEVERITY_PCT (-5 %) and a
 * loss up to 10 %; beyond either, invalid input. A fault's severity is still
 * a loss: the sampler and the signatures refuse a negative one. */
static void health_below_min_or_above_max_is_refused(void **state) {
    (void)state;
    assert_true(ENGINE_MIN_SEVERITY_PCT == -5.0 && ENGINE_MAX_SEVERITY_PCT == 10.0);
    const engine_conditions c = {500.0, 0.5, 298.15, 1.8};
    engine_point p, base;
    engine_health h;
    memset(&h, 0, sizeof h);
    assert_int_equal(engine_solve(&g_eng, &c, &h, &base), ENGINE_OK);
    for (int f = 1; f < ENGINE_FAULT_COUNT; ++f) {
        memset(&h, 0, sizeof h);
        h.severity_pct[f] = ENGINE_MIN_SEVERITY_PCT;
        assert_int_equal(engine_solve(&g_eng, &c, &h, &p), ENGINE_OK);
        h.severity_pct[f] = ENGINE_MIN_SEVERITY_PCT - 1e-9;
        memset(&p, 0x5a, sizeof p);
        assert_int_equal(engine_solve(&g_eng, &c, &h, &p), ENGINE_ERR_INVALID_INPUT);
        assert_true(p.sensors.t_lpt_K == 0.0);
        h.severity_pct[f] = ENGINE_MAX_SEVERITY_PCT + 1e-9;
        assert_int_equal(engine_solve(&g_eng, &c, &h, &p), ENGINE_ERR_INVALID_INPUT);
    }
    /* a gain is the other side of a loss: a better HPT runs cooler */
    memset(&h, 0, sizeof h);
    h.severity_pct[ENGINE_FAULT_HT_EFF] = -2.0;
    assert_int_equal(engine_solve(&g_eng, &c, &h, &p), ENGINE_OK);
    assert_true(p.sensors.t_lpt_K < base.sensors.t_lpt_K - 1.0);
    assert_true(p.sensors.n2_rpm > base.sensors.n2_rpm);
    /* a fault severity stays a loss */
    engine_sampler s;
    assert_int_equal(engine_sampler_init(&s, ENGINE_PHASE_TAKEOFF, ENGINE_FAULT_HT_EFF, -1.0, 0, 0, 1),
                     ENGINE_ERR_INVALID_INPUT);
    double sig[ENGINE_FAULT_COUNT - 1][ENGINE_SENSOR_COUNT];
    assert_int_equal(engine_signatures(&g_eng, ENGINE_PHASE_TAKEOFF, -1.0, 5, 1, sig),
                     ENGINE_ERR_INVALID_INPUT);
}

/* ---- determinism --------------------------------------------------------- */

/* Engine 7 alone is engine 7 inside [0, 10), byte for byte, on another
 * engine instance with another history; its rows asked in reverse order are
 * the same rows; another seed is another fleet. */
static void rows_depend_on_seed_engine_flight_and_phase_alone(void **state) {
    (void)state;
    enum { ENGINES = 10, FLIGHTS = 6, PER = FLIGHTS * ENGINE_PHASE_COUNT };
    engine_fleet_config c = small_fleet(FLIGHTS);
    c.fault_share = 1.0;
    c.wash_every = 2;
    static engine_fleet_sample all[ENGINES * PER], one[PER];
    long long done = 0;
    assert_int_equal(engine_fleet_fill(&g_eng, &c, 0, ENGINES, all, &done), ENGINE_OK);
    assert_int_equal(done, ENGINES * PER);
    engine other;
    assert_int_equal(engine_init(&other), ENGINE_OK);
    engine_point p;
    const engine_conditions somewhere = {11000.0, 0.8, 220.0, 0.6};
    const engine_health healthy = {{0}};
    assert_int_equal(engine_solve(&other, &somewhere, &healthy, &p), ENGINE_OK);
    assert_int_equal(engine_fleet_fill(&other, &c, 7, 1, one, &done), ENGINE_OK);
    assert_int_equal(done, PER);
    assert_memory_equal(one, &all[7 * PER], sizeof one);
    /* engine-major, then flight, take-off before cruise */
    for (int i = 0; i < ENGINES * PER; ++i) {
        assert_int_equal(all[i].engine, i / PER);
        assert_int_equal(all[i].flight, (i % PER) / ENGINE_PHASE_COUNT);
        assert_int_equal(all[i].phase, i % ENGINE_PHASE_COUNT);
    }
    /* each row its own flight: no two rows share an operating point, and
     * each lies in its phase's envelope */
    for (int i = 0; i < ENGINES * PER; ++i) {
        engine_envelope env;
        assert_int_equal(engine_envelope_of(&g_eng, (engine_phase)all[i].phase, &env), ENGINE_OK);
        assert_between(all[i].cond.alt_m, env.alt_min_m, env.alt_max_m);
        assert_between(all[i].cond.mach, env.mach_min, env.mach_max);
        for (int j = 0; j < i; ++j) assert_true(all[i].cond.alt_m != all[j].cond.alt_m);
    }
    /* any order of rows: engine 3 backwards, cruise first */
    const engine_fleet_life l3 = draw(&c, 3);
    for (int f = FLIGHTS - 1; f >= 0; --f)
        for (int ph = ENGINE_PHASE_COUNT - 1; ph >= 0; --ph) {
            const engine_fleet_sample r = row_of(&other, &c, &l3, f, ph);
            assert_memory_equal(&r, &all[3 * PER + f * ENGINE_PHASE_COUNT + ph], sizeof r);
        }
    /* a life is drawn the same each time; the engines differ */
    const engine_fleet_life a = draw(&c, 7), b = draw(&c, 7), d = draw(&c, 8);
    assert_memory_equal(&a, &b, sizeof a);
    assert_true(memcmp(a.scatter_pct, d.scatter_pct, sizeof a.scatter_pct) != 0);
    /* without the start table a solve starts from the last point (the warm
     * start): a row still depends on nothing before it */
    engine warm, warm2;
    assert_int_equal(engine_init(&warm), ENGINE_OK);
    warm.options.start_table = 0;
    warm2 = warm;
    static engine_fleet_sample w_all[ENGINES * PER];
    assert_int_equal(engine_fleet_fill(&warm, &c, 0, ENGINES, w_all, &done), ENGINE_OK);
    assert_int_equal(engine_solve(&warm2, &somewhere, &healthy, &p), ENGINE_OK);
    assert_int_equal(engine_fleet_fill(&warm2, &c, 7, 1, one, &done), ENGINE_OK);
    assert_memory_equal(one, &w_all[7 * PER], sizeof one);
    /* another seed, another fleet */
    engine_fleet_config c2 = c;
    c2.seed = 12;
    assert_int_equal(engine_fleet_fill(&other, &c2, 7, 1, one, &done), ENGINE_OK);
    assert_true(one[0].cond.alt_m != all[7 * PER].cond.alt_m);
    assert_true(one[0].scatter_pct[1] != all[7 * PER].scatter_pct[1]);
    /* noise on or off: the same flights and the same engine */
    engine_fleet_config quiet = c;
    quiet.noise = 0;
    for (int f = 0; f < FLIGHTS; ++f) {
        const engine_fleet_sample q = row_of(&other, &quiet, &l3, f, 1);
        const engine_fleet_sample *n = &all[3 * PER + f * ENGINE_PHASE_COUNT + 1];
        assert_memory_equal(&q.cond, &n->cond, sizeof q.cond);
        assert_memory_equal(&q.clean, &n->clean, sizeof q.clean);
        assert_true(n->measured.n1_rpm != n->clean.n1_rpm);  /* noisy: every reading */
        assert_true(q.measured.n2_rpm == q.clean.n2_rpm || q.sensor == 2);
    }
}

/* ---- settings ------------------------------------------------------------ */

typedef struct bad_setting {
    const char *field; /* the err's first word */
    void (*set)(engine_fleet_config *);
} bad_setting;

#define BAD(name, field, stmt)                                  \
    static void name(engine_fleet_config *c) { stmt; }
BAD(b_flights0, "flights", c->flights = 0)
BAD(b_flights_big, "flights", c->flights = 10000001)
BAD(b_noise, "noise", c->noise = 2)
BAD(b_sd, "scatter_sd_pct", c->scatter_sd_pct = -0.1)
BAD(b_sd_nan, "scatter_sd_pct", c->scatter_sd_pct = NAN)
BAD(b_clip, "scatter_clip_sd", c->scatter_clip_sd = 0.1)
BAD(b_scatter_scale, "scatter_scale", c->scatter_scale = -1)
BAD(b_scatter_too_wide, "scatter_scale", c->scatter_scale = 7)
BAD(b_rate, "deterioration_pct_per_1000[HT_eff]", c->deterioration_pct_per_1000[ENGINE_FAULT_HT_EFF] = -0.1)
BAD(b_rate_inf, "deterioration_pct_per_1000[LC_eff]", c->deterioration_pct_per_1000[ENGINE_FAULT_LC_EFF] = INFINITY)
BAD(b_spread, "deterioration_spread", c->deterioration_spread = 1.5)
BAD(b_det_scale, "deterioration_scale", c->deterioration_scale = -1)
BAD(b_det_worst, "deterioration_scale", c->deterioration_scale = 3)
BAD(b_det_flights, "deterioration_scale", c->flights = 9000)
BAD(b_fouling, "fouling_share", c->fouling_share = -0.5)
BAD(b_wash, "wash_every", c->wash_every = -1)
BAD(b_wash_big, "wash_every", c->wash_every = 3001)
BAD(b_recovery, "wash_recovery", c->wash_recovery = 1.01)
BAD(b_fault_share, "fault_share", c->fault_share = 2)
BAD(b_sensor_share, "sensor_fault_share", c->sensor_fault_share = NAN)
BAD(b_onset, "first_onset", c->first_onset = 3000)
BAD(b_onset_neg, "first_onset", c->first_onset = -1)
BAD(b_sev_min, "severity_min_pct", c->severity_min_pct = 0)
BAD(b_sev_max, "severity_max_pct", c->severity_max_pct = 0.5)
BAD(b_sev_max_big, "severity_max_pct", c->severity_max_pct = 11)
BAD(b_sig_min, "sensor_sigmas_min", c->sensor_sigmas_min = -3)
BAD(b_sig_max, "sensor_sigmas_max", c->sensor_sigmas_max = 2)
BAD(b_drift_share, "drift_share", c->drift_share = -0.01)
BAD(b_drift_flights, "drift_flights", c->drift_flights = 0)
#undef BAD

static void every_setting_is_checked(void **state) {
    (void)state;
    static const bad_setting bad[] = {
        {"flights", b_flights0}, {"flights", b_flights_big}, {"noise", b_noise},
        {"scatter_sd_pct", b_sd}, {"scatter_sd_pct", b_sd_nan}, {"scatter_clip_sd", b_clip},
        {"scatter_scale", b_scatter_scale}, {"scatter_scale", b_scatter_too_wide},
        {"deterioration_pct_per_1000[HT_eff]", b_rate},
        {"deterioration_pct_per_1000[LC_eff]", b_rate_inf},
        {"deterioration_spread", b_spread}, {"deterioration_scale", b_det_scale},
        {"deterioration_scale", b_det_worst}, {"deterioration_scale", b_det_flights},
        {"fouling_share", b_fouling}, {"wash_every", b_wash}, {"wash_every", b_wash_big},
        {"wash_recovery", b_recovery}, {"fault_share", b_fault_share},
        {"sensor_fault_share", b_sensor_share}, {"first_onset", b_onset},
        {"first_onset", b_onset_neg}, {"severity_min_pct", b_sev_min},
        {"severity_max_pct", b_sev_max}, {"severity_max_pct", b_sev_max_big},
        {"sensor_sigmas_min", b_sig_min}, {"sensor_sigmas_max", b_sig_max},
        {"drift_share", b_drift_share}, {"drift_flights", b_drift_flights},
    };
    engine_fleet_config good;
    engine_fleet_config_default(&good);
    char err[320];
    assert_int_equal(engine_fleet_config_check(&good, err, sizeof err), ENGINE_OK);
    assert_string_equal(err, "");
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        engine_fleet_config c = good;
        bad[i].set(&c);
        assert_int_equal(engine_fleet_config_check(&c, err, sizeof err), ENGINE_ERR_INVALID_INPUT);
        const size_t n = strlen(bad[i].field);
        if (strncmp(err, bad[i].field, n) != 0 || err[n] != ':') {
            print_error("setting %zu: '%s' does not name %s\n", i, err, bad[i].field);
            fail();
        }
        assert_null(strchr(err, '\n'));
        /* and every entry point refuses it */
        engine_fleet_life l;
        memset(&l, 0x5a, sizeof l);
        assert_int_equal(engine_fleet_engine_draw(&c, 0, &l), ENGINE_ERR_INVALID_INPUT);
        assert_true(l.index == 0 && l.scatter_pct[1] == 0.0);  /* zeroed */
        const engine_fleet_life ok = draw(&good, 0);
        engine_fleet_sample r;
        assert_int_equal(engine_fleet_row(&g_eng, &c, &ok, 0, ENGINE_PHASE_TAKEOFF, &r),
                         ENGINE_ERR_INVALID_INPUT);
        assert_int_equal(engine_fleet_fill(&g_eng, &c, 0, 1, &r, NULL), ENGINE_ERR_INVALID_INPUT);
    }
    /* the worst case is asked of the faults there can be: sensor faults only
     * leave room for more deterioration */
    engine_fleet_config c = good;
    c.deterioration_scale = 1.7;
    assert_int_equal(engine_fleet_config_check(&c, NULL, 0), ENGINE_ERR_INVALID_INPUT);
    c.sensor_fault_share = 1.0;
    assert_int_equal(engine_fleet_config_check(&c, NULL, 0), ENGINE_OK);
    /* no fault at all: the onset is not asked */
    c = good;
    c.fault_share = 0.0;
    c.first_onset = c.flights + 5;
    assert_int_equal(engine_fleet_config_check(&c, err, sizeof err), ENGINE_OK);
    /* a short err buffer is cut, not overrun */
    c = good;
    c.flights = 0;
    char tiny[8];
    memset(tiny, 'x', sizeof tiny);
    assert_int_equal(engine_fleet_config_check(&c, tiny, 5), ENGINE_ERR_INVALID_INPUT);
    assert_string_equal(tiny, "flig");
    assert_true(tiny[5] == 'x');
    /* bad arguments */
    engine_fleet_life l = draw(&good, 0);
    engine_fleet_sample r;
    double det[ENGINE_FAULT_COUNT];
    assert_int_equal(engine_fleet_config_check(NULL, err, sizeof err), ENGINE_ERR_NULL);
    assert_int_equal(engine_fleet_engine_draw(NULL, 0, &l), ENGINE_ERR_NULL);
    assert_int_equal(engine_fleet_engine_draw(&good, 0, NULL), ENGINE_ERR_NULL);
    assert_int_equal(engine_fleet_engine_draw(&good, -1, &l), ENGINE_ERR_INVALID_INPUT);
    l = draw(&good, 0);
    assert_int_equal(engine_fleet_row(NULL, &good, &l, 0, ENGINE_PHASE_TAKEOFF, &r), ENGINE_ERR_NULL);
    assert_int_equal(engine_fleet_row(&g_eng, NULL, &l, 0, ENGINE_PHASE_TAKEOFF, &r), ENGINE_ERR_NULL);
    assert_int_equal(engine_fleet_row(&g_eng, &good, NULL, 0, ENGINE_PHASE_TAKEOFF, &r), ENGINE_ERR_NULL);
    assert_int_equal(engine_fleet_row(&g_eng, &good, &l, 0, ENGINE_PHASE_TAKEOFF, NULL), ENGINE_ERR_NULL);
    assert_int_equal(engine_fleet_row(&g_eng, &good, &l, -1, ENGINE_PHASE_TAKEOFF, &r),
                     ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_fleet_row(&g_eng, &good, &l, good.flights, ENGINE_PHASE_TAKEOFF, &r),
                     ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_fleet_row(&g_eng, &good, &l, 0, ENGINE_PHASE_COUNT, &r),
                     ENGINE_ERR_INVALID_INPUT);
    assert_true(r.engine == 0 && r.cond.alt_m == 0.0);  /* zeroed */
    engine_fleet_life broken = l;
    broken.fault_kind = ENGINE_FLEET_FAULT_KIND_COUNT;
    assert_int_equal(engine_fleet_row(&g_eng, &good, &broken, 0, ENGINE_PHASE_TAKEOFF, &r),
                     ENGINE_ERR_INVALID_INPUT);
    engine_fleet_config cf = good;
    cf.fault_share = 1.0;
    cf.sensor_fault_share = 0.0;
    broken = draw(&cf, 0);
    broken.fault = ENGINE_FAULT_COUNT; /* an index past the health vector */
    assert_int_equal(engine_fleet_row(&g_eng, &good, &broken, 0, ENGINE_PHASE_TAKEOFF, &r),
                     ENGINE_ERR_INVALID_INPUT);
    cf.sensor_fault_share = 1.0;
    broken = draw(&cf, 0);
    broken.sensor = ENGINE_SENSOR_COUNT;
    assert_int_equal(engine_fleet_row(&g_eng, &good, &broken, 0, ENGINE_PHASE_TAKEOFF, &r),
                     ENGINE_ERR_INVALID_INPUT);
    broken = draw(&cf, 0);
    broken.scatter_pct[3] = NAN;
    assert_int_equal(engine_fleet_deterioration(&good, &broken, 0, det), ENGINE_ERR_INVALID_INPUT);
    engine raw;
    memset(&raw, 0, sizeof raw);
    assert_int_equal(engine_fleet_row(&raw, &good, &l, 0, ENGINE_PHASE_TAKEOFF, &r),
                     ENGINE_ERR_NOT_INITIALISED);
    assert_int_equal(engine_fleet_fill(&g_eng, &good, -1, 1, &r, NULL), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_fleet_fill(&g_eng, &good, 0, -1, &r, NULL), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_fleet_fill(&g_eng, &good, 0, 1, NULL, NULL), ENGINE_ERR_NULL);
    assert_int_equal(engine_fleet_fill(&g_eng, &good, 0, 0, NULL, NULL), ENGINE_OK);
    assert_int_equal(engine_fleet_deterioration(&good, &l, good.flights, det), ENGINE_ERR_INVALID_INPUT);
    assert_int_equal(engine_fleet_deterioration(&good, &l, 0, NULL), ENGINE_ERR_NULL);
    /* the labels */
    assert_string_equal(engine_fleet_fault_kind_name(ENGINE_FLEET_NO_FAULT), "none");
    assert_string_equal(engine_fleet_fault_kind_name(ENGINE_FLEET_COMPONENT), "component");
    assert_string_equal(engine_fleet_fault_kind_name(ENGINE_FLEET_SENSOR_BIAS), "bias");
    assert_string_equal(engine_fleet_fault_kind_name(ENGINE_FLEET_SENSOR_DRIFT), "drift");
    assert_null(engine_fleet_fault_kind_name(ENGINE_FLEET_FAULT_KIND_COUNT));
    assert_string_equal(engine_sensor_name(0), "Wf_kgps");
    assert_string_equal(engine_sensor_name(ENGINE_SENSOR_COUNT - 1), "P_lpt_Pa");
    assert_null(engine_sensor_name(ENGINE_SENSOR_COUNT));
    assert_null(engine_sensor_name(-1));
    assert_null(engine_fleet_fault_label(NULL));
}

/* ---- faults -------------------------------------------------------------- */

/* The first engine of each fault kind among engines 0.. of c. */
static int find_kind(const engine_fleet_config *c, int kind, engine_fleet_life *out) {
    for (long long e = 0; e < 400; ++e) {
        *out = draw(c, e);
        if (out->fault_kind == kind) return 1;
    }
    return 0;
}

/* A fault is in the rows from its onset flight on, never before: in the
 * labels and in the readings (a component fault in the health the row is
 * solved with, a sensor fault on its reading). */
static void faults_appear_exactly_from_onset(void **state) {
    (void)state;
    engine_fleet_config c = small_fleet(20);
    c.first_onset = 4;
    c.fault_share = 0.8;
    c.noise = 0;
    for (int kind = 0; kind < ENGINE_FLEET_FAULT_KIND_COUNT; ++kind) {
        engine_fleet_life l;
        assert_true(find_kind(&c, kind, &l));
        const long long onset = l.onset_flight;
        if (kind == ENGINE_FLEET_NO_FAULT) {
            assert_int_equal(onset, -1);
            assert_true(l.sensor == -1 && l.fault == ENGINE_FAULT_NONE);
        } else {
            assert_between(onset, c.first_onset, c.flights - 1);
        }
        for (long long f = 0; f < c.flights; ++f)
            for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
                const engine_fleet_sample r = row_of(&g_eng, &c, &l, f, ph);
                assert_int_equal(r.onset_flight, onset);
                const int faulty = kind != ENGINE_FLEET_NO_FAULT && f >= onset;
                assert_int_equal(r.fault_kind, faulty ? kind : ENGINE_FLEET_NO_FAULT);
                /* the engine solved at this row's conditions with its aged
                 * health (from a reset start, as the row is): the same bits
                 * unless a component fault is present */
                engine_health h = aged(&r);
                engine_point p;
                engine_reset_warm_start(&g_eng);
                assert_int_equal(engine_solve(&g_eng, &r.cond, &h, &p), ENGINE_OK);
                const int same = memcmp(&p.sensors, &r.clean, sizeof p.sensors) == 0;
                if (!faulty) {
                    assert_string_equal(engine_fleet_fault_label(&r), "none");
                    assert_true(r.severity_pct == 0.0 && r.sensor_sigmas == 0.0);
                    assert_int_equal(r.sensor, -1);
                    assert_true(same);
                    assert_memory_equal(&r.measured, &r.clean, sizeof r.clean);
                } else if (kind == ENGINE_FLEET_COMPONENT) {
                    assert_string_equal(engine_fleet_fault_label(&r),
                                        engine_fault_name((engine_fault)l.fault));
                    assert_true(r.severity_pct == l.severity_pct);
                    assert_between(r.severity_pct, c.severity_min_pct, c.severity_max_pct);
                    assert_false(same);
                    h.severity_pct[l.fault] += l.severity_pct;
                    engine_reset_warm_start(&g_eng);
                    assert_int_equal(engine_solve(&g_eng, &r.cond, &h, &p), ENGINE_OK);
                    assert_memory_equal(&p.sensors, &r.clean, sizeof p.sensors);
                } else {
                    assert_string_equal(engine_fleet_fault_label(&r), engine_sensor_name(l.sensor));
                    assert_int_equal(r.sensor, l.sensor);
                    assert_true(r.severity_pct == 0.0 && r.sensor_sigmas != 0.0);
                    assert_true(same); /* a sensor fault leaves the engine as it is */
                }
            }
    }
}

/* measured = reading (1 + size sigma) on the faulty sensor alone: from
 * noise-free rows, measured / clean - 1 is size * sigma; a bias has its
 * whole size from its onset, a drift grows by size / D a flight from its
 * onset (size / D there) and holds its size from D - 1 flights after it. */
static void sensor_fault_sizes_in_sigmas(void **state) {
    (void)state;
    engine_fleet_config c = small_fleet(24);
    c.first_onset = 2;
    c.fault_share = 1.0;
    c.sensor_fault_share = 1.0;
    c.drift_flights = 5;
    c.noise = 0;
    engine_noise noise;
    engine_noise_default(&noise);
    const double *sigma = &noise.wf;
    for (int kind = ENGINE_FLEET_SENSOR_BIAS; kind <= ENGINE_FLEET_SENSOR_DRIFT; ++kind) {
        engine_fleet_life l;
        assert_true(find_kind(&c, kind, &l));
        assert_between(fabs(l.sensor_sigmas), c.sensor_sigmas_min, c.sensor_sigmas_max);
        assert_between(l.sensor, 1, ENGINE_SENSOR_COUNT - 1);
        for (long long f = 0; f < c.flights; ++f) {
            const engine_fleet_sample r = row_of(&g_eng, &c, &l, f, (int)(f % 2));
            double want = 0.0;
            if (f >= l.onset_flight) {
                const double grown = kind == ENGINE_FLEET_SENSOR_BIAS
                                         ? 1.0
                                         : fmin(1.0, (double)(f - l.onset_flight + 1) / 5.0);
                want = l.sensor_sigmas * grown;
            }
            assert_true(fabs(r.sensor_sigmas - want) < 1e-12);
            const double *m = &r.measured.wf_kgps, *cl = &r.clean.wf_kgps;
            for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) {
                if (i == l.sensor && want != 0.0) {
                    if (fabs((m[i] / cl[i] - 1.0) - want * sigma[i]) > 1e-12) {
                        print_error("flight %lld sensor %d: %.15g, want %.15g\n", f, i,
                                    m[i] / cl[i] - 1.0, want * sigma[i]);
                        fail();
                    }
                } else {
                    assert_true(m[i] == cl[i]);
                }
            }
        }
    }
    /* with noise, the fault acts on the noisy reading: the other sensors
     * carry their noise alone, the faulty one its noise and its size */
    c.noise = 1;
    engine_fleet_life l;
    assert_true(find_kind(&c, ENGINE_FLEET_SENSOR_BIAS, &l));
    double sum = 0.0;
    int n = 0;
    for (long long f = l.onset_flight; f < c.flights; ++f)
        for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
            const engine_fleet_sample r = row_of(&g_eng, &c, &l, f, ph);
            const double *m = &r.measured.wf_kgps, *cl = &r.clean.wf_kgps;
            sum += (m[l.sensor] / cl[l.sensor] - 1.0) / sigma[l.sensor];
            ++n;
        }
    /* the mean in sigmas: the size, within 4 standard errors of the noise */
    assert_between(sum / n, l.sensor_sigmas - 4.0 / sqrt(n), l.sensor_sigmas + 4.0 / sqrt(n));
}

/* ---- deterioration and washes -------------------------------------------- */

static int compressor(int f) { return f >= ENGINE_FAULT_LC_EFF && f <= ENGINE_FAULT_HC_FLOW; }

/* Deterioration grows flight by flight between washes; a wash takes part of
 * the compressors' loss back (not all, not the turbines'); rows carry it and
 * mark the flight after each wash. Without washes it is linear in flights,
 * of order 0.1-1 % per parameter at 1000 flights, the HPT's efficiency the
 * fastest. */
static void deterioration_grows_between_washes_and_partly_recovers(void **state) {
    (void)state;
    engine_fleet_config c;
    engine_fleet_config_default(&c);
    c.seed = 5;
    c.wash_every = 500;
    for (long long e = 0; e < 20; ++e) {
        const engine_fleet_life l = draw(&c, e);
        double prev[ENGINE_FAULT_COUNT], d[ENGINE_FAULT_COUNT];
        assert_int_equal(engine_fleet_deterioration(&c, &l, 0, prev), ENGINE_OK);
        for (int p = 0; p < ENGINE_FAULT_COUNT; ++p) assert_true(prev[p] == 0.0);
        int washes = 0;
        for (long long f = 1; f < c.flights; ++f) {
            assert_int_equal(engine_fleet_deterioration(&c, &l, f, d), ENGINE_OK);
            const int wash = f % c.wash_every == 0;
            washes += wash;
            for (int p = 1; p < ENGINE_FAULT_COUNT; ++p) {
                if (wash && compressor(p)) {
                    /* partly recovered: less than before, more than the erosion */
                    assert_true(d[p] < prev[p]);
                    assert_true(d[p] > l.erosion_pct_per_flight[p] * (double)f * (1.0 + 1e-12));
                } else {
                    assert_true(d[p] > prev[p]);
                }
            }
            memcpy(prev, d, sizeof d);
        }
        assert_int_equal(washes, 5);
    }
    /* the rows carry it, and the wash flag */
    engine_fleet_config s = small_fleet(9);
    s.wash_every = 4;
    s.fault_share = 0.0;
    const engine_fleet_life l = draw(&s, 2);
    for (long long f = 0; f < s.flights; ++f) {
        const engine_fleet_sample r = row_of(&g_eng, &s, &l, f, (int)(f % 2));
        double d[ENGINE_FAULT_COUNT];
        assert_int_equal(engine_fleet_deterioration(&s, &l, f, d), ENGINE_OK);
        assert_memory_equal(r.deterioration_pct, d, sizeof d);
        assert_memory_equal(r.scatter_pct, l.scatter_pct, sizeof d);
        assert_int_equal(r.wash, f == 4 || f == 8);
    }
    /* no washes: linear; the size at 1000 flights over 200 engines */
    c.wash_every = 0;
    double mean[ENGINE_FAULT_COUNT] = {0};
    for (long long e = 0; e < 200; ++e) {
        const engine_fleet_life k = draw(&c, e);
        double d500[ENGINE_FAULT_COUNT], d1000[ENGINE_FAULT_COUNT];
        assert_int_equal(engine_fleet_deterioration(&c, &k, 500, d500), ENGINE_OK);
        assert_int_equal(engine_fleet_deterioration(&c, &k, 1000, d1000), ENGINE_OK);
        for (int p = 1; p < ENGINE_FAULT_COUNT; ++p) {
            assert_rel(d1000[p], 2.0 * d500[p], 1e-12);
            /* each engine's rate within the spread of the mean */
            assert_between(d1000[p], 0.5 * c.deterioration_pct_per_1000[p] - 1e-12,
                           1.5 * c.deterioration_pct_per_1000[p] + 1e-12);
            mean[p] += d1000[p] / 200.0;
        }
    }
    for (int p = 1; p < ENGINE_FAULT_COUNT; ++p) {
        assert_between(mean[p], 0.1 * 0.9, 1.0);
        assert_rel(mean[p], c.deterioration_pct_per_1000[p], 0.1);
        if (p != ENGINE_FAULT_HT_EFF) assert_true(mean[ENGINE_FAULT_HT_EFF] > mean[p]);
    }
    /* no deterioration at scale 0 */
    c.deterioration_scale = 0.0;
    const engine_fleet_life z = draw(&c, 1);
    double d[ENGINE_FAULT_COUNT];
    assert_int_equal(engine_fleet_deterioration(&c, &z, 2999, d), ENGINE_OK);
    for (int p = 0; p < ENGINE_FAULT_COUNT; ++p) assert_true(d[p] == 0.0);
}

/* ---- the fleet's statistics ---------------------------------------------- */

/* Over 4000 engines: each parameter's scatter has mean 0 and the sd of a
 * normal of 0.25 % truncated at 3 sd (0.9866 x 0.25 %), within its
 * sampling error, and never beyond the clip; half the engines carry a
 * fault, a third of those on a sensor (never Wf), half of those drifting;
 * onsets uniform over [first_onset, flights); every component and every
 * measured sensor is hit. */
static void scatter_and_fault_shares_over_many_engines(void **state) {
    (void)state;
    enum { N = 4000 };
    engine_fleet_config c;
    engine_fleet_config_default(&c);
    c.seed = 2024;
    double sum[ENGINE_FAULT_COUNT] = {0}, sum2[ENGINE_FAULT_COUNT] = {0};
    int faults = 0, sensor = 0, drift = 0, component_hits[ENGINE_FAULT_COUNT] = {0};
    int sensor_hits[ENGINE_SENSOR_COUNT] = {0}, negative = 0;
    double onset_sum = 0.0;
    for (long long e = 0; e < N; ++e) {
        const engine_fleet_life l = draw(&c, e);
        assert_int_equal(l.index, e);
        for (int p = 1; p < ENGINE_FAULT_COUNT; ++p) {
            assert_true(fabs(l.scatter_pct[p]) <= 0.75 + 1e-12);
            sum[p] += l.scatter_pct[p];
            sum2[p] += l.scatter_pct[p] * l.scatter_pct[p];
        }
        if (l.fault_kind == ENGINE_FLEET_NO_FAULT) continue;
        ++faults;
        assert_between(l.onset_flight, c.first_onset, c.flights - 1);
        onset_sum += (double)l.onset_flight;
        if (l.fault_kind == ENGINE_FLEET_COMPONENT) {
            assert_between(l.fault, 1, ENGINE_FAULT_COUNT - 1);
            assert_between(l.severity_pct, 1.0, 5.0);
            assert_int_equal(l.sensor, -1);
            component_hits[l.fault]++;
        } else {
            ++sensor;
            drift += l.fault_kind == ENGINE_FLEET_SENSOR_DRIFT;
            assert_between(l.sensor, 1, ENGINE_SENSOR_COUNT - 1);
            assert_between(fabs(l.sensor_sigmas), 3.0, 5.0);
            negative += l.sensor_sigmas < 0.0;
            assert_true(l.fault == ENGINE_FAULT_NONE && l.severity_pct == 0.0);
            sensor_hits[l.sensor]++;
        }
    }
    const double sd_truncated = 0.25 * 0.98657;
    for (int p = 1; p < ENGINE_FAULT_COUNT; ++p) {
        const double mean = sum[p] / N, sd = sqrt(sum2[p] / N - mean * mean);
        assert_between(mean, -5.0 * sd_truncated / sqrt(N), 5.0 * sd_truncated / sqrt(N));
        assert_rel(sd, sd_truncated, 5.0 / sqrt(2.0 * N));
    }
    assert_between((double)faults / N, 0.5 - 0.04, 0.5 + 0.04);
    assert_between((double)sensor / faults, 1.0 / 3.0 - 0.05, 1.0 / 3.0 + 0.05);
    assert_between((double)drift / sensor, 0.5 - 0.08, 0.5 + 0.08);
    assert_between((double)negative / sensor, 0.5 - 0.08, 0.5 + 0.08);
    assert_rel(onset_sum / faults, 0.5 * (c.first_onset + c.flights - 1), 0.05);
    for (int p = 1; p < ENGINE_FAULT_COUNT; ++p) assert_true(component_hits[p] > 80);
    assert_int_equal(sensor_hits[0], 0);
    for (int s = 1; s < ENGINE_SENSOR_COUNT; ++s) assert_true(sensor_hits[s] > 25);
    /* the scale: 0 gives identical engines, 2 twice the scatter; the other
     * draws (rates, faults) do not move */
    engine_fleet_config z = c, two = c;
    z.scatter_scale = 0.0;
    two.scatter_scale = 2.0;
    for (long long e = 0; e < 20; ++e) {
        const engine_fleet_life a = draw(&c, e), b = draw(&z, e), d = draw(&two, e);
        for (int p = 1; p < ENGINE_FAULT_COUNT; ++p) {
            assert_true(b.scatter_pct[p] == 0.0 && !signbit(b.scatter_pct[p]));
            assert_rel(d.scatter_pct[p], 2.0 * a.scatter_pct[p], 1e-15);
        }
        assert_memory_equal(a.erosion_pct_per_flight, b.erosion_pct_per_flight,
                            sizeof a.erosion_pct_per_flight);
        assert_true(a.fault_kind == b.fault_kind && a.onset_flight == b.onset_flight &&
                    a.sensor == b.sensor && a.fault == b.fault);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(health_below_min_or_above_max_is_refused),
        cmocka_unit_test(rows_depend_on_seed_engine_flight_and_phase_alone),
        cmocka_unit_test(every_setting_is_checked),
        cmocka_unit_test(faults_appear_exactly_from_onset),
        cmocka_unit_test(sensor_fault_sizes_in_sigmas),
        cmocka_unit_test(deterioration_grows_between_washes_and_partly_recovers),
        cmocka_unit_test(scatter_and_fault_shares_over_many_engines),
    };
    return cmocka_run_group_tests_name("fleet", tests, setup, NULL);
}
