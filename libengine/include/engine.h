/*
 * engine.h - C API of libengine, a steady-state two-spool separate-flow
 * turbofan simulator (0-D component matching) with component faults and
 * sensor noise. C++17 + Eigen inside; this header is plain C99.
 *
 * All quantities are SI: m, K, Pa, kg/s, rpm (spool speeds), N, W.
 * Every struct is caller-owned; nothing in the library allocates on the heap
 * during a solve.
 *
 * Typical use:
 *     engine eng;
 *     engine_init(&eng);                       // design-point sizing (reference model)
 *     // or engine_init_model(&eng, "regional") for another engine model
 *     engine_conditions c = {0.0, 0.5, 298.15, 1.8};
 *     engine_health h = {{0}};                 // healthy
 *     engine_point p;
 *     if (engine_solve(&eng, &c, &h, &p) == ENGINE_OK) use(p.sensors);
 */
#ifndef JETFDI_ENGINE_H
#define JETFDI_ENGINE_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Version of this API. Bumped when a change breaks a caller or a binding
 * (struct layout, function signature, meaning of a value); bindings compare
 * engine_api_version() of the library they load with the version they were
 * written for. 2: engine models (engine_init_model, engine_envelope_of, the
 * `model` field of struct engine). 3: engine_solver_options.start_table. 4:
 * the LPC as a booster (station ENGINE_ST_24, eight unknowns, the lpc fields
 * of engine_design and engine_point), map tables (engine_map_*). 5: health
 * values from ENGINE_MIN_SEVERITY_PCT (a gain: manufacturing scatter), the
 * fleet (engine_fleet_*), engine_sensor_name. */
#define ENGINE_API_VERSION 5

/* ENGINE_API_VERSION of the library as built (not of the header included). */
int engine_api_version(void);

/* ---- status ------------------------------------------------------------ */

/* One code per outcome. The solver's own stopping tests map one to one onto
 * ENGINE_ERR_MAX_ITER .. ENGINE_ERR_NONFINITE. A point is only ever handed
 * back with ENGINE_OK; on any other status the output is zero-filled. */
typedef enum engine_status {
    ENGINE_OK = 0,               /* converged, on the maps */
    ENGINE_ERR_NULL = 1,         /* a required pointer was NULL */
    ENGINE_ERR_INVALID_INPUT = 2,/* NaN/Inf, or an input outside its range */
    ENGINE_ERR_MAX_ITER = 3,     /* not converged after max_iterations */
    ENGINE_ERR_STALLED = 4,      /* line search could not reduce the residual */
    ENGINE_ERR_SINGULAR = 5,     /* Jacobian singular */
    ENGINE_ERR_NONFINITE = 6,    /* residual became NaN/Inf */
    ENGINE_ERR_OFF_MAP = 7,      /* converged, but outside a component map */
    ENGINE_ERR_NOT_INITIALISED = 8 /* engine_init was not called (or failed) */
} engine_status;

/* Short constant string for a status ("ok", "invalid input", ...). */
const char *engine_status_str(engine_status s);

/* ---- inputs ------------------------------------------------------------ */

/* Operating conditions. tamb_K is the ambient static temperature. */
typedef struct engine_conditions {
    double alt_m;   /* geopotential altitude, [-1000, 20000] m */
    double mach;    /* flight Mach number, [0, 0.98] (subsonic inlet) */
    double tamb_K;  /* ambient static temperature, [180, 340] K */
    double wf_kgps; /* fuel flow, (0, 5] kg/s */
} engine_conditions;

/* The snapshot contract's flight-condition columns (the root DESIGN.md), in
 * order, each X(engine_conditions member, column name); the sensor
 * columns (ENGINE_SENSORS) follow them. engine_sim's CSV is written from these
 * lists; tests/python/test_one_source.py holds them equal to jetfdi.snapshots. */
#define ENGINE_CONDITION_COLUMNS(X) \
    X(alt_m, "H_m")                 \
    X(mach, "Mach")                 \
    X(tamb_K, "Tamb_K")

/* Conditions with the ambient temperature given as an offset from ISA at
 * that altitude (Tamb = T_ISA(alt) + isa_dev_K). ENGINE_ERR_INVALID_INPUT if
 * the altitude is outside the ISA range or a value is not finite. */
engine_status engine_conditions_isa(double alt_m, double mach, double isa_dev_K, double wf_kgps,
                                    engine_conditions *out);

/* Component faults (thesis Table 2.2): each scales one map quantity by
 * (1 - severity/100). The one list of them, in the contract order of the root
 * DESIGN.md, each X(enumerator, contract label): the enum below,
 * engine_fault_name and engine_sim's messages are made from it, and
 * tests/python/test_one_source.py holds it equal to jetfdi.snapshots.FAULTS. */
#define ENGINE_FAULTS(X)                      \
    X(ENGINE_FAULT_NONE, "none")              \
    X(ENGINE_FAULT_LC_EFF, "LC_eff")          \
    X(ENGINE_FAULT_LC_FLOW, "LC_flow")        \
    X(ENGINE_FAULT_HC_EFF, "HC_eff")          \
    X(ENGINE_FAULT_HC_FLOW, "HC_flow")        \
    X(ENGINE_FAULT_HT_EFF, "HT_eff")          \
    X(ENGINE_FAULT_HT_FLOW, "HT_flow")        \
    X(ENGINE_FAULT_LT_EFF, "LT_eff")          \
    X(ENGINE_FAULT_LT_FLOW, "LT_flow")

#define ENGINE_ENUMERATOR_(e, label) e,
typedef enum engine_fault {
    ENGINE_FAULTS(ENGINE_ENUMERATOR_) /* the first, ENGINE_FAULT_NONE, is 0 */
    ENGINE_FAULT_COUNT
} engine_fault;

/* The range of each health value engine_solve accepts (percent; else
 * ENGINE_ERR_INVALID_INPUT): a loss up to ENGINE_MAX_SEVERITY_PCT, a gain
 * (a negative value, as an engine better than the nominal one) down to
 * ENGINE_MIN_SEVERITY_PCT. A fault's severity (engine_sampler_init,
 * engine_signatures, engine_sim's --severity) is a loss: 0 .. MAX. */
#define ENGINE_MAX_SEVERITY_PCT 10.0
#define ENGINE_MIN_SEVERITY_PCT (-5.0)

/* The operating conditions engine_solve accepts (else ENGINE_ERR_INVALID_INPUT):
 * altitude, flight Mach, ambient temperature, and fuel flow above 0 up to the max. */
#define ENGINE_ALT_MIN_M -1000.0
#define ENGINE_ALT_MAX_M 20000.0
#define ENGINE_MACH_MIN 0.0
#define ENGINE_MACH_MAX 0.98
#define ENGINE_TAMB_MIN_K 180.0
#define ENGINE_TAMB_MAX_K 340.0
#define ENGINE_WF_MAX_KGPS 5.0

/* Health state: per health parameter (the faults' quantities) its loss in
 * percent, [ENGINE_MIN_SEVERITY_PCT, ENGINE_MAX_SEVERITY_PCT] = [-5, 10]
 * (negative: a gain); index ENGINE_FAULT_NONE is ignored. Several may be set
 * at once (a fleet's engine: scatter + deterioration + fault). */
typedef struct engine_health {
    double severity_pct[ENGINE_FAULT_COUNT];
} engine_health;

/* Contract label ("none", "LC_eff", ...) of a fault; NULL if out of range. */
const char *engine_fault_name(engine_fault f);
/* Parse a contract label; returns ENGINE_FAULT_COUNT if unknown. */
engine_fault engine_fault_from_name(const char *name);

/* ---- outputs ----------------------------------------------------------- */

/* The thesis's measured variables (Table 2.3); N1 = low-pressure spool,
 * N2 = high-pressure spool (the thesis's table swaps the labels). The one list
 * of them, in order, each X(engine_snapshot member, contract column name):
 * the struct below and engine_sim's columns are made from it, and
 * tests/python/test_one_source.py holds it equal to jetfdi.snapshots. */
#define ENGINE_SENSORS(X)                                                        \
    X(wf_kgps, "Wf_kgps")                                                        \
    X(n1_rpm, "N1_rpm")                                                          \
    X(n2_rpm, "N2_rpm")                                                          \
    X(t_lpc_K, "T_lpc_K") /* after the LPC (booster), station 24 */            \
    X(p_lpc_Pa, "P_lpc_Pa")                                                      \
    X(t_hpc_K, "T_hpc_K") /* after the HPC, station 3 */                         \
    X(p_hpc_Pa, "P_hpc_Pa")                                                      \
    X(t_hpt_K, "T_hpt_K") /* after the HPT, station 45 */                        \
    X(p_hpt_Pa, "P_hpt_Pa")                                                      \
    X(t_lpt_K, "T_lpt_K") /* after the LPT, station 5; EGT */                    \
    X(p_lpt_Pa, "P_lpt_Pa")

#define ENGINE_SNAPSHOT_MEMBER_(member, column) double member;
typedef struct engine_snapshot {
    ENGINE_SENSORS(ENGINE_SNAPSHOT_MEMBER_)
} engine_snapshot;

/* The members of ENGINE_SENSORS, in order (also engine_noise's). */
#define ENGINE_SENSOR_COUNT 11

/* Contract column name of sensor i of ENGINE_SENSORS ("Wf_kgps" ..
 * "P_lpt_Pa"); NULL if out of range. */
const char *engine_sensor_name(int i);

/* Gas-path stations (total conditions). */
typedef enum engine_station_id {
    ENGINE_ST_0 = 0,   /* free stream (total) */
    ENGINE_ST_2,       /* fan face, after inlet */
    ENGINE_ST_13,      /* fan exit, bypass side */
    ENGINE_ST_21,      /* fan exit, core side = LPC (booster) inlet */
    ENGINE_ST_24,      /* LPC exit (the thesis's "after LPC") */
    ENGINE_ST_25,      /* HPC inlet, after the core duct */
    ENGINE_ST_3,       /* HPC exit */
    ENGINE_ST_4,       /* combustor exit = HPT inlet */
    ENGINE_ST_45,      /* HPT exit = LPT inlet */
    ENGINE_ST_5,       /* LPT exit (EGT) */
    ENGINE_ST_8,       /* core nozzle inlet */
    ENGINE_ST_18,      /* bypass nozzle inlet */
    ENGINE_STATION_COUNT
} engine_station_id;

typedef struct engine_station {
    double w_kgps; /* mass flow */
    double tt_K;   /* total temperature */
    double pt_Pa;  /* total pressure */
    double far;    /* fuel-air ratio */
    double ht_Jpkg;/* total specific enthalpy (reference 298.15 K) */
} engine_station;

/* One turbomachine's operating point on its map. */
typedef struct engine_map_point {
    double nc_rel;   /* corrected speed / design corrected speed */
    double beta;     /* compressors: map coordinate, 0 = surge, 1 = choke;
                        turbines: pressure ratio / design pressure ratio */
    double wc_kgps;  /* corrected flow at the component inlet */
    double pr;       /* total pressure ratio (>1 for compressors and turbines) */
    double eff;      /* isentropic efficiency including any fault */
    double surge_margin; /* compressors: (PR_surge - PR)/PR at this speed; 0 for turbines */
} engine_map_point;

typedef struct engine_point {
    engine_snapshot sensors;     /* noise-free measured variables */
    engine_station st[ENGINE_STATION_COUNT];
    engine_map_point fan, lpc, hpc, hpt, lpt;
    double bpr;                  /* bypass ratio W13 / W21 */
    double pamb_Pa;              /* ambient static pressure */
    double power_fan_W, power_lpc_W, power_hpc_W, power_hpt_W, power_lpt_W;
    double thrust_N;             /* net thrust */
    double core_nozzle_choked, bypass_nozzle_choked; /* 1.0 or 0.0 */
    int iterations;              /* Newton iterations used */
    int residual_evals;          /* residual evaluations used */
    double residual_norm;        /* max |balance| at the solution */
} engine_point;

/* ---- engine ------------------------------------------------------------ */

/* Design-point results that the off-design model takes (the map scalars,
 * areas and design values: pyCycle's design -> off-design connections). */
typedef struct engine_design {
    /* design specification (inputs of the sizing) */
    double w2_kgps, bpr, fan_pr, lpc_pr, hpc_pr, t4_K;
    double eff_fan, eff_lpc, eff_hpc, eff_hpt, eff_lpt;
    double n1_rpm, n2_rpm;
    /* design results */
    double wf_kgps, opr, hpt_pr, lpt_pr, thrust_N;
    double t3_K, t45_K, t5_K;
    double a_core_m2, a_bypass_m2;
    /* map scalars: design corrected flow and corrected speed of each map */
    double wc_fan, wc_lpc, wc_hpc, wc_hpt, wc_lpt;       /* kg/s */
    double ncd_fan, ncd_lpc, ncd_hpc, ncd_hpt, ncd_lpt; /* rpm / sqrt(K) */
    double dh_hpt, dh_lpt;                      /* design isentropic loading dh_is/Tt, J/(kg K) */
    double wc_duct24, wc_burner, wc_duct5, wc_duct13; /* pressure-loss scaling */
    /* spool inertias, kept for the transient work to come */
    double inertia_lp_kgm2, inertia_hp_kgm2;
} engine_design;

#define ENGINE_UNKNOWNS 8

typedef struct engine_solver_options {
    int max_iterations;       /* Newton iterations per solve (default 40) */
    double tolerance;         /* max |normalised balance| (default 1e-11) */
    int warm_start;           /* 1: start from the last converged point (default 1) */
    int start_table;          /* 1: start from the model's start table, which
                                 holds its converged unknowns over corrected
                                 fuel flow and Mach (default 1; before the last
                                 point); built on a process's first solve of
                                 the model, about 30 ms */
} engine_solver_options;

/* Caller-owned engine instance. engine_init / engine_init_model fill it;
 * engine_solve updates only the warm-start fields. */
typedef struct engine {
    engine_design design;
    engine_solver_options options;
    double warm_x[ENGINE_UNKNOWNS];
    double warm_jac[ENGINE_UNKNOWNS * ENGINE_UNKNOWNS];
    int warm_valid;
    int jac_valid;
    int model;                 /* index of its model (engine_model_at) */
    uint32_t magic;            /* set by engine_init / engine_init_model */
} engine;

/* ---- engine models ----------------------------------------------------- */

/* The library simulates several engine designs ("models"). They share the
 * component maps, elements and losses; each has its own design point and
 * its own take-off and cruise envelopes (libengine/README.md):
 *   "reference"  the default: 530 kg/s, bypass ratio 5, the thesis's envelopes
 *   "regional"   a smaller, lower-bypass engine with hot-and-high take-offs
 * Models are listed by index: engine_model_at(0 .. engine_model_count()-1);
 * index 0 is "reference". */
int engine_model_count(void);
/* Name of model `index`; NULL if out of range. */
const char *engine_model_at(int index);

/* Size the named model at its design point (sea-level static ISA take-off)
 * and set default solver options. ENGINE_ERR_NULL if a pointer is NULL,
 * ENGINE_ERR_INVALID_INPUT if the name is unknown; on any failure *eng is
 * zeroed (not initialised). */
engine_status engine_init_model(engine *eng, const char *model_name);

/* engine_init_model(eng, "reference"). */
engine_status engine_init(engine *eng);

/* Name of the engine's model; NULL if eng is NULL or not initialised. */
const char *engine_model_name(const engine *eng);

/* Solve the matched steady operating point. On ENGINE_OK *out holds the
 * point; otherwise *out is zeroed and the warm start is left untouched.
 * Tries a warm-started Newton solve first, then a cold start, then a
 * continuation path from the design point. */
engine_status engine_solve(engine *eng, const engine_conditions *cond,
                           const engine_health *health, engine_point *out);

/* Solve n points with one health state, warm-starting each from the last:
 * out[i] gets the sensors of point i and status[i] its status (out[i] is
 * zeroed where status[i] != ENGINE_OK). Returns ENGINE_OK if every point
 * solved, else the first failing status. Resets the warm start first, so the
 * result does not depend on what was solved before. */
engine_status engine_solve_many(engine *eng, const engine_conditions *cond,
                                const engine_health *health, long long n,
                                engine_snapshot *out, int *status);

/* Forget the warm start (next solve starts from the design point). */
void engine_reset_warm_start(engine *eng);

/* ---- atmosphere and gas properties (exposed for tests and tools) ------- */

/* ISA static temperature [K] and pressure [Pa] at altitude; returns
 * ENGINE_ERR_INVALID_INPUT outside [-1000, 32000] m. */
engine_status engine_isa(double alt_m, double *t_K, double *p_Pa);

/* Specific heat [J/(kg K)], enthalpy [J/kg, 0 at 298.15 K] and entropy
 * function phi(T) = int cp/T dT [J/(kg K)] of air (far = 0) or kerosene
 * combustion products, valid 200-2200 K. */
double engine_gas_cp(double t_K, double far);
double engine_gas_h(double t_K, double far);
double engine_gas_phi(double t_K, double far);
#define ENGINE_GAS_R 287.05       /* J/(kg K) */
#define ENGINE_FUEL_LHV 43.124e6  /* J/kg, Jet-A */

/* ---- random numbers and sensor noise ----------------------------------- */

/* xoshiro256** generator; its output (and engine_rng_normal's) is the same
 * bit for bit on every IEEE-754 platform: the normal deviates use only
 * + - * / sqrt and an own logarithm, never the C library's. */
typedef struct engine_rng {
    uint64_t s[4];
} engine_rng;

void engine_rng_seed(engine_rng *rng, uint64_t seed);
uint64_t engine_rng_next(engine_rng *rng);
double engine_rng_uniform(engine_rng *rng);  /* [0, 1) */
double engine_rng_normal(engine_rng *rng);   /* N(0, 1) */

/* One standard deviation per sensor, relative to the reading (0.005 = 0.5%). */
typedef struct engine_noise {
    double wf, n1, n2, t_lpc, p_lpc, t_hpc, p_hpc, t_hpt, p_hpt, t_lpt, p_lpt;
} engine_noise;

/* The default noise model (values and sources in libengine/README.md). */
void engine_noise_default(engine_noise *noise);
/* noisy = clean * (1 + sigma * N(0,1)), sensor by sensor, in struct order. */
void engine_add_noise(const engine_snapshot *clean, const engine_noise *noise,
                      engine_rng *rng, engine_snapshot *noisy);

/* ---- flight envelopes -------------------------------------------------- */

typedef enum engine_phase {
    ENGINE_PHASE_TAKEOFF = 0,
    ENGINE_PHASE_CRUISE = 1,
    ENGINE_PHASE_COUNT
} engine_phase;

const char *engine_phase_name(engine_phase p);
engine_phase engine_phase_from_name(const char *name); /* COUNT if unknown */

/* Envelope of a phase for one engine model (the reference model's are the
 * thesis's Tables 3.3 and 3.9), plus the limits that keep every sampled
 * point flyable (see libengine/README.md, "Envelopes"). */
typedef struct engine_envelope {
    double alt_min_m, alt_max_m;
    double mach_min, mach_max;
    double tamb_min_K, tamb_max_K;   /* stated range of ambient temperature */
    double isa_dev_min_K, isa_dev_max_K; /* flyable ISA deviation band */
    double wf_min_kgps, wf_max_kgps; /* stated range of fuel flow */
    double wfc_min_rel, wfc_max_rel; /* flyable corrected fuel flow / design */
} engine_envelope;

/* The envelope of the engine's own model. ENGINE_ERR_NOT_INITIALISED if eng
 * is not initialised, ENGINE_ERR_INVALID_INPUT for a bad phase. */
engine_status engine_envelope_of(const engine *eng, engine_phase phase, engine_envelope *env);

/* The reference model's envelope (as engine_envelope_of on an engine from
 * engine_init). */
engine_status engine_envelope_get(engine_phase phase, engine_envelope *env);

/* Draw one operating point uniformly over the phase's envelope of the
 * engine's model, clamped to what that engine can fly. Uses exactly 4 draws
 * of rng. ENGINE_ERR_NOT_INITIALISED if eng is not initialised. */
engine_status engine_envelope_sample(const engine *eng, engine_phase phase,
                                     engine_rng *rng, engine_conditions *out);

/* The point engine_envelope_sample draws for the uniforms u (altitude, Mach,
 * ambient temperature, fuel flow; each in [0, 1], else
 * ENGINE_ERR_INVALID_INPUT): u = {0.5, 0.5, 0.5, 0.5} is the middle of the
 * flyable envelope, a grid of u a grid over it. */
engine_status engine_envelope_point(const engine *eng, engine_phase phase, const double u[4],
                                    engine_conditions *out);

/* ---- snapshot generation (shared by engine_sim and the Python binding) -- */

/* One generated snapshot: the operating point, the measured (noisy) and the
 * noise-free sensors, and the fault truth. */
typedef struct engine_sample {
    engine_conditions cond;
    engine_snapshot measured;
    engine_snapshot clean;
    int fault;             /* engine_fault actually present in this row */
    double severity_pct;   /* 0 when fault is ENGINE_FAULT_NONE */
} engine_sample;

/* A stream of snapshots over one phase's envelope of the engine the stream
 * is filled with (engine_sampler_fill's eng). Rows [0, onset) are
 * healthy; from row `onset` on the fault is present. Deterministic in seed:
 * operating points come from one stream (4 draws a row) and sensor noise from
 * a second, independent one (11 normals a row), so the same seed gives the
 * same flights with and without noise; a point that fails to solve is redrawn (counted in
 * `redraws`; never happened in the convergence tests). The first fill of a
 * stream resets the engine's warm start, so the rows' bytes depend on the
 * seed alone, not on what the engine solved before. */
typedef struct engine_sampler {
    engine_phase phase;
    engine_fault fault;
    double severity_pct;
    long long onset;
    int noise_on;
    engine_noise noise;
    engine_rng rng;       /* operating points */
    engine_rng noise_rng; /* sensor noise */
    long long row;      /* rows produced so far */
    long long redraws;  /* operating points redrawn after a failed solve */
} engine_sampler;

#define ENGINE_SAMPLER_MAX_REDRAWS 20

/* Validates and fills *s (noise = engine_noise_default when noise_on). */
engine_status engine_sampler_init(engine_sampler *s, engine_phase phase, engine_fault fault,
                                  double severity_pct, long long onset, int noise_on,
                                  uint64_t seed);
/* Produces n rows into out[0..n-1]; stops at the first failure (a point that
 * did not solve in ENGINE_SAMPLER_MAX_REDRAWS draws) and returns its status;
 * *done (may be NULL) receives the number of rows written. */
engine_status engine_sampler_fill(engine *eng, engine_sampler *s, engine_sample *out,
                                  long long n, long long *done);

/* Fault signature matrix: for each fault f (rows 0..7 = LC_eff..LT_flow) the
 * mean over n operating points of the percent change of every sensor
 * (engine_snapshot order) against the healthy engine at the same point, at
 * the given severity. The points are drawn over the engine's own envelope
 * and are the same for every fault (seed). */
engine_status engine_signatures(engine *eng, engine_phase phase, double severity_pct, long long n,
                                uint64_t seed,
                                double out[ENGINE_FAULT_COUNT - 1][ENGINE_SENSOR_COUNT]);

/* ---- a fleet over its life (libengine/README.md, "Fleet") ---------------
 * N engines flown for their lives, after the structure of NASA's ProDiMES
 * (Simon, NASA/TM-2010-215840): engine-to-engine scatter of the eight health
 * parameters, deterioration over flights with optional compressor washes,
 * one snapshot per phase per flight at that flight's conditions, and for a
 * share of the engines one fault from a random flight on: a component fault
 * or a sensor bias or drift. Every number below is a default of
 * engine_fleet_config_default; the README says which are our choices.
 *
 * Deterministic and order-free: engine e's draws come from streams keyed by
 * (seed, e) alone, and its row (flight f, phase) from streams keyed by (seed,
 * e, f, phase) and its life; each row's solve starts afresh (the warm start
 * is reset), so engines, flights and phases may be generated in any order or
 * partition and give the same bytes. Nothing is kept between rows: a fleet
 * streams in constant memory.
 *
 *     engine_fleet_config cfg;
 *     engine_fleet_config_default(&cfg);
 *     cfg.flights = 3000;
 *     for (long long e = 0; e < 1000; ++e) {
 *         engine_fleet_life life;
 *         engine_fleet_engine_draw(&cfg, e, &life);
 *         for (long long f = 0; f < cfg.flights; ++f)
 *             for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
 *                 engine_fleet_sample row;
 *                 if (engine_fleet_row(&eng, &cfg, &life, f, (engine_phase)ph, &row) == ENGINE_OK) use(&row);
 *             }
 *     }
 */

/* What fault an engine carries (engine_fleet_life) or a row shows, each
 * X(enumerator, the fleet CSV's fault_kind label). */
#define ENGINE_FLEET_FAULT_KINDS(X)            \
    X(ENGINE_FLEET_NO_FAULT, "none")           \
    X(ENGINE_FLEET_COMPONENT, "component")     \
    X(ENGINE_FLEET_SENSOR_BIAS, "bias")        \
    X(ENGINE_FLEET_SENSOR_DRIFT, "drift")

typedef enum engine_fleet_fault_kind {
    ENGINE_FLEET_FAULT_KINDS(ENGINE_ENUMERATOR_)
    ENGINE_FLEET_FAULT_KIND_COUNT
} engine_fleet_fault_kind;

/* Label of a fault kind ("none", "component", "bias", "drift"); NULL if out
 * of range. */
const char *engine_fleet_fault_kind_name(engine_fleet_fault_kind k);

/* A fleet's settings. Every field is checked (engine_fleet_config_check);
 * arrays over health parameters are indexed by engine_fault ([0] unused). */
typedef struct engine_fleet_config {
    uint64_t seed;
    long long flights;            /* flights per engine, [1, 10^7] (default 3000) */
    int noise;                    /* 1: engine_noise_default on every reading, 0: none (1) */
    /* engine-to-engine scatter, each parameter N(0, sd) redrawn beyond clip sd */
    double scatter_sd_pct;        /* [0, 2] (0.25) */
    double scatter_clip_sd;       /* (0, 10] (3) */
    double scatter_scale;         /* multiplies scatter_sd_pct, [0, 10] (1) */
    /* deterioration: per engine and parameter a rate, mean * U(1 - spread, 1 + spread) */
    double deterioration_pct_per_1000[ENGINE_FAULT_COUNT]; /* mean loss per 1000 flights, [0, 100]
                                     (LC 0.25 0.35, HC 0.35 0.45, HT 0.6 0.25, LT 0.2 0.1; eff, flow) */
    double deterioration_spread;  /* [0, 1] (0.5) */
    double deterioration_scale;   /* multiplies every rate, [0, 100] (1) */
    double fouling_share;         /* share of a compressor's (LPC, HPC) rate that a wash
                                     can recover, [0, 1] (0.5) */
    long long wash_every;         /* a wash after every K flights, [0, flights]; 0: none (0) */
    double wash_recovery;         /* share of the fouling a wash removes, [0, 1] (0.8) */
    /* single faults */
    double fault_share;           /* share of engines with a fault, [0, 1] (0.5) */
    double sensor_fault_share;    /* share of those faults on a sensor, [0, 1] (1/3) */
    long long first_onset;        /* onset uniform over flights [first_onset, flights),
                                     [0, flights - 1] when fault_share > 0 (100) */
    double severity_min_pct, severity_max_pct; /* component fault, uniform, 0 < min <= max
                                     <= ENGINE_MAX_SEVERITY_PCT (1, 5) */
    double sensor_sigmas_min, sensor_sigmas_max; /* |sensor fault| in its noise sigmas,
                                     uniform, either sign, 0 < min <= max <= 100 (3, 5) */
    double drift_share;           /* share of sensor faults that drift (else bias), [0, 1] (0.5) */
    long long drift_flights;      /* flights a drift takes to reach its size, [1, 10^7] (50) */
} engine_fleet_config;

/* The defaults above (seed 0). */
void engine_fleet_config_default(engine_fleet_config *cfg);

/* ENGINE_OK, or ENGINE_ERR_INVALID_INPUT with err (when err_len > 0) one line
 * "FIELD: what is wrong" naming the first bad field; also refused: a
 * parameter whose worst case (clipped scatter + fastest deterioration at the
 * last flight + the largest fault) would leave the health range of
 * engine_solve. ENGINE_ERR_NULL if cfg is NULL. */
engine_status engine_fleet_config_check(const engine_fleet_config *cfg, char *err,
                                        unsigned long err_len);

/* One engine's life: what is drawn once per engine. */
typedef struct engine_fleet_life {
    long long index;              /* the engine's number in the fleet */
    uint64_t key;                 /* its streams' key, from (seed, index) */
    double scatter_pct[ENGINE_FAULT_COUNT];          /* its scatter (negative: a gain) */
    double erosion_pct_per_flight[ENGINE_FAULT_COUNT]; /* deterioration no wash recovers */
    double fouling_pct_per_flight[ENGINE_FAULT_COUNT]; /* the washable part (LPC, HPC) */
    int fault_kind;               /* engine_fleet_fault_kind */
    int fault;                    /* ENGINE_FLEET_COMPONENT: its engine_fault, else NONE */
    int sensor;                   /* bias or drift: its ENGINE_SENSORS index (1 .. 10), else -1 */
    double severity_pct;          /* a component fault's severity, else 0 */
    double sensor_sigmas;         /* a sensor fault's (final) size in sigmas, signed, else 0 */
    long long onset_flight;       /* first faulty flight; -1 without a fault */
} engine_fleet_life;

/* Draw engine `index` (>= 0) of the fleet cfg describes. ENGINE_ERR_NULL,
 * or ENGINE_ERR_INVALID_INPUT for a bad cfg or index (*life zeroed). */
engine_status engine_fleet_engine_draw(const engine_fleet_config *cfg, long long index,
                                       engine_fleet_life *life);

/* Deterioration of `life` at the start of flight f (0 at flight 0, after
 * the washes before it), percent per parameter (out[0] = 0). */
engine_status engine_fleet_deterioration(const engine_fleet_config *cfg,
                                         const engine_fleet_life *life, long long flight,
                                         double out[ENGINE_FAULT_COUNT]);

/* One fleet row: a snapshot of one engine at one flight and phase, and its truth. */
typedef struct engine_fleet_sample {
    long long engine, flight;
    int phase;                    /* engine_phase */
    engine_conditions cond;       /* drawn over the engine model's envelope of the phase */
    engine_snapshot measured;     /* noise, then the sensor fault: reading (1 + size sigma) */
    engine_snapshot clean;        /* the engine's sensors: no noise, no sensor fault */
    int fault_kind;               /* at this flight: ENGINE_FLEET_NO_FAULT before the onset */
    int fault;                    /* engine_fault present (component faults), else NONE */
    int sensor;                   /* faulty sensor (ENGINE_SENSORS index), else -1 */
    double severity_pct;          /* the component fault's severity, else 0 */
    double sensor_sigmas;         /* the sensor fault's size now (a drift's grows), else 0 */
    long long onset_flight;       /* the engine's onset, -1 without a fault (every row) */
    int wash;                     /* 1 on the first flight after a wash */
    double scatter_pct[ENGINE_FAULT_COUNT];       /* truth: the engine's scatter */
    double deterioration_pct[ENGINE_FAULT_COUNT]; /* truth: at this flight, after washes */
    int redraws;                  /* operating points redrawn after a failed solve */
} engine_fleet_sample;

/* The row of `life` (from engine_fleet_engine_draw with this cfg) at flight
 * [0, flights) and phase, solved on eng (its model's envelope; the health
 * scatter + deterioration + component fault). A point that does not solve is
 * redrawn from the row's own stream (at most ENGINE_SAMPLER_MAX_REDRAWS
 * times, then its status is returned). Resets eng's warm start. */
engine_status engine_fleet_row(engine *eng, const engine_fleet_config *cfg,
                               const engine_fleet_life *life, long long flight, engine_phase phase,
                               engine_fleet_sample *row);

/* The rows of engines [first_engine, first_engine + n_engines), engine-major,
 * then flight, take-off before cruise: n_engines * flights * 2 rows into out.
 * Stops at the first failure and returns its status; *done (may be NULL)
 * receives the number of rows written. */
engine_status engine_fleet_fill(engine *eng, const engine_fleet_config *cfg,
                                long long first_engine, long long n_engines,
                                engine_fleet_sample *out, long long *done);

/* The fleet CSV's fault label of a row: "none", the component fault's label
 * or the faulty sensor's column name. */
const char *engine_fleet_fault_label(const engine_fleet_sample *row);

/* An engine model from text (libengine/README.md, "Engine files"): a user's
 * design point and envelopes, one "key = value" per line ('#' comments):
 * name, airflow_kgps, bypass_ratio, fan_pr, lpc_pr, hpc_pr, t4_K, eff_fan,
 * eff_lpc, eff_hpc, eff_hpt, eff_lpt, n1_rpm, n2_rpm, inertia_lp_kgm2,
 * inertia_hp_kgm2, and takeoff and cruise (each the 12 numbers of
 * engine_envelope, in its order); optionally per component (fan, lpc, hpc,
 * hpt, lpt) a map file, COMPONENT_map = FILE and COMPONENT_map_design =
 * SPEED BETA (turbines: SPEED PR), read relative to the directory of
 * `where`. It shares the built-in models' elements, and their analytic maps
 * where it names none. `where` names the text in messages; on an error the return is
 * ENGINE_ERR_INVALID_INPUT and err holds one line "WHERE:LINE: what is
 * wrong" (an unknown or repeated key, a value not a number or out of its
 * range, an empty envelope range, a missing key, a design point that does
 * not size, a name of a built-in model or of another file's model). Up to 6
 * distinct files per process. */
engine_status engine_init_file(engine *eng, const char *text, const char *where, char *err,
                               unsigned long err_len);

/* A built-in model by its name, or else an engine file by its path (read by
 * the library, at most 64 KiB of text), as engine_sim --engine takes them.
 * An unknown name that cannot be read as a file is ENGINE_ERR_INVALID_INPUT
 * with err "PATH: cannot open: why"; a bad file, err as engine_init_file's;
 * a built-in model that does not size, ENGINE_ERR_INVALID_INPUT with err
 * "design point of NAME: ...". */
engine_status engine_init_named(engine *eng, const char *model, char *err,
                                unsigned long err_len);

/* ---- component maps as tables (libengine/README.md, "Map files") ---------
 * A compressor or turbine map read from the text layout GasTurb writes and
 * GSP reads: a title line (a map type code, e.g. 99, then free text), an
 * optional "Reynolds:" line, then keyword blocks. Compressor: "Mass Flow",
 * "Efficiency", "Pressure Ratio" (and an optional "Surge Line", read and
 * ignored); turbine: "Min Pressure Ratio", "Max Pressure Ratio", "Mass
 * Flow", "Efficiency" (pressure ratio = min + beta (max - min) per speed
 * line). A cross table's first number is R.C with R - 1 speed lines and
 * C - 1 beta lines (15.021: 14 speeds x 20 betas), then the beta values,
 * then per speed line its speed and its values; values may wrap onto the
 * next lines. Lines starting with '#' are comments. Evaluation is cubic
 * Hermite along beta and then along speed with three-point slopes: C1
 * everywhere (value and first derivatives continuous across cell edges),
 * linear beyond the table's edges, where it reports ENGINE_ERR_OFF_MAP. */
#define ENGINE_MAP_MAX_SPEEDS 40
#define ENGINE_MAP_MAX_BETAS 40

typedef enum { ENGINE_MAP_COMPRESSOR = 0, ENGINE_MAP_TURBINE = 1 } engine_map_kind;

typedef struct engine_map {
    int kind;                     /* engine_map_kind */
    int n_speeds, n_betas;
    double speed[ENGINE_MAP_MAX_SPEEDS];  /* increasing (corrected speed, map units) */
    double beta[ENGINE_MAP_MAX_BETAS];    /* increasing (0 surge .. 1 choke side, or R-lines) */
    double wc[ENGINE_MAP_MAX_SPEEDS][ENGINE_MAP_MAX_BETAS];   /* corrected flow */
    double eff[ENGINE_MAP_MAX_SPEEDS][ENGINE_MAP_MAX_BETAS];  /* isentropic efficiency */
    double pr[ENGINE_MAP_MAX_SPEEDS][ENGINE_MAP_MAX_BETAS];   /* compressor: pressure ratio */
    double pr_min[ENGINE_MAP_MAX_SPEEDS], pr_max[ENGINE_MAP_MAX_SPEEDS];  /* turbine */
    char title[80];
} engine_map;

/* Parse a map file's text. `where` names it in messages. On an error the
 * return is ENGINE_ERR_INVALID_INPUT and err (when err_len > 0) holds one
 * line "WHERE:LINE: what is wrong" (a non-numeric cell or one beyond 1e9, a
 * table under 2 x 2, a speed line with too few or too many values, speeds
 * not positive or not increasing, betas not increasing, a speed line
 * whose flow falls towards choke, a value out of its physical range: flow
 * > 0, efficiency in [0, 1], compressor pressure ratio >= 1, turbine limits
 * >= 1 and max > min; a missing or repeated block); *out is then zeroed. */
engine_status engine_map_parse(const char *text, const char *where, engine_map *out, char *err,
                               unsigned long err_len);
/* The map at (speed, beta): corrected flow, pressure ratio, efficiency (any
 * pointer may be NULL). ENGINE_ERR_OFF_MAP outside the table (the values,
 * extrapolated linearly, are written all the same); ENGINE_ERR_NONFINITE
 * where that extrapolation overflows; ENGINE_ERR_INVALID_INPUT for a map
 * engine_map_parse did not fill or a non-finite speed or beta. */
engine_status engine_map_eval(const engine_map *m, double speed, double beta, double *wc,
                              double *pr, double *eff);

/* sizeof of a public struct by name ("engine", "engine_point", ...), for
 * bindings to check their mirrors; 0 if the name is unknown. */
unsigned long engine_abi_sizeof(const char *struct_name);

#ifdef __cplusplus
}
#endif

#endif /* JETFDI_ENGINE_H */
