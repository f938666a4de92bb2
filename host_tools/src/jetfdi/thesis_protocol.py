"""The thesis's modelling-error protocol (3.2.1.3): a model's constants
re-fitted on a few rows spread over a validation set, its errors on the
rest, over several sets."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.model import ExplicitModel
from jetfdi.screening import spread_rows

Array = npt.NDArray[np.float64]


def refit_errors(
    model: ExplicitModel, X: Array, y: Array, n_fit: int, iterations: int = 2000
) -> Array:
    """Thesis 3.2.1.3: the model's constants re-fitted on ``n_fit`` rows
    spread over (X, y) (chosen as training chooses), its errors on the rest."""
    fit = np.zeros(len(y), dtype=bool)
    fit[spread_rows(X, n_fit)] = True
    m = model.refit(X[fit], y[fit], iterations=iterations)
    out: Array = m.predict(X[~fit]) - y[~fit]
    return out


def thesis_protocol(
    model: ExplicitModel, sets: Sequence[tuple[Array, Array]], refit_rows: int
) -> dict[str, Any]:
    """The thesis's modelling error over validation sets: per set the MSE
    and max |error| of ``refit_errors``, and the max over the sets."""
    rows = []
    for X, y in sets:
        e = refit_errors(model, X, y, refit_rows)
        rows.append({"mse": float(np.mean(e**2)), "max_error_K": float(np.max(np.abs(e)))})
    return {"sets": rows, "max_error_K": max(r["max_error_K"] for r in rows)}
