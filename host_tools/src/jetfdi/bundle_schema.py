"""The JSON Schema (draft 2020-12) of the model bundle, for tools outside
jetfdi. The published copy is ``host_tools/schema/jetfdi-bundle-3.schema.json``;
a test keeps it equal to this, and checks trained bundles against it.
``jetfdi.bundle`` validates more than a schema can say (prefix arity,
content hash, regimes shared by variants), so load bundles with it.

    python -m jetfdi.bundle_schema > host_tools/schema/jetfdi-bundle-3.schema.json
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from typing import Any

from jetfdi.bundle import (
    BOUND_COLUMNS,
    CALIBRATION_SOURCES,
    FAULT_NAMES,
    INDEX_COLUMNS,
    INPUT_COLUMNS,
    METHODS,
    OBJECTIVES,
    RULES,
    SCHEMA,
    SENSOR_NOISE,
)
from jetfdi.gp.primitives import OPERATORS
from jetfdi.snapshots import PHASES

_NUM = {"type": "number"}
_POS = {"type": "number", "exclusiveMinimum": 0}
_RATE = {"type": "number", "minimum": 0, "maximum": 1}


def _obj(props: dict[str, Any], extra: bool = False) -> dict[str, Any]:
    return {
        "type": "object",
        "required": sorted(props),
        "properties": props,
        "additionalProperties": extra,
    }


def _model(columns: Sequence[str]) -> dict[str, Any]:
    token = {
        "oneOf": [
            {"type": "number"},
            {"enum": [op.symbol for op in OPERATORS]},
            {"type": "string", "pattern": "^p[0-9]+$"},
            {"enum": list(columns)},
        ]
    }
    return _obj(
        {
            "inputs": {"type": "array", "minItems": 1, "items": {"enum": list(columns)}},
            "normalisation": _obj(
                {"min": {"type": "array", "items": _NUM}, "max": {"type": "array", "items": _NUM}}
            ),
            "prefix": {"type": "array", "minItems": 1, "items": token},
            "constants": {
                "type": "object",
                "patternProperties": {"^p[0-9]+$": _NUM},
                "additionalProperties": False,
            },
            "expression": {"type": "string"},
            "uses": {"type": "array", "items": {"enum": list(columns)}},
        }
    )


def schema() -> dict[str, Any]:
    fit = _obj(
        {
            "method": {"enum": list(METHODS)},
            "value": _POS,
            "samples": {"type": "integer", "minimum": 0},
            "target_per_flight": _RATE,
            "expected_per_flight": _RATE,
            "upper_per_flight": _RATE,
            "confidence": _RATE,
            "largest_abs": {"type": "number", "minimum": 0},
        }
    )
    bound_open = _obj(
        {
            "column": {"enum": list(BOUND_COLUMNS)},
            "min": {"type": ["number", "null"]},
            "max": {"type": ["number", "null"]},
        }
    )
    bound_closed = _obj({"column": {"enum": list(BOUND_COLUMNS)}, "min": _NUM, "max": _NUM})
    model = _model(INPUT_COLUMNS)
    index = _model(INDEX_COLUMNS)
    regime_model = _obj(
        {
            "regime": _obj(
                {"name": {"type": "string"}, "bounds": {"type": "array", "items": bound_open}}
            ),
            "model": model,
            "scale_K": _POS,
            "scale_fit": fit,
            "threshold_K": _POS,
            "figures": {"type": "object"},
        }
    )
    variant = _obj(
        {
            "variant": {"type": "string"},
            "window": {"type": "integer", "minimum": 1},
            "threshold": _POS,
            "threshold_fit": fit,
            "regimes": {"type": "array", "minItems": 1, "items": regime_model},
        }
    )
    phase = _obj(
        {
            "phase": {"enum": list(PHASES)},
            "rule": {"enum": list(RULES)},
            "envelope": _obj(
                {
                    "margin": {"type": "number", "minimum": 0, "maximum": 1},
                    "bounds": {"type": "array", "items": bound_closed},
                }
            ),
            "variants": {"type": "array", "minItems": 1, "items": variant},
        }
    )
    pct = {"type": ["number", "null"], "minimum": 0, "maximum": 100}
    faults = {"type": "array", "minItems": 1, "items": {"enum": list(FAULT_NAMES)}}
    child = {"type": ["integer", "null"], "minimum": 1}
    node = _obj(
        {
            "class_a": faults,
            "class_b": faults,
            "index": index,
            "healthy_mean": _NUM,
            "threshold": _POS,
            "child_a": child,
            "child_b": child,
            "figures": {"type": "object"},
        }
    )
    isolation = _obj(
        {
            "phase": {"enum": list(PHASES)},
            "window": {"type": "integer", "minimum": 1},
            "objective": {"enum": list(OBJECTIVES)},
            "nodes": {"type": "array", "minItems": 1, "items": node},
            "isolable": {
                "type": "object",
                "propertyNames": {"enum": list(FAULT_NAMES)},
                "additionalProperties": _obj({"min_pct": pct, "max_pct": pct}),
            },
            "sources": {"type": "object", "additionalProperties": {"type": "string"}},
        }
    )
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": f"https://jetfdi.example/schema/jetfdi-bundle-{SCHEMA}.schema.json",
        "title": f"jetfdi model bundle, schema {SCHEMA}",
        **_obj(
            {
                "schema": {"const": SCHEMA},
                "generator": _obj({"tool": {"type": "string"}, "version": {"type": "string"}}),
                "calibration": _obj(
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
                ),
                "phases": {"type": "array", "minItems": 1, "items": phase},
                "training": {"type": "object"},
                "isolation": {"type": "array", "items": isolation},
                "content_sha256": {"type": "string", "pattern": "^[0-9a-f]{64}$"},
            }
        ),
    }


def text() -> str:
    return json.dumps(schema(), indent=1, sort_keys=True) + "\n"


if __name__ == "__main__":
    sys.stdout.write(text())
