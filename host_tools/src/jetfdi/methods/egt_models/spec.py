"""Detection method ``egt_models``, steps 4-6 of the specification (the
thesis, chapter 3); libfdi's ``fdi_egt_models_*`` block is the same.

4. **Residuals.** Per variant (external, internal): normalise the model's
   inputs, x_n = (x - min) / span (``jetfdi.normalisation``); evaluate the
   formula with the protected operators (``gp.primitives``); residual
   r = measured EGT - model EGT; scaled residual z = r / scale_K of the
   regime. A non-finite z, or |z| > ``VALUE_LIMIT`` (a formula far outside
   its domain, whose window sums could overflow in float), gives
   ``MODEL_NONFINITE``.
5. **Statistic.** Once a variant's window would be full with this snapshot,
   its statistic is the mean of the window as it would be after it (summed
   oldest first, the new z last, divided by ``window``), read from the ring
   without changing it; before, the variant is not ready and raises no
   alarm.
6. **Decision.** A ready variant alarms when |statistic| > threshold
   (strict). The phase alarms when any variant does (rule ``any``: each
   variant is blind where another is not, and the budget was split among
   them).

Step 8 (commit) writes each z into its ring, only for a snapshot that
passed every check.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.methods.egt_models.part import PhaseDetection
from jetfdi.snapshots import EGT
from jetfdi.status import VALUE_LIMIT
from jetfdi.window import Ring

Array = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


@dataclass
class Rings:
    """This method's part of a phase's state: per variant the window ring
    (``jetfdi.window``) of its last scaled residuals."""

    rings: list[Ring]

    def copy(self) -> Rings:
        return Rings([r.copy() for r in self.rings])


@dataclass(frozen=True)
class Decision:
    """Steps 4-6 on one snapshot: per variant the residual in K, the scaled
    residual z (to commit), the statistic (None until ready) and the alarm;
    and the phase's rule."""

    residual_K: tuple[float, ...]
    scaled: tuple[float, ...]
    statistic: tuple[float | None, ...]
    variant_alarm: tuple[bool, ...]
    alarm: bool
    contributions: tuple[float, ...] = ()  # no components: one residual per variant


# The self-test's gross fault: a 5 % HT_eff loss moves EGT by some 30-40 K.
FAULT_EGT_K = 50.0


class EgtModelsSpec:
    """The ``egt_models`` detector of one phase, in precision ``real``."""

    def __init__(self, phase: PhaseDetection, real: type = np.float64) -> None:
        self.real = real
        self.variants: tuple[str, ...] = tuple(v.variant for v in phase.variants)
        self.windows: tuple[int, ...] = tuple(v.window for v in phase.variants)
        self.thresholds: tuple[float, ...] = tuple(v.threshold for v in phase.variants)
        # per variant, per regime: (model, scale)
        self.models: Any = [[(rm.model, rm.scale_K) for rm in v.regimes] for v in phase.variants]

    def columns(self) -> list[str]:
        cols = [EGT]
        for per_regime in self.models:
            for model, _ in per_regime:
                cols.extend(model.inputs)
        return cols

    # ---- the self-test's probes (jetfdi.detector.selftest) --------------------------
    # EGT alone: a fault that barely moves it (the LPC's) may go unseen at 3 %
    sees_every_fault = False

    def beyond_noise(self) -> float:
        return math.inf  # not asked (``sees_every_fault``)

    def fitted_models(self) -> list[Any]:
        """The formulas whose normalisation ranges bound the self-test's points."""
        return [m for per in self.models for m, _ in per]

    def tested_variants(self) -> range:
        return range(len(self.variants))

    def healthy(
        self, cols: Mapping[str, Array], regime: npt.NDArray[np.intp], variant: int = 0
    ) -> dict[str, Array]:
        """EGT as the variant's own formula says a healthy engine reads it."""
        egt = np.empty(len(regime))
        for i, k in enumerate(regime):
            m, _ = self.models[variant][int(k)]
            egt[i] = float(m.predict(np.array([[cols[c][i] for c in m.inputs]]))[0])
        return {EGT: egt}

    def faulty(self, cols: Mapping[str, Array]) -> dict[str, Array]:
        """A gross fault any working detector sees: EGT ``FAULT_EGT_K`` hotter."""
        return {EGT: cols[EGT] + FAULT_EGT_K}

    def fault_text(self, j: int) -> str:
        top = max(self.thresholds[j] * sc for _, sc in self.models[j])
        return f"an EGT {FAULT_EGT_K:g} K hot (its thresholds reach {top:.3g} K)"

    def new_state(self) -> Rings:
        return Rings([Ring.empty(w, 1) for w in self.windows])

    # ---- one snapshot ----------------------------------------------------------------
    def decide(
        self, rings: Rings, x: Mapping[str, float], k: int, busy: bool = False
    ) -> Decision | None:
        """Steps 4-6 for a snapshot in regime ``k``; None: MODEL_NONFINITE.
        ``rings`` is only read."""
        R = self.real
        residuals, scaled = [], []
        for per_regime in self.models:  # step 4
            model, scale = per_regime[k]
            row: Array = np.array([[x[c] for c in model.inputs]], dtype=R)
            r = x[EGT] - model.predict(row, R)[0]
            z = r / R(scale)
            if not abs(z) <= R(VALUE_LIMIT):  # also NaN
                return None
            residuals.append(float(r))
            scaled.append(z)
        stats: list[float | None] = []
        alarms: list[bool] = []
        for j, z in enumerate(scaled):
            w = self.windows[j]
            ring = rings.rings[j]
            if not ring.full_with_one_more():  # step 5: not ready
                stats.append(None)
                alarms.append(False)
                continue
            s = ring.sum_with(0, z, R) / R(w)
            stats.append(float(s))
            alarms.append(bool(abs(s) > R(self.thresholds[j])))  # step 6
        return Decision(tuple(residuals), tuple(scaled), tuple(stats), tuple(alarms), any(alarms))

    def commit(self, rings: Rings, d: Decision) -> None:
        """Step 8, this method's part: each z enters its ring."""
        for j, z in enumerate(d.scaled):
            rings.rings[j].push((z,))

    # ---- a whole sequence --------------------------------------------------------------
    def residuals(
        self, cols: Mapping[str, Array], regime: npt.NDArray[np.intp]
    ) -> tuple[Array, Array]:
        """Step 4 on every row whose regime is set (>= 0): (r, z), each
        (variants, rows), NaN elsewhere."""
        n = len(regime)
        nv = len(self.variants)
        r = np.full((nv, n), np.nan)
        z = np.full((nv, n), np.nan)
        for j, per_regime in enumerate(self.models):
            for k, (model, scale) in enumerate(per_regime):
                m = regime == k
                if m.any():
                    X = np.column_stack([cols[c][m] for c in model.inputs])
                    r[j, m] = cols[EGT][m] - model.predict(X)
                    z[j, m] = r[j, m] / scale
        return r, z

    @staticmethod
    def refused(z: Array) -> BoolArray:
        """Rows where step 4 gives MODEL_NONFINITE."""
        return np.asarray(~np.all(np.abs(z) <= VALUE_LIMIT, axis=0))

    def decisions(self, z: Array, ok: BoolArray) -> tuple[Array, BoolArray, BoolArray]:
        """Steps 5-6 over a sequence: (statistic, alarms) per variant and the
        phase's alarm per row."""
        nv, n = z.shape
        stat = np.full((nv, n), np.nan)
        alarms = np.zeros((nv, n), dtype=bool)
        for j in range(nv):
            stat[j], alarms[j] = window_decisions(z[j], ok, self.windows[j], self.thresholds[j])
        return stat, alarms, np.asarray(alarms.any(axis=0))


def window_decisions(
    z: Array, ok: BoolArray, window: int, threshold: float
) -> tuple[Array, BoolArray]:
    """Steps 5-6 of one variant over a sequence: the rows where ``ok`` enter
    the window in order; from the window-th such row on, statistic = window
    mean and alarm = |statistic| > threshold. NaN and False elsewhere."""
    n = len(z)
    stat = np.full(n, np.nan)
    alarms = np.zeros(n, dtype=bool)
    rows = np.flatnonzero(ok)
    if len(rows) >= window:
        s = np.lib.stride_tricks.sliding_window_view(z[rows], window).sum(axis=1) / window
        stat[rows[window - 1 :]] = s
        alarms[rows[window - 1 :]] = np.abs(s) > threshold
    return stat, alarms


__all__: Sequence[str] = ("Decision", "EgtModelsSpec", "Rings", "window_decisions")
