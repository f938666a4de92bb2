"""Isolation baselines: MLP, random forest, WLS signature matching."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import numpy.typing as npt
import pytest
from jetfdi import baselines as bl
from jetfdi.engine import Engine
from jetfdi.simulation import columns_of
from jetfdi.snapshots import FAULTS, MEASURED_SENSORS, OPERATING_CONDITIONS

Array = npt.NDArray[np.float64]
Columns = dict[str, Array]
WINDOW = 15


def _training(phase: str, seed: int) -> tuple[Columns, dict[str, Columns]]:
    eng = Engine()
    healthy = columns_of(eng.generate(phase, 100, seed=seed, noise=False))
    faulty = {
        f: columns_of(
            eng.generate(phase, 100, seed=seed + 1 + k, fault=f, severity_pct=3.0, noise=False)
        )
        for k, f in enumerate(FAULTS[1:])
    }
    return healthy, faulty


def _windows(phase: str, seed: int, per_fault: int) -> tuple[list[Columns], list[str]]:
    """Fresh operating points: ``per_fault`` windows of WINDOW snapshots per fault."""
    eng = Engine()
    windows, truth = [], []
    for k, f in enumerate(FAULTS[1:]):
        b = eng.generate(
            phase, per_fault * WINDOW, seed=seed + k, fault=f, severity_pct=3.0, noise=False
        )
        cols = columns_of(b)
        for i in range(per_fault):
            windows.append({c: v[i * WINDOW : (i + 1) * WINDOW] for c, v in cols.items()})
            truth.append(f)
    return windows, truth


@pytest.fixture(scope="module")
def takeoff() -> tuple[Columns, dict[str, Columns]]:
    return _training("takeoff", 100)


@pytest.fixture(scope="module")
def fresh() -> tuple[list[Columns], list[str]]:
    return _windows("takeoff", 7000, 20)


@pytest.fixture(scope="module")
def fitted(takeoff: tuple[Columns, dict[str, Columns]]) -> list[bl.Baseline]:
    healthy, faulty = takeoff
    return [b.fit(healthy, faulty) for b in bl.baselines(seed=0)]


def _accuracy(pred: list[str], truth: list[str]) -> float:
    return float(np.mean([p == t for p, t in zip(pred, truth, strict=True)]))


def test_the_three_in_a_fixed_order() -> None:
    assert [b.name for b in bl.baselines()] == ["mlp", "random_forest", "signature_wls"]
    assert len(bl.INPUTS) == 14
    assert tuple(bl.INPUTS) == OPERATING_CONDITIONS + MEASURED_SENSORS


# Measured on these sets: mlp 1.0, random_forest 1.0, signature_wls 1.0.
@pytest.mark.parametrize(("index", "level"), [(0, 0.95), (1, 0.9), (2, 0.95)])
def test_isolates_takeoff_3pct_faults_on_fresh_operating_points(
    fitted: list[bl.Baseline], fresh: tuple[list[Columns], list[str]], index: int, level: float
) -> None:
    windows, truth = fresh
    b = fitted[index]
    assert set(b.classify_many(windows)) <= set(FAULTS[1:])
    assert _accuracy(b.classify_many(windows), truth) >= level, b.name


def test_classify_many_gives_the_same_answers_as_classify(
    fitted: list[bl.Baseline], fresh: tuple[list[Columns], list[str]]
) -> None:
    windows = fresh[0][::4]
    for b in fitted:
        assert b.classify_many(windows) == [b.classify(w) for w in windows], b.name
        assert b.classify_many([]) == []


def test_deterministic(
    takeoff: tuple[Columns, dict[str, Columns]],
    fitted: list[bl.Baseline],
    fresh: tuple[list[Columns], list[str]],
) -> None:
    healthy, faulty = takeoff
    windows = fresh[0]
    # a fresh fit, the faults given in another order: the same answers
    shuffled = {f: faulty[f] for f in reversed(FAULTS[1:])}
    again = [b.fit(healthy, shuffled) for b in bl.baselines(seed=0)]
    for a, b in zip(fitted, again, strict=True):
        assert a.classify_many(windows) == b.classify_many(windows), a.name
    mlp = again[0]
    assert isinstance(mlp, bl.MLPBaseline) and isinstance(fitted[0], bl.MLPBaseline)
    for w0, w1 in zip(fitted[0].model.coefs_, mlp.model.coefs_, strict=True):
        assert np.array_equal(w0, w1)


def test_window_probabilities(
    fitted: list[bl.Baseline], fresh: tuple[list[Columns], list[str]]
) -> None:
    forest = fitted[1]
    assert isinstance(forest, bl.ForestBaseline)
    w = fresh[0][0]
    p = forest.probabilities(w)
    assert list(p) == list(FAULTS[1:])
    assert sum(p.values()) == pytest.approx(1.0)
    assert forest.classify(w) == max(p, key=lambda f: p[f])


def test_simulator_influence_coefficients(
    takeoff: tuple[Columns, dict[str, Columns]], fresh: tuple[list[Columns], list[str]]
) -> None:
    healthy, faulty = takeoff
    windows, truth = fresh
    sim = bl.SignatureMatching.from_simulator("takeoff")
    assert sim.name == "signature_wls_sim"
    sim.fit(healthy, {})  # no faulty rows needed: all eight faults
    assert sim.faults == FAULTS[1:]
    assert _accuracy(sim.classify_many(windows), truth) >= 0.95  # measured 1.0
    rows = bl.SignatureMatching().fit(healthy, faulty)
    # the two estimates of the influence coefficients agree in direction
    for a, b in zip(sim.influence, rows.influence, strict=True):
        assert a @ b / np.linalg.norm(a) / np.linalg.norm(b) > 0.9


# ---- signature matching on a hand-made engine ----------------------------------------------
def _synthetic(severity: float = 3.0) -> tuple[Columns, dict[str, Columns], dict[str, Array]]:
    """Variables quadratic in the conditions plus small noise; fault f adds
    severity x S[f] to every row."""
    rng = np.random.default_rng(3)
    S = {f: rng.normal(0.0, 1.0, len(MEASURED_SENSORS)) for f in FAULTS[1:]}

    def rows(n: int, shift: Array) -> Columns:
        cond = {c: rng.uniform(0.0, 1.0, n) for c in OPERATING_CONDITIONS}
        x = np.column_stack([cond[c] for c in OPERATING_CONDITIONS])
        cols: Columns = dict(cond)
        for i, v in enumerate(MEASURED_SENSORS):
            base = 100.0 + 10.0 * x[:, i % 4] + 5.0 * x[:, 0] * x[:, (i + 1) % 4]
            cols[v] = base + shift[i] + rng.normal(0.0, 0.01, n)
        return cols

    healthy = rows(100, np.zeros(len(MEASURED_SENSORS)))
    faulty = {f: rows(100, severity * S[f]) for f in FAULTS[1:]}
    return healthy, faulty, S


def _shifted(S: Array, scale: float, n: int = WINDOW) -> Columns:
    """A window whose deltas are exactly scale x S (the noise-free quadratic)."""
    rng = np.random.default_rng(11)
    cond = {c: rng.uniform(0.0, 1.0, n) for c in OPERATING_CONDITIONS}
    x = np.column_stack([cond[c] for c in OPERATING_CONDITIONS])
    cols: Columns = dict(cond)
    for i, v in enumerate(MEASURED_SENSORS):
        cols[v] = 100.0 + 10.0 * x[:, i % 4] + 5.0 * x[:, 0] * x[:, (i + 1) % 4] + scale * S[i]
    return cols


def test_wls_picks_the_exact_fault_of_a_hand_made_delta() -> None:
    healthy, faulty, S = _synthetic()
    wls = bl.SignatureMatching().fit(healthy, faulty)
    for k, f in enumerate(FAULTS[1:]):
        np.testing.assert_allclose(wls.influence[k], S[f], atol=0.01)
        window = _shifted(S[f], 2.0)
        assert wls.classify(window) == f
        sev, cost = wls.assess(window)[f]
        assert sev == pytest.approx(2.0, rel=0.02)
        assert cost == min(c for _, c in wls.assess(window).values())
    # the declared training severity scales the influence coefficients
    half = bl.SignatureMatching().fit(healthy, faulty, severity_pct=dict.fromkeys(FAULTS[1:], 6.0))
    np.testing.assert_allclose(half.influence, wls.influence / 2.0)
    assert half.assess(_shifted(S["HT_eff"], 2.0))["HT_eff"][0] == pytest.approx(4.0, rel=0.02)


def test_wls_severity_is_never_negative() -> None:
    healthy, faulty, S = _synthetic()
    wls = bl.SignatureMatching().fit(healthy, faulty)
    sev, _ = wls.assess_many([_shifted(S[f], -2.0) for f in FAULTS[1:]])
    assert (sev >= 0.0).all()
    assert sev.shape == (8, 8)


def test_a_subset_of_faults() -> None:
    healthy, faulty, S = _synthetic()
    two = {f: faulty[f] for f in ("HT_flow", "LC_eff")}
    for b in bl.baselines():
        b.fit(healthy, two)
        assert b.classify(_shifted(S["HT_flow"], 3.0)) in ("LC_eff", "HT_flow")
    wls = bl.SignatureMatching().fit(healthy, two)
    assert wls.faults == ("LC_eff", "HT_flow")  # fault order, not the mapping's


# ---- bad input ---------------------------------------------------------------------------
def _cut(cols: Mapping[str, Array], n: int) -> Columns:
    return {c: v[:n] for c, v in cols.items()}


def _fit_error(b: bl.Baseline, healthy: Columns, faulty: dict[str, Columns]) -> str:
    with pytest.raises(ValueError) as exc:
        b.fit(healthy, faulty)
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


@pytest.mark.parametrize("index", [0, 1, 2])
def test_bad_training_input(index: int) -> None:
    healthy, faulty, _ = _synthetic()

    def make() -> bl.Baseline:
        return bl.baselines()[index]

    assert "fault HC_flow: 0 training rows" in _fit_error(
        make(), healthy, {**faulty, "HC_flow": _cut(faulty["HC_flow"], 0)}
    )
    assert "fault LT_eff: 5 training rows, at least 10" in _fit_error(
        make(), healthy, {**faulty, "LT_eff": _cut(faulty["LT_eff"], 5)}
    )
    assert "healthy: 3 training rows" in _fit_error(make(), _cut(healthy, 3), faulty)
    bad = dict(faulty["HT_eff"])
    bad["P_hpt_Pa"] = bad["P_hpt_Pa"].copy()
    bad["P_hpt_Pa"][[4, 9]] = [np.nan, np.inf]
    assert "fault HT_eff: column P_hpt_Pa has 2 non-finite value(s)" in _fit_error(
        make(), healthy, {**faulty, "HT_eff": bad}
    )
    missing = {c: v for c, v in healthy.items() if c != "Wf_kgps"}
    assert "healthy: missing column Wf_kgps" in _fit_error(make(), missing, faulty)
    ragged = {**healthy, "N2_rpm": healthy["N2_rpm"][:-1]}
    assert "healthy: column N2_rpm has 99 values" in _fit_error(make(), ragged, faulty)
    assert "unknown fault 'HC_leak'" in _fit_error(
        make(), healthy, {**faulty, "HC_leak": faulty["HC_eff"]}
    )
    assert "unknown fault 'none'" in _fit_error(make(), healthy, {**faulty, "none": healthy})
    assert "no faults to fit" in _fit_error(make(), healthy, {})


@pytest.mark.parametrize("index", [0, 1, 2])
def test_bad_windows(index: int) -> None:
    healthy, faulty, S = _synthetic()
    b = bl.baselines()[index]
    with pytest.raises(RuntimeError, match="not fitted"):
        b.classify(_shifted(S["LC_eff"], 2.0))
    b.fit(healthy, faulty)
    good = _shifted(S["LC_eff"], 2.0)
    with pytest.raises(ValueError, match=r"^window: missing column T_hpt_K$"):
        b.classify({c: v for c, v in good.items() if c != "T_hpt_K"})
    with pytest.raises(ValueError, match=r"^window: no snapshots$"):
        b.classify(_cut(good, 0))
    with pytest.raises(ValueError, match=r"^window 1: column H_m has 1 non-finite value\(s\)$"):
        b.classify_many([good, {**good, "H_m": np.where(np.arange(WINDOW) == 3, np.nan, 0.5)}])
    with pytest.raises(ValueError, match="a single window"):
        b.classify_many(good)  # type: ignore[arg-type]


def test_bad_severities() -> None:
    healthy, faulty, _ = _synthetic()
    wls = bl.SignatureMatching()
    with pytest.raises(ValueError, match=r"^severity_pct: no severity for fault LC_eff$"):
        wls.fit(healthy, faulty, severity_pct={"HC_eff": 3.0})
    sev = {**dict.fromkeys(FAULTS[1:], 3.0), "HT_flow": -1.0}
    with pytest.raises(ValueError, match=r"^severity_pct: fault HT_flow: must be finite and > 0"):
        wls.fit(healthy, faulty, severity_pct=sev)
    with pytest.raises(ValueError, match="no change from healthy"):
        wls.fit(healthy, {**faulty, "LT_flow": healthy})
