"""Functions of dual square matrices: trace, the characteristic polynomial (dual
Faddeev–LeVerrier), determinant and adjugate; re-exported by :mod:`screwsym.dual`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ShapeError
from ..kinds import convert
from ..lazy import mpmath, sympy
from .number import Dual, identity, zeros


def _mat(name: str, a) -> Dual:
    a = a if isinstance(a, Dual) else Dual(a)
    if a.ndim < 2 or a.shape[-1] != a.shape[-2]:
        raise ShapeError(f"{name}: expected a square dual matrix (..., n, n), got {a.shape}")
    return a


def trace(a) -> Dual:
    """Trace of a dual matrix (over the last two axes).

    Examples:
        >>> import numpy as np
        >>> from screwsym.dual import dual_matrix, trace
        >>> trace(dual_matrix(np.eye(3), 2 * np.eye(3)))
        Dual(np.float64(3.0), np.float64(6.0))
    """
    a = a if isinstance(a, Dual) else Dual(a)
    if a.ndim < 2:
        raise ShapeError(f"trace: expected a dual matrix, got shape {a.shape}")
    return Dual(np.trace(a.re, axis1=-2, axis2=-1), np.trace(a.du, axis1=-2, axis2=-1), _checked=True)


def _scale_identity(c: Dual, n: int) -> Dual:
    """``c I`` for a (batched) dual scalar ``c``."""
    eye = identity(n, c.kind)
    re = np.asarray(c.re, dtype=object if c.kind != "float" else float)[..., None, None]
    du = np.asarray(c.du, dtype=object if c.kind != "float" else float)[..., None, None]
    return Dual(re * eye.re, du * eye.re, _checked=True)


@dataclass(frozen=True)
class DualPolynomial:
    """A monic polynomial in λ̂ with dual coefficients, highest degree first.

    ``coeffs[0]`` is 1; ``p̂(λ̂) = Σ coeffs[k] λ̂^(n−k)``. Its real part ``p`` and dual part
    ``p0`` satisfy ``p̂(λ + ε λ0) = p(λ) + ε (p0(λ) + p'(λ) λ0)``.
    """

    coeffs: tuple[Dual, ...]

    @property
    def degree(self) -> int:
        return len(self.coeffs) - 1

    def __call__(self, lam) -> Dual:
        lam = lam if isinstance(lam, Dual) else Dual(lam)
        acc = self.coeffs[0]
        for c in self.coeffs[1:]:
            acc = acc * lam + c
        return acc

    def as_sympy(self, lam: sympy.Symbol | None = None) -> tuple[sympy.Expr, sympy.Expr]:
        """``(p(λ), p0(λ))`` as SymPy expressions in ``lam`` (default the symbol λ)."""
        lam = lam if lam is not None else sympy.Symbol("lambda")
        n = self.degree
        re = sum(sympy.sympify(convert(c.re, "sympy")) * lam ** (n - k) for k, c in enumerate(self.coeffs))
        du = sum(sympy.sympify(convert(c.du, "sympy")) * lam ** (n - k) for k, c in enumerate(self.coeffs))
        return sympy.expand(re), sympy.expand(du)


def _rational(p: int, q: int, kind: str):
    """The number p/q in a coefficient kind (exact for SymPy)."""
    if kind == "sympy":
        return sympy.Rational(p, q)
    if kind == "mpmath":
        return mpmath.mpf(p) / q
    return p / q


def _faddeev_leverrier(a: Dual) -> tuple[list[Dual], Dual]:
    """Coefficients c_k of det(λI − A) and the matrix M_n (adj A = (−1)^(n+1) M_n)."""
    n = a.shape[-1]
    one = identity(n, a.kind)
    m = zeros(a.shape, a.kind)
    coeffs: list[Dual] = [
        Dual(
            convert(np.ones(a.shape[:-2]) if a.ndim > 2 else 1, a.kind),
            convert(np.zeros(a.shape[:-2]) if a.ndim > 2 else 0, a.kind),
            _checked=True,
        )
    ]
    for k in range(1, n + 1):
        m = a @ m + _scale_identity(coeffs[-1], n) if k > 1 else one + m
        ck = trace(a @ m) * _rational(-1, k, a.kind)
        if a.kind == "sympy":
            ck = ck.expand()
        coeffs.append(ck)
    return coeffs, m


def charpoly(a) -> DualPolynomial:
    """The dual characteristic polynomial ``det(λ̂ I − Â)`` of a dual matrix.

    Computed by the Faddeev–LeVerrier recursion in dual arithmetic, so the same code is
    exact for SymPy coefficients and batched for floats (coefficients have the batch shape).

    Examples:
        >>> import numpy as np
        >>> from screwsym.dual import charpoly, dual_matrix
        >>> charpoly(dual_matrix(np.diag([2.0, 3.0]), np.eye(2))).as_sympy()
        (lambda**2 - 5*lambda + 6, 5 - 2*lambda)
    """
    a = _mat("charpoly", a)
    coeffs, _ = _faddeev_leverrier(a)
    return DualPolynomial(tuple(coeffs))


def det(a) -> Dual:
    """Determinant of a dual matrix: ``det(A + εB) = det A + ε tr(adj(A) B)``.

    Examples:
        >>> import numpy as np
        >>> from screwsym.dual import det, dual_matrix
        >>> det(dual_matrix(np.diag([2.0, 3.0]), np.eye(2)))
        Dual(np.float64(6.0), np.float64(5.0))
    """
    a = _mat("det", a)
    coeffs, _ = _faddeev_leverrier(a)
    n = a.shape[-1]
    return coeffs[-1] * ((-1) ** n)


def adjugate(a) -> Dual:
    """Adjugate (classical adjoint) of a dual matrix: ``Â adj(Â) = det(Â) I``.

    Examples:
        >>> import numpy as np
        >>> from screwsym.dual import adjugate, dual_matrix
        >>> adjugate(dual_matrix(np.diag([2.0, 3.0]), np.zeros((2, 2)))).re
        array([[ 3., -0.],
               [-0.,  2.]])
    """
    a = _mat("adjugate", a)
    n = a.shape[-1]
    if n == 1:
        return identity(1, a.kind) + zeros(a.shape, a.kind)
    _, m = _faddeev_leverrier(a)
    out = m * ((-1) ** (n + 1))
    return out.expand() if a.kind == "sympy" else out
