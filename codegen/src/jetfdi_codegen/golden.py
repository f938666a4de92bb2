"""Golden vectors: snapshot sequences and what the detector specification
says about each snapshot, in the C's precision (a float32 reference for the
float build, float64 for -DFDI_DOUBLE), emitted as ``fdi_golden.h`` for the
parity tests on the host and on the target.

The inputs are made from the bundle alone (plus, optionally, rows of a
snapshot file): per phase,

* *nominal*: points drawn in the healthy envelope with what the detection
  method watches set to a healthy engine's plus a little noise (egt_models:
  EGT, the first variant's model EGT; residual_vector: every sensor, its
  reference), then shifted by three thresholds from the middle on (so
  detection, the isolation window and the walk all happen); each method's
  emitter makes these values (``DetectionEmitter.nominal``);
* *random*: points anywhere in the widened envelope (alarms at once;
  ``DetectionEmitter.scatter``);
* *hostile*: the nominal pattern with invalid snapshots between (NaN, +Inf,
  -Inf and a finite value below its plausible range in each field the phase
  reads, each envelope edge overstepped, an unknown phase) and values
  exactly on regime box edges;
* *signatures* (that isolation method only): nominal rows moved, from the
  middle on, as the part's own signatures say for one fault, for two at
  once, and by a bias on one sensor (``_Draw.signature``), so the walk
  names a fault and answers each alternative;
* *tracked* (a phase whose detection tracks its baseline, issue 29): every
  sequence above starts with the tracker's ``learn`` healthy rows (its
  baseline learnt, then judged), and one more (``_tracked``): an engine off
  its references learnt and followed, a fault detected and isolated, a
  relearn (``Row.relearn``: ``fdi_relearn`` before the row), then a
  persistent sensor bias, named;
* *data*: rows of ``--golden-data`` files, in file order per phase.

Every input is a float32 value, so both builds read the same numbers. A
nominal point that falls in no regime (the envelope's box reaches corrected
fuel flows the references do not span) is drawn again. At least half of
each phase's rows must be judged (status OK) in each precision, so that the
parity test compares their values and not only their statuses; else
codegen refuses (``check_judged``).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from jetfdi.bundle import (
    Bundle,
)
from jetfdi.detector import Detector, PhaseDetector, Status, StepResult
from jetfdi.methods.residual_vector.part import ResidualVectorDetection
from jetfdi.methods.residual_vector.spec import TrackedState, unpack
from jetfdi.snapshots import PHASES, PLAUSIBLE

from jetfdi_codegen import emit
from jetfdi_codegen.c_expr import FIELD_MACRO, CodegenError
from jetfdi_codegen.emit import Sizes
from jetfdi_codegen.method import MARGIN, TOL, Expect, IsolationTracker, Tracker, Values

FIELDS: tuple[str, ...] = tuple(FIELD_MACRO)
# A nominal point drawn in the envelope's box but in no regime (a corrected
# fuel flow the references do not span) is drawn again, up to this often:
# it would compare nothing but a status.
REDRAWS = 50
# At least this share of each phase's golden rows must be judged (status OK
# in the precision, so that their statistics, residuals and decisions are
# compared, not only their status); else codegen refuses: a bundle whose
# own healthy points the specification refuses (a whitening 1e-6 times the
# trained one made 756 of 758 rows INVALID_INPUT) would pass its parity
# test comparing no value.
MIN_JUDGED_SHARE = 0.5
__all__ = ["FIELDS", "MARGIN", "TOL", "Expect", "Row", "header", "reference", "sequences"]
UNKNOWN = "unknown"  # a phase id without a detector


@dataclass(frozen=True)
class Row:
    seq: int
    phase: str  # a PHASES name, or UNKNOWN (phase id FDI_N_PHASE_IDS)
    field: tuple[float, ...]  # float32 values, in FIELDS order
    relearn: bool = False  # fdi_relearn (PhaseDetector.relearn, every phase) before this row
    failed: str = ""  # a sensor declared failed before this row (fdi_sensor_out), "" none


def _f32(v: float) -> float:
    return float(np.float32(v))


class _Draw:
    """Snapshot fields for one phase: in the healthy envelope (``env``) or
    the widened one (``wide``). Fields the envelope does not bound are drawn
    in the models' own normalisation ranges (where they were trained)."""

    def __init__(self, d: PhaseDetector, rng: np.random.Generator) -> None:
        self.d, self.rng = d, rng
        ranges: dict[str, tuple[float, float]] = {}
        models = d.detection.fitted_models()
        models += d.isolator.fitted_models() if d.isolator is not None else []
        for m in models:
            for c, lo, hi in zip(m.inputs, m.lo, m.hi, strict=True):
                a0, b0 = ranges.get(c, (lo, hi))
                ranges[c] = (min(a0, lo), max(b0, hi))
        self.env = {**ranges, **{x.column: (x.lo, x.hi) for x in d.phase.envelope.bounds}}
        self.wide = {**ranges, **{x.column: (x.lo, x.hi) for x in d.envelope}}

    def point(self, box: dict[str, tuple[float, float]]) -> dict[str, float]:
        x = {}
        for c in FIELDS:
            lo, hi = box.get(c, (1.0, 1.0))
            x[c] = _f32(self.rng.uniform(lo, hi)) if hi > lo else _f32(lo)
        return x

    def nominal(self, n: int, shift_from: int) -> list[dict[str, float]]:
        """What the detection method watches as a healthy engine's, plus
        noise (its emitter's ``nominal``), shifted by three thresholds from
        row ``shift_from`` on."""
        d = self.d
        em = emit.detection(d)
        out = []
        for i in range(n):
            x = self.point(self.env)
            k = d.regime_of(x)
            for _ in range(REDRAWS):  # a point in no regime is judged by nothing
                if k >= 0:
                    break
                x = self.point(self.env)
                k = d.regime_of(x)
            if k >= 0:
                em.nominal(d, x, k, self.rng, 3.0 if i >= shift_from else 0.0)
            out.append(x)
        return out

    def random(self) -> dict[str, float]:
        """A point anywhere in the widened envelope (its emitter's ``scatter``)."""
        x = self.point(self.wide)
        k = self.d.regime_of(x)
        if k >= 0:
            emit.detection(self.d).scatter(self.d, x, k, self.rng)
        return x

    def in_regimes(self, n: int) -> list[dict[str, float]]:
        """``n`` healthy nominal rows, each in a regime box."""
        rows: list[dict[str, float]] = []
        for _ in range(20):  # rows out of every box are left out: a few draws suffice
            rows += [x for x in self.nominal(n, n) if self.d.regime_of(x) >= 0]
            if len(rows) >= n:
                break
        return rows[:n]


def _tracker(d: PhaseDetector) -> Any:
    """The phase's tracker (``part.Tracker``), None when it tracks nothing."""
    return getattr(d.phase, "tracker", None)


def _tracked(d: PhaseDetector, draw: _Draw) -> list[tuple[dict[str, float], str]]:
    """A tracked phase's life (issue 29), as (row, what comes before it:
    RELEARN, a sensor declared failed, or ""): an
    engine whose every sensor sits off its reference (a constant relative
    offset, growing slowly: deterioration) learnt while the tracker learns
    (``learn`` rows) and followed after; then the first signature's fault
    at 3 % (the phase isolating by signatures; else every sensor 1 % off)
    until detected and isolated; a relearn (a wash) and another offset
    learnt; then a 2 % bias of the first watched sensor, which persists
    until isolated (signatures: named, its size); when the tracker can, that
    sensor declared failed (``Row.failed``: ``fdi_sensor_out``), its reading
    NaN from then on, and the first signature's fault again, found by the
    sensors left."""
    from jetfdi_codegen import emit_signatures as sig

    learn = _tracker(d).learn
    win = max(d.windows)
    iso = d.tree.window if d.tree is not None and d.tree.isolates() else 0
    det = d.phase
    assert isinstance(det, ResidualVectorDetection)  # the method that tracks
    n_s = len(det.sensors)
    # the offset's size: per regime at most a few thresholds' worth of whitened residual
    a = float(np.sqrt(3.0 * d.thresholds[0] / win))
    scale = max(float(np.abs(unpack(r.whitening, n_s)).sum(axis=1).max()) for r in det.regimes)
    off = a / scale

    def healthy(n: int, size: float) -> list[dict[str, float]]:
        rows = draw.in_regimes(n)
        for q, x in enumerate(rows):
            drift = size * (1.0 + q / (4.0 * learn))
            for i, c in enumerate(det.sensors):
                x[c] = _f32(x[c] * (1.0 + drift * (1.0 if i % 2 == 0 else -0.5)))
        return rows

    def event(faults: dict[int, float], bias: tuple[int, float] | None) -> list[dict[str, float]]:
        rows = draw.in_regimes(win + iso + 10)
        if iso and emit.isolation(d) is sig:
            return sig._moved(d, rows, 0, faults, bias)
        for x in rows:
            for i, c in enumerate(det.sensors):
                if bias is None or i == bias[0]:
                    x[c] = _f32(x[c] * (1.01 if bias is None else 1.0 + bias[1] / 100.0))
        return rows

    first = [*healthy(learn + 2 * win, off), *event({0: 3.0}, None)]
    second = [*healthy(learn + 2 * win, 1.5 * off), *event({}, (0, 2.0))]
    out = [(x, "") for x in first] + [(x, RELEARN if j == 0 else "") for j, x in enumerate(second)]
    if _tracker(d).out_thresholds:
        third = [*healthy(2 * win, 1.5 * off), *event({0: 3.0}, None)]
        for x in third:
            x[det.sensors[0]] = math.nan  # not read once declared failed
        out += [(x, det.sensors[0] if j == 0 else "") for j, x in enumerate(third)]
    return out


RELEARN = "relearn"  # _tracked's mark of a row fdi_relearn comes before


def _small_fault(d: PhaseDetector, draw: _Draw) -> list[dict[str, float]]:
    """A tracked phase's matched test alone (its path in the parity): the
    tracker's learning, healthy rows, then the first signature's fault at
    the middle of the severities (of a geometric grid) at which the matched
    test alarms and the scan does not, on some row; none when no severity
    does (a scan that alarms on healthy rows: ``reference`` then asks it
    of another phase)."""
    from jetfdi_codegen import emit_signatures as sig

    learn = _tracker(d).learn
    win = max(d.windows)
    base = draw.in_regimes(learn + 2 * win + 12)
    found = []
    for s_pct in np.geomspace(1e-4, 10.0, 41):
        rows = sig._moved(d, [dict(x) for x in base], learn + 2 * win, {0: float(s_pct)}, None)
        st = d.new_state()
        if any(_matched_alone(d, d.step(st, x)) for x in rows):
            found.append(rows)
    return found[len(found) // 2] if found else []


def sequences(b: Bundle, seed: int = 0, data: Sequence[Mapping[str, Any]] = ()) -> list[Row]:
    """The golden inputs (see the module docstring)."""
    rng = np.random.default_rng(seed)
    det = Detector(b)
    rows: list[Row] = []
    seq = 0
    for name, d in det.phases.items():
        draw = _Draw(d, rng)
        win = max(d.windows)
        iso = d.tree.window if d.tree is not None else 0
        n_nom = 2 * win + iso + 20
        tracker = _tracker(d)
        learn = tracker.learn if tracker is not None else 0
        first = len(rows)
        for x in draw.nominal(n_nom, win + 5):
            rows.append(Row(seq, name, tuple(x[c] for c in FIELDS)))
        seq += 1
        for _ in range(2 * win + iso):
            x = draw.random()
            rows.append(Row(seq, name, tuple(x[c] for c in FIELDS)))
        seq += 1
        good = draw.nominal(n_nom, win + 5)
        bad: list[tuple[str, dict[str, float]]] = []
        for c in d.columns:  # non-finite, and finite but implausible (EGT 0 K)
            for v in (math.nan, math.inf, -math.inf, _f32(PLAUSIBLE[c][0] - 100.0)):
                x = dict(good[0])
                x[c] = v
                bad.append((name, x))
        for c, (lo, hi) in draw.wide.items():
            for v in (lo - (hi - lo + 1.0), hi + (hi - lo + 1.0)):
                x = dict(good[0])
                x[c] = _f32(v)
                bad.append((name, x))
        bad.append((UNKNOWN, dict(good[0])))
        for other in PHASES:
            if other not in det.phases:
                bad.append((other, dict(good[0])))
        for box in d.boxes:  # exactly on each finite box edge
            for bd in box.bounds:
                for v in (bd.lo, bd.hi):
                    if math.isfinite(v):
                        x = dict(good[len(bad) % len(good)])
                        x[bd.column] = _f32(v)
                        bad.append((name, x))
        gi = 0
        for j, (ph, x) in enumerate(bad):
            rows.append(Row(seq, ph, tuple(x[c] for c in FIELDS)))
            if j % 2 == 1 and gi < len(good):
                rows.append(Row(seq, name, tuple(good[gi][c] for c in FIELDS)))
                gi += 1
        rows.extend(Row(seq, name, tuple(x[c] for c in FIELDS)) for x in good[gi:])
        seq += 1
        iso_em = emit.isolation(d)
        for xs in iso_em.golden_sequences(d, draw.nominal, n_nom, win + 5) if iso_em else []:
            rows.extend(Row(seq, name, tuple(x[c] for c in FIELDS)) for x in xs)
            seq += 1
        if tracker is not None:  # each sequence learns first; then the tracked life
            rows[first:] = _learnt_first(rows[first:], name, draw, learn)
            rows.extend(Row(seq, name, tuple(x[c] for c in FIELDS), mark == RELEARN,
                            mark if mark not in ("", RELEARN) else "")
                        for x, mark in _tracked(d, draw))  # fmt: skip
            seq += 1
            if getattr(d.detection, "matched", None) is not None and emit.isolation(d) is not None:
                rows.extend(
                    Row(seq, name, tuple(x[c] for c in FIELDS)) for x in _small_fault(d, draw)
                )
                seq += 1
        mine = [r for r in data if r.get("phase") == name]
        if mine:
            for r in mine:
                rows.append(Row(seq, name, tuple(_f32(float(r.get(c, 1.0))) for c in FIELDS)))
            seq += 1
    return rows


def _learnt_first(rows: list[Row], phase: str, draw: _Draw, learn: int) -> list[Row]:
    """Each sequence of ``rows`` after ``learn`` healthy rows of ``phase``
    (a tracked phase learns its baseline from them)."""
    out: list[Row] = []
    for s in dict.fromkeys(r.seq for r in rows):
        lead = draw.in_regimes(learn)
        out += [Row(s, phase, tuple(x[c] for c in FIELDS)) for x in lead]
        out += [r for r in rows if r.seq == s]
    return out


def check_judged(rows: Sequence[Row], expects: Sequence[Expect], real: type) -> None:
    """Refuse golden vectors that would compare too little (MIN_JUDGED_SHARE
    of each phase's rows judged), one line naming the phase and the count."""
    for phase in dict.fromkeys(r.phase for r in rows if r.phase != UNKNOWN):
        mine = [
            e
            for r, e in zip(rows, expects, strict=True)
            if r.phase == phase and e.status != Status.UNKNOWN_PHASE  # a phase it does not detect
        ]
        if not mine:
            continue
        judged = sum(e.status == Status.OK for e in mine)
        if judged < MIN_JUDGED_SHARE * len(mine):
            top = Counter(Status(e.status).name for e in mine if e.status != Status.OK)
            raise CodegenError(
                f"golden vectors: {judged} of {len(mine)} {phase} rows judged in "
                f"{np.dtype(real).name} (the rest {', '.join(top)}), fewer than "
                f"{100 * MIN_JUDGED_SHARE:g} %: the parity test would compare almost no value"
            )


def reference(b: Bundle, rows: Sequence[Row], real: type, sz: Sizes) -> list[Expect]:
    """``Detector.step`` in precision ``real`` over ``rows``, a fresh state
    at each new sequence."""
    det = Detector(b, real)
    D = sz.max_depth
    out: list[Expect] = []
    states = det.new_states()
    seq = -1
    trackers: dict[str, Tracker] = {}
    iso_trackers: dict[str, IsolationTracker] = {}
    phases = dict(det.phases)  # each phase's detector now (a sensor declared failed: its own)
    alone: dict[str, int] = {}  # per phase the rows its matched test alone alarms on
    for row in rows:
        if row.seq != seq:
            states, seq = det.new_states(), row.seq
            phases = dict(det.phases)
            trackers = {p: emit.detection(d).tracker(d) for p, d in det.phases.items()}
            iso_trackers = {
                p: em.iso_tracker(d)
                for p, d in det.phases.items()
                if (em := emit.isolation(d)) is not None
            }
        if row.relearn:  # fdi_relearn: every phase, every sensor read again
            phases = dict(det.phases)
            for p, d in phases.items():
                d.relearn(states[p])
        if row.failed:  # fdi_sensor_out: every phase that watches it
            for p, d in phases.items():
                if row.failed in getattr(d.phase, "sensors", ()):
                    phases[p] = d.sensor_out(row.failed, states[p])
        snap = dict(zip(FIELDS, row.field, strict=True))
        d_now = phases.get(row.phase)
        res = d_now.step(states[row.phase], snap) if d_now else det.step(states, row.phase, snap)
        e = Expect(int(res.status), res.regime, int(res.alarm), int(res.detected),
                   int(res.isolation is not None), 0, 0, 0, res.collected,
                   Values.zero(sz.max_variants, sz.max_sensors),
                   [0] * D, [0.0] * D, [0.0] * D)  # fmt: skip
        tracked = states[row.phase].detection if row.phase in states else None
        if isinstance(tracked, TrackedState):  # fdi_baseline after the row
            pad = [0.0] * (sz.max_sensors - len(tracked.base))
            e.base = [float(v) for v in tracked.base] + pad
            e.start = [float(v) for v in tracked.start or [0.0] * len(tracked.base)] + pad
            e.inputs = [float(v) for v in tracked.inputs]
            e.inputs += [0.0] * (sz.max_rv_inputs - len(e.inputs))
        if res.status == Status.OK and d_now is not None and _matched_alone(d_now, res):
            alone[row.phase] = alone.get(row.phase, 0) + 1
        if res.status == Status.OK:
            e.learning = int(res.learning)
            trackers[row.phase].values(res, snap, e.detection)
            e.near = e.detection.near
            it = iso_trackers.get(row.phase)
            if it is not None:
                it.observe(res, snap)
                if res.isolation is not None:
                    it.expect(res.isolation, e)
        out.append(e)
    # every path compared: the matched test's alarm alone too (in a phase whose scan
    # leaves it room: a fixture's may alarm on every healthy row)
    with_matched = [p for p, d in det.phases.items() if getattr(d.detection, "matched", None)]
    if with_matched and not any(alone.get(p) for p in with_matched):
        raise CodegenError(f"{', '.join(with_matched)}: no golden row where the matched test "
                           "alarms alone")  # fmt: skip
    return out


def _matched_alone(d: PhaseDetector, res: StepResult) -> bool:
    """A row the matched test alarms on and the scan does not."""
    st = res.statistic[0] if res.statistic else None
    return bool(res.alarm and res.matched is not None and st is not None
                and not st > d.detection.thresholds[0])  # fmt: skip


def _lit(v: float, real: type) -> str:
    if math.isnan(v):
        return "NAN"
    if math.isinf(v):
        return "INFINITY" if v > 0 else "-INFINITY"
    if real is np.float32:
        with np.errstate(over="ignore"):
            s = str(np.float32(v))
        if s in ("inf", "-inf"):
            return "INFINITY" if v > 0 else "-INFINITY"
        return (s if ("." in s or "e" in s) else s + ".0") + "f"
    s = repr(float(v))
    return s if ("." in s or "e" in s) else s + ".0"


def _arr(vals: Sequence[float], real: type) -> str:
    return "{" + ", ".join(_lit(v, real) for v in vals) + "}"


def _iarr(vals: Sequence[int]) -> str:
    return "{" + ", ".join(str(v) for v in vals) + "}"


def header(b: Bundle, rows: Sequence[Row], sz: Sizes, banner: str) -> str:
    """``fdi_golden.h``: the inputs once, the expected outputs per precision
    (and, when a phase tracks, its baseline after each row: FDI_GOLDEN_BASELINE)."""
    ph_id = {p: i for i, p in enumerate(PHASES)}
    tracks = any(getattr(p, "tracker", None) is not None for p in b.phases)
    out = [
        banner,
        "#ifndef FDI_GOLDEN_H",
        "#define FDI_GOLDEN_H",
        "",
        '#include "fdi.h"',
        "",
        "#include <math.h>",
        "",
        f"#define FDI_GOLDEN_ROWS {len(rows)}",
        f"#define FDI_GOLDEN_SEQUENCES {len({r.seq for r in rows})}",
        f"#define FDI_GOLDEN_TOL {TOL!r}  /* relative parity of values */",
        f"#define FDI_GOLDEN_MARGIN {MARGIN!r}  /* decisions this near a threshold may differ */",
        f"#define FDI_GOLDEN_BASELINE {int(tracks)}  /* 1: each row's tracked baseline too */",
        "",
        "typedef struct {",
        "    uint16_t seq; /* a new sequence starts from fdi_init */",
        "    uint8_t relearn; /* 1: fdi_relearn before this row */",
        "    uint8_t failed; /* 1 + the fdi_field declared failed before it (fdi_sensor_out) */",
        "    int32_t phase;",
        "    float field[FDI_N_FIELDS];",
        "} fdi_golden_input;",
        "",
        "typedef struct {",
        "    uint8_t status, alarm, detected, isolated, fault, path_len, near;",
        "    int8_t regime;",
        "    uint16_t collected;",
        "    uint8_t ready[FDI_MAX_VARIANTS], variant_alarm[FDI_MAX_VARIANTS];",
        "    fdi_real residual[FDI_MAX_VARIANTS], residual_tol[FDI_MAX_VARIANTS];",
        "    fdi_real statistic[FDI_MAX_VARIANTS], statistic_tol[FDI_MAX_VARIANTS];",
        "    fdi_real contributions[FDI_MAX_SENSORS], contributions_tol[FDI_MAX_SENSORS];",
        "    uint8_t path[FDI_MAX_DEPTH];",
        "    fdi_real means[FDI_MAX_DEPTH], means_tol[FDI_MAX_DEPTH];",
        "    uint8_t unknown, group, sensor; /* signatures */",
        "    uint8_t learning; /* a tracked phase learning its baseline */",
        "    fdi_real severity, severity_tol, margin, margin_tol;",
        *(
            [
                "    /* the row's phase's baseline after it (fdi_baseline), when tracked */",
                "    fdi_real base[FDI_MAX_SENSORS], start[FDI_MAX_SENSORS];",
                "    fdi_real inputs[FDI_MAX_RV_INPUTS];",
            ]
            if tracks
            else []
        ),
        "} fdi_golden_expect;",
        "",
        "static const fdi_golden_input fdi_golden_in[FDI_GOLDEN_ROWS] = {",
    ]
    for r in rows:
        pid = ph_id.get(r.phase, len(PHASES))
        failed = 1 + FIELDS.index(r.failed) if r.failed else 0
        out.append(
            f"    {{{r.seq}u, {int(r.relearn)}u, {failed}u, {pid}, {_arr(r.field, np.float32)}}},"
        )
    out.append("};")
    out.append("")
    for real, guard in ((np.float64, "#ifdef FDI_DOUBLE"), (np.float32, "#else")):
        out.append(guard)
        out.append("static const fdi_golden_expect fdi_golden_out[FDI_GOLDEN_ROWS] = {")
        expects = reference(b, rows, real, sz)
        check_judged(rows, expects, real)
        for e in expects:
            v = e.detection
            out.append(
                f"    {{{e.status}u, {e.alarm}u, {e.detected}u, {e.isolated}u, {e.fault}u, "
                f"{e.path_len}u, {e.near}u, {e.regime}, {e.collected}u, {_iarr(v.ready)}, "
                f"{_iarr(v.variant_alarm)}, "
                f"{_arr(v.residual, real)}, {_arr(v.residual_tol, real)}, "
                f"{_arr(v.statistic, real)}, {_arr(v.statistic_tol, real)}, "
                f"{_arr(v.contributions, real)}, {_arr(v.contributions_tol, real)}, "
                f"{_iarr(e.path)}, {_arr(e.means, real)}, {_arr(e.means_tol, real)}, "
                f"{e.unknown}u, {e.group}u, {e.sensor}u, {e.learning}u, "
                f"{_lit(e.severity, real)}, "
                f"{_lit(e.severity_tol, real)}, {_lit(e.margin, real)}, "
                f"{_lit(e.margin_tol, real)}"
                + (
                    f", {_arr(e.base or [0.0] * sz.max_sensors, real)}, "
                    f"{_arr(e.start or [0.0] * sz.max_sensors, real)}, "
                    f"{_arr(e.inputs or [0.0] * sz.max_rv_inputs, real)}"
                    if tracks
                    else ""
                )
                + "},"
            )
        out.append("};")
    out += ["#endif", "", "#endif /* FDI_GOLDEN_H */", ""]
    return "\n".join(out)
