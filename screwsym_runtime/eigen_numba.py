"""Closed-form symmetric eigen-solvers on scalars, compiled by numba: the algorithm around the
printed steps of ``derivations/symmetric_eigen.py`` (generated as the functions of
``screwsym_kernels._blocks_eigen``).

The same steps as the NumPy solver ``_eigen.py`` (one CSE per step, shared), in scalar form: the
same operations in the same order, so a compiled kernel and its NumPy twin agree to the last bit
(no libm call: the root of step 2 is a polynomial and Newton steps). The division by the power
of two ``k`` is a multiplication by ``1/k`` where both are normal: the same exact result.
Choices are selects, not branches.

:func:`eigh3_lanes_all` runs the same steps over a block of configurations laid out in lanes
(``buf[field * BLOCK + i]``, :mod:`.lanes`): branch-free, so LLVM vectorises the loop and the
block's eigen-solves overlap instead of waiting on each other's divisions and square roots. Its
results are bit-identical to :func:`eigh3`'s on every lane, whatever the scale of the matrix (zero,
subnormal or huge entries too: :func:`_scale_any`).

Every function is compiled once: :func:`eigh2` and :func:`eigh3` as callable kernels (``jit``,
cached), the others (``inlined``) for LLVM to inline into their compiled callers (numba inlines
nothing). Imported only by the compiled kernels.
"""

import numpy as np
from screwsym_kernels._blocks_eigen import (
    NEWTON_STEPS,
    adjugate,
    completion,
    cubic,
    diagonal,
    jacobi2,
    newton,
    projection,
    root,
    rotation2,
    shift,
)

from .compiled import exponent_normal, frexp_exponent, inlined, jit, pow2, pow2_normal, pow2_wide
from .lanes import BLOCK, store6

__all__ = ["BLOCK", "eigh2", "eigh3", "eigh3_lanes_all", "eigh2_scaled", "eigh3_scaled"]

#: The smallest normal float64, and 2**54 (a subnormal times it is normal: exact).
_NORMAL_MIN, _TWO54 = 2.2250738585072014e-308, 2.0**54


@inlined
def _power_of_two_scale(k):
    """``(ek, 2**ek, 2**-ek, exact)`` for the largest magnitude ``k`` of a matrix: its exponent,
    the power of two, its inverse and whether the inverse is a normal power (then multiplying by
    it is the same as dividing by ``2**ek``)."""
    ek = frexp_exponent(k)
    exact = -1021 <= ek <= 1021
    return ek, pow2(ek), pow2(-ek if exact else 0), exact


@jit
def eigh2(a, b, d):
    """Eigen-decomposition of ``[[a, b], [b, d]]``: ``(l0, l1, q00, q10, q01, q11)``, ``l0 ≥ l1``."""
    k = max(max(abs(a), abs(b)), abs(d))
    _, k, ki, exact = _power_of_two_scale(k)
    if exact:
        a, b, d = a * ki, b * ki, d * ki
    else:
        a, b, d = a / k, b / k, d / k
    return eigh2_scaled(a, b, d, k)


@inlined
def eigh2_scaled(a, b, d, k):
    """Step 5 (a Jacobi rotation) for the entries already divided by the power of two ``k``:
    :func:`eigh2`'s results (eigenvalues times k)."""
    t = jacobi2(a, b, d)
    cs, sn, e1, e2 = rotation2(a, b, d, t)
    e1 = e1 * k
    e2 = e2 * k
    up = d >= a  # then e2 = d + t b is the larger eigenvalue
    nsn = -sn
    return (
        (e2 if up else e1),
        (e1 if up else e2),
        (sn if up else cs),
        (cs if up else nsn),
        (cs if up else sn),
        (nsn if up else cs),
    )


@jit
def eigh3(a00, a01, a02, a11, a12, a22):
    """Eigen-decomposition of a symmetric 3x3 matrix (steps 1-5 of the derivation).

    Returns:
        ``(l0, l1, l2, q00, q10, q20, q01, q11, q21, q02, q12, q22)`` with ``l0 ≥ l1 ≥ l2``.
    """
    k = max(max(max(abs(a00), abs(a11)), max(abs(a22), abs(a01))), max(abs(a02), abs(a12)))
    _, k, ki, exact = _power_of_two_scale(k)
    if exact:
        a00, a01, a02, a11, a12, a22 = a00 * ki, a01 * ki, a02 * ki, a11 * ki, a12 * ki, a22 * ki
    else:
        a00, a01, a02, a11, a12, a22 = a00 / k, a01 / k, a02 / k, a11 / k, a12 / k, a22 / k
    return eigh3_scaled(a00, a01, a02, a11, a12, a22, k)


@inlined
def _scale_any(k):
    """:func:`eigh3`'s scaling for the largest magnitude ``k`` of a matrix, any ``k >= 0`` (subnormal,
    inf, NaN too), with no branch: ``(m1, m2, kk)``, the entries to be scaled as ``a * m1 * m2``
    and ``kk`` eigh3's power ``2**ek``. Exact where eigh3 is: its ``a * 2**-ek`` is ``a * m1 * 1``,
    its ``a / 2**ek`` the same correctly rounded value as ``a * 2**-ek`` (one multiplication by a
    representable power, or two scaling up exactly, below 2**-1021; ``a * 0`` where ``2**ek`` is
    inf)."""
    sub = k < _NORMAL_MIN
    ek = exponent_normal(k * (_TWO54 if sub else 1.0)) - (54 if sub else 0)  # math.frexp's exponent
    ek = 0 if k == 0 else ek
    e1 = min(-ek, 1023)
    m1 = pow2_wide(e1) if ek < 1024 else 0.0
    e2 = min(max(ek, -1022), 1023)
    return m1, pow2_normal(-ek - e1), pow2_normal(e2) * pow2_normal(min(max(ek - e2, -1022), 1023))


@inlined
def eigh3_lanes_all(buf, n, src, dst):
    """:func:`eigh3` on every lane ``i < n`` of ``buf`` (its matrix's upper entries in fields
    ``src .. src+5``, the 12 results into fields ``dst .. dst+11``), bit-identical to it whatever
    the scale of the matrix (:func:`_scale_any`)."""
    for i in range(n):
        a00 = buf[src * BLOCK + i]
        a01 = buf[(src + 1) * BLOCK + i]
        a02 = buf[(src + 2) * BLOCK + i]
        a11 = buf[(src + 3) * BLOCK + i]
        a12 = buf[(src + 4) * BLOCK + i]
        a22 = buf[(src + 5) * BLOCK + i]
        k = max(max(max(abs(a00), abs(a11)), max(abs(a22), abs(a01))), max(abs(a02), abs(a12)))
        m1, m2, kk = _scale_any(k)
        l0, l1, l2, q00, q10, q20, q01, q11, q21, q02, q12, q22 = eigh3_scaled(
            a00 * m1 * m2, a01 * m1 * m2, a02 * m1 * m2, a11 * m1 * m2, a12 * m1 * m2, a22 * m1 * m2, kk
        )
        store6(buf, dst * BLOCK + i, l0, l1, l2, q00, q10, q20)
        store6(buf, (dst + 6) * BLOCK + i, q01, q11, q21, q02, q12, q22)


@inlined
def eigh3_scaled(a00, a01, a02, a11, a12, a22, k):
    """Steps 1-5 for the entries already divided by the power of two ``k`` (results times k)."""
    m, b00, b11, b22, p2 = shift(a00, a01, a02, a11, a12, a22)
    s = np.sqrt(p2 * (1.0 / 3.0))
    si = 1.0 / (s if s > 0 else 1.0)  # s = 0: A = mI, C = 0, any basis is an eigenbasis
    c00 = b00 * si
    c11 = b11 * si
    c22 = b22 * si
    c01 = a01 * si
    c02 = a02 * si
    c12 = a12 * si
    r = cubic(c00, c01, c02, c11, c12, c22)
    r = min(max(r, -1.0), 1.0)
    top = r >= 0  # the best separated root: the largest for r >= 0, else the smallest (-mu* of |r|)
    ra = abs(r)
    mu = root(ra)
    for _ in range(NEWTON_STEPS):
        mu = newton(mu, ra)
    mu = mu if top else -mu
    x00, x11, x22 = diagonal(c00, c11, c22, mu)
    xa0, xa1, xa2, xb0, xb1, xb2, xc0, xc1, xc2, na, nb, nc = adjugate(c01, c02, c12, x00, x11, x22)
    nb_gt = nb > na
    nab = nb if nb_gt else na
    nc_gt = nc > nab
    nv = nc if nc_gt else nab
    v0 = xc0 if nc_gt else (xb0 if nb_gt else xa0)
    v1 = xc1 if nc_gt else (xb1 if nb_gt else xa1)
    v2 = xc2 if nc_gt else (xb2 if nb_gt else xa2)
    inv = 1.0 / np.sqrt(nv)  # nv >= 3 in normalised units: the root is separated by >= sqrt(3)
    v0 = v0 * inv
    v1 = v1 * inv
    v2 = v2 * inv
    u0, u1, u2, w0, w1, w2 = completion(v0, v1, v2)
    d11, d12, d22 = projection(c00, c01, c02, c11, c12, c22, u0, u1, u2, w0, w1, w2)
    # the deflated 2x2 block, by eigh2's steps: its largest entry is 0 or normal and within
    # 2**±1021 (as that of a normalised 3x3 always is), scaled by its exponent bits with no branch
    ek = exponent_normal(max(max(abs(d11), abs(d12)), abs(d22)))
    ki = pow2_normal(-ek)
    e_hi, e_lo, p00, p10, p01, p11 = eigh2_scaled(d11 * ki, d12 * ki, d22 * ki, pow2_normal(ek))
    # the deflated pair's eigenvectors in 3-space: h for e_hi, k for e_lo
    h0 = p00 * u0 + p10 * w0
    h1 = p00 * u1 + p10 * w1
    h2 = p00 * u2 + p10 * w2
    k0 = p01 * u0 + p11 * w0
    k1 = p01 * u1 + p11 * w1
    k2 = p01 * u2 + p11 * w2
    # order: top -> (mu, e_hi, e_lo), else (e_hi, e_lo, mu)
    x0 = mu if top else e_hi
    x1 = e_hi if top else e_lo
    x2 = e_lo if top else mu
    return (
        (m + s * x0) * k,
        (m + s * x1) * k,
        (m + s * x2) * k,
        v0 if top else h0,
        v1 if top else h1,
        v2 if top else h2,
        h0 if top else k0,
        h1 if top else k1,
        h2 if top else k2,
        k0 if top else v0,
        k1 if top else v1,
        k2 if top else v2,
    )
