"""The bundle on the user's snapshot files (``jetfdi evaluate --data``),
through the detector specification with the bundle's own values.

Each file is one sequence in row order, per phase. A file without faulty
rows is a healthy sequence; one with faulty rows has its onset at the first
faulty row. Rows the detector does not judge (non-finite, out of envelope)
are counted by status and change nothing, as onboard.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from jetfdi import calibration
from jetfdi.bundle import Bundle
from jetfdi.detector import PhaseDetector, Status, status_counts
from jetfdi.metrics import Outcome, judge
from jetfdi.snapshots import SnapshotTable
from jetfdi.studies import COMBINED


def evaluate_files(bundle: Bundle, tables: Sequence[tuple[str, SnapshotTable]]) -> dict[str, Any]:
    out: dict[str, Any] = {"sequences": len(tables), "phases": {}}
    budget = bundle.calibration.budget
    for phase in bundle.phases:
        det = PhaseDetector(phase)
        names = [*det.variants, *([COMBINED] if len(det.variants) > 1 else [])]
        outcomes = {n: Outcome() for n in names}
        healthy_r: list[list[np.ndarray[Any, Any]]] = [[] for _ in det.variants]
        exceed = np.zeros((len(det.variants), len(det.boxes)), dtype=np.int64)
        stats = np.zeros_like(exceed)
        files = []
        statuses = np.zeros(0, dtype=np.int8)
        for name, t in tables:
            t = t.of_phase(phase.phase)
            if len(t) == 0:
                continue
            faulty = t.fault != "none"
            onset = int(np.argmax(faulty)) if faulty.any() else None
            run = det.run(t.columns)
            statuses = np.concatenate([statuses, run.status])
            healthy_rows = np.arange(len(t)) < (onset if onset is not None else len(t))
            ok = run.status == Status.OK
            ready = np.isfinite(run.statistic)
            verdicts = {
                v: judge(run.alarms[j], onset, ready[j]) for j, v in enumerate(det.variants)
            }
            if COMBINED in outcomes:
                verdicts[COMBINED] = judge(run.alarm, onset, np.asarray(ready.any(axis=0)))
            for n, v in verdicts.items():
                outcomes[n].count(onset is not None, v)
            for j in range(len(det.variants)):
                healthy_r[j].append(run.residual_K[j, healthy_rows & ok])
                ready = healthy_rows & np.isfinite(run.statistic[j])
                for k in range(len(det.boxes)):
                    at = ready & (run.regime == k)
                    stats[j, k] += int(at.sum())
                    exceed[j, k] += int((run.alarms[j] & at).sum())
            files.append(
                {
                    "file": name,
                    "rows": len(t),
                    "faulty": onset is not None,
                    "onset_row": onset,
                    "statuses": status_counts(run.status),
                    **{f"{n}_alarm": v.alarm for n, v in verdicts.items()},
                    **{f"{n}_latency": v.latency for n, v in verdicts.items()},
                }
            )
        if not files:
            continue
        dets: dict[str, Any] = {}
        for j, vd in enumerate(phase.variants):
            hr = np.concatenate(healthy_r[j]) if healthy_r[j] else np.zeros(0)
            regimes = {}
            for k, rm in enumerate(vd.regimes):
                w, e = int(stats[j, k]), int(exceed[j, k])
                regimes[rm.regime.name] = {
                    "threshold_K": vd.threshold_K(k),
                    "healthy_statistics": w,
                    "exceedances": e,
                    "measured_per_flight": e / w if w else None,
                    "upper95_per_flight": calibration.rate_upper(e, w) if w else None,
                    "expected_per_flight": rm.scale_fit.expected_per_flight,
                }
            dets[vd.variant] = {
                "window": vd.window,
                **outcomes[vd.variant].metrics(),
                "healthy_rows": int(hr.size),
                "max_abs_residual_K": float(np.max(np.abs(hr))) if hr.size else None,
                "rmse_K": float(np.sqrt(np.mean(hr**2))) if hr.size else None,
                "regimes": regimes,
                "budget_per_sequence": budget.per_sequence / len(phase.variants),
            }
        if COMBINED in outcomes:
            dets[COMBINED] = {
                "combines": list(det.variants),
                **outcomes[COMBINED].metrics(),
                "budget_per_sequence": budget.per_sequence,
            }
        out["phases"][phase.phase] = {
            "detectors": dets,
            "files": files,
            "statuses": status_counts(statuses),
        }
    return out
