"""Does a bundle's detector do its job? (issue 17: a bundle can be valid
field by field and still make blind or self-vetoing firmware: a threshold of
1e30, a scale of 1e-300, a formula that is infinite everywhere, a fault
index that refuses every snapshot; issue 27: a threshold forged to 4e9 times
the trained one passed a test whose only fault was every sensor 5 % off, and
missed 3 % faults.)

Per phase, two passes.

*The detector's own operating points*, in double and in float (the two
builds), through the specification: at ``POINTS`` operating points drawn in
the phase's envelope, inside its regimes, with what it watches set to what
its own models call healthy (egt_models: each variant's model EGT;
residual_vector: every reference), every snapshot must be ``OK`` and raise
no alarm; with a gross fault on top (EGT ``FAULT_EGT_K`` hotter; every
watched sensor ``FAULT_SHIFT`` off) the detector must alarm and, if the phase
isolates, the isolation must come to a result.

*What a user would ask*, in double (``PhaseDetector.run``): each fault the
phase was trained on (its isolation part's faults; a phase that only
detects: the eight faults), at ``SEVERITY`` % (3 %, the severity the
thesis's isolation sets train at) or, where the isolation part states the
severities it isolates a fault at (the fault tree's isolable range), the
middle of that range, from the first snapshot of a fresh state:

* where a simulator applies (below), the fault is simulated through it at
  its own healthy operating points (the same conditions, the fault's
  readings);
* else, where the phase isolates by signatures, the fault is its own
  signature at that severity on top of the references' healthy readings (a
  synthetic fault direction);
* else only the gross fault above is asked.

A detector that watches every sensor (``sees_every_fault``: residual_vector)
must alarm on every such fault within ``DELAY`` snapshots of the onset (15,
the scan's window, or its own window when longer). Where the fault at 3 %
stays below what sensor noise can explain (``beyond_noise``: 1000 times the
chi-square quantile of unit whitened noise; a whitening from noisy rows
puts a 3 % LPC fault there), the next of ``SEVERITIES`` (up to 10 %) that
alarms serves instead; a fault beyond it that does not alarm is refused at
that severity (a threshold forged 4e9 times: every 3 % fault of a
noise-free bundle). A detector that does not (egt_models: EGT alone) must
alarm on at least one, at 3 % or the next of ``SEVERITIES`` (EGT models
trained on 300 noisy rows see none at 3 %). Where the phase isolates, each fault that alarmed
(at the severity it alarmed at) must be named by the end of the sequence
(``DELAY`` + the isolation window + ``DELAY`` snapshots): the right fault or
its ambiguity group, never another or "unknown".

The simulator is the bundle's recorded engine (``calibration.engine`` when
its thresholds came from the simulator, else the engine its isolation
trained on), else libengine's reference engine. It applies when at least
``MIN_JUDGED`` of ``SIM_POINTS`` healthy operating points it draws for the
phase are judged (``OK``: in the envelope and a regime) and none alarms:
otherwise the bundle was trained on another engine (flight records, a user's
engine file that is not here) and the healthy flights of this one say
nothing about it. The simulated points are noise-free: what is asked is
whether the detector works, not how often noise fools it (``jetfdi
evaluate`` measures that).

Cost: the first pass is ``PhaseDetector.step`` on a few hundred snapshots,
the second libengine's solver on ``SIM_POINTS`` x 9 points and ``run`` on
about 50 snapshots per fault: 0.15-0.3 s per bundle (the fixtures in
tests/data), so it runs at every load.

``problems`` says what fails, one line each. Loading a bundle checks its
form only; whether its detector works is asked here, one layer up, where
bundles are trained, retuned, generated and evaluated: ``load``, ``loads``
and ``save`` below are ``jetfdi.bundle``'s with this check, and
``check_works`` is the check.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import bundle
from jetfdi.bundle import Bundle, BundleError
from jetfdi.detector import PhaseDetector, Run, Status
from jetfdi.snapshots import CONDITION_COLUMNS, EGT, FAULTS, NUMERIC, PLAUSIBLE, SENSOR_COLUMNS

Array = npt.NDArray[np.float64]
# Each detection method's spec gives its gross fault (``faulty``), which any
# detector that works sees: the first pass is for blind bundles.
POINTS = 24  # healthy snapshots drawn per phase (the first pass)
FIELDS = [c for c in NUMERIC if c != "severity_pct"]
SEVERITY = 3.0  # %: the severity a phase is asked to detect (and name) a trained fault at
# where it does not alarm within DELAY at SEVERITY (sensor noise in its
# thresholds), the next of these it does, up to the top of what the
# evaluations judge; the isolation is asked there
SEVERITIES = (3.0, 4.0, 5.0, 6.0, 8.0, 10.0)
TOP_SEVERITY = 10.0  # %: the top of an isolable range that states none
DELAY = 15  # snapshots from the onset within which a fault must alarm (the scan's window)
SIM_POINTS = 60  # healthy operating points drawn from the simulator per phase
MIN_JUDGED = 10  # of them judged (OK), for the simulator to apply
SIM_SEED = 27  # the simulator's points: the same for every bundle and every load


def _points(d: PhaseDetector, rng: np.random.Generator) -> dict[str, Array] | None:
    """POINTS operating points inside the envelope and a regime; every other
    field in its models' normalisation range (else the middle of its
    plausible one)."""
    box: dict[str, tuple[float, float]] = {}
    models = d.detection.fitted_models()
    if d.isolator is not None:  # the isolation's formulas' inputs too
        models += d.isolator.fitted_models()
    for m in models:
        for c, lo, hi in zip(m.inputs, m.lo, m.hi, strict=True):
            a, b = box.get(c, (lo, hi))
            box[c] = (min(a, lo), max(b, hi))
    for b in d.phase.envelope.bounds:
        box[b.column] = (b.lo, b.hi)
    out: dict[str, list[float]] = {c: [] for c in FIELDS}
    for _ in range(50 * POINTS):  # bounded: most draws fall in a regime
        x = {}
        for c in FIELDS:
            lo, hi = box.get(c, PLAUSIBLE[c])
            x[c] = float(rng.uniform(lo, hi)) if c in box else 0.5 * (lo + hi)
        if d.regime_of(x) >= 0:
            for c in FIELDS:
                out[c].append(x[c])
            if len(out[EGT]) == POINTS:
                break
    if not out[EGT]:
        return None
    return {c: np.asarray(v) for c, v in out.items()}


def _regimes(d: PhaseDetector, cols: Mapping[str, Array]) -> npt.NDArray[np.intp]:
    n = len(cols[EGT])
    return np.array([d.regime_of({c: v[i] for c, v in cols.items()}) for i in range(n)])


def _healthy(d: PhaseDetector, cols: dict[str, Array], variant: int) -> dict[str, Array]:
    """The watched fields set to the phase's own healthy values."""
    out = dict(cols)
    out.update(d.detection.healthy(cols, _regimes(d, cols), variant))
    return out


def check_works(b: Bundle, where: str) -> Bundle:
    """Refuse a bundle valid field by field whose detector cannot do its
    job (blind, refusing its own healthy operating points, missing or
    misnaming a fault it was trained on)."""
    found = problems(b)
    if found:
        more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
        raise BundleError(f"{where}: its detector cannot work: {found[0]}{more}")
    return b


def loads(text: str, where: str) -> Bundle:
    """``bundle.loads``, then refused unless its detector works."""
    return check_works(bundle.loads(text, where), where)


def load(path: str | os.PathLike[str]) -> Bundle:
    """``bundle.load``, then refused unless its detector works."""
    return check_works(bundle.load(path), str(path))


def save(
    path: str | os.PathLike[str], b: Bundle, inputs: Sequence[str | os.PathLike[str]] = ()
) -> None:
    """``bundle.save`` of a bundle whose detector works (checked on what
    the file will hold: the bundle read back from its text)."""
    check_works(bundle.from_json(json.loads(bundle.dumps(b)), str(path)), str(path))
    bundle.save(path, b, inputs)


def _fault(d: PhaseDetector, cols: Mapping[str, Array]) -> dict[str, Array]:
    out = dict(cols)
    out.update(d.detection.faulty(cols))
    return out


def _steps(d: PhaseDetector, cols: Mapping[str, Array], st: Any) -> list[Any]:
    n = len(cols[EGT])
    return [d.step(st, {c: float(v[i]) for c, v in cols.items()}) for i in range(n)]


def problems(b: Any) -> list[str]:
    """What keeps the bundle's detectors from working, one line each."""
    out: list[str] = []
    engine = engine_of(b)
    for ph in b.phases:
        iso = b.isolation_of(ph.phase)
        if getattr(ph, "tracker", None) is not None:
            # a tracked phase after learning the reference's own healthy points
            # judges them as the untracked one does (their baseline is the
            # references' 0); its threshold, widened for the tracker, is kept
            ph = dataclasses.replace(ph, tracker=None)
        gross_ok = True
        for real, name in ((np.float64, "double"), (np.float32, "float")):
            found = _own_points(PhaseDetector(ph, iso, real), name)
            out.extend(found)
            gross_ok = gross_ok and not found
        if gross_ok:  # a detector that fails the gross test has said enough
            out.extend(_faults(PhaseDetector(ph, iso), engine))
    return out


def _own_points(d: PhaseDetector, name: str) -> list[str]:
    """The first pass in precision ``name``: its own healthy operating
    points silent, the gross fault alarming (and isolated to some result)."""
    ph, iso = d.phase.phase, d.tree
    cols = _points(d, np.random.default_rng(0))
    if cols is None:
        return [f"{ph}: no operating point of its envelope lies in a regime"]
    out = []
    for j in d.detection.tested_variants():
        healthy = _healthy(d, cols, j)
        res = _steps(d, healthy, d.new_state())
        bad = sorted({Status(r.status).name for r in res if r.status != Status.OK})
        if bad:
            out.append(
                f"{ph} ({name}): its own healthy operating points are refused ({', '.join(bad)})"
            )
            continue
        if any(r.variant_alarm[j] for r in res):
            out.append(f"{ph} ({name}): {d.variants[j]} alarms on its own healthy operating points")
            continue
        # the fault after the healthy points, long enough for both windows
        st = d.new_state()
        _steps(d, healthy, st)
        need = d.windows[j] + (iso.window if iso is not None else 0) + 1
        reps = 1 + need // len(healthy[EGT])
        res = _steps(d, _fault(d, {c: np.tile(v, reps) for c, v in healthy.items()}), st)
        if not any(r.status == Status.OK and r.variant_alarm[j] for r in res):
            what = d.detection.fault_text(j)
            out.append(f"{ph} ({name}): {d.variants[j]} never alarms on {what}")
        elif j == 0 and iso is not None and not any(r.isolation for r in res):
            out.append(
                f"{ph} ({name}): its isolation never decides on an alarming fault "
                "(every snapshot refused)"
            )
    return out


# ---- the second pass: each trained fault, as a user would ask ------------------------
def engine_of(b: Any) -> str:
    """The simulator of the bundle's engine: the one its thresholds came from,
    else the one its isolation trained on, else libengine's reference."""
    cal = b.calibration
    if cal.source == "simulator" and cal.engine:
        return str(cal.engine)
    rec = b.training.isolation
    if rec is not None and rec.source == "simulator" and rec.engine:
        return str(rec.engine)
    return "reference"


@dataclass(frozen=True)
class _Ask:
    fault: str
    severity: float
    name_it: bool  # the phase claims to isolate it there


def _asks(d: PhaseDetector) -> list[_Ask]:
    """The faults to ask about, each at the severity the bundle says it
    handles: an isolation part's stated isolable range (its middle; none
    isolable: SEVERITY, detection only), else SEVERITY."""
    part = d.tree
    if part is None:
        return [_Ask(f, SEVERITY, False) for f in FAULTS[1:]]
    out = []
    for f in part.faults:
        rng = part.isolable_range(f)
        if rng is None:
            out.append(_Ask(f, SEVERITY, True))
            continue
        lo, hi = rng
        top = TOP_SEVERITY if hi is None else min(hi, TOP_SEVERITY)
        if lo is None or top <= lo:
            out.append(_Ask(f, SEVERITY, False))
        else:
            out.append(_Ask(f, 0.5 * (lo + top), True))
    return out


Case = Callable[[str, float], "dict[str, Array] | None"]


def _simulated(d: PhaseDetector, engine: str) -> Case | None:
    """Per fault and severity its readings at the simulator's judged healthy
    operating points (noise-free), or None where the simulator does not
    apply (not here, not solving, its healthy flights not judged or
    alarming)."""
    try:
        from jetfdi.engine import Engine
        from jetfdi.simulation import columns_of

        eng = Engine(engine)
        healthy = columns_of(eng.generate(d.phase.phase, SIM_POINTS, seed=SIM_SEED, noise=False))
    except (OSError, RuntimeError, ValueError):  # no libengine, an engine file not here
        return None
    run = d.run(healthy)
    judged = np.flatnonzero(run.status == Status.OK)
    if len(judged) < MIN_JUDGED or run.alarm.any():
        return None
    cond = np.column_stack([healthy[c][judged] for c in (*CONDITION_COLUMNS, "Wf_kgps")])

    def case(fault: str, severity: float) -> dict[str, Array] | None:
        Y, status = eng.solve_many(cond, {fault: severity})
        keep = status == 0
        if keep.sum() < MIN_JUDGED:  # off the maps
            return None
        cols = {c: cond[keep, i] for i, c in enumerate(CONDITION_COLUMNS)}
        cols.update({c: Y[keep, i] for i, c in enumerate(SENSOR_COLUMNS)})
        return cols

    return case


def _synthetic(d: PhaseDetector) -> Case | None:
    """Per fault and severity the phase's own signature on top of the
    references' healthy readings, or None (an isolation with no directions
    of its own)."""
    iso, part = d.isolator, d.tree
    cols = _points(d, np.random.default_rng(1)) if iso is not None else None
    if iso is None or part is None or cols is None:
        return None
    healthy = _healthy(d, cols, 0)
    regime = _regimes(d, healthy)
    if iso.synthetic_fault(healthy, regime, part.faults[0], SEVERITY) is None:
        return None

    def case(fault: str, severity: float) -> dict[str, Array] | None:
        moved = iso.synthetic_fault(healthy, regime, fault, severity)
        return None if moved is None else {**healthy, **moved}

    return case


def _named(iso_fault: str, fault: str) -> bool:
    """The right fault, or an ambiguity group ("A|B") holding it."""
    return iso_fault == fault or fault in iso_fault.split("|")


def _first_alarm(
    d: PhaseDetector, cols: Mapping[str, Array], length: int
) -> tuple[int | None, Run]:
    """The sequence of ``length`` snapshots (the points again and again, in
    order) through ``run``: the row of its first alarm, and the run."""
    n = len(next(iter(cols.values())))
    idx = np.resize(np.arange(n), length)
    run = d.run({c: v[idx] for c, v in cols.items()})
    alarms = np.flatnonzero(run.alarm)  # (run sets detected_at only where it isolates)
    return (int(alarms[0]) if len(alarms) else None), run


def _faults(d: PhaseDetector, engine: str) -> list[str]:
    """The second pass (module docstring), in double."""
    ph = d.phase.phase
    case = _simulated(d, engine)
    how = f"simulated by the {engine} engine"
    if case is None:
        case = _synthetic(d)
        how = "its own signature"
    if case is None:
        return []  # the first pass's gross fault is all that can be asked
    delay = max(DELAY, *d.windows)
    W = d.tree.window if d.tree is not None else 0
    length = 2 * delay + W
    every = d.detection.sees_every_fault
    out: list[str] = []
    alarmed = []
    for a in _asks(d):
        # sensor noise may hide 3 % from any detector: the next severity that alarms
        grid = [s for s in SEVERITIES if s > a.severity]
        hit: tuple[float, Run] | None = None
        missed = f"{a.fault} at {a.severity:g} % ({how}) does not alarm within {delay} snapshots"
        why = f", nor at any severity up to {SEVERITIES[-1]:g} %"
        for sev in (a.severity, *grid):
            cols = case(a.fault, sev)
            if cols is None:
                break
            at, run = _first_alarm(d, cols, length)
            if at is not None and at < delay:
                hit = (sev, run)
                break
            seen = run.statistic[0][:delay]
            top = float(np.nanmax(seen)) if np.isfinite(seen).any() else 0.0
            if top > d.detection.beyond_noise():  # no noise hides it: it must alarm here
                why = (
                    f" although it moves the statistic to {top:.3g}, beyond what any sensor "
                    f"noise explains (threshold {max(d.thresholds):.3g})"
                )
                missed = missed.replace(f" at {a.severity:g} %", f" at {sev:g} %")
                break
        if hit is None:
            if every:
                out.append(f"{ph}: {missed}{why}")
            continue
        sev, run = hit
        alarmed.append(a.fault)
        if d.tree is None or not a.name_it or (not every and sev != a.severity):
            continue  # (an EGT detector's higher severity may lie beyond the isolable range)
        got = run.isolation
        what = f"{a.fault} at {sev:.3g} % ({how})"
        if got is None:
            out.append(f"{ph}: {what} alarms but its isolation never decides")
        elif not _named(got.fault, a.fault):
            why = f" ({got.unknown})" if got.fault == "unknown" and got.unknown else ""
            out.append(f"{ph}: {what} is isolated as {got.fault}{why}")
    if not every and not alarmed:
        faults = ", ".join(a.fault for a in _asks(d))
        out.append(
            f"{ph}: none of {faults} ({how}, {SEVERITY:g} % or its isolable severity, nor up "
            f"to {SEVERITIES[-1]:g} %) alarms within {delay} snapshots: the detector is blind"
        )
    return out
