"""Evaluation core: classification rule, metrics, windowing, regimes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from jetfdi.detection import Regime, moving_mean, parse_regimes, spread_rows
from jetfdi.evaluation import GPDetector, Outcome, classify, threshold_from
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
    for h in (-5.0, 5999.9, 6000.0, 8999.0, 9000.0, 1e9):
        hits = [r for r in regs if r.lo <= h < r.hi]
        assert len(hits) == 1
    assert Regime.from_dict(regs[1].to_dict()) == regs[1]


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
