/*
 * fdi.c - the runtime's shared core: the API (fdi_init, fdi_step,
 * fdi_relearn, fdi_model_hash; fdi_baseline when the model tracks), the
 * steps every phase shares (1-3: validate, envelope,
 * regime; the latches, the collected count and the result), the standard-day
 * correction, the state's checks, and the registry of the methods'
 * operations (fdi_detections, fdi_isolations: one line per method), through
 * which it calls the phase's methods in their files; nothing here names a
 * method otherwise. fdi_step runs the detector specification's steps in the
 * order fdi_method.h states.
 *
 * Cost of the core per step: at most FDI_N_FIELDS plausibility tests, the
 * phase's envelope bounds and its regime lookup (each tested on every call),
 * a few comparisons per variant and tree level for the state's checks; each
 * method's file says its own. No loop depends on the data.
 */
#include "fdi_method.h"

#include <string.h>

/* Within the envelope bound [lo, hi]; NaN is not. */
static bool fdi_inside(fdi_real x, const fdi_bound *b)
{
    return (x >= b->lo) && (x <= b->hi);
}

#if FDI_USES_STANDARD_DAY
/* ---- standard-day corrected parameters (jetfdi.corrected) ------------------- */

/* c[n-1] x^(n-1) + ... + c[0], by Horner's rule from the top: n - 1 steps. */
static fdi_real fdi_horner(const fdi_real *c, uint32_t n, fdi_real x)
{
    fdi_real acc = c[n - 1u];
    uint32_t i;
    for (i = n - 1u; i > 0u; --i) {
        acc = (acc * x) + c[i - 1u];
    }
    return acc;
}

/* fdi_types.h: theta, delta and the corrected fuel flow; about 30 flops and
 * two square roots. */
void fdi_standard_day(const fdi_real *field, fdi_real *theta, fdi_real *delta, fdi_real *wfc)
{
    /* The ISA pressure ratio of the pressure altitude, per piece the
     * coefficients of x^0 .. x^d in x = (H - lo) / (hi - lo): [-1000, 11000] m
     * and [11000, 20000] m. The same numbers as jetfdi.corrected
     * (test_one_source.py), double literals rounded to fdi_real as the
     * specification rounds them. */
    static const fdi_real fdi_isa_troposphere[7] = {
        (fdi_real)1.124392721496765,     (fdi_real)-1.56441370849323,
        (fdi_real)0.8812502090060604,    (fdi_real)-0.25318412187171657,
        (fdi_real)0.037802123963073135,  (fdi_real)-0.0025179224049311916,
        (fdi_real)3.156742997130689e-05,
    };
    static const fdi_real fdi_isa_stratosphere[8] = {
        (fdi_real)0.22336086575207004,   (fdi_real)-0.31699274499473357,
        (fdi_real)0.22493296619202752,   (fdi_real)-0.10637475579856479,
        (fdi_real)0.03761746188527187,   (fdi_real)-0.010420030569966583,
        (fdi_real)0.0021655969775452246, (fdi_real)-0.0002565237031001821,
    };
    const fdi_real h = field[FDI_H_M];
    const fdi_real m = field[FDI_MACH];
    const fdi_real ram = (fdi_real)1 + (((fdi_real)0.2 * m) * m);
    const fdi_real th = (field[FDI_TAMB_K] * ram) / (fdi_real)288.15;
    const fdi_real ram35 = ((ram * ram) * ram) * fdi_sqrt(ram);
    const fdi_real *piece = fdi_isa_troposphere; /* the piece of h, one Horner loop */
    uint32_t n = 7u;
    fdi_real x;
    fdi_real p;
    if (h <= (fdi_real)11000) {
        x = (h - (fdi_real)-1000) / (fdi_real)12000;
    } else {
        piece = fdi_isa_stratosphere;
        n = 8u;
        x = (h - (fdi_real)11000) / (fdi_real)9000;
    }
    p = fdi_horner(piece, n, x);
    *theta = th;
    *delta = p * ram35;
    *wfc = field[FDI_WF_KGPS] / ((p * ram35) * fdi_sqrt(th));
}

fdi_real fdi_corrected_fuel_flow(const fdi_real *field)
{
    fdi_real theta;
    fdi_real delta;
    fdi_real wfc;
    fdi_standard_day(field, &theta, &delta, &wfc);
    return wfc;
}
#endif /* FDI_USES_STANDARD_DAY */


#if FDI_USES_TRACKER
void fdi_off_column(const fdi_real *l, uint32_t ns, uint32_t j, fdi_real *v)
{
    const uint32_t first = ((j * (j + 1u)) / 2u) + j; /* row j's entry j */
    fdi_real aa = (fdi_real)0;
    fdi_real av = (fdi_real)0;
    fdi_real s;
    uint32_t at = first; /* row i's entry j; row i + 1's is i + 1 later */
    uint32_t i;
    for (i = j; i < ns; ++i) {
        aa += l[at] * l[at];
        av += l[at] * v[i];
        at += i + 1u;
    }
    s = av / aa;
    at = first;
    for (i = j; i < ns; ++i) {
        v[i] = v[i] - (s * l[at]);
        at += i + 1u;
    }
}
#endif

/* Steps 1-3: validate (finite fields), envelope, regime; the box index or -1.
 * The first two are accumulated without early exits: every field and bound
 * is tested on every call (the same work for good and bad snapshots, and
 * fewer branches than stopping at the first failure). */
static fdi_status fdi_locate(const fdi_phase_model *pm, const fdi_real *f, int *regime,
                             uint8_t unread)
{
    /* Per field (fdi_field order) its plausible range, SI units: outside is a
     * dead sensor or a unit mix-up (an EGT of 0 K), refused as FDI_INVALID_INPUT
     * in step 1 as the host's CSV reader refuses it (jetfdi.snapshots.PLAUSIBLE;
     * tests/python/test_one_source.py holds the two equal). */
    static const fdi_real fdi_plausible[FDI_N_FIELDS][2] = {
        {FDI_K(-1000.0f, -1000.0), FDI_K(25000.0f, 25000.0)},       /* H_m */
        {FDI_K(0.0f, 0.0), FDI_K(1.5f, 1.5)},                       /* Mach */
        {FDI_K(150.0f, 150.0), FDI_K(350.0f, 350.0)},               /* Tamb_K */
        {FDI_K(0.0f, 0.0), FDI_K(50.0f, 50.0)},                     /* Wf_kgps */
        {FDI_K(0.0f, 0.0), FDI_K(100000.0f, 100000.0)},             /* N1_rpm */
        {FDI_K(0.0f, 0.0), FDI_K(100000.0f, 100000.0)},             /* N2_rpm */
        {FDI_K(100.0f, 100.0), FDI_K(3000.0f, 3000.0)},             /* T_lpc_K */
        {FDI_K(1000.0f, 1000.0), FDI_K(20000000.0f, 20000000.0)},   /* P_lpc_Pa */
        {FDI_K(100.0f, 100.0), FDI_K(3000.0f, 3000.0)},             /* T_hpc_K */
        {FDI_K(1000.0f, 1000.0), FDI_K(20000000.0f, 20000000.0)},   /* P_hpc_Pa */
        {FDI_K(100.0f, 100.0), FDI_K(3000.0f, 3000.0)},             /* T_hpt_K */
        {FDI_K(1000.0f, 1000.0), FDI_K(20000000.0f, 20000000.0)},   /* P_hpt_Pa */
        {FDI_K(100.0f, 100.0), FDI_K(3000.0f, 3000.0)},             /* T_lpt_K */
        {FDI_K(1000.0f, 1000.0), FDI_K(20000000.0f, 20000000.0)},   /* P_lpt_Pa */
    };
    fdi_status st = FDI_OK;
    uint32_t implausible = 0u;
    uint32_t outside = 0u;
    const uint32_t n_reads = pm->n_reads;
    const uint32_t n_envelope = pm->n_envelope;
    uint32_t i;
    *regime = -1;
    for (i = 0u; i < n_reads; ++i) { /* false for NaN too, and +-Inf is outside */
        const uint8_t k = pm->reads[i];
        const fdi_real x = f[k];
        bool plausible = (x >= fdi_plausible[k][0]) && (x <= fdi_plausible[k][1]);
#if FDI_USES_TRACKER
        plausible = plausible || (k == unread); /* a sensor declared failed: not read */
#endif
        implausible |= plausible ? 0u : 1u;
    }
#if !FDI_USES_TRACKER
    (void)unread;
#endif
    for (i = 0u; i < n_envelope; ++i) {
        const fdi_bound *b = &pm->envelope[i];
        outside |= fdi_inside(f[b->field], b) ? 0u : 1u;
    }
    if (implausible != 0u) {
        st = FDI_INVALID_INPUT;
    } else if (outside != 0u) {
        st = FDI_OUT_OF_ENVELOPE;
    } else {
        *regime = (int)pm->regime_of(f);
        if ((*regime < 0) || (*regime >= (int)pm->n_regimes)) {
            st = FDI_OUT_OF_ENVELOPE;
        }
    }
    return st;
}

/* ---- the registry ------------------------------------------------------------------ */
/* Each method's operations (fdi_method.h) by its identifier (fdi_types.h), one
 * line per method, present when the model uses it (the generated header's
 * FDI_USES_<METHOD>; its file is compiled empty otherwise). A phase whose
 * method has none here (FDI_ISOLATION_NONE; a method the build does not
 * compile) detects nothing (FDI_MODEL_NONFINITE) or isolates nothing. */

/* The phase's detection method's operations; NULL: none in this build. */
static const fdi_detection_ops *fdi_detection_of(const fdi_phase_model *pm)
{
    static const fdi_detection_ops *const fdi_detections[FDI_N_DETECTION_METHODS] = {
#if FDI_USES_EGT_MODELS
        [FDI_DETECTION_EGT_MODELS] = &fdi_egt_models_ops,
#endif
#if FDI_USES_RESIDUAL_VECTOR
        [FDI_DETECTION_RESIDUAL_VECTOR] = &fdi_residual_vector_ops,
#endif
    };
    return (pm->detection < (uint8_t)FDI_N_DETECTION_METHODS) ? fdi_detections[pm->detection]
                                                              : NULL;
}

/* The phase's isolation method's operations; NULL: it does not isolate. */
static const fdi_isolation_ops *fdi_isolation_of(const fdi_phase_model *pm)
{
    static const fdi_isolation_ops *const fdi_isolations[FDI_N_ISOLATION_METHODS] = {
        [FDI_ISOLATION_NONE] = NULL, /* the phase detects only */
#if FDI_USES_FAULT_TREE
        [FDI_ISOLATION_FAULT_TREE] = &fdi_fault_tree_ops,
#endif
#if FDI_USES_SIGNATURES
        [FDI_ISOLATION_SIGNATURES] = &fdi_signatures_ops,
#endif
    };
    return (pm->isolation < (uint8_t)FDI_N_ISOLATION_METHODS) ? fdi_isolations[pm->isolation]
                                                              : NULL;
}

/* ---- the state's bounds ------------------------------------------------------------ */

/* Every index and latch fdi_step reads from a phase's state within its
 * bounds (rings' heads and counts, the isolation window's count, the
 * tree's path, the signature chosen and its codes), the latches consistent
 * with each other and the reported values finite: a state corrupted by a
 * stray write or an upset bit is refused before anything is read through
 * it. Rings and window sums are not read here (the steps that read them
 * test them as they go): a value beyond what any committed one reaches
 * (every committed value is within FDI_VALUE_LIMIT, a window sum within
 * that times the window) or NaN makes the statistic FDI_UNREACHABLE (the
 * statistics' test in fdi_step) or fails the isolation's finite, and is
 * refused there as FDI_BAD_STATE, never taken as an alarm. The methods'
 * parts are their operations' bounded. Cost: a few comparisons per variant
 * and tree level. */
static bool fdi_state_bounded(const fdi_phase_model *pm, const fdi_phase_state *ps,
                              const fdi_detection_ops *det, const fdi_isolation_ops *iso,
                              uint16_t window)
{
    /* each term 1 when out of bounds; OR-ed, not branched: one test at the end */
    uint32_t bad = fdi_flag(ps->detected > 1u) | fdi_flag(ps->isolated > ps->detected) |
                   fdi_flag(ps->fault >= (uint8_t)FDI_N_FAULTS) |
                   fdi_flag(ps->collected > window) |
                   fdi_flag((ps->isolated == 0u) && (ps->fault != (uint8_t)FDI_FAULT_NONE));
    if (det != NULL) {
        bad |= fdi_flag(!det->bounded(pm, ps));
    }
    if (iso != NULL) {
        bad |= fdi_flag(!iso->bounded(pm, ps));
    }
    return bad == 0u;
}

/* A phase's methods (the registry), its isolation window (0: it does not
 * isolate) and whether the state is this model's and phase p's part of it
 * within bounds (fdi_state_bounded): what every call checks before it reads
 * a phase's state. */
static bool fdi_phase_checked(const fdi_state *state, uint32_t p, const fdi_phase_model *pm,
                              const fdi_detection_ops **det, const fdi_isolation_ops **iso,
                              uint16_t *window)
{
    bool ok = false;
    *det = fdi_detection_of(pm);
    *iso = fdi_isolation_of(pm);
    *window = (*iso != NULL) ? (*iso)->window(pm) : 0u;
    if (state->model != (uint32_t)FDI_MODEL_HASH32) {
        /* another model's, or never made by fdi_init */
    } else {
        ok = fdi_state_bounded(pm, &state->phase[p], *det, *iso, *window);
    }
    return ok;
}

/* The calls that name a phase (fdi_isolate, fdi_baseline): FDI_UNKNOWN_PHASE
 * for one out of range or without a model, FDI_BAD_STATE where
 * fdi_phase_checked refuses the state, else FDI_OK with the phase's model,
 * methods and isolation window. */
static fdi_status fdi_phase_at(const fdi_state *state, int32_t phase, const fdi_phase_model **pm,
                               const fdi_detection_ops **det, const fdi_isolation_ops **iso,
                               uint16_t *window)
{
    fdi_status st = FDI_UNKNOWN_PHASE;
    *pm = ((phase >= 0) && (phase < (int32_t)FDI_N_PHASE_IDS)) ? fdi_phases[phase] : NULL;
    if (*pm != NULL) {
        st = fdi_phase_checked(state, (uint32_t)phase, *pm, det, iso, window) ? FDI_OK
                                                                             : FDI_BAD_STATE;
    }
    return st;
}

/* The phase's isolation window full and not yet walked (fdi_isolate's to
 * do): the first window (not isolated), or a re-armed one (isolated, its
 * last walk unsettled: a settled walk leaves its window full). */
static bool fdi_due(const fdi_phase_model *pm, const fdi_phase_state *ps,
                    const fdi_isolation_ops *iso, uint16_t window)
{
    return (iso != NULL) && (window != 0u) && (ps->collected == window) &&
           ((ps->isolated == 0u) || !iso->settled(pm, ps));
}

/* The phase's latches and isolation into result (fdi_step, fdi_isolate). */
static void fdi_report(const fdi_phase_model *pm, const fdi_phase_state *ps,
                       const fdi_isolation_ops *iso, uint16_t window, fdi_result *result)
{
    result->detected = ps->detected;
    result->collected = ps->collected;
    result->isolated = ps->isolated;
    result->fault = ps->fault;
    result->due = fdi_due(pm, ps, iso, window) ? 1u : 0u;
    if (iso != NULL) {
        iso->report(pm, ps, result);
    }
}

/* ---- the API -------------------------------------------------------------------- */

fdi_status fdi_init(fdi_state *state)
{
    fdi_status st = FDI_BAD_ARGUMENT;
    if (state != NULL) {
        (void)memset(state, 0, sizeof(*state));
        state->model = (uint32_t)FDI_MODEL_HASH32;
        st = FDI_OK;
    }
    return st;
}

const char *fdi_model_hash(void)
{
    return FDI_MODEL_HASH;
}

fdi_status fdi_step(fdi_state *state, const fdi_snapshot *snapshot, fdi_result *result)
{
    /* What a step reports before (and unless) it succeeds: all zero, no
     * regime. Copied as a struct: a few moves, not a library call. */
    static const fdi_result fdi_no_result = {.status = FDI_OK, .regime = -1};
    fdi_status st = FDI_OK;
    const fdi_phase_model *pm = NULL;
    const fdi_detection_ops *det = NULL; /* the phase's methods (the registry) */
    const fdi_isolation_ops *iso = NULL;
    uint16_t window = 0u; /* the phase's isolation window; 0: it does not isolate */
    fdi_phase_state *ps = NULL;
    fdi_detection_pending detection;
    fdi_isolation_pending isolation;
    int regime = -1;
    bool collecting = false;

    if ((state == NULL) || (snapshot == NULL) || (result == NULL)) {
        st = FDI_BAD_ARGUMENT;
    } else if ((snapshot->phase < 0) || (snapshot->phase >= (int32_t)FDI_N_PHASE_IDS)) {
        st = FDI_UNKNOWN_PHASE;
    } else {
        pm = fdi_phases[snapshot->phase];
        ps = &state->phase[snapshot->phase];
        st = (pm == NULL) ? FDI_UNKNOWN_PHASE : FDI_OK;
    }
    if ((st == FDI_OK) &&
        !fdi_phase_checked(state, (uint32_t)snapshot->phase, pm, &det, &iso, &window)) {
        st = FDI_BAD_STATE;
    }
    if (result != NULL) {
        *result = fdi_no_result;
    }
    if (st == FDI_OK) { /* steps 1-3 */
        uint8_t unread = (uint8_t)FDI_N_FIELDS; /* a sensor declared failed (fdi_sensor_out) */
#if FDI_USES_TRACKER
        if ((det != NULL) && (det->unread != NULL)) {
            unread = det->unread(pm, ps);
        }
#endif
        st = fdi_locate(pm, snapshot->field, &regime, unread);
    }
    if (st == FDI_OK) { /* busy: step 7 below takes the snapshot whatever it decides */
        bool busy = false;
        if ((iso != NULL) && (ps->collected < window)) { /* (window 0: never) */
            if (ps->isolated == 0u) { /* the first window, open since the first alarm */
                busy = ps->detected != 0u;
            } else { /* a re-armed one, open since its first snapshot */
                busy = (ps->collected != 0u) && !iso->settled(pm, ps);
            }
        }
        detection.busy = busy ? 1u : 0u;
    }
    if ((st == FDI_OK) && /* steps 4-6, by the phase's detection method */
        ((det == NULL) || !det->decide(pm, ps, snapshot->field, regime, &detection, result))) {
        st = FDI_MODEL_NONFINITE;
    }
    if ((st == FDI_OK) && !fdi_all_finite(result->statistic, (uint32_t)FDI_MAX_VARIANTS)) {
        st = FDI_BAD_STATE; /* only a corrupt ring makes a statistic of bounded values so */
    }
    /* Step 7, by the phase's isolation method: once detected (or alarming
     * now) and until a result settles (open: iso is not NULL); after an
     * unsettled one (re-armed: isolated, not settled) a window opens at a
     * snapshot that alarms and collects until full. The latches as they
     * were: nothing has written the state yet. */
    if ((st == FDI_OK) && (iso != NULL) && (window != 0u) && (ps->collected < window)) {
        /* the phase isolates, its window not full (full: fdi_isolate walks it) */
        const bool alarm = result->alarm != 0u;
        if (ps->isolated == 0u) { /* the first window: from the first alarm on */
            collecting = alarm || (ps->detected != 0u);
        } else if (!iso->settled(pm, ps)) { /* re-armed: opens at an alarm, then fills */
            collecting = alarm || (ps->collected != 0u);
        } else {
            /* a settled result: no more isolation */
        }
    }
    if (collecting && !iso->residuals(pm, snapshot->field, regime, &detection, &isolation)) {
        collecting = false; /* not the isolation window's; detection takes it still */
    }
    if (collecting && (st == FDI_OK) && !iso->finite(pm, ps)) {
        st = FDI_BAD_STATE; /* likewise the isolation window's sums */
    }
    if (st == FDI_OK) {
        /* Step 8: commit; every check has passed. */
        det->commit(pm, ps, &detection);
        if (result->alarm != 0u) {
            ps->detected = 1u;
        }
        if (collecting) { /* full: step 9 is fdi_isolate's (result->due) */
            iso->commit(pm, ps, &isolation);
            ps->collected = (uint16_t)(ps->collected + 1u);
        }
        result->regime = (int8_t)regime;
        fdi_report(pm, ps, iso, window, result);
    } else if (result != NULL) {
        *result = fdi_no_result;
    } else {
        /* a NULL result: nothing to report */
    }
    if (result != NULL) {
        result->status = st;
    }
    return st;
}

fdi_status fdi_isolate(fdi_state *state, int32_t phase, fdi_result *result)
{
    fdi_status st = FDI_BAD_ARGUMENT;
    const fdi_phase_model *pm = NULL;
    const fdi_detection_ops *det = NULL;
    const fdi_isolation_ops *iso = NULL;
    uint16_t window = 0u;
    if ((state != NULL) && (result != NULL)) {
        st = fdi_phase_at(state, phase, &pm, &det, &iso, &window);
    }
    if (st == FDI_OK) {
        fdi_phase_state *ps = &state->phase[phase];
        const bool due = fdi_due(pm, ps, iso, window);
        if (due && !iso->finite(pm, ps)) {
            st = FDI_BAD_STATE; /* the window's sums as no committed values make them */
        } else {
            if (due) { /* step 9: the walk */
                ps->fault = iso->walk(pm, ps);
                ps->isolated = 1u;
                if (!iso->settled(pm, ps)) { /* re-armed: a new window at the next alarm */
                    ps->collected = 0u;
                }
            }
            fdi_report(pm, ps, iso, window, result);
        }
    }
    return st;
}

fdi_status fdi_relearn(fdi_state *state)
{
    fdi_status st = FDI_BAD_ARGUMENT;
    const fdi_detection_ops *det = NULL;
    const fdi_isolation_ops *iso = NULL;
    uint16_t window = 0u;
    uint32_t p;
    if (state != NULL) {
        st = FDI_OK;
    }
    for (p = 0u; (st == FDI_OK) && (p < (uint32_t)FDI_N_PHASE_IDS); ++p) { /* all, or none */
        const fdi_phase_model *pm = fdi_phases[p];
        if ((pm != NULL) && !fdi_phase_checked(state, p, pm, &det, &iso, &window)) {
            st = FDI_BAD_STATE;
        }
    }
#if FDI_USES_TRACKER
    for (p = 0u; (st == FDI_OK) && (p < (uint32_t)FDI_N_PHASE_IDS); ++p) {
        /* as fdi_init makes it, but for what its detection method keeps */
        const fdi_phase_model *pm = fdi_phases[p];
        det = (pm != NULL) ? fdi_detection_of(pm) : NULL;
        if ((det != NULL) && (det->relearn != NULL)) {
            det->relearn(pm, &state->phase[p]);
        } else {
            (void)memset(&state->phase[p], 0, sizeof(state->phase[p]));
        }
    }
#else
    if (st == FDI_OK) { /* nothing kept: every phase as fdi_init makes it */
        (void)memset(state->phase, 0, sizeof(state->phase));
    }
#endif
    return st;
}

#if FDI_USES_TRACKER
fdi_status fdi_sensor_out(fdi_state *state, int32_t field)
{
    fdi_status st = FDI_BAD_ARGUMENT;
    const fdi_detection_ops *det = NULL;
    const fdi_isolation_ops *iso = NULL;
    uint16_t window = 0u;
    uint32_t watched = 0u; /* phases that watch the field and may declare it */
    uint32_t p;
    if ((state != NULL) && (field >= 0) && (field < (int32_t)FDI_N_FIELDS)) {
        st = FDI_OK;
    }
    for (p = 0u; (st == FDI_OK) && (p < (uint32_t)FDI_N_PHASE_IDS); ++p) { /* all, or none */
        const fdi_phase_model *pm = fdi_phases[p];
        if (pm == NULL) {
            /* no detector for the phase */
        } else if (!fdi_phase_checked(state, p, pm, &det, &iso, &window)) {
            st = FDI_BAD_STATE;
        } else if ((det != NULL) && (det->can_fail != NULL)) {
            const int at = det->can_fail(pm, &state->phase[p], (uint8_t)field);
            if (at < 0) {
                st = FDI_BAD_ARGUMENT; /* watched, but it cannot be declared failed */
            } else if (at > 0) {
                ++watched;
            } else {
                /* the phase does not watch it */
            }
        } else {
            /* its method declares nothing failed */
        }
    }
    if ((st == FDI_OK) && (watched == 0u)) {
        st = FDI_BAD_ARGUMENT; /* no phase watches it */
    }
    for (p = 0u; (st == FDI_OK) && (p < (uint32_t)FDI_N_PHASE_IDS); ++p) {
        const fdi_phase_model *pm = fdi_phases[p];
        det = (pm != NULL) ? fdi_detection_of(pm) : NULL;
        if ((det != NULL) && (det->can_fail != NULL)) {
            const int at = det->can_fail(pm, &state->phase[p], (uint8_t)field);
            if (at > 0) { /* its latches and isolation window cleared, then its own part */
                fdi_phase_state *ps = &state->phase[p];
                ps->collected = 0u;
                ps->detected = 0u;
                ps->isolated = 0u;
                ps->fault = (uint8_t)FDI_FAULT_NONE;
#if FDI_USES_SIGNATURES
                (void)memset(&ps->signatures, 0, sizeof(ps->signatures));
#endif
                det->fail(pm, ps, at);
            }
        }
    }
    return st;
}

fdi_status fdi_baseline(const fdi_state *state, int32_t phase, fdi_real *b, fdi_real *start,
                        fdi_real *inputs)
{
    fdi_status st = FDI_BAD_ARGUMENT;
    const fdi_phase_model *pm = NULL;
    const fdi_detection_ops *det = NULL;
    const fdi_isolation_ops *iso = NULL;
    uint16_t window = 0u;
    if (state != NULL) {
        st = fdi_phase_at(state, phase, &pm, &det, &iso, &window);
    }
    if ((st == FDI_OK) && ((det == NULL) || (det->baseline == NULL) ||
                           !det->baseline(pm, &state->phase[phase], b, start, inputs))) {
        st = FDI_UNKNOWN_PHASE; /* no tracked detector for the phase */
    }
    return st;
}
#endif
