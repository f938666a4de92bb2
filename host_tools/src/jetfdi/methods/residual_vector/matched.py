"""The matched test of a tracked ``residual_vector`` phase (issue 29): the
scan asks whether the whitened residuals moved in any of the sensors'
directions (ten degrees of freedom); a component fault moves them along
its own signature, one degree of freedom. Beside the scan, the phase tests
the sum S of its last ``window`` whitened vectors (one of the scan's own
sums, S(window)) along each component fault's whitened signature:

    statistic = (max(0, max_f d_f . S))^2,

d_f the fault's unit whitened signature in the snapshot's regime divided by
sqrt(window) (so that the statistic of a healthy engine is at most the
largest of the faults' one-sided chi-square with one degree of freedom),
0 when no projection is positive (faults are losses), alarming above its
own threshold. The false-alarm budget is shared: ``SHARE`` of it for the
matched test, the rest for the scan, each threshold placed at its share
(together at most the budget). The matched test finds 2-5 % faults within
5 flights that the scan misses (the LPC's efficiency above all: the
figures in host_tools/README.md), while the scan keeps what the
signatures do not describe: sensor faults, faults outside the set, gross
shifts.

With a sensor declared failed the matched test is off (its directions
would need the sensors left's norms): the scan judges alone, at that
sensor's own threshold (``Tracker.out_thresholds``, the whole budget).
Signatures linear in the operating point are taken at the middle of their
normalisation (exact for constant ones, which a tracked fleet's are). Its
threshold is placed as the scan's is (``train.matched_threshold``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.calibration import Budget
from jetfdi.methods.residual_vector.part import Matched, ResidualVectorDetection

Array = npt.NDArray[np.float64]
WINDOW = 5  # snapshots: a fault is to be found within 5 flights (ProDiMES, issue 29)
SHARE = 0.75  # of the false-alarm budget: the matched test's; the scan keeps the rest


def budget_share(budget: Budget, share: float) -> Budget:
    """The budget's ``share`` (of its sequences that may alarm)."""
    return replace(budget, per_sequence=budget.per_sequence * share)


def directions(
    det: ResidualVectorDetection, signatures: Any, window: int = WINDOW
) -> tuple[tuple[str, ...], tuple[tuple[float, ...], ...]]:
    """Per regime each component fault's whitened signature as a unit
    direction / sqrt(window), faults x sensors by rows (``Matched``);
    ``signatures``: the phase's ``PhaseSignatures`` (coefficients in the
    relative residuals, [1, x_n] at the middle of their normalisation)."""
    n = len(det.sensors)
    faults = tuple(s.fault for s in signatures.signatures)
    mid = np.concatenate([[1.0], 0.5 * np.ones(len(signatures.lo))])
    out = []
    for r in det.regimes:
        L = np.zeros((n, n))
        L[np.tril_indices(n)] = r.whitening  # packed by rows
        rows = []
        for s in signatures.signatures:
            g = L @ (np.asarray(s.coef, dtype=np.float64) @ mid)
            norm = float(np.linalg.norm(g))
            if not norm > 0.0:
                raise ValueError(f"{det.phase}/{s.fault}: a signature the sensors do not see")
            rows.append(g / (norm * math.sqrt(window)))
        out.append(tuple(float(v) for v in np.concatenate(rows)))
    return faults, tuple(out)


def statistic(d: Sequence[Any], S: Sequence[Any], real: type) -> Any:
    """The matched statistic of the window's sum S by one regime's
    directions d (faults x sensors, flat), in precision ``real``, as
    libfdi computes it: each projection from 0 in index order, the largest
    (from 0: a negative one is none), squared."""
    n = len(S)
    best = real(0.0)
    for f in range(len(d) // n):
        acc = real(0.0)
        for i in range(n):
            acc += real(d[f * n + i]) * S[i]
        if acc > best:
            best = acc
    return best * best


def stacked(m: Matched, n: int) -> Array:
    """The directions as an array (regimes, faults, sensors)."""
    return np.asarray(m.directions, dtype=np.float64).reshape(len(m.directions), -1, n)


def best(V: Array, regime: npt.NDArray[np.intp], D: Array, window: int) -> Array:
    """The matched statistic at every row of a batch of sequences V
    (sequences, rows, components) in double: the sum of the row's last
    ``window`` rows along the directions D (regimes, faults, components) of
    the row's regime (``regime``: sequences x rows); NaN before the
    window's row."""
    n_seq, n, p = V.shape
    out = np.full((n_seq, n), np.nan)
    if n < window:
        return out
    C = np.concatenate([np.zeros((n_seq, 1, p)), np.cumsum(V, axis=1)], axis=1)
    S = C[:, window:] - C[:, :-window]  # the sums ending at each row from the window-th
    proj = np.einsum("srfp,srp->srf", D[regime[:, window - 1 :]], S)
    out[:, window - 1 :] = np.maximum(proj.max(axis=2), 0.0) ** 2
    return out


def note(phase: str, m: Matched, budget: Budget) -> str:
    """What the matched test is and the budget it keeps, one line."""
    f = m.threshold_fit
    return (
        f"{phase}/residual_vector: matched test of the last {m.window} snapshots along the "
        f"{len(m.faults)} component faults' signatures beside the scan, threshold "
        f"{m.threshold:.4g} ({f.method}): {budget.per_sequence_of(f.expected_per_flight):.2%} "
        f"of resampled sequences alarm (its share {budget.per_sequence:.2%} of the budget)"
    )
