"""Thresholds for a stated false-alarm rate: which method, what rate it
delivers on fresh samples, and its stated confidence."""

from __future__ import annotations

import math

import numpy as np
import pytest
from jetfdi.calibration import (
    Budget,
    CalibrationError,
    calibrate_variant,
    order_rank,
    order_upper,
    rate_upper,
    threshold_for_rate,
)


def test_budget_per_flight_split_between_variants() -> None:
    b = Budget(0.01, 100)
    p = b.per_flight(2)
    assert b.per_sequence_of(p) == pytest.approx(0.005)  # each variant half the budget
    assert 1 - (1 - b.per_sequence_of(p)) ** 2 <= 0.01  # the union stays within it
    for bad in (0.0, 1.0, -0.1, math.nan):
        with pytest.raises(CalibrationError, match="false-alarm rate"):
            Budget(bad)
    with pytest.raises(CalibrationError, match="threshold rule"):
        Budget(rule="max")


def test_order_statistic_meets_the_rate_on_fresh_samples() -> None:
    rng = np.random.default_rng(2)
    p = 1e-3
    fit = threshold_for_rate(rng.standard_t(4, 20_000), p, Budget())
    assert fit.method == "order-statistic"
    k = order_rank(20_000, p)
    assert 1 <= k < math.floor(p * 20_001)  # the rank is lowered until it is surely within p
    assert order_upper(k, 20_000, 0.75) <= p < order_upper(k + 1, 20_000, 0.75)
    assert fit.expected_per_flight == pytest.approx(k / 20_001)
    fresh = np.abs(rng.standard_t(4, 400_000))
    rate = float(np.mean(fresh > fit.value))
    assert 0.4 * p < rate < 1.2 * p
    assert fit.upper_per_flight > fit.expected_per_flight


def test_few_samples_give_an_exponential_tail_never_below_the_largest() -> None:
    rng = np.random.default_rng(3)
    s = rng.normal(0, 1, 40)
    fit = threshold_for_rate(s, 5e-5, Budget())
    assert fit.method == "exponential-tail" and fit.samples == 40
    assert fit.value >= np.max(np.abs(s))
    fresh = np.abs(rng.normal(0, 1, 2_000_000))
    assert float(np.mean(fresh > fit.value)) <= 5e-5  # conservative on a normal tail
    assert fit.upper_per_flight > fit.expected_per_flight  # 40 rows: a wide bound
    with pytest.raises(CalibrationError, match="at least 10"):
        threshold_for_rate(s[:9], 5e-5, Budget())


def test_thesis_max_rule() -> None:
    s = np.array([0.1, -0.5, 0.3] * 5)
    fit = threshold_for_rate(s, 1e-4, Budget(rule="thesis-max", margin=1.2))
    assert fit.method == "thesis-max" and fit.value == pytest.approx(0.6)
    assert fit.expected_per_flight == pytest.approx(1 / 16)


def test_zero_residuals_never_give_a_zero_threshold() -> None:
    assert threshold_for_rate(np.zeros(50), 1e-4, Budget()).value > 0


def test_confidence_bounds() -> None:
    assert order_upper(1, 10_000) == pytest.approx(2.303e-4, rel=0.01)  # -ln(0.1)/n
    assert rate_upper(0, 200) == pytest.approx(0.0149, rel=0.02)  # "rule of three"-like
    assert rate_upper(5, 5) == 1.0


def test_variant_scales_per_regime_and_window_threshold() -> None:
    rng = np.random.default_rng(5)
    r = np.concatenate([rng.normal(0, 1, 5000), rng.normal(0, 10, 5000)])
    k = np.repeat([0, 1], 5000)
    order = rng.permutation(10_000)
    vc = calibrate_variant([(r[order], k[order])], 2, 1, 1e-3, Budget())
    a, b = vc.scales
    assert b.value / a.value == pytest.approx(10, rel=0.3)  # each regime its own scale
    assert vc.window.method == "unit" and vc.window.value == 1.0
    w = calibrate_variant([(r[order], k[order])], 2, 10, 1e-3, Budget())
    assert w.window.method == "order-statistic"
    assert w.window.value < 1.0  # a mean of 10 scaled residuals spreads less
    with pytest.raises(CalibrationError, match="regime 1"):
        calibrate_variant([(r[:20], np.zeros(20, dtype=np.intp))], 2, 1, 1e-3, Budget())
