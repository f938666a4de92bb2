"""A tracked residual_vector phase (issue 29) in the specification, codegen
and libfdi: the baseline learnt as a running mean and followed after, the
relearn, the golden vectors that hold libfdi to it (tests/data's
bundle_rv_tracked.json: learning, tracked healthy, a fault isolated, a
relearn, a persistent sensor bias named, in both precisions), and another
shape generated and run in C: one phase tracked, the other not (which
names no sensor: "unknown: sensor bias", as before issue 29)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from jetfdi import bundle
from jetfdi.cli import main
from jetfdi.detector import Detector, PhaseDetector, Status
from jetfdi.methods.residual_vector.part import Tracker
from jetfdi.methods.residual_vector.spec import TrackedState
from jetfdi_codegen import emit, golden

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
TRACKED = DATA / "bundle_rv_tracked.json"  # bundle_rv_scan.json, each phase Tracker(20, 0.05)
RV = DATA / "bundle_rv_small.json"  # the window's sum (untracked)
SCAN = DATA / "bundle_rv_scan.json"  # the scan: what a tracked phase judges with
EGT = DATA / "bundle_small_w10.json"


def _rows(d: PhaseDetector, n: int, seed: int) -> list[dict[str, float]]:
    """n of the phase's golden nominal rows (each in a regime box)."""
    draw = golden._Draw(d, np.random.default_rng(seed))
    return draw.in_regimes(n)


@pytest.mark.parametrize("real", [np.float32, np.float64], ids=["float32", "float64"])
def test_a_tracked_phase_learns_its_baseline_then_judges_from_it(real: type) -> None:
    """While learning: no statistic, no alarm, b the running mean of e
    (b + (e - b) / n in the detector's precision); start b at the end of
    the first learning; a relearn keeps b's start and learns anew."""
    b = bundle.load(TRACKED)
    d = Detector(b, real).phases["cruise"]
    spec = d.detection
    learn = d.phase.tracker.learn  # type: ignore[attr-defined]
    st = d.new_state()
    det = st.detection
    assert isinstance(det, TrackedState)
    rows = _rows(d, learn + 5, 3)
    R = real
    mean = [R(0.0)] * len(det.base)
    for i, x in enumerate(rows):
        k = d.regime_of(x)
        e, _ = spec.relative_one(x, k)  # type: ignore[attr-defined]
        r = d.step(st, x)
        assert r.status == Status.OK
        if i < learn:
            assert r.learning and r.statistic == (None,) and not r.alarm
            g = R(1.0) / R(i + 1)
            mean = [m + g * (v - m) for m, v in zip(mean, e, strict=True)]
            assert det.base == mean  # bit for bit
        else:
            assert not r.learning and r.statistic[0] is not None
    assert det.start == mean and det.learnt == learn
    d.relearn(st)
    assert det.learnt == 0 and det.start == mean and det.ring.count == 0
    assert not st.detected and st.isolation.isolation is None


def test_relearn_makes_an_untracked_phase_new() -> None:
    """fdi_relearn on an untracked phase of either detection method: its
    state as a new one (the specification's PhaseState.relearn)."""
    for path in (EGT, RV):
        b = bundle.load(path)
        for d in Detector(b).phases.values():
            st = d.new_state()
            for x in _rows(d, 40, 5):
                d.step(st, x)
            d.relearn(st)
            fresh = d.new_state()
            assert not st.detected and st.isolation == fresh.isolation
            assert repr(st.detection) == repr(fresh.detection), path.name


def test_the_tracked_golden_vectors_cover_every_path() -> None:
    """bundle_rv_tracked's golden rows, in both precisions: per phase
    learning rows, a relearn and a persistent sensor bias named; over the
    phases, a tracked snapshot judged healthy (its baseline moved) and a
    fault named; every row's baseline after it."""
    b = bundle.load(TRACKED)
    rows = golden.sequences(b)
    assert sum(r.relearn for r in rows) == len(b.phases)
    sz = emit.sizes(b)
    for real in (np.float32, np.float64):
        seen: dict[str, set[str]] = {p.phase: set() for p in b.phases}
        for row, e in zip(rows, golden.reference(b, rows, real, sz), strict=True):
            s = seen.get(row.phase, set())
            if row.relearn:
                s.add("relearn")
            if e.status == Status.OK and e.learning:
                s.add("learning")
            if e.status == Status.OK and e.detection.ready[0] and not e.alarm and not e.detected:
                s.add("tracked healthy")
            if e.isolated and e.fault:
                s.add("fault named")
            if e.isolated and e.sensor:
                s.add("sensor named")
            if e.base and any(e.base):
                s.add("baseline")
        for ph, s in seen.items():
            assert {"learning", "relearn", "sensor named", "baseline"} <= s, (real, ph, s)
        assert any({"tracked healthy", "fault named"} <= s for s in seen.values()), (real, seen)


def _golden_test(gen: Path, src: Path, double: bool, tmp: Path) -> str:
    b_hash = json.loads(src.read_text())["content_sha256"]
    exe = tmp / f"golden_{int(double)}"
    cmd = ["gcc", "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2",
           "-ffp-contract=off", *(["-DFDI_DOUBLE"] if double else []),
           f'-DFDI_EXPECTED_HASH="{b_hash}"', "-DFDI_STATE_LIMIT=2048u",
           f"-I{ROOT / 'libfdi' / 'include'}", f"-I{gen}", f"-I{ROOT / 'tests' / 'fdi'}",
           *map(str, sorted((ROOT / "libfdi" / "src").glob("*.c"))), str(gen / "fdi_model.c"),
           *(str(ROOT / "tests" / "fdi" / f) for f in ("golden_check.c", "test_fdi_golden.c")),
           "-lcmocka", "-lm", "-o", str(exe)]  # fmt: skip
    c = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert c.returncode == 0, c.stderr
    r = subprocess.run([str(exe)], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc missing")
def test_one_phase_tracked_beside_an_untracked_one_matches_its_golden_vectors(
    tmp_path: Path,
) -> None:
    """The scan fixture with a tracker at take-off only: codegen compiles
    the tracker, the untracked cruise beside it keeps its behaviour (no
    sensor named, no |u|^2 sum), and libfdi matches every golden value bit
    for bit in float and double (baselines, relearns and named sensors
    among them)."""
    scan = bundle.load(SCAN)
    phases = tuple(
        replace(p, tracker=Tracker(learn=8, gain=0.1)) if p.phase == "takeoff" else p
        for p in scan.phases
    )
    b = replace(scan, phases=phases)
    src = tmp_path / "tracked_takeoff.json"
    bundle.save(src, b)
    gen = tmp_path / "gen"
    assert main(["codegen", "--bundle", str(src), "--out-dir", str(gen)]) == 0
    h, c = (gen / "fdi_model.h").read_text(), (gen / "fdi_model.c").read_text()
    assert "#define FDI_USES_TRACKER 1" in h
    assert c.count(".learn = 8u") == 1 and c.count(".bias_field = ") == 1
    rows = golden.sequences(b)
    named = {r.phase for r, e in zip(rows, golden.reference(b, rows, np.float64, emit.sizes(b)),
                                     strict=True) if e.sensor}  # fmt: skip
    assert named == {"takeoff"}, named
    for double in (False, True):
        out = _golden_test(gen, src, double, tmp_path)
        m = re.search(r"(\d+) of (\d+) values exact.* 0 failures", out)
        assert m is not None and m.group(1) == m.group(2), out


def test_untracked_bundles_generate_no_tracker() -> None:
    """An untracked bundle's generated code has no tracker and the same
    residual_vector tables as before issue 29 (no .learn, .gain)."""
    for path in (RV, DATA / "bundle_rv_scan.json"):
        b = bundle.load(path)
        h = emit.header(b, "0" * 64)
        c = emit.source(b, "0" * 64)
        assert "#define FDI_USES_TRACKER 0" in h
        assert ".learn" not in c and ".gain" not in c
