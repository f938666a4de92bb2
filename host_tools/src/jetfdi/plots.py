"""Figures for people who would rather look than read: model EGT against
simulator EGT (thesis Figs. 3.3-3.9), residuals with the threshold on a
healthy and a faulty sequence (Figs. 3.11-3.22), and the training-count
study (Fig. 3.10); for isolation, each node's smoothed residual per fault
(Figs. 4.5-4.11) and the two scenarios walked through the tree (Figs.
4.12-4.19). Written as PNG with matplotlib's Agg backend."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from jetfdi.bundle import Bundle, DetectionPart, IsolationPart
from jetfdi.detector import PhaseDetector, Run
from jetfdi.outputs import check_output_path
from jetfdi.simulation import columns_of
from jetfdi.snapshots import EGT, FAULTS, SnapshotTable
from jetfdi.studies import min_detectable_pct


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def model_vs_simulator(bundle: Bundle, phase: str, out: Path, engine: str, seed: int = 7) -> Path:
    from jetfdi.engine import Engine

    plt = _plt()
    batch = Engine(engine).generate(phase, 100, seed=seed, noise=False)
    cols = columns_of(batch)
    ph = bundle.phase(phase)
    assert ph is not None
    run = PhaseDetector(ph).run(cols)
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    egt = cols[EGT]
    ax[0].plot(egt, "k.-", lw=0.8, label="simulator EGT")
    for j, (variant, style) in enumerate(zip(run.variants, ("C0x", "C1+"), strict=False)):
        r = run.residual_K[j]
        ax[0].plot(egt - r, style, ms=5, label=f"GP model ({variant})")
        ax[1].plot(-r, style + "-", lw=0.6, ms=4, label=f"model - simulator ({variant})")
    ax[0].set_ylabel("EGT [K]")
    ax[1].set_ylabel("error [K]")
    ax[1].set_xlabel("flight")
    ax[0].legend(fontsize=8)
    ax[1].legend(fontsize=8)
    ax[0].set_title(f"{phase}: GP model EGT vs simulator EGT (100 new flights, no noise)")
    fig.tight_layout()
    return _write(fig, out / f"{phase}_model_vs_simulator.png", 110)


def residual_sequences(
    bundle: Bundle,
    phase: str,
    faults: dict[str, float],
    noise: bool,
    out: Path,
    engine: str,
    seed: int = 11,
) -> Path:
    """One panel per fault at the given severity: each variant's statistic
    (the window mean of residual / regime scale) against its threshold, as
    the detector specification computes them."""
    from jetfdi.engine import Engine

    plt = _plt()
    eng = Engine(engine)
    ph = bundle.phase(phase)
    assert ph is not None
    det = PhaseDetector(ph)
    n = len(faults)
    fig, axes = plt.subplots((n + 1) // 2, 2, figsize=(11, 2.2 * ((n + 1) // 2)), sharex=True)
    for ax, (fault, sev) in zip(np.ravel(axes), faults.items(), strict=False):
        b = eng.generate(
            phase, 100, seed=seed, fault=fault, severity_pct=sev, noise=noise, onset=50
        )
        _statistics_panel(ax, det, det.run(columns_of(b)), 50, f"{fault} {sev:g} %")
    title = (
        f"{phase}: detection statistics in units of their thresholds (window {det.windows[0]}); "
        f"fault from flight 50{', sensor noise' if noise else ''}"
    )
    return _save(fig, axes, title, out / f"{phase}_{'noisy' if noise else 'clean'}_residuals.png")


def _statistics_panel(ax: Any, det: PhaseDetector, run: Any, onset: int | None, title: str) -> None:
    """Each variant's statistic over its threshold (alarm beyond +-1)."""
    for j, v in enumerate(run.variants):
        ax.plot(run.statistic[j] / det.thresholds[j], f"C{j}-", lw=0.9, label=v)
    ax.axhline(1.0, color="C3", lw=0.8)
    ax.axhline(-1.0, color="C3", lw=0.8)
    if onset is not None:
        ax.axvline(onset, color="k", ls=":", lw=0.8)
    ax.set_title(title, fontsize=9)
    ax.set_ylabel("statistic / threshold", fontsize=7)
    ax.tick_params(labelsize=8)


def _save(fig: Any, axes: Any, title: str, path: Path) -> Path:
    np.ravel(axes)[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _write(fig, path, 100)


def _write(fig: Any, path: Path, dpi: int) -> Path:
    """A figure written as every output is: never through a symlink or over
    a special file, atomically (a temporary file renamed)."""
    check_output_path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        fig.savefig(tmp, dpi=dpi, format="png")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
        _plt().close(fig)
    return path


def training_count(report: dict[str, Any], out: Path) -> Path | None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    any_line = False
    for phase, ph in report["phases"].items():
        for name, d in ph.get("detectors", {}).items():
            tc = d.get("training_count")
            if tc:
                ax.plot(
                    [t["n"] for t in tc],
                    [t["mean_abs_error_K"] for t in tc],
                    "o-",
                    label=f"{phase} {name}",
                )
                any_line = True
    if not any_line:
        plt.close(fig)
        return None
    ax.set_xlabel("snapshots used to fit the constants")
    ax.set_ylabel("mean |EGT error| on the rest [K]")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_title("training-point count (thesis Fig. 3.10)")
    fig.tight_layout()
    return _write(fig, out / "training_count.png", 110)


def detection_delay(ph: dict[str, Any], phase: str, out: Path) -> Path | None:
    """Per fault, the median delay from onset to alarm (snapshots) against
    severity, of each detector and beside the oracles (the simulated
    study's ``delays``); a severity where some sequences went unnoticed is
    drawn hollow."""
    faults = {f: res for f, res in ph["faults"].items() if any("delays" in d for d in res.values())}
    if not faults:
        return None
    plt = _plt()
    from matplotlib import ticker

    n = len(faults)
    cols = min(4, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    for ax, (f, res) in zip(np.ravel(axes), faults.items(), strict=False):
        for name, d in res.items():
            pts = sorted((float(k), v) for k, v in d.get("delays", {}).items())
            pts = [(k, v) for k, v in pts if v["delay_median"] is not None]
            if not pts:
                continue
            x = [k for k, _ in pts]
            y = [v["delay_median"] for _, v in pts]
            line = ax.plot(x, y, "-", label=name, lw=1.2)[0]
            full = [v["detected"] == v["sequences"] for _, v in pts]
            ax.scatter(
                x, y, s=14, color=line.get_color(),
                facecolors=[line.get_color() if k else "none" for k in full],
            )  # fmt: skip
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(ticker.FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(ticker.NullFormatter())
        ax.set_title(f, fontsize=9)
        ax.set_xlabel("severity [%]", fontsize=8)
        ax.set_ylabel("delay [snapshots]", fontsize=8)
    for ax in np.ravel(axes)[n:]:
        ax.set_visible(False)
    return _save(
        fig, axes, f"{phase}: detection delay (median) against severity", out / f"delay_{phase}.png"
    )


def file_statistics(
    bundle: Bundle, tables: Sequence[tuple[str, SnapshotTable]], out: Path
) -> list[Path]:
    """Per phase, one panel per file (the first 8): each variant's statistic
    in units of its threshold, as the detector specification computes it."""
    plt = _plt()
    written = []
    for ph in bundle.phases:
        det = PhaseDetector(ph)
        files = [(n, t.of_phase(ph.phase)) for n, t in tables]
        files = [(n, t) for n, t in files if len(t)][:8]
        if not files:
            continue
        rows = (len(files) + 1) // 2
        fig, axes = plt.subplots(rows, 2, figsize=(11, 2.2 * rows), squeeze=False)
        for ax, (name, t) in zip(np.ravel(axes), files, strict=False):
            faulty = np.flatnonzero(t.fault != "none")
            onset = int(faulty[0]) if faulty.size else None
            _statistics_panel(ax, det, det.run(t.columns), onset, Path(name).name)
        title = f"{ph.phase}: statistics in units of their thresholds; dotted: first faulty row"
        written.append(_save(fig, axes, title, out / f"{ph.phase}_files.png"))
    return written


def all_figures(
    bundle: Bundle,
    report: dict[str, Any],
    out: Path,
    tables: Sequence[tuple[str, SnapshotTable]] = (),
) -> list[Path]:
    """Every figure the report supports, into ``out``: the user's files if
    given, the simulated studies if run."""
    out.mkdir(parents=True, exist_ok=True)
    written = file_statistics(bundle, tables, out) if tables else []
    sim = report.get("simulated")
    if sim:
        engine = sim["config"]["engine"]
        written += [
            model_vs_simulator(bundle, p.phase, out, engine)
            for p in bundle.phases
            if p.egt_variants()  # the EGT formulas beside the simulator
        ]
        p = training_count(sim, out)
        if p:
            written.append(p)
        for phase, ph in sim["phases"].items():
            sev = {}
            for f, res in ph["faults"].items():
                name = "combined" if "combined" in res else next(iter(res))
                s = min_detectable_pct(res, name)
                sev[f] = s if s is not None else 10.0
            written.append(
                residual_sequences(bundle, phase, sev, sim["noise"] == "default", out, engine)
            )
            d = detection_delay(ph, phase, out)
            if d:
                written.append(d)
    return written


# ---- fault isolation (thesis chapter 4) ------------------------------------------------
# The thesis's two scenarios (Figs. 4.12-4.19): a 2 % LC_flow fault and a
# 0.5 % HT_eff fault from snapshot 50 of 100. Fixed seeds: the same bundle
# gives the same figures.
ISOLATION_SCENARIOS: tuple[tuple[str, float], ...] = (("LC_flow", 2.0), ("HT_eff", 0.5))
SCENARIO_SEED = 47_000
RESPONSE_SEED = 48_000


def _iso_seed(base: int, phase: str, k: int) -> int:
    from jetfdi.snapshots import PHASES

    p = PHASES.index(phase) if phase in PHASES else len(PHASES)
    return base + 1000 * p + k


def _iso_engine(bundle: Bundle, engine: str | None) -> str:
    if engine is not None:
        return engine
    info = bundle.training.isolation
    named = (info.engine if info is not None else None) or bundle.calibration.engine
    return str(named) if named else "reference"


def _with_isolation(bundle: Bundle) -> list[tuple[DetectionPart, IsolationPart]]:
    """The phases that isolate by a fault tree, each with its tree."""
    out = []
    for ph in bundle.phases:
        iso = bundle.isolation_of(ph.phase)
        if iso is not None and iso.index_nodes():
            out.append((ph, iso))
    return out


def _outcome(run: Run) -> str:
    return {
        "missed": "missed (no alarm)",
        "incomplete": "incomplete (alarm too late for the isolation window)",
    }.get(run.outcome, f"isolated {run.outcome}")


def _marks(ax: Any, onset: int, run: Any) -> None:
    """Onset (dotted), first alarm (dashed red), isolation (dash-dot green)."""
    ax.axvline(onset, color="k", ls=":", lw=0.8, label=f"fault onset ({onset})")
    if run.detected_at is not None:
        ax.axvline(run.detected_at, color="C3", ls="--", lw=0.9, label=f"alarm ({run.detected_at})")
    if run.isolated_at is not None:
        ax.axvline(
            run.isolated_at, color="C2", ls="-.", lw=0.9, label=f"isolated ({run.isolated_at})"
        )


def _node_label(i: int, a: Sequence[str], b: Sequence[str]) -> str:
    return f"R{i + 1}: {', '.join(a)} vs {', '.join(b)}"


def isolation_scenarios(
    bundle: Bundle, out_dir: Path, noise: bool = False, engine: str | None = None
) -> list[Path]:
    """Per phase with isolation and per scenario (``ISOLATION_SCENARIOS``),
    one sequence of 100 snapshots with the fault from snapshot 50 through
    the detector specification. Top: each variant's detection statistic
    with its +-threshold, the alarm marked; below, one panel per node the
    walk visited (the root alone when the run did not isolate): the node's
    residual smoothed by the isolation window, its +-threshold, the
    isolation row and the window mean the walk used."""
    from jetfdi.isolation_evaluation import IsoStudyConfig, residual_traces

    plt = _plt()
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for ph, iso in _with_isolation(bundle):
        det = PhaseDetector(ph, iso)
        cfg = IsoStudyConfig(phases=(ph.phase,), noise=noise, engine=_iso_engine(bundle, engine))
        for k, (fault, sev) in enumerate(ISOLATION_SCENARIOS):
            seed = _iso_seed(SCENARIO_SEED, ph.phase, k)
            tr = residual_traces(bundle, ph.phase, fault, sev, cfg, seed)
            run = tr["run"]
            walked = run.isolation.path if run.isolation is not None else (0,)
            fig, axes = plt.subplots(
                1 + len(walked),
                1,
                figsize=(9, 2.4 * (1 + len(walked))),
                sharex=True,
                squeeze=False,
            )
            ax0 = axes[0, 0]
            for j, v in enumerate(run.variants):
                ax0.plot(run.statistic[j], f"C{j}-", lw=0.9, label=v)
                th = det.thresholds[j]
                ax0.axhline(th, color=f"C{j}", ls="--", lw=0.7, label=f"{v} +-threshold {th:.3g}")
                ax0.axhline(-th, color=f"C{j}", ls="--", lw=0.7)
            _marks(ax0, cfg.onset, run)
            ax0.set_title("detection: window mean of residual / scale, +-threshold", fontsize=9)
            ax0.set_ylabel("statistic", fontsize=7)
            ax0.tick_params(labelsize=8)
            for q, i in enumerate(walked):
                ax = axes[1 + q, 0]
                nd = iso.index_nodes()[i]
                ax.plot(tr["residuals"][i], "C0-", lw=0.9, label=f"R{i + 1} (window {iso.window})")
                ax.axhline(nd.threshold, color="C3", lw=0.8, label="+-threshold")
                ax.axhline(-nd.threshold, color="C3", lw=0.8)
                _marks(ax, cfg.onset, run)
                if run.isolation is not None:
                    m = run.isolation.means[q]
                    took = "A" if abs(m) > nd.threshold else "B"
                    ax.plot([run.isolated_at], [m], "ko", ms=4, label=f"walk mean {m:.3g}")
                else:
                    took = "none (not walked)"
                ax.set_title(f"{_node_label(i, nd.a, nd.b)} -> took {took}", fontsize=9)
                ax.set_ylabel(f"R{i + 1}", fontsize=7)
                ax.tick_params(labelsize=8)
                ax.legend(fontsize=6, loc="upper left")
            axes[-1, 0].set_xlabel("snapshot")
            known = "" if fault in iso.faults else " (not in the tree)"
            title = (
                f"{ph.phase}: {fault}{known} {sev:g} % from snapshot {cfg.onset} of "
                f"{cfg.flights}{', sensor noise' if noise else ''} -> {_outcome(run)}"
            )
            path = out_dir / f"isolation_scenario_{ph.phase}_{fault}_{sev:g}.png"
            written.append(_save(fig, axes, title, path))
    return written


def isolation_responses(
    bundle: Bundle,
    out_dir: Path,
    severity: float = 3.0,
    noise: bool = False,
    engine: str | None = None,
) -> list[Path]:
    """Per phase with isolation, one figure per tree node (thesis Figs.
    4.5-4.11): the node's residual smoothed by the isolation window on one
    sequence per fault of the node at ``severity`` from snapshot 50 of 100,
    class-A faults solid, class-B dashed, with the node's +-threshold."""
    from jetfdi.isolation_evaluation import IsoStudyConfig, residual_traces

    plt = _plt()
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for ph, iso in _with_isolation(bundle):
        cfg = IsoStudyConfig(phases=(ph.phase,), noise=noise, engine=_iso_engine(bundle, engine))
        order = [f for f in FAULTS[1:] if f in iso.faults]
        order += [f for f in iso.faults if f not in order]
        traces = {
            f: residual_traces(
                bundle, ph.phase, f, severity, cfg, _iso_seed(RESPONSE_SEED, ph.phase, k)
            )["residuals"]
            for k, f in enumerate(order)
        }
        for i, nd in enumerate(iso.index_nodes()):
            fig, ax = plt.subplots(figsize=(9, 4))
            for f in nd.faults:
                c = f"C{order.index(f) % 10}"
                ls = "-" if f in nd.a else "--"
                cls = "A" if f in nd.a else "B"
                ax.plot(traces[f][i], color=c, ls=ls, lw=1.0, label=f"{f} ({cls})")
            ax.axhline(nd.threshold, color="k", lw=0.8, label=f"+-threshold {nd.threshold:.3g}")
            ax.axhline(-nd.threshold, color="k", lw=0.8)
            ax.axvline(cfg.onset, color="k", ls=":", lw=0.8, label=f"fault onset ({cfg.onset})")
            ax.set_xlabel("snapshot")
            ax.set_ylabel(f"R{i + 1}, mean of {iso.window}")
            ax.tick_params(labelsize=8)
            title = (
                f"{ph.phase} {_node_label(i, nd.a, nd.b)}\nsmoothed residual, each fault at "
                f"{severity:g} % from snapshot {cfg.onset}{', sensor noise' if noise else ''}; "
                "class A solid, class B dashed"
            )
            written.append(_save(fig, ax, title, out_dir / f"isolation_R{i + 1}_{ph.phase}.png"))
    return written


def isolation_figures(
    bundle: Bundle, out_dir: Path, noise: bool = False, engine: str | None = None
) -> list[Path]:
    """The scenario figures, then the node response figures."""
    return isolation_scenarios(bundle, out_dir, noise, engine) + isolation_responses(
        bundle, out_dir, noise=noise, engine=engine
    )


def fleet_figures(fleet: dict[str, Any], out: Path) -> list[Path]:
    """A fleet's figures per phase (``jetfdi.fleet_evaluation.summarise``):
    the true positive rate within 5 flights per fault beside the false
    positive rate, the confusion matrix of the engines' classifications, and
    the deterioration estimate's error per component."""
    plt = _plt()
    out.mkdir(parents=True, exist_ok=True)
    from jetfdi.fleet_evaluation import phases_of

    written = []
    for phase, m in phases_of(fleet).items():
        fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
        tp = m["true_positive_by_fault"]
        names = [f for f, v in tp.items() if v is not None]
        axes[0].bar(names, [tp[f] for f in names], color="tab:blue")
        axes[0].axhline(0.95, color="k", ls="--", lw=0.8, label="target 0.95")
        axes[0].set_ylim(0, 1.05)
        axes[0].set_ylabel("detected within 5 flights")
        axes[0].set_title(
            f"2-5 % component faults (FPR {m['false_positive_rate']:.2g} per engine-flight)",
            fontsize=9,
        )
        axes[0].tick_params(axis="x", rotation=60, labelsize=7)
        axes[0].legend(fontsize=7)
        cm = np.asarray(m["confusion"], dtype=float)
        keep = (cm.sum(axis=0) + cm.sum(axis=1)) > 0
        cls = [c for c, k in zip(m["classes"], keep, strict=True) if k]
        sub = cm[np.ix_(keep, keep)]
        share = sub / np.maximum(sub.sum(axis=1, keepdims=True), 1)
        axes[1].imshow(share, cmap="Blues", vmin=0, vmax=1)
        axes[1].set_xticks(range(len(cls)), cls, rotation=70, fontsize=6)
        axes[1].set_yticks(range(len(cls)), cls, fontsize=6)
        axes[1].set_xlabel("said")
        axes[1].set_ylabel("truth")
        axes[1].set_title(
            f"CCR {m['correct_classification_rate']:.1%}, Kappa {m['kappa']:.3f}", fontsize=9
        )
        det = m["deterioration"]
        if det["engines"]:
            x = np.arange(len(det["components"]))
            axes[2].bar(x - 0.2, det["median_abs_error_pct"], 0.4, label="median")
            axes[2].bar(x + 0.2, det["p95_abs_error_pct"], 0.4, label="95th percentile")
            axes[2].axhline(0.3, color="k", ls="--", lw=0.8, label="target 0.3 % points")
            axes[2].set_xticks(x, det["components"], rotation=60, fontsize=7)
            axes[2].legend(fontsize=7)
        axes[2].set_ylabel("|estimate - truth| (% points)")
        axes[2].set_title(f"deterioration over {det['engines']} engines", fontsize=9)
        fig.suptitle(f"{phase}: {m['engines']} engines", fontsize=10)
        fig.tight_layout()
        written.append(_write(fig, out / f"fleet_{phase}.png", 100))
    return written
