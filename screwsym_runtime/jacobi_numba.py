"""The Jacobi rotation of the compiled singular-g route (:mod:`.h_singular`), one routine for its
SVDs and its symmetric 2 × 2 eigen-solves: :func:`svd`, one-sided Jacobi (Hestenes) on a small
block, compiled once (numba) and called for every matrix the route decomposes, and
:func:`eigh2`, the same rotation applied once to a symmetric 2 × 2 matrix (which it diagonalises:
eigenvalues within a few eps of its norm, eigenvectors as LAPACK's ``eigh`` has them, up to sign).

One-sided Jacobi rotates pairs of columns until each pair is orthogonal to the round-off level
(``|aᵀb| ≤ eps·|a||b|``), so each singular value comes out with a small *relative* error, the
small ones included: what the policy's rank and self-motion decisions on Jω and on the
equilibrated J̃ need (their thresholds are a few tens of eps of σ₁, far below what the
eigenvalues of AᵀA resolve). Imported only by the compiled kernels.
"""

import math

from .compiled import inlined, jit
from .policy import EPS

__all__ = ["svd", "eigh2", "rotation", "SWEEPS"]

#: Sweeps at most (convergence is quadratic: 3–6 sweeps for these sizes); a matrix that needs more
#: is reported as not converged (its row is left to the NumPy route).
SWEEPS = 30


@inlined
def rotation(al, be, ga):
    """``(c, s, t)`` of the Jacobi rotation that diagonalises the Gram matrix ``[[al, ga], [ga, be]]``
    (``ga != 0``) of two columns ``x, y``: they become ``c x − s y`` and ``s x + c y``, of norms²
    ``al − t ga`` and ``be + t ga`` (the smaller of the two rotations: |t| ≤ 1)."""
    z = (be - al) / (2.0 * ga)
    big = abs(z) > 1e150  # t = 0.5 / z, else copysign(1, z) / (|z| + √(1 + z²)): one division
    t = (0.5 if big else math.copysign(1.0, z)) / (z if big else abs(z) + math.sqrt(1.0 + z * z))
    c = 1.0 / math.sqrt(1.0 + t * t)
    return c, c * t, t


@inlined
def eigh2(a, b, d):
    """Eigen-decomposition of the symmetric ``[[a, b], [b, d]]`` by one Jacobi rotation:
    ``(l0, l1, q00, q10, q01, q11)``, ``l0 ≥ l1``, the unit eigenvector of l0 ``(q00, q10)``."""
    c, sn, t = (1.0, 0.0, 0.0) if b == 0.0 else rotation(a, d, b)
    l0 = a - t * b
    l1 = d + t * b
    if l0 >= l1:
        return l0, l1, c, -sn, sn, c
    return l1, l0, sn, c, c, -sn


@jit
def svd(A, m, n, V, s):
    """One-sided Jacobi on the ``m × n`` block of ``A`` (``m >= n``): ``A ← A V`` with orthogonal
    columns of decreasing norms ``s[:n]`` (the singular values), ``V[:n, :n]`` orthogonal (the
    right singular vectors). Returns False if the sweeps did not converge."""
    for i in range(n):
        for j in range(n):
            V[i, j] = 1.0 if i == j else 0.0
    converged = False
    for _ in range(SWEEPS):
        converged = True
        for p in range(n - 1):
            for q in range(p + 1, n):
                al = 0.0
                be = 0.0
                ga = 0.0
                for i in range(m):
                    x = A[i, p]
                    y = A[i, q]
                    al += x * x
                    be += y * y
                    ga += x * y
                if ga == 0.0 or abs(ga) <= EPS * math.sqrt(al * be):
                    continue
                converged = False
                c, sn, _ = rotation(al, be, ga)
                for i in range(m):
                    x = A[i, p]
                    y = A[i, q]
                    A[i, p] = c * x - sn * y
                    A[i, q] = sn * x + c * y
                for i in range(n):
                    x = V[i, p]
                    y = V[i, q]
                    V[i, p] = c * x - sn * y
                    V[i, q] = sn * x + c * y
        if converged:
            break
    for j in range(n):
        x = 0.0
        for i in range(m):
            x += A[i, j] * A[i, j]
        s[j] = math.sqrt(x)
    for j in range(n - 1):  # decreasing (a selection sort, moving the columns of A and V along)
        b = j
        for i in range(j + 1, n):
            if s[i] > s[b]:
                b = i
        if b != j:
            s[j], s[b] = s[b], s[j]
            for i in range(m):
                A[i, j], A[i, b] = A[i, b], A[i, j]
            for i in range(n):
                V[i, j], V[i, b] = V[i, b], V[i, j]
    return converged
