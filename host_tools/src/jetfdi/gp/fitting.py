"""Parameter insertion and fitting (thesis 2.4.5, 3.1.2).

A structure f(x) becomes ``p_a + p_b * f(x; p_0..p_k)``: its evolved
constants turn into parameters (started at their evolved values) and, while
slots remain, variable leaves are scaled (``x -> p x``, started at 1), up to
``max_params`` in all. The outer two are the linear scaling: for given inner
parameters they have a closed-form least-squares solution (variable
projection), so Nelder-Mead searches only the inner ones — the thesis fitted
all of them by simplex. Several initial simplices: the evolved values, then
random points of ``init_range`` (thesis R_p). Fitness is 1/MSE (eq. 3.1.1).

Fault indices (``fit_index``) have no outer scaling: their residual removes
the healthy mean and the tree walk compares it with a threshold set on the
index itself, so offset and scale are the index's own business (the thesis
loss needs the coefficients, the margin loss ignores them). All their
parameters are inside and Nelder-Mead searches them all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from jetfdi.gp import kernel
from jetfdi.gp.primitives import ADD, MUL, Array
from jetfdi.gp.program import Program
from jetfdi.gp.tree import CONST, OP, PARAM, VAR, Node, Tree


@dataclass(frozen=True)
class Parameterised:
    tree: Tree  # full model: p_a + p_b * inner
    n_inner: int  # parameters 0..n_inner-1 are inside f; then p_a, p_b
    initial: tuple[float, ...]  # starting values of the inner parameters


@dataclass(frozen=True)
class FitResult:
    params: tuple[float, ...]  # inner..., then p_a, p_b when the model has the outer scaling
    loss: float  # MSE (K^2) for detection models, the index loss for fault indices
    evaluations: int

    @property
    def fitness(self) -> float:
        """1/MSE (thesis eq. 3.1.1); meaningful for MSE fits only."""
        return 0.0 if not math.isfinite(self.loss) else 1.0 / max(self.loss, 1e-300)


def parameterise(structure: Tree, max_params: int, outer: bool = True) -> Parameterised:
    """Insert up to ``max_params`` parameters (two of them the linear scaling
    when ``outer``; without it, the tree is the inner part alone)."""
    slots = max_params - 2 if outer else max_params
    inner: list[Node] = []
    initial: list[float] = []
    k = 0
    for node in structure:  # constants first
        if node[0] == CONST and k < slots:
            inner.append((PARAM, k))
            initial.append(float(node[1]))
            k += 1
        else:
            inner.append(node)
    if k < slots:  # then scale variable leaves, in order of appearance
        scaled: list[Node] = []
        for node in inner:
            if node[0] == VAR and k < slots:
                scaled.extend([(OP, MUL), (PARAM, k), node])
                initial.append(1.0)
                k += 1
            else:
                scaled.append(node)
        inner = scaled
    if not outer:
        return Parameterised(tuple(inner), k, tuple(initial))
    full = ((OP, ADD), (PARAM, k), (OP, MUL), (PARAM, k + 1), *inner)
    return Parameterised(tuple(full), k, tuple(initial))


def inner_tree(p: Parameterised) -> Tree:
    return p.tree[4:]


def _guesses(
    p: Parameterised,
    rng: np.random.Generator,
    starts: int,
    init_range: tuple[float, float],
    first_guess: tuple[float, ...] | None,
) -> Array:
    """The initial points: the given or evolved values, then random points of init_range."""
    guesses = [np.array(first_guess if first_guess is not None else p.initial, dtype=np.float64)]
    if first_guess is not None:
        guesses.append(np.array(p.initial, dtype=np.float64))
    lo, hi = init_range
    while len(guesses) < starts:
        guesses.append(rng.uniform(lo, hi, p.n_inner))
    return np.array(guesses[: max(starts, 1)])


@np.errstate(all="ignore")  # non-finite values are handled, never warned about
def fit(
    p: Parameterised,
    X: Array,
    y: Array,
    rng: np.random.Generator,
    starts: int,
    iterations: int,
    min_error: float,
    init_range: tuple[float, float],
    first_guess: tuple[float, ...] | None = None,
) -> FitResult:
    """Best of ``starts`` Nelder-Mead runs over the inner parameters (compiled:
    ``gp.kernel``); stops early once the MSE is below ``min_error``."""
    program = Program(inner_tree(p), X)
    y = np.ascontiguousarray(y, dtype=np.float64)
    if program.constant is not None:  # no parameter inside: only the linear scaling
        assert p.n_inner == 0  # a parameter always reaches the output
        a, b, mse = kernel.scale(program.constant, y)
        return FitResult((a, b), mse, 1)
    theta, a, b, mse, evals = kernel.fit_starts(
        program.code,
        program.static,
        program.depth,
        y,
        _guesses(p, rng, starts, init_range, first_guess),
        iterations,
        min_error,
    )
    return FitResult((*map(float, theta), a, b), mse, evals)


@np.errstate(all="ignore")
def fit_index(
    p: Parameterised,
    X: Array,
    group: npt.NDArray[np.int64],
    role: npt.NDArray[np.int64],
    kind: int,
    rng: np.random.Generator,
    starts: int,
    iterations: int,
    init_range: tuple[float, float],
    first_guess: tuple[float, ...] | None = None,
) -> FitResult:
    """Best of ``starts`` Nelder-Mead runs of an index loss
    (``kernel.separation_loss``) over all parameters of ``p`` (no outer scaling)."""
    program = Program(p.tree, X)
    if program.constant is not None:  # nothing to fit
        theta = np.zeros(0)
        loss = kernel.separation_loss(program.constant, theta, group, role, kind)
        return FitResult((), float(loss), 1)
    theta, loss, evals = kernel.fit_index_starts(
        program.code,
        program.static,
        program.depth,
        group,
        role,
        kind,
        _guesses(p, rng, starts, init_range, first_guess),
        iterations,
    )
    return FitResult(tuple(map(float, theta)), float(loss), evals)
