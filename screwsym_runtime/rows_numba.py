"""What every compiled row shares, in one version for the scalar rows and the lanes: the row's
checks (finite, the scale range, no all-zero column) as a status code, the power-of-two scale,
the sign convention of a unit θ.

Each function is branch-free (choices are selects) and inlined by LLVM (``compiled.inlined``), so a
scalar row (branching on the code it returns) and a loop over lanes (storing it; vectorised)
run the same code: the same tests in the same order, the same verdicts. The tests are the
policy's (:func:`.policy.in_range`, :func:`.policy.rotation_in_range`, :data:`.policy.SIGN_TIE`).
"""

from .compiled import (
    ROW_NONFINITE,
    ROW_OK,
    ROW_RANGE,
    ROW_ZERO_COLUMN,
    exponent_normal,
    inlined,
    pow2_normal,
)
from .policy import SIGN_TIE, in_range, rotation_in_range

__all__ = ["extremes", "row_status", "row_scale", "zero_column", "sign2", "sign3"]

_in_range = inlined(in_range)
_rotation_in_range = inlined(rotation_in_range)


@inlined
def extremes(nf, wbig, vbig, w0, w1, w2, v0, v1, v2):
    """One column (``w``: its Jω entries, ``v``: its Jv entries) into the running ``(nf, wbig,
    vbig)``: the sum of ``x * 0`` (nonzero, NaN, for an inf or a NaN; ±0 otherwise) and the largest
    magnitudes of Jω and of Jv. Start from ``(0.0, 0.0, 0.0)``; the order of the columns changes
    none of the tests made of them."""
    nf = nf + ((w0 * 0.0 + w1 * 0.0) + (w2 * 0.0 + v0 * 0.0)) + (v1 * 0.0 + v2 * 0.0)
    wbig = max(wbig, max(max(abs(w0), abs(w1)), abs(w2)))
    vbig = max(vbig, max(max(abs(v0), abs(v1)), abs(v2)))
    return nf, wbig, vbig


@inlined
def row_scale(big):
    """``(e, 2**-e)``: the exponent of the row's largest magnitude ``big`` and the power of two that
    scales the row into [-1, 1) (exact; for the rows :func:`row_status` accepts, ``big`` is normal
    and ``|e| <= 500``: from the exponent bits, no branch)."""
    e = exponent_normal(big)
    return e, pow2_normal(-e)


@inlined
def zero_column(w0, w1, w2, v0, v1, v2):
    """Whether a (scaled) column of the dual Jacobian is all zero."""
    return (w0 == 0) & (w1 == 0) & (w2 == 0) & (v0 == 0) & (v1 == 0) & (v2 == 0)


@inlined
def row_status(nf, big, wbig, zero):
    """The row's status from :func:`extremes` (``nf``, ``big = max(wbig, vbig)``, ``wbig``) and
    whether a scaled column is all zero: :data:`ROW_NONFINITE`, else :data:`ROW_RANGE` (the
    largest entry outside the policy's range, or Jω below its share of it), else
    :data:`ROW_ZERO_COLUMN`, else :data:`ROW_OK`."""
    bad = ((big > 0) & (not _in_range(big))) | ((wbig > 0) & (not _rotation_in_range(wbig, big)))
    code = ROW_ZERO_COLUMN if zero else ROW_OK
    code = ROW_RANGE if bad else code
    return ROW_NONFINITE if nf != 0.0 else code


@inlined
def sign2(q0, q1):
    """``±1`` making the entry of largest magnitude of ``(q0, q1)`` positive (the first of those
    within ``SIGN_TIE`` of it: ``policy.sign_index``)."""
    a = abs(q0)
    a = abs(q1) if abs(q1) > a else a
    lim = a - a * SIGN_TIE
    p = q0 if abs(q0) >= lim else q1
    return -1.0 if p < 0 else 1.0


@inlined
def sign3(q0, q1, q2):
    """:func:`sign2` of ``(q0, q1, q2)``."""
    a = abs(q0)
    a = abs(q1) if abs(q1) > a else a
    a = abs(q2) if abs(q2) > a else a
    lim = a - a * SIGN_TIE
    p = q1 if abs(q1) >= lim else q2
    p = q0 if abs(q0) >= lim else p
    return -1.0 if p < 0 else 1.0
