"""The detector specification: what libfdi does with each snapshot.

This module is the executable specification of onboard detection. Every
evaluation, plot and benchmark runs the bundle through it, and libfdi
implements exactly this (DESIGN.md "The detector specification"). Read it
next to the C. Per phase there is one state; per snapshot of that phase:

1. **Validate.** Every field the phase reads (model inputs, EGT, regime and
   envelope columns) must be finite, else ``INVALID_INPUT``. A phase the
   bundle has no detector for gives ``UNKNOWN_PHASE``.
2. **Envelope.** Each envelope column must lie in its [min, max] widened by
   ``margin`` x span on both sides, else ``OUT_OF_ENVELOPE``.
3. **Regime.** The first regime box (in bundle order) that contains the
   snapshot: lo <= x < hi on every bound, an open end being infinite. The
   boxes of a phase tile the space; a snapshot in none is out of envelope.
4. **Per variant** (external, internal): normalise the model's inputs,
   x_n = (x - min) / span (``jetfdi.normalisation``); evaluate the formula
   with the protected operators (``gp.primitives``); residual r = measured
   EGT - model EGT; scaled residual z = r / scale_K of the regime. A
   non-finite z, or |z| > ``VALUE_LIMIT`` (a formula far outside its
   domain, whose window sums could overflow in float), gives
   ``MODEL_NONFINITE``.
5. **Commit.** Only a snapshot that passed 1-4 for every variant changes the
   state: each variant's z enters its window (a ring of the last ``window``
   values). Any other status leaves the state exactly as it was.
6. **Statistic.** Once a variant's window is full, its statistic is the
   mean of the window (summed oldest first, divided by ``window``); before,
   the variant is not ready and raises no alarm.
7. **Decision.** A ready variant alarms when |statistic| > threshold (strict).
   The phase alarms when any variant does (rule ``any``: each variant is
   blind where another is not, and the budget was split among them).

Isolation (when the bundle has a tree for the phase; thesis 4.1.2):

8. **Latch.** The first alarm latches the phase as detected; the alarming
   snapshot is the first of the isolation window.
9. **Collect.** While detected and not yet isolated, every snapshot also
   evaluates every node's fault index F_i (normalised inputs, protected
   operators) and R_i = F_i - healthy mean; a non-finite R_i, or |R_i| >
   ``VALUE_LIMIT`` x threshold_i, gives ``MODEL_NONFINITE`` and, as in
   step 5, the snapshot changes nothing. An
   accepted snapshot adds each R_i to its node's sum.
10. **Walk.** When the isolation window (``window`` snapshots, 15 by
   default) is full, the tree is walked from the root: at node i the mean
   R_i (sum / window) goes to class A when |mean| > threshold_i (strict),
   else class B; the class's child node is next, until a class is a single
   fault. The fault, the nodes visited and their means are the result, and
   stay latched (a later snapshot changes neither) until a new state.

Nothing non-finite reaches an output: a step that is not ``OK`` reports its
status and no statistic.

``PhaseDetector.step`` is that procedure for one snapshot; ``run`` is the
same over a whole sequence at once (numpy), and a test proves they agree.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np
import numpy.typing as npt

from jetfdi.bundle import Bundle, PhaseDetection, PhaseIsolation
from jetfdi.snapshots import EGT

Array = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
COMBINED = "combined"  # the name of a phase's rule as a detector in reports


# A scaled residual beyond this many thresholds (or a fault-index residual
# beyond this many times its node's threshold) is a formula outside its
# domain, treated like NaN: its window sums stay far from overflow in float.
VALUE_LIMIT = 1e6


class Status(IntEnum):
    OK = 0
    INVALID_INPUT = 1  # a field the phase reads is NaN or Inf
    UNKNOWN_PHASE = 2  # the bundle has no detector for this phase
    OUT_OF_ENVELOPE = 3  # outside the validated envelope (or in no regime)
    MODEL_NONFINITE = 4  # a formula gave NaN, Inf or a value beyond VALUE_LIMIT


@dataclass
class PhaseState:
    """Caller-owned state of one phase: per variant a ring of the last
    ``window`` scaled residuals, its next slot and how many it holds."""

    rings: list[list[float]]
    head: list[int]
    count: list[int]
    detected: bool = False  # latched at the first alarm
    collected: int = 0  # snapshots in the isolation window so far
    sums: list[float] = field(default_factory=list)  # per node, sum of R_i over the window
    isolation: Isolation | None = None  # the latched result of the walk

    def copy(self) -> PhaseState:
        return PhaseState(
            [list(r) for r in self.rings],
            list(self.head),
            list(self.count),
            self.detected,
            self.collected,
            list(self.sums),
            self.isolation,
        )


@dataclass(frozen=True)
class Isolation:
    """The result of the walk: the fault, the nodes visited (root first) and
    the window mean of each visited node's residual."""

    fault: str
    path: tuple[int, ...]
    means: tuple[float, ...]


@dataclass(frozen=True)
class StepResult:
    status: Status
    regime: int = -1  # index of the regime box, -1 when not OK
    residual_K: tuple[float, ...] = ()  # per variant; empty when not OK
    statistic: tuple[float | None, ...] = ()  # per variant; None until the window is full
    alarms: tuple[bool, ...] = ()  # per variant
    alarm: bool = False  # the phase's rule
    detected: bool = False  # latched: an alarm has happened in this state
    collected: int = 0  # snapshots in the isolation window so far
    isolation: Isolation | None = None  # latched once the window is full


@dataclass(frozen=True)
class Run:
    """A whole sequence through ``run``: one entry per row."""

    status: npt.NDArray[np.int8]
    regime: npt.NDArray[np.intp]  # -1 where not OK
    residual_K: Array  # (variants, rows), NaN where not OK
    statistic: Array  # (variants, rows), NaN where not OK or not ready
    alarms: BoolArray  # (variants, rows)
    alarm: BoolArray  # (rows,)
    variants: tuple[str, ...] = field(default=())
    detected_at: int | None = None  # row of the first alarm
    isolated_at: int | None = None  # row where the isolation window filled
    isolation: Isolation | None = None

    def first_alarm(self, variant: int | None = None, start: int = 0) -> int | None:
        a = self.alarm if variant is None else self.alarms[variant]
        idx = np.flatnonzero(a[start:])
        return int(idx[0]) + start if idx.size else None


class PhaseDetector:
    """One phase of a bundle, as libfdi runs it. ``real`` np.float32 makes
    ``step`` the reference for libfdi built in ``float``: every constant
    (bounds, normalisation, parameters, scales, thresholds, healthy means)
    rounded to single precision and every operation done in it, in the
    order the C does them. ``run`` is always double."""

    def __init__(
        self,
        phase: PhaseDetection,
        isolation: PhaseIsolation | None = None,
        real: type = np.float64,
    ) -> None:
        self.phase = phase
        self.real = real
        self.tree = isolation
        self.variants = tuple(v.variant for v in phase.variants)
        self.boxes = phase.regime_boxes()
        self.windows = tuple(v.window for v in phase.variants)
        self.thresholds = tuple(v.threshold for v in phase.variants)
        self.envelope = phase.envelope.widened()
        cols: list[str] = [EGT]
        for v in phase.variants:
            for rm in v.regimes:
                cols.extend(rm.model.inputs)
        for box in self.boxes:
            cols.extend(b.column for b in box.bounds)
        cols.extend(b.column for b in self.envelope)
        if isolation is not None:
            for nd in isolation.nodes:
                cols.extend(nd.index.inputs)
        self.columns = tuple(dict.fromkeys(cols))  # what a snapshot must carry, finite
        # per variant, per regime: (model, scale)
        self.models = [[(rm.model, rm.scale_K) for rm in v.regimes] for v in phase.variants]

    def new_state(self) -> PhaseState:
        n_nodes = len(self.tree.nodes) if self.tree is not None else 0
        return PhaseState(
            [[0.0] * w for w in self.windows],
            [0] * len(self.windows),
            [0] * len(self.windows),
            sums=[0.0] * n_nodes,
        )

    def _residuals(self, x: Mapping[str, float]) -> list[float]:
        """Step 9: R_i of every node on one snapshot."""
        assert self.tree is not None
        out = []
        for nd in self.tree.nodes:
            row: Array = np.array([[x[c] for c in nd.index.inputs]], dtype=self.real)
            out.append(nd.index.predict(row, self.real)[0] - self.real(nd.healthy_mean))
        return out

    def regime_of(self, x: Mapping[str, float]) -> int:
        """Step 3: the first regime box (bundle order) that holds ``x``, -1
        if none; bounds in the detector's precision."""
        R = self.real
        for i, box in enumerate(self.boxes):
            if all(R(b.lo) <= x[b.column] < R(b.hi) for b in box.bounds):
                return i
        return -1

    def walk(self, means: Sequence[float]) -> Isolation:
        """Step 10 on the window mean of every node's residual."""
        assert self.tree is not None
        nodes = self.tree.nodes
        path: list[int] = []
        i: int | None = 0
        fault = ""
        while i is not None:  # bounded: children come after their parent
            nd = nodes[i]
            path.append(i)
            above = abs(means[i]) > self.real(nd.threshold)
            cls, i = (nd.a, nd.child_a) if above else (nd.b, nd.child_b)
            if i is None:
                fault = cls[0]
        return Isolation(fault, tuple(path), tuple(float(means[j]) for j in path))

    # ---- one snapshot ------------------------------------------------------
    @np.errstate(all="ignore")
    def step(self, state: PhaseState, snapshot: Mapping[str, float]) -> StepResult:
        R = self.real
        x = {}
        for c in self.columns:
            v = snapshot.get(c)
            if v is None or not np.isfinite(v):
                return StepResult(Status.INVALID_INPUT)
            x[c] = R(v)
            if not np.isfinite(x[c]):  # finite in double, beyond float's range
                return StepResult(Status.INVALID_INPUT)
        for b in self.envelope:
            if not R(b.lo) <= x[b.column] <= R(b.hi):
                return StepResult(Status.OUT_OF_ENVELOPE)
        k = self.regime_of(x)
        if k < 0:
            return StepResult(Status.OUT_OF_ENVELOPE)
        residuals, scaled = [], []
        for per_regime in self.models:
            model, scale = per_regime[k]
            row: Array = np.array([[x[c] for c in model.inputs]], dtype=R)
            r = x[EGT] - model.predict(row, R)[0]
            z = r / R(scale)
            if not abs(z) <= R(VALUE_LIMIT):  # also NaN
                return StepResult(Status.MODEL_NONFINITE)
            residuals.append(float(r))
            scaled.append(z)
        stats: list[float | None] = []
        alarms: list[bool] = []
        rings = [list(r) for r in state.rings]  # tentative: committed below
        heads, counts = list(state.head), list(state.count)
        for j, z in enumerate(scaled):
            w = self.windows[j]
            rings[j][heads[j]] = z
            heads[j] = (heads[j] + 1) % w
            counts[j] = min(counts[j] + 1, w)
            if counts[j] < w:
                stats.append(None)
                alarms.append(False)
                continue
            total = R(0.0)
            for i in range(w):  # oldest first
                total += rings[j][(heads[j] + i) % w]
            s = total / R(w)
            stats.append(float(s))
            alarms.append(bool(abs(s) > R(self.thresholds[j])))
        alarm = any(alarms)
        detected = state.detected or alarm
        collecting = self.tree is not None and detected and state.isolation is None
        iso_r = self._residuals(x) if collecting else []
        nodes = self.tree.nodes if self.tree is not None else ()
        for r_i, nd in zip(iso_r, nodes, strict=False):
            if not abs(r_i) <= R(VALUE_LIMIT) * R(nd.threshold):  # also NaN
                return StepResult(Status.MODEL_NONFINITE)
        # commit: every check has passed
        state.rings, state.head, state.count = rings, heads, counts
        state.detected = detected
        if collecting:
            assert self.tree is not None
            for i, r_i in enumerate(iso_r):
                state.sums[i] += r_i
            state.collected += 1
            if state.collected == self.tree.window:
                state.isolation = self.walk([t / R(self.tree.window) for t in state.sums])
        return StepResult(
            Status.OK,
            k,
            tuple(residuals),
            tuple(stats),
            tuple(alarms),
            alarm,
            state.detected,
            state.collected,
            state.isolation,
        )

    # ---- a whole sequence ------------------------------------------------------
    @np.errstate(all="ignore")  # non-finite values become statuses, never warnings
    def run(self, cols: Mapping[str, Array]) -> Run:
        """``step`` over every row from a fresh state, vectorised."""
        n = len(cols[EGT])
        status = np.zeros(n, dtype=np.int8)
        for c in self.columns:
            v = cols.get(c)
            if v is None:
                status[:] = Status.INVALID_INPUT
                break
            status[(status == 0) & ~np.isfinite(v)] = Status.INVALID_INPUT
        with np.errstate(invalid="ignore"):
            for b in self.envelope:
                v = cols[b.column]
                status[(status == 0) & ~((v >= b.lo) & (v <= b.hi))] = Status.OUT_OF_ENVELOPE
            regime = np.full(n, -1, dtype=np.intp)
            for k, box in enumerate(self.boxes):
                m = (status == 0) & (regime < 0)
                for b in box.bounds:
                    v = cols[b.column]
                    m &= (v >= b.lo) & (v < b.hi)
                regime[m] = k
        status[(status == 0) & (regime < 0)] = Status.OUT_OF_ENVELOPE
        nv = len(self.variants)
        r = np.full((nv, n), np.nan)
        z = np.full((nv, n), np.nan)
        for j, per_regime in enumerate(self.models):
            for k, (model, scale) in enumerate(per_regime):
                m = (status == 0) & (regime == k)
                if m.any():
                    X = np.column_stack([cols[c][m] for c in model.inputs])
                    r[j, m] = cols[EGT][m] - model.predict(X)
                    z[j, m] = r[j, m] / scale
        bad = (status == 0) & ~np.all(np.abs(z) <= VALUE_LIMIT, axis=0)
        status[bad] = Status.MODEL_NONFINITE
        ok = status == 0
        regime[~ok] = -1
        r[:, ~ok] = np.nan
        stat = np.full((nv, n), np.nan)
        alarms = np.zeros((nv, n), dtype=bool)
        for j in range(nv):
            stat[j], alarms[j] = window_decisions(z[j], ok, self.windows[j], self.thresholds[j])
        alarm = np.asarray(alarms.any(axis=0))
        if self.tree is None or not alarm.any():
            return Run(status, regime, r, stat, alarms, alarm, self.variants)
        # Isolation: rows from the first alarm on evaluate the indices; a row
        # whose index is not finite is refused (MODEL_NONFINITE) and the
        # windows are recomputed without it, until the first alarm stands.
        node_r = np.full((len(self.tree.nodes), n), np.nan)
        for _ in range(n + 1):  # bounded: each pass refuses at least one row or ends
            first = int(np.flatnonzero(alarm)[0])
            rows = np.flatnonzero(ok & (np.arange(n) >= first))
            for i, nd in enumerate(self.tree.nodes):
                X = np.column_stack([cols[c][rows] for c in nd.index.inputs])
                node_r[i, rows] = nd.index.predict(X) - nd.healthy_mean
            limit = VALUE_LIMIT * np.array([nd.threshold for nd in self.tree.nodes])[:, None]
            bad = rows[~np.all(np.abs(node_r[:, rows]) <= limit, axis=0)]
            if bad.size == 0:
                break
            status[bad] = Status.MODEL_NONFINITE
            ok[bad] = False
            regime[bad] = -1
            r[:, bad] = np.nan
            node_r[:, bad] = np.nan
            for j in range(nv):
                stat[j], alarms[j] = window_decisions(z[j], ok, self.windows[j], self.thresholds[j])
            alarm = np.asarray(alarms.any(axis=0))
            if not alarm.any():
                return Run(status, regime, r, stat, alarms, alarm, self.variants)
        window = self.tree.window
        if len(rows) < window:
            return Run(status, regime, r, stat, alarms, alarm, self.variants, first)
        at = rows[:window]
        sums = [0.0] * len(self.tree.nodes)
        for i in range(len(self.tree.nodes)):
            for q in at:  # in row order, as step does
                sums[i] += float(node_r[i, q])
        iso = self.walk([t / window for t in sums])
        return Run(status, regime, r, stat, alarms, alarm, self.variants, first, int(at[-1]), iso)


def window_decisions(
    z: Array, ok: BoolArray, window: int, threshold: float
) -> tuple[Array, BoolArray]:
    """Steps 5-7 over a sequence: the rows where ``ok`` enter the window in
    order; from the window-th such row on, statistic = window mean and alarm
    = |statistic| > threshold. NaN and False elsewhere."""
    n = len(z)
    stat = np.full(n, np.nan)
    alarms = np.zeros(n, dtype=bool)
    rows = np.flatnonzero(ok)
    if len(rows) >= window:
        s = np.lib.stride_tricks.sliding_window_view(z[rows], window).sum(axis=1) / window
        stat[rows[window - 1 :]] = s
        alarms[rows[window - 1 :]] = np.abs(s) > threshold
    return stat, alarms


class Detector:
    """All phases of a bundle: a snapshot goes to its phase's detector."""

    def __init__(self, bundle: Bundle, real: type = np.float64) -> None:
        self.phases = {
            p.phase: PhaseDetector(p, bundle.isolation_of(p.phase), real) for p in bundle.phases
        }

    def new_states(self) -> dict[str, PhaseState]:
        return {name: d.new_state() for name, d in self.phases.items()}

    def step(
        self, states: dict[str, PhaseState], phase: str, snapshot: Mapping[str, float]
    ) -> StepResult:
        det = self.phases.get(phase)
        if det is None:
            return StepResult(Status.UNKNOWN_PHASE)
        return det.step(states[phase], snapshot)


def status_counts(statuses: Sequence[int] | npt.NDArray[np.int8]) -> dict[str, int]:
    """How many rows got each status (names as in ``Status``), zeros left out."""
    a = np.asarray(statuses)
    return {s.name.lower(): int((a == s).sum()) for s in Status if (a == s).any()}
