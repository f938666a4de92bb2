"""Nelder-Mead simplex minimisation as in thesis 2.4.5: initial simplex of
x0 and x0 with 5 % added to one coordinate each (0.00025 for a zero
coordinate, as MATLAB's fminsearch), reflection 1, expansion 2, contraction
1/2, shrink 1/2. Deterministic; stops at ``max_iter`` iterations, when the
best value is below ``f_stop``, or when the simplex has collapsed."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from jetfdi.gp.primitives import Array


@dataclass(frozen=True)
class NMResult:
    x: Array
    fun: float
    iterations: int
    evaluations: int


def nelder_mead(
    f: Callable[[Array], float],
    x0: Array,
    max_iter: int,
    f_stop: float = 0.0,
    xtol: float = 1e-10,
    ftol: float = 1e-14,
) -> NMResult:
    x0 = np.asarray(x0, dtype=np.float64)
    n = x0.size
    sim = np.empty((n + 1, n))
    sim[0] = x0
    for i in range(n):
        v = x0.copy()
        v[i] = v[i] * 1.05 if v[i] != 0.0 else 0.00025
        sim[i + 1] = v
    fs = np.array([f(v) for v in sim])
    evals = n + 1
    it = 0
    while it < max_iter:
        order = np.argsort(fs, kind="stable")
        sim, fs = sim[order], fs[order]
        if fs[0] <= f_stop:
            break
        # sorted, so fs[-1] - fs[0] is the spread; test x only when f has converged
        if fs[-1] - fs[0] <= ftol * (1.0 + abs(fs[0])) and (
            np.max(np.abs(sim[1:] - sim[0])) <= xtol * (1.0 + np.max(np.abs(sim[0])))
        ):
            break
        it += 1
        c = (sim.sum(axis=0) - sim[-1]) / n
        xr = 2.0 * c - sim[-1]
        fr = f(xr)
        evals += 1
        if fr < fs[0]:
            xe = c + 2.0 * (c - sim[-1])
            fe = f(xe)
            evals += 1
            sim[-1], fs[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < fs[-2]:
            sim[-1], fs[-1] = xr, fr
        else:
            if fr < fs[-1]:  # outside contraction
                xc = c + 0.5 * (xr - c)
                fc = f(xc)
                evals += 1
                accept = fc <= fr
            else:  # inside contraction
                xc = c + 0.5 * (sim[-1] - c)
                fc = f(xc)
                evals += 1
                accept = fc < fs[-1]
            if accept:
                sim[-1], fs[-1] = xc, fc
            else:  # shrink towards the best vertex
                sim[1:] = sim[0] + 0.5 * (sim[1:] - sim[0])
                fs[1:] = [f(v) for v in sim[1:]]
                evals += n
    best = int(np.argmin(fs))
    return NMResult(sim[best].copy(), float(fs[best]), it, evals)
