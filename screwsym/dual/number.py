"""The dual number and array type :class:`Dual`, its constructors and the vector functions
(inner product, cross product, norm, atan2); re-exported by :mod:`screwsym.dual`."""

from __future__ import annotations

import numbers
from collections.abc import Callable, Sequence

import numpy as np

from ..errors import DualDivisionError, InputError, KindError, ShapeError
from ..kinds import (
    RANK,
    Kind,
    any_true,
    call,
    coefficient_kind,
    coerce,
    convert,
    convert_scalar,
    is_zero,
    zeros_like,
)
from ..lazy import is_sympy, sympy

# --------------------------------------------------------------------------- coefficients (screwsym.kinds)


def to_kind(x, kind: Kind):
    """Convert a :class:`Dual` or coefficients to another kind (floats go in exactly).

    Examples:
        >>> from screwsym.dual import dual, to_kind
        >>> to_kind(dual(0.5, 0.25), "sympy")
        Dual(1/2, 1/4)
    """
    if kind not in RANK:
        raise InputError(f"kind: expected one of 'float', 'mpmath', 'sympy', got {kind!r}")
    if isinstance(x, Dual):
        return Dual(convert(x.re, kind), convert(x.du, kind), _checked=True)
    return convert(coerce(x), kind)


# --------------------------------------------------------------------------- the class


class Dual:
    """A dual number, vector or matrix ``re + ε du`` (batched over leading axes).

    Args:
        re: real part; a scalar, a nested sequence or an array.
        du: dual part of the same shape (zeros if omitted).

    Raises:
        ShapeError: the two parts have different shapes.
        KindError: a part holds something that is not a real number or SymPy expression.
    """

    __slots__ = ("re", "du")
    __array_priority__ = 1000
    __hash__ = None  # type: ignore[assignment]

    def __init__(self, re, du=None, *, _checked: bool = False):
        if _checked:
            self.re, self.du = re, du
            return
        re = coerce(re)
        du = zeros_like(re) if du is None else coerce(du)
        if np.shape(re) != np.shape(du):
            raise ShapeError(f"Dual: real part has shape {np.shape(re)} but dual part has {np.shape(du)}")
        kr, kd = coefficient_kind(re), coefficient_kind(du)
        k = kr if RANK[kr] >= RANK[kd] else kd
        self.re = convert(re, k) if kr != k else re
        self.du = convert(du, k) if kd != k else du

    # -- basic properties
    @property
    def kind(self) -> str:
        """The coefficient kind: ``"float"``, ``"mpmath"`` or ``"sympy"``."""
        return (
            coefficient_kind(self.re)
            if RANK[coefficient_kind(self.re)] >= RANK[coefficient_kind(self.du)]
            else coefficient_kind(self.du)
        )

    @property
    def shape(self) -> tuple[int, ...]:
        return np.shape(self.re)

    @property
    def ndim(self) -> int:
        return len(self.shape)

    @property
    def T(self) -> Dual:
        """Transpose of the last two axes (a dual matrix transpose)."""
        if self.ndim < 2:
            raise ShapeError(f"transpose: expected a dual matrix, got shape {self.shape}")
        return Dual(np.swapaxes(self.re, -1, -2), np.swapaxes(self.du, -1, -2), _checked=True)

    def __getitem__(self, idx) -> Dual:
        return Dual(self.re[idx], self.du[idx], _checked=True)

    def __len__(self) -> int:
        return self.shape[0] if self.shape else 0

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def __repr__(self) -> str:
        return f"Dual({self.re!r}, {self.du!r})"

    def __str__(self) -> str:
        return f"{self.re} + ε {self.du}"

    def _repr_latex_(self):
        """``a + ε b`` in LaTeX for Jupyter (matrices as ``pmatrix``; None beyond 144 entries or 2-D)."""
        a, b = np.asarray(self.re, dtype=object), np.asarray(self.du, dtype=object)
        if a.ndim > 2 or a.size > 144:
            return None
        re, du = _tex_matrix(a), _tex_matrix(b)
        if a.ndim == 0:
            return f"${re} + \\varepsilon\\,{'(' + du + ')' if du.startswith('-') else du}$"
        return f"$${re} + \\varepsilon {du}$$"

    # -- promotion of the other operand
    def _other(self, other) -> Dual:
        if isinstance(other, Dual):
            o = other
        else:
            o = Dual(other)
        ks, ko = self.kind, o.kind
        if ks == ko:
            return o
        return to_kind(o, ks) if RANK[ks] > RANK[ko] else o

    def _promote(self, other) -> tuple[Dual, Dual]:
        o = self._other(other)
        if RANK[o.kind] > RANK[self.kind]:
            return to_kind(self, o.kind), o
        return self, o

    # -- ring operations
    def __add__(self, other) -> Dual:
        a, b = self._promote(other)
        return Dual(a.re + b.re, a.du + b.du, _checked=True)

    __radd__ = __add__

    def __neg__(self) -> Dual:
        return Dual(-self.re, -self.du, _checked=True)

    def __pos__(self) -> Dual:
        return self

    def __sub__(self, other) -> Dual:
        a, b = self._promote(other)
        return Dual(a.re - b.re, a.du - b.du, _checked=True)

    def __rsub__(self, other) -> Dual:
        return (-self).__add__(other)

    def __mul__(self, other) -> Dual:
        a, b = self._promote(other)
        return Dual(a.re * b.re, a.re * b.du + a.du * b.re, _checked=True)

    __rmul__ = __mul__

    def __truediv__(self, other) -> Dual:
        a, b = self._promote(other)
        return a * b.inverse()

    def __rtruediv__(self, other) -> Dual:
        return self.inverse() * other

    def inverse(self) -> Dual:
        """Elementwise ``1 / (a + ε a0) = 1/a − ε a0/a²``.

        Raises:
            DualDivisionError: a real part is zero (pure dual numbers have no inverse).
        """
        k = self.kind
        if any_true(is_zero(self.re, k)):
            raise DualDivisionError(
                "division by a dual number with zero real part (a pure dual number ε·a0 has no inverse)"
            )
        inv = 1 / self.re if k != "float" else np.divide(1.0, self.re)
        return Dual(inv, -self.du * inv * inv, _checked=True)

    def __pow__(self, p) -> Dual:
        if isinstance(p, Dual):
            raise KindError("dual exponents are not supported; use exp(p * log(x))")
        if isinstance(p, numbers.Integral):
            p = int(p)
            if p == 0:
                one = convert_scalar(1, self.kind)
                return Dual(self.re * 0 + one, self.du * 0, _checked=True)
            if p < 0:
                return self.inverse() ** (-p)
            return Dual(self.re**p, p * self.re ** (p - 1) * self.du, _checked=True)
        return self.apply(lambda a: a**p, lambda a: p * a ** (p - 1))

    def __matmul__(self, other) -> Dual:
        a, b = self._promote(other)
        if a.ndim < 1 or b.ndim < 1:
            raise ShapeError(f"matmul: expected dual vectors or matrices, got shapes {a.shape} and {b.shape}")
        try:
            return Dual(a.re @ b.re, a.re @ b.du + a.du @ b.re, _checked=True)
        except ValueError as exc:
            raise ShapeError(f"matmul: shapes {a.shape} and {b.shape} do not match") from exc

    def __rmatmul__(self, other) -> Dual:
        return self._other(other).__matmul__(self)

    # -- equality and order
    def __eq__(self, other) -> bool:  # type: ignore[override]
        try:
            a, b = self._promote(other)
        except (KindError, ShapeError):
            return NotImplemented
        if a.shape != b.shape:
            return False
        k = a.kind
        return bool(np.all(is_zero(a.re - b.re, k)) and np.all(is_zero(a.du - b.du, k)))

    def _cmp(self, other) -> int:
        a, b = self._promote(other)
        if a.ndim or b.ndim:
            raise ShapeError("dual order: only dual numbers (scalars) are ordered")
        try:
            if a.re != b.re:
                return -1 if bool(a.re < b.re) else 1
            if a.du != b.du:
                return -1 if bool(a.du < b.du) else 1
        except TypeError as exc:
            raise KindError(f"cannot decide the order of {a} and {b} (symbolic)") from exc
        return 0

    def __lt__(self, other) -> bool:
        return self._cmp(other) < 0

    def __le__(self, other) -> bool:
        return self._cmp(other) <= 0

    def __gt__(self, other) -> bool:
        return self._cmp(other) > 0

    def __ge__(self, other) -> bool:
        return self._cmp(other) >= 0

    # -- analytic functions
    def apply(self, f: Callable, fprime: Callable | None = None) -> Dual:
        """Any analytic ``f``: ``f(a + εb) = f(a) + ε b f'(a)``, elementwise.

        Args:
            f: the real function; called on the real part (a scalar or an array).
            fprime: its derivative. May be omitted for SymPy coefficients, where it is
                derived with :func:`sympy.diff`.
        """
        k = self.kind
        if fprime is None:
            if k != "sympy":
                raise InputError("apply: fprime is required for float and mpmath coefficients")
            x = sympy.Dummy("x")
            d = sympy.Lambda(x, sympy.diff(f(x), x))
            fprime = d
        if k == "float":
            return Dual(
                np.asarray(f(self.re), dtype=float) if np.ndim(self.re) else float(f(self.re)),
                self.du * fprime(self.re),
                _checked=True,
            )
        if isinstance(self.re, np.ndarray):
            fr = np.vectorize(f, otypes=[object])(self.re)
            dr = np.vectorize(fprime, otypes=[object])(self.re)
        else:
            fr, dr = f(self.re), fprime(self.re)
        return Dual(fr, self.du * dr, _checked=True)

    def _fn(self, name: str) -> Callable:
        k = self.kind
        return lambda a: call(k, name, a)

    def sqrt(self) -> Dual:
        """``√(a + εb) = √a + ε b/(2√a)``; ``√(0 + ε0) = 0``.

        Raises:
            InputError: a negative real part, or a zero real part with a non-zero dual part.
        """
        k = self.kind
        if k != "sympy" or not self.re_is_symbolic():
            neg = (
                np.asarray(self.re < 0) if k == "float" else np.vectorize(lambda v: bool(v < 0), otypes=[bool])(self.re)
            )
            if any_true(neg):
                raise InputError("sqrt: the real part must be non-negative")
        zero = is_zero(self.re, k)
        if any_true(zero & ~is_zero(self.du, k)):
            raise InputError("sqrt: no dual square root of ε·b with b ≠ 0 (real part zero)")
        r = call(k, "sqrt", self.re)
        if not any_true(zero):
            return Dual(r, self.du / (2 * r), _checked=True)
        safe = np.where(zero, 1, r) if isinstance(r, np.ndarray) else (1 if zero else r)
        d = self.du / (2 * safe)
        if isinstance(d, np.ndarray):
            d = np.where(zero, self.du * 0, d)
        elif zero:
            d = self.du * 0
        return Dual(r, d, _checked=True)

    def re_is_symbolic(self) -> bool:
        vals = self.re.flat if isinstance(self.re, np.ndarray) else [self.re]
        return any(is_sympy(v) and v.free_symbols for v in vals)

    def cos(self) -> Dual:
        return Dual(call(self.kind, "cos", self.re), -self.du * call(self.kind, "sin", self.re), _checked=True)

    def sin(self) -> Dual:
        return Dual(call(self.kind, "sin", self.re), self.du * call(self.kind, "cos", self.re), _checked=True)

    def tan(self) -> Dual:
        c = call(self.kind, "cos", self.re)
        return Dual(call(self.kind, "tan", self.re), self.du / (c * c), _checked=True)

    def exp(self) -> Dual:
        e = call(self.kind, "exp", self.re)
        return Dual(e, self.du * e, _checked=True)

    def log(self) -> Dual:
        return Dual(call(self.kind, "log", self.re), self.du / self.re, _checked=True)

    # -- vector and matrix helpers as methods
    def dot(self, other) -> Dual:
        return inner(self, other)

    def cross(self, other) -> Dual:
        return cross(self, other)

    def norm(self) -> Dual:
        return norm(self)

    def sum(self, axis=-1) -> Dual:
        return Dual(np.sum(self.re, axis=axis), np.sum(self.du, axis=axis), _checked=True)

    def map(self, f: Callable) -> Dual:
        """Apply ``f`` to every coefficient of both parts (e.g. ``sympy.simplify``)."""
        if isinstance(self.re, np.ndarray):
            vf = np.vectorize(f, otypes=[object if self.re.dtype == object else float])
            return Dual(vf(self.re), vf(self.du), _checked=True)
        return Dual(f(self.re), f(self.du), _checked=True)

    def simplify(self) -> Dual:
        """SymPy ``simplify`` on every coefficient (a no-op for numeric kinds)."""
        if self.kind != "sympy":
            return self
        return self.map(sympy.simplify)

    def expand(self) -> Dual:
        """SymPy ``expand`` on every coefficient (a no-op for numeric kinds)."""
        if self.kind != "sympy":
            return self
        return self.map(sympy.expand)

    def subs(self, *args, **kwargs) -> Dual:
        """SymPy substitution in every coefficient."""
        if self.kind != "sympy":
            return self
        return self.map(lambda v: sympy.sympify(v).subs(*args, **kwargs))

    def to(self, kind: Kind) -> Dual:
        return to_kind(self, kind)


# --------------------------------------------------------------------------- constructors


def dual(re, du=None) -> Dual:
    """A dual number (or array) ``re + ε du``.

    Examples:
        >>> from screwsym.dual import dual
        >>> dual(2.0, 3.0) * dual(1.0, -1.0)
        Dual(2.0, 1.0)
    """
    return Dual(re, du)


eps = Dual(0.0, 1.0)
"""The dual unit ε (float kind; promotes when combined with mpmath or SymPy values)."""


def dual_vector(re, du=None, *, dim: int | None = None) -> Dual:
    """A dual vector with parts of shape ``(..., dim)``.

    Examples:
        >>> from screwsym.dual import dual_vector
        >>> v = dual_vector([1.0, 0, 0], [0, 2.0, 0])
        >>> v.shape, v.kind
        ((3,), 'float')
    """
    d = Dual(re, du)
    if d.ndim < 1 or (dim is not None and d.shape[-1] != dim):
        want = f"(..., {dim})" if dim else "(..., k)"
        raise ShapeError(f"dual_vector: expected parts of shape {want}, got {d.shape}")
    return d


def dual_matrix(re, du=None) -> Dual:
    """A dual matrix with parts of shape ``(..., r, c)``.

    Examples:
        >>> import numpy as np
        >>> from screwsym.dual import dual_matrix
        >>> dual_matrix(np.eye(2), np.ones((2, 2))).shape
        (2, 2)
    """
    d = Dual(re, du)
    if d.ndim < 2:
        raise ShapeError(f"dual_matrix: expected parts of shape (..., r, c), got {d.shape}")
    return d


def identity(n: int, kind: Kind = "float") -> Dual:
    """The n×n dual identity matrix of a coefficient kind.

    Examples:
        >>> from screwsym.dual import identity
        >>> print(identity(2))
        [[1. 0.]
         [0. 1.]] + ε [[0. 0.]
         [0. 0.]]
    """
    eye = np.eye(n)
    return Dual(convert(eye, kind), convert(np.zeros((n, n)), kind), _checked=True)


def zeros(shape: Sequence[int] | int, kind: Kind = "float") -> Dual:
    """The dual zero array of ``shape`` with coefficients of ``kind``.

    Examples:
        >>> from screwsym.dual import zeros
        >>> zeros(3, kind="sympy").du.tolist()
        [0, 0, 0]
    """
    z = np.zeros(shape)
    return Dual(convert(z, kind), convert(z, kind), _checked=True)


def _tex_number(x) -> str:
    """One coefficient in LaTeX: a SymPy value as its own LaTeX (short ones), else 6 digits."""
    if is_sympy(x):
        tex = sympy.latex(x)
        if len(tex) <= 40 or x.free_symbols:
            return tex
    v = float(x)
    if v != v or v in (float("inf"), float("-inf")):
        return {float("inf"): r"\infty", float("-inf"): r"-\infty"}.get(v, r"\text{nan}")
    s = "0" if v == 0 else f"{v:.6g}"
    if "e" in s:
        m, e = s.split("e")
        return rf"{m}\times 10^{{{int(e)}}}"
    return s


def _tex_matrix(a) -> str:
    if a.ndim == 0:
        return _tex_number(a.item())
    rows = a.reshape(-1, 1) if a.ndim == 1 else a
    return r"\begin{pmatrix}" + r" \\ ".join(" & ".join(_tex_number(x) for x in row) for row in rows) + r"\end{pmatrix}"


# --------------------------------------------------------------------------- free functions


def atan2(y, x) -> Dual:
    """Dual ``atan2``: ``atan2(y, x) + ε (x y0 − y x0)/(x² + y²)``.

    Raises:
        DualDivisionError: both real parts are zero (the angle is undefined).

    Examples:
        >>> from screwsym.dual import atan2, dual
        >>> print(atan2(dual(1.0, 0.0), dual(1.0, 1.0)))
        0.7853981633974483 + ε -0.5
    """
    y = y if isinstance(y, Dual) else Dual(y)
    y, x = y._promote(x)
    k = y.kind
    r2 = x.re * x.re + y.re * y.re
    if any_true(is_zero(r2, k)):
        raise DualDivisionError("atan2: both real parts are zero, the dual angle is undefined")
    return Dual(call(k, "atan2", y.re, x.re), (x.re * y.du - y.re * x.du) / r2, _checked=True)


def _vec(name: str, x) -> Dual:
    x = x if isinstance(x, Dual) else Dual(x)
    if x.ndim < 1:
        raise ShapeError(f"{name}: expected a dual vector, got a dual number")
    return x


def inner(x, y) -> Dual:
    """The dual inner product ``x·y + ε (x·y0 + y·x0)`` over the last axis (paper eq. 1).

    Examples:
        >>> from screwsym import screws
        >>> from screwsym.dual import inner
        >>> print(inner(screws.line([1, 0, 0], [0, 0, 0]), screws.line([0, 1, 0], [0, 0, 1])))
        0.0 + ε -1.0
    """
    x = _vec("inner", x)
    x, y = x._promote(_vec("inner", y))
    if x.shape[-1] != y.shape[-1]:
        raise ShapeError(f"inner: vectors of length {x.shape[-1]} and {y.shape[-1]}")
    return (x * y).sum(axis=-1)


def cross(x, y) -> Dual:
    """The dual cross product of dual 3-vectors (the Lie bracket of twists).

    Examples:
        >>> from screwsym.dual import cross, dual_vector
        >>> cross(dual_vector([1.0, 0, 0]), dual_vector([0, 1.0, 0])).re
        array([0., 0., 1.])
    """
    x = _vec("cross", x)
    x, y = x._promote(_vec("cross", y))
    if x.shape[-1] != 3 or y.shape[-1] != 3:
        raise ShapeError(f"cross: expected dual 3-vectors, got shapes {x.shape} and {y.shape}")

    def c(a, b):
        return np.stack(
            [
                a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
            ],
            axis=-1,
        )

    return Dual(c(x.re, y.re), c(x.re, y.du) + c(x.du, y.re), _checked=True)


def norm(x) -> Dual:
    """Dual norm ``√<x, x> = |x| + ε x·x0/|x|``.

    Examples:
        >>> from screwsym.dual import dual_vector, norm
        >>> norm(dual_vector([3.0, 4.0, 0], [1.0, 0, 0]))
        Dual(np.float64(5.0), np.float64(0.6))
    """
    return inner(x, x).sqrt()
