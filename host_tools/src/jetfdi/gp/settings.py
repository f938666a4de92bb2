"""GP settings: every entry of thesis Table 3.2 is a named setting with the
thesis value as default; the rest are ours, each with the reason."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any


class SettingError(ValueError):
    """A GP setting is out of range; the message names it."""


@dataclass(frozen=True)
class GPSettings:
    # ---- thesis Table 3.2 -------------------------------------------------
    population: int = 30  # N_P
    newborns: int = 60  # N_TB, new individuals per generation
    p_mutation: float = 0.7  # P_mut
    p_crossover: float = 0.3  # P_cross
    generations: int = 50  # N_gen
    elites: int = 3  # N_past, best kept from the current generation
    max_params: int = 5  # N_param, parameters inserted per individual
    nm_min_error: float = 0.02  # Min_err: Nelder-Mead stops below this MSE (K^2)
    nm_iterations: int = 150  # It_max
    init_range: tuple[float, float] = (-1000.0, 1000.0)  # R_p, random initial guesses
    # ---- ours ---------------------------------------------------------------
    nm_starts: int = 3  # initial simplices per fit (thesis 3.1.2: "several")
    init_depth: tuple[int, int] = (2, 4)  # ramped half-and-half initial depths
    max_depth: int = 7  # size limits keep trees readable and sympy fast
    max_nodes: int = 31
    mutation_depth: int = 3  # depth of the subtree a mutation grows
    tournament: int = 3  # selection: tournament on the penalised score
    p_constant: float = 0.2  # leaf is an evolved constant, not a variable
    constants: tuple[float, ...] = (0.5, 1.0, 2.0, 3.0, 5.0, 10.0)
    parsimony: float = 0.01  # score = log(MSE) + parsimony * nodes
    finetune_params: int = 8  # final stage (thesis 3.1.2): more parameters,
    finetune_starts: int = 20  # more initial simplices,
    finetune_iterations: int = 3000  # more iterations, no early stop
    candidates: int = 5  # best distinct structures handed back for held-out selection
    # An input inside an exponent (|x|^N2) is allowed; False gives such a
    # structure no fitness, so only constant powers evolve (fault indices:
    # readable, and no term that explodes just beyond the training rows).
    variable_exponents: bool = True

    def validate(self) -> GPSettings:
        def need(ok: bool, name: str, rule: str) -> None:
            if not ok:
                raise SettingError(f"GP setting {name}={getattr(self, name)!r}: {rule}")

        def number(x: Any) -> bool:
            return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)

        for f in fields(self):  # types first: every rule below assumes them
            v, d = getattr(self, f.name), f.default
            if isinstance(d, tuple):
                need(
                    isinstance(v, tuple) and all(number(x) for x in v),
                    f.name,
                    "must be a list of numbers, e.g. [2, 4]",
                )
                if len(d) == 2:
                    need(len(v) == 2, f.name, "must be a pair [low, high]")
            elif isinstance(d, bool):
                need(isinstance(v, bool), f.name, "must be true or false")
            elif isinstance(d, int):
                need(isinstance(v, int) and not isinstance(v, bool), f.name, "must be an integer")
            else:
                need(number(v), f.name, "must be a finite number")

        for name in (
            "population",
            "newborns",
            "generations",
            "nm_iterations",
            "nm_starts",
            "max_depth",
            "max_nodes",
            "tournament",
            "finetune_starts",
            "finetune_iterations",
            "mutation_depth",
            "candidates",
        ):
            need(
                isinstance(getattr(self, name), int) and getattr(self, name) >= 1,
                name,
                "must be an integer >= 1",
            )
        need(0 <= self.elites <= self.population, "elites", "must be in [0, population]")
        need(
            2 <= self.max_params <= 12,
            "max_params",
            "must be in [2, 12] (2 are the linear scaling)",
        )
        need(
            self.max_params <= self.finetune_params <= 16,
            "finetune_params",
            "must be in [max_params, 16]",
        )
        for name in ("p_mutation", "p_crossover", "p_constant"):
            need(0.0 <= getattr(self, name) <= 1.0, name, "must be a probability in [0, 1]")
        need(
            math.isclose(self.p_mutation + self.p_crossover, 1.0),
            "p_mutation",
            "p_mutation + p_crossover must be 1",
        )
        need(self.nm_min_error >= 0.0, "nm_min_error", "must be >= 0")
        need(self.parsimony >= 0.0, "parsimony", "must be >= 0")
        lo, hi = self.init_range
        need(lo < hi, "init_range", "must be (low, high) with low < high")
        a, b = self.init_depth
        need(1 <= a <= b <= self.max_depth, "init_depth", "must be 1 <= min <= max <= max_depth")
        need(len(self.constants) >= 1, "constants", "must not be empty")
        return self

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GPSettings:
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise SettingError(f"unknown GP setting(s): {', '.join(sorted(unknown))}")
        kw: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}
        return cls(**kw).validate()
