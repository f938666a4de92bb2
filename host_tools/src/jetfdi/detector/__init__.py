"""The detector specification: what libfdi does with each snapshot.

This package is the executable specification of the onboard monitor. Every
evaluation, plot and benchmark runs the bundle through it, and libfdi
implements exactly this (DESIGN.md "The detector specification"). Read it
next to ``libfdi/src/fdi_method.h``, which states the same steps in the same
order and names the C function of each. Per phase there is one state; per snapshot of that phase:

1. **Validate.** Every field the phase reads (model inputs, EGT, regime and
   envelope columns, fault-index inputs) must be finite and inside its
   plausible range (``jetfdi.snapshots.PLAUSIBLE``, what the CSV reader
   refuses: an EGT of 0 K is a dead sensor, not a reading), else
   ``INVALID_INPUT``. A phase the bundle has no detector for gives
   ``UNKNOWN_PHASE``.
2. **Envelope.** Each envelope column must lie in its [min, max] widened by
   ``margin`` x span on both sides, else ``OUT_OF_ENVELOPE``.
3. **Regime.** The first regime box (in bundle order) that contains the
   snapshot: lo <= x < hi on every bound, an open end being infinite
   (``jetfdi.regimes.regime_index``). The boxes of a phase tile the space;
   a snapshot in none is out of envelope.
4. - 6. **Detection**, by the phase's detection method: residuals, the
   window statistic (read-only), the decision: ``egt_models`` or
   ``residual_vector`` (``jetfdi.methods.<method>.spec``).
7. **Isolation residuals**, by the phase's isolation method, while the
   phase is detected (latched now or earlier) and not yet isolated:
   ``fault_tree`` or ``signatures`` (``jetfdi.methods.<method>.spec``). A
   snapshot whose isolation residuals are refused (a fault index outside
   its domain) is left out of the isolation window; detection still takes
   it (neither part vetoes the other). After an "unknown" result (not
   settled: step 9) the isolation is re-armed: the next window opens at a
   snapshot that alarms now, and then collects every snapshot until full,
   as the first one did from the first alarm.
8. **Commit.** Only a snapshot that passed 1-7 changes the state: the
   detection windows take its residuals, the first alarm latches the phase
   as detected, the isolation window takes its residuals. Any other status
   leaves the state exactly as it was.
9. **Isolate**, when the isolation window is full: the walk. A named fault
   stays latched until a new state. An "unknown" one (signatures: the
   window shows no fault beyond the noise, as after a false alarm; or a
   sensor or input bias, as a glitch shows; two faults; unexplained) is
   reported and not latched: it stands until the next window's walk, which
   opens at the next snapshot that alarms (step 7), so a glitch or a false
   alarm never uses up the isolation of a fault that comes later.

Nothing non-finite reaches an output: a step that is not ``OK`` reports its
status and no statistic.

``PhaseDetector.step`` is that procedure for one snapshot; ``run`` is the
same over a whole sequence at once (numpy), and a test proves they agree.
A method's steps are one class in its package's ``spec.py``
(``DETECTION_SPECS``, ``ISOLATION_SPECS`` name them), with one emitter in
codegen and one C file in libfdi.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from jetfdi import corrected
from jetfdi.bundle import (
    Bundle,
    DetectionPart,
    IsolationPart,
    PhaseDetection,
    PhaseIsolation,
    PhaseSignatures,
)
from jetfdi.methods.egt_models.spec import EgtModelsSpec, window_decisions
from jetfdi.methods.fault_tree.spec import FaultTreeSpec, TreeState
from jetfdi.methods.residual_vector.part import ResidualVectorDetection
from jetfdi.methods.residual_vector.spec import ResidualVectorSpec
from jetfdi.methods.signatures.spec import SignaturesSpec, SignatureState
from jetfdi.regimes import DERIVED, regime_index, regime_of
from jetfdi.snapshots import EGT, PLAUSIBLE
from jetfdi.status import VALUE_LIMIT, Isolation, Status
from jetfdi.window import Ring

Array = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
COMBINED = "combined"  # the name of a phase's rule as a detector in reports


class DetectionSpec(Protocol):
    """What a detection method's block gives the specification: its steps
    4-6 on one snapshot (``decide``, read-only) and its part of step 8
    (``commit``), the same over a sequence (``residuals``, ``refused``,
    ``decisions``), and its statistics named as variants."""

    variants: tuple[str, ...]
    windows: tuple[int, ...]
    thresholds: tuple[float, ...]
    models: Any

    def columns(self) -> list[str]: ...
    def new_state(self) -> Any: ...
    def decide(self, state: Any, x: Mapping[str, float], k: int, busy: bool = False) -> Any: ...
    def commit(self, state: Any, d: Any) -> None: ...
    def residuals(
        self, cols: Mapping[str, Array], regime: npt.NDArray[np.intp]
    ) -> tuple[Array, Array]: ...
    def refused(self, z: Array) -> BoolArray: ...
    def decisions(self, z: Array, ok: BoolArray) -> tuple[Array, BoolArray, BoolArray]: ...

    # the self-test's probes (``jetfdi.detector.selftest``); ``sees_every_fault``:
    # it watches every sensor, so every fault at the self-test's severity must alarm
    sees_every_fault: bool

    def beyond_noise(self) -> float: ...

    def fitted_models(self) -> list[Any]: ...
    def tested_variants(self) -> range: ...
    def healthy(
        self, cols: Mapping[str, Array], regime: npt.NDArray[np.intp], variant: int = 0
    ) -> dict[str, Array]: ...
    def faulty(self, cols: Mapping[str, Array]) -> dict[str, Array]: ...
    def fault_text(self, j: int) -> str: ...


# The methods' specifications, by the name the bundle records.
DETECTION_SPECS: dict[str, type[EgtModelsSpec] | type[ResidualVectorSpec]] = {
    PhaseDetection.METHOD: EgtModelsSpec,
    ResidualVectorDetection.METHOD: ResidualVectorSpec,
}
ISOLATION_SPECS: dict[str, type[FaultTreeSpec] | type[SignaturesSpec]] = {
    PhaseIsolation.METHOD: FaultTreeSpec,
    PhaseSignatures.METHOD: SignaturesSpec,
}


@dataclass
class PhaseState:
    """Caller-owned state of one phase: the detection method's part, the
    latch, and the isolation method's part."""

    detection: Any  # the detection method's part (window rings, jetfdi.window)
    detected: bool = False  # latched at the first alarm
    isolation: TreeState | SignatureState = field(default_factory=TreeState)

    def copy(self) -> PhaseState:
        return PhaseState(self.detection.copy(), self.detected, self.isolation.copy())

    def relearn(self, fresh: PhaseState) -> None:
        """libfdi's ``fdi_relearn`` for this phase (after a wash or a sensor
        change): a tracked detector learns its baseline anew (its first
        baseline kept), the latches and the isolation window are cleared
        (``fresh``: a new state of the phase, whose isolation part is taken).
        Untracked: as a new state (``fresh``'s detection part: any method's)."""
        relearn = getattr(self.detection, "relearn", None)
        if relearn is not None:
            relearn()
        else:
            self.detection = fresh.detection
        self.detected = False
        self.isolation = fresh.isolation

    def sensor_out(self, fresh: PhaseState) -> None:
        """libfdi's ``fdi_sensor_out`` for this phase (a tracked one): the
        window emptied (its vectors held the failed sensor), the latches and
        the isolation window cleared; the baseline kept (the sensors left
        have theirs) and no new learning."""
        self.detection.ring = Ring.empty(self.detection.ring.window, len(self.detection.base))
        self.detected = False
        self.isolation = fresh.isolation


@dataclass(frozen=True)
class StepResult:
    status: Status
    regime: int = -1  # index of the regime box, -1 when not OK
    residual_K: tuple[float, ...] = ()  # per variant; empty when not OK
    statistic: tuple[float | None, ...] = ()  # per variant; None until the window is full
    variant_alarm: tuple[bool, ...] = ()  # per variant (libfdi: fdi_result.variant_alarm)
    alarm: bool = False  # the phase's rule
    detected: bool = False  # latched: an alarm has happened in this state
    collected: int = 0  # snapshots in the isolation window so far
    isolation: Isolation | None = None  # latched once the window is full
    contributions: tuple[float, ...] = ()  # residual_vector: each component's part of it
    learning: bool = False  # a tracked phase learning its baseline (no statistic, no alarm)
    matched: float | None = None  # a tracked phase's matched statistic; None: not judged


@dataclass(frozen=True)
class Run:
    """A whole sequence through ``run``: one entry per row."""

    status: npt.NDArray[np.int8]
    regime: npt.NDArray[np.intp]  # -1 where not OK
    residual_K: Array  # (variants, rows), NaN where not OK
    statistic: Array  # (variants, rows), NaN where not OK or not ready
    variant_alarm: BoolArray  # (variants, rows)
    alarm: BoolArray  # (rows,)
    variants: tuple[str, ...] = field(default=())
    detected_at: int | None = None  # row of the first alarm
    isolated_at: int | None = None  # row where the isolation window of `isolation` filled
    isolation: Isolation | None = None  # the last walk's (an unknown one re-arms: step 7)
    first_isolated_at: int | None = None  # row of the first walk (libfdi's isolated latch)

    @property
    def outcome(self) -> str:
        """The sequence's isolation outcome: the fault named, "missed" (no
        alarm) or "incomplete" (an alarm too late for the isolation window)."""
        if self.isolation is not None:
            return self.isolation.fault
        return "missed" if self.detected_at is None else "incomplete"


class PhaseDetector:
    """One phase of a bundle, as libfdi runs it. ``real`` np.float32 makes
    ``step`` the reference for libfdi built in ``float``: every constant
    (bounds, normalisation, parameters, scales, thresholds, healthy means)
    rounded to single precision and every operation done in it, in the
    order the C does them. ``run`` is always double."""

    def __init__(
        self,
        phase: DetectionPart,
        isolation: IsolationPart | None = None,
        real: type = np.float64,
        out: str | None = None,
    ) -> None:
        self.phase = phase
        self.real = real
        self.out = out  # a watched sensor declared failed (sensor_out), None: none
        if out is not None and not (
            isinstance(phase, ResidualVectorDetection) and out in phase.sensors
        ):
            raise ValueError(f"{phase.phase}: {out} is not a sensor this phase watches")
        if out is not None and isolation is not None and isolation.method != "signatures":
            raise ValueError(f"{phase.phase}: a failed sensor needs isolation by signatures")
        more = {} if out is None else {"out": out}
        self.detection: DetectionSpec = DETECTION_SPECS[phase.method](
            phase,  # type: ignore[arg-type]  # the registry pairs each spec with its part
            real,
            **more,
        )
        self.isolator = (
            None
            if isolation is None
            else ISOLATION_SPECS[isolation.method](
                isolation,  # type: ignore[arg-type]  # the registry pairs spec and part
                real,
                phase,  # type: ignore[arg-type]
                **more,
            )
        )
        self.tree = isolation
        self.boxes = phase.regime_boxes()
        self.envelope = phase.envelope.widened()
        cols: list[str] = self.detection.columns()
        for box in self.boxes:  # a derived column's (regimes.DERIVED) are its sources
            for b in box.bounds:
                cols.extend(corrected.MEASURED if b.column in DERIVED else (b.column,))
        cols.extend(b.column for b in self.envelope)
        if self.isolator is not None:
            cols.extend(self.isolator.columns())
        self.columns = tuple(dict.fromkeys(cols))  # what a snapshot must carry, finite
        if out is not None and out in self.columns:
            raise ValueError(f"{phase.phase}: {out} bounds a regime: it cannot be declared failed")
        # the detection method's tables, as codegen and the reports read them
        self.variants = self.detection.variants
        self.windows = self.detection.windows
        self.thresholds = self.detection.thresholds
        self.models = self.detection.models

    def new_state(self) -> PhaseState:
        tree = self.isolator.new_state() if self.isolator is not None else TreeState(sums=[])
        return PhaseState(self.detection.new_state(), isolation=tree)

    def sensor_out(self, sensor: str, state: PhaseState | None = None) -> PhaseDetector:
        """This phase with ``sensor`` declared failed (libfdi's
        ``fdi_sensor_out``): the detector that judges the sensors left, and
        ``state`` (if given) made ready for it (``PhaseState.sensor_out``).
        Only a tracked phase with ``out_thresholds``; ``relearn`` with this
        detector's ``full`` one after the sensor is replaced."""
        d = PhaseDetector(self.phase, self.tree, self.real, sensor)
        if state is not None:
            state.sensor_out(d.new_state())
        return d

    @property
    def full(self) -> PhaseDetector:
        """The phase with every sensor (what ``fdi_relearn`` restores)."""
        return self if self.out is None else PhaseDetector(self.phase, self.tree, self.real)

    def regime_of(self, x: Mapping[str, float]) -> int:
        """Step 3 on one snapshot, in the detector's precision; -1 if none."""
        return regime_of(self.boxes, x, self.real)

    def walk(self, means: Sequence[float]) -> Isolation:
        """Step 9 on the window mean of every node's residual."""
        assert self.isolator is not None
        return self.isolator.walk(means)

    # ---- one snapshot ------------------------------------------------------------------
    @np.errstate(all="ignore")
    def step(self, state: PhaseState, snapshot: Mapping[str, float]) -> StepResult:
        R = self.real
        x = {}
        for c in self.columns:  # step 1
            v = snapshot.get(c)
            if v is None or not np.isfinite(v):
                return StepResult(Status.INVALID_INPUT)
            x[c] = R(v)
            lo, hi = PLAUSIBLE[c]  # also: finite in double, beyond float's range
            if not R(lo) <= x[c] <= R(hi):
                return StepResult(Status.INVALID_INPUT)
        for b in self.envelope:  # step 2
            if not R(b.lo) <= x[b.column] <= R(b.hi):
                return StepResult(Status.OUT_OF_ENVELOPE)
        k = self.regime_of(x)  # step 3
        if k < 0:
            return StepResult(Status.OUT_OF_ENVELOPE)
        iso = state.isolation
        # busy: the phase collects this snapshot whatever it decides (its isolation
        # window open from before): a tracked phase's matched test rests
        busy = (
            self.isolator is not None
            and (iso.isolation is None or not iso.isolation.settled)
            and (iso.collected > 0 if iso.isolation is not None else state.detected)
        )
        d = self.detection.decide(state.detection, x, k, busy)  # steps 4-6
        if d is None:
            return StepResult(Status.MODEL_NONFINITE)
        # open: the phase isolates and holds no settled result; the first
        # window runs from the first alarm on, a re-armed one (after an
        # unsettled result) opens at a snapshot that alarms
        rearmed = iso.isolation is not None
        collecting = (
            self.isolator is not None
            and (iso.isolation is None or not iso.isolation.settled)
            and (d.alarm or (iso.collected > 0 if rearmed else state.detected))
        )
        iso_r: list[float] | None = []
        if collecting:  # step 7
            assert self.isolator is not None
            iso_r = self.isolator.residuals(x, k, getattr(d, "whitened", ()))
            # refused (a fault index outside its domain): this snapshot is not
            # the isolation window's, but detection takes it all the same
            collecting = iso_r is not None
        self.detection.commit(state.detection, d)  # step 8: every check has passed
        state.detected = state.detected or d.alarm
        if collecting:
            assert self.isolator is not None and iso_r is not None
            self.isolator.commit(iso, iso_r)  # type: ignore[arg-type]  # and step 9 when full
        return StepResult(
            Status.OK,
            k,
            d.residual_K,
            d.statistic,
            d.variant_alarm,
            d.alarm,
            state.detected,
            iso.collected,
            iso.isolation,
            d.contributions,
            bool(getattr(d, "learning", False)),
            getattr(d, "matched", None),
        )

    # ---- a whole sequence ----------------------------------------------------------------
    def relearn(self, state: PhaseState) -> None:
        state.relearn(self.new_state())

    @property
    def tracked(self) -> bool:
        return getattr(self.phase, "tracker", None) is not None

    def run_steps(self, cols: Mapping[str, Array]) -> Run:
        """``run`` by ``step`` on every row in turn (a tracked phase: its
        baseline moves with what each snapshot decided)."""
        n = len(cols[EGT])
        names = [c for c in cols if c in self.columns]
        state = self.new_state()
        status = np.zeros(n, dtype=np.int8)
        regime = np.full(n, -1, dtype=np.intp)
        V = len(self.variants)
        resid = np.full((V, n), np.nan)
        stat = np.full((V, n), np.nan)
        valarm = np.zeros((V, n), dtype=bool)
        alarm = np.zeros(n, dtype=bool)
        detected_at = isolated_at = first_at = None
        last: Isolation | None = None
        for i in range(n):
            res = self.step(state, {c: float(cols[c][i]) for c in names})
            status[i] = res.status
            if res.status != Status.OK:
                continue
            regime[i] = res.regime
            for v in range(V):
                if res.residual_K:
                    resid[v, i] = res.residual_K[v]
                s_v = res.statistic[v] if res.statistic else None
                if s_v is not None:
                    stat[v, i] = s_v
                valarm[v, i] = res.variant_alarm[v] if res.variant_alarm else False
            alarm[i] = res.alarm
            if res.alarm and detected_at is None:
                detected_at = i
            if res.isolation is not None and res.isolation is not last:
                last, isolated_at = res.isolation, i
                first_at = i if first_at is None else first_at
        return Run(status, regime, resid, stat, valarm, alarm, self.variants, detected_at,
                   isolated_at, last, first_at)  # fmt: skip

    @np.errstate(all="ignore")  # non-finite values become statuses, never warnings
    def run(self, cols: Mapping[str, Array]) -> Run:
        """``step`` over every row from a fresh state, vectorised (a tracked
        phase: ``run_steps``)."""
        if self.tracked:
            return self.run_steps(cols)
        n = len(cols[EGT])
        status, regime = self.located(cols)
        r, z = self.detection.residuals(cols, regime)  # step 4
        status[(status == 0) & self.detection.refused(z)] = Status.MODEL_NONFINITE
        ok = status == 0
        regime[~ok] = -1
        r[:, ~ok] = np.nan
        stat, variant_alarm, alarm = self.detection.decisions(z, ok)  # steps 5-6
        return self._isolated(cols, n, status, regime, r, z, ok, stat, variant_alarm, alarm)

    @np.errstate(all="ignore")
    def located(
        self, cols: Mapping[str, Array]
    ) -> tuple[npt.NDArray[np.int8], npt.NDArray[np.intp]]:
        """Steps 1-3 on every row: the status so far and the regime (-1
        where not OK)."""
        n = len(cols[EGT])
        status = np.zeros(n, dtype=np.int8)
        for c in self.columns:  # step 1
            v = cols.get(c)
            if v is None:
                status[:] = Status.INVALID_INPUT
                break
            lo, hi = PLAUSIBLE[c]
            status[(status == 0) & ~((v >= lo) & (v <= hi))] = Status.INVALID_INPUT
        for b in self.envelope:  # step 2
            v = cols[b.column]
            status[(status == 0) & ~((v >= b.lo) & (v <= b.hi))] = Status.OUT_OF_ENVELOPE
        regime = np.full(n, -1, dtype=np.intp)  # step 3
        if (status == 0).any():
            located = regime_index(self.boxes, cols, np.float64, n)
            regime[status == 0] = located[status == 0]
        status[(status == 0) & (regime < 0)] = Status.OUT_OF_ENVELOPE
        regime[status != 0] = -1
        return status, regime

    def _isolated(
        self, cols: Mapping[str, Array], n: int, status: npt.NDArray[np.int8],
        regime: npt.NDArray[np.intp], r: Array, z: Array, ok: BoolArray, stat: Array,
        variant_alarm: BoolArray, alarm: BoolArray,
    ) -> Run:  # fmt: skip
        """Steps 7-9 of ``run`` over the detection's decisions."""
        if self.isolator is None or not alarm.any():
            return Run(status, regime, r, stat, variant_alarm, alarm, self.variants)
        # Step 7 on the rows from the first alarm on; a row the isolator
        # refuses (a fault index outside its domain) is left out of the
        # isolation windows only: detection took it.
        first = int(np.flatnonzero(alarm)[0])
        rows = np.flatnonzero(ok & (np.arange(n) >= first))
        node_r = self.isolator.run_residuals(cols, rows, n, regime, z)
        rows = np.setdiff1d(rows, self.isolator.refused(node_r, rows))
        W = self.isolator.window
        if len(rows) < W:
            return Run(status, regime, r, stat, variant_alarm, alarm, self.variants, first)
        # Steps 8-9, window after window until a result is settled: an
        # unsettled one re-arms, and the next window opens at the next row
        # that alarms (and the isolator takes); the last full one stands.
        start = 0
        first_at = int(rows[W - 1])
        while True:
            iso = self.isolator.isolate(node_r, rows[start : start + W])
            at = int(rows[start + W - 1])
            later = np.flatnonzero(alarm[rows] & (rows > at))
            if iso.settled or len(later) == 0 or int(later[0]) + W > len(rows):
                break
            start = int(later[0])
        return Run(
            status, regime, r, stat, variant_alarm, alarm, self.variants, first, at, iso, first_at
        )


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


def reported_fault(iso: Isolation | None, part: IsolationPart | None) -> str:
    """The fault libfdi reports (``fdi_result.fault``) for an isolation:
    "none" before one and for "unknown" (``fdi_result.unknown``); for a
    signatures group, the chosen member (``fdi_result.group`` names the
    group)."""
    if iso is None or iso.fault == "unknown" or part is None:
        return "none" if iso is None or iso.fault == "unknown" else iso.fault
    return part.reported_fault(iso.fault, iso.path)


def status_counts(statuses: Sequence[int] | npt.NDArray[np.int8]) -> dict[str, int]:
    """How many rows got each status (names as in ``Status``), zeros left out."""
    a = np.asarray(statuses)
    return {s.name.lower(): int((a == s).sum()) for s in Status if (a == s).any()}


__all__ = [
    "COMBINED",
    "DETECTION_SPECS",
    "ISOLATION_SPECS",
    "VALUE_LIMIT",
    "Detector",
    "Isolation",
    "PhaseDetector",
    "PhaseState",
    "Run",
    "Status",
    "StepResult",
    "reported_fault",
    "status_counts",
    "window_decisions",
]
