"""Ball's principal screws of rows whose g is singular, compiled (numba): the h-basis rows the
compiled closed forms flag because Jω is rank-deficient (a pure-translation column, as in every
3-RPS configuration), batched on ``numba.get_num_threads()`` threads.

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
  (the gate the compiled 4–6-DOF kernels use), else the policy's own count: the least singular
  value of the equilibrated J̃ above :func:`policy.self_motion_threshold` by the margin;
* the column equilibration of :func:`policy.column_exponents_rows`;
* the coupled translations by principal cosines against :func:`policy.coupling_tolerance` (by
  the margin), the compressed pencil for the finite pitches, the (−∞, +∞) pairs and the +∞
  translations, the pseudo-inverse's cut-off of ``numpy.linalg.pinv`` (by the margin), unit
  rates with the sign convention.

The compiled h-basis kernels (n = 2, 3) hand it their degenerate rows (``compiled.finish_h``;
at least :data:`MIN_ROWS` of them, else the NumPy route takes them at once). The small matrices
(n ≤ 3, so every dimension is at most 3 but the 6 rows of J) live in one work array at fixed row
offsets; loops run over a constant 3 with a guard, which LLVM unrolls. The steps and the small
helpers are inlined into the row (numba IR inlining); the Jacobi solvers and the row are called
(inlining them too ran about 1.2x faster but compiled about 7x longer; docs/performance.md).

A row this route cannot decide with certainty is left to the NumPy route (``runtime.h_rows``),
which then writes all of it: a decision within the margin of its threshold, a self-motion, Jω of
rank 0 or n, more than three null directions, two or more coupled translations or two or more
uncoupled ones (NumPy's basis among them is LAPACK's choice), a Jacobi sweep that did not
converge.
"""

import math
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np
from numba.extending import overload

from . import policy
from .compiled import (
    PARALLEL_CHUNK,
    PARALLEL_MIN,
    _compiler,
    first_call,
    frexp_exponent,
    ijit,
    jit,
    pow2,
    pow2_normal,
)
from .runtime import EPS_LSTSQ, KIND_SCREW, KIND_TRANSLATION

__all__ = ["finish_rows", "compiled_rows", "SIZES", "MIN_ROWS"]

# The policy's scalar helpers as compiled code sees them (its rule functions dispatch on arrays):
# the scalar branch, which is the policy's own function.
overload(policy._max)(lambda a, b: policy._max_scalar)
overload(policy._where)(lambda cond, a, b: policy._where_scalar)

#: The policy's rules, compiled (inlined where they are called).
_rank_tolerance = ijit(policy.rank_tolerance)
_equilibration_scales = ijit(policy.equilibration_scales)
_coupling_tolerance = ijit(policy.coupling_tolerance)
_self_motion_threshold = ijit(policy.self_motion_threshold)
_translation_gate = ijit(policy.translation_gate)
_translation_lower_bound = ijit(policy.translation_lower_bound)
_sign_index = ijit(policy.sign_index)

MARGIN = policy.MARGIN
_EPS = policy.EPS
#: The driver: as :data:`compiled.jit`, and without the GIL (threads run it side by side; no
#: ``prange``: a parallel driver would double the compile time).
_nogil = _compiler(nogil=True)
#: Jacobi sweeps at most (quadratic convergence: 4–6 for these sizes); a row that needs more is left.
_SWEEPS = 30


@jit
def _svd(W, A, m, n, V, vs, s):
    """One-sided Jacobi (Hestenes) on the ``m × n`` block of ``A`` (m ≤ 6, n ≤ 3): ``A ← A V`` with orthogonal
    columns of decreasing norms ``s`` (n of them), ``V`` (n × n) orthogonal. False: no convergence."""
    for i in range(3):
        if i < n:
            for j in range(3):
                if j < n:
                    W[V + i, j] = 1.0 if i == j else 0.0
    converged = False
    for _ in range(_SWEEPS):
        converged = True
        for p in range(3):
            if p < n - 1:
                for q in range(3):
                    if p + 1 <= q < n:
                        al = 0.0
                        be = 0.0
                        ga = 0.0
                        for i in range(6):
                            if i < m:
                                x = W[A + i, p]
                                y = W[A + i, q]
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
                        for i in range(6):
                            if i < m:
                                x = W[A + i, p]
                                y = W[A + i, q]
                                W[A + i, p] = c * x - sn * y
                                W[A + i, q] = sn * x + c * y
                        for i in range(3):
                            if i < n:
                                x = W[V + i, p]
                                y = W[V + i, q]
                                W[V + i, p] = c * x - sn * y
                                W[V + i, q] = sn * x + c * y
        if converged:
            break
    for j in range(3):
        if j < n:
            x = 0.0
            for i in range(6):
                if i < m:
                    x += W[A + i, j] * W[A + i, j]
            vs[s, j] = math.sqrt(x)
    for j in range(3):  # decreasing (selection sort: columns of A and V with their norms)
        if j < n - 1:
            b = j
            for i in range(3):
                if j + 1 <= i < n:
                    if vs[s, i] > vs[s, b]:
                        b = i
            if b != j:
                vs[s, j], vs[s, b] = vs[s, b], vs[s, j]
                for i in range(6):
                    if i < m:
                        W[A + i, j], W[A + i, b] = W[A + i, b], W[A + i, j]
                for i in range(3):
                    if i < n:
                        W[V + i, j], W[V + i, b] = W[V + i, b], W[V + i, j]
    return converged


@jit
def _eigh(W, S, n, Q, vs, w):
    """Cyclic Jacobi on the symmetric ``n × n`` block of ``S`` (overwritten): eigenvalues ``w``
    decreasing and unit eigenvectors, the columns of ``Q``. False: no convergence."""
    for i in range(3):
        if i < n:
            for j in range(3):
                if j < n:
                    W[Q + i, j] = 1.0 if i == j else 0.0
    converged = False
    for _ in range(_SWEEPS):
        converged = True
        for p in range(3):
            if p < n - 1:
                for q in range(3):
                    if p + 1 <= q < n:
                        apq = W[S + p, q]
                        if apq == 0.0 or abs(apq) <= _EPS * math.sqrt(abs(W[S + p, p])) * math.sqrt(abs(W[S + q, q])):
                            continue
                        converged = False
                        tau = (W[S + q, q] - W[S + p, p]) / (2.0 * apq)
                        if abs(tau) > 1e150:
                            t = 0.5 / tau
                        else:
                            t = math.copysign(1.0, tau) / (abs(tau) + math.sqrt(1.0 + tau * tau))
                        c = 1.0 / math.sqrt(1.0 + t * t)
                        sn = c * t
                        for k in range(3):
                            if k < n:
                                x = W[S + k, p]
                                y = W[S + k, q]
                                W[S + k, p] = c * x - sn * y
                                W[S + k, q] = sn * x + c * y
                        for k in range(3):
                            if k < n:
                                x = W[S + p, k]
                                y = W[S + q, k]
                                W[S + p, k] = c * x - sn * y
                                W[S + q, k] = sn * x + c * y
                        W[S + p, q] = 0.0
                        W[S + q, p] = 0.0
                        for k in range(3):
                            if k < n:
                                x = W[Q + k, p]
                                y = W[Q + k, q]
                                W[Q + k, p] = c * x - sn * y
                                W[Q + k, q] = sn * x + c * y
        if converged:
            break
    for j in range(3):
        if j < n:
            vs[w, j] = W[S + j, j]
    for j in range(3):
        if j < n - 1:
            b = j
            for i in range(3):
                if j + 1 <= i < n:
                    if vs[w, i] > vs[w, b]:
                        b = i
            if b != j:
                vs[w, j], vs[w, b] = vs[w, b], vs[w, j]
                for i in range(3):
                    if i < n:
                        W[Q + i, j], W[Q + i, b] = W[Q + i, b], W[Q + i, j]
    return converged


@ijit
def _column_exponents(W, A, n, rw, rv, rtol, e, vs, wn, vn):
    """:func:`policy.column_exponents_rows` for one row ``A`` (6 × n) with references ``rw, rv``:
    the column exponents into ``e`` (its steps in order; the rule is
    :func:`policy.equilibration_scales`); returns the row-block exponents ``a, b``."""
    for j in range(3):
        if j < n:
            x = W[A + 0, j] * W[A + 0, j]
            x += W[A + 1, j] * W[A + 1, j]
            x += W[A + 2, j] * W[A + 2, j]
            y = W[A + 3, j] * W[A + 3, j]
            y += W[A + 4, j] * W[A + 4, j]
            y += W[A + 5, j] * W[A + 5, j]
            vs[wn, j] = math.sqrt(x)
            vs[vn, j] = math.sqrt(y)
    big_w = vs[wn, 0]
    big_v = vs[vn, 0]
    for j in range(3):
        if 1 <= j < n:
            big_w = max(big_w, vs[wn, j])
            big_v = max(big_v, vs[vn, j])
    big_w = max(big_w, rw)
    big_v = max(big_v, rv)
    a = frexp_exponent(big_w) if big_w > 0 else 0
    b = frexp_exponent(big_v) if big_v > 0 else 0
    largest = max(_ldexp(rw, -a), _ldexp(rv, -b))
    for j in range(3):
        if j < n:
            vs[wn, j] = max(_ldexp(vs[wn, j], -a), _ldexp(vs[vn, j], -b))  # the column's size
    for j in range(3):
        if j < n:
            largest = max(largest, vs[wn, j])
    for j in range(3):
        if j < n:
            e[j] = frexp_exponent(_equilibration_scales(vs[wn, j], largest, rtol))
    return a, b


@ijit
def _unit_rate(W, X, c, n, e, out, oc, vs, mag):
    """Column ``c`` of ``X`` (joint rates of the column-scaled J) as the unit θ along ``D x``
    (``D = diag(2**-e)``, as ``runtime._unit_rates_rows``) with the sign convention, into column
    ``oc`` of ``out``."""
    top = 0
    found = False
    for j in range(3):
        if j < n:
            if W[X + j, c] != 0.0:
                k = frexp_exponent(W[X + j, c]) - e[j]
                if not found or k > top:
                    top = k
                found = True
    for j in range(3):
        if j < n:
            vs[mag, j] = _ldexp(W[X + j, c], -e[j] - top)
    x = 0.0
    for j in range(3):
        if j < n:
            x += vs[mag, j] * vs[mag, j]
    nrm = math.sqrt(x)
    for j in range(3):
        if j < n:
            W[out + j, oc] = vs[mag, j] / nrm
            vs[mag, j] = abs(W[out + j, oc])
    if W[out + _sign_index(vs[mag, :n]), oc] < 0:
        for j in range(3):
            if j < n:
                W[out + j, oc] = -W[out + j, oc]


@ijit
def _ldexp(x, k):
    """``math.ldexp(x, k)`` (the same correctly rounded value: a product by an exact power of two),
    without the libm call where 2**k is a normal float."""
    if -1022 <= k <= 1023:
        return x * pow2_normal(k)
    return math.ldexp(x, k)


@ijit
def _decided(x, tol):
    """Whether ``x`` is on one side of ``tol`` by the policy's margin."""
    return x > MARGIN * tol or x * MARGIN <= tol


@ijit
def _matmul(W, A, B, m, l, n, C, a0, b0):
    """``W[C + :m, :n] = W[A + :m, a0:a0+l] @ W[B + b0:b0+l, :n]`` (blocks of the work arrays)."""
    for i in range(3):
        if i < m:
            for j in range(3):
                if j < n:
                    x = 0.0
                    for k in range(3):
                        if k < l:
                            x += W[A + i, a0 + k] * W[B + b0 + k, j]
                    W[C + i, j] = x


#: The work matrices of one row (6 × 6 each), as row offsets into one work array ``W`` (no views:
#: each is ``W[off + i, j]``): the row itself, then the intermediate matrices of the steps.
_A, _X, _V, _V2, _AT, _P, _Q, _R, _S, _T, _Y, _Z, _G, _LI, _X1, _THQ, _F, _BP, _V4, _VEC = range(0, 120, 6)
_NW = 120
#: The work vectors (length 6), as rows of one array ``vs``.
_SV, _SV2, _SV3, _SV4, _W, _WN, _VN, _MAG, _H, _SB = range(10)
_NV = 10


@ijit
def _decisions(W, vs, n, rw, rv, rtol, e):
    """The decisions of ``runtime._decide_batch`` on the row ``W[_A:]``: the rank r of Jω by the
    margin, and no self-motion, certainly (the policy's gate, else its own count by the margin);
    the column exponents into ``e``. Returns ``(code, r)``: code 0, or the step that left the row."""
    # --- the decisions (runtime._decide_batch): the rank of Jω by the margin
    for i in range(3):
        for j in range(3):
            if j < n:
                W[_X + i, j] = W[_A + i, j]
    if not _svd(W, _X, 3, n, _V, vs, _SV):
        return 1, 0
    tol = _rank_tolerance(vs[_SV, 0], rtol, rw)
    r = 0
    for i in range(3):
        if i < n:
            if not _decided(vs[_SV, i], tol):
                return 2, 0
            if vs[_SV, i] > tol:
                r += 1
    t = n - r
    if r == 0 or t == 0 or t > 3:
        return 3, 0
    # no self-motion, certainly: the policy's gate on a lower bound of σ_min(Jv N), N = null(Jω)
    trace = 0.0
    for i in range(3):
        for c in range(3):
            if c < t:
                x = 0.0
                for j in range(3):
                    if j < n:
                        x += W[_A + 3 + i, j] * W[_V + j, r + c]
                W[_P + i, c] = x
                trace += x * x
    lam_min = trace
    if t > 1:
        for a in range(3):
            if a < t:
                for b in range(3):
                    if b < t:
                        x = 0.0
                        for i in range(3):
                            x += W[_P + i, a] * W[_P + i, b]
                        W[_S + a, b] = x
        if not _eigh(W, _S, t, _Q, vs, _W):
            return 4, 0
        lam_min = vs[_W, t - 1]
    jv = 0.0
    for i in range(3, 6):
        for j in range(3):
            if j < n:
                jv += W[_A + i, j] * W[_A + i, j]
    jv = math.sqrt(jv)
    low = _translation_lower_bound(lam_min, trace, jv, vs[_SV, 0], vs[_SV, r - 1])
    ea, eb = _column_exponents(W, _A, n, rw, rv, rtol, e, vs, _WN, _VN)
    if not _translation_gate(vs[_SV, r - 1], vs[_SV, 0], low, jv, rw, rv, n, rtol):
        # the gate does not clear it (e.g. columns of very different sizes): the policy's count
        # itself, on the singular values of the equilibrated J̃ = P J D, by the margin
        for i in range(6):
            for j in range(3):
                if j < n:
                    W[_X + i, j] = _ldexp(W[_A + i, j], -(ea if i < 3 else eb) - e[j])
        if not _svd(W, _X, 6, n, _V, vs, _SV3):
            return 5, 0
        thr = _self_motion_threshold(vs[_SV3, 0], rtol)
        if not vs[_SV3, n - 1] > MARGIN * thr:
            return 6, 0
    return 0, r


@ijit
def _scaled_svd(W, vs, n, r, t, e):
    """``runtime._h_batch``'s column-scaled Jωt = Jω D, its SVD, and Nt turned to BtᵀBt's
    eigenvectors. Returns 0, or the step that left the row."""
    # --- runtime._h_batch: the columns scaled by the policy's equilibration, the SVD of Jωt
    for i in range(6):
        for j in range(3):
            if j < n:
                W[_AT + i, j] = _ldexp(W[_A + i, j], -e[j])
    for i in range(3):
        for j in range(3):
            if j < n:
                W[_X + i, j] = W[_AT + i, j]
    if not _svd(W, _X, 3, n, _V2, vs, _SV2):
        return 7
    if t > 1:  # Nt = W[_V2 + :, r:] turned to the eigenvectors of BtᵀBt, decreasing
        for i in range(3):
            for c in range(3):
                if c < t:
                    x = 0.0
                    for j in range(3):
                        if j < n:
                            x += W[_AT + 3 + i, j] * W[_V2 + j, r + c]
                    W[_P + i, c] = x
        for a in range(3):
            if a < t:
                for b in range(3):
                    if b < t:
                        x = 0.0
                        for i in range(3):
                            x += W[_P + i, a] * W[_P + i, b]
                        W[_S + a, b] = x
        if not _eigh(W, _S, t, _Q, vs, _W):
            return 8
        _matmul(W, _V2, _Q, n, t, t, _R, r, 0)
        for j in range(3):
            if j < n:
                for c in range(3):
                    if c < t:
                        W[_V2 + j, r + c] = W[_R + j, c]
    return 0


@ijit
def _products(W, vs, n, r, t):
    """``W = Jωt Qr``, ``Bt = Jvt Nt``, ``A = Qrᵀ g0t Qr`` and ``Bc = Wᵀ Bt`` (``_h_batch``'s)."""
    # W = Jωt Qr (W[_X + :, :r]), Bt = Jvt Nt (W[_P + :, r:]), A = Qrᵀ g0t Qr (S), Bc = Wᵀ Bt (R)
    for i in range(3):
        for c in range(3):
            if c < n:
                x = 0.0
                y = 0.0
                for j in range(3):
                    if j < n:
                        x += W[_AT + i, j] * W[_V2 + j, c]
                        y += W[_AT + 3 + i, j] * W[_V2 + j, c]
                W[_X + i, c] = x
                W[_P + i, c] = y
    for a in range(3):
        if a < n:
            for b in range(3):
                if b < n:
                    x = 0.0
                    for i in range(3):
                        x += W[_AT + i, a] * W[_AT + 3 + i, b]
                    W[_T + a, b] = x
    for a in range(3):
        if a < n:
            for b in range(3):
                if b < n:
                    W[_Y + a, b] = W[_T + a, b] + W[_T + b, a]  # g0t
    for a in range(3):
        if a < r:
            for b in range(3):
                if b < n:
                    x = 0.0
                    for j in range(3):
                        if j < n:
                            x += W[_V2 + j, a] * W[_Y + j, b]
                    W[_T + a, b] = x
    _matmul(W, _T, _V2, r, n, r, _S, 0, 0)
    for a in range(3):
        if a < r:
            for c in range(3):
                if c < t:
                    x = 0.0
                    for i in range(3):
                        x += W[_X + i, a] * W[_P + i, r + c]
                    W[_R + a, c] = x


@ijit
def _coupling(W, vs, n, r, t, rtol, e, hs):
    """The coupled translations (principal cosines against the policy's tolerance, by the margin)
    and the translations' pitches and unit θ (columns ``r − k`` on). Returns ``(code, k)``."""
    # the coupling: principal cosines (singular values of Ds Bc Db), the policy's tolerance
    sb_max = 0.0
    sb_min = math.inf
    for c in range(3):
        if c < t:
            x = 0.0
            for i in range(3):
                x += W[_P + i, r + c] * W[_P + i, r + c]
            vs[_SB, c] = math.sqrt(x)
            sb_max = max(sb_max, vs[_SB, c])
            sb_min = min(sb_min, vs[_SB, c])
    for a in range(3):
        if a < r:
            for c in range(3):
                if c < t:
                    W[_Y + a, c] = (1.0 / vs[_SV2, a]) * W[_R + a, c] * (1.0 / vs[_SB, c])
    if not _svd(W, _Y, r, t, _Q, vs, _SV3):
        return 9, 0
    tol_c = _coupling_tolerance(vs[_SV2, 0] / vs[_SV2, r - 1], sb_max / sb_min, rtol)
    k = 0
    for c in range(3):
        if c < min(r, t):
            if not _decided(vs[_SV3, c], tol_c):
                return 10, 0
            if vs[_SV3, c] > tol_c:
                k += 1
    if k > 1 or t - k > 1:
        return 11, 0
    q = r - k
    # the translations: Nt Db v_c (v_c the right singular vectors): a (−∞, +∞) pair when coupled
    for c in range(3):
        if c < t:
            for j in range(3):
                if j < n:
                    x = 0.0
                    for d in range(3):
                        if d < t:
                            x += W[_V2 + j, r + d] * ((1.0 / vs[_SB, d]) * W[_Q + d, c])
                    W[_F + j, c] = x
    col = q
    for c in range(3):
        if c < t:
            _unit_rate(W, _F, c, n, e, _VEC, col, vs, _MAG)
            if c < k:
                for j in range(3):
                    if j < n:
                        W[_VEC + j, col + 1] = W[_VEC + j, col]
                hs[col] = -math.inf
                hs[col + 1] = math.inf
                col += 2
            else:
                hs[col] = math.inf
                col += 1
    return 0, k


@ijit
def _pencil(W, vs, r, k, q):
    """The compressed pencil on ``Z = Ds U[:, k:]``: its Cholesky factor's inverse ``Li`` and the
    eigen-solve of ``C = Li M Liᵀ``. Returns 0, or the step that left the row."""
    # Z = Ds U[:, k:]: U[:, 0] = (Ds Bc Db v1) / cs1, its complement by a reflection (k = 1)
    if k == 0:
        for a in range(3):
            if a < r:
                for b in range(3):
                    if b < r:
                        W[_Z + a, b] = 1.0 / vs[_SV2, a] if a == b else 0.0
    else:
        for a in range(3):
            if a < r:
                vs[_MAG, a] = W[_Y + a, 0] / vs[_SV3, 0]
        vs[_MAG, 0] += 1.0 if vs[_MAG, 0] >= 0 else -1.0
        vv = 0.0
        for a in range(3):
            if a < r:
                vv += vs[_MAG, a] * vs[_MAG, a]
        for a in range(3):
            if a < r:
                for b in range(3):
                    if 1 <= b < r:
                        W[_Z + a, b - 1] = (1.0 / vs[_SV2, a]) * (
                            (1.0 if a == b else 0.0) - 2.0 * vs[_MAG, a] * vs[_MAG, b] / vv
                        )
    # the compressed pencil: M = Zᵀ A Z, G = Zᵀ diag(λ) Z = L Lᵀ, C = L⁻¹ M L⁻ᵀ
    _matmul(W, _S, _Z, r, r, q, _T, 0, 0)  # A Z
    for a in range(3):
        if a < q:
            for b in range(3):
                if b < q:
                    x = 0.0
                    y = 0.0
                    for i in range(3):
                        if i < r:
                            x += W[_Z + i, a] * W[_T + i, b]
                            y += W[_Z + i, a] * ((vs[_SV2, i] * vs[_SV2, i]) * W[_Z + i, b])
                    W[_Y + a, b] = x  # M
                    W[_G + a, b] = y
    for a in range(3):  # Cholesky (lower), in place
        if a < q:
            for b in range(3):
                if b < a + 1:
                    x = W[_G + a, b]
                    for j in range(3):
                        if j < b:
                            x -= W[_G + a, j] * W[_G + b, j]
                    if a == b:
                        if not x > 0.0:
                            return 12
                        W[_G + a, a] = math.sqrt(x)
                    else:
                        W[_G + a, b] = x / W[_G + b, b]
    for a in range(3):  # Li = L⁻¹ (lower)
        if a < q:
            for b in range(3):
                if b < q:
                    W[_LI + a, b] = 0.0
            W[_LI + a, a] = 1.0 / W[_G + a, a]
            for b in range(3):
                if b < a:
                    x = 0.0
                    for j in range(3):
                        if b <= j < a:
                            x += W[_G + a, j] * W[_LI + j, b]
                    W[_LI + a, b] = -x / W[_G + a, a]
    _matmul(W, _LI, _Y, q, q, q, _T, 0, 0)  # Li M
    for a in range(3):
        if a < q:
            for b in range(3):
                if b < q:
                    x = 0.0
                    for j in range(3):
                        if j < q:
                            x += W[_T + a, j] * W[_LI + b, j]
                    W[_G + a, b] = x  # C
    for a in range(3):
        if a < q:
            for b in range(3):
                if b < a + 1:
                    x = (W[_G + a, b] + W[_G + b, a]) / 2
                    W[_G + a, b] = x
                    W[_G + b, a] = x
    if not _eigh(W, _G, q, _Y, vs, _W):
        return 13
    return 0


@ijit
def _screws(W, vs, n, r, t, k, q, e, order, hs):
    """The finite screws' θ (``X1 = Z Liᵀ Y``, ``Qr X1``, and ``Nt Bc⁺ rhs`` with a coupled
    translation), pitches decreasing, unit rates. Returns 0, or the step that left the row."""
    # X1 = Z Liᵀ Y, h = μ/2, θ = Qr X1 (+ Nt Bc⁺ rhs with a coupled translation)
    for a in range(3):
        if a < q:
            for c in range(3):
                if c < q:
                    x = 0.0
                    for j in range(3):
                        if j < q:
                            x += W[_LI + j, a] * W[_Y + j, c]
                    W[_T + a, c] = x
    _matmul(W, _Z, _T, r, q, q, _X1, 0, 0)
    for c in range(3):
        if c < q:
            vs[_H, c] = vs[_W, c] / 2
    _matmul(W, _V2, _X1, n, r, q, _THQ, 0, 0)
    if k:
        # Bc⁺ as numpy.linalg.pinv(Bc, rcond=EPS_LSTSQ·max(r, t)): its cut-off by the margin
        for a in range(3):
            if a < r:
                for c in range(3):
                    if c < t:
                        W[_BP + a, c] = W[_R + a, c]
        if not _svd(W, _BP, r, t, _V4, vs, _SV4):
            return 14
        cut = EPS_LSTSQ * max(r, t) * vs[_SV4, 0]
        for d in range(3):
            if d < min(r, t):
                if not _decided(vs[_SV4, d], cut):
                    return 15
        _matmul(W, _S, _X1, r, r, q, _T, 0, 0)  # A X1
        for c in range(3):
            if c < q:
                for a in range(3):
                    if a < r:
                        vs[_MAG, a] = (2 * vs[_H, c]) * ((vs[_SV2, a] * vs[_SV2, a]) * W[_X1 + a, c]) - W[
                            _T + a, c
                        ]  # rhs
                for d in range(3):
                    if d < t:
                        vs[_WN, d] = 0.0
                for d in range(3):
                    if d < min(r, t):
                        if vs[_SV4, d] > cut:
                            x = 0.0
                            for a in range(3):
                                if a < r:
                                    x += W[_BP + a, d] * vs[_MAG, a]
                            x = x / (vs[_SV4, d] * vs[_SV4, d])
                            for b in range(3):
                                if b < t:
                                    vs[_WN, b] += W[_V4 + b, d] * x
                for j in range(3):
                    if j < n:
                        x = 0.0
                        for d in range(3):
                            if d < t:
                                x += W[_V2 + j, r + d] * vs[_WN, d]
                        W[_THQ + j, c] += x
    for c in range(3):  # decreasing pitches (a stable order)
        if c < q:
            order[c] = c
    for c in range(3):
        if 1 <= c < q:
            j = c
            while j > 0 and vs[_H, order[j]] > vs[_H, order[j - 1]]:
                order[j], order[j - 1] = order[j - 1], order[j]
                j -= 1
    for c in range(3):
        if c < q:
            hs[c] = vs[_H, order[c]]
            _unit_rate(W, _THQ, order[c], n, e, _VEC, c, vs, _MAG)
    return 0


@jit
def _row(W, vs, n, rw, rv, rtol, e, order, hs):
    """Ball's principal screws of one row-scaled configuration ``A`` (6 × n) with references
    ``rw, rv`` (scaled alike), by the NumPy route's steps: the pitches into ``hs`` and the unit θ
    into the columns of ``W[_VEC:]``. Returns 0, or the step (> 0) at which the row is left to the
    NumPy route (the code of the ``return`` that left it)."""
    code, r = _decisions(W, vs, n, rw, rv, rtol, e)
    if code:
        return code
    t = n - r
    code = _scaled_svd(W, vs, n, r, t, e)
    if code:
        return code
    _products(W, vs, n, r, t)
    code, k = _coupling(W, vs, n, r, t, rtol, e, hs)
    if code:
        return code
    q = r - k
    if q == 0:
        return 0
    code = _pencil(W, vs, r, k, q)
    if code:
        return code
    return _screws(W, vs, n, r, t, k, q, e, order, hs)


@ijit
def _write(W, k, n, e0, hs, pitch, theta, twist, direction, point, finite, kinds, w, v):
    """Row ``k``'s results from the pitches ``hs`` and the unit θ (``W[_VEC:]``), as
    ``runtime.h_rows``'s last steps: the twists Ĵθ (of the unscaled row: times 2**e0), the axes and
    points from the twists scaled by a power of two (exact)."""
    for c in range(3):
        if c < n:
            wmax = 0.0
            vmax = 0.0
            for i in range(3):
                x = 0.0
                y = 0.0
                for j in range(3):
                    if j < n:
                        x += W[_A + i, j] * W[_VEC + j, c]
                        y += W[_A + 3 + i, j] * W[_VEC + j, c]
                w[i] = x
                v[i] = y
                wmax = max(wmax, abs(x))
                vmax = max(vmax, abs(y))
            for i in range(3):
                twist[k, i, c] = _ldexp(w[i], e0)
                twist[k, 3 + i, c] = _ldexp(v[i], e0)
            for j in range(3):
                if j < n:
                    theta[k, j, c] = W[_VEC + j, c]
            hc = hs[c]
            pitch[k, c] = hc
            fin = math.isfinite(hc)
            finite[k, c] = fin
            kinds[k, c] = KIND_SCREW if fin else KIND_TRANSLATION
            if fin:
                ew = frexp_exponent(wmax)
                ww = 0.0
                for i in range(3):
                    w[i] = _ldexp(w[i], -ew)
                    v[i] = _ldexp(v[i], -ew)
                    ww += w[i] * w[i]
                nw = math.sqrt(ww)
                for i in range(3):
                    direction[k, i, c] = w[i] / nw
                point[k, 0, c] = (w[1] * v[2] - w[2] * v[1]) / ww
                point[k, 1, c] = (w[2] * v[0] - w[0] * v[2]) / ww
                point[k, 2, c] = (w[0] * v[1] - w[1] * v[0]) / ww
            else:
                ev = frexp_exponent(vmax)
                vv = 0.0
                for i in range(3):
                    v[i] = _ldexp(v[i], -ev)
                    vv += v[i] * v[i]
                nv = math.sqrt(vv)
                for i in range(3):
                    direction[k, i, c] = v[i] / nv
                    point[k, i, c] = math.nan


@jit
def _block(J, idx, m0, m1, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left):
    """Rows ``idx[m0:m1]`` of the batch ``J`` (N, 6, n, unscaled): each scaled by the power of two
    at its largest entry (as ``runtime.jacobian_batch``), its screws written, or ``left[m]`` the step that left it."""
    n = J.shape[2]
    W = np.zeros((_NW, 6))
    vs = np.zeros((_NV, 6))
    e = np.zeros(6, np.int64)
    order = np.zeros(6, np.int64)
    hs = np.empty(6)
    w = np.empty(3)
    v = np.empty(3)
    one_ref = ref.shape[0] == 1
    for m in range(m0, m1):
        k = idx[m]
        big = 0.0
        for i in range(6):
            for j in range(3):
                if j < n:
                    big = max(big, abs(J[k, i, j]))
        e0 = frexp_exponent(big)
        sc = pow2(-e0)
        for i in range(6):
            for j in range(3):
                if j < n:
                    W[_A + i, j] = J[k, i, j] * sc
        kr = 0 if one_ref else k
        rw = ref[kr, 0] * sc
        rv = ref[kr, 1] * sc
        code = _row(W, vs, n, rw, rv, rtol, e, order, hs)
        if code == 0:
            _write(W, k, n, e0, hs, pitch, theta, twist, direction, point, finite, kinds, w, v)
        left[m] = code


@_nogil
def _serial(J, idx, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left):
    """Every row of ``idx`` (one thread; numba releases the GIL, so threads run it side by side)."""
    _block(J, idx, 0, idx.shape[0], rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left)


#: The joint counts this route takes (the compiled h-basis kernels' sizes).
SIZES = (2, 3)
#: Fewer degenerate rows than this go to the NumPy route at once: their NumPy cost (about 10 µs a
#: row) is below the compiled route's first call in a process (its cache load, or its compile).
MIN_ROWS = 512


def compiled_rows(J, i, rtol, ref, bufs):
    """The rows ``i`` of the batch ``J`` (N, 6, n, unscaled; n in :data:`SIZES`; references ``ref``
    (N, 2) or (1, 2)): their screws into ``bufs`` (the ``(N, ...)`` result arrays of
    ``compiled.h_buffers``) where this route decides them. Returns the step per row that left it to
    the NumPy route (0: decided here). Batches of ``PARALLEL_MIN`` rows or more run on
    ``numba.get_num_threads()`` threads, in chunks (about eight a thread, at most
    ``PARALLEL_CHUNK`` rows) handed out as threads come free."""
    idx = np.ascontiguousarray(i, dtype=np.int64)
    left = np.zeros(idx.size, np.int8)
    M = idx.size
    threads = numba.get_num_threads()
    if M < PARALLEL_MIN or threads == 1:
        first_call(_serial, J, idx, float(rtol), ref, *bufs, left)
        return left
    first_call(_serial, J, idx[:1], float(rtol), ref, *bufs, left[:1])  # compiled or loaded, under the lock

    size = min(PARALLEL_CHUNK, max(1024, M // (8 * threads)))  # about 8 chunks a thread

    def chunk(a):
        b = min(M, a + size)
        _serial(J, idx[a:b], float(rtol), ref, *bufs, left[a:b])

    with ThreadPoolExecutor(threads) as pool:
        list(pool.map(chunk, range(0, M, size)))
    return left


def finish_rows(J, i, rtol, ref, bufs):
    """``compiled.finish_h``'s hook: the rows ``i`` that the compiled closed forms flagged
    (:data:`compiled.ROW_DEGENERATE`) through :func:`compiled_rows` (n in :data:`SIZES`, at least
    :data:`MIN_ROWS` of them); returns the indices of the rows left to the NumPy route
    (``runtime.h_rows``)."""
    if J.shape[2] not in SIZES or i.size < MIN_ROWS:
        return i
    left = compiled_rows(J, i, rtol, ref, bufs)
    return i[left != 0]
