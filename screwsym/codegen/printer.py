"""The NumPy printer of the generated kernels: SymPy's NumPy printer, customised.

``sgn`` and ``nz`` are the two SymPy functions the derivations use for stable formulas (a
never-zero sign, a guarded denominator); the printer writes them as NumPy expressions.
"""

from __future__ import annotations

import functools

import sympy
from sympy.printing.numpy import NumPyPrinter

__all__ = ["NumpyPrinter", "ScalarPrinter", "TabledPowerPrinter", "printer", "scalar_printer", "sgn", "nz"]


class sgn(sympy.Function):  # noqa: N801 - a SymPy function name
    """``sgn(x)``: +1 for x ≥ 0 (including +0), −1 otherwise — the sign a stable rotation needs.

    Unlike ``sympy.sign`` it is never 0, so ``sgn(x)·|x| = x`` and ``1/(sgn(x) + x)`` is safe
    for |x| ≤ 1. Printed as ``np.copysign(1.0, x)``.
    """

    def _eval_power(self, e):
        if e.is_integer and e.is_even:
            return sympy.Integer(1)
        return None

    @classmethod
    def eval(cls, x):
        if x.is_extended_nonnegative:
            return sympy.Integer(1)
        if x.is_extended_negative:
            return sympy.Integer(-1)
        return None


class NumpyPrinter(NumPyPrinter):
    """SymPy's NumPy printer with ``np.`` names and element-wise forms fast on arrays.

    * ``Max``/``Min`` → nested ``np.maximum``/``np.minimum`` (not ``reduce``);
    * ``x**2`` → ``x*x``, ``x**-1`` → ``1/x``, ``x**(1/2)`` → ``np.sqrt(x)``;
    * ``Piecewise`` → nested ``np.where`` (every branch must be safe to evaluate);
    * :class:`sgn` → ``np.copysign(1.0, x)``; rationals as ``(p/q)`` in double.
    """

    printmethod = "_screwsym_numpycode"

    def __init__(self):
        super().__init__({"fully_qualified_modules": False, "allow_unknown_functions": False})

    def _module_format(self, fqn, register=True):  # noqa: D401 - SymPy hook
        name = fqn.split(".")[-1]
        return "np." + name

    def _nested(self, fn: str, expr) -> str:
        args = [self._print(a) for a in expr.args]
        out = args[0]
        for a in args[1:]:
            out = f"np.{fn}({out}, {a})"
        return out

    def _print_Max(self, expr):
        return self._nested("maximum", expr)

    def _print_Min(self, expr):
        return self._nested("minimum", expr)

    def _atom(self, b) -> str:
        s = self._print(b)
        return s if (b.is_Symbol or b.is_Function or (b.is_Number and b >= 0)) else f"({s})"

    def _print_Pow(self, expr, rational=False):
        b, e = expr.as_base_exp()
        if e == 2:
            s = self._atom(b)
            return f"({s}*{s})"
        if e == -1:
            return f"(1/{self._atom(b)})"
        if e == sympy.Rational(1, 2):
            return f"np.sqrt({self._print(b)})"
        if e == -sympy.Rational(1, 2):
            return f"(1/np.sqrt({self._print(b)}))"
        if e == -2:
            s = self._atom(b)
            return f"1/({s}*{s})"
        return super()._print_Pow(expr, rational=rational)

    def _print_Rational(self, expr):
        if expr.q == 1:
            return f"{expr.p}.0"
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Integer(self, expr):
        return f"{expr.p}.0"

    def _print_Piecewise(self, expr):
        *pairs, last = expr.args
        if last.cond != sympy.true:
            raise ValueError("Piecewise for kernels needs a final (expr, True) branch")
        out = self._print(last.expr)
        for e, c in reversed(pairs):
            out = f"np.where({self._print(c)}, {self._print(e)}, {out})"
        return out

    def _print_sgn(self, expr):
        return f"np.copysign(1.0, {self._print(expr.args[0])})"

    def _print_Pi(self, expr):
        return "np.pi"


@functools.cache
def printer() -> NumpyPrinter:
    return NumpyPrinter()


class nz(sympy.Function):  # noqa: N801 - a SymPy function name
    """``nz(x)``: x, or 1 where x = 0 — a denominator guard for ratios whose numerator vanishes there.

    Printed as ``np.where(x == 0, 1.0, x)``; symbolically it is x (the guard only matters at 0/0).
    """

    def _eval_rewrite_as_Id(self, x, **kwargs):
        return x


def _print_nz(self, expr):
    x = self._print(expr.args[0])
    return f"np.where({x} == 0, 1.0, {x})"


NumpyPrinter._print_nz = _print_nz


class ScalarPrinter(NumpyPrinter):
    """The NumPy printer's forms for scalar code compiled by numba (``*_numba.py.jinja``).

    The same arithmetic as :class:`NumpyPrinter` (``np.sqrt``, ``np.copysign``, ``np.maximum``
    are ufuncs, which numba lowers to scalar instructions when their arguments are scalars),
    except the two branches: ``Piecewise`` → nested conditional expressions and :class:`nz` →
    ``(1.0 if x == 0 else x)``, so that no array is made per value.
    """

    printmethod = "_screwsym_scalarcode"

    def _print_Piecewise(self, expr):
        *pairs, last = expr.args
        if last.cond != sympy.true:
            raise ValueError("Piecewise for kernels needs a final (expr, True) branch")
        out = self._print(last.expr)
        for e, c in reversed(pairs):
            out = f"({self._print(e)} if {self._print(c)} else {out})"
        return out

    def _print_nz(self, expr):
        x = self._print(expr.args[0])
        return f"(1.0 if {x} == 0 else {x})"


@functools.cache
def scalar_printer() -> ScalarPrinter:
    return ScalarPrinter()


class TabledPowerPrinter(ScalarPrinter):
    """:class:`ScalarPrinter` whose general powers read their exponent from a runtime table ``P``:
    ``math.pow(x, P[k])`` (libm's pow, which NumPy's scalar power calls), where a constant exponent
    would let LLVM turn the power into products (other roundings). The table is
    :attr:`exponents`, in first-use order; a fresh printer per function."""

    printmethod = "_screwsym_tabledcode"

    def __init__(self):
        super().__init__()
        self.exponents: list[float] = []

    def _print_Pow(self, expr, rational=False):
        b, e = expr.as_base_exp()
        if e in (2, -1, -2) or abs(e) == sympy.Rational(1, 2) or not e.is_number:
            return super()._print_Pow(expr, rational=rational)
        x = float(e)
        if x not in self.exponents:
            self.exponents.append(x)
        return f"math.pow({self._print(b)}, P[{self.exponents.index(x)}])"
