"""Ball's principal screws of rows whose g is singular, compiled (numba): the h-basis rows the
compiled closed forms flag because Jω is rank-deficient (a pure-translation column, as in every
3-RPS configuration), batched on every core.

The algorithm is the NumPy route's (``runtime.h_rows``: ``_decide_batch`` for the decisions, then
``_h_batch``), step by step, with small dense linear algebra written out: one-sided Jacobi
(Hestenes) SVDs, cyclic Jacobi eigen-solves, a Cholesky factor and its inverse. The decisions are
the policy's own rule functions, compiled (:func:`policy.rank_tolerance`,
:func:`policy.translation_lower_bound`, :func:`policy.translation_gate`,
:func:`policy.equilibration_scales`, :func:`policy.coupling_tolerance`, :func:`policy.sign_index`),
on the quantities the NumPy route computes:

* the rank r of Jω from its singular values (by :data:`policy.MARGIN` on each side of the
  tolerance);
* no self-motion, certainly: :func:`policy.translation_gate` on a lower bound of σ_min(Jv N)
  (the gate the compiled 4–6-DOF kernels use; a row it does not clear may have a self-motion);
* the column equilibration of :func:`policy.column_exponents_rows`;
* the coupled translations by principal cosines against :func:`policy.coupling_tolerance` (by
  the margin), the compressed pencil for the finite pitches, the (−∞, +∞) pairs and the +∞
  translations, the pseudo-inverse's cut-off of ``numpy.linalg.pinv`` (by the margin), unit
  rates with the sign convention.

A row this route cannot decide with certainty is left to the NumPy route (``runtime.h_rows``),
which then writes all of it: a decision within the margin of its threshold, a self-motion (or a
row the gate does not clear), Jω of rank 0 or n, more than three null directions, two or more
coupled translations or two or more uncoupled ones (NumPy's basis among them is LAPACK's
choice), a Jacobi sweep that did not converge.
"""

import math

import numpy as np
from numba.extending import overload

from . import policy
from .compiled import frexp_exponent, ijit, jit, pjit, pow2, prange, run_rows
from .runtime import EPS_LSTSQ, KIND_SCREW, KIND_TRANSLATION

__all__ = ["finish_rows", "BLOCK"]

# The policy's scalar helpers as compiled code sees them (its rule functions dispatch on arrays):
# the scalar branch, which is the policy's own function.
overload(policy._max)(lambda a, b: policy._max_scalar)
overload(policy._where)(lambda cond, a, b: policy._where_scalar)

#: The policy's rules, compiled (inlined where they are called).
_rank_tolerance = ijit(policy.rank_tolerance)
_equilibration_scales = ijit(policy.equilibration_scales)
_coupling_tolerance = ijit(policy.coupling_tolerance)
_translation_gate = ijit(policy.translation_gate)
_translation_lower_bound = ijit(policy.translation_lower_bound)
_sign_index = ijit(policy.sign_index)

MARGIN = policy.MARGIN
_EPS = policy.EPS
#: Rows per block of the parallel driver (each block allocates its work arrays once).
BLOCK = 256
#: Jacobi sweeps at most (quadratic convergence: 4–6 for these sizes); a row that needs more is left.
_SWEEPS = 30


@jit
def _svd(A, m, n, V, s):
    """One-sided Jacobi (Hestenes) on the ``m × n`` block of ``A``: ``A ← A V`` with orthogonal
    columns of decreasing norms ``s`` (n of them), ``V`` (n × n) orthogonal. False: no convergence."""
    for i in range(n):
        for j in range(n):
            V[i, j] = 1.0 if i == j else 0.0
    converged = False
    for _ in range(_SWEEPS):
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
                if ga == 0.0 or abs(ga) <= _EPS * math.sqrt(al) * math.sqrt(be):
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
    for j in range(n - 1):  # decreasing (selection sort: columns of A and V with their norms)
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


@jit
def _eigh(S, n, Q, w):
    """Cyclic Jacobi on the symmetric ``n × n`` block of ``S`` (overwritten): eigenvalues ``w``
    decreasing and unit eigenvectors, the columns of ``Q``. False: no convergence."""
    for i in range(n):
        for j in range(n):
            Q[i, j] = 1.0 if i == j else 0.0
    converged = False
    for _ in range(_SWEEPS):
        converged = True
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq = S[p, q]
                if apq == 0.0 or abs(apq) <= _EPS * math.sqrt(abs(S[p, p])) * math.sqrt(abs(S[q, q])):
                    continue
                converged = False
                tau = (S[q, q] - S[p, p]) / (2.0 * apq)
                if abs(tau) > 1e150:
                    t = 0.5 / tau
                else:
                    t = math.copysign(1.0, tau) / (abs(tau) + math.sqrt(1.0 + tau * tau))
                c = 1.0 / math.sqrt(1.0 + t * t)
                sn = c * t
                for k in range(n):
                    x = S[k, p]
                    y = S[k, q]
                    S[k, p] = c * x - sn * y
                    S[k, q] = sn * x + c * y
                for k in range(n):
                    x = S[p, k]
                    y = S[q, k]
                    S[p, k] = c * x - sn * y
                    S[q, k] = sn * x + c * y
                S[p, q] = 0.0
                S[q, p] = 0.0
                for k in range(n):
                    x = Q[k, p]
                    y = Q[k, q]
                    Q[k, p] = c * x - sn * y
                    Q[k, q] = sn * x + c * y
        if converged:
            break
    for j in range(n):
        w[j] = S[j, j]
    for j in range(n - 1):
        b = j
        for i in range(j + 1, n):
            if w[i] > w[b]:
                b = i
        if b != j:
            w[j], w[b] = w[b], w[j]
            for i in range(n):
                Q[i, j], Q[i, b] = Q[i, b], Q[i, j]
    return converged


@jit
def _column_exponents(A, n, rw, rv, rtol, e, wn, vn):
    """:func:`policy.column_exponents_rows` for one row ``A`` (6 × n) with references ``rw, rv``:
    the column exponents into ``e`` (its steps in order; the rule is
    :func:`policy.equilibration_scales`)."""
    for j in range(n):
        x = A[0, j] * A[0, j]
        x += A[1, j] * A[1, j]
        x += A[2, j] * A[2, j]
        y = A[3, j] * A[3, j]
        y += A[4, j] * A[4, j]
        y += A[5, j] * A[5, j]
        wn[j] = math.sqrt(x)
        vn[j] = math.sqrt(y)
    big_w = wn[0]
    big_v = vn[0]
    for j in range(1, n):
        big_w = max(big_w, wn[j])
        big_v = max(big_v, vn[j])
    big_w = max(big_w, rw)
    big_v = max(big_v, rv)
    a = math.frexp(big_w)[1] if big_w > 0 else 0
    b = math.frexp(big_v)[1] if big_v > 0 else 0
    largest = max(math.ldexp(rw, -a), math.ldexp(rv, -b))
    for j in range(n):
        wn[j] = max(math.ldexp(wn[j], -a), math.ldexp(vn[j], -b))  # the column's size
    for j in range(n):
        largest = max(largest, wn[j])
    for j in range(n):
        e[j] = math.frexp(_equilibration_scales(wn[j], largest, rtol))[1]


@jit
def _unit_rate(X, c, n, e, out, oc, mag):
    """Column ``c`` of ``X`` (joint rates of the column-scaled J) as the unit θ along ``D x``
    (``D = diag(2**-e)``, as ``runtime._unit_rates_rows``) with the sign convention, into column
    ``oc`` of ``out``."""
    top = 0
    found = False
    for j in range(n):
        if X[j, c] != 0.0:
            k = math.frexp(X[j, c])[1] - e[j]
            if not found or k > top:
                top = k
            found = True
    for j in range(n):
        mag[j] = math.ldexp(X[j, c], -e[j] - top)
    x = 0.0
    for j in range(n):
        x += mag[j] * mag[j]
    nrm = math.sqrt(x)
    for j in range(n):
        out[j, oc] = mag[j] / nrm
        mag[j] = abs(out[j, oc])
    if out[_sign_index(mag[:n]), oc] < 0:
        for j in range(n):
            out[j, oc] = -out[j, oc]


@ijit
def _decided(x, tol):
    """Whether ``x`` is on one side of ``tol`` by the policy's margin."""
    return x > MARGIN * tol or x * MARGIN <= tol



@jit
def _matmul(A, B, m, l, n, C, a0, b0):
    """``C[:m, :n] = A[:m, a0:a0+l] @ B[b0:b0+l, :n]`` (blocks of the work arrays)."""
    for i in range(m):
        for j in range(n):
            x = 0.0
            for k in range(l):
                x += A[i, a0 + k] * B[b0 + k, j]
            C[i, j] = x


#: Work arrays of one row (6 × 6 each): their indices in the block's work stack.
_X, _V, _V2, _AT, _P, _Q, _R, _S, _T, _Y, _Z, _G, _LI, _X1, _TH, _F, _BP, _V4, _VEC = range(19)
_NW = 19
#: Work vectors (length 6): their indices in the block's vector stack.
_SV, _SV2, _SV3, _SV4, _W, _WN, _VN, _MAG, _H, _SB = range(10)
_NV = 10


@jit
def _row(A, n, rw, rv, rtol, ws, vs, e, order, hs, TH):
    """Ball's principal screws of one row-scaled configuration ``A`` (6 × n) with references
    ``rw, rv`` (scaled alike), by the NumPy route's steps: the pitches into ``hs`` and the unit θ
    into the columns of ``TH``. False: the row is left to the NumPy route."""
    X, V, V2, At, P, Q, R, S, T, Y = ws[_X], ws[_V], ws[_V2], ws[_AT], ws[_P], ws[_Q], ws[_R], ws[_S], ws[_T], ws[_Y]
    Z, G, Li, X1, Th, F, Bp, V4 = ws[_Z], ws[_G], ws[_LI], ws[_X1], ws[_TH], ws[_F], ws[_BP], ws[_V4]
    s, s2, s3, s4, w, wn, vn, mag, h, sb = (
        vs[_SV],
        vs[_SV2],
        vs[_SV3],
        vs[_SV4],
        vs[_W],
        vs[_WN],
        vs[_VN],
        vs[_MAG],
        vs[_H],
        vs[_SB],
    )
    # --- the decisions (runtime._decide_batch): the rank of Jω by the margin
    for i in range(3):
        for j in range(n):
            X[i, j] = A[i, j]
    if not _svd(X, 3, n, V, s):
        return False
    tol = _rank_tolerance(s[0], rtol, rw)
    r = 0
    for i in range(n):
        if not _decided(s[i], tol):
            return False
        if s[i] > tol:
            r += 1
    t = n - r
    if r == 0 or t == 0 or t > 3:
        return False
    # no self-motion, certainly: the policy's gate on a lower bound of σ_min(Jv N), N = null(Jω)
    trace = 0.0
    for i in range(3):
        for c in range(t):
            x = 0.0
            for j in range(n):
                x += A[3 + i, j] * V[j, r + c]
            P[i, c] = x
            trace += x * x
    lam_min = trace
    if t > 1:
        for a in range(t):
            for b in range(t):
                x = 0.0
                for i in range(3):
                    x += P[i, a] * P[i, b]
                S[a, b] = x
        if not _eigh(S, t, Q, w):
            return False
        lam_min = w[t - 1]
    jv = 0.0
    for i in range(3, 6):
        for j in range(n):
            jv += A[i, j] * A[i, j]
    jv = math.sqrt(jv)
    low = _translation_lower_bound(lam_min, trace, jv, s[0], s[r - 1])
    if not _translation_gate(s[r - 1], s[0], low, jv, rw, rv, n, rtol):
        return False
    # --- runtime._h_batch: the columns scaled by the policy's equilibration, the SVD of Jωt
    _column_exponents(A, n, rw, rv, rtol, e, wn, vn)
    for i in range(6):
        for j in range(n):
            At[i, j] = A[i, j] * pow2(-e[j])
    for i in range(3):
        for j in range(n):
            X[i, j] = At[i, j]
    if not _svd(X, 3, n, V2, s2):
        return False
    if t > 1:  # Nt = V2[:, r:] turned to the eigenvectors of BtᵀBt, decreasing
        for i in range(3):
            for c in range(t):
                x = 0.0
                for j in range(n):
                    x += At[3 + i, j] * V2[j, r + c]
                P[i, c] = x
        for a in range(t):
            for b in range(t):
                x = 0.0
                for i in range(3):
                    x += P[i, a] * P[i, b]
                S[a, b] = x
        if not _eigh(S, t, Q, w):
            return False
        _matmul(V2, Q, n, t, t, R, r, 0)
        for j in range(n):
            for c in range(t):
                V2[j, r + c] = R[j, c]
    # W = Jωt Qr (X[:, :r]), Bt = Jvt Nt (P[:, r:]), A = Qrᵀ g0t Qr (S), Bc = Wᵀ Bt (R)
    for i in range(3):
        for c in range(n):
            x = 0.0
            y = 0.0
            for j in range(n):
                x += At[i, j] * V2[j, c]
                y += At[3 + i, j] * V2[j, c]
            X[i, c] = x
            P[i, c] = y
    for a in range(n):
        for b in range(n):
            x = 0.0
            for i in range(3):
                x += At[i, a] * At[3 + i, b]
            T[a, b] = x
    for a in range(n):
        for b in range(n):
            Y[a, b] = T[a, b] + T[b, a]  # g0t
    for a in range(r):
        for b in range(n):
            x = 0.0
            for j in range(n):
                x += V2[j, a] * Y[j, b]
            T[a, b] = x
    _matmul(T, V2, r, n, r, S, 0, 0)
    for a in range(r):
        for c in range(t):
            x = 0.0
            for i in range(3):
                x += X[i, a] * P[i, r + c]
            R[a, c] = x
    # the coupling: principal cosines (singular values of Ds Bc Db), the policy's tolerance
    sb_max = 0.0
    sb_min = math.inf
    for c in range(t):
        x = 0.0
        for i in range(3):
            x += P[i, r + c] * P[i, r + c]
        sb[c] = math.sqrt(x)
        sb_max = max(sb_max, sb[c])
        sb_min = min(sb_min, sb[c])
    for a in range(r):
        for c in range(t):
            Y[a, c] = (1.0 / s2[a]) * R[a, c] * (1.0 / sb[c])
    if not _svd(Y, r, t, Q, s3):
        return False
    tol_c = _coupling_tolerance(s2[0] / s2[r - 1], sb_max / sb_min, rtol)
    k = 0
    for c in range(min(r, t)):
        if not _decided(s3[c], tol_c):
            return False
        if s3[c] > tol_c:
            k += 1
    if k > 1 or t - k > 1:
        return False
    q = r - k
    # the translations: Nt Db v_c (v_c the right singular vectors): a (−∞, +∞) pair when coupled
    for c in range(t):
        for j in range(n):
            x = 0.0
            for d in range(t):
                x += V2[j, r + d] * ((1.0 / sb[d]) * Q[d, c])
            F[j, c] = x
    col = q
    for c in range(t):
        _unit_rate(F, c, n, e, TH, col, mag)
        if c < k:
            for j in range(n):
                TH[j, col + 1] = TH[j, col]
            hs[col] = -math.inf
            hs[col + 1] = math.inf
            col += 2
        else:
            hs[col] = math.inf
            col += 1
    if q == 0:
        return True
    # Z = Ds U[:, k:]: U[:, 0] = (Ds Bc Db v1) / cs1, its complement by a reflection (k = 1)
    if k == 0:
        for a in range(r):
            for b in range(r):
                Z[a, b] = 1.0 / s2[a] if a == b else 0.0
    else:
        for a in range(r):
            mag[a] = Y[a, 0] / s3[0]
        mag[0] += 1.0 if mag[0] >= 0 else -1.0
        vv = 0.0
        for a in range(r):
            vv += mag[a] * mag[a]
        for a in range(r):
            for b in range(1, r):
                Z[a, b - 1] = (1.0 / s2[a]) * ((1.0 if a == b else 0.0) - 2.0 * mag[a] * mag[b] / vv)
    # the compressed pencil: M = Zᵀ A Z, G = Zᵀ diag(λ) Z = L Lᵀ, C = L⁻¹ M L⁻ᵀ
    _matmul(S, Z, r, r, q, T, 0, 0)  # A Z
    for a in range(q):
        for b in range(q):
            x = 0.0
            y = 0.0
            for i in range(r):
                x += Z[i, a] * T[i, b]
                y += Z[i, a] * ((s2[i] * s2[i]) * Z[i, b])
            Y[a, b] = x  # M
            G[a, b] = y
    for a in range(q):  # Cholesky (lower), in place
        for b in range(a + 1):
            x = G[a, b]
            for j in range(b):
                x -= G[a, j] * G[b, j]
            if a == b:
                if not x > 0.0:
                    return False
                G[a, a] = math.sqrt(x)
            else:
                G[a, b] = x / G[b, b]
    for a in range(q):  # Li = L⁻¹ (lower)
        for b in range(q):
            Li[a, b] = 0.0
        Li[a, a] = 1.0 / G[a, a]
        for b in range(a):
            x = 0.0
            for j in range(b, a):
                x += G[a, j] * Li[j, b]
            Li[a, b] = -x / G[a, a]
    _matmul(Li, Y, q, q, q, T, 0, 0)  # Li M
    for a in range(q):
        for b in range(q):
            x = 0.0
            for j in range(q):
                x += T[a, j] * Li[b, j]
            G[a, b] = x  # C
    for a in range(q):
        for b in range(a + 1):
            x = (G[a, b] + G[b, a]) / 2
            G[a, b] = x
            G[b, a] = x
    if not _eigh(G, q, Y, w):
        return False
    # X1 = Z Liᵀ Y, h = μ/2, θ = Qr X1 (+ Nt Bc⁺ rhs with a coupled translation)
    for a in range(q):
        for c in range(q):
            x = 0.0
            for j in range(q):
                x += Li[j, a] * Y[j, c]
            T[a, c] = x
    _matmul(Z, T, r, q, q, X1, 0, 0)
    for c in range(q):
        h[c] = w[c] / 2
    _matmul(V2, X1, n, r, q, Th, 0, 0)
    if k:
        # Bc⁺ as numpy.linalg.pinv(Bc, rcond=EPS_LSTSQ·max(r, t)): its cut-off by the margin
        for a in range(r):
            for c in range(t):
                Bp[a, c] = R[a, c]
        if not _svd(Bp, r, t, V4, s4):
            return False
        cut = EPS_LSTSQ * max(r, t) * s4[0]
        for d in range(min(r, t)):
            if not _decided(s4[d], cut):
                return False
        _matmul(S, X1, r, r, q, T, 0, 0)  # A X1
        for c in range(q):
            for a in range(r):
                mag[a] = (2 * h[c]) * ((s2[a] * s2[a]) * X1[a, c]) - T[a, c]  # rhs
            for d in range(t):
                wn[d] = 0.0
            for d in range(min(r, t)):
                if s4[d] > cut:
                    x = 0.0
                    for a in range(r):
                        x += Bp[a, d] * mag[a]
                    x = x / (s4[d] * s4[d])
                    for b in range(t):
                        wn[b] += V4[b, d] * x
            for j in range(n):
                x = 0.0
                for d in range(t):
                    x += V2[j, r + d] * wn[d]
                Th[j, c] += x
    for c in range(q):  # decreasing pitches (a stable order)
        order[c] = c
    for c in range(1, q):
        j = c
        while j > 0 and h[order[j]] > h[order[j - 1]]:
            order[j], order[j - 1] = order[j - 1], order[j]
            j -= 1
    for c in range(q):
        hs[c] = h[order[c]]
        _unit_rate(Th, order[c], n, e, TH, c, mag)
    return True


@jit
def _write(J, k, n, A, e0, hs, TH, pitch, theta, twist, direction, point, finite, kinds, w, v):
    """Row ``k``'s results from the pitches and unit θ (``runtime.h_rows``'s last steps): twists
    Ĵθ (unscaled by 2**e0), axes and points from the twists scaled by a power of two (exact)."""
    for c in range(n):
        wmax = 0.0
        vmax = 0.0
        for i in range(3):
            x = 0.0
            y = 0.0
            for j in range(n):
                x += A[i, j] * TH[j, c]
                y += A[3 + i, j] * TH[j, c]
            w[i] = x
            v[i] = y
            wmax = max(wmax, abs(x))
            vmax = max(vmax, abs(y))
        for i in range(3):
            twist[k, i, c] = math.ldexp(w[i], e0)
            twist[k, 3 + i, c] = math.ldexp(v[i], e0)
        for j in range(n):
            theta[k, j, c] = TH[j, c]
        hc = hs[c]
        pitch[k, c] = hc
        fin = math.isfinite(hc)
        finite[k, c] = fin
        kinds[k, c] = KIND_SCREW if fin else KIND_TRANSLATION
        if fin:
            ew = math.frexp(wmax)[1]
            ww = 0.0
            for i in range(3):
                w[i] = math.ldexp(w[i], -ew)
                v[i] = math.ldexp(v[i], -ew)
                ww += w[i] * w[i]
            nw = math.sqrt(ww)
            for i in range(3):
                direction[k, i, c] = w[i] / nw
            point[k, 0, c] = (w[1] * v[2] - w[2] * v[1]) / ww
            point[k, 1, c] = (w[2] * v[0] - w[0] * v[2]) / ww
            point[k, 2, c] = (w[0] * v[1] - w[1] * v[0]) / ww
        else:
            ev = math.frexp(vmax)[1]
            vv = 0.0
            for i in range(3):
                v[i] = math.ldexp(v[i], -ev)
                vv += v[i] * v[i]
            nv = math.sqrt(vv)
            for i in range(3):
                direction[k, i, c] = v[i] / nv
                point[k, i, c] = math.nan


@jit
def _block(J, idx, m0, m1, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left):
    """Rows ``idx[m0:m1]`` of the batch ``J`` (N, 6, n, unscaled): each scaled by the power of two
    at its largest entry (as ``runtime.jacobian_batch``), its screws written, or ``left[m] = 1``."""
    n = J.shape[2]
    ws = np.zeros((_NW, 6, 6))
    vs = np.zeros((_NV, 6))
    e = np.zeros(6, np.int64)
    order = np.zeros(6, np.int64)
    A = np.empty((6, n))
    hs = np.empty(6)
    w = np.empty(3)
    v = np.empty(3)
    TH = ws[_VEC]
    one_ref = ref.shape[0] == 1
    for m in range(m0, m1):
        k = idx[m]
        big = 0.0
        for i in range(6):
            for j in range(n):
                big = max(big, abs(J[k, i, j]))
        e0 = frexp_exponent(big)
        sc = pow2(-e0)
        for i in range(6):
            for j in range(n):
                A[i, j] = J[k, i, j] * sc
        kr = 0 if one_ref else k
        rw = math.ldexp(ref[kr, 0], -e0)
        rv = math.ldexp(ref[kr, 1], -e0)
        if _row(A, n, rw, rv, rtol, ws, vs, e, order, hs, TH):
            _write(J, k, n, A, e0, hs, TH, pitch, theta, twist, direction, point, finite, kinds, w, v)
            left[m] = 0
        else:
            left[m] = 1


@jit
def _serial(J, idx, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left):
    M = idx.shape[0]
    _block(J, idx, 0, M, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left)
    worst = 0
    for m in range(M):
        worst = max(worst, left[m])
    return worst


@pjit
def _parallel(J, idx, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left):
    M = idx.shape[0]
    nb = (M + BLOCK - 1) // BLOCK
    for b in prange(nb):
        _block(J, idx, b * BLOCK, min(M, (b + 1) * BLOCK), rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left)


#: The joint counts this route takes (the compiled h-basis kernels' sizes).
SIZES = (2, 3)


def finish_rows(J, i, rtol, ref, bufs):
    """The rows ``i`` of the batch ``J`` (N, 6, n, unscaled; references ``ref`` (N, 2) or (1, 2))
    that the compiled closed forms flagged (:data:`compiled.ROW_DEGENERATE`): their screws into
    ``bufs`` (the ``(N, ...)`` result arrays of ``compiled.h_buffers``) where this route decides
    them; returns the indices of the rows left to the NumPy route (``runtime.h_rows``)."""
    n = J.shape[2]
    if n not in SIZES or i.size == 0:
        return i
    idx = np.ascontiguousarray(i, dtype=np.int64)
    left = np.zeros(idx.size, np.int8)
    run_rows(_parallel, _serial, idx.size, J, idx, float(rtol), ref, *bufs, left, rows_per_item=BLOCK)
    return idx[left != 0]
