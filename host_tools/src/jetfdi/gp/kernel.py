"""The compiled inner loop of parameter fitting (numba, nopython): the stack
machine that evaluates a partially evaluated program (``program.Program``),
the closed-form linear scaling and Nelder-Mead from several starts.

Why compiled: with 20 training rows a numpy call costs more than its
arithmetic, and Nelder-Mead evaluates a structure about a thousand times, so
the Python version spent 90 % of a GP run in interpreter overhead.

Same arithmetic as ``primitives.OPERATORS`` (``_apply`` is checked against
them on a grid with zeros and negatives, tests/python/test_gp.py), IEEE with
numpy's error model (1/0 is inf, never an exception); sums run in row order,
so a run is bit-for-bit repeatable. Every loop is bounded by its arguments.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from jetfdi.gp.primitives import ADD, DIV, MUL, SUB, Array

# instruction kinds (columns of a program's code: kind, op, arg)
PUSH_PARAM = 0  # push params[arg]
APPLY = 1  # a = pop, b = pop, push a op b
APPLY_STATIC_B = 2  # a = pop, push a op static[arg]
APPLY_STATIC_A = 3  # b = pop, push static[arg] op b

_jit = nb.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _apply(op: int, a: float, b: float) -> float:
    if op == ADD:
        return a + b
    if op == SUB:
        return a - b
    if op == MUL:
        return a * b
    if op == DIV:
        return a / b
    return abs(a) ** b  # type: ignore[no-any-return]  # POW: |a|^b


@_jit
def apply_rows(op: int, a: Array, b: Array) -> Array:
    """``a op b`` row by row (the kernel's arithmetic, for the semantics test)."""
    out = np.empty(a.shape[0])
    for r in range(a.shape[0]):
        out[r] = _apply(op, a[r], b[r])
    return out


@_jit
def run(code: np.ndarray, static: Array, params: Array, stack: Array) -> Array:
    """Evaluate a program on every row; ``stack`` is (depth, rows) workspace."""
    n = static.shape[1]
    sp = 0
    for i in range(code.shape[0]):
        kind, op, arg = code[i, 0], code[i, 1], code[i, 2]
        if kind == PUSH_PARAM:
            v = params[arg]
            for r in range(n):
                stack[sp, r] = v
            sp += 1
        elif kind == APPLY:
            for r in range(n):
                stack[sp - 2, r] = _apply(op, stack[sp - 1, r], stack[sp - 2, r])
            sp -= 1
        elif kind == APPLY_STATIC_B:
            for r in range(n):
                stack[sp - 1, r] = _apply(op, stack[sp - 1, r], static[arg, r])
        else:
            for r in range(n):
                stack[sp - 1, r] = _apply(op, static[arg, r], stack[sp - 1, r])
    return stack[0]  # type: ignore[no-any-return]


@_jit
def linear_scaling(f: Array, ym: float, dy: Array, syy: float) -> tuple[float, float, float]:
    """(a, b, mse) minimising mean((a + b f - y)^2), dy = y - mean(y),
    syy = sum(dy^2); mse is inf when f is not finite."""
    n = f.shape[0]
    s = 0.0
    for r in range(n):
        s += f[r]
    fm = s / n
    if not math.isfinite(fm):
        return 0.0, 0.0, math.inf
    sff = 0.0
    sfy = 0.0
    for r in range(n):
        d = f[r] - fm
        sff += d * d
        sfy += d * dy[r]
    if not (math.isfinite(sff) and math.isfinite(sfy)):
        return 0.0, 0.0, math.inf
    if sff <= 1e-24 * max(1.0, fm * fm) * n:  # f is (numerically) constant
        return ym, 0.0, syy / n
    b = sfy / sff
    a = ym - b * fm
    return a, b, max(syy - b * sfy, 0.0) / n  # residual sum of squares, closed form


Context = tuple[np.ndarray, Array, Array, float, Array, float]  # code, static, stack, ym, dy, syy


@_jit
def target(y: Array) -> tuple[float, Array, float]:
    """(mean(y), y - mean(y), sum((y - mean(y))^2)), summed in row order."""
    n = y.shape[0]
    ym = 0.0
    for r in range(n):
        ym += y[r]
    ym /= n
    dy = y - ym
    syy = 0.0
    for r in range(n):
        syy += dy[r] * dy[r]
    return ym, dy, syy


@_jit
def scale(f: Array, y: Array) -> tuple[float, float, float]:
    """``linear_scaling`` of f against the target y."""
    ym, dy, syy = target(y)
    return linear_scaling(f, ym, dy, syy)


@_jit
def scaled_mse(ctx: Context, theta: Array) -> float:
    """The fitting objective: MSE after the optimal linear scaling."""
    code, static, stack, ym, dy, syy = ctx
    return linear_scaling(run(code, static, theta, stack), ym, dy, syy)[2]


@_jit
def nelder_mead(
    ctx: Context, x0: Array, max_iter: int, f_stop: float
) -> tuple[Array, float, int, int]:
    """Minimise scaled_mse(ctx, x) by Nelder-Mead as in thesis 2.4.5 (the
    objective is fixed: numba caches no compiled function that takes a
    function as an argument): initial simplex of x0
    and x0 with 5 % added to one coordinate each (0.00025 for a zero
    coordinate, as MATLAB's fminsearch); reflection 1, expansion 2,
    contraction 1/2, shrink 1/2. Stops at max_iter iterations, below f_stop,
    or when the simplex has collapsed (x and f within 1e-10 / 1e-14
    relative). Ties keep their order (stable sort). Returns (x, f(x),
    iterations, evaluations)."""
    xtol, ftol = 1e-10, 1e-14
    n = x0.shape[0]
    sim = np.empty((n + 1, n))
    fs = np.empty(n + 1)
    sim[0] = x0
    for i in range(n):
        sim[i + 1] = x0
        sim[i + 1, i] = x0[i] * 1.05 if x0[i] != 0.0 else 0.00025
    for i in range(n + 1):
        fs[i] = scaled_mse(ctx, sim[i])
    evals = n + 1
    xr = np.empty(n)
    xe = np.empty(n)
    xc = np.empty(n)
    c = np.empty(n)
    it = 0
    while it < max_iter:
        # stable insertion sort of the n + 1 vertices by value (NaN sorts last)
        for i in range(1, n + 1):
            j = i
            while j > 0 and (fs[j] < fs[j - 1] or (math.isnan(fs[j - 1]) and fs[j] == fs[j])):
                fs[j], fs[j - 1] = fs[j - 1], fs[j]
                for k in range(n):
                    sim[j, k], sim[j - 1, k] = sim[j - 1, k], sim[j, k]
                j -= 1
        if fs[0] <= f_stop:
            break
        if fs[n] - fs[0] <= ftol * (1.0 + abs(fs[0])):
            spread = 0.0
            big = 0.0
            for i in range(1, n + 1):
                for k in range(n):
                    spread = max(spread, abs(sim[i, k] - sim[0, k]))
            for k in range(n):
                big = max(big, abs(sim[0, k]))
            if spread <= xtol * (1.0 + big):
                break
        it += 1
        for k in range(n):
            s = 0.0
            for i in range(n + 1):
                s += sim[i, k]
            c[k] = (s - sim[n, k]) / n
            xr[k] = 2.0 * c[k] - sim[n, k]
        fr = scaled_mse(ctx, xr)
        evals += 1
        if fr < fs[0]:
            for k in range(n):
                xe[k] = c[k] + 2.0 * (c[k] - sim[n, k])
            fe = scaled_mse(ctx, xe)
            evals += 1
            if fe < fr:
                sim[n] = xe
                fs[n] = fe
            else:
                sim[n] = xr
                fs[n] = fr
        elif fr < fs[n - 1]:
            sim[n] = xr
            fs[n] = fr
        else:
            if fr < fs[n]:  # outside contraction
                for k in range(n):
                    xc[k] = c[k] + 0.5 * (xr[k] - c[k])
                fc = scaled_mse(ctx, xc)
                evals += 1
                accept = bool(fc <= fr)
            else:  # inside contraction
                for k in range(n):
                    xc[k] = c[k] + 0.5 * (sim[n, k] - c[k])
                fc = scaled_mse(ctx, xc)
                evals += 1
                accept = bool(fc < fs[n])
            if accept:
                sim[n] = xc
                fs[n] = fc
            else:  # shrink towards the best vertex
                for i in range(1, n + 1):
                    for k in range(n):
                        sim[i, k] = sim[0, k] + 0.5 * (sim[i, k] - sim[0, k])
                    fs[i] = scaled_mse(ctx, sim[i])
                evals += n
    best = 0
    for i in range(1, n + 1):
        if fs[i] < fs[best]:
            best = i
    return sim[best].copy(), fs[best], it, evals


def fit_starts(
    code: np.ndarray,
    static: Array,
    depth: int,
    y: Array,
    guesses: Array,
    max_iter: int,
    f_stop: float,
) -> tuple[Array, float, float, float, int]:
    """Best of one Nelder-Mead run per row of ``guesses`` (stops early once
    below f_stop). Returns (theta, a, b, mse, evaluations)."""
    ym, dy, syy = target(y)
    stack = np.empty((max(depth, 1), y.shape[0]))
    ctx = (code, static, stack, ym, dy, syy)
    best_theta, best, evals = guesses[0].copy(), math.inf, 0
    for g in guesses:
        x, fx, _, e = nelder_mead(ctx, g, max_iter, f_stop)
        evals += e
        if fx < best:
            best, best_theta = fx, x
        if best <= f_stop:
            break
    a, b, mse = linear_scaling(run(code, static, best_theta, stack), ym, dy, syy)
    return best_theta, a, b, mse, evals
