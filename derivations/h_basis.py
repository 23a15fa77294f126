"""The h-basis (Ball's principal screws) for 2 and 3 DOF: the pencil ``g0 θ = 2h g θ``.

Principal pitches are the stationary values of ``h(θ) = θᵀg0θ / (2θᵀgθ)``, i.e. the
roots of ``det(g0 − 2h g) = 0``.

* 2 DOF, unit screws (:func:`two_dof_pencil`): the quadratic in h and its roots, shown
  equal to the cylindroid's ``½(h1 + h2 + d cot φ) ± ½ csc φ √((h1 − h2)² + d²)``
  (MATH.md section 4); their mean and half-difference are Ball's ``p0`` and ``m``.
* The reduction ``T = T1 T2 T3`` (paper section 2.4, :func:`reduction`): T1 = the
  eigenvectors Q of g, T2 = Λ^(−1/2), so that ``TᵀgT = I``; T3 = the eigenvectors of
  ``C = T2 T1ᵀ g0 T1 T2`` (entries ``qiᵀg0qj / √(λiλj)``), whose eigenvalues are 2h. The
  kernels compute T1 and T3 with the stable eigen-solver.
* Singular g of rank n − 1 (a pure translation z in the system, :func:`rank_deficient`):
  with R the range eigenvectors, Λ their eigenvalues, ``A = Rᵀg0R``, ``b = Rᵀg0z`` and
  ``zᵀg0z = 2 (Jωz)·(Jvz) = 0``. If b ≠ 0 (coupled) the pencil has one finite pitch fewer
  and a ``−∞/+∞`` pair: the finite ones live on ``a ⊥ b``; for n = 3 that is one pitch
  ``h = a0ᵀAa0 / (2 a0ᵀΛa0)`` with ``a0 = (−b2, b1)``, ``θ = R a0 + z c``,
  ``c = (2h bᵀΛa0 − bᵀAa0)/|b|²``. If b = 0, z is an uncoupled ``+∞`` and the finite
  pitches are those of the pencil (A, Λ) on the range. Verified symbolically.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy

from .metric import unit_screw_metric


@dataclass(frozen=True)
class TwoDofPencil:
    h: sympy.Symbol
    pencil: sympy.Expr
    roots: tuple[sympy.Expr, sympy.Expr]
    cylindroid: tuple[sympy.Expr, sympy.Expr]
    matches_cylindroid: bool
    p0: sympy.Expr
    m: sympy.Expr
    named_roots: tuple[sympy.Expr, sympy.Expr] = ()


@functools.cache
def two_dof_pencil() -> TwoDofPencil:
    um = unit_screw_metric(2)
    h1, h2 = um.pitches
    c, s, d = um.cos[(1, 2)], um.sin[(1, 2)], um.dist[(1, 2)]
    h = sympy.Symbol("h", real=True)
    pencil = sympy.expand((um.g0 - 2 * h * um.g).det())
    phi = sympy.Symbol("phi", positive=True)
    on = {c: sympy.cos(phi), s: sympy.sin(phi)}
    roots = sympy.solve(pencil.subs(on), h)
    p0 = (h1 + h2 + d * sympy.cot(phi)) / 2
    m = sympy.sqrt((h1 - h2) ** 2 + d**2) / (2 * sympy.sin(phi))
    cyl = (p0 + m, p0 - m)
    # compare as polynomials: (h − ha)(h − hb) has the same roots as the pencil
    lead = sympy.Poly(pencil.subs(on), h).LC()
    prod = sympy.expand(lead * (h - cyl[0]) * (h - cyl[1]))
    ok = sympy.simplify(sympy.expand_trig(prod - pencil.subs(on)).rewrite(sympy.cos)) == 0
    if not ok:  # fall back to an exact check at rational points of the unit circle
        ok = True
        for t in (sympy.Rational(1, 3), sympy.Rational(2, 7), sympy.Rational(5, 4)):
            cs = {sympy.cos(phi): (1 - t**2) / (1 + t**2), sympy.sin(phi): 2 * t / (1 + t**2)}
            e = (prod - pencil.subs(on)).rewrite(sympy.cos).subs(cs)
            ok &= sympy.simplify(e) == 0
    # the roots in Ball's p0 and m: the quadratic formula for the monic pencil h² + βh + γ is
    # −β/2 ± √(β²/4 − γ); −β/2 is p0 and β²/4 − γ is m² (checked at rational points of the circle)
    mon = sympy.Poly(pencil.subs(on), h).monic()
    beta, gamma = mon.coeff_monomial(h), mon.coeff_monomial(1)
    for t in (sympy.Rational(1, 3), sympy.Rational(2, 7), sympy.Rational(5, 4)):
        cs = {sympy.cos(phi): (1 - t**2) / (1 + t**2), sympy.sin(phi): 2 * t / (1 + t**2)}
        cs |= {sympy.cot(phi): cs[sympy.cos(phi)] / cs[sympy.sin(phi)]}
        ok &= sympy.simplify((-beta / 2 - p0).subs(cs)) == 0
        ok &= sympy.simplify((beta**2 / 4 - gamma - m**2).subs(cs)) == 0
    B, G = sympy.symbols("beta gamma", real=True)
    P0, M = sympy.Symbol("p_0", real=True), sympy.Symbol("m", positive=True)
    formula = sympy.solve(h**2 + B * h + G, h)
    named = tuple(
        sorted((sympy.simplify(r.subs({B: -2 * P0, G: P0**2 - M**2})) for r in formula), key=sympy.default_sort_key)
    )
    return TwoDofPencil(h, pencil, tuple(roots), cyl, bool(ok), p0, m, named)


@dataclass(frozen=True)
class ThreeDofPencil:
    """``det(g0 − 2h g)`` for three unit screws: a cubic in h whose roots are the principal pitches.

    Attributes:
        h: the symbol h.
        coefficients: ``(c3, c2, c1, c0)`` of ``c3 h³ + c2 h² + c1 h + c0``; ``c3 = −8 det g``.
        leading_is_det: ``c3 = −8 det g`` (checked).
    """

    h: sympy.Symbol
    coefficients: tuple[sympy.Expr, ...]
    leading_is_det: bool


@functools.cache
def three_dof_pencil() -> ThreeDofPencil:
    um = unit_screw_metric(3)
    h = sympy.Symbol("h", real=True)
    P = sympy.Poly(sympy.expand((um.g0 - 2 * h * um.g).det()), h)
    coeffs = tuple(sympy.expand(P.coeff_monomial(h**k)) for k in (3, 2, 1, 0))
    ok = sympy.expand(coeffs[0] + 8 * um.g.det()) == 0
    return ThreeDofPencil(h, coeffs, bool(ok))


@dataclass(frozen=True)
class Reduction:
    """``C = T2 T1ᵀ g0 T1 T2`` entries in the symbols of the eigen-decomposition of g.

    Attributes:
        n: size.
        C: n × n matrix in ``q{row}{col}`` (T1), ``l{k}`` (Λ) and ``gd{i}{j}`` (g0).
        theta: ``T1 T2 y`` in the eigenvector symbols ``y{row}{col}`` of C (column k).
    """

    n: int
    C: sympy.Matrix
    theta: sympy.Matrix


@functools.cache
def reduction(n: int) -> Reduction:
    Q = sympy.Matrix(n, n, lambda i, j: sympy.Symbol(f"q{i}{j}", real=True))
    lam = [sympy.Symbol(f"l{k}", positive=True) for k in range(n)]
    G0 = sympy.Matrix(n, n, lambda i, j: sympy.Symbol(f"gd{min(i, j)}{max(i, j)}", real=True))
    T2 = sympy.diag(*[1 / sympy.sqrt(x) for x in lam])
    C = (T2 * Q.T * G0 * Q * T2).applyfunc(sympy.expand)
    Y = sympy.Matrix(n, n, lambda i, j: sympy.Symbol(f"y{i}{j}", real=True))
    return Reduction(n, C, (Q * T2 * Y).applyfunc(sympy.expand))


@dataclass(frozen=True)
class RankDeficient:
    """Rank n − 1 (n = 3): the finite pitch, its θ, and the symbolic check."""

    pitch: sympy.Expr
    theta: sympy.Matrix
    checked: bool
    g: sympy.Matrix = None
    g0: sympy.Matrix = None


@functools.cache
def rank_deficient() -> RankDeficient:
    """n = 3 in the eigenbasis of g: g = diag(λ1, λ2, 0), g0 = [[A, b], [bᵀ, 0]]."""
    l1, l2 = sympy.symbols("l1 l2", positive=True)
    a11, a12, a22, b1, b2 = sympy.symbols("a11 a12 a22 b1 b2", real=True)
    g = sympy.diag(l1, l2, 0)
    g0 = sympy.Matrix([[a11, a12, b1], [a12, a22, b2], [b1, b2, 0]])
    A = g0[:2, :2]
    b = g0[:2, 2]
    Lam = g[:2, :2]
    a0 = sympy.Matrix([-b2, b1])
    h = (a0.T * A * a0)[0] / (2 * (a0.T * Lam * a0)[0])
    c = (2 * h * (b.T * Lam * a0)[0] - (b.T * A * a0)[0]) / (b.T * b)[0]
    x = sympy.Matrix([a0[0], a0[1], c])
    res = ((g0 - 2 * h * g) * x).applyfunc(lambda e: sympy.simplify(sympy.together(e)))
    # and the pencil has degree 1 in h: one finite root
    deg = sympy.Poly(sympy.expand((g0 - 2 * sympy.Symbol("t") * g).det()), sympy.Symbol("t")).degree()
    return RankDeficient(sympy.simplify(h), x, bool(res == sympy.zeros(3, 1) and deg == 1), g, g0)


@dataclass(frozen=True)
class NamedReduction:
    """``C = T2 T1ᵀ g0 T1 T2`` with T1 = [q1 … qn] (the unit eigenvectors of g as matrix symbols) and
    T2 = diag(λi^(−1/2)): the entries ``qiᵀ g0 qj / √(λiλj)`` by block multiplication, checked
    equal to :func:`reduction`'s expanded C at random numbers."""

    C: sympy.Matrix
    checked: bool
    T2: sympy.Matrix = None
    normalised: sympy.Matrix = None


@functools.cache
def named_reduction(n: int = 3) -> NamedReduction:
    import random

    q = [sympy.MatrixSymbol(f"q_{i + 1}", n, 1) for i in range(n)]
    G0 = sympy.MatrixSymbol("g_0", n, n)
    lam = sympy.symbols(f"lambda_1:{n + 1}", positive=True)
    T1 = sympy.BlockMatrix([q])
    inner = sympy.block_collapse(T1.T * G0 * T1)
    t2 = [1 / sympy.sqrt(x) for x in lam]
    C = sympy.Matrix(n, n, lambda i, j: t2[i] * inner.blocks[i, j] * t2[j])
    r = reduction(n)
    rnd = random.Random(24)
    ok = True
    for _ in range(2):
        Qv = sympy.Matrix(n, n, lambda i, j: sympy.Rational(rnd.randint(-9, 9), 7))
        Gv = sympy.Matrix(n, n, lambda i, j: sympy.Rational(rnd.randint(-9, 9), 5))
        Gv = Gv + Gv.T
        lv = [sympy.Rational(rnd.randint(1, 9), 4) for _ in range(n)]
        sub = {sympy.Symbol(f"q{i}{j}", real=True): Qv[i, j] for i in range(n) for j in range(n)}
        sub |= {sympy.Symbol(f"gd{i}{j}", real=True): Gv[i, j] for i in range(n) for j in range(i, n)}
        sub |= {sympy.Symbol(f"l{k}", positive=True): lv[k] for k in range(n)}
        msub = {q[k]: Qv[:, k] for k in range(n)} | {G0: Gv} | dict(zip(lam, lv, strict=True))
        mine = sympy.Matrix(C.xreplace(msub).applyfunc(lambda e: sympy.Matrix(e.doit())[0, 0] if e.is_Matrix else e))
        mine = mine.applyfunc(lambda e: sympy.sympify(e.doit()))
        mine = mine.applyfunc(lambda e: e[0, 0] if hasattr(e, "shape") else e)
        ok &= (mine - r.C.xreplace(sub)).applyfunc(sympy.nsimplify) == sympy.zeros(n, n)
    # T2 turns g = T1 Λ T1ᵀ into the identity: T2 T1ᵀ g T1 T2 = T2 Λ T2
    T2 = sympy.diag(*t2)
    normalised = T2 * sympy.diag(*lam) * T2
    ok &= normalised == sympy.eye(n)
    return NamedReduction(C, bool(ok), T2, normalised)
