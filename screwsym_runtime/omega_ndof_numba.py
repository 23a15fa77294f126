"""The ω-basis of n-DOF dual Jacobians, n = 4, 5, 6, compiled by numba: the route of
``screwsym_kernels.omega_ndof`` (``ndof._closed_form``) for a block of configurations in SIMD lanes.

Called by ``screwsym_kernels.omega_ndof`` with ``backend="numba"`` (the default when numba is
importable); imported on first use. In blocks of ``BLOCK`` configurations (a large batch in
chunks on several threads: ``compiled.run_rows``): the rows into the lanes (:mod:`.ndof_numba`'s
layout), each row checked and scaled by the power of two at its largest entry (:mod:`.rows_numba`: one check
for every compiled kernel), ``M = JωJωᵀ`` from the printed block of ``derivations/n_dof.py``
(``screwsym_kernels._blocks_ndof``), M's eigen-solve by the compiled closed form in lanes
(:func:`.eigen_numba.eigh3_lanes_all`), then :mod:`.ndof_numba`'s stages (θ, the null space, the
translations, the twists, with the gates of ``ndof``) and one store loop. Rows it flags
``ROW_DEGENERATE`` go through ``runtime.omega_rows``, as in the NumPy kernels.

The drivers take the joints ``(0, .., n - 1)`` first: one dispatcher for every n, compiled (and
cached) once per n, in which n is a constant (see :mod:`.ndof_numba`). Each stage is called
from the serial driver itself, not from a helper between them: numba optimises and emits every
compiled function's code again in each caller it is linked into, so each level costs a compile
of everything below it.
"""

import functools

import numpy as np
from screwsym_kernels import omega_ndof as _numpy
from screwsym_kernels._blocks_ndof import residual4, residual5, residual6

from .compiled import (
    ROW_DEGENERATE,
    ROW_OK,
    inlined,
    jit,
    run_kernel,
    wide_vectors,
)
from .eigen_numba import eigh2, eigh3_lanes_all
from .lanes import BLOCK, store6
from .ndof_numba import (
    BB,
    DEG,
    EIG,
    FLAGY,
    RV,
    RW,
    ST,
    E,
    M,
    S,
    Y,
    back,
    column,
    entries,
    householder,
    lane_offsets,
    theta3,
    translations,
)
from .rows_numba import extremes, row_scale, row_status, zero_column
from .runtime import KIND_SCREW, KIND_TRANSLATION

__all__ = ["omega_basis_4dof", "omega_basis_5dof", "omega_basis_6dof"]


def omega_basis_4dof(jacobian, *, rtol=None, reference=None, out=None):
    """The ω-basis of 4-DOF dual Jacobians ``(..., 6, 4)``, compiled: see ``omega_ndof.omega_basis_4dof``.

    ``out``: an :class:`OmegaBasis` of C-contiguous arrays shaped for this batch (e.g. an
    earlier result) to write into and return, for repeated calls without allocation.
    """
    return run_kernel("omega", jacobian, rtol, reference, out, 4, _DRIVERS[4], BLOCK, _numpy.omega_basis_4dof)


def omega_basis_5dof(jacobian, *, rtol=None, reference=None, out=None):
    """The ω-basis of 5-DOF dual Jacobians ``(..., 6, 5)``, compiled: see ``omega_ndof.omega_basis_5dof``.

    ``out``: as :func:`omega_basis_4dof`.
    """
    return run_kernel("omega", jacobian, rtol, reference, out, 5, _DRIVERS[5], BLOCK, _numpy.omega_basis_5dof)


def omega_basis_6dof(jacobian, *, rtol=None, reference=None, out=None):
    """The ω-basis of 6-DOF dual Jacobians ``(..., 6, 6)``, compiled: see ``omega_ndof.omega_basis_6dof``.

    ``out``: as :func:`omega_basis_4dof`.
    """
    return run_kernel("omega", jacobian, rtol, reference, out, 6, _DRIVERS[6], BLOCK, _numpy.omega_basis_6dof)


@jit
def _serial(joints, J, rtol, ref, lam, lam0, pitch, theta, twist, kinds, repeated, status):
    """Every row of J, in blocks of ``BLOCK`` through the lanes; returns the largest status."""
    n = len(joints)
    wide_vectors()  # the lanes' loops in vectors as wide as the CPU's
    N = J.shape[0]
    buf = np.empty(lane_offsets(n)[-1] * BLOCK)
    for k0 in range(0, N, BLOCK):
        nl = min(N, k0 + BLOCK) - k0
        _load(buf, nl, J, k0, ref, joints)
        _head(buf, nl, joints)
        for i in range(nl):
            status[k0 + i] = np.int64(buf[ST * BLOCK + i])
        # M's eigen-solve, then (n = 6) BᵀB's in the same fields (BB is M, Y is EIG): one call
        # site, so that the solver is compiled and optimised once
        for solve in range(2):
            if solve == 1:
                theta3(buf, nl, rtol, joints)  # gates 1-2, θ1..θ3, σ1 and σ3
                householder(buf, nl, joints)  # the null space N
                translations(buf, nl, joints)  # B = Jv N, BᵀB (its eigen-solve for n = 5)
                for i in range(nl):  # the rows gates 1-2 stopped: no fallback eigen-solve on their lanes
                    if status[k0 + i] == ROW_OK and buf[DEG * BLOCK + i] != 0.0:
                        status[k0 + i] = ROW_DEGENERATE
            if solve == 0 or n == 6:
                eigh3_lanes_all(buf, nl, M, EIG)
        if n == 5:  # the lanes the 2x2 solve in ``translations`` flagged
            for i in range(nl):
                if status[k0 + i] == ROW_OK and buf[FLAGY * BLOCK + i] != 0.0:
                    y = eigh2(buf[BB * BLOCK + i], buf[(BB + 1) * BLOCK + i], buf[(BB + 3) * BLOCK + i])
                    for q in range(6):
                        buf[(Y + q) * BLOCK + i] = y[q]
        back(buf, nl, rtol, joints)  # the translations θ = N y, gate 3
        for c in range(n):  # the screws, then the translations
            column(buf, nl, c, joints)
        _store(buf, nl, k0, status, lam, lam0, pitch, theta, twist, kinds, repeated, joints)
    worst = 0
    for k in range(N):
        worst = max(worst, status[k])
    return worst


#: The driver of each n: :func:`_serial` with the joints ``(0, .., n - 1)`` bound (distinct
#: objects per n, so that each n's first call takes the cache lock: ``compiled.first_call``).
_DRIVERS = {n: functools.partial(_serial, tuple(range(n))) for n in (4, 5, 6)}


@inlined
def _load(buf, nl, J, k0, ref, joints):
    """Rows ``k0 .. k0 + nl`` of J, as they are, into the lanes of the rows (``S + r·n + c``), and
    their references into fields ``RW``, ``RV``: a copy (the head scales them in place)."""
    n = len(joints)
    for i in range(nl):
        for r in range(6):
            for c in range(n):
                buf[(S + r * n + c) * BLOCK + i] = J[k0 + i, r, c]
    if ref.shape[0] > 1:
        for i in range(nl):
            buf[RW * BLOCK + i] = ref[k0 + i, 0]
            buf[RV * BLOCK + i] = ref[k0 + i, 1]
    else:
        for i in range(nl):
            buf[RW * BLOCK + i] = ref[0, 0]
            buf[RV * BLOCK + i] = ref[0, 1]


@inlined
def _head(buf, nl, joints):
    """Each lane's row checked (the status code into field ``ST``: :func:`.rows_numba.row_status`,
    as every compiled kernel), scaled by the power of two at its largest entry (in place) with its
    references, and ``M = JωJωᵀ``; branch-free: vectorised."""
    n = len(joints)
    for i in range(nl):
        nf, wbig, vbig = 0.0, 0.0, 0.0
        for c in range(n):
            at = (S + c) * BLOCK + i
            nf, wbig, vbig = extremes(nf, wbig, vbig, *entries(buf, at, n))
        big = max(wbig, vbig)
        e, s = row_scale(big)
        zero = False
        for c in range(n):
            at = (S + c) * BLOCK + i
            for r in range(6):
                buf[at + r * n * BLOCK] = buf[at + r * n * BLOCK] * s
            zero = zero | zero_column(*entries(buf, at, n))
        buf[ST * BLOCK + i] = row_status(nf, big, wbig, zero)
        buf[E * BLOCK + i] = e
        buf[RW * BLOCK + i] = buf[RW * BLOCK + i] * s
        buf[RV * BLOCK + i] = buf[RV * BLOCK + i] * s
        m00, m01, m02, m11, m12, m22 = _residual(buf, S * BLOCK + i, joints)
        store6(buf, M * BLOCK + i, m00, m01, m02, m11, m12, m22)


@inlined
def _residual(buf, at, joints):
    """``M = JωJωᵀ`` (its upper entries) by the printed block of n joints, from a lane's scaled Jω:
    the 3·n fields from index ``at = S * BLOCK + i``, row-major (the block's argument order)."""
    n = len(joints)
    b = BLOCK
    if n == 4:
        return residual4(
            buf[at], buf[at + b], buf[at + 2 * b], buf[at + 3 * b], buf[at + 4 * b], buf[at + 5 * b],
            buf[at + 6 * b], buf[at + 7 * b], buf[at + 8 * b], buf[at + 9 * b], buf[at + 10 * b], buf[at + 11 * b],
        )  # fmt: skip
    if n == 5:
        return residual5(
            buf[at], buf[at + b], buf[at + 2 * b], buf[at + 3 * b], buf[at + 4 * b], buf[at + 5 * b],
            buf[at + 6 * b], buf[at + 7 * b], buf[at + 8 * b], buf[at + 9 * b], buf[at + 10 * b], buf[at + 11 * b],
            buf[at + 12 * b], buf[at + 13 * b], buf[at + 14 * b],
        )  # fmt: skip
    return residual6(
        buf[at], buf[at + b], buf[at + 2 * b], buf[at + 3 * b], buf[at + 4 * b], buf[at + 5 * b],
        buf[at + 6 * b], buf[at + 7 * b], buf[at + 8 * b], buf[at + 9 * b], buf[at + 10 * b], buf[at + 11 * b],
        buf[at + 12 * b], buf[at + 13 * b], buf[at + 14 * b], buf[at + 15 * b], buf[at + 16 * b], buf[at + 17 * b],
    )  # fmt: skip


@inlined
def _store(buf, nl, k0, status, lam, lam0, pitch, theta, twist, kinds, repeated, joints):
    """The results of the lanes whose rows ``k0 + i`` passed the checks and the policy's verdict
    into the result arrays; the others that passed the checks get ``ROW_DEGENERATE``."""
    n = len(joints)
    T, _, _, _, TW, LAM, LAM0, PITCH, _ = lane_offsets(n)
    for i in range(nl):
        k = k0 + i
        if status[k] == ROW_OK:
            if buf[DEG * BLOCK + i] != 0.0:
                status[k] = ROW_DEGENERATE
            else:
                for c in range(n):
                    lam[k, c] = buf[(LAM + c) * BLOCK + i]
                    lam0[k, c] = buf[(LAM0 + c) * BLOCK + i]
                    pitch[k, c] = buf[(PITCH + c) * BLOCK + i]
                    kinds[k, c] = KIND_SCREW if c < 3 else KIND_TRANSLATION
                    repeated[k, c] = c >= 3 and n > 4
                    for r in range(n):
                        theta[k, r, c] = buf[(T + r * n + c) * BLOCK + i]
                for r in range(6):
                    for c in range(n):
                        twist[k, r, c] = buf[(TW + r * n + c) * BLOCK + i]
