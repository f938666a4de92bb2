"""Any bytes given to the CSV reader or the bundle loader are read or refused
with one clear line naming the file (issue 17): property tests, from random
bytes to near-valid inputs with one cell or field replaced (with the bundle
hash recomputed, so the field validation and the self-test are reached)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from jetfdi import bundle
from jetfdi.bundle import BundleError
from jetfdi.snapshots import REQUIRED, SnapshotError, read_csv

DATA = Path(__file__).resolve().parents[1] / "data"
SETTINGS = settings(
    max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
ROW = "takeoff,500,0.5,298,1.8,4000,9500,330,150000,700,2500000,1300,600000,900,120000,none,0"
CELLS = st.one_of(
    st.text(max_size=12),
    st.sampled_from(["nan", "inf", "-inf", "1e300", "-0", "", " ", "1,2", '"x"', "0x10"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)


def _one_line(msg: str, where: str) -> None:
    assert "\n" not in msg.strip() and msg.startswith(where), msg


@SETTINGS
@given(st.binary(max_size=400))
def test_any_bytes_are_a_table_or_one_line(tmp_path: Path, raw: bytes) -> None:
    p = tmp_path / "any.csv"
    p.write_bytes(raw)
    try:
        read_csv([p])
    except SnapshotError as exc:
        _one_line(str(exc), str(p))


@SETTINGS
@given(st.integers(0, len(REQUIRED) - 1), CELLS, st.integers(1, 3))
def test_a_bad_cell_is_named_by_file_line_and_column(
    tmp_path: Path, col: int, cell: str, rows: int
) -> None:
    header = ",".join(REQUIRED)
    body = [ROW.split(",") for _ in range(rows)]
    body[-1][col] = cell
    p = tmp_path / "cell.csv"
    p.write_text(header + "\n" + "\n".join(",".join(r) for r in body) + "\n")
    try:
        read_csv([p])
    except SnapshotError as exc:
        _one_line(str(exc), str(p))


@SETTINGS
@given(st.binary(max_size=300))
def test_any_bytes_are_a_bundle_or_one_line(raw: bytes) -> None:
    try:
        bundle.loads(raw.decode("utf-8", "replace"), "any.json")
    except BundleError as exc:
        _one_line(str(exc), "any.json")


def _paths(obj: Any, at: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value in a JSON document."""
    out = [at]
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, (*at, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += _paths(v, (*at, i))
    return out


RV = json.loads((DATA / "bundle_rv_small.json").read_text())
RV_PATHS = [p for p in _paths(RV) if p and p[0] != "content_sha256"]
JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**6), 10**6) | st.floats()
    | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3)
    ),
    max_leaves=6,
)  # fmt: skip


@pytest.mark.parametrize("seed_file", ["bundle_rv_small.json"])
@SETTINGS
@given(st.integers(0, len(RV_PATHS) - 1), JSON_VALUES)
def test_a_field_replaced_is_loaded_or_named(seed_file: str, which: int, value: Any) -> None:
    obj = json.loads((DATA / seed_file).read_text())
    path = RV_PATHS[which]
    node = obj
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    obj["content_sha256"] = hashlib.sha256(bundle._canonical(obj).encode()).hexdigest()
    try:
        bundle.loads(json.dumps(obj), "edited.json")
    except BundleError as exc:
        _one_line(str(exc), "edited.json")
