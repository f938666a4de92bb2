"""Every shape a bundle can take has a fixture in tests/data, and make test-c
generates, compiles (-Werror) and runs the golden test of each in float and
double (issue 27, item 1: a detection-only bundle, the most common first
use, once generated C that did not build)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from jetfdi import bundle
from jetfdi.bundle import isolation_for, pairing_problem

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
DETECTION = ("egt_models", "residual_vector")
ISOLATION = ("fault_tree", "signatures")


def _shapes() -> dict[str, set[str]]:
    """Per fixture its shapes: 'detect <method>' (a bundle that isolates
    nothing), '<detection>+<isolation>', 'one phase', 'both phases',
    'tracked' (a phase whose detection tracks its baseline, issue 29)."""
    out: dict[str, set[str]] = {}
    for f in sorted(DATA.glob("*.json")):
        b = bundle.load(f)
        s = {"one phase" if len(b.phases) == 1 else "both phases"}
        isolates = False
        for p in b.phases:
            iso = b.isolation_of(p.phase)
            if iso is not None and iso.isolates():
                s.add(f"{p.method}+{iso.method}")
                isolates = True
        if not isolates:
            s |= {f"detect {p.method}" for p in b.phases}
        if any(getattr(p, "tracker", None) is not None for p in b.phases):
            s.add("tracked")
        out[f.name] = s
    return out


def test_every_shape_has_a_fixture() -> None:
    have = set().union(*_shapes().values())
    want = {f"detect {d}" for d in DETECTION} | {"one phase", "both phases", "tracked"}
    want |= {f"{d}+{i}" for d in DETECTION for i in ISOLATION if pairing_problem(d, i) is None}
    assert "egt_models+signatures" not in want  # signatures read residual_vector's residuals
    assert {isolation_for(d) for d in DETECTION} <= set(ISOLATION)
    assert want <= have, sorted(want - have)


@pytest.mark.skipif(shutil.which("make") is None, reason="make missing")
def test_make_test_c_builds_and_runs_every_fixtures_golden_test() -> None:
    out = subprocess.run(["make", "-n", "--no-print-directory", "-B", "test-c"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout  # fmt: skip
    for f in sorted(DATA.glob("*.json")):
        if f.name in ("bundle_small_w10.json", "bundle_rv_small.json"):  # FIXTURE, FIXTURE_RV
            gen = "build/gen/fixture" if "w10" in f.name else "build/gen/rv"
            assert f"--bundle {f.relative_to(ROOT)} --out-dir {gen}" in out
            continue
        assert f"--bundle tests/data/{f.name} --out-dir build/gen/data/{f.stem}" in out, f.name
        for precision in ("float", "double"):
            exe = f"build/golden/{f.stem}/test_{precision}"
            assert f"-o {exe}" in out and "-Werror" in out, exe
            assert f"\n{exe}\n" in out or f" {exe};" in out or f" {exe} " in out, exe
