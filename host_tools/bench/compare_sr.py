"""Our GP against gplearn and pyoperon on the same EGT data and split.

Data: healthy noise-free snapshots from libengine; per case 20 training
snapshots spread over the envelope (as `jetfdi train` picks them) and the
next 1500 (take-off) / 1000 (cruise) as the test set. Every tool gets the
same min-max normalised inputs and raw EGT. Budget: our GP at the thesis
settings (Table 3.2) uses about 2.5e6 model evaluations on the training set
(structures x Nelder-Mead evaluations, measured by gp_budget.py); pyoperon is given
max_evaluations=2.5e6 and otherwise its defaults; gplearn has no constant
fitting, so its defaults (population 1000 x 20 generations = 2e4 formula
evaluations) are used and the count is printed. Medians over 5 seeds.

    python compare_sr.py [--seeds 5] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

import numpy as np

CASES = {
    "takeoff internal": (
        "takeoff",
        ("H_m", "Mach", "Tamb_K", "Wf_kgps", "N1_rpm", "N2_rpm", "P_hpc_Pa"),
        1500,
    ),
    "takeoff external": ("takeoff", ("H_m", "Mach", "Tamb_K", "Wf_kgps"), 1500),
    "cruise internal": (
        "cruise",
        ("H_m", "Mach", "Tamb_K", "Wf_kgps", "N1_rpm", "N2_rpm", "P_hpc_Pa"),
        1000,
    ),
}


def data(case: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    from jetfdi import normalisation
    from jetfdi.engine import Engine
    from jetfdi.screening import spread_rows

    phase, cols, n_test = CASES[case]
    b = Engine().generate(phase, 400 + n_test, seed=2024, noise=False)
    X = np.column_stack([b.column(c) for c in cols])
    y = b.column("T_lpt_K")
    pool = np.arange(400)
    tr = spread_rows(X[pool], 20)
    Xtr, ytr, Xte, yte = X[tr], y[tr], X[400:], y[400:]
    lo, hi = normalisation.bounds_of(Xtr)
    return normalisation.normalise(Xtr, lo, hi), ytr, normalisation.normalise(Xte, lo, hi), yte


def run_ours(
    Xtr: np.ndarray, ytr: np.ndarray, Xte: np.ndarray, seed: int
) -> tuple[np.ndarray, int, dict[str, Any]]:
    from jetfdi.gp.regressor import GPRegressor
    from jetfdi.gp.tree import evaluate

    names = [f"x{i}" for i in range(Xtr.shape[1])]
    g = GPRegressor(seed=seed).fit(Xtr, ytr, names)
    pred = evaluate(g.best_.model, g.normalise(Xte).T, g.best_.params)
    return (
        pred,
        len(g.best_.model),
        {"structures": g.fits_ + g.cache_hits_, "fits": g.fits_, "evaluations": g.evaluations_},
    )


def run_gplearn(
    Xtr: np.ndarray, ytr: np.ndarray, Xte: np.ndarray, seed: int
) -> tuple[np.ndarray, int, dict[str, Any]]:
    from gplearn.genetic import SymbolicRegressor

    m = SymbolicRegressor(random_state=seed, n_jobs=1)
    m.fit(Xtr, ytr)
    return (
        m.predict(Xte),
        int(m._program.length_),
        {"evaluations": m.population_size * m.generations},
    )


def run_operon(
    Xtr: np.ndarray, ytr: np.ndarray, Xte: np.ndarray, seed: int
) -> tuple[np.ndarray, int, dict[str, Any]]:
    from pyoperon.sklearn import SymbolicRegressor

    m = SymbolicRegressor(random_state=seed, n_threads=1, max_evaluations=2_500_000)
    m.fit(Xtr, ytr)
    return m.predict(Xte), int(m.model_.Length), {"evaluations": 2_500_000}


TOOLS: dict[str, Callable[..., tuple[np.ndarray, int, dict[str, Any]]]] = {
    "jetfdi GP": run_ours,
    "pyoperon": run_operon,
    "gplearn": run_gplearn,
}


def one(case: str, tool: str, seed: int) -> dict[str, Any]:
    Xtr, ytr, Xte, yte = data(case)
    t0 = time.perf_counter()
    pred, size, info = TOOLS[tool](Xtr, ytr, Xte, seed)
    wall = time.perf_counter() - t0
    err = np.asarray(pred, dtype=float) - yte
    ok = np.all(np.isfinite(err))
    return {
        "case": case,
        "tool": tool,
        "seed": seed,
        "wall_s": wall,
        "size": size,
        "max_abs_K": float(np.max(np.abs(err))) if ok else float("inf"),
        "rmse_K": float(np.sqrt(np.mean(err**2))) if ok else float("inf"),
        **info,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json")
    ap.add_argument("--case", action="append", choices=list(CASES), help="default: all")
    args = ap.parse_args()
    cases = args.case or list(CASES)
    jobs = [(c, t, s) for c in cases for t in TOOLS for s in range(args.seeds)]
    rows = []
    with ProcessPoolExecutor(args.workers) as ex:
        futures = [ex.submit(one, *j) for j in jobs]
        for f in as_completed(futures):  # stream: a long run loses nothing done
            rows.append(f.result())
            print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    print(
        "| case | tool | test max error (K) | test RMSE (K) | formula size (nodes) "
        "| wall time (s) | evaluations |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for c in cases:
        for t in TOOLS:
            r = [x for x in rows if x["case"] == c and x["tool"] == t]
            keys = ("max_abs_K", "rmse_K", "size", "wall_s", "evaluations")
            med = {k: statistics.median(x[k] for x in r) for k in keys}
            print(
                f"| {c} | {t} | {med['max_abs_K']:.3f} | {med['rmse_K']:.3f} | {med['size']:.0f} "
                f"| {med['wall_s']:.1f} | {med['evaluations']:.3g} |"
            )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
