"""The bundle's validation names what is wrong and where."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
from jetfdi import bundle
from jetfdi.detection import parse_regimes
from jetfdi.gp.primitives import OP_INDEX
from jetfdi.gp.tree import OP, PARAM, VAR
from jetfdi.model import ExplicitModel


def _bundle() -> dict[str, Any]:
    tree = ((OP, OP_INDEX["+"]), (PARAM, 0), (OP, OP_INDEX["*"]), (PARAM, 1), (VAR, 0))
    model = ExplicitModel(("H_m",), (0.0,), (1.0,), tree, (900.0, 2.0)).to_dict()
    entries = [
        {
            "id": f"cruise.external.{r.name}",
            "phase": "cruise",
            "variant": "external",
            "regime": r.to_dict(),
            "model": model,
            "threshold_K": 3.0,
            "window": 1,
        }
        for r in parse_regimes("H_m:6000/Wf_kgps:0.5")
    ]
    return bundle.make_bundle(entries, {"seed": 0})


def test_round_trip(tmp_path: Path) -> None:
    b = _bundle()
    p = tmp_path / "b.json"
    bundle.save(p, b)
    assert bundle.load(p)["detection"]["models"][3]["regime"]["bounds"] == [
        {"column": "H_m", "min": 6000.0, "max": None},
        {"column": "Wf_kgps", "min": 0.5, "max": None},
    ]


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda r: r.pop("bounds"), r"models\[1\]\.regime: bounds must be a list"),
        # the one-column form of earlier builds must not be read as "everywhere"
        (lambda r: r.update(column="H_m", bounds=None), r"bounds must be a list"),
        (lambda r: r["bounds"][0].pop("column"), r"regime\.bounds\[0\]: needs a column"),
        (lambda r: r["bounds"][1].update(max="x"), r"bounds\[1\]\.max: must be a finite"),
        (lambda r: r["bounds"][0].update(min=7000.0), r"bounds\[0\]: min must be below max"),
    ],
)
def test_bad_regimes_are_named(edit: Any, message: str) -> None:
    b = copy.deepcopy(_bundle())
    edit(b["detection"]["models"][1]["regime"])
    with pytest.raises(bundle.BundleError, match=message):
        bundle.validate(b, "b.json")
