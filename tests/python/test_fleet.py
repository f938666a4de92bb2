"""The fleet's judge (``jetfdi.fleet_evaluation``, issue 29) decides as the
specification does, snapshot by snapshot: a tracked bundle's
``PhaseDetector.step`` (with ``relearn`` at a wash) and the batched judge
over several engines give the same alarms, statistics and isolations; and a
tracked detector follows a slow deterioration the untracked one alarms on."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from jetfdi import bundle
from jetfdi.detector import PhaseDetector
from jetfdi.engine import Engine
from jetfdi.fleet_evaluation import judge, kappa, metrics
from jetfdi.snapshots import SENSOR_COLUMNS

ROOT = Path(__file__).resolve().parents[2]
RV = ROOT / "tests" / "data" / "bundle_rv_scan.json"  # residual_vector scan + signatures
PHASE = "takeoff"
FLIGHTS = 90
AGEING = 1.0  # % of HT_eff lost over the FLIGHTS: the untracked detector alarms on it


@pytest.fixture(scope="module")
def noisy() -> bundle.Bundle:
    """The fixture's references retuned for the default sensor noise, take-off
    only, tracked (learn 15, gain 0.05), thresholds with the tracker."""
    from jetfdi.retune import retune
    from jetfdi.train_config import RetuneConfig

    b = bundle.load(RV)
    b = replace(b, phases=[p for p in b.phases if p.phase == PHASE],
                isolation=[i for i in b.isolation if i.phase == PHASE])  # fmt: skip
    cfg = RetuneConfig(keep_constants=True, calibration="simulator", sensor_noise="default",
                       flights=3000, tracker=(15, 0.05))  # fmt: skip
    return retune(b, None, cfg).bundle


def _untracked(b: bundle.Bundle) -> bundle.Bundle:
    return replace(b, phases=[replace(p, tracker=None) for p in b.phases])


def _fleet(
    faults: list[tuple[str, float, int]], wash_at: dict[int, int], ageing: float = 0.3
) -> dict[str, Any]:
    """Engines each flying FLIGHTS take-offs (the default noise: the simulator's
    own draws), a slow HT_eff deterioration, the engine's fault from its
    onset (a component label, or a sensor column biased by the share)."""
    eng = Engine("reference")
    cols: dict[str, list[Any]] = {}
    for e, (fault, size, onset) in enumerate(faults):
        g = eng.generate(PHASE, FLIGHTS, seed=40 + e, noise=True)
        rel = g.measured / g.clean - 1.0
        cond = np.column_stack([g.conditions, g.clean[:, 0]])
        for f in range(FLIGHTS):
            h = {"HT_eff": ageing * f / FLIGHTS}
            if fault in bundle.FAULT_NAMES and f >= onset:
                h[fault] = h.get(fault, 0.0) + size
            Y, st = eng.solve_many(cond[f : f + 1], h)
            assert st[0] == 0
            y = Y[0] * (1.0 + rel[f])
            row = {c: y[i] for i, c in enumerate(SENSOR_COLUMNS)}
            if fault in SENSOR_COLUMNS and f >= onset:
                row[fault] *= 1.0 + size
            row.update(H_m=g.conditions[f, 0], Mach=g.conditions[f, 1], Tamb_K=g.conditions[f, 2])
            now = f >= onset and fault != "none"
            row.update(engine=e, flight=f, phase=PHASE, wash=int(wash_at.get(e) == f),
                       fault=fault if now else "none", onset_flight=onset,
                       fault_kind="none" if fault == "none" else
                       ("bias" if fault in SENSOR_COLUMNS else "component"),
                       severity_pct=size if now and fault in bundle.FAULT_NAMES else 0.0,
                       sensor_sigmas=3.0 if now and fault in SENSOR_COLUMNS else 0.0)  # fmt: skip
            for c, v in row.items():
                cols.setdefault(c, []).append(v)
    return {c: np.asarray(v) for c, v in cols.items()}


CASES = [("none", 0.0, -1), ("HT_eff", 3.0, 50), ("HC_flow", 3.0, 40), ("T_lpt_K", 0.03, 45)]


@pytest.fixture(scope="module")
def fleet() -> dict[str, Any]:
    return _fleet(CASES, {0: 60})


def test_the_fleet_judge_decides_as_the_specification_steps(
    fleet: dict[str, Any], noisy: bundle.Bundle
) -> None:
    v = _judged_as_steps(noisy, fleet, len(CASES))
    assert list(v.named[:, -1]) == ["", "HT_eff", "HC_flow", "T_lpt_K"]
    assert v.alarm[0].sum() == 0  # the wash re-learnt, the deterioration followed


def test_the_fleet_judge_rests_the_matched_test_as_the_specification(
    noisy: bundle.Bundle,
) -> None:
    """A small fault the matched test finds (the scan silent on some of the
    snapshots its isolation window collects): there it rests, in both."""
    small = _fleet([("HC_eff", 0.8, 40), ("HC_eff", 1.0, 40)], {})
    v = _judged_as_steps(noisy, small, 2)
    ph = noisy.phase(PHASE)
    assert v.matched is not None and ph is not None
    t = np.arange(FLIGHTS)[None, :]
    rested = v.judged & (t > 45) & np.isnan(v.matched) & (v.statistic <= ph.threshold)
    assert rested.any()  # busy: collecting whatever it decides, the scan silent


def _judged_as_steps(b: bundle.Bundle, fleet: dict[str, Any], n: int) -> Any:
    """The batched judge over ``n`` engines, asserted row by row against
    ``PhaseDetector.step``; its verdicts."""
    v = judge(b, fleet, range(n), FLIGHTS)[PHASE]
    ph = b.phase(PHASE)
    assert ph is not None
    d = PhaseDetector(ph, b.isolation_of(PHASE))
    for e in range(n):
        st = d.new_state()
        m = np.flatnonzero(fleet["engine"] == e)
        named = ""
        for t, q in enumerate(m):
            if fleet["wash"][q]:
                d.relearn(st)
                named = ""
            x = {c: float(a[q]) for c, a in fleet.items() if np.asarray(a).dtype.kind == "f"}
            r = d.step(st, x)
            assert r.alarm == v.alarm[e, t], (e, t)
            if r.statistic and r.statistic[0] is not None:
                assert v.statistic[e, t] == pytest.approx(r.statistic[0], rel=1e-9)
            else:
                assert not v.judged[e, t], (e, t)
            # the matched test: judged where the specification judges it (not while
            # the scan alarms or the phase is busy collecting), the same statistic
            assert v.matched is not None
            if r.matched is None:
                assert np.isnan(v.matched[e, t]), (e, t)
            else:
                assert v.matched[e, t] == pytest.approx(r.matched, rel=1e-9, abs=1e-12), (e, t)
            if r.isolation is not None and r.isolation.settled:
                named = r.isolation.fault
            assert v.named[e, t] == named, (e, t)
    return v


def test_the_untracked_detector_alarms_on_the_deterioration_the_tracked_follows(
    noisy: bundle.Bundle,
) -> None:
    fleet = _fleet([("none", 0.0, -1)], {}, ageing=AGEING)
    fleet["extra"] = fleet["H_m"]  # an extra column is ignored
    b = _untracked(noisy)
    ph = b.phase(PHASE)
    assert ph is not None
    cols = {c: a for c, a in fleet.items() if np.asarray(a).dtype.kind == "f"}
    assert PhaseDetector(ph, b.isolation_of(PHASE)).run(cols).alarm.any()
    assert not judge(noisy, fleet, [0], FLIGHTS)[PHASE].alarm.any()


def test_fleet_metrics_count_what_the_monitor_said(
    fleet: dict[str, Any], noisy: bundle.Bundle
) -> None:
    b = noisy
    v = judge(b, fleet, range(len(CASES)), FLIGHTS)
    m = metrics(b, fleet, v, FLIGHTS)[PHASE]
    assert m["false_positives"] == 0 and m["false_positive_rate"] == 0.0
    assert m["component_2_5pct_engines"] == 2
    assert m["true_positive_rate_within_5"] == 1.0
    assert m["correct_classification_rate"] == 1.0
    assert m["sensor_named_right"] == 1.0
    assert m["kappa"] == pytest.approx(1.0)
    cm = np.array(m["confusion"])
    assert cm.sum() == len(CASES) and np.trace(cm) == len(CASES)


def test_kappa() -> None:
    assert kappa(np.array([[5, 0], [0, 5]])) == pytest.approx(1.0)
    assert kappa(np.array([[5, 5], [5, 5]])) == pytest.approx(0.0)
    assert kappa(np.array([[20, 5], [10, 15]])) == pytest.approx(0.4)


def test_evaluate_fleet_on_engine_sims_rows(
    noisy: bundle.Bundle, engine_sim: Any, tmp_path: Path
) -> None:
    """engine_sim fleet's CSV through jetfdi evaluate --fleet (in process),
    as a Parquet partition too: the same figures; bad input one line."""
    import json
    import subprocess

    import pyarrow as pa
    import pyarrow.parquet as pq
    from jetfdi.fleet_scale import read_fleet_file

    r = engine_sim("fleet", "--engines", "6", "--flights", "130", "--seed", "3",
                   "--first-onset", "40", "--fault-share", "0.7")  # fmt: skip
    assert r.returncode == 0, r.stderr
    csv = tmp_path / "part0.csv"
    csv.write_text(r.stdout)
    bfile = tmp_path / "tracked.json"
    bundle.save(bfile, noisy)
    jet = str(ROOT / ".venv" / "bin" / "jetfdi")
    base = [jet, "evaluate", "--bundle", str(bfile), "--scheduler", "serial", "--json"]
    got = subprocess.run([*base, "--fleet", str(csv)], capture_output=True, text=True)
    assert got.returncode == 0, got.stderr
    fleet = json.loads(got.stdout)["fleet"][PHASE]
    assert fleet["engines"] == 6 and fleet["judged_fault_free_flights"] > 0
    assert 0.0 <= fleet["false_positive_rate"] <= 1.0
    rows = read_fleet_file(csv)
    pq.write_table(pa.table(dict(rows)), tmp_path / "part0.parquet")
    got2 = subprocess.run([*base, "--fleet", str(tmp_path / "part0.parquet")],
                          capture_output=True, text=True)  # fmt: skip
    assert json.loads(got2.stdout)["fleet"] == json.loads(got.stdout)["fleet"]
    # bad input: a snapshot file that is not a fleet's, an untracked bundle
    plain = tmp_path / "plain.csv"
    plain.write_text(engine_sim("generate", "--phase", PHASE, "--n", "5", "--seed", "1").stdout)
    bad = subprocess.run([*base, "--fleet", str(plain)], capture_output=True, text=True)
    assert bad.returncode != 0 and "not a fleet file" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1, bad.stderr
    untracked = tmp_path / "untracked.json"
    bundle.save(untracked, _untracked(noisy))
    bad = subprocess.run([jet, "evaluate", "--bundle", str(untracked), "--scheduler", "serial",
                          "--fleet", str(csv)], capture_output=True, text=True)  # fmt: skip
    assert bad.returncode != 0 and "--tracker" in bad.stderr, bad.stderr
    # a sensor declared failed: its column wiped, the same engines judged by the rest
    wiped = tmp_path / "wiped.csv"
    head, *lines = r.stdout.splitlines()
    at = head.split(",").index("P_hpc_Pa")
    wiped.write_text(
        "\n".join(
            [
                head,
                *(
                    ",".join("nan" if j == at else v for j, v in enumerate(ln.split(",")))
                    for ln in lines
                ),
            ]
        )
        + "\n"
    )
    out = subprocess.run([*base, "--fleet", str(wiped), "--sensor-out", "P_hpc_Pa"],
                         capture_output=True, text=True)  # fmt: skip
    assert out.returncode == 0, out.stderr
    rep = json.loads(out.stdout)
    assert rep["sensor_out"] == "P_hpc_Pa" and rep["fleet"][PHASE]["engines"] == 6
    assert rep["fleet"][PHASE]["judged_fault_free_flights"] > 0
    for arg, said in (("Mach", "not a sensor this phase watches"), ("X", "not a sensor")):
        bad = subprocess.run([*base, "--fleet", str(csv), "--sensor-out", arg],
                             capture_output=True, text=True)  # fmt: skip
        assert bad.returncode != 0 and said in bad.stderr, bad.stderr
        assert len(bad.stderr.strip().splitlines()) == 1, bad.stderr


@pytest.mark.parametrize("bad", ["50", "0:0.5", "10:1.5", "x:0.1", "20:-1"])
def test_tracker_option_is_checked(bad: str) -> None:
    from jetfdi.cli.options import tracker_of

    with pytest.raises(ValueError, match="--tracker"):
        tracker_of(bad)
    assert tracker_of("50:0.02") == (50, 0.02)
    assert tracker_of(None) is None


FAILED = "P_hpc_Pa"  # the sensor declared failed below


def test_a_failed_sensor_is_not_read_and_the_rest_still_detect_and_isolate(
    noisy: bundle.Bundle,
) -> None:
    """With one sensor declared failed from the first flight (fdi_sensor_out)
    its column may read anything, NaN or 20 % off: it is neither validated nor
    judged; the batched judge decides as ``step`` with ``sensor_out``; a
    healthy engine stays silent and a 3 % fault is still found and named."""
    cases = [("none", 0.0, -1), ("HT_eff", 3.0, 50), ("HC_flow", 3.0, 40)]
    rows = _fleet(cases, {})
    rows[FAILED] = np.where(rows["flight"] % 2 == 0, np.nan, rows[FAILED] * 1.2)
    b = noisy
    ph = b.phase(PHASE)
    assert ph is not None
    full = PhaseDetector(ph, b.isolation_of(PHASE))
    v = judge(b, rows, range(len(cases)), FLIGHTS, failed=FAILED)[PHASE]
    for e in range(len(cases)):
        d = full.sensor_out(FAILED)
        st = d.new_state()
        for t, q in enumerate(np.flatnonzero(rows["engine"] == e)):
            r = d.step(st, {c: float(a[q]) for c, a in rows.items() if a.dtype.kind == "f"})
            assert r.alarm == v.alarm[e, t], (e, t)
            if r.statistic and r.statistic[0] is not None:
                assert v.statistic[e, t] == pytest.approx(r.statistic[0], rel=1e-9)
    assert not v.alarm[0].any()
    assert list(v.named[1:, -1]) == ["HT_eff", "HC_flow"]
    assert v.judged[0, 20:].all()
    # the same engines with every sensor: the rows of a NaN reading are refused
    w = judge(b, rows, range(len(cases)), FLIGHTS)[PHASE]
    assert not w.judged[0, ::2].any()


def test_a_sensor_is_declared_failed_only_where_the_bundle_can(noisy: bundle.Bundle) -> None:
    ph, un = noisy.phase(PHASE), _untracked(noisy).phase(PHASE)
    assert ph is not None and un is not None
    with pytest.raises(ValueError, match="not a sensor this phase watches"):
        PhaseDetector(ph, noisy.isolation_of(PHASE)).sensor_out("Mach")
    with pytest.raises(ValueError, match="no sensor can be declared failed"):
        PhaseDetector(un, noisy.isolation_of(PHASE)).sensor_out(FAILED)
    d = PhaseDetector(ph, noisy.isolation_of(PHASE))
    assert FAILED in d.columns and FAILED not in d.sensor_out(FAILED).columns
    lower = ph.tracker.out_thresholds  # type: ignore[attr-defined]
    assert len(lower) == len(ph.sensors) and max(lower) < ph.threshold  # a degree less


def test_the_least_fault_found_with_a_sensor_failed_is_near_the_oracles(
    noisy: bundle.Bundle,
) -> None:
    """``jetfdi.detectability``: through the judge, with a sensor declared
    failed, the least HT_eff fault found in 95 % of the engines within 5
    flights is no better than the oracle's (told the fault's direction and
    onset, the same sensors and false positive rate) and within 1.5x of it;
    with every sensor it is no worse than with one failed."""
    from jetfdi.detectability import study, text

    r = study(noisy, PHASE, "reference", engines=60, failed=[None, FAILED], faults=["HT_eff"])
    full, out = r["cases"]["none"]["HT_eff"], r["cases"][FAILED]["HT_eff"]
    assert out["oracle_pct"] is not None and out["ours_pct"] is not None
    assert 1.0 <= out["ratio"] <= 1.5, text(r)
    assert full["ours_pct"] <= out["ours_pct"] * 1.05 and full["oracle_pct"] <= out["oracle_pct"]
    assert "worst ratio" in text(r)


def test_the_baselines_isolate_the_same_detected_fleet_faults(noisy: bundle.Bundle) -> None:
    """``jetfdi.fleet_baselines``: the monitor and each baseline over the same
    detected component faults of a small fleet; every rate a share, the
    monitor's no worse than the random forest's."""
    from jetfdi.fleet_baselines import OUR, compare, text

    rows = Engine("reference").fleet(0, 24, 110, 5, True, fault_share=1.0,
                                     sensor_fault_share=0.0, first_onset=50,
                                     severity_min_pct=3.0, severity_max_pct=5.0)  # fmt: skip
    r = compare(noisy, rows, 110)[PHASE]
    if "error" in r:  # the fixture's isolation was trained on the simulator: it must fit
        pytest.fail(r["error"])
    rates = r["correct_classification_rate"]
    assert r["cases"] >= 10 and set(rates) == {OUR, "mlp", "random_forest", "signature_wls"}
    assert all(0.0 <= v <= 1.0 for v in rates.values())
    assert rates[OUR] >= rates["random_forest"]
    assert "detected component faults" in text({PHASE: r})


def test_a_noise_free_fleet_monitor_is_said_to_alarm_on_the_fleet() -> None:
    """retune --tracker --sensor-noise none: the note that a fleet's monitor
    calibrated noise-free alarms on almost every flight (measured: 99.7-100 %
    of 200 engines' fault-free flights) and what to do instead."""
    from jetfdi.retune import retune
    from jetfdi.train_config import RetuneConfig

    b = bundle.load(RV)
    b = replace(b, phases=[p for p in b.phases if p.phase == PHASE],
                isolation=[i for i in b.isolation if i.phase == PHASE])  # fmt: skip
    cfg = RetuneConfig(keep_constants=True, calibration="simulator", sensor_noise="none",
                       flights=2000, tracker=(15, 0.05))  # fmt: skip
    notes = retune(b, None, cfg).notes
    assert any("calibrated noise-free" in n and "--sensor-noise default" in n for n in notes)


def test_a_written_fleet_is_judged_as_the_simulated_one(
    noisy: bundle.Bundle, tmp_path: Path
) -> None:
    """``jetfdi fleet`` (``write_fleet``): partitioned Parquet and CSV files of
    whole engines, each the rows --fleet-simulate flies; judged from the
    files, the same figures; an output directory that is not new or empty
    is refused before anything is written."""
    from jetfdi.fleet_scale import evaluate_fleet, simulated_sources, write_fleet

    def rounded(x: Any) -> Any:  # other partitions batch the estimate's sums otherwise
        if isinstance(x, dict):
            return {k: rounded(v) for k, v in x.items()}
        if isinstance(x, list):
            return [rounded(v) for v in x]
        return float(f"{x:.9g}") if isinstance(x, float) else x

    want = rounded(evaluate_fleet(noisy, simulated_sources("reference", 5, 110, 7), "serial"))
    for fmt in ("parquet", "csv"):
        d = tmp_path / fmt
        paths = write_fleet(d, "reference", 5, 110, 7, per_partition=2, fmt=fmt)
        assert [p.name for p in paths] == [f"part-0000{i}.{fmt}" for i in range(3)]
        assert rounded(evaluate_fleet(noisy, [str(p) for p in paths], "serial")) == want
    with pytest.raises(ValueError, match="new or an empty directory"):
        write_fleet(tmp_path / "csv", "reference", 5, 110, 7)


def test_either_phase_counts_a_flight_once_and_its_first_alarm() -> None:
    """ProDiMES's engine-flight: a flight alarms when either phase's snapshot
    does (counted once when both do), is judged when either is; the latency
    is the first flight from the onset that either phase alarms."""
    from jetfdi.fleet_evaluation import EITHER, PhaseVerdicts, _either_records, detection_figures

    E, T = 2, 12

    def verdicts(alarm_at: list[tuple[int, int]]) -> PhaseVerdicts:
        a = np.zeros((E, T), dtype=bool)
        for e, t in alarm_at:
            a[e, t] = True
        z = np.zeros((E, T))
        return PhaseVerdicts(np.arange(E), a, np.ones((E, T), dtype=bool), z,
                             np.full((E, T), "", dtype=str), np.zeros((E, T, 1)),
                             np.zeros((E, 1)), np.zeros((E, T, 1)), z)  # fmt: skip

    tr = {"onset": np.array([-1, 6]), "label": np.array(["none", "HT_eff"]),
          "kind": np.array(["none", "component"]), "size": np.array([0.0, 3.0])}  # fmt: skip
    takeoff = verdicts([(0, 2), (0, 3), (1, 1), (1, 8)])
    cruise = verdicts([(0, 2), (1, 7)])
    recs = _either_records([(None, takeoff, tr), (None, cruise, tr)])  # type: ignore[list-item]
    assert [r["false_positives"] for r in recs] == [2, 1]  # flight 2 once; engine 1: flight 1
    assert [r["clean_flights"] for r in recs] == [T, 6]
    assert recs[1]["latency"] == 1  # cruise at 7, take-off at 8
    s = detection_figures(recs)
    assert s["false_positive_rate"] == pytest.approx(3 / (T + 6))
    assert s["true_positive_rate_within_5"] == 1.0 and s["true_positive_by_fault"]["HT_eff"] == 1.0
    assert EITHER not in ("takeoff", "cruise")
    other = verdicts([])
    other.engines = np.array([0, 5])
    with pytest.raises(ValueError, match="different engines"):
        _either_records([(None, takeoff, tr), (None, other, tr)])  # type: ignore[list-item]


def test_retune_fleet_places_thresholds_on_the_fleets_healthy_sequences(
    noisy: bundle.Bundle, engine_sim: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """retune --fleet: a tracked bundle's threshold and out thresholds from
    the fleet's own healthy sequences (judged with no threshold), the budget's
    order statistic of their maxima; the same whether the engines come in one
    partition or two; the flights after a fault's onset left out; refusals in
    one line."""
    from jetfdi.cli import main

    src = tmp_path / "tracked.json"
    bundle.save(src, noisy)
    whole = engine_sim("fleet", "--engines", "12", "--flights", "215", "--seed", "4",
                       "--fault-share", "0.5", "--first-onset", "100")  # fmt: skip
    assert whole.returncode == 0, whole.stderr
    (tmp_path / "all.csv").write_text(whole.stdout)
    lines = whole.stdout.splitlines()
    head, body = lines[0], lines[1:]
    eng = head.split(",").index("engine")
    (tmp_path / "parts").mkdir()
    for k, keep in enumerate((range(0, 6), range(6, 12))):
        rows = [r for r in body if int(r.split(",")[eng]) in keep]
        (tmp_path / "parts" / f"p{k}.csv").write_text("\n".join([head, *rows]) + "\n")
    args = ["retune", "--bundle", str(src), "--keep-constants", "--false-alarm-rate", "0.3",
            "--sequence-flights", "20", "--scheduler", "serial"]  # fmt: skip
    assert (
        main([*args, "--fleet", str(tmp_path / "all.csv"), "--out", str(tmp_path / "a.json")]) == 0
    )
    assert main([*args, "--fleet", str(tmp_path / "parts"), "--out", str(tmp_path / "b.json")]) == 0
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    new = bundle.load(tmp_path / "a.json")
    old_ph, new_ph = noisy.phase(PHASE), new.phase(PHASE)
    assert new.calibration.source == "fleet" and new.training.retuned[-1].calibration == "fleet"
    assert new_ph.threshold != old_ph.threshold and new_ph.threshold_fit.method.startswith("seq")
    assert len(new_ph.tracker.out_thresholds) == len(new_ph.sensors)
    assert new_ph.tracker.out_thresholds != old_ph.tracker.out_thresholds
    # in sample: the healthy 20-flight sequences that alarm, about the budget (the check half)
    from jetfdi.fleet_calibration import sequence_maxima
    from jetfdi.fleet_evaluation import engine_truth
    from jetfdi.fleet_scale import read_fleet_file

    rows = read_fleet_file(tmp_path / "all.csv")
    v = judge(new, rows, list(range(12)), 215)[PHASE]
    onset = engine_truth(rows, PHASE, list(range(12)), 215)["onset"]
    healthy = v.judged & ((onset[:, None] < 0) | (np.arange(215)[None, :] < onset[:, None]))
    assert healthy.sum() == new_ph.threshold_fit.samples
    m = np.asarray(sequence_maxima(v.statistic, healthy, 20))
    # the budget shared with the matched test: the scan's quarter of 0.3, the matched test's
    # three quarters, each placed on the same sequences (the check half about its share)
    mt = new_ph.tracker.matched
    assert mt is not None and mt.threshold != old_ph.tracker.matched.threshold
    assert float(np.mean(m > new_ph.threshold)) < 0.2
    mm = np.asarray(sequence_maxima(v.matched, healthy, 20))
    assert 0.05 < float(np.mean(mm > mt.threshold)) < 0.45
    # refusals: an untracked bundle, too few sequences, options that do not apply
    plain = tmp_path / "plain.json"
    bundle.save(plain, _untracked(noisy))
    capsys.readouterr()
    assert main(["retune", "--bundle", str(plain), "--keep-constants", "--fleet",
                 str(tmp_path / "all.csv"), "--out", str(tmp_path / "c.json")]) == 1  # fmt: skip
    assert "retune --tracker first" in capsys.readouterr().err
    few = ["retune", "--bundle", str(src), "--keep-constants", "--scheduler", "serial"]
    assert (
        main([*few, "--fleet", str(tmp_path / "all.csv"), "--out", str(tmp_path / "c.json")]) == 1
    )
    err = capsys.readouterr().err
    last = err.strip().splitlines()[-1]
    assert "more engines or flights" in last and last.startswith("jetfdi retune: error:")
    assert main([*args, "--fleet", str(tmp_path / "all.csv"), "--data", str(tmp_path / "all.csv"),
                 "--out", str(tmp_path / "c.json")]) == 1  # fmt: skip
    assert "not with --fleet" in capsys.readouterr().err
    assert not (tmp_path / "c.json").exists()


def test_the_joint_oracle_adds_both_phases_squared_shifts() -> None:
    """Both snapshots of a flight told the direction: 1 / s^2 adds."""
    import math

    from jetfdi.fleet_evaluation import joint_oracle

    j = joint_oracle([{"LC_eff": 3.0, "HT_eff": math.inf}, {"LC_eff": 4.0, "HT_eff": 0.5}])
    assert j["LC_eff"] == pytest.approx(2.4) and j["HT_eff"] == pytest.approx(0.5)
    assert joint_oracle([{"LC_eff": math.inf}])["LC_eff"] == math.inf
