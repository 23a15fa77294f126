"""Dual Jacobians of serial chains and closed loops, and the metric ĝ."""

import math

import modern_robotics as mr
import mpmath
import numpy as np
import pytest
import sympy

from screwsym import se3
from screwsym.errors import ConvergenceError, InputError, ShapeError, SingularConfigurationError
from screwsym.jacobians import (
    dh_jacobian,
    from_array,
    metric,
    poe_jacobian,
    prismatic,
    revolute,
    serial_jacobian,
    to_array,
)
from screwsym.mechanisms import get
from screwsym.mechanisms.serial import UR5_DH

random_rotation = se3.random_rotation


# ----------------------------------------------------------------------------- 3-RPS


def test_3rps_passive_angles_and_eigenvalues_match_math_md():
    m = get("3rps")
    sol = m.solve_passive([1, 2 / 3, 3 / 4])
    assert np.allclose(sol.phi, [0.878516, 0.905239, 0.120906], atol=5e-7)
    g = metric(m.jacobian([1, 2 / 3, 3 / 4], sol.phi))
    w = np.sort(np.linalg.eigvalsh(g.re))[::-1]
    assert np.allclose(w, [3.92612, 1.87034, 0.0], atol=5e-6)


def test_3rps_mpmath_passive_solve_agrees_at_50_digits():
    m = get("3rps")
    with mpmath.workdps(50):
        l = [mpmath.mpf(1), mpmath.mpf(2) / 3, mpmath.mpf(3) / 4]
        sol = m.solve_passive(l, kind="mpmath")
        eta = [
            c.subs(
                dict(
                    zip(
                        m.variables,
                        [sympy.Rational(1), sympy.Rational(2, 3), sympy.Rational(3, 4)]
                        + [sympy.Float(str(x), 50) for x in sol.phi],
                        strict=True,
                    )
                )
            )
            for c in m.constraints
        ]
        assert all(abs(sympy.N(e, 50)) < 1e-45 for e in eta)
    fl = m.solve_passive([1, 2 / 3, 3 / 4]).phi
    assert np.allclose(fl, [float(x) for x in sol.phi], atol=1e-14)


def test_3rps_symbolic_equivalent_jacobian_matches_numeric():
    m = get("3rps")
    l = (1, 2 / 3, 3 / 4)
    phi = m.solve_passive(l).phi
    Js = m.jacobian_symbolic()
    f = sympy.lambdify(m.variables, [sympy.Matrix(Js.re.tolist()), sympy.Matrix(Js.du.tolist())], "numpy")
    re, du = f(*l, *phi)
    J = m.jacobian(l, phi)
    assert np.allclose(np.array(re, dtype=float), J.re, atol=1e-12)
    assert np.allclose(np.array(du, dtype=float), J.du, atol=1e-12)


def test_3rps_passive_velocity_closes_the_loops():
    """Jηθ θ̇ + Jηφ φ̇ = 0 with φ̇ = −Jηφ⁻¹ Jηθ θ̇, and Ĵeq θ̇ is the platform twist."""
    m = get("3rps")
    l = np.array([1, 2 / 3, 3 / 4])
    phi = m.solve_passive(l).phi
    J = m.jacobian(l, phi)
    # finite differences of the platform points along a leg-rate direction
    ldot = np.array([0.3, -0.2, 0.5])
    h = 1e-6
    p_plus = m.solve_passive(l + h * ldot, phi).phi
    p_minus = m.solve_passive(l - h * ldot, phi).phi
    from screwsym.mechanisms.rps3 import spherical_joint_points

    def pts(ll, pp):
        return np.array([[float(c) for c in p] for p in spherical_joint_points(list(ll), list(pp))])

    S0 = pts(l, phi)
    Sd = (pts(l + h * ldot, p_plus) - pts(l - h * ldot, p_minus)) / (2 * h)
    w = J.re @ ldot
    v = J.du @ ldot
    for k in range(3):
        assert np.allclose(Sd[k], v + np.cross(w, S0[k]), atol=1e-7)


def test_passive_solve_failures_are_specific():
    m = get("3rps")
    with pytest.raises((ConvergenceError, SingularConfigurationError), match="3rps"):
        m.solve_passive([5.0, 0.1, 0.1])
    with pytest.raises(ShapeError, match="expected 3 values"):
        m.solve_passive([1.0, 1.0])
    with pytest.raises(InputError, match="finite"):
        m.solve_passive([1.0, np.nan, 1.0])


def test_equivalent_jacobian_refuses_a_gain_singularity(rps_gain_configuration):
    """At φ with Jηφ singular the equivalent Jacobian does not exist: a specific error."""
    m = get("3rps")
    Lv, tv = (float(x) for x in rps_gain_configuration)
    with pytest.raises(SingularConfigurationError, match="gain"):
        m.jacobian([Lv] * 3, [tv] * 3)


# ----------------------------------------------------------------------------- serial chains


def test_poe_jacobian_matches_modern_robotics():
    rng = np.random.default_rng(11)
    n = 5
    S = []
    for _ in range(n - 1):
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        q = rng.normal(size=3)
        S.append(np.concatenate([w, np.cross(q, w)]))
    v = rng.normal(size=3)
    S.append(np.concatenate([np.zeros(3), v / np.linalg.norm(v)]))  # a prismatic joint
    S = np.array(S)
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, size=n)
        J = poe_jacobian(S, q)
        ref = mr.JacobianSpace(S.T, q)
        assert np.allclose(to_array(J), ref, atol=1e-12)


def test_batched_poe_equals_single():
    rng = np.random.default_rng(2)
    S = get("rrr").home_screws
    Q = rng.uniform(-3, 3, size=(4, 3))
    Jb = poe_jacobian(S, Q)
    assert Jb.shape == (4, 3, 3)
    for i in range(4):
        Ji = poe_jacobian(S, Q[i])
        assert np.allclose(Jb.re[i], Ji.re) and np.allclose(Jb.du[i], Ji.du)


def test_ur5_dh_jacobian_matches_modern_robotics():
    """Home screws from the DH frames at q = 0, then MR's JacobianSpace at random q."""
    rng = np.random.default_rng(7)
    home = to_array(dh_jacobian(UR5_DH, np.zeros(6)))
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, size=6)
        J = dh_jacobian(UR5_DH, q)
        assert np.allclose(to_array(J), mr.JacobianSpace(home, q), atol=1e-12)


def test_dh_prismatic_joint():
    dh = [[0.0, -np.pi / 2, 0.3, 0.0], [0.0, 0.0, 0.0, 0.0]]
    J = dh_jacobian(dh, [0.4, 0.2], "RP")
    assert np.allclose(J.re[:, 1], 0)
    assert math.isclose(np.linalg.norm(J.du[:, 1]), 1.0)


def test_symbolic_and_numeric_serial_jacobians_agree():
    q = sympy.symbols("q1:4", real=True)
    S = get("rrr").home_screws.astype(int).astype(object)
    Js = poe_jacobian(S, np.array(q, dtype=object))
    vals = [0.3, -1.1, 0.7]
    Jn = poe_jacobian(get("rrr").home_screws, vals)
    sub = dict(zip(q, vals, strict=True))
    re = np.array([[float(e.subs(sub)) for e in row] for row in Js.re])
    du = np.array([[float(e.subs(sub)) for e in row] for row in Js.du])
    assert np.allclose(re, Jn.re) and np.allclose(du, Jn.du)
    # and the DH route
    dh = np.array([[0, sympy.pi / 2, 1, 0], [1, 0, 0, 0], [1, 0, 0, 0]], dtype=object)
    Jd = dh_jacobian(dh, np.array(q, dtype=object))
    Jdn = dh_jacobian(np.array([[0, np.pi / 2, 1, 0], [1, 0, 0, 0], [1, 0, 0, 0]]), vals)
    re = np.array([[float(sympy.sympify(e).subs(sub)) for e in row] for row in Jd.re])
    assert np.allclose(re, Jdn.re)


def test_serial_jacobian_from_joint_screws():
    J = serial_jacobian([revolute([0, 0, 1], [1, 0, 0]), prismatic([1, 0, 0])])
    assert np.allclose(to_array(J), [[0, 0], [0, 0], [1, 0], [0, 1], [-1, 0], [0, 0]])


# ----------------------------------------------------------------------------- the metric


@pytest.mark.parametrize("name", ["3rps", "hybrid6", "rrr", "ur5"])
def test_metric_is_frame_invariant(name):
    from screwsym.mechanisms import default_jacobian

    J = default_jacobian(name)
    g = metric(J)
    rng = np.random.default_rng(len(name))
    for _ in range(3):
        A = se3.motion(random_rotation(rng), rng.normal(size=3) * 2)
        cols = [se3.act(A, J[:, i]) for i in range(J.shape[-1])]
        J2 = serial_jacobian(cols)
        g2 = metric(J2)
        assert np.allclose(g2.re, g.re, atol=1e-12)
        assert np.allclose(g2.du, g.du, atol=1e-11)


def test_metric_parts():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(6, 4))
    g = metric(A)
    assert np.allclose(g.re, A[:3].T @ A[:3])
    assert np.allclose(g.du, A[:3].T @ A[3:] + A[3:].T @ A[:3])


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "call, exc, match",
    [
        (lambda: dh_jacobian([[0, 0, 0]], [0.0]), ShapeError, "4\\)? table|rows \\(a, alpha, d, theta\\)"),
        (lambda: dh_jacobian(UR5_DH, np.zeros(5)), ShapeError, "expected 6 joint values"),
        (lambda: dh_jacobian(UR5_DH, np.zeros(6), "RRRRX"), InputError, "joint_types"),
        (lambda: poe_jacobian(get("rrr").home_screws, [0.0, 1.0]), ShapeError, "expected 3 joint values"),
        (lambda: poe_jacobian(np.ones((3, 5)), [0.0, 1.0, 2.0]), ShapeError, "home_screws"),
        (lambda: from_array(np.ones((5, 2))), ShapeError, r"\(\.\.\., 6, n\)"),
        (lambda: from_array(np.full((6, 2), np.inf)), InputError, "finite"),
    ],
)
def test_bad_jacobian_input(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
