"""Retuning a bundle on newer data (or the simulator): the same formula
structures, constants re-fitted (unless kept), thresholds recalibrated for
the budget through the same path as training. Each method retunes its own
part (its trainer module's ``retune``, by the registry
``jetfdi.training.DETECTION_TRAINERS``/``ISOLATION_TRAINERS``); this module
runs them over the bundle and records what was done.

* ``keep_constants``: no constant changes; every healthy row of the new data
  (or every simulated flight) calibrates. The way to tighten a threshold's
  confidence once more healthy flights are at hand.
* otherwise: per regime and variant, the constants are re-fitted from their
  current values on ``n_train`` rows spread over the regime's new healthy
  rows, and the remaining rows calibrate.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from jetfdi.bundle import Bundle, Calibration, DetectionPart, RetuneRecord
from jetfdi.snapshots import SnapshotTable
from jetfdi.train_config import ConstantMove, RetuneConfig, TrainingError
from jetfdi.training import DETECTION_TRAINERS, ISOLATION_TRAINERS


@dataclass(frozen=True)
class RetuneResult:
    bundle: Bundle
    moves: list[ConstantMove]
    notes: list[str]


def retune(
    b: Bundle,
    table: SnapshotTable | None,
    cfg: RetuneConfig,
    data_digests: Sequence[dict[str, Any]] = (),
) -> RetuneResult:
    budget = cfg.budget or b.calibration.budget
    n_train = cfg.n_train if cfg.n_train is not None else (b.training.n_train or 20)
    cfg.validate(n_train)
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
        rows = healthy.of_phase(ph.phase) if healthy is not None else None
        new, moved, said = DETECTION_TRAINERS[ph.method].retune(
            ph, rows, cfg, budget, n_train, b.isolation_of(ph.phase)
        )
        phases.append(new)
        moves.extend(moved)
        notes.extend(said)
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
        det_new = next(p for p in phases if p.phase == pi.phase)
        new_iso, warn = ISOLATION_TRAINERS[pi.method].retune(pi, det_new, cfg)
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
