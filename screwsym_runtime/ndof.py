"""The n-DOF ω-basis route (n > 3, paper eq. 13), hand-written; the generated ``omega_ndof``
module supplies ``M = JωJωᵀ`` per n (its ``_m_n``) and calls :func:`omega_basis_any`.

Hand-written (``screwsym_runtime``); NumPy only (the derived eigen-solvers from ``screwsym_kernels._eigen``).
The non-zero eigenvalues of g are those of the 3 × 3 ``M``, ``θ = Jωᵀu/√μ``, and the null
space of Jω is completed by a Householder QR; rows the policy does not let through (rank
below 3, repeated eigenvalues, a self-motion) take ``runtime.omega_rows``.

The closed form decides nothing near a threshold: a row takes it only when every decision
holds with the policy's margin :data:`MARGIN` (``σ3 > 2·rtol·max(σ1, ref_ω)``, eigenvalue gaps
``> 2·rtol·μ1``, no self-motion by :func:`policy.translation_gate`, and ``σ3/σ1 >``
``CLOSED_FORM_RATIO``), far beyond the closed form's round-off, so its decisions (rank 3,
distinct eigenvalues, translations) are the policy's on LAPACK's singular values too. Every
other row takes the policy's per-row route. The compiled twin (``omega_ndof_numba``) applies the
same gates to the same quantities: both backends route the same rows the same way.
"""

import numpy as np

from .policy import MARGIN, cluster_tolerance, rank_tolerance, translation_gate, translation_lower_bound
from .runtime import (
    CHUNK,
    KIND_SCREW,
    KIND_TRANSLATION,
    OmegaBasis,
    ShapeError,
    canonical_sign,
    check_columns,
    closed_form_ok,
    components,
    jacobian_batch,
    omega_rows,
    resolve_rtol,
)

__all__ = ["omega_basis_any", "MARGIN"]


def _m_any(X):
    W = X[:3]
    M = np.einsum("ijk,ljk->ilk", W, W)
    return (M[0, 0], M[0, 1], M[0, 2], M[1, 1], M[1, 2], M[2, 2]), (W * W).sum(axis=0).max(axis=0)


def omega_basis_any(jacobian, rtol, reference, n, mfun=_m_any):
    """The ω-basis of ``(..., 6, n)`` Jacobians, n ≥ 4, with ``mfun`` giving M = JωJωᵀ per chunk."""
    if n < 4:
        raise ShapeError(f"jacobian: the n-DOF kernel is for n ≥ 4 columns, got {n}")
    J, e, batch, ref = jacobian_batch("jacobian", jacobian, n, reference)
    rtol = resolve_rtol(rtol, n)
    N = J.shape[0]
    lam = np.zeros((N, n))
    lam0 = np.zeros((N, n))
    pitch = np.full((N, n), np.inf)
    theta = np.empty((N, n, n))
    twist = np.zeros((N, 6, n))
    kinds = np.empty((N, n), dtype=np.int8)
    repeated = np.zeros((N, n), dtype=bool)
    for start in range(0, N, CHUNK):
        s = slice(start, start + CHUNK)
        X = components(J[s])
        check_columns("jacobian", X, start, batch)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            _chunk(J[s], X, n, rtol, ref[s], mfun, lam[s], lam0[s], pitch[s], theta[s], twist[s], kinds[s], repeated[s])
    # undo the power-of-two scaling of each configuration (exact)
    return OmegaBasis(
        np.ldexp(lam, 2 * e[:, None]).reshape(batch + (n,)),
        np.ldexp(lam0, 2 * e[:, None]).reshape(batch + (n,)),
        pitch.reshape(batch + (n,)),
        theta.reshape(batch + (n, n)),
        np.ldexp(twist, e[:, None, None]).reshape(batch + (6, n)),
        kinds.reshape(batch + (n,)),
        repeated.reshape(batch + (n,)),
    )


def _translations(T):
    """Eigenvalues (K, m) and eigenvectors (columns, decreasing eigenvalues) of a stack ``T``
    (K, m, m), closed forms for m ≤ 3."""
    from screwsym_kernels._eigen import eigh2, eigh3  # the derived closed forms (generated)

    m = T.shape[-1]
    if m == 1:
        return T[:, :, 0], np.ones((len(T), 1, 1))
    if m == 2:
        o = eigh2(T[:, 0, 0], T[:, 0, 1], T[:, 1, 1])
        return np.stack(o[:2], -1), np.stack([np.stack(o[2:4], -1), np.stack(o[4:6], -1)], -1)
    if m == 3:
        o = eigh3(T[:, 0, 0], T[:, 0, 1], T[:, 0, 2], T[:, 1, 1], T[:, 1, 2], T[:, 2, 2])
        return np.stack(o[:3], -1), np.stack([np.stack(o[3 + 3 * c : 6 + 3 * c], -1) for c in range(3)], -1)
    w, q = np.linalg.eigh(T)
    return w[:, ::-1], q[:, :, ::-1]


def _closed_form(J, i, mu, U, n, rtol, ref):
    """The closed form on the rows ``i`` past gate 1; returns the rows past gates 2 and 3, their θ and twists."""
    if not len(i):
        return i, None, None
    Jw, Jv = J[i, :3, :], J[i, 3:, :]
    Th = (Jw.transpose(0, 2, 1) @ U[i]) / np.sqrt(mu[i])[:, None, :]  # θ = Jωᵀu/√μ, (K, n, 3)
    # gate 2: rank 3 from the singular values σ = |Jωθ| (with the margin), resolved by the closed form
    W = Jw @ Th
    sv = np.sqrt((W * W).sum(axis=1))
    ok = (sv[:, 2] > MARGIN * rank_tolerance(sv[:, 0], rtol, ref[i, 0])) & closed_form_ok(sv[:, 2], sv[:, 0])
    i, Jw, Jv, Th, sv = i[ok], Jw[ok], Jv[ok], Th[ok], sv[ok]
    if not len(i):
        return i, None, None
    # the null space of Jω: complete the orthonormal θ1..θ3 (Householder QR)
    Nb = np.linalg.qr(Th, mode="complete")[0][:, :, 3:]  # (K, n, n − 3)
    B = Jv @ Nb  # translations Jv N (3 × (n − 3))
    BB = B.transpose(0, 2, 1) @ B
    lam_b, Y = _translations(BB)
    Th = np.concatenate([Th, Nb @ Y], axis=-1)  # (K, n, n)
    sg = canonical_sign(*[Th[:, r, :] for r in range(n)])
    Th = Th * sg[:, None, :]
    V = J[i] @ Th  # twists Ĵθ; every value follows from them
    # gate 3: certainly no self-motion (the policy's gate, on a lower bound of σ_min(Jv N))
    jv_norm = np.sqrt((Jv * Jv).sum(axis=(1, 2)))
    trace = np.trace(BB, axis1=1, axis2=2)
    low = translation_lower_bound(lam_b.min(axis=1), trace, jv_norm, sv[:, 0], sv[:, 2])
    ok = translation_gate(sv[:, 2], sv[:, 0], low, jv_norm, ref[i, 0], ref[i, 1], n, rtol)
    return i[ok], Th[ok], V[ok]


def _chunk(J, X, n, rtol, ref, mfun, lam, lam0, pitch, theta, twist, kinds, repeated):
    from screwsym_kernels._eigen import eigh3  # the derived closed form (generated)

    (m00, m01, m02, m11, m12, m22), _ = mfun(X)
    ev = eigh3(m00, m01, m02, m11, m12, m22)
    mu = np.stack(ev[:3], -1)  # (K, 3) decreasing: the non-zero eigenvalues of g
    U = np.stack([np.stack(ev[3 + 3 * c : 6 + 3 * c], -1) for c in range(3)], -1)  # (K, 3, 3)
    # gate 1: distinct eigenvalues (with the margin), μ3 > 0
    fast = ((mu[:, :-1] - mu[:, 1:]) > MARGIN * cluster_tolerance(mu[:, :1], rtol)).all(axis=1) & (mu[:, 2] > 0)
    i, Th, V = _closed_form(J, np.flatnonzero(fast), mu, U, n, rtol, ref)
    rest = np.ones(len(J), dtype=bool)
    rest[i] = False
    if rest.any():
        # rank below 3, repeated eigenvalues, self-motions, or near a threshold: the policy's per-row route
        r = np.flatnonzero(rest)
        out = omega_rows(J[r], rtol, ref[r])
        lam[r], lam0[r], pitch[r], theta[r], twist[r], kinds[r], repeated[r] = out
    if not len(i):
        return
    ww = (V[:, :3] * V[:, :3]).sum(axis=1)
    dual = 2.0 * (V[:, :3] * V[:, 3:]).sum(axis=1)  # λ0 = θᵀg0θ = 2 (Jωθ)·(Jvθ)
    lam[i] = ww
    lam0[i] = dual
    pitch[i, :3] = dual[:, :3] / (2.0 * ww[:, :3])
    pitch[i, 3:] = np.inf
    theta[i] = Th
    twist[i] = V
    kinds[i, :3] = KIND_SCREW
    kinds[i, 3:] = KIND_TRANSLATION
    repeated[i, :3] = False
    repeated[i, 3:] = n - 3 > 1
