"""Bundles valid field by field that would make blind or self-vetoing
firmware are refused at load (and so by codegen), naming the phase and what
fails (issue 17); the shipped fixtures pass."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from jetfdi import bundle
from jetfdi.detector import selftest

DATA = Path(__file__).resolve().parents[1] / "data"
EGT_FIXTURE = DATA / "bundle_small_w10.json"
RV_FIXTURE = DATA / "bundle_rv_small.json"


def _crafted(src: Path, edit: Callable[[dict[str, Any]], None]) -> str:
    """The fixture edited, with its hash recomputed (the hash is not what
    refuses it)."""
    obj = json.loads(src.read_text())
    edit(obj)
    obj["content_sha256"] = hashlib.sha256(bundle._canonical(obj).encode()).hexdigest()
    return json.dumps(obj)


@pytest.mark.parametrize("src", [EGT_FIXTURE, RV_FIXTURE, DATA / "bundle_small.json"])
def test_the_fixtures_work(src: Path) -> None:
    assert selftest.problems(bundle.load(src)) == []


def _egt_threshold(obj: dict[str, Any]) -> None:
    v = obj["phases"][0]["variants"][0]
    v["threshold"] = 1e30
    for r in v["regimes"]:  # derived: kept consistent, as a careful forger would
        r["threshold_K"] = v["threshold"] * r["scale_K"]


def _egt_scale(obj: dict[str, Any]) -> None:
    v = obj["phases"][0]["variants"][0]
    for r in v["regimes"]:
        r["scale_K"] = 1e-300
        r["threshold_K"] = v["threshold"] * r["scale_K"]


def _tree_threshold(obj: dict[str, Any]) -> None:
    for nd in obj["isolation"][0]["nodes"]:
        nd["threshold"] = 1e-300


def _rv_threshold(obj: dict[str, Any]) -> None:
    obj["phases"][0]["threshold"] = 1e30


@pytest.mark.parametrize(
    ("src", "edit", "message"),
    [
        (EGT_FIXTURE, _egt_threshold, r"takeoff \(double\): external never alarms on an EGT 50 K"),
        (EGT_FIXTURE, _egt_scale, r"takeoff \((double|float)\): .*(never alarms|refused)"),
        (EGT_FIXTURE, _tree_threshold, r"takeoff \(double\): its isolation never decides"),
        (
            RV_FIXTURE,
            _rv_threshold,
            r"takeoff \(double\): .* never alarms on every watched sensor 5% off",
        ),
    ],
    ids=["threshold 1e30", "scale 1e-300", "node thresholds 1e-300", "rv threshold 1e30"],
)
def test_a_bundle_whose_detector_cannot_work_is_refused(
    src: Path, edit: Callable[[dict[str, Any]], None], message: str
) -> None:
    text = _crafted(src, edit)
    bundle.loads(text, "crafted")  # its form is sound: loading it reads it
    with pytest.raises(bundle.BundleError, match=r"crafted: its detector cannot work: " + message):
        selftest.loads(text, "crafted")


def test_an_envelope_on_what_the_detector_watches_is_refused() -> None:
    def egt(obj: dict[str, Any]) -> None:
        obj["phases"][0]["envelope"]["bounds"].append(
            {"column": "T_lpt_K", "min": 500.0, "max": 1200.0}
        )

    def rv(obj: dict[str, Any]) -> None:
        obj["phases"][0]["envelope"]["bounds"].append(
            {"column": "N1_rpm", "min": 1000.0, "max": 9000.0}
        )

    with pytest.raises(bundle.BundleError, match=r"envelope: bounds T_lpt_K, what it watches"):
        bundle.loads(_crafted(EGT_FIXTURE, egt), "crafted")
    with pytest.raises(bundle.BundleError, match=r"envelope: bounds a watched sensor \(N1_rpm\)"):
        bundle.loads(_crafted(RV_FIXTURE, rv), "crafted")


def test_a_window_beyond_a_monitoring_window_is_refused() -> None:
    def long(obj: dict[str, Any]) -> None:
        obj["isolation"][0]["window"] = 5000

    with pytest.raises(bundle.BundleError, match=r"isolation\[0\]\.window: at most 1000"):
        bundle.loads(_crafted(RV_FIXTURE, long), "crafted")
