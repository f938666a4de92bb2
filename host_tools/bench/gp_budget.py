"""Wall time of one GP run at the thesis's budget (Table 3.2) on 20 take-off
snapshots, per input variant; target: under 60 s on this 2-core machine.

    python gp_budget.py [--seeds 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from jetfdi.engine import Engine
from jetfdi.gp.regressor import GPRegressor
from jetfdi.methods.egt_models.train import VARIANTS
from jetfdi.screening import spread_rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args()
    b = Engine().generate("takeoff", 400, seed=2024, noise=False)
    print(
        "| variant | seed | wall time (s) | structures fitted | model evaluations "
        "| train MSE (K^2) |"
    )
    print("| --- | --- | --- | --- | --- | --- |")
    for variant, cols in VARIANTS.items():
        X = np.column_stack([b.column(c) for c in cols])
        idx = spread_rows(X, 20)
        times = []
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            g = GPRegressor(seed=seed).fit(X[idx], b.column("T_lpt_K")[idx], cols)
            dt = time.perf_counter() - t0
            times.append(dt)
            print(
                f"| {variant} | {seed} | {dt:.1f} | {g.fits_} | {g.evaluations_:.3g} "
                f"| {g.best_.loss:.4g} |"
            )
        print(f"| {variant} | median | {statistics.median(times):.1f} | | | |")


if __name__ == "__main__":
    main()
