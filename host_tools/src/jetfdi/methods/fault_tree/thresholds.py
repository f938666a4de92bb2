"""A fault-tree node's threshold and each fault's isolable range (thesis
4.1.2, 4.2.2.1): per fault, the response of the window mean of the node
residual R to severity (a least-squares curve through the origin) and its
scatter; the least sensitive class-A fault, its severity decreasing from the
top of the range, meets the most sensitive class-B fault, its severity
increasing from zero; the residual value where they meet is the threshold.
A class-A fault is isolable from the severity where its worst case passes
the threshold, a class-B fault up to the severity where its worst case
reaches it (Tables 4.6, 4.7)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from jetfdi.bundle import IsolationNode, NodeFigures, PhaseIsolation, Response
from jetfdi.calibration import chi2_quantile
from jetfdi.isolation_sets import IsolationError, TrainingSets
from jetfdi.model import ExplicitModel

Array = npt.NDArray[np.float64]
Columns = Mapping[str, Array]

MAX_SEVERITY = 10.0  # the range thresholds and isolable ranges are searched over
# An index's scale is free (the margin loss does not see it), but one whose
# values reach this magnitude came from a runaway power (|x|^55 was seen on
# small data) and would not fit float onboard: refused like a pole.
INDEX_MAGNITUDE = 1e9
SEVERITY_GRID = np.round(np.arange(0, int(MAX_SEVERITY * 100) + 1) / 100.0, 2)  # 0.01 % steps


# A response curve that explains no more of the fault rows than healthy rows
# would by chance (sum of the curve squared over the healthy scatter squared,
# under the 1 - UNSEEN_ALPHA quantile of chi-square with as many degrees as
# the curve has coefficients) is noise, and is taken as no response: fitted
# through the origin to rows at 1e-12 % it would otherwise be noise / 1e-12.
UNSEEN_ALPHA = 1e-3


def fit_response(r: Array, s: Array, healthy_sd: float) -> Response:
    """Least squares through the origin (R is 0 on average when healthy):
    quadratic where the rows have three or more distinct severities, else
    linear, or no response where the curve is within chance (UNSEEN_ALPHA);
    scatter = RMS about the curve, never below the healthy scatter."""
    r, s = np.asarray(r, dtype=np.float64), np.asarray(s, dtype=np.float64)
    if len(np.unique(np.round(s, 6))) >= 3:
        A = np.column_stack([s, s**2])
        g = np.linalg.lstsq(A, r, rcond=None)[0]
        g1, g2, k = float(g[0]), float(g[1]), 2
    else:
        g1, g2, k = float(s @ r / (s @ s)), 0.0, 1
    fit = g1 * s + g2 * s**2
    with np.errstate(all="ignore"):
        explained = float(fit @ fit) / (healthy_sd * healthy_sd)
    if not explained > chi2_quantile(1.0 - UNSEEN_ALPHA, k):
        g1, g2, fit = 0.0, 0.0, np.zeros_like(s)
    sd = float(np.sqrt(np.mean((r - fit) ** 2))) if len(r) > 2 else 0.0
    return Response(g1, g2, max(sd, healthy_sd))


@dataclass(frozen=True)
class NodeThreshold:
    threshold: float  # on |window mean of R|
    meet_pct: float  # where the two worst cases met: class-A fault at MAX - t, class B at t
    min_pct: dict[str, float | None]  # class A: smallest isolable severity (None: not up to MAX)
    max_pct: dict[
        str, float | None
    ]  # class B: largest isolable severity (None: no limit up to MAX)
    separable: bool  # False: even at MAX the worst class-A fault does not clear class B at 0


def threshold_search(
    responses: Mapping[str, Response], a: Sequence[str], b: Sequence[str], window: int
) -> NodeThreshold:
    """Thesis 4.2.2.1 on the worst-case bands (see the module docstring)."""
    g = SEVERITY_GRID
    low_a = np.min([responses[f].band(MAX_SEVERITY - g, window)[0] for f in a], axis=0)
    high_b = np.max([responses[f].band(g, window)[1] for f in b], axis=0)
    gap = low_a - high_b  # decreasing in t for monotone responses
    separable = bool(gap[0] > 0)
    if not separable:
        i = 0
    else:
        below = np.flatnonzero(gap <= 0)
        i = int(below[0]) if below.size else len(g) - 1
    thr = float(0.5 * (low_a[i] + high_b[i])) if separable else float(max(high_b[0], 0.0))
    thr = max(thr, float(np.max([responses[f].band(0.0, window)[1] for f in (*a, *b)])))
    min_pct: dict[str, float | None] = {}
    for f in a:
        ok = np.flatnonzero(responses[f].band(g, window)[0] > thr)
        min_pct[f] = float(g[ok[0]]) if ok.size and ok[0] > 0 else None
    max_pct: dict[str, float | None] = {}
    for f in b:
        bad = np.flatnonzero(responses[f].band(g, window)[1] >= thr)
        # reaching the threshold at 0 % already: isolable up to no severity (0),
        # not up to the top of the grid (g[-1], what bad[0] - 1 would index)
        max_pct[f] = (float(g[bad[0] - 1]) if bad[0] > 0 else 0.0) if bad.size else None
    return NodeThreshold(thr, float(g[i]), min_pct, max_pct, separable)


def residual_rows(node: IsolationNode | tuple[ExplicitModel, float], cols: Columns) -> Array:
    """R = F - healthy mean on each row of ``cols``."""
    index, mean = (node.index, node.healthy_mean) if isinstance(node, IsolationNode) else node
    X = np.column_stack([cols[c] for c in index.inputs])
    with np.errstate(all="ignore"):
        out: Array = index.predict(X) - mean
    return out


def threshold_node(
    node: IsolationNode,
    healthy: Columns,
    responses_from: TrainingSets,
    window: int,
    name: str,
) -> tuple[IsolationNode, list[str]]:
    """The node's healthy mean (over ``healthy``), response curves (over
    ``responses_from``), threshold and per-fault limits (Tables 4.6, 4.7)."""
    f_h = residual_rows((node.index, 0.0), healthy)
    mean = float(np.mean(f_h))
    healthy_sd = float(np.std(f_h))
    resp = {}
    for f in node.faults:
        rr = residual_rows((node.index, mean), responses_from.faulty[f])
        if not np.all(np.isfinite(rr)):
            raise IsolationError(f"{name}: the index is not finite on rows of {f}")
        resp[f] = fit_response(rr, responses_from.severity_pct[f], healthy_sd)
    th = threshold_search(resp, node.a, node.b, window)
    if not (math.isfinite(th.threshold) and th.threshold > 0 and math.isfinite(mean)):
        raise IsolationError(f"{name}: threshold {th.threshold!r} is not a positive finite number")
    if th.threshold > INDEX_MAGNITUDE or abs(mean) > INDEX_MAGNITUDE:
        raise IsolationError(
            f"{name}: threshold {th.threshold:.3g} or healthy mean {mean:.3g} is absurd"
        )
    notes = []
    if not th.separable:
        notes.append(
            f"warning: {name}: even at {MAX_SEVERITY:g} % the least sensitive class-A "
            f"fault does not clear class B at 0 %: this node cannot isolate reliably"
        )
    old = node.figures
    figures = NodeFigures(
        healthy_sd=healthy_sd,
        meet_pct=th.meet_pct,
        min_pct=th.min_pct,
        max_pct=th.max_pct,
        separable=th.separable,
        responses=resp,
        loss=None if old is None else old.loss,  # the index's losses stay its own
        margin=None if old is None else old.margin,
    )
    out = replace(node, healthy_mean=mean, threshold=th.threshold, figures=figures)
    return out, notes


def rethreshold(
    iso: PhaseIsolation,
    healthy: Columns,
    responses_from: TrainingSets,
    window: int | None = None,
) -> tuple[PhaseIsolation, list[str]]:
    """The same indices, new healthy means, thresholds and isolable ranges
    (retune: other sensor noise, newer data, another window)."""
    w = iso.window if window is None else window
    nodes, notes = [], []
    for i, nd in enumerate(iso.nodes):
        node, warn = threshold_node(nd, healthy, responses_from, w, f"{iso.phase} R{i + 1}")
        nodes.append(node)
        notes.extend(warn)
    sources = {**iso.sources, "responses": responses_from.source}
    notes.extend(unseen_notes(iso.phase, nodes))
    return replace(
        iso, window=w, nodes=tuple(nodes), isolable=isolable_ranges(nodes), sources=sources
    ), notes


def figures_of(nd: IsolationNode) -> NodeFigures:
    if nd.figures is None:
        raise IsolationError("a node without threshold figures (not thresholded)")
    return nd.figures


def unseen_faults(nodes: Sequence[IsolationNode]) -> tuple[str, ...]:
    """The faults with no response (see UNSEEN_ALPHA) at every node of their
    path: the tree cannot tell their rows from healthy ones, so it cannot
    isolate them, whatever a class-B node's "stays below the threshold"
    claims (rows copying healthy ones, or severities of 1e-12 %)."""
    if not nodes:
        return ()
    out: list[str] = []
    for f in nodes[0].faults:
        seen = False
        i: int | None = 0
        while i is not None:  # bounded: each step goes one level down
            nd = nodes[i]
            r = figures_of(nd).responses.get(f)
            seen = seen or r is None or r.g1 != 0.0 or r.g2 != 0.0
            i = nd.child_a if f in nd.a else nd.child_b
        if not seen:
            out.append(f)
    return tuple(out)


def unseen_notes(phase: str, nodes: Sequence[IsolationNode]) -> list[str]:
    return [
        f"{phase}: {f}'s rows move no node residual on its path beyond the healthy "
        f"scatter: the tree cannot tell them from healthy rows, not isolable"
        for f in unseen_faults(nodes)
    ]


def isolable_ranges(nodes: Sequence[IsolationNode]) -> dict[str, tuple[float | None, float | None]]:
    """Per fault, along its path: the largest class-A minimum and the smallest
    class-B maximum of the nodes it passes (Table 4.7 combined); min None
    when no severity up to 10 % is isolable (also when the maximum is not
    above the minimum, and for the faults the tree does not see)."""
    out: dict[str, tuple[float | None, float | None]] = {}
    if not nodes:
        return out
    unseen = unseen_faults(nodes)
    for f in nodes[0].faults:
        lo: float | None = 0.0
        hi: float | None = None
        i: int | None = 0
        while i is not None:  # bounded: each step goes one level down
            nd = nodes[i]
            if f in nd.a:
                m = figures_of(nd).min_pct.get(f)
                lo = None if m is None or lo is None else max(lo, m)
                i = nd.child_a
            else:
                m = figures_of(nd).max_pct.get(f)
                if m is not None:
                    hi = m if hi is None else min(hi, m)
                i = nd.child_b
        if (lo is not None and hi is not None and hi <= lo) or f in unseen:
            lo = None  # the path's limits leave no severity, or no node sees it
        out[f] = (lo, hi)
    return out
