"""Genetic programming for explicit engine models (thesis 2.4, 3.1.2).

Trees are flat prefix tuples (``tree``), evaluated by a numpy stack
interpreter, simplified with sympy (``simplify``), parameterised and fitted
by Nelder-Mead (``fitting``, on the compiled stack machine of ``program`` and
``kernel``), and evolved by ``GPRegressor`` (``regressor``) under the
settings of thesis Table 3.2 (``settings``).
"""
