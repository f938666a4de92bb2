"""The isolation baselines (``jetfdi.baselines``: an MLP, a random forest,
WLS gas path analysis) on a fleet, beside the tracked monitor (issue 29).

Every engine with a component fault that the monitor detected after its
onset is one case: its isolation window, the ``window`` snapshots of the
phase from its first alarm after the onset (as the monitor collects them),
goes to each baseline, fitted on the bundle's own isolation training sets
(the simulator's new engine, every fault at 3 %); the monitor's answer is
its first settled isolation after the onset (a group holding the truth is
right, as ``fleet_evaluation`` counts it). The baselines see the readings
as they are: each engine's scatter and deterioration included, as a
method without the engine's own baseline would onboard.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from jetfdi.bundle import Bundle
from jetfdi.fleet_evaluation import COMPONENT_FAULTS, NONE, judge
from jetfdi.isolation_evaluation import training_sets_of

OUR = "monitor"  # the tracked bundle's own isolation, in the figures


def compare(b: Bundle, rows: Mapping[str, Any], flights: int) -> dict[str, Any]:
    """Per phase the correct classification rate of the monitor and of each
    baseline over the same detected component faults, and the cases."""
    from jetfdi.baselines import baselines

    engines = [int(e) for e in np.unique(np.asarray(rows["engine"]).astype(np.int64))]
    verdicts = judge(b, rows, engines, flights)
    out: dict[str, Any] = {}
    for phase, v in verdicts.items():
        iso = b.isolation_of(phase)
        sets = training_sets_of(b, phase)
        if iso is None or sets is None:
            out[phase] = {"error": "no simulator-trained isolation to fit the baselines on"}
            continue
        models = []
        for m in baselines(seed=0):
            m.fit(sets.healthy, sets.faulty)
            models.append(m)
        window = int(getattr(iso, "window", 15))
        m = np.asarray(rows["phase"]).astype(str) == phase
        sub = {c: np.asarray(a)[m] for c, a in rows.items()}
        eng, fl = sub["engine"].astype(np.int64), sub["flight"].astype(np.int64)
        right = {OUR: 0, **{mm.name: 0 for mm in models}}
        cases = 0
        for i, e in enumerate(engines):
            mine = eng == e
            truth = {str(f) for f in sub["fault"][mine] if str(f) != NONE}
            kinds = {str(k) for k in sub["fault_kind"][mine]}
            if len(truth) != 1 or "component" not in kinds:
                continue
            fault = truth.pop()
            if fault not in COMPONENT_FAULTS:
                continue
            onset = int(sub["onset_flight"][mine][0])
            hit = np.flatnonzero(v.alarm[i, onset:])
            if len(hit) == 0 or onset + int(hit[0]) + window > flights:
                continue  # not detected, or too late for a window
            start = onset + int(hit[0])
            at = mine & (fl >= start) & (fl < start + window)
            win = {c: np.asarray(a, dtype=np.float64)[at] for c, a in sub.items()
                   if np.asarray(a).dtype.kind == "f"}  # fmt: skip
            cases += 1
            said = next((f for t, f in enumerate(v.named[i]) if f and t >= onset), NONE)
            right[OUR] += int(said == fault or fault in said.split("|"))
            for mm in models:
                right[mm.name] += int(mm.classify(win) == fault)
        rates = {k: (n / cases if cases else None) for k, n in right.items()}
        out[phase] = {"cases": cases, "correct_classification_rate": rates}
    return out


def text(r: Mapping[str, Any]) -> str:
    lines = []
    for phase, m in r.items():
        if "error" in m:
            lines.append(f"{phase}: {m['error']}")
            continue
        rates = ", ".join(
            f"{k} {'n/a' if v is None else f'{v:.1%}'}"
            for k, v in m["correct_classification_rate"].items()
        )
        lines.append(f"{phase}: {m['cases']} detected component faults; right: {rates}")
    return "\n".join(lines)
