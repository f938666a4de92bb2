"""Retuning a bundle on newer data (or the simulator): the same formula
structures, constants re-fitted (unless kept), thresholds recalibrated for
the budget through the same path as training (``detection_calibration.calibrated_phase``).

* ``keep_constants``: no constant changes; every healthy row of the new data
  (or every simulated flight) calibrates. The way to tighten a threshold's
  confidence once more healthy flights are at hand.
* otherwise: per regime and variant, the constants are re-fitted from their
  current values on ``n_train`` rows spread over the regime's new healthy
  rows, and the remaining rows calibrate.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import seeds
from jetfdi.bundle import (
    Bundle,
    Calibration,
    DetectionPart,
    PhaseDetection,
    PhaseIsolation,
    RegimeModel,
    ResidualVectorDetection,
    RetuneRecord,
    VariantDetector,
)
from jetfdi.calibration import MIN_SAMPLES, Budget
from jetfdi.detector import PhaseDetector, Status
from jetfdi.methods.egt_models.calibration import calibrated_phase, confidence_notes
from jetfdi.screening import egt_spread, spread_rows
from jetfdi.snapshots import EGT, PHASES, SnapshotTable, without_duplicates
from jetfdi.train_config import MIN_ROWS, TrainingError


@dataclass(frozen=True)
class RetuneConfig:
    keep_constants: bool = False
    n_train: int | None = None  # default: the bundle's
    window: int | None = None  # default: the bundle's
    budget: Budget | None = None  # default: the bundle's
    calibration: str = "data"  # or "simulator"
    engine: str = "reference"
    sensor_noise: str = "none"
    flights: int | None = None
    seed: int = 0


@dataclass(frozen=True)
class ConstantMove:
    model: str
    old: tuple[float, ...]
    new: tuple[float, ...]

    def largest_relative(self) -> float:
        rel = [abs(b - a) / abs(a) for a, b in zip(self.old, self.new, strict=True) if a]
        return max(rel, default=0.0)


@dataclass(frozen=True)
class RetuneResult:
    bundle: Bundle
    moves: list[ConstantMove]
    notes: list[str]


def _sequences(det: PhaseDetector, rows: SnapshotTable) -> dict[str, list[tuple[Any, Any]]]:
    run = det.run(rows.columns)
    ok = run.status == Status.OK
    return {v: [(run.residual_K[j, ok], run.regime[ok])] for j, v in enumerate(det.variants)}


def retune(
    b: Bundle,
    table: SnapshotTable | None,
    cfg: RetuneConfig,
    data_digests: Sequence[dict[str, Any]] = (),
) -> RetuneResult:
    budget = cfg.budget or b.calibration.budget
    n_train = cfg.n_train if cfg.n_train is not None else (b.training.n_train or 20)
    if not cfg.keep_constants and n_train < MIN_ROWS // 2:
        raise TrainingError(f"--n-train {n_train}: must be at least {MIN_ROWS // 2}")
    if cfg.window is not None and cfg.window < 1:
        raise TrainingError(f"--window {cfg.window}: must be at least 1")
    if cfg.calibration == "data" and table is None:
        raise TrainingError("give --data CSV..., or --calibration simulator")
    if cfg.calibration == "simulator" and not cfg.keep_constants and table is None:
        raise TrainingError("re-fitting constants needs --data; or add --keep-constants")
    healthy = table.healthy() if table is not None else None
    moves: list[ConstantMove] = []
    notes: list[str] = []
    phases: list[DetectionPart] = []
    trained_on = b.training.data_sha256() & {d["sha256"] for d in data_digests}
    if table is not None and cfg.calibration == "data" and trained_on:
        notes.append(
            "a --data file is one the bundle was trained on: residuals of its training "
            "rows are smaller than a new flight's, so thresholds from them alarm more often "
            "than stated; calibrate on rows the models have not seen"
        )
    for ph in b.phases:
        if not isinstance(ph, PhaseDetection):
            rv_rows = healthy.of_phase(ph.phase) if healthy is not None else None
            phases.append(_retune_residual_vector(ph, rv_rows, cfg, budget))
            continue
        window = cfg.window or ph.variants[0].window
        rows = healthy.of_phase(ph.phase) if healthy is not None else None
        if rows is not None:
            rows, dups = without_duplicates(rows)
            if dups:
                notes.append(f"{ph.phase}: {dups} repeated healthy rows left out")
        if rows is not None and len(rows) == 0 and cfg.calibration == "data":
            notes.append(
                f"{ph.phase}: no healthy snapshots of this phase in --data: kept as it was"
            )
            phases.append(ph)
            continue
        current = ph
        cal_rows = rows
        if not cfg.keep_constants:
            assert rows is not None
            current, cal_rows, moved = _refit(ph, rows, n_train)
            moves.extend(moved)
        spans = None
        if cfg.calibration == "simulator":
            from jetfdi.simulation import healthy_residuals

            sets = healthy_residuals(
                current, cfg.engine, cfg.sensor_noise == "default", budget, cfg.flights, cfg.seed
            )
        else:
            assert cal_rows is not None
            det = PhaseDetector(current)
            sets = _sequences(det, cal_rows)
            spans = {}
            for box in det.boxes:
                egt = cal_rows.columns[EGT][box.mask_of(cal_rows.columns)]
                if len(egt) < MIN_SAMPLES:
                    raise TrainingError(
                        f"{ph.phase} regime {box.name}: {len(egt)} healthy calibration rows in "
                        f"the new data; a threshold needs at least {MIN_SAMPLES}"
                    )
                spans[box.name] = egt_spread(egt)
        new = calibrated_phase(current, sets, window, budget, None, spans)
        phases.append(new)
        notes.extend(confidence_notes(new, budget))
    cal = Calibration(
        budget,
        cfg.calibration,
        cfg.sensor_noise if cfg.calibration == "simulator" else "unknown",
        cfg.engine if cfg.calibration == "simulator" else None,
    )
    retuned = RetuneRecord(
        cfg.keep_constants, cfg.calibration, 0 if healthy is None else len(healthy)
    )
    isolation = []
    for pi in b.isolation:
        if cfg.calibration != "simulator":
            isolation.append(pi)  # thresholds need fault responses: from data, train again
            notes.append(
                f"{pi.phase}: isolation thresholds kept (retune them with --calibration simulator)"
            )
            continue
        from jetfdi.isolation_sets import simulated_responses, simulated_sets
        from jetfdi.methods.fault_tree.thresholds import rethreshold

        if not isinstance(pi, PhaseIsolation):
            from jetfdi.methods.signatures import train as signatures

            det_new = next(p for p in phases if p.phase == pi.phase)
            assert isinstance(det_new, ResidualVectorDetection)
            new_sig, warn = signatures.recalibrated(
                pi, det_new, cfg.engine, cfg.sensor_noise == "default", cfg.seed
            )
            isolation.append(new_sig)
            notes.extend(warn)
            continue

        noise = cfg.sensor_noise == "default"
        hsets = simulated_sets(
            pi.phase, cfg.engine, seed=cfg.seed + seeds.RETUNE_HEALTHY_SETS, noise=noise
        )
        responses = simulated_responses(
            pi.phase, cfg.engine, seed=cfg.seed + seeds.RETUNE_RESPONSES, noise=noise
        )
        new_iso, warn = rethreshold(pi, hsets.healthy, responses)
        isolation.append(new_iso)
        notes.extend(warn)
    out = replace(
        b,
        calibration=cal,
        phases=tuple(phases),
        training=b.training.with_retune(retuned),
        isolation=tuple(isolation),
    )
    return RetuneResult(out, moves, notes)


def _retune_residual_vector(
    ph: ResidualVectorDetection, rows: SnapshotTable | None, cfg: RetuneConfig, budget: Budget
) -> ResidualVectorDetection:
    """The same references (weights), a new whitening, window and threshold:
    the whitening from the residual covariance of the healthy rows or of
    simulated healthy flights (their noise, not the training data's), the
    threshold from their statistics, both through the specification.
    Re-fitting the weights is training again (closed form, fast)."""
    from jetfdi import calibration, reference_models
    from jetfdi.calibration import CalibrationError
    from jetfdi.methods.residual_vector.train import MIN_RELATIVE_SD

    if not cfg.keep_constants:
        raise TrainingError(
            f"{ph.phase}: a residual_vector detector is retuned with --keep-constants (its "
            "references re-fit by training again: jetfdi train --detection-method residual_vector)"
        )
    window = cfg.window or ph.window
    n = len(ph.sensors)
    identity = reference_models.packed(np.eye(n))
    raw = replace(
        ph,
        window=window,
        threshold=math.inf,
        regimes=tuple(replace(r, whitening=identity) for r in ph.regimes),
    )
    if cfg.calibration == "simulator":
        from jetfdi.engine import Engine
        from jetfdi.simulation import MAX_FLIGHTS, batches, columns_of, flights_needed

        need = cfg.flights or flights_needed(budget, 1)
        parts = (
            cfg.seed,
            seeds.RV_RETUNE_FLIGHTS,
            PHASES.index(ph.phase),
            int(cfg.sensor_noise == "default"),
        )
        noise = cfg.sensor_noise == "default"
        sets = [
            columns_of(b)
            for b in batches(Engine(cfg.engine), ph.phase, noise, min(need, MAX_FLIGHTS), parts)
        ]
    else:
        if rows is None or len(rows) == 0:
            raise TrainingError(f"{ph.phase}: no healthy snapshots of this phase in --data")
        sets = [rows.columns]
    det = PhaseDetector(raw)
    per_regime: list[list[npt.NDArray[np.float64]]] = [[] for _ in ph.regimes]
    u_rows: list[npt.NDArray[np.float64]] = []  # the data's rows whitened out of sample
    for cols in sets:
        run = det.run(cols)
        ok = run.status == Status.OK
        _, e = det.detection.residuals(cols, np.where(ok, run.regime, -1))
        u = np.full((e.shape[1], n), np.nan)
        for k in range(len(ph.regimes)):
            m = ok & (run.regime == k)
            per_regime[k].append(e[:, m].T)
            if cfg.calibration != "simulator" and np.count_nonzero(m) >= 3:
                u[m] = reference_models.whitened_out_of_sample(e[:, m].T, floor=MIN_RELATIVE_SD)
        u_rows.append(u)
    regimes = []
    for k, r in enumerate(ph.regimes):
        E = np.concatenate(per_regime[k]) if per_regime[k] else np.zeros((0, n))
        try:
            white = reference_models.whitening(E, floor=MIN_RELATIVE_SD)
        except ValueError as exc:
            raise TrainingError(f"{ph.phase}/{r.regime.name}: whitening: {exc}") from None
        regimes.append(replace(r, whitening=reference_models.packed(white)))
    probe = replace(raw, regimes=tuple(regimes))
    det = PhaseDetector(probe)
    if cfg.calibration == "simulator":  # fresh flights: their own whitening is out of sample
        stats = np.concatenate([det.run(cols).statistic[0] for cols in sets])
    else:  # the rows the whitening came from: each whitened as a new flight is (train's way)
        from jetfdi.methods.residual_vector.train import calibration_statistics

        stats = np.concatenate([calibration_statistics(u, window) for u in u_rows])
    try:
        fit = calibration.threshold_for_rate(
            stats[np.isfinite(stats)], budget.per_flight(1), budget
        )
    except CalibrationError as exc:
        raise TrainingError(f"{ph.phase}/residual_vector: {exc}") from None
    return replace(probe, threshold=fit.value, threshold_fit=fit)


def _refit(
    ph: PhaseDetection, rows: SnapshotTable, n_train: int
) -> tuple[PhaseDetection, SnapshotTable, list[ConstantMove]]:
    """Constants re-fitted per regime on n_train spread rows; the other rows
    (every regime's) are returned to calibrate."""
    boxes = ph.regime_boxes()
    cal_mask = np.ones(len(rows), dtype=bool)
    fitted: dict[tuple[str, int], Any] = {}
    moves = []
    for k, box in enumerate(boxes):
        m = box.mask_of(rows.columns)
        idx = np.flatnonzero(m)
        if len(idx) < n_train + MIN_SAMPLES:
            raise TrainingError(
                f"{ph.phase} regime {box.name}: {len(idx)} healthy snapshots in the new data; "
                f"re-fitting needs {n_train + MIN_SAMPLES} ({n_train} to fit, {MIN_SAMPLES} to "
                "calibrate), or use --keep-constants"
            )
        for v in ph.variants:
            old = v.regimes[k].model
            sub = rows.select(m)
            pick = spread_rows(sub.matrix(old.inputs), n_train)
            cal_mask[idx[pick]] = False
            new = old.refit(sub.matrix(old.inputs)[pick], sub.columns[EGT][pick])
            fitted[(v.variant, k)] = new
            moves.append(ConstantMove(f"{ph.phase}.{v.variant}.{box.name}", old.params, new.params))
    variants = []
    for v in ph.variants:
        regs = tuple(
            RegimeModel(
                rm.regime,
                fitted[(v.variant, k)],
                rm.scale_K,
                rm.scale_fit,
                {"out_of_sample": f"retuned: constants re-fitted on {n_train} new rows"},
            )
            for k, rm in enumerate(v.regimes)
        )
        variants.append(VariantDetector(v.variant, v.window, v.threshold, v.threshold_fit, regs))
    return replace(ph, variants=tuple(variants)), rows.select(cal_mask), moves
