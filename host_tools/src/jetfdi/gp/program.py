"""Partial evaluation for fitting: inside Nelder-Mead only the parameters
change, so every parameter-free subtree is computed once per fit and the
rest becomes a short instruction list. Same operator semantics as
``tree.evaluate`` (the same ``OPERATORS``), so the values are identical."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from jetfdi.gp.primitives import OPERATORS, Array
from jetfdi.gp.tree import CONST, PARAM, VAR, Tree

# instructions: (0, k) push param k; (1, fn) a=pop, b=pop, push fn(a, b);
# (2, fn, b) a=pop, push fn(a, b); (3, fn, a) b=pop, push fn(a, b)
Instr = tuple[Any, ...]


class Program:
    __slots__ = ("constant", "instrs", "n_rows")

    def __init__(self, tree: Tree, X: Array) -> None:
        self.n_rows = X.shape[1]
        instrs: list[Instr] = []
        # stack of (static?, value)
        stack: list[tuple[bool, Any]] = []
        with np.errstate(all="ignore"):
            for kind, value in reversed(tree):
                if kind == VAR:
                    stack.append((True, X[int(value)]))
                elif kind == CONST:  # numpy scalar: 1/0 is inf, not ZeroDivisionError
                    stack.append((True, np.float64(value)))
                elif kind == PARAM:
                    instrs.append((0, int(value)))
                    stack.append((False, None))
                else:
                    fn: Callable[[Any, Any], Any] = OPERATORS[int(value)].numpy
                    sa, a = stack.pop()
                    sb, b = stack.pop()
                    if sa and sb:
                        stack.append((True, fn(a, b)))
                        continue
                    if sa:
                        instrs.append((3, fn, a))
                    elif sb:
                        instrs.append((2, fn, b))
                    else:
                        instrs.append((1, fn))
                    stack.append((False, None))
        static, val = stack[0]
        self.constant: Array | None = None
        if static:
            self.constant = np.broadcast_to(np.asarray(val, dtype=np.float64), (self.n_rows,))
        self.instrs = instrs

    def __call__(self, params: Sequence[float] | Array) -> Array:
        if self.constant is not None:
            return self.constant
        stack: list[Any] = []
        push, pop = stack.append, stack.pop
        for ins in self.instrs:
            op = ins[0]
            if op == 0:
                push(np.float64(params[ins[1]]))
            elif op == 1:
                a = pop()
                push(ins[1](a, pop()))
            elif op == 2:
                push(ins[1](pop(), ins[2]))
            else:
                push(ins[1](ins[2], pop()))
        out = stack[0]
        if np.ndim(out) == 0:
            return np.full(self.n_rows, float(out))
        return out  # type: ignore[no-any-return]
