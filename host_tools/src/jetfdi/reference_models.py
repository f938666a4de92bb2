"""Healthy reference models of every measured sensor from the operating
conditions: per phase and regime one basis of terms shared by all sensors
and one weight matrix (issue 15).

A sensor's healthy value is y_s = sum_k W[s, k] phi_k(x), x the operating
conditions (H, Mach, Tamb, Wf) min-max normalised (``jetfdi.normalisation``)
and phi_k a monomial of them. The basis starts as the full quadratic (15
terms for 4 inputs) and grows by forward selection from the cubic monomials
while a term lowers the out-of-fold error of the sensors (geometric mean
over sensors, spatial folds as in detection) by more than ``MIN_GAIN``; the
weights are ridge least squares, closed form, the ridge chosen from a small
grid by the same folds. So refitting a fleet engine's weights is one linear
solve, no input ever sits in an exponent, and onboard a snapshot costs the
basis (at most two multiplications a term) plus one small matrix product.

Terms are not GP-found yet: the monomial library reaches the 15-term
quadratic the issue names and measures well on both built-in engines; GP
terms would enter as further candidates of the same selection.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from jetfdi import normalisation
from jetfdi.screening import spatial_folds
from jetfdi.snapshots import OPERATING_CONDITIONS

Array = npt.NDArray[np.float64]

INPUTS: tuple[str, ...] = OPERATING_CONDITIONS
MAX_DEGREE = 3
MIN_GAIN = 0.05  # a term must cut the out-of-fold error by 5 % (geometric mean)
# the basis never has more terms than rows / 10: ten rows per coefficient, the
# usual rule for a regression to generalise. At rows / 3, 40 noise-free rows
# took 13 terms whose out-of-fold errors looked fine while fresh flights in
# the rows' sparse corners missed by hundreds of thresholds (regional engine:
# 84 % of healthy 100-flight sequences alarmed, against an 18 % bound).
ROWS_PER_TERM = 10
RIDGES = (1e-10, 1e-8, 1e-6, 1e-4)  # relative to the mean diagonal of Phi'Phi
FOLDS = 5

Term = tuple[int, ...]  # exponent of each input


def monomials(n_inputs: int, degree: int) -> list[Term]:
    """Every monomial of total degree <= ``degree``, by degree then in
    lexicographic order of the inputs it multiplies (1, x0, x1, ..., x0^2,
    x0 x1, ...)."""
    out: list[Term] = []
    for d in range(degree + 1):
        for combo in itertools.combinations_with_replacement(range(n_inputs), d):
            e = [0] * n_inputs
            for i in combo:
                e[i] += 1
            out.append(tuple(e))
    return out


def design(Z: Array, terms: Sequence[Term]) -> Array:
    """(rows, terms): each term evaluated on normalised inputs Z, as the C
    does it (repeated multiplication, no pow)."""
    out = np.ones((len(Z), len(terms)))
    for k, t in enumerate(terms):
        for i, e in enumerate(t):
            for _ in range(e):
                out[:, k] *= Z[:, i]
    return out


@dataclass(frozen=True)
class ReferenceFit:
    """One regime's references: normalisation of the inputs, the basis, the
    weights (sensors x terms), each sensor's reference level (the residual
    is (y - y_hat) / level: dimensionless, so sensors in Pa and rpm whiten
    alike), and the out-of-fold residuals of the training rows (rows x
    sensors, in those units) with the ridge chosen."""

    lo: tuple[float, ...]
    hi: tuple[float, ...]
    terms: tuple[Term, ...]
    weights: Array
    level: tuple[float, ...]
    oof: Array
    ridge: float

    def predict(self, X: Array) -> Array:
        Z = normalisation.normalise(X, np.asarray(self.lo), np.asarray(self.hi))
        out: Array = design(Z, self.terms) @ self.weights.T
        return out

    def residuals(self, X: Array, Y: Array) -> Array:
        """(y - y_hat) / level per row and sensor."""
        out: Array = (Y - self.predict(X)) / np.asarray(self.level)
        return out


class _Folds:
    """Per fold the Gram matrices of the whole term library over the rows
    it trains on and the rows it tests, so that the out-of-fold error of any
    basis and ridge is a small solve, independent of the number of rows."""

    def __init__(self, P: Array, Y: Array, fold: npt.NDArray[np.intp]) -> None:
        self.parts = []
        G, B = P.T @ P, P.T @ Y
        for f in range(int(fold.max()) + 1):
            test = fold == f
            if not test.any() or test.all():
                continue
            Pt, Yt = P[test], Y[test]
            Gt, Bt = Pt.T @ Pt, Pt.T @ Yt
            self.parts.append((G - Gt, B - Bt, Gt, Bt, np.sum(Yt * Yt, axis=0)))
        self.n = len(Y)

    def score(self, cols: Sequence[int], lam: float) -> float:
        """Geometric mean over sensors of the out-of-fold RMS."""
        idx = np.asarray(cols)
        sse = np.zeros(self.parts[0][1].shape[1])
        for G, B, Gt, Bt, yy in self.parts:
            W = _solve(G[np.ix_(idx, idx)], B[idx], lam)
            fitted = np.sum(W * (Gt[np.ix_(idx, idx)] @ W), axis=0)
            sse += yy - 2.0 * np.sum(W * Bt[idx], axis=0) + fitted
        rms = np.sqrt(np.maximum(sse, 0.0) / self.n)
        return float(np.exp(np.mean(np.log(np.maximum(rms, 1e-300)))))


def _solve(G: Array, B: Array, lam: float) -> Array:
    """(terms, sensors) weights of the ridge normal equations, the constant
    (first) term unpenalised."""
    p = G.shape[0]
    pen = lam * float(np.mean(np.diag(G))) * np.eye(p)
    pen[0, 0] = 0.0
    out: Array = np.asarray(np.linalg.solve(G + pen, B), dtype=np.float64)
    return out


def _oof(Phi: Array, Y: Array, fold: npt.NDArray[np.intp], lam: float) -> Array:
    """Out-of-fold residuals Y - Phi W of the chosen basis, row by row."""
    r = np.full(Y.shape, np.nan)
    for f in range(int(fold.max()) + 1):
        test = fold == f
        if not test.any() or test.all():
            continue
        W = _solve(Phi[~test].T @ Phi[~test], Phi[~test].T @ Y[~test], lam)
        r[test] = Y[test] - Phi[test] @ W
    return r


def fit(X: Array, Y: Array, max_degree: int = MAX_DEGREE) -> ReferenceFit:
    """The references of one regime from its healthy rows: X (rows, inputs)
    raw operating conditions, Y (rows, sensors) raw readings."""
    lo, hi = normalisation.bounds_of(X)
    Z = normalisation.normalise(X, lo, hi)
    level = np.mean(np.abs(Y), axis=0)
    level = np.where(level > 0, level, 1.0)
    Yn = Y / level
    fold = spatial_folds(X, min(FOLDS, len(X)))
    cap = max(1, len(X) // ROWS_PER_TERM)
    library = monomials(X.shape[1], max_degree)
    folds = _Folds(design(Z, library), Yn, fold)
    chosen = [k for k, t in enumerate(library) if sum(t) <= 2][:cap]
    rest = [k for k in range(len(library)) if k not in chosen]

    def best(cols: Sequence[int]) -> tuple[float, float]:
        return min((folds.score(cols, lam), lam) for lam in RIDGES)

    score, lam = best(chosen)
    while rest and len(chosen) < cap:  # bounded: one term per pass
        (s, lam_k), k = min((best([*chosen, k]), k) for k in rest)
        if not s < score * (1.0 - MIN_GAIN):
            break
        chosen.append(k)
        rest.remove(k)
        score, lam = s, lam_k
    terms = tuple(library[k] for k in chosen)
    Phi = design(Z, terms)
    W = _solve(Phi.T @ Phi, Phi.T @ Yn, lam).T * level[:, None]
    return ReferenceFit(
        tuple(map(float, lo)),
        tuple(map(float, hi)),
        terms,
        W,
        tuple(map(float, level)),
        _oof(Phi, Yn, fold, lam),
        lam,
    )


def _whitening_of(C: Array, n: int, floor: float) -> Array:
    """The whitening factor of a raw second-moment matrix C of n rows."""
    s = C.shape[0]
    alpha = s / (n + s)
    C = (1.0 - alpha) * C + alpha * np.diag(np.diag(C))
    # every sensor's own resolution, floor, as independent noise: no direction
    # of the residuals then has a variance below floor^2, so the factor's
    # gain never exceeds 1 / floor (a floor on the diagonal alone left
    # correlated sensors' differences below it: gain 1.15 / floor, measured)
    C = C + floor * floor * np.eye(s)
    if not np.all(np.diag(C) > 0):
        raise ValueError("a sensor's healthy residual is identically zero: nothing to whiten")
    L = np.linalg.cholesky(C)
    out: Array = np.linalg.inv(L)
    return np.tril(out)


def whitening(r: Array, floor: float = 0.0) -> Array:
    """The inverse Cholesky factor (lower triangular) of the healthy
    residual covariance, shrunk towards its diagonal by S / (n + S) (S
    sensors, n rows) so that it stays positive definite on small data: u =
    factor @ r has identity covariance for healthy r. ``floor``: a standard
    deviation added to every sensor's, independently (an exact twin's
    residual is 0 up to rounding)."""
    r = r[np.all(np.isfinite(r), axis=1)]
    n = len(r)
    if n < 2:
        raise ValueError(f"{n} residual rows: a covariance needs at least 2")
    C = (r.T @ r) / n  # about zero: a residual's bias counts against it
    return _whitening_of(C, n, floor)


def whitened_out_of_sample(r: Array, floor: float = 0.0) -> Array:
    """Each row of r whitened by the covariance of the other rows, as a new
    flight is by the covariance of the training rows. Whitened by a
    covariance it helped estimate, a row looks closer to the rest than a new
    one does (Hotelling: with 40 rows of 10 sensors a new row's squared
    distance is about 1.3 times an old one's, with a far heavier tail), so
    thresholds calibrated on in-sample distances are beaten by new flights
    (measured: 40 noisy take-off rows, 27 % of healthy sequences against an
    18 % bound, 51 % once the basis had ten rows per term; 0.6 % whitened
    out of sample). Rows with a non-finite value stay NaN."""
    ok = np.all(np.isfinite(r), axis=1)
    out = np.full(r.shape, np.nan)
    R = r[ok]
    n = len(R)
    if n < 3:
        raise ValueError(f"{n} residual rows: an out-of-sample covariance needs at least 3")
    S = R.T @ R
    idx = np.flatnonzero(ok)
    for i in range(n):  # bounded: one small factorisation per row
        W = _whitening_of((S - np.outer(R[i], R[i])) / (n - 1), n - 1, floor)
        out[idx[i]] = W @ R[i]
    return out


def packed(L: Array) -> tuple[float, ...]:
    """A lower-triangular matrix row by row: L[0,0], L[1,0], L[1,1], ..."""
    return tuple(float(L[i, j]) for i in range(L.shape[0]) for j in range(i + 1))


def unpacked(p: Sequence[float]) -> Array:
    s = int((math.isqrt(8 * len(p) + 1) - 1) // 2)
    if s * (s + 1) // 2 != len(p):
        raise ValueError(f"{len(p)} numbers are no packed lower triangle")
    L = np.zeros((s, s))
    k = 0
    for i in range(s):
        for j in range(i + 1):
            L[i, j] = p[k]
            k += 1
    return L
