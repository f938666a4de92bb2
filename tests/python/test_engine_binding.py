"""jetfdi.engine: the ctypes binding agrees with engine_sim and reports errors."""

from __future__ import annotations

import csv
import io
import re
import subprocess
from collections.abc import Callable
from pathlib import Path

import jetfdi.engine as engine_mod
import numpy as np
import pytest
from jetfdi.engine import SENSOR_COLUMNS, Engine, EngineError

ROOT = Path(__file__).resolve().parents[2]

Run = Callable[..., subprocess.CompletedProcess[str]]


@pytest.fixture(scope="module")
def eng() -> Engine:
    return Engine()


def test_design_values(eng: Engine) -> None:
    d = eng.design
    assert d["opr"] == pytest.approx(d["fan_pr"] * d["lpc_pr"] * d["hpc_pr"])
    assert 2.0 < d["wf_kgps"] < 2.49


def test_solve_returns_contract_sensors(eng: Engine) -> None:
    p = eng.solve(500.0, 0.5, 298.15, 1.8)
    assert list(p.sensors) == list(SENSOR_COLUMNS)
    assert p.sensors["Wf_kgps"] == 1.8
    assert 700.0 < p.sensors["T_lpt_K"] < 1100.0
    assert p.residual_norm < 1e-10
    faulty = eng.solve(500.0, 0.5, 298.15, 1.8, {"HT_eff": 2.0})
    assert faulty.sensors["T_lpt_K"] > p.sensors["T_lpt_K"]


@pytest.mark.parametrize(
    ("kwargs", "status"),
    [
        ({"alt_m": float("nan")}, 2),
        ({"wf_kgps": -1.0}, 2),
        ({"mach": 3.0}, 2),
    ],
)
def test_bad_input_raises_with_status(eng: Engine, kwargs: dict[str, float], status: int) -> None:
    args = {"alt_m": 0.0, "mach": 0.5, "tamb_K": 298.15, "wf_kgps": 1.8, **kwargs}
    with pytest.raises(EngineError) as exc:
        eng.solve(**args)
    assert exc.value.status == status
    assert "invalid input" in str(exc.value)


def test_bad_fault_and_severity(eng: Engine) -> None:
    with pytest.raises(EngineError):
        eng.solve(0.0, 0.5, 298.15, 1.8, {"HT_eff": 50.0})
    with pytest.raises(ValueError, match="unknown fault"):
        eng.solve(0.0, 0.5, 298.15, 1.8, {"HT_efficiency": 1.0})
    with pytest.raises(ValueError, match="unknown phase"):
        eng.generate("landing", 3, seed=1)


def test_generate_equals_engine_sim_rows(eng: Engine, engine_sim: Run) -> None:
    # the binding's engine has solved other points before: the stream must not care
    eng.solve(0.0, 0.5, 298.15, 1.9)
    batch = eng.generate("cruise", 40, seed=9, fault="LT_flow", severity_pct=4.0, onset=20)
    out = engine_sim(
        "generate",
        "--phase",
        "cruise",
        "--n",
        "40",
        "--seed",
        "9",
        "--fault",
        "LT_flow",
        "--severity",
        "4",
        "--onset",
        "20",
    )
    assert out.returncode == 0, out.stderr
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    for i, r in enumerate(rows):
        for j, col in enumerate(SENSOR_COLUMNS):
            assert float(r[col]) == float(f"{batch.measured[i, j]:.10g}")
        assert float(r["H_m"]) == float(f"{batch.conditions[i, 0]:.10g}")
        assert r["fault"] == batch.fault[i]
    assert batch.fault[:20] == ["none"] * 20 and batch.fault[20:] == ["LT_flow"] * 20


def test_generate_is_deterministic(eng: Engine) -> None:
    a = eng.generate("takeoff", 50, seed=4)
    b = Engine().generate("takeoff", 50, seed=4)
    assert np.array_equal(a.measured, b.measured)
    assert not np.array_equal(a.measured, a.clean)  # default noise on
    c = eng.generate("takeoff", 50, seed=4, noise=False)
    assert np.array_equal(c.measured, c.clean)
    assert np.array_equal(c.clean, a.clean)


def test_signatures_binding(eng: Engine) -> None:
    sig = eng.signatures("cruise", 2.0, n=10)
    assert len(sig) == 8
    assert sig["HT_eff"]["T_lpt_K"] > 0.0


def test_solve_with_isa_offset(eng: Engine) -> None:
    a = eng.solve_isa(11000.0, 0.8, 10.0, 0.6)
    b = eng.solve(11000.0, 0.8, 216.65 + 10.0, 0.6)
    assert a.sensors == pytest.approx(b.sensors, rel=1e-12)
    with pytest.raises(EngineError):
        eng.solve_isa(40000.0, 0.8, 0.0, 0.6)


def test_solve_many_matches_solve(eng: Engine) -> None:
    cond = np.array([[500.0, 0.5, 298.15, 1.8], [0.0, 0.45, 300.0, 1.7], [0.0, 3.0, 300.0, 1.7]])
    out, status = eng.solve_many(cond, {"HT_eff": 1.0})
    assert list(status) == [0, 0, 2]  # the last row is invalid input (Mach 3)
    one = eng.solve(500.0, 0.5, 298.15, 1.8, {"HT_eff": 1.0})
    assert out[0, SENSOR_COLUMNS.index("T_lpt_K")] == pytest.approx(
        one.sensors["T_lpt_K"], rel=1e-9
    )
    assert np.all(out[2] == 0.0)


# ---- engine models -----------------------------------------------------------


@pytest.fixture(scope="module")
def regional() -> Engine:
    return Engine("regional")


def test_models_are_the_librarys() -> None:
    lib = engine_mod.library()
    native = tuple(lib.engine_model_at(i).decode() for i in range(lib.engine_model_count()))
    assert native == engine_mod.MODELS
    assert engine_mod.MODELS[0] == "reference" and "regional" in engine_mod.MODELS
    assert lib.engine_api_version() == engine_mod.API_VERSION == 5
    assert Engine().model == "reference"
    assert [Engine(m).model for m in engine_mod.MODELS] == list(engine_mod.MODELS)


def test_unknown_model_raises_value_error() -> None:
    with pytest.raises(ValueError, match="unknown engine model 'nope'") as exc:
        Engine("nope")
    for name in engine_mod.MODELS:
        assert name in str(exc.value)


def test_mismatching_library_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(engine_mod, "_lib", None)
    monkeypatch.setattr(engine_mod, "API_VERSION", 6)
    with pytest.raises(ImportError, match="version 5, but this binding was written for version 6"):
        engine_mod.library()
    monkeypatch.setattr(engine_mod, "API_VERSION", 5)
    monkeypatch.setattr(engine_mod, "MODELS", ("reference",))
    with pytest.raises(ImportError, match="engine models reference, regional"):
        engine_mod.library()

    class OldLibrary:  # a version-1 library has no engine_api_version()
        pass

    with pytest.raises(ImportError, match="API version 1"):
        engine_mod._check_api_version(OldLibrary(), Path("old/libengine.so"))  # type: ignore[arg-type]


def test_envelope_follows_the_model(eng: Engine, regional: Engine) -> None:
    ref = eng.envelope("takeoff")
    assert list(ref) == list(engine_mod.ENVELOPE_FIELDS)
    assert (ref["alt_max_m"], ref["mach_min"], ref["wf_min_kgps"]) == (1000.0, 0.42, 1.6)
    assert eng.envelope("cruise")["alt_max_m"] == 14000.0
    reg = regional.envelope("takeoff")
    assert (reg["alt_max_m"], reg["mach_min"], reg["mach_max"]) == (2500.0, 0.30, 0.45)
    assert reg["tamb_max_K"] - reg["tamb_min_K"] > 50.0  # a wide ambient band
    assert reg["wf_max_kgps"] < regional.design["wf_kgps"] < ref["wf_min_kgps"]
    assert regional.envelope("cruise")["alt_max_m"] == 12500.0
    with pytest.raises(ValueError, match="unknown phase"):
        regional.envelope("landing")


def test_regional_design_differs(eng: Engine, regional: Engine) -> None:
    d, r = regional.design, eng.design
    assert d["opr"] == pytest.approx(d["fan_pr"] * d["lpc_pr"] * d["hpc_pr"])
    assert 120.0 <= d["w2_kgps"] <= 150.0 and 2.5 <= d["bpr"] <= 3.0
    assert d["n1_rpm"] > r["n1_rpm"] and d["wf_kgps"] < r["wf_kgps"]


@pytest.mark.parametrize(
    ("phase", "fault", "severity", "onset"),
    [("takeoff", "none", 0.0, 0), ("cruise", "HC_eff", 3.0, 15)],
)
def test_regional_generate_equals_engine_sim_rows(
    regional: Engine, engine_sim: Run, phase: str, fault: str, severity: float, onset: int
) -> None:
    regional.solve(0.0, 0.4, 300.0, 0.65)  # history must not matter
    batch = regional.generate(phase, 30, seed=21, fault=fault, severity_pct=severity, onset=onset)
    assert batch.model == "regional"
    out = engine_sim(
        "generate",
        "--engine",
        "regional",
        "--phase",
        phase,
        "--n",
        "30",
        "--seed",
        "21",
        "--fault",
        fault,
        "--severity",
        f"{severity:g}",
        "--onset",
        str(onset),
    )
    assert out.returncode == 0, out.stderr
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    assert len(rows) == 30
    for i, r in enumerate(rows):
        for j, col in enumerate(SENSOR_COLUMNS):
            assert float(r[col]) == float(f"{batch.measured[i, j]:.10g}")
        for j, col in enumerate(("H_m", "Mach", "Tamb_K")):
            assert float(r[col]) == float(f"{batch.conditions[i, j]:.10g}")
        assert r["fault"] == batch.fault[i]
    ref = Engine().generate(phase, 30, seed=21, fault=fault, severity_pct=severity, onset=onset)
    assert not np.any(np.isclose(ref.clean, batch.clean, rtol=1e-6)[:, 1:])


def test_regional_rows_lie_in_its_envelope(regional: Engine) -> None:
    for phase in ("takeoff", "cruise"):
        env = regional.envelope(phase)
        b = regional.generate(phase, 300, seed=5, noise=False)
        h, mach, tamb = b.conditions.T
        assert env["alt_min_m"] <= h.min() and h.max() <= env["alt_max_m"]
        assert env["mach_min"] <= mach.min() and mach.max() <= env["mach_max"]
        assert env["tamb_min_K"] <= tamb.min() and tamb.max() <= env["tamb_max_K"]
        wf = b.column("Wf_kgps")
        assert wf.max() <= env["wf_max_kgps"]
        if phase == "takeoff":
            assert wf.min() >= env["wf_min_kgps"]
        assert h.max() > 0.9 * env["alt_max_m"]  # the hot-and-high corner is reached
        assert b.redraws == 0


def test_regional_instance_methods(eng: Engine, regional: Engine) -> None:
    p = regional.solve(1500.0, 0.4, 303.15, 0.62)
    ref = eng.solve(1500.0, 0.4, 303.15, 0.62)
    assert p.sensors["N1_rpm"] > 2.0 * ref.sensors["N1_rpm"]  # the faster LP spool
    assert p.residual_norm < 1e-10
    faulty = regional.solve(1500.0, 0.4, 303.15, 0.62, {"HT_eff": 2.0})
    assert faulty.sensors["T_lpt_K"] > p.sensors["T_lpt_K"]
    cond = np.array([[1500.0, 0.4, 303.15, 0.62], [0.0, 3.0, 300.0, 0.6]])
    out, status = regional.solve_many(cond)
    assert list(status) == [0, 2]
    assert out[0, SENSOR_COLUMNS.index("T_lpt_K")] == pytest.approx(p.sensors["T_lpt_K"], rel=1e-9)
    isa = regional.solve_isa(9000.0, 0.75, 0.0, 0.2)
    assert isa.sensors["N2_rpm"] > 10000.0
    sig = regional.signatures("cruise", 2.0, n=10)
    sig_ref = eng.signatures("cruise", 2.0, n=10)
    assert sig["HT_eff"]["T_lpt_K"] > 0.5 and sig["HT_eff"]["N2_rpm"] < 0.0
    assert sig["LT_flow"]["N1_rpm"] != pytest.approx(sig_ref["LT_flow"]["N1_rpm"], rel=0.05)


def test_reference_output_unchanged(eng: Engine) -> None:
    # rows of `engine_sim generate --phase P --n 200 --seed 3` since the LPC became a
    # booster (issue 18; cruise fuel flow follows the design's, so it moved too)
    pinned = {
        "cruise": (
            [10597.02125, 0.8062324027, 234.6326115, 0.5163602516, 3143.899167, 784.1773750],
            [13543.62456, 0.6060671158, 248.1715877, 0.2284284550, 3015.362415, 746.3669662],
        ),
        "takeoff": (
            [690.6382951, 0.5096813409, 297.2413119, 1.843839606, 3464.893158, 949.2523455],
            [958.5113234, 0.4396234905, 300.3770195, 1.743815029, 3498.496002, 956.5597091],
        ),
    }
    cols = ("Wf_kgps", "N1_rpm", "T_lpt_K")
    for phase, (first, last) in pinned.items():
        b = eng.generate(phase, 200, seed=3)
        for i, want in ((0, first), (199, last)):
            got = [*b.conditions[i], *(b.column(c)[i] for c in cols)]
            assert got == pytest.approx(want, rel=1e-9)
    assert eng.design["wf_kgps"] == pytest.approx(2.081359626, rel=1e-9)
    assert eng.design["thrust_N"] == pytest.approx(187198.9984, rel=1e-9)


def test_an_engine_file_flies_as_the_model_it_describes(tmp_path: Path) -> None:
    """Engine(PATH): a file holding the reference's design and envelopes gives
    the reference's rows; a bad file is one ValueError naming its line."""
    text = (ROOT / "tests" / "c" / "test_engine_files.c").read_text()
    body = text.split("static const char kReference[] =")[1].split(";")[0]
    lines = [
        seg.encode().decode("unicode_escape") for seg in re.findall(r'"((?:[^"\\]|\\.)*)"', body)
    ]
    f = tmp_path / "copy.engine"
    f.write_text("".join(lines).replace("reference_copy", "reference_py"))
    mine, ref = Engine(str(f)), Engine()
    assert mine.model == "reference_py"
    assert mine.design == ref.design
    a, b = mine.generate("cruise", 5, seed=4), ref.generate("cruise", 5, seed=4)
    assert np.array_equal(a.conditions, b.conditions)
    assert np.allclose(a.column("T_lpt_K"), b.column("T_lpt_K"), rtol=1e-9)
    bad = tmp_path / "bad.engine"
    bad.write_text(f.read_text().replace("t4_K = 1600", "t4_K = 3000"))
    with pytest.raises(ValueError, match=r"bad.engine:8: t4_K: 3000 is outside 900 .. 2100"):
        Engine(str(bad))
    with pytest.raises(ValueError, match="cannot read the engine file"):
        Engine(str(tmp_path / "none.engine"))


def test_an_engine_file_with_map_tables_flies_them() -> None:
    """The shipped engine file that flies the NPSS high-bypass maps (paths
    relative to it, read wherever Python runs) gives its own engine: the
    same rows as engine_sim, and not the reference's."""
    path = ROOT / "libengine" / "engines" / "npss_hbtf.engine"
    eng = Engine(str(path))
    assert eng.model == "npss_hbtf"
    batch = eng.generate("takeoff", 50, seed=2)
    cli = subprocess.run(
        [
            str(ROOT / "build" / "bin" / "engine_sim"),
            "generate",
            "--engine",
            str(path),
            "--phase",
            "takeoff",
            "--n",
            "50",
            "--seed",
            "2",
        ],
        capture_output=True,
        text=True,
        check=True,
        cwd="/",
    )
    rows = list(csv.DictReader(io.StringIO(cli.stdout)))
    assert np.allclose(batch.column("T_lpt_K"), [float(r["T_lpt_K"]) for r in rows], rtol=1e-9)
    assert eng.design["n1_rpm"] == 4666.0
    assert eng.design["thrust_N"] != Engine().design["thrust_N"]


# ---- the fleet -----------------------------------------------------------------

FLEET_ARGS = {"wash_every": 3, "fault_share": 1.0, "first_onset": 2, "sensor_fault_share": 0.5}


def test_fleet_equals_engine_sim_rows(eng: Engine, engine_sim: Run) -> None:
    """Engine.fleet gives engine_sim fleet's rows: every column, value for value
    (numbers as the CSV prints them, %.10g), the same names in the same order."""
    eng.solve(0.0, 0.5, 298.15, 1.9)  # history must not matter
    cols = eng.fleet(3, 7, 8, seed=5, **FLEET_ARGS)  # type: ignore[arg-type]
    assert list(cols) == list(engine_mod.FLEET_COLUMNS)
    out = engine_sim(
        "fleet", "--first-engine", "3", "--engines", "4", "--flights", "8", "--seed", "5",
        "--wash-every", "3", "--fault-share", "1", "--first-onset", "2",
        "--sensor-fault-share", "0.5",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    assert list(rows[0]) == list(cols)
    assert len(rows) == 4 * 8 * 2 == len(cols["engine"])
    for name, values in cols.items():
        if values.dtype.kind == "U":
            assert [r[name] for r in rows] == list(values), name
        elif values.dtype.kind == "i":
            assert [int(r[name]) for r in rows] == list(values), name
        else:
            assert [float(r[name]) for r in rows] == [float(f"{v:.10g}") for v in values], name
    # every kind of truth is there: sensor faults named by their column
    assert set(cols["fault_kind"]) >= {"none", "component"}
    sensor_rows = np.isin(cols["fault_kind"], ("bias", "drift"))
    assert set(cols["fault"][sensor_rows]) <= set(SENSOR_COLUMNS[1:])
    assert cols["wash"].sum() == 4 * 2 * 2  # after flights 2 and 5 of each engine, both phases


def test_fleet_partitions_are_the_fleet(eng: Engine, regional: Engine) -> None:
    """Engines [0, 4) are [0, 1) + [1, 4), in any order of calls; another
    seed or model is another fleet; noise off keeps the flights."""
    whole = eng.fleet(0, 4, 5, seed=9, first_onset=1)
    late = eng.fleet(1, 4, 5, seed=9, first_onset=1)
    early = eng.fleet(0, 1, 5, seed=9, first_onset=1)
    for name, values in whole.items():
        assert np.array_equal(values, np.concatenate([early[name], late[name]])), name
    quiet = eng.fleet(0, 4, 5, seed=9, noise=False, first_onset=1)
    assert np.array_equal(quiet["H_m"], whole["H_m"])
    assert not np.array_equal(quiet["T_lpt_K"], whole["T_lpt_K"])
    assert not np.array_equal(eng.fleet(0, 4, 5, seed=10, first_onset=1)["H_m"], whole["H_m"])
    other = regional.fleet(0, 1, 5, seed=9, first_onset=1)
    assert np.array_equal(other["scatter_HT_eff_pct"], early["scatter_HT_eff_pct"])
    assert not np.any(np.isclose(other["N1_rpm"], early["N1_rpm"], rtol=1e-3))
    assert len(eng.fleet(2, 2, 5, fault_share=0.0)["engine"]) == 0


def test_fleet_settings_are_checked(eng: Engine) -> None:
    with pytest.raises(ValueError, match="unknown fleet setting 'fault_rate'"):
        eng.fleet(0, 1, 5, fault_rate=0.5)
    with pytest.raises(ValueError, match=r"fleet: fault_share: 1.5 is outside \[0, 1\]"):
        eng.fleet(0, 1, 5, fault_share=1.5)
    with pytest.raises(ValueError, match="fleet: first_onset: 100 must be in"):
        eng.fleet(0, 1, 5)  # the default onset is after a 5-flight life
    with pytest.raises(ValueError, match="need 0 <= first <= stop"):
        eng.fleet(3, 1, 5, fault_share=0.0)
    with pytest.raises(ValueError, match="unknown fault 'XX'"):
        eng.fleet(0, 1, 5, fault_share=0.0, deterioration_pct_per_1000={"XX": 1.0})
    defaults = engine_mod.fleet_defaults()
    assert defaults["flights"] == 3000 and defaults["fault_share"] == 0.5
    rates = defaults["deterioration_pct_per_1000"]
    assert isinstance(rates, dict) and max(rates, key=rates.get) == "HT_eff"
    fast = eng.fleet(0, 1, 3, fault_share=0.0, deterioration_pct_per_1000={"LT_flow": 50.0})
    assert fast["deter_LT_flow_pct"][-1] > 10 * fast["deter_HT_eff_pct"][-1] > 0.0
