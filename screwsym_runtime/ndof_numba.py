"""The compiled half of the n-DOF ω-basis route (n = 4, 5, 6): what ``ndof._closed_form`` does
for a batch, for a block of configurations in SIMD lanes, in numba.

Hand-written (``screwsym_runtime``); only the generated ``_compiled_ndof`` imports it. The
generated block puts the configurations of a block into its lanes, checks and scales them and
prints ``M = JωJωᵀ`` (``derivations.n_dof``) there, and solves M by the
compiled closed-form eigen-solver in lanes; then the function :func:`finisher` makes takes
``θ = Jωᵀu/√μ``, the null space of Jω (Householder reflections completing θ1..θ3), the
translations' basis (the eigenvectors of ``NᵀJvᵀJvN`` by the same closed forms as ``_ndof``),
the sign convention and the twists, on every lane of the block at once.

The lanes are a structure of arrays: field ``f`` of configuration ``i`` at
``buf[f * BLOCK + i]`` (the layout below). Each stage is one loop over the lanes with no
branch in it (choices are selects, the loops inside it run a number of times known when it is
compiled): LLVM vectorises it, 4 configurations per AVX2 instruction. The operations and
their order are those of the scalar form this replaced, so the results are the same to the
last bit; the compiled kernel's decisions did not move.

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

from .compiled import ROW_DEGENERATE, ROW_OK, exponent_normal, ijit, jit, pow2_normal, wide_vectors
from .eigen_numba import BLOCK, eigh2, eigh3_flagged, eigh3_lanes
from .eigen_numba import eigh2_scaled as _eigh2_scaled
from .policy import CLOSED_FORM_RATIO, MARGIN, SIGN_TIE, translation_gate, translation_lower_bound
from .runtime import KIND_SCREW, KIND_TRANSLATION

__all__ = ["M", "E", "RW", "RV", "EIG", "FLAG", "ST", "S", "finisher"]

#: The lane fields every n shares. Written by the generated block and head: M (6 upper entries), the
#: scale exponent, the references of Jω and Jv, the row's status code, the rows (``S + r·n + j``,
#: 6·n; scaled in place); by ``eigh3_lanes``: M's eigen-solve (12) and its flag. Then σ1, σ3, the
#: verdict (1.0: the row is degenerate), √μ (3), BᵀB (6 upper entries; n = 5, 6), its eigen-solve
#: (12; n = 5: the 2x2's six) and its flag, ‖Jv‖_F (for the translation gate). The n-dependent
#: fields follow S.
M, E, RW, RV, EIG, FLAG, SV0, SV2, DEG, SQ = 0, 6, 7, 8, 9, 21, 22, 23, 24, 25
BB, Y, FLAGY, JV, ST, S = 28, 34, 46, 47, 48, 49

#: The policy's translation gate and its lower bound of σ_min(Jv N), compiled (inlined into the lane loop).
_translation_gate = ijit(translation_gate)
_translation_lower_bound = ijit(translation_lower_bound)


@jit
def _at(f, i):
    """The index of field ``f`` of lane ``i``, unsigned (no negative-index wrap-around to test: the
    lane loops vectorise whatever the field's offset)."""
    return np.uint64(f * BLOCK + i)


def finisher(n):
    """The finishing stages for ``n`` joints (a compile-time constant: the loops over n unroll) and
    the number of lane fields they use: ``(finish, fields)``.

    ``finish(buf, nl, k0, rtol, status, lam, lam0, pitch, theta, twist, kinds, repeated)`` runs
    on lanes ``i < nl`` after M's eigen-solve (rows ``k0 + i``): gates, θ, null space,
    translations, values and twists in lanes, then the rows with status :data:`ROW_OK` that
    pass every gate are stored, the others get :data:`ROW_DEGENERATE`.

    The stages are compiled on their own (``jit``, called once per block), not inlined into the
    block: numba's typing of one function of them all took twice the compile time."""
    m = n - 3
    # the n-dependent fields: θ (n·n, ``T + j·n + c``), the Householder vectors (``A + 3·r + c``),
    # the null space (``NB + t·n + r``), B = Jv N (``B + 3·t + r``), the twists (6·n, ``TW + r·n + c``,
    # over A, NB and B, dead by then), λ, λ0 and the pitches (n each)
    T = S + 6 * n
    A = T + n * n
    NB = A + 3 * n
    B = NB + n * m
    TW = A
    LAM = max(B + 3 * m, TW + 6 * n)
    LAM0 = LAM + n
    PITCH = LAM0 + n
    fields = PITCH + n

    @jit
    def theta3(buf, nl, rtol):
        """Gates 1–2, θ1..θ3, σ1 and σ3 on every lane."""
        wide_vectors()
        for i in range(nl):
            mu0 = buf[_at(EIG, i)]
            mu1 = buf[_at(EIG + 1, i)]
            mu2 = buf[_at(EIG + 2, i)]
            # gate 1: distinct eigenvalues (with the margin), μ3 > 0
            ok = ((mu0 - mu1) > MARGIN * (rtol * mu0)) & ((mu1 - mu2) > MARGIN * (rtol * mu0)) & (mu2 > 0)
            buf[_at(DEG, i)] = 0.0 if ok else 1.0
            buf[_at(SQ, i)] = np.sqrt(mu0)
            buf[_at(SQ + 1, i)] = np.sqrt(mu1)
            buf[_at(SQ + 2, i)] = np.sqrt(mu2)
        # θ = Jωᵀu/√μ (u: the eigenvectors of M, column c at EIG + 3 + 3c)
        for c in range(3):
            for i in range(nl):
                sq = buf[_at(SQ + c, i)]
                u0 = buf[_at(EIG + 3 + 3 * c, i)]
                u1 = buf[_at(EIG + 4 + 3 * c, i)]
                u2 = buf[_at(EIG + 5 + 3 * c, i)]
                for j in range(n):
                    x = buf[_at(S + j, i)] * u0 + buf[_at(S + n + j, i)] * u1 + buf[_at(S + 2 * n + j, i)] * u2
                    buf[_at(T + j * n + c, i)] = x / sq
        # σ = |Jωθ| of θ1 and θ3
        for c in range(0, 3, 2):
            for i in range(nl):
                ss = 0.0
                for r in range(3):
                    x = 0.0
                    for j in range(n):
                        x += buf[_at(S + r * n + j, i)] * buf[_at(T + j * n + c, i)]
                    ss += x * x
                buf[_at(SV0 + c // 2, i)] = np.sqrt(ss)
        for i in range(nl):
            # gate 2: rank 3 (with the margin), resolved by the closed form
            sv0 = buf[_at(SV0, i)]
            sv2 = buf[_at(SV2, i)]
            rw = buf[_at(RW, i)]
            ref = sv0 if ((sv0 >= rw) | (sv0 != sv0)) else rw
            ok = (buf[_at(DEG, i)] == 0.0) & (sv2 > MARGIN * (rtol * ref)) & (sv2 > CLOSED_FORM_RATIO * sv0)
            buf[_at(DEG, i)] = 0.0 if ok else 1.0

    @jit
    def householder(buf, nl):
        """The null space N of Jω on every lane: Householder reflections H0 H1 H2 of θ1..θ3, N = H0 H1 H2 [0; I].

        (Each reflection written out for its j: inside a lane loop every inner loop must have a
        length known when compiled, and a helper called there would pass ``buf`` with reference
        counting, which stops the vectoriser.)"""
        wide_vectors()
        for i in range(nl):
            for r in range(n):
                for c in range(3):
                    buf[_at(A + 3 * r + c, i)] = buf[_at(T + r * n + c, i)]
            # H0: A[:, 0] becomes the reflector v_0 (scaled by sqrt(2/vᵀv): H = I - v vᵀ), applied to A[:, 1:]
            nrm = 0.0
            for r in range(n):
                x = buf[_at(A + 3 * r, i)]
                nrm += x * x
            x = buf[_at(A, i)]
            buf[_at(A, i)] = x - -np.copysign(np.sqrt(nrm), x)
            vv = 0.0
            for r in range(n):
                x = buf[_at(A + 3 * r, i)]
                vv += x * x
            for c in range(1, 3):
                d = 0.0
                for r in range(n):
                    d += buf[_at(A + 3 * r, i)] * buf[_at(A + 3 * r + c, i)]
                f = 2.0 * d / vv
                for r in range(n):
                    buf[_at(A + 3 * r + c, i)] = buf[_at(A + 3 * r + c, i)] - f * buf[_at(A + 3 * r, i)]
            rr = np.sqrt(abs(2.0 / vv))  # (abs: no change; LLVM then knows the root's argument >= 0: no libm call)
            for r in range(n):
                buf[_at(A + 3 * r, i)] = buf[_at(A + 3 * r, i)] * rr
            # H1 on rows 1.. of A[:, 1:]
            nrm = 0.0
            for r in range(1, n):
                x = buf[_at(A + 3 * r + 1, i)]
                nrm += x * x
            x = buf[_at(A + 4, i)]
            buf[_at(A + 4, i)] = x - -np.copysign(np.sqrt(nrm), x)
            vv = 0.0
            for r in range(1, n):
                x = buf[_at(A + 3 * r + 1, i)]
                vv += x * x
            d = 0.0
            for r in range(1, n):
                d += buf[_at(A + 3 * r + 1, i)] * buf[_at(A + 3 * r + 2, i)]
            f = 2.0 * d / vv
            for r in range(1, n):
                buf[_at(A + 3 * r + 2, i)] = buf[_at(A + 3 * r + 2, i)] - f * buf[_at(A + 3 * r + 1, i)]
            rr = np.sqrt(abs(2.0 / vv))
            for r in range(1, n):
                buf[_at(A + 3 * r + 1, i)] = buf[_at(A + 3 * r + 1, i)] * rr
            # H2 on rows 2.. of A[:, 2]
            nrm = 0.0
            for r in range(2, n):
                x = buf[_at(A + 3 * r + 2, i)]
                nrm += x * x
            x = buf[_at(A + 8, i)]
            buf[_at(A + 8, i)] = x - -np.copysign(np.sqrt(nrm), x)
            vv = 0.0
            for r in range(2, n):
                x = buf[_at(A + 3 * r + 2, i)]
                vv += x * x
            rr = np.sqrt(abs(2.0 / vv))
            for r in range(2, n):
                buf[_at(A + 3 * r + 2, i)] = buf[_at(A + 3 * r + 2, i)] * rr
        for t in range(m):
            for i in range(nl):
                for r in range(n):
                    buf[_at(NB + t * n + r, i)] = 1.0 if r == 3 + t else 0.0
                d = 0.0  # H2
                for r in range(2, n):
                    d += buf[_at(A + 3 * r + 2, i)] * buf[_at(NB + t * n + r, i)]
                for r in range(2, n):
                    buf[_at(NB + t * n + r, i)] = buf[_at(NB + t * n + r, i)] - d * buf[_at(A + 3 * r + 2, i)]
                d = 0.0  # H1
                for r in range(1, n):
                    d += buf[_at(A + 3 * r + 1, i)] * buf[_at(NB + t * n + r, i)]
                for r in range(1, n):
                    buf[_at(NB + t * n + r, i)] = buf[_at(NB + t * n + r, i)] - d * buf[_at(A + 3 * r + 1, i)]
                d = 0.0  # H0
                for r in range(n):
                    d += buf[_at(A + 3 * r, i)] * buf[_at(NB + t * n + r, i)]
                for r in range(n):
                    buf[_at(NB + t * n + r, i)] = buf[_at(NB + t * n + r, i)] - d * buf[_at(A + 3 * r, i)]

    @jit
    def translations(buf, nl):
        """B = Jv N on every lane; for n − 3 = 3 the entries of BᵀB, for 2 BᵀB's eigen-solve, for 1 θ4 = N."""
        wide_vectors()
        for i in range(nl):
            for t in range(m):
                for r in range(3):
                    x = 0.0
                    for j in range(n):
                        x += buf[_at(S + (3 + r) * n + j, i)] * buf[_at(NB + t * n + j, i)]
                    buf[_at(B + 3 * t + r, i)] = x
        if m == 1:
            for i in range(nl):
                for r in range(n):
                    buf[_at(T + r * n + 3, i)] = buf[_at(NB + r, i)]
        elif m >= 2:
            for i in range(nl):
                b00 = buf[_at(B, i)]
                b10 = buf[_at(B + 1, i)]
                b20 = buf[_at(B + 2, i)]
                b01 = buf[_at(B + 3, i)]
                b11 = buf[_at(B + 4, i)]
                b21 = buf[_at(B + 5, i)]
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
                        buf[_at(Y + q, i)] = y[q]
                    buf[_at(FLAGY, i)] = 0.0 if okk else 1.0
                    buf[_at(BB, i)] = a00
                    buf[_at(BB + 1, i)] = a01
                    buf[_at(BB + 3, i)] = a11
                else:
                    b02 = buf[_at(B + 6, i)]
                    b12 = buf[_at(B + 7, i)]
                    b22 = buf[_at(B + 8, i)]
                    buf[_at(BB, i)] = a00
                    buf[_at(BB + 1, i)] = a01
                    buf[_at(BB + 2, i)] = b00 * b02 + b10 * b12 + b20 * b22
                    buf[_at(BB + 3, i)] = a11
                    buf[_at(BB + 4, i)] = b01 * b02 + b11 * b12 + b21 * b22
                    buf[_at(BB + 5, i)] = b02 * b02 + b12 * b12 + b22 * b22

    @jit
    def front(buf, nl, rtol):
        """Gates 1–2, θ1..θ3, σ1 and σ3, the null space N and B = Jv N on every lane; for n − 3 = 3
        the entries of BᵀB, for 2 BᵀB's eigen-solve, for 1 θ4 = N."""
        wide_vectors()
        theta3(buf, nl, rtol)
        householder(buf, nl)
        translations(buf, nl)

    @jit
    def back(buf, nl, rtol):
        """The rest on every lane after :func:`front` and BᵀB's eigen-solve: the translations θ = N y,
        the sign convention, gate 3, the values and the twists (unscaled by ``2**e``)."""
        wide_vectors()
        if m >= 2:
            for i in range(nl):
                for c in range(m):
                    # y: BᵀB's eigenvectors, column c at Y + 2 + 2c (2x2) or Y + 3 + 3c (3x3)
                    for r in range(n):
                        x = 0.0
                        for t in range(m):
                            p = buf[_at(NB + t * n + r, i)] * buf[_at(Y + m + m * c + t, i)]
                            x = p if t == 0 else x + p
                        buf[_at(T + r * n + 3 + c, i)] = x
        for i in range(nl):
            jv = 0.0
            for r in range(3, 6):
                for j in range(n):
                    s = buf[_at(S + r * n + j, i)]
                    jv += s * s
            jv = np.sqrt(jv)
            buf[_at(JV, i)] = jv
            # gate 3: certainly no self-motion (the policy's gate, on a lower bound of σ_min(Jv N)
            # from BᵀB's least eigenvalue: Y .. Y + m − 1 after its eigen-solve; |B|² for m = 1)
            trace = 0.0
            for q in range(3 * m):
                b = buf[_at(B + q, i)]
                trace += b * b
            lam = trace
            if m >= 2:
                for q in range(m):
                    y = buf[_at(Y + q, i)]
                    lam = y if y < lam else lam
            sv0, sv2 = buf[_at(SV0, i)], buf[_at(SV2, i)]
            low = _translation_lower_bound(lam, trace, jv, sv0, sv2)
            ok = _translation_gate(sv2, sv0, low, jv, buf[_at(RW, i)], buf[_at(RV, i)], n, rtol)
            buf[_at(DEG, i)] = buf[_at(DEG, i)] if ok else 1.0
        for c in range(3):
            screw_column(buf, nl, c)
        for c in range(3, n):
            translation_column(buf, nl, c)

    def column_of(screw):
        @jit
        def column(buf, nl, c):
            """Column ``c`` on every lane: the sign convention, the twist Ĵθ and the values."""
            wide_vectors()
            _column(buf, nl, c, screw)

        return column

    @ijit
    def _column(buf, nl, c, screw):
        for i in range(nl):
            # sign convention (policy.sign_index): the first entry within SIGN_TIE of the largest
            # magnitude of each θ is positive
            a = abs(buf[_at(T + c, i)])
            for r in range(1, n):
                t = abs(buf[_at(T + r * n + c, i)])
                a = t if t > a else a
            limit = a - a * SIGN_TIE
            p = buf[_at(T + (n - 1) * n + c, i)]
            for r in range(n - 2, -1, -1):
                t = buf[_at(T + r * n + c, i)]
                p = t if abs(t) >= limit else p
            neg = p < 0
            # the values, from the twists Ĵθ
            o0 = o1 = o2 = p0 = p1 = p2 = 0.0
            for j in range(n):
                t = buf[_at(T + j * n + c, i)]
                t = -t if neg else t
                buf[_at(T + j * n + c, i)] = t
                o0 += buf[_at(S + j, i)] * t
                o1 += buf[_at(S + n + j, i)] * t
                o2 += buf[_at(S + 2 * n + j, i)] * t
                p0 += buf[_at(S + 3 * n + j, i)] * t
                p1 += buf[_at(S + 4 * n + j, i)] * t
                p2 += buf[_at(S + 5 * n + j, i)] * t
            ww = o0 * o0 + o1 * o1 + o2 * o2
            dual = 2.0 * (o0 * p0 + o1 * p1 + o2 * p2)
            if screw:
                buf[_at(PITCH + c, i)] = dual / (2.0 * ww)
            else:
                buf[_at(PITCH + c, i)] = np.inf
            e = np.int64(buf[_at(E, i)])
            s1 = pow2_normal(e)  # |e| <= 500 in the accepted range: normal powers
            s2 = pow2_normal(2 * e)
            buf[_at(LAM + c, i)] = ww * s2
            buf[_at(LAM0 + c, i)] = dual * s2
            buf[_at(TW + c, i)] = o0 * s1
            buf[_at(TW + n + c, i)] = o1 * s1
            buf[_at(TW + 2 * n + c, i)] = o2 * s1
            buf[_at(TW + 3 * n + c, i)] = p0 * s1
            buf[_at(TW + 4 * n + c, i)] = p1 * s1
            buf[_at(TW + 5 * n + c, i)] = p2 * s1

    screw_column, translation_column = column_of(True), column_of(False)

    @jit
    def finish(buf, nl, k0, rtol, status, lam, lam0, pitch, theta, twist, kinds, repeated):
        wide_vectors()
        front(buf, nl, rtol)
        for i in range(nl):  # the rows gates 1-2 stopped: no fallback eigen-solve on their lanes
            if status[k0 + i] == ROW_OK and buf[_at(DEG, i)] != 0.0:
                status[k0 + i] = ROW_DEGENERATE
        if m == 3:
            eigh3_lanes(buf, nl, BB, Y, FLAGY)
            eigh3_flagged(buf, nl, BB, Y, FLAGY, status, k0, ROW_OK)
        elif m == 2:
            for i in range(nl):
                if status[k0 + i] == ROW_OK and buf[_at(FLAGY, i)] != 0.0:
                    y = eigh2(buf[_at(BB, i)], buf[_at(BB + 1, i)], buf[_at(BB + 3, i)])
                    for q in range(6):
                        buf[_at(Y + q, i)] = y[q]
        back(buf, nl, rtol)
        for i in range(nl):
            k = k0 + i
            if status[k] == ROW_OK:
                if buf[_at(DEG, i)] != 0.0:
                    status[k] = ROW_DEGENERATE
                else:
                    for c in range(n):
                        lam[k, c] = buf[_at(LAM + c, i)]
                        lam0[k, c] = buf[_at(LAM0 + c, i)]
                        pitch[k, c] = buf[_at(PITCH + c, i)]
                        kinds[k, c] = KIND_SCREW if c < 3 else KIND_TRANSLATION
                        repeated[k, c] = c >= 3 and m > 1
                        for r in range(n):
                            theta[k, r, c] = buf[_at(T + r * n + c, i)]
                    for r in range(6):
                        for c in range(n):
                            twist[k, r, c] = buf[_at(TW + r * n + c, i)]

    return finish, fields
