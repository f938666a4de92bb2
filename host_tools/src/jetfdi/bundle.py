"""The model bundle: versioned JSON, the single source the C is generated
from (DESIGN.md "Model bundle"). Written atomically with sorted keys and
round-tripping floats, so the same data and seed give the same bytes; no
timestamps, paths or timings go in."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

from jetfdi import __version__
from jetfdi.model import ExplicitModel, ModelError
from jetfdi.snapshots import atomic_write_text

SCHEMA = 1


class BundleError(ValueError):
    pass


def file_digest(path: str | Path) -> dict[str, Any]:
    data = Path(path).read_bytes()
    return {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}


def make_bundle(detection: list[dict[str, Any]], training: dict[str, Any]) -> dict[str, Any]:
    return {
        "schema": SCHEMA,
        "generator": {"tool": "jetfdi", "version": __version__},
        "training": training,
        "detection": {"models": detection},
        "isolation": None,  # the fault tree and fault indices join here (next stage)
    }


def _clean(obj: Any) -> Any:
    """JSON has no NaN/Inf: store them as null."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    return obj


def dumps(bundle: dict[str, Any]) -> str:
    return json.dumps(_clean(bundle), indent=1, sort_keys=True, allow_nan=False) + "\n"


def save(path: str | Path, bundle: dict[str, Any]) -> None:
    validate(bundle, str(path))
    atomic_write_text(path, dumps(bundle))


def load(path: str | Path) -> dict[str, Any]:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise BundleError(f"{p}: cannot read: {exc.strerror}") from None
    try:
        bundle = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BundleError(f"{p}:{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}") from None
    validate(bundle, str(p))
    return bundle  # type: ignore[no-any-return]


def validate(bundle: Any, where: str) -> None:
    if not isinstance(bundle, dict):
        raise BundleError(f"{where}: a bundle is a JSON object")
    if bundle.get("schema") != SCHEMA:
        raise BundleError(
            f"{where}: schema {bundle.get('schema')!r}, this jetfdi reads schema {SCHEMA}"
        )
    models = bundle.get("detection", {}).get("models")
    if not isinstance(models, list):
        raise BundleError(f"{where}: detection.models must be a list")
    for i, m in enumerate(models):
        at = f"{where}: detection.models[{i}]"
        for key in ("id", "phase", "variant", "regime", "model", "threshold_K", "window"):
            if key not in m:
                raise BundleError(f"{at}: missing {key!r}")
        _validate_regime(m["regime"], f"{at}.regime")
        try:
            ExplicitModel.from_dict(m["model"], at)
        except ModelError as exc:
            raise BundleError(str(exc)) from None
        t = m["threshold_K"]
        if not isinstance(t, int | float) or not math.isfinite(t) or t < 0:
            raise BundleError(f"{at}: threshold_K must be a finite number >= 0")


def _validate_regime(reg: Any, at: str) -> None:
    """A regime is a box: a name and a list of bounds, each a column with a
    lower and an upper edge (null = open)."""
    if not isinstance(reg, dict) or not isinstance(reg.get("name"), str):
        raise BundleError(f"{at}: a regime is an object with a name")
    bounds = reg.get("bounds")
    if not isinstance(bounds, list):
        raise BundleError(f"{at}: bounds must be a list (of column, min, max)")
    for k, b in enumerate(bounds):
        here = f"{at}.bounds[{k}]"
        if not isinstance(b, dict) or not isinstance(b.get("column"), str):
            raise BundleError(f"{here}: needs a column name")
        edges = []
        for key in ("min", "max"):
            v = b.get(key)
            if v is not None and (not isinstance(v, int | float) or not math.isfinite(v)):
                raise BundleError(f"{here}.{key}: must be a finite number or null")
            edges.append(v)
        if edges[0] is not None and edges[1] is not None and not edges[0] < edges[1]:
            raise BundleError(f"{here}: min must be below max")
