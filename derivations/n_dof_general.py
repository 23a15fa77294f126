"""n DOF in general: the dual characteristic polynomial's coefficients, its dual part, and the pitch
of each simple root, for any n, derived here on generic symbolic matrices.

For ĝ = g + εg0 (n × n, symmetric), ``det(λ̂I − ĝ) = Σ_k (−1)^k âk λ̂^(n−k)`` with ``âk`` the sum
of the principal k-minors of ĝ. With ε² = 0 each minor is its real value plus ε times its
derivative along g0, so ``âk = ak + ε a0k`` with ``a0k = d/dt ak(g + t g0)`` at t = 0, and the dual
part of the polynomial is ``p0(λ) = Σ_k (−1)^k a0k λ^(n−k)``. Checked on a generic symmetric
4 × 4 (20 symbols): the coefficients of ``det(λI − g − t g0)`` to first order in t against the
principal minors and their derivatives, and against screwsym's dual Faddeev–LeVerrier recursion.

For a dual Jacobian (three rows) ``âk = 0`` for k > 3 (Cauchy–Binet, :mod:`derivations.n_dof`, checked
there exactly on random Jacobians): for a generic symbolic 3 × 4 dual Jacobian (24 symbols) checked
here through its dual null vector (so det ĝ = â4 = 0, real and dual parts).

In the eigenbasis of g, ``g = diag(λ1, …, λn)``: ``p(λ) = Π (λ − λj)`` and
``p0(λ) = −p(λ) Σ_i (g0)ii/(λ − λi)``, so at a simple root ``λ0,i = −p0(λi)/p'(λi) = (g0)ii`` and
the pitch is ``hi = (g0)ii/(2λi)``: checked for n = 2, 3, 4, 5 with generic symbols.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np
import sympy

from screwsym.dual import Dual, charpoly

from . import check


def _symmetric(name: str, n: int) -> sympy.Matrix:
    return sympy.Matrix(n, n, lambda i, j: sympy.Symbol(f"{name}{min(i, j) + 1}{max(i, j) + 1}", real=True))


def principal_minor_sum(G: sympy.Matrix, k: int) -> sympy.Expr:
    """``Σ_{|I| = k} det G[I, I]`` (1 for k = 0)."""
    if k == 0:
        return sympy.Integer(1)
    return sympy.Add(*[G.extract(list(I), list(I)).det() for I in itertools.combinations(range(G.shape[0]), k)])


@dataclass(frozen=True)
class NDofGeneral:
    """The general statements and what was checked (see the module docstring).

    Attributes:
        n: the symbol n; k, i: the summation indices; lam, lamh, eps: λ, λ̂, ε.
        charpoly: ``Σ_{k=0}^{n} (−1)^k âk λ̂^(n−k)`` (âk an indexed symbol, â0 = 1);
            coefficient: ``âk = ak + ε a0k``.
        real, dual: ``p(λ) = Σ (−1)^k ak λ^(n−k)`` and ``p0(λ) = Σ (−1)^k a0k λ^(n−k)``.
        a0k: ``d/dt ak(g + t g0)`` at t = 0 (unevaluated, for display).
        factored: ``λ̂^(n−3)(λ̂³ − â1λ̂² + â2λ̂ − â3)``.
        p0_diagonal: ``−p(λ) Σ_i (g0)ii/(λ − λi)`` in g's eigenbasis; lam0_diagonal: ``(g0)ii``;
        pitch_diagonal: ``(g0)ii/(2λi)``.
        generic: the generic 4 × 4 ``(g, g0)`` the coefficients were checked on; generic_p, generic_p0:
            ``det(λI − ĝ)``'s real and dual parts for it, from the principal minors.
        checked_diagonal_n: the n for which the eigenbasis form was checked.
    """

    n: sympy.Symbol
    k: sympy.Symbol
    i: sympy.Symbol
    lam: sympy.Symbol
    lamh: sympy.Symbol
    eps: sympy.Symbol
    charpoly: sympy.Expr
    coefficient: sympy.Expr
    real: sympy.Expr
    dual: sympy.Expr
    a0k: sympy.Expr
    factored: sympy.Expr
    p0_diagonal: sympy.Expr
    lam0_diagonal: sympy.Expr
    pitch_diagonal: sympy.Expr
    generic: tuple[sympy.Matrix, sympy.Matrix]
    generic_p: sympy.Expr
    generic_p0: sympy.Expr
    checked_diagonal_n: tuple[int, ...]


def _minor_and_derivative(g, g0, I):
    """``det g[I, I]`` and its derivative along g0 (Jacobi's formula: the cofactors times g0)."""
    gi, fi = g.extract(list(I), list(I)), g0.extract(list(I), list(I))
    if len(I) == 1:
        return gi[0, 0], fi[0, 0]
    adj = gi.adjugate(method="berkowitz")
    return gi.det(method="berkowitz"), sum(adj[r, s] * fi[s, r] for r in range(len(I)) for s in range(len(I)))


def _coefficients_check(n: int = 4):
    """p and p0 of a generic symmetric n × n from the principal minors and their derivatives,
    against ``det(λI − g)`` and its derivative along g0 (Jacobi's formula on the characteristic
    matrix), and against the library's dual Faddeev–LeVerrier recursion."""
    lam = sympy.Symbol("lambda", real=True)
    g, g0 = _symmetric("g", n), _symmetric("f", n)
    a, a0 = [sympy.Integer(1)], [sympy.Integer(0)]
    for k in range(1, n + 1):
        pairs = [_minor_and_derivative(g, g0, I) for I in itertools.combinations(range(n), k)]
        a.append(sympy.Add(*[x for x, _ in pairs]))
        a0.append(sympy.Add(*[y for _, y in pairs]))
    p = sympy.expand(sympy.Add(*[(-1) ** k * a[k] * lam ** (n - k) for k in range(n + 1)]))
    p0 = sympy.expand(sympy.Add(*[(-1) ** k * a0[k] * lam ** (n - k) for k in range(n + 1)]))
    char = lam * sympy.eye(n) - g
    direct = sympy.expand(char.det(method="berkowitz"))
    adj = char.adjugate(method="berkowitz")
    direct0 = sympy.expand(-sum(adj[r, s] * g0[s, r] for r in range(n) for s in range(n)))
    check(sympy.expand(direct - p) == 0, "p's coefficients are the principal minor sums")
    check(sympy.expand(direct0 - p0) == 0, "p0's coefficients are their derivatives along g0")
    G = Dual(np.array(g.tolist(), dtype=object), np.array(g0.tolist(), dtype=object))
    lp, lp0 = charpoly(G).as_sympy(lam)
    check(sympy.expand(lp - p) == 0 and sympy.expand(lp0 - p0) == 0, "the dual Faddeev–LeVerrier recursion agrees")
    return (g, g0), p, p0


def _jacobian_check() -> bool:
    """A generic symbolic 3 × 4 dual Jacobian Ĵ (24 symbols) has a dual null vector n̂, its signed
    3 × 3 dual minors, so ĝ n̂ = ĴᵀĴ n̂ = 0 with n̂'s real part not zero: det ĝ = â4 = 0, real and
    dual parts (a direct 4 × 4 determinant of the generic ĝ takes minutes)."""
    t = sympy.Symbol("t", real=True)
    Jw = sympy.Matrix(3, 4, lambda i, j: sympy.Symbol(f"w{i + 1}{j + 1}", real=True))
    Jv = sympy.Matrix(3, 4, lambda i, j: sympy.Symbol(f"v{i + 1}{j + 1}", real=True))
    J = Jw + t * Jv
    null = sympy.Matrix([(-1) ** j * J.extract([0, 1, 2], [c for c in range(4) if c != j]).det() for j in range(4)])
    zero = all(sympy.expand(e) == 0 for e in J * null)  # identically, so to every order in t
    return bool(zero and null.subs(t, 0) != sympy.zeros(4, 1))


def _diagonal_check(n: int) -> bool:
    lam = sympy.Symbol("lambda", real=True)
    ls = sympy.symbols(f"l1:{n + 1}", real=True)
    g0 = _symmetric("f", n)
    p, p0 = charpoly(
        Dual(np.array(sympy.diag(*ls).tolist(), dtype=object), np.array(g0.tolist(), dtype=object))
    ).as_sympy(lam)
    form = -p * sympy.Add(*[g0[i, i] / (lam - ls[i]) for i in range(n)])
    ok = sympy.expand(sympy.cancel(form) - p0) == 0
    dp = sympy.diff(p, lam)
    for i in range(n):
        ok &= sympy.cancel(-p0.subs(lam, ls[i]) / dp.subs(lam, ls[i]) - g0[i, i]) == 0
    return bool(ok)


@functools.cache
def n_dof_general() -> NDofGeneral:
    n, k, i = sympy.symbols("n k i", integer=True, nonnegative=True)
    lam, t = sympy.Symbol("lambda", real=True), sympy.Symbol("t", real=True)
    lamh, eps = sympy.Symbol(r"\hat\lambda"), sympy.Symbol(r"\varepsilon")
    ah, a = sympy.IndexedBase(r"\hat a"), sympy.IndexedBase("a")
    charpoly_ = sympy.Sum((-1) ** k * ah[k] * lamh ** (n - k), (k, 0, n))
    real = sympy.Sum((-1) ** k * a[k] * lam ** (n - k), (k, 0, n))
    dual = sympy.Sum((-1) ** k * a[0, k] * lam ** (n - k), (k, 0, n))
    dual_coefficient = sympy.Add(a[k], sympy.Mul(eps, a[0, k], evaluate=False), evaluate=False)
    g, g0 = sympy.symbols("g g_0", real=True)
    a0k = sympy.Subs(sympy.Derivative(sympy.Function("a_k")(g + t * g0), t), t, 0)
    cubic = sympy.Add(lamh**3, -ah[1] * lamh**2, ah[2] * lamh, -ah[3], evaluate=False)
    factored = sympy.Mul(sympy.Pow(lamh, sympy.Add(n, -3, evaluate=False), evaluate=False), cubic, evaluate=False)
    G0, lk = sympy.IndexedBase(r"\left(g_{0}\right)"), sympy.IndexedBase(r"\lambda")
    p = sympy.Function("p")(lam)
    p0_diag = -p * sympy.Sum(G0[i, i] / (lam - lk[i]), (i, 1, n))
    generic, gp, gp0 = _coefficients_check(4)
    check(_jacobian_check(), "â4 = 0 for a generic 3 × 4 dual Jacobian")
    ns = (2, 3, 4, 5)
    check(all(_diagonal_check(m) for m in ns), "the eigenbasis form of p0 and λ0")
    return NDofGeneral(
        n,
        k,
        i,
        lam,
        lamh,
        eps,
        charpoly_,
        dual_coefficient,
        real,
        dual,
        a0k,
        factored,
        p0_diag,
        G0[i, i],
        G0[i, i] / (2 * lk[i]),
        generic,
        gp,
        gp0,
        ns,
    )
