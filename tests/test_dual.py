"""Laws of the dual algebra on float, mpmath and SymPy coefficients."""

import math

import mpmath
import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from screwsym.dual import (
    Dual,
    adjugate,
    atan2,
    charpoly,
    det,
    eps,
    identity,
    inner,
    norm,
)
from screwsym.errors import DualDivisionError, InputError, KindError, ShapeError

reals = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
nonzero = reals.filter(lambda x: abs(x) > 0.1)


def as_kind(x: float, kind: str):
    if kind == "float":
        return x
    if kind == "mpmath":
        return mpmath.mpf(x)
    return sympy.Rational(x)


def close(a: Dual, b: Dual, tol=1e-9):
    ra = np.asarray(a.re, dtype=float)
    rb = np.asarray(b.re, dtype=float)
    da = np.asarray(a.du, dtype=float)
    db = np.asarray(b.du, dtype=float)
    return np.allclose(ra, rb, atol=tol, rtol=tol) and np.allclose(da, db, atol=tol, rtol=tol)


KINDS = ["float", "mpmath", "sympy"]


@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=25, deadline=None)
@given(a=reals, b=reals, c=reals, d=reals, e=reals, f=reals)
def test_ring_laws(kind, a, b, c, d, e, f):
    x = Dual(as_kind(a, kind), as_kind(b, kind))
    y = Dual(as_kind(c, kind), as_kind(d, kind))
    z = Dual(as_kind(e, kind), as_kind(f, kind))
    assert x.kind == kind
    exact = kind == "sympy"
    chk = (lambda p, q: p == q) if exact else close
    assert chk(x + y, y + x)
    assert chk(x * y, y * x)
    assert chk((x * y) * z, x * (y * z))
    assert chk(x * (y + z), x * y + x * z)
    assert chk(x - x, Dual(as_kind(0.0, kind), as_kind(0.0, kind)))
    # the product rule of the dual part is the ε² = 0 rule
    p = x * y
    assert chk(Dual(p.du), Dual(x.re * y.du + x.du * y.re))


@pytest.mark.parametrize("kind", KINDS)
def test_epsilon_squared_is_zero(kind):
    e = Dual(as_kind(0.0, kind), as_kind(1.0, kind))
    sq = e * e
    assert sq == Dual(as_kind(0.0, kind), as_kind(0.0, kind))
    assert (eps * eps).re == 0 and (eps * eps).du == 0


@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=20, deadline=None)
@given(a=nonzero, b=reals, c=nonzero, d=reals)
def test_division_inverts_multiplication(kind, a, b, c, d):
    x = Dual(as_kind(a, kind), as_kind(b, kind))
    y = Dual(as_kind(c, kind), as_kind(d, kind))
    q = (x * y) / y
    if kind == "sympy":
        assert q.simplify() == x
    else:
        assert close(q, x)


@settings(max_examples=40, deadline=None)
@given(a=st.floats(0.1, 3), b=reals)
def test_function_extension_against_mpmath_derivative(a, b):
    """f(a + εb) = f(a) + ε b f'(a), with f' from mpmath's numerical differentiation."""
    x = Dual(a, b)
    for fn, name in [(Dual.sin, "sin"), (Dual.cos, "cos"), (Dual.exp, "exp"), (Dual.log, "log"), (Dual.sqrt, "sqrt")]:
        got = fn(x)
        f = getattr(mpmath, name)
        with mpmath.workdps(30):
            want_re = f(a)
            want_du = b * mpmath.diff(f, a)
        assert math.isclose(got.re, float(want_re), rel_tol=1e-12, abs_tol=1e-12)
        assert math.isclose(got.du, float(want_du), rel_tol=1e-9, abs_tol=1e-9)


def test_apply_derives_symbolically_and_matches_numeric():
    a, b = sympy.symbols("a b", positive=True)
    x = Dual(a, b)
    y = x.apply(lambda t: sympy.atan(t))
    assert sympy.simplify(y.du - b / (1 + a**2)) == 0
    z = Dual(0.7, 2.0).apply(np.arctan, lambda t: 1 / (1 + t * t))
    assert math.isclose(z.du, 2.0 / (1 + 0.49))


def test_pow_and_powers_agree():
    x = Dual(1.3, -0.4)
    assert close(x**3, x * x * x)
    assert close(x**-2, (x * x).inverse())
    assert close(x**0.5, x.sqrt())


def test_dual_atan2_derivative():
    y, x = Dual(0.6, 0.2), Dual(0.8, -0.3)
    a = atan2(y, x)
    assert math.isclose(a.re, math.atan2(0.6, 0.8))
    assert math.isclose(a.du, (0.8 * 0.2 - 0.6 * -0.3) / 1.0)


def test_lexicographic_order():
    assert Dual(1, 5) < Dual(2, -5)
    assert Dual(1, -1) < Dual(1, 0)
    assert Dual(1, 0) >= Dual(1, 0)
    with pytest.raises(KindError):
        _ = Dual(sympy.Symbol("x"), 0) < Dual(1, 0)


def test_division_by_pure_dual_is_an_error():
    with pytest.raises(DualDivisionError, match="zero real part"):
        Dual(1.0, 2.0) / Dual(0.0, 1.0)
    with pytest.raises(DualDivisionError):
        Dual(sympy.Integer(1), 0) / Dual(sympy.Integer(0), sympy.Integer(3))


def test_sqrt_domain_errors():
    with pytest.raises(InputError, match="non-negative"):
        Dual(-1.0, 0.0).sqrt()
    with pytest.raises(InputError, match="real part zero"):
        Dual(0.0, 1.0).sqrt()
    assert Dual(0.0, 0.0).sqrt().re == 0


def test_shapes_and_kinds_checked():
    with pytest.raises(ShapeError):
        Dual([1.0, 2.0], [1.0])
    with pytest.raises(KindError):
        Dual("text")
    with pytest.raises(KindError):
        Dual(1 + 2j)
    with pytest.raises(ShapeError):
        Dual(np.ones((2, 3))) @ Dual(np.ones((2, 3)))


def test_inner_product_and_norm():
    x = Dual([1.0, 2.0, 2.0], [0.5, 0.0, -1.0])
    y = Dual([0.0, 1.0, 0.0], [3.0, 0.0, 0.0])
    ip = inner(x, y)
    assert ip.re == 2.0 and ip.du == 1.0 * 3.0 + 0.0
    n = norm(x)
    assert math.isclose(n.re, 3.0) and math.isclose(n.du, (0.5 - 2.0) / 3.0)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6])
def test_det_adjugate_charpoly_match_numpy(n):
    rng = np.random.default_rng(n)
    A = Dual(rng.normal(size=(n, n)), rng.normal(size=(n, n)))
    d = det(A)
    assert math.isclose(d.re, np.linalg.det(A.re), rel_tol=1e-9, abs_tol=1e-12)
    # dual part of det: d/dt det(A + tB) at 0 = tr(adj(A) B)
    h = 1e-6
    fd = (np.linalg.det(A.re + h * A.du) - np.linalg.det(A.re - h * A.du)) / (2 * h)
    assert math.isclose(d.du, fd, rel_tol=1e-6, abs_tol=1e-8)
    adj = adjugate(A)
    prod = A @ adj
    eye = identity(n)
    assert close(prod, eye * d, tol=1e-8)
    p = charpoly(A)
    assert np.allclose([float(c.re) for c in p.coeffs], np.poly(A.re), atol=1e-9)


def test_charpoly_exact_and_batched():
    a, b = sympy.symbols("a b")
    A = Dual([[a, 1], [0, b]], [[1, 0], [0, 1]])
    re, du = charpoly(A).as_sympy(sympy.Symbol("x"))
    x = sympy.Symbol("x")
    assert sympy.expand(re - (x - a) * (x - b)) == 0
    # d/dt det(xI − A − tI) = −(x − a) − (x − b)
    assert sympy.expand(du + (x - a) + (x - b)) == 0
    rng = np.random.default_rng(0)
    B = Dual(rng.normal(size=(7, 3, 3)), rng.normal(size=(7, 3, 3)))
    dB = det(B)
    assert dB.shape == (7,)
    assert np.allclose(dB.re, np.linalg.det(B.re))


def test_mixed_kinds_promote():
    x = Dual(1.5, 0.5) * Dual(mpmath.mpf(2), 0)
    assert x.kind == "mpmath"
    y = Dual(1.5, 0.5) * Dual(sympy.Symbol("s"), 0)
    assert y.kind == "sympy"
