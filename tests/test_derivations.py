"""The derivations reproduce the paper's closed forms (or say where the print is wrong), and
their formulas agree numerically with independent computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy

from derivations import h_basis, metric, n_dof, one_two_dof, rps3, symmetric_eigen, three_dof
from screwsym import analyze
from screwsym.screws import screw


def test_unit_screw_inner_product_is_math_md_formula():
    e = metric.unit_screw_inner_product()
    phi, d, hi, hj = sympy.symbols("phi d h_i h_j", real=True)
    assert sympy.simplify(e.real - sympy.cos(phi)) == 0
    assert sympy.expand(e.dual - ((hi + hj) * sympy.cos(phi) - d * sympy.sin(phi))) == 0


def test_metric_from_jacobian_equals_numeric_product():
    md = metric.metric_from_jacobian(3)
    rng = np.random.default_rng(0)
    J = rng.standard_normal((6, 3))
    sub = {md.jacobian_re[i, j]: J[i, j] for i in range(3) for j in range(3)}
    sub.update({md.jacobian_du[i, j]: J[i + 3, j] for i in range(3) for j in range(3)})
    g = np.array(md.g.subs(sub).tolist(), dtype=float)
    g0 = np.array(md.g0.subs(sub).tolist(), dtype=float)
    assert np.allclose(g, J[:3].T @ J[:3]) and np.allclose(g0, J[:3].T @ J[3:] + J[3:].T @ J[:3])


def test_one_and_two_dof_match_eqs_7_8():
    o = one_dof = one_two_dof.one_dof()
    assert o.pitch == sympy.Symbol("h1", real=True) and one_dof.eigenvalue[0] == 1
    t = one_two_dof.two_dof()
    assert t.matches_paper and t.dual_part_is_quadratic_form
    # numerically against analyze on two placed unit screws
    h1, h2, phi, d = 0.3, -0.2, 0.9, 0.7
    s1 = screw([1, 0, 0], [0, 0, 0], h1)
    s2 = screw([math.cos(phi), math.sin(phi), 0], [0, 0, d], h2)
    J = np.concatenate([np.stack([s1.re, s2.re], -1), np.stack([s1.du, s2.du], -1)])
    a = analyze(J)
    sub = {t.symbols["h1"]: h1, t.symbols["h2"]: h2, t.symbols["phi"]: phi, t.symbols["d"]: d}
    expected = sorted((float(p.subs(sub)) for p in t.half_angle), reverse=True)
    got = sorted((float(p) for p in a.pitches), reverse=True)
    # ω-basis order is by λ; compare as sets
    assert sorted(got) == pytest.approx(sorted(expected), abs=1e-12)


def _unit_screw_parameters(J, sym):
    """(hi, cij, sij, dij) of three unit screws (columns of J), read off ĝ (MATH.md section 1)."""
    G = J[:3].T @ J[:3]
    G0 = J[:3].T @ J[3:] + J[3:].T @ J[:3]
    sub = {sym["h"][k]: G0[k, k] / 2 for k in range(3)}
    for (i, j), c, s, dd in zip([(0, 1), (0, 2), (1, 2)], sym["c"], sym["s"], sym["d"], strict=True):
        ci = G[i, j]
        si = math.sqrt(max(0.0, 1 - ci * ci))
        # dual part (hi + hj) c − d s  ⇒  d from the dual entry
        sub.update({c: ci, s: si, dd: ((G0[i, i] / 2 + G0[j, j] / 2) * ci - G0[i, j]) / si})
    return sub


def test_three_dof_cubic_roots_pitch_and_eigenvectors():
    t = three_dof.three_dof()
    assert t.eq9_holds and t.roots_checked and t.N1_matches_math_md and t.eigenvector_checked
    # what the print gets wrong is real: the printed phase does not give the roots,
    # and the printed eigenvector is not an eigenvector
    assert not t.paper_phase_is_cosine_of_roots
    assert t.paper_eigenvector_residual > 1e-2
    # the pitch formula N(λ)/(λ p'(λ)) against analyze on three random unit screws
    rng = np.random.default_rng(3)
    for _ in range(3):
        hs = rng.uniform(-1, 1, 3)
        dirs = [v / np.linalg.norm(v) for v in rng.standard_normal((3, 3))]
        pts = rng.standard_normal((3, 3))
        S = [screw(dirs[k], pts[k], hs[k]) for k in range(3)]
        J = np.concatenate([np.stack([s.re for s in S], -1), np.stack([s.du for s in S], -1)])
        a = analyze(J)
        sub = _unit_screw_parameters(J, t.symbols)
        for m in a.omega_basis:
            lam = float(m.eigenvalue[0])
            h = float(t.pitch.subs(sub).subs(t.lam, lam))
            assert h == pytest.approx(float(m.pitch), rel=1e-9, abs=1e-12)


def test_n_dof_factor_and_cauchy_binet():
    r = n_dof.n_dof()
    assert r.checked_n == (4, 5, 6) and r.a3_is_det_for_n3
    # the invariants vanish-order: a UR5 Jacobian has â3 ≠ 0 and six eigenvalues with three zero
    from screwsym.mechanisms import default_jacobian

    J = default_jacobian("ur5")
    a3 = r.a3(J)
    g = (J.T @ J).re
    w = np.sort(np.linalg.eigvalsh(g))
    assert float(a3.re) == pytest.approx(float(np.prod(w[-3:])), rel=1e-9)


def test_h_basis_derivations():
    assert h_basis.two_dof_pencil().matches_cylindroid
    assert h_basis.rank_deficient().checked
    red = h_basis.reduction(2)
    assert red.C.shape == (2, 2)


def test_symmetric_eigen_steps_checked():
    assert symmetric_eigen.adjugate_columns().identity_checked
    assert symmetric_eigen.orthonormal_completion().checked
    assert symmetric_eigen.jacobi_rotation().checked
    dc = symmetric_eigen.deviatoric_cubic()
    assert len(dc.roots) == 3


def test_rps3_symbolic_blocks_evaluate_to_the_library_jacobian():
    r = rps3.rps3()
    assert r.J_eta_passive.shape == (3, 3) and r.J_omega.shape == (3, 6)
    # det Jηθ vanishes at the flat configuration found in the gain tests
    flat = {**{x: sympy.Rational(1, 2) for x in r.actuated}, **{x: 0 for x in r.passive}}
    assert sympy.simplify(r.det_passive.subs(flat)) == 0
    # ĝ in (l, θ) evaluated at the paper's configuration is the library's metric there
    from screwsym.jacobians import metric as num_metric
    from screwsym.mechanisms import get

    mech = get("3rps")
    phi = mech.solve_passive((1, 2 / 3, 3 / 4)).phi
    Jeq = r.equivalent
    f = sympy.lambdify(list(r.actuated) + list(r.passive), [Jeq.re.tolist(), Jeq.du.tolist()], cse=True)
    Jw, Jv = (np.array(x, dtype=float) for x in f(1, 2 / 3, 3 / 4, *phi))
    g, g0 = Jw.T @ Jw, Jw.T @ Jv + Jv.T @ Jw
    assert rps3.metric(r).shape == (3, 3)
    ref = num_metric(mech.jacobian((1, 2 / 3, 3 / 4), phi))
    assert np.allclose(g, ref.re, atol=1e-12) and np.allclose(g0, ref.du, atol=1e-12)


def test_three_dof_pencil_roots_are_the_principal_pitches():
    t = three_dof.three_dof()
    p3 = h_basis.three_dof_pencil()
    assert p3.leading_is_det
    rng = np.random.default_rng(9)
    hs = rng.uniform(-1, 1, 3)
    dirs = [v / np.linalg.norm(v) for v in rng.standard_normal((3, 3))]
    pts = rng.standard_normal((3, 3))
    S = [screw(dirs[k], pts[k], hs[k]) for k in range(3)]
    J = np.concatenate([np.stack([s.re for s in S], -1), np.stack([s.du for s in S], -1)])
    sub = _unit_screw_parameters(J, t.symbols)
    coeffs = [float(c.subs(sub)) for c in p3.coefficients]
    roots = np.sort(np.roots(coeffs).real)[::-1]
    assert roots == pytest.approx([float(p) for p in analyze(J).h_pitches], rel=1e-9)


def test_rps3_loss_conditions_in_its_own_variables():
    """Re â2(l, θ) = λ1 λ2 and |B|² = |Jv z|² at the paper's configuration, against analyze."""
    from derivations.singularities import rps3_conditions
    from screwsym.mechanisms import get

    r = rps3_conditions()
    f = sympy.lambdify(list(r.actuated) + list(r.passive), [r.rotation, r.translation, r.gain], cse=True)
    mech = get("3rps")
    phi = mech.solve_passive((1, 2 / 3, 3 / 4)).phi
    rot, tra, gain = f(1, 2 / 3, 3 / 4, *phi)
    J = mech.jacobian((1, 2 / 3, 3 / 4), phi)
    a = analyze(J)
    assert rot == pytest.approx(float(a.eigenvalues[0][0]) * float(a.eigenvalues[1][0]), rel=1e-10)
    z = np.cross(J.re[0], J.re[1])
    v = np.asarray(a.omega_basis[2].twist.du, dtype=float)  # the unit translation mode: |Jv ẑ|
    assert tra == pytest.approx(float(v @ v) * float(z @ z), rel=1e-10)
    _, Jeph, *_ = mech.jacobian_blocks((1, 2 / 3, 3 / 4), phi)
    assert gain == pytest.approx(np.linalg.det(Jeph), rel=1e-10)
