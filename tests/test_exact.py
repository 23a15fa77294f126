"""Exact (SymPy) mode: screwsym.exact and the SympyBackend, against independent mpmath values.

Expected values come from mpmath.eigsy at 50+ digits on the same rational matrices (or the
classical g = I case), never from the code under test.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
import sympy

import screwsym as ss
from screwsym import exact
from screwsym.linalg import SympyBackend

R = sympy.Rational
L = sympy.Symbol("L", positive=True)


def _rev(w, q):
    """A revolute twist [ω; q × ω] (exact entries)."""
    w = [sympy.sympify(t) for t in w]
    q = [sympy.sympify(t) for t in q]
    return w + [q[1] * w[2] - q[2] * w[1], q[2] * w[0] - q[0] * w[2], q[0] * w[1] - q[1] * w[0]]


CASUS = np.array(
    [[1, 0, R(1, 2)], [0, 1, 0], [0, 0, 1], [R(1, 3), 0, 0], [0, R(-1, 5), R(1, 7)], [0, 0, R(2, 3)]], dtype=object
)


def _random_rational(n, seed):
    rng = np.random.default_rng(seed)
    return np.array([[R(int(rng.integers(-9, 10)), int(rng.integers(1, 10))) for _ in range(n)] for _ in range(6)])


def _mp(a):
    return mpmath.matrix([[mpmath.mpf(int(sympy.Rational(x).p)) / int(sympy.Rational(x).q) for x in r] for r in a])


def _reference(J, dps=60):
    """Independent mpmath route: eigsy of g, pitches θᵀg0θ/2λ, h-pitches from eigsy of L⁻¹g0L⁻ᵀ/2."""
    with mpmath.workdps(dps):
        A = _mp(np.asarray(J, dtype=object).tolist())
        Jw, Jv = A[:3, :], A[3:, :]
        g = Jw.T * Jw
        g0 = Jw.T * Jv + Jv.T * Jw
        e, q = mpmath.eigsy(g)
        order = sorted(range(g.rows), key=lambda i: -e[i])
        lam = [e[i] for i in order]
        pitch = [(q[:, i].T * g0 * q[:, i])[0] / (2 * e[i]) for i in order]
        Lc = mpmath.cholesky(g)
        Li = mpmath.inverse(Lc)
        c = Li * g0 * Li.T
        h = sorted((x / 2 for x in mpmath.eigsy((c + c.T) / 2)[0]), reverse=True)
        return lam, pitch, h


def _num(x, sample=None):
    return exact.numeric(x, 50, sample)


def test_casus_irreducibilis_eigh_exact_and_ordered():
    Jw = sympy.Matrix(CASUS[:3].tolist())
    Jv = sympy.Matrix(CASUS[3:].tolist())
    g0 = Jw.T * Jv + Jv.T * Jw
    g = Jw.T * Jw
    # the pencil (g0, g) is the casus irreducibilis: a cubic with three real irrational roots
    pairs = exact.geneig(g0, g)
    assert all(p.factor is not None and p.factor.degree() == 3 for p in pairs)
    assert not any(p.value.has(sympy.I) for p in pairs)
    with mpmath.workdps(60):
        Lc = mpmath.cholesky(_mp(g.tolist()))
        Li = mpmath.inverse(Lc)
        c = Li * _mp(g0.tolist()) * Li.T
        want = sorted(mpmath.eigsy((c + c.T) / 2)[0], reverse=True)
    got = [_num(p.value) for p in pairs]
    assert max(abs(a - b) for a, b in zip(got, want, strict=True)) < mpmath.mpf(10) ** -45
    x = exact._X
    for p in pairs:
        # exact residual: (g0 − x g) v(x) ≡ 0 modulo the minimal polynomial f(x) of the root
        f = p.factor.as_expr()
        assert sympy.expand(f.subs(x, 0)) != 0
        v = sympy.Matrix([t.as_expr() for t in p.v])
        res = (g0 - x * g) * v
        assert all(sympy.rem(sympy.expand(r), f, x) == 0 for r in res)
        # and the closed form is a root of f, numerically at 50 digits
        assert abs(_num(f.subs(x, p.value))) < mpmath.mpf(10) ** -45
        th = sympy.Matrix(p.vector)
        assert abs(_num((th.T * g * th)[0]) - 1) < mpmath.mpf(10) ** -45


def test_eigh_exact_residuals_rational_and_quadratic():
    be = SympyBackend()
    g = CASUS[:3].T @ CASUS[:3]
    w, Q = be.eigh(g)
    assert [sympy.nsimplify(float(_num(t))) for t in w[1:2]] == [1]
    for j in range(3):
        r = (sympy.Matrix(g.tolist()) - w[j] * sympy.eye(3)) * sympy.Matrix(Q[:, j])
        assert [sympy.radsimp(sympy.expand(t)) for t in r] == [0, 0, 0]
    assert [float(_num(t)) for t in w] == sorted((float(_num(t)) for t in w), reverse=True)


def test_casus_irreducibilis_analyze_matches_mpmath():
    res = ss.analyze(CASUS, kind="sympy")
    lam, pitch, h = _reference(CASUS)
    tol = mpmath.mpf(10) ** -30
    assert all(abs(_num(m.eigenvalue[0]) - a) < tol for m, a in zip(res.omega_basis, lam, strict=True))
    assert all(abs(_num(m.pitch) - a) < tol for m, a in zip(res.omega_basis, pitch, strict=True))
    assert all(abs(_num(s.pitch) - a) < tol for s, a in zip(res.h_basis, h, strict=True))
    g = res.metric.re
    for m in res.omega_basis:  # exact residuals of the rational/quadratic eigenpairs
        r = g @ m.joint_rates - m.eigenvalue[0] * m.joint_rates
        assert [sympy.radsimp(sympy.expand(t)) for t in r] == [0, 0, 0]


def test_identity_metric_repeated_eigenvalue():
    """Three orthonormal revolutes through the origin: g = I, g0 = 0, every pitch 0."""
    J = np.array([_rev(e, (0, 0, 0)) for e in np.eye(3, dtype=int).tolist()]).T
    res = ss.analyze(J, kind="sympy")
    assert [m.eigenvalue for m in res.omega_basis] == [(1, 0)] * 3
    assert res.repeated and [m.pitch for m in res.omega_basis] == [0, 0, 0]
    Th = np.array([m.joint_rates for m in res.omega_basis], dtype=object)
    assert (Th @ Th.T == np.eye(3, dtype=int)).all()
    assert [s.pitch for s in res.h_basis] == [0, 0, 0]


@pytest.mark.parametrize("seed", [0, 1])
def test_random_rational_two_dof(seed):
    J = _random_rational(2, seed)
    res = ss.analyze(J, kind="sympy")
    lam, pitch, h = _reference(J)
    tol = mpmath.mpf(10) ** -30
    assert all(abs(_num(m.eigenvalue[0]) - a) < tol for m, a in zip(res.omega_basis, lam, strict=True))
    assert all(abs(_num(m.pitch) - a) < tol for m, a in zip(res.omega_basis, pitch, strict=True))
    assert all(abs(_num(s.pitch) - a) < tol for s, a in zip(res.h_basis, h, strict=True))


def _arm(length):
    """A 3R spatial arm at a fixed configuration whose link length is ``length``."""
    cols = [_rev((0, 0, 1), (0, 0, 0)), _rev((0, 1, 1), (length, 0, R(1, 2))), _rev((1, 1, 0), (R(1, 3), length, 1))]
    return np.array(cols, dtype=object).T


def test_symbolic_length_pitches_are_expressions_in_L():
    res = ss.analyze(_arm(L), kind="sympy")
    pitches = [m.pitch for m in res.omega_basis]
    hp = [s.pitch for s in res.h_basis]
    assert any(L in exact.symbols_of(p) for p in pitches) and all(L in exact.symbols_of(p) for p in hp)
    for val in (R(3, 10), R(7, 10), R(19, 10)):
        lam, pitch, h = _reference(_arm(val))
        tol = mpmath.mpf(10) ** -30
        at = {L: val}
        assert all(abs(_num(p, at) - a) < tol for p, a in zip(pitches, pitch, strict=True))
        assert all(abs(_num(p, at) - a) < tol for p, a in zip(hp, h, strict=True))
        mp = ss.analyze(np.array(_arm(val)), kind="mpmath", dps=50)
        assert all(abs(_num(p, at) - m.pitch) < tol for p, m in zip(pitches, mp.omega_basis, strict=True))
        fl = ss.analyze(np.array(sympy.Matrix(_arm(val)).evalf(20).tolist(), dtype=float))
        assert all(abs(float(_num(p, at)) - m.pitch) < 1e-10 for p, m in zip(pitches, fl.omega_basis, strict=True))
        assert all(abs(float(_num(p, at)) - q) < 1e-10 for p, q in zip(hp, fl.h_pitches, strict=True))


def test_sign_and_zero_decisions():
    r = sympy.sqrt(2) + sympy.sqrt(3) - sympy.sqrt(5 + 2 * sympy.sqrt(6))  # exactly 0
    assert exact.is_zero(r) and exact.sign(r) == 0
    assert not exact.is_zero(r + R(1, 10**40))
    assert exact.sign(r - R(1, 10**60)) == -1
    t = exact._trig_cubic([1, 0, -3, R(1, 2)])  # x³ − 3x + 1/2: three real roots
    assert [exact.sign(t[i] - t[i + 1]) for i in range(2)] == [1, 1]
    with mpmath.workdps(60):
        want = sorted(mpmath.polyroots([1, 0, -3, mpmath.mpf(1) / 2], extraprec=200), reverse=True)
    assert all(abs(_num(a) - b) < mpmath.mpf(10) ** -45 for a, b in zip(t, want, strict=True))
    be = SympyBackend()
    x = be.solve_lstsq(np.array([[1, 2], [2, 4], [0, 0]], dtype=object), np.array([[1], [2], [0]], dtype=object))
    assert list(x[:, 0]) == [R(1, 5), R(2, 5)]  # minimum-norm solution, as pinv gives


def test_rayleigh_reduces_in_the_eigenvalue_field():
    """λ0 = θᵀg0θ of a casus-irreducibilis eigenvector: a polynomial of degree < 3 in the root, in L."""
    J = _arm(L)
    g, g0 = J[:3].T @ J[:3], J[:3].T @ J[3:] + J[3:].T @ J[:3]
    be = SympyBackend()
    w, Q = be.eigh(g)
    for j in range(3):
        lam0 = be.rayleigh(Q[:, j], g0)
        assert sympy.count_ops(lam0) < 80
        for val in (R(3, 10), R(19, 10)):
            with mpmath.workdps(60):
                gm, g0m = _mp(g.tolist()), _mp(sympy.Matrix(g0).subs(L, val).tolist())
                e, q = mpmath.eigsy(gm)
                i = min(range(3), key=lambda k: abs(e[k] - _num(w[j])))
                want = (q[:, i].T * g0m * q[:, i])[0]
            assert abs(_num(lam0, {L: val}) - want) < mpmath.mpf(10) ** -40
