"""An explicit model: a prefix tree over named inputs with fitted constants
and the min-max normalisation of its inputs over its training rows
(``jetfdi.normalisation``), as stored in the bundle and compiled to C."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import normalisation
from jetfdi.gp.primitives import OP_INDEX, OPERATORS
from jetfdi.gp.tree import CONST, OP, PARAM, VAR, Tree, evaluate, to_infix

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

    def normalise(self, X: Array, real: type = np.float64) -> Array:
        return normalisation.normalise(X, np.asarray(self.lo), np.asarray(self.hi), real)

    def predict(self, X: Array, real: type = np.float64) -> Array:
        """X: (n_rows, len(inputs)) raw values. ``real`` np.float32: in
        single precision throughout (the reference for C built in float)."""
        X = np.asarray(X, dtype=real)
        if X.ndim != 2 or X.shape[1] != len(self.inputs):
            raise ModelError(f"expected (n, {len(self.inputs)}) inputs, got {X.shape}")
        with np.errstate(all="ignore"):
            return evaluate(self.tree, self.normalise(X, real).T, self.params, real)

    def param_names(self) -> list[str]:
        return [f"p{k}" for k in range(len(self.params))]

    def expression(self) -> str:
        """Readable formula over the normalised inputs, constants as p0, p1, ..."""
        return to_infix(self.tree, self.inputs, self.param_names())

    def used_inputs(self) -> list[str]:
        return [self.inputs[i] for i in sorted({int(v) for k, v in self.tree if k == VAR})]

    def refit(self, X: Array, y: Array, iterations: int = 2000) -> ExplicitModel:
        """Same structure and normalisation, constants re-fitted on (X, y) by
        Nelder-Mead from the current constants (a local re-tune: no random
        starts, which on 20 points can 'win' with constants that are absurd
        elsewhere)."""
        n_inner = len(self.params) - 2
        scaling = ((OP, OP_INDEX["+"]), (PARAM, n_inner), (OP, OP_INDEX["*"]), (PARAM, n_inner + 1))
        if n_inner < 0 or self.tree[:4] != scaling:
            raise ModelError(
                "only a model of the form p_a + p_b * f(x) (as GP makes) can be re-fitted"
            )
        from jetfdi.gp import fitting  # numba: only a re-fit needs the fitting kernel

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
    def from_dict(cls, d: Any, where: str = "model") -> ExplicitModel:
        """Validates every field; errors name ``where`` and the field."""
        if not isinstance(d, dict):
            raise ModelError(f"{where}: a model is an object")
        for key in ("inputs", "normalisation", "prefix", "constants"):
            if key not in d:
                raise ModelError(f"{where}: missing {key!r}")
        inputs_raw, norm, consts, tokens = (
            d["inputs"],
            d["normalisation"],
            d["constants"],
            d["prefix"],
        )
        if (
            not isinstance(inputs_raw, list)
            or not inputs_raw
            or not all(isinstance(x, str) for x in inputs_raw)
        ):
            raise ModelError(f"{where}.inputs: a non-empty list of column names")
        inputs = tuple(inputs_raw)
        if len(set(inputs)) != len(inputs):
            raise ModelError(f"{where}.inputs: duplicate column")
        if not isinstance(norm, dict) or set(norm) != {"min", "max"}:
            raise ModelError(f"{where}.normalisation: an object with min and max lists")
        edges = []
        for key in ("min", "max"):
            v = norm[key]
            if not isinstance(v, list) or len(v) != len(inputs):
                raise ModelError(
                    f"{where}.normalisation.{key}: a list of {len(inputs)} numbers (one per input)"
                )
            if not all(_finite_number(x) for x in v):
                raise ModelError(f"{where}.normalisation.{key}: every entry a finite number")
            edges.append(tuple(float(x) for x in v))
        lo, hi = edges
        if any(a > b for a, b in zip(lo, hi, strict=True)):
            raise ModelError(f"{where}.normalisation: a min above its max")
        if not isinstance(consts, dict):
            raise ModelError(f"{where}.constants: an object p0, p1, ...")
        if set(consts) != {f"p{k}" for k in range(len(consts))}:
            raise ModelError(f"{where}.constants: keys must be p0..p{len(consts) - 1}")
        for k, v in consts.items():
            if not _finite_number(v):
                raise ModelError(f"{where}.constants.{k}: {v!r} is not a finite number")
        params = tuple(float(consts[f"p{k}"]) for k in range(len(consts)))
        if not isinstance(tokens, list) or not tokens:
            raise ModelError(f"{where}.prefix: a non-empty list of tokens")
        index = {n: i for i, n in enumerate(inputs)}
        tree: list[tuple[int, float]] = []
        for pos, t in enumerate(tokens):
            at = f"{where}.prefix[{pos}]"
            if isinstance(t, bool):
                raise ModelError(f"{at}: bad token {t!r}")
            if isinstance(t, int | float):
                if not math.isfinite(float(t)):
                    raise ModelError(f"{at}: non-finite constant {t!r}")
                tree.append((CONST, float(t)))
            elif not isinstance(t, str):
                raise ModelError(f"{at}: bad token {json.dumps(t)} (a number or a name)")
            elif t in OP_INDEX:
                tree.append((OP, OP_INDEX[t]))
            elif t in index:
                tree.append((VAR, index[t]))
            elif isinstance(t, str) and t.startswith("p") and t[1:].isdigit():
                if int(t[1:]) >= len(params):
                    raise ModelError(f"{at}: {t} has no entry in constants")
                tree.append((PARAM, int(t[1:])))
            else:
                raise ModelError(f"{at}: unknown token {t!r} (not an operator, input or constant)")
        need = 1
        for pos, (kind, v) in enumerate(tree):
            if need <= 0:
                raise ModelError(f"{where}.prefix[{pos}]: tokens after the end of the expression")
            need += (OPERATORS[int(v)].arity if kind == OP else 0) - 1
        if need != 0:
            raise ModelError(f"{where}.prefix: incomplete expression ({need} operand(s) missing)")
        m = cls(inputs, lo, hi, tuple(tree), params)
        # The text is for people; the prefix is what runs (and what the
        # generated C's comment re-derives): a text that says otherwise is refused.
        text = d.get("expression")
        if text is not None and text != m.expression():
            raise ModelError(
                f"{where}.expression: {str(text)[:60]!r} is not what its prefix computes "
                f"({m.expression()[:60]!r})"
            )
        return m


def _finite_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
