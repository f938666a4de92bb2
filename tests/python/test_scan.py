"""residual_vector's scan statistic (issue 26): one snapshot at a time and a
whole sequence at once agree; a large shift alarms at its first snapshot, a
small persistent one accumulates; the default training picks it and its
threshold keeps the budget on the sequences it was not drawn from."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from jetfdi import bundle
from jetfdi.calibration import Budget
from jetfdi.detector import PhaseDetector
from jetfdi.methods.residual_vector.spec import scan_statistic
from jetfdi.methods.residual_vector.train import SCAN_WINDOW, scan_maxima, scan_threshold

ROOT = Path(__file__).resolve().parents[2]
FIXTURE_RV = ROOT / "tests" / "data" / "bundle_rv_small.json"


def _direct(u: np.ndarray, window: int) -> np.ndarray:
    """max_k |sum of the last k columns|^2 / k, by its definition."""
    n = u.shape[1]
    out = np.empty(n)
    for t in range(n):
        out[t] = max(
            float(np.sum(u[:, t - k + 1 : t + 1].sum(axis=1) ** 2)) / k
            for k in range(1, min(window, t + 1) + 1)
        )
    return out


def test_the_sequence_statistic_is_its_definition() -> None:
    rng = np.random.default_rng(1)
    u = rng.normal(size=(4, 40))
    ok = np.ones(40, dtype=bool)
    stat, alarms = scan_statistic(u, ok, 7, 12.0)
    np.testing.assert_allclose(stat, _direct(u, 7), rtol=1e-12)
    assert (alarms == (stat > 12.0)).all()


def test_resampled_maxima_are_the_statistics_maxima() -> None:
    rng = np.random.default_rng(2)
    U = rng.normal(size=(50, 3))
    m = scan_maxima(U, 5, 30, 4, (7, 7))
    idx = np.random.default_rng([7, 7]).integers(0, 50, size=(4, 30))
    for b in range(4):
        assert m[b] == pytest.approx(_direct(U[idx[b]].T, 5).max(), rel=1e-12)


def test_one_snapshot_at_a_time_agrees_with_the_sequence() -> None:
    """In double; libfdi's float build is held to the float reference by the
    golden vectors (test_codegen)."""
    real = np.float64
    rv = bundle.load(FIXTURE_RV)
    ph = replace(rv.phases[0], statistic="scan", window=SCAN_WINDOW)
    d, whole = PhaseDetector(ph, None, real), PhaseDetector(ph)
    rng = np.random.default_rng(3)
    box = {b.column: (b.lo, b.hi) for b in ph.envelope.bounds}
    n = 200
    cols = {c: rng.uniform(lo, hi, n) for c, (lo, hi) in box.items()}
    k = np.array([whole.regime_of({c: float(v[i]) for c, v in cols.items()}) for i in range(n)])
    keep = k >= 0
    cols = {c: v[keep][:n] for c, v in cols.items()}
    k = k[keep]
    n = len(k)
    assert n >= 40
    cols.update(whole.detection.healthy(cols, k))  # type: ignore[attr-defined]
    for c in ph.sensors:  # healthy, then a 1 % shift of every sensor from row 30
        cols[c] = cols[c] * (1 + 0.01 * (np.arange(n) >= 30))
    run = whole.run(cols)
    st = d.new_state()
    steps = [d.step(st, {c: float(v[i]) for c, v in cols.items()}) for i in range(n)]
    s = np.array([r.statistic[0] for r in steps], dtype=float)
    np.testing.assert_allclose(s, run.statistic[0], rtol=1e-9, atol=ph.threshold * 1e-9)
    assert steps[0].statistic[0] is not None  # decided from the first snapshot
    assert not run.alarm[:30].any() and run.alarm[30]  # large: at once


def test_a_small_shift_accumulates() -> None:
    rng = np.random.default_rng(4)
    u = rng.normal(size=(10, 200))
    u[:, 100:] += 0.8  # |mu|^2 = 6.4 a snapshot: below any one-snapshot threshold
    h = scan_threshold(rng.normal(size=(500, 10)), SCAN_WINDOW, Budget(), 0).value
    _, alarms = scan_statistic(u, np.ones(200, dtype=bool), SCAN_WINDOW, h)
    one, _ = scan_statistic(u, np.ones(200, dtype=bool), 1, h)
    assert not alarms[:100].any()
    first = int(np.flatnonzero(alarms)[0])
    assert 100 < first <= 100 + SCAN_WINDOW
    assert (one[100:] < h).mean() > 0.9  # one snapshot alone would mostly miss it


def test_the_threshold_keeps_the_budget_on_fresh_sequences() -> None:
    """Fitted on resampled sequences of 300 standard normal rows, judged on
    4000 sequences of fresh normal rows: within the budget's sampling error."""
    rng = np.random.default_rng(5)
    b = Budget()
    fit = scan_threshold(rng.normal(size=(300, 10)), SCAN_WINDOW, b, 0)
    fresh = scan_maxima(rng.normal(size=(400_000, 10)), SCAN_WINDOW, 100, 4000, (9,))
    rate = float(np.mean(fresh > fit.value))
    assert rate < 2.0 * b.per_sequence, rate
    assert fit.method in ("sequence-bootstrap", "sequence-model") and fit.samples == 300


def test_the_delay_figure_is_drawn(tmp_path: Path) -> None:
    from jetfdi.plots import detection_delay

    d = {"delay_median": 3.0, "delay_p90": 5.0, "detected": 10, "sequences": 10}
    ph = {"faults": {"HT_eff": {"residual_vector": {"delays": {"1": d, "2": d}}, "oracle": {}}}}
    path = detection_delay(ph, "takeoff", tmp_path)
    assert path is not None and path.stat().st_size > 1000
    assert detection_delay({"faults": {"HT_eff": {"oracle": {}}}}, "cruise", tmp_path) is None
