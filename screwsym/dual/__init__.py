"""Dual numbers, vectors and matrices ``a + ε a0`` (ε² = 0), generic over the coefficient kind.

One class, :class:`Dual`, holds a real part ``re`` and a dual part ``du`` of the same shape.
A dual number has scalar parts, a dual vector parts of shape ``(..., k)`` and a dual matrix
parts of shape ``(..., r, c)``; leading axes are batch axes. The parts are of one
*coefficient kind*:

``"float"``
    Python/NumPy floats, stored as ``float64`` arrays (batched arithmetic is vectorised).
``"mpmath"``
    ``mpmath.mpf`` values (high precision), stored as NumPy object arrays.
``"sympy"``
    SymPy expressions (exact), stored as NumPy object arrays.

The same code runs for all three: arithmetic goes through the parts' own operators and
the few transcendental functions are looked up per kind in one table. Mixing kinds
promotes to the more exact one (float < mpmath < sympy).

Conventions are those of ``MATH.md``: a function extends as ``f(a + εb) = f(a) + ε b f'(a)``,
order is lexicographic (real part first), and the inner product of dual vectors is
``<x, y> = x·y + ε (x·y0 + y·x0)`` (paper eq. 1).
"""

from .matrix import DualPolynomial, adjugate, charpoly, det, trace
from .number import (
    Dual,
    Kind,
    atan2,
    coefficient_kind,
    cross,
    dual,
    dual_matrix,
    dual_vector,
    eps,
    identity,
    inner,
    norm,
    to_kind,
    zeros,
)

__all__ = [
    "Dual",
    "Kind",
    "DualPolynomial",
    "dual",
    "dual_vector",
    "dual_matrix",
    "eps",
    "identity",
    "zeros",
    "atan2",
    "trace",
    "det",
    "adjugate",
    "charpoly",
    "inner",
    "cross",
    "norm",
    "coefficient_kind",
    "to_kind",
]
