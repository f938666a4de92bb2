"""The matched test of a tracked phase (``jetfdi.methods.residual_vector.matched``,
issue 29): the sum of the last 5 whitened residuals along each component
fault's whitened signature, beside the scan, the budget shared; what it finds
that the scan does not, when it rests, and how the bundle carries it."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from jetfdi import bundle
from jetfdi.bundle_fields import BundleError
from jetfdi.calibration import Budget
from jetfdi.methods.residual_vector import matched
from jetfdi.methods.residual_vector.part import ResidualVectorDetection
from jetfdi.methods.residual_vector.spec import ResidualVectorSpec, unpack
from jetfdi.window import Ring

ROOT = Path(__file__).resolve().parents[2]
TRACKED = ROOT / "tests" / "data" / "bundle_rv_tracked.json"  # tracked, with the matched test


def _cruise() -> tuple[bundle.Bundle, ResidualVectorDetection]:
    b = bundle.load(TRACKED)
    ph = b.phase("cruise")
    assert isinstance(ph, ResidualVectorDetection) and ph.tracker and ph.tracker.matched
    return b, ph


def test_the_statistic_is_the_largest_positive_projection_squared() -> None:
    d = [1.0, 0.0, 0.0, 1.0, -1.0, 0.0]  # three directions of two sensors, by rows
    assert matched.statistic(d, [2.0, 3.0], float) == 9.0  # the second's 3
    assert matched.statistic(d, [-2.0, -0.5], float) == 4.0  # the third's 2
    assert matched.statistic([1.0, 0.0, 0.0, 1.0], [-2.0, -3.0], float) == 0.0  # losses only


def test_the_directions_are_each_faults_unit_whitened_signature_over_sqrt_window() -> None:
    b, ph = _cruise()
    iso = b.isolation_of("cruise")
    assert ph.tracker is not None and ph.tracker.matched is not None
    m = ph.tracker.matched
    assert m.faults == tuple(s.fault for s in iso.signatures)  # type: ignore[union-attr]
    D = matched.stacked(m, len(ph.sensors))
    assert np.allclose(np.linalg.norm(D, axis=2), 1.0 / math.sqrt(m.window))
    mid = np.concatenate([[1.0], 0.5 * np.ones(len(iso.lo))])  # type: ignore[union-attr]
    for k, r in enumerate(ph.regimes):
        for f, s in enumerate(iso.signatures):  # type: ignore[union-attr]
            g = unpack(r.whitening, len(ph.sensors)) @ (np.asarray(s.coef) @ mid)
            assert np.allclose(D[k, f] * np.linalg.norm(g) * math.sqrt(m.window), g)


def _judged(spec: ResidualVectorSpec, u: list[float], busy: bool = False) -> object:
    ring = Ring.empty(spec.phase.window, spec.n)
    for _ in range(4):
        ring.push(u)
    return spec._scan(ring, list(u), 0, busy)


def test_a_small_shift_along_a_signature_alarms_the_matched_test_and_not_the_scan() -> None:
    """Five snapshots shifted by a along the first fault's unit direction:
    the scan's statistic is 5 a^2 at most (k = 5), the matched one 5 a^2
    too, so between the matched threshold and the scan's only the matched
    test alarms; busy (the isolation window open) or a sensor declared
    failed, it rests; the scan's alarm needs no second test."""
    _, ph = _cruise()
    assert ph.tracker is not None and ph.tracker.matched is not None
    m = ph.tracker.matched
    spec = ResidualVectorSpec(ph)
    g = matched.stacked(m, spec.n)[0, 0] * math.sqrt(m.window)  # the unit direction
    level = 0.5 * (m.threshold + ph.threshold)  # between the two thresholds
    assert m.threshold < level < ph.threshold
    u = list(g * math.sqrt(level / m.window))
    d = _judged(spec, u)
    assert d.alarm and d.statistic[0] < ph.threshold  # type: ignore[attr-defined]
    assert d.matched == pytest.approx(level, rel=1e-9)  # type: ignore[attr-defined]
    rest = _judged(spec, u, busy=True)
    assert not rest.alarm and rest.matched is None  # type: ignore[attr-defined]
    assert not _judged(spec, list(-np.asarray(u))).alarm  # type: ignore[attr-defined]
    out = ResidualVectorSpec(ph, out=ph.sensors[0])
    assert out.matched is None  # off with a sensor declared failed
    loud = _judged(spec, list(np.asarray(u) * 3.0))  # the scan alarms: no second test
    assert loud.alarm and loud.matched is None  # type: ignore[attr-defined]


def test_retune_tracker_shares_the_budget_between_the_scan_and_the_matched_test() -> None:
    from jetfdi.retune import retune
    from jetfdi.train_config import RetuneConfig

    b = bundle.load(ROOT / "tests" / "data" / "bundle_rv_scan.json")
    b = replace(b, phases=[p for p in b.phases if p.phase == "takeoff"],
                isolation=[i for i in b.isolation if i.phase == "takeoff"])  # fmt: skip
    cfg = RetuneConfig(keep_constants=True, calibration="simulator", sensor_noise="default",
                       flights=3000, tracker=(15, 0.05))  # fmt: skip
    res = retune(b, None, cfg)
    ph = res.bundle.phase("takeoff")
    assert isinstance(ph, ResidualVectorDetection) and ph.tracker and ph.tracker.matched
    budget = b.calibration.budget
    share = matched.budget_share
    assert ph.threshold_fit.target_per_flight == pytest.approx(
        share(budget, 1.0 - matched.SHARE).per_flight(1)
    )
    m = ph.tracker.matched
    assert m.threshold_fit.target_per_flight == pytest.approx(
        share(budget, matched.SHARE).per_flight(1)
    )
    assert m.window == matched.WINDOW and m.threshold < ph.threshold
    assert any("matched test" in n for n in res.notes)
    # a sensor declared failed: the scan alone, on the whole budget
    assert ph.tracker.out_thresholds and min(ph.tracker.out_thresholds) > ph.threshold * 0.5
    assert share(Budget(per_sequence=0.04), 0.25).per_sequence == pytest.approx(0.01)


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda m: m.update(directions=[m["directions"][0]]), "matched.directions"),
        (lambda m: m.update(window=99), "matched.window"),
        (lambda m: m.update(faults=["LC_eff", "LC_eff", *m["faults"][2:]]), "matched.faults"),
        (lambda m: m.update(threshold=-1.0), "matched.threshold"),
    ],
)
def test_a_bad_matched_test_is_refused_naming_its_field(edit: object, field: str) -> None:
    d = json.loads(TRACKED.read_text())
    edit(d["phases"][1]["tracker"]["matched"])  # type: ignore[operator]
    with pytest.raises(BundleError) as e:
        bundle.from_json(d, "b.json")
    assert field in str(e.value)


def test_train_tracker_adds_the_matched_test_once_isolation_is_trained(tmp_path: Path) -> None:
    """``train --tracker``: the signatures come after detection; the matched
    test is added then, as retune --tracker adds it (simulator calibration),
    and said."""
    import subprocess

    from jetfdi.cli import main

    rows = subprocess.run(
        [str(ROOT / "build" / "bin" / "engine_sim"), "generate", "--phase", "takeoff",
         "--n", "300", "--seed", "41"], check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    (tmp_path / "h.csv").write_text(rows)
    out = tmp_path / "t.json"
    assert main(["train", "--data", str(tmp_path / "h.csv"), "--detection-method",
                 "residual_vector", "--tracker", "15:0.05", "--calibration", "simulator",
                 "--sensor-noise", "default", "--isolation", "simulator",
                 "--out", str(out)]) == 0  # fmt: skip
    ph = bundle.load(out).phase("takeoff")
    assert isinstance(ph, ResidualVectorDetection) and ph.tracker and ph.tracker.matched
    assert ph.tracker.matched.threshold < ph.threshold
