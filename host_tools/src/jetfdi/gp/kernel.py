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


# Objectives Nelder-Mead minimises (numba caches no function that takes a
# function, so the kind is a number and ``objective`` dispatches on it).
MSE = 0  # detection models: MSE after the optimal linear scaling (eq. 3.1.1)
THESIS = 1  # fault indices, thesis eq. 4.1.2-4.1.6 with the norm term as a penalty
MARGIN = 2  # fault indices, ours: worst-case class separation over the pooled spread
# Guard of every inverse in THESIS: 1/x becomes 1/(x + EPS) (inputs are
# normalised to [0, 1], so index values and their shifts are of order 1).
EPS = 1e-6

# code, static, stack, ym, dy, syy (MSE); group of each row, role of each
# group (0 healthy, 1 class A, 2 class B), objective kind (index objectives)
Context = tuple[np.ndarray, Array, Array, float, Array, float, np.ndarray, np.ndarray, int]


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
def group_moments(f: Array, group: np.ndarray, n_groups: int) -> tuple[Array, Array]:
    """Mean and (population) variance of f within each group, in row order."""
    mean = np.zeros(n_groups)
    count = np.zeros(n_groups)
    for r in range(f.shape[0]):
        mean[group[r]] += f[r]
        count[group[r]] += 1.0
    for g in range(n_groups):
        mean[g] /= max(count[g], 1.0)
    var = np.zeros(n_groups)
    for r in range(f.shape[0]):
        d = f[r] - mean[group[r]]
        var[group[r]] += d * d
    for g in range(n_groups):
        var[g] /= max(count[g], 1.0)
    return mean, var


@_jit
def separation_loss(
    f: Array, theta: Array, group: np.ndarray, role: np.ndarray, kind: int
) -> float:
    """The index objectives, to be minimised; inf when f is not finite or
    (MARGIN) carries no information. Group 0 is the healthy set.

    THESIS (eq. 4.1.2-4.1.6): fit1 = sum over class A of |shift from healthy|,
    fit2 = 1 / sum over class B of |shift|, fit3 = 1 / sum of the variances,
    fit4 = ||theta|| + 1/||theta||. The thesis maximises fit1 + fit2 + fit3
    + fit4, which rewards large coefficients, the opposite of its stated
    intent ("remain within a limited band"): here fit4 is a penalty, loss =
    -(fit1 + fit2 + fit3) + fit4, smallest at ||theta|| = 1. An index that
    is constant on every set is refused by both kinds (inf): fit3 would
    otherwise reward it without limit.

    MARGIN (ours, invariant to the index's offset and scale): (largest
    class-B shift - smallest class-A shift) / pooled within-set spread; below
    zero the worst class-A fault is further from healthy than the worst
    class-B fault, in units of the index's own scatter."""
    n_groups = role.shape[0]
    mean, var = group_moments(f, group, n_groups)
    for g in range(n_groups):
        if not (math.isfinite(mean[g]) and math.isfinite(var[g])):
            return math.inf
    pooled = 0.0
    for g in range(n_groups):
        pooled += var[g]
    spread = math.sqrt(pooled / n_groups)
    if not spread > 1e-12 * (1.0 + abs(mean[0])):
        return math.inf  # (numerically) constant on every set: no index
    if kind == THESIS:
        fit1 = 0.0
        shift_b = 0.0
        total_var = 0.0
        for g in range(n_groups):
            d = abs(mean[g] - mean[0])
            if role[g] == 1:
                fit1 += d
            elif role[g] == 2:
                shift_b += d
            total_var += var[g]
        norm = 0.0
        for k in range(theta.shape[0]):
            norm += theta[k] * theta[k]
        norm = math.sqrt(norm)
        return -(fit1 + 1.0 / (shift_b + EPS) + 1.0 / (total_var + EPS)) + (
            norm + 1.0 / (norm + EPS)
        )
    worst_a = math.inf
    worst_b = 0.0
    for g in range(n_groups):
        d = abs(mean[g] - mean[0])
        if role[g] == 1:
            worst_a = min(worst_a, d)
        elif role[g] == 2:
            worst_b = max(worst_b, d)
    return (worst_b - worst_a) / spread


@_jit
def objective(ctx: Context, theta: Array) -> float:
    """What Nelder-Mead minimises: by kind, the scaled MSE or an index loss."""
    code, static, stack, ym, dy, syy, group, role, kind = ctx
    f = run(code, static, theta, stack)
    if kind == MSE:
        return linear_scaling(f, ym, dy, syy)[2]
    return separation_loss(f, theta, group, role, kind)


@_jit
def nelder_mead(
    ctx: Context, x0: Array, max_iter: int, f_stop: float
) -> tuple[Array, float, int, int]:
    """Minimise objective(ctx, x) by Nelder-Mead as in thesis 2.4.5: initial simplex of x0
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
        fs[i] = objective(ctx, sim[i])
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
        fr = objective(ctx, xr)
        evals += 1
        if fr < fs[0]:
            for k in range(n):
                xe[k] = c[k] + 2.0 * (c[k] - sim[n, k])
            fe = objective(ctx, xe)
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
                fc = objective(ctx, xc)
                evals += 1
                accept = bool(fc <= fr)
            else:  # inside contraction
                for k in range(n):
                    xc[k] = c[k] + 0.5 * (sim[n, k] - c[k])
                fc = objective(ctx, xc)
                evals += 1
                accept = bool(fc < fs[n])
            if accept:
                sim[n] = xc
                fs[n] = fc
            else:  # shrink towards the best vertex
                for i in range(1, n + 1):
                    for k in range(n):
                        sim[i, k] = sim[0, k] + 0.5 * (sim[i, k] - sim[0, k])
                    fs[i] = objective(ctx, sim[i])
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
    """Best of one Nelder-Mead run per row of ``guesses`` on the scaled MSE
    (stops early once below f_stop). Returns (theta, a, b, mse, evaluations)."""
    ym, dy, syy = target(y)
    stack = np.empty((max(depth, 1), y.shape[0]))
    none = np.zeros(0, dtype=np.int64)
    ctx = (code, static, stack, ym, dy, syy, none, none, MSE)
    best_theta, _, evals = _best_of(ctx, guesses, max_iter, f_stop)
    a, b, mse = linear_scaling(run(code, static, best_theta, stack), ym, dy, syy)
    return best_theta, a, b, mse, evals


def fit_index_starts(
    code: np.ndarray,
    static: Array,
    depth: int,
    group: np.ndarray,
    role: np.ndarray,
    kind: int,
    guesses: Array,
    max_iter: int,
) -> tuple[Array, float, int]:
    """Best of one Nelder-Mead run per row of ``guesses`` on an index loss
    (``separation_loss``). Returns (theta, loss, evaluations)."""
    stack = np.empty((max(depth, 1), group.shape[0]))
    dummy = np.zeros(0)
    ctx = (code, static, stack, 0.0, dummy, 0.0, group, role, kind)
    theta, loss, evals = _best_of(ctx, guesses, max_iter, -math.inf)
    return theta, loss, evals


def _best_of(
    ctx: Context, guesses: Array, max_iter: int, f_stop: float
) -> tuple[Array, float, int]:
    best_theta, best, evals = guesses[0].copy(), math.inf, 0
    for g in guesses:
        x, fx, _, e = nelder_mead(ctx, g, max_iter, f_stop)
        evals += e
        if fx < best:
            best, best_theta = fx, x
        if best <= f_stop:
            break
    return best_theta, best, evals
