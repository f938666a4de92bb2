"""Isolation baselines for the GP fault tree to be compared against, on the
same training sets and the same detected windows.

After detection the caller collects an isolation window, the columns of the
snapshots that follow (typically 15), and asks which of the eight faults it
is. Each baseline is fitted on healthy rows and on the rows of each fault
(in the default training sets 100 rows each, every fault at 3 % severity,
random operating points) and answers with one of the faults it was fitted
on:

``mlp``
    A one-hidden-layer perceptron (16 relu units, sklearn ``MLPClassifier``,
    small enough to export to C with emlearn) on the 14 ``INPUTS``, min-max
    normalised with the bounds of the training rows. Trained on the faulty
    rows only: isolation runs after detection.
``random_forest``
    sklearn ``RandomForestClassifier`` of 10 trees, the same inputs.
``signature_wls``
    Weighted-least-squares single-fault gas path analysis: fault influence
    coefficients (Urban 1972) and single-fault WLS isolation as in Doel's
    TEMPER (ASME 1994). Deltas are the readings minus the healthy reference
    (``jetfdi.fault_effects.healthy_reference``) at the same operating conditions.

The two classifiers decide a window by the mean of the per-snapshot class
probabilities, argmax; signature matching by the fault of least weighted
residual of the window's mean delta. Ties go to the first in fault order.
Everything is deterministic: the same data and seed give the same answers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from jetfdi.fault_effects import healthy_reference
from jetfdi.snapshots import FAULTS, MEASURED_SENSORS, OPERATING_CONDITIONS, SnapshotTable

Array = npt.NDArray[np.float64]
Columns = Mapping[str, Array]

INPUTS: tuple[str, ...] = (
    OPERATING_CONDITIONS + MEASURED_SENSORS
)  # the 14 inputs the GP fault indices also see
MIN_ROWS = 10  # training rows needed per class (and healthy)
DEFAULT_SEVERITY_PCT = 3.0
NO_CHANGE = 1e-12  # S'WS per %^2 below this: a fault that changes nothing beyond the noise


class Baseline(Protocol):
    """An isolation method: fitted on training rows, names the fault of a window."""

    name: str

    def fit(self, healthy: Columns, faulty: Mapping[str, Columns]) -> Baseline: ...

    def classify(self, window: Columns) -> str: ...

    def classify_many(self, windows: Sequence[Columns]) -> list[str]: ...


# ---- input checks ----------------------------------------------------------------------
def _matrix(cols: Columns, names: Sequence[str], what: str) -> Array:
    """The named columns as an (n, k) float64 matrix; one-line errors naming
    ``what`` (healthy, fault HC_eff, window 3) and the column."""
    if not isinstance(cols, Mapping):
        raise ValueError(f"{what}: expected a mapping of column name -> array")
    arrays = []
    n: int | None = None
    for c in names:
        if c not in cols:
            raise ValueError(f"{what}: missing column {c}")
        a = np.asarray(cols[c], dtype=np.float64)
        if a.ndim != 1:
            raise ValueError(f"{what}: column {c} must be one-dimensional (shape {a.shape})")
        if n is None:
            n = len(a)
        elif len(a) != n:
            raise ValueError(f"{what}: column {c} has {len(a)} values, {names[0]} has {n}")
        bad = int(np.count_nonzero(~np.isfinite(a)))
        if bad:
            raise ValueError(f"{what}: column {c} has {bad} non-finite value(s)")
        arrays.append(a)
    out: Array = np.column_stack(arrays) if arrays else np.zeros((0, 0))
    return out


def _healthy(healthy: Columns) -> Array:
    H = _matrix(healthy, INPUTS, "healthy")
    if len(H) < MIN_ROWS:
        raise ValueError(f"healthy: {len(H)} training rows, at least {MIN_ROWS} are needed")
    return H


def _training(
    healthy: Columns, faulty: Mapping[str, Columns]
) -> tuple[Array, tuple[str, ...], dict[str, Array]]:
    """Healthy and per-fault INPUTS matrices; faults in fault order."""
    H = _healthy(healthy)
    if not isinstance(faulty, Mapping) or not faulty:
        raise ValueError("faulty: no faults to fit (expected fault name -> columns)")
    for f in faulty:
        if f not in FAULTS[1:]:
            raise ValueError(
                f"faulty: unknown fault {f!r} (expected one of {', '.join(FAULTS[1:])})"
            )
    faults = tuple(f for f in FAULTS[1:] if f in faulty)
    rows: dict[str, Array] = {}
    for f in faults:
        M = _matrix(faulty[f], INPUTS, f"fault {f}")
        if len(M) < MIN_ROWS:
            raise ValueError(f"fault {f}: {len(M)} training rows, at least {MIN_ROWS} are needed")
        rows[f] = M
    return H, faults, rows


def _windows(windows: Sequence[Columns], names: Sequence[str]) -> list[Array]:
    if isinstance(windows, Mapping):
        raise ValueError("windows: expected a sequence of windows, got a single window")
    out = []
    for i, w in enumerate(windows):
        what = "window" if len(windows) == 1 else f"window {i}"
        M = _matrix(w, names, what)
        if len(M) == 0:
            raise ValueError(f"{what}: no snapshots")
        out.append(M)
    return out


def _not_fitted(name: str) -> RuntimeError:
    return RuntimeError(f"{name}: not fitted (call fit first)")


# ---- the two classifiers ---------------------------------------------------------------
def _one_thread() -> Any:
    """BLAS on one thread: the matrices are small (800 x 16), threads only
    cost time on a loaded host, and the answers do not depend on the host's
    core count."""
    from threadpoolctl import threadpool_limits  # type: ignore[import-untyped]

    return threadpool_limits(limits=1)


class _WindowClassifier:
    """A per-snapshot classifier on min-max normalised INPUTS, deciding a
    window by the mean class probability (argmax, ties to fault order)."""

    name = "classifier"

    def __init__(self, seed: int = 0) -> None:
        self.seed = seed
        self.faults: tuple[str, ...] = ()
        self.lower: Array = np.zeros(len(INPUTS))  # min-max bounds of the training rows
        self.upper: Array = np.ones(len(INPUTS))
        self.model: Any = None

    def _estimator(self) -> Any:
        raise NotImplementedError

    def _normalise(self, X: Array) -> Array:
        span = np.where(self.upper > self.lower, self.upper - self.lower, 1.0)
        out: Array = (X - self.lower) / span
        return out

    def fit(self, healthy: Columns, faulty: Mapping[str, Columns]) -> _WindowClassifier:
        H, faults, rows = _training(healthy, faulty)
        X = np.vstack([rows[f] for f in faults])
        y = np.concatenate([np.full(len(rows[f]), k, dtype=np.int64) for k, f in enumerate(faults)])
        both = np.vstack([H, X])
        self.lower, self.upper = both.min(axis=0), both.max(axis=0)
        model = self._estimator()
        with _one_thread():
            model.fit(self._normalise(X), y)  # classes 0..k-1: the fault order
        self.faults, self.model = faults, model
        return self

    def probabilities_many(self, windows: Sequence[Columns]) -> Array:
        """(windows, faults): the mean per-snapshot class probability of each window."""
        if self.model is None:
            raise _not_fitted(self.name)
        mats = _windows(windows, INPUTS)
        if not mats:
            return np.zeros((0, len(self.faults)))
        with _one_thread():
            P = np.asarray(self.model.predict_proba(self._normalise(np.vstack(mats))), np.float64)
        if len(self.faults) == 1:  # sklearn keeps one column for one class
            P = np.ones((len(P), 1))
        ends = np.cumsum([len(m) for m in mats])[:-1]
        out: Array = np.array([p.mean(axis=0) for p in np.split(P, ends)])
        return out

    def probabilities(self, window: Columns) -> dict[str, float]:
        """Mean class probability of each fault over the window."""
        p = self.probabilities_many([window])[0]
        return {f: float(v) for f, v in zip(self.faults, p, strict=True)}

    def classify_many(self, windows: Sequence[Columns]) -> list[str]:
        return [self.faults[int(k)] for k in np.argmax(self.probabilities_many(windows), axis=1)]

    def classify(self, window: Columns) -> str:
        return self.classify_many([window])[0]


class MLPBaseline(_WindowClassifier):
    """One hidden layer of 16 relu units (sklearn ``MLPClassifier``, L-BFGS,
    fixed ``random_state``), on the 14 INPUTS min-max normalised with the
    bounds of the training rows; trained on the faulty rows only. Plain
    settings so that emlearn can export it to C: ``lower``/``upper`` are the
    normalisation bounds, ``model.coefs_``/``intercepts_`` the weights."""

    name = "mlp"
    HIDDEN = 16

    def _estimator(self) -> Any:
        from sklearn.neural_network import MLPClassifier  # type: ignore[import-untyped]

        return MLPClassifier(
            hidden_layer_sizes=(self.HIDDEN,),
            activation="relu",
            solver="lbfgs",
            alpha=1e-1,
            max_iter=10000,
            random_state=self.seed,
        )

    def fit(self, healthy: Columns, faulty: Mapping[str, Columns]) -> MLPBaseline:
        super().fit(healthy, faulty)
        return self


class ForestBaseline(_WindowClassifier):
    """sklearn ``RandomForestClassifier(n_estimators=10, random_state=seed)``
    on the same normalised INPUTS, the same window rule."""

    name = "random_forest"
    TREES = 10

    def _estimator(self) -> Any:
        from sklearn.ensemble import RandomForestClassifier  # type: ignore[import-untyped]

        return RandomForestClassifier(n_estimators=self.TREES, random_state=self.seed)

    def fit(self, healthy: Columns, faulty: Mapping[str, Columns]) -> ForestBaseline:
        super().fit(healthy, faulty)
        return self


# ---- signature matching ----------------------------------------------------------------
def _table(cols: Array) -> SnapshotTable:
    """INPUTS rows as a SnapshotTable, as ``healthy_reference`` takes."""
    n = len(cols)
    return SnapshotTable(
        {c: np.ascontiguousarray(cols[:, i]) for i, c in enumerate(INPUTS)},
        np.full(n, ""),
        np.full(n, "none"),
        ("",) * n,
    )


def _deltas(reference: Any, X: Array) -> Array:
    """(n, MEASURED_SENSORS): readings minus the healthy reference, X in INPUTS order."""
    pred = reference({c: X[:, i] for i, c in enumerate(OPERATING_CONDITIONS)})
    out: Array = X[:, len(OPERATING_CONDITIONS) :] - np.column_stack(
        [pred[v] for v in MEASURED_SENSORS]
    )
    return out


class SignatureMatching:
    """Weighted-least-squares single-fault gas path analysis: fault influence
    coefficients (Urban 1972) and single-fault WLS isolation as in Doel's
    TEMPER (ASME 1994).

    Delta of a snapshot: each of the 10 MEASURED_SENSORS minus its healthy
    reference (a quadratic in the operating conditions fitted to the healthy
    rows) at that snapshot's conditions. Influence coefficients ``S[f]``: the
    mean delta of fault f's training rows per % of its mean severity (or,
    ``from_simulator``, the simulator's mean % change converted with the
    healthy mean of each variable). Weights ``W = diag(1/sigma^2)``, sigma the
    std of the healthy training rows' deltas. For a window's mean delta d,
    each fault's severity s = S'Wd / S'WS, clipped at >= 0 (faults are
    losses), and cost (d - sS)'W(d - sS); the fault of least cost.
    """

    name = "signature_wls"

    def __init__(self) -> None:
        self.faults: tuple[str, ...] = ()
        self.influence: Array = np.zeros(
            (0, len(MEASURED_SENSORS))
        )  # (faults, MEASURED_SENSORS), per %
        self.sigma: Array = np.ones(len(MEASURED_SENSORS))
        self._reference: Any = None
        self._percent: Mapping[str, Mapping[str, float]] | None = None
        self._percent_at: float = DEFAULT_SEVERITY_PCT

    @classmethod
    def from_simulator(
        cls, phase: str, engine: str = "reference", severity_pct: float = DEFAULT_SEVERITY_PCT
    ) -> SignatureMatching:
        """Influence coefficients from the simulator's signature matrix
        (``Engine(engine).signatures(phase, severity_pct)``, mean % change)
        instead of the faulty training rows. ``fit`` still needs the healthy
        rows (reference, weights, the healthy mean that turns % into
        absolute change); the keys of ``faulty`` choose the candidate faults
        (their rows are checked, not used), an empty mapping means all."""
        from jetfdi.engine import Engine

        if not (math.isfinite(severity_pct) and severity_pct > 0):
            raise ValueError(f"severity_pct must be finite and > 0 (got {severity_pct})")
        out = cls()
        out.name = "signature_wls_sim"
        out._percent = Engine(engine).signatures(phase, severity_pct=severity_pct)
        out._percent_at = severity_pct
        return out

    def fit(
        self,
        healthy: Columns,
        faulty: Mapping[str, Columns],
        *,
        severity_pct: Mapping[str, float] | None = None,
    ) -> SignatureMatching:
        """``severity_pct``: the mean severity of each fault's training rows
        (3.0 for every fault if not given)."""
        if self._percent is not None and isinstance(faulty, Mapping) and not faulty:
            rows: dict[str, Array] = {}
            H, faults = _healthy(healthy), FAULTS[1:]
        else:
            H, faults, rows = _training(healthy, faulty)
        try:
            reference = healthy_reference(_table(H))
        except ValueError as exc:
            raise ValueError(f"healthy: {exc}") from None
        D = _deltas(reference, H)
        mean_h = H[:, len(OPERATING_CONDITIONS) :].mean(axis=0)
        sigma = np.maximum(D.std(axis=0), 1e-9 * (1.0 + np.abs(mean_h)))

        if self._percent is None:
            sev = self._severities(faults, severity_pct)
            S = np.array([_deltas(reference, rows[f]).mean(axis=0) / sev[f] for f in faults])
        else:
            if severity_pct is not None:
                raise ValueError("severity_pct: not used with simulator influence coefficients")
            pct = self._percent
            S = np.array(
                [
                    [pct[f][v] / 100.0 * mean_h[i] for i, v in enumerate(MEASURED_SENSORS)]
                    for f in faults
                ]
            )
            S /= self._percent_at
        w = 1.0 / sigma**2
        for f, s in zip(faults, S, strict=True):
            if not (np.isfinite(s).all() and float((s * s) @ w) > NO_CHANGE):
                raise ValueError(f"fault {f}: no change from healthy, no influence coefficients")
        self._reference, self.sigma, self.faults, self.influence = reference, sigma, faults, S
        return self

    @staticmethod
    def _severities(
        faults: Sequence[str], severity_pct: Mapping[str, float] | None
    ) -> dict[str, float]:
        if severity_pct is None:
            return dict.fromkeys(faults, DEFAULT_SEVERITY_PCT)
        for f in severity_pct:
            if f not in FAULTS[1:]:
                raise ValueError(f"severity_pct: unknown fault {f!r}")
        out = {}
        for f in faults:
            if f not in severity_pct:
                raise ValueError(f"severity_pct: no severity for fault {f}")
            s = float(severity_pct[f])
            if not (math.isfinite(s) and s > 0):
                raise ValueError(f"severity_pct: fault {f}: must be finite and > 0 (got {s})")
            out[f] = s
        return out

    def assess_many(self, windows: Sequence[Columns]) -> tuple[Array, Array]:
        """(severity %, cost), each (windows, faults), of every single-fault
        explanation of each window's mean delta."""
        if self._reference is None:
            raise _not_fitted(self.name)
        mats = _windows(windows, INPUTS)
        if not mats:
            return np.zeros((0, len(self.faults))), np.zeros((0, len(self.faults)))
        deltas = _deltas(self._reference, np.vstack(mats))
        ends = np.cumsum([len(m) for m in mats])[:-1]
        d = np.array([p.mean(axis=0) for p in np.split(deltas, ends)])  # (m, V)
        S, w = self.influence, 1.0 / self.sigma**2
        s = np.maximum(((d * w) @ S.T) / ((S * S) @ w), 0.0)  # (m, F)
        r = d[:, None, :] - s[:, :, None] * S[None, :, :]  # (m, F, V)
        cost: Array = np.einsum("mfv,v->mf", r * r, w)
        return s, cost

    def assess(self, window: Columns) -> dict[str, tuple[float, float]]:
        """fault -> (estimated severity %, weighted residual cost)."""
        s, c = self.assess_many([window])
        return {f: (float(s[0, k]), float(c[0, k])) for k, f in enumerate(self.faults)}

    def classify_many(self, windows: Sequence[Columns]) -> list[str]:
        _, cost = self.assess_many(windows)
        return [self.faults[int(k)] for k in np.argmin(cost, axis=1)]

    def classify(self, window: Columns) -> str:
        return self.classify_many([window])[0]


def baselines(seed: int = 0) -> list[Baseline]:
    """The three baselines, unfitted, in a fixed order: mlp, random_forest, signature_wls."""
    return [MLPBaseline(seed), ForestBaseline(seed), SignatureMatching()]
