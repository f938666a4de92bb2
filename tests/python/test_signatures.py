"""Isolation method ``signatures`` (issue 16): signatures that are the
simulator's influence coefficients, a severity estimate linear in the
severity, "unknown" for a fault it was not trained on and for a sensor
bias, ambiguity groups, and the bundle refusing what the decision cannot
use."""

from __future__ import annotations

import hashlib
import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from jetfdi import bundle
from jetfdi.bundle import BundleError, PhaseSignatures
from jetfdi.detector import PhaseDetector
from jetfdi.engine import Engine
from jetfdi.isolation_sets import TrainingSets, simulated_responses
from jetfdi.methods.residual_vector.part import Tracker
from jetfdi.methods.residual_vector.train import train as train_rv
from jetfdi.methods.signatures.spec import UNKNOWN, SignaturesSpec
from jetfdi.methods.signatures.train import train_phase
from jetfdi.simulation import columns_of
from jetfdi.snapshots import FAULTS, SENSOR_COLUMNS, SnapshotTable
from jetfdi.train_config import IsolationConfig, TrainConfig

ROOT = Path(__file__).resolve().parents[2]
PHASE = "takeoff"


def _table(cols: dict[str, np.ndarray]) -> SnapshotTable:
    n = len(next(iter(cols.values())))
    return SnapshotTable(
        {c: np.asarray(v, dtype=np.float64) for c, v in cols.items()},
        np.full(n, PHASE),
        np.full(n, "none"),
        ("sim",) * n,
    )


@pytest.fixture(scope="module")
def trained() -> dict[str, Any]:
    """A take-off residual_vector detector from 400 noise-free rows and its
    signatures from the simulator's responses."""
    eng = Engine("reference")
    healthy = columns_of(eng.generate(PHASE, 400, seed=3, noise=False))
    det = train_rv(_table(healthy), TrainConfig(phases=(PHASE,), window=5)).phases[0]
    sets = simulated_responses(PHASE, seed=11)
    part, notes = train_phase(det, sets, IsolationConfig())
    return {"det": det, "part": part, "sets": sets, "notes": notes, "engine": eng}


def _decide(t: dict[str, Any], cols: dict[str, np.ndarray], part: PhaseSignatures | None = None):
    """The walk on the first ``window`` rows of ``cols``, as the detector
    feeds it (every row collected)."""
    part = part or t["part"]
    det = PhaseDetector(t["det"], part)
    spec = det.isolator
    assert isinstance(spec, SignaturesSpec)
    n = len(next(iter(cols.values())))
    run_k = det.run(cols)
    rows = np.flatnonzero(run_k.status == 0)[: part.window]
    _, z = det.detection.residuals(cols, run_k.regime)
    r = spec.run_residuals(cols, rows, n, run_k.regime, z)
    return spec.isolate(r, rows)


def _fault_cols(t: dict[str, Any], fault: str, sev: float, seed: int) -> dict[str, np.ndarray]:
    b = t["engine"].generate(PHASE, 15, seed=seed, fault=fault, severity_pct=sev, noise=False)
    return columns_of(b)


def test_signatures_are_the_simulators_influence_coefficients(trained: dict[str, Any]) -> None:
    """Per fault, the fitted change of each sensor's relative residual per %
    at the training rows' mean point points where the simulator's own mean
    % change per % does (libengine's signature matrix at 2 %)."""
    t = trained
    part, det = t["part"], t["det"]
    sim = t["engine"].signatures(PHASE, severity_pct=2.0)
    mid = np.concatenate([[1.0], np.full(len(part.lo), 0.5)])
    for s in part.signatures:
        fitted = np.asarray(s.coef) @ mid
        truth = np.array([sim[s.fault][c] for c in det.sensors]) / 100.0 / 2.0
        cos = float(fitted @ truth / (np.linalg.norm(fitted) * np.linalg.norm(truth)))
        assert cos > 0.97, (s.fault, cos)
        assert 0.6 < np.linalg.norm(fitted) / np.linalg.norm(truth) < 1.6, s.fault
        assert s.figures["fit_r2"] > 0.98


def test_every_fault_is_named_with_a_severity_linear_in_the_truth(
    trained: dict[str, Any],
) -> None:
    t = trained
    for k, f in enumerate(FAULTS[1:]):
        est = []
        for j, sev in enumerate((1.0, 3.0, 6.0, 10.0)):
            iso = _decide(t, _fault_cols(t, f, sev, 900 + 10 * k + j))
            assert iso.fault == f, (f, sev, iso)
            assert iso.severity_pct is not None and iso.margin is not None and iso.margin > 0
            est.append(iso.severity_pct)
        slope, icpt = np.polyfit((1.0, 3.0, 6.0, 10.0), est, 1)
        assert 0.8 < slope < 1.2 and abs(icpt) < 0.6, (f, est)


def test_a_fault_left_out_of_training_is_unknown(trained: dict[str, Any]) -> None:
    t = trained
    sets: TrainingSets = t["sets"]
    for left in ("LC_flow", "HT_flow"):
        keep = {f: v for f, v in sets.faulty.items() if f != left}
        sev = {f: v for f, v in sets.severity_pct.items() if f != left}
        part, _ = train_phase(
            t["det"], replace(sets, faulty=keep, severity_pct=sev), IsolationConfig()
        )
        assert left not in part.faults
        iso = _decide(t, _fault_cols(t, left, 4.0, 77), part)
        assert iso.fault == UNKNOWN, (left, iso)


@pytest.mark.parametrize(
    ("sensor", "frac"),
    [("P_hpc_Pa", 0.01), ("N1_rpm", -0.01), ("T_lpt_K", 0.005), ("Wf_kgps", 0.01)],
)
def test_a_sensor_bias_is_named(trained: dict[str, Any], sensor: str, frac: float) -> None:
    """A watched sensor's bias, and a bias of the fuel flow the references
    read (an input: every residual moves, along its fitted signature), is
    named as that sensor with its size (issue 29); a glitch of one snapshot
    (the same window mean) is "unknown: sensor bias" (not persistent)."""
    t = trained
    assert [s.fault for s in t["part"].input_biases] == ["Wf_kgps"]
    clean = columns_of(t["engine"].generate(PHASE, 15, seed=78, noise=False))
    cols = {c: v.copy() for c, v in clean.items()}
    cols[sensor] = cols[sensor] * (1.0 + frac)
    iso = _decide(t, cols)  # untracked: as libfdi answers today
    assert (iso.fault, iso.unknown) == (UNKNOWN, "sensor bias"), (sensor, iso)
    t = {**t, "det": replace(t["det"], tracker=Tracker(20, 0.02))}  # a fleet's monitor
    iso = _decide(t, cols)
    assert (iso.fault, iso.unknown) == (sensor, None), (sensor, iso)
    if sensor != "Wf_kgps":  # an input's size is in its signature's units
        assert iso.severity_pct == pytest.approx(100 * frac, abs=0.1 * abs(100 * frac))
    glitch = {c: v.copy() for c, v in clean.items()}
    glitch[sensor][7] *= 1.0 + 15 * frac
    iso = _decide(t, glitch)
    assert (iso.fault, iso.unknown) == (UNKNOWN, "sensor bias"), (sensor, iso)


@pytest.mark.parametrize(("a", "b"), [("HC_eff", "LT_flow"), ("LC_eff", "HT_eff")])
def test_two_faults_at_once_are_unknown(trained: dict[str, Any], a: str, b: str) -> None:
    t = trained
    eng = t["engine"]
    cols = columns_of(eng.generate(PHASE, 15, seed=80, noise=False))
    cond = np.column_stack([cols[c] for c in ("H_m", "Mach", "Tamb_K", "Wf_kgps")])
    both, status = eng.solve_many(cond, {a: 3.0, b: 2.0})
    assert (status == 0).all()
    for i, c in enumerate(SENSOR_COLUMNS):
        cols[c] = both[:, i]
    iso = _decide(t, cols)
    assert (iso.fault, iso.unknown) == (UNKNOWN, "two faults"), (a, b, iso)


def test_a_window_with_no_fault_beyond_the_noise_is_unconfirmed(
    trained: dict[str, Any],
) -> None:
    """A healthy window (what follows a false alarm) names no fault."""
    t = trained
    cols = columns_of(t["engine"].generate(PHASE, 15, seed=81, noise=False))
    iso = _decide(t, cols)
    assert (iso.fault, iso.unknown) == (UNKNOWN, "unconfirmed"), iso
    assert t["part"].confirm_floor > 0


def test_parallel_signatures_make_an_ambiguity_group(trained: dict[str, Any]) -> None:
    """Two faults whose rows move the sensors alike are one group, named
    together by the decision."""
    t = trained
    sets: TrainingSets = t["sets"]
    faulty = dict(sets.faulty)
    faulty["HC_flow"] = sets.faulty["HC_eff"]  # HC_flow's rows made HC_eff's
    part, notes = train_phase(t["det"], replace(sets, faulty=faulty), IsolationConfig())
    assert ("HC_eff", "HC_flow") in part.ambiguity
    assert any("HC_eff and HC_flow" in n for n in notes)
    iso = _decide(t, _fault_cols(t, "HC_eff", 4.0, 79), part)
    assert iso.fault == "HC_eff|HC_flow"


def test_step_and_run_decide_alike(trained: dict[str, Any]) -> None:
    t = trained
    cols = columns_of(
        t["engine"].generate(
            PHASE, 60, seed=80, fault="HT_eff", severity_pct=2.0, onset=10, noise=False
        )
    )
    det = PhaseDetector(t["det"], t["part"])
    run = det.run(cols)
    state = det.new_state()
    last = None
    for i in range(60):
        res = det.step(state, {c: float(v[i]) for c, v in cols.items()})
        last = res.isolation or last
    assert run.isolation is not None and last is not None
    assert run.isolation.fault == last.fault == "HT_eff"
    assert run.isolation.severity_pct == pytest.approx(last.severity_pct, rel=1e-9)


def _rehashed(obj: dict[str, Any]) -> str:
    obj["content_sha256"] = hashlib.sha256(bundle._canonical(obj).encode()).hexdigest()
    return json.dumps(obj)


def test_the_bundle_refuses_signatures_the_decision_cannot_use(trained: dict[str, Any]) -> None:
    t = trained
    b = bundle.loads((ROOT / "tests" / "data" / "bundle_rv_small.json").read_text(), "fixture")
    good = replace(b, phases=(t["det"],), isolation=(t["part"],))
    again = bundle.loads(bundle.dumps(good), "roundtrip")
    assert again.isolation_of(PHASE) == t["part"]
    n = len(t["det"].sensors)
    for k in (0, 1):  # the short one is named, with the detector's count
        d = json.loads(bundle.dumps(good))
        d["isolation"][0]["signatures"][k]["coef"] = d["isolation"][0]["signatures"][k]["coef"][:-1]
        with pytest.raises(BundleError, match=rf"signatures\[{k}\]\.coef: must have {n} rows"):
            bundle.loads(_rehashed(d), "edited")
    d = json.loads(bundle.dumps(good))
    d["isolation"][0]["signatures"][2]["coef"][0][0] = 1e300
    with pytest.raises(BundleError, match=r"signatures\[2\]\.coef: a relative change beyond"):
        bundle.loads(_rehashed(d), "edited")
    d = json.loads(bundle.dumps(good))
    d["isolation"][0]["input_biases"][0]["fault"] = "N1_rpm"  # a sensor, not an input
    with pytest.raises(BundleError, match=r"input_biases\[0\]\.fault: a reference input that is an "
                       r"engine sensor \(Wf_kgps\)"):  # fmt: skip
        bundle.loads(_rehashed(d), "edited")
    egt = json.loads((ROOT / "tests" / "data" / "bundle_small_w10.json").read_text())
    egt["isolation"] = list(json.loads(bundle.dumps(good))["isolation"])
    with pytest.raises(BundleError, match="residual_vector"):
        bundle.loads(_rehashed(egt), "egt bundle")


def test_isolation_options_that_would_be_ignored_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from jetfdi.cli import main

    base = ["train", "--data", str(tmp_path / "none.csv"), "--out", str(tmp_path / "b.json")]
    for extra, msg in (
        (["--isolation", "none", "--isolation-method", "signatures"], "nothing to isolate"),
        (["--isolation-method", "fault_tree", "--signature-terms", "linear"], "signatures only"),
        (["--detection-method", "egt_models", "--signature-terms", "constant"], "signatures only"),
    ):
        assert main([*base, *extra]) == 1
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and msg in err, err


def test_evaluate_says_what_it_does_not_score(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], engine_sim: Any
) -> None:
    """A file with two faults is refused (one sequence, one truth); a fault
    the isolation was not trained on is said, not silently left out."""
    from jetfdi.cli import main

    b = bundle.load(ROOT / "tests" / "data" / "bundle_rv_small.json")
    iso = b.isolation_of("takeoff")
    assert isinstance(iso, PhaseSignatures)
    fewer = replace(
        iso, signatures=iso.signatures[1:], ambiguity=(),
        unknown_share=iso.unknown_share[1:], alternative_share=iso.alternative_share[1:],
    )  # fmt: skip
    src = tmp_path / "fewer.json"
    bundle.save(src, replace(b, isolation=(fewer, b.isolation_of("cruise"))))
    files = []
    for f in ("LC_eff", "HT_eff"):
        r = engine_sim("generate", "--phase", "takeoff", "--n", "40", "--seed", "4", "--noise",
                       "none", "--fault", f, "--severity", "5", "--onset", "10")  # fmt: skip
        assert r.returncode == 0, r.stderr
        files.append(tmp_path / f"{f}.csv")
        files[-1].write_text(r.stdout)
    capsys.readouterr()
    assert main(["evaluate", "--bundle", str(src), "--data", *map(str, files)]) == 0
    out = capsys.readouterr().out
    assert f"1 file(s) of {iso.faults[0]}, which the isolation was not trained on" in out
    # and each file says what it holds and what was made of it (the JSON's per-file keys)
    line = next(x for x in out.splitlines() if x.strip().startswith(str(files[1])))
    # rows named by file line (row 10 is line 12), as errors name them
    at = f"HT_eff from {files[1]}:12, 40 rows (lines 2-41); residual_vector alarm at {files[1]}:"
    assert at in line, line
    assert "isolated HT_eff, severity" in line, line
    both = tmp_path / "both.csv"
    lines = files[0].read_text().splitlines()
    both.write_text("\n".join([*lines, *files[1].read_text().splitlines()[1:]]) + "\n")
    assert main(["evaluate", "--bundle", str(src), "--data", str(both)]) == 1
    err = capsys.readouterr().err.strip()
    assert "rows of 2 faults (HT_eff, LC_eff)" in err and len(err.splitlines()) == 1, err


def test_a_fault_whose_rows_are_healthy_ones_is_left_out(trained: dict[str, Any]) -> None:
    """Rows labelled HC_eff that are copies of healthy rows (with their noise)
    show no fault: left out with a note, not isolated "from 0 %"."""
    t = trained
    sets: TrainingSets = t["sets"]
    eng = t["engine"]
    n = len(sets.severity_pct["HC_eff"])
    for noise in (False, True):  # the detector's noise (chi-square), and more (R^2)
        healthy = columns_of(eng.generate(PHASE, n, seed=12, noise=noise))
        faulty = {**sets.faulty, "HC_eff": healthy}
        part, notes = train_phase(t["det"], replace(sets, faulty=faulty), IsolationConfig())
        assert "HC_eff" not in part.faults and len(part.faults) == 7
        assert any("HC_eff's rows do not differ from healthy ones" in m for m in notes), notes


def _labelled_rows(eng: Engine) -> tuple[dict[str, np.ndarray], list[str]]:
    """30 healthy take-off rows, then 30 each of HC_eff and LT_flow at 3 %,
    as a file's columns (with severity_pct) and fault labels."""
    parts = [columns_of(eng.generate(PHASE, 30, seed=20, noise=False))]
    labels = ["none"] * 30
    for k, f in enumerate(("HC_eff", "LT_flow")):
        parts.append(columns_of(eng.generate(PHASE, 30, seed=21 + k, fault=f, severity_pct=3.0,
                                             noise=False)))  # fmt: skip
        labels += [f] * 30
    cols = {c: np.concatenate([p[c] for p in parts]) for c in parts[0]}
    cols["severity_pct"] = np.where(np.asarray(labels) == "none", 0.0, 3.0)
    return cols, labels


def test_the_same_file_twice_trains_isolation_as_once(trained: dict[str, Any]) -> None:
    """Exact repeats of rows count once in the isolation sets, as detection's
    healthy rows do (a node threshold moved 172 -> 47 when they did not)."""
    from jetfdi.isolation_sets import table_sets

    cols, labels = _labelled_rows(trained["engine"])
    once = SnapshotTable(cols, np.full(90, PHASE), np.asarray(labels), ("a",) * 90)
    twice = SnapshotTable(
        {c: np.concatenate([v, v]) for c, v in cols.items()},
        np.full(180, PHASE),
        np.asarray(labels * 2),
        ("a",) * 180,
    )
    a, b = table_sets(once, PHASE), table_sets(twice, PHASE)
    assert a.faults == b.faults
    for f in a.faults:
        assert np.array_equal(a.severity_pct[f], b.severity_pct[f])
    assert len(b.healthy["T_lpt_K"]) == 30


def test_fault_rows_outside_the_healthy_conditions_are_refused_by_name(
    trained: dict[str, Any],
) -> None:
    from jetfdi.isolation_sets import IsolationError, table_sets

    cols, labels = _labelled_rows(trained["engine"])
    cols["H_m"][45] = 24000.0  # one HC_eff row at 24 km
    src = tuple(f"f.csv:{i + 2}" for i in range(90))
    t = SnapshotTable(cols, np.full(90, PHASE), np.asarray(labels), src)
    with pytest.raises(
        IsolationError, match=r"fault HC_eff: 1 row\(s\) with H_m outside .*f.csv:47"
    ):
        table_sets(t, PHASE)


def test_fault_rows_of_one_phase_isolate_that_phase(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], engine_sim: Any
) -> None:
    """Take-off fault labels with healthy cruise rows: take-off is isolated
    from the files, cruise detected only, and said (was refused)."""
    from jetfdi.cli import main

    files = []
    for name, args in (
        ("to", ("--phase", "takeoff", "--n", "200", "--seed", "1")),
        ("cr", ("--phase", "cruise", "--n", "300", "--seed", "2")),
        *(
            (f, ("--phase", "takeoff", "--n", "30", "--seed", "3", "--fault", f, "--severity", "3"))
            for f in ("HC_eff", "LT_flow", "HT_eff")
        ),
    ):
        r = engine_sim("generate", *args, "--noise", "none")
        assert r.returncode == 0, r.stderr
        files.append(tmp_path / f"{name}.csv")
        files[-1].write_text(r.stdout)
    out = tmp_path / "b.json"
    assert main(["train", "--data", *map(str, files), "--out", str(out)]) == 0
    assert "cruise is detected but not isolated" in capsys.readouterr().err
    b = bundle.load(out)
    assert [p.phase for p in b.phases] == ["takeoff", "cruise"]
    assert [i.phase for i in b.isolation] == ["takeoff"]


def test_a_window_opposite_to_a_fault_is_not_that_fault_at_a_negative_severity(
    trained: dict[str, Any],
) -> None:
    """Faults are losses: a window moved against HT_eff's signature is not
    HT_eff at -3 %, and no severity reported is negative."""
    t = trained
    part = t["part"]
    spec = SignaturesSpec(part, np.float64, t["det"])
    i = part.faults.index("HT_eff")
    block = [1.0] + [0.5] * spec.nb
    m = [0.0] * spec.n + block + [0.0] * (spec.block * (spec.n_regimes - 1))
    g = spec._window_signature(spec.Ar[i], m)
    iso = spec.walk([-3.0 * v for v in g] + m[spec.n :])
    assert iso.fault != "HT_eff" and iso.severity_pct is not None and iso.severity_pct >= 0


def test_rows_at_one_operating_point_fall_in_one_fold() -> None:
    """Cross-validation is over operating points: every row at a point,
    whatever its fault, is held out together, so no signature that judges a
    held-out row saw that point; the same seed deals the same folds."""
    from jetfdi.methods.signatures.train import FOLDS, _folds

    rng = np.random.default_rng(0)
    pts = rng.uniform(size=(20, 4))
    per = {  # two faults at the same 20 points, one also at 5 of its own
        "LC_eff": (np.zeros((20, 3)), np.zeros(20, np.intp), pts, np.ones(20), pts),
        "HT_eff": (np.zeros((25, 3)), np.zeros(25, np.intp), np.zeros((25, 4)), np.ones(25),
                   np.vstack([pts, rng.uniform(size=(5, 4))])),
    }  # fmt: skip
    a = _folds(per, 7, PHASE)
    assert np.array_equal(a["LC_eff"], a["HT_eff"][:20])
    assert set(np.concatenate(list(a.values()))) == set(range(FOLDS))
    assert all(np.array_equal(a[f], b) for f, b in _folds(per, 7, PHASE).items())
    assert not all(np.array_equal(a[f], b) for f, b in _folds(per, 8, PHASE).items())


def test_unknown_is_calibrated_on_short_files_at_unseen_points(trained: dict[str, Any]) -> None:
    """Fewer rows per fault and severity than the isolation window (13 for
    15, as files of a few flights give) still calibrate "unknown": every
    fault's held-out windows are judged and named, so its shares are the
    held-out windows' and not only the floors; a fault at a point no
    training row had is named."""
    t = trained
    sets = simulated_responses(PHASE, n=13, seed=23, severities=(1.0, 2.0, 3.0))
    part, _ = train_phase(t["det"], sets, IsolationConfig())
    assert part.window > 13
    for s in part.signatures:
        assert s.figures["held_out_windows"] == 3, s.fault
        assert s.figures["held_out_windows_right"] >= 2, s.fault
    named = 0
    for j, f in enumerate(FAULTS[1:]):
        got = _decide(t, _fault_cols(t, f, 2.0, 777 + j), part)
        named += got.fault == f or f in got.fault.split("|")
    assert named >= 7
