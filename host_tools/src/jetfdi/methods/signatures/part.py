"""Isolation method ``signatures`` in the bundle (issue 16): per phase and
fault, how a fault moves the residual vector of the phase's
``residual_vector`` detector, per % of severity, as a linear function of
the operating point; the isolation window; the bound beyond which the best
single-fault explanation is "unknown"; and the groups of faults the data
cannot tell apart. Writer, reader and JSON Schema side by side.

A fault f at severity s moves the relative residual e (the detector's step
4, before whitening) by s * A_f [1, x_n], x_n the references' inputs
(``ResidualVectorDetection.basis_inputs``) normalised by this part's
``lo``/``hi``; A_f is sensors x (1 + inputs). A part with no inputs
(``lo`` empty) has constant signatures: A_f is sensors x 1.

What else could explain a window, the decision's alternatives: a bias on
one watched sensor (a unit change of its relative residual, no table) or
on a reference input that is an engine sensor (``input_biases``: its
signature per % of bias, either sign, fitted like a fault's), and two
faults at once (any pair of the signatures, both severities >= 0)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from jetfdi.bundle_fields import (
    FAULT_NAMES,
    NUM,
    POS,
    WINDOW_SCHEMA,
    IsolationMethodPart,
    known,
    need,
    nonempty_list,
    num,
    obj,
    schema_obj,
    strings,
    window,
)
from jetfdi.snapshots import PHASES, SENSOR_COLUMNS

# A signature's coefficient (relative residual change per %) beyond this is
# no engine's: refused, as a value float cannot carry through the walk.
COEF_LIMIT = 1e3
# What an input bias may name: an engine sensor (a flight condition comes
# from the aircraft's air data system, whose own monitoring votes it).
FIELD_NAMES = SENSOR_COLUMNS

METHOD = "signatures"


def _numbers(v: Any, at: str, n: int) -> tuple[float, ...]:
    need(isinstance(v, list) and len(v) == n, at, f"must be a list of {n} numbers")
    need(all(num(x) for x in v), at, "must be finite numbers")
    return tuple(float(x) for x in v)


@dataclass(frozen=True)
class FaultSignature:
    """One fault's signature: per sensor the coefficients of [1, x_n] of the
    relative residual's change per % of severity, and the fit's figures."""

    fault: str
    coef: tuple[tuple[float, ...], ...]  # sensors x (1 + inputs)
    figures: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"fault": self.fault, "coef": [list(r) for r in self.coef], "figures": self.figures}

    @classmethod
    def from_json(
        cls, d: Any, at: str, n_inputs: int, names: tuple[str, ...] = FAULT_NAMES
    ) -> FaultSignature:
        """``names``: what ``fault`` may be (an input bias names its input)."""
        d = obj(d, at, ("fault", "coef", "figures"))
        known(d, at, ("fault", "coef", "figures"))
        need(d["fault"] in names, f"{at}.fault", f"one of {', '.join(names)}")
        rows = d["coef"]
        # the row count is checked against the detector's sensors (check_signatures)
        need(isinstance(rows, list) and len(rows) > 0, f"{at}.coef", "one row per watched sensor")
        coef = tuple(_numbers(r, f"{at}.coef[{s}]", 1 + n_inputs) for s, r in enumerate(rows))
        need(any(c != 0.0 for r in coef for c in r), f"{at}.coef", "a fault that moves nothing")
        need(
            all(abs(c) <= COEF_LIMIT for r in coef for c in r),
            f"{at}.coef",
            f"a relative change beyond {COEF_LIMIT:g} per % (absurd; beyond float onboard)",
        )
        need(isinstance(d["figures"], dict), f"{at}.figures", "must be an object")
        return cls(str(d["fault"]), coef, dict(d["figures"]))

    @staticmethod
    def json_schema(name: dict[str, Any] | None = None) -> dict[str, Any]:
        row = {"type": "array", "items": NUM}
        return schema_obj(
            {
                "fault": name or {"enum": list(FAULT_NAMES)},
                "coef": {"type": "array", "items": row},
                "figures": {"type": "object"},
            }
        )


def _shares(d: dict[str, Any], key: str, at: str, n: int) -> tuple[float, ...]:
    """One share per signature, each in (0, 1] (a bundle with one share for
    all, as before 2026-12-17, is refused: retrain)."""
    v = d[key]
    need(isinstance(v, list), f"{at}.{key}", "a list: one share per signature (retrain a bundle "
         "written before 2026-12-17)")  # fmt: skip
    need(len(v) == n, f"{at}.{key}", f"{n} shares, one per signature")
    for k, x in enumerate(v):
        need(num(x) and 0 < x <= 1.0, f"{at}.{key}[{k}]", "a share: in (0, 1]")
    return tuple(float(x) for x in v)


def _groups(groups: list[Any], faults: list[str], at: str) -> tuple[tuple[str, ...], ...]:
    """The ambiguity groups: each two or more distinct faults of the part's
    signatures, no fault in two groups, not every fault in one (a part that
    names only that group never names a fault)."""
    out: list[tuple[str, ...]] = []
    seen: dict[str, int] = {}
    for k, g in enumerate(groups):
        here = f"{at}[{k}]"
        ok = isinstance(g, list) and all(isinstance(f, str) for f in g)
        need(ok and len(g) >= 2, here, "a group of two or more faults (a singleton is no group)")
        unknown = [f for f in g if f not in faults]
        need(not unknown, here, f"{unknown[0] if unknown else ''!r} has no signature in this part")
        need(len(set(g)) == len(g), here, "a fault appears twice in the group")
        for f in g:
            need(f not in seen, here, f"{f} is already in group {seen.get(f)} (they are disjoint)")
            seen[f] = k
        out.append(tuple(str(f) for f in g))
    need(
        len(faults) < 2 or not any(set(g) == set(faults) for g in out),
        at,
        "every fault in one group: the isolation could never name a fault",
    )
    return tuple(out)


def _told_apart(
    sigs: tuple[FaultSignature, ...], groups: tuple[tuple[str, ...], ...], at: str
) -> None:
    """Two signatures that point the same way (identical, or one a multiple
    of the other) are told apart by no window: refused unless they are
    named as one group."""
    group = {f: k for k, g in enumerate(groups) for f in g}
    flat = [[c for row in s.coef for c in row] for s in sigs]
    for i in range(len(sigs)):
        for j in range(i + 1, len(sigs)):
            a, b = flat[i], flat[j]
            if len(a) != len(b):
                continue
            ab = sum(x * y for x, y in zip(a, b, strict=True))
            aa = sum(x * x for x in a)
            bb = sum(y * y for y in b)
            same = ab > 0 and ab * ab >= (1.0 - 1e-12) * aa * bb
            fi, fj = sigs[i].fault, sigs[j].fault
            need(
                not same or (fi in group and group.get(fi) == group.get(fj)),
                f"{at}.signatures[{j}].coef",
                f"{fj}'s signature points as {fi}'s does: no window tells them apart (an "
                "isolation that cannot name either), unless they are an ambiguity group",
            )


@dataclass(frozen=True)
class PhaseSignatures(IsolationMethodPart):
    """A phase's isolation of method ``signatures``: the isolation window,
    the inputs' normalisation, each fault's signature, the "unknown" bound
    (the best fault's unexplained energy W |u_bar - s g|^2 above
    ``unknown_floor`` plus that fault's ``unknown_share`` of W |u_bar|^2: the
    noise a window keeps, chi-square, and its signature's own mismatch,
    relative; one share per signature, each calibrated on that fault's own
    windows at operating points its signature did not see (cross-validation
    over points), since one fault's mismatch must not blunt the others')
    and the ambiguity groups (faults whose whitened
    signatures are nearly parallel: named together, not guessed).

    The decision's two further tests ("unknown" too): ``confirm_floor``,
    the explained energy W (|u_bar|^2 - r_best) below which the window
    shows no fault beyond the noise (chi-square, 1 degree: a healthy
    alarm); and ``alternative_share`` (per signature, as ``unknown_share``):
    an alternative (a sensor bias, an ``input_biases`` bias, two faults) that
    leaves W r_alt with W (r_best - r_alt) > confirm_floor + the best
    signature's alternative_share W |u_bar|^2."""

    METHOD: ClassVar[str] = METHOD
    DETECTS_FROM: ClassVar[tuple[str, ...] | None] = ("residual_vector",)
    ESTIMATES_SEVERITY: ClassVar[bool] = True

    phase: str
    window: int
    lo: tuple[float, ...]
    hi: tuple[float, ...]
    signatures: tuple[FaultSignature, ...]
    unknown_share: tuple[float, ...]  # per signature
    unknown_floor: float
    ambiguity: tuple[tuple[str, ...], ...] = ()
    sources: dict[str, str] = field(default_factory=dict)
    input_biases: tuple[FaultSignature, ...] = ()  # ``fault``: the input's column
    confirm_floor: float = 0.0
    alternative_share: tuple[float, ...] = ()  # per signature (empty: 1 each)

    @property
    def faults(self) -> tuple[str, ...]:
        return tuple(s.fault for s in self.signatures)

    def check_detector(self, det: Any, at: str) -> None:
        """Signatures live in the residual space of the phase's residual_vector
        detector: one row per watched sensor, one column per reference input."""
        n_in = len(det.basis_inputs)
        need(
            len(self.lo) in (0, n_in),
            f"{at}.normalisation.min",
            f"{n_in} inputs (the references'), or none (constant signatures)",
        )
        for k, s in enumerate(self.signatures):
            need(
                len(s.coef) == len(det.sensors),
                f"{at}.signatures[{k}].coef",
                f"must have {len(det.sensors)} rows, one per watched sensor",
            )
        biased = [c for c in det.inputs if c in FIELD_NAMES]
        for k, s in enumerate(self.input_biases):
            need(
                s.fault in biased,
                f"{at}.input_biases[{k}].fault",
                f"a reference input that is an engine sensor ({', '.join(biased) or 'none here'})",
            )
            need(
                len(s.coef) == len(det.sensors),
                f"{at}.input_biases[{k}].coef",
                f"must have {len(det.sensors)} rows, one per watched sensor",
            )

    def reported_fault(self, fault: str, path: tuple[int, ...]) -> str:
        """A group's chosen member (``fdi_result.group`` names the group);
        "none" for a named sensor (``fdi_result.sensor`` names it)."""
        return self.faults[path[0]] if path[0] < len(self.faults) else "none"

    def summary(self) -> list[str]:
        out = [
            f"{self.phase} isolation ({'linear' if self.lo else 'constant'} signatures, window "
            f"{self.window}; unknown beyond "
            f"{min(self.unknown_share):.3g}-{max(self.unknown_share):.3g} of the residual energy "
            "unexplained, per fault):"
        ]
        for s in self.signatures:
            fit = s.figures.get("fit_r2")
            out.append(
                f"  {s.fault}: fit R^2 {fit:.4f}" if isinstance(fit, float) else f"  {s.fault}"
            )
        biases = ", ".join(["each watched sensor", *(s.fault for s in self.input_biases)])
        out.append(
            "  unknown too: no fault beyond the noise (window explained < "
            f"{self.confirm_floor:.3g}), or a bias ({biases}) or two faults fit better by "
            f"{min(self.alternative_share):.3g}-{max(self.alternative_share):.3g} of "
            "the residual energy"
        )
        if self.ambiguity:
            out.append("  ambiguous: " + "; ".join(" | ".join(g) for g in self.ambiguity))
        return out

    def to_json(self) -> dict[str, Any]:
        return {
            "method": self.METHOD,
            "phase": self.phase,
            "window": self.window,
            "normalisation": {"min": list(self.lo), "max": list(self.hi)},
            "signatures": [s.to_json() for s in self.signatures],
            "unknown_share": list(self.unknown_share),
            "unknown_floor": self.unknown_floor,
            "ambiguity": [list(g) for g in self.ambiguity],
            "input_biases": [s.to_json() for s in self.input_biases],
            "confirm_floor": self.confirm_floor,
            "alternative_share": list(self.alternative_share),
            "sources": dict(self.sources),
        }

    @classmethod
    def from_json(cls, d: Any, at: str, detected: set[str]) -> PhaseSignatures:
        """The sizes are checked against the phase's detector by the bundle
        (``check_signatures``): a signature has one row per watched sensor."""
        keys: tuple[str, ...] = ("method", "phase", "window", "normalisation", "signatures")
        keys = (*keys, "unknown_share", "unknown_floor", "ambiguity", "input_biases")
        keys = (*keys, "confirm_floor", "alternative_share", "sources")
        d = obj(d, at, keys)
        known(d, at, keys)
        need(d["method"] == METHOD, f"{at}.method", f"must be {METHOD!r}")
        need(
            isinstance(d["phase"], str) and d["phase"] in detected,
            f"{at}.phase",
            "must be a phase the bundle detects",
        )
        norm = obj(d["normalisation"], f"{at}.normalisation", ("min", "max"))
        known(norm, f"{at}.normalisation", ("min", "max"))
        lo_raw = norm["min"]
        need(isinstance(lo_raw, list), f"{at}.normalisation.min", "a list of numbers")
        lo = _numbers(lo_raw, f"{at}.normalisation.min", len(lo_raw))
        hi = _numbers(norm["max"], f"{at}.normalisation.max", len(lo))
        need(all(a <= b for a, b in zip(lo, hi, strict=True)), f"{at}.normalisation", "min <= max")
        raw = nonempty_list(d, "signatures", at)  # rows: check_signatures, by the detector
        sigs = tuple(
            FaultSignature.from_json(s, f"{at}.signatures[{k}]", len(lo)) for k, s in enumerate(raw)
        )
        faults = [s.fault for s in sigs]
        need(len(set(faults)) == len(faults), f"{at}.signatures", "a fault appears twice")
        share = _shares(d, "unknown_share", at, len(sigs))
        floor = d["unknown_floor"]
        need(num(floor) and floor >= 0, f"{at}.unknown_floor", "a finite number >= 0")
        groups = d["ambiguity"]
        need(isinstance(groups, list), f"{at}.ambiguity", "a list of fault groups")
        amb = _groups(groups, faults, f"{at}.ambiguity")
        _told_apart(sigs, amb, at)
        raw_b = d["input_biases"]
        need(isinstance(raw_b, list), f"{at}.input_biases", "a list of input bias signatures")
        biases = tuple(
            FaultSignature.from_json(s, f"{at}.input_biases[{k}]", len(lo), FIELD_NAMES)
            for k, s in enumerate(raw_b)
        )
        names = [s.fault for s in biases]
        need(len(set(names)) == len(names), f"{at}.input_biases", "an input appears twice")
        confirm = d["confirm_floor"]
        need(num(confirm) and confirm >= 0, f"{at}.confirm_floor", "a finite number >= 0")
        alt = _shares(d, "alternative_share", at, len(sigs))
        src = strings(d, "sources", at)
        return cls(
            str(d["phase"]),
            window(d, "window", at),
            lo,
            hi,
            sigs,
            share,
            float(floor),
            tuple(amb),
            dict(src),
            biases,
            float(confirm),
            alt,
        )

    @staticmethod
    def json_schema() -> dict[str, Any]:
        numbers = {"type": "array", "items": NUM}
        return schema_obj(
            {
                "method": {"const": METHOD},
                "phase": {"enum": list(PHASES)},
                "window": WINDOW_SCHEMA,
                "normalisation": schema_obj({"min": numbers, "max": numbers}),
                "signatures": {
                    "type": "array",
                    "minItems": 1,
                    "items": FaultSignature.json_schema(),
                },
                "unknown_share": {"type": "array", "items": {**POS, "maximum": 1}},
                "unknown_floor": {**NUM, "minimum": 0},
                "ambiguity": {
                    "type": "array",
                    "items": {"type": "array", "minItems": 2, "items": {"enum": list(FAULT_NAMES)}},
                },
                "input_biases": {
                    "type": "array",
                    "items": FaultSignature.json_schema({"enum": list(FIELD_NAMES)}),
                },
                "confirm_floor": {**NUM, "minimum": 0},
                "alternative_share": {"type": "array", "items": {**POS, "maximum": 1}},
                "sources": {"type": "object", "additionalProperties": {"type": "string"}},
            }
        )
