"""EGT fault detection models (thesis chapter 3): per flight phase, per
input variant and per operating regime, an explicit GP formula for EGT and
the threshold on its residual.

* Variants (thesis 3.2.1.2): ``external`` = H, M, Tamb, Wf; ``internal`` =
  those plus N1, N2 and P after the HPC.
* Regimes (thesis 3.1.1): a phase may be split into boxes of bands of its
  columns (e.g. cruise by altitude, then each altitude band by fuel flow),
  each with its own model and threshold; bands are half-open [lo, hi) with
  open outer ends, so every snapshot has exactly one regime.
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
from collections.abc import Mapping, Sequence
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
# external-input model misses by 70 K), nor can 1.5 km altitude bands alone
# (42 K in the worst), because the flyable fuel flow spans 35-100 % of design
# corrected fuel flow at every altitude. Four 3 km altitude bands, each split
# at its median fuel flow, can (thesis 3.1.1: 13 K at worst, host_tools/README.md).
DEFAULT_REGIMES: dict[str, str] = {
    "takeoff": "none",
    "cruise": "H_m:6000,9000,12000/Wf_kgps:q=2",
}


class TrainingError(ValueError):
    pass


@dataclass(frozen=True)
class Bound:
    """One half-open band lo <= column < hi of a regime (infinite = open end)."""

    column: str
    lo: float = -math.inf
    hi: float = math.inf

    def to_dict(self) -> dict[str, Any]:
        return {
            "column": self.column,
            "min": None if math.isinf(self.lo) else self.lo,
            "max": None if math.isinf(self.hi) else self.hi,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Bound:
        lo = -math.inf if d.get("min") is None else float(d["min"])
        hi = math.inf if d.get("max") is None else float(d["max"])
        return cls(str(d["column"]), lo, hi)


@dataclass(frozen=True)
class Regime:
    """An operating regime: a box, the conjunction of its bounds (none = all)."""

    name: str
    bounds: tuple[Bound, ...] = ()

    def mask_of(self, cols: Mapping[str, Array]) -> npt.NDArray[np.bool_]:
        n = len(next(iter(cols.values())))
        m = np.ones(n, dtype=bool)
        for b in self.bounds:
            v = cols[b.column]
            m &= (v >= b.lo) & (v < b.hi)
        return m

    def mask(self, table: SnapshotTable) -> npt.NDArray[np.bool_]:
        return self.mask_of(table.columns)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "bounds": [b.to_dict() for b in self.bounds]}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Regime:
        return cls(str(d["name"]), tuple(Bound.from_dict(b) for b in d.get("bounds", [])))


def _regime_name(bounds: Sequence[Bound]) -> str:
    return " ".join(f"{b.column}[{b.lo:g},{b.hi:g})" for b in bounds) or "all"


def _level(level: str, spec: str) -> tuple[str, list[float] | int]:
    col, colon, rest = level.partition(":")
    col, rest = col.strip(), rest.strip()
    if not col or not colon or not rest:
        raise TrainingError(f"regimes {spec!r}: {level!r} is not COLUMN:e1,e2,... or COLUMN:q=K")
    if rest.startswith("q="):
        try:
            k = int(rest[2:])
        except ValueError:
            k = 0
        if k < 2:
            raise TrainingError(f"regimes {spec!r}: {level!r}: q=K needs an integer K >= 2")
        return col, k
    try:
        edges = [float(e) for e in rest.split(",") if e.strip()]
    except ValueError:
        raise TrainingError(f"regimes {spec!r}: edges must be numbers") from None
    if not edges or sorted(edges) != edges or len(set(edges)) != len(edges):
        raise TrainingError(f"regimes {spec!r}: {level!r}: band edges must be ascending")
    return col, edges


def parse_regimes(spec: str, data: Mapping[str, Array] | None = None) -> list[Regime]:
    """Regimes from ``none`` or levels joined by ``/``, each splitting every
    band of the level before it:

    * ``COLUMN:e1,e2,...``: fixed band edges (ascending);
    * ``COLUMN:q=K``: K bands of equal count, edges (4 significant digits) from
      the healthy ``data`` inside each parent band, so a fuel-flow split can
      follow the altitude: ``H_m:6000,9000,12000/Wf_kgps:q=2``.

    The outer bands are open, so the regimes tile the space and every
    snapshot has exactly one. Without ``data`` a ``q=`` level is only checked."""
    spec = spec.strip()
    if spec in ("", "none"):
        return [Regime("all")]
    boxes: list[tuple[Bound, ...]] = [()]
    for level in spec.split("/"):
        col, how = _level(level, spec)
        if data is not None and col not in data:
            raise TrainingError(f"regimes {spec!r}: no column {col!r} in the data")
        new: list[tuple[Bound, ...]] = []
        for box in boxes:
            if isinstance(how, int):
                if data is None:
                    new.append((*box, Bound(col)))
                    continue
                v = data[col][Regime("", box).mask_of(data)]
                if len(v) == 0:
                    raise TrainingError(f"regimes {spec!r}: no data in {_regime_name(box)}")
                qs = np.quantile(v, np.arange(1, how) / how)
                edges = sorted({float(f"{q:.4g}") for q in qs})
            else:
                edges = how
            bounds = [-math.inf, *edges, math.inf]
            new.extend((*box, Bound(col, lo, hi)) for lo, hi in itertools.pairwise(bounds))
        boxes = new
    return [Regime(_regime_name(b), b) for b in boxes]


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
        "simplify_over_budget": g.simplify_stats_.over_budget,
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
    # A threshold that is the maximum of n statistics is exceeded by the next
    # healthy flight with probability 1/(n + 1) (exchangeable residuals), so
    # by a 100-flight sequence with probability about 100/(n + 100): what the
    # calibration row count buys (with margin 1; a margin > 1 lowers it).
    n_stat = max(len(stat), 1)
    out["false_alarm_estimate"] = {
        "per_flight": 1.0 / (n_stat + 1),
        "per_100_flights": 100.0 / (n_stat + 100),
    }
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
        for regime in parse_regimes(regime_spec.get(phase, "none"), rows.columns):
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
                            "simplify_over_budget": r["simplify_over_budget"],
                        }
                        for r in runs
                    ],
                },
                "calibration": cal_fig,
            }
        )
    return entries
