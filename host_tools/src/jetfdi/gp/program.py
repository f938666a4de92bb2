"""Partial evaluation for fitting: inside Nelder-Mead only the parameters
change, so every parameter-free subtree is computed once per fit (with the
numpy forms of ``primitives.OPERATORS``) and the rest becomes a short
instruction list for the compiled stack machine of ``gp.kernel``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.gp import kernel
from jetfdi.gp.primitives import OPERATORS, Array
from jetfdi.gp.tree import CONST, PARAM, VAR, Tree


class Program:
    """``code`` rows are (kind, operator, argument), kinds as in ``gp.kernel``;
    ``static`` holds the precomputed operands, one row each; ``depth`` is the
    stack the code needs."""

    __slots__ = ("code", "constant", "depth", "n_rows", "static")

    def __init__(self, tree: Tree, X: Array) -> None:
        self.n_rows = X.shape[1]
        code: list[tuple[int, int, int]] = []
        static: list[Array] = []
        stack: list[tuple[bool, Any]] = []  # (parameter-free?, value)
        dyn = depth = 0  # values on the kernel's stack, and their maximum
        with np.errstate(all="ignore"):
            for kind, value in reversed(tree):
                if kind == VAR:
                    stack.append((True, X[int(value)]))
                elif kind == CONST:  # numpy scalar: 1/0 is inf, not ZeroDivisionError
                    stack.append((True, np.float64(value)))
                elif kind == PARAM:
                    code.append((kernel.PUSH_PARAM, 0, int(value)))
                    stack.append((False, None))
                    dyn += 1
                    depth = max(depth, dyn)
                else:
                    op = int(value)
                    sa, a = stack.pop()
                    sb, b = stack.pop()
                    if sa and sb:
                        stack.append((True, OPERATORS[op].numpy(a, b)))
                        continue
                    if sa:
                        code.append((kernel.APPLY_STATIC_A, op, len(static)))
                        static.append(self._row(a))
                    elif sb:
                        code.append((kernel.APPLY_STATIC_B, op, len(static)))
                        static.append(self._row(b))
                    else:
                        code.append((kernel.APPLY, op, 0))
                        dyn -= 1
                    stack.append((False, None))
        is_static, val = stack[0]
        self.constant: Array | None = self._row(val) if is_static else None
        self.code: npt.NDArray[np.int64] = np.array(code, dtype=np.int64).reshape(-1, 3)
        self.static: Array = (
            np.array(static) if static else np.zeros((0, self.n_rows), dtype=np.float64)
        )
        self.depth = max(depth, 1)

    def _row(self, v: Any) -> Array:
        out: Array = np.array(np.broadcast_to(np.asarray(v, dtype=np.float64), (self.n_rows,)))
        return out

    def __call__(self, params: Sequence[float] | Array) -> Array:
        if self.constant is not None:
            return self.constant.copy()
        stack = np.empty((self.depth, self.n_rows))
        theta = np.asarray(params, dtype=np.float64)
        out: Array = kernel.run(self.code, self.static, theta, stack).copy()
        return out
