"""What a step of the specification can report, and the bound beyond which
a value counts as non-finite. libfdi's ``fdi_status`` and
``FDI_VALUE_LIMIT`` are these."""

from __future__ import annotations

from enum import IntEnum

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
