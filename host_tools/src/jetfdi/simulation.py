"""Flights from the built-in simulator for calibration and the simulated
studies: libengine batches as snapshot columns, and healthy residuals of a
phase's detector over as many flights as a false-alarm budget needs."""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import seeds
from jetfdi.bundle import DetectionPart, PhaseDetection
from jetfdi.calibration import Budget
from jetfdi.snapshots import CONDITION_COLUMNS, PHASES, SENSOR_COLUMNS

Array = npt.NDArray[np.float64]

BATCH = 20_000
EXCEEDANCES = 10  # order statistic: draw until k >= this per regime (its rate varies by 1/sqrt(k))
MAX_FLIGHTS = 2_000_000
THESIS_MAX_FLIGHTS = 10_000  # thesis-max: a maximum over this many flights


def seed_of(*parts: int) -> int:
    return int(np.random.SeedSequence(list(parts)).generate_state(1)[0])


def columns_of(batch: Any) -> dict[str, Array]:
    """Snapshot columns (contract names) of a libengine batch."""
    cols = {c: batch.conditions[:, i] for i, c in enumerate(CONDITION_COLUMNS)}
    cols.update({c: batch.measured[:, i] for i, c in enumerate(SENSOR_COLUMNS)})
    return cols


def batches(
    eng: Any, phase: str, noise: bool, total: int, seed_parts: tuple[int, ...]
) -> Iterator[Any]:
    """Healthy flights in batches of at most BATCH, ``total`` in all; batch b
    is seeded from ``(*seed_parts, b)``. A caller may stop early."""
    drawn = b = 0
    while drawn < total:
        n = min(BATCH, total - drawn)
        yield eng.generate(phase, n, seed=seed_of(*seed_parts, b), noise=noise)
        drawn += n
        b += 1


def flights_needed(budget: Budget, variants: int) -> int:
    """Flights per regime for an order-statistic threshold at the budget."""
    if budget.rule == "thesis-max":
        return THESIS_MAX_FLIGHTS
    return math.ceil(EXCEEDANCES / budget.per_flight(variants))


def healthy_residuals(
    phase: PhaseDetection,
    engine: str,
    noise: bool,
    budget: Budget,
    flights: int | None,
    seed: int,
) -> dict[str, list[tuple[Array, npt.NDArray[np.intp]]]]:
    """Per variant, healthy residual sequences (K, regime index) of the
    phase's models on simulated flights, through the detector specification
    (rows it would not judge, e.g. out of envelope, are left out). Draws
    batches until every regime has enough flights for the budget, or
    ``flights`` in all."""
    from jetfdi.detector import PhaseDetector, Status
    from jetfdi.engine import Engine

    eng = Engine(engine)
    det = PhaseDetector(phase)
    n_reg = len(det.boxes)
    need = flights_needed(budget, len(det.variants))
    cap = flights or (THESIS_MAX_FLIGHTS if budget.rule == "thesis-max" else MAX_FLIGHTS)
    out: dict[str, list[tuple[Array, npt.NDArray[np.intp]]]] = {v: [] for v in det.variants}
    counts = np.zeros(n_reg, dtype=np.int64)
    drawn = 0
    pi = PHASES.index(phase.phase)
    for batch in batches(
        eng, phase.phase, noise, cap, (seed, seeds.EGT_CALIBRATION_FLIGHTS, pi, int(noise))
    ):
        run = det.run(columns_of(batch))
        ok = run.status == Status.OK
        for j, v in enumerate(det.variants):
            out[v].append((run.residual_K[j, ok], run.regime[ok]))
        counts += np.bincount(run.regime[ok], minlength=n_reg)
        drawn += len(run.status)
        print(
            f"[calibration {phase.phase}] {drawn} simulated flights, fewest in a regime "
            f"{int(counts.min())} (need {need})",
            file=sys.stderr,
            flush=True,
        )
        if counts.min() >= need:
            break
    return out


def healthy_statistics(
    phase: DetectionPart,
    engine: str,
    noise: bool,
    budget: Budget,
    flights: int | None,
    seed: int,
) -> Array:
    """The window statistic (its first variant's) of healthy simulated
    flights through the detector specification, where it is decided: as
    many flights as the budget needs for one statistic, or ``flights``."""
    from jetfdi.detector import PhaseDetector
    from jetfdi.engine import Engine

    eng = Engine(engine)
    det = PhaseDetector(phase)
    need = flights_needed(budget, 1)
    cap = flights or (THESIS_MAX_FLIGHTS if budget.rule == "thesis-max" else MAX_FLIGHTS)
    out: list[Array] = []
    got = 0
    pi = PHASES.index(phase.phase)
    for batch in batches(
        eng, phase.phase, noise, cap, (seed, seeds.RV_CALIBRATION_FLIGHTS, pi, int(noise))
    ):
        s = det.run(columns_of(batch)).statistic[0]
        s = s[np.isfinite(s)]
        out.append(s)
        got += len(s)
        print(
            f"[calibration {phase.phase}] {got} healthy statistics (need {need})",
            file=sys.stderr,
            flush=True,
        )
        if got >= need:
            break
    res: Array = np.concatenate(out) if out else np.zeros(0)
    return res
