"""Reference evaluation: the ω- and h-basis in mpmath at high precision, on exactly the given doubles.

The generated kernels are checked against these (tests/test_kernels.py, ``make bench``);
users can check them on their own inputs with :func:`kernel_errors`. Every computation runs
inside ``mpmath.workdps(dps)`` (never the global precision), from the float64 values as
given (each double is exactly representable in mpmath).
"""

from __future__ import annotations

import mpmath
import numpy as np

__all__ = ["EPS", "reference_omega", "reference_h", "kernel_errors"]

EPS = float(np.finfo(float).eps)


def _mp(a):
    return mpmath.matrix([[mpmath.mpf(float(x)) for x in row] for row in np.atleast_2d(a)])


def _metric(J):
    """Jω, Jv, g and g0 as mpmath matrices (call inside ``workdps``)."""
    Jw, Jv = _mp(J[:3]), _mp(J[3:])
    return Jw, Jv, Jw.T * Jw, Jw.T * Jv + Jv.T * Jw


def reference_omega(J, dps: int = 50):
    """``(λ, λ0, Θ, twists, (g, g0))`` for one ``(6, n)`` Jacobian, λ decreasing.

    λ0 = θᵀg0θ for each unit eigenvector θ of g (the dual parts of simple roots); the
    twists are Ĵθ as ``(6, n)`` columns; ``g, g0`` are returned as mpmath matrices.
    """
    J = np.asarray(J, dtype=float)
    n = J.shape[-1]
    with mpmath.workdps(dps):
        Jw, Jv, g, g0 = _metric(J)
        E, Q = mpmath.eigsy(g)
        order = sorted(range(n), key=lambda i: -E[i])
        lam = [E[i] for i in order]
        cols = [Q[:, i] for i in order]
        lam0 = [(c.T * g0 * c)[0] for c in cols]
        tw = [list(Jw * c) + list(Jv * c) for c in cols]

        def to(xs):
            return np.array([float(x) for x in xs])

        theta = np.stack([to(c) for c in cols], -1)
        return to(lam), to(lam0), theta, np.stack([to(t) for t in tw], -1), (g, g0)


def reference_h(J, dps: int = 50):
    """Principal pitches (decreasing) and unit θ of the pencil (g0, 2g) for a regular g."""
    J = np.asarray(J, dtype=float)
    n = J.shape[-1]
    with mpmath.workdps(dps):
        _, _, g, g0 = _metric(J)
        L = mpmath.cholesky(g)
        Li = mpmath.inverse(L)
        C = Li * g0 * Li.T
        E, Y = mpmath.eigsy(C)
        order = sorted(range(n), key=lambda i: -E[i])
        pitches = [E[i] / 2 for i in order]
        th = []
        for i in order:
            x = Li.T * Y[:, i]
            x = x / mpmath.norm(x)
            th.append([float(t) for t in x])
        return np.array([float(p) for p in pitches]), np.array(th).T


def kernel_errors(J, dps: int = 50) -> dict:
    """The errors of the ω-basis kernel on one ``(6, n)`` Jacobian (n = 2 … ), in units of ε.

    Returns ``{"eigenvalues": |Δλ|/(ε‖g‖), "eigenvectors": max_k |Δθk|·gap_k/(ε‖g‖),
    "orthonormality": ‖ΘᵀΘ − I‖}`` against :func:`reference_omega` (eigenvectors only for
    eigenvalues separated by more than 1e-9‖g‖; signs aligned).
    """
    import screwsym_kernels as K

    J = np.asarray(J, dtype=float)
    n = J.shape[-1]
    res = K.omega_basis_ndof(J)
    lam, _, theta, _, _ = reference_omega(J, dps)
    gn = max(float(lam[0]), np.finfo(float).tiny)
    Q = res.joint_rates
    ev = 0.0
    for k in range(min(n, 3)):
        gap = min(abs(lam[k] - lam[j]) for j in range(n) if j != k)
        if gap > 1e-9 * gn:
            d = Q[:, k] if Q[:, k] @ theta[:, k] >= 0 else -Q[:, k]
            ev = max(ev, float(np.linalg.norm(d - theta[:, k]) * gap / (EPS * gn)))
    return {
        "eigenvalues": float(np.abs(res.eigenvalues - np.where(np.arange(n) < 3, lam, 0.0)).max() / (EPS * gn)),
        "eigenvectors": ev,
        "orthonormality": float(np.abs(Q.T @ Q - np.eye(n)).max()),
    }
