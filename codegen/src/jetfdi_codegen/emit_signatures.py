"""Isolation method ``signatures`` as C (issue 16; the specification's
steps 7 and 9, ``jetfdi.methods.signatures.spec``, libfdi's
``fdi_signatures_*``): no functions, only tables: the references' inputs'
normalisation, each signature's coefficients (fault x sensor x [1,
inputs]), its fault and ambiguity group, the input biases' signatures
(laid out alike) and, on a tracked phase, their inputs' fields (what a
persistent bias of one is named as, issue 29), the window, the "unknown"
bound, the confirm floor and the alternatives' share, in one
``fdi_signatures`` table; in fdi_model.h
the persistence share (``SENSOR_PERSISTENCE``). Satisfies
``jetfdi_codegen.method.Emitter``."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from jetfdi.bundle import FAULT_NAMES, PhaseSignatures, ResidualVectorDetection
from jetfdi.detector import PhaseDetector, StepResult
from jetfdi.methods.signatures.spec import SENSOR_PERSISTENCE, UNKNOWN_REASONS, SignaturesSpec
from jetfdi.methods.signatures.spec import UNKNOWN as UNKNOWN_FAULT
from jetfdi.model import ExplicitModel
from jetfdi.normalisation import span
from jetfdi.status import VALUE_LIMIT

from jetfdi_codegen.c_expr import (
    FIELD_MACRO,
    CodegenError,
    c_list,
    fault_enum,
    literal,
    real_table,
)
from jetfdi_codegen.method import TOL, Expect

METHOD = "signatures"
ID = "FDI_ISOLATION_SIGNATURES"  # fdi_phase_model.isolation
MEMBER = "signatures"  # fdi_phase_model's pointer to the table


def _part(d: PhaseDetector) -> PhaseSignatures:
    assert isinstance(d.tree, PhaseSignatures)
    return d.tree


def _det(d: PhaseDetector) -> ResidualVectorDetection:
    p = d.phase
    if not isinstance(p, ResidualVectorDetection):
        raise CodegenError(f"{p.phase}: signatures need the residual_vector detector")
    return p


def _spans(p: PhaseSignatures) -> list[float]:
    return [float(v) for v in span(np.asarray(p.lo), np.asarray(p.hi))]


def _tracked(d: PhaseDetector) -> bool:
    """The phase's detection tracks its baseline: its isolation names a
    persistent bias (``SignaturesSpec.names_sensors``)."""
    return getattr(_det(d), "tracker", None) is not None


def sums(d: PhaseDetector) -> int:
    """The isolation window's sums: u, then per regime [1, inputs], then a
    tracked phase's |u|^2 (``SignaturesSpec.width``: the persistence test;
    an untracked phase never reads it, libfdi does not keep it)."""
    n = len(_det(d).sensors) + len(_det(d).regimes) * (1 + len(_part(d).lo))
    return n + 1 if _tracked(d) else n


def uses(parts: list[PhaseDetector]) -> list[str]:
    """fdi_model.h (every model: libfdi's #if reads them): the share of the
    window's |u|^2 that a sensor bias's window mean must keep to be named
    (``jetfdi.methods.signatures.spec.SENSOR_PERSISTENCE``), and whether a
    phase of this method has ambiguity groups."""
    groups = any(_part(d).ambiguity for d in parts)
    return [
        "/* signatures: a bias is named (its sensor, its size) when W |u_bar|^2 >= this",
        " * share of the window's sum of |u|^2 (it persists over the window). */",
        f"#define FDI_SIG_PERSISTENCE {literal(SENSOR_PERSISTENCE)}",
        "/* A phase has ambiguity groups (1): libfdi compiles their tables and tests. */",
        f"#define FDI_USES_SIG_GROUPS {int(groups)}",
    ]


def models(d: PhaseDetector) -> list[ExplicitModel]:
    return []


def numbers(d: PhaseDetector) -> list[float]:
    p = _part(d)
    coef = [c for s in p.signatures for row in s.coef for c in row]
    bias = [c for s in p.input_biases for row in s.coef for c in row]
    return [
        *p.lo, *_spans(p), *coef, *_shares(p, p.unknown_share), p.unknown_floor, *bias,
        p.confirm_floor, *_shares(p, p.alternative_share),
    ]  # fmt: skip


def _shares(p: PhaseSignatures, shares: tuple[float, ...]) -> list[float]:
    """Per signature (a part built without them: 1 each, as the spec takes it)."""
    return list(shares) if shares else [1.0] * len(p.signatures)


def sizes(d: PhaseDetector) -> dict[str, int]:
    return {"max_isolation_window": _part(d).window, "max_sig_sums": sums(d)}


def limits(d: PhaseDetector) -> list[tuple[str, int, int]]:
    p = _part(d)
    return [
        ("isolation window", p.window, 65535),
        ("signatures", len(p.signatures), 255),
        ("input biases", len(p.input_biases), 255),
        ("ambiguity groups", len(p.ambiguity), 254),
    ]


def defines(d: PhaseDetector) -> list[str]:
    up = d.phase.phase.upper()
    p = _part(d)
    return [
        f"#define FDI_{up}_SIGNATURES {len(p.signatures)}",
        f"#define FDI_{up}_ISOLATION_WINDOW {p.window}",
    ]


def functions(d: PhaseDetector) -> list[str]:
    return []


def tables(d: PhaseDetector) -> tuple[list[str], str]:
    ph = d.phase.phase
    p = _part(d)
    group = {f: k + 1 for k, g in enumerate(p.ambiguity) for f in g}
    at = f"{ph}_sig"
    coef = [c for s in p.signatures for row in s.coef for c in row]
    norm = (
        [
            *real_table(f"{at}_lo", list(p.lo), f"{ph}: per reference input its min"),
            *real_table(f"{at}_span", _spans(p), f"{ph}: per reference input its span"),
        ]
        if p.lo
        else []  # constant signatures: no inputs
    )
    out = [
        *norm,
        *real_table(
            f"{at}_coef", coef, f"{ph}: [(signature * sensors + sensor) * (1 + inputs) + j]"
        ),
        f"/* {ph}: per signature its fault (and 1 + its ambiguity group, 0: none) */",
        f"static const uint8_t {at}_fault[] = {{",
        *c_list([fault_enum(s.fault) for s in p.signatures]),
        "};",
        *(
            [
                f"static const uint8_t {at}_group[] = {{",
                *c_list([f"{group.get(s.fault, 0)}u" for s in p.signatures]),
                "};",
            ]
            if group
            else []  # none: NULL (and no member unless a phase has some, FDI_USES_SIG_GROUPS)
        ),
        *real_table(
            f"{at}_unknown_share", _shares(p, p.unknown_share),
            f"{ph}: per signature the share of window |u|^2 it may leave unexplained",
        ),
        *real_table(
            f"{at}_alternative_share", _shares(p, p.alternative_share),
            f"{ph}: per signature the share of window |u|^2 an alternative must gain",
        ),
    ]  # fmt: skip
    bias = [c for s in p.input_biases for row in s.coef for c in row]
    if bias:
        names = ", ".join(s.fault for s in p.input_biases)
        out += real_table(f"{at}_bias", bias, f"{ph}: input biases ({names}), laid out as coef")
    fields = bool(bias) and _tracked(d)  # what a tracked phase's persistent input bias is named
    if fields:
        out += [
            f"/* {ph}: per input bias its input's field (what a persistent one is named as) */",
            f"static const uint8_t {at}_bias_field[] = {{",
            *c_list([FIELD_MACRO[s.fault] for s in p.input_biases]),
            "};",
        ]
    name = f"{ph}_signatures"
    out += [
        f"/* {ph}: isolation method signatures */",
        f"static const fdi_signatures {name} = {{",
        f"    .lo = {f'{at}_lo' if p.lo else 'NULL'},",
        f"    .span = {f'{at}_span' if p.lo else 'NULL'},",
        f"    .coef = {at}_coef,",
        f"    .fault = {at}_fault,",
        *([f"    .group = {at}_group,"] if group else []),
        f"    .n_signatures = {len(p.signatures)}u,",
        f"    .n_inputs = {len(p.lo)}u,",
        f"    .window = {p.window}u,",
        f"    .unknown_share = {at}_unknown_share,",
        f"    .unknown_floor = {literal(p.unknown_floor)},",
        f"    .bias_coef = {f'{at}_bias' if bias else 'NULL'},",
        *([f"    .bias_field = {at}_bias_field,"] if fields else []),
        f"    .n_input_biases = {len(p.input_biases)}u,",
        f"    .confirm_floor = {literal(p.confirm_floor)},",
        f"    .alternative_share = {at}_alternative_share,",
        "};",
    ]
    return out, name


# ---- golden vectors (``jetfdi_codegen.golden``) ------------------------------------------
def golden_sequences(
    d: PhaseDetector,
    nominal: Callable[[int, int], list[dict[str, float]]],
    n: int,
    onset: int,
) -> list[list[dict[str, float]]]:
    """A fault, two faults at once and a sensor bias: healthy rows moved, from
    row ``onset`` on, as the part's own signatures say, so the walk names a
    fault and answers each alternative; each other signature's fault, so
    every signature's emitted constants (fault, group, unknown and
    alternative shares) decide some row; and a glitch then a fault
    (``_glitch_then_fault``)."""
    n_sig = len(_part(d).signatures)
    two = {0: 3.0, 1: 3.0} if n_sig > 1 else {0: 6.0}
    each = [({f: 3.0}, None) for f in range(1, n_sig)]  # every signature's own constants
    return [
        *(
            _moved(d, nominal(n, n), onset, faults, bias)
            for faults, bias in (({0: 3.0}, None), (two, None), ({}, (0, 2.0)), *each)
        ),
        _glitch_then_fault(d, nominal),
        *(_near_the_floors(d, nominal, seed) for seed in range(FLOOR_SEQUENCES)),
    ]


FLOOR_SEQUENCES = 4  # sequences of windows near the walk's floors, per phase
FLOOR_SEVERITIES = (0.0, 0.3, 0.6, 1.0)  # % of a signature's fault in each of their windows


def _near_the_floors(
    d: PhaseDetector, nominal: Callable[[int, int], list[dict[str, float]]], seed: int
) -> list[dict[str, float]]:
    """Windows whose decision turns on the walk's floors and shares (the
    confirm and unknown floors, each signature's shares): quiet rows that
    fill the detection window, then per window one row that alarms (it opens
    the window, re-armed after an unknown) and healthy-level whitened noise
    (1, as the healthy rows' own) with a small fault of one signature, so
    W |u|^2, W (|u|^2 - r) and W r land near the floors."""
    from jetfdi_codegen import emit_residual_vector as rv  # its rows by whitened residual

    part, det = _part(d), _det(d)
    rng = np.random.default_rng(1000 + seed)
    iso, win, n_s = part.window, max(d.windows), len(det.sensors)
    spike = float(np.sqrt(3.0 * det.threshold * det.window / n_s))
    n = win + len(FLOOR_SEVERITIES) * iso
    rows: list[dict[str, float]] = []
    for _ in range(20):
        rows += [x for x in nominal(n, n) if d.regime_of(x) >= 0]
        if len(rows) >= n:
            break
    rows = rows[:n]
    for b, s_pct in enumerate(FLOOR_SEVERITIES):
        at = win - 1 + b * iso
        block = rows[at : at + iso]
        for j, x in enumerate(block):
            u = np.full(n_s, spike) if j == 0 else rng.normal(0.0, 1.0, n_s)
            rv._set(d, x, d.regime_of(x), u)
        f = (seed * len(FLOOR_SEVERITIES) + b) % len(part.signatures)
        _moved(d, block, 1, {f: s_pct}, None)
    # last, a row whose whitened residual is beyond VALUE_LIMIT (refused, where
    # its sensors stay plausible: MODEL_NONFINITE)
    x = dict(rows[-1])
    u = np.zeros(n_s)
    u[seed % n_s] = 2.0 * VALUE_LIMIT
    rv._set(d, x, d.regime_of(x), u)
    return [*rows, x]


GLITCH_ROWS = 3  # a sensor glitch's length, in snapshots
GLITCH = 0.05  # its size: 5 % of the reading


def _glitch_then_fault(
    d: PhaseDetector, nominal: Callable[[int, int], list[dict[str, float]]]
) -> list[dict[str, float]]:
    """Healthy rows (each in a regime box), a 3-snapshot glitch of EGT (the
    first watched sensor if EGT is not), healthy rows long enough for the
    glitch's window to be walked ("unknown": a sensor bias) and to leave the
    detection window, then the first signature's fault at 3 % to the end:
    the isolation re-arms and names it (``Isolation.settled``)."""
    iso, win = _part(d).window, max(d.windows)
    start = 10
    onset = start + GLITCH_ROWS + iso + win + 10
    n = onset + iso + 10
    rows: list[dict[str, float]] = []
    for _ in range(20):  # rows out of every box are left out: a few draws suffice
        rows += [x for x in nominal(n, n) if d.regime_of(x) >= 0]
        if len(rows) >= n:
            break
    rows = rows[:n]
    sensors = _det(d).sensors
    c = "T_lpt_K" if "T_lpt_K" in sensors else sensors[0]
    for x in rows[start : start + GLITCH_ROWS]:
        x[c] = float(np.float32(x[c] * (1.0 + GLITCH)))
    return _moved(d, rows, onset, {0: 3.0}, None)


def _moved(
    d: PhaseDetector,
    out: list[dict[str, float]],
    onset: int,
    faults: Mapping[int, float],
    bias: tuple[int, float] | None,
) -> list[dict[str, float]]:
    """``out`` with, from row ``onset`` on, the watched sensors moved as the
    signatures say for ``faults`` (signature index: severity %) and one sensor
    biased (``bias``: its index, %)."""
    part, det = _part(d), _det(d)
    spec = SignaturesSpec(part, np.float64, det)
    for x in out[onset:]:
        if d.regime_of(x) < 0:
            continue
        z = np.concatenate([[1.0], spec.normalised_inputs(x)])
        e = np.zeros(len(det.sensors))
        for f, s_pct in faults.items():
            e += s_pct * (np.asarray(part.signatures[f].coef) @ z)
        if bias is not None:
            e[bias[0]] += bias[1] / 100.0
        for i, c in enumerate(det.sensors):
            x[c] = float(np.float32(x[c] * (1.0 + float(e[i]))))
    return out


class _Tracker:
    """Nothing to remember: a signatures result carries its own figures."""

    def __init__(self, part: PhaseSignatures, named: tuple[str, ...]) -> None:
        self.part = part
        self.named = named

    def observe(self, res: StepResult, snap: Mapping[str, float]) -> None:
        pass

    def expect(self, iso: Any, e: Expect) -> None:
        _expect(self.part, self.named, iso, e)


def iso_tracker(d: PhaseDetector) -> _Tracker:
    part = _part(d)
    return _Tracker(part, SignaturesSpec(part, np.float64, _det(d)).named_sensors)


def _expect(part: PhaseSignatures, named: tuple[str, ...], iso: Any, e: Expect) -> None:
    """A signatures decision as libfdi reports it: the signature chosen
    (path: past the signatures, n_signatures + the index of the sensor
    named, ``SignaturesSpec.named_sensors``), the share of |u|^2 it leaves
    (means), the fault (none when unknown or a sensor is named), its group,
    the sensor named (1 + its snapshot field, 0 none), severity and margin.
    The walk uses no libm call: the tolerances are for the order of
    operations alone."""
    best = iso.path[0]
    n_sig = len(part.faults)
    sensor = best >= n_sig  # a persistent bias named (issue 29)
    unknown = iso.fault == UNKNOWN_FAULT
    e.fault = 0 if unknown or sensor else FAULT_NAMES.index(part.faults[best]) + 1
    group = {f: k + 1 for k, g in enumerate(part.ambiguity) for f in g}
    e.unknown = UNKNOWN_REASONS.index(iso.unknown) if unknown else 0
    e.group = 0 if unknown or sensor else group.get(part.faults[best], 0)
    if sensor:
        assert iso.fault == named[best - n_sig], (iso, named)
        e.sensor = 1 + list(FIELD_MACRO).index(iso.fault)
    e.path_len = 1
    e.path[0] = best
    e.means[0] = iso.means[0]
    e.means_tol[0] = TOL * (1.0 + abs(iso.means[0]))
    e.severity = float(iso.severity_pct)
    e.severity_tol = TOL * (1.0 + abs(e.severity))
    e.margin = float(iso.margin)
    e.margin_tol = TOL * (1.0 + abs(e.margin))
