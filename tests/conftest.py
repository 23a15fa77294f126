"""Shared fixtures."""

import pytest
import sympy

from screwsym.mechanisms import get


@pytest.fixture(scope="session")
def rps_gain_configuration():
    """An exact gain configuration of the 3-RPS, found by solving, not typed in.

    On the symmetric family (all leg lengths L, all passive angles t) the loops close when
    the first constraint vanishes; det Jηφ = 0 there is a gain singularity. Returns
    (L, t) as exact SymPy numbers.
    """
    m = get("3rps")
    _, Jeph = m.constraint_jacobians()
    t = sympy.Symbol("t")
    L = sympy.Symbol("L", positive=True)
    sub = {s: L for s in m.actuated} | {s: t for s in m.passive}
    eta0 = sympy.simplify(m.constraints[0].subs(sub))
    d = sympy.simplify(Jeph.subs(sub).det())
    sols = sympy.solve([eta0, d], [L, t], dict=True)
    real = [s for s in sols if s[L].is_real and s[L] > 0 and s[t].is_real]
    assert real, "a symmetric gain configuration exists"
    return real[0][L], real[0][t]
