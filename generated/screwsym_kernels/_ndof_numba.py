# Copied verbatim by derivations.build from derivations/runtime/_ndof_numba.py.
# Do not edit by hand: edit the source and run `make generate`.
"""The compiled half of the n-DOF ω-basis route (n = 4, 5, 6): what ``_ndof._closed_form`` does
for a batch, for one configuration, in numba.

Hand-written (not generated): ``derivations.build`` copies this file verbatim into
``screwsym_kernels/_ndof_numba.py``; only the generated ``_compiled_ndof`` imports it. The
generated row function checks and scales the configuration, prints ``M = JωJωᵀ``
(``derivations.n_dof``) and solves it with the compiled closed-form eigen-solver; then
:func:`finish_row` here takes ``θ = Jωᵀu/√μ``, the null space of Jω (Householder
reflections completing θ1..θ3), the translations' basis (the eigenvectors of ``NᵀJvᵀJvN``
by the same closed forms as ``_ndof``), the sign convention and the twists.

The gates are ``_ndof``'s, on the same quantities and with the same :data:`_ndof.MARGIN`:
distinct eigenvalues of M, ``σ3 = |Jωθ3| > 2·rtol·max(σ1, ref_ω)`` and ``σ3/σ1 >``
``CLOSED_FORM_RATIO``, every ``|Jvθ|`` of a translation ``> 2·`` the self-motion tolerance.
A row that fails one is :data:`ROW_DEGENERATE` and takes ``_runtime.omega_rows``, as in the
NumPy kernel; the decisions of the rows that pass are the policy's by that margin.
"""

import numpy as np

from ._compiled import ROW_DEGENERATE, ROW_OK, ijit, jit, pow2
from ._compiled_eigen import BLOCK, eigh2
from ._ndof import MARGIN
from ._runtime import CLOSED_FORM_RATIO, KIND_SCREW, KIND_TRANSLATION

__all__ = ["finisher", "scratch"]


@jit
def scratch(n):
    """Per-block work arrays of :func:`front` and :func:`back`: S (BLOCK, 6, n) the scaled rows,
    E (4, 3) μ and u, A (n, 3) the Householder vectors, Nb (BLOCK, n, n − 3) the null spaces,
    B (3, n − 3)."""
    return (
        np.empty((BLOCK, 6, n)),
        np.empty((4, 3)),
        np.empty((n, 3)),
        np.empty((BLOCK, n, n - 3)),
        np.empty((3, n - 3)),
    )


def finisher(n):
    """:func:`front` and :func:`back` for ``n`` joints (a compile-time constant: the loops over n
    unroll). Between them, for n = 6, the block's 3x3 eigen-solves of BᵀB run in SIMD lanes."""
    m = n - 3

    @ijit
    def front(S, E, A, Nb, B, rtol, rw, k, theta, buf, lane, bb):
        """Gates 1–2, θ1..θ3 and the null space N of the scaled configuration ``S`` (6, n) from ``E``
        (rows 0–2: the unit eigenvectors u of M as columns, row 3: its eigenvalues μ, decreasing),
        into ``theta[k]`` and ``Nb``. The translations' basis: for n − 3 = 3 the entries of
        BᵀB (B = Jv N) go to lanes ``bb .. bb+5`` of ``buf`` (lane ``lane``) for ``eigh3_lanes``; for
        n − 3 < 3 the columns 3.. of θ are finished here. Returns ``(status, σ1, σ3)``."""
        mu0, mu1, mu2 = E[3, 0], E[3, 1], E[3, 2]
        # gate 1: distinct eigenvalues (with the margin), μ3 > 0
        if not ((mu0 - mu1) > MARGIN * (rtol * mu0) and (mu1 - mu2) > MARGIN * (rtol * mu0) and mu2 > 0):
            return ROW_DEGENERATE, 0.0, 0.0
        T = theta[k]
        # θ = Jωᵀu/√μ and σ = |Jωθ|
        sv0 = sv2 = 0.0
        for c in range(3):
            sq = np.sqrt(E[3, c])
            for j in range(n):
                T[j, c] = (S[0, j] * E[0, c] + S[1, j] * E[1, c] + S[2, j] * E[2, c]) / sq
            ss = 0.0
            for i in range(3):
                x = 0.0
                for j in range(n):
                    x += S[i, j] * T[j, c]
                ss += x * x
            if c == 0:
                sv0 = np.sqrt(ss)
            elif c == 2:
                sv2 = np.sqrt(ss)
        # gate 2: rank 3 (with the margin), resolved by the closed form
        if not (sv2 > MARGIN * (rtol * (sv0 if (sv0 >= rw or sv0 != sv0) else rw))):
            return ROW_DEGENERATE, 0.0, 0.0
        if not (sv2 > CLOSED_FORM_RATIO * sv0):
            return ROW_DEGENERATE, 0.0, 0.0
        # the null space of Jω: Householder reflections H0 H1 H2 of θ1..θ3, N = H0 H1 H2 [0; I]
        for i in range(n):
            for c in range(3):
                A[i, c] = T[i, c]
        for j in range(3):
            nrm = 0.0
            for i in range(j, n):
                nrm += A[i, j] * A[i, j]
            alpha = -np.copysign(np.sqrt(nrm), A[j, j])
            for i in range(j):
                A[i, j] = 0.0
            A[j, j] -= alpha  # A[:, j] is now the reflector v_j
            vv = 0.0
            for i in range(j, n):
                vv += A[i, j] * A[i, j]
            for c in range(j + 1, 3):
                d = 0.0
                for i in range(j, n):
                    d += A[i, j] * A[i, c]
                f = 2.0 * d / vv
                for i in range(j, n):
                    A[i, c] -= f * A[i, j]
            # keep 2/vv with the reflector: A[:, j] scaled by sqrt(2/vv) makes H = I - v vᵀ
            r = np.sqrt(2.0 / vv)
            for i in range(j, n):
                A[i, j] *= r
        for t in range(m):
            for i in range(n):
                Nb[i, t] = 1.0 if i == 3 + t else 0.0
            for j in range(2, -1, -1):
                d = 0.0
                for i in range(j, n):
                    d += A[i, j] * Nb[i, t]
                for i in range(j, n):
                    Nb[i, t] -= d * A[i, j]
        # the translations: B = Jv N, the eigenvectors of BᵀB (decreasing), θ = N y
        for t in range(m):
            for i in range(3):
                x = 0.0
                for j in range(n):
                    x += S[3 + i, j] * Nb[j, t]
                B[i, t] = x
        if m == 1:
            for r in range(n):
                T[r, 3] = Nb[r, 0]
        elif m == 2:
            b00 = B[0, 0] * B[0, 0] + B[1, 0] * B[1, 0] + B[2, 0] * B[2, 0]
            b01 = B[0, 0] * B[0, 1] + B[1, 0] * B[1, 1] + B[2, 0] * B[2, 1]
            b11 = B[0, 1] * B[0, 1] + B[1, 1] * B[1, 1] + B[2, 1] * B[2, 1]
            _, _, y00, y10, y01, y11 = eigh2(b00, b01, b11)
            for r in range(n):
                T[r, 3] = Nb[r, 0] * y00 + Nb[r, 1] * y10
                T[r, 4] = Nb[r, 0] * y01 + Nb[r, 1] * y11
        else:
            b00 = B[0, 0] * B[0, 0] + B[1, 0] * B[1, 0] + B[2, 0] * B[2, 0]
            b01 = B[0, 0] * B[0, 1] + B[1, 0] * B[1, 1] + B[2, 0] * B[2, 1]
            b02 = B[0, 0] * B[0, 2] + B[1, 0] * B[1, 2] + B[2, 0] * B[2, 2]
            b11 = B[0, 1] * B[0, 1] + B[1, 1] * B[1, 1] + B[2, 1] * B[2, 1]
            b12 = B[0, 1] * B[0, 2] + B[1, 1] * B[1, 2] + B[2, 1] * B[2, 2]
            b22 = B[0, 2] * B[0, 2] + B[1, 2] * B[1, 2] + B[2, 2] * B[2, 2]
            buf[bb * BLOCK + lane] = b00
            buf[(bb + 1) * BLOCK + lane] = b01
            buf[(bb + 2) * BLOCK + lane] = b02
            buf[(bb + 3) * BLOCK + lane] = b11
            buf[(bb + 4) * BLOCK + lane] = b12
            buf[(bb + 5) * BLOCK + lane] = b22
        return ROW_OK, sv0, sv2

    @ijit
    def back(S, Nb, buf, lane, y, sv0, sv2, rtol, rv, e, k, lam, lam0, pitch, theta, twist, kinds, repeated):
        """The rest of row ``k`` after :func:`front`: for n − 3 = 3 the translations from the
        eigen-solve in lanes ``y .. y+11`` (``eigh3_lanes``, then ``eigh3_flagged``), the sign
        convention, gate 3 and the outputs (unscaled by ``2**e``). Returns :data:`ROW_OK` or
        :data:`ROW_DEGENERATE`."""
        T = theta[k]
        if m == 3:
            y00 = buf[(y + 3) * BLOCK + lane]
            y10 = buf[(y + 4) * BLOCK + lane]
            y20 = buf[(y + 5) * BLOCK + lane]
            y01 = buf[(y + 6) * BLOCK + lane]
            y11 = buf[(y + 7) * BLOCK + lane]
            y21 = buf[(y + 8) * BLOCK + lane]
            y02 = buf[(y + 9) * BLOCK + lane]
            y12 = buf[(y + 10) * BLOCK + lane]
            y22 = buf[(y + 11) * BLOCK + lane]
            for r in range(n):
                T[r, 3] = Nb[r, 0] * y00 + Nb[r, 1] * y10 + Nb[r, 2] * y20
                T[r, 4] = Nb[r, 0] * y01 + Nb[r, 1] * y11 + Nb[r, 2] * y21
                T[r, 5] = Nb[r, 0] * y02 + Nb[r, 1] * y12 + Nb[r, 2] * y22
        # sign convention: the first entry of largest magnitude of each θ is positive
        for c in range(n):
            p = T[0, c]
            a = abs(p)
            for i in range(1, n):
                if abs(T[i, c]) > a:
                    p = T[i, c]
                    a = abs(p)
            if p < 0:
                for i in range(n):
                    T[i, c] = -T[i, c]
        # gate 3 and the values, from the twists Ĵθ
        jv = 0.0
        for i in range(3, 6):
            for j in range(n):
                jv += S[i, j] * S[i, j]
        jv = np.sqrt(jv)
        tol_s = MARGIN * (rtol * (jv if (jv >= rv or jv != jv) else rv) * (sv0 / sv2))
        s1 = pow2(e)
        s2 = pow2(2 * e)
        for c in range(n - 1, -1, -1):  # the translations first: a self-motion stops the row early
            o0 = o1 = o2 = p0 = p1 = p2 = 0.0
            for j in range(n):
                t = T[j, c]
                o0 += S[0, j] * t
                o1 += S[1, j] * t
                o2 += S[2, j] * t
                p0 += S[3, j] * t
                p1 += S[4, j] * t
                p2 += S[5, j] * t
            if c >= 3 and not (np.sqrt(p0 * p0 + p1 * p1 + p2 * p2) > tol_s):
                return ROW_DEGENERATE
            ww = o0 * o0 + o1 * o1 + o2 * o2
            dual = 2.0 * (o0 * p0 + o1 * p1 + o2 * p2)
            lam[k, c] = ww * s2
            lam0[k, c] = dual * s2
            pitch[k, c] = dual / (2.0 * ww) if c < 3 else np.inf
            kinds[k, c] = KIND_SCREW if c < 3 else KIND_TRANSLATION
            repeated[k, c] = c >= 3 and m > 1
            twist[k, 0, c] = o0 * s1
            twist[k, 1, c] = o1 * s1
            twist[k, 2, c] = o2 * s1
            twist[k, 3, c] = p0 * s1
            twist[k, 4, c] = p1 * s1
            twist[k, 5, c] = p2 * s1
        return ROW_OK

    return front, back
# numba cache key (a hash of all compiled modules of the package): 4baa49daa1d098f3c9c0
