"""The compiled passive solve's iteration, as plain Python: one batched Newton loop for
η(θ, φ) = 0, point by point, the same iteration as :meth:`ClosedLoopMechanism.solve_passive`
(residual test, ``cond(Jηφ) > 1e14``, steps damped to 0.5 rad, the step limit, an optional stall
limit).

:mod:`._newton_jit` compiles it for each set of loop equations: it writes a module made of the
printed loop equations ``_ev(q, e, J, P)`` (η into ``e``, Jηφ into ``J``, for the values ``q =
(θ, φ)`` and the table of powers ``P``), the number ``M`` of loop equations, and the source of
the functions below (:data:`FUNCTIONS`), each under ``numba.njit(cache=True)``. So the algorithm
is written once, here, linted and readable; the generated module only adds the equations.

Here, ``_ev`` and ``M`` are placeholders (the module is never run as it stands; a test sets them
to a small system and runs :func:`newton` as Python, against the compiled module).
"""

import math

import numpy as np

__all__ = ["FUNCTIONS", "newton", "solve"]

#: The number of loop equations (and of passive values): set by each generated module.
M = 0
#: The table of powers of the printed equations: set by each generated module.
P = None


def _ev(q, e, J, P):  # pragma: no cover - the generated module defines the printed one
    """η(q) into ``e`` and Jηφ(q) into ``J``: printed per mechanism by :mod:`._newton_jit`."""
    raise NotImplementedError("the loop equations are printed into each generated module")


def _surely_regular(J, A):
    """True when Jηφ is certainly regular enough for a Newton step without its SVD.

    cond2(J) = s1 / sm <= |J|_F^m / |det J| (sm = |det| / (s1 ... s_(m-1)) >= |det| / s1^(m-1));
    det by Gaussian elimination with partial pivoting in the scratch A. True only when that bound
    is below 1e12, far from the singularity test's 1e14 even with the rounding of det; otherwise
    (or on a zero pivot, an overflow) the SVD decides, as in the per-point solve.
    """
    m = J.shape[0]
    fro = 0.0
    for i in range(m):
        for j in range(m):
            A[i, j] = J[i, j]
            fro += J[i, j] * J[i, j]
    det = 1.0
    for c in range(m):
        p = c
        big = abs(A[c, c])
        for r in range(c + 1, m):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                p = r
        if big == 0.0:
            return False
        if p != c:
            for j in range(m):
                t = A[c, j]
                A[c, j] = A[p, j]
                A[p, j] = t
        det *= A[c, c]
        for r in range(c + 1, m):
            f = A[r, c] / A[c, c]
            for j in range(c, m):
                A[r, j] -= f * A[c, j]
    bound = math.sqrt(fro) ** m
    return math.isfinite(bound) and bound <= 1e12 * abs(det)


def newton(theta, phi0, tol, max_iter, stall, P):
    """Newton on every row of ``theta`` (N, n) from ``phi0`` (N, M): ``(phi, converged, iterations,
    residual, reason)``, reason 0 converged, 1 the step limit, 2 Jηφ singular (cond > 1e14), 3 a
    non-finite value, 4 no progress for ``stall`` steps (``stall`` <= 0: off).

    ``P`` is an argument, not the global: numba would fold a global's exponents into products.
    """
    N, n = theta.shape
    m = M
    phi = phi0.copy()
    converged = np.zeros(N, dtype=np.bool_)
    iterations = np.zeros(N, dtype=np.int64)
    residual = np.full(N, np.inf)
    reason = np.ones(N, dtype=np.int8)
    q = np.empty(n + m)
    e = np.empty(m)
    J = np.empty((m, m))
    A = np.empty((m, m))
    for k in range(N):
        for j in range(n):
            q[j] = theta[k, j]
        for j in range(m):
            q[n + j] = phi[k, j]
        best = np.inf
        since = 0
        for it in range(1, max_iter + 1):
            _ev(q, e, J, P)
            res = math.sqrt((e * e).sum())
            residual[k] = res
            iterations[k] = it - 1
            if res <= tol:
                converged[k] = True
                reason[k] = 0
                break
            if not (np.isfinite(e).all() and np.isfinite(J).all()):
                reason[k] = 3
                break
            if not _surely_regular(J, A):
                s = np.linalg.svd(J)[1]
                if s[m - 1] == 0.0 or s[0] / s[m - 1] > 1e14:
                    reason[k] = 2
                    break
            if stall > 0:
                if res < best:
                    best = res
                    since = 0
                else:
                    since += 1
                    if since >= stall:
                        reason[k] = 4
                        break
            step = np.linalg.solve(J, e)
            big = np.abs(step).max()
            if big > 0.5:
                step = step * (0.5 / big)
            for j in range(m):
                q[n + j] -= step[j]
            iterations[k] = it
            if not np.isfinite(q[n:]).all():
                reason[k] = 3
                break
        for j in range(m):
            phi[k, j] = q[n + j]
    return phi, converged, iterations, residual, reason


def solve(theta, phi0, tol, max_iter, stall):
    """:func:`newton` with this module's table of powers ``P`` (the Python entry point)."""
    return newton(theta, phi0, tol, max_iter, stall, P)


#: The functions a generated module takes from here, in order: ``(name, compiled)``; the
#: compiled ones get ``numba.njit(cache=True)``, ``solve`` stays Python (it passes ``P``).
FUNCTIONS = (("_surely_regular", True), ("newton", True), ("solve", False))
