/*
 * fdi_signatures.h - isolation method "signatures" (issue 16;
 * jetfdi.detector.signatures; its code: libfdi/src/fdi_signatures.c), on the
 * phase's residual_vector detector: its table, what codegen's emit_signatures
 * writes for a phase (fdi_phase_model.signatures), its part of a phase's
 * state (fdi_phase_state.signatures), and what its step 7 hands to the
 * commit. fdi.h includes it; a firmware includes fdi.h.
 */
#ifndef FDI_SIGNATURES_H
#define FDI_SIGNATURES_H

#include "fdi_model.h"

/* Per snapshot of the isolation window the whitened residual u and, in the
 * block of its regime k, [1, x_n] (x_n the references' inputs normalised by
 * lo and span), and |u|^2, are summed; at the walk, per signature f the whitened window
 * signature g = sum_k L_k A_f m_k (m_k the block's mean), its severity s =
 * max(0, g.u / g.g) and residual r = |u - s g|^2; the first signature of
 * least r is the fault. Its alternatives: each watched sensor's bias (column
 * j of L_k, either sign), each input bias (bias_coef, laid out as coef,
 * either sign), each pair of signatures (2 x 2 least squares, both
 * severities > 0; not two of one ambiguity group). "unknown" (fdi_unknown),
 * in this order: unconfirmed when window (|u|^2 - r) < confirm_floor; a bias
 * or two faults when the best alternative's window (r - r_alt) >
 * confirm_floor + the best signature's alternative_share window |u|^2;
 * unexplained when window r > floor + the best signature's unknown_share
 * window |u|^2. On a tracked phase (issue 29) the window also sums |u|^2, and
 * a bias that persists (|u_bar|^2 >= FDI_SIG_PERSISTENCE x the window's mean
 * |u|^2) is named instead: its sensor (or input bias's field, bias_field) and
 * its size. */
typedef struct {
    const fdi_real *lo;     /* per reference input: the normalisation's min; NULL: n_inputs 0 */
    const fdi_real *span;   /* per reference input: max - min (1 where equal) */
    const fdi_real *coef;   /* [(f * n_sensors + sensor) * (1 + n_inputs) + j] */
    const uint8_t *fault;   /* per signature its fdi_fault */
#if FDI_USES_SIG_GROUPS
    const uint8_t *group;   /* per signature 0, or 1 + its ambiguity group; NULL: none */
#endif
    uint8_t n_signatures;
    uint8_t n_inputs;       /* 0: constant signatures, or the references' (3 corrected, 4 not) */
    uint16_t window;        /* the isolation window, in snapshots */
    const fdi_real *unknown_share; /* per signature: of window |u|^2 */
    fdi_real unknown_floor; /* on window r */
    const fdi_real *bias_coef; /* per input bias as coef; NULL when none */
#if FDI_USES_TRACKER
    const uint8_t *bias_field; /* a tracked phase's: per input bias its input's field (fdi_field) */
#endif
    uint8_t n_input_biases;
    fdi_real confirm_floor;     /* on window (|u|^2 - r), and on the alternatives' gain */
    const fdi_real *alternative_share; /* per signature: of window |u|^2 */
} fdi_signatures;

#if FDI_USES_SIGNATURES
/* Its part of a phase's state: the isolation window's sums (u, then per
 * regime [1, x_n], then a tracked phase's |u|^2); once walked, the signature
 * chosen (past them: n_signatures + the sensor, then the input bias, named),
 * its severity (%), the margin, the share of |u|^2 it leaves, why it is
 * "unknown" (0: not), its group and (FDI_USES_TRACKER) the sensor named (1 +
 * its field, 0: none). */
typedef struct {
    fdi_real sums[FDI_MAX_SIG_SUMS];
    fdi_real severity;
    fdi_real margin;
    fdi_real share;
    uint8_t best;
    uint8_t unknown;
    uint8_t group;
#if FDI_USES_TRACKER
    uint8_t sensor;
#endif
} fdi_signatures_state;

/* Inside libfdi: its operations (fdi_method.h, fdi.c's registry). */
extern const struct fdi_isolation_ops fdi_signatures_ops;
#endif

/* Inside libfdi: what step 7 hands to the commit, u, then per regime
 * [1, x_n] (0 but the snapshot's own regime's block), then a tracked phase's
 * |u|^2 (a member of fdi_isolation_pending, fdi_method.h). */
typedef struct {
    fdi_real r[FDI_MAX_SIG_SUMS];
} fdi_signatures_pending;

#endif /* FDI_SIGNATURES_H */
