"""The compiled stages of the n-DOF ω-basis route (n = 4, 5, 6) after the eigen-solve of M: what
``ndof._closed_form`` does for a batch, for a block of configurations in SIMD lanes, in numba.

Hand-written; the driver that runs them is :mod:`.omega_ndof_numba` (the rows into the lanes,
their checks and scaling, ``M = JωJωᵀ`` from the printed block, M's eigen-solve, these stages,
the stores). :func:`theta3` takes ``θ = Jωᵀu/√μ``, :func:`householder` the null space of Jω
(Householder reflections completing θ1..θ3), :func:`translations` and :func:`back` the
translations' basis (the eigenvectors of ``NᵀJvᵀJvN`` by the same closed forms as ``ndof``),
:func:`column` the sign convention, the twists and the values, on every lane of the block at once.

The lanes are a structure of arrays: field ``f`` of configuration ``i`` at
``buf[f * BLOCK + i]`` (the layout below). Each stage is one loop over the lanes with no
branch in it (choices are selects, the loops inside it run a number of times known when it is
compiled): LLVM vectorises it, 4 configurations per AVX2 instruction. The operations and
their order are those of the scalar form this replaced, so the results are the same to the
last bit; the compiled kernel's decisions did not move.

Every stage takes the joints ``joints = (0, 1, .., n - 1)`` as its last argument: a tuple,
whose length numba knows when it compiles (it rewrites ``len(joints)`` as a constant), so each
n compiles its own specialisation in which n and the field offsets of :func:`offsets` are
constants, the loops over them unroll and the branches on n are pruned; no closures.

The gates are ``ndof``'s, on the same quantities and with the policy's ``MARGIN``:
distinct eigenvalues of M, ``σ3 = |Jωθ3| > 2·rtol·max(σ1, ref_ω)`` and ``σ3/σ1 >``
``CLOSED_FORM_RATIO``, no self-motion by ``policy.translation_gate`` (compiled from the
policy's own function, tested on each translation's ``|Jvθ|``).
A lane that fails one gets the verdict 1.0 in field :data:`DEG` (its other fields are then
meaningless, never an error) and its row is ``ROW_DEGENERATE``: it takes
``runtime.omega_rows``, as in the NumPy kernel; the decisions of the rows that pass are the
policy's by that margin.
"""

import numpy as np

from .compiled import exponent_normal, inlined, pow2_normal, wide_vectors
from .eigen_numba import eigh2_scaled as _eigh2_scaled
from .lanes import BLOCK, fields
from .policy import CLOSED_FORM_RATIO, MARGIN, SIGN_TIE, translation_gate, translation_lower_bound

__all__ = [
    "M", "E", "RW", "RV", "EIG", "SV0", "SV2", "DEG", "SQ", "BB", "Y", "FLAGY", "JV", "ST", "S",
    "offsets", "lane_offsets", "entries", "theta3", "householder", "translations", "back", "column",
]  # fmt: skip

#: The lane fields every n shares. Written by the driver's head: M (6 upper entries), the
#: scale exponent, the references of Jω and Jv, the row's status code, the rows (``S + r·n + j``,
#: 6·n; scaled in place); by ``eigh3_lanes_all``: M's eigen-solve (12). Then σ1, σ3, the verdict
#: (1.0: the row is degenerate), √μ (3), the 2x2 solve's flag (n = 5), ‖Jv‖_F (for the translation
#: gate). The n-dependent fields follow S.
M, E, RW, RV, EIG, SV0, SV2, DEG, SQ, FLAGY, JV, ST, S = fields(
    ("m", 6),
    ("e", 1),
    ("rw", 1),
    ("rv", 1),
    ("eig", 12),
    ("sv0", 1),
    ("sv2", 1),
    ("deg", 1),
    ("sq", 3),
    ("flagy", 1),
    ("jv", 1),
    ("st", 1),
)
#: BᵀB (6 upper entries; n = 5, 6) and its eigen-solve (12; n = 5: the 2x2's six), written after
#: :func:`theta3` has read M's eigen-solve: in M's and its eigen-solve's fields, so that both 3x3
#: solves (n = 6) are one call of the solver on the same (constant) fields, compiled once.
BB, Y = M, EIG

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


#: :func:`offsets` in compiled code (for a constant n: the offsets are constants there).
lane_offsets = inlined(offsets)


#: ``_u(at)``: the index ``at = f * BLOCK + i`` of field ``f`` of lane ``i``, unsigned (no
#: negative-index wrap-around to test: the lane loops vectorise whatever the field's offset). A
#: cast, not a compiled helper: a call costs numba a typed and lowered call (with its error
#: check) at every use, 130 of them here.
_u = np.uint64


@inlined
def _three(buf, at, stride):
    """Three fields of a lane ``stride`` fields apart from index ``at`` (e.g. column j of Jω:
    ``at = (S + j) * BLOCK + i``, stride n). A helper per many loads: numba types and lowers each
    operation of the source, so fewer operations written out compile faster (LLVM inlines it)."""
    return buf[_u(at)], buf[_u(at + stride * BLOCK)], buf[_u(at + 2 * stride * BLOCK)]


@inlined
def entries(buf, at, n):
    """Column j of a lane's rows, ``at = (S + j) * BLOCK + i``: its Jω entries, then its Jv entries."""
    w0, w1, w2 = _three(buf, at, n)
    v0, v1, v2 = _three(buf, at + 3 * n * BLOCK, n)
    return w0, w1, w2, v0, v1, v2


@inlined
def _put6(buf, at, stride, x0, x1, x2, x3, x4, x5):
    """Six values into fields of a lane ``stride`` fields apart from index ``at``."""
    b = stride * BLOCK
    buf[_u(at)] = x0
    buf[_u(at + b)] = x1
    buf[_u(at + 2 * b)] = x2
    buf[_u(at + 3 * b)] = x3
    buf[_u(at + 4 * b)] = x4
    buf[_u(at + 5 * b)] = x5


@inlined
def theta3(buf, nl, rtol, joints):
    """Gates 1–2, θ1..θ3, σ1 and σ3 on every lane."""
    n = len(joints)
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = lane_offsets(n)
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
            u0, u1, u2 = _three(buf, (EIG + 3 + 3 * c) * BLOCK + i, 1)
            for j in range(n):
                w0, w1, w2 = _three(buf, (S + j) * BLOCK + i, n)
                buf[_u((T + j * n + c) * BLOCK + i)] = (w0 * u0 + w1 * u1 + w2 * u2) / sq
    # σ = |Jωθ| of θ1 and θ3
    for c in range(0, 3, 2):
        for i in range(nl):
            x0 = x1 = x2 = 0.0
            for j in range(n):
                t = buf[_u((T + j * n + c) * BLOCK + i)]
                w0, w1, w2 = _three(buf, (S + j) * BLOCK + i, n)
                x0 += w0 * t
                x1 += w1 * t
                x2 += w2 * t
            buf[_u((SV0 + c // 2) * BLOCK + i)] = np.sqrt(((0.0 + x0 * x0) + x1 * x1) + x2 * x2)
    for i in range(nl):
        # gate 2: rank 3 (with the margin), resolved by the closed form
        sv0 = buf[_u(SV0 * BLOCK + i)]
        sv2 = buf[_u(SV2 * BLOCK + i)]
        rw = buf[_u(RW * BLOCK + i)]
        ref = sv0 if ((sv0 >= rw) | (sv0 != sv0)) else rw
        ok = (buf[_u(DEG * BLOCK + i)] == 0.0) & (sv2 > MARGIN * (rtol * ref)) & (sv2 > CLOSED_FORM_RATIO * sv0)
        buf[_u(DEG * BLOCK + i)] = 0.0 if ok else 1.0


@inlined
def householder(buf, nl, joints):
    """The null space N of Jω on every lane: Householder reflections H0 H1 H2 of θ1..θ3, N = H0 H1 H2 [0; I].

    (Each reflection written out for its j: inside a lane loop every inner loop must have a
    length known when compiled. Indices from the lane's start of A, ``a``, and the stride of a
    row of A, ``rs``: fewer operations for numba to compile than each field's full index.)"""
    n = len(joints)
    m = n - 3
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = lane_offsets(n)
    rs = 3 * BLOCK
    wide_vectors()
    for i in range(nl):
        a = A * BLOCK + i  # A[r, c] at a + r * rs + c * BLOCK
        t0 = T * BLOCK + i
        for r in range(n):
            for c in range(3):
                buf[_u(a + r * rs + c * BLOCK)] = buf[_u(t0 + (r * n + c) * BLOCK)]
        # H0: A[:, 0] becomes the reflector v_0 (scaled by sqrt(2/vᵀv): H = I - v vᵀ), applied to A[:, 1:]
        nrm = 0.0
        for r in range(n):
            x = buf[_u(a + r * rs)]
            nrm += x * x
        x = buf[_u(a)]
        buf[_u(a)] = x - -np.copysign(np.sqrt(nrm), x)
        vv = 0.0
        for r in range(n):
            x = buf[_u(a + r * rs)]
            vv += x * x
        for c in range(1, 3):
            d = 0.0
            for r in range(n):
                d += buf[_u(a + r * rs)] * buf[_u(a + r * rs + c * BLOCK)]
            f = 2.0 * d / vv
            for r in range(n):
                q = a + r * rs + c * BLOCK
                buf[_u(q)] = buf[_u(q)] - f * buf[_u(a + r * rs)]
        rr = np.sqrt(abs(2.0 / vv))  # (abs: no change; LLVM then knows the root's argument >= 0: no libm call)
        for r in range(n):
            buf[_u(a + r * rs)] = buf[_u(a + r * rs)] * rr
        # H1 on rows 1.. of A[:, 1:]
        a1 = a + BLOCK
        nrm = 0.0
        for r in range(1, n):
            x = buf[_u(a1 + r * rs)]
            nrm += x * x
        x = buf[_u(a1 + rs)]
        buf[_u(a1 + rs)] = x - -np.copysign(np.sqrt(nrm), x)
        vv = 0.0
        for r in range(1, n):
            x = buf[_u(a1 + r * rs)]
            vv += x * x
        d = 0.0
        for r in range(1, n):
            d += buf[_u(a1 + r * rs)] * buf[_u(a1 + r * rs + BLOCK)]
        f = 2.0 * d / vv
        for r in range(1, n):
            q = a1 + r * rs + BLOCK
            buf[_u(q)] = buf[_u(q)] - f * buf[_u(a1 + r * rs)]
        rr = np.sqrt(abs(2.0 / vv))
        for r in range(1, n):
            buf[_u(a1 + r * rs)] = buf[_u(a1 + r * rs)] * rr
        # H2 on rows 2.. of A[:, 2]
        a2 = a + 2 * BLOCK
        nrm = 0.0
        for r in range(2, n):
            x = buf[_u(a2 + r * rs)]
            nrm += x * x
        x = buf[_u(a2 + 2 * rs)]
        buf[_u(a2 + 2 * rs)] = x - -np.copysign(np.sqrt(nrm), x)
        vv = 0.0
        for r in range(2, n):
            x = buf[_u(a2 + r * rs)]
            vv += x * x
        rr = np.sqrt(abs(2.0 / vv))
        for r in range(2, n):
            buf[_u(a2 + r * rs)] = buf[_u(a2 + r * rs)] * rr
    for t in range(m):
        for i in range(nl):
            a = A * BLOCK + i
            nb = (NB + t * n) * BLOCK + i  # N[t][r] at nb + r * BLOCK
            for r in range(n):
                buf[_u(nb + r * BLOCK)] = 1.0 if r == 3 + t else 0.0
            d = 0.0  # H2
            for r in range(2, n):
                d += buf[_u(a + r * rs + 2 * BLOCK)] * buf[_u(nb + r * BLOCK)]
            for r in range(2, n):
                q = nb + r * BLOCK
                buf[_u(q)] = buf[_u(q)] - d * buf[_u(a + r * rs + 2 * BLOCK)]
            d = 0.0  # H1
            for r in range(1, n):
                d += buf[_u(a + r * rs + BLOCK)] * buf[_u(nb + r * BLOCK)]
            for r in range(1, n):
                q = nb + r * BLOCK
                buf[_u(q)] = buf[_u(q)] - d * buf[_u(a + r * rs + BLOCK)]
            d = 0.0  # H0
            for r in range(n):
                d += buf[_u(a + r * rs)] * buf[_u(nb + r * BLOCK)]
            for r in range(n):
                q = nb + r * BLOCK
                buf[_u(q)] = buf[_u(q)] - d * buf[_u(a + r * rs)]


@inlined
def translations(buf, nl, joints):
    """B = Jv N on every lane; for n − 3 = 3 the entries of BᵀB, for 2 BᵀB's eigen-solve, for 1 θ4 = N."""
    n = len(joints)
    m = n - 3
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = lane_offsets(n)
    wide_vectors()
    for i in range(nl):
        for t in range(m):
            x0 = x1 = x2 = 0.0
            for j in range(n):
                nb = buf[_u((NB + t * n + j) * BLOCK + i)]
                v0, v1, v2 = _three(buf, (S + 3 * n + j) * BLOCK + i, n)  # column j of Jv
                x0 += v0 * nb
                x1 += v1 * nb
                x2 += v2 * nb
            at = (B + 3 * t) * BLOCK + i
            buf[_u(at)] = x0
            buf[_u(at + BLOCK)] = x1
            buf[_u(at + 2 * BLOCK)] = x2
    if n == 4:  # (branches on n, not on m = n - 3: numba prunes those for the constant n)
        for i in range(nl):
            for r in range(n):
                buf[_u((T + r * n + 3) * BLOCK + i)] = buf[_u((NB + r) * BLOCK + i)]
    else:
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
            if n == 5:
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
def back(buf, nl, rtol, joints):
    """The rest on every lane after :func:`translations` and BᵀB's eigen-solve: the translations θ = N y,
    the sign convention, gate 3, the values and the twists (unscaled by ``2**e``)."""
    n = len(joints)
    m = n - 3
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = lane_offsets(n)
    wide_vectors()
    if n >= 5:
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
        for q in range(3 * n):  # Jv: the fields S + 3n .. S + 6n - 1, row by row
            s = buf[_u((S + 3 * n + q) * BLOCK + i)]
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
        if n >= 5:
            for q in range(m):
                y = buf[_u((Y + q) * BLOCK + i)]
                lam = y if y < lam else lam
        sv0, sv2 = buf[_u(SV0 * BLOCK + i)], buf[_u(SV2 * BLOCK + i)]
        low = _translation_lower_bound(lam, trace, jv, sv0, sv2)
        ok = _translation_gate(sv2, sv0, low, jv, buf[_u(RW * BLOCK + i)], buf[_u(RV * BLOCK + i)], n, rtol)
        buf[_u(DEG * BLOCK + i)] = buf[_u(DEG * BLOCK + i)] if ok else 1.0


@inlined
def column(buf, nl, c, joints):
    """Column ``c`` on every lane (a screw, or a translation of infinite pitch): the sign
    convention, the twist Ĵθ and the values."""
    n = len(joints)
    T, A, NB, B, TW, LAM, LAM0, PITCH, _ = lane_offsets(n)
    rs = n * BLOCK
    for i in range(nl):
        tc = (T + c) * BLOCK + i  # θ[r, c] at tc + r * rs
        # sign convention (policy.sign_index): the first entry within SIGN_TIE of the largest
        # magnitude of each θ is positive
        a = abs(buf[_u(tc)])
        for r in range(1, n):
            t = abs(buf[_u(tc + r * rs)])
            a = t if t > a else a
        limit = a - a * SIGN_TIE
        p = buf[_u(tc + (n - 1) * rs)]
        for r in range(n - 2, -1, -1):
            t = buf[_u(tc + r * rs)]
            p = t if abs(t) >= limit else p
        neg = p < 0
        # the values, from the twists Ĵθ
        o0 = o1 = o2 = p0 = p1 = p2 = 0.0
        for j in range(n):
            t = buf[_u(tc + j * rs)]
            t = -t if neg else t
            buf[_u(tc + j * rs)] = t
            w0, w1, w2, v0, v1, v2 = entries(buf, (S + j) * BLOCK + i, n)
            o0 += w0 * t
            o1 += w1 * t
            o2 += w2 * t
            p0 += v0 * t
            p1 += v1 * t
            p2 += v2 * t
        ww = o0 * o0 + o1 * o1 + o2 * o2
        dual = 2.0 * (o0 * p0 + o1 * p1 + o2 * p2)
        buf[_u((PITCH + c) * BLOCK + i)] = dual / (2.0 * ww) if c < 3 else np.inf
        e = np.int64(buf[_u(E * BLOCK + i)])
        s1 = pow2_normal(e)  # |e| <= 500 in the accepted range: normal powers
        s2 = pow2_normal(2 * e)
        buf[_u((LAM + c) * BLOCK + i)] = ww * s2
        buf[_u((LAM0 + c) * BLOCK + i)] = dual * s2
        _put6(buf, (TW + c) * BLOCK + i, n, o0 * s1, o1 * s1, o2 * s1, p0 * s1, p1 * s1, p2 * s1)
