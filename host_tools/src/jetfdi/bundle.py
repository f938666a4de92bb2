"""The model bundle: versioned JSON, the single source the C is generated
from (DESIGN.md "Model bundle"), as typed classes.

Layout (schema 3; the JSON Schema is published beside the package, see
``jetfdi.bundle_schema``)::

    Bundle
      budget        the stated false-alarm budget and how thresholds were set
      phases[]      PhaseDetection: phase, envelope, rule ("any"), variants[]
        variants[]  VariantDetector: variant, inputs, window, threshold (on
                    the window mean of r / scale), its fit, regimes[]
          regimes[] RegimeModel: regime box, model, scale_K (window-1
                    threshold in K) and its fit, free-form figures
      isolation[]   PhaseIsolation: phase, window, objective, nodes[] (node 0
                    the root: class A / class B faults, fault index, healthy
                    mean, threshold, children), isolable ranges, sources
      training      what trained it (settings, seed, data digests)

Written atomically with sorted keys and round-tripping floats, so the same
data and seed give the same bytes; no timestamps, paths or timings go in.
``content_sha256`` is the hash of the rest of the file: ``load`` refuses a
bundle whose content does not match it, so a hand edit is caught before
anything is generated from it. Loading validates every field and names the
first bad one by its path (``phases[1].variants[0].regimes[3].scale_K``).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import stat
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from jetfdi import __version__
from jetfdi.calibration import CONFIDENCE, Budget, CalibrationError, ThresholdFit
from jetfdi.model import ExplicitModel, ModelError
from jetfdi.regimes import Bound, Regime
from jetfdi.snapshots import (
    CONDITION_COLUMNS,
    EGT,
    FAULTS,
    PHASES,
    SENSOR_COLUMNS,
    atomic_write_text,
)

SCHEMA = 3
OBJECTIVES = ("thesis", "margin")
RULES = ("any",)
VARIANT_NAMES = ("external", "internal")
TOP_LEVEL = (
    "schema",
    "generator",
    "calibration",
    "phases",
    "training",
    "isolation",
    "content_sha256",
)
# Snapshot columns a model may read and a regime or envelope may bound.
INPUT_COLUMNS: tuple[str, ...] = tuple(c for c in (*CONDITION_COLUMNS, *SENSOR_COLUMNS) if c != EGT)
BOUND_COLUMNS: tuple[str, ...] = (*CONDITION_COLUMNS, *SENSOR_COLUMNS)
INDEX_COLUMNS = BOUND_COLUMNS  # a fault index may read EGT too (thesis 4.1.3)
METHODS = ("order-statistic", "exponential-tail", "thesis-max", "unit")
SENSOR_NOISE = ("none", "default", "unknown")
FAULT_NAMES = FAULTS[1:]
CALIBRATION_SOURCES = ("data", "simulator")


class BundleError(ValueError):
    pass


# ---- typed bundle ----------------------------------------------------------------
@dataclass(frozen=True)
class Envelope:
    """Where the phase's models were validated: per column [min, max] of the
    healthy rows, widened by ``margin`` x span on each side. A snapshot
    outside it gets OUT_OF_ENVELOPE and changes nothing."""

    bounds: tuple[Bound, ...]
    margin: float

    def widened(self) -> tuple[Bound, ...]:
        out = []
        for b in self.bounds:
            w = self.margin * (b.hi - b.lo)
            out.append(Bound(b.column, b.lo - w, b.hi + w))
        return tuple(out)


@dataclass(frozen=True)
class RegimeModel:
    regime: Regime
    model: ExplicitModel
    scale_K: float  # window-1 threshold of this regime in K; residuals are divided by it
    scale_fit: ThresholdFit
    figures: dict[str, Any] = field(default_factory=dict)  # training / calibration figures


@dataclass(frozen=True)
class VariantDetector:
    variant: str
    window: int
    threshold: float  # on |window mean of r / scale_K|; 1 for a window of 1
    threshold_fit: ThresholdFit
    regimes: tuple[RegimeModel, ...]

    @property
    def id(self) -> str:
        return self.variant

    def threshold_K(self, k: int) -> float:
        return self.threshold * self.regimes[k].scale_K


@dataclass(frozen=True)
class PhaseDetection:
    phase: str
    envelope: Envelope
    rule: str  # "any": the phase alarms when any variant does
    variants: tuple[VariantDetector, ...]

    def regime_boxes(self) -> tuple[Regime, ...]:
        """The phase's regimes (every variant has the same boxes, in order)."""
        return tuple(rm.regime for rm in self.variants[0].regimes)

    def variant(self, name: str) -> VariantDetector | None:
        return next((v for v in self.variants if v.variant == name), None)


@dataclass(frozen=True)
class Calibration:
    """How the thresholds were set: the budget, where the healthy statistics
    came from, and the sensor noise they carried."""

    budget: Budget
    source: str  # data | simulator
    sensor_noise: str  # none | default (simulator) | unknown (the user's data)
    engine: str | None = None  # the simulator's engine model when source is simulator


@dataclass(frozen=True)
class IsolationNode:
    """One node of a phase's fault tree as it ships: the fault index F, its
    healthy mean (residual R = F - healthy_mean), the threshold on |window
    mean of R| (above: class A, else class B) and the children (node
    indices; None where the class is a single fault, the leaf)."""

    a: tuple[str, ...]
    b: tuple[str, ...]
    index: ExplicitModel
    healthy_mean: float
    threshold: float
    child_a: int | None
    child_b: int | None
    figures: dict[str, Any] = field(default_factory=dict)

    @property
    def faults(self) -> tuple[str, ...]:
        return self.a + self.b


@dataclass(frozen=True)
class PhaseIsolation:
    """A phase's isolation: the tree (node 0 the root), the isolation window,
    the index objective it was trained with, per fault its isolable severity
    range along its path (min, max in %; None where the tree sets no limit,
    min None: not isolable up to the top of the range), and where the
    signatures, training sets and responses came from."""

    phase: str
    window: int
    objective: str
    nodes: tuple[IsolationNode, ...]
    isolable: dict[str, tuple[float | None, float | None]]
    sources: dict[str, str]

    @property
    def faults(self) -> tuple[str, ...]:
        return self.nodes[0].faults


@dataclass(frozen=True)
class Bundle:
    calibration: Calibration
    phases: tuple[PhaseDetection, ...]
    training: dict[str, Any]
    generator: dict[str, str] = field(
        default_factory=lambda: {"tool": "jetfdi", "version": __version__}
    )
    isolation: tuple[PhaseIsolation, ...] = ()

    def phase(self, name: str) -> PhaseDetection | None:
        return next((p for p in self.phases if p.phase == name), None)

    def isolation_of(self, name: str) -> PhaseIsolation | None:
        return next((p for p in self.isolation if p.phase == name), None)

    def with_phases(self, phases: Sequence[PhaseDetection], **training: Any) -> Bundle:
        return replace(self, phases=tuple(phases), training={**self.training, **training})


# ---- JSON -------------------------------------------------------------------------
def to_json(b: Bundle) -> dict[str, Any]:
    c = b.calibration
    return {
        "schema": SCHEMA,
        "generator": dict(b.generator),
        "calibration": {
            "false_alarm_rate": c.budget.per_sequence,
            "sequence_flights": c.budget.sequence_flights,
            "rule": c.budget.rule,
            "margin": c.budget.margin,
            "source": c.source,
            "sensor_noise": c.sensor_noise,
            "engine": c.engine,
        },
        "phases": [
            {
                "phase": p.phase,
                "rule": p.rule,
                "envelope": {
                    "margin": p.envelope.margin,
                    "bounds": [bd.to_dict() for bd in p.envelope.bounds],
                },
                "variants": [
                    {
                        "variant": v.variant,
                        "window": v.window,
                        "threshold": v.threshold,
                        "threshold_fit": v.threshold_fit.to_json(),
                        "regimes": [
                            {
                                "regime": rm.regime.to_dict(),
                                "model": rm.model.to_dict(),
                                "scale_K": rm.scale_K,
                                "scale_fit": rm.scale_fit.to_json(),
                                "threshold_K": v.threshold * rm.scale_K,
                                "figures": rm.figures,
                            }
                            for rm in v.regimes
                        ],
                    }
                    for v in p.variants
                ],
            }
            for p in b.phases
        ],
        "training": b.training,
        "isolation": [
            {
                "phase": pi.phase,
                "window": pi.window,
                "objective": pi.objective,
                "nodes": [
                    {
                        "class_a": list(nd.a),
                        "class_b": list(nd.b),
                        "index": nd.index.to_dict(),
                        "healthy_mean": nd.healthy_mean,
                        "threshold": nd.threshold,
                        "child_a": nd.child_a,
                        "child_b": nd.child_b,
                        "figures": nd.figures,
                    }
                    for nd in pi.nodes
                ],
                "isolable": {
                    f: {"min_pct": lo, "max_pct": hi} for f, (lo, hi) in pi.isolable.items()
                },
                "sources": dict(pi.sources),
            }
            for pi in b.isolation
        ],
    }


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
    """Validate (by a round trip through the loader) and write atomically."""
    text = dumps(b)
    from_json(json.loads(text), str(path))
    check_output_path(path, inputs)
    atomic_write_text(path, text)


def loads(text: str, where: str) -> Bundle:
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BundleError(f"{where}:{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}") from None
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
        return p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
        raise BundleError(f"{p}: cannot read: {why}") from None


def load(path: str | os.PathLike[str]) -> Bundle:
    return loads(read_text(path), str(path))


def file_digest(path: str | os.PathLike[str]) -> dict[str, Any]:
    data = Path(path).read_bytes()
    return {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}


# ---- output paths --------------------------------------------------------------------
def check_output_path(
    path: str | os.PathLike[str], inputs: Sequence[str | os.PathLike[str]] = ()
) -> None:
    """An output may be a new path or an existing regular file, never a
    symlink, FIFO, device or directory, and never one of the inputs."""
    if str(path) == "":
        raise OSError("an output path is empty")
    p = Path(path)
    try:
        st = os.lstat(p)
    except FileNotFoundError:
        if not p.parent.is_dir():
            raise OSError(f"{p}: directory {p.parent} does not exist") from None
        return
    if stat.S_ISLNK(st.st_mode):
        raise OSError(f"{p}: is a symbolic link; give the real path or a new one")
    if not stat.S_ISREG(st.st_mode):
        raise OSError(f"{p}: not a regular file; refusing to replace it")
    if not os.access(p, os.W_OK):
        raise OSError(f"{p}: not writable; refusing to replace it")
    for q in inputs:
        try:
            if os.path.samefile(p, q):
                raise OSError(f"{p}: is also an input (--data/--bundle); choose another --out")
        except FileNotFoundError:
            continue


# ---- validation ----------------------------------------------------------------------
def _check_schema(obj: dict[str, Any], where: str) -> None:
    s = obj.get("schema")
    if s == SCHEMA:
        return
    if isinstance(s, int) and not isinstance(s, bool) and s < SCHEMA:
        raise BundleError(
            f"{where}: schema {s} (written by an older jetfdi); this jetfdi "
            f"{__version__} reads schema {SCHEMA} (thresholds for a stated false-alarm "
            "rate, and the fault tree for isolation): train the bundle again"
        )
    raise BundleError(f"{where}: schema {s!r}; this jetfdi {__version__} reads schema {SCHEMA}")


def _need(ok: bool, at: str, rule: str) -> None:
    if not ok:
        raise BundleError(f"{at}: {rule}")


def _obj(d: Any, at: str, keys: Sequence[str]) -> dict[str, Any]:
    _need(isinstance(d, dict), at, "must be an object")
    for k in keys:
        _need(k in d, at, f"missing {k!r}")
    return d  # type: ignore[no-any-return]


def _num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _positive(d: dict[str, Any], key: str, at: str) -> float:
    v = d[key]
    _need(_num(v) and v > 0, f"{at}.{key}", f"must be a finite number > 0 (got {v!r})")
    return float(v)


def _int(d: dict[str, Any], key: str, at: str, lo: int = 1) -> int:
    v = d[key]
    _need(
        isinstance(v, int) and not isinstance(v, bool) and v >= lo,
        f"{at}.{key}",
        f"must be an integer >= {lo} (got {v!r})",
    )
    return int(v)


def _list(d: dict[str, Any], key: str, at: str) -> list[Any]:
    v = d[key]
    _need(isinstance(v, list) and bool(v), f"{at}.{key}", "must be a non-empty list")
    return v  # type: ignore[no-any-return]


def _rate(d: dict[str, Any], key: str, at: str) -> float:
    v = d[key]
    _need(_num(v) and 0 <= v <= 1, f"{at}.{key}", f"must be a probability (got {v!r})")
    return float(v)


def _fit(d: Any, at: str) -> ThresholdFit:
    keys = (
        "method",
        "value",
        "samples",
        "target_per_flight",
        "expected_per_flight",
        "upper_per_flight",
        "largest_abs",
    )
    d = _obj(d, at, keys)
    _need(d["method"] in METHODS, f"{at}.method", f"one of {', '.join(METHODS)}")
    _need(d.get("confidence", CONFIDENCE) == CONFIDENCE, f"{at}.confidence", f"{CONFIDENCE}")
    largest = d["largest_abs"]
    _need(_num(largest) and largest >= 0, f"{at}.largest_abs", "a finite number >= 0")
    return ThresholdFit(
        str(d["method"]),
        _positive(d, "value", at),
        _int(d, "samples", at, 0),
        _rate(d, "target_per_flight", at),
        _rate(d, "expected_per_flight", at),
        _rate(d, "upper_per_flight", at),
        float(largest),
    )


def _bounds(d: Any, at: str, closed: bool) -> tuple[Bound, ...]:
    _need(isinstance(d, list), at, "must be a list of {column, min, max}")
    out = []
    for k, b in enumerate(d):
        here = f"{at}[{k}]"
        b = _obj(b, here, ("column", "min", "max"))
        _need(
            b["column"] in BOUND_COLUMNS,
            f"{here}.column",
            f"{b['column']!r} is not a snapshot column ({', '.join(BOUND_COLUMNS)})",
        )
        for key in ("min", "max"):
            v = b[key]
            ok = _num(v) if closed else (v is None or _num(v))
            _need(ok, f"{here}.{key}", "must be a finite number" + ("" if closed else " or null"))
        bd = Bound.from_dict(b)
        _need(bd.lo < bd.hi or (closed and bd.lo <= bd.hi), here, "min must be below max")
        out.append(bd)
    return tuple(out)


def _regime(d: Any, at: str) -> Regime:
    d = _obj(d, at, ("name", "bounds"))
    _need(isinstance(d["name"], str), f"{at}.name", "must be a string")
    return Regime(d["name"], _bounds(d["bounds"], f"{at}.bounds", closed=False))


def _model(d: Any, at: str, allowed: Sequence[str] = INPUT_COLUMNS) -> ExplicitModel:
    try:
        m = ExplicitModel.from_dict(d, at)
    except ModelError as exc:
        raise BundleError(str(exc)) from None
    for c in m.inputs:
        _need(c in allowed, f"{at}.inputs", f"{c!r} is not a model input column")
    return m


def from_json(obj: Any, where: str) -> Bundle:
    obj = _obj(obj, where, ("schema", "generator", "calibration", "phases", "training"))
    _check_schema(obj, where)
    extra = sorted(set(obj) - set(TOP_LEVEL))
    _need(not extra, f"{where}: {', '.join(extra) if extra else ''}", "unknown field(s)")
    gen = _obj(obj["generator"], f"{where}: generator", ("tool", "version"))
    c = _obj(
        obj["calibration"],
        f"{where}: calibration",
        ("false_alarm_rate", "sequence_flights", "rule", "margin", "source", "sensor_noise"),
    )
    at = f"{where}: calibration"
    try:
        budget = Budget(
            _rate(c, "false_alarm_rate", at),
            _int(c, "sequence_flights", at),
            str(c["rule"]),
            _positive(c, "margin", at),
        )
    except CalibrationError as exc:
        raise BundleError(f"{at}: {exc}") from None
    _need(c["source"] in CALIBRATION_SOURCES, f"{at}.source", " or ".join(CALIBRATION_SOURCES))
    _need(c["sensor_noise"] in SENSOR_NOISE, f"{at}.sensor_noise", " or ".join(SENSOR_NOISE))
    engine = c.get("engine")
    _need(engine is None or isinstance(engine, str), f"{at}.engine", "a model name or null")
    cal = Calibration(budget, str(c["source"]), str(c["sensor_noise"]), engine)
    _need(isinstance(obj["training"], dict), f"{where}: training", "must be an object")
    _need(
        isinstance(obj["phases"], list) and bool(obj["phases"]),
        f"{where}: phases",
        "a non-empty list",
    )
    phases = []
    seen: set[str] = set()
    for i, p in enumerate(_list(obj, "phases", f"{where}:")):
        at = f"{where}: phases[{i}]"
        p = _obj(p, at, ("phase", "rule", "envelope", "variants"))
        _need(p["phase"] in PHASES, f"{at}.phase", f"one of {', '.join(PHASES)}")
        _need(p["phase"] not in seen, f"{at}.phase", f"{p['phase']} appears twice")
        seen.add(p["phase"])
        _need(p["rule"] in RULES, f"{at}.rule", f"one of {', '.join(RULES)}")
        env = _obj(p["envelope"], f"{at}.envelope", ("margin", "bounds"))
        margin = env["margin"]
        _need(_num(margin) and 0 <= margin <= 1, f"{at}.envelope.margin", "a number in [0, 1]")
        envelope = Envelope(_bounds(env["bounds"], f"{at}.envelope.bounds", True), float(margin))
        variants = []
        for j, v in enumerate(_list(p, "variants", at)):
            vat = f"{at}.variants[{j}]"
            v = _obj(v, vat, ("variant", "window", "threshold", "threshold_fit", "regimes"))
            _need(
                v["variant"] in VARIANT_NAMES,
                f"{vat}.variant",
                f"one of {', '.join(VARIANT_NAMES)}",
            )
            regs = []
            for k, r in enumerate(_list(v, "regimes", vat)):
                rat = f"{vat}.regimes[{k}]"
                r = _obj(r, rat, ("regime", "model", "scale_K", "scale_fit", "figures"))
                _need(isinstance(r["figures"], dict), f"{rat}.figures", "must be an object")
                regs.append(
                    RegimeModel(
                        _regime(r["regime"], f"{rat}.regime"),
                        _model(r["model"], f"{rat}.model"),
                        _positive(r, "scale_K", rat),
                        _fit(r["scale_fit"], f"{rat}.scale_fit"),
                        r["figures"],
                    )
                )
            thr = _positive(v, "threshold", vat)
            for k, (r, rm) in enumerate(zip(v["regimes"], regs, strict=True)):
                t_k = r.get("threshold_K")
                _need(
                    t_k is None
                    or (_num(t_k) and math.isclose(t_k, thr * rm.scale_K, rel_tol=1e-12)),
                    f"{vat}.regimes[{k}].threshold_K",
                    "must equal threshold x scale_K (it is derived, not a setting)",
                )
            vd = VariantDetector(
                str(v["variant"]),
                _int(v, "window", vat),
                _positive(v, "threshold", vat),
                _fit(v["threshold_fit"], f"{vat}.threshold_fit"),
                tuple(regs),
            )
            variants.append(vd)
        boxes = [tuple(rm.regime for rm in v.regimes) for v in variants]
        _need(all(b == boxes[0] for b in boxes), f"{at}.variants", "must share the same regimes")
        names = [v.variant for v in variants]
        _need(len(set(names)) == len(names), f"{at}.variants", "a variant appears twice")
        phases.append(PhaseDetection(str(p["phase"]), envelope, str(p["rule"]), tuple(variants)))
    iso = obj.get("isolation", [])
    _need(isinstance(iso, list), f"{where}: isolation", "must be a list (one entry per phase)")
    isolation = tuple(_isolation(pi, f"{where}: isolation[{i}]", seen) for i, pi in enumerate(iso))
    names = [pi.phase for pi in isolation]
    _need(len(set(names)) == len(names), f"{where}: isolation", "a phase appears twice")
    return Bundle(
        cal,
        tuple(phases),
        dict(obj["training"]),
        {"tool": str(gen["tool"]), "version": str(gen["version"])},
        isolation,
    )


def _child(d: dict[str, Any], key: str, at: str, n: int, i: int) -> int | None:
    v = d[key]
    if v is None:
        return None
    _need(
        isinstance(v, int) and not isinstance(v, bool) and i < v < n,
        f"{at}.{key}",
        f"must be null or a node index after this one and below {n} (got {v!r})",
    )
    return int(v)


def _pct(v: Any, at: str) -> float | None:
    _need(v is None or (_num(v) and 0 <= v <= 100), at, "must be null or a severity in [0, 100] %")
    return None if v is None else float(v)


def _isolation(d: Any, at: str, detected: set[str]) -> PhaseIsolation:
    """A phase's tree: faults known, each node's classes disjoint, children
    after their parent (so the walk goes strictly down and ends), every
    child's faults exactly its class, every node reached once, every leaf a
    single fault, thresholds positive and finite."""
    d = _obj(d, at, ("phase", "window", "objective", "nodes", "isolable", "sources"))
    _need(d["phase"] in detected, f"{at}.phase", "must be a phase the bundle detects")
    _need(d["objective"] in OBJECTIVES, f"{at}.objective", f"one of {', '.join(OBJECTIVES)}")
    raw = _list(d, "nodes", at)
    nodes: list[IsolationNode] = []
    for i, nd in enumerate(raw):
        nat = f"{at}.nodes[{i}]"
        nd = _obj(
            nd,
            nat,
            (
                "class_a",
                "class_b",
                "index",
                "healthy_mean",
                "threshold",
                "child_a",
                "child_b",
                "figures",
            ),
        )
        classes = []
        for key in ("class_a", "class_b"):
            v = nd[key]
            _need(
                isinstance(v, list) and bool(v) and all(f in FAULT_NAMES for f in v),
                f"{nat}.{key}",
                f"a non-empty list of faults ({', '.join(FAULT_NAMES)})",
            )
            classes.append(tuple(v))
        a, b = classes
        _need(
            not set(a) & set(b) and len(set(a + b)) == len(a + b), nat, "classes must be disjoint"
        )
        hm = nd["healthy_mean"]
        _need(_num(hm), f"{nat}.healthy_mean", "must be a finite number")
        _need(isinstance(nd["figures"], dict), f"{nat}.figures", "must be an object")
        nodes.append(
            IsolationNode(
                a,
                b,
                _model(nd["index"], f"{nat}.index", INDEX_COLUMNS),
                float(hm),
                _positive(nd, "threshold", nat),
                _child(nd, "child_a", nat, len(raw), i),
                _child(nd, "child_b", nat, len(raw), i),
                nd["figures"],
            )
        )
    reached = [0] * len(nodes)
    reached[0] = 1
    for i, nd in enumerate(nodes):
        for cls, child, key in ((nd.a, nd.child_a, "child_a"), (nd.b, nd.child_b, "child_b")):
            nat = f"{at}.nodes[{i}].{key}"
            if child is None:
                _need(len(cls) == 1, nat, "null only where the class is a single fault (a leaf)")
            else:
                _need(
                    set(nodes[child].faults) == set(cls),
                    nat,
                    "the child must split exactly this class",
                )
                reached[child] += 1
    _need(all(r == 1 for r in reached), f"{at}.nodes", "every node must be reached exactly once")
    iso = _obj(d["isolable"], f"{at}.isolable", ())
    _need(set(iso) == set(nodes[0].faults), f"{at}.isolable", "one entry per fault of the tree")
    isolable = {}
    for f in nodes[0].faults:
        r = _obj(iso[f], f"{at}.isolable.{f}", ("min_pct", "max_pct"))
        isolable[f] = (
            _pct(r["min_pct"], f"{at}.isolable.{f}.min_pct"),
            _pct(r["max_pct"], f"{at}.isolable.{f}.max_pct"),
        )
    src = d["sources"]
    _need(
        isinstance(src, dict) and all(isinstance(v, str) for v in src.values()),
        f"{at}.sources",
        "an object of strings",
    )
    return PhaseIsolation(
        str(d["phase"]),
        _int(d, "window", at),
        str(d["objective"]),
        tuple(nodes),
        isolable,
        dict(src),
    )
