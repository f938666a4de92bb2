"""engine_sim: the CSV contract, determinism, signatures and argument errors."""

from __future__ import annotations

import csv
import io
import subprocess
from collections.abc import Callable
from pathlib import Path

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
        kv["fan_pressure_ratio"] * kv["lpc_pressure_ratio"] * kv["hpc_pressure_ratio"]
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
            "--mach: 3 is outside the engine's range 0..0.98",
        ),
        (
            ("point", "--alt", "0", "--mach", "0.3", "--tamb", "300", "--wf", "9"),
            "--wf: 9 is outside the engine's range (0, 5] kg/s",
        ),
        (
            (
                "generate",
                "--phase",
                "takeoff",
                "--n",
                "5",
                "--seed",
                "1",
                "--fault",
                "HC_eff",
                "--severity",
                "2",
                "--onset",
                "5",
            ),
            "--onset 5: the fault would start after the last of --n 5 rows",
        ),
        (
            ("generate", "--phase", "takeoff", "--n", "5", "--seed", "18446744073709551616"),
            "--seed must be an integer in [0, 2^64 - 1]",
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


# ---- engine models -------------------------------------------------------------

SUBCOMMANDS = {
    "generate": ("generate", "--phase", "takeoff", "--n", "20", "--seed", "3"),
    "signatures": ("signatures", "--phase", "cruise", "--severity", "2", "--n", "10"),
    "point": ("point", "--alt", "1000", "--mach", "0.4", "--isa-dev", "15", "--wf", "0.65"),
    "design": ("design",),
}


@pytest.mark.parametrize("command", list(SUBCOMMANDS))
def test_every_subcommand_takes_engine(engine_sim: Run, command: str) -> None:
    args = SUBCOMMANDS[command]
    default = engine_sim(*args)
    reference = engine_sim(*args, "--engine", "reference")
    regional = engine_sim(*args, "--engine", "regional")
    for out in (default, reference, regional):
        assert out.returncode == 0, out.stderr
    assert reference.stdout == default.stdout  # reference is the default, byte for byte
    assert regional.stdout != reference.stdout
    # the same columns (keys), other numbers
    a, b = rows(reference.stdout), rows(regional.stdout)
    assert len(a) == len(b) and list(a[0]) == list(b[0])


def test_regional_design_and_envelope(engine_sim: Run) -> None:
    out = engine_sim("design", "--engine", "regional")
    kv = {r["key"]: float(r["value"]) for r in rows(out.stdout)}
    assert 120.0 <= kv["airflow_kgps"] <= 150.0
    assert 2.5 <= kv["bypass_ratio"] <= 3.0
    assert kv["overall_pressure_ratio"] == pytest.approx(
        kv["fan_pressure_ratio"] * kv["lpc_pressure_ratio"] * kv["hpc_pressure_ratio"]
    )
    gen = engine_sim(
        "generate",
        "--engine",
        "regional",
        "--phase",
        "takeoff",
        "--n",
        "200",
        "--seed",
        "8",
        "--noise",
        "none",
    )
    assert gen.returncode == 0, gen.stderr
    data = rows(gen.stdout)
    h = [float(r["H_m"]) for r in data]
    mach = [float(r["Mach"]) for r in data]
    tamb = [float(r["Tamb_K"]) for r in data]
    wf = [float(r["Wf_kgps"]) for r in data]
    assert min(h) >= 0.0 and max(h) <= 2500.0 and max(h) > 2000.0  # hot-and-high airports
    assert min(mach) >= 0.30 and max(mach) <= 0.45
    assert min(tamb) >= 258.15 and max(tamb) <= 318.15 and max(tamb) - min(tamb) > 40.0
    assert min(wf) >= 0.55 and max(wf) <= 0.75  # a fuel-flow range of its own design


@pytest.mark.parametrize("command", list(SUBCOMMANDS))
def test_bad_engine_name_exits_2_with_one_line(engine_sim: Run, command: str) -> None:
    out = engine_sim(*SUBCOMMANDS[command], "--engine", "nope")
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.splitlines()
    assert len(lines) == 1
    assert "--engine" in lines[0] and "'nope'" in lines[0]
    assert "reference" in lines[0] and "regional" in lines[0]


def test_help_lists_the_models(engine_sim: Run) -> None:
    out = engine_sim("--help")
    assert out.returncode == 0
    assert "--engine NAME" in out.stdout
    models = out.stdout.split("\nengines (")[1]
    listed = [line.split()[0] for line in models.splitlines()[1:]]
    assert listed == ["reference", "regional"]


def test_reference_rows_unchanged(engine_sim: Run) -> None:
    # first and last rows of `generate --phase P --n 200 --seed 3` since the LPC became a
    # booster (issue 18)
    pinned = {
        "cruise": (
            "cruise,10597.02125,0.8062324027,234.6326115,0.5163602516,3143.899167,9473.372195",
            "cruise,13543.62456,0.6060671158,248.1715877,0.228428455,3015.362415,9233.713931",
        ),
        "takeoff": (
            "takeoff,690.6382951,0.5096813409,297.2413119,1.843839606,3464.893158,10364.37198",
            "takeoff,958.5113234,0.4396234905,300.3770195,1.743815029,3498.496002,10399.09284",
        ),
    }
    for phase, (first, last) in pinned.items():
        out = engine_sim("generate", "--phase", phase, "--n", "200", "--seed", "3")
        assert out.returncode == 0, out.stderr
        lines = out.stdout.splitlines()
        assert len(lines) == 201
        for line, want in ((lines[1], first), (lines[200], last)):
            got = line.split(",")[:7]
            assert got[0] == want.split(",")[0]
            assert [float(x) for x in got[1:]] == pytest.approx(
                [float(x) for x in want.split(",")[1:]], rel=1e-9
            )


def test_a_full_or_closed_stdout_is_an_error_and_stops_early() -> None:
    """Every command fails (exit 1, one line) when its output cannot be written,
    and generate stops at once instead of computing 1e8 rows for nothing."""
    import time

    from conftest import ENGINE_SIM

    for args in (
        ("design",),
        ("signatures", "--phase", "takeoff", "--severity", "2", "--n", "5"),
        ("point", "--alt", "0", "--mach", "0.3", "--tamb", "288", "--wf", "1.5"),
    ):
        with open("/dev/full", "w") as full:
            r = subprocess.run([str(ENGINE_SIM), *args], stdout=full, stderr=subprocess.PIPE,
                               text=True, check=False)  # fmt: skip
        assert r.returncode == 1 and r.stderr.strip() == "engine_sim: write error on stdout"
    t = time.monotonic()
    with open("/dev/full", "w") as full:
        r = subprocess.run(
            [str(ENGINE_SIM), "generate", "--phase", "takeoff", "--n", "100000000", "--seed", "1"],
            stdout=full, stderr=subprocess.PIPE, text=True, check=False, timeout=60,
        )  # fmt: skip
    assert r.returncode == 1 and time.monotonic() - t < 30


def test_a_tiny_severity_is_a_number(engine_sim: Run) -> None:
    out = engine_sim("generate", "--phase", "takeoff", "--n", "2", "--seed", "1", "--fault",
                     "HC_eff", "--severity", "1e-320", "--noise", "none")  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert ",HC_eff," in out.stdout.splitlines()[-1]


# ---- fleet ---------------------------------------------------------------------

FLEET = ("fleet", "--engines", "3", "--flights", "6", "--seed", "4", "--first-onset", "1")


def test_fleet_writes_rows_in_order_with_their_truth(engine_sim: Run) -> None:
    out = engine_sim(*FLEET, "--fault-share", "1", "--wash-every", "2")
    assert out.returncode == 0, out.stderr
    data = rows(out.stdout)
    assert set(CONTRACT) <= set(data[0])
    assert [(int(r["engine"]), int(r["flight"]), r["phase"]) for r in data] == [
        (e, f, p) for e in range(3) for f in range(6) for p in ("takeoff", "cruise")
    ]
    for e in range(3):
        mine = [r for r in data if int(r["engine"]) == e]
        onset = int(mine[0]["onset_flight"])
        assert 1 <= onset <= 5 and {int(r["onset_flight"]) for r in mine} == {onset}
        for r in mine:
            faulty = int(r["flight"]) >= onset
            assert (r["fault"] != "none") == faulty == (r["fault_kind"] != "none")
            assert int(r["wash"]) == (int(r["flight"]) in (2, 4))
            scatter = [float(r[f"scatter_{f}_pct"]) for f in ("LC_eff", "HT_eff", "LT_flow")]
            assert scatter == [
                float(mine[0][f"scatter_{f}_pct"]) for f in ("LC_eff", "HT_eff", "LT_flow")
            ]
    # a partition is the fleet's rows, byte for byte
    part = engine_sim(*FLEET, "--fault-share", "1", "--wash-every", "2", "--first-engine", "1")
    lines = out.stdout.splitlines()
    assert part.stdout.splitlines()[1:13] == lines[13:25]


def test_fleet_of_component_faults_reads_as_snapshots(engine_sim: Run, tmp_path: Path) -> None:
    """Without sensor faults a fleet file is a snapshot CSV jetfdi reads (its
    extra columns ignored)."""
    from jetfdi.snapshots import read_csv

    out = engine_sim(*FLEET, "--fault-share", "1", "--sensor-fault-share", "0")
    assert out.returncode == 0, out.stderr
    f = tmp_path / "fleet.csv"
    f.write_text(out.stdout)
    table = read_csv([f])
    assert len(table) == 36
    assert set(table.fault) - {"none"} and set(table.phase) == {"takeoff", "cruise"}


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("fleet", "--flights", "5"), "--engines is required"),
        (("fleet", "--engines", "5"), "--flights is required"),
        (
            ("fleet", "--engines", "0", "--flights", "5"),
            "--engines must be an integer in [1, 10^12]",
        ),
        ((*FLEET, "--flights", "0"), "--flights: 0 is outside [1, 10000000]"),
        ((*FLEET, "--fault-share", "1.5"), "--fault-share: 1.5 is outside [0, 1]"),
        ((*FLEET, "--sensor-fault-share", "x"), "--sensor-fault-share must be a finite number"),
        ((*FLEET, "--wash-every", "7"), "--wash-every: 7 is outside [0, 6]"),
        ((*FLEET, "--first-onset", "6"), "--first-onset: 6 must be in [0, 5]"),
        ((*FLEET, "--scatter-scale", "-1"), "--scatter-scale: -1 is outside [0, 10]"),
        ((*FLEET, "--deterioration-scale", "-2"), "--deterioration-scale: -2 is outside [0, 100]"),
        (
            ("fleet", "--engines", "1", "--flights", "9000"),
            "--deterioration-scale: 1 over 9000 flights could take HT_eff to",
        ),
        ((*FLEET, "--noise", "loud"), "--noise must be default or none"),
        ((*FLEET, "--first-engine", "-1"), "--first-engine must be an integer in [0, 10^15]"),
        ((*FLEET, "--phase", "takeoff"), "--phase is not an option of this command"),
        ((*FLEET, "--engine", "nope"), "--engine must be an engine file"),
    ],
)
def test_fleet_bad_arguments_are_one_line(
    engine_sim: Run, args: tuple[str, ...], message: str
) -> None:
    out = engine_sim(*args)
    assert out.returncode == 2
    assert out.stdout == ""
    assert len(out.stderr.splitlines()) == 1, out.stderr
    assert out.stderr.startswith("engine_sim: ") and message in out.stderr


def test_help_lists_fleet(engine_sim: Run) -> None:
    out = engine_sim("--help")
    assert "engine_sim fleet --engines N --flights F" in out.stdout
