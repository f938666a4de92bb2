"""What an emitter of one diagnosis method gives ``emit`` for one phase.

A phase has one detection method and at most one isolation method, each
named in the bundle (``PhaseDetection.method``, ``PhaseIsolation.method``).
Each method has one emitter module here (``emit_<method>``), one table type
in ``libfdi/include/fdi_types.h`` (``fdi_<method>``) and one block of
functions in ``libfdi/src/fdi.c`` (``fdi_<method>_*``); ``emit`` keeps what
every phase shares (identity, sizes, fields, envelope, regimes, the phase
table) and asks the phase's emitters for the rest. A new method is a new
module that satisfies ``Emitter`` and an entry in ``emit.DETECTION`` or
``emit.ISOLATION``.
"""

from __future__ import annotations

from typing import Protocol

from jetfdi.detector import PhaseDetector
from jetfdi.model import ExplicitModel


class Emitter(Protocol):
    """One method's part of the generated code, for one phase ``d`` (the
    specification's view of it, ``jetfdi.detector.PhaseDetector``)."""

    # The method's name in the bundle, and the fdi_phase_model member that
    # points at its table (fdi_types.h).
    METHOD: str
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
