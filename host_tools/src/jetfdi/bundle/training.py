"""The bundle's ``training`` record: what made it (settings, seeds, the data's
digests, where isolation's training sets came from) and every retune since.
Provenance only: nothing onboard reads it; retune, the isolation studies and
the plots read the seeds and sources to redraw the same sets.

Writer, reader and JSON Schema side by side. The reader is lenient where
older writers were (a bundle built by hand may carry only ``seed``): an
optional field missing from the file is None, never invented; a required
one of the wrong type is refused.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from jetfdi.bundle_fields import BundleError, need, num, obj, schema_obj


def _opt_int(d: dict[str, Any], key: str, at: str) -> int | None:
    v = d.get(key)
    need(
        v is None or (isinstance(v, int) and not isinstance(v, bool)),
        f"{at}.{key}",
        "must be an integer",
    )
    return None if v is None else int(v)


def _int(d: dict[str, Any], key: str, at: str) -> int:
    v = _opt_int(d, key, at)
    if v is None:
        raise BundleError(f"{at}.{key}: must be an integer")
    return v


def _str(d: dict[str, Any], key: str, at: str) -> str:
    v = d.get(key)
    need(isinstance(v, str), f"{at}.{key}", "must be a string")
    return str(v)


def _opt_str(d: dict[str, Any], key: str, at: str) -> str | None:
    v = d.get(key)
    need(v is None or isinstance(v, str), f"{at}.{key}", "must be a string")
    return None if v is None else str(v)


def _opt_obj(d: dict[str, Any], key: str, at: str) -> dict[str, Any] | None:
    v = d.get(key)
    need(v is None or isinstance(v, dict), f"{at}.{key}", "must be an object")
    return None if v is None else dict(v)


@dataclass(frozen=True)
class IsolationRecord:
    """How the isolation part was trained: ``source`` data, simulator or
    none; for the simulator its engine, sensor noise and the seed of each
    phase's training sets; the index objective, window, seed and GP settings."""

    source: str
    engine: str | None
    sensor_noise: str | None
    set_seeds: dict[str, int]
    objective: str
    window: int
    seed: int
    settings: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        return {
            "source": self.source,
            "engine": self.engine,
            "sensor_noise": self.sensor_noise,
            "set_seeds": dict(self.set_seeds),
            "objective": self.objective,
            "window": self.window,
            "seed": self.seed,
            "settings": dict(self.settings),
        }

    @classmethod
    def from_json(cls, d: Any, at: str) -> IsolationRecord:
        d = obj(d, at, ("source", "objective", "window", "seed", "settings"))
        seeds = _opt_obj(d, "set_seeds", at) or {}
        need(all(isinstance(v, int) for v in seeds.values()), f"{at}.set_seeds", "integers")
        return cls(
            _str(d, "source", at),
            _opt_str(d, "engine", at),
            _opt_str(d, "sensor_noise", at),
            {str(k): int(v) for k, v in seeds.items()},
            _str(d, "objective", at),
            _int(d, "window", at),
            _int(d, "seed", at),
            _opt_obj(d, "settings", at) or {},
        )


@dataclass(frozen=True)
class RetuneRecord:
    """One retune: constants kept or re-fitted, where the calibration came
    from, and how many healthy rows it had (0 for the simulator)."""

    kept_constants: bool
    calibration: str
    rows: int

    def to_json(self) -> dict[str, Any]:
        return {
            "kept_constants": self.kept_constants,
            "calibration": self.calibration,
            "rows": self.rows,
        }

    @classmethod
    def from_json(cls, d: Any, at: str) -> RetuneRecord:
        d = obj(d, at, ("kept_constants", "calibration", "rows"))
        need(isinstance(d["kept_constants"], bool), f"{at}.kept_constants", "true or false")
        need(isinstance(d["calibration"], str), f"{at}.calibration", "a string")
        need(num(d["rows"]) and d["rows"] >= 0, f"{at}.rows", "an integer >= 0")
        return cls(bool(d["kept_constants"]), str(d["calibration"]), int(d["rows"]))


@dataclass(frozen=True)
class TrainingRecord:
    """What trained the bundle. Every field but ``seed`` may be None in a
    bundle built by hand (tests, tools); ``jetfdi train`` writes them all."""

    seed: int
    restarts: int | None = None
    n_train: int | None = None
    train_select: str | None = None
    window: int | None = None
    settings: dict[str, Any] | None = None  # the detection GP settings (Table 3.2 names)
    regimes: dict[str, list[str]] | None = None  # per phase, the regime names trained
    variants: list[str] | None = None
    data: list[dict[str, Any]] | None = None  # per --data file: sha256 and bytes
    isolation: IsolationRecord | None = None
    retuned: tuple[RetuneRecord, ...] = field(default=())

    def data_sha256(self) -> set[str]:
        return {str(d.get("sha256")) for d in self.data or []}

    def with_retune(self, r: RetuneRecord) -> TrainingRecord:
        return replace(self, retuned=(*self.retuned, r))

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"seed": self.seed}
        for key in ("restarts", "n_train", "train_select", "window", "settings", "regimes"):
            v = getattr(self, key)
            if v is not None:
                out[key] = v
        if self.variants is not None:
            out["variants"] = list(self.variants)
        if self.data is not None:
            out["data"] = [dict(d) for d in self.data]
        if self.isolation is not None:
            out["isolation"] = self.isolation.to_json()
        if self.retuned:
            out["retuned"] = [r.to_json() for r in self.retuned]
        return out

    @classmethod
    def from_json(cls, d: Any, at: str) -> TrainingRecord:
        d = obj(d, at, ("seed",))
        known = {
            "seed",
            "restarts",
            "n_train",
            "train_select",
            "window",
            "settings",
            "regimes",
            "variants",
            "data",
            "isolation",
            "retuned",
        }
        extra = sorted(set(d) - known)
        need(not extra, f"{at}: {', '.join(extra)}", "unknown field(s)")
        regimes = _opt_obj(d, "regimes", at)
        need(
            regimes is None
            or all(
                isinstance(v, list) and all(isinstance(n, str) for n in v) for v in regimes.values()
            ),
            f"{at}.regimes",
            "per phase a list of regime names",
        )
        variants = d.get("variants")
        need(
            variants is None
            or (isinstance(variants, list) and all(isinstance(v, str) for v in variants)),
            f"{at}.variants",
            "a list of variant names",
        )
        data = d.get("data")
        need(
            data is None or (isinstance(data, list) and all(isinstance(x, dict) for x in data)),
            f"{at}.data",
            "a list of {sha256, bytes}",
        )
        retuned = d.get("retuned", [])
        need(isinstance(retuned, list), f"{at}.retuned", "a list")
        iso = d.get("isolation")
        return cls(
            _int(d, "seed", at),
            _opt_int(d, "restarts", at),
            _opt_int(d, "n_train", at),
            _opt_str(d, "train_select", at),
            _opt_int(d, "window", at),
            _opt_obj(d, "settings", at),
            regimes,
            None if variants is None else list(variants),
            None if data is None else [dict(x) for x in data],
            None if iso is None else IsolationRecord.from_json(iso, f"{at}.isolation"),
            tuple(RetuneRecord.from_json(r, f"{at}.retuned[{k}]") for k, r in enumerate(retuned)),
        )

    @staticmethod
    def json_schema() -> dict[str, Any]:
        integer = {"type": "integer"}
        string = {"type": "string"}
        nullable = {"type": ["string", "null"]}
        iso = schema_obj(
            {
                "source": string,
                "engine": nullable,
                "sensor_noise": nullable,
                "set_seeds": {"type": "object", "additionalProperties": integer},
                "objective": string,
                "window": integer,
                "seed": integer,
                "settings": {"type": "object"},
            }
        )
        retune = schema_obj(
            {"kept_constants": {"type": "boolean"}, "calibration": string, "rows": integer}
        )
        props = {
            "seed": integer,
            "restarts": integer,
            "n_train": integer,
            "train_select": string,
            "window": integer,
            "settings": {"type": "object"},
            "regimes": {
                "type": "object",
                "additionalProperties": {"type": "array", "items": string},
            },
            "variants": {"type": "array", "items": string},
            "data": {"type": "array", "items": {"type": "object"}},
            "isolation": iso,
            "retuned": {"type": "array", "items": retune},
        }
        return {
            "type": "object",
            "required": ["seed"],
            "properties": props,
            "additionalProperties": False,
        }
