"""The detector specification: statuses, regimes, windows, the combined rule,
and the vectorised run equal to stepping one snapshot at a time."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import bundle, phase
from jetfdi.detector import Detector, PhaseDetector, Status, window_decisions


def _snap(h: float, mach: float, n1: float, egt: float) -> dict[str, float]:
    return {"H_m": h, "Mach": mach, "N1_rpm": n1, "T_lpt_K": egt}


def test_step_regime_residual_scale_and_decision() -> None:
    det = PhaseDetector(phase(windows=(1, 1), thresholds=(1.0, 1.0)))
    st = det.new_state()
    # H 0.2 -> regime 0 (scale 2): external model 900 + 5*0.2 = 901
    r = det.step(st, _snap(0.2, 0.5, 0.0, 902.5))
    assert r.status == Status.OK and r.regime == 0
    assert r.residual_K[0] == pytest.approx(1.5)
    assert r.statistic[0] == pytest.approx(0.75)  # 1.5 K / scale 2 K
    assert r.variant_alarm == (False, False) and not r.alarm
    # H 0.7 -> regime 1 (scale 4): external 910 + 3.5; 8 K over -> 2 > 1
    r = det.step(st, _snap(0.7, 0.5, 0.0, 921.5))
    assert r.regime == 1 and r.statistic[0] == pytest.approx(2.0)
    assert r.variant_alarm[0] and r.alarm  # either variant alarming is the phase's alarm
    # half-open bands: 0.5 belongs to the upper regime
    assert det.step(st, _snap(0.5, 0.5, 0.0, 912.5)).regime == 1


@pytest.mark.parametrize(
    ("snap", "status"),
    [
        (_snap(math.nan, 0.5, 0.0, 900.0), Status.INVALID_INPUT),
        (_snap(0.2, math.inf, 0.0, 900.0), Status.INVALID_INPUT),
        (_snap(0.2, 0.5, math.nan, 900.0), Status.INVALID_INPUT),  # an internal input
        (_snap(0.2, 0.5, 0.0, 0.0), Status.INVALID_INPUT),  # EGT 0 K: finite, implausible
        (_snap(0.2, 2.0, 0.0, 900.0), Status.INVALID_INPUT),  # Mach 2 beyond PLAUSIBLE
        (_snap(0.2, 0.5, 0.0, -math.inf), Status.INVALID_INPUT),
        ({"H_m": 0.2, "Mach": 0.5, "T_lpt_K": 900.0}, Status.INVALID_INPUT),  # a field missing
        (_snap(1.2, 0.5, 0.0, 900.0), Status.OUT_OF_ENVELOPE),  # beyond max + 5 % margin
        (_snap(-0.06, 0.5, 0.0, 900.0), Status.OUT_OF_ENVELOPE),
    ],
)
def test_a_bad_snapshot_gets_its_status_and_changes_nothing(
    snap: dict[str, float], status: Status
) -> None:
    det = PhaseDetector(phase())
    st = det.new_state()
    for h in (0.1, 0.3, 0.6):
        det.step(st, _snap(h, 0.5, 0.0, 905.0))
    before = st.copy()
    r = det.step(st, snap)
    assert r.status == status
    assert r.residual_K == () and r.statistic == () and not r.alarm  # nothing non-finite out
    assert st == before


def test_within_the_margin_is_judged() -> None:
    det = PhaseDetector(phase())
    assert det.step(det.new_state(), _snap(1.04, 0.5, 0.0, 915.0)).status == Status.OK


def test_unknown_phase() -> None:
    d = Detector(bundle(phase("cruise")))
    states = d.new_states()
    assert d.step(states, "takeoff", _snap(0.2, 0.5, 0.0, 900.0)).status == Status.UNKNOWN_PHASE


def test_model_nonfinite_is_a_status_not_an_alarm() -> None:
    from dataclasses import replace

    ph = phase()
    v0 = ph.variants[0]
    rm = v0.regimes[0]
    bad = replace(rm, model=replace(rm.model, params=(math.inf, 1.0)))
    ph = replace(ph, variants=(replace(v0, regimes=(bad, v0.regimes[1])), ph.variants[1]))
    det = PhaseDetector(ph)
    st = det.new_state()
    before = st.copy()
    r = det.step(st, _snap(0.2, 0.5, 0.0, 900.0))
    assert r.status == Status.MODEL_NONFINITE and not r.alarm and st == before
    run = det.run({k: np.array([v]) for k, v in _snap(0.2, 0.5, 0.0, 900.0).items()})
    assert run.status[0] == Status.MODEL_NONFINITE and not run.alarm[0]


def test_window_fills_before_deciding_and_spans_regimes() -> None:
    det = PhaseDetector(phase(windows=(1, 3), thresholds=(10.0, 0.8)))
    st = det.new_state()
    # internal model: 901 + 5 h (regime 0, scale 2) / 911 + 5 h (regime 1, scale 4)
    rows = [(0.2, 903.0), (0.7, 918.5), (0.4, 905.0)]  # z = 0.5, 1.0, 1.0
    out = [det.step(st, _snap(h, 0.5, 0.0, egt)) for h, egt in rows]
    assert out[0].statistic[1] is None and out[1].statistic[1] is None
    assert out[2].statistic[1] == pytest.approx((0.5 + 1.0 + 1.0) / 3)
    assert out[2].variant_alarm[1] and not out[1].variant_alarm[1]


def test_run_equals_stepping() -> None:
    rng = np.random.default_rng(4)
    n = 400
    cols = {
        "H_m": rng.uniform(-0.1, 1.1, n),
        "Mach": rng.uniform(0, 1, n),
        "N1_rpm": rng.uniform(0, 1, n),
        "T_lpt_K": 905 + rng.normal(0, 4, n),
    }
    cols["Mach"][rng.integers(0, n, 20)] = np.nan  # invalid rows in the middle
    cols["N1_rpm"][rng.integers(0, n, 10)] = np.inf
    det = PhaseDetector(phase(windows=(2, 5), thresholds=(1.2, 0.6)))
    run = det.run(cols)
    st = det.new_state()
    for i in range(n):
        s = det.step(st, {k: float(v[i]) for k, v in cols.items()})
        assert s.status == run.status[i]
        assert s.alarm == run.alarm[i]
        for j in range(2):
            got = run.statistic[j, i]
            if s.statistic == () or s.statistic[j] is None:
                assert math.isnan(got)
            else:
                assert s.statistic[j] == pytest.approx(got, rel=1e-12, abs=1e-12)
                assert s.variant_alarm[j] == run.variant_alarm[j, i]
    assert set(np.unique(run.status)) == {0, 1, 3}
    assert run.alarm.any() and not run.alarm.all()


def test_window_decisions_skip_invalid_rows() -> None:
    z = np.array([1.0, np.nan, 3.0, 5.0])
    ok = np.array([True, False, True, True])
    stat, alarm = window_decisions(z, ok, 2, 3.5)
    assert np.isnan(stat[:3]).tolist() == [True, True, False]
    assert stat[2] == 2.0 and stat[3] == 4.0
    assert alarm.tolist() == [False, False, False, True]


def test_a_residual_beyond_the_value_limit_is_refused_like_nan() -> None:
    """|z| > VALUE_LIMIT thresholds: MODEL_NONFINITE in step and run, state
    untouched (window sums of such values could overflow in float)."""
    from jetfdi.detector import VALUE_LIMIT

    scale = 1e-4  # K: a plausible EGT (at most 3000 K) reaches the limit
    det = PhaseDetector(phase(scales=(scale, scale)))
    st = det.new_state()
    before = st.copy()
    egt = 901.0 + scale * 1.5 * VALUE_LIMIT  # external, regime 0 (901 K): z = 1.5e6
    r = det.step(st, _snap(0.2, 0.5, 0.0, egt))
    assert r.status == Status.MODEL_NONFINITE and st == before
    run = det.run({k: np.array([v]) for k, v in _snap(0.2, 0.5, 0.0, egt).items()})
    assert run.status[0] == Status.MODEL_NONFINITE
    ok = det.step(st, _snap(0.2, 0.5, 0.0, 901.0 + scale * 0.5 * VALUE_LIMIT))
    assert ok.status == Status.OK


def test_float32_mode_rounds_like_c_float_and_decides_alike() -> None:
    """real=np.float32: the same decisions as double on ordinary values, the
    statistics equal to single precision, and a value float cannot hold
    (1e39) is INVALID_INPUT there while double accepts it as a number."""
    rng = np.random.default_rng(5)
    d64 = PhaseDetector(phase(windows=(2, 5), thresholds=(1.2, 0.6)))
    d32 = PhaseDetector(phase(windows=(2, 5), thresholds=(1.2, 0.6)), real=np.float32)
    s64, s32 = d64.new_state(), d32.new_state()
    for _ in range(200):
        snap = _snap(
            rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1), 905 + rng.normal(0, 4)
        )
        a, b = d64.step(s64, snap), d32.step(s32, snap)
        assert a.status == b.status and a.alarm == b.alarm
        for x, y in zip(a.statistic, b.statistic, strict=True):
            assert (x is None) == (y is None)
            if x is not None:
                assert y == pytest.approx(x, rel=1e-5, abs=1e-4)
                assert float(np.float32(y)) == y  # held in single precision
    big = _snap(0.2, 0.5, 1e39, 900.0)
    assert d32.step(d32.new_state(), big).status == Status.INVALID_INPUT
