"""Regrouping a polynomial for display: collected by chosen generators, coefficients factored,
equal coefficients merged, named sums substituted; checked equal to the expanded expression."""

from __future__ import annotations

from collections import defaultdict

import sympy

from . import check


def _name_sums(e, names):
    for sym, val in names.items():
        e = e.subs(val, sym)
    return e


def grouped(expr, outer, names: dict):
    """``expr`` collected by the monomials in ``outer``, coefficients factored, equal coefficients merged.

    Returns an unevaluated sum of products (coefficient × monomial sum) in which the sums named
    in ``names`` (``{symbol: sum}``) appear as their symbols; checked equal to ``expr``.
    """
    P = sympy.Poly(sympy.expand(expr), *outer)
    buckets: dict = defaultdict(list)
    order: list = []
    for mon, c in P.terms():
        f = sympy.factor(c)
        m = sympy.Mul(*[g**k for g, k in zip(outer, mon, strict=True)])
        key, m = (-f, -m) if f.could_extract_minus_sign() else (f, m)
        if key not in buckets:
            order.append(key)
        buckets[key].append(m)
    terms = []
    for f in order:
        s = _name_sums(sympy.Add(*buckets[f]), names)
        f = _name_sums(f, names)
        num, rest = f.as_coeff_Mul()
        if s.is_Add and num != 1:
            terms.append(sympy.Mul(num, rest, s, evaluate=False))
        elif s.is_Add and rest != 1:
            terms.append(sympy.Mul(rest, s, evaluate=False))
        else:
            terms.append(f * s)
    out = sympy.Add(*terms, evaluate=False)
    back = out.subs(names)
    check(sympy.expand(back - expr) == 0, "grouped form equals the expanded one")
    return out
