"""EGT fault detection models (thesis chapter 3): per flight phase, per
input variant and per operating regime, an explicit GP formula for EGT and
the threshold on its residual.

* Variants (thesis 3.2.1.2): ``external`` = H, M, Tamb, Wf; ``internal`` =
  those plus N1, N2 and P after the HPC.
* Regimes (thesis 3.1.1): a phase may be split into bands of one column
  (e.g. cruise by altitude), each with its own model and threshold; bands are
  half-open [lo, hi) with open outer ends, so every snapshot has one regime.
* Model selection: each GP run hands back its best few distinct structures;
  the one with the smallest max |error| on held-out selection rows wins (the
  thesis kept the best training fitness, which on 20 points rewards formulas
  that blow up between and beyond them). Selection rows are never used for
  the threshold.
* Residual r = measured EGT - model EGT; the detection statistic is the mean
  of the last ``window`` residuals; its threshold is the largest |statistic|
  seen on the calibration rows (the thesis's "maximum modelling error", for
  the model as deployed), times ``threshold_margin``.
* The thesis protocol (3.2.1.3: constants re-fitted on 20 points of each
  validation set, errors on the rest) is reported beside it, for comparison
  with Tables 3.4/3.5/3.10/3.11; the 20 points are chosen by the same
  spread rule as the training snapshots.
"""

from __future__ import annotations

import itertools
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.gp.regressor import GPRegressor, Progress
from jetfdi.gp.settings import GPSettings
from jetfdi.model import ExplicitModel
from jetfdi.parallel import run_all
from jetfdi.snapshots import EGT, PHASES, SnapshotTable

Array = npt.NDArray[np.float64]

EXTERNAL = ("H_m", "Mach", "Tamb_K", "Wf_kgps")
VARIANTS: dict[str, tuple[str, ...]] = {
    "external": EXTERNAL,
    "internal": (*EXTERNAL, "N1_rpm", "N2_rpm", "P_hpc_Pa"),
}
# Cruise spans 3-14 km: one formula cannot cover it (measured: a single
# external-input model misses by 70 K); 1.5 km altitude bands can (thesis 3.1.1).
DEFAULT_REGIMES: dict[str, str] = {
    "takeoff": "none",
    "cruise": "H_m:4500,6000,7500,9000,10500,12000",
}


class TrainingError(ValueError):
    pass


@dataclass(frozen=True)
class Regime:
    name: str
    column: str | None = None
    lo: float = -math.inf
    hi: float = math.inf

    def mask(self, table: SnapshotTable) -> npt.NDArray[np.bool_]:
        if self.column is None:
            return np.ones(len(table), dtype=bool)
        v = table.columns[self.column]
        return (v >= self.lo) & (v < self.hi)

    def to_dict(self) -> dict[str, Any]:
        if self.column is None:
            return {"name": self.name, "column": None}
        return {
            "name": self.name,
            "column": self.column,
            "min": None if math.isinf(self.lo) else self.lo,
            "max": None if math.isinf(self.hi) else self.hi,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Regime:
        if d.get("column") is None:
            return cls(str(d["name"]))
        lo = -math.inf if d.get("min") is None else float(d["min"])
        hi = math.inf if d.get("max") is None else float(d["max"])
        return cls(str(d["name"]), str(d["column"]), lo, hi)


def parse_regimes(spec: str) -> list[Regime]:
    """``none`` or ``COLUMN:e1,e2,...`` (band edges, ascending)."""
    spec = spec.strip()
    if spec in ("", "none"):
        return [Regime("all")]
    col, _, edges_s = spec.partition(":")
    try:
        edges = [float(e) for e in edges_s.split(",") if e.strip()]
    except ValueError:
        raise TrainingError(f"regimes {spec!r}: edges must be numbers") from None
    if not col or not edges or sorted(edges) != edges or len(set(edges)) != len(edges):
        raise TrainingError(f"regimes {spec!r}: expected COLUMN:e1,e2,... with ascending edges")
    bounds = [-math.inf, *edges, math.inf]
    return [Regime(f"{col}[{lo:g},{hi:g})", col, lo, hi) for lo, hi in itertools.pairwise(bounds)]


def spread_rows(X: Array, n: int) -> npt.NDArray[np.intp]:
    """Indices of n rows spread over the data (farthest-point sampling in the
    min-max scaled inputs, starting from the row nearest the centre): fewer
    test points fall outside what the model was trained on than with the
    first n rows. Deterministic; ties go to the lower index."""
    lo, hi = X.min(axis=0), X.max(axis=0)
    Z = (X - lo) / np.where(hi > lo, hi - lo, 1.0)
    first = int(np.argmin(((Z - 0.5) ** 2).sum(axis=1)))
    chosen = [first]
    d = ((Z - Z[first]) ** 2).sum(axis=1)
    while len(chosen) < min(n, len(X)):
        k = int(np.argmax(d))
        chosen.append(k)
        d = np.minimum(d, ((Z - Z[k]) ** 2).sum(axis=1))
    return np.sort(np.asarray(chosen, dtype=np.intp))


def moving_mean(r: Array, window: int) -> Array:
    """Mean of the last ``window`` values, defined from the window-th value on."""
    if window <= 1:
        return r.copy()
    c = np.cumsum(np.concatenate(([0.0], r)))
    out: Array = (c[window:] - c[:-window]) / window
    return out


def gp_task(
    X: Array, y: Array, names: tuple[str, ...], settings: dict[str, Any], seed: int, label: str
) -> dict[str, Any]:
    """One GP run (a Dask task): returns the model and its training figures."""

    def report(p: Progress) -> None:
        if p.generation % 10 == 0 or p.generation == p.generations:
            print(
                f"[{label}] gen {p.generation}/{p.generations} best MSE {p.best_mse:.4g} K^2 "
                f"({p.fits} fits, {p.elapsed_s:.0f} s): {p.best_formula}",
                file=sys.stderr,
                flush=True,
            )

    g = GPRegressor(GPSettings.from_dict(settings), seed=seed, progress=report).fit(X, y, names)
    lo, hi = tuple(map(float, g.lo_)), tuple(map(float, g.hi_))
    candidates = []
    for rank, ind in enumerate(g.candidates_):
        model = ExplicitModel(names, lo, hi, ind.model, tuple(map(float, ind.params)))
        err = model.predict(X) - y
        candidates.append(
            {
                "model": model.to_dict(),
                "rank": rank,
                "train_mse": float(np.mean(err**2)),
                "train_max_abs_K": float(np.max(np.abs(err))),
            }
        )
    return {
        "candidates": candidates,
        "evolved_mse": float(g.evolved_.mse),
        "fits": g.fits_,
        "cache_hits": g.cache_hits_,
        "elapsed_s": g.elapsed_s_,
        "seed": seed,
    }


def choose(
    runs: Sequence[dict[str, Any]], X: Array, y: Array
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The candidate with the smallest max |error| on the selection rows (then
    RMSE, run order, rank): the max error is what becomes the threshold."""
    scored = []
    for i, run in enumerate(runs):
        for c in run["candidates"]:
            e = ExplicitModel.from_dict(c["model"]).predict(X) - y
            bad = not np.all(np.isfinite(e))
            mx = math.inf if bad else float(np.max(np.abs(e)))
            rms = math.inf if bad else float(np.sqrt(np.mean(e**2)))
            scored.append(((mx, rms, i, c["rank"]), run, c))
    scored.sort(key=lambda t: t[0])
    (mx, rms, _, _), run, cand = scored[0]
    return run, {
        **cand,
        "selection_max_abs_K": mx,
        "selection_rmse_K": rms,
        "candidates_considered": len(scored),
    }


def calibrate(
    model: ExplicitModel,
    X: Array,
    y: Array,
    window: int,
    margin: float,
    set_size: int,
    n_sets: int,
    refit_rows: int,
) -> dict[str, Any]:
    """Threshold from the deployed model's residuals, plus the thesis protocol."""
    r = y - model.predict(X)
    if not np.all(np.isfinite(r)):
        bad = int(np.argmax(~np.isfinite(r)))
        raise TrainingError(f"model is not finite on calibration row {bad}")
    stat = moving_mean(r, window)
    out: dict[str, Any] = {
        "rows": len(y),
        "window": window,
        "margin": margin,
        "max_abs_residual_K": float(np.max(np.abs(r))),
        "rmse_K": float(np.sqrt(np.mean(r**2))),
        "mean_residual_K": float(np.mean(r)),
        "max_abs_statistic_K": float(np.max(np.abs(stat))) if len(stat) else math.nan,
    }
    out["threshold_K"] = out["max_abs_statistic_K"] * margin
    sets = []
    for k in range(min(n_sets, len(y) // set_size)):
        sl = slice(k * set_size, (k + 1) * set_size)
        Xs, ys = X[sl], y[sl]
        fit = np.zeros(len(ys), dtype=bool)
        fit[spread_rows(Xs, refit_rows)] = True  # chosen as training chooses
        m = model.refit(Xs[fit], ys[fit])
        e = m.predict(Xs[~fit]) - ys[~fit]
        sets.append({"mse": float(np.mean(e**2)), "max_error_K": float(np.max(np.abs(e)))})
    out["thesis_protocol"] = {
        "set_size": set_size,
        "refit_rows": refit_rows,
        "sets": sets,
        "max_error_K": max((s["max_error_K"] for s in sets), default=math.nan),
    }
    return out


@dataclass(frozen=True)
class TrainConfig:
    phases: tuple[str, ...] = PHASES
    variants: tuple[str, ...] = ("external", "internal")
    regimes: tuple[tuple[str, str], ...] = tuple(DEFAULT_REGIMES.items())
    n_train: int = 20
    train_select: str = "spread"  # or "first": the first n_train rows, as the thesis
    select_rows: int = 200  # held-out rows that choose among GP candidates (max 1/4)
    restarts: int = 2
    seed: int = 0
    window: int = 1
    threshold_margin: float = 1.0
    set_size: dict[str, int] | None = None  # thesis: 100 take-off, 65 cruise
    n_sets: int = 15
    refit_rows: int = 20
    settings: GPSettings = field(default_factory=GPSettings)
    scheduler: str | None = None


THESIS_SET_SIZE = {"takeoff": 100, "cruise": 65}


def train(table: SnapshotTable, cfg: TrainConfig) -> list[dict[str, Any]]:
    """All detection models of the bundle (one entry per phase x regime x variant)."""
    cfg.settings.validate()
    for v in cfg.variants:
        if v not in VARIANTS:
            raise TrainingError(f"unknown variant {v!r} (expected {', '.join(VARIANTS)})")
    if cfg.n_train < 3:
        raise TrainingError(f"n_train={cfg.n_train}: need at least 3 training snapshots")
    healthy = table.healthy()
    regime_spec = dict(cfg.regimes)
    jobs: list[tuple[str, Regime, str, SnapshotTable, SnapshotTable]] = []
    for phase in cfg.phases:
        rows = healthy.of_phase(phase)
        if len(rows) == 0:
            continue
        for regime in parse_regimes(regime_spec.get(phase, "none")):
            sub = rows.select(regime.mask(rows))
            need = cfg.n_train + 2 * max(cfg.refit_rows + 1, 10)
            if len(sub) < need:
                raise TrainingError(
                    f"{phase} regime {regime.name}: {len(sub)} healthy snapshots; need at least "
                    f"{need} ({cfg.n_train} to train, the rest to calibrate the threshold)"
                )
            for variant in cfg.variants:
                is_train = np.zeros(len(sub), dtype=bool)
                if cfg.train_select == "first":
                    is_train[: cfg.n_train] = True
                elif cfg.train_select == "spread":
                    is_train[spread_rows(sub.matrix(VARIANTS[variant]), cfg.n_train)] = True
                else:
                    raise TrainingError(
                        f"train_select {cfg.train_select!r}: expected first or spread"
                    )
                jobs.append((phase, regime, variant, sub.select(is_train), sub.select(~is_train)))
    if not jobs:
        raise TrainingError("no healthy snapshots of the requested phase(s) in the data")
    settings = cfg.settings.to_dict()
    tasks = []
    for j, (phase, regime, variant, tr, _) in enumerate(jobs):
        names = VARIANTS[variant]
        for k in range(cfg.restarts):
            seed = int(np.random.SeedSequence([cfg.seed, j, k]).generate_state(1)[0])
            label = f"{phase}/{regime.name}/{variant}#{k}"
            tasks.append((tr.matrix(names), tr.columns[EGT], names, settings, seed, label))
    results = run_all(gp_task, tasks, cfg.scheduler, label="gp runs")
    entries = []
    for j, (phase, regime, variant, _, rest) in enumerate(jobs):
        runs = results[j * cfg.restarts : (j + 1) * cfg.restarts]
        names = VARIANTS[variant]
        # held-out rows: the first ones choose the model, the others calibrate
        n_sel = min(cfg.select_rows, len(rest) // 4)
        idx = np.arange(len(rest))
        sel, cal = rest.select(idx < n_sel), rest.select(idx >= n_sel)
        best_run, best = choose(runs, sel.matrix(names), sel.columns[EGT])
        model = ExplicitModel.from_dict(best["model"])
        size = (cfg.set_size or THESIS_SET_SIZE).get(phase, 100)
        cal_fig = calibrate(
            model,
            cal.matrix(names),
            cal.columns[EGT],
            cfg.window,
            cfg.threshold_margin,
            size,
            cfg.n_sets,
            cfg.refit_rows,
        )
        entries.append(
            {
                "id": f"{phase}.{variant}.{regime.name}",
                "phase": phase,
                "variant": variant,
                "regime": regime.to_dict(),
                "model": best["model"],
                "threshold_K": cal_fig["threshold_K"],
                "window": cfg.window,
                "training": {
                    "rows": cfg.n_train,
                    "selection_rows": n_sel,
                    "train_mse": best["train_mse"],
                    "train_max_abs_K": best["train_max_abs_K"],
                    "selection_max_abs_K": best["selection_max_abs_K"],
                    "selection_rmse_K": best["selection_rmse_K"],
                    "chosen": {
                        "seed": best_run["seed"],
                        "rank": best["rank"],
                        "of": best["candidates_considered"],
                    },
                    "restarts": [
                        {
                            "seed": r["seed"],
                            "fits": r["fits"],
                            "best_train_mse": r["candidates"][0]["train_mse"],
                        }
                        for r in runs
                    ],
                },
                "calibration": cal_fig,
            }
        )
    return entries
