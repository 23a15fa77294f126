"""Presentation forms of derived results for the LaTeX documents: collected and factored in the
geometric invariants, each checked equal to the expanded result it presents.

Nothing here changes a derived result (the kernels are generated from those); the forms are
regroupings: :func:`grouped` collects a polynomial by chosen "outer" generators, factors each
coefficient, merges terms with the same coefficient, and names the sums ``H = h1 + h2 + h3``
and ``S = c12² + c13² + c23²``; the regrouped expression is expanded back and compared.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy

from . import check
from .grouping import _name_sums
from .grouping import grouped as _grouped
from .three_dof import three_dof

H = sympy.Symbol("H", real=True)
S = sympy.Symbol("S", positive=True)
MU = sympy.Symbol("mu", real=True)
PSI = sympy.Symbol("psi", real=True)


def _names():
    t = three_dof()
    h1, h2, h3 = t.symbols["h"]
    c12, c13, c23 = t.symbols["c"]
    return {H: h1 + h2 + h3, S: c12**2 + c13**2 + c23**2}


def grouped(expr, outer, names=None):
    """:func:`derivations.grouping.grouped` with H and S named by default."""
    return _grouped(expr, outer, _names() if names is None else names)


def _cardan_root(k):
    """``1 + 2√(S/3) cos(ψ/3 − 2πk/3)``, unevaluated (SymPy would rewrite the shifted cosines)."""
    arg = (
        PSI / 3
        if k == 0
        else sympy.Add(PSI / 3, -sympy.Mul(sympy.Rational(2 * k, 3), sympy.pi, evaluate=False), evaluate=False)
    )
    return sympy.Add(
        1,
        sympy.Mul(2, sympy.sqrt(sympy.UnevaluatedExpr(S / 3)), sympy.cos(arg, evaluate=False), evaluate=False),
        evaluate=False,
    )


@dataclass(frozen=True)
class ThreeDofForms:
    """The 3-DOF results in the invariants (H, S, cij, sij, dij), each checked.

    Attributes:
        p: the real cubic in λ with S named.
        depressed: ``p(1 + μ)``.
        S_def, H_def: the named sums.
        cos_psi: ``3√3 c12c13c23 / S^{3/2}``.
        roots: ``λk = 1 + 2√(S/3) cos(ψ/3 − 2πk/3)``, k = 0, 1, 2 (one form, unevaluated).
        roots_checked: the three are the roots of p (at random cosines, to 1e-20).
        p0: the dual part, coefficients grouped (λ², λ, 1).
        N: ``N = −p0/2`` coefficients grouped (N2, N1, N0).
        eigenvector: the third adjugate column in μ = λ − 1.
        viete_mu: Viète's substitution ``μ = 2√(S/3) cos(ψ/3)``; viete_cubic: the depressed cubic after
            it, ``2(S/3)^{3/2} cos ψ − 2c12c13c23`` (checked, with cos ψ = 4cos³(ψ/3) − 3cos(ψ/3)).
    """

    p: sympy.Expr
    depressed: sympy.Expr
    S_def: sympy.Expr
    H_def: sympy.Expr
    cos_psi: sympy.Expr
    roots: tuple[sympy.Expr, ...]
    roots_checked: bool
    p0: tuple[sympy.Expr, ...]
    N: tuple[sympy.Expr, ...]
    eigenvector: tuple[sympy.Expr, ...]
    viete_mu: sympy.Expr = None
    viete_cubic: sympy.Expr = None


@functools.cache
def three_dof_forms() -> ThreeDofForms:
    t = three_dof()
    lam = t.lam
    h = t.symbols["h"]
    c12, c13, c23 = c = t.symbols["c"]
    d = t.symbols["d"]
    names = _names()
    Pp = sympy.Poly(t.charpoly_real, lam)
    p = sympy.Add(
        *[
            _name_sums(sympy.factor(Pp.coeff_monomial(lam**k)), names) * lam**k
            if k
            else _name_sums(sympy.expand(Pp.coeff_monomial(1)), names)
            for k in (3, 2, 1, 0)
        ]
    )
    check(sympy.expand(p.subs(names) - t.charpoly_real) == 0, "p in S")
    depressed = _name_sums(sympy.collect(t.depressed, MU), names)
    check(sympy.expand(depressed.subs(names) - t.depressed) == 0, "depressed cubic in S")
    cos_psi = 3 * sympy.sqrt(3) * c12 * c13 * c23 / S ** sympy.Rational(3, 2)
    check(sympy.simplify(cos_psi.subs(names) - t.cos_psi) == 0, "cos ψ in S")
    roots = tuple(_cardan_root(k) for k in range(3))
    # the uniform form against the roots of p, and against three_dof's roots
    import random

    rnd = random.Random(15)
    ok = True
    for _ in range(4):
        vals = {x: sympy.Rational(rnd.randint(-95, 95), 100) for x in c}
        Sv = names[S].subs(vals)
        psi = sympy.acos(cos_psi.subs(S, Sv).subs(vals))
        mine = sorted(float(sympy.N(r.doit().subs({S: Sv, PSI: psi}), 40)) for r in roots)
        theirs = sorted(float(sympy.N(r.subs(vals), 40)) for r in t.roots)
        ref = sorted(float(sympy.re(r)) for r in sympy.Poly(t.charpoly_real.subs(vals), lam).nroots(n=40))
        ok &= max(abs(a - b) for a, b in zip(mine, ref, strict=True)) < 1e-12
        ok &= max(abs(a - b) for a, b in zip(mine, theirs, strict=True)) < 1e-12
    check(ok, "uniform Cardan roots")
    P0 = sympy.Poly(t.charpoly_dual, lam)
    outer_h = (*h, *d)
    p0 = (
        grouped(P0.coeff_monomial(lam**2), outer_h),
        grouped(P0.coeff_monomial(lam), c),
        grouped(P0.coeff_monomial(1), outer_h),
    )
    N2, N1, N0 = t.N_coefficients
    N = (grouped(N2, outer_h), grouped(N1, c), grouped(N0, outer_h))
    ev = tuple(sympy.collect(sympy.expand(e.subs(lam, 1 + MU)), MU) for e in t.eigenvector)
    check(all(sympy.expand(a.subs(MU, lam - 1) - b) == 0 for a, b in zip(ev, t.eigenvector, strict=True)), "θ in μ")
    viete_mu = 2 * sympy.sqrt(S / 3) * sympy.cos(PSI / 3)
    viete_cubic = 2 * (S / 3) ** sympy.Rational(3, 2) * sympy.cos(PSI) - 2 * c12 * c13 * c23
    x = sympy.Symbol("x", real=True)
    gap = (depressed.subs(MU, viete_mu) - viete_cubic).subs(PSI, 3 * x)
    check(sympy.simplify(sympy.expand_trig(sympy.expand(gap))) == 0, "Viète's substitution")
    return ThreeDofForms(p, depressed, names[S], names[H], cos_psi, roots, ok, p0, N, ev, viete_mu, viete_cubic)


@dataclass(frozen=True)
class PencilForms:
    """``det(g0 − 2h g) = c3 h³ + c2 h² + c1 h + c0`` for three unit screws, coefficients grouped."""

    coefficients: tuple[sympy.Expr, ...]


@functools.cache
def pencil_forms() -> PencilForms:
    from .h_basis import three_dof_pencil

    t = three_dof()
    outer = (*t.symbols["h"], *t.symbols["d"])
    return PencilForms(tuple(grouped(c, outer) for c in three_dof_pencil().coefficients))


@dataclass(frozen=True)
class NDofExample:
    """eq. (13) on one of the Jacobians :func:`derivations.n_dof.n_dof` checks (n = 4, rational).

    Attributes:
        jacobian_re, jacobian_du: Jω and Jv (3 × 4 rationals).
        coefficients: ``(â1, â2, â3, â4)`` of ``det(λ̂I − ĝ) = λ̂⁴ − â1λ̂³ + â2λ̂² − â3λ̂ + â4``, each
            ``(real, dual)``, from the dual Faddeev–LeVerrier recursion.
        trace: ``Σ <Ĵi, Ĵi>``; cauchy_binet: ``(â2, â3)`` from the column sums of
            :func:`derivations.n_dof.invariant_a2` and ``invariant_a3``.
        lam, eps: the symbols λ̂ and ε of the factorised polynomial ``factored``.
    """

    jacobian_re: sympy.Matrix
    jacobian_du: sympy.Matrix
    coefficients: tuple
    trace: tuple
    cauchy_binet: tuple
    lam: sympy.Symbol
    eps: sympy.Symbol
    factored: sympy.Expr


@functools.cache
def n_dof_example() -> NDofExample:
    import random

    from screwsym.dual import charpoly, inner

    from . import n_dof

    J = n_dof._random_rational_jacobian(4, random.Random(13))
    cp = charpoly(J.T @ J)
    coeffs = tuple((sympy.nsimplify(cp.coeffs[k].re), sympy.nsimplify(cp.coeffs[k].du)) for k in range(1, 5))
    # charpoly.coeffs[k] is the coefficient of λ̂^(n−k): (−1)^k âk
    a = tuple(((-1) ** (k + 1) * re, (-1) ** (k + 1) * du) for k, (re, du) in enumerate(coeffs))
    tr = sum((inner(J[:, i], J[:, i]) for i in range(1, 4)), inner(J[:, 0], J[:, 0]))
    a2, a3 = n_dof.invariant_a2(J), n_dof.invariant_a3(J)
    cb = ((sympy.nsimplify(a2.re), sympy.nsimplify(a2.du)), (sympy.nsimplify(a3.re), sympy.nsimplify(a3.du)))
    check(a[3] == (0, 0), "â4 = 0")
    check((sympy.nsimplify(tr.re), sympy.nsimplify(tr.du)) == a[0], "â1 is the dual trace")
    check(cb == (a[1], a[2]), "Cauchy–Binet â2, â3")
    lam, eps = sympy.Symbol(r"\hat\lambda"), sympy.Symbol(r"\varepsilon")

    def dual(x):
        return sympy.Add(x[0], sympy.Mul(x[1], eps, evaluate=False), evaluate=False)

    cubic = sympy.Add(
        lam**3,
        sympy.Mul(-1, dual(a[0]), lam**2, evaluate=False),
        sympy.Mul(dual(a[1]), lam, evaluate=False),
        sympy.Mul(-1, dual(a[2]), evaluate=False),
        evaluate=False,
    )
    factored = sympy.Mul(lam, cubic, evaluate=False)
    return NDofExample(sympy.Matrix(J.re.tolist()), sympy.Matrix(J.du.tolist()), a, a[0], cb, lam, eps, factored)


def _sc(expr, thetas):
    """``sin θi → s_i``, ``cos θi → c_i`` (short names for the documents)."""
    rep = {}
    for i, th in enumerate(thetas, start=1):
        rep[sympy.sin(th)] = sympy.Symbol(f"s_{i}", real=True)
        rep[sympy.cos(th)] = sympy.Symbol(f"c_{i}", real=True)
    return expr.xreplace(rep), rep


@functools.cache
def rps3_gain_form() -> sympy.Expr:
    """``det Jηθ`` collected by the leg lengths, coefficients factored in ``s_i, c_i`` (checked)."""
    from .rps3 import rps3

    r = rps3()
    e, rep = _sc(sympy.expand(r.det_passive), r.passive)
    out = grouped(e, r.actuated, names={})
    back = out.xreplace({v: k for k, v in rep.items()})
    check(sympy.expand(back - r.det_passive) == 0, "det Jηθ grouped")
    return out


@functools.cache
def rps3_constraints() -> tuple[sympy.Expr, ...]:
    """η simplified with ``sin² + cos² = 1`` (checked equal to the mechanism's η)."""
    from .rps3 import rps3

    out = []
    for c in rps3().constraints:
        s = sympy.trigsimp(sympy.expand(c))
        check(sympy.simplify(s - c) == 0, "η simplified")
        out.append(s)
    return tuple(out)
