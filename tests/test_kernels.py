"""The generated kernels (screwsym_kernels) against mpmath at 50 digits on the same doubles.

Bounds are those LAPACK meets, stated in multiples of ε = 2.2e-16 with the condition of the
case: eigenvalue error ≤ 16 ε‖g‖, unit-eigenvector error ≤ 16 ε‖g‖/gap, eigenvectors
orthonormal to 1e-13, dual parts ≤ 16 ε‖g0‖(1 + 2‖g‖/gap).
"""

from __future__ import annotations

import importlib.util
import math
import warnings

import mpmath
import numpy as np
import pytest
import screwsym_kernels as K
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from screwsym_kernels import InputError, ShapeError, SingularConfigurationError
from screwsym_kernels._eigen import eigh2, eigh3

from screwsym import analyze, jacobians
from screwsym.jacobians import to_array
from screwsym.mechanisms import default_jacobian, get

from .kernel_reference import EPS, family, pencil_condition, pencil_of_columns, reference_h, reference_omega

# every test here runs once per kernel backend (numpy, numba): tests/conftest.py
pytestmark = pytest.mark.usefixtures("kernel_backend")

FAMILIES = ["random", "gap1e-4", "gap1e-8", "gap1e-12", "triple", "graded", "rank", "scaled"]
C = 16.0


def _align(v, ref):
    return v if np.dot(v, ref) >= 0 else -v


@pytest.mark.parametrize("name", FAMILIES)
@pytest.mark.parametrize("n", [2, 3])
def test_omega_basis_accuracy(name, n):
    rng = np.random.default_rng([7, n, len(name)])
    Js = family(name, rng, 40, n)
    kern = K.omega_basis_3dof if n == 3 else K.omega_basis_2dof
    res = kern(Js)
    worst = {"lam": 0.0, "vec": 0.0, "dual": 0.0}
    for i, J in enumerate(Js):
        lam, lam0, theta, twists, (g, g0) = reference_omega(J)
        gn = max(abs(lam[0]), np.finfo(float).tiny)
        g0n = float(np.linalg.norm(np.array(g0.tolist(), dtype=float), 2))
        tol = 1e-10 * np.abs(np.array(g.tolist(), dtype=float)).max()
        # eigenvalues (a zero eigenvalue is reported as exactly 0: within the same bound)
        err = np.abs(res.eigenvalues[i] - lam).max() / (EPS * gn)
        worst["lam"] = max(worst["lam"], err)
        Q = res.joint_rates[i]
        assert np.abs(Q.T @ Q - np.eye(n)).max() <= 1e-13
        for k in range(n):
            gaps = [abs(lam[k] - lam[j]) for j in range(n) if j != k]
            gap = min(gaps)
            if gap <= 10 * tol:  # a cluster: compared as a subspace below
                continue
            e = np.linalg.norm(_align(Q[:, k], theta[:, k]) - theta[:, k]) * gap / (EPS * gn)
            worst["vec"] = max(worst["vec"], e)
            if res.kinds[i, k] == K.KIND_SCREW:
                d = abs(res.dual_parts[i, k] - lam0[k]) / (EPS * g0n * (1 + 2 * gn / gap))
                worst["dual"] = max(worst["dual"], d)
                ref_tw = twists[:, k] if np.dot(theta[:, k], Q[:, k]) >= 0 else -twists[:, k]
                jn = np.linalg.norm(J, 2)
                e = np.abs(res.twists[i, :, k] - ref_tw).max() / (EPS * jn * (1 + gn / gap))
                worst["twist"] = max(worst.get("twist", 0.0), e)
        # clusters: the eigenspace must be right
        for k in range(n - 1):
            if abs(lam[k] - lam[k + 1]) <= 10 * tol:
                idx = [k, k + 1]
                rest = [j for j in range(n) if j not in idx]
                gap = min((abs(lam[k] - lam[j]) for j in rest), default=gn)
                P1 = Q[:, idx] @ Q[:, idx].T
                P2 = theta[:, idx] @ theta[:, idx].T
                assert np.abs(P1 - P2).max() <= C * EPS * gn / gap + 1e-15
    assert worst["lam"] <= C, worst
    assert worst["vec"] <= C, worst
    assert worst["dual"] <= C, worst
    assert worst.get("twist", 0.0) <= C, worst


def test_close_eigenvalues_are_not_merged_and_the_decision_is_the_librarys():
    """Eigenvalues 1e-12 apart (≈ 3000 ε‖g‖) are distinct for the policy: neither the kernel nor
    analyze treats them as repeated, and both report the computed values."""
    rng = np.random.default_rng(5)
    for J in family("gap1e-12", rng, 10, 3):
        res = K.omega_basis_3dof(J)
        a = analyze(J)
        assert not res.repeated.any()
        assert not any(m.repeated for m in a.omega_basis)
        lam = np.array([float(m.eigenvalue[0]) for m in a.omega_basis])
        ref = _mp_eigvals(J)
        assert np.abs(res.eigenvalues - ref).max() <= 64 * EPS * ref.max()
        assert np.abs(lam - ref).max() <= 64 * EPS * ref.max()
        assert abs(res.eigenvalues[1] - res.eigenvalues[2]) > 1e-13


def _mp_eigvals(J):
    with mpmath.workdps(50):
        Jw = mpmath.matrix(J[:3].tolist())
        w = mpmath.eigsy(Jw.T * Jw, eigvals_only=True)
        return np.array(sorted((float(x) for x in w), reverse=True))


def test_repeated_eigenvalues_diagonalise_g0_like_the_library():
    """Exactly repeated eigenvalues (orthogonal unit columns in a random frame): the kernel and
    analyze both flag them and pick the basis diagonalising g0 on the eigenspace."""
    rng = np.random.default_rng(7)
    for _ in range(10):
        R = np.linalg.qr(rng.standard_normal((3, 3)))[0]
        J = np.concatenate([R @ np.diag([1.0, 2.0, 2.0]), rng.standard_normal((3, 3))])
        res = K.omega_basis_3dof(J)
        a = analyze(J)
        assert res.repeated.tolist() == [m.repeated for m in a.omega_basis] == [True, True, False]
        for k, m in enumerate(a.omega_basis):
            assert np.allclose(res.joint_rates[:, k], m.joint_rates, atol=1e-9)
            assert res.dual_parts[k] == pytest.approx(float(m.eigenvalue[1]), abs=1e-9)


def test_exact_triple_eigenvalue_diagonalises_g0():
    rng = np.random.default_rng(2)
    R = np.linalg.qr(rng.standard_normal((3, 3)))[0]
    J = np.concatenate([R, rng.standard_normal((3, 3))])
    res = K.omega_basis_3dof(J)
    assert res.repeated.all()
    g0 = J[:3].T @ J[3:] + J[3:].T @ J[:3]
    Q = res.joint_rates
    D = Q.T @ g0 @ Q
    assert np.abs(D - np.diag(np.diag(D))).max() <= 64 * EPS * np.abs(g0).max()
    assert np.allclose(np.sort(np.diag(D))[::-1], np.linalg.eigvalsh(g0)[::-1], atol=1e-13)


def naive_cardan(g: np.ndarray):
    """The textbook closed form — the derived eq. (10) applied to the cubic of g — and an
    eigenvector per root from the adjugate of (λI − g). Shown to fail near clusters."""
    a1 = np.trace(g)
    a2 = 0.5 * (a1**2 - np.trace(g @ g))
    a3 = np.linalg.det(g)
    # λ = a1/3 + μ: μ³ − Pμ − Q = 0
    P = a1**2 / 3 - a2
    Q = 2 * a1**3 / 27 - a1 * a2 / 3 + a3
    r = np.clip(Q / (2 * (P / 3) ** 1.5), -1, 1)
    psi = math.acos(r)
    lam = np.array([a1 / 3 + 2 * math.sqrt(P / 3) * math.cos((psi - 2 * math.pi * k) / 3) for k in range(3)])
    vecs = []
    for x in lam:
        M = x * np.eye(3) - g
        adj = np.array(sympy.Matrix(M).adjugate().tolist(), dtype=float)
        c = adj[:, np.argmax(np.linalg.norm(adj, axis=0))]
        vecs.append(c / np.linalg.norm(c))
    return np.sort(lam)[::-1], np.array(vecs).T


def test_naive_closed_form_fails_where_the_kernel_does_not():
    rng = np.random.default_rng(11)
    Js = family("gap1e-8", rng, 10, 3)
    naive_lam, naive_orth, kern_lam = 0.0, 0.0, 0.0
    res = K.omega_basis_3dof(Js)
    for i, J in enumerate(Js):
        lam, *_ = reference_omega(J)
        g = J[:3].T @ J[:3]
        nl, nv = naive_cardan(g)
        naive_lam = max(naive_lam, np.abs(nl - lam).max() / (EPS * lam[0]))
        naive_orth = max(naive_orth, np.abs(nv.T @ nv - np.eye(3)).max())
        kern_lam = max(kern_lam, np.abs(res.eigenvalues[i] - lam).max() / (EPS * lam[0]))
    assert kern_lam <= C
    assert naive_lam > 1e4 * C  # ~1e-8 relative: the √δ loss at a near-double root
    assert naive_orth > 1e-6  # the cluster's eigenvectors are not orthogonal


@pytest.mark.parametrize("n", [2, 3])
@pytest.mark.parametrize("name", ["random", "gap1e-4", "graded", "scaled"])
def test_h_basis_accuracy(name, n):
    rng = np.random.default_rng([3, n, len(name)])
    Js = family(name, rng, 30, n)
    kern = K.h_basis_3dof if n == 3 else K.h_basis_2dof
    res = kern(Js)
    worst = 0.0
    for i, J in enumerate(Js):
        pitches, theta = reference_h(J)
        err = np.abs(res.pitches[i] - pitches).max() / (EPS * pencil_condition(J))
        worst = max(worst, err)
        assert res.finite[i].all()
    assert worst <= 64, worst


def test_h_basis_matches_library_including_infinite_pitches():
    rng = np.random.default_rng(8)
    for J in list(family("rank", rng, 8, 3)) + [to_array(default_jacobian("3rps"))]:
        res = K.h_basis_3dof(J)
        a = analyze(J)
        assert [math.isinf(p) for p in res.pitches] == [math.isinf(float(p)) for p in a.h_pitches]
        for k, s in enumerate(a.h_basis):
            p = float(s.pitch)
            if math.isinf(p):
                assert res.pitches[k] == p
                assert np.isnan(res.points[:, k]).all()
            else:
                assert res.pitches[k] == pytest.approx(p, abs=1e-9)
                assert np.allclose(res.points[:, k], s.point, atol=1e-8)
            assert np.allclose(res.joint_rates[:, k], s.joint_rates, atol=1e-8)
            assert np.allclose(res.twists[3:, k], s.twist.du, atol=1e-8)


def test_paper_table_from_the_3rps_kernel():
    mech = get("3rps")
    sol = mech.solve_passive((1, 2 / 3, 3 / 4))
    res = K.rps3_omega_basis([1, 2 / 3, 3 / 4], sol.phi)
    assert res.eigenvalues[:2] == pytest.approx([3.92612, 1.87034], abs=5e-6)
    assert res.dual_parts[:2] == pytest.approx([-0.91996, 0.44710], abs=5e-6)
    assert res.pitches[:2] == pytest.approx([-0.117159, 0.119524], abs=5e-7)
    assert math.isinf(res.pitches[2]) and res.kinds[2] == K.KIND_TRANSLATION
    assert np.abs(res.twists[3:, 2]).max() == pytest.approx(0.90320, abs=5e-6)
    # the kernel's Jacobian is the library's eq. (16)
    J = K.rps3_jacobian([1, 2 / 3, 3 / 4], sol.phi)
    assert np.abs(J - to_array(mech.jacobian((1, 2 / 3, 3 / 4), sol.phi))).max() <= 1e-14


def test_3rps_kernel_over_a_batch_matches_the_library():
    mech = get("3rps")
    rng = np.random.default_rng(4)
    Ls, Ts = [], []
    for _ in range(6):
        l = rng.uniform(0.7, 1.3, 3)
        sol = mech.solve_passive(l)
        Ls.append(l)
        Ts.append(sol.phi)
    res = K.rps3_omega_basis(np.array(Ls).reshape(2, 3, 3), np.array(Ts).reshape(2, 3, 3))
    assert res.pitches.shape == (2, 3, 3)
    for i in range(6):
        a = analyze(mech.jacobian(Ls[i], Ts[i]))
        assert res.pitches.reshape(6, 3)[i, :2] == pytest.approx([float(p) for p in a.pitches[:2]], rel=1e-9)


def test_3rps_kernel_errors():
    mech = get("3rps")
    sol = mech.solve_passive((1, 2 / 3, 3 / 4))
    with pytest.raises(InputError, match="close the loops"):
        K.rps3_jacobian([1, 2 / 3, 3 / 4], np.asarray(sol.phi) + 0.01)
    with pytest.raises(InputError, match="positive"):
        K.rps3_jacobian([-1, 2 / 3, 3 / 4], sol.phi)
    # the flat gain configuration: l = 1/2, θ = 0 closes the loops and Jηθ = 0
    with pytest.raises(SingularConfigurationError, match="gain singularity"):
        K.rps3_jacobian([0.5, 0.5, 0.5], [0.0, 0.0, 0.0])


def test_degenerate_inputs_are_documented_results_not_nan():
    # a pure translation direction (rank-2 g), a self-motion and a 2-DOF with a repeated pair
    J = np.zeros((6, 3))
    J[:3, 0] = [1, 0, 0]
    J[:3, 1] = [0, 1, 0]
    J[3:, 2] = [0, 0, 1]  # joint 3: pure translation along z
    res = K.omega_basis_3dof(J)
    assert res.kinds.tolist() == [0, 0, 1]
    assert res.pitches[2] == np.inf and res.eigenvalues[2] == 0 and res.dual_parts[2] == 0
    assert np.all(np.isfinite(res.eigenvalues)) and not np.isnan(res.twists).any()
    J2 = np.zeros((6, 3))
    J2[:3, 0] = [1, 0, 0]
    J2[:3, 1] = [1, 0, 0]
    J2[3:, 1] = [0, 1, 0]
    J2[3:, 0] = [0, 1, 0]
    J2[:3, 2] = [0, 0, 1]
    res = K.omega_basis_3dof(J2)  # joints 1 and 2 are the same screw: a self-motion
    assert K.KIND_SELF_MOTION in res.kinds.tolist()
    hb = K.h_basis_3dof(J)
    assert hb.pitches[-1] == np.inf and not hb.finite[-1]


def test_input_validation():
    with pytest.raises(ShapeError, match=r"\(\.\.\., 6, 3\)"):
        K.omega_basis_3dof(np.zeros((6, 2)))
    J = np.random.default_rng(0).standard_normal((4, 6, 3))
    J[2, 0, 0] = np.nan
    with pytest.raises(InputError, match=r"configuration \(2,\)"):
        K.omega_basis_3dof(J)
    J = np.random.default_rng(0).standard_normal((6, 3))
    J[:, 1] = 0
    with pytest.raises(InputError, match="column 1 is all zero"):
        K.h_basis_3dof(J)
    with pytest.raises(InputError, match="real numbers"):
        K.omega_basis_2dof([["a"] * 2] * 6)
    with pytest.raises(ValueError, match="rtol"):
        K.omega_basis_2dof(np.ones((6, 2)), rtol=2.0)


def test_batch_shapes_and_chunking():
    rng = np.random.default_rng(1)
    J = rng.standard_normal((3, 7000, 6, 3))  # 21000 rows: two chunks
    res = K.omega_basis_3dof(J)
    assert res.eigenvalues.shape == (3, 7000, 3) and res.twists.shape == (3, 7000, 6, 3)
    one = K.omega_basis_3dof(J[2, 6999])
    assert np.array_equal(one.eigenvalues, res.eigenvalues[2, 6999])


@pytest.mark.parametrize("n", [2, 3])
def test_loss_invariants_equal_the_dual_characteristic_polynomial(n):
    """Cauchy–Binet kernel vs the Faddeev–LeVerrier recursion in dual arithmetic (independent)."""
    from screwsym.dual import charpoly
    from screwsym.jacobians import metric

    rng = np.random.default_rng(n)
    Js = rng.standard_normal((5, 6, n))
    inv = (K.loss_invariants_3dof if n == 3 else K.loss_invariants_2dof)(Js)
    for i, J in enumerate(Js):
        cp = charpoly(metric(J))
        for k in range(1, n + 1):
            sign = (-1) ** k
            assert inv.real[i, k - 1] == pytest.approx(sign * cp.coeffs[k].re, rel=1e-12, abs=1e-12)
            assert inv.dual[i, k - 1] == pytest.approx(sign * cp.coeffs[k].du, rel=1e-12, abs=1e-12)
    # a rank-2 Jω: Re â3 = det g = 0 (one rotational DOF lost), Re â2 > 0
    if n == 3:
        J = family("rank", np.random.default_rng(0), 1, 3)[0]
        a = K.loss_invariants_3dof(J)
        assert abs(a.real[2]) <= 1e-28 and a.real[1] > 1e-3


def test_rps3_gain_measure():
    mech = get("3rps")
    sol = mech.solve_passive((1, 2 / 3, 3 / 4))
    assert abs(K.rps3_gain_measure([1, 2 / 3, 3 / 4], sol.phi)) > 0.1
    assert K.rps3_gain_measure([0.5] * 3, [0.0] * 3) == 0.0
    # the same value as the library's blocks
    _, Jeph, *_ = mech.jacobian_blocks((1, 2 / 3, 3 / 4), sol.phi)
    ref = np.linalg.det(Jeph) / np.prod(np.linalg.norm(Jeph, axis=1))
    assert K.rps3_gain_measure([1, 2 / 3, 3 / 4], sol.phi) == pytest.approx(ref, rel=1e-12)


# --------------------------------------------------------------------------- property tests


_entries = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False, width=64)


def _structured(draw_m, kind):
    """Symmetric matrices with exact repeats and zeros, the cases closed forms break on."""
    a = draw_m
    if kind == 1:  # a multiple of I plus a rank-one term
        v = a[0]
        return np.eye(3) * a[1, 1] + np.outer(v, v) * 1e-3
    if kind == 2:  # diagonal with a repeated entry
        return np.diag([a[0, 0], a[0, 0], a[1, 1]])
    if kind == 3:  # zero matrix plus one entry
        m = np.zeros((3, 3))
        m[0, 1] = m[1, 0] = a[0, 1]
        return m
    return (a + a.T) / 2


@settings(max_examples=300, deadline=None)
@given(arrays(np.float64, (3, 3), elements=_entries), st.integers(0, 3))
def test_eigh3_residual_and_orthonormality_property(a, kind):
    A = _structured(a, kind)
    out = eigh3(*(np.array([A[i, j]]) for i, j in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]))
    lam = np.array([x[0] for x in out[:3]])
    Q = np.stack([np.array([x[0] for x in out[3 + 3 * c : 6 + 3 * c]]) for c in range(3)], -1)
    scale = max(np.abs(A).max(), np.finfo(float).tiny)
    assert np.all(np.isfinite(lam)) and np.all(np.isfinite(Q))
    assert np.all(np.diff(lam) <= 8 * EPS * scale)  # decreasing
    assert np.abs(Q.T @ Q - np.eye(3)).max() <= 1e-13
    assert np.abs(A @ Q - Q * lam).max() <= 32 * EPS * scale


@settings(max_examples=200, deadline=None)
@given(_entries, _entries, _entries)
def test_eigh2_residual_property(a, b, d):
    A = np.array([[a, b], [b, d]])
    l0, l1, q00, q10, q01, q11 = eigh2(np.array([a]), np.array([b]), np.array([d]))
    Q = np.array([[q00[0], q01[0]], [q10[0], q11[0]]])
    lam = np.array([l0[0], l1[0]])
    scale = max(np.abs(A).max(), np.finfo(float).tiny)
    assert lam[0] >= lam[1]
    assert np.abs(Q.T @ Q - np.eye(2)).max() <= 1e-14
    assert np.abs(A @ Q - Q * lam).max() <= 16 * EPS * scale


# --------------------------------------------------------------------------- n DOF (eq. 13)


@pytest.mark.parametrize("n", [4, 5, 6, 7])
def test_omega_basis_ndof_against_mpmath_and_the_library(n):
    rng = np.random.default_rng([11, n])
    Js = rng.standard_normal((12, 6, n))
    Js[3] *= 1e4  # scaled
    res = K.omega_basis_ndof(Js)
    for i, J in enumerate(Js):
        lam, lam0, theta, _, _ = reference_omega(J)
        gn = lam[0]
        assert np.abs(res.eigenvalues[i] - np.where(np.arange(n) < 3, lam, 0.0)).max() <= C * EPS * gn
        Q = res.joint_rates[i]
        assert np.abs(Q.T @ Q - np.eye(n)).max() <= 1e-13
        for k in range(3):
            gap = min(abs(lam[k] - lam[j]) for j in range(n) if j != k)
            assert np.linalg.norm(_align(Q[:, k], theta[:, k]) - theta[:, k]) <= C * EPS * gn / gap * 4
            assert abs(res.dual_parts[i, k] - lam0[k]) <= C * EPS * np.abs(lam0).max() * (1 + 2 * gn / gap) * 4
        a = analyze(J)
        assert [int(x) for x in res.kinds[i]] == [
            {"screw": 0, "translation": 1, "self-motion": 2}[m.kind] for m in a.omega_basis
        ]
        ref = np.stack([np.concatenate([m.twist.re, m.twist.du]) for m in a.omega_basis], -1)
        assert np.abs(res.twists[i] - ref).max() <= 1e-9 * max(1.0, np.abs(J).max()) ** 2


def test_omega_basis_ndof_ur5_singular_and_rank_deficient_rows():
    arm = get("ur5")
    qs = [[0.1, -1.2, 1.4, -0.6, 1.1, 0.3], [0.1, -1.2, 0.0, -0.6, 1.1, 0.3], [0.1, -1.2, 1.4, -0.6, 0.0, 0.3]]
    Js = np.stack([to_array(arm.jacobian(q)) for q in qs])
    res = K.omega_basis_6dof(Js)
    assert (res.kinds[0] == [0, 0, 0, 1, 1, 1]).all()
    for r in (1, 2):  # elbow stretched, wrist aligned: a self-motion appears
        assert (res.kinds[r] == K.KIND_SELF_MOTION).sum() == 1
        k = int(np.flatnonzero(res.kinds[r] == K.KIND_SELF_MOTION)[0])
        assert np.abs(Js[r] @ res.joint_rates[r][:, k]).max() < 1e-12
    # a planar 4R arm: rank Jω = 1 < 3, the documented row-by-row fallback
    axes = [jacobians.revolute([0, 0, 1], [float(k), 0, 0]) for k in range(4)]
    Jp = to_array(jacobians.serial_jacobian(axes))
    rp = K.omega_basis_4dof(Jp)
    a = analyze(Jp)
    assert [int(x) for x in rp.kinds] == [
        {"screw": 0, "translation": 1, "self-motion": 2}[m.kind] for m in a.omega_basis
    ]
    with pytest.raises(ShapeError):
        K.omega_basis_6dof(np.zeros((6, 5)))


def _svd_jacobian(rng, n, sigma, jv_scale=1.0):
    """A (6, n) Jacobian whose Jω has the singular values ``sigma`` (random singular vectors)."""
    U = np.linalg.qr(rng.standard_normal((3, 3)))[0]
    V = np.linalg.qr(rng.standard_normal((n, 3)))[0]
    return np.concatenate([U @ np.diag(sigma) @ V.T, jv_scale * rng.standard_normal((3, n))])


@pytest.mark.parametrize("n", [4, 5, 6])
def test_omega_basis_ndof_decisions_near_the_thresholds_are_the_librarys(n):
    """Rows within a factor 2 of a threshold (rank, repeated eigenvalue, self-motion) take the
    policy's per-row route: their kinds and repeated flags are those of the library's
    per-point ``analyze``, whichever backend, with and without a reference magnitude."""
    rng = np.random.default_rng([5, n])
    rtol = 32 * n * EPS
    rows, scales = [], []
    for f in (0.5, 1.5, 3.0):  # σ3 at f·(rtol·ref_ω): below, within the margin, above it
        rows.append(_svd_jacobian(rng, n, [1.0, 0.6, 0.1]))
        scales.append((0.1 / (f * rtol), 0.0))
    for f in (0.5, 1.5, 3.0):  # a gap λ1 − λ2 at f·rtol·λ1
        s1 = np.sqrt(1.0 - f * rtol)
        rows.append(_svd_jacobian(rng, n, [1.0, s1, 0.3]))
        scales.append((0.0, 0.0))
    for f in (0.5, 1.5, 3.0):  # a translation |Jv θ| at f·(the self-motion tolerance)
        J = _svd_jacobian(rng, n, [1.0, 0.6, 0.3])
        Nb = np.linalg.svd(J[:3])[2][3:].T  # null space of Jω
        J[3:] = J[3:] - (J[3:] @ Nb[:, :1]) @ Nb[:, :1].T  # Jv kills the first null direction
        jv = np.linalg.norm(J[3:])
        J[3:] += (f * rtol * jv / 0.3) * rng.standard_normal((3, 1)) @ Nb[:, :1].T / np.sqrt(3)
        rows.append(J)
        scales.append((0.0, 0.0))
    code = {"screw": 0, "translation": 1, "self-motion": 2}
    kern = {4: K.omega_basis_4dof, 5: K.omega_basis_5dof, 6: K.omega_basis_6dof}[n]
    for J, sc in zip(rows, scales, strict=True):
        res = kern(J[None], reference=np.array(sc)[None])
        a = analyze(J, scale=sc)
        assert [int(x) for x in res.kinds[0]] == [code[m.kind] for m in a.omega_basis]
        assert [bool(x) for x in res.repeated[0]] == [bool(m.repeated) for m in a.omega_basis]
        sm = res.kinds[0] == K.KIND_SELF_MOTION
        assert np.abs(res.twists[0][:, sm]).max(initial=0.0) <= 1e-12 * max(1.0, sc[0])
        lam = [float(m.eigenvalue[0]) for m, kd in zip(a.omega_basis, res.kinds[0], strict=True) if kd == 0]
        assert np.allclose(res.eigenvalues[0][res.kinds[0] == K.KIND_SCREW], lam, rtol=1e-12, atol=0)


@settings(max_examples=60, deadline=None)
@given(st.integers(min_value=-230, max_value=230), st.integers(0, 2**32 - 1))
def test_kernels_are_scale_invariant_over_the_whole_range(e, seed):
    """J·2^e (exact in binary) gives λ·4^e, λ0·4^e, pitches·2^e and the same θ, up to a few ulps,
    from |J| ~ 1e-69 to 1e69: nothing under- or overflows inside the closed forms."""
    J = np.random.default_rng(seed).standard_normal((6, 3))
    s = 2.0**e
    a, b = K.omega_basis_3dof(J), K.omega_basis_3dof(J * s)
    assert np.allclose(b.eigenvalues, a.eigenvalues * s * s, rtol=64 * EPS, atol=0)
    assert np.allclose(b.dual_parts, a.dual_parts * s * s, rtol=1e-9, atol=1e-12 * np.abs(a.dual_parts).max() * s * s)
    assert np.allclose(b.joint_rates, a.joint_rates, atol=1e-12)
    ha, hb = K.h_basis_3dof(J), K.h_basis_3dof(J * s)
    assert np.allclose(hb.pitches, ha.pitches, rtol=1e-9, atol=1e-12 * np.abs(ha.pitches).max())


def test_kernel_errors_for_users():
    from screwsym.reference import kernel_errors

    for n in (2, 3, 6):
        e = kernel_errors(np.random.default_rng(n).standard_normal((6, n)))
        assert e["eigenvalues"] <= C and e["eigenvectors"] <= C and e["orthonormality"] <= 1e-13


# --------------------------------------------------------------------------- the two backends


def _degenerate_batch(rng, n):
    """Rows of every kind the policy distinguishes: regular, near-repeated, exactly repeated,
    rank-deficient Jω (pure translations), duplicated columns (self-motions), tiny and huge."""
    if n <= 3:
        rows = list(family("random", rng, 20, n)) + list(family("gap1e-12", rng, 5, n))
        rows += list(family("rank", rng, 5, n)) + list(family("triple", rng, 5, n))
        R = np.linalg.qr(rng.standard_normal((3, 3)))[0]
        rows.append(np.concatenate([R[:, :n], rng.standard_normal((3, n))]))  # repeated eigenvalues
    else:
        rows = list(rng.standard_normal((20, 6, n)))
        for _ in range(5):  # rank-2 Jω, and Jω with orthonormal rows (a triple eigenvalue)
            r = rng.standard_normal((6, n))
            r[:3] = rng.standard_normal((3, 2)) @ rng.standard_normal((2, n))
            rows.append(r)
            q = rng.standard_normal((6, n))
            q[:3] = np.linalg.qr(rng.standard_normal((n, 3)))[0].T
            rows.append(q)
    t = rng.standard_normal((6, n))
    t[:3, -1] = 0  # a pure translation
    rows.append(t)
    d = rng.standard_normal((6, n))
    d[:, -1] = d[:, 0]  # a self-motion
    rows.append(d)
    rows += [rows[0] * 2.0**-400, rows[1] * 1e140]
    still = rng.standard_normal((6, n))
    still[:3] = 0.0  # Jω = 0 (pure translations): g = 0, which the lanes flag for eigh3 itself
    rows.append(still)
    return np.stack(rows)


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_backends_agree(n):
    """numba and NumPy kernels: identical kinds, repeated flags, finite flags and the same values
    to a few ε (relative to each configuration's scale) on random and degenerate batches."""
    pytest.importorskip("numba")
    rng = np.random.default_rng([21, n])
    Js = _degenerate_batch(rng, n)
    # the degenerate rows straddle the compiled kernels' block boundary (64), and the batch takes
    # the parallel driver; the serial driver (small batches) is compared below
    Js = np.concatenate([rng.standard_normal((61, 6, n)), Js, rng.standard_normal((5000, 6, n))])
    scale = np.abs(Js).reshape(len(Js), -1).max(axis=1)
    kern = {2: K.omega_basis_2dof, 3: K.omega_basis_3dof, 4: K.omega_basis_4dof, 5: K.omega_basis_5dof}
    kern = kern.get(n, K.omega_basis_6dof)
    a, b = kern(Js, backend="numpy"), kern(Js, backend="numba")
    assert np.array_equal(a.kinds, b.kinds) and np.array_equal(a.repeated, b.repeated)
    assert (a.kinds != K.KIND_SCREW).any() and a.repeated.any()  # the batch has degenerate rows
    assert np.array_equal(np.isinf(a.pitches), np.isinf(b.pitches))
    # eigenvalues are well conditioned; eigenvectors, dual parts and twists within ε·‖g‖/gap
    lam = a.eigenvalues[:, : min(n, 3)]
    if n > 3:  # the screws' eigenvectors are conditioned by their gap to the null space (λ = 0) too
        lam = np.concatenate([lam, np.zeros((len(lam), 1))], axis=1)
    gap = 1.0
    if n > 1:  # relative gaps (1 where g = 0: Jω = 0, every mode a translation)
        top = lam[:, 0]
        gaps = np.abs(np.diff(lam, axis=1)).min(axis=1, initial=np.inf)
        gap = np.divide(gaps, top, out=np.ones_like(top), where=top > 0)
    cond = 1.0 + 1.0 / np.maximum(gap, 1e-300)
    s2 = scale**2
    assert (np.abs(a.eigenvalues - b.eigenvalues).max(axis=1) <= 16 * EPS * s2 * n).all()
    for x, y, s in ((a.dual_parts, b.dual_parts, s2), (a.twists, b.twists, scale), (a.joint_rates, b.joint_rates, 1)):
        d = np.abs(x - y).reshape(len(Js), -1).max(axis=1)
        assert (d <= 64 * EPS * n * s * cond).all()
    if n <= 3:
        hk = K.h_basis_3dof if n == 3 else K.h_basis_2dof
        ha, hb = hk(Js, backend="numpy"), hk(Js, backend="numba")
        assert np.array_equal(ha.kinds, hb.kinds) and np.array_equal(ha.finite, hb.finite)
        f = ha.finite
        assert np.array_equal(ha.pitches[~f], hb.pitches[~f])
        assert np.abs(ha.pitches[f] - hb.pitches[f]).max() <= 1e-9 * max(1.0, np.abs(ha.pitches[f]).max())
    # the serial driver (a batch below the parallel threshold) gives the parallel driver's rows
    small = Js[: 61 + 130]
    c = kern(small, backend="numba")
    for x, y in zip(c, b, strict=True):
        assert np.array_equal(x, y[: len(small)], equal_nan=x.dtype.kind == "f")


def test_eigen_lanes_and_backends_bit_identical():
    """The compiled eigen-solver on SIMD lanes equals the scalar one bit for bit, and (no libm
    call in it: the cubic's root is a polynomial and Newton steps) the NumPy one too, on random,
    repeated-root and badly scaled matrices (zero, subnormal, at the ends of the exact range)."""
    numba = pytest.importorskip("numba")
    from screwsym_kernels import _eigen

    from screwsym_runtime import eigen_numba as ce

    @numba.njit
    def eigh3_lanes(buf, m):  # (the lanes form is inlined into compiled callers only)
        ce.eigh3_lanes_all(buf, m, 0, 6)

    rng = np.random.default_rng(44)
    A = rng.standard_normal((250, 3, 3))
    A = A + A.transpose(0, 2, 1)
    R = np.linalg.qr(rng.standard_normal((3, 3)))[0]
    special = [np.zeros((3, 3)), np.eye(3), np.diag([1.0, 1.0, 1 + 1e-15]), R @ np.diag([2.0, 2.0, -1.0]) @ R.T]
    special += [np.full((3, 3), 1e-310), A[0] * 1e300, A[1] * 2.0**-1021, A[2] * 2.0**1021]
    A = np.concatenate([A, np.stack(special)])
    up = np.stack([A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 1, 1], A[:, 1, 2], A[:, 2, 2]])
    n = ce.BLOCK
    for start in range(0, len(A), n):
        m = min(n, len(A) - start)
        buf = np.full(18 * n, np.nan)
        buf[: 6 * n].reshape(6, n)[:, :m] = up[:, start : start + m]
        eigh3_lanes(buf, m)
        for i in range(m):
            lanes = buf[6 * n + i : 18 * n : n]
            scalar = np.array(ce.eigh3(*up[:, start + i]))
            assert np.array_equal(lanes, scalar, equal_nan=True), start + i
    scalar = np.array([ce.eigh3(*u) for u in up.T]).T
    vector = np.array(_eigen.eigh3(*up))
    assert np.array_equal(scalar, vector, equal_nan=True)


def _mp_axis(J, theta):
    """The mpmath twist ``J θ`` (50 digits) of a ``(6, n)`` float J and mpmath θ: its axis direction
    ``ω/|ω|`` and point ``ω×v/|ω|²`` (NaN for ω = 0), and the twist, as floats."""
    with mpmath.workdps(50):
        n = J.shape[1]
        tw = [mpmath.fsum(mpmath.mpf(float(J[i, j])) * theta[j] for j in range(n)) for i in range(6)]
        w, v = tw[:3], tw[3:]
        ww = mpmath.fsum(x * x for x in w)
        if ww == 0:
            return np.full(3, np.nan), np.full(3, np.nan), np.array([float(x) for x in tw])
        c = [w[1] * v[2] - w[2] * v[1], w[2] * v[0] - w[0] * v[2], w[0] * v[1] - w[1] * v[0]]
        d = [float(x / mpmath.sqrt(ww)) for x in w]
        return np.array(d), np.array([float(x / ww) for x in c]), np.array([float(x) for x in tw])


def _check_screw_axes(h, r, J, c, theta):
    """Screw c of row r of an HBasis against the mpmath axis of ``J θ`` (θ: mpmath, either sign)."""
    t = h.joint_rates[r][:, c]
    s = 1 if sum(float(x) * y for x, y in zip(theta, t, strict=True)) >= 0 else -1
    d, p, tw = _mp_axis(J, [s * x for x in theta])
    assert np.abs(h.directions[r][:, c] - d).max() <= 1e-12, (r, c)
    assert np.abs(h.points[r][:, c] - p).max() <= 1e-12 * max(1.0, np.abs(p).max()), (r, c)
    # the twist J θ itself: to round-off, or a few units of the last subnormal place
    assert np.abs(h.twists[r][:, c] - tw).max() <= 1e-12 * np.abs(tw).max() + 4 * 2.0**-1074, (r, c)


def _check_other_screws(h, r, Jr, keep, kinds):
    """Row r of an HBasis whose screws are those of the columns ``keep`` (the rest of the columns
    counted translations or self-motions, ``kinds``): the pitches, θ and axes of the mpmath pencil."""
    m = len(keep)
    assert h.kinds[r].tolist() == [K.KIND_SCREW] * m + kinds
    pitches, thetas = pencil_of_columns(Jr, keep)
    assert np.abs(h.pitches[r][:m] - pitches).max() <= 1e-9 * max(1.0, np.abs(pitches).max())
    for c, theta in enumerate(thetas):
        t, u = h.joint_rates[r][:, c], np.array([float(x) for x in theta])
        assert min(np.abs(t - u).max(), np.abs(t + u).max()) <= 1e-9, (r, c)
        _check_screw_axes(h, r, Jr, c, theta)


@pytest.mark.parametrize("n", [2, 3])
def test_h_basis_column_with_subnormal_largest_entry(n):
    """A column whose largest entry is subnormal (or 2**-600 of the others', row 68): its
    power-of-two scale 2**-e overflows. The column is far below rtol of the others, so the policy,
    deciding on J itself as the library does, counts it a self-motion (the closed form once
    decided the rank on the column-scaled J instead and called it a screw); the other screws are
    the mpmath pencil's of the other columns, finite. (It once gave the compiled kernel inf
    entries, and its degenerate route sent a NaN matrix to NumPy's SVD, which never returned: a
    hang ends this run with a traceback instead.)"""
    import faulthandler

    faulthandler.dump_traceback_later(900, exit=True)
    try:
        rng = np.random.default_rng([77, n])
        J = rng.standard_normal((70, 6, n))  # 70 rows: past the compiled lanes' block of 64
        # largest entries in [1/2, 1): the kernels' power-of-two row scale is 1 (a scale below 1
        # rounds subnormal entries, an absolute error below 2**-1074 of the configuration's scale)
        J = J * np.ldexp(1.0, -np.frexp(np.abs(J).max(axis=(1, 2)))[1])[:, None, None]
        J[64, :, 0] *= 1e-310
        J[65, :, 1] *= 2.0**-1060
        J[66, :, n - 1] *= 2.0**-1070
        J[68, :, 0] *= 2.0**-600  # normal entries, twists ≈ 1e-181
        if n == 3:  # and a pure translation: the degenerate route (n = 2: Jω would be below 1e-150)
            J[67, :, 0] *= 2.0**-1060
            J[67, :3, 2] = 0.0
        kern = K.h_basis_3dof if n == 3 else K.h_basis_2dof
        h = kern(J)
        assert np.isfinite(h.joint_rates).all() and np.isfinite(h.directions).all()
        assert np.allclose(np.linalg.norm(h.joint_rates, axis=-2), 1.0, rtol=0, atol=1e-14)
        screw = h.kinds != K.KIND_SELF_MOTION
        assert np.allclose(np.linalg.norm(h.directions, axis=-2)[screw], 1.0, rtol=0, atol=1e-14)
        names = {"screw": K.KIND_SCREW, "translation": K.KIND_TRANSLATION, "self-motion": K.KIND_SELF_MOTION}
        for r, j in ((64, 0), (65, 1), (66, n - 1), (68, 0)):
            with warnings.catch_warnings():  # the library's decisions, without a warning
                warnings.simplefilter("error")
                lib = analyze(J[r]).h_basis
            assert [names[s.kind] for s in lib] == [K.KIND_SCREW] * (n - 1) + [K.KIND_SELF_MOTION]
            _check_other_screws(h, r, J[r], [i for i in range(n) if i != j], [K.KIND_SELF_MOTION])
            t = h.joint_rates[r][:, n - 1]  # the self-motion: the column's own joint
            assert np.allclose(np.abs(t), np.eye(n)[j], rtol=0, atol=1e-15)
            assert h.pitches[r][n - 1] == np.inf and np.isnan(h.points[r][:, n - 1]).all()
        if n == 3:  # the degenerate row (finite above): the NumPy route's decisions and pitches
            h2 = kern(J[67], backend="numpy")
            assert np.array_equal(h.kinds[67], h2.kinds) and (h2.kinds == K.KIND_TRANSLATION).any()
            assert np.array_equal(h.pitches[67], h2.pitches)
    finally:
        faulthandler.cancel_dump_traceback_later()


@pytest.mark.parametrize("n", [2, 3])
def test_h_basis_beside_a_translation_with_a_tiny_twist(n):
    """The last column a pure translation whose twist is below 1e-160 (the per-row route): row 0,
    uncoupled (v ⊥ range Jω) with all of Jv that small, a translation; row 1, its Jv 2**-600 of
    the others', a self-motion (the policy's and the library's decisions both). Its column's scale
    2**600 used to make |θ| of the other screws underflow (a wrong unit θ, or 0/0: NaN); they are
    the mpmath pencil's of the other columns, their axes those of the mpmath twist Jθ."""
    from screwsym import analyze

    rng = np.random.default_rng([80, n])
    J = rng.standard_normal((2, 6, n))
    J = J * np.ldexp(1.0, -np.frexp(np.abs(J).max(axis=(1, 2)))[1])[:, None, None]
    J[:, :3, n - 1] = 0.0
    w = J[0, :3, : n - 1]
    J[0, 3:, n - 1] = np.cross(w[:, 0], w[:, 1] if n == 3 else rng.standard_normal(3))
    J[0, 3:] *= 2.0**-535  # the translation's twist ≈ 1e-161
    J[1, 3:, n - 1] *= 2.0**-600
    kern = K.h_basis_3dof if n == 3 else K.h_basis_2dof
    h = kern(J)
    names = {"screw": K.KIND_SCREW, "translation": K.KIND_TRANSLATION, "self-motion": K.KIND_SELF_MOTION}
    for r, last in ((0, K.KIND_TRANSLATION), (1, K.KIND_SELF_MOTION)):
        # the library's decisions (without a warning: tests/test_principal.py checks its values)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            lib = analyze(J[r]).h_basis
        assert [names[s.kind] for s in lib] == [K.KIND_SCREW] * (n - 1) + [last]
        assert np.isfinite(h.joint_rates[r]).all() and np.isfinite(h.directions[r]).all()
        assert np.allclose(np.linalg.norm(h.joint_rates[r], axis=0), 1.0, rtol=0, atol=1e-14)
        _check_other_screws(h, r, J[r], list(range(n - 1)), [last])
        assert h.pitches[r][n - 1] == np.inf
        t = h.joint_rates[r][:, n - 1]
        assert np.array_equal(np.abs(t), np.eye(n)[n - 1])
        if last == K.KIND_TRANSLATION:  # along Jv of the last column
            v = J[r][3:, n - 1] * t[n - 1]
            with mpmath.workdps(50):
                nv = mpmath.sqrt(mpmath.fsum(mpmath.mpf(float(x)) ** 2 for x in v))
                d = np.array([float(mpmath.mpf(float(x)) / nv) for x in v])
            assert np.abs(h.directions[r][:, n - 1] - d).max() <= 1e-15
        else:
            assert (h.directions[r][:, n - 1] == 0).all()
        assert np.isnan(h.points[r][:, n - 1]).all()


@pytest.mark.parametrize("n", [2, 3, 6])
def test_tiny_rotational_part_is_refused_not_nan(n):
    """Jω below 1e-150 of the configuration's largest entry (not zero): |Jωθ|² would underflow and
    the pitches come out NaN; every kernel, both backends, and the library refuse it, naming it."""
    from screwsym import errors

    rng = np.random.default_rng([9, n])
    J = rng.standard_normal((4, 6, n))
    J[2, :3] *= 2.0**-520
    kernels = [K.omega_basis_ndof] + ([K.h_basis_3dof if n == 3 else K.h_basis_2dof] if n <= 3 else [])
    backends = ["numpy"] + (["numba"] if importlib.util.find_spec("numba") else [])
    for kern in kernels:
        msgs = set()
        for b in backends:
            with pytest.raises(InputError, match="rotational part") as exc:
                kern(J, backend=b)
            msgs.add(str(exc.value))
        assert len(msgs) == 1 and "(2,)" in msgs.pop()
    with pytest.raises(errors.InputError, match="rotational part"):
        analyze(J[2])
    J[2, :3] = 0.0  # a zero Jω is accepted: rank(Jv) translations, the rest self-motions
    for kern in kernels:
        for b in backends:
            r = kern(J, backend=b)
            assert (r.kinds[2] != K.KIND_SCREW).all() and (r.kinds[2] == K.KIND_TRANSLATION).sum() == min(n, 3)


def test_out_buffers_and_backend_argument():
    rng = np.random.default_rng(3)
    J = rng.standard_normal((10, 6, 3))
    first = K.omega_basis_3dof(J)
    out = K.omega_basis_3dof(J * 2.0, out=first)
    assert out is first
    assert np.allclose(out.eigenvalues, 4 * K.omega_basis_3dof(J, backend="numpy").eigenvalues, rtol=1e-13)
    with pytest.raises(ValueError, match="backend"):
        K.omega_basis_3dof(J, backend="cuda")
    with pytest.raises(InputError, match="out"):
        K.h_basis_3dof(J, out=first)


@pytest.mark.parametrize("n", [4, 6])
def test_ndof_backends_raise_the_same_errors_and_fill_out(n):
    """The compiled n-DOF kernel raises the NumPy kernel's own errors and writes into ``out=``."""
    pytest.importorskip("numba")
    kern = {4: K.omega_basis_4dof, 6: K.omega_basis_6dof}[n]
    J = np.random.default_rng([8, n]).standard_normal((5, 6, n))
    for k, (i, j, x) in enumerate([(1, 1, np.nan), (1, 1, 1e200), (slice(None), 2, 0.0)]):
        X = J.copy()
        X[3 - k, i, j] = x
        msgs = []
        for b in ("numpy", "numba"):
            with pytest.raises(InputError) as exc:
                kern(X, backend=b)
            msgs.append(str(exc.value))
        assert msgs[0] == msgs[1] and f"({3 - k},)" in msgs[0]
    out = kern(J, backend="numba")
    assert kern(2.0 * J, backend="numba", out=out) is out
    ref = kern(J, backend="numpy")
    assert np.array_equal(out.kinds, ref.kinds)
    assert np.allclose(out.eigenvalues, 4 * ref.eigenvalues, rtol=1e-12, atol=1e-12 * ref.eigenvalues.max())
