"""The GP loop (thesis Fig. 2.9, Table 3.2), estimator-shaped (gplearn style):
the constructor stores settings, ``fit`` validates them and sets attributes
ending in ``_``.

Per generation ``newborns`` children are made, each by subtree mutation
(probability p_mutation) of a tournament-selected parent or by subtree
crossover (p_crossover) of two; a child that breaks the size limits is
replaced by its parent (DEAP's static limit). The ``elites`` best of the
current generation join the children and the best ``population`` of that
pool survive. Scores: log(MSE) + parsimony x nodes (parsimony is its own
term, never mixed into the error); fitness 1/MSE is reported as in the
thesis. Only new structures are fitted: a cache keyed by the simplified
structure holds every fit. After the last generation the winner is
fine-tuned (``best_``), and ``candidates_`` holds it, the next best distinct
structures and the linear model in every input, for the caller to choose
among on held-out data.

Two objectives share the loop: ``fit`` evolves a detection model (MSE after
linear scaling, thesis chapter 3); ``fit_index`` evolves a fault index
(thesis 4.1.3: a class-split loss over labelled sets, ``kernel.THESIS`` or
``kernel.MARGIN``), with no outer scaling and no linear standing candidate
(an index has at most ``max_params`` constants). Scores: log(MSE) or the
index loss, plus parsimony x nodes.

Randomness: one master generator from ``seed``; each fit gets its own
generator seeded from the master in a fixed order, so a run is a function of
(data, settings, seed) alone, and runs in parallel equal runs in series.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from jetfdi import normalisation
from jetfdi.gp import fitting, kernel
from jetfdi.gp.primitives import ADD, Array
from jetfdi.gp.settings import GPSettings, SettingError
from jetfdi.gp.simplify import SimplifyStats, simplify
from jetfdi.gp.tree import (
    OP,
    VAR,
    Tree,
    depth,
    has_variable_exponent,
    random_tree,
    replace_subtree,
    size,
    subtree_end,
    to_infix,
)


@dataclass(frozen=True)
class Individual:
    structure: Tree  # simplified structure (evolved constants, no parameters)
    model: Tree  # parameterised tree
    params: tuple[float, ...]
    loss: float  # MSE (K^2) or the index loss
    score: float


@dataclass(frozen=True)
class Progress:
    generation: int
    generations: int
    best_loss: float
    best_formula: str
    fits: int
    cache_hits: int
    elapsed_s: float


def printer(label: str, detail: Callable[[Progress], str]) -> Callable[[Progress], None]:
    """A progress callback that prints every tenth generation and the last to
    stderr as ``[label] gen g/G <detail>``."""

    def show(p: Progress) -> None:
        if p.generation % 10 == 0 or p.generation == p.generations:
            print(
                f"[{label}] gen {p.generation}/{p.generations} {detail(p)}",
                file=sys.stderr,
                flush=True,
            )

    return show


class GPRegressor:
    def __init__(
        self,
        settings: GPSettings | None = None,
        seed: int = 0,
        progress: Callable[[Progress], None] | None = None,
    ) -> None:
        self.settings = settings if settings is not None else GPSettings()
        self.seed = seed
        self.progress = progress

    # ---- public -----------------------------------------------------------
    def fit(self, X: Array, y: Array, names: Sequence[str]) -> GPRegressor:
        """X: (n_rows, n_vars) raw inputs; y: (n_rows,). Normalises inputs min-max."""
        y = np.asarray(y, dtype=np.float64)
        X = self._check_inputs(X, names, len(y) if y.ndim == 1 else -1)
        if not np.all(np.isfinite(y)):
            raise SettingError("training data contain NaN or Inf")
        self._index: tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], int] | None = None
        self._y = y
        return self._evolve()

    def fit_index(
        self,
        X: Array,
        group: Sequence[int] | npt.NDArray[np.int64],
        role: Sequence[int] | npt.NDArray[np.int64],
        names: Sequence[str],
        kind: int,
        bounds: tuple[Array, Array] | None = None,
    ) -> GPRegressor:
        """A fault index: X (n_rows, n_vars) raw inputs; ``group[r]`` the set of
        row r (0 = healthy); ``role[g]`` of each set: 0 healthy, 1 class A (the
        index must react), 2 class B (it must not); ``kind`` kernel.THESIS or
        kernel.MARGIN. ``bounds`` (min, max) per input: the normalisation,
        when it is to be another than X's own (every index of a phase alike)."""
        g = np.ascontiguousarray(group, dtype=np.int64)
        rl = np.ascontiguousarray(role, dtype=np.int64)
        if kind not in (kernel.THESIS, kernel.MARGIN):
            raise SettingError(f"unknown index objective {kind}")
        if g.ndim != 1 or rl.ndim != 1 or len(rl) < 3 or rl[0] != 0:
            raise SettingError("index sets: group per row, roles per set with set 0 healthy")
        if g.min(initial=0) < 0 or g.max(initial=0) >= len(rl) or np.bincount(g).min() < 2:
            raise SettingError("index sets: every set needs at least 2 rows")
        if not ((rl == 1).any() and (rl == 2).any()):
            raise SettingError("index sets: class A and class B each need a set")
        X = self._check_inputs(X, names, len(g), bounds)
        self._index = (g, rl, int(kind))
        self._y = np.zeros(len(g))
        return self._evolve()

    def _check_inputs(
        self, X: Array, names: Sequence[str], n: int, bounds: tuple[Array, Array] | None = None
    ) -> Array:
        self.settings.validate()
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[0] != n:
            raise SettingError(f"X must be (n, k) with one row per target: got {X.shape}")
        if X.shape[1] != len(names):
            raise SettingError(f"{X.shape[1]} input columns but {len(names)} names")
        if X.shape[0] < 3:
            raise SettingError(f"need at least 3 training rows, got {X.shape[0]}")
        if not np.all(np.isfinite(X)):
            raise SettingError("training data contain NaN or Inf")
        self.names_ = tuple(names)
        if bounds is None:
            self.lo_, self.hi_ = normalisation.bounds_of(X)
        else:
            lo, hi = (np.asarray(v, dtype=np.float64) for v in bounds)
            if lo.shape != (X.shape[1],) or hi.shape != lo.shape or not np.all(lo <= hi):
                raise SettingError("bounds: one (min <= max) pair per input column")
            self.lo_, self.hi_ = lo, hi
        self._X = self.normalise(X).T.copy()  # (n_vars, n_rows) for the interpreter
        return X

    def _evolve(self) -> GPRegressor:
        s = self.settings
        Xn = self._X
        self._cache: dict[Tree, Individual] = {}  # simplified structure -> fit
        self._simplified: dict[Tree, Tree] = {}  # raw structure -> simplified
        self._fits = self._hits = self._evals = 0
        self.simplify_stats_ = SimplifyStats()
        master = np.random.default_rng(self.seed)
        t0 = time.perf_counter()

        lo_d, hi_d = s.init_depth
        pop: list[Individual] = []
        for i in range(s.population):
            d = lo_d + i % (hi_d - lo_d + 1)
            t = random_tree(
                master,
                Xn.shape[0],
                d,
                full=bool(i % 2),
                p_const=s.p_constant,
                constants=s.constants,
            )
            pop.append(self._evaluate(t, master))
        self.history_: list[Progress] = []
        for gen in range(s.generations):
            children: list[Individual] = []
            while len(children) < s.newborns:
                if master.random() < s.p_mutation:
                    parent = self._select(pop, master)
                    kids = [self._mutate(parent.structure, master)]
                else:
                    a, b = self._select(pop, master), self._select(pop, master)
                    kids = list(self._crossover(a.structure, b.structure, master))
                for k in kids[: s.newborns - len(children)]:
                    children.append(self._evaluate(k, master))
            elites = sorted(pop, key=lambda ind: ind.score)[: s.elites]
            pool = self._unique(elites + children)
            pop = sorted(pool, key=lambda ind: ind.score)[: s.population]
            best = pop[0]
            p = Progress(
                gen + 1,
                s.generations,
                best.loss,
                self._formula(best),
                self._fits,
                self._hits,
                time.perf_counter() - t0,
            )
            self.history_.append(p)
            if self.progress:
                self.progress(p)
        best = min(pop, key=lambda ind: ind.score)
        self.evolved_ = best
        self.best_ = self._finetune(best, master)
        # The next best distinct structures, for model selection on held-out
        # data by the caller (20 training points cannot tell a formula that
        # extrapolates from one that does not).
        ranked = sorted(self._unique(pop), key=lambda ind: ind.score)
        # never an individual that was never fitted (an input in an exponent,
        # a non-finite loss: score inf): it would ship with no constants
        others = [i for i in ranked if i.structure != best.structure and math.isfinite(i.score)]
        self.candidates_ = [self.best_, *others[: max(0, s.candidates - 1)]]
        if self._index is None:
            self.candidates_.append(self._linear(master))
        self.fits_, self.cache_hits_ = self._fits, self._hits
        self.evaluations_ = self._evals  # model evaluations on the training rows
        self.elapsed_s_ = time.perf_counter() - t0
        return self

    def normalise(self, X: Array) -> Array:
        return normalisation.normalise(X, self.lo_, self.hi_)

    def formula(self) -> str:
        return self._formula(self.best_)

    # ---- internals ----------------------------------------------------------
    def _formula(self, ind: Individual) -> str:
        return to_infix(ind.model, self.names_)

    def _evaluate(self, structure: Tree, master: np.random.Generator) -> Individual:
        s = self.settings
        fit_seed = int(master.integers(2**63 - 1))  # drawn always: fixed stream
        simple = self._simplified.get(structure)
        if simple is None:
            simple = simplify(
                structure,
                len(self.names_),
                max_nodes=s.max_nodes + 10,
                stats=self.simplify_stats_,
            )
            self._simplified[structure] = simple
        hit = self._cache.get(simple)
        if hit is not None:
            self._hits += 1
            return hit
        if not s.variable_exponents and has_variable_exponent(simple):
            ind = Individual(simple, simple, (), math.inf, math.inf)  # never selected
            self._cache[simple] = ind
            return ind
        self._fits += 1
        r, p = self._fit(
            simple,
            s.max_params,
            np.random.default_rng(fit_seed),
            s.nm_starts,
            s.nm_iterations,
            s.nm_min_error,
        )
        self._evals += r.evaluations
        ind = Individual(simple, p.tree, r.params, r.loss, self._score(r.loss, p.tree))
        self._cache[simple] = ind
        return ind

    def _fit(
        self,
        structure: Tree,
        n_params: int,
        rng: np.random.Generator,
        starts: int,
        iterations: int,
        min_error: float,
        first_guess: tuple[float, ...] | None = None,
    ) -> tuple[fitting.FitResult, fitting.Parameterised]:
        """Parameterise ``structure`` and fit it under the run's objective."""
        s = self.settings
        if self._index is None:
            p = fitting.parameterise(structure, n_params)
            r = fitting.fit(
                p, self._X, self._y, rng, starts, iterations, min_error, s.init_range, first_guess
            )
            return r, p
        group, role, kind = self._index
        p = fitting.parameterise(structure, n_params, outer=False)
        r = fitting.fit_index(
            p, self._X, group, role, kind, rng, starts, iterations, s.init_range, first_guess
        )
        return r, p

    def _score(self, loss: float, model: Tree) -> float:
        if not math.isfinite(loss):
            return math.inf
        if self._index is not None:
            return loss + self.settings.parsimony * size(model)
        return math.log(max(loss, 1e-300)) + self.settings.parsimony * size(model)

    def _select(self, pop: list[Individual], rng: np.random.Generator) -> Individual:
        picks = rng.integers(len(pop), size=self.settings.tournament)
        return min((pop[int(i)] for i in picks), key=lambda ind: ind.score)

    def _within_limits(self, t: Tree) -> bool:
        return size(t) <= self.settings.max_nodes and depth(t) <= self.settings.max_depth

    def _mutate(self, t: Tree, rng: np.random.Generator) -> Tree:
        s = self.settings
        at = int(rng.integers(len(t)))
        new = random_tree(
            rng,
            len(self.names_),
            int(rng.integers(0, s.mutation_depth + 1)),
            full=False,
            p_const=s.p_constant,
            constants=s.constants,
        )
        child = replace_subtree(t, at, new)
        return child if self._within_limits(child) else t

    def _crossover(self, a: Tree, b: Tree, rng: np.random.Generator) -> tuple[Tree, Tree]:
        i, j = int(rng.integers(len(a))), int(rng.integers(len(b)))
        sa, sb = a[i : subtree_end(a, i)], b[j : subtree_end(b, j)]
        c1, c2 = replace_subtree(a, i, sb), replace_subtree(b, j, sa)
        return (c1 if self._within_limits(c1) else a, c2 if self._within_limits(c2) else b)

    @staticmethod
    def _unique(inds: list[Individual]) -> list[Individual]:
        seen: set[Tree] = set()
        out = []
        for ind in inds:
            if ind.structure not in seen:
                seen.add(ind.structure)
                out.append(ind)
        return out

    def _linear(self, master: np.random.Generator) -> Individual:
        """The linear model in every input, fitted like any structure: a standing
        candidate, so an evolved formula is only chosen when it beats it."""
        n = len(self.names_)
        structure: Tree = tuple([(OP, ADD)] * (n - 1) + [(VAR, i) for i in range(n)])
        seed = int(master.integers(2**63 - 1))
        r, p = self._fit(
            structure,
            max(self.settings.finetune_params, n + 1),
            np.random.default_rng(seed),
            1,
            self.settings.finetune_iterations,
            0.0,
        )
        self._evals += r.evaluations
        return Individual(structure, p.tree, r.params, r.loss, self._score(r.loss, p.tree))

    def _finetune(self, best: Individual, master: np.random.Generator) -> Individual:
        """Thesis 3.1.2: refit the winning structure with more parameters and
        more initial simplices; keep it only if the training MSE improves."""
        s = self.settings
        if not math.isfinite(best.loss):
            return best
        seed = int(master.integers(2**63 - 1))
        # Start from the evolved fit where the parameters coincide.
        n_old = len(best.params) - (2 if self._index is None else 0)
        p0 = fitting.parameterise(best.structure, s.finetune_params, outer=self._index is None)
        first = tuple(best.params[:n_old]) + p0.initial[n_old:]
        r, p = self._fit(
            best.structure,
            s.finetune_params,
            np.random.default_rng(seed),
            s.finetune_starts,
            s.finetune_iterations,
            0.0,
            first_guess=first,
        )
        self._evals += r.evaluations
        if r.loss < best.loss:
            return replace(
                best, model=p.tree, params=r.params, loss=r.loss, score=self._score(r.loss, p.tree)
            )
        return best
