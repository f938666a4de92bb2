"""The operator set {+, -, *, /, ^} (thesis 2.4.1) and its semantics, defined
here once for numpy, sympy and C so that the formula printed, the function
fitted and the C compiled are the same function.

Protected semantics (the only two operators that can leave the reals):

* ``a / b`` is IEEE division. It is never replaced by a fallback value (as
  gplearn's 1.0 for small divisors is): a non-finite value on any row makes
  the individual invalid, i.e. fitness 0, and the C runtime rejects a
  non-finite output with a status code.
* ``a ^ b`` is ``|a| ** b`` — C ``pow(fabs(a), b)`` (a compiled ufunc for
  numpy, the fitting kernel and the generated C alike), ``sympy.Abs(a) ** b``
  — real for every base and exponent. ``|0| ^ b`` with
  ``b < 0`` and overflow give ``inf``, which invalidates as above. For an
  even integer exponent this is the ordinary power.

``check_operators`` evaluates every operator on a grid that includes zero and
negative values and verifies the numpy and sympy forms agree wherever the
result is finite and are non-finite together; it runs when the module loads.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
Value = Array | float


@dataclass(frozen=True)
class Operator:
    symbol: str
    arity: int
    numpy: Callable[[Any, Any], Any]
    sympy: Callable[[Any, Any], Any]
    c_format: str  # C expression with {a} and {b}
    precedence: int  # for infix printing


def _pow_abs(a: float, b: float) -> float:
    return abs(a) ** b  # type: ignore[no-any-return]  # compiled: C pow(), as kernel and C


_POW_UFUNC: list[Any] = []  # compiled on first use: numba only for formulas that power


def _np_pow(a: Value, b: Value) -> Value:
    # numpy's own power is vectorised and differs from C pow() in the last
    # bit on about 5 % of arguments; this ufunc is C pow(), bit for bit the
    # fitting kernel's (gp.kernel) and what the generated C computes.
    # float32: the reference for generated C built in float (powf, as the C).
    if not _POW_UFUNC:
        import numba as nb

        signatures = ["float32(float32, float32)", "float64(float64, float64)"]
        compile_ufunc = nb.vectorize(signatures, cache=True)  # type: ignore[no-untyped-call]
        _POW_UFUNC.append(compile_ufunc(_pow_abs))
    return _POW_UFUNC[0](a, b)  # type: ignore[no-any-return]


def _sympy_pow(a: Any, b: Any) -> Any:
    import sympy  # only symbolic work (simplification) needs it

    return sympy.Abs(a) ** b


OPERATORS: tuple[Operator, ...] = (
    Operator("+", 2, lambda a, b: a + b, lambda a, b: a + b, "({a} + {b})", 1),
    Operator("-", 2, lambda a, b: a - b, lambda a, b: a - b, "({a} - {b})", 1),
    Operator("*", 2, lambda a, b: a * b, lambda a, b: a * b, "({a} * {b})", 2),
    Operator("/", 2, lambda a, b: a / b, lambda a, b: a / b, "({a} / {b})", 2),
    Operator("^", 2, _np_pow, _sympy_pow, "FDI_POW(FDI_FABS({a}), {b})", 3),
)
OP_INDEX: dict[str, int] = {op.symbol: i for i, op in enumerate(OPERATORS)}
ADD, SUB, MUL, DIV, POW = (OP_INDEX[s] for s in "+-*/^")


def check_operators() -> None:
    """Raise AssertionError if numpy and sympy semantics disagree anywhere on the grid."""
    import sympy

    grid = (-3.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0)
    with np.errstate(all="ignore"):
        for op in OPERATORS:
            for a in grid:
                for b in grid:
                    v = float(op.numpy(np.float64(a), np.float64(b)))
                    try:
                        s = complex(op.sympy(sympy.Float(a), sympy.Float(b)).evalf())
                        sv = s.real if abs(s.imag) == 0.0 else math.nan
                    except (ZeroDivisionError, TypeError):
                        sv = math.nan
                    if math.isfinite(v) != math.isfinite(sv):
                        raise AssertionError(f"{a} {op.symbol} {b}: numpy {v}, sympy {sv}")
                    if math.isfinite(v) and not math.isclose(v, sv, rel_tol=1e-12, abs_tol=1e-300):
                        raise AssertionError(f"{a} {op.symbol} {b}: numpy {v}, sympy {sv}")
