"""Screening candidate formulas before one ships (detection and isolation
alike): a formula must be finite on every row, have no pole between
neighbouring rows, stay in the plausible range between and just beyond the
rows, and (with small data) not put an input in an exponent. Also the row
selections both trainers use: rows spread over the data, spatial folds and
the out-of-fold residuals they give.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from jetfdi import normalisation
from jetfdi.gp.primitives import DIV, POW
from jetfdi.gp.tree import OP, evaluate, has_variable_exponent, subtree_end
from jetfdi.model import ExplicitModel

Array = npt.NDArray[np.float64]

FOLDS = 5  # spatial folds of the cross-fitting with small data


def spread_rows(X: Array, n: int) -> npt.NDArray[np.intp]:
    """Indices of n rows spread over the data (farthest-point sampling in the
    min-max scaled inputs, starting from the row nearest the centre): fewer
    test points fall outside what the model was trained on than with the
    first n rows. Deterministic; ties go to the lower index."""
    Z = normalisation.normalise(X, *normalisation.bounds_of(X))
    first = int(np.argmin(((Z - 0.5) ** 2).sum(axis=1)))
    chosen = [first]
    d = ((Z - Z[first]) ** 2).sum(axis=1)
    while len(chosen) < min(n, len(X)):
        k = int(np.argmax(d))
        chosen.append(k)
        d = np.minimum(d, ((Z - Z[k]) ** 2).sum(axis=1))
    return np.sort(np.asarray(chosen, dtype=np.intp))


def neighbour_segments(X: Array, k: int = 3, max_rows: int = 1500) -> tuple[Array, Array]:
    """Endpoints (raw inputs) of the segments joining each row to its k
    nearest rows in min-max scaled inputs: where a formula must stay smooth
    between snapshots."""
    if len(X) > max_rows:  # deterministic thinning keeps the cost bounded
        X = X[np.linspace(0, len(X) - 1, max_rows).astype(np.intp)]
    Z = normalisation.normalise(X, *normalisation.bounds_of(X))
    d = ((Z[:, None, :] - Z[None, :, :]) ** 2).sum(axis=2)
    np.fill_diagonal(d, np.inf)
    kk = min(k, len(Z) - 1)
    if kk < 1:
        return np.zeros((0, X.shape[1])), np.zeros((0, X.shape[1]))
    nn = np.argsort(d, axis=1, kind="stable")[:, :kk]
    a = np.repeat(np.arange(len(Z)), kk)
    b = nn.ravel()
    pairs = np.unique(np.sort(np.column_stack([a, b]), axis=1), axis=0)
    return X[pairs[:, 0]], X[pairs[:, 1]]


def variable_exponent(model: ExplicitModel) -> bool:
    """True if an input appears inside the exponent of a power (|x|^N2,
    |p|^(H Mach)): such a term can grow by orders of magnitude just beyond
    the rows while fitting them closely."""
    return has_variable_exponent(model.tree)


def pole_between(model: ExplicitModel, A: Array, B: Array, points: int = 9) -> bool:
    """True if a divisor, or the base of a negative power, changes sign or
    reaches zero along a segment A->B (raw inputs), or the formula is not
    finite on it: it is unbounded there, whatever it does at the rows."""
    if len(A) == 0:
        return False
    t = np.linspace(0.0, 1.0, points)
    P = (A[:, None, :] + t[None, :, None] * (B - A)[:, None, :]).reshape(-1, A.shape[1])
    X = model.normalise(P).T.copy()
    tree, params = model.tree, model.params
    with np.errstate(all="ignore"):
        for i, (kind, v) in enumerate(tree):
            if kind != OP or int(v) not in (DIV, POW):
                continue
            a_end = subtree_end(tree, i + 1)
            left = np.broadcast_to(evaluate(tree[i + 1 : a_end], X, params), (len(P),))
            right = np.broadcast_to(
                evaluate(tree[a_end : subtree_end(tree, a_end)], X, params), (len(P),)
            )
            if int(v) == DIV:
                base, neg = right, np.ones(len(P), dtype=bool)
            else:
                base, neg = left, right < 0
            seg_base = base.reshape(len(A), points)
            seg_neg = neg.reshape(len(A), points)
            sign = np.sign(seg_base)
            crosses = (sign.min(axis=1) < 0) & (sign.max(axis=1) > 0)
            zero = (sign == 0).any(axis=1)
            if np.any((crosses | zero) & seg_neg.any(axis=1)):
                return True
            if not np.all(np.isfinite(left)) or not np.all(np.isfinite(right)):
                return True
        y = evaluate(tree, X, params)
        return not bool(np.all(np.isfinite(y)))


def probes(
    X: Array,
    A: Array,
    B: Array,
    columns: Sequence[str],
    moved: Sequence[str] = (),
    margin: float = 0.0,
) -> Array:
    """Points a flight may reach that no row shows: along each segment
    between neighbouring rows, and each row moved by the envelope margin
    of the ``moved`` columns (the detector judges snapshots up to the
    envelope's ``margin`` x span beyond the rows)."""
    t = np.linspace(0.0, 1.0, 9)[1:-1]
    seg = (A[:, None, :] + t[None, :, None] * (B - A)[:, None, :]).reshape(-1, X.shape[1])
    lo, hi = normalisation.bounds_of(X)
    out = [seg]
    for j, c in enumerate(columns):
        if c in moved:
            for sign in (-1.0, 1.0):
                Y = X.copy()
                Y[:, j] += sign * margin * (hi[j] - lo[j])
                out.append(Y)
    return np.concatenate(out)


def wild(model: ExplicitModel, P: Array, y: Array) -> bool:
    """True if the formula leaves the plausible EGT range at a probe: below
    the healthy minimum or above the maximum by more than the healthy
    spread. Growth that no row shows (|x|^(H Mach), a pole just outside the
    rows) is caught here; a smooth formula stays near the data."""
    with np.errstate(all="ignore"):
        f = model.predict(P)
    s = egt_spread(y)
    return not bool(np.all(np.isfinite(f) & (f >= y.min() - s) & (f <= y.max() + s)))


@dataclass
class Screen:
    """Why candidates were rejected (counts), for the message if all are."""

    nonfinite: int = 0
    pole: int = 0
    wild: int = 0
    far: int = 0
    variable_exponent: int = 0

    def text(self) -> str:
        parts = [
            f"{self.nonfinite} not finite on a healthy row",
            f"{self.pole} with a pole between neighbouring rows",
            f"{self.wild} leaving the plausible EGT range between or just beyond the rows",
            f"{self.variable_exponent} with an input in an exponent (small data)",
            f"{self.far} with an out-of-sample error above the healthy EGT spread",
        ]
        return ", ".join(parts)


def spatial_folds(X: Array, folds: int) -> npt.NDArray[np.intp]:
    """Fold of each row: ``folds`` blocks of nearby rows (equal sizes, built
    greedily around farthest-point centres in min-max scaled inputs). A block
    held out is a region the refit does not see, as a new flight between
    far-apart rows is; random folds leave a neighbour of every held-out row
    in the fit."""
    Z = normalisation.normalise(X, *normalisation.bounds_of(X))
    n = len(X)
    centres = spread_rows(X, folds)
    d = ((Z[:, None, :] - Z[None, centres, :]) ** 2).sum(axis=2)
    fold = np.full(n, -1, dtype=np.intp)
    size = [0] * len(centres)
    cap = -(-n // len(centres))
    for i in np.argsort(d.min(axis=1), kind="stable"):  # nearest rows claim first
        for f in np.argsort(d[i], kind="stable"):
            if size[f] < cap:
                fold[i] = f
                size[f] += 1
                break
    return fold


def cross_fitted(model: ExplicitModel, X: Array, y: Array, folds: int) -> Array:
    """Out-of-fold residuals y - f(x): constants re-fitted without each
    (spatial) fold."""
    n = len(y)
    fold = spatial_folds(X, folds)
    r = np.full(n, np.nan)
    for f in range(int(fold.max()) + 1):
        test = fold == f
        if not test.any() or test.all():
            continue
        m = model.refit(X[~test], y[~test], iterations=600)
        r[test] = y[test] - m.predict(X[test])
    return r


def egt_spread(y: Array) -> float:
    """The healthy EGT spread a model and a threshold are judged against:
    twice the central 95 % range, so one wild cell cannot widen it. An
    out-of-sample error or a threshold above it is worse than a constant."""
    lo, hi = np.percentile(y, [2.5, 97.5])
    return float(2.0 * (hi - lo))
