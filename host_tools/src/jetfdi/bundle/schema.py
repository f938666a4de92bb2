"""The JSON Schema (draft 2020-12) of the model bundle, for tools outside
jetfdi, assembled from each part's ``json_schema`` (the part's writer and
reader sit beside it). The published copy is
``host_tools/schema/jetfdi-bundle-<SCHEMA>.schema.json``; a test keeps it equal
to this, and checks trained bundles against it. ``jetfdi.bundle`` validates
more than a schema can say (prefix arity, content hash, regimes shared by
variants, the tree's shape), so load bundles with it.

    python -m jetfdi.bundle.schema > host_tools/schema/jetfdi-bundle-4.schema.json
"""

from __future__ import annotations

import json
import sys
from typing import Any

from jetfdi.bundle import DETECTION, ISOLATION, SCHEMA, Calibration, TrainingRecord
from jetfdi.bundle_fields import schema_obj


def _any_of(parts: list[dict[str, Any]]) -> dict[str, Any]:
    return parts[0] if len(parts) == 1 else {"oneOf": parts}


def schema() -> dict[str, Any]:
    phase = _any_of([t.json_schema() for t in DETECTION.values()])
    isolation = _any_of([t.json_schema() for t in ISOLATION.values()])
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": f"https://jetfdi.example/schema/jetfdi-bundle-{SCHEMA}.schema.json",
        "title": f"jetfdi model bundle, schema {SCHEMA}",
        **schema_obj(
            {
                "schema": {"const": SCHEMA},
                "generator": schema_obj(
                    {"tool": {"type": "string"}, "version": {"type": "string"}}
                ),
                "calibration": Calibration.json_schema(),
                "phases": {"type": "array", "minItems": 1, "items": phase},
                "training": TrainingRecord.json_schema(),
                "isolation": {"type": "array", "items": isolation},
                "content_sha256": {"type": "string", "pattern": "^[0-9a-f]{64}$"},
            }
        ),
    }


def text() -> str:
    return json.dumps(schema(), indent=1, sort_keys=True) + "\n"


if __name__ == "__main__":
    sys.stdout.write(text())
