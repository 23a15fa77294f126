"""One row of the compiled singular-g route (:mod:`.h_singular`): the NumPy route's steps
(``runtime._decide_batch`` for the decisions, then ``runtime._h_batch``) on one scaled
configuration ``A`` (6 × n, n = 2 or 3), each decision the policy's rule function compiled,
taken only where it holds by :data:`policy.MARGIN` (else the row is left to the NumPy route).

For n ≤ 3 with a rank r of Jω and t = n − r translations both at least 1, min(r, t) = 1: the
coupling matrix ``Ds Bc Db`` and ``Bc`` are vectors (one singular value, their norm; ``Bc⁺ =
Bcᵀ/‖Bc‖²``, above ``numpy.linalg.pinv``'s cut-off whenever Bc ≠ 0), and the compressed pencil
is at most 2 × 2. So the linear algebra is one Jacobi rotation (:mod:`.jacobi_numba`): the SVDs
(one-sided Jacobi: the rank and self-motion decisions need the small singular values to a
relative accuracy, far below what the eigenvalues of a Gram matrix resolve), BtᵀBt's
eigenvectors as Bt's right singular vectors (its least eigenvalue σ_min(Bt)², more accurate than
the closed form the policy's gate allows for, :data:`policy.EIGEN_ERROR`), and the pencil's 2 × 2
eigen-solve (one rotation: the pitches as accurate as LAPACK's ``eigh``). The SVD of the
column-scaled Jωt = Jω D is Jω's own, scaled, when D is one power of two on Jω's nonzero columns
(Jacobi commutes with an exact scaling: the same result as recomputing it); else it is computed.

:func:`decisions` and :func:`screws` are compiled once each and called (``compiled.called``: no
wrappers, no LLVM inlining: a call costs less here than the larger inlined driver, and LLVM
optimises less); the small helpers are ``compiled.inlined``. A return code above 0 names the
step that left the row.
"""

import math

import numpy as np
from numba.extending import overload

from . import policy
from .compiled import called, frexp_exponent, inlined, pow2_normal
from .jacobi_numba import eigh2, svd
from .rows_numba import sign2, sign3

__all__ = ["decisions", "screws", "ldexp", "exponent"]

# The policy's scalar helpers as compiled code sees them (its rule functions dispatch on arrays):
# the scalar branch, which is the policy's own function.
overload(policy._max)(lambda a, b: policy._max_scalar)
overload(policy._where)(lambda cond, a, b: policy._where_scalar)

_rank_tolerance = inlined(policy.rank_tolerance)
_equilibration_scales = inlined(policy.equilibration_scales)
_coupling_tolerance = inlined(policy.coupling_tolerance)
_self_motion_threshold = inlined(policy.self_motion_threshold)
_translation_gate = inlined(policy.translation_gate)
_translation_lower_bound = inlined(policy.translation_lower_bound)

MARGIN = policy.MARGIN
#: ``compiled.frexp_exponent``, typed once (numba inlines its IR at every call site).
exponent = inlined(frexp_exponent.py_func)


@inlined
def ldexp(x, k):
    """``math.ldexp(x, k)`` (the same correctly rounded value: a product by an exact power of two),
    without the libm call where 2**k is a normal float."""
    if -1022 <= k <= 1023:
        return x * pow2_normal(k)
    return math.ldexp(x, k)


@inlined
def _decided(x, tol):
    """Whether ``x`` is on one side of ``tol`` by the policy's margin."""
    return x > MARGIN * tol or x * MARGIN <= tol


@inlined
def _column_exponents(A, n, rw, rv, rtol, e):
    """:func:`policy.column_exponents_rows` for one row ``A`` (6 × n) with references ``rw, rv``,
    its steps in order (the rule is :func:`policy.equilibration_scales`): the column exponents into
    ``e``; returns the row-block exponents ``a, b``."""
    wn0 = vn0 = wn1 = vn1 = wn2 = vn2 = 0.0
    for i in range(3):
        wn0 += A[i, 0] * A[i, 0]
        vn0 += A[3 + i, 0] * A[3 + i, 0]
        wn1 += A[i, 1] * A[i, 1]
        vn1 += A[3 + i, 1] * A[3 + i, 1]
        if n == 3:
            wn2 += A[i, 2] * A[i, 2]
            vn2 += A[3 + i, 2] * A[3 + i, 2]
    wn0, vn0, wn1, vn1 = math.sqrt(wn0), math.sqrt(vn0), math.sqrt(wn1), math.sqrt(vn1)
    wn2, vn2 = math.sqrt(wn2), math.sqrt(vn2)
    big_w = max(max(max(wn0, wn1), wn2), rw)
    big_v = max(max(max(vn0, vn1), vn2), rv)
    a = exponent(big_w) if big_w > 0 else 0
    b = exponent(big_v) if big_v > 0 else 0
    c0 = max(ldexp(wn0, -a), ldexp(vn0, -b))
    c1 = max(ldexp(wn1, -a), ldexp(vn1, -b))
    c2 = max(ldexp(wn2, -a), ldexp(vn2, -b))
    largest = max(max(max(ldexp(rw, -a), ldexp(rv, -b)), max(c0, c1)), c2)
    e[0] = exponent(_equilibration_scales(c0, largest, rtol))
    e[1] = exponent(_equilibration_scales(c1, largest, rtol))
    e[2] = exponent(_equilibration_scales(c2, largest, rtol)) if n == 3 else 0
    return a, b


@called
def decisions(A, n, rw, rv, rtol, X, V, s, P, e, W6, Q, w):
    """The decisions of ``runtime._decide_batch`` on the row ``A`` (6 × n): the rank r of Jω by
    the margin, and no self-motion, certainly (the policy's gate on a lower bound of σ_min(Jv N),
    else its own count on the equilibrated J̃, by the margin); the column exponents into ``e``.
    ``X, V, s`` receive Jω's SVD (kept for :func:`screws`); ``W6``, ``Q``, ``w``: work arrays.
    Returns ``(code, r)``: code 0, or the step that left the row."""
    for i in range(3):
        for j in range(n):
            X[i, j] = A[i, j]
    if not svd(X, np.int64(3), n, V, s):
        return 1, 0
    tol = _rank_tolerance(s[0], rtol, rw)
    r = 0
    for i in range(n):
        if not _decided(s[i], tol):
            return 2, 0
        if s[i] > tol:
            r += 1
    t = n - r
    if r == 0 or t == 0:
        return 3, 0
    # P = Jv N (N = null(Jω) = V[:, r:]), the least eigenvalue of PᵀP (t = 2: σ_min(P)², the SVD)
    trace = 0.0
    for i in range(3):
        for c in range(t):
            x = 0.0
            for j in range(n):
                x += A[3 + i, j] * V[j, r + c]
            P[i, c] = x
            trace += x * x
    lam_min = trace
    if t == 2:
        if not svd(P, np.int64(3), np.int64(2), Q, w):
            return 4, 0
        lam_min = w[1] * w[1]
    jv = 0.0
    for i in range(3, 6):
        for j in range(n):
            jv += A[i, j] * A[i, j]
    jv = math.sqrt(jv)
    low = _translation_lower_bound(lam_min, trace, jv, s[0], s[r - 1])
    ea, eb = _column_exponents(A, n, rw, rv, rtol, e)
    if _translation_gate(s[r - 1], s[0], low, jv, rw, rv, n, rtol):
        return 0, r
    # the gate does not clear it (e.g. columns of very different sizes): the policy's count itself,
    # on the singular values of the equilibrated J̃ = P J D, by the margin
    for i in range(6):
        for j in range(n):
            W6[i, j] = ldexp(A[i, j], -(ea if i < 3 else eb) - e[j])
    if not svd(W6, np.int64(6), n, Q, w):
        return 5, 0
    if not w[n - 1] > MARGIN * _self_motion_threshold(w[0], rtol):
        return 6, 0
    return 0, r


@inlined
def _unit_rate(F, c, n, e, out, oc):
    """Column ``c`` of ``F`` (joint rates of the column-scaled J) as the unit θ along ``D x``
    (``D = diag(2**-e)``, as ``runtime._unit_rates_rows``) with the sign convention, into column
    ``oc`` of ``out``: ``D x`` scaled by the power of two at its largest entry first (exact)."""
    top = 0
    found = False
    for j in range(n):
        if F[j, c] != 0.0:
            k = exponent(F[j, c]) - e[j]
            if not found or k > top:
                top = k
            found = True
    x = 0.0
    for j in range(n):
        out[j, oc] = ldexp(F[j, c], -e[j] - top)
        x += out[j, oc] * out[j, oc]
    nrm = math.sqrt(x)
    for j in range(n):
        out[j, oc] /= nrm
    sg = sign3(out[0, oc], out[1, oc], out[2, oc]) if n == 3 else sign2(out[0, oc], out[1, oc])
    for j in range(n):
        out[j, oc] *= sg


@called
def screws(A, n, r, rtol, e, AT, X, V, s, P, R, S, F, TH, hs):
    """``runtime._h_batch`` on the row ``A`` (6 × n, rank r of Jω, no self-motion; ``e`` its
    column exponents; ``X, V, s`` Jω's SVD from :func:`decisions`; ``AT`` receives the column-scaled
    row): the pitches into ``hs[:n]`` (finite
    ones decreasing, then a (−∞, +∞) pair for a coupled translation, then +∞ for an uncoupled one)
    and the unit θ into the columns of ``TH``. Returns 0, or the step that left the row."""
    t = n - r
    # the columns scaled by the policy's equilibration: Jωt = Jω D, Jvt = Jv D (AT)
    uniform = True  # whether D is one power of two on Jω's nonzero columns
    ec = 0
    found = False
    for j in range(n):
        for i in range(6):
            AT[i, j] = ldexp(A[i, j], -e[j])
        if A[0, j] != 0.0 or A[1, j] != 0.0 or A[2, j] != 0.0:
            uniform = uniform and (not found or e[j] == ec)
            ec = e[j]
            found = True
    if uniform:  # then Jωt = Jω 2**-ec exactly, and so is its SVD (Jacobi commutes with it): Jω's, scaled
        for j in range(n):
            s[j] = ldexp(s[j], -ec)
            for i in range(3):
                X[i, j] = ldexp(X[i, j], -ec)
    else:  # the SVD of Jωt (X = Jωt V)
        for i in range(3):
            for j in range(n):
                X[i, j] = AT[i, j]
        if not svd(X, np.int64(3), n, V, s):
            return 7
    if t == 2:  # Nt = V[:, r:] turned to the eigenvectors of BtᵀBt, decreasing (r = 1): Bt's right singular vectors
        for i in range(3):
            for c in range(2):
                P[i, c] = AT[3 + i, 0] * V[0, 1 + c] + AT[3 + i, 1] * V[1, 1 + c] + AT[3 + i, 2] * V[2, 1 + c]
        if not svd(P, np.int64(3), np.int64(2), S, hs):
            return 8
        for j in range(3):
            x = V[j, 1]
            y = V[j, 2]
            V[j, 1] = x * S[0, 0] + y * S[1, 0]
            V[j, 2] = x * S[0, 1] + y * S[1, 1]
    # Jvt V (P: Bv = Jvt Qr, then Bt = Jvt Nt), Ar = Qrᵀ g0t Qr = Wᵀ Bv + Bvᵀ W (S; g0t = Jωtᵀ Jvt + Jvtᵀ
    # Jωt, W = Jωt Qr: the SVD's columns X[:, :r]), Bc = Wᵀ Bt (R)
    for i in range(3):
        for c in range(n):
            x = 0.0
            for j in range(n):
                x += AT[3 + i, j] * V[j, c]
            P[i, c] = x
    for a in range(r):
        for b in range(r):
            S[a, b] = (X[0, a] * P[0, b] + X[1, a] * P[1, b] + X[2, a] * P[2, b]) + (
                P[0, a] * X[0, b] + P[1, a] * X[1, b] + P[2, a] * X[2, b]
            )
        for c in range(t):
            R[a, c] = X[0, a] * P[0, r + c] + X[1, a] * P[1, r + c] + X[2, a] * P[2, r + c]
    # the coupling: the one principal cosine (the norm of Ds Bc Db), the policy's tolerance
    sb_max = 0.0
    sb_min = math.inf
    for c in range(t):
        x = math.sqrt(P[0, r + c] * P[0, r + c] + P[1, r + c] * P[1, r + c] + P[2, r + c] * P[2, r + c])
        F[2, c] = x  # sb
        sb_max = max(sb_max, x)
        sb_min = min(sb_min, x)
    cs = 0.0
    bc = 0.0
    for a in range(r):
        for c in range(t):
            y = R[a, c] / s[a] / F[2, c]
            F[0, a + c] = y  # Y (a vector: r = 1 or t = 1)
            cs += y * y
            bc += R[a, c] * R[a, c]
    cs = math.sqrt(cs)
    tol_c = _coupling_tolerance(s[0] / s[r - 1], sb_max / sb_min, rtol)
    if not _decided(cs, tol_c):
        return 9
    k = 1 if cs > tol_c else 0
    if t - k > 1:
        return 10  # two uncoupled translations (NumPy's basis between them is LAPACK's choice)
    q = r - k
    # the translations Nt Db v (v: the right singular vectors of Y, t × t), after the screws
    y0 = F[0, 0] / cs if t == 2 else 1.0  # (t = 2, r = 1: v₀ = Yᵀ/cs, v₁ ⊥ v₀; t = 1: v₀ = 1)
    y1 = F[0, 1] / cs if t == 2 else 0.0
    col = q
    for c in range(t):
        v0 = y0 if c == 0 else -y1
        v1 = y1 if c == 0 else y0
        for j in range(n):
            x = V[j, r] * (v0 / F[2, 0])
            if t == 2:
                x += V[j, r + 1] * (v1 / F[2, 1])
            X[3 + j, c] = x
        _unit_rate(X[3:], c, n, e, TH, col)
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
        return 0
    return _pencil(X, V, s, R, S, F, TH, hs, n, r, t, k, q, cs, bc, e)


@inlined
def _pencil(X, V, s, R, S, F, TH, hs, n, r, t, k, q, cs, bc, e):
    """The finite pitches of the compressed pencil on ``Z = Ds U[:, k:]`` (q = r − k ≤ 2) and
    their unit θ (``Qr X1``, plus ``Nt Bc⁺ rhs`` with a coupled translation) into columns 0 … q−1."""
    # Z (r × q, into X[:r]): Ds itself (k = 0), else Ds u⊥ (r = 2: u = Y/cs, the first left singular vector)
    for a in range(r):
        for b in range(q):
            if k == 0:
                X[a, b] = 1.0 / s[a] if a == b else 0.0
            else:
                X[a, b] = ((-F[0, 1] if a == 0 else F[0, 0]) / cs) / s[a]
    # M = Zᵀ Ar Z, G = Zᵀ diag(λ) Z = L Lᵀ (q ≤ 2), C = L⁻¹ M L⁻ᵀ
    m00 = 0.0
    m01 = 0.0
    m11 = 0.0
    g00 = 0.0
    g01 = 0.0
    g11 = 0.0
    for a in range(r):
        lam = s[a] * s[a]
        za0 = X[a, 0]
        za1 = X[a, 1] if q == 2 else 0.0
        sz0 = 0.0
        sz1 = 0.0
        for b in range(r):
            sz0 += S[a, b] * X[b, 0]
            if q == 2:
                sz1 += S[a, b] * X[b, 1]
        m00 += za0 * sz0
        m01 += za0 * sz1
        m11 += za1 * sz1
        g00 += za0 * (lam * za0)
        g01 += za0 * (lam * za1)
        g11 += za1 * (lam * za1)
    l00 = math.sqrt(g00)
    l10 = g01 / l00
    d = g11 - l10 * l10
    if not (g00 > 0.0 and (q == 1 or d > 0.0)):
        return 11
    l11 = math.sqrt(d) if q == 2 else 1.0
    i00 = 1.0 / l00  # Li = L⁻¹ (lower)
    i11 = 1.0 / l11
    i10 = -l10 * i00 / l11
    t00 = i00 * m00  # Li M
    t01 = i00 * m01
    t10 = i10 * m00 + i11 * m01
    t11 = i10 * m01 + i11 * m11
    c00 = t00 * i00
    c01 = (t00 * i10 + t01 * i11 + t10 * i00) / 2  # (C + Cᵀ)/2
    c11 = t10 * i10 + t11 * i11
    if q == 2:
        mu0, mu1, y00, y10, y01, y11 = eigh2(c00, c01, c11)
    else:
        mu0, mu1, y00, y10, y01, y11 = c00, 0.0, 1.0, 0.0, 0.0, 1.0
    # X1 = Z Liᵀ Y (r × q, into F), h = μ/2, θ = Qr X1 (into X[3:])
    w00 = i00 * y00 + i10 * y10  # Liᵀ Y
    w01 = i00 * y01 + i10 * y11
    w10 = i11 * y10
    w11 = i11 * y11
    for a in range(r):
        F[a, 0] = X[a, 0] * w00 + (X[a, 1] * w10 if q == 2 else 0.0)
        F[a, 1] = X[a, 0] * w01 + (X[a, 1] * w11 if q == 2 else 0.0)
    for c in range(q):
        hs[c] = (mu0 if c == 0 else mu1) / 2
        for j in range(n):
            x = 0.0
            for a in range(r):
                x += V[j, a] * F[a, c]
            X[3 + j, c] = x
        if k:  # + Nt Bc⁺ rhs, rhs = 2h λ X1 − Ar X1, Bc⁺ = Bcᵀ/‖Bc‖² (Bc a vector; ‖Bc‖ > pinv's cut-off)
            for d in range(t):
                x = 0.0
                for a in range(r):
                    ax = 0.0
                    for b in range(r):
                        ax += S[a, b] * F[b, c]
                    x += R[a, d] * ((2 * hs[c]) * ((s[a] * s[a]) * F[a, c]) - ax)
                x = x / bc
                for j in range(n):
                    X[3 + j, c] += V[j, r + d] * x
        _unit_rate(X[3:], c, n, e, TH, c)
    return 0
