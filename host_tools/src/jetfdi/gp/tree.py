"""Expression trees as flat prefix tuples of nodes.

A node is ``(kind, value)``: ``(OP, i)`` an operator index into
``primitives.OPERATORS``, ``(VAR, j)`` input column j, ``(CONST, c)`` an
evolved numeric constant, ``(PARAM, k)`` the k-th fitted parameter. Tuples
are hashable, so a structure is its own cache key. A subtree is found by
counting arities (DEAP ``searchSubtree``), so mutation and crossover are
slice swaps. The same walk evaluates (numpy), converts to sympy and prints.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from jetfdi.gp.primitives import DIV, MUL, OPERATORS, POW, SUB, Array

if TYPE_CHECKING:  # sympy is imported by the functions that convert to it
    import sympy

OP, VAR, CONST, PARAM = 0, 1, 2, 3
Node = tuple[int, float]
Tree = tuple[Node, ...]


def arity(node: Node) -> int:
    return OPERATORS[int(node[1])].arity if node[0] == OP else 0


def subtree_end(tree: Tree, start: int) -> int:
    """Index one past the subtree rooted at ``start``."""
    need = 1
    i = start
    while need:
        need += arity(tree[i]) - 1
        i += 1
    return i


def has_variable_exponent(tree: Tree) -> bool:
    """True if an input appears inside the exponent of a power (|x|^N2)."""
    for i, (kind, v) in enumerate(tree):
        if kind == OP and int(v) == POW:
            b_end = subtree_end(tree, i + 1)
            if any(k == VAR for k, _ in tree[b_end : subtree_end(tree, b_end)]):
                return True
    return False


def depth(tree: Tree) -> int:
    best, stack = 0, [0]
    for node in tree:
        d = stack.pop()
        best = max(best, d)
        stack.extend([d + 1] * arity(node))
    return best


def random_tree(
    rng: np.random.Generator,
    n_vars: int,
    max_depth: int,
    full: bool,
    p_const: float,
    constants: Sequence[float],
) -> Tree:
    """Koza's grow (``full=False``) or full method, iteratively (no recursion)."""
    out: list[Node] = []
    pending = [0]  # depths of the slots still to fill, in prefix order
    while pending:
        d = pending.pop()
        leaf_p = 0.0 if (full and d < max_depth) else (1.0 if d >= max_depth else 0.3)
        if (d > 0 and rng.random() < leaf_p) or d >= max_depth:
            if rng.random() < p_const:
                out.append((CONST, float(constants[int(rng.integers(len(constants)))])))
            else:
                out.append((VAR, int(rng.integers(n_vars))))
        else:
            op = int(rng.integers(len(OPERATORS)))
            out.append((OP, op))
            pending.extend([d + 1] * OPERATORS[op].arity)
    return tuple(out)


def evaluate(
    tree: Tree, X: Array, params: Sequence[float] | Array = (), real: type = np.float64
) -> Array:
    """Stack interpreter over whole columns; ``X`` is (n_vars, n_rows).
    ``real`` np.float32 evaluates every operation in single precision with
    the constants rounded to it, as generated C built in ``float`` does."""
    stack: list[Array | float] = []
    if real is not np.float64:
        X = np.asarray(X, dtype=real)
    ops = OPERATORS
    for kind, value in reversed(tree):
        if kind == VAR:
            stack.append(X[int(value)])
        elif kind == CONST:  # numpy scalars: IEEE inf/nan, never a Python exception
            stack.append(real(value))
        elif kind == PARAM:
            stack.append(real(params[int(value)]))
        else:
            a = stack.pop()
            b = stack.pop()
            stack.append(ops[int(value)].numpy(a, b))
    out = stack[0]
    if np.ndim(out) == 0:
        return np.full(X.shape[1], out, dtype=real)
    return np.asarray(out, dtype=real)


def to_sympy(
    tree: Tree, var_symbols: Sequence[sympy.Symbol], param_symbols: Sequence[sympy.Symbol] = ()
) -> sympy.Expr:
    stack: list[sympy.Expr] = []
    for kind, value in reversed(tree):
        if kind == VAR:
            stack.append(var_symbols[int(value)])
        elif kind == CONST:
            stack.append(_sympy_number(value))
        elif kind == PARAM:
            stack.append(param_symbols[int(value)])
        else:
            a = stack.pop()
            b = stack.pop()
            if a.is_Number and b.is_Number:
                stack.append(_fold(int(value), a, b))
            else:
                stack.append(OPERATORS[int(value)].sympy(a, b))
    return stack[0]


def _fold(op: int, a: sympy.Expr, b: sympy.Expr) -> sympy.Expr:
    """Two numbers combine as the evaluators compute them (IEEE doubles), not
    exactly: sympy's exact 7**(10**9) would never finish. Non-finite -> nan,
    which simplification leaves alone."""
    import sympy

    with np.errstate(all="ignore"):
        v = float(OPERATORS[op].numpy(np.float64(float(a)), np.float64(float(b))))
    return _sympy_number(v) if math.isfinite(v) else sympy.nan


def _sympy_number(value: float) -> sympy.Expr:
    import sympy

    if float(value).is_integer() and abs(value) < 1e15:
        return sympy.Integer(int(value))
    return sympy.Float(value)


def to_infix(tree: Tree, names: Sequence[str], param_names: Sequence[str] | None = None) -> str:
    """Readable infix; ``^`` printed as |a|^b unless the exponent is an even integer."""
    stack: list[tuple[str, int]] = []  # (text, precedence)
    for kind, value in reversed(tree):
        if kind == VAR:
            stack.append((names[int(value)], 9))
        elif kind == CONST:
            stack.append((f"{value:.12g}", 9 if value >= 0 else 0))
        elif kind == PARAM:
            k = int(value)
            stack.append((param_names[k] if param_names else f"p{k}", 9))
        else:
            op = OPERATORS[int(value)]
            (a, pa), (b, pb) = stack.pop(), stack.pop()
            if int(value) == POW:
                even = b.lstrip("-").isdigit() and int(b) % 2 == 0
                base = f"({a})" if pa < 9 else a
                stack.append(
                    (f"{base if even else '|' + a + '|'}^{b if pb >= 9 else '(' + b + ')'}", 3)
                )
                continue
            right_strict = int(value) in (SUB, DIV)
            left = a if pa >= op.precedence else f"({a})"
            right = (
                b
                if (pb > op.precedence or (pb == op.precedence and not right_strict))
                else f"({b})"
            )
            stack.append((f"{left} {op.symbol} {right}", op.precedence))
    return stack[0][0]


def size(tree: Tree) -> int:
    return len(tree)


def replace_subtree(tree: Tree, start: int, new: Tree) -> Tree:
    return tree[:start] + new + tree[subtree_end(tree, start) :]


__all__ = [
    "CONST",
    "DIV",
    "MUL",
    "OP",
    "PARAM",
    "POW",
    "SUB",
    "VAR",
    "Node",
    "Tree",
    "arity",
    "depth",
    "evaluate",
    "random_tree",
    "replace_subtree",
    "size",
    "subtree_end",
    "to_infix",
    "to_sympy",
]
