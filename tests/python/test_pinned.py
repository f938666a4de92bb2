"""Decisions and constants that a plausible slip would change and no other
test would notice (issue 17's mutation survivors): the alarm is strictly
above the threshold, VALUE_LIMIT is the C's, literals read back exactly,
the bundle's keys are sorted, a CSV without its phase or fault column is
refused."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from helpers import phase
from hypothesis import given, settings
from hypothesis import strategies as st
from jetfdi import bundle
from jetfdi.detector import PhaseDetector
from jetfdi.methods.egt_models.spec import window_decisions
from jetfdi.snapshots import REQUIRED, SnapshotError, read_csv
from jetfdi.status import VALUE_LIMIT
from jetfdi_codegen.c_expr import literal

ROOT = Path(__file__).resolve().parents[2]


def test_the_alarm_is_strictly_above_the_threshold() -> None:
    """A statistic exactly at its threshold does not alarm, a hair above does
    (step and the vectorised run alike)."""
    det = PhaseDetector(phase(windows=(1, 1), thresholds=(1.0, 1.0), scales=(2.0, 2.0)))
    snap = {"H_m": 0.0, "Mach": 0.5, "N1_rpm": 0.0}
    at = det.step(det.new_state(), {**snap, "T_lpt_K": 900.0 + 2.0})  # z = 2 K / 2 K = 1
    assert at.statistic[0] == 1.0 and not at.variant_alarm[0]
    above = det.step(det.new_state(), {**snap, "T_lpt_K": 900.0 + 2.0 * (1.0 + 1e-9)})
    assert above.variant_alarm[0]
    _, alarm = window_decisions(np.array([1.0, -1.0, 1.0 + 1e-12]), np.ones(3, bool), 1, 1.0)
    assert alarm.tolist() == [False, False, True]


def test_value_limit_is_the_runtimes() -> None:
    assert VALUE_LIMIT == 1e6
    h = (ROOT / "libfdi" / "include" / "fdi.h").read_text()
    assert "#define FDI_VALUE_LIMIT FDI_K(1.0e6f, 1.0e6)" in h


@settings(max_examples=300, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False, width=64))
def test_a_literal_reads_back_as_the_value_in_both_precisions(v: float) -> None:
    m = re.fullmatch(r"FDI_K\((.+)f, (.+)\)", literal(v))
    if m is None:  # beyond float's range: the header requires FDI_DOUBLE
        assert "INFINITY" in literal(v)
        return
    assert float(m.group(2)) == v
    assert np.float32(float(m.group(1))) == np.float32(v)


def test_the_bundle_is_written_with_sorted_keys() -> None:
    text = bundle.dumps(bundle.load(ROOT / "tests" / "data" / "bundle_rv_small.json"))

    def sorted_everywhere(o: object) -> bool:
        if isinstance(o, dict):
            return list(o) == sorted(o) and all(sorted_everywhere(v) for v in o.values())
        if isinstance(o, list):
            return all(sorted_everywhere(v) for v in o)
        return True

    assert sorted_everywhere(json.loads(text))


@pytest.mark.parametrize("column", ["phase", "fault"])
def test_a_csv_without_phase_or_fault_is_refused(tmp_path: Path, column: str) -> None:
    cols = [c for c in REQUIRED if c != column]
    p = tmp_path / "x.csv"
    p.write_text(",".join(cols) + "\n" + ",".join("1" for _ in cols) + "\n")
    with pytest.raises(SnapshotError, match=rf"{p}:1: .*{column}"):
        read_csv([p])


def test_the_residual_vector_alarm_is_strictly_above_its_threshold(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A whitened residual whose statistic is exactly the threshold (window 1,
    |u|^2 = 4 = threshold) does not alarm; a hair above does."""
    from dataclasses import replace

    from jetfdi.methods.residual_vector.spec import ResidualVectorSpec

    b = bundle.load(ROOT / "tests" / "data" / "bundle_rv_small.json")
    part = replace(b.phase("takeoff"), window=1, threshold=4.0)
    spec = ResidualVectorSpec(part)  # type: ignore[arg-type]
    for u0, alarms in ((2.0, False), (2.0 + 1e-12, True)):
        u = [u0] + [0.0] * (spec.n - 1)
        monkeypatch.setattr(spec, "whitened", lambda x, k, u=u: u)
        d = spec.decide(spec.new_state(), {}, 0)
        assert d is not None and d.alarm is alarms, (u0, d)
    u_rows = np.array([[2.0, 2.0 + 1e-12]] + [[0.0, 0.0]] * (spec.n - 1))
    alarm = spec.decisions(u_rows, np.ones(2, bool))[2]
    assert alarm.tolist() == [False, True]


def test_a_constant_column_normalises_to_zero_not_nan() -> None:
    """span's guard: an input constant over the training rows has span 1."""
    from jetfdi.normalisation import normalise, span

    lo, hi = np.array([1.0, 2.0]), np.array([1.0, 3.0])
    assert span(lo, hi).tolist() == [1.0, 1.0]
    assert normalise(np.array([[1.0, 2.5]]), lo, hi).tolist() == [[0.0, 0.5]]
