"""Regimes (boxes, quantile levels, fallback), spread training rows, and the
detection metrics."""

from __future__ import annotations

import numpy as np
import pytest
from jetfdi.metrics import Outcome, Verdict, judge
from jetfdi.regimes import Regime, RegimeError, parse_regimes, supported_regimes
from jetfdi.screening import spread_rows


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
    with pytest.raises(RegimeError, match="regimes"):
        parse_regimes(spec)


def test_quantile_regime_on_a_missing_column() -> None:
    with pytest.raises(RegimeError, match="no column 'Wf'"):
        parse_regimes("Wf:q=2", {"H_m": np.zeros(3)})


def test_spread_rows_cover_the_corners() -> None:
    X = np.array([[0.5, 0.5], [0.0, 0.0], [1.0, 1.0], [0.49, 0.51], [0.0, 1.0], [1.0, 0.0]])
    idx = spread_rows(X, 5)
    assert set(idx) == {0, 1, 2, 4, 5}


def test_metrics_use_standard_definitions() -> None:
    o = Outcome(tp=8, fn=2, fp=1, tn=4)
    m = o.metrics()
    assert m["accuracy"] == pytest.approx(12 / 15)
    assert m["precision"] == pytest.approx(8 / 9)  # tp / (tp + fp)
    assert m["npv"] == pytest.approx(4 / 6)  # the thesis's "precision", eq. 3.2.4
    assert m["tpr"] == pytest.approx(0.8) and m["fpr"] == pytest.approx(0.2)
    assert m["tnr"] == pytest.approx(0.8) and m["fnr"] == pytest.approx(0.2)
    assert Outcome().metrics()["accuracy"] is None


def test_judge_latency_early_and_healthy() -> None:
    a = np.zeros(10, dtype=bool)
    a[7] = True
    assert judge(a, 5) == Verdict(True, 2, False)  # alarm 2 flights after onset
    a[2] = True
    assert judge(a, 5) == Verdict(True, 2, True)  # plus an early alarm
    assert judge(np.zeros(10, dtype=bool), 5) == Verdict(False, None, False)
    assert judge(a, None).alarm  # healthy: an alarm anywhere


def test_default_regimes_fall_back_where_the_data_cannot_fill_them() -> None:
    rng = np.random.default_rng(1)
    h = rng.uniform(3000, 11000, 500)  # an envelope that ends below 12 km
    data = {"H_m": h, "Wf_kgps": rng.uniform(0.3, 1.5, 500)}
    spec = "H_m:6000,9000,12000/Wf_kgps:q=2"
    used, regs, why = supported_regimes(spec, data, 60)
    assert used == "H_m:6000,9000"  # the fuel-flow split and the empty band go
    assert why is not None and "H_m[12000,inf)" in why
    assert all(r.mask_of(data).sum() >= 60 for r in regs)
    used, regs, why = supported_regimes(spec, {k: v[:80] for k, v in data.items()}, 60)
    assert used == "none" and len(regs) == 1 and why is not None
    used, _, why = supported_regimes("H_m:6000", data, 60)
    assert used == "H_m:6000" and why is None
