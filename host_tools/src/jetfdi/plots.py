"""Figures for people who would rather look than read: model EGT against
simulator EGT (thesis Figs. 3.3-3.9), residuals with the threshold on a
healthy and a faulty sequence (Figs. 3.11-3.22), and the training-count
study (Fig. 3.10). Written as PNG with matplotlib's Agg backend."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from jetfdi.bundle import Bundle
from jetfdi.detector import PhaseDetector
from jetfdi.simulation import columns_of
from jetfdi.snapshots import EGT, SnapshotTable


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
    path = out / f"{phase}_model_vs_simulator.png"
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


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
    fig.savefig(path, dpi=100)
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
    path = out / "training_count.png"
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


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
        written += [model_vs_simulator(bundle, p.phase, out, engine) for p in bundle.phases]
        p = training_count(sim, out)
        if p:
            written.append(p)
        for phase, ph in sim["phases"].items():
            sev = {}
            for f, res in ph["faults"].items():
                name = "combined" if "combined" in res else next(iter(res))
                s = res[name]["large"]["0.70"]["min_detectable_pct"]
                sev[f] = s if s is not None else 10.0
            written.append(
                residual_sequences(bundle, phase, sev, sim["noise"] == "default", out, engine)
            )
    return written
