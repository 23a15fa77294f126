"""The ω-basis of 2- and 3-DOF dual Jacobians, compiled by numba: the closed forms of the NumPy
kernels ``screwsym_kernels.omega_basis`` (``derivations/metric.py``, ``symmetric_eigen.py``,
``one_two_dof.py``, ``three_dof.py``), as plain Python around the generated blocks
(``screwsym_kernels._blocks_omega``: the metric, the twists; the eigen-solvers of
:mod:`.eigen_numba`).

The 2-DOF kernel runs one configuration at a time (a large batch in chunks on several threads:
``compiled.run_rows``). The 3-DOF kernel works in blocks of ``BLOCK`` configurations in SIMD
lanes (:mod:`.lanes`, branch-free stages that LLVM vectorises): a copy of the block's rows into the lanes, the rows'
checks, power-of-two scaling and metric (:func:`_head_lanes`, the checks of :mod:`.rows_numba`
that the 2-DOF row uses too), the 3x3 eigen-solves (``eigh3_lanes_all``, bit-identical to
``eigh3`` on every lane), the signs, twists, values and the policy's verdict (:func:`_tail_lanes`), and a
scalar loop that stores the results. Rows the closed form cannot take get
:data:`ROW_DEGENERATE` and go through ``runtime.omega_rows``, as in the NumPy kernels: the
decisions are the policy's. The operations and their order are those of the NumPy kernels'
scalar form: the results agree to the last bit.

Every function is compiled once by numba (which inlines nothing): the drivers and the block
(``jit``, cached), the stages and helpers (``inlined``) for LLVM to inline into the block.
Called by ``omega_basis.py`` with ``backend="numba"`` (the default when numba is importable).
"""

import numpy as np
from screwsym_kernels import omega_basis as _numpy
from screwsym_kernels._blocks_omega import metric2, metric3, modes2, modes3

from .compiled import (
    ROW_DEGENERATE,
    ROW_OK,
    inlined,
    jit,
    pow2_normal,
    run_kernel,
    wide_vectors,
)
from .eigen_numba import eigh2, eigh3_lanes_all
from .lanes import BLOCK, fields, load9, scale9, store6, store9
from .policy import CLOSED_FORM_RATIO
from .rows_numba import extremes, row_scale, row_status, sign2, sign3, zero_column

__all__ = ["omega_basis_2dof", "omega_basis_3dof"]


def omega_basis_2dof(jacobian, *, rtol=None, reference=None, out=None):
    """The ω-basis of 2-DOF dual Jacobians ``(..., 6, 2)``, compiled: see ``omega_basis.omega_basis_2dof``.

    ``out``: an :class:`OmegaBasis` of C-contiguous arrays shaped for this batch (e.g. an
    earlier result) to write into and return, for repeated calls without allocation.
    """
    return run_kernel("omega", jacobian, rtol, reference, out, 2, _serial_2dof, BLOCK, _numpy.omega_basis_2dof)


def omega_basis_3dof(jacobian, *, rtol=None, reference=None, out=None):
    """The ω-basis of 3-DOF dual Jacobians ``(..., 6, 3)``, compiled: see ``omega_basis.omega_basis_3dof``.

    ``out``: as :func:`omega_basis_2dof`.
    """
    return run_kernel("omega", jacobian, rtol, reference, out, 3, _serial_3dof, BLOCK, _numpy.omega_basis_3dof)


@inlined
def _regular(smin, smax, rw, rtol):
    """The policy's closed-form gate on σ = |Jωθ| (smallest, largest) with the reference ``rw`` of
    Jω: full column rank (``σmin > rtol·max(σmax, rw)``, NaN propagating) and ``σmin/σmax`` above
    ``CLOSED_FORM_RATIO`` (the eigenvalue gaps are the caller's)."""
    return (smin > rtol * (smax if (smax >= rw or smax != smax) else rw)) & (smin > CLOSED_FORM_RATIO * smax)


# --------------------------------------------------------------------------- 2 joints: row by row


@jit
def _serial_2dof(J, rtol, ref, lam, lam0, pitch, theta, twist, kinds, repeated, status):
    """Every row of J, one after another; returns the largest status."""
    worst = 0
    for k in range(J.shape[0]):
        st = _row_2dof(J, k, rtol, ref, lam, lam0, pitch, theta, twist, kinds, repeated)
        status[k] = st
        worst = max(worst, st)
    return worst


@inlined
def _row_2dof(J, k, rtol, ref, lam, lam0, pitch, theta, twist, kinds, repeated):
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
    gr00, gr01, gr11, gd00, gd01, gd11 = metric2(v00, v01, v10, v11, v20, v21, w00, w01, w10, w11, w20, w21)
    l0, l1, q00, q10, q01, q11 = eigh2(gr00, gr01, gr11)
    # sign convention: the entry of largest magnitude of each θ is positive
    sg = sign2(q00, q10)
    t00, t10 = q00 * sg, q10 * sg
    sg = sign2(q01, q11)
    t01, t11 = q01 * sg, q11 * sg
    (dual0, om0_0, om1_0, om2_0, vel0_0, vel1_0, vel2_0, dual1, om0_1, om1_1, om2_1, vel0_1, vel1_1, vel2_1) = modes2(
        gd00, gd01, gd11, t00, t01, t10, t11, v00, v01, v10, v11, v20, v21, w00, w01, w10, w11, w20, w21
    )
    # every value from the twist Ĵθ: λ = |ω|², λ0 = 2 ω·v (= θᵀg0θ)
    ww0 = om0_0 * om0_0 + om1_0 * om1_0 + om2_0 * om2_0
    ww1 = om0_1 * om0_1 + om1_1 * om1_1 + om2_1 * om2_1
    # regular rows (the policy): Jω of full column rank (σ = |Jωθ|) and distinct eigenvalues
    if not (_regular(np.sqrt(ww1), np.sqrt(ww0), rw, rtol) & ((l0 - l1) > rtol * l0)):
        return ROW_DEGENERATE
    # undo the power-of-two scaling (exact; |e| <= 500 in the accepted range: normal powers)
    s1 = pow2_normal(e)
    s2 = pow2_normal(2 * e)
    lam[k, 0], lam[k, 1] = ww0 * s2, ww1 * s2
    lam0[k, 0], lam0[k, 1] = dual0 * s2, dual1 * s2
    pitch[k, 0], pitch[k, 1] = dual0 / (2.0 * ww0), dual1 / (2.0 * ww1)
    kinds[k, 0], kinds[k, 1] = 0, 0
    repeated[k, 0], repeated[k, 1] = False, False
    theta[k, 0, 0], theta[k, 1, 0], theta[k, 0, 1], theta[k, 1, 1] = t00, t10, t01, t11
    twist[k, 0, 0], twist[k, 1, 0], twist[k, 2, 0] = om0_0 * s1, om1_0 * s1, om2_0 * s1
    twist[k, 3, 0], twist[k, 4, 0], twist[k, 5, 0] = vel0_0 * s1, vel1_0 * s1, vel2_0 * s1
    twist[k, 0, 1], twist[k, 1, 1], twist[k, 2, 1] = om0_1 * s1, om1_1 * s1, om2_1 * s1
    twist[k, 3, 1], twist[k, 4, 1], twist[k, 5, 1] = vel0_1 * s1, vel1_1 * s1, vel2_1 * s1
    return ROW_OK


# --------------------------------------------------------------------------- 3 joints: lanes

#: The lane fields of a block (one table): g (6 upper entries) and g0 (6), the scale exponent, the
#: reference magnitude of Jω, eigh3's 12 results, the row (Jω, Jv: 9 each, row-major,
#: scaled in place), the policy's verdict (1.0: degenerate), then the results: λ (3), λ0 (3), the
#: pitches (3), θ (9, row-major), the twists (18, row-major); the row's status from the checks.
_GR, _GD, _E, _RW, _EIG, _W, _V, _DEG, _LAM, _LAM0, _PITCH, _THETA, _TWIST, _ST, _NF = fields(
    ("gr", 6),
    ("gd", 6),
    ("e", 1),
    ("rw", 1),
    ("eig", 12),
    ("w", 9),
    ("v", 9),
    ("deg", 1),
    ("lam", 3),
    ("lam0", 3),
    ("pitch", 3),
    ("theta", 9),
    ("twist", 18),
    ("st", 1),
)


@jit
def _serial_3dof(J, rtol, ref, lam, lam0, pitch, theta, twist, kinds, repeated, status):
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
        eigh3_lanes_all(buf, n, _GR, _EIG)
        _tail_lanes(buf, n, rtol)
        _store_3dof(buf, n, k0, lam, lam0, pitch, theta, twist, kinds, repeated, status)
    worst = 0
    for k in range(N):
        worst = max(worst, status[k])
    return worst


@inlined
def _store_3dof(buf, n, k0, lam, lam0, pitch, theta, twist, kinds, repeated, status):
    """The results of the lanes whose rows ``k0 + i`` passed the checks and the policy's verdict
    into the result arrays; the others that passed the checks get :data:`ROW_DEGENERATE`."""
    for i in range(n):
        k = k0 + i
        if status[k] == ROW_OK:
            if buf[_DEG * BLOCK + i] != 0.0:
                status[k] = ROW_DEGENERATE
            else:
                for c in range(3):
                    lam[k, c] = buf[(_LAM + c) * BLOCK + i]
                    lam0[k, c] = buf[(_LAM0 + c) * BLOCK + i]
                    pitch[k, c] = buf[(_PITCH + c) * BLOCK + i]
                    kinds[k, c] = 0
                    repeated[k, c] = False
                    for r in range(3):
                        theta[k, r, c] = buf[(_THETA + 3 * r + c) * BLOCK + i]
                for r in range(6):
                    for c in range(3):
                        twist[k, r, c] = buf[(_TWIST + 3 * r + c) * BLOCK + i]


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
def _head_lanes(buf, n):
    """Each lane's row (as :func:`_load_3dof` copied it) checked, the status code into field
    ``_ST`` (:func:`.rows_numba.row_status`, as the 2-DOF row), scaled by the power of two at its
    largest entry (in place) with its reference, and the metric; branch-free: vectorised."""
    for i in range(n):
        w00, w01, w02, w10, w11, w12, w20, w21, w22 = load9(buf, _W * BLOCK + i)
        v00, v01, v02, v10, v11, v12, v20, v21, v22 = load9(buf, _V * BLOCK + i)
        nf, wbig, vbig = extremes(0.0, 0.0, 0.0, w00, w10, w20, v00, v10, v20)
        nf, wbig, vbig = extremes(nf, wbig, vbig, w01, w11, w21, v01, v11, v21)
        nf, wbig, vbig = extremes(nf, wbig, vbig, w02, w12, w22, v02, v12, v22)
        big = max(wbig, vbig)
        e, s = row_scale(big)
        w00, w01, w02, w10, w11, w12, w20, w21, w22 = scale9(s, w00, w01, w02, w10, w11, w12, w20, w21, w22)
        v00, v01, v02, v10, v11, v12, v20, v21, v22 = scale9(s, v00, v01, v02, v10, v11, v12, v20, v21, v22)
        store9(buf, _W * BLOCK + i, w00, w01, w02, w10, w11, w12, w20, w21, w22)
        store9(buf, _V * BLOCK + i, v00, v01, v02, v10, v11, v12, v20, v21, v22)
        zero = (
            zero_column(w00, w10, w20, v00, v10, v20)
            | zero_column(w01, w11, w21, v01, v11, v21)
            | zero_column(w02, w12, w22, v02, v12, v22)
        )
        buf[_ST * BLOCK + i] = row_status(nf, big, wbig, zero)
        buf[_E * BLOCK + i] = e
        buf[_RW * BLOCK + i] = buf[_RW * BLOCK + i] * s
        gr00, gr01, gr02, gr11, gr12, gr22, gd00, gd01, gd02, gd11, gd12, gd22 = metric3(
            v00, v01, v02, v10, v11, v12, v20, v21, v22, w00, w01, w02, w10, w11, w12, w20, w21, w22
        )
        store6(buf, _GR * BLOCK + i, gr00, gr01, gr02, gr11, gr12, gr22)
        store6(buf, _GD * BLOCK + i, gd00, gd01, gd02, gd11, gd12, gd22)


@inlined
def _tail_lanes(buf, n, rtol):
    """Signs, twists, values and the policy's verdict on lanes ``i < n`` (branch-free:
    vectorised), from the scaled rows and their eigen-solves; the results into their fields."""
    for i in range(n):
        e = np.int64(buf[_E * BLOCK + i])
        rw = buf[_RW * BLOCK + i]
        w00, w01, w02, w10, w11, w12, w20, w21, w22 = load9(buf, _W * BLOCK + i)
        v00, v01, v02, v10, v11, v12, v20, v21, v22 = load9(buf, _V * BLOCK + i)
        gd00 = buf[_GD * BLOCK + i]
        gd01 = buf[(_GD + 1) * BLOCK + i]
        gd02 = buf[(_GD + 2) * BLOCK + i]
        gd11 = buf[(_GD + 3) * BLOCK + i]
        gd12 = buf[(_GD + 4) * BLOCK + i]
        gd22 = buf[(_GD + 5) * BLOCK + i]
        l0 = buf[_EIG * BLOCK + i]
        l1 = buf[(_EIG + 1) * BLOCK + i]
        l2 = buf[(_EIG + 2) * BLOCK + i]
        q00, q10, q20, q01, q11, q21, q02, q12, q22 = load9(buf, (_EIG + 3) * BLOCK + i)  # column-major
        # sign convention: the entry of largest magnitude of each θ is positive
        sg = sign3(q00, q10, q20)
        t00, t10, t20 = q00 * sg, q10 * sg, q20 * sg
        sg = sign3(q01, q11, q21)
        t01, t11, t21 = q01 * sg, q11 * sg, q21 * sg
        sg = sign3(q02, q12, q22)
        t02, t12, t22 = q02 * sg, q12 * sg, q22 * sg
        (
            dual0, om0_0, om1_0, om2_0, vel0_0, vel1_0, vel2_0,
            dual1, om0_1, om1_1, om2_1, vel0_1, vel1_1, vel2_1,
            dual2, om0_2, om1_2, om2_2, vel0_2, vel1_2, vel2_2,
        ) = modes3(
            gd00, gd01, gd02, gd11, gd12, gd22, t00, t01, t02, t10, t11, t12, t20, t21, t22,
            v00, v01, v02, v10, v11, v12, v20, v21, v22, w00, w01, w02, w10, w11, w12, w20, w21, w22,
        )  # fmt: skip
        # every value from the twist Ĵθ: λ = |ω|², λ0 = 2 ω·v (= θᵀg0θ)
        ww0 = om0_0 * om0_0 + om1_0 * om1_0 + om2_0 * om2_0
        ww1 = om0_1 * om0_1 + om1_1 * om1_1 + om2_1 * om2_1
        ww2 = om0_2 * om0_2 + om1_2 * om1_2 + om2_2 * om2_2
        # regular rows (the policy): Jω of full column rank (σ = |Jωθ|) and distinct eigenvalues
        ok = _regular(np.sqrt(ww2), np.sqrt(ww0), rw, rtol) & ((l0 - l1) > rtol * l0) & ((l1 - l2) > rtol * l0)
        buf[_DEG * BLOCK + i] = 0.0 if ok else 1.0
        # undo the power-of-two scaling (exact; |e| <= 500 in the accepted range: normal powers)
        s1 = pow2_normal(e)
        s2 = pow2_normal(2 * e)
        _set_values(buf, 0 * BLOCK + i, ww0 * s2, dual0 * s2, dual0 / (2.0 * ww0), t00, t10, t20)
        _set_values(buf, 1 * BLOCK + i, ww1 * s2, dual1 * s2, dual1 / (2.0 * ww1), t01, t11, t21)
        _set_values(buf, 2 * BLOCK + i, ww2 * s2, dual2 * s2, dual2 / (2.0 * ww2), t02, t12, t22)
        _set_twist(buf, 0 * BLOCK + i, om0_0 * s1, om1_0 * s1, om2_0 * s1, vel0_0 * s1, vel1_0 * s1, vel2_0 * s1)
        _set_twist(buf, 1 * BLOCK + i, om0_1 * s1, om1_1 * s1, om2_1 * s1, vel0_1 * s1, vel1_1 * s1, vel2_1 * s1)
        _set_twist(buf, 2 * BLOCK + i, om0_2 * s1, om1_2 * s1, om2_2 * s1, vel0_2 * s1, vel1_2 * s1, vel2_2 * s1)


@inlined
def _set_values(buf, at, lam_c, lam0_c, pitch_c, t0, t1, t2):
    """Column c of lane i's results, ``at = c * BLOCK + i``: λ, λ0, the pitch and θ."""
    buf[_LAM * BLOCK + at] = lam_c
    buf[_LAM0 * BLOCK + at] = lam0_c
    buf[_PITCH * BLOCK + at] = pitch_c
    buf[_THETA * BLOCK + at] = t0
    buf[(_THETA + 3) * BLOCK + at] = t1
    buf[(_THETA + 6) * BLOCK + at] = t2


@inlined
def _set_twist(buf, at, w0, w1, w2, v0, v1, v2):
    """Column c of lane i's twist ``(ω, v)``, ``at = c * BLOCK + i`` (rows of 3 fields)."""
    buf[_TWIST * BLOCK + at] = w0
    buf[(_TWIST + 3) * BLOCK + at] = w1
    buf[(_TWIST + 6) * BLOCK + at] = w2
    buf[(_TWIST + 9) * BLOCK + at] = v0
    buf[(_TWIST + 12) * BLOCK + at] = v1
    buf[(_TWIST + 15) * BLOCK + at] = v2
