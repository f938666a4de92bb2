"""An explicit model: a prefix tree over named inputs with fitted constants
and the min-max normalisation of its inputs (thesis eq. 3.1.2), as stored in
the bundle and compiled to C.

Normalisation: x_n = (x - min) / (max - min) over the training rows. The
thesis writes (max - x)/(max - min); that maps into [0, 1] as well but
reverses every input's direction for no gain, so we use the usual form.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import sympy

from jetfdi.gp import fitting
from jetfdi.gp.primitives import OP_INDEX, OPERATORS
from jetfdi.gp.simplify import param_symbols
from jetfdi.gp.tree import CONST, OP, PARAM, VAR, Tree, evaluate, to_infix, to_sympy

Array = npt.NDArray[np.float64]


class ModelError(ValueError):
    pass


@dataclass(frozen=True)
class ExplicitModel:
    inputs: tuple[str, ...]
    lo: tuple[float, ...]
    hi: tuple[float, ...]
    tree: Tree
    params: tuple[float, ...]

    def normalise(self, X: Array) -> Array:
        lo = np.asarray(self.lo)
        hi = np.asarray(self.hi)
        span = np.where(hi > lo, hi - lo, 1.0)
        out: Array = (np.asarray(X, dtype=np.float64) - lo) / span
        return out

    def predict(self, X: Array) -> Array:
        """X: (n_rows, len(inputs)) raw values."""
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != len(self.inputs):
            raise ModelError(f"expected (n, {len(self.inputs)}) inputs, got {X.shape}")
        with np.errstate(all="ignore"):
            return evaluate(self.tree, self.normalise(X).T, self.params)

    def param_names(self) -> list[str]:
        return [f"p{k}" for k in range(len(self.params))]

    def expression(self) -> str:
        """Readable formula over the normalised inputs, constants as p0, p1, ..."""
        return to_infix(self.tree, self.inputs, self.param_names())

    def sympy_expression(self) -> sympy.Expr:
        syms = tuple(sympy.Symbol(n, real=True) for n in self.inputs)
        return to_sympy(self.tree, syms, param_symbols(len(self.params)))

    def used_inputs(self) -> list[str]:
        return [self.inputs[i] for i in sorted({int(v) for k, v in self.tree if k == VAR})]

    def refit(self, X: Array, y: Array, iterations: int = 2000) -> ExplicitModel:
        """Same structure and normalisation, constants re-fitted on (X, y) by
        Nelder-Mead from the current constants (a local re-tune: no random
        starts, which on 20 points can 'win' with constants that are absurd
        elsewhere)."""
        n_inner = len(self.params) - 2
        p = fitting.Parameterised(self.tree, n_inner, tuple(self.params[:n_inner]))
        Xn = self.normalise(X).T.copy()
        r = fitting.fit(
            p,
            Xn,
            np.asarray(y, dtype=np.float64),
            np.random.default_rng(0),
            1,
            iterations,
            0.0,
            (-1000.0, 1000.0),
        )
        return ExplicitModel(self.inputs, self.lo, self.hi, self.tree, r.params)

    # ---- serialisation ----------------------------------------------------
    def prefix_tokens(self) -> list[Any]:
        out: list[Any] = []
        for kind, v in self.tree:
            if kind == OP:
                out.append(OPERATORS[int(v)].symbol)
            elif kind == VAR:
                out.append(self.inputs[int(v)])
            elif kind == PARAM:
                out.append(f"p{int(v)}")
            else:
                out.append(float(v))
        return out

    def to_dict(self) -> dict[str, Any]:
        return {
            "inputs": list(self.inputs),
            "normalisation": {"min": list(self.lo), "max": list(self.hi)},
            "prefix": self.prefix_tokens(),
            "constants": {f"p{k}": v for k, v in enumerate(self.params)},
            "expression": self.expression(),
            "uses": self.used_inputs(),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any], where: str = "model") -> ExplicitModel:
        try:
            inputs = tuple(str(x) for x in d["inputs"])
            lo = tuple(float(x) for x in d["normalisation"]["min"])
            hi = tuple(float(x) for x in d["normalisation"]["max"])
            consts = d["constants"]
            params = tuple(float(consts[f"p{k}"]) for k in range(len(consts)))
            tokens: Sequence[Any] = d["prefix"]
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelError(f"{where}: malformed model ({exc!r})") from None
        if not (len(lo) == len(hi) == len(inputs)):
            raise ModelError(
                f"{where}: normalisation has {len(lo)}/{len(hi)} entries for {len(inputs)} inputs"
            )
        index = {n: i for i, n in enumerate(inputs)}
        tree: list[tuple[int, float]] = []
        for t in tokens:
            if isinstance(t, bool):
                raise ModelError(f"{where}: bad token {t!r}")
            if isinstance(t, int | float):
                if not math.isfinite(float(t)):
                    raise ModelError(f"{where}: non-finite constant {t!r}")
                tree.append((CONST, float(t)))
            elif t in OP_INDEX:
                tree.append((OP, OP_INDEX[t]))
            elif t in index:
                tree.append((VAR, index[t]))
            elif (
                isinstance(t, str)
                and t.startswith("p")
                and t[1:].isdigit()
                and int(t[1:]) < len(params)
            ):
                tree.append((PARAM, int(t[1:])))
            else:
                raise ModelError(f"{where}: unknown token {t!r} in prefix")
        need = 1
        for kind, v in tree:
            if need <= 0:
                break
            need += (OPERATORS[int(v)].arity if kind == OP else 0) - 1
        if need != 0 or not tree:
            raise ModelError(f"{where}: prefix is not one complete expression")
        return cls(inputs, lo, hi, tuple(tree), params)
