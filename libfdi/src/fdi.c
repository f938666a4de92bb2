/*
 * fdi.c - the runtime: jetfdi.detector's steps 1-9, one snapshot at a time,
 * in the specification's order and with its numbers:
 *   1 validate (finite fields)   2 envelope   3 regime
 *   4 residuals (per variant z = r / scale, bounded by FDI_VALUE_LIMIT)
 *   5 statistic (window mean on the ring as it would be after this snapshot;
 *     the state is only read)   6 decision (per variant; the phase rule: any)
 *   7 isolation residuals (detected or alarming now, not yet isolated: every
 *     node's R_i = F_i - healthy mean, bounded by FDI_VALUE_LIMIT x threshold)
 *   8 commit (only now the state changes: rings, detected latch, node sums,
 *     collected count)   9 walk (when the isolation window is full)
 *
 * Cost of fdi_step: at most FDI_N_FIELDS finiteness tests, the envelope and
 * regime bounds of the phase, one EGT formula and one window sum (its window
 * length) per variant, and while collecting one formula per tree node; the
 * walk visits at most FDI_MAX_DEPTH nodes. No loop depends on the data.
 */
#include "fdi.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#ifdef FDI_DOUBLE
#define FDI_ABS(x) fabs(x)
#else
#define FDI_ABS(x) fabsf(x)
#endif

/* Within the envelope bound [lo, hi]; NaN is not. */
static bool fdi_inside(fdi_real x, const fdi_bound *b)
{
    return (x >= b->lo) && (x <= b->hi);
}

/* |v| <= limit, false for NaN (a comparison with NaN is false). */
static bool fdi_bounded(fdi_real v, fdi_real limit)
{
    return FDI_ABS(v) <= limit;
}

/* Steps 1-3: validate (finite fields), envelope, regime; the box index or -1.
 * The first two are accumulated without early exits: every field and bound
 * is tested on every call (the same work for good and bad snapshots, and
 * fewer branches than stopping at the first failure). */
static fdi_status fdi_locate(const fdi_phase_model *pm, const fdi_real *f, int *regime)
{
    fdi_status st = FDI_OK;
    fdi_real zero = (fdi_real)0; /* stays +0 only if every field read is finite */
    uint32_t outside = 0u;
    const uint8_t n_reads = pm->n_reads;
    uint8_t i;
    *regime = -1;
    if (n_reads == (uint8_t)FDI_N_FIELDS) { /* every field: a fixed loop the compiler unrolls */
        for (i = 0u; i < (uint8_t)FDI_N_FIELDS; ++i) {
            zero += f[i] - f[i]; /* +0 for a finite value, NaN for NaN or +-Inf */
        }
    } else {
        for (i = 0u; i < n_reads; ++i) {
            const fdi_real x = f[pm->reads[i]];
            zero += x - x;
        }
    }
    for (i = 0u; i < pm->n_envelope; ++i) {
        const fdi_bound *b = &pm->envelope[i];
        outside |= fdi_inside(f[b->field], b) ? 0u : 1u;
    }
    if (!(zero == (fdi_real)0)) { /* also NaN */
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

/* Step 9: the walk from the root; at most FDI_MAX_DEPTH levels. */
static void fdi_walk(const fdi_phase_model *pm, fdi_phase_state *ps)
{
    const fdi_real w = (fdi_real)pm->iso_window;
    int node = 0;
    uint8_t level;
    for (level = 0u; (level < (uint8_t)FDI_MAX_DEPTH) && (node >= 0); ++level) {
        const fdi_node *nd = &pm->nodes[node];
        const fdi_real mean = ps->sums[node] / w;
        const uint8_t side = (FDI_ABS(mean) > nd->threshold) ? 0u : 1u;
        ps->path[level] = (uint8_t)node;
        ps->means[level] = mean;
        ps->path_len = (uint8_t)(level + 1u);
        if (nd->next[side] < 0) {
            ps->fault = nd->leaf[side];
        }
        node = (int)nd->next[side];
    }
    ps->isolated = 1u;
}

fdi_status fdi_init(fdi_state *state)
{
    fdi_status st = FDI_BAD_ARGUMENT;
    if (state != NULL) {
        (void)memset(state, 0, sizeof(*state));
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
    fdi_phase_state *ps = NULL;
    fdi_real z[FDI_MAX_VARIANTS];
    fdi_real r_iso[FDI_MAX_NODES];
    fdi_real xn[FDI_N_FIELDS];
    const fdi_real *index_in = NULL;
    int regime = -1;
    uint8_t nv = 0u; /* table counts in locals: stores through the state and */
    uint8_t nn = 0u; /* result pointers would otherwise reload them */
    uint8_t v;
    uint8_t k;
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
    if (result != NULL) {
        *result = fdi_no_result;
    }
    if (st == FDI_OK) {
        nv = pm->n_variants;
        nn = pm->n_nodes;
        index_in = snapshot->field;
        st = fdi_locate(pm, snapshot->field, &regime);
    }
    /* Step 4: residuals; each variant's, scaled by its regime's scale. */
    for (v = 0u; (st == FDI_OK) && (v < nv); ++v) {
        const fdi_regime_model *m = &pm->models[((uint16_t)v * pm->n_regimes) + (uint16_t)regime];
        const fdi_real r = snapshot->field[FDI_T_LPT_K] - m->egt(snapshot->field);
        z[v] = r / m->scale;
        result->residual[v] = r;
        if (!fdi_bounded(z[v], FDI_VALUE_LIMIT)) {
            st = FDI_MODEL_NONFINITE;
        }
    }
    /* Steps 5-6: statistic and decision, on the rings as they would be after
     * this snapshot (read, not written). */
    for (v = 0u; (st == FDI_OK) && (v < nv); ++v) {
        const uint16_t w = pm->window[v];
        if ((uint16_t)(ps->count[v] + 1u) >= w) {
            fdi_real total = (fdi_real)0;
            uint16_t i;
            uint16_t at = ps->head[v];
            for (i = 1u; i < w; ++i) { /* oldest first, then the new value */
                at = (uint16_t)(((at + 1u) == w) ? 0u : (at + 1u));
                total += ps->ring[v][at];
            }
            total += z[v];
            result->statistic[v] = total / (fdi_real)w;
            result->ready[v] = 1u;
            result->alarms[v] = (FDI_ABS(result->statistic[v]) > pm->threshold[v]) ? 1u : 0u;
            if (result->alarms[v] != 0u) {
                result->alarm = 1u;
            }
        }
    }
    /* Step 7: isolation residuals; once detected (or alarming now) and until
     * isolated, every node's. */
    if (st == FDI_OK) {
        collecting = (nn > 0u) && ((ps->detected != 0u) || (result->alarm != 0u)) &&
                     (ps->isolated == 0u);
    }
    if ((st == FDI_OK) && collecting && (pm->index_inputs != NULL)) {
        pm->index_inputs(snapshot->field, xn);
        index_in = xn;
    }
    for (k = 0u; (st == FDI_OK) && collecting && (k < nn); ++k) {
        const fdi_node *nd = &pm->nodes[k];
        r_iso[k] = nd->index(index_in) - nd->healthy_mean;
        if (!fdi_bounded(r_iso[k], FDI_VALUE_LIMIT * nd->threshold)) {
            st = FDI_MODEL_NONFINITE;
        }
    }
    if (st == FDI_OK) {
        /* Step 8: commit; every check has passed. */
        for (v = 0u; v < nv; ++v) {
            const uint16_t w = pm->window[v];
            ps->ring[v][ps->head[v]] = z[v];
            ps->head[v] = (uint16_t)(((ps->head[v] + 1u) == w) ? 0u : (ps->head[v] + 1u));
            if (ps->count[v] < w) {
                ps->count[v] = (uint16_t)(ps->count[v] + 1u);
            }
        }
        if (result->alarm != 0u) {
            ps->detected = 1u;
        }
        if (collecting) {
            for (k = 0u; k < nn; ++k) {
                ps->sums[k] += r_iso[k];
            }
            ps->collected = (uint16_t)(ps->collected + 1u);
            if (ps->collected == pm->iso_window) { /* step 9 */
                fdi_walk(pm, ps);
            }
        }
        result->regime = (int8_t)regime;
        result->detected = ps->detected;
        result->collected = ps->collected;
        result->isolated = ps->isolated;
        result->fault = ps->fault;
        result->path_len = ps->path_len;
        for (k = 0u; k < ps->path_len; ++k) {
            result->path[k] = ps->path[k];
            result->means[k] = ps->means[k];
        }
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
