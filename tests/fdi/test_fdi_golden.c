/* test_fdi_golden.c - libfdi on the host against the golden vectors of the
 * generated model (built twice by make: float and -DFDI_DOUBLE). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "fdi.h"
#include "fdi_golden.h"
#include "golden_check.h"

static void test_golden_parity(void **unused)
{
    golden_report rep;
    (void)unused;
    golden_check(&rep);
    printf("golden (%s): %lu rows, %lu compared, %lu of %lu values exact, worst %.3g of tolerance,"
           " %lu near-threshold differences (%lu rows skipped), %lu failures\n",
           sizeof(fdi_real) == 4 ? "float" : "double", (unsigned long)rep.rows,
           (unsigned long)rep.compared, (unsigned long)rep.exact, (unsigned long)rep.values,
           rep.worst, (unsigned long)rep.near_diffs, (unsigned long)rep.skipped,
           (unsigned long)rep.failures);
    assert_int_equal(rep.failures, 0);
    assert_true(rep.compared > rep.rows / 2u);
}

static void test_null_arguments(void **unused)
{
    fdi_state st;
    fdi_snapshot snap;
    fdi_result res;
    (void)unused;
    memset(&snap, 0, sizeof snap);
    assert_int_equal(fdi_init(NULL), FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_init(&st), FDI_OK);
    assert_int_equal(fdi_step(NULL, &snap, &res), FDI_BAD_ARGUMENT);
    assert_int_equal(res.status, FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_step(&st, NULL, &res), FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_step(&st, &snap, NULL), FDI_BAD_ARGUMENT);
}

static void test_unknown_phase_changes_nothing(void **unused)
{
    fdi_state st, before;
    fdi_snapshot snap;
    fdi_result res;
    const int32_t phases[] = {-1, FDI_N_PHASE_IDS, 1000, INT32_MIN};
    size_t k;
    (void)unused;
    memset(&snap, 0, sizeof snap);
    fdi_init(&st);
    before = st;
    for (k = 0; k < sizeof phases / sizeof phases[0]; ++k) {
        snap.phase = phases[k];
        assert_int_equal(fdi_step(&st, &snap, &res), FDI_UNKNOWN_PHASE);
        assert_int_equal(res.regime, -1);
        assert_memory_equal(&st, &before, sizeof st);
    }
}

/* The state's limit in float (double: twice), 1 KiB unless the build says
 * otherwise (a bundle whose phases use both detection methods holds both
 * methods' states in each phase). */
#ifndef FDI_STATE_LIMIT
#define FDI_STATE_LIMIT 1024u
#endif

static void test_state_size(void **unused)
{
    (void)unused;
    printf("fdi_state: %lu bytes (", (unsigned long)FDI_STATE_BYTES);
#if FDI_USES_EGT_MODELS
    printf("egt_models: window %d, %d variants; ", FDI_MAX_DETECTION_WINDOW, FDI_MAX_VARIANTS);
#endif
#if FDI_USES_RESIDUAL_VECTOR
    printf("residual_vector: window %d, %d sensors; ", FDI_MAX_RV_WINDOW, FDI_MAX_SENSORS);
#endif
    printf("%d nodes)\n", FDI_MAX_NODES);
    assert_true(FDI_STATE_BYTES <= FDI_STATE_LIMIT * (sizeof(fdi_real) / 4u));
}

/* The model's identity is the bundle's: fdi_model_hash() is the
 * content_sha256 the bundle file records (FDI_EXPECTED_HASH, read from the
 * JSON by the build, not by codegen), 64 lowercase hex digits, and
 * FDI_MODEL_HASH32 (which fdi_model.c checks its header against) is its
 * first 8. */
#ifndef FDI_EXPECTED_HASH
#error "build with -DFDI_EXPECTED_HASH='\"<the bundle's content_sha256>\"'"
#endif
static void test_model_hash_is_the_bundles(void **unused)
{
    const char *h = fdi_model_hash();
    char first[9];
    size_t i;
    (void)unused;
    assert_non_null(h);
    assert_int_equal(strlen(h), 64);
    for (i = 0; i < 64u; ++i) {
        assert_non_null(strchr("0123456789abcdef", h[i]));
    }
    assert_string_equal(h, FDI_EXPECTED_HASH);
    memcpy(first, h, 8);
    first[8] = '\0';
    assert_true(strtoul(first, NULL, 16) == (unsigned long)FDI_MODEL_HASH32);
}

/* The golden row i as a snapshot. */
static void golden_snapshot(uint32_t i, fdi_snapshot *snap)
{
    size_t j;
    memset(snap, 0, sizeof *snap);
    snap->phase = fdi_golden_in[i].phase;
    for (j = 0u; j < FDI_N_FIELDS; ++j) {
        snap->field[j] = (fdi_real)fdi_golden_in[i].field[j];
    }
}

/* A golden row's step as the specification's: fdi_step, then fdi_isolate
 * when it fills the isolation window (step 9). */
static fdi_status golden_step(fdi_state *st, const fdi_snapshot *snap, fdi_result *res)
{
    const fdi_status s = fdi_step(st, snap, res);
    if ((s == FDI_OK) && (res->due != 0u)) {
        assert_int_equal(fdi_isolate(st, snap->phase, res), FDI_OK);
        assert_int_equal(res->due, 0);
    }
    return s;
}

/* A corrupt state is refused (FDI_BAD_STATE), left as it was, and the
 * result is the documented refusal: never a write out of bounds. */
static void assert_refused(fdi_state *st, const fdi_snapshot *snap)
{
    static fdi_state before;
    fdi_result res;
    fdi_result refused;
    before = *st;
    memset(&res, 0xa5, sizeof res);
    assert_int_equal(fdi_step(st, snap, &res), FDI_BAD_STATE);
    assert_memory_equal(st, &before, sizeof *st);
    memset(&refused, 0, sizeof refused);
    refused.status = FDI_BAD_STATE;
    refused.regime = -1;
    assert_memory_equal(&res, &refused, sizeof res);
}

/* The next value beyond x > 0, in fdi_real. */
static fdi_real next_beyond(fdi_real x)
{
    return (sizeof(fdi_real) == 4u) ? (fdi_real)nextafterf((float)x, INFINITY)
                                    : (fdi_real)nextafter((double)x, INFINITY);
}

/* States fdi_init never made, another model's, and single upsets of the
 * indices fdi_step reads (ring head, isolation count, the latches, the
 * tree's path or the signature chosen), at a point of the golden walk
 * where the phase is detected and collecting or isolated. */
static void test_a_corrupt_state_is_refused(void **unused)
{
    static fdi_state st;
    static fdi_state good;
    fdi_snapshot snap;
    fdi_result res;
    uint32_t i;
    uint32_t at = 0u;
    fdi_phase_state *ps;
    (void)unused;
    fdi_init(&st);
    for (i = 0u; (i < FDI_GOLDEN_ROWS) && (fdi_golden_in[i].seq == fdi_golden_in[0].seq); ++i) {
        golden_snapshot(i, &snap);
        (void)golden_step(&st, &snap, &res);
        at = i;
    }
    good = st;
    golden_snapshot(at, &snap);
    ps = &st.phase[snap.phase];

    memset(&st, 0xff, sizeof st); /* never initialised */
    assert_refused(&st, &snap);
    memset(&st, 0, sizeof st); /* zeroed, not fdi_init's */
    assert_refused(&st, &snap);
    st = good;
    st.model ^= 1u; /* another model's state of the same size */
    assert_refused(&st, &snap);
    st = good;
    ps->detected = 2u;
    assert_refused(&st, &snap);
    st = good;
    ps->fault = (uint8_t)FDI_N_FAULTS;
    assert_refused(&st, &snap);
    st = good;
    ps->collected = (uint16_t)(ps->collected | 0x8000u);
    assert_refused(&st, &snap);
#if FDI_USES_RESIDUAL_VECTOR
    if (fdi_phases[snap.phase]->detection == (uint8_t)FDI_DETECTION_RESIDUAL_VECTOR) {
        st = good;
        ps->residual_vector.head = fdi_phases[snap.phase]->residual_vector->window;
        assert_refused(&st, &snap);
        if (fdi_phases[snap.phase]->residual_vector->window > 1u) {
            /* a slot the statistic reads (the newest held value) */
            const uint16_t w = fdi_phases[snap.phase]->residual_vector->window;
            const uint32_t slot = (ps->residual_vector.head + w - 1u) % w;
            const uint32_t c = fdi_phases[snap.phase]->residual_vector->n_sensors - 1u;
            st = good; /* a value no snapshot can commit */
            ps->residual_vector.ring[slot][0] = NAN;
            assert_refused(&st, &snap);
            /* finite, but beyond what any committed u reaches (FDI_VALUE_LIMIT) */
            st = good;
            ps->residual_vector.ring[slot][c] = next_beyond(FDI_VALUE_LIMIT);
            assert_refused(&st, &snap);
            st = good;
            ps->residual_vector.ring[slot][0] = (fdi_real)-1e30;
            assert_refused(&st, &snap);
            st = good; /* the limit itself can be committed: taken */
            ps->residual_vector.ring[slot][c] = -FDI_VALUE_LIMIT;
            assert_int_equal(fdi_step(&st, &snap, &res), FDI_OK);
        }
    }
#endif
#if FDI_USES_TRACKER
    if ((fdi_phases[snap.phase]->detection == (uint8_t)FDI_DETECTION_RESIDUAL_VECTOR) &&
        (fdi_phases[snap.phase]->residual_vector->learn != 0u)) {
        const uint16_t learn = fdi_phases[snap.phase]->residual_vector->learn;
        st = good; /* a baseline no snapshot can commit */
        ps->residual_vector.tracked.base[0] = NAN;
        assert_refused(&st, &snap);
        assert_int_equal(fdi_relearn(&st), FDI_BAD_STATE);
        st = good;
        ps->residual_vector.tracked.inputs[0] = INFINITY;
        assert_refused(&st, &snap);
        st = good;
        ps->residual_vector.tracked.start[0] = -INFINITY;
        assert_refused(&st, &snap);
        st = good;
        ps->residual_vector.tracked.learnt = (uint16_t)(learn + 1u);
        assert_refused(&st, &snap);
        st = good; /* learnt, but the first learning's end not recorded */
        ps->residual_vector.tracked.learnt = learn;
        ps->residual_vector.tracked.started = 0u;
        assert_refused(&st, &snap);
        st = good;
        ps->residual_vector.tracked.started = 2u;
        assert_refused(&st, &snap);
    }
#endif
#if FDI_USES_SIGNATURES && FDI_USES_TRACKER
    if ((fdi_phases[snap.phase]->isolation == (uint8_t)FDI_ISOLATION_SIGNATURES) &&
        (fdi_phases[snap.phase]->residual_vector->learn != 0u)) {
        st = good; /* a sensor named past what the phase can name */
        ps->signatures.sensor = (uint8_t)(FDI_N_FIELDS + 1);
        assert_refused(&st, &snap);
        st = good; /* a sensor named beside a signature chosen */
        ps->signatures.sensor = 1u;
        ps->signatures.best = 0u;
        assert_refused(&st, &snap);
    }
#endif
#if FDI_USES_EGT_MODELS
    if (fdi_phases[snap.phase]->detection == (uint8_t)FDI_DETECTION_EGT_MODELS) {
        st = good;
        ps->egt_models.head[0] = (uint16_t)(ps->egt_models.head[0] | 0x4000u);
        assert_refused(&st, &snap);
        st = good;
        ps->egt_models.count[0] = (uint16_t)(fdi_phases[snap.phase]->egt_models->window[0] + 1u);
        assert_refused(&st, &snap);
        if (fdi_phases[snap.phase]->egt_models->window[0] > 1u) {
            const uint16_t w = fdi_phases[snap.phase]->egt_models->window[0];
            const uint32_t slot = (ps->egt_models.head[0] + 1u) % w;
            st = good;
            ps->egt_models.ring[0][slot] = INFINITY;
            assert_refused(&st, &snap);
            st = good; /* finite, beyond any committed scaled residual */
            ps->egt_models.ring[0][slot] = -next_beyond(FDI_VALUE_LIMIT);
            assert_refused(&st, &snap);
            st = good;
            ps->egt_models.ring[0][slot] = FDI_VALUE_LIMIT;
            assert_int_equal(fdi_step(&st, &snap, &res), FDI_OK);
        }
    }
#endif
#if FDI_USES_FAULT_TREE
    if (fdi_phases[snap.phase]->isolation == (uint8_t)FDI_ISOLATION_FAULT_TREE) {
        st = good;
        ps->fault_tree.path_len = (uint8_t)(FDI_MAX_DEPTH + 1);
        assert_refused(&st, &snap);
        st = good;
        ps->fault_tree.path_len = 1u;
        ps->fault_tree.path[0] = fdi_phases[snap.phase]->fault_tree->n_nodes;
        assert_refused(&st, &snap);
    }
#endif
#if FDI_USES_SIGNATURES
    if (fdi_phases[snap.phase]->isolation == (uint8_t)FDI_ISOLATION_SIGNATURES) {
        st = good;
        ps->signatures.best = fdi_phases[snap.phase]->signatures->n_signatures;
        assert_refused(&st, &snap);
        st = good;
        ps->signatures.unknown = 0x80u;
        assert_refused(&st, &snap);
    }
#endif
    /* and fdi_init makes it good again */
    assert_int_equal(fdi_init(&st), FDI_OK);
    assert_int_equal(fdi_step(&st, &snap, &res), res.status);
    assert_true(res.status != FDI_BAD_STATE);
}

/* fdi_isolate: refused (nothing written) for NULL, a phase out of range
 * or without a model, a state fdi_step refuses, unreachable window sums;
 * on a phase whose window is not full it walks nothing (FDI_OK, the state
 * unchanged); the first golden step that fills a window says due, the walk
 * latches the isolation (once: again, nothing walked), and a snapshot of
 * the phase while due is judged but not collected, the walk after it the
 * same. */
static void test_isolate(void **unused)
{
    static fdi_state st;
    static fdi_state due;
    static fdi_state before;
    static fdi_state walked;
    fdi_snapshot snap;
    fdi_result res;
    uint32_t i;
    uint32_t at = FDI_GOLDEN_ROWS;
    int32_t p;
    (void)unused;
    fdi_init(&st);
    assert_int_equal(fdi_isolate(NULL, 0, &res), FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_isolate(&st, 0, NULL), FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_isolate(&st, -1, &res), FDI_UNKNOWN_PHASE);
    assert_int_equal(fdi_isolate(&st, (int32_t)FDI_N_PHASE_IDS, &res), FDI_UNKNOWN_PHASE);
    for (p = 0; p < (int32_t)FDI_N_PHASE_IDS; ++p) {
        if (fdi_phases[p] == NULL) {
            assert_int_equal(fdi_isolate(&st, p, &res), FDI_UNKNOWN_PHASE);
        } else { /* nothing due: nothing walked */
            before = st;
            assert_int_equal(fdi_isolate(&st, p, &res), FDI_OK);
            assert_int_equal(res.due, 0);
            assert_int_equal(res.isolated, 0);
            assert_memory_equal(&st, &before, sizeof st);
        }
    }
    for (i = 0u; i < FDI_GOLDEN_ROWS; ++i) { /* the golden rows, fdi_step alone, to a full window */
        if ((i > 0u) && (fdi_golden_in[i].seq != fdi_golden_in[i - 1u].seq)) {
            fdi_init(&st);
        }
        golden_snapshot(i, &snap);
        if ((fdi_golden_in[i].relearn != 0u) || (fdi_golden_in[i].failed != 0u)) {
            break; /* (the rows before a wash or a failed sensor suffice) */
        }
        if ((fdi_step(&st, &snap, &res) == FDI_OK) && (res.due != 0u)) {
            at = i;
            break;
        }
    }
    if (at == FDI_GOLDEN_ROWS) {
        skip(); /* no isolation window fills */
    }
    p = snap.phase;
    assert_int_equal(res.isolated, 0);
    assert_int_equal(res.fault, FDI_FAULT_NONE);
    due = st;
    st.model ^= 1u; /* refused: not this model's */
    before = st;
    assert_int_equal(fdi_isolate(&st, p, &res), FDI_BAD_STATE);
    assert_memory_equal(&st, &before, sizeof st);
    st = due;
#if FDI_USES_SIGNATURES
    if (fdi_phases[p]->isolation == (uint8_t)FDI_ISOLATION_SIGNATURES) {
        st.phase[p].signatures.sums[0] =
            next_beyond(FDI_VALUE_LIMIT * (fdi_real)fdi_phases[p]->signatures->window);
        before = st;
        assert_int_equal(fdi_isolate(&st, p, &res), FDI_BAD_STATE);
        assert_memory_equal(&st, &before, sizeof st);
        st = due;
    }
#endif
    assert_int_equal(fdi_isolate(&st, p, &res), FDI_OK);
    assert_int_equal(res.due, 0);
    assert_int_equal(res.isolated, 1);
    if (fdi_golden_out[at].near == 0u) { /* (near a threshold, float may decide otherwise) */
        assert_int_equal(res.fault, fdi_golden_out[at].fault);
    }
    walked = st;
    assert_int_equal(fdi_isolate(&st, p, &res), FDI_OK); /* once */
    assert_int_equal(res.due, 0);
    assert_memory_equal(&st, &walked, sizeof st);
    st = due; /* the phase's next snapshot while due: judged, not collected */
    for (i = at + 1u; i < FDI_GOLDEN_ROWS; ++i) {
        if ((fdi_golden_in[i].phase == p) && (fdi_golden_in[i].seq == fdi_golden_in[at].seq) &&
            (fdi_golden_out[i].status == FDI_OK)) {
            break;
        }
    }
    if (i < FDI_GOLDEN_ROWS) {
        golden_snapshot(i, &snap);
        assert_int_equal(fdi_step(&st, &snap, &res), FDI_OK);
        assert_int_equal(res.due, 1);
        assert_int_equal(res.isolated, 0);
        assert_int_equal(res.collected, due.phase[p].collected);
        assert_int_equal(fdi_isolate(&st, p, &res), FDI_OK);
        assert_int_equal(st.phase[p].fault, walked.phase[p].fault);
        assert_int_equal(st.phase[p].isolated, 1);
    }
}

/* fdi_relearn (issue 29): refused as fdi_step refuses a state, nothing
 * written; on a state the golden walk made (every phase detected, collected
 * or isolated), every phase's latches and isolation window cleared, an
 * untracked phase as fdi_init makes it, a tracked one learning anew with its
 * baseline, start and inputs' mean kept (fdi_baseline: the same before and
 * after); the next step learns. fdi_baseline's refusals. */
static void test_relearn(void **unused)
{
    static fdi_state st;
    static fdi_state before;
    static fdi_state fresh;
    fdi_snapshot snap;
    fdi_result res;
    uint32_t i;
    int32_t p;
    (void)unused;
    assert_int_equal(fdi_relearn(NULL), FDI_BAD_ARGUMENT);
    memset(&st, 0, sizeof st); /* zeroed, not fdi_init's */
    assert_int_equal(fdi_relearn(&st), FDI_BAD_STATE);
    fdi_init(&st);
    st.model ^= 1u;
    before = st;
    assert_int_equal(fdi_relearn(&st), FDI_BAD_STATE);
    assert_memory_equal(&st, &before, sizeof st);
    fdi_init(&st);
    fdi_init(&fresh);
    assert_int_equal(fdi_relearn(&st), FDI_OK); /* a new state: unchanged */
    assert_memory_equal(&st, &fresh, sizeof st);
    for (i = 0u; i < FDI_GOLDEN_ROWS; ++i) { /* every row on one state */
        golden_snapshot(i, &snap);
        (void)golden_step(&st, &snap, &res);
    }
    before = st;
    for (p = 0; p < (int32_t)FDI_N_PHASE_IDS; ++p) { /* one phase out of bounds: none written */
        if (fdi_phases[p] == NULL) {
            continue;
        }
        st.phase[p].detected = 2u;
        fresh = st;
        assert_int_equal(fdi_relearn(&st), FDI_BAD_STATE);
        assert_memory_equal(&st, &fresh, sizeof st);
        st = before;
    }
    fdi_init(&fresh);
    assert_int_equal(fdi_relearn(&st), FDI_OK);
    for (p = 0; p < (int32_t)FDI_N_PHASE_IDS; ++p) {
        const fdi_phase_state *ps = &st.phase[p];
        const fdi_phase_model *pm = fdi_phases[p];
        int tracked = 0;
        assert_int_equal(ps->detected, 0);
        assert_int_equal(ps->isolated, 0);
        assert_int_equal(ps->fault, 0);
        assert_int_equal(ps->collected, 0);
#if FDI_USES_TRACKER
        tracked = (pm != NULL) && (pm->detection == (uint8_t)FDI_DETECTION_RESIDUAL_VECTOR) &&
                  (pm->residual_vector->learn != 0u);
        if (tracked) {
            fdi_real b0[FDI_MAX_SENSORS], s0[FDI_MAX_SENSORS], x0[FDI_MAX_RV_INPUTS];
            fdi_real b1[FDI_MAX_SENSORS], s1[FDI_MAX_SENSORS], x1[FDI_MAX_RV_INPUTS];
            memset(b0, 0, sizeof b0);
            memset(s0, 0, sizeof s0);
            memset(x0, 0, sizeof x0);
            memcpy(b1, b0, sizeof b0);
            memcpy(s1, s0, sizeof s0);
            memcpy(x1, x0, sizeof x0);
            assert_int_equal(fdi_baseline(&before, p, b0, s0, x0), FDI_OK);
            assert_int_equal(fdi_baseline(&st, p, b1, s1, x1), FDI_OK);
            assert_memory_equal(b0, b1, sizeof b0);
            assert_memory_equal(s0, s1, sizeof s0);
            assert_memory_equal(x0, x1, sizeof x0);
            assert_int_equal(ps->residual_vector.tracked.learnt, 0);
            assert_int_equal(ps->residual_vector.tracked.started, 1);
            assert_int_equal(ps->residual_vector.head, 0);
            assert_int_equal(ps->residual_vector.count, 0);
            assert_int_equal(fdi_baseline(&st, p, NULL, NULL, NULL), FDI_OK);
        } else {
            assert_int_equal(fdi_baseline(&st, p, NULL, NULL, NULL), FDI_UNKNOWN_PHASE);
        }
#endif
        if (!tracked) {
            assert_memory_equal(ps, &fresh.phase[p], sizeof *ps);
        }
        (void)pm;
    }
    for (i = 0u; i < FDI_GOLDEN_ROWS; ++i) { /* the next judged step of a tracked phase learns */
        if (fdi_golden_out[i].status == FDI_OK) {
            golden_snapshot(i, &snap);
            assert_int_equal(fdi_step(&st, &snap, &res), FDI_OK);
#if FDI_USES_TRACKER
            assert_int_equal(res.learning,
                             (fdi_phases[snap.phase]->detection ==
                              (uint8_t)FDI_DETECTION_RESIDUAL_VECTOR) &&
                                 (fdi_phases[snap.phase]->residual_vector->learn != 0u));
#else
            assert_int_equal(res.learning, 0);
#endif
            break;
        }
    }
#if FDI_USES_TRACKER
    {
        fdi_real b[FDI_MAX_SENSORS];
        assert_int_equal(fdi_baseline(NULL, 0, b, NULL, NULL), FDI_BAD_ARGUMENT);
        assert_int_equal(fdi_baseline(&st, -1, b, NULL, NULL), FDI_UNKNOWN_PHASE);
        assert_int_equal(fdi_baseline(&st, FDI_N_PHASE_IDS, b, NULL, NULL), FDI_UNKNOWN_PHASE);
        st.model ^= 1u;
        assert_int_equal(fdi_baseline(&st, 0, b, NULL, NULL),
                         (fdi_phases[0] == NULL) ? FDI_UNKNOWN_PHASE : FDI_BAD_STATE);
    }
#endif
}

#if FDI_USES_TRACKER
/* The first tracked phase that can declare a sensor failed and that sensor's
 * field; -1: none. */
static int32_t failable(int32_t *phase)
{
    int32_t p;
    for (p = 0; p < (int32_t)FDI_N_PHASE_IDS; ++p) {
        const fdi_phase_model *pm = fdi_phases[p];
        if ((pm != NULL) && (pm->detection == (uint8_t)FDI_DETECTION_RESIDUAL_VECTOR) &&
            (pm->residual_vector->learn != 0u) && (pm->residual_vector->out_threshold != NULL)) {
            *phase = p;
            return (int32_t)pm->residual_vector->sensor[0];
        }
    }
    return -1;
}

/* With `field` (the phase's first sensor) declared failed in *st: a
 * statistic between that sensor's own threshold and the phase's alarms.
 * From the first judged golden row of phase p whose statistic is below the
 * out threshold, the reading of `moved` is scaled up, bisected (60 halvings)
 * to just past the out threshold; the state is as it was after. */
static void between_thresholds(fdi_state *st, int32_t p, int32_t field, uint32_t moved)
{
    static fdi_state declared;
    const fdi_residual_vector *rm = fdi_phases[p]->residual_vector;
    const fdi_real low = rm->out_threshold[0]; /* field is sensor[0]: out 1 */
    fdi_snapshot snap;
    fdi_result res;
    uint32_t i;
    uint32_t k;
    int found = 0;
    declared = *st;
    assert_true(low < rm->threshold);
    for (i = 0u; (i < FDI_GOLDEN_ROWS) && (found == 0); ++i) {
        fdi_real base;
        fdi_real lo = (fdi_real)0;
        fdi_real hi = (fdi_real)1;
        if ((fdi_golden_in[i].phase != p) || (fdi_golden_out[i].status != FDI_OK)) {
            continue;
        }
        golden_snapshot(i, &snap);
        snap.field[field] = (fdi_real)NAN;
        base = snap.field[moved];
        *st = declared;
        if ((fdi_step(st, &snap, &res) != FDI_OK) || !(res.statistic[0] < low)) {
            continue;
        }
        for (k = 0u; (k < 60u) && (found == 0); ++k) { /* halvings: bounded */
            const fdi_real mid = lo + ((hi - lo) / (fdi_real)2);
            fdi_status s;
            snap.field[moved] = base * ((fdi_real)1 + mid);
            *st = declared;
            s = fdi_step(st, &snap, &res);
            if ((s == FDI_OK) && (res.statistic[0] > low) && (res.statistic[0] < rm->threshold)) {
                assert_int_equal(res.alarm, 1); /* judged at its own threshold */
                found = 1;
            } else if ((s != FDI_OK) || (res.statistic[0] > low)) {
                hi = mid;
            } else {
                assert_int_equal(res.alarm, 0);
                lo = mid;
            }
        }
    }
    assert_true(found);
    *st = declared;
}

/* fdi_sensor_out (issue 29): refused (nothing written) for NULL, a field out
 * of range or watched by no phase, a state fdi_step refuses, a second sensor
 * while one is out; declared, the phase's latches, window and isolation
 * cleared, its baseline kept; the field is then not read (NaN is judged,
 * not refused); fdi_relearn reads it again. */
static void test_sensor_out(void **unused)
{
    static fdi_state st;
    static fdi_state before;
    fdi_snapshot snap;
    fdi_result res;
    int32_t p = -1;
    const int32_t field = failable(&p);
    uint32_t i;
    uint32_t other;
    fdi_phase_state *ps;
    (void)unused;
    if (field < 0) {
        skip();
    }
    ps = &st.phase[p];
    fdi_init(&st);
    assert_int_equal(fdi_sensor_out(NULL, field), FDI_BAD_ARGUMENT);
    before = st;
    assert_int_equal(fdi_sensor_out(&st, -1), FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_sensor_out(&st, FDI_N_FIELDS), FDI_BAD_ARGUMENT);
    assert_int_equal(fdi_sensor_out(&st, FDI_MACH), FDI_BAD_ARGUMENT); /* an input, not watched */
    assert_memory_equal(&st, &before, sizeof st);
    st.model ^= 1u;
    before = st;
    assert_int_equal(fdi_sensor_out(&st, field), FDI_BAD_STATE);
    assert_memory_equal(&st, &before, sizeof st);
    fdi_init(&st);
    for (i = 0u; i < FDI_GOLDEN_ROWS; ++i) { /* a state the golden rows made: detected */
        if (fdi_golden_in[i].phase == p) {
            golden_snapshot(i, &snap);
            (void)golden_step(&st, &snap, &res);
        }
    }
    before = st;
    assert_int_equal(fdi_sensor_out(&st, field), FDI_OK);
    assert_int_equal(ps->detected, 0);
    assert_int_equal(ps->isolated, 0);
    assert_int_equal(ps->collected, 0);
    assert_int_equal(ps->residual_vector.count, 0);
    assert_memory_equal(&ps->residual_vector.tracked.base, &before.phase[p].residual_vector.tracked.base,
                        sizeof ps->residual_vector.tracked.base);
    assert_int_equal(fdi_sensor_out(&st, field), FDI_OK); /* the same again: as it was */
    other = fdi_phases[p]->residual_vector->sensor[1];
    between_thresholds(&st, p, field, other);
    before = st;
    assert_int_equal(fdi_sensor_out(&st, (int32_t)other), FDI_BAD_ARGUMENT); /* one at a time */
    assert_memory_equal(&st, &before, sizeof st);
    for (i = 0u; i < FDI_GOLDEN_ROWS; ++i) { /* a judged row with the failed field NaN: judged */
        if ((fdi_golden_in[i].phase == p) && (fdi_golden_out[i].status == FDI_OK)) {
            golden_snapshot(i, &snap);
            snap.field[field] = (fdi_real)NAN;
            before = st;
            assert_int_equal(fdi_step(&st, &snap, &res), FDI_OK);
            st = before;
            assert_int_equal(fdi_relearn(&st), FDI_OK); /* replaced: read again */
            assert_int_equal(ps->residual_vector.tracked.out, 0);
            assert_int_equal(fdi_step(&st, &snap, &res), FDI_INVALID_INPUT);
            break;
        }
    }
    st.phase[p].residual_vector.tracked.out = (uint8_t)(FDI_MAX_SENSORS + 1u); /* out of bounds */
    assert_refused(&st, &snap);
}
#endif

/* The isolation window's sums as no window of committed values makes them
 * (finite, beyond FDI_VALUE_LIMIT x window; the tree's also times its node's
 * threshold) are refused where the step reads them: at a golden row that
 * collects (the row before it collected, not yet isolated). */
static void test_an_unreachable_window_sum_is_refused(void **unused)
{
    static fdi_state st;
    static fdi_state good;
    fdi_snapshot snap;
    fdi_result res;
    uint32_t i;
    unsigned long checked = 0ul;
    int seq = -1;
    (void)unused;
    for (i = 0u; i + 1u < FDI_GOLDEN_ROWS; ++i) {
        const fdi_golden_expect *e = &fdi_golden_out[i];
        const fdi_golden_expect *next = &fdi_golden_out[i + 1u];
        const fdi_phase_model *pm;
        fdi_phase_state *ps;
        if ((int)fdi_golden_in[i].seq != seq) {
            seq = (int)fdi_golden_in[i].seq;
            (void)fdi_init(&st);
        }
        if (fdi_golden_in[i].relearn != 0u) {
            assert_int_equal(fdi_relearn(&st), FDI_OK);
        }
#if FDI_USES_TRACKER
        if (fdi_golden_in[i].failed != 0u) {
            assert_int_equal(fdi_sensor_out(&st, (int32_t)fdi_golden_in[i].failed - 1), FDI_OK);
        }
#endif
        golden_snapshot(i, &snap);
        (void)golden_step(&st, &snap, &res);
        if ((e->status != FDI_OK) || (e->collected == 0u) || (e->isolated != 0u) ||
            (fdi_golden_in[i + 1u].relearn != 0u) || (fdi_golden_in[i + 1u].failed != 0u) ||
            (fdi_golden_in[i + 1u].seq != fdi_golden_in[i].seq) ||
            (fdi_golden_in[i + 1u].phase != fdi_golden_in[i].phase) ||
            (next->status != FDI_OK) || (next->collected == 0u)) {
            continue;
        }
        good = st;
        golden_snapshot(i + 1u, &snap);
        pm = fdi_phases[snap.phase];
        ps = &st.phase[snap.phase];
        (void)pm;
        (void)ps;
#if FDI_USES_FAULT_TREE
        if (pm->isolation == (uint8_t)FDI_ISOLATION_FAULT_TREE) {
            const fdi_real limit = (FDI_VALUE_LIMIT * pm->fault_tree->nodes[0].threshold) *
                                   (fdi_real)pm->fault_tree->window;
            st = good;
            ps->fault_tree.sums[0] = next_beyond(limit) * (fdi_real)2;
            assert_refused(&st, &snap);
            checked++;
        }
#endif
#if FDI_USES_SIGNATURES
        if (pm->isolation == (uint8_t)FDI_ISOLATION_SIGNATURES) {
            st = good;
            ps->signatures.sums[0] =
                next_beyond(FDI_VALUE_LIMIT * (fdi_real)pm->signatures->window);
            assert_refused(&st, &snap);
            checked++;
        }
#endif
        st = good;
    }
    printf("unreachable window sums: %lu collecting states refused\n", checked);
#if FDI_USES_FAULT_TREE || FDI_USES_SIGNATURES
    assert_true(checked > 0ul);
#endif
}

/* The detection alarm is strict: a statistic exactly at its threshold does
 * not alarm. The golden rows cannot show it (a decision that close to its
 * threshold is "near": host and C libm may differ there), so here, from
 * golden rows of each phase, EGT is bisected to the last value that does not
 * alarm (the first variant), with the window filled by the row, over a few tiny shifts of the
 * other fields; every probe must alarm exactly when a statistic exceeds its
 * threshold, and for egt_models at least one of the last values must sit
 * exactly on it (a `>=` in libfdi alarms there: the mutation check's
 * survivor). Bounded:
 * TRIES rows x SHIFTS x (window + 2 + at most 200 halvings) steps. */
#define TRIES 200u
#define SHIFTS 16u

static fdi_real next_up(fdi_real x)
{
    return (sizeof(fdi_real) == 4u) ? (fdi_real)nextafterf((float)x, INFINITY)
                                    : (fdi_real)nextafter((double)x, INFINITY);
}

/* The step's alarms against its statistics; 1 when the first variant's
 * (residual_vector: the one) sits exactly on its threshold. */
static int strict_alarm(const fdi_phase_model *pm, const fdi_result *res)
{
    uint8_t any = 0u;
    int on = 0;
    uint8_t v;
    if (pm->detection == FDI_DETECTION_EGT_MODELS) {
        for (v = 0u; v < pm->egt_models->n_variants; ++v) {
            const fdi_real thr = pm->egt_models->threshold[v];
            const fdi_real stat = (fdi_real)fabs((double)res->statistic[v]);
            if (res->ready[v] != 0u) {
                assert_int_equal(res->variant_alarm[v], (stat > thr) ? 1 : 0);
                any = (uint8_t)(any | res->variant_alarm[v]);
                on = on || ((v == 0u) && (stat == thr));
            }
        }
    } else {
        const fdi_real thr = pm->residual_vector->threshold;
        if (res->ready[0] != 0u) {
            any = (res->statistic[0] > thr) ? 1u : 0u;
            assert_int_equal(res->variant_alarm[0], any);
            on = (res->statistic[0] == thr);
        }
    }
    assert_int_equal(res->alarm, any);
    return on;
}

static void test_an_alarm_is_strict_at_the_threshold(void **unused)
{
    static fdi_state filled;
    static fdi_state st;
    fdi_snapshot snap;
    fdi_result res;
    unsigned long on = 0ul;
    unsigned long tried = 0ul;
    unsigned long egt_tried = 0ul;
    uint32_t i;
    uint32_t used = 0u;
    (void)unused;
    for (i = 0u; (i < FDI_GOLDEN_ROWS) && (used < TRIES); ++i) {
        const fdi_golden_input *in = &fdi_golden_in[i];
        const fdi_phase_model *pm;
        uint32_t shift;
        uint32_t j;
        if ((fdi_golden_out[i].status != FDI_OK) || (fdi_golden_out[i].variant_alarm[0] != 0u) ||
            (in->phase < 0) || (in->phase >= FDI_N_PHASE_IDS) || (fdi_phases[in->phase] == NULL)) {
            continue;
        }
        pm = fdi_phases[in->phase];
        used++;
        for (shift = 0u; shift < SHIFTS; ++shift) {
            /* a tracked phase learns first: its window then fills */
#if FDI_USES_TRACKER
            const uint16_t learn =
                (pm->detection == FDI_DETECTION_EGT_MODELS) ? 0u : pm->residual_vector->learn;
#else
            const uint16_t learn = 0u;
#endif
            const uint16_t w = (uint16_t)(learn + ((pm->detection == FDI_DETECTION_EGT_MODELS)
                                                       ? pm->egt_models->window[0]
                                                       : pm->residual_vector->window));
            fdi_real lo;
            fdi_real hi;
            uint32_t k;
            int ok = 1;
            snap.phase = in->phase;
            for (j = 0u; j < FDI_N_FIELDS; ++j) {
                snap.field[j] = (fdi_real)in->field[j];
                if (j != (uint32_t)FDI_T_LPT_K) {
                    snap.field[j] *= (fdi_real)(1.0 + 1e-6 * (double)shift);
                }
            }
            (void)fdi_init(&filled);
            for (k = 1u; ok && (k < w); ++k) { /* the window, but for the probe, holds the row */
                ok = (fdi_step(&filled, &snap, &res) == FDI_OK) && (res.variant_alarm[0] == 0u);
            }
            lo = snap.field[FDI_T_LPT_K];
            st = filled;
            ok = ok && (fdi_step(&st, &snap, &res) == FDI_OK) && (res.variant_alarm[0] == 0u);
            hi = lo;
            for (k = 0u; ok && (k < 4u); ++k) { /* an EGT that alarms and is still accepted */
                static const double up[4] = {1.5, 1.1, 1.01, 1.001};
                hi = lo * (fdi_real)up[k];
                snap.field[FDI_T_LPT_K] = hi;
                st = filled;
                if ((fdi_step(&st, &snap, &res) == FDI_OK) && (res.variant_alarm[0] != 0u)) {
                    break;
                }
            }
            if (!ok || (k == 4u)) {
                continue;
            }
            tried++;
            for (k = 0u; (k < 200u) && (next_up(lo) < hi); ++k) { /* halvings: bounded */
                const fdi_real mid = lo + ((hi - lo) / (fdi_real)2);
                if (!((mid > lo) && (mid < hi))) {
                    break;
                }
                snap.field[FDI_T_LPT_K] = mid;
                st = filled;
                assert_int_equal(fdi_step(&st, &snap, &res), FDI_OK);
                (void)strict_alarm(pm, &res);
                if (res.variant_alarm[0] != 0u) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            snap.field[FDI_T_LPT_K] = lo;
            st = filled;
            assert_int_equal(fdi_step(&st, &snap, &res), FDI_OK);
            assert_int_equal(res.variant_alarm[0], 0);
            if (pm->detection == FDI_DETECTION_EGT_MODELS) {
                egt_tried++;
                on += (unsigned long)strict_alarm(pm, &res);
            } else {
                (void)strict_alarm(pm, &res);
            }
        }
    }
    printf("strict alarm (%s): %lu crossings bisected, %lu of %lu egt_models ones exactly on"
           " the threshold\n",
           sizeof(fdi_real) == 4 ? "float" : "double", tried, on, egt_tried);
#ifdef STRICT_ALARM_EXACT
    assert_true(tried > 0ul);
    /* The make fixtures: some bisected EGT lands exactly on an egt_models
     * threshold (73 float, 219 double of 1248 on the window-10 one), else
     * nothing here tells > from >= (more TRIES or SHIFTS). Other bundles
     * (codegen's tests) may land on none, and residual_vector's sum of
     * squares seldom does (0 of 340): their probes check the alarm's side. */
    assert_true((egt_tried == 0ul) || (on > 0ul));
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden_parity),
        cmocka_unit_test(test_null_arguments),
        cmocka_unit_test(test_unknown_phase_changes_nothing),
        cmocka_unit_test(test_state_size),
        cmocka_unit_test(test_model_hash_is_the_bundles),
        cmocka_unit_test(test_a_corrupt_state_is_refused),
        cmocka_unit_test(test_an_unreachable_window_sum_is_refused),
        cmocka_unit_test(test_isolate),
        cmocka_unit_test(test_relearn),
#if FDI_USES_TRACKER
        cmocka_unit_test(test_sensor_out),
#endif
        cmocka_unit_test(test_an_alarm_is_strict_at_the_threshold),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
