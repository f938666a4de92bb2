/*
 * fdi_residual_vector.h - detection method "residual_vector" (issue 15; its
 * code: libfdi/src/fdi_residual_vector.c): its table, what codegen's
 * emit_residual_vector writes for a phase (fdi_phase_model.residual_vector),
 * its part of a phase's state (fdi_phase_state.residual_vector), and what its
 * steps hand to the commit and to isolation by signatures. fdi.h includes
 * it; a firmware includes fdi.h.
 */
#ifndef FDI_RESIDUAL_VECTOR_H
#define FDI_RESIDUAL_VECTOR_H

#include "fdi_model.h"

/* Per regime every watched sensor's healthy reference from the
 * operating-condition inputs, x_n = (x - lo) / span; each term a product of
 * at most FDI_RV_DEGREE (a size of the generated header) x_n; y_hat_s =
 * sum_k weight[s][k] term_k; e_s = (y_s - y_hat_s) / level_s; u = L e with L
 * the whitening factor (lower triangular, packed by rows). The statistic is
 * the sum over components of (sum of u_i over the window)^2 / window, each
 * component's share its contribution; the phase alarms above threshold.
 * With scan set, the sum S(k) is taken over each of the last k = 1 ..
 * window snapshots (fewer while the ring fills) and the statistic is the
 * largest |S(k)|^2 / k, decided from the first snapshot on.
 * Tracked (learn > 0, issue 29): u = L (e - b), b the baseline of e; the
 * first learn snapshots (after fdi_init or fdi_relearn) are its running
 * mean (b += (e - b) / n, no statistic, no alarm), and after them every
 * snapshot that does not alarm moves it by gain (e - b), as it moves the
 * running mean of the references' inputs.
 * A sensor declared failed (fdi_sensor_out, a tracked phase with
 * out_threshold): its reading is not read, its component of e - b is 0 (its
 * baseline stays) and u is taken off the regime's whitening column a of it,
 * u - (a.u / a.a) a: the whitened residual of the sensors left, judged
 * against out_threshold of that sensor (a degree of freedom less).
 * The matched test (tracked, n_matched > 0, no sensor declared failed;
 * jetfdi.methods.residual_vector.matched): once the ring holds
 * matched_window - 1, unless the scan's statistic is above its threshold
 * or the phase is busy (its isolation window open from before: it collects
 * the snapshot whatever it decides), S(matched_window) of the scan
 * projected on each of
 * the regime's directions d_f, each from 0 in index order; the statistic
 * is the square of the largest projection (0 when none is positive: faults
 * are losses), fdi_result.matched; the phase alarms when it is above
 * matched_threshold or the scan's statistic above its threshold. */
typedef struct {
    const fdi_real *lo;        /* per input: the normalisation's min */
    const fdi_real *span;      /* per input: max - min (1 where they are equal) */
    /* Per term its FDI_RV_DEGREE factors, [term * FDI_RV_DEGREE + j]: an input
     * index, in input order, or n_inputs for the factor 1 (a lower degree). */
    const uint8_t *factor;
    const fdi_real *weight;    /* [sensor * n_terms + term] */
    const fdi_real *level;     /* per sensor: e = (y - y_hat) / level */
    const fdi_real *whitening; /* packed lower triangle, row by row */
#if FDI_USES_TRACKER
    /* tracked: the matched test's directions, [fault * n_sensors + sensor]
     * (each fault's unit whitened signature / sqrt(matched_window)); NULL: none */
    const fdi_real *matched;
#endif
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
    uint8_t scan;        /* 1: the scan over the last 1..window snapshots */
    fdi_real threshold;  /* on the statistic (strict) */
    const fdi_residual_vector_regime *regimes; /* per regime box */
#if FDI_USES_TRACKER
    uint16_t learn; /* tracked: the snapshots its baseline learns from; 0: untracked */
    fdi_real gain;  /* tracked: the baseline's move per snapshot that does not alarm */
    /* tracked: per sensor the threshold with it declared failed; NULL: none can be */
    const fdi_real *out_threshold;
    /* tracked: the matched test beside the scan (0 faults: none), off with a
     * sensor declared failed: its faults, window (<= window) and threshold */
    uint8_t n_matched;
    uint8_t matched_window;
    fdi_real matched_threshold;
#endif
} fdi_residual_vector;

#if FDI_USES_RESIDUAL_VECTOR
#if FDI_USES_TRACKER
/* A tracked phase's baseline (fdi_baseline): b of the relative residuals e,
 * per sensor; start, b as the first learning ended (kept by fdi_relearn;
 * started: set); the running mean of the references' inputs (before their
 * normalisation; the corrected ones when the phase corrects); the snapshots
 * learnt since fdi_init or fdi_relearn (up to learn). */
typedef struct {
    fdi_real base[FDI_MAX_SENSORS];
    fdi_real start[FDI_MAX_SENSORS];
    fdi_real inputs[FDI_MAX_RV_INPUTS];
    uint16_t learnt;
    uint8_t started;
    uint8_t out; /* 1 + the sensor (component) declared failed; 0: none */
} fdi_residual_vector_baseline;
#endif

/* Its part of a phase's state: a ring of the last window whitened residual
 * vectors u, a slot per snapshot (ring[slot]: its u, the components in a row,
 * as the scan reads them; head: the slot the next u goes to; count: how many
 * so far, up to the window; fdi_window.h); a tracked phase's baseline. */
typedef struct {
    fdi_real ring[FDI_MAX_RV_WINDOW][FDI_MAX_SENSORS];
#if FDI_USES_TRACKER
    fdi_residual_vector_baseline tracked;
#endif
    uint16_t head;
    uint16_t count;
} fdi_residual_vector_state;

/* Inside libfdi: its operations (fdi_method.h, fdi.c's registry). */
extern const struct fdi_detection_ops fdi_residual_vector_ops;
#endif

/* Inside libfdi: what steps 4-6 hand to the commit, the whitened residual
 * vector u, and the references' inputs before normalisation (isolation by
 * signatures reads both; a member of fdi_detection_pending, fdi_method.h);
 * a tracked phase's e (before its baseline), whether it learns and whether
 * the snapshot alarmed. */
typedef struct {
    fdi_real u[FDI_MAX_SENSORS];
    fdi_real x[FDI_MAX_RV_INPUTS];
#if FDI_USES_TRACKER
    fdi_real e[FDI_MAX_SENSORS];
    fdi_real energy; /* |u|^2 (the scan's S(1)), step 7's */
    uint8_t learning;
    uint8_t alarm;
#endif
} fdi_residual_vector_pending;

#endif /* FDI_RESIDUAL_VECTOR_H */
