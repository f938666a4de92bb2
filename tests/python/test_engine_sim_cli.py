"""engine_sim: the CSV contract, determinism, signatures and argument errors."""

from __future__ import annotations

import csv
import io
import subprocess
from collections.abc import Callable

import pytest

Run = Callable[..., subprocess.CompletedProcess[str]]

CONTRACT = [
    "phase",
    "H_m",
    "Mach",
    "Tamb_K",
    "Wf_kgps",
    "N1_rpm",
    "N2_rpm",
    "T_lpc_K",
    "P_lpc_Pa",
    "T_hpc_K",
    "P_hpc_Pa",
    "T_hpt_K",
    "P_hpt_Pa",
    "T_lpt_K",
    "P_lpt_Pa",
    "fault",
    "severity_pct",
]


def rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def test_generate_writes_the_contract_columns(engine_sim: Run) -> None:
    out = engine_sim("generate", "--phase", "takeoff", "--n", "25", "--seed", "3")
    assert out.returncode == 0, out.stderr
    header = out.stdout.splitlines()[0].split(",")
    assert set(CONTRACT) <= set(header)
    data = rows(out.stdout)
    assert len(data) == 25
    for r in data:
        assert r["phase"] == "takeoff"
        assert r["fault"] == "none" and float(r["severity_pct"]) == 0.0
        assert 0.0 <= float(r["H_m"]) <= 1000.0
        assert 0.42 <= float(r["Mach"]) <= 0.56
        assert 296.15 <= float(r["Tamb_K"]) <= 301.15
        assert 1.55 < float(r["Wf_kgps"]) < 2.05  # 1.6-2.0 plus sensor noise
        assert float(r["T_lpt_K"]) < float(r["T_hpt_K"])  # EGT after the LPT


def test_same_seed_same_bytes(engine_sim: Run) -> None:
    args = (
        "generate",
        "--phase",
        "cruise",
        "--fault",
        "HC_eff",
        "--severity",
        "3",
        "--n",
        "60",
    )
    a = engine_sim(*args, "--seed", "11")
    b = engine_sim(*args, "--seed", "11")
    c = engine_sim(*args, "--seed", "12")
    assert a.returncode == 0, a.stderr
    assert a.stdout == b.stdout
    assert a.stdout != c.stdout


def test_noise_none_is_exact_and_default_is_noisy(engine_sim: Run) -> None:
    base = ("generate", "--phase", "takeoff", "--n", "30", "--seed", "5")
    clean = rows(engine_sim(*base, "--noise", "none").stdout)
    noisy = rows(engine_sim(*base).stdout)
    # the same operating points: the conditions come before the noise draws
    for a, b in zip(clean, noisy, strict=True):
        assert a["H_m"] == b["H_m"] and a["Mach"] == b["Mach"]
    dev = [float(b["T_lpt_K"]) / float(a["T_lpt_K"]) - 1 for a, b in zip(clean, noisy, strict=True)]
    assert max(abs(d) for d in dev) > 1e-4
    assert max(abs(d) for d in dev) < 0.05  # 0.75 % sigma: 5 % is beyond 6 sigma


def test_onset_labels_rows(engine_sim: Run) -> None:
    out = engine_sim(
        "generate",
        "--phase",
        "takeoff",
        "--fault",
        "HT_eff",
        "--severity",
        "2",
        "--onset",
        "10",
        "--n",
        "20",
        "--seed",
        "1",
        "--noise",
        "none",
    )
    assert out.returncode == 0, out.stderr
    data = rows(out.stdout)
    assert [r["fault"] for r in data] == ["none"] * 10 + ["HT_eff"] * 10
    assert [float(r["severity_pct"]) for r in data[9:11]] == [0.0, 2.0]


def test_signatures_matrix(engine_sim: Run) -> None:
    out = engine_sim("signatures", "--phase", "takeoff", "--severity", "2", "--n", "20")
    assert out.returncode == 0, out.stderr
    data = rows(out.stdout)
    assert [r["fault"] for r in data] == [
        "LC_eff",
        "LC_flow",
        "HC_eff",
        "HC_flow",
        "HT_eff",
        "HT_flow",
        "LT_eff",
        "LT_flow",
    ]
    by = {r["fault"]: r for r in data}
    assert float(by["HT_eff"]["T_lpt_K"]) > 0.5  # % EGT rise for a 2 % HPT efficiency loss
    assert float(by["HT_eff"]["N2_rpm"]) < 0.0
    assert all(abs(float(r["Wf_kgps"])) < 1e-9 for r in data)  # fuel flow is an input


def test_design_prints_key_values(engine_sim: Run) -> None:
    out = engine_sim("design")
    assert out.returncode == 0
    kv = {r["key"]: float(r["value"]) for r in rows(out.stdout)}
    assert 2.0 < kv["fuel_flow_kgps"] < 2.49
    assert kv["overall_pressure_ratio"] == pytest.approx(
        kv["fan_pressure_ratio"] * kv["hpc_pressure_ratio"]
    )


def test_point_with_tamb_or_isa_offset(engine_sim: Run) -> None:
    def kv(*args: str) -> dict[str, float]:
        out = engine_sim("point", *args)
        assert out.returncode == 0, out.stderr
        return {r["key"]: float(r["value"]) for r in rows(out.stdout)}

    a = kv("--alt", "11000", "--mach", "0.8", "--isa-dev", "10", "--wf", "0.6")
    b = kv("--alt", "11000", "--mach", "0.8", "--tamb", "226.65", "--wf", "0.6")
    assert a["Tamb_K"] == pytest.approx(226.65, abs=1e-9)
    assert a["T_lpt_K"] == pytest.approx(b["T_lpt_K"], rel=1e-9)
    f = kv(
        "--alt",
        "11000",
        "--mach",
        "0.8",
        "--isa-dev",
        "10",
        "--wf",
        "0.6",
        "--fault",
        "HT_eff",
        "--severity",
        "2",
    )
    assert f["T_lpt_K"] > a["T_lpt_K"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("generate", "--phase", "landing", "--n", "3", "--seed", "1"), "--phase"),
        (("generate", "--phase", "takeoff", "--n", "3"), "--seed"),
        (("generate", "--phase", "takeoff", "--n", "x", "--seed", "1"), "--n"),
        (("generate", "--phase", "takeoff", "--n", "0", "--seed", "1"), "--n"),
        (
            (
                "generate",
                "--phase",
                "takeoff",
                "--fault",
                "HT_eff",
                "--severity",
                "50",
                "--n",
                "3",
                "--seed",
                "1",
            ),
            "--severity",
        ),
        (
            (
                "generate",
                "--phase",
                "takeoff",
                "--fault",
                "HT_eff",
                "--n",
                "3",
                "--seed",
                "1",
            ),
            "--severity",
        ),
        (
            (
                "generate",
                "--phase",
                "takeoff",
                "--fault",
                "XX_eff",
                "--severity",
                "1",
                "--n",
                "3",
                "--seed",
                "1",
            ),
            "--fault",
        ),
        (
            (
                "generate",
                "--phase",
                "takeoff",
                "--severity",
                "2",
                "--n",
                "3",
                "--seed",
                "1",
            ),
            "--severity",
        ),
        (
            (
                "generate",
                "--phase",
                "takeoff",
                "--n",
                "3",
                "--seed",
                "1",
                "--noise",
                "loud",
            ),
            "--noise",
        ),
        (
            (
                "generate",
                "--phase",
                "takeoff",
                "--n",
                "3",
                "--seed",
                "1",
                "--bogus",
                "1",
            ),
            "--bogus",
        ),
        (("generate", "--phase"), "--phase"),
        (("signatures", "--phase", "takeoff"), "--severity"),
        (("point", "--alt", "0", "--mach", "0.5", "--wf", "1.8"), "--tamb"),
        (
            (
                "point",
                "--alt",
                "0",
                "--mach",
                "0.5",
                "--tamb",
                "300",
                "--isa-dev",
                "5",
                "--wf",
                "1.8",
            ),
            "--tamb",
        ),
        (
            ("point", "--alt", "0", "--mach", "3", "--tamb", "300", "--wf", "1.8"),
            "invalid input",
        ),
        (
            ("point", "--alt", "zero", "--mach", "0.5", "--tamb", "300", "--wf", "1.8"),
            "--alt",
        ),
        (
            ("generate", "--phase", "takeoff", "--n", "3", "--seed", "1", "--alt", "5"),
            "--alt",
        ),
        (
            (
                "signatures",
                "--phase",
                "takeoff",
                "--severity",
                "2",
                "--fault",
                "HT_eff",
            ),
            "--fault",
        ),
        (("fly",), "fly"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(
    engine_sim: Run, args: tuple[str, ...], needle: str
) -> None:
    out = engine_sim(*args)
    assert out.returncode == 2
    assert needle in out.stderr
    assert out.stdout == ""
