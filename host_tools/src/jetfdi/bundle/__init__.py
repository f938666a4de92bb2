"""The model bundle: versioned JSON, the single source the C is generated
from (DESIGN.md "Model bundle"), as typed classes.

Layout (schema 4; the JSON Schema is published beside the package, see
``jetfdi.bundle.schema``)::

    Bundle
      calibration   the stated false-alarm budget and how thresholds were set
      phases[]      one detector per phase, named by its "method":
                    egt_models (``jetfdi.methods.egt_models.part``),
                    residual_vector (``jetfdi.methods.residual_vector.part``)
      isolation[]   one isolator per phase, named by its "method":
                    fault_tree (``jetfdi.methods.fault_tree.part``)
      training      what trained it (``jetfdi.bundle.training``)

A method's part of the bundle is one module with its types, each type's
writer, reader and schema side by side; ``DETECTION`` and ``ISOLATION``
below name them. Written atomically with sorted keys and round-tripping
floats, so the same data and seed give the same bytes; no timestamps, paths
or timings go in. ``content_sha256`` is the hash of the rest of the file:
``load`` refuses a bundle whose content does not match it, so an accidental
edit is caught before anything is generated from it. Loading validates
every field and names the first bad one by its path
(``phases[1].variants[0].regimes[3].scale_K``).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from jetfdi import __version__
from jetfdi.bundle.training import IsolationRecord, RetuneRecord, TrainingRecord
from jetfdi.bundle_fields import (
    BOUND_COLUMNS,
    FAULT_NAMES,
    INDEX_COLUMNS,
    INPUT_COLUMNS,
    BundleError,
    Envelope,
    integer,
    need,
    nonempty_list,
    obj,
    positive,
    rate,
    schema_obj,
)
from jetfdi.calibration import Budget, CalibrationError
from jetfdi.methods.egt_models.part import PhaseDetection, RegimeModel, VariantDetector
from jetfdi.methods.fault_tree.part import IsolationNode, NodeFigures, PhaseIsolation, Response
from jetfdi.methods.residual_vector.part import RegimeReference, ResidualVectorDetection
from jetfdi.methods.signatures.part import FaultSignature, PhaseSignatures
from jetfdi.outputs import NotRegularFileError, atomic_write_text, check_output_path, read_input

SCHEMA = 4
TOP_LEVEL = (
    "schema",
    "generator",
    "calibration",
    "phases",
    "training",
    "isolation",
    "content_sha256",
)
SENSOR_NOISE = ("none", "default", "unknown")
CALIBRATION_SOURCES = ("data", "simulator", "fleet")

# The methods: name -> the bundle type of a phase's part (with from_json,
# to_json, json_schema). A new method is a module and an entry here.
DetectionPart = PhaseDetection | ResidualVectorDetection
DETECTION: dict[str, type[DetectionPart]] = {
    PhaseDetection.METHOD: PhaseDetection,
    ResidualVectorDetection.METHOD: ResidualVectorDetection,
}
IsolationPart = PhaseIsolation | PhaseSignatures
ISOLATION: dict[str, type[IsolationPart]] = {
    PhaseIsolation.METHOD: PhaseIsolation,
    PhaseSignatures.METHOD: PhaseSignatures,
}


@dataclass(frozen=True)
class Calibration:
    """How the thresholds were set: the budget, where the healthy statistics
    came from, and the sensor noise they carried."""

    budget: Budget
    source: str  # data | simulator | fleet (retune --fleet: a fleet's own flights)
    sensor_noise: str  # none | default (simulator) | unknown (the user's data)
    engine: str | None = None  # the simulator's engine model when source is simulator

    def to_json(self) -> dict[str, Any]:
        return {
            "false_alarm_rate": self.budget.per_sequence,
            "sequence_flights": self.budget.sequence_flights,
            "rule": self.budget.rule,
            "margin": self.budget.margin,
            "source": self.source,
            "sensor_noise": self.sensor_noise,
            "engine": self.engine,
        }

    @classmethod
    def from_json(cls, d: Any, at: str) -> Calibration:
        keys = ("false_alarm_rate", "sequence_flights", "rule", "margin", "source", "sensor_noise")
        c = obj(d, at, keys)
        try:
            budget = Budget(
                rate(c, "false_alarm_rate", at),
                integer(c, "sequence_flights", at),
                str(c["rule"]),
                positive(c, "margin", at),
            )
        except CalibrationError as exc:
            raise BundleError(f"{at}: {exc}") from None
        need(c["source"] in CALIBRATION_SOURCES, f"{at}.source", " or ".join(CALIBRATION_SOURCES))
        need(c["sensor_noise"] in SENSOR_NOISE, f"{at}.sensor_noise", " or ".join(SENSOR_NOISE))
        engine = c.get("engine")
        need(engine is None or isinstance(engine, str), f"{at}.engine", "a model name or null")
        return cls(budget, str(c["source"]), str(c["sensor_noise"]), engine)

    @staticmethod
    def json_schema() -> dict[str, Any]:
        return schema_obj(
            {
                "false_alarm_rate": {
                    "type": "number",
                    "exclusiveMinimum": 0,
                    "exclusiveMaximum": 1,
                },
                "sequence_flights": {"type": "integer", "minimum": 1},
                "rule": {"enum": ["rate", "thesis-max"]},
                "margin": {"type": "number", "minimum": 1},
                "source": {"enum": list(CALIBRATION_SOURCES)},
                "sensor_noise": {"enum": list(SENSOR_NOISE)},
                "engine": {"type": ["string", "null"]},
            }
        )


@dataclass(frozen=True)
class Bundle:
    calibration: Calibration
    phases: tuple[DetectionPart, ...]
    training: TrainingRecord
    generator: dict[str, str] = field(
        default_factory=lambda: {"tool": "jetfdi", "version": __version__}
    )
    isolation: tuple[IsolationPart, ...] = ()

    def phase(self, name: str) -> DetectionPart | None:
        return next((p for p in self.phases if p.phase == name), None)

    def isolation_of(self, name: str) -> IsolationPart | None:
        return next((p for p in self.isolation if p.phase == name), None)


# ---- JSON -------------------------------------------------------------------------
def to_json(b: Bundle) -> dict[str, Any]:
    return {
        "schema": SCHEMA,
        "generator": dict(b.generator),
        "calibration": b.calibration.to_json(),
        "phases": [p.to_json() for p in b.phases],
        "training": b.training.to_json(),
        "isolation": [pi.to_json() for pi in b.isolation],
    }


def from_json(d: Any, where: str) -> Bundle:
    d = obj(d, where, ("schema", "generator", "calibration", "phases", "training"))
    _check_schema(d, where)
    extra = sorted(set(d) - set(TOP_LEVEL))
    need(not extra, f"{where}: {', '.join(extra) if extra else ''}", "unknown field(s)")
    gen = obj(d["generator"], f"{where}: generator", ("tool", "version"))
    cal = Calibration.from_json(d["calibration"], f"{where}: calibration")
    need(isinstance(d["training"], dict), f"{where}: training", "must be an object")
    training = TrainingRecord.from_json(d["training"], f"{where}: training")
    need(
        isinstance(d["phases"], list) and bool(d["phases"]),
        f"{where}: phases",
        "a non-empty list",
    )
    phases = []
    seen: set[str] = set()
    for i, p in enumerate(nonempty_list(d, "phases", f"{where}:")):
        at = f"{where}: phases[{i}]"
        ph = _method(DETECTION, p, at, "detection").from_json(p, at)
        need(ph.phase not in seen, f"{at}.phase", f"{ph.phase} appears twice")
        seen.add(ph.phase)
        phases.append(ph)
    iso = d.get("isolation", [])
    need(isinstance(iso, list), f"{where}: isolation", "must be a list (one entry per phase)")
    isolation = []
    for i, pi in enumerate(iso):
        at = f"{where}: isolation[{i}]"
        isolation.append(_method(ISOLATION, pi, at, "isolation").from_json(pi, at, seen))
    names = [pi.phase for pi in isolation]
    need(len(set(names)) == len(names), f"{where}: isolation", "a phase appears twice")
    for i, pi in enumerate(isolation):
        det = next(p for p in phases if p.phase == pi.phase)
        at = f"{where}: isolation[{i}]"
        need(
            pi.DETECTS_FROM is None or det.method in pi.DETECTS_FROM,
            f"{at}.method",
            _unpaired(pi, det),
        )
        pi.check_detector(det, at)
    return Bundle(
        cal,
        tuple(phases),
        training,
        {"tool": str(gen["tool"]), "version": str(gen["version"])},
        tuple(isolation),
    )


# ---- the method-pairing rule (the one place it is written) -----------------------
def isolation_for(detection: str, isolation: str = "auto") -> str:
    """The isolation method a phase detected by ``detection`` uses when the
    user asks for ``isolation`` ("auto": the detection method's own pairing,
    its ``DEFAULT_ISOLATION``)."""
    return DETECTION[detection].DEFAULT_ISOLATION if isolation == "auto" else isolation


def pairing_problem(detection: str, isolation: str) -> str | None:
    """Why ``isolation`` cannot isolate from ``detection``'s residuals (None: it can)."""
    reads = ISOLATION[isolation].DETECTS_FROM
    if reads is None or detection in reads:
        return None
    return (
        f"--isolation-method {isolation} isolates from the {' or '.join(reads)} detector's "
        f"residuals; --detection-method {detection} has none (use --isolation-method "
        f"{DETECTION[detection].DEFAULT_ISOLATION}, or the default detection)"
    )


def _unpaired(pi: IsolationPart, det: DetectionPart) -> str:
    reads = " or ".join(pi.DETECTS_FROM or ())
    return f"{pi.method} isolate from a {reads} detector; {det.phase} detects with {det.method}"


def _method(table: dict[str, Any], d: Any, at: str, kind: str) -> Any:
    """The bundle type of a phase's part, by the method name it records."""
    obj(d, at, ("method",))
    name = d["method"]
    known = isinstance(name, str) and name in table
    article = "an" if kind[0] in "aeiou" else "a"
    need(
        known,
        f"{at}.method",
        f"{article} {kind} method: {', '.join(table)} (got {json.dumps(name)})",
    )
    return table[name]


def _check_schema(d: dict[str, Any], where: str) -> None:
    s = d.get("schema")
    if s == SCHEMA:
        return
    if isinstance(s, int) and not isinstance(s, bool) and s < SCHEMA:
        raise BundleError(
            f"{where}: schema {s} (written by an older jetfdi); this jetfdi "
            f"{__version__} reads schema {SCHEMA} (each phase names its detection and "
            "isolation method): train the bundle again"
        )
    raise BundleError(f"{where}: schema {s!r}; this jetfdi {__version__} reads schema {SCHEMA}")


# ---- text ------------------------------------------------------------------------
def _canonical(obj: dict[str, Any]) -> str:
    body = {k: v for k, v in obj.items() if k != "content_sha256"}
    return json.dumps(_clean(body), indent=1, sort_keys=True, allow_nan=False) + "\n"


def _clean(obj: Any) -> Any:
    """JSON has no NaN/Inf: figures that could not be computed are null."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    return obj


def dumps(b: Bundle) -> str:
    obj = to_json(b)
    digest = hashlib.sha256(_canonical(obj).encode()).hexdigest()
    obj = _clean(obj)
    obj["content_sha256"] = digest
    return json.dumps(obj, indent=1, sort_keys=True, allow_nan=False) + "\n"


def content_hash(text: str) -> str:
    """The content hash a bundle file records (of everything but itself)."""
    return str(json.loads(text)["content_sha256"])


def save(
    path: str | os.PathLike[str], b: Bundle, inputs: Sequence[str | os.PathLike[str]] = ()
) -> None:
    """Validate (by a round trip through the loader) and write atomically.
    Whether its detector works is asked one layer up
    (``jetfdi.detector.selftest.save``)."""
    text = dumps(b)
    from_json(json.loads(text), str(path))
    check_output_path(path, inputs)
    atomic_write_text(path, text)


# JSON text: what the parser refuses beyond the grammar. jetfdi writes no
# integer of more than 20 digits (a seed is below 2^64), nests about 10
# deep, and never repeats a key, NaN or Infinity.
MAX_INT_DIGITS = 20
MAX_DEPTH = 64
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}:,]|-?[0-9][0-9.eE+-]*|[A-Za-z]+')


class _RefusedError(Exception):
    """A value json's hooks refuse; the text is scanned again for where."""

    def __init__(self, what: str, token: str | None = None) -> None:
        super().__init__(what)
        self.what, self.token = what, token


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    seen: set[str] = set()
    for k, _ in pairs:
        if k in seen:
            raise _RefusedError(f"key {json.dumps(k)} appears twice in one object", k)
        seen.add(k)
    return dict(pairs)


def _int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise _RefusedError(
            f"an integer of {len(text.lstrip('-'))} digits (no bundle field holds more than "
            f"{MAX_INT_DIGITS})",
            text,
        )
    return int(text)


def _float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise _RefusedError(f"{text} overflows a double (beyond 1.8e308)", text)
    return v


def _constant(text: str) -> Any:
    raise _RefusedError(
        f"{text} is not JSON (a bundle holds finite numbers; null where none)", text
    )


def _position(text: str, offset: int) -> str:
    line = text.count("\n", 0, offset) + 1
    return f"{line}:{offset - (text.rfind(chr(10), 0, offset) + 1) + 1}"


def _where_refused(text: str, r: _RefusedError) -> int | None:
    """The offset of what ``r`` refused: the repeated key (in its object),
    or the number or constant token; None when not found."""
    stack: list[set[str] | None] = []  # per open object its keys; None for an array
    tokens = list(_TOKEN.finditer(text))
    for i, m in enumerate(tokens):
        tok = m.group()
        if tok in "{[":
            stack.append(set() if tok == "{" else None)
        elif tok in "}]":
            if stack:
                stack.pop()
        elif tok.startswith('"'):
            is_key = i + 1 < len(tokens) and tokens[i + 1].group() == ":"
            if is_key and stack and stack[-1] is not None:
                try:
                    key = json.loads(tok)
                except json.JSONDecodeError:
                    continue
                if key in stack[-1] and r.token == key:
                    return m.start()
                stack[-1].add(key)
        elif r.token is not None and tok == r.token:
            return m.start()
    return None


def _check_depth(text: str, where: str) -> None:
    """Nesting beyond MAX_DEPTH, refused before parsing (named by place, not
    a recursion error naming nothing)."""
    depth = 0
    for m in re.finditer(r'"(?:[^"\\]|\\.)*"|[\[\]{}]', text):
        tok = m.group()
        if tok in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                raise BundleError(
                    f"{where}:{_position(text, m.start())}: invalid JSON: nested deeper than "
                    f"{MAX_DEPTH} levels (a bundle nests about 10)"
                )
        elif tok in "]}":
            depth -= 1


def parse_json(text: str, where: str) -> Any:
    """The JSON value of a bundle's text, refusing (one line naming ``where``,
    line and column) what the grammar allows and a bundle never holds: a key
    twice in one object, an integer beyond MAX_INT_DIGITS, a number beyond
    double, NaN or Infinity, nesting beyond MAX_DEPTH."""
    _check_depth(text, where)
    try:
        return json.loads(
            text,
            object_pairs_hook=_no_duplicates,
            parse_int=_int,
            parse_float=_float,
            parse_constant=_constant,
        )
    except json.JSONDecodeError as exc:
        raise BundleError(f"{where}:{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}") from None
    except _RefusedError as r:
        at = _where_refused(text, r)
        pos = f":{_position(text, at)}" if at is not None else ""
        raise BundleError(f"{where}{pos}: {r.what}") from None
    except (ValueError, RecursionError) as exc:  # e.g. the integer digit limit
        raise BundleError(f"{where}: invalid JSON: {exc}") from None


def loads(text: str, where: str) -> Bundle:
    obj = parse_json(text, where)
    if not isinstance(obj, dict):
        raise BundleError(f"{where}: a bundle is a JSON object")
    _check_schema(obj, where)
    recorded = obj.get("content_sha256")
    if not isinstance(recorded, str):
        raise BundleError(f"{where}: content_sha256 missing")
    actual = hashlib.sha256(_canonical(obj).encode()).hexdigest()
    if actual != recorded:
        raise BundleError(
            f"{where}: content does not match its content_sha256 (edited after jetfdi wrote "
            "it?); retrain or retune to change a bundle"
        )
    return from_json(obj, where)


def read_text(path: str | os.PathLike[str]) -> str:
    """A bundle file's text; a one-line error naming it when unreadable."""
    p = Path(path)
    try:
        return read_input(p).decode("utf-8")
    except NotRegularFileError as exc:
        raise BundleError(f"{p}: {exc.why}") from None
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
        raise BundleError(f"{p}: cannot read: {why}") from None


def load(path: str | os.PathLike[str]) -> Bundle:
    return loads(read_text(path), str(path))


__all__ = [
    "BOUND_COLUMNS",
    "DETECTION",
    "FAULT_NAMES",
    "INDEX_COLUMNS",
    "INPUT_COLUMNS",
    "ISOLATION",
    "SCHEMA",
    "Bundle",
    "BundleError",
    "Calibration",
    "DetectionPart",
    "Envelope",
    "FaultSignature",
    "IsolationNode",
    "IsolationPart",
    "IsolationRecord",
    "NodeFigures",
    "PhaseDetection",
    "PhaseIsolation",
    "PhaseSignatures",
    "RegimeModel",
    "RegimeReference",
    "ResidualVectorDetection",
    "Response",
    "RetuneRecord",
    "TrainingRecord",
    "VariantDetector",
    "content_hash",
    "dumps",
    "from_json",
    "load",
    "loads",
    "read_text",
    "save",
    "to_json",
]
