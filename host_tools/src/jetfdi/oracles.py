"""The oracles of the studies: the simulator's own healthy engine at the
measured operating point, as a detector, watching EGT (``Oracle``) or every
sensor (``SensorOracle``), with the same window and budget as the bundle.
They do not ship: they measure how far a trained detector is from what the
sensors allow."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import calibration, reference_models, seeds
from jetfdi.calibration import Budget
from jetfdi.detector import window_decisions
from jetfdi.methods.residual_vector.spec import unpack, window_statistic
from jetfdi.simulation import batches, flights_needed
from jetfdi.snapshots import EGT, MEASURED_SENSORS, PHASES, SENSOR_COLUMNS

Array = npt.NDArray[np.float64]

EGT_INDEX = SENSOR_COLUMNS.index(EGT)
ORACLE_FLOOR = 1e-9  # the all-sensor oracle's smallest relative residual scale
SENSOR_INDEX = [
    SENSOR_COLUMNS.index(c) for c in MEASURED_SENSORS
]  # the sensors residual_vector watches


def healthy_twin(eng: Any, batch: Any) -> tuple[Array, npt.NDArray[np.bool_]]:
    """The healthy simulator at each row's measured operating point: its
    sensors (rows, SENSOR_COLUMNS) and where it solved."""
    cond = np.column_stack([batch.conditions, batch.measured[:, 0]])
    healthy, status = eng.solve_many(cond)
    return np.asarray(healthy, dtype=np.float64), np.asarray(status == 0)


@dataclass(frozen=True)
class Oracle:
    """The healthy simulator at the measured operating point, as a detector
    of EGT alone."""

    scale_K: float
    threshold: float
    window: int

    @staticmethod
    def residuals(batch: Any, healthy: Array) -> Array:
        r: Array = batch.measured[:, EGT_INDEX] - healthy[:, EGT_INDEX]
        return r

    def decisions(self, batch: Any, healthy: Array, ok: Any) -> tuple[Array, Any]:
        r = self.residuals(batch, healthy)
        return window_decisions(r / self.scale_K, ok, self.window, self.threshold)


@dataclass(frozen=True)
class SensorOracle:
    """The healthy simulator at the measured operating point, watching every
    sensor: each one's relative residual, whitened by the covariance of the
    sensor noise (measured on healthy flights), the statistic of
    ``residual_vector`` over the same window. What no trained detector of
    these sensors can beat: the gap to it is measured, not estimated."""

    whitening: tuple[float, ...]  # packed lower triangle
    threshold: float
    window: int

    @staticmethod
    def residuals(batch: Any, healthy: Array) -> Array:
        out: Array = (batch.measured[:, SENSOR_INDEX] - healthy[:, SENSOR_INDEX]) / healthy[
            :, SENSOR_INDEX
        ]
        return out

    def decisions(self, batch: Any, healthy: Array, ok: Any) -> tuple[Array, Any]:
        u = unpack(self.whitening, len(SENSOR_INDEX)) @ self.residuals(batch, healthy).T
        return window_statistic(u, ok, self.window, self.threshold)


def calibrate_oracle(
    eng: Any, phase: str, noise: bool, window: int, budget: Budget, cfg: Any
) -> tuple[Oracle, SensorOracle, dict[str, Any]]:
    """Both oracles' thresholds for the budget, from the same healthy flights
    (the sensor oracle's whitening from the first half of them)."""
    need = cfg.oracle_flights or flights_needed(budget, 1)
    sets = []
    vectors = []
    drawn = 0
    parts = (cfg.seed, seeds.ORACLE_FLIGHTS, PHASES.index(phase), int(noise))
    for batch in batches(eng, phase, noise, need, parts):
        healthy, ok = healthy_twin(eng, batch)
        r = Oracle.residuals(batch, healthy)
        sets.append((r[ok], np.zeros(int(ok.sum()), dtype=np.intp)))
        vectors.append(SensorOracle.residuals(batch, healthy)[ok])
        drawn += len(r)
    vc = calibration.calibrate_variant(sets, 1, window, budget.per_flight(1), budget)
    o = Oracle(vc.scales[0].value, vc.window.value, window)
    E = np.concatenate(vectors)
    # noise-free, the twin's residuals are 0 up to the solver's rounding
    white = reference_models.whitening(E[: max(2, len(E) // 2)], floor=ORACLE_FLOOR)
    stat, _ = window_statistic(white @ E.T, np.ones(len(E), dtype=bool), window, np.inf)
    fit = calibration.threshold_for_rate(stat[np.isfinite(stat)], budget.per_flight(1), budget)
    so = SensorOracle(reference_models.packed(white), fit.value, window)
    return (
        o,
        so,
        {
            "scale_K": o.scale_K,
            "threshold": o.threshold,
            "flights": drawn,
            "scale_fit": vc.scales[0].to_json(),
            "threshold_fit": vc.window.to_json(),
            "all_sensors": {"threshold": so.threshold, "threshold_fit": fit.to_json()},
        },
    )
