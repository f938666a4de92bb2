"""Standard-day corrected parameters (jetfdi.corrected) and the references
built on them (issue 15)."""

from __future__ import annotations

import numpy as np
import pytest
from jetfdi import corrected, reference_models
from jetfdi.regimes import Bound, Regime, column, parse_regimes, regime_of

G, R_AIR, T0, P0, LAPSE = 9.80665, 287.05287, 288.15, 101325.0, -0.0065


def isa_ratio(h: np.ndarray) -> np.ndarray:
    """ISA static pressure / 101325 Pa, as libengine's atmosphere computes it."""
    t11 = T0 + LAPSE * 11000.0
    p11 = (t11 / T0) ** (-G / (R_AIR * LAPSE))
    low = ((T0 + LAPSE * h) / T0) ** (-G / (R_AIR * LAPSE))
    high = p11 * np.exp(-G * (h - 11000.0) / (R_AIR * t11))
    out: np.ndarray = np.where(h <= 11000.0, low, high)
    return out


def test_pressure_ratio_is_isa_within_the_stated_error() -> None:
    h = np.linspace(-1000.0, 11000.0, 5001)
    assert np.max(np.abs(corrected.pressure_ratio(h, np.float64) / isa_ratio(h) - 1)) < 2e-9
    h = np.linspace(11000.0, 20000.0, 5001)
    assert np.max(np.abs(corrected.pressure_ratio(h, np.float64) / isa_ratio(h) - 1)) < 7e-8


def test_standard_day_at_sea_level_static_is_the_identity() -> None:
    theta, delta, wfc = corrected.standard_day(0.0, 0.0, 288.15, 1.7, np.float64)
    assert float(theta) == 1.0
    assert abs(float(delta) - 1.0) < 2e-9
    assert abs(float(wfc) - 1.7) < 1e-8


def test_ram_rise_and_altitude_as_gas_dynamics_says() -> None:
    # Mach 0.8 at 11 km ISA: Tt/T = 1.128, Pt/P = 1.524 (isentropic, gamma 1.4)
    theta, delta, wfc = corrected.standard_day(11000.0, 0.8, 216.65, 0.5, np.float64)
    assert float(theta) == pytest.approx(216.65 * 1.128 / 288.15, rel=1e-12)
    assert float(delta) == pytest.approx(isa_ratio(np.array(11000.0)) * 1.128**3.5, rel=1e-8)
    assert float(wfc) == pytest.approx(0.5 / (float(delta) * np.sqrt(float(theta))), rel=1e-12)


def test_one_precision_throughout() -> None:
    theta, delta, wfc = corrected.standard_day(
        np.float32(9000.0), np.float32(0.8), np.float32(230.0), np.float32(0.6), np.float32
    )
    assert all(np.asarray(v).dtype == np.float32 for v in (theta, delta, wfc))
    # the array form gives the scalar form's numbers, row by row
    X = np.array([[9000.0, 0.8, 230.0, 0.6], [500.0, 0.5, 300.0, 1.8]])
    Z, th, de = corrected.inputs_of(X)
    for i in range(2):
        t1, d1, w1 = corrected.standard_day(*X[i], real=np.float64)
        assert (Z[i, 1], th[i], de[i]) == (w1, t1, d1)


def test_every_sensor_has_its_divisor() -> None:
    assert corrected.sensor_factor("N1_rpm") == corrected.SQRT_THETA
    assert corrected.sensor_factor("T_lpt_K") == corrected.THETA
    assert corrected.sensor_factor("P_hpc_Pa") == corrected.DELTA
    with pytest.raises(ValueError, match="Wf_kgps"):
        corrected.sensor_factor("Wf_kgps")


def test_a_regime_bound_on_the_corrected_fuel_flow() -> None:
    cols = {
        "H_m": np.array([0.0, 11000.0]),
        "Mach": np.array([0.0, 0.8]),
        "Tamb_K": np.array([288.15, 216.65]),
        "Wf_kgps": np.array([1.0, 0.3]),
    }
    wfc = column(cols, "Wf_corrected_kgps")
    assert wfc[0] == pytest.approx(1.0, rel=1e-8) and wfc[1] > 0.3  # thin air: more corrected flow
    regs = parse_regimes(f"Wf_corrected_kgps:{(wfc[0] + wfc[1]) / 2}", cols)
    assert [r.mask_of(cols).tolist() for r in regs] == [[False, True], [True, False]]
    box = Regime("low", (Bound("Wf_corrected_kgps", hi=0.9),))
    one = {k: float(v[0]) for k, v in cols.items()}
    assert regime_of([box], one) == -1 and regime_of([box, Regime("all")], one) == 1


def test_corrected_references_span_the_cruise_envelope() -> None:
    """On the simulator's cruise envelope (3-14 km), references on corrected
    inputs in one regime fit an order of magnitude better than on measured
    ones: altitude and ambient temperature drop out."""
    from jetfdi.engine import Engine
    from jetfdi.snapshots import MEASURED_SENSORS

    eng = Engine("reference")
    rows = eng.generate("cruise", 400, seed=5, noise=False)
    X = np.column_stack([rows.column(c) for c in reference_models.INPUTS])
    Y = np.column_stack([rows.column(c) for c in MEASURED_SENSORS])
    rms = {}
    for c in ("none", "standard-day"):
        Z, T = corrected.basis_rows(c, MEASURED_SENSORS, X, Y)
        fit = reference_models.fit(Z, T)
        rms[c] = float(np.exp(np.mean(np.log(np.sqrt(np.nanmean(fit.oof**2, axis=0))))))
    assert rms["standard-day"] < rms["none"] / 5
