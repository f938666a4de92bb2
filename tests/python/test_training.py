"""Training cannot silently fail: candidates that explode are rejected,
absurd thresholds are refused, and what is left says why."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import phase
from jetfdi.calibration import Budget
from jetfdi.gp.primitives import OP_INDEX
from jetfdi.gp.tree import CONST, OP, PARAM, VAR
from jetfdi.methods.egt_models.calibration import calibrated_phase
from jetfdi.methods.egt_models.train import Job, _choose
from jetfdi.model import ExplicitModel
from jetfdi.regimes import Regime
from jetfdi.screening import neighbour_segments, pole_between
from jetfdi.snapshots import NUMERIC, SnapshotTable
from jetfdi.train_config import TrainConfig, TrainingError

EXT = ("H_m", "Mach", "Tamb_K", "Wf_kgps")


def _table(h: np.ndarray) -> SnapshotTable:
    n = len(h)
    rng = np.random.default_rng(0)
    cols = {c: np.zeros(n) for c in NUMERIC}
    cols["H_m"] = h
    cols["Mach"] = rng.uniform(0.4, 0.5, n)
    cols["Tamb_K"] = rng.uniform(290, 300, n)
    cols["Wf_kgps"] = rng.uniform(1.6, 2.0, n)
    cols["T_lpt_K"] = 900 + 0.05 * h + 40 * cols["Wf_kgps"]
    return SnapshotTable(cols, np.array(["takeoff"] * n), np.array(["none"] * n), ("x",) * n)


A, M, PW, S = OP_INDEX["+"], OP_INDEX["*"], OP_INDEX["^"], OP_INDEX["-"]
LO, HI = (0.0, 0.4, 290.0, 1.6), (1000.0, 0.5, 300.0, 2.0)
# p0 * H_n + p1 * Wf_n, inside the GP's linear scaling p2 + p3 * (...)
INNER = ((OP, A), (OP, M), (PARAM, 0), (VAR, 0), (OP, M), (PARAM, 1), (VAR, 3))
SCALING = ((OP, A), (PARAM, 2), (OP, M), (PARAM, 3))
PARAMS = (50.0, 16.0, 964.0, 1.0)


def _linear() -> ExplicitModel:
    return ExplicitModel(EXT, LO, HI, (*SCALING, *INNER), PARAMS)


def _pole(c: float, power: float = -1.0) -> ExplicitModel:
    """linear + 1e-3 * |H_n - c|^power: finite at every row, unbounded at c."""
    extra = ((OP, M), (CONST, 1e-3), (OP, PW), (OP, S), (VAR, 0), (CONST, c), (CONST, power))
    return ExplicitModel(EXT, LO, HI, (*SCALING, (OP, A), *INNER, *extra), PARAMS)


def _job(n: int, gap: bool = True) -> Job:
    rng = np.random.default_rng(1)
    h = rng.uniform(0, 1000, n)
    if gap:  # no snapshot within 50 m of 500 m
        h = np.where(np.abs(h - 500) < 50, h + 100, h)
    t = _table(h)
    train = np.zeros(n, dtype=bool)
    train[:20] = True
    return Job("takeoff", Regime("all"), "external", t, train)


def test_a_pole_between_neighbouring_rows_is_found() -> None:
    job = _job(200)
    X = job.rows.matrix(EXT)
    a, b = neighbour_segments(X)
    assert len(a) >= 200
    assert pole_between(_pole(0.5), a, b)  # between the rows at 450 m and 550 m
    assert not pole_between(_linear(), a, b)
    assert not pole_between(_pole(1.7), a, b)  # a pole outside the envelope is harmless
    # every row is finite: only the segments show the pole
    assert np.all(np.isfinite(_pole(0.5).predict(X)))


@pytest.mark.parametrize("n", [200, 40])  # held out, and cross-fitted
def test_exploding_candidates_are_rejected_and_a_sound_one_chosen(n: int) -> None:
    job = _job(n)
    c = _choose(job, [_pole(0.5), _pole(0.5, -40.0), _linear()], TrainConfig())
    assert c.figures["chosen"] == 2
    assert c.figures["rejected"]["pole"] == 2
    assert np.all(np.isfinite(c.residuals)) and np.max(np.abs(c.residuals)) < 1e-6


def test_when_every_candidate_is_rejected_training_stops_and_says_why() -> None:
    job = _job(200)
    with pytest.raises(
        TrainingError, match=r"all 2 candidate formulas were rejected .0 not finite"
    ):
        _choose(job, [_pole(0.5), _pole(0.5, -3.0)], TrainConfig())
    # a formula that predicts 5,000 K where healthy EGT spans 960-1,000 K
    const = ExplicitModel(EXT, LO, HI, (*SCALING, *INNER), (0.0, 0.0, 5000.0, 1.0))
    with pytest.raises(TrainingError, match="1 leaving the plausible EGT range"):
        _choose(job, [const], TrainConfig())


def test_an_absurd_threshold_is_never_written() -> None:
    ph = phase(spec="none", scales=(1.0,))
    rng = np.random.default_rng(2)
    r = rng.normal(0, 50, 2000)  # model errors of 50 K ...
    sets = {v.variant: [(r, np.zeros(2000, dtype=np.intp))] for v in ph.variants}
    ok = calibrated_phase(ph, sets, 1, Budget(), None, {"all": 1000.0})
    assert ok.variants[0].regimes[0].scale_K > 100
    with pytest.raises(TrainingError, match="exceeds the whole healthy EGT spread"):
        calibrated_phase(ph, sets, 1, Budget(), None, {"all": 30.0})  # ... on 30 K of EGT
    nan = {v: [(np.full(50, np.nan), np.zeros(50, dtype=np.intp))] for v in sets}
    with pytest.raises(TrainingError, match="non-finite healthy residuals"):
        calibrated_phase(ph, nan, 1, Budget(), None, None)


def test_leave_one_out_estimates_flights_outside_a_small_envelope() -> None:
    from jetfdi.phase_rows import _leave_one_out_outside

    rng = np.random.default_rng(7)
    small = _table(rng.uniform(0, 1000, 20))
    big = _table(rng.uniform(0, 1000, 2000))
    est = _leave_one_out_outside(small)
    assert 0.05 <= est <= 0.4  # 20 rows span little of a 4-D box
    assert _leave_one_out_outside(big) < 0.01


def test_small_data_rejects_inputs_in_exponents() -> None:
    from jetfdi.screening import variable_exponent

    grow = ExplicitModel(
        EXT, LO, HI, (*SCALING, (OP, A), *INNER, (OP, PW), (CONST, 2.0), (VAR, 3)), PARAMS
    )
    square = ExplicitModel(
        EXT, LO, HI, (*SCALING, (OP, A), *INNER, (OP, PW), (VAR, 3), (CONST, 2.0)), PARAMS
    )
    assert variable_exponent(grow) and not variable_exponent(square)
    assert not variable_exponent(_linear())
    job = _job(40)
    c = _choose(job, [grow, _linear()], TrainConfig())  # 40 rows: cross-fitted
    assert c.figures["rejected"]["variable_exponent"] == 1 and c.figures["chosen"] == 1
    c = _choose(_job(200), [grow, _linear()], TrainConfig())  # held out: judged on its errors
    assert c.figures["rejected"]["variable_exponent"] == 0


def test_a_variant_that_cannot_detect_a_plausible_fault_is_named() -> None:
    """Issue 15 item 5: a threshold beyond what any 10 % fault does to EGT,
    or many times the model's own held-out error, makes the variant blind."""
    from jetfdi.methods.egt_models.train import BLIND_RMSE_MULTIPLE, blind_variants

    ph = phase(spec="none", scales=(1.0,))
    rng = np.random.default_rng(3)
    r = rng.normal(0, 30, 5000)  # healthy errors of 30 K: a threshold near 110 K
    sets = {v.variant: [(r, np.zeros(5000, dtype=np.intp))] for v in ph.variants}
    cal = calibrated_phase(ph, sets, 1, Budget(), None, {"all": 5000.0})
    blind = blind_variants(cal, {"all": 800.0})  # 10 % of an 800 K EGT is 80 K
    assert set(blind) == {v.variant for v in ph.variants}
    assert "more than any 10 % component fault" in next(iter(blind.values()))
    assert blind_variants(cal, {"all": 5000.0}) == {}  # on a 5000 K EGT it could see one
    # a 30 K error the model claims to be 1 K: its residuals are not its error
    figs = {(v.variant, "all"): {"selection_rmse_K": 1.0} for v in ph.variants}
    cal = calibrated_phase(ph, sets, 1, Budget(), figs, {"all": 5000.0})
    why = blind_variants(cal, {"all": 5000.0})
    assert set(why) == {v.variant for v in ph.variants}
    assert "times its held-out RMS error" in next(iter(why.values()))
    assert cal.variants[0].threshold_K(0) > BLIND_RMSE_MULTIPLE * 1.0
