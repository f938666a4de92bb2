"""Figures for people who would rather look than read: model EGT against
simulator EGT (thesis Figs. 3.3-3.9), residuals with the threshold on a
healthy and a faulty sequence (Figs. 3.11-3.22), and the training-count
study (Fig. 3.10). Written as PNG with matplotlib's Agg backend."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from jetfdi.evaluation import EGT_INDEX, GPDetector, columns_of


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def model_vs_simulator(bundle: dict[str, Any], phase: str, out: Path, seed: int = 7) -> Path:
    from jetfdi.engine import Engine

    plt = _plt()
    eng = Engine()
    batch = eng.generate(phase, 100, seed=seed, noise=False)
    cols = columns_of(batch.conditions, batch.measured)
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    egt = batch.measured[:, EGT_INDEX]
    ax[0].plot(egt, "k.-", lw=0.8, label="simulator EGT")
    for variant, style in (("external", "C0x"), ("internal", "C1+")):
        det = GPDetector.from_bundle(bundle, phase, variant)
        if det is None:
            continue
        r = det.residual(cols)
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
    bundle: dict[str, Any],
    phase: str,
    variant: str,
    detector: dict[str, Any],
    faults: dict[str, float],
    noise: bool,
    window: int,
    out: Path,
    seed: int = 11,
) -> Path:
    """One panel per fault at the given severity, residual statistic vs threshold."""
    from jetfdi.detection import moving_mean
    from jetfdi.engine import Engine

    plt = _plt()
    eng = Engine()
    det = GPDetector.from_bundle(bundle, phase, variant)
    if det is None:
        raise ValueError(f"bundle has no {phase}/{variant} model")
    if detector.get("regime_scales_K"):
        det = dataclasses.replace(det, scales=tuple(detector["regime_scales_K"]))
        thr, unit = float(detector["threshold_scaled"]), "residual / regime scale"
    else:
        thr, unit = float(detector["threshold_K"]), "residual [K]"
    n = len(faults)
    fig, axes = plt.subplots((n + 1) // 2, 2, figsize=(11, 2.2 * ((n + 1) // 2)), sharex=True)
    for ax, (fault, sev) in zip(np.ravel(axes), faults.items(), strict=False):
        b = eng.generate(
            phase, 100, seed=seed, fault=fault, severity_pct=sev, noise=noise, onset=50
        )
        r = det.statistic_input(columns_of(b.conditions, b.measured))
        stat = moving_mean(r, window)
        x = np.arange(window - 1, window - 1 + len(stat))
        ax.plot(x, stat, "C0-", lw=0.9)
        ax.axhline(thr, color="C3", lw=0.8)
        ax.axhline(-thr, color="C3", lw=0.8)
        ax.axvline(50, color="k", ls=":", lw=0.8)
        ax.set_title(f"{fault} {sev:g} %", fontsize=9)
        ax.set_ylabel(unit, fontsize=7)
        ax.tick_params(labelsize=8)
    fig.suptitle(
        f"{phase} {variant}: residual (window {window}) and threshold; fault from flight 50"
        f"{', sensor noise' if noise else ''}",
        fontsize=10,
    )
    fig.tight_layout()
    path = out / f"{phase}_{variant}_{'noisy' if noise else 'clean'}_residuals.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def training_count(report: dict[str, Any], out: Path) -> Path | None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    any_line = False
    for phase, ph in report["phases"].items():
        for name, d in ph.get("noise_none", {}).get("detectors", {}).items():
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
