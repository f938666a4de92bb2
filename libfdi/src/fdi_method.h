/*
 * fdi_method.h - inside libfdi (not installed, not the API: a firmware
 * includes fdi.h): what a method's file gives fdi.c's shared core, its
 * operations (fdi_detection_ops, fdi_isolation_ops), what the steps hand on
 * (fdi_detection_pending, fdi_isolation_pending), the helpers every file
 * shares, and the order of the steps.
 *
 * The step order. fdi_step (fdi.c) runs the detector specification's steps
 * (jetfdi.detector, the same numbers) on one snapshot in this order; det is
 * the phase's detection method's operations, iso its isolation method's
 * (none: the phase detects only), looked up in fdi.c's registry by
 * fdi_phase_model.detection and .isolation; fdi.c names no method:
 *
 *   -   the state    fdi.c fdi_state_bounded, det->bounded, iso->bounded:
 *                    every index and latch of the phase's state within its
 *                    bounds, else FDI_BAD_STATE; iso->window: whether the
 *                    phase isolates
 *   1   validate     fdi.c fdi_locate: every field the phase reads plausible
 *   2   envelope     fdi.c fdi_locate: inside the widened envelope
 *   3   regime       fdi.c fdi_locate: the phase's generated regime_of
 *   4-6 detection    det->decide: 4 the residuals (beyond FDI_VALUE_LIMIT:
 *                    FDI_MODEL_NONFINITE), 5 the window statistic on the ring
 *                    as it would be after this snapshot (read only), 6 the
 *                    decision; fdi.c: the statistics finite
 *   7   isolation    iso->residuals, while the phase isolates and is detected
 *                    (or alarming now) and not yet isolated, or re-armed (an
 *                    unsettled result) from a snapshot that alarms until the
 *                    window is full (the latches as they were, iso->settled:
 *                    read here, the state is still untouched); one refused
 *                    leaves the snapshot out of the isolation window only;
 *                    then iso->finite on the window's sums
 *   8   commit       det->commit, the detected latch (fdi.c), iso->commit,
 *                    the collected count (fdi.c): only here does the state
 *                    change, every check passed
 *   -   the result   the latches, due when the window is full (fdi.c
 *                    fdi_report), then iso->report
 *   9   walk         fdi_isolate (fdi.c), its own call: once the isolation
 *                    window is full (due), iso->finite on its sums, iso->walk;
 *                    the isolated latch; unless iso->settled, re-armed: a new
 *                    window at the next alarm (signatures: unknown); then
 *                    fdi_report. A window full and not walked takes no more
 *                    snapshots (step 7 skips it).
 *
 * fdi_relearn (fdi.c) checks every phase's state as the first step does,
 * then makes each as fdi_init does but for what its detection method keeps
 * (det->relearn: a tracked baseline; FDI_USES_TRACKER).
 *
 * A method's file (fdi_<method>.c) defines its operations,
 * fdi_<method>_ops, and nothing else with external linkage; its header
 * (include/fdi_<method>.h) its table, its part of the state and its pending.
 * Each file is compiled empty unless the generated header says the model
 * uses the method (FDI_USES_<METHOD>). Every operation is bounded by the
 * table's counts and the generated sizes: no loop depends on the data, none
 * allocates or recurses, and none calls another method's operations.
 */
#ifndef FDI_METHOD_H
#define FDI_METHOD_H

#include "fdi.h"

#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stddef.h>

/* ---- shared by every file of the runtime -------------------------------------- */

#ifdef FDI_DOUBLE
#define FDI_ABS(x) fabs(x)
#else
#define FDI_ABS(x) fabsf(x)
#endif

/* |v| <= limit, false for NaN (a comparison with NaN is false). */
static inline bool fdi_bounded(fdi_real v, fdi_real limit)
{
    return FDI_ABS(v) <= limit;
}

/* Finite: neither NaN nor infinite (no libm call). */
static inline bool fdi_finite(fdi_real v)
{
    return fdi_bounded(v, FDI_K(FLT_MAX, DBL_MAX));
}

/* What a statistic or sum read from a corrupt state is made (a held value no
 * commit can write: beyond FDI_VALUE_LIMIT, or NaN): not finite, so fdi_step
 * refuses the state (FDI_BAD_STATE) before it is reported or committed. */
#define FDI_UNREACHABLE ((fdi_real)INFINITY)

/* 1 when b holds, else 0 (MISRA C:2012 Rule 10.5: no cast of a boolean). */
static inline uint32_t fdi_flag(bool b)
{
    return b ? 1u : 0u;
}

/* Every one of v[0..n) finite. */
static inline bool fdi_all_finite(const fdi_real *v, uint32_t n)
{
    bool ok = true;
    uint32_t i;
    for (i = 0u; i < n; ++i) {
        ok = ok && fdi_finite(v[i]);
    }
    return ok;
}

/* The square root in fdi_real (correctly rounded: IEEE 754, and the M4's VSQRT). */
static inline fdi_real fdi_sqrt(fdi_real x)
{
#ifdef FDI_DOUBLE
    return sqrt(x);
#else
    return sqrtf(x);
#endif
}

#if FDI_USES_TRACKER
/* v (components j .. ns - 1; those before j are untouched) off column j of
 * the packed lower triangle l: v - (a.v / a.a) a, a = l's column j (from
 * row j down), every sum from 0 in row order: a sensor declared failed
 * (residual_vector's step 4, the signatures' walk; fdi.c). ns - j products
 * twice, one division. */
void fdi_off_column(const fdi_real *l, uint32_t ns, uint32_t j, fdi_real *v);
#endif

/* ---- what the steps hand on ------------------------------------------------------ */
/* On fdi_step's stack, filled by one step and read by a later one of the same
 * call: a member per method (its fdi_<method>_pending, in its header), of
 * which a phase uses its own method's. */

/* What steps 4-6 of a detection method hand to its commit and to step 7. */
typedef struct {
    fdi_egt_models_pending egt_models;
    fdi_residual_vector_pending residual_vector;
    /* set by fdi_step before decide: the phase collects this snapshot
     * whatever it decides (its isolation window open from before; a tracked
     * phase's matched test then rests) */
    uint8_t busy;
} fdi_detection_pending;

/* What step 7 of an isolation method hands to its commit. */
typedef struct {
    fdi_fault_tree_pending fault_tree;
    fdi_signatures_pending signatures;
} fdi_isolation_pending;

/* ---- a method's operations ---------------------------------------------------------
 * Each operation gets the phase's tables (pm: its own table is
 * pm-><method>) and, where it reads or writes it, the phase's state (ps: its
 * own part is ps-><method>). fdi.c calls them in the order above. */

/* A detection method. */
typedef struct fdi_detection_ops {
    /* Steps 4-6 in regime `regime` (0 .. pm->n_regimes - 1): the residuals,
     * the statistic and the decision into result (residual, statistic,
     * ready, variant_alarm, contributions, alarm), what the commit needs
     * into p. The state is only read. False: a residual beyond
     * FDI_VALUE_LIMIT (or NaN), the snapshot refused. */
    bool (*decide)(const fdi_phase_model *pm, const fdi_phase_state *ps, const fdi_real *f,
                   int regime, fdi_detection_pending *p, fdi_result *result);
    /* Step 8, its part: its state takes the snapshot's values. */
    void (*commit)(const fdi_phase_model *pm, fdi_phase_state *ps, const fdi_detection_pending *p);
    /* Its part of the state within bounds (rings' heads and counts; a
     * tracked baseline finite). */
    bool (*bounded)(const fdi_phase_model *pm, const fdi_phase_state *ps);
#if FDI_USES_TRACKER
    /* fdi_relearn: the phase's state as fdi_init makes it but for what the
     * method keeps (a tracked baseline, learning anew). NULL: it keeps
     * nothing (fdi.c clears the phase). */
    void (*relearn)(const fdi_phase_model *pm, fdi_phase_state *ps);
    /* fdi_baseline: a tracked phase's baseline into b, start and inputs
     * (each NULL: not written); false, nothing written: the phase is not
     * tracked. NULL: the method tracks nothing. */
    bool (*baseline)(const fdi_phase_model *pm, const fdi_phase_state *ps, fdi_real *b,
                     fdi_real *start, fdi_real *inputs);
    /* fdi_sensor_out: 1 + the component of field among what the phase
     * watches and may be declared failed, 0: it does not watch it, -1: it
     * does but cannot (no out thresholds, or another is out already). */
    int (*can_fail)(const fdi_phase_model *pm, const fdi_phase_state *ps, uint8_t field);
    /* Declare it failed (1 + its component, as can_fail said): the window
     * emptied, the latches and the isolation window cleared (fdi.c clears
     * the phase's own), the baseline kept. */
    void (*fail)(const fdi_phase_model *pm, fdi_phase_state *ps, int component);
    /* Step 1: the field the phase does not read (a sensor declared failed);
     * FDI_N_FIELDS: none. */
    uint8_t (*unread)(const fdi_phase_model *pm, const fdi_phase_state *ps);
#endif
} fdi_detection_ops;

/* An isolation method. */
typedef struct fdi_isolation_ops {
    /* The phase's isolation window in snapshots; 0: it does not isolate (a
     * table missing). */
    uint16_t (*window)(const fdi_phase_model *pm);
    /* Its part of the state within bounds and consistent with the phase's
     * latches (ps->isolated, ps->fault), its reported values finite. */
    bool (*bounded)(const fdi_phase_model *pm, const fdi_phase_state *ps);
    /* Whether an isolated phase's result stands; false: re-armed, a new
     * window opens at the next snapshot that alarms (signatures: unknown). */
    bool (*settled)(const fdi_phase_model *pm, const fdi_phase_state *ps);
    /* Step 7 in regime `regime`, from the snapshot and what the detection
     * handed on (d): the snapshot's part of the window's sums into p.
     * False: refused (a fault index beyond FDI_VALUE_LIMIT times its
     * threshold, or NaN): the snapshot is left out of the isolation window. */
    bool (*residuals)(const fdi_phase_model *pm, const fdi_real *f, int regime,
                      const fdi_detection_pending *d, fdi_isolation_pending *p);
    /* The window's sums as committed values can make them (finite; within
     * what a window of bounded values sums to): a corrupt state's may not be. */
    bool (*finite)(const fdi_phase_model *pm, const fdi_phase_state *ps);
    /* Step 8, its part: the window's sums take the snapshot's. */
    void (*commit)(const fdi_phase_model *pm, fdi_phase_state *ps, const fdi_isolation_pending *p);
    /* Step 9, once the window is full: the walk over the window's means into
     * its state; the fault (FDI_FAULT_NONE when unknown). */
    uint8_t (*walk)(const fdi_phase_model *pm, fdi_phase_state *ps);
    /* The result: once isolated, its walk (path, path_len, means; signatures
     * also severity, margin, unknown, group); nothing before. */
    void (*report)(const fdi_phase_model *pm, const fdi_phase_state *ps, fdi_result *result);
} fdi_isolation_ops;

#endif /* FDI_METHOD_H */
