/*
 * fdi_method.h - inside libfdi (not installed, not the API: a firmware
 * includes fdi.h): what fdi.c's shared core calls in each method's file,
 * the helpers they all share, and the order of the steps.
 *
 * The step order. fdi_step (fdi.c) runs the detector specification's steps
 * (jetfdi.detector, the same numbers) on one snapshot in this order; a
 * <detection> function is the phase's detection method's (egt_models in
 * fdi_egt_models.c, residual_vector in fdi_residual_vector.c), an
 * <isolation> one its isolation method's (fault_tree in fdi_fault_tree.c,
 * signatures in fdi_signatures.c), called by fdi.c's dispatch
 * (fdi_detection_*, fdi_isolation_*) on fdi_phase_model.detection and
 * .isolation:
 *
 *   -   the state    fdi.c fdi_state_bounded and fdi_<method>_bounded: every
 *                    index and latch of the phase's state within its bounds,
 *                    else FDI_BAD_STATE
 *   1   validate     fdi.c fdi_locate: every field the phase reads plausible
 *   2   envelope     fdi.c fdi_locate: inside the widened envelope
 *   3   regime       fdi.c fdi_locate: the phase's generated regime_of
 *   4-6 detection    fdi_<detection>_decide: 4 the residuals (beyond
 *                    FDI_VALUE_LIMIT: FDI_MODEL_NONFINITE), 5 the window
 *                    statistic on the ring as it would be after this
 *                    snapshot (read only), 6 the decision
 *   7   isolation    fdi_<isolation>_residuals, while the phase isolates and
 *                    is detected (or alarming now) and not yet isolated; one
 *                    refused leaves the snapshot out of the isolation window
 *                    only; then fdi_<isolation>_finite on the window's sums
 *   8   commit       fdi_<detection>_commit, the detected latch (fdi.c),
 *                    fdi_<isolation>_commit, the collected count (fdi.c):
 *                    only here does the state change, every check passed
 *   9   walk         fdi_<isolation>_walk, once the isolation window is full
 *                    (signatures: an unconfirmed result starts a new window)
 *   -   the result   the latches (fdi.c), then fdi_<isolation>_report
 *
 * Each method's file is compiled empty unless the generated header says the
 * model uses it (FDI_USES_<METHOD>), and so is its part here; its table,
 * state and what its steps hand to the commit (fdi_<method>_pending) are in
 * its header (include/fdi_<method>.h). Every function below is bounded by
 * the table's counts and the generated sizes: no loop depends on the data,
 * none allocates or recurses.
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

/* ---- what the steps hand on ------------------------------------------------------ */
/* On fdi_step's stack, filled by one step and read by a later one of the same
 * call: a member per method (its fdi_<method>_pending, in its header), of
 * which a phase uses its own method's. */

/* What steps 4-6 of a detection method hand to its commit and to step 7. */
typedef struct {
    fdi_egt_models_pending egt_models;
    fdi_residual_vector_pending residual_vector;
} fdi_detection_pending;

/* What step 7 of an isolation method hands to its commit. */
typedef struct {
    fdi_fault_tree_pending fault_tree;
    fdi_signatures_pending signatures;
} fdi_isolation_pending;

/* ---- detection method "egt_models" (fdi_egt_models.c) ------------------------- */
#if FDI_USES_EGT_MODELS

/* Steps 4-6 in regime `regime`: per variant r = EGT - its model, z = r /
 * scale (result->residual), then once its window would be full with z the
 * window mean (result->statistic, ->ready) and its alarm, |mean| above the
 * threshold (->variant_alarm); result->alarm: any variant. The state is only
 * read. False: a z beyond FDI_VALUE_LIMIT (or NaN), the snapshot refused. */
bool fdi_egt_models_decide(const fdi_egt_models *dm, uint8_t n_regimes,
                           const fdi_egt_models_state *ds, const fdi_real *f, int regime,
                           fdi_egt_models_pending *p, fdi_result *result);

/* Step 8, its part: each variant's ring takes its z. */
void fdi_egt_models_commit(const fdi_egt_models *dm, fdi_egt_models_state *ds,
                           const fdi_egt_models_pending *p);

/* Every ring's head and count within its window. */
bool fdi_egt_models_bounded(const fdi_egt_models *dm, const fdi_egt_models_state *ds);
#endif

/* ---- detection method "residual_vector" (fdi_residual_vector.c) --------------- */
#if FDI_USES_RESIDUAL_VECTOR

/* Steps 4-6 in regime `regime`: u = L e of every sensor's relative residual
 * e from its reference; once the window would be full with u, per component
 * its window sum squared over the window (result->contributions), their sum
 * the statistic (->statistic[0], ->ready[0]), the alarm statistic >
 * threshold (->variant_alarm[0], ->alarm). The state is only read. False: a
 * component of u beyond FDI_VALUE_LIMIT (or NaN), the snapshot refused. */
bool fdi_residual_vector_decide(const fdi_residual_vector *rm,
                                const fdi_residual_vector_state *rs, const fdi_real *f,
                                int regime, fdi_residual_vector_pending *p, fdi_result *result);

/* Step 8, its part: each component's ring takes its u_i. */
void fdi_residual_vector_commit(const fdi_residual_vector *rm, fdi_residual_vector_state *rs,
                                const fdi_residual_vector_pending *p);

/* The rings' head and count within the window. */
bool fdi_residual_vector_bounded(const fdi_residual_vector *rm,
                                 const fdi_residual_vector_state *rs);
#endif

/* ---- isolation method "fault_tree" (fdi_fault_tree.c) ------------------------- */
#if FDI_USES_FAULT_TREE

/* Step 7: every node's R_i = F_i - healthy mean. False: one beyond
 * FDI_VALUE_LIMIT times its node's threshold (or NaN). */
bool fdi_fault_tree_residuals(const fdi_fault_tree *tm, const fdi_real *f,
                              fdi_fault_tree_pending *p);

/* Step 8, its part: each node's window sum takes its R_i. */
void fdi_fault_tree_commit(const fdi_fault_tree *tm, fdi_fault_tree_state *ts,
                           const fdi_fault_tree_pending *p);

/* Step 9: the walk from the root over the window means, at most
 * FDI_MAX_DEPTH levels, into the state (path, means); the fault of the leaf
 * it ends in. */
uint8_t fdi_fault_tree_walk(const fdi_fault_tree *tm, fdi_fault_tree_state *ts);

/* The walk into the result: the visited nodes and their means. */
void fdi_fault_tree_report(const fdi_fault_tree_state *ts, fdi_result *result);

/* The window's node sums finite (a corrupt state's may not be). */
bool fdi_fault_tree_finite(const fdi_fault_tree *tm, const fdi_fault_tree_state *ts);

/* The path within the tree and consistent with the phase's latches
 * (ps->isolated, ps->fault), its means finite. */
bool fdi_fault_tree_bounded(const fdi_fault_tree *tm, const fdi_phase_state *ps);
#endif

/* ---- isolation method "signatures" (fdi_signatures.c) ------------------------- */
#if FDI_USES_SIGNATURES

/* Step 7, from the detector's step 4 (rv: u and the references' inputs);
 * nothing to refuse (u is bounded, the inputs plausible). */
void fdi_signatures_residuals(const fdi_signatures *sg, const fdi_residual_vector *rm,
                              uint8_t n_regimes, const fdi_residual_vector_pending *rv,
                              int regime, fdi_signatures_pending *p);

/* Step 8, its part: the window's sums take the snapshot's. */
void fdi_signatures_commit(const fdi_residual_vector *rm, const fdi_signatures *sg,
                           uint8_t n_regimes, fdi_signatures_state *ss,
                           const fdi_signatures_pending *p);

/* Step 9: every signature's fit to the window means, the first of least
 * residual, its severity, the margin, the best alternative (a sensor or
 * input bias, two faults) and "unknown" (ss->unknown, fdi_unknown); the
 * fault, FDI_FAULT_NONE when unknown. An unconfirmed result (FDI_UNCONFIRMED)
 * also clears the window's sums: a new window from the next snapshot. */
uint8_t fdi_signatures_walk(const fdi_signatures *sg, const fdi_residual_vector *rm,
                            uint8_t n_regimes, fdi_signatures_state *ss);

/* Once isolated, the walk into the result: the signature chosen (path, one
 * long), the share of |u|^2 it leaves (means), severity, margin, unknown and
 * the ambiguity group. */
void fdi_signatures_report(const fdi_signatures_state *ss, uint8_t isolated,
                           fdi_result *result);

/* The window's sums each within what a window of committed values can sum
 * to, FDI_VALUE_LIMIT x window (every committed u is bounded by it, every
 * input block by its plausible range), so the walk's products stay finite. */
bool fdi_signatures_finite(const fdi_signatures *sg, const fdi_signatures_state *ss);

/* The signature chosen and its codes within bounds and consistent with the
 * phase's latches (ps->isolated, ps->fault), its reported values finite. */
bool fdi_signatures_bounded(const fdi_signatures *sg, const fdi_phase_state *ps);
#endif

#endif /* FDI_METHOD_H */
