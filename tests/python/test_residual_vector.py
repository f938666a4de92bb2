"""Detection method residual_vector (issue 15): references of every sensor,
whitening, the statistic, its training and its specification."""

from __future__ import annotations

import hashlib
import json
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from jetfdi import bundle, reference_models
from jetfdi.calibration import Budget
from jetfdi.detector import PhaseDetector, Status
from jetfdi.methods.residual_vector.train import SENSORS, train
from jetfdi.snapshots import read_csv
from jetfdi.train_config import TrainConfig, TrainingError

ROOT = Path(__file__).resolve().parents[2]
SIM = ROOT / "build" / "bin" / "engine_sim"


def _csv(tmp: Path, name: str, *args: str) -> Path:
    p = tmp / name
    p.write_text(
        subprocess.run(
            [str(SIM), "generate", *args], check=True, capture_output=True, text=True
        ).stdout
    )
    return p


@pytest.fixture(scope="module")
def data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("rv")
    _csv(d, "healthy.csv", "--phase", "takeoff", "--n", "300", "--seed", "41")
    _csv(d, "fresh.csv", "--phase", "takeoff", "--n", "120", "--seed", "42")
    for f in ("HT_eff", "HC_eff"):
        _csv(
            d,
            f"{f}.csv",
            "--phase",
            "takeoff",
            "--fault",
            f,
            "--severity",
            "2",
            "--onset",
            "0",
            "--n",
            "60",
            "--seed",
            "43",
        )
    return d


@pytest.fixture(scope="module")
def trained(data: Path) -> Any:
    cfg = TrainConfig(phases=("takeoff",), window=5)
    return train(read_csv([data / "healthy.csv"]), cfg).phases[0]


def test_the_quadratic_is_reachable_and_exact_on_a_quadratic_engine() -> None:
    """Sensors that are quadratics of the conditions are fitted to rounding."""
    rng = np.random.default_rng(0)
    X = rng.uniform(0, 1, (200, 4))
    Y = np.column_stack([1 + X[:, 0] * X[:, 1], 2 + X[:, 3] ** 2 - X[:, 2]])
    f = reference_models.fit(X, Y)
    assert len(f.terms) >= 15 and f.terms[0] == (0, 0, 0, 0)
    assert np.max(np.abs(f.predict(X) - Y)) < 1e-7  # the smallest ridge only


def test_whitened_healthy_residuals_have_identity_covariance() -> None:
    rng = np.random.default_rng(1)
    A = rng.normal(size=(4, 4))
    r = rng.normal(size=(20000, 4)) @ A.T  # correlated residuals
    W = reference_models.whitening(r)
    assert np.allclose(np.cov((r @ W.T).T), np.eye(4), atol=0.05)
    assert np.allclose(reference_models.unpacked(reference_models.packed(W)), W)


def test_residual_vector_detects_faults_the_data_did_not_show(trained: Any, data: Path) -> None:
    det = PhaseDetector(trained)
    healthy = det.run(read_csv([data / "fresh.csv"]).columns)
    assert not healthy.alarm.any()
    for f in ("HT_eff", "HC_eff"):
        run = det.run(read_csv([data / f"{f}.csv"]).columns)
        assert run.alarm[trained.window - 1 :].mean() > 0.9, f


def test_step_agrees_with_run_and_a_drift_shows_in_its_sensor(trained: Any, data: Path) -> None:
    det = PhaseDetector(trained)
    t = read_csv([data / "fresh.csv"])
    cols = {c: v.copy() for c, v in t.columns.items()}
    n1 = SENSORS.index("N1_rpm")
    cols["N1_rpm"][60:] *= 1.01  # a planted 1 % drift of one sensor
    run = det.run(cols)
    state = det.new_state()
    last = None
    for i in range(len(cols["N1_rpm"])):
        res = det.step(state, {c: float(v[i]) for c, v in cols.items()})
        assert res.status == run.status[i]
        if res.statistic and res.statistic[0] is not None:
            assert res.statistic[0] == pytest.approx(run.statistic[0, i], rel=1e-9, abs=1e-9)
            last = res
    assert last is not None and last.alarm
    assert int(np.argmax(last.contributions)) == n1  # N1 is the first sensor: its own innovation


def test_float32_step_stays_close(trained: Any, data: Path) -> None:
    d64, d32 = PhaseDetector(trained), PhaseDetector(trained, real=np.float32)
    s64, s32 = d64.new_state(), d32.new_state()
    t = read_csv([data / "fresh.csv"])
    for i in range(30):
        x = {c: float(v[i]) for c, v in t.columns.items()}
        a, b = d64.step(s64, x), d32.step(s32, x)
        assert a.status == b.status == Status.OK
        if a.statistic[0] is not None:
            assert b.statistic[0] == pytest.approx(
                a.statistic[0], rel=1e-2, abs=1e-2 * trained.threshold
            )


def test_a_constant_sensor_is_a_clear_error(data: Path) -> None:
    t = read_csv([data / "healthy.csv"])
    t.columns["P_lpt_Pa"][:] = 101325.0
    with pytest.raises(TrainingError, match="sensor P_lpt_Pa is constant"):
        train(t, TrainConfig(phases=("takeoff",)))


def test_a_bundle_with_a_non_positive_definite_factor_is_refused(
    trained: Any, tmp_path: Path
) -> None:
    b = bundle.Bundle(
        bundle.Calibration(Budget(), "data", "unknown"), (trained,), bundle.TrainingRecord(seed=0)
    )
    p = tmp_path / "b.json"
    bundle.save(p, b)
    assert bundle.load(p) == b
    obj = json.loads(p.read_text())
    obj["phases"][0]["regimes"][0]["whitening"][0] = -1.0
    obj["content_sha256"] = hashlib.sha256(bundle._canonical(obj).encode()).hexdigest()
    with pytest.raises(bundle.BundleError, match=r"regimes\[0\]\.whitening: the diagonal"):
        bundle.loads(json.dumps(obj), "b.json")


def test_noise_free_data_do_not_make_a_whitening_float_cannot_carry(tmp_path: Path) -> None:
    """Noise-free rows give residuals near 1e-7 of a reading; no sensor is
    that exact, and whitening by them amplifies float's rounding past the
    threshold. Every residual scale is floored at MIN_RELATIVE_SD."""
    from jetfdi.methods.residual_vector.train import MIN_RELATIVE_SD

    p = _csv(
        tmp_path, "exact.csv", "--phase", "takeoff", "--n", "200", "--seed", "44", "--noise", "none"
    )
    ph = train(read_csv([p]), TrainConfig(phases=("takeoff",))).phases[0]
    white = reference_models.unpacked(ph.regimes[0].whitening)
    assert np.max(np.abs(np.diag(white))) <= 1.0 / MIN_RELATIVE_SD * 1.0001
    assert np.max(np.abs(np.diag(white))) > 0.5 / MIN_RELATIVE_SD  # the floor is what binds here


def test_retune_keeps_the_references_and_recalibrates_for_another_window(
    trained: Any, data: Path
) -> None:
    from jetfdi.retune import retune
    from jetfdi.train_config import RetuneConfig

    b = bundle.Bundle(
        bundle.Calibration(Budget(), "data", "unknown"), (trained,), bundle.TrainingRecord(seed=0)
    )
    fresh = read_csv([data / "fresh.csv"])
    out = retune(b, fresh, RetuneConfig(keep_constants=True, window=10)).bundle.phases[0]
    assert isinstance(out, type(trained)) and out.window == 10
    new, old = out.regimes[0], trained.regimes[0]
    assert (new.terms, new.weights, new.level) == (old.terms, old.weights, old.level)
    assert new.whitening != old.whitening  # re-estimated on the new rows' residuals
    assert out.threshold != trained.threshold and out.threshold_fit.samples > 0
    with pytest.raises(TrainingError, match="--keep-constants"):
        retune(b, fresh, RetuneConfig(keep_constants=False))


def test_corrected_references_are_judged_only_where_their_rows_were(tmp_path: Path) -> None:
    """Standard-day references close their regimes at the corrected fuel flow
    the training rows span: every training row is inside in float and double,
    and a snapshot below the lowest corrected flow is out of envelope, not
    an alarm."""
    from jetfdi.regimes import column, regime_index

    h = _csv(tmp_path, "h.csv", "--phase", "cruise", "--n", "200", "--seed", "44")
    cfg = TrainConfig(phases=("cruise",), correction="standard-day")
    ph = train(read_csv([h]), cfg).phases[0]
    assert ph.correction == "standard-day"
    rows = read_csv([h]).columns
    for real in (np.float32, np.float64):
        assert (regime_index(ph.regime_boxes(), rows, real) >= 0).all()
    wfc = column(rows, "Wf_corrected_kgps")
    k = int(np.argmin(wfc))
    below = {c: float(v[k]) for c, v in rows.items() if v.dtype.kind == "f"}
    below["Wf_kgps"] *= 0.97  # 3 % below the lowest corrected flow, inside the raw envelope
    det = PhaseDetector(ph)
    assert det.step(det.new_state(), below).status == Status.OUT_OF_ENVELOPE


def test_a_small_data_bundle_keeps_its_false_alarm_bound_on_fresh_flights(tmp_path: Path) -> None:
    """100 noise-free cruise rows of the regional engine, trained with the
    defaults: fresh healthy flights beat the threshold no more often than
    the bundle's stated 90 % bound. Before the out-of-sample calibration,
    the 10-rows-per-term basis and the unjudged low end, 0.64 % of fresh
    flights beat it (35 % of 100-flight sequences against an 8.5 % bound):
    the lowest corrected flows, where a nozzle unchokes, and whitening by a
    covariance the calibration rows had helped estimate."""
    from jetfdi.engine import Engine
    from jetfdi.simulation import columns_of

    p = _csv(
        tmp_path, "small.csv", "--engine", "regional", "--phase", "cruise", "--n", "100",
        "--seed", "101", "--noise", "none",
    )  # fmt: skip
    res = train(read_csv([p]), TrainConfig(phases=("cruise",)))
    ph = res.phases[0]
    assert any("is not judged" in n and "unchoking" in n for n in res.notes)
    fresh = Engine("regional").generate("cruise", 8000, seed=9, noise=False)
    run = PhaseDetector(ph).run(columns_of(fresh))
    stat = run.statistic[0][run.status == Status.OK]
    judged = len(stat)
    assert judged > 0.85 * 8000  # the unjudged low end is a few per cent of flights
    beaten = int(np.sum(stat > ph.threshold))
    assert beaten <= 2.0 * ph.threshold_fit.upper_per_flight * judged + 2, beaten


def test_calibration_rows_are_whitened_as_new_flights_are() -> None:
    """Whitened by the other rows' covariance, a row is as far as a new one:
    in-sample distances are smaller (Hotelling)."""
    rng = np.random.default_rng(3)
    A = rng.standard_normal((10, 10))
    r = rng.standard_normal((40, 10)) @ A.T * 1e-3
    out = reference_models.whitened_out_of_sample(r)
    W = reference_models.whitening(r)
    d_in = np.mean(np.sum((r @ W.T) ** 2, axis=1))
    d_out = np.mean(np.sum(out**2, axis=1))
    assert d_out > 1.2 * d_in
    # row 7 is whitened by exactly the covariance of the other 39 rows
    W7 = reference_models.whitening(np.delete(r, 7, axis=0))
    assert np.allclose(out[7], W7 @ r[7], rtol=1e-9, atol=0)
    r[5, 2] = np.nan
    assert np.all(np.isnan(reference_models.whitened_out_of_sample(r)[5]))
