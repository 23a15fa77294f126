"""The common case of the compiled singular-g route (:mod:`.h_singular`) in lanes: 3-DOF rows whose
Jω has rank 2 and whose one translation is coupled (a (−∞, +∞) pair and one finite pitch, as every
3-RPS configuration and the rows of a pure-translation column mixed by any joint basis), run over
blocks of :data:`lanes.BLOCK` rows with no branch per row, so that LLVM vectorises the square
roots and divisions across rows (the scalar route, :mod:`.h_singular_row`, is latency-bound: about
20 square roots and 40 divisions a row, each waiting for the one before).

The steps are the scalar route's (:func:`.h_singular_row.decisions`, then
:func:`.h_singular_row.screws` and ``h_singular._write``) for r = 2, t = 1, k = 1 (so q = 1), in the
same order of operations, so a row decided here has the scalar route's results bit for bit (the
tests check it): the one-sided Jacobi SVD of Jω (:func:`.jacobi_numba.rotation`, a rotation
skipped exactly where the scalar route skips it, sweeps until every lane of the block has
converged, at most :data:`.jacobi_numba.SWEEPS`), the policy's rank, self-motion gate and coupling
rules compiled (the scalar route's own compiled rule functions, each by :data:`policy.MARGIN`), the
SVD of the column-scaled Jωt (always computed: where the scaling is one power of two on Jω's
columns it equals the scalar route's scaled copy of Jω's, Jacobi commuting with an exact scaling),
the compressed pencil (1 × 1), the unit rates with the sign convention, twists, axes and points.

A lane leaves the row to the scalar route (``left`` nonzero) wherever the scalar route would take
another branch or this form is not exact: a rank other than 2 or a singular value within the
margin, the gate not clearing the row (the scalar route then counts self-motions on the
equilibrated J̃), an uncoupled translation or a coupling within the margin, a Jacobi SVD not
converged, and any power of two outside the normal range or a subnormal value (where the scalar
route calls libm).
"""

import math

import numpy as np

from .compiled import _bits, called, inlined, jit, pow2_normal
from .h_singular_row import (
    _coupling_tolerance,
    _decided,
    _equilibration_scales,
    _rank_tolerance,
    _translation_gate,
    _translation_lower_bound,
)
from .jacobi_numba import SWEEPS, rotation
from .lanes import BLOCK, fields, load9, store9
from .policy import EPS
from .rows_numba import sign3
from .runtime import KIND_SCREW, KIND_TRANSLATION

__all__ = ["lanes", "LEFT"]

#: ``left``'s code of a row the lanes leave (above the scalar route's step codes).
LEFT = 12

#: The lane fields: the scaled row A (6 × 3, row-major), its exponent, the references, the matrix
#: under Jacobi (X, 3 × 3) and its rotations (V), singular values, convergence, the lane's flag
#: (1: decided here), Jω's null vector (N, kept from the decisions) and the column exponents (E),
#: then the results.
_LANE_FIELDS = (
    ("a", 18),
    ("e0", 1),
    ("rw", 1),
    ("rv", 1),
    ("x", 9),
    ("v", 9),
    ("sv", 3),
    ("cv", 1),
    ("al", 1),
    ("be", 1),
    ("ga", 1),
    ("ok", 1),
    ("null", 3),
    ("e", 3),
    ("pitch", 3),
    ("theta", 9),
    ("twist", 18),
    ("dir", 9),
    ("point", 9),
)
(_A, _E0, _RW, _RV, _X, _V, _SV, _CV, _AL, _BE, _GA, _OK, _N, _E, _PITCH, _THETA, _TWIST, _DIR, _POINT, _NF) = fields(
    *_LANE_FIELDS
)  # fmt: skip

#: The smallest normal float64.
_NORMAL_MIN = 2.2250738585072014e-308


@inlined
def _exp(x):
    """``math.frexp(x)[1]`` for a normal ``x`` (else garbage: the lane is flagged by :func:`_normal`)."""
    return ((_bits(x) >> 52) & 0x7FF) - 1022


@inlined
def _normal(x):
    """Whether ``x`` is a normal float (nonzero, not subnormal, finite)."""
    return _NORMAL_MIN <= abs(x) < math.inf


@inlined
def _in_range(k):
    """Whether ``2**k`` is a normal float (``h_singular_row.ldexp``'s product form)."""
    return -1022 <= k <= 1023


@inlined
def _ldexp(x, k):
    """``x * 2**k`` for ``k`` in range (else clamped: the lane is flagged by :func:`_in_range`)."""
    return x * pow2_normal(min(max(k, -1022), 1023))


@inlined
def _test(buf, nb, p, q):
    """The Gram entries of X's columns ``p, q`` in every lane (into fields), whether
    :func:`.jacobi_numba.svd` skips the pair (the columns orthogonal: the lane's sweep flag cleared
    otherwise); returns the number of lanes that rotate."""
    rotate = 0  # (an integer sum: a float one would keep LLVM from vectorising the loop)
    for i in range(nb):
        p0 = buf[(_X + p) * BLOCK + i]
        p1 = buf[(_X + 3 + p) * BLOCK + i]
        p2 = buf[(_X + 6 + p) * BLOCK + i]
        q0 = buf[(_X + q) * BLOCK + i]
        q1 = buf[(_X + 3 + q) * BLOCK + i]
        q2 = buf[(_X + 6 + q) * BLOCK + i]
        al = 0.0 + p0 * p0 + p1 * p1 + p2 * p2
        be = 0.0 + q0 * q0 + q1 * q1 + q2 * q2
        ga = 0.0 + p0 * q0 + p1 * q1 + p2 * q2
        skip = (ga == 0.0) | (abs(ga) <= EPS * math.sqrt(al * be))  # (both sides: no branch)
        buf[_AL * BLOCK + i] = al
        buf[_BE * BLOCK + i] = be
        buf[_GA * BLOCK + i] = 0.0 if skip else ga
        buf[_CV * BLOCK + i] = buf[_CV * BLOCK + i] if skip else 0.0
        rotate += 0 if skip else 1
    return rotate


@inlined
def _rotate(buf, nb, p, q):
    """The Jacobi rotation of X's (and V's) columns ``p, q`` in every lane whose pair is not
    skipped (:func:`_test`: ``ga`` 0 where skipped, the lane left as it is)."""
    for i in range(nb):
        al = buf[_AL * BLOCK + i]
        be = buf[_BE * BLOCK + i]
        ga = buf[_GA * BLOCK + i]
        skip = ga == 0.0
        c, sn, _ = rotation(al, be, 1.0 if skip else ga)
        _turn(buf, (_X + p) * BLOCK + i, (_X + q) * BLOCK + i, c, sn, skip)
        _turn(buf, (_X + 3 + p) * BLOCK + i, (_X + 3 + q) * BLOCK + i, c, sn, skip)
        _turn(buf, (_X + 6 + p) * BLOCK + i, (_X + 6 + q) * BLOCK + i, c, sn, skip)
        _turn(buf, (_V + p) * BLOCK + i, (_V + q) * BLOCK + i, c, sn, skip)
        _turn(buf, (_V + 3 + p) * BLOCK + i, (_V + 3 + q) * BLOCK + i, c, sn, skip)
        _turn(buf, (_V + 6 + p) * BLOCK + i, (_V + 6 + q) * BLOCK + i, c, sn, skip)


@inlined
def _turn(buf, at_x, at_y, c, sn, skip):
    """The entries ``x, y`` at ``at_x, at_y`` rotated (``c x − s y``, ``s x + c y``), unless ``skip``."""
    x = buf[at_x]
    y = buf[at_y]
    buf[at_x] = x if skip else c * x - sn * y
    buf[at_y] = y if skip else sn * x + c * y


@inlined
def _sort(buf, i):
    """The singular values of lane ``i`` (column norms of X) decreasing, X's and V's columns moved
    along (:func:`.jacobi_numba.svd`'s selection sort); a lane not converged is flagged."""
    x00, x01, x02, x10, x11, x12, x20, x21, x22 = load9(buf, _X * BLOCK + i)
    v00, v01, v02, v10, v11, v12, v20, v21, v22 = load9(buf, _V * BLOCK + i)
    s0 = math.sqrt(0.0 + x00 * x00 + x10 * x10 + x20 * x20)
    s1 = math.sqrt(0.0 + x01 * x01 + x11 * x11 + x21 * x21)
    s2 = math.sqrt(0.0 + x02 * x02 + x12 * x12 + x22 * x22)
    # j = 0: the first largest to column 0
    b1 = s1 > s0
    b2 = s2 > (s1 if b1 else s0)
    t0, t1, t2, u0, u1, u2, st = x00, x10, x20, v00, v10, v20, s0
    x00 = x02 if b2 else (x01 if b1 else x00)
    x10 = x12 if b2 else (x11 if b1 else x10)
    x20 = x22 if b2 else (x21 if b1 else x20)
    v00 = v02 if b2 else (v01 if b1 else v00)
    v10 = v12 if b2 else (v11 if b1 else v10)
    v20 = v22 if b2 else (v21 if b1 else v20)
    s0 = s2 if b2 else (s1 if b1 else s0)
    m1 = b1 and not b2  # column 1 takes the old column 0
    x01, x11, x21 = (t0 if m1 else x01), (t1 if m1 else x11), (t2 if m1 else x21)
    v01, v11, v21 = (u0 if m1 else v01), (u1 if m1 else v11), (u2 if m1 else v21)
    s1 = st if m1 else s1
    x02, x12, x22 = (t0 if b2 else x02), (t1 if b2 else x12), (t2 if b2 else x22)
    v02, v12, v22 = (u0 if b2 else v02), (u1 if b2 else v12), (u2 if b2 else v22)
    s2 = st if b2 else s2
    # j = 1
    w = s2 > s1
    x01, x02 = (x02, x01) if w else (x01, x02)
    x11, x12 = (x12, x11) if w else (x11, x12)
    x21, x22 = (x22, x21) if w else (x21, x22)
    v01, v02 = (v02, v01) if w else (v01, v02)
    v11, v12 = (v12, v11) if w else (v11, v12)
    v21, v22 = (v22, v21) if w else (v21, v22)
    s1, s2 = (s2, s1) if w else (s1, s2)
    store9(buf, _X * BLOCK + i, x00, x01, x02, x10, x11, x12, x20, x21, x22)
    store9(buf, _V * BLOCK + i, v00, v01, v02, v10, v11, v12, v20, v21, v22)
    buf[_SV * BLOCK + i] = s0
    buf[(_SV + 1) * BLOCK + i] = s1
    buf[(_SV + 2) * BLOCK + i] = s2
    if buf[_CV * BLOCK + i] == 0.0:
        buf[_OK * BLOCK + i] = 0.0


@called
def _svd(buf, nb):
    """:func:`.jacobi_numba.svd` of every lane's X (3 × 3), V from the identity: sweeps over the
    block until each lane has converged (a converged lane's further sweeps skip every pair: no
    change), at most ``SWEEPS``."""
    for i in range(nb):
        store9(buf, _V * BLOCK + i, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    for _ in range(SWEEPS):  # pairs (0, 1), (0, 2), (1, 2); each rotated only if a lane needs it
        for i in range(nb):
            buf[_CV * BLOCK + i] = 1.0
        n01 = _test(buf, nb, 0, 1)
        if n01 > 0:
            _rotate(buf, nb, 0, 1)
        n02 = _test(buf, nb, 0, 2)
        if n02 > 0:
            _rotate(buf, nb, 0, 2)
        n12 = _test(buf, nb, 1, 2)
        if n12 > 0:
            _rotate(buf, nb, 1, 2)
        if n01 + n02 + n12 == 0:
            break
    for i in range(nb):
        _sort(buf, i)


@inlined
def _load(J, idx, m0, nb, ref, buf):
    """Rows ``idx[m0 : m0 + nb]``, each scaled by the power of two at its largest entry (as
    ``h_singular._serial``), into A, and Jω into X."""
    one_ref = ref.shape[0] == 1
    for i in range(nb):
        k = idx[m0 + i]
        big = 0.0
        for r in range(6):
            for c in range(3):
                big = max(big, abs(J[k, r, c]))
        e0 = _exp(big)
        sc = pow2_normal(-e0)
        for r in range(6):
            for c in range(3):
                x = J[k, r, c] * sc
                buf[(_A + 3 * r + c) * BLOCK + i] = x
                if r < 3:
                    buf[(_X + 3 * r + c) * BLOCK + i] = x
        kr = 0 if one_ref else k
        buf[_E0 * BLOCK + i] = e0
        buf[_RW * BLOCK + i] = ref[kr, 0] * sc
        buf[_RV * BLOCK + i] = ref[kr, 1] * sc
        buf[_OK * BLOCK + i] = 1.0 if (_normal(big) and _in_range(-e0)) else 0.0


@inlined
def _decide(buf, i, rtol):
    """``h_singular_row.decisions`` for lane ``i`` where it decides rank 2 and no self-motion by the
    gate: the null vector of Jω (V's last column) and the column exponents kept, and X set to the
    column-scaled Jωt for its SVD; else the lane is flagged."""
    ok = buf[_OK * BLOCK + i] != 0.0
    s0 = buf[_SV * BLOCK + i]
    s1 = buf[(_SV + 1) * BLOCK + i]
    s2 = buf[(_SV + 2) * BLOCK + i]
    rw = buf[_RW * BLOCK + i]
    rv = buf[_RV * BLOCK + i]
    tol = _rank_tolerance(s0, rtol, rw)
    ok = ok and _decided(s0, tol) and _decided(s1, tol) and _decided(s2, tol)
    ok = ok and s0 > tol and s1 > tol and not s2 > tol  # r = 2
    n0 = buf[(_V + 2) * BLOCK + i]
    n1 = buf[(_V + 5) * BLOCK + i]
    n2 = buf[(_V + 8) * BLOCK + i]
    a = load9(buf, _A * BLOCK + i)  # Jω
    b = load9(buf, (_A + 9) * BLOCK + i)  # Jv
    p0 = 0.0 + b[0] * n0 + b[1] * n1 + b[2] * n2
    p1 = 0.0 + b[3] * n0 + b[4] * n1 + b[5] * n2
    p2 = 0.0 + b[6] * n0 + b[7] * n1 + b[8] * n2
    trace = 0.0 + p0 * p0 + p1 * p1 + p2 * p2
    jv = math.sqrt(
        0.0 + b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3] + b[4] * b[4] + b[5] * b[5]
        + b[6] * b[6] + b[7] * b[7] + b[8] * b[8]
    )  # fmt: skip
    low = _translation_lower_bound(trace, trace, jv, s0, s1)
    # h_singular_row._column_exponents (n = 3)
    wn0 = math.sqrt(0.0 + a[0] * a[0] + a[3] * a[3] + a[6] * a[6])
    vn0 = math.sqrt(0.0 + b[0] * b[0] + b[3] * b[3] + b[6] * b[6])
    wn1 = math.sqrt(0.0 + a[1] * a[1] + a[4] * a[4] + a[7] * a[7])
    vn1 = math.sqrt(0.0 + b[1] * b[1] + b[4] * b[4] + b[7] * b[7])
    wn2 = math.sqrt(0.0 + a[2] * a[2] + a[5] * a[5] + a[8] * a[8])
    vn2 = math.sqrt(0.0 + b[2] * b[2] + b[5] * b[5] + b[8] * b[8])
    big_w = max(max(max(wn0, wn1), wn2), rw)
    big_v = max(max(max(vn0, vn1), vn2), rv)
    ok = ok and _normal(big_w) and _normal(big_v)
    ea = _exp(big_w)
    eb = _exp(big_v)
    ok = ok and _in_range(-ea) and _in_range(-eb)
    c0 = max(_ldexp(wn0, -ea), _ldexp(vn0, -eb))
    c1 = max(_ldexp(wn1, -ea), _ldexp(vn1, -eb))
    c2 = max(_ldexp(wn2, -ea), _ldexp(vn2, -eb))
    largest = max(max(max(_ldexp(rw, -ea), _ldexp(rv, -eb)), max(c0, c1)), c2)
    d0 = _equilibration_scales(c0, largest, rtol)
    d1 = _equilibration_scales(c1, largest, rtol)
    d2 = _equilibration_scales(c2, largest, rtol)
    ok = ok and _normal(d0) and _normal(d1) and _normal(d2)
    e0, e1, e2 = _exp(d0), _exp(d1), _exp(d2)
    ok = ok and _translation_gate(s1, s0, low, jv, rw, rv, 3, rtol)
    buf[(_N + 0) * BLOCK + i] = n0
    buf[(_N + 1) * BLOCK + i] = n1
    buf[(_N + 2) * BLOCK + i] = n2
    buf[(_E + 0) * BLOCK + i] = e0
    buf[(_E + 1) * BLOCK + i] = e1
    buf[(_E + 2) * BLOCK + i] = e2
    ok = ok and _in_range(-e0) and _in_range(-e1) and _in_range(-e2)
    store9(
        buf, _X * BLOCK + i,
        _ldexp(a[0], -e0), _ldexp(a[1], -e1), _ldexp(a[2], -e2),
        _ldexp(a[3], -e0), _ldexp(a[4], -e1), _ldexp(a[5], -e2),
        _ldexp(a[6], -e0), _ldexp(a[7], -e1), _ldexp(a[8], -e2),
    )  # fmt: skip
    buf[_OK * BLOCK + i] = 1.0 if ok else 0.0


@inlined
def _rate(f0, f1, f2, e0, e1, e2):
    """``h_singular_row._unit_rate`` (n = 3) of the joint rates ``f`` of the column-scaled J with
    column exponents ``e``: the unit θ with the sign convention, and whether it is exact here."""
    z0, z1, z2 = f0 != 0.0, f1 != 0.0, f2 != 0.0
    k0 = _exp(f0) - e0
    k1 = _exp(f1) - e1
    k2 = _exp(f2) - e2
    top = k0 if z0 else 0
    top = (k1 if (not (z0) or k1 > top) else top) if z1 else top
    top = (k2 if (not (z0 or z1) or k2 > top) else top) if z2 else top
    ok = (_normal(f0) or not z0) and (_normal(f1) or not z1) and (_normal(f2) or not z2)
    ok = ok and _in_range(-e0 - top) and _in_range(-e1 - top) and _in_range(-e2 - top)
    o0 = _ldexp(f0, -e0 - top)
    o1 = _ldexp(f1, -e1 - top)
    o2 = _ldexp(f2, -e2 - top)
    nrm = math.sqrt(0.0 + o0 * o0 + o1 * o1 + o2 * o2)
    o0 /= nrm
    o1 /= nrm
    o2 /= nrm
    sg = sign3(o0, o1, o2)
    return o0 * sg, o1 * sg, o2 * sg, ok


@inlined
def _column(buf, i, c, a, b, th0, th1, th2, h, e0):
    """``h_singular._write`` for column ``c`` of lane ``i``: the pitch, θ, the twist Ĵθ (times
    2**e0), the axis and point; whether it is exact here."""
    fin = math.isfinite(h)
    w0 = 0.0 + a[0] * th0 + a[1] * th1 + a[2] * th2
    w1 = 0.0 + a[3] * th0 + a[4] * th1 + a[5] * th2
    w2 = 0.0 + a[6] * th0 + a[7] * th1 + a[8] * th2
    v0 = 0.0 + b[0] * th0 + b[1] * th1 + b[2] * th2
    v1 = 0.0 + b[3] * th0 + b[4] * th1 + b[5] * th2
    v2 = 0.0 + b[6] * th0 + b[7] * th1 + b[8] * th2
    big_w = max(max(max(0.0, abs(w0)), abs(w1)), abs(w2))
    big_v = max(max(max(0.0, abs(v0)), abs(v1)), abs(v2))
    big = big_w if fin else big_v
    ex = -_exp(big)
    ok = _normal(big) and _in_range(ex) and _in_range(e0)
    y0 = _ldexp(w0 if fin else v0, ex)
    y1 = _ldexp(w1 if fin else v1, ex)
    y2 = _ldexp(w2 if fin else v2, ex)
    ww = 0.0 + y0 * y0 + y1 * y1 + y2 * y2
    nw = math.sqrt(ww)
    buf[(_PITCH + c) * BLOCK + i] = h
    buf[(_THETA + c) * BLOCK + i] = th0
    buf[(_THETA + 3 + c) * BLOCK + i] = th1
    buf[(_THETA + 6 + c) * BLOCK + i] = th2
    buf[(_DIR + c) * BLOCK + i] = y0 / nw
    buf[(_DIR + 3 + c) * BLOCK + i] = y1 / nw
    buf[(_DIR + 6 + c) * BLOCK + i] = y2 / nw
    sw0, sw1, sw2 = _ldexp(w0, ex), _ldexp(w1, ex), _ldexp(w2, ex)
    sv0, sv1, sv2 = _ldexp(v0, ex), _ldexp(v1, ex), _ldexp(v2, ex)
    nan = math.nan
    buf[(_POINT + c) * BLOCK + i] = (sw1 * sv2 - sw2 * sv1) / ww if fin else nan
    buf[(_POINT + 3 + c) * BLOCK + i] = (sw2 * sv0 - sw0 * sv2) / ww if fin else nan
    buf[(_POINT + 6 + c) * BLOCK + i] = (sw0 * sv1 - sw1 * sv0) / ww if fin else nan
    buf[(_TWIST + c) * BLOCK + i] = _ldexp(w0, e0)
    buf[(_TWIST + 3 + c) * BLOCK + i] = _ldexp(w1, e0)
    buf[(_TWIST + 6 + c) * BLOCK + i] = _ldexp(w2, e0)
    buf[(_TWIST + 9 + c) * BLOCK + i] = _ldexp(v0, e0)
    buf[(_TWIST + 12 + c) * BLOCK + i] = _ldexp(v1, e0)
    buf[(_TWIST + 15 + c) * BLOCK + i] = _ldexp(v2, e0)
    return ok


@inlined
def _screws(buf, i, rtol):
    """``h_singular_row.screws`` (r = 2, t = 1, coupled: q = 1) and ``h_singular._write`` for lane
    ``i``, from the SVD of Jωt in X, V, SV; else the lane is flagged."""
    ok = buf[_OK * BLOCK + i] != 0.0
    s0 = buf[_SV * BLOCK + i]
    s1 = buf[(_SV + 1) * BLOCK + i]
    x00, x01, _, x10, x11, _, x20, x21, _ = load9(buf, _X * BLOCK + i)
    v00, v01, v02, v10, v11, v12, v20, v21, v22 = load9(buf, _V * BLOCK + i)
    e0 = np.int64(buf[_E * BLOCK + i])
    e1 = np.int64(buf[(_E + 1) * BLOCK + i])
    e2 = np.int64(buf[(_E + 2) * BLOCK + i])
    ee = np.int64(buf[_E0 * BLOCK + i])
    a = load9(buf, _A * BLOCK + i)
    b = load9(buf, (_A + 9) * BLOCK + i)
    # Jvt (the columns scaled by 2**-e), then P = Jvt V
    t0, t1, t2 = _ldexp(b[0], -e0), _ldexp(b[1], -e1), _ldexp(b[2], -e2)
    t3, t4, t5 = _ldexp(b[3], -e0), _ldexp(b[4], -e1), _ldexp(b[5], -e2)
    t6, t7, t8 = _ldexp(b[6], -e0), _ldexp(b[7], -e1), _ldexp(b[8], -e2)
    p00 = 0.0 + t0 * v00 + t1 * v10 + t2 * v20
    p01 = 0.0 + t0 * v01 + t1 * v11 + t2 * v21
    p02 = 0.0 + t0 * v02 + t1 * v12 + t2 * v22
    p10 = 0.0 + t3 * v00 + t4 * v10 + t5 * v20
    p11 = 0.0 + t3 * v01 + t4 * v11 + t5 * v21
    p12 = 0.0 + t3 * v02 + t4 * v12 + t5 * v22
    p20 = 0.0 + t6 * v00 + t7 * v10 + t8 * v20
    p21 = 0.0 + t6 * v01 + t7 * v11 + t8 * v21
    p22 = 0.0 + t6 * v02 + t7 * v12 + t8 * v22
    # Ar (S, symmetric) and Bc (R)
    s00 = (x00 * p00 + x10 * p10 + x20 * p20) + (p00 * x00 + p10 * x10 + p20 * x20)
    s01 = (x00 * p01 + x10 * p11 + x20 * p21) + (p00 * x01 + p10 * x11 + p20 * x21)
    s10 = (x01 * p00 + x11 * p10 + x21 * p20) + (p01 * x00 + p11 * x10 + p21 * x20)
    s11 = (x01 * p01 + x11 * p11 + x21 * p21) + (p01 * x01 + p11 * x11 + p21 * x21)
    r0 = x00 * p02 + x10 * p12 + x20 * p22
    r1 = x01 * p02 + x11 * p12 + x21 * p22
    sb = math.sqrt(p02 * p02 + p12 * p12 + p22 * p22)
    y0 = r0 / s0 / sb
    y1 = r1 / s1 / sb
    cs = math.sqrt(0.0 + y0 * y0 + y1 * y1)
    bc = 0.0 + r0 * r0 + r1 * r1
    tol_c = _coupling_tolerance(s0 / s1, sb / sb, rtol)
    ok = ok and _decided(cs, tol_c) and cs > tol_c  # k = 1: the translation coupled
    # the translation Nt Db (v₀ = 1) into θ's columns 1 and 2
    u = 1.0 / sb
    th0, th1, th2, ok1 = _rate(v02 * u, v12 * u, v22 * u, e0, e1, e2)
    # the pencil on Z = Ds u⊥ (1 × 1)
    z0 = (-y1 / cs) / s0
    z1 = (y0 / cs) / s1
    l0 = s0 * s0
    l1 = s1 * s1
    sz0 = 0.0 + s00 * z0 + s01 * z1
    sz1 = 0.0 + s10 * z0 + s11 * z1
    m00 = 0.0 + z0 * sz0 + z1 * sz1
    g00 = 0.0 + z0 * (l0 * z0) + z1 * (l1 * z1)
    l00 = math.sqrt(g00)
    ok = ok and g00 > 0.0
    i00 = 1.0 / l00
    mu0 = (i00 * m00) * i00
    w00 = i00 * 1.0 + (-(((0.0 + z0 * (l0 * 0.0) + z1 * (l1 * 0.0)) / l00) * i00) / 1.0) * 0.0
    f0 = z0 * w00 + 0.0
    f1 = z1 * w00 + 0.0
    h = mu0 / 2
    q0 = 0.0 + v00 * f0 + v01 * f1
    q1 = 0.0 + v10 * f0 + v11 * f1
    q2 = 0.0 + v20 * f0 + v21 * f1
    ax0 = 0.0 + s00 * f0 + s01 * f1
    ax1 = 0.0 + s10 * f0 + s11 * f1
    x = 0.0 + r0 * ((2 * h) * ((s0 * s0) * f0) - ax0) + r1 * ((2 * h) * ((s1 * s1) * f1) - ax1)
    x = x / bc
    q0 += v02 * x
    q1 += v12 * x
    q2 += v22 * x
    c0, c1, c2, ok2 = _rate(q0, q1, q2, e0, e1, e2)
    ok3 = _column(buf, i, 0, a, b, c0, c1, c2, h, ee)
    ok4 = _column(buf, i, 1, a, b, th0, th1, th2, -math.inf, ee)  # (column 2: its copy, +∞)
    buf[_OK * BLOCK + i] = 1.0 if (ok and ok1 and ok2 and ok3 and ok4) else 0.0


@called
def _decide_lanes(buf, nb, rtol):
    """:func:`_decide` on every lane."""
    for i in range(nb):
        _decide(buf, i, rtol)


@called
def _screws_lanes(buf, nb, rtol):
    """:func:`_screws` on every lane, column 2 (the +∞ translation) column 1's copy."""
    for i in range(nb):
        _screws(buf, i, rtol)
    for f in (_THETA, _DIR, _POINT):
        for r in range(3):
            for i in range(nb):
                buf[(f + 3 * r + 2) * BLOCK + i] = buf[(f + 3 * r + 1) * BLOCK + i]
    for r in range(6):
        for i in range(nb):
            buf[(_TWIST + 3 * r + 2) * BLOCK + i] = buf[(_TWIST + 3 * r + 1) * BLOCK + i]
    for i in range(nb):
        buf[(_PITCH + 2) * BLOCK + i] = math.inf


@jit
def lanes(J, idx, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left):
    """Rows ``idx`` of the batch ``J`` (N, 6, 3, unscaled) in blocks of ``BLOCK`` lanes: the screws
    of those decided here written, ``left[m] =`` :data:`LEFT` for the others (to the scalar route)."""
    M = idx.shape[0]
    buf = np.empty(_NF * BLOCK)
    for m0 in range(0, M, BLOCK):
        nb = min(M, m0 + BLOCK) - m0
        _load(J, idx, m0, nb, ref, buf)
        _svd(buf, nb)  # Jω
        _decide_lanes(buf, nb, rtol)
        _svd(buf, nb)  # Jωt
        _screws_lanes(buf, nb, rtol)
        for i in range(nb):
            m = m0 + i
            if buf[_OK * BLOCK + i] == 0.0:
                left[m] = LEFT
                continue
            left[m] = 0
            k = idx[m]
            for c in range(3):
                h = buf[(_PITCH + c) * BLOCK + i]
                pitch[k, c] = h
                fin = math.isfinite(h)
                finite[k, c] = fin
                kinds[k, c] = KIND_SCREW if fin else KIND_TRANSLATION
                for r in range(3):
                    theta[k, r, c] = buf[(_THETA + 3 * r + c) * BLOCK + i]
                    direction[k, r, c] = buf[(_DIR + 3 * r + c) * BLOCK + i]
                    point[k, r, c] = buf[(_POINT + 3 * r + c) * BLOCK + i]
                for r in range(6):
                    twist[k, r, c] = buf[(_TWIST + 3 * r + c) * BLOCK + i]
