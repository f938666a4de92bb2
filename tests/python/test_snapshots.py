"""Snapshot CSV reading: every kind of bad input names file, line and column."""

from __future__ import annotations

from pathlib import Path

import pytest
from jetfdi.outputs import atomic_write_text
from jetfdi.snapshots import SnapshotError, read_csv

HEADER = (
    "phase,H_m,Mach,Tamb_K,Wf_kgps,N1_rpm,N2_rpm,T_lpc_K,P_lpc_Pa,T_hpc_K,P_hpc_Pa,"
    "T_hpt_K,P_hpt_Pa,T_lpt_K,P_lpt_Pa,fault,severity_pct"
)
ROW = "takeoff,500,0.5,298,1.8,3400,10100,340,170000,790,2700000,1190,690000,940,240000,none,0"


def write(tmp_path: Path, text: str, name: str = "d.csv") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_reads_the_contract_in_any_column_order_with_extras(tmp_path: Path) -> None:
    cols = HEADER.split(",")
    vals = ROW.split(",")
    order = list(reversed(range(len(cols))))
    text = ",".join([cols[i] for i in order] + ["flight"]) + "\n"
    text += ",".join([vals[i] for i in order] + ["7"]) + "\n"
    t = read_csv([write(tmp_path, text)])
    assert len(t) == 1
    assert t.columns["T_lpt_K"][0] == 940.0 and t.phase[0] == "takeoff"


@pytest.mark.parametrize(
    ("text", "where"),
    [
        (HEADER.replace(",P_hpc_Pa", "") + "\n", ":1: missing column(s) P_hpc_Pa"),
        (
            HEADER + "\n" + ROW.replace("0.5", "fast") + "\n",
            ":2:Mach: not a number: 'fast'",
        ),
        (
            HEADER + "\n" + ROW + "\n" + ROW.replace("940", "nan") + "\n",
            ":3:T_lpt_K: nan is not a finite",
        ),
        (
            HEADER + "\n" + ROW.replace("none,0", "XC_eff,2") + "\n",
            ":2:fault: unknown fault label 'XC_eff'",
        ),
        (
            HEADER + "\n" + ROW.replace("takeoff", "landing") + "\n",
            ":2:phase: unknown phase 'landing'",
        ),
        (
            HEADER + "\n" + ROW.replace("none,0", "none,3") + "\n",
            ":2:severity_pct: must be 0",
        ),
        (HEADER + "\n" + ROW + ",5\n", ":2: 18 fields, the header has 17"),
        ("", ":1: empty file"),
    ],
)
def test_bad_input_names_file_line_column(tmp_path: Path, text: str, where: str) -> None:
    p = write(tmp_path, text)
    with pytest.raises(SnapshotError) as exc:
        read_csv([p])
    assert str(exc.value).startswith(str(p))
    assert where in str(exc.value)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(SnapshotError, match="cannot open"):
        read_csv([tmp_path / "nope.csv"])


def test_atomic_write_leaves_no_partial_file(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    atomic_write_text(target, "old")

    with pytest.raises(TypeError):  # the write fails half way: the old file stays
        atomic_write_text(target, 12345)  # type: ignore[arg-type]
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]
