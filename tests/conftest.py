"""Shared fixtures."""

import os

import pytest
import sympy
from hypothesis import settings

from screwsym.mechanisms import get

# property tests explore the same examples on every run (CI must not turn red by chance);
# HYPOTHESIS_PROFILE=explore searches afresh
settings.register_profile("default", derandomize=True, deadline=None)
settings.register_profile("explore", deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture(scope="module", params=["numpy", "numba"])
def kernel_backend(request):
    """Run a module's tests once per kernel backend (what ``backend=None`` means meanwhile)."""
    import screwsym_kernels

    if request.param == "numba":
        pytest.importorskip("numba")
    with screwsym_kernels.use_backend(request.param):
        yield request.param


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


@pytest.fixture(scope="session")
def hybrid_gain_configuration():
    """An exact gain configuration of hybrid6, found by solving, not typed in.

    On the symmetric family θi = 0, ψi = ψ, φi = φ the first constraint and det Jηφ are
    polynomials in x = cos ψ and y = cos(ψ + φ) once the factor sin(ψ + φ) of the
    determinant is used (then y² = 1). Returns (ψ, φ) exact.
    """
    m = get("hybrid6")
    _, Jeph = m.constraint_jacobians()
    ps, ph = sympy.symbols("psi phi", real=True)
    x, y = sympy.symbols("x y", real=True)
    sub = {**{s: 0 for s in m.actuated[:3]}, **{s: ps for s in m.actuated[3:]}, **{s: ph for s in m.passive}}
    to_xy = {sympy.cos(ps): x, sympy.cos(ph + ps): y}
    eta0 = sympy.expand(sympy.simplify(m.constraints[0].subs(sub))).subs(to_xy)
    det = sympy.factor(sympy.simplify(Jeph.subs(sub).det()))
    assert det.has(sympy.sin(ph + ps)), det  # the determinant vanishes with sin(ψ + φ)
    sols = sympy.solve([eta0, y**2 - 1], [x, y], dict=True)
    real = [s for s in sols if s[x].is_real and abs(s[x]) <= 1]
    assert real
    psi = sympy.acos(real[0][x])
    phi = sympy.acos(real[0][y]) - psi
    return sympy.nsimplify(psi), sympy.nsimplify(phi)
