"""Symbolic simplification of structures with sympy before parameter fitting
(thesis 3.1.2, Fig. 3.1).

A tree goes to sympy (whose constructors already collect like terms and
powers), optionally through ``sympy.cancel``, and comes back as a tree. The
way back respects ``primitives``: sympy's ``b**n`` for odd n is rebuilt as
``b * b^(n-1)`` (|b|^even = b^even), ``Abs(b)**e`` as ``b ^ e``, and a
non-integer power of a base sympy cannot prove non-negative is refused, so
the result computes exactly the function the input did. The shortest of the
candidates wins; the input is always a candidate.

Bounded by structure, never by the clock, so a result cannot depend on
machine load and no input can make a run grow without limit: structures
above ``max_nodes`` are not sent to sympy; ``cancel`` (which multiplies
polynomials out) only sees expressions with numeric exponents of magnitude
at most 4, few operations, and an expansion whose term count, bounded from
the expression's shape (``expansion_terms``), stays under
``MAX_EXPANSION_TERMS``: nested powers of sums, ((a + b + ...)^4)^4, would
otherwise expand to millions of terms (a training run once grew past 4 GiB);
converting back stops as soon as the result would be longer than the best so
far. ``SimplifyStats`` counts what happened.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy

from jetfdi.gp.primitives import ADD, DIV, MUL, POW, SUB, check_operators
from jetfdi.gp.tree import CONST, OP, PARAM, VAR, Tree, size, to_sympy

# numpy and sympy must agree on every operator before any formula is
# simplified (once, where sympy is first used)
check_operators()


class UnconvertibleError(ValueError):
    """A sympy expression has no exact equivalent in the operator set."""


MAX_EXPANSION_TERMS = 2000


@dataclass
class SimplifyStats:
    shortened: int = 0
    skipped_large: int = 0  # over max_nodes: not sent to sympy
    skipped_cancel: int = 0  # cancel not tried: its expansion could be large


def symbols(n_vars: int) -> tuple[sympy.Symbol, ...]:
    return tuple(sympy.Symbol(f"x{i}", real=True) for i in range(n_vars))


def param_symbols(n: int) -> tuple[sympy.Symbol, ...]:
    return tuple(sympy.Symbol(f"p{i}", real=True) for i in range(n))


def _bin(op: int, a: Tree, b: Tree) -> Tree:
    return ((OP, op), *a, *b)


def _const(v: float) -> Tree:
    return ((CONST, float(v)),)


def _fold(op: int, parts: list[Tree]) -> Tree:
    out = parts[0]
    for p in parts[1:]:
        out = _bin(op, out, p)
    return out


def from_sympy(
    expr: sympy.Expr,
    var_symbols: tuple[sympy.Symbol, ...],
    par_symbols: tuple[sympy.Symbol, ...] = (),
    max_nodes: int = 10_000,
) -> Tree:
    """Exact conversion back to a tree; raises UnconvertibleError, also as soon
    as an Add or Mul has more operands than ``max_nodes`` allows (an expanded
    polynomial can have thousands of terms, and folding them is quadratic)."""
    index = {s: i for i, s in enumerate(var_symbols)}
    pindex = {s: i for i, s in enumerate(par_symbols)}

    # Explicit work stack instead of recursion (deep expressions are legal).
    # Each frame: (expr, phase, collected children)
    def leaf(e: sympy.Expr) -> Tree | None:
        if e.is_Symbol:
            if e in index:
                return ((VAR, index[e]),)
            if e in pindex:
                return ((PARAM, pindex[e]),)
            raise UnconvertibleError(f"unknown symbol {e}")
        if e.is_Number or e.is_NumberSymbol:
            if e.is_finite is False or e is sympy.nan or e.is_real is False:
                raise UnconvertibleError(f"non-finite constant {e}")
            return _const(float(e))
        return None

    def convert(e: sympy.Expr) -> Tree:
        t = leaf(e)
        if t is not None:
            return t
        if isinstance(e, sympy.Add | sympy.Mul) and 2 * len(e.args) > max_nodes:
            raise UnconvertibleError(f"{len(e.args)} operands exceed the {max_nodes}-node limit")
        if isinstance(e, sympy.Add):
            pos, neg = [], []
            for term in e.as_ordered_terms():
                c, _ = term.as_coeff_Mul()
                if c.is_Number and c < 0:
                    neg.append(convert(-term))
                else:
                    pos.append(convert(term))
            if not pos:
                return _bin(SUB, _const(0.0), _fold(ADD, neg))
            out = _fold(ADD, pos)
            return _bin(SUB, out, _fold(ADD, neg)) if neg else out
        if isinstance(e, sympy.Mul):
            c, factors = e.as_coeff_mul()
            num: list[Tree] = []
            den: list[Tree] = []
            for f in factors:
                if isinstance(f, sympy.Pow) and f.exp.is_Integer and f.exp < 0:
                    den.append(convert(f.base ** (-f.exp)))
                else:
                    num.append(convert(f))
            if c != 1:
                num.insert(0, _const(float(c)))
            top = _fold(MUL, num) if num else _const(1.0)
            return _bin(DIV, top, _fold(MUL, den)) if den else top
        if isinstance(e, sympy.Pow):
            b, x = e.base, e.exp
            if x.is_Integer:
                n = int(x)
                if n < 0:
                    return _bin(DIV, _const(1.0), convert(b ** (-n)))
                if n % 2 == 0:
                    return _bin(POW, convert(b), _const(float(n)))
                if n == 1:
                    return convert(b)
                return _bin(MUL, convert(b), _bin(POW, convert(b), _const(float(n - 1))))
            if isinstance(b, sympy.Abs):
                return _bin(POW, convert(b.args[0]), convert(x))
            if b.is_nonnegative:
                return _bin(POW, convert(b), convert(x))
            raise UnconvertibleError(f"power of a possibly negative base: {e}")
        if isinstance(e, sympy.Abs):
            return _bin(POW, convert(e.args[0]), _const(1.0))
        raise UnconvertibleError(f"no operator for {type(e).__name__}: {e}")

    try:
        return convert(expr)
    except RecursionError as exc:  # pragma: no cover - bounded by max_nodes upstream
        raise UnconvertibleError("expression too deep") from exc


def expansion_terms(expr: sympy.Expr) -> float:
    """An upper bound on the number of terms of ``expr`` multiplied out: a
    sum adds its parts' counts, a product multiplies them, an integer power n
    of t terms has at most C(t + n - 1, n), and anything else counts as one
    generator whose arguments are counted too (largest wins). Iterative."""
    counts: dict[sympy.Basic, float] = {}
    for node in sympy.postorder_traversal(expr):
        if node in counts:
            continue
        args = [counts[a] for a in node.args]
        if not args:
            c = 1.0
        elif isinstance(node, sympy.Add):
            c = sum(args)
        elif isinstance(node, sympy.Mul):
            c = math.prod(args)
        elif isinstance(node, sympy.Pow) and node.exp.is_Integer:
            n, t = abs(int(node.exp)), args[0]
            c = math.comb(int(min(t, 1e6)) + n - 1, n) if n <= 64 else math.inf
        else:
            c = max(args)
        counts[node] = min(c, math.inf)
    return counts.get(expr, 1.0)


def _cancel_is_bounded(expr: sympy.Expr, max_nodes: int) -> bool:
    """cancel() multiplies polynomials out: only try it where that stays small
    (numeric exponents of magnitude <= 4, few operations, few terms)."""
    for p in expr.atoms(sympy.Pow):
        if not p.exp.is_Number or abs(float(p.exp)) > 4:
            return False
    if sympy.count_ops(expr) > max_nodes:
        return False
    return expansion_terms(expr) <= MAX_EXPANSION_TERMS


def simplify(
    tree: Tree,
    n_vars: int,
    max_nodes: int = 40,
    stats: SimplifyStats | None = None,
) -> Tree:
    """The shortest exact equivalent found (the input if none)."""
    st = stats if stats is not None else SimplifyStats()
    if size(tree) > max_nodes:
        st.skipped_large += 1
        return tree
    syms = symbols(n_vars)
    best = tree
    try:
        expr = to_sympy(tree, syms)
        stages: list[tuple[str, sympy.Expr]] = [("construct", expr)]
        if _cancel_is_bounded(expr, max_nodes):
            stages.append(("cancel", sympy.cancel(expr)))
        else:
            st.skipped_cancel += 1
        for _, e in stages:
            if e.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
                continue
            try:
                cand = from_sympy(e, syms, max_nodes=len(best))
            except UnconvertibleError:
                continue
            if size(cand) < size(best):
                best = cand
    except (TypeError, ValueError, ZeroDivisionError, OverflowError, RecursionError):
        pass
    if best is not tree:
        st.shortened += 1
    return best


__all__ = [
    "SimplifyStats",
    "UnconvertibleError",
    "expansion_terms",
    "from_sympy",
    "param_symbols",
    "simplify",
    "symbols",
]
