"""Detection method ``residual_vector`` as C (issue 15; the specification's
steps 4-6, ``jetfdi.methods.residual_vector.spec``, libfdi's
``fdi_residual_vector_*``): no formula functions, only tables, which
libfdi's block evaluates: per regime the inputs' normalisation, each term's
factors, the weights (sensor x term), each sensor's level and the whitening
factor (packed lower triangle); per phase the input and sensor fields, the
window, the threshold and a tracked phase's tracker (``learn``, ``gain``;
issue 29), in one ``fdi_residual_vector`` table; and its golden inputs and
values. Satisfies ``jetfdi_codegen.method.DetectionEmitter``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt
from jetfdi import corrected
from jetfdi.detector import PhaseDetector, StepResult
from jetfdi.methods.residual_vector.part import RegimeReference, ResidualVectorDetection
from jetfdi.methods.residual_vector.spec import unpack
from jetfdi.model import ExplicitModel
from jetfdi.normalisation import span

from jetfdi_codegen.c_expr import FIELD_MACRO, CodegenError, c_list, literal, real_table
from jetfdi_codegen.method import MARGIN, TOL, Values

METHOD = "residual_vector"
ID = "FDI_DETECTION_RESIDUAL_VECTOR"  # fdi_phase_model.detection
MEMBER = "residual_vector"  # fdi_phase_model's pointer to the table
DEGREE = 3  # FDI_RV_DEGREE (fdi_model.h): factors per term in the tables
Array = npt.NDArray[np.float64]


def _part(d: PhaseDetector) -> ResidualVectorDetection:
    p = d.phase
    assert isinstance(p, ResidualVectorDetection)
    return p


def _spans(reg: RegimeReference) -> list[float]:
    """As the specification: computed in double (``normalisation.span``),
    rounded to fdi_real by the literal."""
    return [float(v) for v in span(np.asarray(reg.lo), np.asarray(reg.hi))]


def factors(term: tuple[int, ...], n_inputs: int) -> list[int]:
    """A term's factors: each input index as often as its exponent, in
    input order (the specification's repeated multiplication), then
    ``n_inputs`` (the factor 1) up to ``DEGREE``."""
    out = [i for i, e in enumerate(term) for _ in range(e)]
    if len(out) > DEGREE:
        raise CodegenError(f"a term of degree {len(out)} beyond the runtime's {DEGREE}")
    return out + [n_inputs] * (DEGREE - len(out))


def models(d: PhaseDetector) -> list[ExplicitModel]:
    return []  # no formula: the block evaluates the tables


def numbers(d: PhaseDetector) -> list[float]:
    p = _part(d)
    t = p.tracker
    out = [p.threshold, *([t.gain, *t.out_thresholds] if t is not None else [])]
    if t is not None and t.matched is not None:
        out += [t.matched.threshold, *(v for r in t.matched.directions for v in r)]
    for reg in p.regimes:
        out += [*reg.lo, *_spans(reg), *reg.level, *reg.whitening]
        out += [w for row in reg.weights for w in row]
    return out


def sizes(d: PhaseDetector) -> dict[str, int]:
    p = _part(d)
    return {
        "max_variants": 1,
        "max_sensors": len(p.sensors),
        "max_rv_window": p.window,
        "max_rv_inputs": len(p.basis_inputs),
        "max_rv_terms": max(len(r.terms) for r in p.regimes),
    }


def limits(d: PhaseDetector) -> list[tuple[str, int, int]]:
    # uint8_t counts and factor indices (n_inputs is the factor 1), uint16_t
    # window, ring indices and table offsets
    p = _part(d)
    terms = max(len(r.terms) for r in p.regimes)
    degree = max(sum(t) for r in p.regimes for t in r.terms)
    m = p.tracker.matched if p.tracker is not None else None
    return [
        ("residual_vector inputs", len(p.basis_inputs), 255),
        ("residual_vector sensors", len(p.sensors), 255),
        ("residual_vector terms", terms, 255),
        ("residual_vector weights per regime", terms * len(p.sensors), 65535),
        ("detection window", p.window, 65535),
        ("residual_vector tracker's learning", p.tracker.learn if p.tracker else 0, 65535),
        ("residual_vector matched faults", len(m.faults) if m is not None else 0, 255),
        ("residual_vector matched window", m.window if m is not None else 0, 255),
        ("residual_vector term degree", degree, DEGREE),
    ]


def uses(parts: list[PhaseDetector]) -> list[str]:
    """fdi_model.h: which of its statistics and its references' inputs the
    phases of this method use (1) or not (0); libfdi compiles only those."""
    ps = [_part(d) for d in parts]
    scan = any(p.statistic == "scan" for p in ps)
    window = any(p.statistic != "scan" for p in ps)
    corrected = any(p.correction == "standard-day" for p in ps)
    measured = any(p.correction != "standard-day" for p in ps)
    tracked = any(p.tracker is not None for p in ps)
    return [
        "/* residual_vector's statistics the phases use (1) or not (0), the scan and the",
        " * window's sum, and its references' inputs, measured fields or standard-day",
        " * corrected ones: libfdi compiles only those. */",
        f"#define FDI_USES_RV_SCAN {int(scan)}",
        f"#define FDI_USES_RV_WINDOW_SUM {int(window)}",
        f"#define FDI_USES_RV_MEASURED {int(measured)}",
        f"#define FDI_USES_RV_CORRECTED {int(corrected)}",
        "/* A phase tracks its baseline (1: residual_vector's tracker, issue 29): libfdi then",
        " * compiles the tracker, its state and fdi_baseline. */",
        f"#define FDI_USES_TRACKER {int(tracked)}",
    ]


def defines(d: PhaseDetector) -> list[str]:
    up = d.phase.phase.upper()
    p = _part(d)
    return [
        f"#define FDI_{up}_VARIANTS 1",
        f"#define FDI_{up}_SENSORS {len(p.sensors)}",
    ]


def functions(d: PhaseDetector) -> list[str]:
    return []


def tables(d: PhaseDetector) -> tuple[list[str], str]:
    ph = d.phase.phase
    p = _part(d)
    ni = len(p.basis_inputs)
    std = p.correction == "standard-day"
    if std:
        out = [
            f"/* {ph}: residual_vector's sensors, the components in order (fdi_field), and",
            " * each one's standard-day divisor (0: 1, 1: sqrt(theta), 2: theta, 3: delta);",
            f" * the references' inputs: {', '.join(p.basis_inputs)} (fdi_standard_day) */",
            f"static const uint8_t {ph}_rv_sensor[] = {{",
            *c_list([FIELD_MACRO[c] for c in p.sensors]),
            "};",
            f"static const uint8_t {ph}_rv_divisor[] = {{",
            *c_list([f"{corrected.sensor_factor(c)}u" for c in p.sensors]),
            "};",
        ]
    else:
        out = [
            f"/* {ph}: residual_vector's inputs ({', '.join(p.inputs)}) and sensors, the",
            " * components in order (fdi_field) */",
            f"static const uint8_t {ph}_rv_input[] = {{",
            *c_list([FIELD_MACRO[c] for c in p.inputs]),
            "};",
            f"static const uint8_t {ph}_rv_sensor[] = {{",
            *c_list([FIELD_MACRO[c] for c in p.sensors]),
            "};",
        ]
    regimes = []
    m = p.tracker.matched if p.tracker is not None else None
    for k, reg in enumerate(p.regimes):
        box = d.boxes[k].name or "all"
        at = f"{ph}_rv_{k}"
        out += [
            f"/* ---- {ph} regime {k} ({box}): {len(reg.terms)} terms */",
            *real_table(f"{at}_lo", list(reg.lo), "per input the normalisation's min"),
            *real_table(f"{at}_span", _spans(reg), "per input its span"),
            f"/* per term its {DEGREE} factors (input index; {ni}: the factor 1) */",
            f"static const uint8_t {at}_factor[] = {{",
            *c_list([f"{i}u" for t in reg.terms for i in factors(t, ni)]),
            "};",
            *real_table(
                f"{at}_weight",
                [w for row in reg.weights for w in row],
                "[sensor * terms + term]: y_hat = sum of weight x term",
            ),
            *real_table(f"{at}_level", list(reg.level), "per sensor: e = (y - y_hat) / level"),
            *real_table(f"{at}_whitening", list(reg.whitening), "u = L e, L packed by rows"),
        ]
        if m is not None:
            out += real_table(
                f"{at}_matched", list(m.directions[k]),
                f"[fault * sensors + sensor]: the matched test's directions "
                f"({', '.join(m.faults)})",
            )  # fmt: skip
        mine = f"{at}_matched" if m is not None else "NULL"
        tracked = f".matched = {mine}, " if p.tracker is not None else ""
        regimes.append(
            f"    {{.lo = {at}_lo, .span = {at}_span, .factor = {at}_factor, "
            f".weight = {at}_weight, .level = {at}_level, .whitening = {at}_whitening, "
            f"{tracked}.n_terms = {len(reg.terms)}u}},"
        )
    name = f"{ph}_residual_vector"
    outs = p.tracker.out_thresholds if p.tracker is not None else ()
    if outs:
        out += real_table(
            f"{ph}_rv_out_threshold", list(outs),
            "per sensor the threshold with it declared failed (fdi_sensor_out)",
        )  # fmt: skip
    out += [
        f"/* {ph}: per regime box its references and whitening */",
        f"static const fdi_residual_vector_regime {ph}_rv_regimes[] = {{",
        *regimes,
        "};",
        f"/* {ph}: detection method residual_vector */",
        f"static const fdi_residual_vector {name} = {{",
        f"    .input = {'NULL' if std else f'{ph}_rv_input'},",
        f"    .sensor = {ph}_rv_sensor,",
        f"    .divisor = {f'{ph}_rv_divisor' if std else 'NULL'},",
        f"    .n_inputs = {ni}u,",
        f"    .n_sensors = {len(p.sensors)}u,",
        f"    .window = {p.window}u,",
        f"    .scan = {1 if p.statistic == 'scan' else 0}u,",
        f"    .threshold = {literal(p.threshold)},",
        f"    .regimes = {ph}_rv_regimes,",
        *(
            [
                f"    .learn = {p.tracker.learn}u, /* tracked: the baseline's snapshots */",
                f"    .gain = {literal(p.tracker.gain)},",
                f"    .out_threshold = {f'{ph}_rv_out_threshold' if outs else 'NULL'},",
                f"    .n_matched = {len(m.faults) if m is not None else 0}u, /* matched test */",
                f"    .matched_window = {m.window if m is not None else 0}u,",
                f"    .matched_threshold = {literal(m.threshold if m is not None else 0.0)},",
            ]
            if p.tracker is not None
            else []  # untracked: learn 0 (and the members exist only under FDI_USES_TRACKER)
        ),
        "};",
    ]
    return out, name


# ---- golden vectors ------------------------------------------------------------------


def _divisors(p: ResidualVectorDetection, x: Mapping[str, float]) -> Array:
    """In double: each sensor's standard-day divisor at ``x`` (1 uncorrected)."""
    X = np.array([[x[c] for c in p.inputs]])
    _, inv = corrected.basis_rows(p.correction, p.sensors, X, np.ones((1, len(p.sensors))))
    out: Array = 1.0 / np.asarray(inv)[0]
    return out


def _reference(
    reg: RegimeReference, p: ResidualVectorDetection, x: Mapping[str, float]
) -> tuple[Array, Array]:
    """In double: every sensor's reference y_hat at ``x`` (corrected, if the
    phase corrects) and the magnitude of its operands, sum_k |w_k term_k|."""
    X, _ = corrected.basis_rows(
        p.correction, p.sensors, np.array([[x[c] for c in p.inputs]]), np.ones((1, 1))
    )
    z = (np.asarray(X)[0] - np.asarray(reg.lo)) / np.asarray(_spans(reg))
    phi = np.array([np.prod([z[i] ** e for i, e in enumerate(t)]) for t in reg.terms])
    w = np.asarray(reg.weights)
    return w @ phi, np.abs(w) @ np.abs(phi)


def _set(d: PhaseDetector, x: dict[str, float], k: int, u: Array) -> None:
    """The sensors of ``x`` such that the whitened residual is ``u`` (in
    double; the float32 snapshot rounds it)."""
    p = _part(d)
    reg = p.regimes[k]
    y_hat, _ = _reference(reg, p, x)
    e = np.linalg.solve(unpack(reg.whitening, len(p.sensors)), u)
    y = (y_hat + np.asarray(reg.level) * e) * _divisors(p, x)
    for c, v in zip(p.sensors, y, strict=True):
        if math.isfinite(float(v)):
            x[c] = float(np.float32(v))


def nominal(
    d: PhaseDetector,
    x: dict[str, float],
    k: int,
    rng: np.random.Generator,
    shift: float,
) -> None:
    """Whitened residuals of noise 0.3 (the healthy ones have 1), plus a
    constant one on every component that puts the statistic at ``shift``
    thresholds."""
    p = _part(d)
    n = len(p.sensors)
    u = rng.normal(0.0, 0.3, n) + math.sqrt(shift * p.threshold / (p.window * n))
    _set(d, x, k, u)


def scatter(d: PhaseDetector, x: dict[str, float], k: int, rng: np.random.Generator) -> None:
    """Whitened residuals of noise 10: the statistic far above threshold,
    every component far inside ``VALUE_LIMIT``."""
    _set(d, x, k, rng.normal(0.0, 10.0, len(_part(d).sensors)))


class _Tracker:
    """The statistic and the contributions, once ready; no residual in K.
    Tolerance: each component u_i has operands of magnitude m_i = sum_j
    |L_ij| (|y_j| + sum_k |w_jk term_k|) / level_j (twice that when the
    phase is tracked: e - b, b of e's magnitude); over the window its sum
    acc_i has A_i = window x the largest m_i so far, so acc_i may move by
    TOL A_i and its contribution acc_i^2 / window by TOL A_i (2 |acc_i| +
    TOL A_i) / window; the statistic by the sum of those."""

    def __init__(self, d: PhaseDetector) -> None:
        self.d = d
        self.p = _part(d)
        self.m_max = np.zeros(len(self.p.sensors))

    def values(self, res: StepResult, snap: Mapping[str, float], out: Values) -> None:
        p = self.p
        n = len(p.sensors)
        reg = p.regimes[res.regime]
        _, mag = _reference(reg, p, snap)
        y = np.abs([snap[c] for c in p.sensors]) / _divisors(p, snap)
        failed = not np.all(np.isfinite(y))  # a sensor declared failed: its reading not read
        y = np.where(np.isfinite(y), y, mag)  # its e is its baseline, of e's magnitude
        a = (y + mag) / np.asarray(reg.level) * (2.0 if p.tracker is not None else 1.0)
        m = np.abs(unpack(reg.whitening, n)) @ a * (2.0 if failed else 1.0)  # and projected
        self.m_max = np.maximum(self.m_max, m)
        st = res.statistic[0]
        if st is None:
            return
        w = p.window
        out.ready[0] = 1
        out.variant_alarm[0] = int(res.variant_alarm[0])
        out.statistic[0] = st
        total = 0.0
        for i, c in enumerate(res.contributions):
            big = TOL * w * float(self.m_max[i])
            tol = big * (2.0 * math.sqrt(c * w) + big) / w
            out.contributions[i] = c
            out.contributions_tol[i] = tol
            total += tol
        out.statistic_tol[0] = total
        outs = p.tracker.out_thresholds if p.tracker is not None else ()
        if any(abs(st - t) <= MARGIN * t for t in (p.threshold, *outs)):
            out.near = 1
        m = p.tracker.matched if p.tracker is not None else None
        # the matched test's decision near its threshold: float's rounding may flip it
        if (
            m is not None
            and res.matched is not None
            and (abs(res.matched - m.threshold) <= MARGIN * m.threshold)
        ):
            out.near = 1


def tracker(d: PhaseDetector) -> _Tracker:
    return _Tracker(d)


def drift(d: PhaseDetector, regime: int, a: Values, c: Values) -> float:
    """The change of the statistic where both are ready, in thresholds, or
    relative to the statistic where it is beyond its threshold (3e8 moving
    by 2e3 there is float's rounding, not a decision that could change)."""
    if not (a.ready[0] and c.ready[0]):
        return 0.0
    return abs(a.statistic[0] - c.statistic[0]) / max(_part(d).threshold, abs(c.statistic[0]))
