"""The Jacobi rotation of the compiled singular-g route (``screwsym_runtime.jacobi_numba``):
its SVD and its symmetric 2 × 2 eigen-solve against mpmath at 50 digits on the same doubles.

The route's decisions rest on two accuracy claims, checked here: the small singular values come
out to a small *relative* error (one-sided Jacobi: rank-deficient and graded matrices included),
so the policy's rank and self-motion thresholds (a few tens of eps of σ₁) are resolved; and the
least eigenvalue of a Gram matrix taken as σ_min² is within the error the policy's gate allows
for (``policy.EIGEN_ERROR · eps · trace``).
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

numba = pytest.importorskip("numba")

from screwsym_runtime import jacobi_numba, policy  # noqa: E402

EPS = policy.EPS


def _svd(M):
    """The compiled SVD of ``M`` (m × n, m ≤ 6, n ≤ 3): (singular values, V, A V)."""
    m, n = M.shape
    A = np.zeros((6, 3))
    A[:m, :n] = M
    V = np.zeros((3, 3))
    s = np.zeros(3)
    assert jacobi_numba.svd(A, np.int64(m), np.int64(n), V, s)
    return s[:n].copy(), V[:n, :n].copy(), A[:m, :n].copy()


def _sigma_mp(M):
    with mpmath.workdps(50):
        return [float(x) for x in mpmath.svd_r(mpmath.matrix(M.tolist()), compute_uv=False)]


def _matrices(rng):
    """Random, rank-deficient (exactly and to round-off) and graded matrices of the route's sizes."""
    out = []
    for m, n in [(3, 3), (3, 2), (6, 3), (6, 2), (3, 1)]:
        for _ in range(30):
            M = rng.standard_normal((m, n))
            out.append(M)
            if n > 1:
                R = M.copy()
                R[:, -1] = 0.0  # an exact null direction
                out.append(R @ rng.standard_normal((n, n)))  # mixed: no zero column
                out.append(M * np.geomspace(1.0, 1e-12, n))  # graded columns
                D = M.copy()
                D[:, -1] = D[:, 0] * 0.5 + D[:, -1] * 1e-15  # a singular value at the round-off level
                out.append(D)
    return out


def test_svd_singular_values_to_a_relative_accuracy_and_orthogonal_factors():
    rng = np.random.default_rng(3)
    tighter = 0
    for M in _matrices(rng):
        m, n = M.shape
        s, V, AV = _svd(M)
        ref = _sigma_mp(M)
        kappa = np.linalg.cond(M / np.linalg.norm(M, axis=0))  # of the column-equilibrated M
        assert list(s) == sorted(s, reverse=True)
        for a, b in zip(s, ref, strict=True):
            # absolute: a few eps of σ₁ (what the rank rule needs); relative, eps times the
            # condition of the column-equilibrated matrix (Demmel–Veselić: graded columns keep
            # their small singular values)
            assert abs(a - b) <= 16 * m * EPS * ref[0]
            assert abs(a - b) <= 16 * m * EPS * kappa * b or kappa * b >= ref[0]
            tighter += kappa * b < 1e-6 * ref[0]
        assert np.abs(V.T @ V - np.eye(n)).max() <= 16 * EPS
        assert np.abs(M @ V - AV).max() <= 16 * EPS * ref[0]
        G = AV.T @ AV  # orthogonal columns: off-diagonal at the round-off level of the norms
        off = np.abs(G - np.diag(np.diag(G)))
        assert (off <= 16 * EPS * np.sqrt(np.outer(np.diag(G), np.diag(G))) + 1e-300).all()
    assert tighter > 50  # the relative bound is exercised far below the absolute one


def test_svd_resolves_the_policys_rank_threshold():
    """σ₂ = 10·rtol·σ₁ and σ₃ = rtol·σ₁/10 (rtol the default for 3 joints) on either side of the
    rank tolerance by the policy's margin, as mpmath has them, whatever the orientation."""
    rng = np.random.default_rng(4)
    rtol = policy.default_rtol(3)
    for _ in range(50):
        U, _ = np.linalg.qr(rng.standard_normal((3, 3)))
        W, _ = np.linalg.qr(rng.standard_normal((3, 3)))
        M = U @ np.diag([1.0, 10 * rtol, rtol / 10]) @ W.T
        s, _, _ = _svd(M)
        ref = _sigma_mp(M)
        tol = policy.rank_tolerance(s[0], rtol)
        assert s[1] > policy.MARGIN * tol and s[2] * policy.MARGIN <= tol
        assert abs(s[1] - ref[1]) <= 0.01 * ref[1]


@numba.njit
def _eigh2(a, b, d):
    return jacobi_numba.eigh2(a, b, d)


def test_eigh2_against_mpmath():
    rng = np.random.default_rng(5)
    cases = [rng.standard_normal(3) * 10.0 ** rng.integers(-8, 8) for _ in range(300)]
    cases += [
        np.array([1.0, 1e-20, 1.0]),
        np.array([1.0, 0.0, 2.0]),
        np.array([2.0, 0.0, 1.0]),
        np.array([1.0, 1.0, 1.0]),
    ]
    for a, b, d in cases:
        l0, l1, q00, q10, q01, q11 = _eigh2(a, b, d)
        with mpmath.workdps(50):
            E, _ = mpmath.eigsy(mpmath.matrix([[a, b], [b, d]]))
            ref = sorted((float(x) for x in E), reverse=True)
        nrm = max(abs(a), abs(b), abs(d))
        assert l0 >= l1
        assert abs(l0 - ref[0]) <= 4 * EPS * nrm and abs(l1 - ref[1]) <= 4 * EPS * nrm
        Q = np.array([[q00, q01], [q10, q11]])
        assert np.abs(Q.T @ Q - np.eye(2)).max() <= 4 * EPS
        M = np.array([[a, b], [b, d]])
        assert np.abs(M @ Q - Q * np.array([l0, l1])).max() <= 8 * EPS * nrm


def test_least_gram_eigenvalue_within_the_gates_allowance():
    """σ_min(P)² from the SVD (the route's least eigenvalue of PᵀP, P = Jv N) is within
    ``EIGEN_ERROR · eps · tr(PᵀP)`` of the exact value: the error ``policy.translation_lower_bound``
    takes off before the gate."""
    rng = np.random.default_rng(6)
    for k in range(200):
        P = rng.standard_normal((3, 2)) * np.array([1.0, 10.0 ** -(k % 9)])
        s, _, _ = _svd(P)
        with mpmath.workdps(50):
            Pm = mpmath.matrix(P.tolist())
            E, _ = mpmath.eigsy(Pm.T * Pm)
            lam = min(E)
        trace = float((P * P).sum())
        assert abs(s[1] ** 2 - float(lam)) <= policy.EIGEN_ERROR * EPS * trace
