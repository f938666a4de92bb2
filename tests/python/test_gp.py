"""GP engine: operators and their protected semantics, trees, simplification,
Nelder-Mead, parameter fitting, formula recovery and determinism."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest
import sympy
from jetfdi.gp import fitting, kernel, primitives
from jetfdi.gp.primitives import OP_INDEX, OPERATORS, check_operators
from jetfdi.gp.program import Program
from jetfdi.gp.regressor import GPRegressor
from jetfdi.gp.settings import GPSettings, SettingError
from jetfdi.gp.simplify import SimplifyStats, from_sympy, simplify, symbols
from jetfdi.gp.tree import (
    CONST,
    OP,
    PARAM,
    VAR,
    depth,
    evaluate,
    random_tree,
    replace_subtree,
    subtree_end,
    to_infix,
    to_sympy,
)

OPS = OP_INDEX


def v(i: int) -> tuple[int, float]:
    return (VAR, i)


def c(x: float) -> tuple[int, float]:
    return (CONST, x)


def op(s: str) -> tuple[int, float]:
    return (OP, OPS[s])


# ---- operators ---------------------------------------------------------------
def test_operator_check_catches_a_disagreement(monkeypatch: pytest.MonkeyPatch) -> None:
    # importing jetfdi.gp.primitives already ran the check on the real operators;
    # this makes sure the check would fail: a "/" whose numpy side falls back to 0
    # on division by zero (the protected division GP packages often use) disagrees
    # with sympy's zoo there
    div = OPERATORS[OPS["/"]]
    fallback = dataclasses.replace(
        div, numpy=lambda a, b: np.where(b == 0, 0.0, a / np.where(b == 0, 1.0, b))
    )
    ops = (*OPERATORS[: OPS["/"]], fallback, *OPERATORS[OPS["/"] + 1 :])
    monkeypatch.setattr(primitives, "OPERATORS", ops)
    with pytest.raises(AssertionError, match=r" / 0\.0: numpy 0\.0"):
        check_operators()


@pytest.mark.parametrize(
    ("sym", "a", "b", "expected"),
    [
        ("/", 1.0, 0.0, math.inf),  # IEEE, never a silent fallback value
        ("^", -2.0, 3.0, 8.0),  # |a|^b: real for a negative base
        ("^", -2.0, 0.5, math.sqrt(2.0)),
        ("^", 0.0, -1.0, math.inf),
        ("^", 3.0, 2.0, 9.0),
    ],
)
def test_protected_values(sym: str, a: float, b: float, expected: float) -> None:
    with np.errstate(all="ignore"):
        got = float(OPERATORS[OPS[sym]].numpy(np.float64(a), np.float64(b)))
    assert got == pytest.approx(expected) if math.isfinite(expected) else got == expected


def test_nan_division_makes_an_individual_invalid() -> None:
    # x0 / (x1 - x1) is 0/0 or x/0 everywhere: the fit must report inf MSE, not a number
    t = (op("/"), v(0), op("-"), v(1), v(1))
    p = fitting.parameterise(t, 2)  # only the linear scaling: the structure stays as it is
    X = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    r = fitting.fit(p, X, np.array([1.0, 2.0, 3.0]), np.random.default_rng(0), 2, 50, 0.0, (-1, 1))
    assert math.isinf(r.loss) and r.fitness == 0.0


# ---- trees -------------------------------------------------------------------
def test_subtrees_and_evaluation() -> None:
    t = (op("+"), v(0), op("*"), c(2.0), op("^"), v(1), c(3.0))  # x0 + 2 |x1|^3
    assert subtree_end(t, 0) == len(t)
    assert subtree_end(t, 2) == len(t)
    assert subtree_end(t, 4) == len(t)
    assert subtree_end(t, 1) == 2
    assert depth(t) == 3
    X = np.array([[1.0, 2.0], [-2.0, 3.0]])
    assert list(evaluate(t, X)) == [17.0, 56.0]
    assert to_infix(t, ["x", "y"]) == "x + 2 * |y|^3"
    x, y = sympy.symbols("x y", real=True)
    assert sympy.simplify(to_sympy(t, (x, y)) - (x + 2 * sympy.Abs(y) ** 3)) == 0
    swapped = replace_subtree(t, 2, (v(1),))
    assert swapped == (op("+"), v(0), v(1))


def test_random_trees_are_complete_and_bounded() -> None:
    rng = np.random.default_rng(3)
    for i in range(300):
        t = random_tree(rng, 4, 4, bool(i % 2), 0.2, (1.0, 2.0))
        assert subtree_end(t, 0) == len(t)
        assert depth(t) <= 4


def test_partial_evaluation_equals_interpreter() -> None:
    rng = np.random.default_rng(5)
    X = rng.uniform(0, 1, (3, 25))
    for _ in range(200):
        t = random_tree(rng, 3, 4, False, 0.3, (1.0, 2.0, 0.5))
        p = fitting.parameterise(t, 5)
        theta = rng.uniform(0.5, 2.0, p.n_inner)
        with np.errstate(all="ignore"):
            a = evaluate(fitting.inner_tree(p), X, theta)
            b = Program(fitting.inner_tree(p), X)(theta)
        assert np.array_equal(np.isfinite(a), np.isfinite(b))
        m = np.isfinite(a)
        assert np.array_equal(a[m], b[m])


# ---- simplification ----------------------------------------------------------------
def test_simplification_is_exact_and_shorter() -> None:
    rng = np.random.default_rng(0)
    X = rng.uniform(-1.5, 2.0, (4, 40))
    stats = SimplifyStats()
    for i in range(400):
        t = random_tree(rng, 4, int(rng.integers(2, 6)), bool(i % 2), 0.25, (1.0, 2.0, 3.0, 0.5))
        s = simplify(t, 4, stats=stats)
        assert len(s) <= len(t)
        with np.errstate(all="ignore"):
            a, b = evaluate(t, X), evaluate(s, X)
        assert np.array_equal(np.isfinite(a), np.isfinite(b))
        m = np.isfinite(a)
        np.testing.assert_allclose(b[m], a[m], rtol=1e-8, atol=1e-8)
    assert stats.shortened > 50


def test_simplify_collects_terms() -> None:
    t = (op("+"), v(0), op("+"), v(0), op("-"), v(1), v(1))  # x0 + (x0 + (x1 - x1))
    s = simplify(t, 2)
    assert to_infix(s, ["a", "b"]) == "2 * a"


def test_odd_powers_keep_their_sign() -> None:
    x = symbols(1)
    t = from_sympy(x[0] ** 3, x)  # sympy's x**3 is x * |x|^2, not |x|^3
    X = np.array([[-2.0, 2.0]])
    assert list(evaluate(t, X)) == [-8.0, 8.0]


def test_simplify_skips_large_trees() -> None:
    t = (op("+"),) * 30 + (v(0),) * 31
    stats = SimplifyStats()
    assert simplify(t, 1, max_nodes=20, stats=stats) is t
    assert stats.skipped_large == 1


# ---- Nelder-Mead and fitting ---------------------------------------------------------
def _valley() -> tuple[Program, np.ndarray]:
    """y = 3 + 2 |x - 0.3|^1.7, fitted as |x - p0|^p1: a curved valley whose
    floor (scaled MSE 0) is at p = (0.3, 1.7)."""
    x = np.linspace(0.0, 1.0, 25)
    y = 3.0 + 2.0 * np.abs(x - 0.3) ** 1.7
    t = (op("^"), op("-"), v(0), (PARAM, 0), (PARAM, 1))
    return Program(t, x[None, :]), y


def _nm(prog: Program, y: np.ndarray, x0: list[float], iters: int, f_stop: float = 0.0) -> Any:
    ym, dy, syy = kernel.target(y)
    none = np.zeros(0, dtype=np.int64)
    stack = np.empty((prog.depth, len(y)))
    ctx = (prog.code, prog.static, stack, ym, dy, syy, none, none, kernel.MSE)
    return kernel.nelder_mead(ctx, np.array(x0), iters, f_stop)


def test_nelder_mead_finds_a_known_minimum() -> None:
    prog, y = _valley()
    for start in ([0.5, 1.2], [0.1, 1.0], [0.2, 2.5]):
        x, fx, it, evals = _nm(prog, y, start, 5000)
        np.testing.assert_allclose(x, [0.3, 1.7], atol=1e-5)
        assert fx < 1e-12 and it < 5000 and evals > it


def test_nelder_mead_stops_at_min_error_and_budget() -> None:
    prog, y = _valley()
    _, fx, it, _ = _nm(prog, y, [0.5, 1.2], 10_000, f_stop=0.02)
    assert fx <= 0.02 and it < 50
    _, _, it2, _ = _nm(prog, y, [0.5, 1.2], 5)
    assert it2 == 5


def test_kernel_operators_are_the_primitives() -> None:
    """The compiled arithmetic equals primitives.OPERATORS bit for bit, NaN and
    inf included, on a grid with zeros and negatives."""
    g = np.array([-3.0, -1.5, -1.0, -0.5, -0.0, 0.0, 0.5, 1.0, 2.0, 3.0, np.inf, -np.inf, np.nan])
    a, b = (m.ravel() for m in np.meshgrid(g, g))
    for k, operator in enumerate(OPERATORS):
        with np.errstate(all="ignore"):
            want = operator.numpy(a, b)
        got = kernel.apply_rows(k, a, b)
        assert np.array_equal(got, want, equal_nan=True), operator.symbol


def test_fit_recovers_known_constants() -> None:
    # y = 4 + 7 * x0 / (x1 + 2.5): the structure x0 / (x1 + c) with c evolved as 1
    rng = np.random.default_rng(1)
    X = rng.uniform(0, 1, (2, 30))
    y = 4.0 + 7.0 * X[0] / (X[1] + 2.5)
    t = (op("/"), v(0), op("+"), v(1), c(1.0))
    p = fitting.parameterise(t, 3)
    r = fitting.fit(p, X, y, np.random.default_rng(0), 3, 2000, 0.0, (-10, 10))
    assert r.loss < 1e-16
    assert r.params[0] == pytest.approx(2.5, rel=1e-6)
    assert r.params[1:] == pytest.approx((4.0, 7.0), rel=1e-6)


# ---- the regressor ----------------------------------------------------------------
def _truth(X: np.ndarray) -> np.ndarray:
    return 800.0 + 50.0 * X[:, 0] * X[:, 1] + 10.0 * X[:, 2]


def _known_problem() -> tuple[np.ndarray, np.ndarray]:
    # rows at exactly 0 and 1 make the min-max normalisation the identity, so
    # the formula to find is the one that made the samples
    rng = np.random.default_rng(2)
    X = np.vstack([np.zeros(3), np.ones(3), rng.uniform(0.0, 1.0, (18, 3))])
    return X, _truth(X)


def test_regressor_recovers_a_formula_from_its_samples() -> None:
    X, y = _known_problem()
    g = GPRegressor(GPSettings(generations=30), seed=1).fit(X, y, ["a", "b", "c"])
    assert g.best_.loss < 1e-6, g.formula()
    Xt = np.random.default_rng(9).uniform(0.0, 1.0, (200, 3))
    yt = _truth(Xt)
    pred = evaluate(g.best_.model, g.normalise(Xt).T, g.best_.params)
    assert np.max(np.abs(pred - yt)) < 1e-3, g.formula()


def test_regressor_is_deterministic() -> None:
    X, y = _known_problem()
    s = GPSettings(generations=3, population=10, newborns=20)
    a = GPRegressor(s, seed=7).fit(X, y, ["a", "b", "c"])
    b = GPRegressor(s, seed=7).fit(X, y, ["a", "b", "c"])
    assert a.best_.model == b.best_.model and a.best_.params == b.best_.params
    c2 = GPRegressor(s, seed=8).fit(X, y, ["a", "b", "c"])
    # run history without its wall times: another seed, another search
    assert [(p.best_loss, p.fits) for p in c2.history_] != [
        (p.best_loss, p.fits) for p in a.history_
    ]
    assert [(p.best_loss, p.fits) for p in b.history_] == [
        (p.best_loss, p.fits) for p in a.history_
    ]


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"population": 0}, "population"),
        ({"p_mutation": 0.5}, "p_mutation"),
        ({"max_params": 1}, "max_params"),
        ({"init_range": (5.0, -5.0)}, "init_range"),
        ({"elites": 99}, "elites"),
    ],
)
def test_bad_settings_name_the_setting(kw: dict[str, object], name: str) -> None:
    with pytest.raises(SettingError, match=name):
        GPSettings(**kw).validate()  # type: ignore[arg-type]


def test_thesis_defaults() -> None:
    s = GPSettings()
    assert (
        s.population,
        s.newborns,
        s.p_mutation,
        s.p_crossover,
        s.generations,
        s.elites,
    ) == (30, 60, 0.7, 0.3, 50, 3)
    assert (s.max_params, s.nm_iterations, s.nm_min_error, s.init_range) == (
        5,
        150,
        0.02,
        (-1000.0, 1000.0),
    )


def test_pathological_expansion_does_not_stall() -> None:
    """((x0+...+x6)^20 + 1) / (x0 + x1): cancel() would expand it into 230,000
    terms (this stalled a benchmark run); simplification must stay fast."""
    import time

    s7 = (op("+"), v(0), op("+"), v(1), op("+"), v(2), op("+"), v(3), op("+"), v(4),
          op("+"), v(5), v(6))  # fmt: skip
    for power in (20.0, 10.0, 3.0):
        t = (op("/"), op("+"), op("^"), *s7, c(power), c(1.0), op("+"), v(0), v(1))
        t0 = time.perf_counter()
        s = simplify(t, 7, max_nodes=60)
        assert time.perf_counter() - t0 < 2.0, power
        X = np.random.default_rng(0).uniform(0.1, 1.0, (7, 10))
        np.testing.assert_allclose(evaluate(s, X), evaluate(t, X), rtol=1e-9)


def test_nested_powers_of_sums_are_not_expanded() -> None:
    """((x0 + ... + x6)^4)^4 multiplied out has C(22, 6) = 74,613 terms, and one
    level deeper 1.3e8: cancel() is not tried on it (a training run once grew
    past 4 GiB). The bound comes from the expression's shape."""
    import sympy
    from jetfdi.gp.simplify import MAX_EXPANSION_TERMS, expansion_terms

    x = symbols(7)
    s = sum(x)
    assert expansion_terms(s) == 7
    assert expansion_terms(s**4) == 210  # C(10, 4)
    assert expansion_terms((s**4 + x[0]) ** 4) > MAX_EXPANSION_TERMS
    assert expansion_terms(sympy.Abs(s) ** sympy.Rational(1, 2)) == 7
    s7 = (op("+"), v(0), op("+"), v(1), op("+"), v(2), op("+"), v(3), op("+"), v(4),
          op("+"), v(5), v(6))  # fmt: skip
    t = (op("^"), op("+"), op("^"), *s7, c(4.0), v(0), c(4.0))
    stats = SimplifyStats()
    out = simplify(t, 7, max_nodes=60, stats=stats)
    assert stats.skipped_cancel == 1
    X = np.random.default_rng(0).uniform(0.1, 1.0, (7, 10))
    np.testing.assert_allclose(evaluate(out, X), evaluate(t, X), rtol=1e-9)


def test_huge_constant_powers_do_not_stall() -> None:
    """x0 * 7^(10^9) and x0 + 3^(10^1.5): sympy's exact integer powers would
    never finish (this stalled a benchmark run); numbers fold as doubles."""
    import time

    for t, finite in (
        ((op("*"), v(0), op("^"), c(7.0), op("^"), c(10.0), c(9.0)), False),
        ((op("+"), v(0), op("^"), c(3.0), op("^"), c(10.0), c(1.5)), True),
        ((op("+"), v(0), op("^"), c(5.0), op("/"), c(1.0), c(3.0)), True),
    ):
        t0 = time.perf_counter()
        s = simplify(t, 1)
        assert time.perf_counter() - t0 < 2.0
        X = np.array([[0.5, 2.0]])
        with np.errstate(all="ignore"):
            a, b = evaluate(t, X), evaluate(s, X)
        assert np.all(np.isfinite(a)) == finite
        assert np.array_equal(a, b)  # folding is exactly the evaluator's arithmetic
        if finite:
            assert len(s) < len(t)


@pytest.mark.parametrize(
    "bad",
    [
        (op("/"), c(2.0), op("-"), c(3.0), c(3.0)),  # 2 / (3 - 3)
        (op("^"), c(0.0), c(-1.0)),  # |0|^-1
        (op("^"), c(10.0), c(1000.0)),
    ],
)  # overflow
def test_constant_subtrees_follow_ieee_not_python(bad: tuple[tuple[int, float], ...]) -> None:
    """Python floats raise on 1/0 and overflow; the protected semantics say inf,
    and a GP run must not crash on such a structure."""
    X = np.array([[0.1, 0.2, 0.3]])
    t = (op("+"), v(0), *bad)
    with np.errstate(all="ignore"):
        assert not np.all(np.isfinite(evaluate(t, X)))
    p = fitting.parameterise(t, 2)
    r = fitting.fit(p, X, np.array([1.0, 2.0, 3.0]), np.random.default_rng(0), 1, 10, 0.0, (-1, 1))
    assert math.isinf(r.loss)


def test_no_candidate_is_an_individual_never_fitted(monkeypatch: pytest.MonkeyPatch) -> None:
    """Individuals refused unfitted (an input in an exponent) rank last and
    never become a candidate: they would ship with no constants."""
    from jetfdi.gp import regressor as reg

    refused = {"n": 0}

    def every_other(tree: Any) -> bool:
        refused["n"] += 1
        return hash(tree) % 2 == 0  # half the structures count as exponent-bearing

    monkeypatch.setattr(reg, "has_variable_exponent", every_other)
    X, y = _known_problem()
    s = GPSettings(
        generations=2, population=30, newborns=10, candidates=40, variable_exponents=False
    )
    g = GPRegressor(s, seed=3).fit(X, y, ["a", "b", "c"])
    assert refused["n"] > 0
    assert all(math.isfinite(c.loss) and c.params for c in g.candidates_[:-1])
