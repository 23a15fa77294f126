# Copied verbatim by derivations.build from derivations/runtime/_ndof.py.
# Do not edit by hand: edit the source and run `make generate`.
"""The n-DOF ω-basis route (n > 3, paper eq. 13), hand-written; the generated ``omega_ndof``
module supplies ``M = JωJωᵀ`` per n (its ``_m_n``) and calls :func:`omega_basis_any`.

Copied verbatim by ``derivations.build`` into ``screwsym_kernels/_ndof.py``; NumPy only.
The non-zero eigenvalues of g are those of the 3 × 3 ``M``, ``θ = Jωᵀu/√μ``, and the null
space of Jω is completed by a Householder QR; rows the policy does not let through (rank
below 3, repeated eigenvalues) take ``_runtime.omega_rows``.
"""

import numpy as np

from ._eigen import eigh2, eigh3
from ._policy import cluster_tolerance, rank_tolerance, self_motion_tolerance
from ._runtime import (
    CHUNK,
    KIND_SCREW,
    KIND_SELF_MOTION,
    KIND_TRANSLATION,
    OmegaBasis,
    ShapeError,
    canonical_sign,
    check_columns,
    components,
    jacobian_batch,
    omega_rows,
    resolve_rtol,
)

__all__ = ["omega_basis_any"]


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


def _chunk(J, X, n, rtol, ref, mfun, lam, lam0, pitch, theta, twist, kinds, repeated):
    (m00, m01, m02, m11, m12, m22), _ = mfun(X)
    ev = eigh3(m00, m01, m02, m11, m12, m22)
    mu = np.stack(ev[:3], -1)  # (K, 3) decreasing: the non-zero eigenvalues of g
    U = np.stack([np.stack(ev[3 + 3 * c : 6 + 3 * c], -1) for c in range(3)], -1)  # (K, 3, 3)
    # the policy: rank from the singular values of Jω (LAPACK, not √μ), distinct eigenvalues
    sv = np.linalg.svd(J[:, :3, :], compute_uv=False)
    full = sv[:, 2] > rank_tolerance(sv[:, 0], rtol, ref[:, 0])
    full &= ((mu[:, :-1] - mu[:, 1:]) > cluster_tolerance(mu[:, :1], rtol)).all(axis=1)
    if not full.all():
        i = np.flatnonzero(~full)
        out = omega_rows(J[i], rtol, ref[i])
        lam[i], lam0[i], pitch[i], theta[i], twist[i], kinds[i], repeated[i] = out
    i = np.flatnonzero(full)
    if not len(i):
        return
    Jw, Jv = J[i, :3, :], J[i, 3:, :]
    mu, U, sv = mu[i], U[i], sv[i]
    Th = (Jw.transpose(0, 2, 1) @ U) / np.sqrt(mu)[:, None, :]  # θ = Jωᵀu/√μ, (K, n, 3)
    # the null space of Jω: complete the orthonormal θ1..θ3 (Householder QR)
    Q = np.linalg.qr(Th, mode="complete")[0]
    Nb = Q[:, :, 3:]  # (K, n, n − 3)
    B = Jv @ Nb  # translations Jv N (3 × (n − 3))
    T = B.transpose(0, 2, 1) @ B
    m = n - 3
    if m == 1:
        Y = np.ones((len(i), 1, 1))
    elif m == 2:
        o = eigh2(T[:, 0, 0], T[:, 0, 1], T[:, 1, 1])
        Y = np.stack([np.stack(o[2:4], -1), np.stack(o[4:6], -1)], -1)
    elif m == 3:
        o = eigh3(T[:, 0, 0], T[:, 0, 1], T[:, 0, 2], T[:, 1, 1], T[:, 1, 2], T[:, 2, 2])
        Y = np.stack([np.stack(o[3 + 3 * c : 6 + 3 * c], -1) for c in range(3)], -1)
    else:
        Y = np.linalg.eigh(T)[1][:, :, ::-1]
    Tn = Nb @ Y
    Th = np.concatenate([Th, Tn], axis=-1)  # (K, n, n)
    sg = canonical_sign(*[Th[:, r, :] for r in range(n)])
    Th = Th * sg[:, None, :]
    V = J[i] @ Th  # twists Ĵθ; every value follows from them
    ww = (V[:, :3] * V[:, :3]).sum(axis=1)
    dual = 2.0 * (V[:, :3] * V[:, 3:]).sum(axis=1)  # λ0 = θᵀg0θ = 2 (Jωθ)·(Jvθ)
    lam[i] = ww
    lam0[i] = dual
    pitch[i, :3] = dual[:, :3] / (2.0 * ww[:, :3])
    pitch[i, 3:] = np.inf
    # |Jv θ| of each translation against the policy's self-motion tolerance
    vn = np.sqrt((V[:, 3:, 3:] * V[:, 3:, 3:]).sum(axis=1))
    jv_norm = np.sqrt((Jv * Jv).sum(axis=(1, 2)))
    selfm = vn <= self_motion_tolerance(jv_norm, sv[:, 0] / sv[:, 2], rtol, ref[i, 1])[:, None]
    theta[i] = Th
    twist[i] = V
    kinds[i, :3] = KIND_SCREW
    kinds[i, 3:] = np.where(selfm, KIND_SELF_MOTION, KIND_TRANSLATION)
    repeated[i, :3] = False
    repeated[i, 3:] = m > 1
