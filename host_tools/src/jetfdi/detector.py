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
   non-finite model output gives ``MODEL_NONFINITE``.
5. **Commit.** Only a snapshot that passed 1-4 for every variant changes the
   state: each variant's z enters its window (a ring of the last ``window``
   values). Any other status leaves the state exactly as it was.
6. **Statistic.** Once a variant's window is full, its statistic is the
   mean of the window (summed oldest first, divided by ``window``); before,
   the variant is not ready and raises no alarm.
7. **Decision.** A ready variant alarms when |statistic| > threshold (strict).
   The phase alarms when any variant does (rule ``any``: each variant is
   blind where another is not, and the budget was split among them).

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

from jetfdi.bundle import Bundle, PhaseDetection
from jetfdi.snapshots import EGT

Array = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
COMBINED = "combined"  # the name of a phase's rule as a detector in reports


class Status(IntEnum):
    OK = 0
    INVALID_INPUT = 1  # a field the phase reads is NaN or Inf
    UNKNOWN_PHASE = 2  # the bundle has no detector for this phase
    OUT_OF_ENVELOPE = 3  # outside the validated envelope (or in no regime)
    MODEL_NONFINITE = 4  # a formula gave NaN or Inf


@dataclass
class PhaseState:
    """Caller-owned state of one phase: per variant a ring of the last
    ``window`` scaled residuals, its next slot and how many it holds."""

    rings: list[list[float]]
    head: list[int]
    count: list[int]

    def copy(self) -> PhaseState:
        return PhaseState([list(r) for r in self.rings], list(self.head), list(self.count))


@dataclass(frozen=True)
class StepResult:
    status: Status
    regime: int = -1  # index of the regime box, -1 when not OK
    residual_K: tuple[float, ...] = ()  # per variant; empty when not OK
    statistic: tuple[float | None, ...] = ()  # per variant; None until the window is full
    alarms: tuple[bool, ...] = ()  # per variant
    alarm: bool = False  # the phase's rule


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

    def first_alarm(self, variant: int | None = None, start: int = 0) -> int | None:
        a = self.alarm if variant is None else self.alarms[variant]
        idx = np.flatnonzero(a[start:])
        return int(idx[0]) + start if idx.size else None


class PhaseDetector:
    """One phase of a bundle, as libfdi runs it."""

    def __init__(self, phase: PhaseDetection) -> None:
        self.phase = phase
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
        self.columns = tuple(dict.fromkeys(cols))  # what a snapshot must carry, finite
        # per variant, per regime: (model, scale)
        self._models = [[(rm.model, rm.scale_K) for rm in v.regimes] for v in phase.variants]

    def new_state(self) -> PhaseState:
        return PhaseState(
            [[0.0] * w for w in self.windows], [0] * len(self.windows), [0] * len(self.windows)
        )

    # ---- one snapshot ------------------------------------------------------
    @np.errstate(all="ignore")
    def step(self, state: PhaseState, snapshot: Mapping[str, float]) -> StepResult:
        x = {}
        for c in self.columns:
            v = snapshot.get(c)
            if v is None or not np.isfinite(v):
                return StepResult(Status.INVALID_INPUT)
            x[c] = float(v)
        for b in self.envelope:
            if not b.lo <= x[b.column] <= b.hi:
                return StepResult(Status.OUT_OF_ENVELOPE)
        k = next(
            (
                i
                for i, box in enumerate(self.boxes)
                if all(b.lo <= x[b.column] < b.hi for b in box.bounds)
            ),
            -1,
        )
        if k < 0:
            return StepResult(Status.OUT_OF_ENVELOPE)
        residuals, scaled = [], []
        for per_regime in self._models:
            model, scale = per_regime[k]
            row = np.array([[x[c] for c in model.inputs]])
            r = x[EGT] - float(model.predict(row)[0])
            if not np.isfinite(r):
                return StepResult(Status.MODEL_NONFINITE)
            residuals.append(r)
            scaled.append(r / scale)
        stats: list[float | None] = []
        alarms: list[bool] = []
        for j, z in enumerate(scaled):  # commit: every check has passed
            w = self.windows[j]
            state.rings[j][state.head[j]] = z
            state.head[j] = (state.head[j] + 1) % w
            state.count[j] = min(state.count[j] + 1, w)
            if state.count[j] < w:
                stats.append(None)
                alarms.append(False)
                continue
            total = 0.0
            for i in range(w):  # oldest first
                total += state.rings[j][(state.head[j] + i) % w]
            s = total / w
            stats.append(s)
            alarms.append(abs(s) > self.thresholds[j])
        return StepResult(Status.OK, k, tuple(residuals), tuple(stats), tuple(alarms), any(alarms))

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
        for j, per_regime in enumerate(self._models):
            for k, (model, scale) in enumerate(per_regime):
                m = (status == 0) & (regime == k)
                if m.any():
                    X = np.column_stack([cols[c][m] for c in model.inputs])
                    r[j, m] = cols[EGT][m] - model.predict(X)
                    z[j, m] = r[j, m] / scale
        bad = (status == 0) & ~np.all(np.isfinite(r), axis=0)
        status[bad] = Status.MODEL_NONFINITE
        ok = status == 0
        regime[~ok] = -1
        r[:, ~ok] = np.nan
        stat = np.full((nv, n), np.nan)
        alarms = np.zeros((nv, n), dtype=bool)
        for j in range(nv):
            stat[j], alarms[j] = window_decisions(z[j], ok, self.windows[j], self.thresholds[j])
        return Run(status, regime, r, stat, alarms, np.asarray(alarms.any(axis=0)), self.variants)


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

    def __init__(self, bundle: Bundle) -> None:
        self.phases = {p.phase: PhaseDetector(p) for p in bundle.phases}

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
