"""Standard-day corrected parameters: the engine's operating point and its
readings referred to sea-level static ISA conditions at the engine face, as
gas path analysis does (theta = Tt2 / 288.15 K, delta = Pt2 / 101325 Pa).

A healthy engine's corrected readings (N / sqrt(theta), T / theta, P /
delta) are, to first order, a function of its corrected fuel flow Wf /
(delta sqrt(theta)) and flight Mach number alone: altitude and ambient
temperature drop out. So one smooth reference covers a cruise envelope
from 3 to 14 km that in measured quantities needs eight regimes (issue 15,
host_tools/README.md "Detection by every sensor's residual"): the
``residual_vector`` method's references may use ``INPUTS`` (Mach,
corrected fuel flow, theta) and predict corrected readings; the bundle
says which (``correction``).

The total conditions at the engine face follow from the snapshot: Tt2 =
Tamb (1 + 0.2 M^2), Pt2 = Pamb (1 + 0.2 M^2)^3.5 (isentropic ram, gamma =
1.4), and Pamb is the ISA pressure of the pressure altitude H, which is
what a pressure altitude is. That pressure is a piecewise polynomial in H
here, not ISA's power and exponential: the C computes it with the same
operations in the same order as this module, so float and double results
are bit-identical to the specification's, with no libm function but sqrt
(correctly rounded by IEEE 754, unlike pow and exp). Its relative error
against the ISA formula is below 2e-9 up to 11 km and 7e-8 from 11 to 20
km (``tests/python/test_corrected.py``); beyond [-1000, 20000] m it
extrapolates, and the phase's envelope keeps snapshots out of there.

Every function here takes numbers of one precision (``real``: numpy's
float32 or float64, or arrays of them) and computes in it: this is the
specification's arithmetic, as libfdi's ``fdi_standard_day`` is.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from jetfdi.snapshots import OPERATING_CONDITIONS

# ISA pressure ratio P(H) / 101325 Pa: per piece [lo, hi] of H (m) the
# coefficients of x^0 .. x^d in x = (H - lo) / (hi - lo), least squares on
# 20001 points (Chebyshev fit, converted): degree 6 up to the tropopause,
# 7 above it. libfdi/src/fdi.c holds the same numbers (test_one_source).
TROPOSPHERE = (-1000.0, 11000.0)
TROPOSPHERE_COEF = (
    1.124392721496765,
    -1.56441370849323,
    0.8812502090060604,
    -0.25318412187171657,
    0.037802123963073135,
    -0.0025179224049311916,
    3.156742997130689e-05,
)
STRATOSPHERE = (11000.0, 20000.0)
STRATOSPHERE_COEF = (
    0.22336086575207004,
    -0.31699274499473357,
    0.22493296619202752,
    -0.10637475579856479,
    0.03761746188527187,
    -0.010420030569966583,
    0.0021655969775452246,
    -0.0002565237031001821,
)
T_REF_K = 288.15
RAM_COEF = 0.2  # (gamma - 1) / 2 for gamma = 1.4

# The measured columns the correction reads, in this order, and the
# variables the corrected references are functions of.
MEASURED = OPERATING_CONDITIONS
INPUTS = ("Mach", "Wf_corrected_kgps", "theta2")

# Per sensor how its reading is corrected: divided by sqrt(theta) (a shaft
# speed), by theta (a temperature) or by delta (a pressure). libfdi's
# generated tables carry these codes per sensor.
NONE, SQRT_THETA, THETA, DELTA = 0, 1, 2, 3
FACTOR_NAMES = ("none", "sqrt(theta)", "theta", "delta")


def sensor_factor(column: str) -> int:
    """The correction code of a sensor column, by its unit suffix."""
    if column.endswith("_rpm"):
        return SQRT_THETA
    if column.endswith("_K"):
        return THETA
    if column.endswith("_Pa"):
        return DELTA
    raise ValueError(f"{column}: no standard-day correction for this column")


def _horner(coef: tuple[float, ...], x: Any, real: type) -> Any:
    acc = real(coef[-1])
    for c in coef[-2::-1]:
        acc = acc * x + real(c)
    return acc


def pressure_ratio(h: Any, real: type) -> Any:
    """ISA static pressure ratio of pressure altitude ``h`` (m), in ``real``."""
    h = np.asarray(h, dtype=real)
    lo1, hi1 = TROPOSPHERE
    lo2, hi2 = STRATOSPHERE
    low = _horner(TROPOSPHERE_COEF, (h - real(lo1)) / real(hi1 - lo1), real)
    high = _horner(STRATOSPHERE_COEF, (h - real(lo2)) / real(hi2 - lo2), real)
    return np.where(h <= real(hi1), low, high).astype(real)


def standard_day(h: Any, mach: Any, tamb: Any, wf: Any, real: type) -> tuple[Any, Any, Any]:
    """(theta, delta, corrected fuel flow), in ``real``; the operations and
    their order are libfdi's."""
    m: Any = np.asarray(mach, dtype=real)
    ram = real(1.0) + real(RAM_COEF) * m * m
    theta = (np.asarray(tamb, dtype=real) * ram) / real(T_REF_K)
    ram35 = ram * ram * ram * np.sqrt(ram)
    delta = pressure_ratio(h, real) * ram35
    wfc = np.asarray(wf, dtype=real) / (delta * np.sqrt(theta))
    return theta, delta, wfc


def factors(theta: Any, delta: Any, real: type) -> tuple[Any, Any, Any, Any]:
    """Per correction code its divisor: (1, sqrt(theta), theta, delta)."""
    one: Any = np.ones_like(np.asarray(theta, dtype=real))
    return one, np.sqrt(np.asarray(theta, dtype=real)), theta, delta


def inputs_of(X: Any, real: type = np.float64) -> tuple[Any, Any, Any]:
    """From rows of ``MEASURED`` (rows x 4): the rows of ``INPUTS`` (rows x
    3), theta and delta."""
    X = np.asarray(X, dtype=real)
    theta, delta, wfc = standard_day(X[:, 0], X[:, 1], X[:, 2], X[:, 3], real)
    return np.column_stack([X[:, 1], wfc, theta]), theta, delta


def basis_rows(correction: str, sensors: Sequence[str], X: Any, Y: Any) -> tuple[Any, Any]:
    """The references' inputs and targets (float64) of rows X of
    ``MEASURED`` and readings Y (rows x sensors) under ``correction``
    ("none": as they are; "standard-day": ``INPUTS`` and corrected readings)."""
    if correction == "none":
        return X, Y
    Z, theta, delta = inputs_of(X)
    if not sensors:
        return Z, Y
    f = factors(theta, delta, np.float64)
    return Z, np.asarray(Y) / np.column_stack([f[sensor_factor(c)] for c in sensors])
