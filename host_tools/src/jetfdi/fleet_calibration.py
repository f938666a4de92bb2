"""A tracked monitor's thresholds calibrated on a fleet's own flights (issue
29, item 5: retuning a fleet on Dask), ``jetfdi retune --fleet``.

``retune --tracker --calibration simulator`` calibrates on resampled
sequences of one new engine's simulated flights, the tracker run over them;
a fleet's flight records hold what those lack: engines that differ from
each other across the envelope, deterioration, washes. Here every partition
of the fleet (``jetfdi.fleet_scale``'s sources: files of whole engines, or
a simulated fleet) is judged on a Dask worker by the bundle's tracked
detectors with no threshold (nothing alarms, so every snapshot moves the
baseline, as the simulator's calibration has it), with every sensor and
with each watched sensor declared failed (``Tracker.out_thresholds``); only
each engine's largest statistic per healthy sequence of the budget's
``sequence_flights`` judged flights comes back. A flight is healthy before
the fault the rows say began (``onset_flight``; -1, as a fleet's own records
of healthy engines say: every flight). The thresholds are then the budget's order statistic of those
maxima (``calibration.sequence_threshold``: every other engine's sequences
place it, the rest measure the rate it keeps), one figure per phase and
case whatever the workers. Whitening, references and isolation stay the
bundle's.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from jetfdi import bundle, calibration
from jetfdi.bundle import Bundle, Calibration, RetuneRecord
from jetfdi.calibration import Budget, CalibrationError
from jetfdi.methods.residual_vector import matched
from jetfdi.methods.residual_vector.part import ResidualVectorDetection
from jetfdi.parallel import run_all
from jetfdi.train_config import TrainingError

ALL = ""  # the case of every sensor (else the sensor declared failed)
MATCHED = "matched"  # the matched test's case (every sensor: it is off with one failed)


def _tracked(b: Bundle) -> list[ResidualVectorDetection]:
    out = [p for p in b.phases if isinstance(p, ResidualVectorDetection) and p.tracker]
    if len(out) != len(b.phases):
        raise TrainingError(
            "--fleet: every phase must be a tracked residual_vector detector "
            "(jetfdi retune --tracker first)"
        )
    return out


def _cases(ph: ResidualVectorDetection) -> list[str]:
    """Every sensor, then each that can be declared failed."""
    return [ALL, *(ph.sensors if ph.tracker and ph.tracker.out_thresholds else ())]


def _silenced(b: Bundle) -> Bundle:
    """The bundle with no threshold: the statistics as they are, nothing alarming."""
    phases = []
    for p in _tracked(b):
        assert p.tracker is not None
        outs = tuple(math.inf for _ in p.tracker.out_thresholds)
        m = p.tracker.matched
        silent = replace(m, threshold=math.inf) if m is not None else None
        phases.append(replace(p, threshold=math.inf, tracker=replace(
            p.tracker, out_thresholds=outs, matched=silent)))  # fmt: skip
    return replace(b, phases=tuple(phases))


def sequence_maxima(
    statistic: np.ndarray[Any, Any], healthy: np.ndarray[Any, Any], flights: int
) -> list[float]:
    """Per engine (a row of ``statistic``, engines x flights) its healthy
    judged statistics in flight order cut into consecutive sequences of
    ``flights``, the largest of each full one; engine after engine."""
    out: list[float] = []
    for s, h in zip(statistic, healthy, strict=True):
        v = s[h & np.isfinite(s)]
        n = len(v) // flights
        if n:
            out.extend(float(x) for x in v[: n * flights].reshape(n, flights).max(axis=1))
    return out


def maxima_of_source(bundle_text: str, src: Any, flights: int) -> dict[str, dict[str, Any]]:
    """One partition on a worker: per phase and case its sequences' maxima
    and the healthy judged rows they come from."""
    from jetfdi.fleet_evaluation import engine_truth, judge
    from jetfdi.fleet_scale import rows_of

    b = _silenced(bundle.loads(bundle_text, "bundle"))
    rows = rows_of(src)
    engines = [int(e) for e in np.unique(np.asarray(rows["engine"]).astype(np.int64))]
    T = int(np.max(rows["flight"])) + 1
    out: dict[str, dict[str, Any]] = {}
    for p in _tracked(b):
        alone = replace(b, phases=(p,))  # a sensor the other phase may not watch
        onset_at = engine_truth(rows, p.phase, engines, T)["onset"]  # -1: no fault
        for case in _cases(p):
            v = judge(alone, rows, engines, T, case or None).get(p.phase)
            if v is None:  # the partition flies no snapshot of the phase
                continue
            fl = np.arange(T)[None, :]
            healthy = v.judged & ((onset_at[:, None] < 0) | (fl < onset_at[:, None]))
            key = f"{p.phase}/{case}"
            out[key] = {
                "maxima": sequence_maxima(v.statistic, healthy, flights),
                "rows": int(healthy.sum()),
            }
            if not case and v.matched is not None:  # the matched test (every sensor only)
                out[f"{p.phase}/{MATCHED}"] = {
                    "maxima": sequence_maxima(v.matched, healthy, flights),
                    "rows": int(healthy.sum()),
                }
    return out


def calibrate(
    b: Bundle,
    sources: Sequence[Any],
    budget: Budget,
    scheduler: str | None = None,
    workers: int | None = None,
) -> tuple[Bundle, list[str]]:
    """The bundle with each tracked phase's threshold (and each sensor's
    out threshold) placed on the fleet's healthy sequences for ``budget``;
    and a line per phase saying what placed it."""
    if budget.rule != "rate":
        raise TrainingError("--fleet: thresholds for a rate (--threshold-rule rate)")
    phases = _tracked(b)
    text = bundle.dumps(b)
    parts = run_all(maxima_of_source, [(text, s, budget.sequence_flights) for s in sources],
                    scheduler, workers, "fleet calibration")  # fmt: skip
    merged: dict[str, dict[str, Any]] = {}
    for part in parts:
        for key, got in part.items():
            m = merged.setdefault(key, {"maxima": [], "rows": 0})
            m["maxima"].extend(got["maxima"])
            m["rows"] += got["rows"]
    new, notes, rows = [], [], 0
    for p in phases:
        assert p.tracker is not None
        fits = {}
        has_m = p.tracker.matched is not None
        for case in [*_cases(p), *([MATCHED] if has_m else [])]:
            m = merged.get(f"{p.phase}/{case}", {"maxima": [], "rows": 0})
            a = np.asarray(m["maxima"])
            what = p.phase + {ALL: "", MATCHED: "'s matched test"}.get(
                case, f" with {case} declared failed")  # fmt: skip
            # with the matched test the budget is shared as retune --tracker shares it
            share = {ALL: 1.0 - matched.SHARE, MATCHED: matched.SHARE}.get(case, 1.0)
            mine = matched.budget_share(budget, share) if has_m else budget
            try:
                fits[case] = calibration.sequence_threshold(a[0::2], a[1::2], mine, m["rows"])
            except CalibrationError:
                raise TrainingError(
                    f"--fleet: {what}: {len(a)} healthy sequences of {budget.sequence_flights} "
                    f"judged flights cannot place a {budget.per_sequence:g} threshold (more "
                    "engines or flights, or a larger --false-alarm-rate)"
                ) from None
            print(f"[fleet calibration] {what}: threshold {fits[case].value:.4g} from "
                  f"{len(a)} sequences", file=sys.stderr)  # fmt: skip
        rows += int(merged.get(f"{p.phase}/{ALL}", {"rows": 0})["rows"])
        f = fits[ALL]
        outs = tuple(fits[c].value for c in _cases(p)[1:])
        mt = p.tracker.matched
        if mt is not None:
            mf = fits[MATCHED]
            mt = replace(mt, threshold=mf.value, threshold_fit=mf)
            notes.append(
                f"{p.phase}/residual_vector: matched test's threshold {mf.value:.4g} placed on "
                f"the same sequences at {matched.SHARE:.0%} of the budget; the other half alarm "
                f"at {mf.expected_per_flight:.2e} a flight (budget {mf.target_per_flight:.2e})"
            )
        tracker = replace(p.tracker, out_thresholds=outs, matched=mt)
        new.append(replace(p, threshold=f.value, threshold_fit=f, tracker=tracker))
        notes.append(
            f"{p.phase}/residual_vector: threshold {f.value:.4g} placed on the fleet's "
            f"{f.samples} healthy judged snapshots; the other half of its sequences alarm at "
            f"{f.expected_per_flight:.2e} a flight (95 % bound {f.upper_per_flight:.2e}; "
            f"budget {f.target_per_flight:.2e})"
        )
    cal = Calibration(budget, "fleet", "unknown", None)
    out = replace(b, calibration=cal, phases=tuple(new),
                  training=b.training.with_retune(RetuneRecord(True, "fleet", rows)))  # fmt: skip
    return out, notes
