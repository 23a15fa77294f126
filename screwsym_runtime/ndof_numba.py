"""The compiled half of the n-DOF ω-basis route (n = 4, 5, 6): what ``ndof._closed_form`` does
for a batch, for a block of configurations in SIMD lanes, in numba.

Hand-written (``screwsym_runtime``); only the generated ``_compiled_ndof`` imports it. The
generated block puts the configurations of a block into its lanes, checks and scales them and
prints ``M = JωJωᵀ`` (``derivations.n_dof``) there, and solves M by the
compiled closed-form eigen-solver in lanes; then :func:`finish` takes
``θ = Jωᵀu/√μ``, the null space of Jω (Householder reflections completing θ1..θ3), the
translations' basis (the eigenvectors of ``NᵀJvᵀJvN`` by the same closed forms as ``_ndof``),
the sign convention and the twists, on every lane of the block at once.

The lanes are a structure of arrays: field ``f`` of configuration ``i`` at
``buf[f * BLOCK + i]`` (the layout below). Each stage is one loop over the lanes with no
branch in it (choices are selects, the loops inside it run a number of times known when it is
compiled): LLVM vectorises it, 4 configurations per AVX2 instruction. The operations and
their order are those of the scalar form this replaced, so the results are the same to the
last bit; the compiled kernel's decisions did not move.

Every stage takes the number of joints ``n`` as its last argument, a literal (``numba.literally``:
numba compiles one specialisation per n, in which n and the field offsets of :func:`offsets` are
constants and the loops over them unroll): no closures, each stage compiled once per n and cached
with its callers' code.

The gates are ``_ndof``'s, on the same quantities and with the policy's ``MARGIN``:
distinct eigenvalues of M, ``σ3 = |Jωθ3| > 2·rtol·max(σ1, ref_ω)`` and ``σ3/σ1 >``
``CLOSED_FORM_RATIO``, no self-motion by ``policy.translation_gate`` (compiled from the
policy's own function, tested on each translation's ``|Jvθ|``).
A lane that fails one gets the verdict 1.0 in field :data:`DEG` (its other fields are then
meaningless, never an error) and its row is :data:`ROW_DEGENERATE`: it takes
``runtime.omega_rows``, as in the NumPy kernel; the decisions of the rows that pass are the
policy's by that margin.
"""

import numpy as np
from numba import literally

from .compiled import ROW_DEGENERATE, ROW_OK, exponent_normal, inlined, pow2_normal, wide_vectors
from .eigen_numba import BLOCK, eigh2, eigh3_flagged, eigh3_lanes
from .eigen_numba import eigh2_scaled as _eigh2_scaled
from .policy import CLOSED_FORM_RATIO, MARGIN, SIGN_TIE, translation_gate, translation_lower_bound
from .runtime import KIND_SCREW, KIND_TRANSLATION

__all__ = ["M", "E", "RW", "RV", "EIG", "FLAG", "ST", "S", "offsets", "finish"]

#: The lane fields every n shares. Written by the generated block and head: M (6 upper entries), the
#: scale exponent, the references of Jω and Jv, the row's status code, the rows (``S + r·n + j``,
#: 6·n; scaled in place); by ``eigh3_lanes``: M's eigen-solve (12) and its flag. Then σ1, σ3, the
#: verdict (1.0: the row is degenerate), √μ (3), BᵀB (6 upper entries; n = 5, 6), its eigen-solve
#: (12; n = 5: the 2x2's six) and its flag, ‖Jv‖_F (for the translation gate). The n-dependent
#: fields follow S.
M, E, RW, RV, EIG, FLAG, SV0, SV2, DEG, SQ = 0, 6, 7, 8, 9, 21, 22, 23, 24, 25
BB, Y, FLAGY, JV, ST, S = 28, 34, 46, 47, 48, 49

#: The policy's translation gate and its lower bound of σ_min(Jv N), compiled (inlined into the lane loop).
_translation_gate = inlined(translation_gate)
_translation_lower_bound = inlined(translation_lower_bound)


def offsets(n):
    """The n-dependent lane fields of ``n`` joints (after :data:`S`) and the number of fields:
    ``(T, A, NB, B, TW, LAM, LAM0, PITCH, fields)``: θ (n·n, ``T + j·n + c``), the Householder
    vectors (``A + 3·r + c``), the null space (``NB + t·n + r``), B = Jv N (``B + 3·t + r``), the
    twists (6·n, ``TW + r·n + c``, over A, NB and B, dead by then), λ, λ0 and the pitches (n each)."""
    m = n - 3
    T = S + 6 * n
    A = T + n * n
    NB = A + 3 * n
    B = NB + n * m
    TW = A
    LAM = max(B + 3 * m, TW + 6 * n)
    LAM0 = LAM + n
    PITCH = LAM0 + n
    return T, A, NB, B, TW, LAM, LAM0, PITCH, PITCH + n


#: :func:`offsets` in compiled code (for a literal n: the offsets are constants there).
_offsets = inlined(offsets)


@inlined
def _u(at):
    """The index ``at = f * BLOCK + i`` of field ``f`` of lane ``i``, unsigned (no negative-index
    wrap-around to test: the lane loops vectorise whatever the field's offset; computed by the
    caller, so that this compiles once and not once per constant field)."""
    return np.uint64(at)


@inlined
def theta3(buf, nl, rtol, n):
    """Gates 1–2, θ1..θ3, σ1 and σ3 on every lane."""
    literally(n)
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = _offsets(n)
    wide_vectors()
    for i in range(nl):
        mu0 = buf[_u(EIG * BLOCK + i)]
        mu1 = buf[_u((EIG + 1) * BLOCK + i)]
        mu2 = buf[_u((EIG + 2) * BLOCK + i)]
        # gate 1: distinct eigenvalues (with the margin), μ3 > 0
        ok = ((mu0 - mu1) > MARGIN * (rtol * mu0)) & ((mu1 - mu2) > MARGIN * (rtol * mu0)) & (mu2 > 0)
        buf[_u(DEG * BLOCK + i)] = 0.0 if ok else 1.0
        buf[_u(SQ * BLOCK + i)] = np.sqrt(mu0)
        buf[_u((SQ + 1) * BLOCK + i)] = np.sqrt(mu1)
        buf[_u((SQ + 2) * BLOCK + i)] = np.sqrt(mu2)
    # θ = Jωᵀu/√μ (u: the eigenvectors of M, column c at EIG + 3 + 3c)
    for c in range(3):
        for i in range(nl):
            sq = buf[_u((SQ + c) * BLOCK + i)]
            u0 = buf[_u((EIG + 3 + 3 * c) * BLOCK + i)]
            u1 = buf[_u((EIG + 4 + 3 * c) * BLOCK + i)]
            u2 = buf[_u((EIG + 5 + 3 * c) * BLOCK + i)]
            for j in range(n):
                x = (
                    buf[_u((S + j) * BLOCK + i)] * u0
                    + buf[_u((S + n + j) * BLOCK + i)] * u1
                    + buf[_u((S + 2 * n + j) * BLOCK + i)] * u2
                )
                buf[_u((T + j * n + c) * BLOCK + i)] = x / sq
    # σ = |Jωθ| of θ1 and θ3
    for c in range(0, 3, 2):
        for i in range(nl):
            ss = 0.0
            for r in range(3):
                x = 0.0
                for j in range(n):
                    x += buf[_u((S + r * n + j) * BLOCK + i)] * buf[_u((T + j * n + c) * BLOCK + i)]
                ss += x * x
            buf[_u((SV0 + c // 2) * BLOCK + i)] = np.sqrt(ss)
    for i in range(nl):
        # gate 2: rank 3 (with the margin), resolved by the closed form
        sv0 = buf[_u(SV0 * BLOCK + i)]
        sv2 = buf[_u(SV2 * BLOCK + i)]
        rw = buf[_u(RW * BLOCK + i)]
        ref = sv0 if ((sv0 >= rw) | (sv0 != sv0)) else rw
        ok = (buf[_u(DEG * BLOCK + i)] == 0.0) & (sv2 > MARGIN * (rtol * ref)) & (sv2 > CLOSED_FORM_RATIO * sv0)
        buf[_u(DEG * BLOCK + i)] = 0.0 if ok else 1.0


@inlined
def householder(buf, nl, n):
    """The null space N of Jω on every lane: Householder reflections H0 H1 H2 of θ1..θ3, N = H0 H1 H2 [0; I].

    (Each reflection written out for its j: inside a lane loop every inner loop must have a
    length known when compiled, and a helper called there would pass ``buf`` with reference
    counting, which stops the vectoriser.)"""
    literally(n)
    m = n - 3
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = _offsets(n)
    wide_vectors()
    for i in range(nl):
        for r in range(n):
            for c in range(3):
                buf[_u((A + 3 * r + c) * BLOCK + i)] = buf[_u((T + r * n + c) * BLOCK + i)]
        # H0: A[:, 0] becomes the reflector v_0 (scaled by sqrt(2/vᵀv): H = I - v vᵀ), applied to A[:, 1:]
        nrm = 0.0
        for r in range(n):
            x = buf[_u((A + 3 * r) * BLOCK + i)]
            nrm += x * x
        x = buf[_u(A * BLOCK + i)]
        buf[_u(A * BLOCK + i)] = x - -np.copysign(np.sqrt(nrm), x)
        vv = 0.0
        for r in range(n):
            x = buf[_u((A + 3 * r) * BLOCK + i)]
            vv += x * x
        for c in range(1, 3):
            d = 0.0
            for r in range(n):
                d += buf[_u((A + 3 * r) * BLOCK + i)] * buf[_u((A + 3 * r + c) * BLOCK + i)]
            f = 2.0 * d / vv
            for r in range(n):
                buf[_u((A + 3 * r + c) * BLOCK + i)] = (
                    buf[_u((A + 3 * r + c) * BLOCK + i)] - f * buf[_u((A + 3 * r) * BLOCK + i)]
                )
        rr = np.sqrt(abs(2.0 / vv))  # (abs: no change; LLVM then knows the root's argument >= 0: no libm call)
        for r in range(n):
            buf[_u((A + 3 * r) * BLOCK + i)] = buf[_u((A + 3 * r) * BLOCK + i)] * rr
        # H1 on rows 1.. of A[:, 1:]
        nrm = 0.0
        for r in range(1, n):
            x = buf[_u((A + 3 * r + 1) * BLOCK + i)]
            nrm += x * x
        x = buf[_u((A + 4) * BLOCK + i)]
        buf[_u((A + 4) * BLOCK + i)] = x - -np.copysign(np.sqrt(nrm), x)
        vv = 0.0
        for r in range(1, n):
            x = buf[_u((A + 3 * r + 1) * BLOCK + i)]
            vv += x * x
        d = 0.0
        for r in range(1, n):
            d += buf[_u((A + 3 * r + 1) * BLOCK + i)] * buf[_u((A + 3 * r + 2) * BLOCK + i)]
        f = 2.0 * d / vv
        for r in range(1, n):
            buf[_u((A + 3 * r + 2) * BLOCK + i)] = (
                buf[_u((A + 3 * r + 2) * BLOCK + i)] - f * buf[_u((A + 3 * r + 1) * BLOCK + i)]
            )
        rr = np.sqrt(abs(2.0 / vv))
        for r in range(1, n):
            buf[_u((A + 3 * r + 1) * BLOCK + i)] = buf[_u((A + 3 * r + 1) * BLOCK + i)] * rr
        # H2 on rows 2.. of A[:, 2]
        nrm = 0.0
        for r in range(2, n):
            x = buf[_u((A + 3 * r + 2) * BLOCK + i)]
            nrm += x * x
        x = buf[_u((A + 8) * BLOCK + i)]
        buf[_u((A + 8) * BLOCK + i)] = x - -np.copysign(np.sqrt(nrm), x)
        vv = 0.0
        for r in range(2, n):
            x = buf[_u((A + 3 * r + 2) * BLOCK + i)]
            vv += x * x
        rr = np.sqrt(abs(2.0 / vv))
        for r in range(2, n):
            buf[_u((A + 3 * r + 2) * BLOCK + i)] = buf[_u((A + 3 * r + 2) * BLOCK + i)] * rr
    for t in range(m):
        for i in range(nl):
            for r in range(n):
                buf[_u((NB + t * n + r) * BLOCK + i)] = 1.0 if r == 3 + t else 0.0
            d = 0.0  # H2
            for r in range(2, n):
                d += buf[_u((A + 3 * r + 2) * BLOCK + i)] * buf[_u((NB + t * n + r) * BLOCK + i)]
            for r in range(2, n):
                buf[_u((NB + t * n + r) * BLOCK + i)] = (
                    buf[_u((NB + t * n + r) * BLOCK + i)] - d * buf[_u((A + 3 * r + 2) * BLOCK + i)]
                )
            d = 0.0  # H1
            for r in range(1, n):
                d += buf[_u((A + 3 * r + 1) * BLOCK + i)] * buf[_u((NB + t * n + r) * BLOCK + i)]
            for r in range(1, n):
                buf[_u((NB + t * n + r) * BLOCK + i)] = (
                    buf[_u((NB + t * n + r) * BLOCK + i)] - d * buf[_u((A + 3 * r + 1) * BLOCK + i)]
                )
            d = 0.0  # H0
            for r in range(n):
                d += buf[_u((A + 3 * r) * BLOCK + i)] * buf[_u((NB + t * n + r) * BLOCK + i)]
            for r in range(n):
                buf[_u((NB + t * n + r) * BLOCK + i)] = (
                    buf[_u((NB + t * n + r) * BLOCK + i)] - d * buf[_u((A + 3 * r) * BLOCK + i)]
                )


@inlined
def translations(buf, nl, n):
    """B = Jv N on every lane; for n − 3 = 3 the entries of BᵀB, for 2 BᵀB's eigen-solve, for 1 θ4 = N."""
    literally(n)
    m = n - 3
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = _offsets(n)
    wide_vectors()
    for i in range(nl):
        for t in range(m):
            for r in range(3):
                x = 0.0
                for j in range(n):
                    x += buf[_u((S + (3 + r) * n + j) * BLOCK + i)] * buf[_u((NB + t * n + j) * BLOCK + i)]
                buf[_u((B + 3 * t + r) * BLOCK + i)] = x
    if m == 1:
        for i in range(nl):
            for r in range(n):
                buf[_u((T + r * n + 3) * BLOCK + i)] = buf[_u((NB + r) * BLOCK + i)]
    elif m >= 2:
        for i in range(nl):
            b00 = buf[_u(B * BLOCK + i)]
            b10 = buf[_u((B + 1) * BLOCK + i)]
            b20 = buf[_u((B + 2) * BLOCK + i)]
            b01 = buf[_u((B + 3) * BLOCK + i)]
            b11 = buf[_u((B + 4) * BLOCK + i)]
            b21 = buf[_u((B + 5) * BLOCK + i)]
            a00 = b00 * b00 + b10 * b10 + b20 * b20
            a01 = b00 * b01 + b10 * b11 + b20 * b21
            a11 = b01 * b01 + b11 * b11 + b21 * b21
            if m == 2:
                # eigh2's steps for a largest entry 0 or normal within 2**±1021 (else flagged)
                k = max(max(abs(a00), abs(a01)), abs(a11))
                ek = exponent_normal(k)
                okk = (ek >= -1021) & (ek <= 1021)
                eb = ek if okk else 0
                ki = pow2_normal(-eb)
                y = _eigh2_scaled(a00 * ki, a01 * ki, a11 * ki, pow2_normal(eb))
                for q in range(6):
                    buf[_u((Y + q) * BLOCK + i)] = y[q]
                buf[_u(FLAGY * BLOCK + i)] = 0.0 if okk else 1.0
                buf[_u(BB * BLOCK + i)] = a00
                buf[_u((BB + 1) * BLOCK + i)] = a01
                buf[_u((BB + 3) * BLOCK + i)] = a11
            else:
                b02 = buf[_u((B + 6) * BLOCK + i)]
                b12 = buf[_u((B + 7) * BLOCK + i)]
                b22 = buf[_u((B + 8) * BLOCK + i)]
                buf[_u(BB * BLOCK + i)] = a00
                buf[_u((BB + 1) * BLOCK + i)] = a01
                buf[_u((BB + 2) * BLOCK + i)] = b00 * b02 + b10 * b12 + b20 * b22
                buf[_u((BB + 3) * BLOCK + i)] = a11
                buf[_u((BB + 4) * BLOCK + i)] = b01 * b02 + b11 * b12 + b21 * b22
                buf[_u((BB + 5) * BLOCK + i)] = b02 * b02 + b12 * b12 + b22 * b22


@inlined
def back(buf, nl, rtol, n):
    """The rest on every lane after :func:`translations` and BᵀB's eigen-solve: the translations θ = N y,
    the sign convention, gate 3, the values and the twists (unscaled by ``2**e``)."""
    literally(n)
    m = n - 3
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = _offsets(n)
    wide_vectors()
    if m >= 2:
        for i in range(nl):
            for c in range(m):
                # y: BᵀB's eigenvectors, column c at Y + 2 + 2c (2x2) or Y + 3 + 3c (3x3)
                for r in range(n):
                    x = 0.0
                    for t in range(m):
                        p = buf[_u((NB + t * n + r) * BLOCK + i)] * buf[_u((Y + m + m * c + t) * BLOCK + i)]
                        x = p if t == 0 else x + p
                    buf[_u((T + r * n + 3 + c) * BLOCK + i)] = x
    for i in range(nl):
        jv = 0.0
        for r in range(3, 6):
            for j in range(n):
                s = buf[_u((S + r * n + j) * BLOCK + i)]
                jv += s * s
        jv = np.sqrt(jv)
        buf[_u(JV * BLOCK + i)] = jv
        # gate 3: certainly no self-motion (the policy's gate, on a lower bound of σ_min(Jv N)
        # from BᵀB's least eigenvalue: Y .. Y + m − 1 after its eigen-solve; |B|² for m = 1)
        trace = 0.0
        for q in range(3 * m):
            b = buf[_u((B + q) * BLOCK + i)]
            trace += b * b
        lam = trace
        if m >= 2:
            for q in range(m):
                y = buf[_u((Y + q) * BLOCK + i)]
                lam = y if y < lam else lam
        sv0, sv2 = buf[_u(SV0 * BLOCK + i)], buf[_u(SV2 * BLOCK + i)]
        low = _translation_lower_bound(lam, trace, jv, sv0, sv2)
        ok = _translation_gate(sv2, sv0, low, jv, buf[_u(RW * BLOCK + i)], buf[_u(RV * BLOCK + i)], n, rtol)
        buf[_u(DEG * BLOCK + i)] = buf[_u(DEG * BLOCK + i)] if ok else 1.0
    for c in range(n):  # the screws (c < 3: finite pitch), then the translations
        _column(buf, nl, c, c < 3, n)


@inlined
def _column(buf, nl, c, screw, n):
    """Column ``c`` on every lane (a screw, or a translation of infinite pitch): the sign
    convention, the twist Ĵθ and the values."""
    literally(n)
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = _offsets(n)
    for i in range(nl):
        # sign convention (policy.sign_index): the first entry within SIGN_TIE of the largest
        # magnitude of each θ is positive
        a = abs(buf[_u((T + c) * BLOCK + i)])
        for r in range(1, n):
            t = abs(buf[_u((T + r * n + c) * BLOCK + i)])
            a = t if t > a else a
        limit = a - a * SIGN_TIE
        p = buf[_u((T + (n - 1) * n + c) * BLOCK + i)]
        for r in range(n - 2, -1, -1):
            t = buf[_u((T + r * n + c) * BLOCK + i)]
            p = t if abs(t) >= limit else p
        neg = p < 0
        # the values, from the twists Ĵθ
        o0 = o1 = o2 = p0 = p1 = p2 = 0.0
        for j in range(n):
            t = buf[_u((T + j * n + c) * BLOCK + i)]
            t = -t if neg else t
            buf[_u((T + j * n + c) * BLOCK + i)] = t
            o0 += buf[_u((S + j) * BLOCK + i)] * t
            o1 += buf[_u((S + n + j) * BLOCK + i)] * t
            o2 += buf[_u((S + 2 * n + j) * BLOCK + i)] * t
            p0 += buf[_u((S + 3 * n + j) * BLOCK + i)] * t
            p1 += buf[_u((S + 4 * n + j) * BLOCK + i)] * t
            p2 += buf[_u((S + 5 * n + j) * BLOCK + i)] * t
        ww = o0 * o0 + o1 * o1 + o2 * o2
        dual = 2.0 * (o0 * p0 + o1 * p1 + o2 * p2)
        if screw:
            buf[_u((PITCH + c) * BLOCK + i)] = dual / (2.0 * ww)
        else:
            buf[_u((PITCH + c) * BLOCK + i)] = np.inf
        e = np.int64(buf[_u(E * BLOCK + i)])
        s1 = pow2_normal(e)  # |e| <= 500 in the accepted range: normal powers
        s2 = pow2_normal(2 * e)
        buf[_u((LAM + c) * BLOCK + i)] = ww * s2
        buf[_u((LAM0 + c) * BLOCK + i)] = dual * s2
        buf[_u((TW + c) * BLOCK + i)] = o0 * s1
        buf[_u((TW + n + c) * BLOCK + i)] = o1 * s1
        buf[_u((TW + 2 * n + c) * BLOCK + i)] = o2 * s1
        buf[_u((TW + 3 * n + c) * BLOCK + i)] = p0 * s1
        buf[_u((TW + 4 * n + c) * BLOCK + i)] = p1 * s1
        buf[_u((TW + 5 * n + c) * BLOCK + i)] = p2 * s1


@inlined
def finish(buf, nl, k0, rtol, status, lam, lam0, pitch, theta, twist, kinds, repeated, n):
    literally(n)
    m = n - 3
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = _offsets(n)
    wide_vectors()
    theta3(buf, nl, rtol, n)  # gates 1-2, θ1..θ3, σ1 and σ3
    householder(buf, nl, n)  # the null space N
    translations(buf, nl, n)  # B = Jv N, BᵀB (its eigen-solve for n = 5)
    for i in range(nl):  # the rows gates 1-2 stopped: no fallback eigen-solve on their lanes
        if status[k0 + i] == ROW_OK and buf[_u(DEG * BLOCK + i)] != 0.0:
            status[k0 + i] = ROW_DEGENERATE
    if m == 3:
        eigh3_lanes(buf, nl, BB, Y, FLAGY)
        eigh3_flagged(buf, nl, BB, Y, FLAGY, status, k0, ROW_OK)
    elif m == 2:
        for i in range(nl):
            if status[k0 + i] == ROW_OK and buf[_u(FLAGY * BLOCK + i)] != 0.0:
                y = eigh2(buf[_u(BB * BLOCK + i)], buf[_u((BB + 1) * BLOCK + i)], buf[_u((BB + 3) * BLOCK + i)])
                for q in range(6):
                    buf[_u((Y + q) * BLOCK + i)] = y[q]
    back(buf, nl, rtol, n)
    for i in range(nl):
        k = k0 + i
        if status[k] == ROW_OK:
            if buf[_u(DEG * BLOCK + i)] != 0.0:
                status[k] = ROW_DEGENERATE
            else:
                for c in range(n):
                    lam[k, c] = buf[_u((LAM + c) * BLOCK + i)]
                    lam0[k, c] = buf[_u((LAM0 + c) * BLOCK + i)]
                    pitch[k, c] = buf[_u((PITCH + c) * BLOCK + i)]
                    kinds[k, c] = KIND_SCREW if c < 3 else KIND_TRANSLATION
                    repeated[k, c] = c >= 3 and m > 1
                    for r in range(n):
                        theta[k, r, c] = buf[_u((T + r * n + c) * BLOCK + i)]
                for r in range(6):
                    for c in range(n):
                        twist[k, r, c] = buf[_u((TW + r * n + c) * BLOCK + i)]
