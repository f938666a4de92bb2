"""Evaluation core: classification rule, metrics, windowing, regimes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from jetfdi.detection import Regime, TrainingError, moving_mean, parse_regimes, spread_rows
from jetfdi.evaluation import (
    CombinedDetector,
    GPDetector,
    Outcome,
    classify,
    classify_statistic,
    threshold_from,
)
from jetfdi.gp.primitives import OP_INDEX
from jetfdi.gp.tree import OP, PARAM, VAR
from jetfdi.model import ExplicitModel


def test_moving_mean() -> None:
    r = np.array([1.0, 2.0, 3.0, 4.0])
    assert list(moving_mean(r, 1)) == [1.0, 2.0, 3.0, 4.0]
    assert list(moving_mean(r, 2)) == [1.5, 2.5, 3.5]


def test_classify_faulty_latency_early_and_nan() -> None:
    r = np.zeros(10)
    r[7] = 5.0
    assert classify(r, 1.0, 1, onset=5) == (True, 2, False)  # alarm 2 flights after onset
    r[2] = 5.0
    assert classify(r, 1.0, 1, onset=5) == (True, 2, True)  # plus an early alarm
    assert classify(np.zeros(10), 1.0, 1, onset=5) == (False, None, False)
    nan = np.zeros(10)
    nan[6] = math.nan  # a model that is not finite is an alarm, never silence
    assert classify(nan, 1.0, 1, onset=5)[0]
    # window 3: the statistic at row j covers rows j-2..j
    w = np.zeros(10)
    w[5:8] = 2.0
    assert classify(w, 1.9, 3, onset=5) == (True, 2, False)
    assert classify(np.full(10, 2.0), 1.0, 1, onset=None)[0]


def test_metrics_use_standard_definitions() -> None:
    o = Outcome(tp=8, fn=2, fp=1, tn=4)
    m = o.metrics()
    assert m["accuracy"] == pytest.approx(12 / 15)
    assert m["precision"] == pytest.approx(8 / 9)  # tp / (tp + fp)
    assert m["npv"] == pytest.approx(4 / 6)  # the thesis's "precision", eq. 3.2.4
    assert m["tpr"] == pytest.approx(0.8) and m["fpr"] == pytest.approx(0.2)
    assert m["tnr"] == pytest.approx(0.8) and m["fnr"] == pytest.approx(0.2)
    assert Outcome().metrics()["accuracy"] is None


def test_threshold_floor() -> None:
    assert threshold_from([np.zeros(5)], 1) > 0.0


def test_regimes_partition_every_value() -> None:
    regs = parse_regimes("H_m:6000,9000")
    assert [r.name for r in regs] == ["H_m[-inf,6000)", "H_m[6000,9000)", "H_m[9000,inf)"]
    hs = np.array([-5.0, 5999.9, 6000.0, 8999.0, 9000.0, 1e9])
    hits = np.array([r.mask_of({"H_m": hs}) for r in regs])
    assert (hits.sum(axis=0) == 1).all()
    assert list(np.argmax(hits, axis=0)) == [0, 0, 1, 1, 2, 2]
    assert Regime.from_dict(regs[1].to_dict()) == regs[1]


def test_nested_quantile_regimes_follow_the_parent_band() -> None:
    rng = np.random.default_rng(3)
    h = rng.uniform(0.0, 10.0, 400)
    wf = h + rng.uniform(0.0, 1.0, 400)  # fuel flow range moves with altitude
    data = {"H_m": h, "Wf_kgps": wf}
    regs = parse_regimes("H_m:5/Wf_kgps:q=2", data)
    assert len(regs) == 4
    masks = np.array([r.mask_of(data) for r in regs])
    assert (masks.sum(axis=0) == 1).all()  # a tiling: one regime per row
    counts = masks.sum(axis=1)
    low, high = counts[:2].sum(), counts[2:].sum()
    assert abs(counts[0] - counts[1]) <= 2 and abs(counts[2] - counts[3]) <= 2
    assert low + high == 400
    # the fuel-flow edge of each altitude band is that band's median
    lo_edge = regs[0].bounds[1].hi
    hi_edge = regs[2].bounds[1].hi
    assert lo_edge == pytest.approx(np.median(wf[h < 5]), rel=1e-3)
    assert hi_edge == pytest.approx(np.median(wf[h >= 5]), rel=1e-3)
    assert regs[0].name == f"H_m[-inf,5) Wf_kgps[-inf,{lo_edge:g})"
    assert [Regime.from_dict(r.to_dict()) for r in regs] == regs


@pytest.mark.parametrize(
    "spec", ["H_m", "H_m:", "H_m:9,5", "H_m:a", "H_m:q=1", "H_m:q=x", "H_m:5/Wf_kgps"]
)
def test_bad_regime_specs_are_named(spec: str) -> None:
    with pytest.raises(TrainingError, match="regimes"):
        parse_regimes(spec)


def test_quantile_regime_on_a_missing_column() -> None:
    with pytest.raises(TrainingError, match="no column 'Wf'"):
        parse_regimes("Wf:q=2", {"H_m": np.zeros(3)})


def _const_model(value: float) -> ExplicitModel:
    # p0 + p1 * H_m with p1 = 0: predicts `value` everywhere
    tree = ((OP, OP_INDEX["+"]), (PARAM, 0), (OP, OP_INDEX["*"]), (PARAM, 1), (VAR, 0))
    return ExplicitModel(("H_m",), (0.0,), (1.0,), tree, (value, 0.0))


def test_scaled_statistic_per_regime() -> None:
    regs = tuple(parse_regimes("H_m:5000"))
    det = GPDetector(
        "external",
        regs,
        (_const_model(900.0), _const_model(800.0)),
        (1.0, 10.0),
        scales=(2.0, 10.0),
    )
    cols = {"H_m": np.array([1000.0, 9000.0]), "T_lpt_K": np.array([904.0, 820.0])}
    assert list(det.residual(cols)) == [4.0, 20.0]
    assert list(det.statistic_input(cols)) == [2.0, 2.0]  # each in its regime's units


def test_spread_rows_cover_the_corners() -> None:
    X = np.array([[0.5, 0.5], [0.0, 0.0], [1.0, 1.0], [0.49, 0.51], [0.0, 1.0], [1.0, 0.0]])
    idx = spread_rows(X, 5)
    assert set(idx) == {0, 1, 2, 4, 5}


def test_combined_statistic_is_the_larger_part_in_threshold_units() -> None:
    regs = (Regime("all"),)
    a = GPDetector("external", regs, (_const_model(900.0),), (2.0,))
    b = GPDetector("internal", regs, (_const_model(905.0),), (10.0,))
    both = CombinedDetector((a, b), (2.0, 10.0))
    egt = np.array([900.0, 901.0, 905.0, np.nan])
    cols = {"H_m": np.zeros(4), "T_lpt_K": egt}
    s = both.statistic(cols, 1)
    # external residuals 0, 1, 5 -> /2; internal -5, -4, 0 -> /10
    assert list(s[:3]) == [0.5, 0.5, 2.5]
    assert np.isnan(s[3])  # a NaN reading is an alarm, never hidden by max
    assert classify_statistic(s, 1.0, 1, onset=None)[0]
    assert classify_statistic(s[:2], 1.0, 1, onset=None) == (False, None, False)
    w = both.statistic(cols, 2)  # each part windowed before it is compared
    assert list(w[:2]) == pytest.approx([0.45, 1.5])  # internal |-4.5|/10, then external 3/2
