"""Detection method ``residual_vector`` in the bundle (issue 15): per phase
an envelope, the operating-condition inputs and the sensors watched, the
window and the threshold on the statistic, and per operating regime each
sensor's healthy reference (a basis of monomial terms shared by the
sensors, a weight matrix) with the whitening factor of its residuals. Each
type's writer (``to_json``), reader (``from_json``) and JSON Schema
(``json_schema``) sit together."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from jetfdi import corrected
from jetfdi.bundle_fields import (
    BOUND_COLUMNS,
    FAULT_NAMES,
    NUM,
    POS,
    WINDOW_SCHEMA,
    DetectionMethodPart,
    Envelope,
    agrees,
    fit_from_json,
    fit_schema,
    fmt,
    integer,
    known,
    names,
    need,
    nonempty_list,
    num,
    obj,
    one_of,
    positive,
    regime_from_json,
    regime_schema,
    schema_obj,
    window,
)
from jetfdi.calibration import ThresholdFit
from jetfdi.regimes import Regime
from jetfdi.snapshots import EGT, PHASES

METHOD = "residual_vector"
MAX_DEGREE = 3  # of a term, in all inputs together
# How the references see the operating point: the measured inputs as they
# are, or standard-day corrected (``jetfdi.corrected``: the references are
# functions of corrected.INPUTS and predict corrected readings).
CORRECTIONS = ("none", "standard-day")
STATISTICS = ("window", "scan")  # the window's statistic (ResidualVectorDetection)
OPTIONAL = ("correction", "statistic", "tracker")  # a phase's fields that may be absent
MAX_LEARN = 1000  # snapshots a tracker may learn from (as a window: one a flight)


@dataclass(frozen=True)
class Tracker:
    """The references re-based on the engine's own flights, and its slow
    deterioration followed (issue 29). The first ``learn`` snapshots after a
    new state (or ``relearn``: after a wash or a sensor change) are the
    engine's own healthy baseline: their mean relative residual b, no
    statistic, no alarm. After them the residual judged is e - b, and every
    snapshot that does not alarm moves b by ``gain`` (e - b): an
    exponentially weighted baseline with a memory of about 1 / gain
    snapshots, which follows a deterioration of thousands of flights and
    not a fault that alarms. The threshold beside it is calibrated with the
    tracker in the loop (its baseline's own noise widens the statistic)."""

    learn: int
    gain: float
    # per component fault (FAULT_NAMES order) the relative residuals' change
    # per % of a small loss (0.5 %) at the middle of the envelope, as the
    # simulator says: what a deterioration estimate reads the baseline's move
    # by (the isolation signatures are fitted over 0.5-10 %, where the response
    # bends: they under-read a few tenths of a percent by up to a fifth).
    # Empty: no simulator knew the engine; the estimate uses the signatures.
    influence: tuple[tuple[float, ...], ...] = ()
    # per watched sensor the threshold with that sensor declared failed
    # (``fdi_sensor_out``): the statistic of the sensors left has a degree of
    # freedom less, so its own threshold keeps the budget and no more.
    # Empty: no sensor can be declared failed.
    out_thresholds: tuple[float, ...] = ()
    # the matched test beside the scan (``jetfdi.methods.residual_vector.matched``):
    # None, the scan alone
    matched: Matched | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"learn": self.learn, "gain": self.gain}
        if self.influence:
            out["influence"] = [list(r) for r in self.influence]
        if self.out_thresholds:
            out["out_thresholds"] = list(self.out_thresholds)
        if self.matched is not None:
            out["matched"] = self.matched.to_json()
        return out

    @classmethod
    def from_json(cls, d: Any, at: str) -> Tracker:
        t = obj(d, at, ("learn", "gain"))
        known(t, at, ("learn", "gain", "influence", "out_thresholds", "matched"))
        learn = integer(t, "learn", at)
        need(learn <= MAX_LEARN, f"{at}.learn", f"at most {MAX_LEARN} snapshots (got {learn})")
        gain = positive(t, "gain", at)
        need(gain < 1.0, f"{at}.gain", f"must be below 1 (got {gain!r})")
        rows = t.get("influence", [])
        need(isinstance(rows, list) and len(rows) in (0, 8), f"{at}.influence",
             "a row per component fault (8) or none")  # fmt: skip
        infl = tuple(_numbers({"r": r}, "r", f"{at}.influence[{k}]") for k, r in enumerate(rows))
        outs = _numbers(t, "out_thresholds", at) if "out_thresholds" in t else ()
        need(all(v > 0 for v in outs), f"{at}.out_thresholds", "every threshold must be > 0")
        matched = Matched.from_json(t["matched"], f"{at}.matched") if "matched" in t else None
        return cls(learn, gain, infl, outs, matched)

    @staticmethod
    def json_schema() -> dict[str, Any]:
        return schema_obj(
            {
                "learn": {"type": "integer", "minimum": 1, "maximum": MAX_LEARN},
                "gain": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1},
                "influence": {"type": "array", "items": {"type": "array", "items": NUM}},
                "out_thresholds": {"type": "array", "items": POS},
                "matched": Matched.json_schema(),
            },
            optional=("influence", "out_thresholds", "matched"),
        )


@dataclass(frozen=True)
class Matched:
    """The matched test of a tracked phase (issue 29;
    ``jetfdi.methods.residual_vector.matched``): per regime each component
    fault's whitened signature as a unit direction divided by sqrt(window)
    (``directions[k]``: a row of the phase's sensors per fault of
    ``faults``, flat); the statistic is the square of the largest
    projection of the sum of the last ``window`` whitened vectors on them
    (0 when none is positive: faults are losses), alarming above
    ``threshold``."""

    window: int
    threshold: float
    threshold_fit: ThresholdFit
    faults: tuple[str, ...]
    directions: tuple[tuple[float, ...], ...]  # per regime: faults x sensors, by rows

    def to_json(self) -> dict[str, Any]:
        return {
            "window": self.window,
            "threshold": self.threshold,
            "threshold_fit": self.threshold_fit.to_json(),
            "faults": list(self.faults),
            "directions": [list(r) for r in self.directions],
        }

    @classmethod
    def from_json(cls, d: Any, at: str) -> Matched:
        keys = ("window", "threshold", "threshold_fit", "faults", "directions")
        m = obj(d, at, keys)
        known(m, at, keys)
        threshold = positive(m, "threshold", at)
        fit = fit_from_json(m["threshold_fit"], f"{at}.threshold_fit")
        agrees(threshold, fit, at, "threshold", "threshold_fit")
        faults = names(m, "faults", at, FAULT_NAMES, "component faults")
        need(len(set(faults)) == len(faults), f"{at}.faults", "a fault appears twice")
        dirs = tuple(
            _numbers({"r": r}, "r", f"{at}.directions[{k}]")
            for k, r in enumerate(nonempty_list(m, "directions", at))
        )
        return cls(window(m, "window", at), threshold, fit, faults, dirs)

    @staticmethod
    def json_schema() -> dict[str, Any]:
        return schema_obj(
            {
                "window": WINDOW_SCHEMA,
                "threshold": POS,
                "threshold_fit": fit_schema(),
                "faults": {"type": "array", "minItems": 1, "items": {"enum": list(FAULT_NAMES)}},
                "directions": {
                    "type": "array",
                    "minItems": 1,
                    "items": {"type": "array", "items": NUM},
                },
            }
        )


def _numbers(d: dict[str, Any], key: str, at: str, n: int | None = None) -> tuple[float, ...]:
    v = d[key]
    need(isinstance(v, list) and all(num(x) for x in v), f"{at}.{key}", "a list of finite numbers")
    need(n is None or len(v) == n, f"{at}.{key}", f"must have {n} entries (got {len(v)})")
    return tuple(float(x) for x in v)


@dataclass(frozen=True)
class RegimeReference:
    """One regime's references: the inputs' normalisation, the terms (each
    an exponent per input, total degree <= 3), the weights (sensor x term:
    y_hat_s = sum_k weights[s][k] term_k(x_n)), each sensor's level (the
    residual is (y - y_hat) / level) and the whitening factor, the inverse
    Cholesky factor of the healthy residual covariance as a packed lower
    triangle (row by row)."""

    regime: Regime
    lo: tuple[float, ...]
    hi: tuple[float, ...]
    terms: tuple[tuple[int, ...], ...]
    weights: tuple[tuple[float, ...], ...]
    level: tuple[float, ...]
    whitening: tuple[float, ...]
    figures: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {
            "regime": self.regime.to_dict(),
            "normalisation": {"min": list(self.lo), "max": list(self.hi)},
            "terms": [list(t) for t in self.terms],
            "weights": [list(w) for w in self.weights],
            "level": list(self.level),
            "whitening": list(self.whitening),
            "figures": self.figures,
        }

    @classmethod
    def from_json(cls, d: Any, at: str, n_inputs: int, n_sensors: int) -> RegimeReference:
        keys = ("regime", "normalisation", "terms", "weights", "level", "whitening", "figures")
        r = obj(d, at, keys)
        known(r, at, keys)
        norm = obj(r["normalisation"], f"{at}.normalisation", ("min", "max"))
        known(norm, f"{at}.normalisation", ("min", "max"))
        lo = _numbers(norm, "min", f"{at}.normalisation", n_inputs)
        hi = _numbers(norm, "max", f"{at}.normalisation", n_inputs)
        need(all(a <= b for a, b in zip(lo, hi, strict=True)), f"{at}.normalisation", "min <= max")
        terms = []
        for k, t in enumerate(nonempty_list(r, "terms", at)):
            ok = (
                isinstance(t, list)
                and len(t) == n_inputs
                and all(isinstance(e, int) and not isinstance(e, bool) and e >= 0 for e in t)
                and sum(t) <= MAX_DEGREE
            )
            need(
                ok, f"{at}.terms[{k}]", f"{n_inputs} exponents >= 0 of total degree <= {MAX_DEGREE}"
            )
            terms.append(tuple(t))
        need(terms[0] == (0,) * n_inputs, f"{at}.terms[0]", "must be the constant term")
        need(len(set(terms)) == len(terms), f"{at}.terms", "a term appears twice")
        w = r["weights"]
        need(isinstance(w, list) and len(w) == n_sensors, f"{at}.weights", f"{n_sensors} rows")
        weights = tuple(
            _numbers({"w": row}, "w", f"{at}.weights[{s}]", len(terms)) for s, row in enumerate(w)
        )
        level = _numbers(r, "level", at, n_sensors)
        need(all(x > 0 for x in level), f"{at}.level", "every level must be > 0")
        white = _numbers(r, "whitening", at, n_sensors * (n_sensors + 1) // 2)
        diag = [white[i * (i + 1) // 2 + i] for i in range(n_sensors)]
        need(
            all(x > 0 for x in diag),
            f"{at}.whitening",
            "the diagonal of a whitening factor must be > 0 (a positive definite covariance)",
        )
        need(isinstance(r["figures"], dict), f"{at}.figures", "must be an object")
        return cls(
            regime_from_json(r["regime"], f"{at}.regime"),
            lo,
            hi,
            tuple(terms),
            weights,
            level,
            white,
            r["figures"],
        )

    @staticmethod
    def json_schema() -> dict[str, Any]:
        numbers = {"type": "array", "items": NUM}
        return schema_obj(
            {
                "regime": regime_schema(),
                "normalisation": schema_obj({"min": numbers, "max": numbers}),
                "terms": {
                    "type": "array",
                    "minItems": 1,
                    "items": {"type": "array", "items": {"type": "integer", "minimum": 0}},
                },
                "weights": {"type": "array", "items": numbers},
                "level": {"type": "array", "items": POS},
                "whitening": numbers,
                "figures": {"type": "object"},
            }
        )


@dataclass(frozen=True)
class ResidualVectorDetection(DetectionMethodPart):
    """A phase's detector of method ``residual_vector``: every watched
    sensor's residual from its healthy reference, whitened, summed over the
    window; the statistic is |sum|^2 / window (chi-square with as many
    degrees of freedom as sensors when healthy and the whitening exact),
    alarming above ``threshold``. With ``statistic`` "scan" the sum is taken
    over each of the last 1..window snapshots and the largest |sum|^2 / k is
    the statistic (a generalised likelihood ratio of a persistent shift that
    began k snapshots ago: a large shift alarms at k = 1, a small one
    accumulates), decided from the first snapshot on."""

    METHOD: ClassVar[str] = METHOD
    DEFAULT_ISOLATION: ClassVar[str] = "signatures"

    phase: str
    envelope: Envelope
    inputs: tuple[str, ...]
    sensors: tuple[str, ...]
    window: int
    threshold: float
    threshold_fit: ThresholdFit
    regimes: tuple[RegimeReference, ...]
    correction: str = "none"
    statistic: str = "window"  # or "scan" (above)
    tracker: Tracker | None = None  # re-based on the engine's own flights (Tracker)

    @property
    def basis_inputs(self) -> tuple[str, ...]:
        """The variables the references are functions of."""
        return corrected.INPUTS if self.correction == "standard-day" else self.inputs

    def regime_boxes(self) -> tuple[Regime, ...]:
        return tuple(r.regime for r in self.regimes)

    @property
    def sensors_can_fail(self) -> bool:
        """Whether a watched sensor may be declared failed: no regime is
        bounded on one (the regime is then read without it)."""
        return not {b.column for r in self.regimes for b in r.regime.bounds} & set(self.sensors)

    def _statistic_text(self) -> str:
        if self.statistic == "scan":
            return f"scan over the last 1..{self.window} snapshots: max over k of |S(k)|^2 / k"
        return f"window {self.window}: W |mean whitened residual|^2"

    def summary(self) -> list[str]:
        f = self.threshold_fit
        out = [
            f"{self.phase}.residual_vector ({self._statistic_text()}, threshold "
            f"{self.threshold:.4g}, {f.method}, "
            f"{f.samples} healthy {'rows' if f.method.startswith('sequence-') else 'statistics'}; "
            f"{len(self.sensors)} sensors; references on "
            f"{'standard-day corrected' if self.correction == 'standard-day' else 'measured'} "
            f"{', '.join(self.basis_inputs)}):"
        ]
        if self.tracker is not None:
            out.append(
                f"  tracked: re-based on the engine's first {self.tracker.learn} snapshots, "
                f"then a baseline of gain {self.tracker.gain:g} on every one that does not alarm"
            )
            m = self.tracker.matched
            if m is not None:
                out.append(
                    f"  matched test: the last {m.window} snapshots along {len(m.faults)} "
                    f"faults' signatures, threshold {m.threshold:.4g} ({m.threshold_fit.method})"
                )
        for r in self.regimes:
            fig = r.figures
            egt = fig.get("out_of_fold_max_abs", {}).get(EGT)
            out.append(
                f"  {r.regime.name}: {len(r.terms)} terms (ridge {fig.get('ridge', 0):.0e}), "
                f"{fig.get('rows')} healthy rows, out-of-fold max |EGT error| {fmt(egt)}"
            )
        return out

    def to_json(self) -> dict[str, Any]:
        return {
            "method": self.METHOD,
            "phase": self.phase,
            "envelope": self.envelope.to_json(),
            "inputs": list(self.inputs),
            "sensors": list(self.sensors),
            "correction": self.correction,
            "window": self.window,
            **({"statistic": self.statistic} if self.statistic != "window" else {}),
            **({"tracker": self.tracker.to_json()} if self.tracker is not None else {}),
            "threshold": self.threshold,
            "threshold_fit": self.threshold_fit.to_json(),
            "regimes": [r.to_json() for r in self.regimes],
        }

    @classmethod
    def from_json(cls, d: Any, at: str) -> ResidualVectorDetection:
        keys = ("method", "phase", "envelope", "inputs", "sensors", "window", "threshold")
        p = obj(d, at, (*keys, "threshold_fit", "regimes"))
        known(p, at, (*keys, "threshold_fit", "regimes", *OPTIONAL))
        need(p["method"] == METHOD, f"{at}.method", f"must be {METHOD!r}")
        correction = str(p.get("correction", "none"))
        if "correction" in p:
            one_of(p, "correction", at, CORRECTIONS)
        statistic = str(p.get("statistic", "window"))
        if "statistic" in p:
            one_of(p, "statistic", at, STATISTICS)
        one_of(p, "phase", at, PHASES)
        cols = []
        for key in ("inputs", "sensors"):
            v = names(p, key, at, BOUND_COLUMNS, "snapshot columns")
            need(len(set(v)) == len(v), f"{at}.{key}", "a column appears twice")
            cols.append(v)
        inputs, sensors = cols
        need(not set(inputs) & set(sensors), f"{at}.sensors", "an input cannot also be watched")
        n_basis = len(inputs)
        if correction == "standard-day":
            need(
                inputs == corrected.MEASURED,
                f"{at}.inputs",
                f"a standard-day correction reads {list(corrected.MEASURED)}, in this order",
            )
            bad = [s for s in sensors if not s.endswith(("_rpm", "_K", "_Pa"))]
            need(not bad, f"{at}.sensors", f"no standard-day correction for {bad}")
            n_basis = len(corrected.INPUTS)
        regs = tuple(
            RegimeReference.from_json(r, f"{at}.regimes[{k}]", n_basis, len(sensors))
            for k, r in enumerate(nonempty_list(p, "regimes", at))
        )
        envelope = Envelope.from_json(p["envelope"], f"{at}.envelope")
        blind = sorted({b.column for b in envelope.bounds} & set(sensors))
        need(
            not blind,
            f"{at}.envelope",
            f"bounds a watched sensor ({', '.join(blind)}): a fault that moves it would be "
            "out of envelope and never alarm",
        )
        threshold = positive(p, "threshold", at)
        fit = fit_from_json(p["threshold_fit"], f"{at}.threshold_fit")
        agrees(threshold, fit, at, "threshold", "threshold_fit")
        tracker = Tracker.from_json(p["tracker"], f"{at}.tracker") if "tracker" in p else None
        need(tracker is None or statistic == "scan", f"{at}.tracker", "a tracked phase scans")
        need(
            tracker is None or all(len(r) == len(sensors) for r in tracker.influence),
            f"{at}.tracker.influence",
            f"a value per watched sensor ({len(sensors)}) in every row",
        )
        need(
            tracker is None or len(tracker.out_thresholds) in (0, len(sensors)),
            f"{at}.tracker.out_thresholds",
            f"a threshold per watched sensor ({len(sensors)}) or none",
        )
        m = tracker.matched if tracker is not None else None
        need(
            m is None or (len(m.directions) == len(regs) and all(
                len(r) == len(m.faults) * len(sensors) for r in m.directions)),
            f"{at}.tracker.matched.directions",
            f"per regime ({len(regs)}) a row of the {len(sensors)} sensors per fault",
        )  # fmt: skip
        need(
            m is None or m.window <= window(p, "window", at),
            f"{at}.tracker.matched.window",
            "at most the scan's window (its sum is one of the scan's)",
        )
        bounding = sorted({b.column for r in regs for b in r.regime.bounds} & set(sensors))
        need(
            tracker is None or not tracker.out_thresholds or not bounding,
            f"{at}.tracker.out_thresholds",
            f"a regime is bounded on a watched sensor ({', '.join(bounding)}): none can be "
            "declared failed (the regime would be read from it)",
        )
        return cls(
            str(p["phase"]),
            envelope,
            inputs,
            sensors,
            window(p, "window", at),
            threshold,
            fit,
            regs,
            correction,
            statistic,
            tracker,
        )

    @staticmethod
    def json_schema() -> dict[str, Any]:
        columns = {"type": "array", "minItems": 1, "items": {"enum": list(BOUND_COLUMNS)}}
        return schema_obj(
            {
                "method": {"const": METHOD},
                "phase": {"enum": list(PHASES)},
                "envelope": Envelope.json_schema(),
                "inputs": columns,
                "sensors": columns,
                "correction": {"enum": list(CORRECTIONS)},
                "window": WINDOW_SCHEMA,
                "statistic": {"enum": list(STATISTICS)},
                "tracker": Tracker.json_schema(),
                "threshold": POS,
                "threshold_fit": fit_schema(),
                "regimes": {"type": "array", "minItems": 1, "items": RegimeReference.json_schema()},
            },
            optional=OPTIONAL,  # absent: "none", "window", no tracker, as before
        )
