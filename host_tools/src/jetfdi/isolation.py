"""Isolation training (thesis 4.1, 4.2; issue 8): one GP fault index per
node of the fault tree, its residual, its threshold and the isolable ranges.

1. **Training sets** (eq. 4.2.3): per phase, healthy rows and each fault's
   rows, 100 each at 3 % by default (``simulated_sets``), or the
   fault-labelled rows of the user's files (``table_sets``).
2. **Fault index** per node (4.1.3): a GP run whose loss splits the node's
   faults into the class that must move the index (A) and the class that
   must not (B), over the healthy set and the node's faults' sets; the
   thesis loss (with its norm term made the penalty it was meant to be) or
   our scale-invariant margin (``kernel.separation_loss``). Candidates that
   are not finite on every row, have a pole between neighbouring rows, or
   do not move at all are refused (the detection screens).
3. **Residual** (eq. 4.2.2): R = F - mean of F over the healthy training
   rows; the tree walk uses the mean of R over the isolation window.
4. **Threshold** (4.1.2, 4.2.2.1): per fault, the response of the window
   mean of R to severity (a least-squares curve through the origin) and
   its scatter; the least sensitive class-A fault, its severity decreasing
   from the top of the range, meets the most sensitive class-B fault, its
   severity increasing from zero; the residual value where they meet is the
   threshold. Each fault's isolable range follows: a class-A fault from the
   severity where its worst case passes the threshold, a class-B fault up
   to the severity where its worst case reaches it (Tables 4.6, 4.7).

The tree walk itself is part of the detector specification (``detector``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.bundle import IsolationNode, PhaseIsolation
from jetfdi.fault_tree import CONDITIONS, VARIABLES, Node
from jetfdi.gp import kernel
from jetfdi.gp.regressor import GPRegressor, printer
from jetfdi.gp.settings import GPSettings
from jetfdi.gp.tree import CONST, PARAM
from jetfdi.model import ExplicitModel
from jetfdi.snapshots import FAULTS, PHASES, SnapshotTable

Array = npt.NDArray[np.float64]
Columns = Mapping[str, Array]

INPUTS: tuple[str, ...] = CONDITIONS + VARIABLES  # what every index may read (thesis 4.1.3)
TRAIN_SEVERITY = 3.0  # eq. 4.2.3
TRAIN_ROWS = 100
WINDOW = 15  # moving window of the isolation residuals (thesis 4.2.2)
MAX_SEVERITY = 10.0  # the range thresholds and isolable ranges are searched over
Z_WORST = 1.645  # worst case: the one-sided 95 % bound of a window mean
OBJECTIVES = {"thesis": kernel.THESIS, "margin": kernel.MARGIN}
MIN_SET_ROWS = 10
# An index's scale is free (the margin loss does not see it), but one whose
# values reach this magnitude came from a runaway power (|x|^55 was seen on
# small data) and would not fit float onboard: refused like a pole.
INDEX_MAGNITUDE = 1e9
# Index GP: the thesis settings (Table 3.2) with at most 5 constants (the
# fine-tune stage may not add any) and random starts in [-10, 10]: inputs
# are normalised to [0, 1], so constants of order 1000 only make poles. No
# input in an exponent: at 50 generations the GP otherwise found, at one
# node, only indices of the |x|^(y) kind, all of them infinite on rows of
# other severities (the full-budget demo failed twice this way).
INDEX_SETTINGS = GPSettings(
    max_params=5,
    finetune_params=5,
    init_range=(-10.0, 10.0),
    candidates=20,
    variable_exponents=False,
)


class IsolationError(ValueError):
    """Isolation cannot be trained from these data; the message says why."""


# ---- training sets -------------------------------------------------------------------
@dataclass(frozen=True)
class TrainingSets:
    """Per phase: the healthy set and one set per fault (columns of INPUTS),
    with each fault set's mean severity; ``source`` says where they came from."""

    phase: str
    healthy: dict[str, Array]
    faulty: dict[str, dict[str, Array]]
    severity_pct: dict[str, Array]  # per fault, the severity of each row
    source: str

    @property
    def faults(self) -> tuple[str, ...]:
        return tuple(f for f in FAULTS[1:] if f in self.faulty)


def _columns(cols: Columns, where: str) -> dict[str, Array]:
    out = {}
    for c in INPUTS:
        if c not in cols:
            raise IsolationError(f"{where}: no column {c!r}")
        v = np.asarray(cols[c], dtype=np.float64)
        if not np.all(np.isfinite(v)):
            raise IsolationError(f"{where}: column {c!r} has NaN or Inf")
        out[c] = v
    return out


def simulated_sets(
    phase: str,
    engine: str = "reference",
    n: int = TRAIN_ROWS,
    severity_pct: float = TRAIN_SEVERITY,
    seed: int = 1,
    noise: bool = False,
) -> TrainingSets:
    """Eq. 4.2.3 from the built-in simulator: healthy and each fault at
    ``severity_pct``, n rows each at independent random operating points."""
    from jetfdi.engine import Engine
    from jetfdi.simulation import columns_of

    eng = Engine(engine)
    healthy = _columns(columns_of(eng.generate(phase, n, seed=seed, noise=noise)), "healthy")
    faulty = {}
    for k, f in enumerate(FAULTS[1:], start=1):
        b = eng.generate(
            phase, n, seed=seed + 1000 * k, fault=f, severity_pct=severity_pct, noise=noise
        )
        faulty[f] = _columns(columns_of(b), f)
    sev = {f: np.full(n, float(severity_pct)) for f in faulty}
    noise_name = "default" if noise else "none"
    src = f"simulator {engine}, {n} rows per set, {severity_pct:g} %, noise {noise_name}"
    return TrainingSets(phase, healthy, faulty, sev, src)


RESPONSE_SEVERITIES = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0)


def simulated_responses(
    phase: str,
    engine: str = "reference",
    n: int = 30,
    seed: int = 2,
    noise: bool = False,
    severities: Sequence[float] = RESPONSE_SEVERITIES,
) -> TrainingSets:
    """Rows for the response curves: each fault at each of ``severities``, n
    rows each at random operating points (plus n healthy rows)."""
    from jetfdi.engine import Engine
    from jetfdi.simulation import columns_of

    eng = Engine(engine)
    healthy = _columns(columns_of(eng.generate(phase, n, seed=seed, noise=noise)), "healthy")
    faulty: dict[str, dict[str, Array]] = {}
    sev: dict[str, Array] = {}
    for k, f in enumerate(FAULTS[1:], start=1):
        parts = []
        for j, s_pct in enumerate(severities):
            b = eng.generate(
                phase, n, seed=seed + 1000 * k + j, fault=f, severity_pct=s_pct, noise=noise
            )
            parts.append(_columns(columns_of(b), f))
        faulty[f] = {c: np.concatenate([p[c] for p in parts]) for c in INPUTS}
        sev[f] = np.repeat(np.asarray(severities, dtype=np.float64), n)
    grid = ", ".join(f"{x:g}" for x in severities)
    src = (
        f"simulator {engine}, {n} rows at each of {grid} %, noise {'default' if noise else 'none'}"
    )
    return TrainingSets(phase, healthy, faulty, sev, src)


def table_sets(table: SnapshotTable, phase: str, where: str = "data") -> TrainingSets:
    """The training sets from snapshot rows of any source: the phase's healthy
    rows and, per fault, its labelled rows (whatever their severities)."""
    rows = table.of_phase(phase)
    healthy = rows.healthy()
    if len(healthy) < MIN_SET_ROWS:
        raise IsolationError(
            f"{where}: {phase}: {len(healthy)} healthy rows; "
            f"isolation needs at least {MIN_SET_ROWS}"
        )
    faulty: dict[str, dict[str, Array]] = {}
    sev: dict[str, Array] = {}
    for f in FAULTS[1:]:
        fr = rows.select(rows.fault == f)
        if len(fr) == 0:
            continue
        if len(fr) < MIN_SET_ROWS:
            raise IsolationError(
                f"{where}: {phase}: fault {f} has {len(fr)} rows; "
                f"a fault set needs at least {MIN_SET_ROWS}"
            )
        if "severity_pct" not in fr.columns:
            raise IsolationError(f"{where}: fault-labelled rows need a severity_pct column")
        s = np.asarray(fr.columns["severity_pct"], dtype=np.float64)
        if not np.all(s > 0):
            raise IsolationError(f"{where}: {phase}: fault {f} rows need severity_pct > 0")
        faulty[f] = _columns(fr.columns, f"{where}: {phase}: fault {f}")
        sev[f] = s
    missing = [f for f in FAULTS[1:] if f not in faulty]
    if len(faulty) < 2:
        raise IsolationError(
            f"{where}: {phase}: fault-labelled rows of at least two faults are needed "
            f"(found {len(faulty)}); missing: {', '.join(missing)}"
        )
    return TrainingSets(
        phase,
        _columns(healthy.columns, f"{where}: {phase}: healthy"),
        faulty,
        sev,
        f"{where}: {len(healthy)} healthy rows, {len(faulty)} faults",
    )


def node_rows(sets: TrainingSets, node: Node) -> tuple[Array, npt.NDArray[np.int64], Array]:
    """(X, group, role) of a node's index run: set 0 healthy, then the node's
    faults in order; role 1 for class A, 2 for class B."""
    blocks = [np.column_stack([sets.healthy[c] for c in INPUTS])]
    roles = [0]
    for f in node.faults:
        blocks.append(np.column_stack([sets.faulty[f][c] for c in INPUTS]))
        roles.append(1 if f in node.a else 2)
    group = np.concatenate([np.full(len(b), g, dtype=np.int64) for g, b in enumerate(blocks)])
    return np.vstack(blocks), group, np.array(roles, dtype=np.float64)


# ---- the index GP --------------------------------------------------------------------
def evolve_index(
    X: Array,
    group: npt.NDArray[np.int64],
    role: Array,
    objective: str,
    settings: GPSettings,
    seed: int,
    label: str | None = None,
    bounds: tuple[Array, Array] | None = None,
) -> list[ExplicitModel]:
    """One GP run for one node (a Dask task); its candidates, best first, as
    models. With a ``label``, progress goes to stderr. ``bounds``: the
    normalisation (``phase_bounds``), else the node's rows' own."""
    progress = (
        None
        if label is None
        else printer(label, lambda p: f"best loss {p.best_loss:.4g} ({p.elapsed_s:.0f} s)")
    )
    gp = GPRegressor(settings, seed=seed, progress=progress)
    gp.fit_index(X, group, role.astype(np.int64), INPUTS, OBJECTIVES[objective], bounds)
    lo, hi = tuple(map(float, gp.lo_)), tuple(map(float, gp.hi_))
    return [ExplicitModel(INPUTS, lo, hi, c.model, c.params) for c in gp.candidates_]


def phase_bounds(sets: TrainingSets) -> tuple[Array, Array]:
    """Min and max of every input over all of a phase's training rows. Every
    index of the phase is normalised with them, so the generated C
    normalises a snapshot once for the whole tree instead of once per node."""
    X = np.vstack(
        [
            np.column_stack([rows[c] for c in INPUTS])
            for rows in (sets.healthy, *sets.faulty.values())
        ]
    )
    lo, hi = X.min(axis=0), X.max(axis=0)
    return lo, hi


def constants_of(model: ExplicitModel) -> int:
    """Numbers in the formula: fitted parameters and evolved constants."""
    return sum(1 for k, _ in model.tree if k in (CONST, PARAM))


def loss_of(
    model: ExplicitModel, X: Array, group: npt.NDArray[np.int64], role: Array, objective: str
) -> float:
    """The node loss of a finished model (the same kernel arithmetic)."""
    with np.errstate(all="ignore"):
        f = model.predict(X)
    theta = np.asarray(model.params, dtype=np.float64)
    return float(
        kernel.separation_loss(
            np.ascontiguousarray(f), theta, group, role.astype(np.int64), OBJECTIVES[objective]
        )
    )


# ---- responses and the threshold -----------------------------------------------------
@dataclass(frozen=True)
class Response:
    """How one fault moves a node residual: window mean of R at severity s is
    g1 s + g2 s^2 with scatter sd/sqrt(window) about it (rows of the fault)."""

    g1: float
    g2: float
    sd: float

    def mean(self, s: Array | float) -> Array:
        return np.asarray(self.g1 * np.asarray(s) + self.g2 * np.asarray(s) ** 2, dtype=np.float64)

    def band(self, s: Array | float, window: int) -> tuple[Array, Array]:
        """(worst low, worst high) of |window mean| at severity s."""
        m = np.abs(self.mean(s))
        h = Z_WORST * self.sd / math.sqrt(window)
        return m - h, m + h


def fit_response(r: Array, s: Array, healthy_sd: float) -> Response:
    """Least squares through the origin (R is 0 on average when healthy):
    quadratic where the rows have three or more distinct severities, else
    linear; scatter = RMS about the curve, never below the healthy scatter."""
    r, s = np.asarray(r, dtype=np.float64), np.asarray(s, dtype=np.float64)
    if len(np.unique(np.round(s, 6))) >= 3:
        A = np.column_stack([s, s**2])
        g = np.linalg.lstsq(A, r, rcond=None)[0]
        g1, g2 = float(g[0]), float(g[1])
    else:
        g1, g2 = float(s @ r / (s @ s)), 0.0
    fit = g1 * s + g2 * s**2
    sd = float(np.sqrt(np.mean((r - fit) ** 2))) if len(r) > 2 else 0.0
    return Response(g1, g2, max(sd, healthy_sd))


SEVERITY_GRID = np.round(np.arange(0, int(MAX_SEVERITY * 100) + 1) / 100.0, 2)  # 0.01 % steps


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
        max_pct[f] = float(g[bad[0] - 1]) if bad.size else None
    return NodeThreshold(thr, float(g[i]), min_pct, max_pct, separable)


@dataclass(frozen=True)
class IsolationConfig:
    objective: str = "margin"
    window: int = WINDOW
    settings: GPSettings = INDEX_SETTINGS
    seed: int = 0
    scheduler: str | None = None
    workers: int | None = None


def screen(model: ExplicitModel, X: Array) -> str | None:
    """Why a candidate index cannot ship (None: it can): not finite on a
    training row, a pole between neighbouring rows, or constant."""
    from jetfdi.detection import neighbour_segments, pole_between

    with np.errstate(all="ignore"):
        f = model.predict(X)
    if not np.all(np.isfinite(f)):
        return "not finite on every training row"
    if float(np.max(np.abs(f))) > INDEX_MAGNITUDE:
        return f"values beyond {INDEX_MAGNITUDE:g} on training rows (absurd; beyond float onboard)"
    A, B = neighbour_segments(X)
    if pole_between(model, A, B):
        return "a pole between neighbouring training rows"
    if float(np.std(f)) <= 1e-9 * (1.0 + abs(float(np.mean(f)))):
        return "constant (degenerate)"
    return None


def residual_rows(node: IsolationNode | tuple[ExplicitModel, float], cols: Columns) -> Array:
    """R = F - healthy mean on each row of ``cols``."""
    index, mean = (node.index, node.healthy_mean) if isinstance(node, IsolationNode) else node
    X = np.column_stack([cols[c] for c in index.inputs])
    with np.errstate(all="ignore"):
        out: Array = index.predict(X) - mean
    return out


def train_phase(
    sets: TrainingSets,
    tree: Sequence[Node],
    responses_from: TrainingSets,
    cfg: IsolationConfig,
    sources: Mapping[str, str],
) -> tuple[PhaseIsolation, list[str]]:
    """Evolve, screen and threshold every node of ``tree``. ``responses_from``
    holds the rows (any severities) the response curves are fitted to."""
    from jetfdi import parallel

    if cfg.objective not in OBJECTIVES:
        raise IsolationError(
            f"unknown isolation objective {cfg.objective!r}; use {', '.join(OBJECTIVES)}"
        )
    missing = [f for f in tree[0].faults if f not in sets.faulty] if tree else []
    if missing:
        raise IsolationError(f"{sets.phase}: no training rows for fault(s) {', '.join(missing)}")
    tasks = []
    bounds = phase_bounds(sets)
    for i, nd in enumerate(tree):
        X, g, r = node_rows(sets, nd)
        seed = cfg.seed + 7919 * i
        tasks.append((X, g, r, cfg.objective, cfg.settings, seed, f"{sets.phase} R{i + 1}", bounds))
    results = parallel.run_all(
        evolve_index, tasks, cfg.scheduler, cfg.workers, label=f"{sets.phase} indices"
    )
    notes: list[str] = []
    nodes: list[IsolationNode] = []
    for i, (nd, cands, task) in enumerate(zip(tree, results, tasks, strict=True)):
        name = f"{sets.phase} R{i + 1}"
        picked = _pick(nd, cands, task, sets, responses_from, cfg, name)
        for retry in range(1, NODE_RETRIES + 1):  # bounded: a few fresh seeds
            if not isinstance(picked, list):
                break
            notes.append(f"{name}: every candidate refused; GP run {retry + 1} of this node")
            task = (*task[:5], task[5] + 104729 * retry, *task[6:])
            picked = _pick(nd, evolve_index(*task), task, sets, responses_from, cfg, name)
        if isinstance(picked, list):
            raise IsolationError(
                f"{name}: every candidate index was refused ({'; '.join(sorted(set(picked)))})"
            )
        node, warn = picked
        X, g, r = task[0], task[1], task[2]
        chosen = node.index
        notes.extend(warn)
        if constants_of(chosen) > 5:
            notes.append(f"{name} has {constants_of(chosen)} constants (target at most 5)")
        figures = {
            "loss": loss_of(chosen, X, g, r, cfg.objective),
            "margin": loss_of(chosen, X, g, r, "margin"),
            **node.figures,
        }
        nodes.append(replace(node, figures=figures))
    iso = PhaseIsolation(
        sets.phase, cfg.window, cfg.objective, tuple(nodes), isolable_ranges(nodes), dict(sources)
    )
    return iso, notes


NODE_RETRIES = 2  # fresh GP runs of a node whose candidates were all refused


def _pick(
    nd: Node,
    cands: Sequence[ExplicitModel],
    task: tuple[Any, ...],
    sets: TrainingSets,
    responses_from: TrainingSets,
    cfg: IsolationConfig,
    name: str,
) -> tuple[IsolationNode, list[str]] | list[str]:
    """The candidate that ships (with its warnings), or why each was refused."""
    X, g, r = task[0], task[1], task[2]
    # Every candidate that passes the screens is thresholded on the
    # response rows (other severities, other operating points); the one
    # whose worst cases meet latest (class A isolable from the smallest
    # severity and class B up to the largest) ships; ties go to the GP's
    # order. The training loss alone cannot see an index that behaves at
    # 3 % and scatters wildly at 10 %.
    best: tuple[tuple[bool, float], IsolationNode, list[str]] | None = None
    reasons = []
    for m in cands:
        why = screen(m, X)
        if why is None and not loss_of(m, X, g, r, "margin") < 0:
            why = "no separation: a class-B fault moves it as far as a class-A fault"
        if why is None:
            try:
                node, warn = threshold_node(
                    IsolationNode(nd.a, nd.b, m, 0.0, 1.0, nd.child_a, nd.child_b),
                    sets.healthy,
                    responses_from,
                    cfg.window,
                    name,
                )
            except IsolationError as exc:
                why = str(exc).split(": ", 1)[-1]
            else:
                # at most 5 constants first (the readability target), then latest meet
                meet = node.figures["meet_pct"] if node.figures["separable"] else -1.0
                rank = (constants_of(m) <= 5, meet)
                if best is None or rank > best[0]:
                    best = (rank, node, warn)
                continue
        reasons.append(why)
    if best is None:
        return reasons
    return best[1], best[2]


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
    figures = {
        **node.figures,
        "healthy_sd": healthy_sd,
        "meet_pct": th.meet_pct,
        "min_pct": th.min_pct,
        "max_pct": th.max_pct,
        "responses": {f: {"g1": v.g1, "g2": v.g2, "sd": v.sd} for f, v in resp.items()},
        "separable": th.separable,
    }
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
    return replace(
        iso, window=w, nodes=tuple(nodes), isolable=isolable_ranges(nodes), sources=sources
    ), notes


def isolable_ranges(nodes: Sequence[IsolationNode]) -> dict[str, tuple[float | None, float | None]]:
    """Per fault, along its path: the largest class-A minimum and the smallest
    class-B maximum of the nodes it passes (Table 4.7 combined); min None
    when no severity up to 10 % is isolable (also when the maximum is not
    above the minimum)."""
    out: dict[str, tuple[float | None, float | None]] = {}
    if not nodes:
        return out
    for f in nodes[0].faults:
        lo: float | None = 0.0
        hi: float | None = None
        i: int | None = 0
        while i is not None:  # bounded: each step goes one level down
            nd = nodes[i]
            if f in nd.a:
                m = nd.figures["min_pct"].get(f)
                lo = None if m is None or lo is None else max(lo, m)
                i = nd.child_a
            else:
                m = nd.figures["max_pct"].get(f)
                if m is not None:
                    hi = m if hi is None else min(hi, m)
                i = nd.child_b
        if lo is not None and hi is not None and hi <= lo:
            lo = None  # the path's limits leave no severity: not isolable
        out[f] = (lo, hi)
    return out


def set_seed(cfg: IsolationConfig, phase: str) -> int:
    """The seed the simulated training sets of ``phase`` are drawn with (the
    bundle records it, so the baselines can be trained on the same sets)."""
    return cfg.seed + 101 + FAULTS.index("none") + (0 if phase == "takeoff" else 1)


def train(
    table: SnapshotTable | None,
    phases: Sequence[str],
    cfg: IsolationConfig,
    source: str,
    engine: str = "reference",
    noise: bool = False,
    where: str = "data",
) -> tuple[tuple[PhaseIsolation, ...], list[str]]:
    """Isolation for each phase: the fault tree from signature correlation,
    then ``train_phase``. ``source`` "data": the fault-labelled rows of
    ``table`` (signatures by healthy regression, responses from the same
    rows); "simulator": sets drawn from libengine (signatures from exact
    twins at 2 %, responses at several severities)."""
    from jetfdi import fault_tree

    out: list[PhaseIsolation] = []
    notes: list[str] = []
    for phase in phases:
        if source == "simulator":
            sig = fault_tree.simulated_signatures(phase, engine=engine)
            sets = simulated_sets(phase, engine, seed=set_seed(cfg, phase), noise=noise)
            responses = simulated_responses(
                phase, engine, seed=cfg.seed + 202 + PHASES.index(phase), noise=noise
            )
        else:
            assert table is not None
            sets = table_sets(table, phase, where)
            missing = [f for f in FAULTS[1:] if f not in sets.faulty]
            if missing:
                notes.append(
                    f"warning: {phase}: no fault-labelled rows for {', '.join(missing)}; the tree "
                    f"isolates only the {len(sets.faulty)} faults it has seen"
                )
            try:
                sig = fault_tree.table_signatures(table, phase)
            except ValueError as exc:
                raise IsolationError(f"{where}: {phase}: signatures: {exc}") from None
            responses = sets
        tree = fault_tree.build_tree(sig.faults, fault_tree.counts(sig))
        sources = {"signatures": sig.source, "training": sets.source, "responses": responses.source}
        iso, n = train_phase(sets, tree, responses, cfg, sources)
        out.append(iso)
        notes.extend(n)
    return tuple(out), notes
