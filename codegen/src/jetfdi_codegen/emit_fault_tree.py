"""Isolation method ``fault_tree`` as C (the thesis's GP fault indices; the
specification's steps 7 and 9, libfdi's ``fdi_fault_tree_*``): one function
per node's fault index (with one shared normaliser when every index
normalises alike), and the nodes (index, healthy mean, threshold, next node
or leaf fault per side) in one ``fdi_fault_tree`` table. Satisfies
``jetfdi_codegen.method.Emitter``."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from jetfdi.bundle import FAULT_NAMES, PhaseIsolation
from jetfdi.detector import PhaseDetector, StepResult
from jetfdi.model import ExplicitModel

from jetfdi_codegen.c_expr import fault_enum, function, literal, normaliser, shared_normalisation
from jetfdi_codegen.method import MARGIN, TOL, Expect

METHOD = "fault_tree"
ID = "FDI_ISOLATION_FAULT_TREE"  # fdi_phase_model.isolation
MEMBER = "fault_tree"  # fdi_phase_model's pointer to the table


def _tree(d: PhaseDetector) -> PhaseIsolation:
    assert isinstance(d.tree, PhaseIsolation)
    return d.tree


def depth(d: PhaseDetector) -> int:
    """Nodes on the longest root-to-leaf path."""
    nodes = _tree(d).nodes
    best, todo = 0, [(0, 1)]
    while todo:  # bounded: each node is pushed once (children after parents)
        i, n = todo.pop()
        best = max(best, n)
        todo.extend((c, n + 1) for c in (nodes[i].child_a, nodes[i].child_b) if c is not None)
    return best


def shared(d: PhaseDetector) -> bool:
    return shared_normalisation(models(d))


def models(d: PhaseDetector) -> list[ExplicitModel]:
    return [nd.index for nd in _tree(d).nodes]


def numbers(d: PhaseDetector) -> list[float]:
    return [x for nd in _tree(d).nodes for x in (nd.healthy_mean, nd.threshold)]


def sizes(d: PhaseDetector) -> dict[str, int]:
    t = _tree(d)
    return {"max_nodes": len(t.nodes), "max_depth": depth(d), "max_isolation_window": t.window}


def limits(d: PhaseDetector) -> list[tuple[str, int, int]]:
    # int8_t node ids, uint16_t collected count
    t = _tree(d)
    return [("isolation window", t.window, 65535), ("tree nodes", len(t.nodes), 127)]


def defines(d: PhaseDetector) -> list[str]:
    up = d.phase.phase.upper()
    t = _tree(d)
    return [
        f"#define FDI_{up}_NODES {len(t.nodes)}",
        f"#define FDI_{up}_ISOLATION_WINDOW {t.window}",
    ]


def functions(d: PhaseDetector) -> list[str]:
    ph = d.phase.phase
    one = shared(d)
    out: list[str] = []
    if one:
        comment = (
            f"{ph}: the fault indices' inputs, normalised once per snapshot "
            "(every index normalises them alike)"
        )
        out += [normaliser(f"{ph}_index_inputs", models(d), comment), ""]
    for i, nd in enumerate(_tree(d).nodes):
        cls = f"A {{{', '.join(nd.a)}}} vs B {{{', '.join(nd.b)}}}"
        out += [function(f"{ph}_index_{i}", nd.index, f"{ph} fault index R{i + 1}, {cls}", one), ""]
    return out


def tables(d: PhaseDetector) -> tuple[list[str], str]:
    ph = d.phase.phase
    t = _tree(d)
    out = [
        f"/* {ph}: the fault tree, root first: per node its index, healthy mean and threshold,",
        " * and per side (0: class A, |mean R| > threshold; 1: class B) the next node or, at -1,",
        " * the leaf fault */",
        f"static const fdi_node {ph}_nodes[] = {{",
    ]
    for i, nd in enumerate(t.nodes):
        nxt = [-1 if c is None else c for c in (nd.child_a, nd.child_b)]
        leaf = [
            fault_enum(cls[0]) if c is None else fault_enum("none")
            for c, cls in ((nd.child_a, nd.a), (nd.child_b, nd.b))
        ]
        out += [
            f"    {{.index = {ph}_index_{i},",
            f"     .healthy_mean = {literal(nd.healthy_mean)},",
            f"     .threshold = {literal(nd.threshold)},",
            f"     .next = {{{nxt[0]}, {nxt[1]}}},",
            f"     .leaf = {{{leaf[0]}, {leaf[1]}}}}},",
        ]
    name = f"{ph}_fault_tree"
    out += [
        "};",
        f"/* {ph}: isolation method fault_tree */",
        f"static const fdi_fault_tree {name} = {{",
        f"    .index_inputs = {f'{ph}_index_inputs' if shared(d) else 'NULL'},",
        f"    .nodes = {ph}_nodes,",
        f"    .n_nodes = {len(t.nodes)}u,",
        f"    .window = {t.window}u,",
        "};",
    ]
    return out, name


# ---- golden vectors (``jetfdi_codegen.golden``) ------------------------------------------
def golden_sequences(
    d: PhaseDetector,
    nominal: Callable[[int, int], list[dict[str, float]]],
    n: int,
    onset: int,
) -> list[list[dict[str, float]]]:
    return []  # the nominal sequences already walk the tree


class _Tracker:
    """Each node's largest |F| + |healthy mean| while collecting: the scale of
    its window mean's tolerance."""

    def __init__(self, tree: PhaseIsolation) -> None:
        self.tree = tree
        self.f_max = [0.0] * len(tree.nodes)

    def observe(self, res: StepResult, snap: Mapping[str, float]) -> None:
        if res.detected and res.collected:
            for i, nd in enumerate(self.tree.nodes):
                X = np.array([[snap[c] for c in nd.index.inputs]])
                fv = abs(float(nd.index.predict(X)[0])) + abs(nd.healthy_mean)
                self.f_max[i] = max(self.f_max[i], fv)

    def expect(self, iso: Any, e: Expect) -> None:
        """The walk as libfdi reports it: the fault, the nodes and their means."""
        e.fault = FAULT_NAMES.index(iso.fault) + 1
        e.path_len = len(iso.path)
        for lv, (node, mean) in enumerate(zip(iso.path, iso.means, strict=True)):
            e.path[lv] = node
            e.means[lv] = mean
            e.means_tol[lv] = TOL * self.f_max[node]
            thr = self.tree.nodes[node].threshold
            if abs(abs(mean) - thr) <= MARGIN * thr:
                e.near = 1


def iso_tracker(d: PhaseDetector) -> _Tracker:
    return _Tracker(_tree(d))
