"""jetfdi train / retune / evaluate end to end with tiny GP budgets."""

from __future__ import annotations

import json
import subprocess
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from jetfdi import bundle
from jetfdi.cli import main
from jetfdi.model import ExplicitModel
from jetfdi.snapshots import read_csv

Run = Callable[..., subprocess.CompletedProcess[str]]
TINY = [
    "--set",
    "generations=2",
    "--set",
    "population=8",
    "--set",
    "newborns=8",
    "--set",
    "finetune_starts=2",
    "--set",
    "finetune_iterations=200",
    "--restarts",
    "1",
    "--scheduler",
    "serial",
]


@pytest.fixture(scope="module")
def data(tmp_path_factory: pytest.TempPathFactory, engine_sim: Run) -> Path:
    d = tmp_path_factory.mktemp("data")
    out = engine_sim(
        "generate", "--phase", "takeoff", "--n", "170", "--seed", "3", "--noise", "none"
    )
    assert out.returncode == 0
    (d / "to.csv").write_text(out.stdout)
    faulty = engine_sim(
        "generate",
        "--phase",
        "takeoff",
        "--n",
        "60",
        "--seed",
        "4",
        "--noise",
        "none",
        "--fault",
        "HT_eff",
        "--severity",
        "3",
        "--onset",
        "30",
    )
    (d / "faulty.csv").write_text(faulty.stdout)
    return d


@pytest.fixture(scope="module")
def tiny_bundle(data: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One bundle trained on to.csv with the tiny budget, shared by the tests
    that only read it."""
    b = tmp_path_factory.mktemp("bundle") / "b.json"
    assert main(["train", "--data", str(data / "to.csv"), "--out", str(b), *TINY]) == 0
    return b


def test_train_writes_a_valid_deterministic_bundle(
    data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["train", "--data", str(data / "to.csv"), "--out", str(a), *TINY]) == 0
    # 113 calibration rows: a maximum over them is a threshold that healthy
    # 100-flight sequences beat about 100/213 of the time, and the user is told
    err = capsys.readouterr().err
    assert "warning: 2 of 2 thresholds come from 113-113 calibration rows" in err
    assert "expect 47%-47%" in err
    assert main(["train", "--data", str(data / "to.csv"), "--out", str(b), *TINY]) == 0
    assert a.read_bytes() == b.read_bytes()  # same data + seed: same bytes
    doc = bundle.load(a)
    assert doc["schema"] == 1
    ids = [m["id"] for m in doc["detection"]["models"]]
    assert ids == ["takeoff.external.all", "takeoff.internal.all"]
    for m in doc["detection"]["models"]:
        assert m["threshold_K"] > 0
        assert m["calibration"]["rows"] == 113  # 170 - 20 train - 37 selection
        assert len(m["calibration"]["thesis_protocol"]["sets"]) == 1  # one full set of 100
        fa = m["calibration"]["false_alarm_estimate"]
        assert fa["per_flight"] == pytest.approx(1 / 114)
        assert fa["per_100_flights"] == pytest.approx(100 / 213)
    assert doc["training"]["settings"]["generations"] == 2
    assert "timestamp" not in a.read_text()


def test_train_rejects_bad_input_without_writing(
    data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.csv"
    lines = (data / "to.csv").read_text().splitlines()
    lines[5] = lines[5].replace("takeoff", "taxi", 1)
    bad.write_text("\n".join(lines) + "\n")
    out = tmp_path / "never.json"
    assert main(["train", "--data", str(bad), "--out", str(out), *TINY]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:6:phase" in err
    assert not out.exists()
    assert (
        main(
            [
                "train",
                "--data",
                str(data / "to.csv"),
                "--out",
                str(out),
                *TINY,
                "--set",
                "p_mutation=2",
            ]
        )
        == 1
    )
    assert "p_mutation" in capsys.readouterr().err
    assert not out.exists()
    # too little data for training + calibration: named phase and counts
    small = tmp_path / "small.csv"
    clean = (data / "to.csv").read_text().splitlines()
    small.write_text("\n".join(clean[:25]) + "\n")
    assert main(["train", "--data", str(small), "--out", str(out), *TINY]) == 1
    assert "takeoff regime all: 24 healthy snapshots" in capsys.readouterr().err
    assert not out.exists()


def test_retune_keeps_structures_and_reports_moves(
    data: Path, tiny_bundle: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    b = tiny_bundle  # read only: every command below writes elsewhere
    before = bundle.load(b)
    capsys.readouterr()
    out = tmp_path / "retuned.json"
    assert (
        main(
            [
                "retune",
                "--bundle",
                str(b),
                "--data",
                str(data / "to.csv"),
                "--out",
                str(out),
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "largest relative constant change" in text
    after = bundle.load(out)
    for m0, m1 in zip(before["detection"]["models"], after["detection"]["models"], strict=True):
        assert m0["model"]["prefix"] == m1["model"]["prefix"]  # structure kept
        assert m1["retuned"][0]["constants"].keys() == m0["model"]["constants"].keys()


def test_retune_keep_constants_recalibrates_on_more_rows(
    tiny_bundle: Path, engine_sim: Run, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    b = tiny_bundle  # read only: every command below writes elsewhere
    before = bundle.load(b)
    more = engine_sim(
        "generate", "--phase", "takeoff", "--n", "2500", "--seed", "8", "--noise", "none"
    )
    (tmp_path / "more.csv").write_text(more.stdout)
    capsys.readouterr()
    out = tmp_path / "recal.json"
    args = ["retune", "--bundle", str(b), "--data", str(tmp_path / "more.csv"), "--out", str(out)]
    assert main([*args, "--keep-constants"]) == 0
    err = capsys.readouterr().err
    assert "warning" not in err  # 2,500 rows: about 4 % per 100 flights
    after = bundle.load(out)
    table = read_csv([tmp_path / "more.csv"])
    for m0, m1 in zip(before["detection"]["models"], after["detection"]["models"], strict=True):
        assert m1["model"] == m0["model"]  # structure and constants kept
        assert m1["calibration"]["rows"] == 2500
        assert m1["calibration"]["false_alarm_estimate"]["per_100_flights"] < 0.05
        assert m1["retuned"][0]["kept_constants"] is True
        # the threshold is the unchanged model's largest error on all the new rows
        model = ExplicitModel.from_dict(m1["model"])
        err = table.columns["T_lpt_K"] - model.predict(table.matrix(model.inputs))
        assert m1["threshold_K"] == pytest.approx(float(np.max(np.abs(err))), rel=1e-12)


def test_evaluate_files(data: Path, tiny_bundle: Path, capsys: pytest.CaptureFixture[str]) -> None:
    b = tiny_bundle  # read only: every command below writes elsewhere
    capsys.readouterr()
    assert (
        main(
            [
                "evaluate",
                "--bundle",
                str(b),
                "--data",
                str(data / "to.csv"),
                str(data / "faulty.csv"),
                "--json",
            ]
        )
        == 0
    )
    rep = json.loads(capsys.readouterr().out)
    d = rep["files"]["detectors"]["takeoff.internal"]
    assert d["confusion"]["tp"] + d["confusion"]["fn"] == 1  # the faulty file
    assert d["confusion"]["fp"] + d["confusion"]["tn"] == 1  # the healthy file
    assert d["confusion"]["tp"] == 1  # a 3 % HPT efficiency loss is found
    assert d["files"][1]["onset_row"] == 30
    both = rep["files"]["detectors"]["takeoff.combined"]
    assert both["combines"] == ["external", "internal"]
    assert both["confusion"]["tp"] == 1  # either part's alarm is the combination's


def test_evaluate_simulated_small(tiny_bundle: Path, capsys: pytest.CaptureFixture[str]) -> None:
    b = tiny_bundle  # read only: every command below writes elsewhere
    capsys.readouterr()
    assert (
        main(
            [
                "evaluate",
                "--bundle",
                str(b),
                "--simulate",
                "--phase",
                "takeoff",
                "--fault",
                "HT_eff",
                "--noise",
                "none",
                "--sequences",
                "6",
                "--scheduler",
                "serial",
                "--json",
            ]
        )
        == 0
    )
    rep = json.loads(capsys.readouterr().out)["simulated"]
    cell = rep["phases"]["takeoff"]["noise_none"]
    res = cell["faults"]["HT_eff"]
    for det in ("internal", "external", "oracle"):
        r = res[det]["large"]["0.70"]
        assert r["min_detectable_pct"] is not None
        c = r["confusion"]
        assert c["tp"] + c["fn"] == 6 and c["fp"] + c["tn"] == 6
        assert r["accuracy"] >= 0.70
    # the noise-free oracle sees any fault at all
    assert res["oracle"]["large"]["0.70"]["min_detectable_pct"] == 0.1
    assert len(cell["detectors"]["internal"]["thesis_protocol"]["sets"]) == 15
    # the combination alarms when either variant does, on the same sequences
    fa = {k: d["healthy_false_alarm_rate"] for k, d in cell["detectors"].items()}
    assert max(fa["external"], fa["internal"]) <= fa["combined"]
    assert fa["combined"] <= fa["external"] + fa["internal"]
    assert res["combined"]["large"]["0.70"]["min_detectable_pct"] is not None
    assert cell["detectors"]["combined"]["threshold_scaled"] == pytest.approx(1.0)


def test_parallel_training_equals_serial(data: Path, tmp_path: Path) -> None:
    """A local Dask cluster (two worker processes) gives the same bundle bytes."""
    serial, par = tmp_path / "serial.json", tmp_path / "dask.json"
    base = [a for a in TINY if a not in ("--scheduler", "serial")]
    base[base.index("--restarts") + 1] = "2"
    assert (
        main(
            [
                "train",
                "--data",
                str(data / "to.csv"),
                "--out",
                str(serial),
                *base,
                "--scheduler",
                "serial",
            ]
        )
        == 0
    )
    assert main(["train", "--data", str(data / "to.csv"), "--out", str(par), *base]) == 0
    assert serial.read_bytes() == par.read_bytes()


def test_regimes_get_validation_sets_in_proportion(
    engine_sim: Run, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A phase split into k regimes is calibrated on k x 100 validation sets,
    so each regime's maximum is taken over as many flights as one regime's."""
    out = engine_sim(
        "generate", "--phase", "cruise", "--n", "400", "--seed", "5", "--noise", "none"
    )
    data = tmp_path / "cr.csv"
    data.write_text(out.stdout)
    b = tmp_path / "b.json"
    args = ["train", "--data", str(data), "--out", str(b), "--variant", "internal"]
    assert main([*args, "--regimes", "cruise=H_m:8500", *TINY]) == 0
    capsys.readouterr()
    ev = ["evaluate", "--bundle", str(b), "--simulate", "--fault", "HT_eff", "--noise", "none"]
    assert main([*ev, "--sequences", "4", "--scheduler", "serial", "--json"]) == 0
    cell = json.loads(capsys.readouterr().out)["simulated"]["phases"]["cruise"]["noise_none"]
    assert cell["validation_sets"] == 200
    assert set(cell["detectors"]["internal"]["regime_thresholds_K"]) == {
        "H_m[-inf,8500)",
        "H_m[8500,inf)",
    }
