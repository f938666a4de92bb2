/*
 * fdi_types.h - what libfdi and the code jetfdi codegen generates share:
 * the real type, the snapshot fields, phases and faults of the snapshot
 * contract (the root DESIGN.md), the statuses, and the const tables a
 * generated model is made of. A firmware includes fdi.h, not this file.
 */
#ifndef FDI_TYPES_H
#define FDI_TYPES_H

#include <stdint.h>

/* The interface between generated code and this runtime. codegen writes the
 * version it generated for into the header (FDI_GENERATED_INTERFACE); fdi.h
 * refuses, at compile time, a header made for another one. 2: one table per
 * method (fdi_egt_models, fdi_fault_tree) under fdi_phase_model. 3: the sizes
 * FDI_MAX_DETECTION_WINDOW (the rings) and FDI_MAX_ISOLATION_WINDOW, not one
 * FDI_MAX_WINDOW for both. 4: the phase table names its methods (detection,
 * isolation: fdi_detection_method, fdi_isolation_method); detection method
 * residual_vector (fdi_residual_vector, FDI_MAX_SENSORS, FDI_MAX_RV_WINDOW,
 * FDI_MAX_RV_INPUTS, FDI_MAX_RV_TERMS; fdi_result.contributions). 5:
 * residual_vector's standard-day correction (fdi_residual_vector.divisor,
 * fdi_standard_day, FDI_USES_STANDARD_DAY; regime bounds on the corrected
 * fuel flow). 6: isolation method signatures (fdi_signatures, FDI_MAX_SIG_SUMS,
 * FDI_USES_FAULT_TREE, FDI_USES_SIGNATURES; fdi_result.severity, .margin,
 * .unknown, .group). 7: signatures' alternatives and confirmation
 * (fdi_signatures.bias_coef, .n_input_biases, .confirm_floor,
 * .alternative_share; fdi_result.unknown is a reason, FDI_UNEXPLAINED...). 8:
 * fdi_signatures.unknown_share and .alternative_share per signature (arrays). */
#define FDI_INTERFACE_VERSION 8

/* float by default (single-precision FPU targets); -DFDI_DOUBLE for double. */
#ifdef FDI_DOUBLE
typedef double fdi_real;
#define FDI_K(f, d) (d)
#else
typedef float fdi_real;
#define FDI_K(f, d) (f)
#endif

/* Snapshot fields: the numeric columns of the snapshot CSV contract (the
 * root DESIGN.md), in the order of libengine's engine_snapshot after the
 * flight conditions. The one list of them is FDI_FIELDS, an
 * FDI_FIELD(enumerator, column name) each; the faults, 0 (none, not isolated)
 * first, are FDI_FAULTS, an FDI_FAULT(enumerator, contract label) each. Here
 * FDI_FIELD and FDI_FAULT make the enums; a table of the names defines them
 * its own way (libfdi/bench/bench_csv.h, the target's main.c). They are not
 * X-macro parameters, which MISRA C:2012 Rule 20.7 would flag.
 * tests/python/test_one_source.py holds both lists equal to jetfdi.snapshots. */
#define FDI_FIELDS                                                      \
    FDI_FIELD(FDI_H_M, "H_m")                                           \
    FDI_FIELD(FDI_MACH, "Mach")                                         \
    FDI_FIELD(FDI_TAMB_K, "Tamb_K")                                     \
    FDI_FIELD(FDI_WF_KGPS, "Wf_kgps")                                   \
    FDI_FIELD(FDI_N1_RPM, "N1_rpm")                                     \
    FDI_FIELD(FDI_N2_RPM, "N2_rpm")                                     \
    FDI_FIELD(FDI_T_LPC_K, "T_lpc_K")                                   \
    FDI_FIELD(FDI_P_LPC_PA, "P_lpc_Pa")                                 \
    FDI_FIELD(FDI_T_HPC_K, "T_hpc_K")                                   \
    FDI_FIELD(FDI_P_HPC_PA, "P_hpc_Pa")                                 \
    FDI_FIELD(FDI_T_HPT_K, "T_hpt_K")                                   \
    FDI_FIELD(FDI_P_HPT_PA, "P_hpt_Pa")                                 \
    FDI_FIELD(FDI_T_LPT_K, "T_lpt_K") /* exhaust gas temperature (EGT) */ \
    FDI_FIELD(FDI_P_LPT_PA, "P_lpt_Pa")

#define FDI_FAULTS                                                      \
    FDI_FAULT(FDI_FAULT_NONE, "none")                                   \
    FDI_FAULT(FDI_FAULT_LC_EFF, "LC_eff")                               \
    FDI_FAULT(FDI_FAULT_LC_FLOW, "LC_flow")                             \
    FDI_FAULT(FDI_FAULT_HC_EFF, "HC_eff")                               \
    FDI_FAULT(FDI_FAULT_HC_FLOW, "HC_flow")                             \
    FDI_FAULT(FDI_FAULT_HT_EFF, "HT_eff")                               \
    FDI_FAULT(FDI_FAULT_HT_FLOW, "HT_flow")                             \
    FDI_FAULT(FDI_FAULT_LT_EFF, "LT_eff")                               \
    FDI_FAULT(FDI_FAULT_LT_FLOW, "LT_flow")

#define FDI_FIELD(e, name) e,
typedef enum {
    FDI_FIELDS /* the first, FDI_H_M, is 0 */
    FDI_N_FIELDS
} fdi_field;

typedef enum { FDI_PHASE_TAKEOFF = 0, FDI_PHASE_CRUISE = 1, FDI_N_PHASE_IDS = 2 } fdi_phase;

#define FDI_FAULT(e, name) e,
typedef enum {
    FDI_FAULTS /* the first, FDI_FAULT_NONE, is 0 */
    FDI_N_FAULTS
} fdi_fault;

/* Step statuses, numbered as jetfdi.detector.Status. Anything but FDI_OK
 * leaves the state exactly as it was. */
typedef enum {
    FDI_OK = 0,
    FDI_INVALID_INPUT = 1,   /* a field the phase reads is NaN or Inf */
    FDI_UNKNOWN_PHASE = 2,   /* the model has no detector for the phase */
    FDI_OUT_OF_ENVELOPE = 3, /* outside the validated envelope, or in no regime */
    FDI_MODEL_NONFINITE = 4, /* a formula gave NaN, Inf or a value beyond FDI_VALUE_LIMIT */
    FDI_BAD_ARGUMENT = 5,    /* a NULL pointer */
    FDI_BAD_STATE = 6        /* the state is not one fdi_init made for this model, or an
                                index in it is out of its bounds: nothing is written;
                                fdi_init it again */
} fdi_status;

/* A formula: the raw snapshot fields in, its value out (normalisation inside). */
typedef fdi_real (*fdi_formula)(const fdi_real *field);

/* lo <= x <= hi: an envelope bound; open ends are +-inf. */
typedef struct {
    uint8_t field;
    fdi_real lo;
    fdi_real hi;
} fdi_bound;

/* ---- the methods -------------------------------------------------------------
 * A phase has one detection method (steps 4-6 and its part of the commit) and
 * at most one isolation method (steps 7 and 9 and its part of the commit),
 * each named in the bundle. Each method is one identifier below, one table
 * type here, one file in libfdi/src (fdi_<method>.c, its functions declared
 * in the internal fdi_method.h) and one emitter in codegen
 * (jetfdi_codegen.emit_<method>); fdi_phase_model names the phase's methods
 * and points at their tables. Another method is another identifier, table,
 * file and emitter, and one more case in fdi.c's dispatch. */

/* A phase's detection method (fdi_phase_model.detection). */
typedef enum {
    FDI_DETECTION_EGT_MODELS = 0,     /* table fdi_phase_model.egt_models */
    FDI_DETECTION_RESIDUAL_VECTOR = 1 /* table fdi_phase_model.residual_vector */
} fdi_detection_method;

/* A phase's isolation method (fdi_phase_model.isolation). */
typedef enum {
    FDI_ISOLATION_NONE = 0,       /* the phase detects only */
    FDI_ISOLATION_FAULT_TREE = 1, /* table fdi_phase_model.fault_tree */
    FDI_ISOLATION_SIGNATURES = 2  /* table fdi_phase_model.signatures */
} fdi_isolation_method;

/* Detection method "egt_models" (the thesis's EGT formulas): per variant and
 * regime a model of EGT; z = (EGT - model) / scale, and a variant alarms when
 * the mean of z over its window exceeds its threshold. */
typedef struct {
    fdi_formula egt; /* model EGT of one variant in one regime */
    fdi_real scale;  /* residual scale (K): z = (EGT - model) / scale */
} fdi_regime_model;

typedef struct {
    uint8_t n_variants;
    const uint16_t *window;         /* per variant */
    const fdi_real *threshold;      /* per variant, on the window mean of z */
    const fdi_regime_model *models; /* [variant * n_regimes + regime] */
} fdi_egt_models;

/* Isolation method "fault_tree" (the thesis's GP fault indices): per node a
 * fault index F_i; R_i = F_i - healthy mean is summed over the isolation
 * window, then the walk: |mean R| > threshold goes to side 0 (class A), else
 * side 1 (class B); next[side] is the child node, or -1 when that class is the
 * single fault leaf[side] (an fdi_fault). */
typedef struct {
    fdi_formula index;
    fdi_real healthy_mean;
    fdi_real threshold;
    int8_t next[2];
    uint8_t leaf[2];
} fdi_node;

typedef struct {
    /* Where every fault index normalises its inputs alike: x[i] = normalised
     * field i, once per snapshot, and each index reads x instead of the raw
     * fields; NULL: each index gets the raw fields. */
    void (*index_inputs)(const fdi_real *field, fdi_real *x);
    const fdi_node *nodes; /* root first */
    uint8_t n_nodes;
    uint16_t window; /* the isolation window, in snapshots */
} fdi_fault_tree;

/* Detection method "residual_vector" (issue 15): per regime every watched
 * sensor's healthy reference from the operating-condition inputs, x_n =
 * (x - lo) / span; each term a product of at most FDI_RV_DEGREE (a size of
 * the generated header) x_n; y_hat_s = sum_k weight[s][k] term_k; e_s =
 * (y_s - y_hat_s) / level_s; u = L e with L the whitening factor (lower
 * triangular, packed by rows). The statistic is the sum over components of
 * (sum of u_i over the window)^2 / window, each component's share its
 * contribution; the phase alarms above threshold. */
typedef struct {
    const fdi_real *lo;        /* per input: the normalisation's min */
    const fdi_real *span;      /* per input: max - min (1 where they are equal) */
    /* Per term its FDI_RV_DEGREE factors, [term * FDI_RV_DEGREE + j]: an input
     * index, in input order, or n_inputs for the factor 1 (a lower degree). */
    const uint8_t *factor;
    const fdi_real *weight;    /* [sensor * n_terms + term] */
    const fdi_real *level;     /* per sensor: e = (y - y_hat) / level */
    const fdi_real *whitening; /* packed lower triangle, row by row */
    uint8_t n_terms;
} fdi_residual_vector_regime;

typedef struct {
    /* per input its field (fdi_field); NULL: standard-day corrected, the
     * inputs are fdi_standard_day's (Mach, corrected fuel flow, theta) */
    const uint8_t *input;
    const uint8_t *sensor; /* per sensor (component) its field */
    /* NULL, or per sensor the divisor of its reading before the reference:
     * 0 none, 1 sqrt(theta), 2 theta, 3 delta (standard-day corrected) */
    const uint8_t *divisor;
    uint8_t n_inputs; /* of the references (3 when corrected) */
    uint8_t n_sensors;
    uint16_t window;     /* in snapshots */
    fdi_real threshold;  /* on the statistic (strict) */
    const fdi_residual_vector_regime *regimes; /* per regime box */
} fdi_residual_vector;

/* Isolation method "signatures" (issue 16; jetfdi.detector.signatures), on
 * the phase's residual_vector detector: per snapshot of the isolation window
 * the whitened residual u and, in the block of its regime k, [1, x_n] (x_n
 * the references' inputs normalised by lo and span) are summed; at the walk,
 * per signature f the whitened window signature g = sum_k L_k A_f m_k (m_k
 * the block's mean), its severity s = max(0, g.u / g.g) and residual r =
 * |u - s g|^2; the first signature of least r is the fault. Its
 * alternatives: each watched sensor's bias (column j of L_k, either sign),
 * each input bias (bias_coef, laid out as coef, either sign), each pair of
 * signatures (2 x 2 least squares, both severities > 0; not two of one
 * ambiguity group). "unknown" (fdi_unknown), in this order: unconfirmed
 * when window (|u|^2 - r) < confirm_floor; a bias or two faults when the
 * best alternative's window (r - r_alt) > confirm_floor + the best
 * signature's alternative_share window |u|^2; unexplained when window r >
 * floor + the best signature's unknown_share window |u|^2. */
typedef struct {
    const fdi_real *lo;     /* per reference input: the normalisation's min; NULL: n_inputs 0 */
    const fdi_real *span;   /* per reference input: max - min (1 where equal) */
    const fdi_real *coef;   /* [(f * n_sensors + sensor) * (1 + n_inputs) + j] */
    const uint8_t *fault;   /* per signature its fdi_fault */
    const uint8_t *group;   /* per signature 0, or 1 + its ambiguity group */
    uint8_t n_signatures;
    uint8_t n_inputs;       /* 0: constant signatures, or the references' (3 corrected, 4 not) */
    uint16_t window;        /* the isolation window, in snapshots */
    const fdi_real *unknown_share; /* per signature: of window |u|^2 */
    fdi_real unknown_floor; /* on window r */
    const fdi_real *bias_coef; /* per input bias as coef; NULL when none */
    uint8_t n_input_biases;
    fdi_real confirm_floor;     /* on window (|u|^2 - r), and on the alternatives' gain */
    const fdi_real *alternative_share; /* per signature: of window |u|^2 */
} fdi_signatures;

/* Why isolation by signatures names no fault (fdi_result.unknown; uint8_t):
 * jetfdi.detector.signatures.UNKNOWN_REASONS. */
typedef enum {
    FDI_NAMED = 0,             /* a fault (or its ambiguity group) is named */
    FDI_UNEXPLAINED = 1,       /* the best fault leaves too much unexplained */
    FDI_UNCONFIRMED = 2,       /* the window shows no fault beyond the noise */
    FDI_SENSOR_BIAS = 3,       /* a bias on one sensor or input fits better */
    FDI_TWO_FAULTS = 4         /* two faults at once fit better */
} fdi_unknown;

/* Standard-day corrected parameters (jetfdi.corrected): from the fields H,
 * Mach, Tamb and Wf, theta = Tt2 / 288.15 K, delta = Pt2 / 101325 Pa (ISA
 * pressure of H as a piecewise polynomial, isentropic ram) and the corrected
 * fuel flow Wf / (delta sqrt(theta)), with the specification's operations in
 * its order. Defined by libfdi when the model uses them
 * (FDI_USES_STANDARD_DAY); the generated regime lookup may call the second. */
void fdi_standard_day(const fdi_real *field, fdi_real *theta, fdi_real *delta, fdi_real *wfc);
fdi_real fdi_corrected_fuel_flow(const fdi_real *field);

/* One phase: what every method shares (steps 1-3: the fields that must be
 * finite, the widened envelope, the regime lookup), then its methods: which
 * ones (uint8_t: an enum's size is implementation-defined) and their tables,
 * the one of its detection method and, unless it has none, of its isolation
 * method set, every other NULL. */
typedef struct {
    const uint8_t *reads; /* fields that must be finite */
    uint8_t n_reads;
    const fdi_bound *envelope;
    uint8_t n_envelope;
    /* The first regime box (bundle order) holding the snapshot, -1: none;
     * generated as an else-if chain over the boxes' bounds. */
    int8_t (*regime_of)(const fdi_real *field);
    uint8_t n_regimes;
    uint8_t detection; /* fdi_detection_method */
    uint8_t isolation; /* fdi_isolation_method */
    const fdi_egt_models *egt_models;           /* FDI_DETECTION_EGT_MODELS */
    const fdi_residual_vector *residual_vector; /* FDI_DETECTION_RESIDUAL_VECTOR */
    const fdi_fault_tree *fault_tree;           /* FDI_ISOLATION_FAULT_TREE */
    const fdi_signatures *signatures;           /* FDI_ISOLATION_SIGNATURES */
} fdi_phase_model;

#endif /* FDI_TYPES_H */
