/*
 * fdi_fault_tree.c - isolation method "fault_tree" (the thesis's GP fault
 * indices; jetfdi.detector.fault_tree): steps 7 and 9 and its part of step
 * 8 (the step order: fdi_method.h). Per node a generated fault index F_i;
 * R_i = F_i - healthy mean is summed over the isolation window, then the
 * walk from the root: |mean R| > threshold goes to side 0 (class A), else
 * side 1 (class B), down to a single fault.
 *
 * Cost per step while collecting: one formula per node (one normalisation
 * of the snapshot for all of them when the tree has index_inputs); the walk,
 * once, visits at most FDI_MAX_DEPTH nodes. Compiled empty unless the model
 * uses the method (FDI_USES_FAULT_TREE).
 */
#include "fdi_method.h"

#if FDI_USES_FAULT_TREE

bool fdi_fault_tree_residuals(const fdi_fault_tree *tm, const fdi_real *f,
                              fdi_fault_tree_pending *p)
{
    bool ok = true;
    fdi_real xn[FDI_N_FIELDS];
    const fdi_real *in = f;
    const uint8_t nn = tm->n_nodes;
    uint8_t k;
    if (tm->index_inputs != NULL) {
        tm->index_inputs(f, xn);
        in = xn;
    }
    for (k = 0u; k < nn; ++k) {
        const fdi_node *nd = &tm->nodes[k];
        p->r[k] = nd->index(in) - nd->healthy_mean;
        if (!fdi_bounded(p->r[k], FDI_VALUE_LIMIT * nd->threshold)) {
            ok = false;
            break; /* the snapshot is refused: no further formula */
        }
    }
    return ok;
}

void fdi_fault_tree_commit(const fdi_fault_tree *tm, fdi_fault_tree_state *ts,
                           const fdi_fault_tree_pending *p)
{
    const uint8_t nn = tm->n_nodes;
    uint8_t k;
    for (k = 0u; k < nn; ++k) {
        ts->sums[k] += p->r[k];
    }
}

uint8_t fdi_fault_tree_walk(const fdi_fault_tree *tm, fdi_fault_tree_state *ts)
{
    const fdi_real w = (fdi_real)tm->window;
    uint8_t fault = (uint8_t)FDI_FAULT_NONE;
    int node = 0;
    uint8_t level;
    for (level = 0u; (level < (uint8_t)FDI_MAX_DEPTH) && (node >= 0); ++level) {
        const fdi_node *nd = &tm->nodes[node];
        const fdi_real mean = ts->sums[node] / w;
        const uint8_t side = (FDI_ABS(mean) > nd->threshold) ? 0u : 1u;
        ts->path[level] = (uint8_t)node;
        ts->means[level] = mean;
        if (nd->next[side] < 0) {
            fault = nd->leaf[side];
        }
        node = (int)nd->next[side];
    }
    ts->path_len = level;
    return fault;
}

void fdi_fault_tree_report(const fdi_fault_tree_state *ts, fdi_result *result)
{
    const uint8_t n = ts->path_len; /* in a local: the stores below are bytes, may alias */
    uint8_t k;
    result->path_len = n;
    for (k = 0u; k < n; ++k) {
        result->path[k] = ts->path[k];
        result->means[k] = ts->means[k];
    }
}


bool fdi_fault_tree_finite(const fdi_fault_tree *tm, const fdi_fault_tree_state *ts)
{
    return fdi_all_finite(ts->sums, tm->n_nodes);
}

bool fdi_fault_tree_bounded(const fdi_fault_tree *tm, const fdi_phase_state *ps)
{
    const fdi_fault_tree_state *ts = &ps->fault_tree;
    const uint32_t n = (ts->path_len <= (uint8_t)FDI_MAX_DEPTH) ? ts->path_len : 0u;
    uint32_t i;
    /* each term 1 when out of bounds; OR-ed, not branched: one test at the end */
    uint32_t bad = fdi_flag(ts->path_len > (uint8_t)FDI_MAX_DEPTH) |
                   fdi_flag((ts->path_len != 0u) != (ps->isolated != 0u)) |
                   fdi_flag((ps->isolated != 0u) && (ps->fault == (uint8_t)FDI_FAULT_NONE)) |
                   fdi_flag(!fdi_all_finite(ts->means, n));
    for (i = 0u; i < n; ++i) {
        bad |= fdi_flag(ts->path[i] >= tm->n_nodes);
    }
    return bad == 0u;
}

#endif /* FDI_USES_FAULT_TREE */
