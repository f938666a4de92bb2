"""Min-max normalisation of model inputs (thesis eq. 3.1.2), defined once:
x_n = (x - min) / (max - min), with a zero span read as 1 so that a constant
input maps to 0 instead of dividing by zero.

The thesis writes (max - x)/(max - min); both map onto [0, 1], but reversing
every input's direction buys nothing and confuses readers of the formula.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]


def bounds_of(X: Array) -> tuple[Array, Array]:
    """Column minima and maxima of (n_rows, n_cols) data."""
    X = np.asarray(X, dtype=np.float64)
    return X.min(axis=0), X.max(axis=0)


def span(lo: Array, hi: Array) -> Array:
    out: Array = np.where(hi > lo, hi - lo, 1.0)
    return out


def normalise(X: Array, lo: Array, hi: Array, real: type = np.float64) -> Array:
    """(x - min) / span, column by column, for (n_rows, n_cols) or one row.
    ``real`` np.float32: min and span (computed in double) rounded to single
    precision and the arithmetic done in it, as generated C in ``float``."""
    lo_a, hi_a = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    sp = span(lo_a, hi_a)
    out: Array = (np.asarray(X, dtype=real) - lo_a.astype(real)) / sp.astype(real)
    return out
