/*
 * fdi_types.h - what libfdi and the code jetfdi codegen generates share:
 * the real type, the snapshot fields, phases and faults of the snapshot
 * contract (the root DESIGN.md), the statuses and the method identifiers.
 * The tables a generated model is made of are in fdi.h (fdi_phase_model) and
 * in each method's header (include/fdi_<method>.h). A firmware includes
 * fdi.h, not this file.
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
 * fdi_signatures.unknown_share and .alternative_share per signature (arrays).
 * 9: fdi_residual_vector.scan (the scan over the last 1..window snapshots).
 * 10: FDI_USES_RV_SCAN, _RV_WINDOW_SUM, _RV_MEASURED, _RV_CORRECTED (which of
 * residual_vector's statistics and inputs the phases use). 11 (issue 29):
 * residual_vector's tracker (fdi_residual_vector.learn, .gain,
 * FDI_USES_TRACKER; fdi_relearn, fdi_baseline; fdi_result.learning) and a
 * persistent sensor bias named (fdi_signatures.bias_field,
 * FDI_SIG_PERSISTENCE, the window's |u|^2 sum; fdi_result.sensor). 12: a
 * sensor declared failed (fdi_sensor_out; fdi_residual_vector.out_threshold). */
#define FDI_INTERFACE_VERSION 12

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
 * each named in the bundle. A method is its identifier below; its table
 * type, its part of the state and what its steps hand on are in its own
 * header (include/fdi_<method>.h, which fdi.h includes; fdi.h's
 * fdi_phase_model points at its table), its code in libfdi/src/fdi_<method>.c
 * (its operations, fdi_method.h, in fdi.c's registry), its emitter in codegen
 * (jetfdi_codegen.emit_<method>). libfdi/README.md counts the lines another
 * method edits. */

/* A phase's detection method (fdi_phase_model.detection). */
typedef enum {
    FDI_DETECTION_EGT_MODELS = 0,      /* table fdi_phase_model.egt_models */
    FDI_DETECTION_RESIDUAL_VECTOR = 1, /* table fdi_phase_model.residual_vector */
    FDI_N_DETECTION_METHODS            /* how many (fdi.c's registry) */
} fdi_detection_method;

/* A phase's isolation method (fdi_phase_model.isolation). */
typedef enum {
    FDI_ISOLATION_NONE = 0,       /* the phase detects only */
    FDI_ISOLATION_FAULT_TREE = 1, /* table fdi_phase_model.fault_tree */
    FDI_ISOLATION_SIGNATURES = 2, /* table fdi_phase_model.signatures */
    FDI_N_ISOLATION_METHODS       /* how many (fdi.c's registry) */
} fdi_isolation_method;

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

/* One phase's tables (fdi_phases[], the generated header): defined in fdi.h,
 * after the methods' headers, whose tables it points at. */
typedef struct fdi_phase_model fdi_phase_model;

#endif /* FDI_TYPES_H */
