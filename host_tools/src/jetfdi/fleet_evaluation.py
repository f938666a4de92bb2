"""A fleet judged engine by engine and flight by flight (issue 29), as
NASA's ProDiMES judges a method (Simon, NASA/TM-2010-215840: per engine and
flight, true and false positive rates, detection latency, the confusion
matrix, the correct classification rate, the Kappa coefficient).

``judge`` runs a bundle's tracked detectors over many engines at once: the
specification's steps (``jetfdi.detector``), vectorised across engines and
in order over flights, so that a fleet of 10,000 engines is minutes, not
hours; ``tests/python/test_fleet.py`` proves it decides as
``PhaseDetector.step`` does, snapshot by snapshot. ``metrics`` turns the
per-flight verdicts into ProDiMES's figures, and the tracked baseline into
each engine's deterioration estimate beside its truth.

The rows are ``engine_sim fleet``'s (libengine/README.md, "Fleet"): one a
phase a flight, with ``engine``, ``flight``, ``wash`` and the truth
(``fault``, ``fault_kind``, ``severity_pct``, ``sensor_sigmas``,
``onset_flight``, ``deter_<fault>_pct``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.bundle import Bundle
from jetfdi.detector import PhaseDetector
from jetfdi.methods.residual_vector import matched
from jetfdi.methods.residual_vector.spec import ResidualVectorSpec, unpack
from jetfdi.methods.signatures.spec import SignaturesSpec
from jetfdi.snapshots import FAULTS
from jetfdi.status import VALUE_LIMIT, Isolation, Status

Array = npt.NDArray[np.float64]
COMPONENT_FAULTS = tuple(f for f in FAULTS if f != "none")
NONE = "none"
DETECT_WITHIN = 5  # flights: the true positive window
DETERIORATION_AT = 1000  # flights: where the deterioration estimate is judged
# The engine-flight as ProDiMES counts it: an alarm of either phase at a flight
# (both snapshots of the flight judged together; ``summarise``'s key beside the phases).
EITHER = "either phase"


@dataclass
class PhaseVerdicts:
    """One phase of a batch of engines (engines x flights): what the
    monitor said at each flight. ``named``: the settled isolation standing
    at that flight ("" none yet), ``judged``: a statistic was computed (past
    learning, status OK)."""

    engines: npt.NDArray[np.int64]
    alarm: npt.NDArray[np.bool_]
    judged: npt.NDArray[np.bool_]
    statistic: Array
    named: npt.NDArray[np.str_]
    base: Array  # (engines, flights, sensors): the baseline after each flight
    start: Array  # (engines, sensors): the first learning's baseline (NaN: none)
    inputs: Array  # (engines, flights, basis inputs): their tracked mean
    severity: Array  # the named fault's (or sensor's) size, NaN none
    walks: list[list[tuple[int, Isolation]]] = field(default_factory=list)
    matched: Array | None = None  # the matched statistic (NaN: not judged); None: no test


def _columns(rows: Mapping[str, Any], idx: npt.NDArray[np.intp]) -> dict[str, Array]:
    return {c: np.asarray(v)[idx] for c, v in rows.items() if np.asarray(v).dtype.kind == "f"}


def judge_phase(
    d: PhaseDetector, rows: Mapping[str, Any], engines: Sequence[int], flights: int
) -> PhaseVerdicts:
    """The phase's tracked detector and isolator over ``engines`` x
    ``flights`` (rows: one per engine and flight of this phase, any order;
    ``engine``, ``flight``, ``wash`` and the snapshot's columns)."""
    det = d.detection
    assert isinstance(det, ResidualVectorSpec) and det.tracker is not None, "a tracked phase"
    iso = d.isolator
    E, T, n = len(engines), flights, det.n
    eng_ix = {int(e): i for i, e in enumerate(engines)}
    ei = np.array([eng_ix[int(e)] for e in np.asarray(rows["engine"])], dtype=np.intp)
    fi = np.asarray(rows["flight"], dtype=np.intp)
    order = np.lexsort((fi, ei))
    cols = _columns(rows, order)
    n_rows = len(order)
    if n_rows != E * T or not (
        np.array_equal(ei[order], np.repeat(np.arange(E), T))
        and np.array_equal(fi[order], np.tile(np.arange(T), E))
    ):
        raise ValueError(f"{d.phase.phase}: the rows are not {E} engines x flights 0..{T - 1}")
    wash = np.asarray(rows.get("wash", np.zeros(n_rows)))[order].reshape(E, T) > 0
    # steps 1-4 on every row at once (the specification's vectorised run)
    status_all, regime_all = d.located(cols)
    status = status_all.reshape(E, T)
    regime = regime_all.reshape(E, T)
    e_rel = det.relative(cols, regime_all).T.reshape(E, T, n)
    Z = det.basis_inputs(cols).reshape(E, T, -1)
    Ls = np.stack([unpack(r.whitening, n) for r in det.phase.regimes])
    W = det.phase.window
    thr = det.thresholds[0]  # (a sensor declared failed: its own)
    j_out = det.out
    learn, gain = det.tracker.learn, det.tracker.gain
    mt = det.matched  # the matched test beside the scan (None: off)
    D = matched.stacked(mt, n) if mt is not None else None
    mw = mt.window if mt is not None else 1
    m_thr = mt.threshold if mt is not None else math.inf
    # the tracked state of every engine
    base = np.zeros((E, n))
    mean_x = np.zeros((E, Z.shape[2]))
    start = np.full((E, n), np.nan)
    learnt = np.zeros(E, dtype=np.int64)
    ring = np.zeros((E, W, n))
    head = np.zeros(E, dtype=np.intp)
    count = np.zeros(E, dtype=np.intp)
    detected = np.zeros(E, dtype=bool)
    out_alarm = np.zeros((E, T), dtype=bool)
    out_judged = np.zeros((E, T), dtype=bool)
    out_stat = np.full((E, T), np.nan)
    out_matched = np.full((E, T), np.nan)
    out_base = np.zeros((E, T, n))
    out_x = np.zeros((E, T, Z.shape[2]))
    named = np.full((E, T), "", dtype=object)
    severity = np.full((E, T), np.nan)
    rows_all = np.arange(E)
    sigs = iso if isinstance(iso, SignaturesSpec) else None
    width = sigs.width if sigs is not None else 0
    sums = np.zeros((E, width))
    collected = np.zeros(E, dtype=np.intp)
    settled = np.full(E, "", dtype=object)
    settled_sev = np.full(E, np.nan)
    rearmed = np.zeros(E, dtype=bool)
    walks: list[list[tuple[int, Isolation]]] = [[] for _ in range(E)]
    for t in range(T):
        w = wash[:, t]
        if w.any():  # fdi_relearn: learn anew, latches and isolation cleared
            learnt[w] = 0
            count[w] = 0
            head[w] = 0
            detected[w] = False
            collected[w] = 0
            sums[w] = 0.0
            settled[w] = ""
            settled_sev[w] = np.nan
            rearmed[w] = False
        ok = status[:, t] == Status.OK
        k = np.where(ok, regime[:, t], 0)
        e = e_rel[:, t]
        if j_out >= 0:  # a failed sensor: e - b is 0 there, u off its whitening column
            e = e.copy()
            e[:, j_out] = base[:, j_out]
        v = e - base
        u = np.einsum("eij,ej->ei", Ls[k], v)
        bad = ok & ~np.all(np.abs(u) <= VALUE_LIMIT, axis=1)
        if j_out >= 0:  # bounded before and after, as the step tests it
            a = Ls[k][:, :, j_out]
            u = u - a * (np.sum(a * u, axis=1) / np.sum(a * a, axis=1))[:, None]
            bad = bad | (ok & ~np.all(np.abs(u) <= VALUE_LIMIT, axis=1))
        ok = ok & ~bad
        learning = ok & (learnt < learn)
        judged = ok & ~learning
        # the scan over the ring (steps 5-6): S(k) = u + the k - 1 newest held
        S = u.copy()
        best = np.sum(S * S, axis=1)
        S_m = S
        for kk in range(2, W + 1):
            has = count >= kk - 1
            held = ring[rows_all, (head - (kk - 1)) % W]
            S = S + np.where(has[:, None], held, 0.0)
            stat = np.sum(S * S, axis=1) / kk
            best = np.where(has & (stat > best), stat, best)
            if kk == mw:
                S_m = S
        alarm = judged & (best > thr)
        if D is not None:  # the matched test (off with a sensor declared failed)
            m_stat = np.maximum(np.einsum("efn,en->ef", D[k], S_m).max(axis=1), 0.0) ** 2
            # unless the scan alarms or the phase collects whatever it decides (busy)
            busy = (settled == "") & np.where(rearmed, collected > 0, detected)
            m_judged = judged & (count >= mw - 1) & ~alarm & ~(busy & (sigs is not None))
            alarm = alarm | (m_judged & (m_stat > m_thr))
            out_matched[:, t] = np.where(m_judged, m_stat, np.nan)
        out_alarm[:, t] = alarm
        out_judged[:, t] = judged
        out_stat[:, t] = np.where(judged, best, np.nan)
        # step 7: the isolation residuals of the engines collecting
        if sigs is not None:
            open_ = settled == ""
            collecting = judged & open_ & (alarm | np.where(rearmed, collected > 0, detected))
        # step 8: commit
        g = np.where(learning, 1.0 / np.maximum(learnt + 1, 1), gain)
        moves = learning | (judged & ~alarm)
        base = np.where(moves[:, None], base + g[:, None] * (e - base), base)
        mean_x = np.where(moves[:, None], mean_x + g[:, None] * (Z[:, t] - mean_x), mean_x)
        learnt = learnt + learning
        done = learning & (learnt == learn) & np.isnan(start[:, 0])
        start[done] = base[done]
        push = judged
        ring[rows_all[push], head[push]] = u[push]
        head = np.where(push, (head + 1) % W, head)
        count = np.where(push, np.minimum(count + 1, W), count)
        detected = detected | alarm
        if sigs is not None:
            c_rows = np.flatnonzero(collecting)
            if len(c_rows):
                r = sigs.run_residuals(
                    {c: cols[c][c_rows * T + t] for c in sigs.det.inputs},
                    np.arange(len(c_rows)), len(c_rows), k[c_rows], u[c_rows].T,
                )  # fmt: skip
                sums[c_rows] += r.T
                collected[c_rows] += 1
                for i in c_rows[collected[c_rows] == sigs.window]:
                    res = sigs.walk(list(sums[i] / sigs.window))
                    walks[i].append((t, res))
                    if res.settled:
                        settled[i] = res.fault
                        settled_sev[i] = res.severity_pct
                    else:
                        collected[i] = 0
                        sums[i] = 0.0
                        rearmed[i] = True
        out_base[:, t] = base
        out_x[:, t] = mean_x
        named[:, t] = settled
        severity[:, t] = settled_sev
    return PhaseVerdicts(
        np.asarray(engines, dtype=np.int64), out_alarm, out_judged, out_stat,
        named.astype(str), out_base, start, out_x, severity, walks,
        out_matched if D is not None else None,
    )  # fmt: skip


def judge(
    b: Bundle, rows: Mapping[str, Any], engines: Sequence[int], flights: int,
    failed: str | None = None,
) -> dict[str, PhaseVerdicts]:  # fmt: skip
    """Every phase of the bundle the rows fly, over the rows of ``engines``;
    ``failed``: a sensor declared failed from the first flight (``fdi_sensor_out``)."""
    phase_col = np.asarray(rows["phase"]).astype(str)
    out = {}
    for p in b.phases:
        if not (phase_col == p.phase).any():
            continue
        if getattr(p, "tracker", None) is None:
            raise ValueError(
                f"{p.phase}: the bundle is not tracked: a fleet needs each engine's own baseline "
                "(jetfdi train/retune --tracker)"
            )
        m = np.flatnonzero(phase_col == p.phase)
        sub = {c: np.asarray(v)[m] for c, v in rows.items()}
        d = PhaseDetector(p, b.isolation_of(p.phase))
        out[p.phase] = judge_phase(
            d if failed is None else d.sensor_out(failed), sub, engines, flights
        )
    return out


# ---- the figures ------------------------------------------------------------------------
def deterioration(
    sigs: SignaturesSpec, delta: Array, inputs: Array, regime: int = 0,
    influence: Sequence[Sequence[float]] = (),
) -> Array:  # fmt: skip
    """Each component's deterioration (%) that explains the baseline's move
    ``delta`` (relative residuals, sensors) at the tracked mean inputs: the
    least-squares health parameters of the signatures at that point,
    weighted by regime ``regime``'s whitening (losses and gains alike)."""
    x = (inputs[: sigs.nb] - np.asarray(sigs.part.lo)) / np.asarray(sigs.sp, dtype=np.float64)
    D = np.concatenate([[1.0], x])
    if influence:  # the tracker's small-loss coefficients, per component fault
        at = [COMPONENT_FAULTS.index(f) for f in sigs.part.faults]
        G = np.asarray(influence, dtype=np.float64).T[:, at]
    else:
        G = np.column_stack([A @ D for A in sigs.A])  # sensors x faults, per %
    L = sigs.L[regime]
    h = np.linalg.lstsq(L @ G, L @ delta, rcond=None)[0]
    out: Array = np.asarray(h, dtype=np.float64)

    return out


TREND_FLIGHTS = 1000  # the baseline's recent flights a deterioration estimate reads


def trend(base: Array, at: int, learn: int, gain: float) -> Array:
    """The baseline at flight ``at`` as the ground reads it from the flights'
    reported baselines (flights x sensors): the least-squares line through
    its last TREND_FLIGHTS values after the learning, at ``at``, plus the lag
    an exponentially weighted baseline of gain g keeps on a steady drift of
    slope r, r (1 - g) / g. The baseline's noise averages out over those
    flights (a single flight's baseline keeps gain / (2 - gain) of the
    noise variance: enough to hide the LPC's efficiency)."""
    lo = max(learn, at - TREND_FLIGHTS + 1)
    if at - lo < 10:
        out: Array = base[at]
        return out
    t = np.arange(lo, at + 1, dtype=np.float64)
    X = np.column_stack([np.ones_like(t), t - at])
    coef, *_ = np.linalg.lstsq(X, base[lo : at + 1], rcond=None)
    fitted: Array = coef[0] + coef[1] * (1.0 - gain) / gain
    return fitted


def kappa(cm: npt.NDArray[np.int64]) -> float:
    """Cohen's Kappa of a confusion matrix (rows truth, columns said)."""
    n = cm.sum()
    if n == 0:
        return math.nan
    po = np.trace(cm) / n
    pe = float(np.sum(cm.sum(axis=0) * cm.sum(axis=1))) / (n * n)
    return float((po - pe) / (1 - pe)) if pe < 1 else math.nan


def engine_truth(
    rows: Mapping[str, Any], phase: str, engines: Sequence[int], T: int
) -> dict[str, Any]:
    """Per engine its fault (label, kind, size, onset) and per flight its
    deterioration truth (engines x flights x faults)."""
    ph = np.asarray(rows["phase"]).astype(str) == phase
    eng = np.asarray(rows["engine"])[ph]
    fl = np.asarray(rows["flight"])[ph].astype(np.intp)
    ix = {int(e): i for i, e in enumerate(engines)}
    ei = np.array([ix[int(e)] for e in eng])
    E = len(engines)
    label = np.full(E, NONE, dtype=object)
    kind = np.full(E, NONE, dtype=object)
    size = np.zeros(E)
    onset = np.full(E, -1, dtype=np.int64)
    on = np.asarray(rows["onset_flight"])[ph]
    onset[ei] = on
    faulty = np.asarray(rows["fault"]).astype(str)[ph] != NONE
    for r in np.flatnonzero(faulty):
        i = ei[r]
        label[i] = str(np.asarray(rows["fault"])[ph][r])
        kind[i] = str(np.asarray(rows["fault_kind"])[ph][r])
        size[i] = float(
            np.asarray(rows["severity_pct"])[ph][r]
            if kind[i] == "component"
            else max(size[i], float(np.asarray(rows["sensor_sigmas"])[ph][r]))
        )
    deter = np.zeros((E, T, len(COMPONENT_FAULTS)))
    for j, f in enumerate(COMPONENT_FAULTS):
        col = f"deter_{f}_pct"
        if col in rows:
            deter[ei, fl, j] = np.asarray(rows[col])[ph]
    return {"label": label, "kind": kind, "size": size, "onset": onset, "deter": deter}


def metrics(
    b: Bundle, rows: Mapping[str, Any], verdicts: Mapping[str, PhaseVerdicts], flights: int
) -> dict[str, Any]:
    """ProDiMES's figures per phase of one batch (``records`` then ``summarise``)."""
    return summarise(b, records(b, rows, verdicts, flights))


def records(
    b: Bundle, rows: Mapping[str, Any], verdicts: Mapping[str, PhaseVerdicts], flights: int
) -> dict[str, list[dict[str, Any]]]:
    """Per phase one small record an engine (what ``summarise`` counts), so
    that a fleet's partitions are judged apart and only these travel."""
    out: dict[str, list[dict[str, Any]]] = {}
    seen = []
    for phase, v in verdicts.items():
        ph = b.phase(phase)
        assert ph is not None
        seen.append(
            (
                PhaseDetector(ph, b.isolation_of(phase)),
                v,
                engine_truth(rows, phase, list(v.engines), flights),
            )
        )
    joint = _joint_errors(seen)
    for d, v, tr in seen:
        det_err = joint if joint is not None else _deterioration_errors(d, v, tr)
        recs = _detection_records(v.engines, v.alarm, v.judged, tr)
        for i, r in enumerate(recs):  # what it named (from the onset on), the estimate's error
            o = r["onset"]
            r["said"] = next((f for t, f in enumerate(v.named[i]) if f and t >= max(o, 0)), NONE)
            r["deterioration"] = det_err.get(i)
        out[d.phase.phase] = recs
    if len(seen) > 1:
        out[EITHER] = _either_records(seen)
    return out


def _detection_records(
    engines: npt.NDArray[np.int64], alarm: npt.NDArray[np.bool_], judged: npt.NDArray[np.bool_],
    tr: Mapping[str, Any],
) -> list[dict[str, Any]]:  # fmt: skip
    """Per engine (a row of ``alarm`` and ``judged``, engines x flights) what
    detection counts: its truth, whether its fault began while it learnt,
    the latency (the first flight from the onset on that alarms), its false
    positives over its fault-free judged flights."""
    T = alarm.shape[1]
    onset = np.asarray(tr["onset"])
    clean = judged & ~((onset[:, None] >= 0) & (np.arange(T)[None, :] >= onset[:, None]))
    recs = []
    for i in range(alarm.shape[0]):
        o = int(onset[i])
        judged_at = np.flatnonzero(judged[i])
        hit = np.flatnonzero(alarm[i, o:]) if o >= 0 else np.zeros(0, dtype=np.int64)
        recs.append({
            "engine": int(engines[i]), "label": str(tr["label"][i]),
            "kind": str(tr["kind"][i]), "size": float(tr["size"][i]), "onset": o,
            "learning": bool(o >= 0 and (len(judged_at) == 0 or o < judged_at[0])),
            "latency": int(hit[0]) if len(hit) else None,
            "false_positives": int((alarm[i] & clean[i]).sum()),
            "clean_flights": int(clean[i].sum()),
        })  # fmt: skip
    return recs


def _either_records(
    seen: Sequence[tuple[PhaseDetector, PhaseVerdicts, Any]],
) -> list[dict[str, Any]]:
    """Per engine a record of its flights as ProDiMES counts them: a flight
    alarms when either phase's snapshot does and is judged when either is."""
    _, v0, tr = seen[0]
    for _, v, _ in seen[1:]:
        if v.alarm.shape != v0.alarm.shape or not np.array_equal(v.engines, v0.engines):
            raise ValueError("the phases' verdicts are of different engines or flights")
    alarm = np.logical_or.reduce([v.alarm for _, v, _ in seen])
    judged = np.logical_or.reduce([v.judged for _, v, _ in seen])
    return _detection_records(v0.engines, alarm, judged, tr)


def detection_figures(recs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The detection figures of a phase's records or ``EITHER``'s: the
    false positive rate per judged fault-free engine-flight, the true
    positive rate of 2-5 % component faults within DETECT_WITHIN flights
    (overall and per fault), the detection latency of every judged fault."""
    judged = [r for r in recs if not r["learning"]]
    comp = _components(recs)
    lats = [r["latency"] for r in judged if r["onset"] >= 0 and r["latency"] is not None]
    fp = sum(r["false_positives"] for r in recs)
    clean = sum(r["clean_flights"] for r in recs)
    return {
        "engines": len(recs),
        "judged_fault_free_flights": clean,
        "false_positives": fp,
        "false_positive_rate": fp / max(clean, 1),
        "component_2_5pct_engines": len(comp),
        "true_positive_rate_within_5": _share(comp) or 0.0,
        "true_positive_by_fault": {
            f: _share([r for r in comp if r["label"] == f]) for f in COMPONENT_FAULTS
        },
        "latency_median_flights": float(np.median(lats)) if lats else None,
        "latency_p90_flights": float(np.percentile(lats, 90)) if lats else None,
    }


def _components(recs: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The judged engines with a component fault of 2-5 % (the issue's true positives)."""
    return [r for r in recs if not r["learning"] and r["onset"] >= 0
            and r["kind"] == "component" and 2.0 <= r["size"] <= 5.0]  # fmt: skip


def oracle_figures(
    recs: Sequence[Mapping[str, Any]], oracle: Mapping[str, float]
) -> dict[str, Any]:
    """The oracle's least severities, the 2-5 % component faults it finds
    (at least its least) and the share of them found within DETECT_WITHIN
    flights."""
    seen = [r for r in _components(recs) if r["size"] >= oracle.get(r["label"], math.inf)]
    return {
        "oracle_severity_pct": dict(oracle),
        "oracle_detectable_engines": len(seen),
        "true_positive_rate_within_5_oracle_detectable": _share(seen) or 0.0,
    }


def phases_of(fleet: Mapping[str, Any]) -> dict[str, Any]:
    """``summarise``'s figures of each phase (without ``EITHER``'s)."""
    return {k: v for k, v in fleet.items() if k != EITHER}


def summarise(
    b: Bundle, per_phase: Mapping[str, list[dict[str, Any]]], failed: str | None = None
) -> dict[str, Any]:
    """ProDiMES's figures per phase from the engines' records: the false
    positive rate per judged fault-free engine-flight; the true positive
    rate of component faults of 2-5 % alarming within DETECT_WITHIN flights
    of the onset (overall and per fault); the detection latency; the
    confusion matrix of each engine's first settled isolation after its
    onset (a healthy engine: any in its life; none settled: "none"), the
    correct classification rate (right of detected faulty engines) and
    Kappa; sensor faults named right; the deterioration estimate's error at
    DETERIORATION_AT flights (or the last). A fault that began while its
    engine was still learning is left out (not judged)."""
    out: dict[str, Any] = {}
    oracles: list[dict[str, float]] = []  # each phase's, for the flight's (EITHER)
    for phase, recs in per_phase.items():
        if phase == EITHER:
            continue
        ph = b.phase(phase)
        classes = [NONE, *COMPONENT_FAULTS, *getattr(ph, "sensors", ())]
        cm = np.zeros((len(classes), len(classes)), dtype=np.int64)
        judged = [r for r in recs if not r["learning"]]
        for r in judged:
            truth = classes.index(r["label"]) if r["label"] in classes else 0
            cm[truth, _class_of(r["said"], r["label"], classes)] += 1
        faulty = [r for r in judged if r["onset"] >= 0]
        sens = [r for r in faulty if r["kind"] in ("bias", "drift")]
        oracle = oracle_severities(b, phase, failed)  # of the sensors judged
        oracles.append(oracle)
        detected = [r for r in faulty if r["latency"] is not None]
        right = [r for r in detected if _class_of(r["said"], r["label"], classes)
                 == classes.index(r["label"])]  # fmt: skip
        s_det = [r for r in sens if r["latency"] is not None]
        s_right = [r for r in s_det if r["said"] == r["label"]]
        dets = [r["deterioration"] for r in recs if r["deterioration"] is not None]
        iso = b.isolation_of(phase)
        comps = list(getattr(iso, "faults", ()))
        raw = None
        if dets and isinstance(dets[0], dict):  # the joint estimate: all eight, the fleet's prior
            comps = list(COMPONENT_FAULTS)
            changed = np.array([d["truth"] for d in dets])
            errs = list(fleet_shrunk(dets) - changed)
            raw = np.abs(np.array([d["estimate"] for d in dets]) - changed)
        else:
            errs = dets
        A = np.abs(np.array(errs)) if errs else np.zeros((0, len(comps)))
        out[phase] = {
            **detection_figures(recs),
            **oracle_figures(recs, oracle),
            "faulty_engines": len(faulty),
            "faulty_engines_detected": len(detected),
            "correct_classification_rate": len(right) / max(len(detected), 1),
            "kappa": kappa(cm),
            "classes": classes,
            "confusion": cm.tolist(),
            "sensor_faults": len(sens),
            "sensor_faults_detected": len(s_det),
            "sensor_named_right": len(s_right) / max(len(s_det), 1),
            "deterioration": {
                "engines": len(errs),
                "components": comps,
                "median_abs_error_pct": [float(x) for x in np.median(A, axis=0)] if errs else [],
                "p95_abs_error_pct": [float(x) for x in np.percentile(A, 95, axis=0)]
                if errs
                else [],
                # each engine's own least squares, before the fleet's prior
                "per_engine_median_abs_error_pct": []
                if raw is None or not len(raw)
                else [float(x) for x in np.median(raw, axis=0)],
            },
        }
    if EITHER in per_phase:  # a flight: both snapshots, the oracle of both
        recs = per_phase[EITHER]
        out[EITHER] = {**detection_figures(recs), **oracle_figures(recs, joint_oracle(oracles))}
    return out


def joint_oracle(per_phase: Sequence[Mapping[str, float]]) -> dict[str, float]:
    """The oracle of a flight's snapshots together (``EITHER``): told the
    fault's direction and onset, its matched test sums both phases' (their
    noise independent), so its squared whitened shift is the sum of theirs
    and the least severity it finds s = 1 / sqrt(sum 1 / s_phase^2) of each
    phase's (``oracle_severities``)."""
    out = {}
    for f in dict.fromkeys(f for o in per_phase for f in o):  # in the phases' order
        inv = sum(1.0 / o[f] ** 2 for o in per_phase if f in o and 0 < o[f] < math.inf)
        out[f] = 1.0 / math.sqrt(inv) if inv > 0 else math.inf
    return out


FPR_TARGET = 0.001  # per engine-flight (issue 29)
TPR_TARGET = 0.95


def oracle_severities(b: Bundle, phase: str, failed: str | None = None) -> dict[str, float]:
    """Per fault the least severity (%) that any detector of these sensors
    and this noise finds with probability TPR_TARGET within DETECT_WITHIN
    flights at FPR_TARGET, even one told the fault's direction and its
    onset: the matched test of the window's mean along the whitened
    signature g (at the middle of the envelope, the weaker regime) is
    normal with mean s |g| sqrt(DETECT_WITHIN) and unit variance, so s >=
    (z(1 - FPR) + z(TPR)) / (|g| sqrt(DETECT_WITHIN)). A fault below it is
    beyond the sensors, not beyond the method. ``failed``: the oracle of
    the sensors left when that one is declared failed (g off the
    whitening's column of it: what the others see of the fault)."""
    from jetfdi.calibration import _norm_quantile

    ph = b.phase(phase)
    if ph is None:
        return {}
    sigs = PhaseDetector(ph, b.isolation_of(phase)).isolator
    if not isinstance(sigs, SignaturesSpec):
        return {}
    z = _norm_quantile(1.0 - FPR_TARGET) + _norm_quantile(TPR_TARGET)
    D = np.concatenate([[1.0], 0.5 * np.ones(sigs.nb)])
    out = {}
    j = None if failed is None else list(sigs.det.sensors).index(failed)

    def seen(L: Array, v: Array) -> float:
        g = L @ v
        if j is not None:
            a = L[:, j]
            g = g - a * float(a @ g) / float(a @ a)
        return float(np.linalg.norm(g))

    for f, A in zip(sigs.part.faults, sigs.A, strict=True):
        g = min(seen(L, A @ D) for L in sigs.L)
        out[f] = z / (g * math.sqrt(DETECT_WITHIN)) if g > 0 else math.inf
    return out


def _share(rs: Sequence[Mapping[str, Any]]) -> float | None:
    if not rs:
        return None
    return sum(r["latency"] is not None and r["latency"] < DETECT_WITHIN for r in rs) / len(rs)


def _class_of(said: str, truth: str, classes: list[str]) -> int:
    """The confusion column of what was said: a group holding the truth
    counts as the truth (the group is all the sensors can tell), another
    group as its first member."""
    if "|" in said:
        members = said.split("|")
        said = truth if truth in members else members[0]
    return classes.index(said) if said in classes else 0


def _joint_errors(seen: Sequence[tuple[PhaseDetector, PhaseVerdicts, Any]]) -> Any:
    """Per engine without a fault by DETERIORATION_AT flights (or the last)
    the deterioration of all eight components estimated from every phase's
    baseline at once (the least squares of each phase's move, weighted by its
    whitening, on the trackers' influence coefficients: two phases see the
    engine at two operating points, which tells the LPC's efficiency from its
    flow better than either alone), with the truth's change since the
    learning and what ``fleet_shrunk`` needs (the fit's residual, its degrees
    of freedom, its normal matrix); None unless every phase carries influence
    coefficients."""
    if not seen or not all(
        getattr(d.detection, "tracker", None) is not None and d.detection.tracker.influence  # type: ignore[attr-defined]
        for d, _, _ in seen
    ):
        return None
    d0, v0, tr0 = seen[0]
    E, T = v0.alarm.shape
    at = min(DETERIORATION_AT, T - 1)
    out = {}
    for i in range(E):
        o = int(tr0["onset"][i])
        if 0 <= o <= at or any(np.isnan(v.start[i, 0]) for _, v, _ in seen):
            continue
        A, y = [], []
        for d, v, _ in seen:
            t = d.detection.tracker  # type: ignore[attr-defined]
            L = unpack(d.phase.regimes[0].whitening, d.detection.n)  # type: ignore[attr-defined,union-attr]
            G = np.asarray(t.influence, dtype=np.float64).T  # sensors x the 8 faults
            A.append(L @ G)
            y.append(L @ (trend(v.base[i], at, t.learn, t.gain) - v.start[i]))
        M, Y = np.vstack(A), np.concatenate(y)
        est = np.linalg.lstsq(M, Y, rcond=None)[0]
        learn = d0.detection.tracker.learn  # type: ignore[attr-defined]
        truth = tr0["deter"][i, at] - tr0["deter"][i, :learn].mean(axis=0)
        out[i] = {
            "estimate": [float(x) for x in est],
            "truth": [float(x) for x in truth],
            "rss": float(np.sum((Y - M @ est) ** 2)),  # its noise, for the fleet's prior
            "dof": int(M.shape[0] - M.shape[1]),
            "normal": (M.T @ M).tolist(),
        }
    return out


def fleet_shrunk(dets: Sequence[Mapping[str, Any]]) -> Array:
    """Every engine's deterioration estimate shrunk towards the fleet's
    (empirical Bayes, on the ground): each engine's least-squares estimate
    has noise sigma^2 (M'M)^-1 (sigma^2 pooled from the fits' residuals);
    the engines' own spread is what the estimates' covariance holds beyond
    that noise (T, clipped to positive semidefinite); the posterior mean
    mu + T (T + sigma^2 (M'M)^-1)^-1 (estimate - mu) keeps what an engine's
    sensors tell of it and takes the fleet's mean for what they cannot (the
    LPC's efficiency: its signature is 0.6 noise sigma per %). Fewer than
    three engines: the estimates as they are."""
    E = np.array([d["estimate"] for d in dets], dtype=np.float64)
    if len(E) < 3:
        return E
    sigma2 = sum(d["rss"] for d in dets) / max(sum(d["dof"] for d in dets), 1)
    C = np.mean([sigma2 * np.linalg.pinv(np.asarray(d["normal"])) for d in dets], axis=0)
    mu = E.mean(axis=0)
    w, V = np.linalg.eigh(np.cov(E.T) - C)
    T = (V * np.maximum(w, 0.0)) @ V.T
    out: Array = mu + (E - mu) @ (T @ np.linalg.pinv(T + C)).T
    return out


def _deterioration_errors(d: PhaseDetector, v: PhaseVerdicts, tr: Mapping[str, Any]) -> Any:
    """Per engine without a fault by DETERIORATION_AT flights (or the last)
    the tracked estimate of each component's deterioration since its first
    learning less the truth's change over the same flights (the truth then:
    its mean over the learnt flights, as the baseline is)."""
    sigs = d.isolator
    if not isinstance(sigs, SignaturesSpec) or not sigs.part.faults:
        return {}
    E, T = v.alarm.shape
    at = min(DETERIORATION_AT, T - 1)
    learn = d.detection.tracker.learn  # type: ignore[attr-defined]
    gain = d.detection.tracker.gain  # type: ignore[attr-defined]
    influence = d.detection.tracker.influence  # type: ignore[attr-defined]
    idx = [COMPONENT_FAULTS.index(f) for f in sigs.part.faults]
    out = {}
    for i in range(E):
        o = int(tr["onset"][i])
        if (0 <= o <= at) or np.isnan(v.start[i, 0]):
            continue
        delta = trend(v.base[i], at, learn, gain) - v.start[i]
        est = deterioration(sigs, delta, v.inputs[i, at], influence=influence)
        truth = tr["deter"][i, at] - tr["deter"][i, :learn].mean(axis=0)
        out[i] = [float(x) for x in est - truth[idx]]
    return out
