"""The fault-isolation figures (thesis Figs. 4.5-4.19) on a small bundle
built here: a take-off tree of three faults from a tiny GP run and a
one-input detection model fitted to healthy simulated flights. Behaviour,
not pixels: which files, what the titles say, how many panels."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import FIT
from jetfdi import fault_effects, isolation_sets, plots
from jetfdi.bundle import (
    Bundle,
    Calibration,
    Envelope,
    PhaseDetection,
    RegimeModel,
    TrainingRecord,
    VariantDetector,
)
from jetfdi.calibration import Budget
from jetfdi.gp.primitives import OP_INDEX
from jetfdi.gp.tree import OP, PARAM, VAR
from jetfdi.methods.fault_tree import train as iso
from jetfdi.methods.fault_tree import tree as fault_tree
from jetfdi.model import ExplicitModel
from jetfdi.regimes import Bound, Regime
from jetfdi.snapshots import EGT
from jetfdi.train_config import INDEX_SETTINGS, IsolationConfig

FAULTS = ("LC_flow", "HT_eff", "LC_eff")  # both scenario faults and one more
TINY_GP = replace(INDEX_SETTINGS, population=20, newborns=20, generations=5, candidates=5)
PNG = b"\x89PNG\r\n\x1a\n"


def _detection(threshold: float) -> PhaseDetection:
    """EGT = p0 + p1 * N1 + p2 * N2 (normalised on the healthy range), fitted
    by least squares to healthy take-off flights, scale = the residual
    spread: both scenario faults move EGT away from it."""
    from jetfdi.engine import Engine
    from jetfdi.simulation import columns_of

    h = columns_of(Engine().generate("takeoff", 200, seed=3, noise=False))
    inputs = ("N1_rpm", "N2_rpm")
    X = np.column_stack([h[c] for c in inputs])
    lo, hi = X.min(axis=0), X.max(axis=0)
    A = np.column_stack([np.ones(len(X)), (X - lo) / (hi - lo)])
    p = np.linalg.lstsq(A, h[EGT], rcond=None)[0]
    plus, times = (OP, OP_INDEX["+"]), (OP, OP_INDEX["*"])
    tree = (plus, (PARAM, 0), plus, times, (PARAM, 1), (VAR, 0), times, (PARAM, 2), (VAR, 1))
    model = ExplicitModel(inputs, tuple(lo), tuple(hi), tree, tuple(float(v) for v in p))
    scale = float(np.std(h[EGT] - model.predict(X)))
    variant = VariantDetector(
        "internal", 1, threshold, FIT, (RegimeModel(Regime("all"), model, scale, FIT),)
    )
    env = Envelope((Bound("H_m", -1e4, 1e5), Bound("Mach", 0.0, 1.0)), 0.05)
    return PhaseDetection("takeoff", env, "any", (variant,))


@pytest.fixture(scope="module")
def small_bundle() -> Bundle:
    sig = fault_effects.simulated_signatures("takeoff", n=20)
    idx = [sig.faults.index(f) for f in FAULTS]
    tree = fault_tree.build_tree(FAULTS, fault_tree.counts(sig)[np.ix_(idx, idx)])
    sets = isolation_sets.simulated_sets("takeoff", n=60)
    sets = replace(sets, faulty={f: sets.faulty[f] for f in FAULTS})
    resp = isolation_sets.simulated_responses("takeoff", n=10, severities=(1.0, 3.0, 6.0))
    cfg = IsolationConfig(settings=TINY_GP, scheduler="serial")
    pi, _ = iso.train_phase(sets, tree, resp, cfg, {"training": "test"})
    return Bundle(
        Calibration(Budget(), "simulator", "none", "reference"),
        (_detection(5.0),),
        TrainingRecord(seed=0),
        isolation=(pi,),
    )


@pytest.fixture
def saved(monkeypatch: pytest.MonkeyPatch) -> list[dict[str, Any]]:
    """Every figure as it is saved: its title, file and number of panels."""
    seen: list[dict[str, Any]] = []
    save = plots._save

    def spy(fig: Any, axes: Any, title: str, path: Path) -> Path:
        seen.append({"title": title, "path": path, "panels": len(fig.axes)})
        return save(fig, axes, title, path)

    monkeypatch.setattr(plots, "_save", spy)
    return seen


def _is_png(p: Path) -> bool:
    return p.is_file() and p.stat().st_size > 1000 and p.read_bytes()[:8] == PNG


def test_every_figure_is_written_with_the_thesis_names(
    small_bundle: Bundle, saved: list[dict[str, Any]], tmp_path: Path
) -> None:
    out = tmp_path / "figs"  # created by the functions
    paths = plots.isolation_figures(small_bundle, out)
    names = [p.name for p in paths]
    n_nodes = len(small_bundle.isolation[0].nodes)
    assert n_nodes == 2
    assert names == [
        "isolation_scenario_takeoff_LC_flow_2.png",
        "isolation_scenario_takeoff_HT_eff_0.5.png",
        *(f"isolation_R{i + 1}_takeoff.png" for i in range(n_nodes)),
    ]
    assert all(_is_png(p) and p.parent == out for p in paths)
    assert [s["path"] for s in saved] == paths
    # the responses: one panel per node, its classes in the title
    for i, (s, nd) in enumerate(zip(saved[2:], small_bundle.isolation[0].nodes, strict=True)):
        assert s["panels"] == 1
        assert f"R{i + 1}: {', '.join(nd.a)} vs {', '.join(nd.b)}" in s["title"]


def test_scenarios_show_the_walked_path_and_the_outcome(
    small_bundle: Bundle, saved: list[dict[str, Any]], tmp_path: Path
) -> None:
    from jetfdi.isolation_evaluation import IsoStudyConfig, residual_traces

    paths = plots.isolation_scenarios(small_bundle, tmp_path)
    assert len(paths) == len(saved) == 2
    cfg = IsoStudyConfig(phases=("takeoff",), noise=False)
    for k, ((fault, sev), s) in enumerate(zip(plots.ISOLATION_SCENARIOS, saved, strict=True)):
        seed = plots._iso_seed(plots.SCENARIO_SEED, "takeoff", k)
        run = residual_traces(small_bundle, "takeoff", fault, sev, cfg, seed)["run"]
        assert (
            run.detected_at is not None and run.isolation is not None
        )  # the EGT shift alarms in time
        assert s["title"].startswith(f"takeoff: {fault} {sev:g} % from snapshot 50 of 100")
        assert s["title"].endswith(f"-> isolated {run.isolation.fault}")
        assert s["panels"] == 1 + len(run.isolation.path)  # statistic + each visited node


def test_a_run_that_never_alarms_is_missed_and_shows_the_root_only(
    small_bundle: Bundle, saved: list[dict[str, Any]], tmp_path: Path
) -> None:
    deaf = replace(small_bundle, phases=(_detection(1e9),))
    paths = plots.isolation_scenarios(deaf, tmp_path)
    assert len(paths) == 2 and all(_is_png(p) for p in paths)
    for s in saved:
        assert s["title"].endswith("-> missed (no alarm)")
        assert s["panels"] == 2


def test_phases_without_isolation_are_skipped_and_figures_are_reproducible(
    small_bundle: Bundle, tmp_path: Path
) -> None:
    cruise = replace(_detection(5.0), phase="cruise")
    both = replace(small_bundle, phases=(*small_bundle.phases, cruise))
    first = plots.isolation_scenarios(both, tmp_path / "a")
    again = plots.isolation_scenarios(both, tmp_path / "b")
    assert all("takeoff" in p.name for p in first)
    assert [p.read_bytes() for p in first] == [p.read_bytes() for p in again]
    assert plots.isolation_figures(replace(small_bundle, isolation=()), tmp_path / "c") == []


def test_a_figure_never_writes_through_a_symlink(tmp_path: Path) -> None:
    """A figure's path that is a symlink to an input is refused, the input untouched."""
    data = tmp_path / "in.csv"
    data.write_text("phase\n")
    link = tmp_path / "takeoff_files.png"
    link.symlink_to(data)
    fig = plots._plt().figure()
    with pytest.raises(OSError, match="symbolic link"):
        plots._write(fig, link, 50)
    assert data.read_text() == "phase\n"
    assert (
        plots._write(plots._plt().figure(), tmp_path / "new.png", 50).read_bytes()[:4] == b"\x89PNG"
    )
