"""The documents' readable forms (issue 26's readability list): collected, factored or named
regroupings of derived results, each built here and checked equal to the result it presents.

Nothing here changes a derived result: every form is compared with the expression the
derivation returns (``expand``/``cancel`` of the difference is 0, or a trigonometric identity
checked in the half angle), and a failed check raises :class:`derivations.DerivationError`.
The forms are unevaluated SymPy expressions so that they print in the order they were built
(``sympy.latex(..., order="none")``).

* 2 DOF (:func:`two_dof_forms`): ``p``, ``p0`` collected, the dual roots as
  ``(1 ± c) + ε((1 ± c)(h1 + h2) ∓ d s)`` and in eq. (7)'s half-angle form, the principal
  pitches ``h*`` as ``½(h1 + h2 ∓ d s/(1 ± c))`` and as eq. (8).
* 3 DOF (:func:`three_dof_forms`): one radical ``√(S/3)`` for Viète's substitution, the roots
  and ψ; the pitch's denominator ordered; the assumed reading of eq. (11).
* h-basis (:func:`pencil_forms`): the 2-DOF pencil as ``4(h1 − h)(h2 − h) − (m12 − 2hc)²`` and
  collected in h; the 3-DOF coefficients in the off-diagonal entries ``m_ij`` of g0; the
  rank-deficient eigenvector with its last entry named.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy

from . import check

A = functools.partial(sympy.Add, evaluate=False)
M = functools.partial(sympy.Mul, evaluate=False)
EPS = sympy.Symbol(r"\varepsilon")


def _same(a, b) -> bool:
    return sympy.expand(sympy.cancel(sympy.together(a - b))) == 0


# ----------------------------------------------------------------------------------------- 2 DOF


@dataclass(frozen=True)
class TwoDofForms:
    """The 2-DOF results collected (each checked equal to :func:`derivations.one_two_dof.two_dof`'s).

    Attributes:
        p: ``λ² − 2λ + 1 − c²``; p_factored: ``(λ − 1 − c)(λ − 1 + c)``.
        p0: ``−2(h1 + h2)λ + 2(1 − c²)(h1 + h2) + 2cds``.
        dual_roots: ``λ̂k`` as ``(1 ± c) + ε((1 ± c)(h1 + h2) ∓ ds)``.
        eq7: the same as eq. (7): ``2cos²(φ/2)(1 + ε(h1 + h2 − d tan(φ/2)))`` and
            ``2sin²(φ/2)(1 + ε(h1 + h2 + d cot(φ/2)))`` (checked as an identity in φ).
        pitches: ``h*k = (h1 + h2)/2 ∓ ds/(2(1 ± c))``; half_angle: eq. (8), ``½(h1 + h2 − d tan(φ/2))``
            and ``½(h1 + h2 + d cot(φ/2))``.
        phi: the angle symbol of eq7 and half_angle (φ, named varphi as the documents print it).
    """

    p: sympy.Expr
    p_factored: sympy.Expr
    p0: sympy.Expr
    dual_roots: tuple[sympy.Expr, sympy.Expr]
    eq7: tuple[sympy.Expr, sympy.Expr]
    pitches: tuple[sympy.Expr, sympy.Expr]
    half_angle: tuple[sympy.Expr, sympy.Expr]
    phi: sympy.Symbol


@functools.cache
def two_dof_forms() -> TwoDofForms:
    from .one_two_dof import two_dof

    t = two_dof()
    lam = t.lam
    h1, h2, c, s, d, phi = (t.symbols[k] for k in ("h1", "h2", "c", "s", "d", "phi"))
    H = A(h1, h2)
    p = A(lam**2, -2 * lam, 1, -(c**2))
    check(_same(p, t.charpoly_real), "p collected")
    p_factored = M(A(lam, -1, -c), A(lam, -1, c))
    check(_same(p_factored, t.charpoly_real), "p factored")
    p0 = A(M(-2, H, lam), M(2, A(1, -(c**2)), H), M(2, c, d, s))
    check(_same(p0, t.charpoly_dual), "p0 collected")
    roots = []
    for sign, (re, du) in zip((1, -1), t.eigenvalues, strict=True):
        one = A(1, sign * c) if sign > 0 else A(1, -c)
        form = A(1, sign * c, M(EPS, A(M(one, H), -sign * d * s)))
        check(_same(one, re) and _same(form.subs(EPS, 0), re), "λ̂ real part")
        check(_same(sympy.expand(form).coeff(EPS), du), "λ̂ dual part collected")
        roots.append(form)
    varphi = sympy.Symbol("varphi", real=True)  # the documents' angle symbol (built in: no re-evaluation)
    half = varphi / 2
    eq7 = (
        M(2, sympy.cos(half) ** 2, A(1, M(EPS, A(h1, h2, -d * sympy.tan(half))))),
        M(2, sympy.sin(half) ** 2, A(1, M(EPS, A(h1, h2, d * sympy.cot(half))))),
    )
    x = sympy.Symbol("x", real=True)
    on = {c: sympy.cos(phi), s: sympy.sin(phi)}

    def identity(a, b):  # an identity in φ, checked in the half angle x = φ/2
        return sympy.simplify(sympy.expand_trig((a - b).subs(on).subs(phi, 2 * x))) == 0

    for form, (re, du) in zip(eq7, t.eigenvalues, strict=True):
        e = sympy.expand(form.subs(varphi, phi))
        check(identity(e.coeff(EPS, 0), re) and identity(e.coeff(EPS, 1), du), "eq. (7)'s form")
    pitches = (
        A(M(sympy.Rational(1, 2), H), -M(d, s, sympy.Pow(M(2, A(1, c)), -1, evaluate=False))),
        A(M(sympy.Rational(1, 2), H), M(d, s, sympy.Pow(M(2, A(1, -c)), -1, evaluate=False))),
    )
    for a, b in zip(pitches, t.pitches, strict=True):
        check(_same(a, b), "h* collected")
    half_angle = (
        M(sympy.Rational(1, 2), A(h1, h2, -d * sympy.tan(half))),
        M(sympy.Rational(1, 2), A(h1, h2, d * sympy.cot(half))),
    )
    for a, b in zip(half_angle, t.half_angle, strict=True):
        check(sympy.simplify(sympy.expand(a.subs(varphi, phi)) - b) == 0, "eq. (8)'s form")
    return TwoDofForms(p, p_factored, p0, tuple(roots), eq7, pitches, half_angle, varphi)


# ----------------------------------------------------------------------------------------- 3 DOF


@dataclass(frozen=True)
class ThreeDofReadable:
    """3-DOF displays with one radical ``√(S/3)`` and ordered sums (each checked).

    Attributes:
        viete_mu: ``μ = 2√(S/3) cos(ψ/3)``; viete_cubic: ``2κ cos ψ − 2c12c13c23``.
        psi: ``arccos(c12c13c23 / κ)``.
        root: ``λ_{k+1} = 1 + 2√(S/3) cos((ψ − 2πk)/3)`` for the integer symbol ``k`` (k = 0, 1, 2).
        k: the symbol k.
        pitch: ``(N2λ² + N1λ + N0)/(λ(3λ² − 6λ + 3 − S))`` in the symbols N2, N1, N0.
        eq11: the reading of eq. (11) assumed: ``−(a2λ² + a1λ + a0)/(3λ³ − 6λ² + (3 − S)λ)``.
        kappa: ``(S/3)^{3/2}``, named by the symbol kappa_symbol (κ).
        a_symbols, n_symbols: ``(a2, a1, a0)`` and ``(N2, N1, N0)``.
        eq11_p0_scale_is_2h, eq11_half_scale_is_h: eq. (11) with ``a_k = q_k`` (p0's coefficients) is
            2h identically, with ``a_k = q_k/2`` it is h (both checked symbolically).
    """

    viete_mu: sympy.Expr
    viete_cubic: sympy.Expr
    psi: sympy.Expr
    root: sympy.Expr
    k: sympy.Symbol
    pitch: sympy.Expr
    eq11: sympy.Expr
    kappa: sympy.Expr
    kappa_symbol: sympy.Symbol
    a_symbols: tuple[sympy.Symbol, ...]
    n_symbols: tuple[sympy.Symbol, ...]
    eq11_p0_scale_is_2h: bool
    eq11_half_scale_is_h: bool


@functools.cache
def three_dof_readable() -> ThreeDofReadable:
    from .presentation import PSI, S, three_dof_forms
    from .three_dof import three_dof

    t = three_dof()
    fm = three_dof_forms()
    lam = t.lam
    c12, c13, c23 = t.symbols["c"]
    names = {S: fm.S_def}
    third = sympy.UnevaluatedExpr(S / 3)
    root3 = sympy.sqrt(third)
    viete_mu = M(2, root3, sympy.cos(PSI / 3))
    check(sympy.simplify(viete_mu.doit() - fm.viete_mu) == 0, "μ in √(S/3)")
    kappa = sympy.Pow(third, sympy.Rational(3, 2), evaluate=False)
    K = sympy.Symbol("kappa", positive=True)
    kv = {K: (S / 3) ** sympy.Rational(3, 2)}
    viete_cubic = A(M(2, K, sympy.cos(PSI)), -2 * c12 * c13 * c23)
    check(sympy.simplify(viete_cubic.subs(kv) - fm.viete_cubic) == 0, "Viète's cubic in κ")
    psi = sympy.acos(c12 * c13 * c23 / K)
    check(sympy.simplify(sympy.cos(psi).subs(kv) - fm.cos_psi) == 0, "ψ in κ")
    k = sympy.Symbol("k", integer=True)
    root = A(1, M(2, root3, sympy.cos((PSI - 2 * sympy.pi * k) / 3, evaluate=False)))
    for j, r in enumerate(fm.roots):  # the one form at k = 0, 1, 2 is each of the checked roots
        check(sympy.simplify((root.doit().subs(k, j) - r.doit()).subs(names)) == 0, f"root k = {j}")
    N = sympy.symbols("N_2 N_1 N_0")
    a = sympy.symbols("a_2 a_1 a_0")
    dp = sympy.diff(fm.p, lam)
    den = A(3 * lam**2, -6 * lam, 3, -S)
    check(_same(den, dp), "p' ordered")
    pitch = M(A(N[0] * lam**2, N[1] * lam, N[2]), sympy.Pow(M(lam, den), -1, evaluate=False))
    old = A(*[n * lam ** (2 - i) for i, n in enumerate(N)]) / (lam * dp)
    check(_same(pitch, old), "h ordered")
    eq11 = M(-1, A(a[0] * lam**2, a[1] * lam, a[2]), sympy.Pow(A(3 * lam**3, -6 * lam**2, M(A(3, -S), lam)), -1))
    check(_same(eq11, -A(*[x * lam ** (2 - i) for i, x in enumerate(a)]) / (lam * dp)), "eq. (11)'s denominator is λp'")
    # eq. (11) with its coefficients at the scale of p0 (a_k = q_k) and at half of it (a_k = q_k/2)
    P0 = sympy.Poly(t.charpoly_dual, lam)
    q = [P0.coeff_monomial(lam**j) for j in (2, 1, 0)]
    at = {S: fm.S_def}
    twice = sympy.simplify(eq11.doit().subs(dict(zip(a, q, strict=True))).subs(at) - 2 * t.pitch) == 0
    once = sympy.simplify(eq11.doit().subs({x: y / 2 for x, y in zip(a, q, strict=True)}).subs(at) - t.pitch) == 0
    check(twice and once, "eq. (11) at the scale of p0 is 2h, at half of it h")
    return ThreeDofReadable(viete_mu, viete_cubic, psi, root, k, pitch, eq11, kappa, K, a, N, twice, once)


# --------------------------------------------------------------------------------------- h-basis


@dataclass(frozen=True)
class PencilForms:
    """The h-basis displays regrouped (each checked equal to :mod:`derivations.h_basis`'s).

    Attributes:
        two_factored: ``4(h1 − h)(h2 − h) − (m − 2hc)²`` with ``m = c(h1 + h2) − ds``.
        two_collected: ``4(1 − c²)h² − 4((1 − c²)(h1 + h2) − cds)h + 4h1h2 − m²``.
        m12: the symbol m_12 and its value (two_m).
        m: the symbols ``m_12, m_13, m_23``; m_def: ``{m_ij: c_ij(h_i + h_j) − d_ij s_ij}``; m_ij: the
            same in the symbols c_ij, h_i, h_j, d_ij, s_ij (for display).
        three: ``(c3, c2, c1, c0)`` of the 3-DOF pencil in the m_ij, h_i, c_ij (c3, c2 collected).
        theta: the rank-deficient eigenvector ``(−b2, b1, t)`` with its last entry the symbol t;
        t: ``(2h b1b2(l2 − l1) − a12(b1² − b2²) − b1b2(a22 − a11))/(b1² + b2²)`` in the pitch h;
        pitch: ``(a11b2² − 2a12b1b2 + a22b1²)/(2(l1b2² + l2b1²))``.
    """

    two_factored: sympy.Expr
    two_collected: sympy.Expr
    m12: sympy.Symbol
    two_m: sympy.Expr
    m: tuple[sympy.Symbol, ...]
    m_def: dict
    three: tuple[sympy.Expr, ...]
    m_ij: sympy.Expr
    theta: sympy.Matrix
    t_symbol: sympy.Symbol
    t: sympy.Expr
    h_symbol: sympy.Symbol
    pitch: sympy.Expr


def _tidy_sum(e):
    """A sum with its terms by increasing degree, the sign chosen so that the first is positive."""
    if not e.is_Add:
        return 1, e

    def degree(t):
        return sum(sympy.degree_list(t, *t.free_symbols)) if t.free_symbols else 0

    args = sorted(e.args, key=lambda t: (degree(t), str(t)))
    sign = -1 if args[0].could_extract_minus_sign() else 1
    return sign, A(*[sign * t for t in args])


def _collect_terms(expr, gens):
    """``expr`` as an unevaluated sum over the monomials in ``gens`` (by their degree in the last
    generators, then lexicographically), each coefficient's number pulled out and the terms with
    the same number summed: ``8((1 − c23²)h1 + …) − 8((c12 − c13c23)m12 + …)``."""
    P = sympy.Poly(sympy.expand(expr), *gens)
    split = len(gens) // 2
    groups: dict = {}
    for mon, coeff in sorted(P.terms(), key=lambda t: (sum(t[0][split:]), [-e for e in t[0]])):
        m = sympy.Mul(*[g**e for g, e in zip(gens, mon, strict=True)])
        num, rest = sympy.factor_terms(coeff).as_coeff_Mul()
        sign, rest = _tidy_sum(rest)
        groups.setdefault(sign * num, []).append(M(rest, m) if rest != 1 else m)
    terms = [M(num, A(*ms)) if len(ms) > 1 else M(num, ms[0]) for num, ms in groups.items()]
    return A(*[t if t.args[0] != 1 else t.args[1] for t in terms])


@functools.cache
def pencil_forms() -> PencilForms:
    from .h_basis import rank_deficient, three_dof_pencil, two_dof_pencil
    from .metric import unit_screw_metric

    um = unit_screw_metric(2)
    h1, h2 = um.pitches
    c, s, d = um.cos[(1, 2)], um.sin[(1, 2)], um.dist[(1, 2)]
    two = two_dof_pencil()
    h = two.h
    m12 = sympy.Symbol("m_12", real=True)
    m_val = c * (h1 + h2) - d * s
    factored = A(M(4, A(h1, -h), A(h2, -h)), -sympy.Pow(A(m12, -M(2, h, c)), 2, evaluate=False))
    check(_same(factored.subs(m12, m_val), two.pencil), "2-DOF pencil as a 2×2 determinant")
    one_c = A(1, -(c**2))
    collected = A(
        M(4, one_c, h**2),
        M(-4, A(M(one_c, A(h1, h2)), M(c, d, s)), h),
        M(4, h1, h2),
        -sympy.Pow(m12, 2),
    )
    check(_same(collected.subs(m12, m_val), two.pencil), "2-DOF pencil collected")
    # 3 DOF: det(g0 − 2h g) with the off-diagonal entries of g0 named
    um3 = unit_screw_metric(3)
    hs = um3.pitches
    pairs = ((1, 2), (1, 3), (2, 3))
    ms = tuple(sympy.Symbol(f"m_{i}{j}", real=True) for i, j in pairs)
    m_def = {
        mm: um3.cos[p] * (hs[p[0] - 1] + hs[p[1] - 1]) - um3.dist[p] * um3.sin[p]
        for mm, p in zip(ms, pairs, strict=True)
    }
    G0 = sympy.Matrix(3, 3, lambda i, j: 2 * hs[i] if i == j else ms[pairs.index((min(i, j) + 1, max(i, j) + 1))])
    for (i, j), mm in zip(pairs, ms, strict=True):
        check(sympy.expand(um3.g0[i - 1, j - 1] - m_def[mm]) == 0, "m_ij are g0's off-diagonal entries")
    P = sympy.Poly(sympy.expand((G0 - 2 * h * um3.g).det()), h)
    p3 = three_dof_pencil()
    three = []
    for k, old in zip((3, 2, 1, 0), p3.coefficients, strict=True):
        coeff = P.coeff_monomial(h**k)
        form = _collect_terms(coeff, (*hs, *ms)) if k < 3 else M(-8, sympy.Symbol(r"\det g"))
        if k == 3:
            check(sympy.expand(old + 8 * um3.g.det()) == 0, "c3 = −8 det g")
            three.append(form)
            continue
        check(sympy.expand(form.subs(m_def) - old) == 0, f"3-DOF pencil c{k} in m_ij")
        three.append(form)
    # the rank-deficient case: θ's last entry named, in the pitch h
    rd = rank_deficient()
    l1, l2 = sympy.symbols("l1 l2", positive=True)
    a11, a12, a22, b1, b2 = sympy.symbols("a11 a12 a22 b1 b2", real=True)
    hsym, tsym = sympy.Symbol("h", real=True), sympy.Symbol("t", real=True)
    pitch = M(
        A(a11 * b2**2, -2 * a12 * b1 * b2, a22 * b1**2), sympy.Pow(M(2, A(l1 * b2**2, l2 * b1**2)), -1, evaluate=False)
    )
    check(_same(pitch, rd.pitch), "the finite pitch ordered")
    t = M(
        A(M(2, hsym, b1, b2, A(l2, -l1)), -M(a12, A(b1**2, -(b2**2))), -M(b1, b2, A(a22, -a11))),
        sympy.Pow(A(b1**2, b2**2), -1, evaluate=False),
    )
    check(_same(t.subs(hsym, rd.pitch), rd.theta[2]), "θ's last entry in the pitch h")
    theta = sympy.Matrix([-b2, b1, tsym])
    check(all(_same(theta[i], rd.theta[i]) for i in range(2)), "θ's first entries")
    ij = {x: sympy.Symbol(f"{x.name[0]}_{{ij}}", real=True) for x in (c, s, d)}
    ij |= {h1: sympy.Symbol("h_i", real=True), h2: sympy.Symbol("h_j", real=True)}
    m_ij = m_val.xreplace(ij)
    return PencilForms(factored, collected, m12, m_val, ms, m_def, tuple(three), m_ij, theta, tsym, t, hsym, pitch)
