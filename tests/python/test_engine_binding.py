"""jetfdi.engine: the ctypes binding agrees with engine_sim and reports errors."""

from __future__ import annotations

import csv
import io
import subprocess
from collections.abc import Callable

import numpy as np
import pytest
from jetfdi.engine import SENSOR_COLUMNS, Engine, EngineError

Run = Callable[..., subprocess.CompletedProcess[str]]


@pytest.fixture(scope="module")
def eng() -> Engine:
    return Engine()


def test_design_values(eng: Engine) -> None:
    d = eng.design
    assert d["opr"] == pytest.approx(d["fan_pr"] * d["hpc_pr"])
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
