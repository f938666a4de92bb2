"""The fault tree from signature correlation (thesis 4.2.1)."""

from __future__ import annotations

import numpy as np
import pytest
from jetfdi import fault_effects
from jetfdi.cli import main
from jetfdi.engine import Engine
from jetfdi.methods.fault_tree import tree as ft
from jetfdi.simulation import columns_of
from jetfdi.snapshots import FAULTS, NUMERIC, SnapshotTable


def _synthetic() -> ft.Signatures:
    """Faults 0-3 share one signature shape, faults 4-7 another."""
    rng = np.random.default_rng(0)
    shapes = [rng.normal(0, 1, 50) for _ in range(2)]
    changes = {}
    for i, f in enumerate(FAULTS[1:]):
        base = shapes[0] if i < 4 else shapes[1]
        changes[f] = {v: base * (1 + i) + rng.normal(0, 0.05, 50) for v in ft.MEASURED_SENSORS}
    return fault_effects.Signatures(FAULTS[1:], changes, "synthetic")


def test_counts_and_a_balanced_tree_that_keeps_look_alikes_together() -> None:
    sig = _synthetic()
    C = ft.counts(sig)
    assert np.array_equal(C, C.T) and (np.diag(C) == len(ft.MEASURED_SENSORS)).all()
    assert C[0, 1] == 10 and C[0, 4] == 0
    nodes = ft.build_tree(sig.faults, C)
    assert len(nodes) == 7  # seven residuals for eight faults
    assert set(nodes[0].a) == set(FAULTS[1:5]) and set(nodes[0].b) == set(FAULTS[5:])
    sizes = [(len(n.a), len(n.b)) for n in nodes]
    assert sizes == [(4, 4), (2, 2), (2, 2), (1, 1), (1, 1), (1, 1), (1, 1)]
    assert nodes[0].child_a == 1 and nodes[0].child_b == 2
    for nd in nodes:  # each node splits exactly the class its parent handed it
        assert sorted(nd.a + nd.b) == sorted(nd.faults) and not set(nd.a) & set(nd.b)
        for child, part in ((nd.child_a, nd.a), (nd.child_b, nd.b)):
            assert (child is None) == (len(part) == 1)
            assert child is None or nodes[child].faults == part
    leaves = [part[0] for nd in nodes for part in (nd.a, nd.b) if len(part) == 1]
    assert sorted(leaves) == sorted(FAULTS[1:])  # every fault isolable, once
    assert ft.describe(nodes).splitlines()[0].startswith("R1: {LC_eff, LC_flow, HC_eff, HC_flow}")


def test_correlation_matches_numpy() -> None:
    sig = fault_effects.simulated_signatures("takeoff", n=60)
    C = ft.correlation(sig, "N1_rpm")
    M = np.array([sig.changes[f]["N1_rpm"] for f in sig.faults])
    np.testing.assert_allclose(C, np.corrcoef(M), atol=1e-12)


def test_rows_without_healthy_twins_give_the_same_root_split() -> None:
    """Flight records have no healthy twin: the regression reference must
    find the split the exact simulator twins give."""
    eng = Engine()
    cols: dict[str, list[np.ndarray]] = {c: [] for c in NUMERIC}
    fault = []
    for k, f in enumerate(FAULTS):
        kw = {} if f == "none" else {"fault": f, "severity_pct": 2.0}
        c = columns_of(eng.generate("takeoff", 150, seed=50 + k, noise=False, **kw))
        for n in NUMERIC:
            cols[n].append(c.get(n, np.full(150, 0.0 if f == "none" else 2.0)))
        fault += [f] * 150
    n = len(fault)
    table = SnapshotTable(
        {k: np.concatenate(v) for k, v in cols.items()},
        np.array(["takeoff"] * n),
        np.array(fault),
        ("x",) * n,
    )
    by_rows = fault_effects.table_signatures(table, "takeoff")
    twins = fault_effects.simulated_signatures("takeoff")
    assert by_rows.source == "healthy regression"
    r1 = ft.build_tree(by_rows.faults, ft.counts(by_rows))[0]
    t1 = ft.build_tree(twins.faults, ft.counts(twins))[0]
    assert {frozenset(r1.a), frozenset(r1.b)} == {frozenset(t1.a), frozenset(t1.b)}
    with pytest.raises(ValueError, match="at least two faults"):
        fault_effects.table_signatures(
            table.select(np.isin(table.fault, ["none", "HT_eff"])), "takeoff"
        )


def test_cli(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fault-tree", "--phase", "takeoff", "--json"]) == 0
    import json

    doc = json.loads(capsys.readouterr().out)
    assert len(doc["nodes"]) == 7 and doc["source"] == "simulator twins"
    assert main(["fault-tree", "--phase", "takeoff", "--threshold", "1.5"]) == 1
    assert "--threshold 1.5" in capsys.readouterr().err
