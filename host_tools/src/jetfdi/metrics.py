"""Classification of sequences and the detection metrics (thesis 3.2.1.4).

A sequence is judged from its per-row alarms (``detector.Run``): a faulty
sequence is a true positive if an alarm is raised at or after its onset
(latency = that row - onset, in flights), a false negative otherwise; a
healthy sequence is a false positive if it alarms anywhere. Alarms before
the onset of a faulty sequence are counted as ``early_alarms``.

Metrics: accuracy (tp+tn)/all, precision tp/(tp+fp), negative predictive
value tn/(tn+fn), TPR, FPR, TNR, FNR. The thesis's eq. 3.2.4 calls
tn/(tn+fn) "precision": that is the negative predictive value; both are
reported under their standard names. A figure that cannot be computed (no
sequences of a kind) is ``None`` and prints as "n/a", never as NaN.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.bundle import VariantDetector
from jetfdi.detector import COMBINED


@dataclass(frozen=True)
class Verdict:
    alarm: bool  # faulty: at/after the onset; healthy: anywhere
    latency: int | None
    early: bool
    judged: bool = True  # False: the detector decided nothing (no full window) where it counts


def judge(
    alarms: npt.NDArray[np.bool_],
    onset: int | None,
    ready: npt.NDArray[np.bool_] | None = None,
) -> Verdict:
    """``ready``: rows where the detector decided (a full window of judged
    snapshots); a sequence with none where it counts is not judged, and is
    neither a true negative nor a miss."""
    idx = np.flatnonzero(alarms)
    start = 0 if onset is None else onset
    judged = True if ready is None else bool(np.asarray(ready)[start:].any())
    if onset is None:
        return Verdict(bool(idx.size), None, False, judged)
    after = idx[idx >= onset]
    early = bool((idx < onset).any())
    if after.size:
        return Verdict(True, int(after[0] - onset), early, True)
    return Verdict(False, None, early, judged)


def run_verdicts(run: Any, onset: int | None) -> dict[str, Verdict]:
    """Each variant's verdict on a detector.Run and the phase rule's
    (``combined``, when there is more than one variant)."""
    ready = np.isfinite(run.statistic)
    out = {v: judge(run.variant_alarm[j], onset, ready[j]) for j, v in enumerate(run.variants)}
    if len(run.variants) > 1:
        out[COMBINED] = judge(run.alarm, onset, np.asarray(ready.any(axis=0)))
    return out


@dataclass
class Outcome:
    """Classification of a set of sequences by one detector."""

    tp: int = 0
    fn: int = 0
    fp: int = 0
    tn: int = 0
    early_alarms: int = 0
    unjudged: int = 0  # sequences the detector decided nothing on: in no cell
    latencies: list[int] = field(default_factory=list)

    def count(self, faulty: bool, v: Verdict) -> None:
        if not v.judged:
            self.unjudged += 1
            return
        if not faulty:
            self.fp += int(v.alarm)
            self.tn += int(not v.alarm)
        elif v.alarm:
            self.tp += 1
            self.latencies.append(int(v.latency or 0))
        else:
            self.fn += 1
        self.early_alarms += int(v.early)

    def accuracy(self) -> float | None:
        return ratio(self.tp + self.tn, self.tp + self.tn + self.fp + self.fn)

    def metrics(self) -> dict[str, Any]:
        tp, fn, fp, tn = self.tp, self.fn, self.fp, self.tn
        lat = self.latencies
        return {
            "confusion": {"tp": tp, "fn": fn, "fp": fp, "tn": tn},
            "accuracy": self.accuracy(),
            "precision": ratio(tp, tp + fp),
            "npv": ratio(tn, tn + fn),
            "tpr": ratio(tp, tp + fn),
            "fpr": ratio(fp, fp + tn),
            "tnr": ratio(tn, tn + fp),
            "fnr": ratio(fn, tp + fn),
            "early_alarms": self.early_alarms,
            "unjudged": self.unjudged,
            "latency_mean": float(np.mean(lat)) if lat else None,
            "latency_median": float(np.median(lat)) if lat else None,
            "latency_p90": float(np.percentile(lat, 90)) if lat else None,
            "latency_max": int(max(lat)) if lat else None,
        }


def delays(by_case: dict[tuple[str, float], list[int | None]]) -> dict[str, Any]:
    """Detection delay per fault and severity: of each case's faulty
    sequences (a latency in snapshots from onset to the first alarm, None
    when none came), how many were detected and the median and 90th
    percentile of the delay of those detected. Keys "FAULT" then "SEVERITY"."""
    out: dict[str, Any] = {}
    for (fault, sev), lats in sorted(by_case.items()):
        got = [int(v) for v in lats if v is not None]
        out.setdefault(fault, {})[f"{sev:g}"] = {
            "sequences": len(lats),
            "detected": len(got),
            "delay_median": float(np.median(got)) if got else None,
            "delay_p90": float(np.percentile(got, 90)) if got else None,
        }
    return out


def ratio(a: int, b: int) -> float | None:
    return a / b if b else None


@dataclass(frozen=True)
class RegimeRate:
    """A regime's healthy false-alarm figures: the threshold that ships, how
    many decisions were made there and how many alarmed, the rate measured
    (with its one-sided 95 % upper bound) beside the rate the bundle expects."""

    threshold_K: float
    statistics: int
    exceedances: int
    expected_per_flight: float
    measured_per_flight: float | None
    upper95_per_flight: float | None

    @classmethod
    def of(
        cls, threshold_K: float, statistics: int, exceedances: int, expected: float
    ) -> RegimeRate:
        from jetfdi.calibration import rate_upper

        return cls(
            threshold_K,
            statistics,
            exceedances,
            expected,
            exceedances / statistics if statistics else None,
            rate_upper(exceedances, statistics) if statistics else None,
        )

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class RegimeCounter:
    """Counts decisions and alarms per variant and regime over sequences
    (a decision belongs to the regime of the snapshot that completed it)."""

    variants: int
    regimes: int
    statistics: npt.NDArray[np.int64] = field(init=False)
    exceedances: npt.NDArray[np.int64] = field(init=False)

    def __post_init__(self) -> None:
        self.statistics = np.zeros((self.variants, self.regimes), dtype=np.int64)
        self.exceedances = np.zeros((self.variants, self.regimes), dtype=np.int64)

    def add(self, run: Any, rows: npt.NDArray[np.bool_] | None = None) -> None:
        """``run``: a detector.Run; ``rows``: the rows that count (default all)."""
        for j in range(self.variants):
            ready = np.isfinite(run.statistic[j])
            if rows is not None:
                ready &= rows
            for k in range(self.regimes):
                at = ready & (run.regime == k)
                self.statistics[j, k] += int(at.sum())
                self.exceedances[j, k] += int((run.variant_alarm[j] & at).sum())


def expected_rate(v: VariantDetector, k: int) -> float:
    """The per-flight rate the bundle expects of regime k's decisions: its
    scale fit's, or the window threshold's when the window is longer."""
    rm = v.regimes[k]
    if v.window > 1:
        return max(rm.scale_fit.expected_per_flight, v.threshold_fit.expected_per_flight)
    return rm.scale_fit.expected_per_flight
