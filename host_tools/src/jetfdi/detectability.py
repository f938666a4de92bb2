"""The least component fault a tracked monitor finds, against the oracle's,
with every sensor and with each one declared failed (issue 29).

*Ours* is measured through what ships: ``fleet_evaluation.judge_phase`` (the
specification's steps, vectorised over engines) on libengine's healthy fleet
(engine-to-engine scatter, deterioration, the default sensor noise), each
engine's readings from ``ONSET`` on moved by the simulator's own response to
the fault (the faulty over the healthy noise-free readings at the row's
operating point); a fault is found when the phase alarms within
``DETECT_WITHIN`` flights of its onset. Per fault the severity found in
``TPR_TARGET`` of the engines is bisected in log steps (every fault at once,
each on its own copy of the fleet).

*The oracle* (``fleet_evaluation.oracle_severities``) is told the fault's
direction and onset and watches the same sensors (with one declared failed:
the others), at the same noise: the matched test of the window's mean. A
fault beyond ``MAX_PCT`` for either is reported as beyond (None).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.bundle import Bundle
from jetfdi.detector import PhaseDetector
from jetfdi.fleet_evaluation import COMPONENT_FAULTS, DETECT_WITHIN, TPR_TARGET, judge_phase
from jetfdi.methods.residual_vector.part import ResidualVectorDetection
from jetfdi.methods.residual_vector.spec import ResidualVectorSpec
from jetfdi.snapshots import SENSOR_COLUMNS

Array = npt.NDArray[np.float64]
ONSET_AFTER_LEARNING = 20  # flights judged before the fault (the ring full, the scan warm)
MIN_PCT, MAX_PCT = 0.05, 10.0  # the severities bisected between (%)
STEPS = 9  # log-bisection steps: about 2 % of the severity
CONDITIONS = ("H_m", "Mach", "Tamb_K", "Wf_kgps")


def _healthy_fleet(
    engine: str, phase: str, engines: int, flights: int, seed: int
) -> dict[str, Any]:
    """One phase's rows of a healthy fleet (no fault, no sensor fault)."""
    from jetfdi.engine import Engine

    rows = Engine(engine).fleet(0, engines, flights, seed, True, fault_share=0.0)
    m = np.asarray(rows["phase"]).astype(str) == phase
    return {c: np.asarray(v)[m] for c, v in rows.items()}


def _responses(
    engine: str, rows: Mapping[str, Any], at: npt.NDArray[np.bool_], fault: str, pct: float
) -> Array:
    """Per row in ``at`` each sensor's faulty over healthy noise-free reading."""
    from jetfdi.engine import Engine

    eng = Engine(engine)
    cond = np.column_stack([np.asarray(rows[c], dtype=np.float64)[at] for c in CONDITIONS])
    base, s0 = eng.solve_many(cond)
    moved, s1 = eng.solve_many(cond, {fault: pct})
    ratio: Array = np.where(((s0 == 0) & (s1 == 0))[:, None], moved / base, np.nan)
    return ratio


def _faulty(
    healthy: Mapping[str, Any], engine: str, onset: int, severities: Mapping[str, float]
) -> dict[str, Array]:
    """The healthy fleet once per fault (engines renumbered after each
    other), each copy's readings moved by its fault at its severity from
    ``onset`` on."""
    E = int(np.max(healthy["engine"])) + 1
    at = np.asarray(healthy["flight"]) >= onset
    cols: dict[str, list[Any]] = {c: [] for c in healthy}
    for k, (f, pct) in enumerate(severities.items()):
        ratio = _responses(engine, healthy, at, f, pct)
        for c, v in healthy.items():
            a = np.array(v, copy=True)
            if c == "engine":
                a = a + k * E
            elif c in SENSOR_COLUMNS:
                a[at] = a[at] * ratio[:, SENSOR_COLUMNS.index(c)]
            cols[c].append(a)
    return {c: np.concatenate(v) for c, v in cols.items()}


def found_share(
    d: PhaseDetector, healthy: Mapping[str, Any], engine: str, onset: int, flights: int,
    severities: Mapping[str, float], fpr: float, oracle: bool = False,
) -> dict[str, float]:  # fmt: skip
    """Per fault the share of the fleet's engines found within DETECT_WITHIN
    flights of ``onset`` (the fault at its severity from then): by the
    monitor (its phase alarms), or (``oracle``) by the oracle told the
    fault's direction and onset at false positive rate ``fpr``: its matched
    test over those flights is normal with unit variance and mean the
    length of the whitened shift the fault makes there (the sensors left,
    when one is declared failed), found with probability Phi(mean - z(1 - fpr))."""
    from jetfdi.calibration import _norm_quantile

    E = int(np.max(healthy["engine"])) + 1
    F = len(severities)
    rows = _faulty(healthy, engine, onset, severities)
    if not oracle:
        v = judge_phase(d, rows, range(E * F), flights)
        share = v.alarm[:, onset : onset + DETECT_WITHIN].any(axis=1).reshape(F, E).mean(axis=1)
    else:  # the whitened shift (e faulty - e healthy) over the window's rows
        det = d.detection
        assert isinstance(det, ResidualVectorSpec)
        base = {c: np.tile(np.asarray(a), F) if np.asarray(a).dtype.kind == "f" else a
                for c, a in healthy.items()}  # fmt: skip
        win = (np.asarray(rows["flight"]) >= onset) & (np.asarray(rows["flight"]) < flights)
        fcols = {c: np.asarray(a)[win] for c, a in rows.items() if np.asarray(a).dtype.kind == "f"}
        hcols = {c: np.asarray(a)[win] for c, a in base.items() if np.asarray(a).dtype.kind == "f"}
        status, regime = d.located(fcols)
        ok = status == 0
        k = np.where(ok, regime, -1)
        du = det.residuals(fcols, k)[1] - det.residuals(hcols, k)[1]  # (sensors, rows), projected
        energy = np.where(ok, np.sum(np.nan_to_num(du) ** 2, axis=0), 0.0)
        eng = np.asarray(rows["engine"])[win].astype(np.int64)
        mean = np.sqrt(np.bincount(eng, weights=energy, minlength=E * F)).reshape(F, E)
        z = _norm_quantile(1.0 - fpr)
        share = (0.5 * (1.0 + np.vectorize(math.erf)((mean - z) / math.sqrt(2.0)))).mean(axis=1)
    return {f: float(share[i]) for i, f in enumerate(severities)}


def least_found(
    d: PhaseDetector, healthy: Mapping[str, Any], engine: str, onset: int, flights: int,
    faults: Sequence[str], fpr: float,
) -> tuple[dict[str, float | None], dict[str, float | None]]:  # fmt: skip
    """Per fault the least severity (%) found in TPR_TARGET of the engines,
    by the monitor and by the oracle (log bisection between MIN_PCT and
    MAX_PCT, every fault at once); None beyond MAX_PCT."""
    found: list[dict[str, float | None]] = []
    for who in range(2):  # 0: ours, 1: the oracle's
        lo = {f: math.log(MIN_PCT) for f in faults}
        hi = {f: math.log(MAX_PCT) for f in faults}
        top = found_share(d, healthy, engine, onset, flights, dict.fromkeys(faults, MAX_PCT),
                          fpr, oracle=who == 1)  # fmt: skip
        live = [f for f in faults if top[f] >= TPR_TARGET]
        for _ in range(STEPS):
            if not live:
                break
            mid = {f: 0.5 * (lo[f] + hi[f]) for f in live}
            share = found_share(d, healthy, engine, onset, flights,
                                {f: math.exp(m) for f, m in mid.items()}, fpr,
                                oracle=who == 1)  # fmt: skip
            for f in live:
                if share[f] >= TPR_TARGET:
                    hi[f] = mid[f]
                else:
                    lo[f] = mid[f]
        found.append({f: (math.exp(hi[f]) if f in live else None) for f in faults})
    return found[0], found[1]


def study(
    b: Bundle, phase: str, engine: str, engines: int = 200, seed: int = 29,
    failed: Sequence[str | None] | None = None, faults: Sequence[str] = COMPONENT_FAULTS,
) -> dict[str, Any]:  # fmt: skip
    """One tracked phase: per case (every sensor, then each watched sensor
    declared failed, or the ``failed`` given; None is every sensor) and
    fault our least severity found, the oracle's, and their ratio; the worst
    ratio over every case and fault both find below MAX_PCT."""
    ph = b.phase(phase)
    fpr = b.calibration.budget.per_flight(1)  # what the monitor's threshold is calibrated to
    if not isinstance(ph, ResidualVectorDetection) or ph.tracker is None:
        raise ValueError(f"{phase}: no tracked phase in the bundle (jetfdi retune --tracker)")
    onset = ph.tracker.learn + ONSET_AFTER_LEARNING
    flights = onset + DETECT_WITHIN
    healthy = _healthy_fleet(engine, phase, engines, flights, seed)
    full = PhaseDetector(ph)
    cases = list(failed) if failed is not None else [None, *ph.sensors]
    out: dict[str, Any] = {"phase": phase, "engine": engine, "engines": engines,
                           "onset": onset, "false_positive_rate": fpr, "cases": {}}  # fmt: skip
    worst = 0.0
    for case in cases:
        name = case or "none"
        print(f"[detectability {phase}] sensor declared failed: {name}", file=sys.stderr)
        d = full if case is None else full.sensor_out(case)
        ours, oracle = least_found(d, healthy, engine, onset, flights, faults, fpr)
        rows = {}
        for f in faults:
            o, w = oracle[f], ours[f]
            ratio = w / o if (w is not None and o is not None) else None
            if ratio is not None:
                worst = max(worst, ratio)
            rows[f] = {"ours_pct": w, "oracle_pct": o, "ratio": ratio}
        out["cases"][name] = rows
    out["worst_ratio"] = worst
    return out


def text(r: Mapping[str, Any]) -> str:
    """The study as a table: a row per case, a column per fault, ours / the
    oracle's least severity found (%) and the ratio."""
    faults = list(next(iter(r["cases"].values())))
    lines = [
        f"{r['phase']}: least {TPR_TARGET:.0%}-found component fault within {DETECT_WITHIN} "
        f"flights, ours / oracle (%), {r['engines']} engines of libengine's {r['engine']} fleet",
        f"{'sensor failed':<14}" + "".join(f"{f:>16}" for f in faults),
    ]
    for case, rows in r["cases"].items():
        cells = []
        for f in faults:
            c = rows[f]
            if c["ours_pct"] is None or c["oracle_pct"] is None:
                w = "-" if c["ours_pct"] is None else f"{c['ours_pct']:.2f}"
                o = "-" if c["oracle_pct"] is None else f"{c['oracle_pct']:.2f}"
                cells.append(f"{w}/{o}".rjust(16))
            else:
                cells.append(
                    f"{c['ours_pct']:.2f}/{c['oracle_pct']:.2f} {c['ratio']:.2f}x".rjust(16)
                )
        lines.append(f"{case:<14}" + "".join(cells))
    lines.append(f"worst ratio ours / oracle: {r['worst_ratio']:.2f}x (target: at most 1.5x)")
    return "\n".join(lines)
