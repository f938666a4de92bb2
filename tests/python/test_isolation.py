"""Isolation: the index losses term by term, the threshold search, the tree
walk in the detector specification (step equal to run, bad snapshots change
nothing), the bundle's tree validation, and a small end-to-end run."""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import replace

import numpy as np
import pytest
from helpers import bundle, phase
from jetfdi import bundle as bundle_mod
from jetfdi import fault_effects, isolation_sets
from jetfdi.bundle import IsolationNode, NodeFigures, PhaseIsolation, Response
from jetfdi.detector import PhaseDetector, Status
from jetfdi.gp import kernel
from jetfdi.gp.primitives import OP_INDEX
from jetfdi.gp.tree import OP, PARAM, VAR
from jetfdi.methods.fault_tree import thresholds as isolation_thresholds
from jetfdi.methods.fault_tree import train as iso
from jetfdi.methods.fault_tree.part import Z_WORST
from jetfdi.model import ExplicitModel
from jetfdi.train_config import INDEX_SETTINGS, IsolationConfig


# ---- the losses ------------------------------------------------------------------------
def _groups() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # healthy {0, 2} (mean 1, var 1); A {4, 6} (mean 5, var 1); B {1, 3} (mean 2, var 1)
    f = np.array([0.0, 2.0, 4.0, 6.0, 1.0, 3.0])
    group = np.array([0, 0, 1, 1, 2, 2], dtype=np.int64)
    role = np.array([0, 1, 2], dtype=np.int64)
    return f, group, role


def test_thesis_loss_term_by_term() -> None:
    f, group, role = _groups()
    theta = np.array([3.0, 4.0])  # norm 5
    fit1 = 4.0  # |5 - 1|
    fit2 = 1.0 / (1.0 + kernel.EPS)  # 1 / |2 - 1|
    fit3 = 1.0 / (3.0 + kernel.EPS)  # 1 / (1 + 1 + 1)
    fit4 = 5.0 + 1.0 / (5.0 + kernel.EPS)  # a penalty: ||theta|| + 1/||theta||
    got = kernel.separation_loss(f, theta, group, role, kernel.THESIS)
    assert got == pytest.approx(-(fit1 + fit2 + fit3) + fit4, rel=1e-12)


def test_the_norm_penalty_is_smallest_at_unit_norm_not_rewarding_large_coefficients() -> None:
    f, group, role = _groups()
    losses = [
        kernel.separation_loss(f, np.array([n]), group, role, kernel.THESIS)
        for n in (0.1, 1.0, 10.0, 1000.0)
    ]
    assert losses[1] == min(losses) and losses[3] > losses[2] > losses[1]


def test_margin_loss_is_worst_b_minus_worst_a_over_pooled_spread_and_scale_free() -> None:
    f, group, role = _groups()
    got = kernel.separation_loss(f, np.zeros(0), group, role, kernel.MARGIN)
    assert got == pytest.approx((1.0 - 4.0) / 1.0)
    scaled = kernel.separation_loss(7.0 * f + 3.0, np.zeros(0), group, role, kernel.MARGIN)
    assert scaled == pytest.approx(got)


@pytest.mark.parametrize("kind", [kernel.THESIS, kernel.MARGIN])
def test_a_constant_or_non_finite_index_is_refused_by_both_losses(kind: int) -> None:
    _, group, role = _groups()
    assert math.isinf(kernel.separation_loss(np.full(6, 2.0), np.ones(1), group, role, kind))
    bad = np.array([0.0, 2.0, np.inf, 6.0, 1.0, 3.0])
    assert math.isinf(kernel.separation_loss(bad, np.ones(1), group, role, kind))


def test_guarded_inverses_never_divide_by_zero() -> None:
    # class B exactly at the healthy mean: fit2 = 1/EPS, finite
    f = np.array([0.0, 2.0, 4.0, 6.0, 0.0, 2.0])
    _, group, role = _groups()
    v = kernel.separation_loss(f, np.ones(1), group, role, kernel.THESIS)
    assert math.isfinite(v) and v < -1.0 / (2 * kernel.EPS)


# ---- the threshold search ------------------------------------------------------------
def test_threshold_where_the_worst_a_decreasing_meets_the_worst_b_increasing() -> None:
    # A responds 1.0 per %, B 0.1 per %, scatter 0: low_a = 10 - t, high_b = 0.1 t
    resp = {
        "LC_eff": Response(1.0, 0.0, 0.0),
        "HC_eff": Response(2.0, 0.0, 0.0),  # more sensitive: not the worst of A
        "LC_flow": Response(-0.1, 0.0, 0.0),  # sign does not matter: |R|
    }
    th = isolation_thresholds.threshold_search(resp, ("LC_eff", "HC_eff"), ("LC_flow",), window=1)
    t = 10.0 / 1.1  # 10 - t = 0.1 t
    assert th.separable
    assert th.meet_pct == pytest.approx(t, abs=0.011)
    assert th.threshold == pytest.approx(0.1 * t, abs=0.01)
    assert th.min_pct["LC_eff"] == pytest.approx(10 - t, abs=0.02)
    assert th.min_pct["HC_eff"] == pytest.approx((10 - t) / 2, abs=0.02)
    assert th.max_pct["LC_flow"] == pytest.approx(t, abs=0.06)  # 0.01 % grid, midpoint


def test_scatter_widens_the_worst_cases_and_a_window_narrows_them() -> None:
    resp = {"LC_eff": Response(1.0, 0.0, 1.0), "LC_flow": Response(0.1, 0.0, 1.0)}
    one = isolation_thresholds.threshold_search(resp, ("LC_eff",), ("LC_flow",), window=1)
    fifteen = isolation_thresholds.threshold_search(resp, ("LC_eff",), ("LC_flow",), window=15)
    assert one.min_pct["LC_eff"] > fifteen.min_pct["LC_eff"]  # type: ignore[operator]
    # threshold above the healthy band: a class-B fault at 0 % stays below it
    assert one.threshold > Z_WORST * 1.0


def test_a_node_that_cannot_separate_says_so() -> None:
    resp = {"LC_eff": Response(0.1, 0.0, 5.0), "LC_flow": Response(0.1, 0.0, 5.0)}
    th = isolation_thresholds.threshold_search(resp, ("LC_eff",), ("LC_flow",), window=1)
    assert not th.separable and th.min_pct["LC_eff"] is None


def test_response_fit_through_the_origin() -> None:
    s = np.repeat([1.0, 2.0, 4.0], 5)
    r = 0.5 * s + 0.02 * s**2
    fit = isolation_thresholds.fit_response(r, s, healthy_sd=0.01)
    assert fit.g1 == pytest.approx(0.5) and fit.g2 == pytest.approx(0.02)
    assert fit.sd == pytest.approx(0.01)  # never below the healthy scatter


# ---- the tree walk ---------------------------------------------------------------------
def _index(col: str, kind: str) -> ExplicitModel:
    if kind == "linear":  # F = col
        tree = ((OP, OP_INDEX["*"]), (PARAM, 0), (VAR, 0))
    else:  # F = 1 / col
        tree = ((OP, OP_INDEX["/"]), (PARAM, 0), (VAR, 0))
    return ExplicitModel((col,), (0.0,), (1.0,), tree, (1.0,))


def _tree(window: int = 3) -> PhaseIsolation:
    nodes = (
        IsolationNode(
            ("LC_eff",), ("LC_flow", "HC_eff"), _index("N1_rpm", "linear"), 0.0, 1.0, None, 1
        ),
        IsolationNode(("LC_flow",), ("HC_eff",), _index("N2_rpm", "inverse"), 0.0, 0.3, None, None),
    )
    return PhaseIsolation(
        "cruise",
        window,
        "margin",
        nodes,
        {"LC_eff": (1.0, None), "LC_flow": (1.0, None), "HC_eff": (1.0, 8.0)},
        {"training": "test"},
    )


def _snap(egt: float, n1: float, n2: float) -> dict[str, float]:
    return {"H_m": 0.2, "Mach": 0.5, "N1_rpm": n1, "N2_rpm": n2, "T_lpt_K": egt}


@pytest.mark.parametrize(
    ("n1", "n2", "fault", "path"),
    [(5.0, 1.0, "LC_eff", (0,)), (0.0, 1.0, "LC_flow", (0, 1)), (0.0, 10.0, "HC_eff", (0, 1))],
)
def test_walk_from_the_root_one_test_per_level(
    n1: float, n2: float, fault: str, path: tuple[int, ...]
) -> None:
    det = PhaseDetector(phase(windows=(1, 1)), _tree())
    st = det.new_state()
    for _ in range(4):
        r = det.step(st, _snap(901.0, 0.0, 10.0))
        assert r.status == Status.OK and not r.detected
    for k in range(3):
        r = det.step(st, _snap(990.0, n1, n2))
        assert r.detected and r.collected == k + 1
        assert (r.isolation is None) == (k < 2)
    assert r.isolation is not None
    assert r.isolation.fault == fault and r.isolation.path == path
    # latched: later snapshots change neither the fault nor the window
    r2 = det.step(st, _snap(901.0, 0.0, 10.0))
    assert r2.isolation == r.isolation and r2.collected == 3


def test_bad_snapshots_during_collection_change_nothing() -> None:
    det = PhaseDetector(phase(windows=(1, 1)), _tree())
    st = det.new_state()
    det.step(st, _snap(990.0, 5.0, 1.0))
    before = st.copy()
    bad_input = det.step(st, _snap(990.0, 5.0, math.nan))  # an index input
    assert bad_input.status == Status.INVALID_INPUT and st == before
    # 1 / 0 in node 1's index: the snapshot is not the isolation window's,
    # but detection takes it (neither part vetoes the other)
    pole = det.step(st, _snap(990.0, 5.0, 0.0))
    assert pole.status == Status.OK and pole.alarm and pole.collected == 1
    assert st.isolation == before.isolation and pole.statistic[0] is not None


def test_an_alarm_whose_isolation_is_refused_still_latches() -> None:
    """The first alarm with a fault index outside its domain: detected,
    and the isolation window starts with the next snapshot it accepts."""
    det = PhaseDetector(phase(windows=(1, 1)), _tree())
    st = det.new_state()
    first = det.step(st, _snap(990.0, 5.0, 0.0))
    assert first.status == Status.OK and first.alarm and first.detected
    assert first.collected == 0
    nxt = det.step(st, _snap(901.0, 5.0, 1.0))  # no alarm now: collected as detected
    assert nxt.detected and nxt.collected == 1


def test_run_equals_stepping_with_isolation() -> None:
    det = PhaseDetector(phase(windows=(1, 3)), _tree(window=4))
    rng = np.random.default_rng(3)
    n = 40
    egt = np.where(np.arange(n) >= 20, 990.0, 901.0)
    n1 = rng.uniform(0, 2, n)
    n2 = rng.uniform(0.5, 3, n)
    n2[22] = 0.0  # a pole while collecting: refused
    n1[25] = math.nan  # invalid
    cols = {
        "H_m": np.full(n, 0.2),
        "Mach": np.full(n, 0.5),
        "N1_rpm": n1,
        "N2_rpm": n2,
        "T_lpt_K": egt,
    }
    run = det.run(cols)
    st = det.new_state()
    stepped = [det.step(st, {c: float(v[i]) for c, v in cols.items()}) for i in range(n)]
    assert [int(s.status) for s in stepped] == run.status.tolist()
    assert run.detected_at == next(i for i, s in enumerate(stepped) if s.alarm)
    first_iso = next(i for i, s in enumerate(stepped) if s.isolation is not None)
    assert run.isolated_at == first_iso
    assert stepped[-1].isolation == run.isolation
    assert run.status[22] == Status.OK  # detection took it; isolation did not
    assert stepped[22].collected == stepped[21].collected


# ---- the bundle ------------------------------------------------------------------------
def test_bundle_round_trip_and_tree_validation() -> None:
    b = replace(bundle(phase()), isolation=(_tree(),))
    text = bundle_mod.dumps(b)
    back = bundle_mod.loads(text, "b.json")
    assert back.isolation == b.isolation

    def broken(change: object) -> str:
        obj = json.loads(text)
        change(obj["isolation"][0])  # type: ignore[operator]
        obj["content_sha256"] = hashlib.sha256(bundle_mod._canonical(obj).encode()).hexdigest()
        with pytest.raises(bundle_mod.BundleError) as e:
            bundle_mod.loads(json.dumps(obj), "b.json")
        return str(e.value)

    assert "child_b" in broken(lambda d: d["nodes"][0].update(child_b=0))  # back to the root
    assert "threshold" in broken(lambda d: d["nodes"][1].update(threshold=0.0))
    assert "leaf" in broken(lambda d: d["nodes"][0].update(child_b=None))
    assert "disjoint" in broken(lambda d: d["nodes"][1].update(class_b=["LC_flow"]))
    assert "isolable" in broken(lambda d: d["isolable"].pop("HC_eff"))
    assert "phase" in broken(lambda d: d.update(phase="takeoff"))  # no detector for it


# ---- training: bad input and a small end-to-end run ----------------------------------
def test_training_sets_need_two_faults_and_enough_rows() -> None:
    from jetfdi.snapshots import SnapshotTable

    sets = isolation_sets.simulated_sets("takeoff", n=12)
    cols = {
        c: np.concatenate([sets.healthy[c], sets.faulty["LC_eff"][c]])
        for c in isolation_sets.INPUTS
    }
    cols["severity_pct"] = np.r_[np.zeros(12), np.full(12, 3.0)]
    n = 24
    table = SnapshotTable(
        cols,
        np.array(["takeoff"] * n),
        np.array(["none"] * 12 + ["LC_eff"] * 12),
        tuple(f"x.csv:{i + 2}" for i in range(n)),
    )
    with pytest.raises(isolation_sets.IsolationError, match="at least two faults"):
        isolation_sets.table_sets(table, "takeoff", "x.csv")
    few = table.select(np.r_[np.ones(12, bool), np.arange(12) < 5])
    with pytest.raises(isolation_sets.IsolationError, match="LC_eff has 5 rows"):
        isolation_sets.table_sets(few, "takeoff", "x.csv")
    # the sets' source goes into the bundle: no file names (the hash would depend on them)
    both = {c: np.r_[v, v[12:] * 1.001] for c, v in cols.items()}  # not repeats: they count once
    faulty = np.array(["none"] * 12 + ["LC_eff"] * 12 + ["HC_eff"] * 12)
    two = SnapshotTable(both, np.array(["takeoff"] * 36), faulty, tuple(["x.csv:2"] * 36))
    src = isolation_sets.table_sets(two, "takeoff", "/some/where/x.csv").source
    assert src == "data: 12 healthy rows, 2 faults"


SMALL_GP = replace(
    INDEX_SETTINGS,
    population=20,
    newborns=40,
    generations=15,
    finetune_starts=3,
    finetune_iterations=300,
)


def test_small_end_to_end_isolation_isolates_well() -> None:
    """Four take-off faults, a small GP: trained, thresholded and walked
    through the specification on fresh sequences, it must isolate well."""
    from jetfdi.engine import Engine
    from jetfdi.methods.fault_tree import tree as fault_tree
    from jetfdi.simulation import columns_of

    faults = ("LC_eff", "HC_flow", "HT_eff", "LT_flow")
    sig = fault_effects.simulated_signatures("takeoff", n=40)
    idx = [sig.faults.index(f) for f in faults]
    C = fault_tree.counts(sig)[np.ix_(idx, idx)]
    tree = fault_tree.build_tree(faults, C)
    sets = isolation_sets.simulated_sets("takeoff", n=60)
    sets = replace(sets, faulty={f: sets.faulty[f] for f in faults})
    resp = isolation_sets.simulated_responses("takeoff", n=15, severities=(1.0, 3.0, 6.0, 10.0))
    cfg = IsolationConfig(settings=SMALL_GP, scheduler="serial")
    pi, notes = iso.train_phase(sets, tree, resp, cfg, {"training": "test"})
    assert len(pi.nodes) == 3
    for nd in pi.nodes:
        assert math.isfinite(nd.threshold) and nd.threshold > 0
        assert iso.constants_of(nd.index) <= 5
    # the tree walk alone on windows of 15 fresh snapshots at 4 %
    spec = PhaseDetector(phase(), pi)
    eng = Engine()
    correct = 0
    for k, f in enumerate(faults):
        for j in range(5):
            cols = columns_of(
                eng.generate(
                    "takeoff", 15, seed=900 + 10 * k + j, fault=f, severity_pct=4.0, noise=False
                )
            )
            means = [
                float(np.mean(isolation_thresholds.residual_rows(nd, cols))) for nd in pi.nodes
            ]
            correct += spec.walk(means).fault == f
    assert correct >= 17, (correct, notes, [nd.index.expression() for nd in pi.nodes])


def test_isolable_ranges_with_no_severity_left_are_not_isolable() -> None:
    """A fault whose path demands more than its class-B limit allows (min
    9.9 %, max 0.6 %) is not isolable, not a range from 9.9 to 0.6."""
    figures = NodeFigures(
        0.0, 5.0, {"LC_eff": 9.9, "LC_flow": 1.0}, {"LC_eff": 8.0, "LC_flow": 0.6}, True
    )
    root = IsolationNode(
        ("LC_eff",), ("LC_flow",), _index("N1_rpm", "linear"), 0.0, 1.0, None, 1, figures
    )
    leaf_figures = NodeFigures(0.0, 5.0, {"LC_flow": 2.0}, {"HC_eff": 5.0}, True)
    leaf = IsolationNode(
        ("LC_flow",), ("HC_eff",), _index("N2_rpm", "linear"), 0.0, 1.0, None, None, leaf_figures
    )
    ranges = isolation_thresholds.isolable_ranges([root, leaf])
    assert ranges["LC_eff"] == (9.9, None)
    assert ranges["LC_flow"][0] is None  # min 2.0 along its path, but at most 0.6 at the root


def test_an_index_with_absurd_values_is_refused() -> None:
    """|x|^55 on small data reached 1e57: refused like a pole, never shipped."""
    tree = ((OP, OP_INDEX["*"]), (PARAM, 0), (VAR, 0))
    huge = ExplicitModel(("N1_rpm",), (0.0,), (1.0,), tree, (1e12,))
    X = np.linspace(0.1, 1.0, 20)[:, None]
    assert "absurd" in (iso.screen(huge, X) or "")
    fine = ExplicitModel(("N1_rpm",), (0.0,), (1.0,), tree, (3.0,))
    assert iso.screen(fine, X) is None


def test_a_class_b_fault_at_the_threshold_when_healthy_is_not_isolable() -> None:
    """The threshold is never below the healthy worst case of any fault, so
    the class-B fault that sets it reaches it at 0 %: isolable up to no
    severity, never 'up to 10 %' (found by a new user: HT_flow 1.13-8.33)."""
    resp = {
        "LC_eff": Response(1.0, 0.0, 0.1),
        "LC_flow": Response(0.0, 0.0, 2.0),  # flat, wide: its healthy band sets the threshold
    }
    th = isolation_thresholds.threshold_search(resp, ("LC_eff",), ("LC_flow",), window=1)
    assert th.threshold == pytest.approx(Z_WORST * 2.0)
    assert th.max_pct["LC_flow"] == 0.0
    leaf = IsolationNode(
        ("LC_eff",),
        ("LC_flow",),
        _index("N1_rpm", "linear"),
        0.0,
        th.threshold,
        None,
        None,
        NodeFigures(2.0, th.meet_pct, th.min_pct, th.max_pct, th.separable),
    )
    assert isolation_thresholds.isolable_ranges([leaf])["LC_flow"][0] is None


def test_a_fault_whose_rows_copy_healthy_ones_is_not_isolable() -> None:
    """A class-B node claims "stays below the threshold" for a fault that
    moves nothing, so a fault whose rows copy healthy ones would be "isolable
    0-10 %", and one at 1e-12 % would get a response of noise / 1e-12 that
    sets the threshold. Neither moves the residual beyond chance: no
    response, not isolable, with a note; a fault that moves N1 isolates."""
    rng = np.random.default_rng(3)
    n = 60
    healthy_n1 = 1.0 + 0.01 * rng.standard_normal(n)
    sev = np.tile([2.0, 4.0, 6.0], n // 3)

    def rows(n1: np.ndarray) -> dict[str, np.ndarray]:
        return {"N1_rpm": n1, "N2_rpm": np.ones(n)}

    sets = isolation_sets.TrainingSets(
        "cruise",
        rows(healthy_n1),
        {
            "LC_eff": rows(healthy_n1 + 0.02 * sev),  # moves N1 by 2 % per %
            "LC_flow": rows(healthy_n1.copy()),  # the healthy rows again
            "HC_eff": rows(1.0 + 0.01 * rng.standard_normal(n)),  # fresh healthy rows
        },
        {"LC_eff": sev, "LC_flow": sev, "HC_eff": np.full(n, 1e-12)},
        "test",
    )
    leaf = IsolationNode(
        ("LC_eff",), ("LC_flow", "HC_eff"), _index("N1_rpm", "linear"), 0.0, 1.0, None, None
    )
    leaf, _ = isolation_thresholds.threshold_node(leaf, sets.healthy, sets, 3, "cruise R1")
    assert leaf.figures is not None
    resp = leaf.figures.responses
    assert (resp["LC_flow"].g1, resp["HC_eff"].g1) == (0.0, 0.0)
    assert resp["LC_eff"].g1 == pytest.approx(0.02, rel=0.1)
    assert isolation_thresholds.unseen_faults([leaf]) == ("LC_flow", "HC_eff")
    notes = isolation_thresholds.unseen_notes("cruise", [leaf])
    assert len(notes) == 2 and all("not isolable" in m for m in notes)
    ranges = isolation_thresholds.isolable_ranges([leaf])
    assert ranges["LC_flow"][0] is None and ranges["HC_eff"][0] is None
    lo = ranges["LC_eff"][0]
    assert lo is not None and lo < 2.0  # 2 % of N1 per % against a 1 % scatter, window 3
