"""The one SVD of the compiled singular-g route (:mod:`.h_singular`): one-sided Jacobi (Hestenes)
on a small block, compiled once (numba) and called for every matrix the route decomposes.

One-sided Jacobi rotates pairs of columns until each pair is orthogonal to the round-off level
(``|aᵀb| ≤ eps·|a||b|``), so each singular value comes out with a small *relative* error, the
small ones included: what the policy's rank and self-motion decisions on Jω and on the
equilibrated J̃ need (their thresholds are a few tens of eps of σ₁, far below what the
eigenvalues of AᵀA resolve). Imported only by the compiled kernels.
"""

import math

from .compiled import jit
from .policy import EPS

__all__ = ["svd", "SWEEPS"]

#: Sweeps at most (convergence is quadratic: 3–6 sweeps for these sizes); a matrix that needs more
#: is reported as not converged (its row is left to the NumPy route).
SWEEPS = 30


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
                z = (be - al) / (2.0 * ga)
                t = 0.5 / z if abs(z) > 1e150 else math.copysign(1.0, z) / (abs(z) + math.sqrt(1.0 + z * z))
                c = 1.0 / math.sqrt(1.0 + t * t)
                sn = c * t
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
