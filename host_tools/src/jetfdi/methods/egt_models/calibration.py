"""A phase's ``egt_models`` detector calibrated for the stated false-alarm
budget from healthy residual sequences: the one way its scales and
thresholds are made (train, retune and the simulator path all come here;
the arithmetic of a threshold is ``jetfdi.calibration``'s)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import calibration
from jetfdi.bundle import PhaseDetection, RegimeModel, VariantDetector
from jetfdi.calibration import Budget, CalibrationError
from jetfdi.train_config import TrainingError

Array = npt.NDArray[np.float64]


def calibrated_phase(
    phase: PhaseDetection,
    sets: dict[str, list[tuple[Array, npt.NDArray[np.intp]]]],
    window: int,
    budget: Budget,
    figures: dict[tuple[str, str], dict[str, Any]] | None = None,
    egt_span: dict[str, float] | None = None,
) -> PhaseDetection:
    """``phase`` with every scale and threshold calibrated from healthy
    residual sequences per variant (the one way thresholds are made: train,
    retune and the simulator path all come here)."""
    per_flight = budget.per_flight(len(phase.variants))
    variants = []
    for v in phase.variants:
        names = [rm.regime.name for rm in v.regimes]
        try:
            vc = calibration.calibrate_variant(
                sets[v.variant], len(v.regimes), window, per_flight, budget, names
            )
        except CalibrationError as exc:
            raise TrainingError(f"{phase.phase}/{v.variant}: {exc}") from None
        regs = []
        for rm, fit in zip(v.regimes, vc.scales, strict=True):
            span = (egt_span or {}).get(rm.regime.name)
            if not (math.isfinite(fit.value) and fit.value > 0):
                raise TrainingError(
                    f"{phase.phase}/{rm.regime.name}/{v.variant}: threshold {fit.value!r}"
                )
            if span is not None and fit.value * vc.window.value > span:
                raise TrainingError(
                    f"{phase.phase}/{rm.regime.name}/{v.variant}: threshold "
                    f"{fit.value * vc.window.value:.4g} K exceeds the whole healthy EGT spread "
                    f"({span:.4g} K, twice its central 95 %): the model does not fit these data; "
                    "nothing written"
                )
            fig = dict(rm.figures)
            if figures is not None:
                fig.update(figures.get((v.variant, rm.regime.name), {}))
            regs.append(RegimeModel(rm.regime, rm.model, fit.value, fit, fig))
        variants.append(VariantDetector(v.variant, window, vc.window.value, vc.window, tuple(regs)))
    return PhaseDetection(phase.phase, phase.envelope, phase.rule, tuple(variants))


def confidence_notes(phase: PhaseDetection, budget: Budget) -> list[str]:
    """One line per variant whose thresholds rest on few rows: what the data
    support (the upper confidence bound of the false-alarm rate)."""
    out = []
    for v in phase.variants:
        fits = [rm.scale_fit for rm in v.regimes] + ([v.threshold_fit] if v.window > 1 else [])
        upper = max(f.upper_per_flight for f in fits)
        methods = sorted({f.method for f in fits})
        rows = min(f.samples for f in fits)
        up_seq = budget.per_sequence_of(upper)
        share = budget.per_sequence / len(phase.variants)
        if budget.rule == "thesis-max":
            exp = budget.per_sequence_of(max(f.expected_per_flight for f in fits))
            out.append(
                f"{phase.phase}/{v.variant}: thresholds are the largest of as few as {rows} "
                f"healthy statistics (thesis-max): a healthy {budget.sequence_flights}-flight "
                f"sequence exceeds them with probability about {exp:.1%}"
            )
        elif up_seq > 2 * share:
            out.append(
                f"{phase.phase}/{v.variant}: thresholds from as few as {rows} healthy rows "
                f"({', '.join(methods)}): expected false alarms {share:.2%} of healthy "
                f"{budget.sequence_flights}-flight sequences, {up_seq:.1%} at "
                f"{calibration.CONFIDENCE:.0%} confidence if new flights are like these rows; "
                "flights beyond the rows' span can exceed it far more often (measured on the "
                "simulator: host_tools/README.md, small data); more healthy rows "
                "(jetfdi retune --keep-constants) tighten this"
            )
    return out
