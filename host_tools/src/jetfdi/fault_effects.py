"""Each fault's effect on every measured engine variable (thesis eq. 4.2.1):
per fault and variable, the change against the healthy engine at the same
operating points. The fault tree is built from their correlation
(``jetfdi.methods.fault_tree.tree``); the baselines' gas-path references and
the check of fault-labelled training data use the same analysis.

Healthy twins: the simulator gives them exactly (the same operating points
with and without the fault). Rows from elsewhere (flight records) have no
twin; each variable's healthy value at a faulty row's operating point is
then predicted by a least-squares quadratic in the operating conditions
fitted to the healthy rows (``healthy_reference``).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import normalisation
from jetfdi.snapshots import FAULTS, MEASURED_SENSORS, OPERATING_CONDITIONS, SnapshotTable

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Signatures:
    """changes[f][v]: the change of variable v under fault f at each of the
    same operating points (equal lengths for every fault)."""

    faults: tuple[str, ...]
    changes: Mapping[str, Mapping[str, Array]]
    source: str  # "simulator twins" or "healthy regression"


def simulated_signatures(
    phase: str, severity_pct: float = 2.0, n: int = 100, seed: int = 1, engine: str = "reference"
) -> Signatures:
    """Exact twins: the same n operating points healthy and with each fault."""
    from jetfdi.engine import Engine
    from jetfdi.simulation import columns_of

    eng = Engine(engine)
    healthy = columns_of(eng.generate(phase, n, seed=seed, noise=False))
    out: dict[str, dict[str, Array]] = {}
    for f in FAULTS[1:]:
        b = eng.generate(phase, n, seed=seed, fault=f, severity_pct=severity_pct, noise=False)
        cols = columns_of(b)
        out[f] = {v: cols[v] - healthy[v] for v in MEASURED_SENSORS}
    return Signatures(FAULTS[1:], out, "simulator twins")


def _design(cols: Mapping[str, Array]) -> Array:
    """The operating conditions as (n, 4) columns."""
    return np.column_stack([cols[c] for c in OPERATING_CONDITIONS])


def healthy_reference(healthy: SnapshotTable, what: str = "healthy rows") -> Any:
    """A predictor of each variable's healthy value from the operating
    conditions: a least-squares quadratic fitted to the healthy rows (or, as
    the faulty twin, to one fault's rows: ``what`` names them in errors)."""
    X = _design(healthy.columns)
    lo, hi = normalisation.bounds_of(X)

    def features(Z: Array) -> Array:
        Z = normalisation.normalise(Z, lo, hi)
        cols = [np.ones(len(Z)), *Z.T]
        for i, j in itertools.combinations_with_replacement(range(Z.shape[1]), 2):
            cols.append(Z[:, i] * Z[:, j])
        return np.column_stack(cols)

    A = features(X)
    if len(A) < A.shape[1] + 5:
        raise ValueError(
            f"{len(A)} {what}: the quadratic reference over the operating conditions "
            f"needs at least {A.shape[1] + 5}"
        )
    coef = {v: np.linalg.lstsq(A, healthy.columns[v], rcond=None)[0] for v in MEASURED_SENSORS}

    def predict(cols: Mapping[str, Array]) -> dict[str, Array]:
        F = features(_design(cols))
        return {v: F @ coef[v] for v in MEASURED_SENSORS}

    return predict


def table_signatures(table: SnapshotTable, phase: str, per_fault: int = 100) -> Signatures:
    """Signatures from snapshot rows of any source: the faulty rows of each
    fault against the healthy reference at their own operating points. The
    correlation needs the same operating points for every fault, so each
    fault's changes are taken at the operating points of the healthy rows
    by the same regression, fitted to that fault's rows (a twin by model)."""
    rows = table.of_phase(phase)
    healthy = rows.healthy()
    ref = healthy_reference(healthy)
    points = {c: healthy.columns[c][:per_fault] for c in OPERATING_CONDITIONS}
    base = ref(points)
    out: dict[str, dict[str, Array]] = {}
    faults = []
    for f in FAULTS[1:]:
        fr = rows.select(rows.fault == f)
        if len(fr) == 0:
            continue
        try:
            faulty_at = healthy_reference(fr, f"rows of {f}")(points)
        except ValueError as exc:
            raise ValueError(str(exc)) from None
        out[f] = {v: faulty_at[v] - base[v] for v in MEASURED_SENSORS}
        faults.append(f)
    if len(faults) < 2:
        raise ValueError(f"{phase}: faulty rows of at least two faults are needed, found {faults}")
    return Signatures(tuple(faults), out, "healthy regression")
