"""Training detection method ``residual_vector`` (issue 15): per phase and
regime the healthy references of every sensor (``jetfdi.reference_models``),
the whitening of their residuals, and the threshold on the whitened window
statistic for the stated false-alarm budget (``jetfdi.calibration``, the
one place a threshold is made).

The phase's healthy rows, envelope and regimes are the ones every detection
trainer takes (``detection.phase_rows``). The whitening comes from the
references' out-of-fold residuals (a residual of a row the weights did not
see, as a new flight's is). The threshold comes from the statistics of the
same out-of-fold residuals in row order (``--calibration data``), or from
as many healthy simulated flights as the budget needs, run through the
detector specification (``--calibration simulator``).
"""

from __future__ import annotations

import sys

import numpy as np
import numpy.typing as npt

from jetfdi import calibration, reference_models
from jetfdi.bundle import Calibration
from jetfdi.bundle.residual_vector import RegimeReference, ResidualVectorDetection
from jetfdi.calibration import CalibrationError, ThresholdFit
from jetfdi.detection import PhaseRows, TrainConfig, TrainResult, phase_rows
from jetfdi.detection_calibration import TrainingError
from jetfdi.detector.residual_vector import window_statistic
from jetfdi.fault_tree import VARIABLES
from jetfdi.snapshots import SnapshotTable

Array = npt.NDArray[np.float64]

INPUTS = reference_models.INPUTS  # the operating conditions (Wf among them)
SENSORS: tuple[str, ...] = VARIABLES  # every measured sensor: N1, N2, T and P at 4 stations
# No sensor reads better than 1e-5 of its value (0.008 K of an 800 K EGT, 1 Pa
# of 1 bar): a residual scale below it is the data being noise-free, not the
# engine being exact, and whitening by it would amplify float's rounding of
# the readings (6e-8) past the threshold onboard.
MIN_RELATIVE_SD = 1e-5


def _references(pr: PhaseRows) -> tuple[list[RegimeReference], Array, npt.NDArray[np.intp]]:
    """Each regime's references and whitening, with every row's whitened
    out-of-fold residual (rows x sensors, in row order) and its regime."""
    cols = pr.rows.columns
    n = len(pr.rows)
    u = np.full((n, len(SENSORS)), np.nan)
    regime = np.full(n, -1, dtype=np.intp)
    refs = []
    for k, reg in enumerate(pr.regimes):
        m = reg.mask_of(cols) & (regime < 0)
        sub = pr.rows.select(m)
        X, Y = sub.matrix(INPUTS), sub.matrix(SENSORS)
        for s, c in enumerate(SENSORS):
            if float(np.ptp(Y[:, s])) == 0.0 and float(np.ptp(X[:, 0])) > 0.0:
                raise TrainingError(
                    f"{pr.phase}/{reg.name}: sensor {c} is constant on the healthy rows "
                    "(a stuck or absent sensor?): its reference cannot be fitted"
                )
        print(f"[residual_vector {pr.phase}/{reg.name}] {len(X)} rows", file=sys.stderr)
        fit = reference_models.fit(X, Y)
        try:
            white = reference_models.whitening(fit.oof, floor=MIN_RELATIVE_SD)
        except ValueError as exc:
            raise TrainingError(f"{pr.phase}/{reg.name}: whitening: {exc}") from None
        u[m] = fit.oof @ white.T
        regime[m] = k
        level = np.asarray(fit.level)
        oof_abs = np.abs(fit.oof) * level  # sensor units
        refs.append(
            RegimeReference(
                reg,
                fit.lo,
                fit.hi,
                fit.terms,
                tuple(tuple(map(float, w)) for w in fit.weights),
                fit.level,
                reference_models.packed(white),
                {
                    "rows": len(X),
                    "terms": len(fit.terms),
                    "ridge": fit.ridge,
                    "out_of_fold_max_abs": {
                        c: float(np.nanmax(oof_abs[:, s])) for s, c in enumerate(SENSORS)
                    },
                    "out_of_fold_rms": {
                        c: float(np.sqrt(np.nanmean((fit.oof[:, s] * level[s]) ** 2)))
                        for s, c in enumerate(SENSORS)
                    },
                },
            )
        )
    return refs, u, regime


def _statistics(u: Array, window: int) -> Array:
    """The statistic of every full window of the rows in order."""
    ok = np.all(np.isfinite(u), axis=1)
    stat, _ = window_statistic(u.T, ok, window, np.inf)
    out: Array = stat[np.isfinite(stat)]
    return out


def _placeholder(
    pr: PhaseRows, refs: list[RegimeReference], window: int
) -> ResidualVectorDetection:
    unit = ThresholdFit("unit", 1.0, 0, 0.0, 0.0, 0.0, 0.0)
    return ResidualVectorDetection(
        pr.phase, pr.envelope, INPUTS, SENSORS, window, np.inf, unit, tuple(refs)
    )


def _simulated_statistics(det: ResidualVectorDetection, cfg: TrainConfig) -> Array:
    """The statistics of healthy simulated flights through the specification."""
    from jetfdi.simulation import healthy_statistics

    return healthy_statistics(
        det,
        cfg.engine,
        cfg.sensor_noise == "default",
        cfg.budget,
        cfg.calibration_flights,
        cfg.seed,
    )


def train(table: SnapshotTable, cfg: TrainConfig) -> TrainResult:
    """The bundle's detection by ``residual_vector``: one detector per phase."""
    cfg.validate()
    notes: list[str] = []
    phases = []
    per_flight = cfg.budget.per_flight(1)
    for pr in phase_rows(table, cfg, notes):
        refs, u, _ = _references(pr)
        det = _placeholder(pr, refs, cfg.window)
        if cfg.calibration == "simulator":
            stats = _simulated_statistics(det, cfg)
        else:
            stats = _statistics(u, cfg.window)
        try:
            fit = calibration.threshold_for_rate(stats, per_flight, cfg.budget)
        except CalibrationError as exc:
            raise TrainingError(f"{pr.phase}/residual_vector: {exc}") from None
        phases.append(
            ResidualVectorDetection(
                pr.phase, pr.envelope, INPUTS, SENSORS, cfg.window, fit.value, fit, tuple(refs)
            )
        )
        if fit.upper_per_flight > 2 * per_flight and cfg.budget.rule != "thesis-max":
            notes.append(
                f"{pr.phase}/residual_vector: threshold from {fit.samples} healthy statistics "
                f"({fit.method}): a healthy {cfg.budget.sequence_flights}-flight sequence alarms "
                f"with probability up to {cfg.budget.per_sequence_of(fit.upper_per_flight):.1%} at "
                f"{calibration.CONFIDENCE:.0%} confidence; more healthy rows tighten this"
            )
    cal = Calibration(
        cfg.budget,
        cfg.calibration,
        cfg.sensor_noise if cfg.calibration == "simulator" else "unknown",
        cfg.engine if cfg.calibration == "simulator" else None,
    )
    return TrainResult(list(phases), cal, notes)
