"""The h-basis (Ball's principal screws) of 2- and 3-DOF dual Jacobians, compiled by numba: the
closed forms of the NumPy kernels ``screwsym_kernels.h_basis`` (``derivations/h_basis.py``: the
reduction ``T = T1 T2 T3``; the stable eigen-solver of ``derivations/symmetric_eigen.py``), as
plain Python around the generated blocks (``screwsym_kernels._blocks_omega``: the metric;
``screwsym_kernels._blocks_h``: the reduction, the joint rates, the axes; the eigen-solvers of
:mod:`.eigen_numba`).

A row is checked and scaled by the power of two at its largest entry (:mod:`.rows_numba`, as
the ω-basis), then its columns by powers of two (exact: the pencil of ``J·D`` has the same
screws, ``θ = D θ̃``), the metric, the first eigen-solve (g), the policy's gates on the singular
values ``σ = |Jω q|`` (full column rank, the closed-form ratio, the rank decision on J itself by
the margin), the reduction ``C``, the second eigen-solve (C), the pitches, unit joint rates with
the sign convention, twists, axes and points.

The 2-DOF kernel runs one configuration at a time (:func:`_row_2dof`). The 3-DOF kernel works in
blocks of ``BLOCK`` configurations in SIMD lanes (:mod:`.lanes`, branch-free stages that LLVM
vectorises): a copy of the rows into the lanes, the checks, scalings and metric
(:func:`_head_lanes`: every row, a column whose largest entry is subnormal too), the eigen-solve
of g (``eigh3_lanes_all``: bit-identical to ``eigh3`` on every lane), the policy's gates and the
reduction (:func:`_mid_lanes`), the eigen-solve of C (the same call site on the same fields: the
solver is compiled once and its loop vectorises), the screws one column at a time
(:func:`_screw_lanes`, :func:`_screw_column`), and a scalar loop that stores the results. Rows
where the closed form does not apply get :data:`ROW_DEGENERATE` and go through
``runtime.h_rows`` (``compiled.finish_h``), as in the NumPy kernels: the decisions are the
policy's. The operations and their order are those of the NumPy kernels' scalar form (and of
the templated kernels these replace): the results agree to the last bit.

Every function is compiled once by numba: the drivers (``jit``, cached), the stages and helpers
(``inlined``) for LLVM to inline into the drivers. Called by ``h_basis.py`` with
``backend="numba"`` (the default when numba is importable).
"""

import math

import numpy as np
from screwsym_kernels import h_basis as _numpy
from screwsym_kernels._blocks_h import axes2, axis3, back2, back3, reduction2, reduction3
from screwsym_kernels._blocks_omega import metric2, metric3

from .compiled import (
    ROW_DEGENERATE,
    ROW_OK,
    exponent_normal,
    frexp_exponent,
    inlined,
    jit,
    pow2,
    pow2_normal,
    pow2_wide,
    run_kernel,
    wide_vectors,
)
from .eigen_numba import eigh2, eigh3_lanes_all
from .lanes import BLOCK, fields, load9, store6, store9
from .policy import CLOSED_FORM_RATIO, MARGIN
from .rows_numba import extremes, row_scale, row_status, sign2, sign3, zero_column

__all__ = ["h_basis_2dof", "h_basis_3dof", "NORMAL_MIN"]

#: The smallest normal float64 (a column maximum below it is subnormal: no normal scale).
NORMAL_MIN = 2.2250738585072014e-308
#: 2**54: a subnormal times it is normal (exact).
TWO54 = 2.0**54


def h_basis_2dof(jacobian, *, rtol=None, reference=None, out=None):
    """Ball's principal screws of 2-DOF dual Jacobians ``(..., 6, 2)``, compiled: see
    ``h_basis.h_basis_2dof``.

    ``out``: an :class:`HBasis` of C-contiguous arrays shaped for this batch (e.g. an earlier
    result) to write into and return, for repeated calls without allocation.
    """
    return run_kernel("h", jacobian, rtol, reference, out, 2, _serial_2dof, BLOCK, _numpy.h_basis_2dof)


def h_basis_3dof(jacobian, *, rtol=None, reference=None, out=None):
    """Ball's principal screws of 3-DOF dual Jacobians ``(..., 6, 3)``, compiled: see
    ``h_basis.h_basis_3dof``.

    ``out``: as :func:`h_basis_2dof`.
    """
    return run_kernel("h", jacobian, rtol, reference, out, 3, _serial_3dof, BLOCK, _numpy.h_basis_3dof)


@inlined
def _gates(sv_min, sv_max, rw, ecmin, rtol):
    """The policy's closed-form gates on the singular values ``σ = |Jω q|`` of the column-scaled
    Jω (smallest, largest): full column rank (``σmin > rtol·σmax``, NaN propagating), ``σmin/σmax``
    above ``CLOSED_FORM_RATIO``, and the rank decision on J itself (with the reference ``rw`` of
    Jω) by the margin: ``Jω = W·diag(2**ec)`` has ``σ_min ≥ σ_min(W)·2**ecmin`` and ``σ_max ≤
    σ_max(W)`` (the largest column's exponent is 0)."""
    nan = sv_max != sv_max
    ok = (sv_min > rtol * (sv_max if (sv_max >= 0.0) | nan else 0.0)) & (sv_min > CLOSED_FORM_RATIO * sv_max)
    return ok & (sv_min * pow2_wide(ecmin) > MARGIN * (rtol * (sv_max if (sv_max >= rw) | nan else rw)))


@inlined
def _column_max(w0, w1, w2, v0, v1, v2):
    """The largest magnitude of a column of the dual Jacobian (its Jω entries ``w``, Jv ``v``)."""
    return max(max(abs(w0), abs(v0)), max(abs(w1), abs(v1)), max(abs(w2), abs(v2)))


@inlined
def _ldexp6(ec, w0, w1, w2, v0, v1, v2):
    """A column times ``2**-ec`` (exact: ``ldexp``, as ``2**-ec`` overflows for a column whose
    largest entry is subnormal)."""
    return (
        math.ldexp(w0, -ec),
        math.ldexp(w1, -ec),
        math.ldexp(w2, -ec),
        math.ldexp(v0, -ec),
        math.ldexp(v1, -ec),
        math.ldexp(v2, -ec),
    )


@inlined
def _sigma(w0, w1, w2, q0, q1, q2):
    """``|Jω q|`` of a column ``q`` of g's eigenvectors, from the rows ``w0, w1, w2`` of Jω (each a
    3-tuple): the root of the sum of the squared entries (``x * x``, as ``x ** 2`` computes it)."""
    x0 = w0[0] * q0 + w0[1] * q1 + w0[2] * q2
    x1 = w1[0] * q0 + w1[1] * q1 + w1[2] * q2
    x2 = w2[0] * q0 + w2[1] * q1 + w2[2] * q2
    return np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)


# --------------------------------------------------------------------------- 2 joints: row by row


@jit
def _serial_2dof(J, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, status):
    """Every row of J, one after another; returns the largest status."""
    worst = 0
    for k in range(J.shape[0]):
        st = _row_2dof(J, k, rtol, ref, pitch, theta, twist, direction, point, finite, kinds)
        status[k] = st
        worst = max(worst, st)
    return worst


@inlined
def _row_2dof(J, k, rtol, ref, pitch, theta, twist, direction, point, finite, kinds):
    """Row ``k``: checked, scaled, solved and stored; returns its status."""
    nf, wbig, vbig = extremes(0.0, 0.0, 0.0, J[k, 0, 0], J[k, 1, 0], J[k, 2, 0], J[k, 3, 0], J[k, 4, 0], J[k, 5, 0])
    nf, wbig, vbig = extremes(nf, wbig, vbig, J[k, 0, 1], J[k, 1, 1], J[k, 2, 1], J[k, 3, 1], J[k, 4, 1], J[k, 5, 1])
    big = max(wbig, vbig)
    e, s = row_scale(big)
    w00, w10, w20 = J[k, 0, 0] * s, J[k, 1, 0] * s, J[k, 2, 0] * s
    w01, w11, w21 = J[k, 0, 1] * s, J[k, 1, 1] * s, J[k, 2, 1] * s
    v00, v10, v20 = J[k, 3, 0] * s, J[k, 4, 0] * s, J[k, 5, 0] * s
    v01, v11, v21 = J[k, 3, 1] * s, J[k, 4, 1] * s, J[k, 5, 1] * s
    zero = zero_column(w00, w10, w20, v00, v10, v20) | zero_column(w01, w11, w21, v01, v11, v21)
    code = row_status(nf, big, wbig, zero)
    if code != ROW_OK:
        return code
    rw = (ref[k, 0] if ref.shape[0] > 1 else ref[0, 0]) * s
    # the columns scaled by powers of two (exact); dc = D / max D (at most 1, finite)
    ec0 = frexp_exponent(_column_max(w00, w10, w20, v00, v10, v20))
    ec1 = frexp_exponent(_column_max(w01, w11, w21, v01, v11, v21))
    ecmin = min(ec0, ec1)
    dc0, dc1 = pow2(ecmin - ec0), pow2(ecmin - ec1)
    w00, w10, w20, v00, v10, v20 = _ldexp6(ec0, w00, w10, w20, v00, v10, v20)
    w01, w11, w21, v01, v11, v21 = _ldexp6(ec1, w01, w11, w21, v01, v11, v21)
    gr00, gr01, gr11, gd00, gd01, gd11 = metric2(v00, v01, v10, v11, v20, v21, w00, w01, w10, w11, w20, w21)
    _, _, q00, q10, q01, q11 = eigh2(gr00, gr01, gr11)
    x0, x1, x2 = w00 * q00 + w01 * q10, w10 * q00 + w11 * q10, w20 * q00 + w21 * q10
    sv0 = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)  # (x * x, as x ** 2 computes it)
    x0, x1, x2 = w00 * q01 + w01 * q11, w10 * q01 + w11 * q11, w20 * q01 + w21 * q11
    sv1 = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
    if not _gates(sv1, sv0, rw, ecmin, rtol):
        return ROW_DEGENERATE
    rs0, rs1 = 1.0 / sv0, 1.0 / sv1  # 1/√λ with λ = |Jωq|² (accurate when small)
    cc00, cc01, cc11 = reduction2(gd00, gd01, gd11, q00, q01, q10, q11, rs0, rs1)
    e0, e1, y00, y10, y01, y11 = eigh2(cc00, cc01, cc11)
    th00, th10, th01, th11 = back2(q00, q01, q10, q11, rs0, rs1, y00, y01, y10, y11)
    pitch[k, 0], pitch[k, 1] = 0.5 * e0, 0.5 * e1
    finite[k, 0], finite[k, 1] = np.isfinite(0.5 * e0), np.isfinite(0.5 * e1)
    kinds[k, 0], kinds[k, 1] = 0, 0
    # back to the joint rates of J (θ = D θ̃), unit, with the sign convention; the axes from JD a,
    # a = θ̃ sm with sg = sm 2**se (as in h_basis.py: Jθ = p (JD a), p = 2**(ecmin + se), normal
    # where Jθ is subnormal)
    u00, u01, u10, u11 = th00 * dc0, th01 * dc0, th10 * dc1, th11 * dc1
    sg = sign2(u00, u10) * (1.0 / np.sqrt(u00 * u00 + u10 * u10))
    theta[k, 0, 0], theta[k, 1, 0] = u00 * sg, u10 * sg
    se = frexp_exponent(sg)
    sm = sg * pow2(-se)
    p0 = pow2(ecmin + se)
    a00, a10 = th00 * sm, th10 * sm
    sg = sign2(u01, u11) * (1.0 / np.sqrt(u01 * u01 + u11 * u11))
    theta[k, 0, 1], theta[k, 1, 1] = u01 * sg, u11 * sg
    se = frexp_exponent(sg)
    sm = sg * pow2(-se)
    p1 = pow2(ecmin + se)
    a01, a11 = th01 * sm, th11 * sm
    (
        om0_0, om1_0, om2_0, vel0_0, vel1_0, vel2_0, om0_1, om1_1, om2_1, vel0_1, vel1_1, vel2_1,
        dir0_0, dir1_0, dir2_0, pt0_0, pt1_0, pt2_0, dir0_1, dir1_1, dir2_1, pt0_1, pt1_1, pt2_1,
    ) = axes2(a00, a01, a10, a11, p0, p1, v00, v01, v10, v11, v20, v21, w00, w01, w10, w11, w20, w21)  # fmt: skip
    s1 = pow2(e)
    twist[k, 0, 0], twist[k, 1, 0], twist[k, 2, 0] = om0_0 * s1, om1_0 * s1, om2_0 * s1
    twist[k, 3, 0], twist[k, 4, 0], twist[k, 5, 0] = vel0_0 * s1, vel1_0 * s1, vel2_0 * s1
    twist[k, 0, 1], twist[k, 1, 1], twist[k, 2, 1] = om0_1 * s1, om1_1 * s1, om2_1 * s1
    twist[k, 3, 1], twist[k, 4, 1], twist[k, 5, 1] = vel0_1 * s1, vel1_1 * s1, vel2_1 * s1
    direction[k, 0, 0], direction[k, 1, 0], direction[k, 2, 0] = dir0_0, dir1_0, dir2_0
    direction[k, 0, 1], direction[k, 1, 1], direction[k, 2, 1] = dir0_1, dir1_1, dir2_1
    point[k, 0, 0], point[k, 1, 0], point[k, 2, 0] = pt0_0, pt1_0, pt2_0
    point[k, 0, 1], point[k, 1, 1], point[k, 2, 1] = pt0_1, pt1_1, pt2_1
    return ROW_OK


# --------------------------------------------------------------------------- 3 joints: lanes

#: The lane fields of a block (one table): the matrix an eigen-solve takes (6 upper entries: g,
#: then C) and its results (12), g's eigenvectors (9, column-major, kept for the screws), g0 (6),
#: the row's scale exponent, rs = 1/σ (3), the policy's verdict (1.0: degenerate), the row (Jω,
#: Jv: 9 each, row-major; as loaded, then scaled by the head), the column scales D / max D (3),
#: the results: pitches (3), θ (9), twists (18), directions (9), points (9), all row-major; the
#: row's status from the checks, the smallest column exponent ecmin, the reference magnitude of Jω
#: (row-scaled by the head). (Both eigen-solves in the same fields: one call site, constant
#: offsets, so that the solver is compiled once and its lanes' loop vectorises.)
_LANE_FIELDS = (
    ("a", 6),
    ("eig", 12),
    ("q", 9),
    ("gd", 6),
    ("e", 1),
    ("rs", 3),
    ("deg", 1),
    ("w", 9),
    ("v", 9),
    ("dc", 3),
    ("pitch", 3),
    ("theta", 9),
    ("twist", 18),
    ("dir", 9),
    ("point", 9),
    ("st", 1),
    ("ec", 1),
    ("rw", 1),
)
(_A, _EIG, _Q, _GD, _E, _RS, _DEG, _W, _V, _DC, _PITCH, _THETA, _TWIST, _DIR, _POINT, _ST, _EC,
 _RW, _NF) = fields(*_LANE_FIELDS)  # fmt: skip


@jit
def _serial_3dof(J, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, status):
    """Every row of J, in blocks of ``BLOCK`` through the lanes; returns the largest status."""
    wide_vectors()  # the lanes' loops in vectors as wide as the CPU's
    N = J.shape[0]
    buf = np.empty(_NF * BLOCK)
    for k0 in range(0, N, BLOCK):
        n = min(N, k0 + BLOCK) - k0
        _load_3dof(J, k0, n, ref, buf)
        _head_lanes(buf, n)
        for i in range(n):
            status[k0 + i] = np.int64(buf[_ST * BLOCK + i])
        # the eigen-solves of g, then (after the policy's gates and the reduction) of C: one call
        # site, so that the solver is compiled and optimised once
        for solve in range(2):
            if solve == 1:
                _mid_lanes(buf, n, rtol)
                for i in range(n):
                    if status[k0 + i] == ROW_OK and buf[_DEG * BLOCK + i] != 0.0:
                        status[k0 + i] = ROW_DEGENERATE
            eigh3_lanes_all(buf, n, _A, _EIG)
        _screw_lanes(buf, n)
        _store_3dof(buf, n, k0, pitch, theta, twist, direction, point, finite, kinds, status)
    worst = 0
    for k in range(N):
        worst = max(worst, status[k])
    return worst


@inlined
def _load_3dof(J, k0, n, ref, buf):
    """Rows ``k0 .. k0 + n`` of J, as they are, into the lanes of the row (Jω, Jv), and their
    reference magnitude of Jω into field ``_RW``: a copy (the lanes head scales them in place)."""
    for i in range(n):
        k = k0 + i
        for r in range(3):
            for c in range(3):
                buf[(_W + 3 * r + c) * BLOCK + i] = J[k, r, c]
                buf[(_V + 3 * r + c) * BLOCK + i] = J[k, r + 3, c]
    if ref.shape[0] > 1:
        for i in range(n):
            buf[_RW * BLOCK + i] = ref[k0 + i, 0]
    else:
        r0 = ref[0, 0]
        for i in range(n):
            buf[_RW * BLOCK + i] = r0


@inlined
def _column_3dof(s, w0, w1, w2, v0, v1, v2):
    """A column of the dual Jacobian (its Jω entries ``w``, Jv ``v``) times the row's scale ``s``:
    whether it is all zero, the exponent ``ec`` of its largest magnitude (``math.frexp``'s, a
    subnormal one too: scaled by ``2**54`` first) and the column times ``s`` and ``2**-ec``, as two
    normal powers (exact: the scaled entries are at most 1), with no branch."""
    w0, w1, w2, v0, v1, v2 = w0 * s, w1 * s, w2 * s, v0 * s, v1 * s, v2 * s
    cm = _column_max(w0, w1, w2, v0, v1, v2)
    sub = cm < NORMAL_MIN
    ec = exponent_normal(cm * (TWO54 if sub else 1.0)) - (54 if sub else 0)
    e1 = min(-ec, 1023)
    a = pow2_normal(e1)
    b = pow2_normal(-ec - e1)
    return (
        zero_column(w0, w1, w2, v0, v1, v2),
        ec,
        w0 * a * b,
        w1 * a * b,
        w2 * a * b,
        v0 * a * b,
        v1 * a * b,
        v2 * a * b,
    )


@inlined
def _head_lanes(buf, n):
    """Each lane's row (as :func:`_load_3dof` copied it) checked, its status code into field
    ``_ST`` (:func:`.rows_numba.row_status`, as the 2-DOF row), scaled by the power of two at its
    largest entry, its columns by the powers of two at theirs (:func:`_column_3dof`, exact, as the
    2-DOF row's ``ldexp``: subnormal columns too); the scaled row, the column scales, exponents,
    reference and metric into their fields; branch-free: vectorised."""
    for i in range(n):
        w00, w01, w02, w10, w11, w12, w20, w21, w22 = load9(buf, _W * BLOCK + i)
        v00, v01, v02, v10, v11, v12, v20, v21, v22 = load9(buf, _V * BLOCK + i)
        nf, wbig, vbig = extremes(0.0, 0.0, 0.0, w00, w10, w20, v00, v10, v20)
        nf, wbig, vbig = extremes(nf, wbig, vbig, w01, w11, w21, v01, v11, v21)
        nf, wbig, vbig = extremes(nf, wbig, vbig, w02, w12, w22, v02, v12, v22)
        big = max(wbig, vbig)
        e, s = row_scale(big)
        z0, ec0, w00, w10, w20, v00, v10, v20 = _column_3dof(s, w00, w10, w20, v00, v10, v20)
        z1, ec1, w01, w11, w21, v01, v11, v21 = _column_3dof(s, w01, w11, w21, v01, v11, v21)
        z2, ec2, w02, w12, w22, v02, v12, v22 = _column_3dof(s, w02, w12, w22, v02, v12, v22)
        buf[_ST * BLOCK + i] = row_status(nf, big, wbig, z0 | z1 | z2)
        buf[_RW * BLOCK + i] = buf[_RW * BLOCK + i] * s
        buf[_E * BLOCK + i] = e
        ecmin = min(min(ec0, ec1), ec2)
        # D / max D (at most 1, finite: pow2_wide is ldexp's 2**e, subnormal too)
        buf[_EC * BLOCK + i] = ecmin
        buf[_DC * BLOCK + i] = pow2_wide(ecmin - ec0)
        buf[(_DC + 1) * BLOCK + i] = pow2_wide(ecmin - ec1)
        buf[(_DC + 2) * BLOCK + i] = pow2_wide(ecmin - ec2)
        store9(buf, _W * BLOCK + i, w00, w01, w02, w10, w11, w12, w20, w21, w22)
        store9(buf, _V * BLOCK + i, v00, v01, v02, v10, v11, v12, v20, v21, v22)
        gr00, gr01, gr02, gr11, gr12, gr22, gd00, gd01, gd02, gd11, gd12, gd22 = metric3(
            v00, v01, v02, v10, v11, v12, v20, v21, v22, w00, w01, w02, w10, w11, w12, w20, w21, w22
        )
        store6(buf, _A * BLOCK + i, gr00, gr01, gr02, gr11, gr12, gr22)
        store6(buf, _GD * BLOCK + i, gd00, gd01, gd02, gd11, gd12, gd22)


@inlined
def _mid_lanes(buf, n, rtol):
    """The policy's gates and the reduction on lanes ``i < n`` (branch-free: vectorised): the
    verdict into field ``_DEG`` (the rows it flags are degenerate), rs and C into their fields."""
    for i in range(n):
        w00, w01, w02, w10, w11, w12, w20, w21, w22 = load9(buf, _W * BLOCK + i)
        q00, q10, q20, q01, q11, q21, q02, q12, q22 = load9(buf, (_EIG + 3) * BLOCK + i)  # column-major
        store9(buf, _Q * BLOCK + i, q00, q10, q20, q01, q11, q21, q02, q12, q22)
        gd00 = buf[_GD * BLOCK + i]
        gd01 = buf[(_GD + 1) * BLOCK + i]
        gd02 = buf[(_GD + 2) * BLOCK + i]
        gd11 = buf[(_GD + 3) * BLOCK + i]
        gd12 = buf[(_GD + 4) * BLOCK + i]
        gd22 = buf[(_GD + 5) * BLOCK + i]
        r0, r1, r2 = (w00, w01, w02), (w10, w11, w12), (w20, w21, w22)
        sv0 = _sigma(r0, r1, r2, q00, q10, q20)
        sv1 = _sigma(r0, r1, r2, q01, q11, q21)
        sv2 = _sigma(r0, r1, r2, q02, q12, q22)
        ok = _gates(sv2, sv0, buf[_RW * BLOCK + i], np.int64(buf[_EC * BLOCK + i]), rtol)
        buf[_DEG * BLOCK + i] = 0.0 if ok else 1.0
        rs0, rs1, rs2 = 1.0 / sv0, 1.0 / sv1, 1.0 / sv2  # 1/√λ with λ = |Jωq|² (accurate when small)
        cc00, cc01, cc02, cc11, cc12, cc22 = reduction3(
            gd00, gd01, gd02, gd11, gd12, gd22, q00, q01, q02, q10, q11, q12, q20, q21, q22, rs0, rs1, rs2
        )
        buf[_RS * BLOCK + i] = rs0
        buf[(_RS + 1) * BLOCK + i] = rs1
        buf[(_RS + 2) * BLOCK + i] = rs2
        store6(buf, _A * BLOCK + i, cc00, cc01, cc02, cc11, cc12, cc22)


@inlined
def _store3(buf, at, x0, x1, x2):
    """Three values into the fields ``at``, ``at + 3`` and ``at + 6`` of a lane (a column of a 3x3
    field block, row-major) from index ``at``."""
    buf[at] = x0
    buf[at + 3 * BLOCK] = x1
    buf[at + 6 * BLOCK] = x2


@inlined
def _screw_column(buf, at, th0, th1, th2, dc0, dc1, dc2, ecmin, s1, w, v):
    """Principal screw c of lane i (``at = c * BLOCK + i``) from its joint rates ``θ̃`` (``th``) of
    the column-scaled J (``w``, ``v``: Jω and Jv, row-major 9-tuples): the unit θ = D θ̃ with the
    sign convention, its twist (times ``s1``, undoing the row's scale), axis direction and point,
    into their fields. The axis is that of ``JD a`` with ``a = θ̃ sm``, ``sg = sm 2**se`` (as in
    ``h_basis.py``: ``Jθ = p (JD a)``, ``p = 2**(ecmin + se)``, normal where Jθ is subnormal)."""
    u0, u1, u2 = th0 * dc0, th1 * dc1, th2 * dc2
    sg = sign3(u0, u1, u2) * (1.0 / np.sqrt(u0 * u0 + u1 * u1 + u2 * u2))
    se = exponent_normal(sg)
    sm = sg * pow2_normal(-se)
    _store3(buf, _THETA * BLOCK + at, u0 * sg, u1 * sg, u2 * sg)
    w00, w01, w02, w10, w11, w12, w20, w21, w22 = w
    v00, v01, v02, v10, v11, v12, v20, v21, v22 = v
    om0, om1, om2, vel0, vel1, vel2, dir0, dir1, dir2, pt0, pt1, pt2 = axis3(
        th0 * sm, th1 * sm, th2 * sm, pow2_wide(ecmin + se),
        v00, v01, v02, v10, v11, v12, v20, v21, v22, w00, w01, w02, w10, w11, w12, w20, w21, w22,
    )  # fmt: skip
    _store3(buf, _TWIST * BLOCK + at, om0 * s1, om1 * s1, om2 * s1)
    _store3(buf, (_TWIST + 9) * BLOCK + at, vel0 * s1, vel1 * s1, vel2 * s1)
    _store3(buf, _DIR * BLOCK + at, dir0, dir1, dir2)
    _store3(buf, _POINT * BLOCK + at, pt0, pt1, pt2)


@inlined
def _screw_lanes(buf, n):
    """The screws on lanes ``i < n`` (branch-free: vectorised): the pitches and joint rates back
    from the two eigen-solves, then each screw (:func:`_screw_column`) into their fields."""
    for i in range(n):
        w = load9(buf, _W * BLOCK + i)
        v = load9(buf, _V * BLOCK + i)
        q00, q10, q20, q01, q11, q21, q02, q12, q22 = load9(buf, _Q * BLOCK + i)  # column-major
        y00, y10, y20, y01, y11, y21, y02, y12, y22 = load9(buf, (_EIG + 3) * BLOCK + i)
        th00, th10, th20, th01, th11, th21, th02, th12, th22 = back3(
            q00, q01, q02, q10, q11, q12, q20, q21, q22,
            buf[_RS * BLOCK + i], buf[(_RS + 1) * BLOCK + i], buf[(_RS + 2) * BLOCK + i],
            y00, y01, y02, y10, y11, y12, y20, y21, y22,
        )  # fmt: skip
        # (written out: a `for c in range(3)` loop here keeps LLVM from vectorising the lanes' loop)
        buf[_PITCH * BLOCK + i] = 0.5 * buf[_EIG * BLOCK + i]
        buf[(_PITCH + 1) * BLOCK + i] = 0.5 * buf[(_EIG + 1) * BLOCK + i]
        buf[(_PITCH + 2) * BLOCK + i] = 0.5 * buf[(_EIG + 2) * BLOCK + i]
        dc0 = buf[_DC * BLOCK + i]
        dc1 = buf[(_DC + 1) * BLOCK + i]
        dc2 = buf[(_DC + 2) * BLOCK + i]
        ecmin = np.int64(buf[_EC * BLOCK + i])
        s1 = pow2_normal(np.int64(buf[_E * BLOCK + i]))  # 2**e (|e| <= 500 in the accepted range)
        _screw_column(buf, i, th00, th10, th20, dc0, dc1, dc2, ecmin, s1, w, v)
        _screw_column(buf, BLOCK + i, th01, th11, th21, dc0, dc1, dc2, ecmin, s1, w, v)
        _screw_column(buf, 2 * BLOCK + i, th02, th12, th22, dc0, dc1, dc2, ecmin, s1, w, v)


@inlined
def _store_3dof(buf, n, k0, pitch, theta, twist, direction, point, finite, kinds, status):
    """The results of the lanes whose rows ``k0 + i`` have status :data:`ROW_OK` into the result
    arrays."""
    for i in range(n):
        k = k0 + i
        if status[k] == ROW_OK:
            for c in range(3):
                h = buf[(_PITCH + c) * BLOCK + i]
                pitch[k, c] = h
                finite[k, c] = np.isfinite(h)
                kinds[k, c] = 0
                for r in range(3):
                    theta[k, r, c] = buf[(_THETA + 3 * r + c) * BLOCK + i]
                    direction[k, r, c] = buf[(_DIR + 3 * r + c) * BLOCK + i]
                    point[k, r, c] = buf[(_POINT + 3 * r + c) * BLOCK + i]
            for r in range(6):
                for c in range(3):
                    twist[k, r, c] = buf[(_TWIST + 3 * r + c) * BLOCK + i]
