"""Screws, lines and SE(3) as dual orthogonal matrices."""

import math

import mpmath
import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from screwsym import screws, se3
from screwsym.dual import Dual, inner
from screwsym.errors import InputError, ShapeError

angles = st.floats(0.05, math.pi - 0.05)
small = st.floats(-2, 2, allow_nan=False)


random_rotation = se3.random_rotation


@settings(max_examples=60, deadline=None)
@given(phi=angles, d=small, h1=small, h2=small)
def test_inner_product_of_unit_screws(phi, d, h1, h2):
    """<$1, $2> = cos φ + ε((h1 + h2) cos φ − d sin φ) for the MATH.md check geometry."""
    S1 = screws.screw([1, 0, 0], [0, 0, 0], h1)
    S2 = screws.screw([math.cos(phi), math.sin(phi), 0], [0, 0, d], h2)
    ip = inner(S1, S2)
    assert math.isclose(ip.re, math.cos(phi), abs_tol=1e-12)
    assert math.isclose(ip.du, (h1 + h2) * math.cos(phi) - d * math.sin(phi), abs_tol=1e-12)
    ang = screws.dual_angle(S1, S2)
    assert math.isclose(ang.re, phi, abs_tol=1e-12)
    assert math.isclose(ang.du, d, abs_tol=1e-12)


@settings(max_examples=30, deadline=None)
@given(phi=angles, d=small, h1=small, h2=small, seed=st.integers(0, 10**6))
def test_inner_product_formula_in_a_moved_frame(phi, d, h1, h2, seed):
    """The same formula after a random rigid motion: the inner product is frame invariant."""
    rng = np.random.default_rng(seed)
    A = se3.motion(random_rotation(rng), rng.normal(size=3))
    S1 = se3.act(A, screws.screw([1, 0, 0], [0, 0, 0], h1))
    S2 = se3.act(A, screws.screw([math.cos(phi), math.sin(phi), 0], [0, 0, d], h2))
    ip = inner(S1, S2)
    assert math.isclose(ip.re, math.cos(phi), abs_tol=1e-10)
    assert math.isclose(ip.du, (h1 + h2) * math.cos(phi) - d * math.sin(phi), abs_tol=1e-9)
    assert math.isclose(screws.pitch(S1), h1, abs_tol=1e-10)
    ang = screws.dual_angle(S1, S2)
    assert math.isclose(ang.du, d, abs_tol=1e-9)


def test_dual_orthogonality_float_mpmath_sympy():
    rng = np.random.default_rng(3)
    A = se3.motion(random_rotation(rng), rng.normal(size=3))
    P = A @ A.T
    assert np.allclose(P.re, np.eye(3)) and np.allclose(P.du, 0, atol=1e-14)
    with mpmath.workdps(40):
        R = se3.rotation([mpmath.mpf(1), mpmath.mpf(2), mpmath.mpf(3)], mpmath.mpf("0.7"))
        Am = se3.motion(R, [mpmath.mpf(1), mpmath.mpf(-1), mpmath.mpf(2)], tol=1e-30)
        Pm = Am @ Am.T
        assert max(abs(x) for x in (Pm.re - np.eye(3)).flat) < mpmath.mpf(10) ** -35
        assert max(abs(x) for x in Pm.du.flat) < mpmath.mpf(10) ** -35
    t, x, y, z = sympy.symbols("t x y z", real=True)
    Rs = se3.rotation([0, 0, 1], t)
    As = se3.motion(Rs, [x, y, z])
    Ps = (As @ As.T).simplify()
    assert Ps == Dual(np.eye(3).astype(int).astype(object), np.zeros((3, 3), dtype=int).astype(object))


def test_action_equals_adjoint():
    rng = np.random.default_rng(5)
    A = se3.motion(random_rotation(rng), rng.normal(size=3))
    V = screws.twist(rng.normal(size=3), rng.normal(size=3))
    assert np.allclose(se3.adjoint(A) @ screws.to_vector(V), screws.to_vector(se3.act(A, V)))
    B = se3.motion(random_rotation(rng), rng.normal(size=3))
    # composition and inverse
    AB = se3.compose(A, B)
    assert np.allclose(se3.adjoint(AB), se3.adjoint(A) @ se3.adjoint(B))
    Ai = se3.inverse(A)
    W = se3.act(Ai, se3.act(A, V))
    assert np.allclose(W.re, V.re) and np.allclose(W.du, V.du)


def test_right_invariant_twist_of_a_screw_motion():
    """A(t) = exp([S] t) has the constant right-invariant twist S."""
    t = sympy.Symbol("t", real=True)
    h = sympy.Rational(1, 3)
    S = screws.screw(np.array([0, 0, 1], dtype=object), np.array([1, 2, 0], dtype=object), h)
    A = se3.exp_twist(S, t)
    V = se3.twist_from_motion(A, t)
    assert V == S


def test_pitch_axis_and_translation():
    S = screws.screw([0, 0, 2], [1, 1, 5], 0.25)
    assert math.isclose(screws.pitch(S), 0.25)
    assert np.allclose(screws.axis_point(S), [1, 1, 0])
    T = screws.twist([0, 0, 0], [0, 3, 0])
    assert screws.pitch(T) == math.inf
    assert np.allclose(screws.axis_direction(T), [0, 1, 0])
    with pytest.raises(InputError, match="pure translation"):
        screws.axis_point(T)
    with pytest.raises(InputError, match="zero twist"):
        screws.pitch(screws.twist([0, 0, 0], [0, 0, 0]))
    assert screws.pitch(screws.twist(np.array([0, 0, 0], dtype=object), np.array([0, 1, 0], dtype=object))) == sympy.oo


def test_plucker_and_layouts():
    L = screws.from_plucker([0, 0, 2], [2, 0, 0])  # direction z, through (0, -1, 0)
    assert np.allclose(L.re, [0, 0, 1]) and np.allclose(L.du, [1, 0, 0])
    with pytest.raises(InputError, match="s·m = 0"):
        screws.from_plucker([0, 0, 1], [0, 0, 1])
    with pytest.raises(InputError, match="non-zero"):
        screws.from_plucker([0, 0, 0], [1, 0, 0])
    V = screws.twist([1, 2, 3], [4, 5, 6])
    assert screws.to_vector(V).tolist() == [1, 2, 3, 4, 5, 6]
    assert screws.to_vector(V, "v_omega").tolist() == [4, 5, 6, 1, 2, 3]
    W = screws.from_vector([4, 5, 6, 1, 2, 3], "v_omega")
    assert W == V
    with pytest.raises(InputError, match="layout"):
        screws.to_vector(V, "xyz")


def test_reciprocal_product():
    # a pure force line along z through the origin and a rotation about z: reciprocal
    a = screws.line([0, 0, 1], [0, 0, 0])
    b = screws.screw([0, 0, 1], [0, 0, 0], 0)
    assert screws.reciprocal_product(a, b) == 0
    c = screws.screw([0, 0, 1], [0, 0, 0], 0.5)
    assert math.isclose(screws.reciprocal_product(a, c), 0.5)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: screws.screw([0, 0, 0], [0, 0, 0]), "direction: expected a non-zero"),
        (lambda: screws.screw([0, 0, 1, 0], [0, 0, 0]), r"direction: expected shape \(\.\.\., 3\)"),
        (lambda: screws.screw([0, 0, 1], [0, np.nan, 0]), "point: expected finite"),
        (lambda: screws.screw([0, 0, 1], [0, 0, 0], np.inf), "pitch: expected finite"),
        (lambda: se3.motion(np.ones((3, 3)), [0, 0, 0]), "R: expected a rotation"),
        (lambda: se3.motion(np.diag([1.0, 1.0, -1.0]), [0, 0, 0]), "reflection"),
        (lambda: se3.motion(np.eye(3), [0, 0]), r"p: expected shape"),
        (lambda: se3.motion(np.eye(2), [0, 0, 0]), r"R: expected shape"),
    ],
)
def test_bad_input_names_the_argument(call, match):
    with pytest.raises((InputError, ShapeError), match=match):
        call()


def test_symbolic_rotation_check():
    t = sympy.Symbol("t", real=True)
    R = np.array([[sympy.cos(t), -sympy.sin(t), 0], [sympy.sin(t), sympy.cos(t), 0], [0, 0, 1]], dtype=object)
    se3.motion(R, [0, 0, 0])
    Rbad = R.copy()
    Rbad[0, 0] = 2 * sympy.cos(t)
    with pytest.raises(InputError, match="not orthogonal"):
        se3.motion(Rbad, [0, 0, 0])
