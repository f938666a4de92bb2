/*
 * fdi_fault_tree.h - isolation method "fault_tree" (the thesis's GP fault
 * indices; its code: libfdi/src/fdi_fault_tree.c): its table, what codegen's
 * emit_fault_tree writes for a phase (fdi_phase_model.fault_tree), its part
 * of a phase's state (fdi_phase_state.fault_tree, present in every build:
 * arrays of 1 when no phase isolates by it), and what its step 7 hands to the
 * commit. fdi.h includes it; a firmware includes fdi.h.
 */
#ifndef FDI_FAULT_TREE_H
#define FDI_FAULT_TREE_H

#include "fdi_model.h"

/* Per node a fault index F_i; R_i = F_i - healthy mean is summed over the
 * isolation window, then the walk: |mean R| > threshold goes to side 0
 * (class A), else side 1 (class B); next[side] is the child node, or -1 when
 * that class is the single fault leaf[side] (an fdi_fault). */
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

/* Its part of a phase's state: per node the sum of its residual over the
 * isolation window; once walked, the path and each visited node's mean. */
typedef struct {
    fdi_real sums[FDI_MAX_NODES];
    fdi_real means[FDI_MAX_DEPTH];
    uint8_t path_len;
    uint8_t path[FDI_MAX_DEPTH];
} fdi_fault_tree_state;

#if FDI_USES_FAULT_TREE
/* Inside libfdi: its operations (fdi_method.h, fdi.c's registry). */
extern const struct fdi_isolation_ops fdi_fault_tree_ops;
#endif

/* Inside libfdi: what step 7 hands to the commit, each node's residual R_i
 * (a member of fdi_isolation_pending, fdi_method.h). */
typedef struct {
    fdi_real r[FDI_MAX_NODES];
} fdi_fault_tree_pending;

#endif /* FDI_FAULT_TREE_H */
