"""What an emitter of one diagnosis method gives ``emit`` for one phase.

A phase has one detection method and at most one isolation method, each
named in the bundle (``PhaseDetection.method``, ``PhaseIsolation.method``).
Each method has one emitter module here (``emit_<method>``), one identifier
in ``libfdi/include/fdi_types.h`` (``FDI_DETECTION_<M>`` or
``FDI_ISOLATION_<M>``), its table type ``fdi_<method>`` in
``libfdi/include/fdi_<method>.h`` and its operations in
``libfdi/src/fdi_<method>.c`` (registered in ``fdi.c``; the step order in
``libfdi/src/fdi_method.h``); ``emit`` keeps what every phase
shares (identity, sizes, fields, envelope, regimes, the phase table, which
names the phase's methods) and asks the phase's emitters for the rest. A new
method is a new module that satisfies ``Emitter`` (a detection method:
``DetectionEmitter``) and an entry in ``emit.DETECTION`` or ``emit.ISOLATION``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from jetfdi.detector import PhaseDetector, StepResult
from jetfdi.model import ExplicitModel

TOL = 1e-5  # relative parity of golden values (of the magnitude of their operands)
MARGIN = 1e-4  # a decision this close (relative) to its threshold may differ


class Emitter(Protocol):
    """One method's part of the generated code, for one phase ``d`` (the
    specification's view of it, ``jetfdi.detector.PhaseDetector``)."""

    # The method's name in the bundle, its identifier in fdi_types.h (what
    # fdi_phase_model.detection or .isolation holds) and the fdi_phase_model
    # member that points at its table.
    METHOD: str
    ID: str
    MEMBER: str

    def models(self, d: PhaseDetector) -> list[ExplicitModel]:
        """Every formula it generates (sizes, libm, float range)."""
        ...

    def numbers(self, d: PhaseDetector) -> list[float]:
        """Every constant of its tables (the float range check)."""
        ...

    def sizes(self, d: PhaseDetector) -> dict[str, int]:
        """Its state and result sizes, by ``emit.Sizes`` field name."""
        ...

    def limits(self, d: PhaseDetector) -> list[tuple[str, int, int]]:
        """(what, count, the runtime's limit) for ``emit.check``."""
        ...

    def defines(self, d: PhaseDetector) -> list[str]:
        """Its per-phase macros in ``fdi_model.h``."""
        ...

    def functions(self, d: PhaseDetector) -> list[str]:
        """Its formulas as C functions, in ``fdi_model.c`` order."""
        ...

    def tables(self, d: PhaseDetector) -> tuple[list[str], str]:
        """Its const tables, last the method's table; and that table's name."""
        ...


@dataclass
class Values:
    """A detection method's outputs of one snapshot in ``fdi_result``'s
    shape, as the golden vectors hold them: per variant (``V``) and per
    component (``S``) the value and its tolerance; ``near``: a decision lies
    within ``golden.MARGIN`` of its threshold."""

    ready: list[int]
    variant_alarm: list[int]
    residual: list[float]
    residual_tol: list[float]
    statistic: list[float]
    statistic_tol: list[float]
    contributions: list[float] = field(default_factory=list)
    contributions_tol: list[float] = field(default_factory=list)
    near: int = 0

    @classmethod
    def zero(cls, n_variants: int, n_sensors: int) -> Values:
        v, s = n_variants, n_sensors
        return cls([0] * v, [0] * v, [0.0] * v, [0.0] * v, [0.0] * v, [0.0] * v,
                   [0.0] * s, [0.0] * s)  # fmt: skip


class Tracker(Protocol):
    """A detection method's golden values along one sequence (a tolerance
    may depend on the rows before, as the window does)."""

    def values(self, res: StepResult, snap: Mapping[str, float], out: Values) -> None:
        """Fill ``out`` from an OK step's result on snapshot ``snap``."""
        ...


@dataclass
class Expect:
    status: int
    regime: int
    alarm: int
    detected: int
    isolated: int
    fault: int
    path_len: int
    near: int  # 1: a decision of this row lies within MARGIN of its threshold
    collected: int
    detection: Values  # ready, variant_alarm, residual, statistic, contributions
    path: list[int]
    means: list[float]
    means_tol: list[float]
    # signatures, once isolated: unknown, 1 + group, severity (%), margin, with tolerances
    unknown: int = 0
    group: int = 0
    sensor: int = 0  # 1 + the snapshot field of a persistent bias named (issue 29), 0 none
    learning: int = 0  # a tracked phase learning its baseline (issue 29)
    # a tracked phase's baseline after the row (fdi_baseline): b, start, the inputs' mean
    base: list[float] = field(default_factory=list)
    start: list[float] = field(default_factory=list)
    inputs: list[float] = field(default_factory=list)
    severity: float = 0.0
    severity_tol: float = 0.0
    margin: float = 0.0
    margin_tol: float = 0.0


class IsolationTracker(Protocol):
    """What an isolation method's golden expectations need to remember over
    a sequence (a fault index's largest magnitude, for its tolerance)."""

    def observe(self, res: StepResult, snap: Mapping[str, float]) -> None:
        """An OK step's result on snapshot ``snap``."""
        ...

    def expect(self, iso: Any, e: Expect) -> None:
        """Fill ``e`` from the isolation result ``iso`` libfdi must report."""
        ...


class IsolationEmitter(Emitter, Protocol):
    """An isolation method's emitter also makes the golden sequences it
    needs beyond detection's, and says what libfdi reports of a result."""

    def golden_sequences(
        self,
        d: PhaseDetector,
        nominal: Callable[[int, int], list[dict[str, float]]],
        n: int,
        onset: int,
    ) -> list[list[dict[str, float]]]:
        """Extra sequences of ``n`` rows made from ``nominal(n, shift_from)``
        (the detection method's healthy rows), moved from row ``onset`` on."""
        ...

    def iso_tracker(self, d: PhaseDetector) -> IsolationTracker:
        """A fresh tracker for a new sequence of this phase."""
        ...


class DetectionEmitter(Emitter, Protocol):
    """A detection method's emitter also makes the golden inputs it needs
    and says what the golden vectors hold of its outputs."""

    def nominal(
        self, d: PhaseDetector, x: dict[str, float], k: int, rng: np.random.Generator, shift: float
    ) -> None:
        """Set the fields the method watches in ``x`` (in regime ``k``): a
        healthy engine with noise of 0.3 of their scale, shifted by
        ``shift`` thresholds (0: none)."""
        ...

    def scatter(
        self, d: PhaseDetector, x: dict[str, float], k: int, rng: np.random.Generator
    ) -> None:
        """For a random golden row in regime ``k``: set what the method
        watches so that it alarms at once (or leave ``x`` as drawn)."""
        ...

    def tracker(self, d: PhaseDetector) -> Tracker:
        """A fresh tracker for a new sequence of this phase."""
        ...

    def drift(self, d: PhaseDetector, regime: int, a: Values, c: Values) -> float:
        """How far float (``a``) moves from double (``c``), in thresholds."""
        ...
