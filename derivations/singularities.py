"""Loss-singularity conditions (paper section 4.1, MATH.md section 5) derived symbolically.

* 2 DOF (:func:`two_dof_condition`): the real part of det ĝ for two unit screws is
  ``1 − c12²``; with ``c² + s² = 1`` that is ``sin² φ12`` — the rotational DOF is lost when
  the axes are parallel (and all DOF of the pair collapse to one screw if also d12 = 0).
* 3 DOF (:func:`three_dof_conditions`): one rotational DOF is lost when ``Re â3 = det g =
  1 − S + 2 c12 c13 c23 = 0``, two when also ``Re â2 = 3 − S = 0`` (S = Σ cij²); â2 and â3 come
  from the dual characteristic polynomial of :mod:`derivations.three_dof`, not retyped.
* n DOF (:func:`n_dof_conditions`): with the residual cubic of eq. (13) written
  ``λ̂³ − â1 λ̂² + â2 λ̂ − â3`` (the paper's ``a_{n−3}`` is ±â3, ``a_{n−2}`` is â2), Re â3 is
  the sum of the squares of the 3 × 3 minors of Jω and Re â2 that of its 2 × 2 minors (Cauchy–
  Binet, :mod:`derivations.n_dof`): they vanish exactly when rank Jω < 3, resp. < 2.
* The 3-RPS in its own variables (:func:`rps3_conditions`): its Jω has rank 2 everywhere,
  so Re â3 ≡ 0 and the loss of a rotational DOF is ``Re â2(l, θ) = 0``; its translation is
  ``B = Jv z`` with ``z = Jω,1 × Jω,2`` (rows) spanning null Jω, lost when ``|B|² = 0``; the
  gain condition is ``det Jηθ(l, θ) = 0``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import sympy

from screwsym.codegen import matrix_symbols
from screwsym.dual import Dual

from . import check, n_dof, rps3, three_dof
from .metric import unit_screw_metric


@dataclass(frozen=True)
class TwoDofCondition:
    """``Re det ĝ`` for two unit screws and the condition it reduces to."""

    real_det: sympy.Expr
    condition: sympy.Expr
    cos: sympy.Symbol
    sin: sympy.Symbol


@functools.cache
def two_dof_condition() -> TwoDofCondition:
    um = unit_screw_metric(2)
    c, s = um.cos[(1, 2)], um.sin[(1, 2)]
    real_det = sympy.expand(um.g.det())
    cond = sympy.expand(real_det.subs(c**2, 1 - s**2))
    check(sympy.expand(cond - s**2) == 0, "sympy.expand(cond - s**2) == 0")
    return TwoDofCondition(real_det, cond, c, s)


@dataclass(frozen=True)
class ThreeDofConditions:
    """``Re â3`` (one rotational DOF lost) and ``Re â2`` (two, with â3 = 0), and the dual parts."""

    a2: tuple[sympy.Expr, sympy.Expr]
    a3: tuple[sympy.Expr, sympy.Expr]
    one_lost: sympy.Expr
    two_lost: tuple[sympy.Expr, sympy.Expr]
    symbols: dict


@functools.cache
def three_dof_conditions() -> ThreeDofConditions:
    t = three_dof.three_dof()
    lam = t.lam
    p = sympy.Poly(t.charpoly_real, lam)
    p0 = sympy.Poly(t.charpoly_dual, lam)
    # det(λ̂I − ĝ) = λ̂³ − â1 λ̂² + â2 λ̂ − â3
    a2 = (sympy.expand(p.coeff_monomial(lam)), sympy.expand(p0.coeff_monomial(lam)))
    a3 = (sympy.expand(-p.coeff_monomial(1)), sympy.expand(-p0.coeff_monomial(1)))
    c12, c13, c23 = t.symbols["c"]
    S = c12**2 + c13**2 + c23**2
    check(
        sympy.expand(a3[0] - (1 - S + 2 * c12 * c13 * c23)) == 0,
        "sympy.expand(a3[0] - (1 - S + 2 * c12 * c13 * c23)) == 0",
    )
    check(sympy.expand(a2[0] - (3 - S)) == 0, "sympy.expand(a2[0] - (3 - S)) == 0")
    return ThreeDofConditions(a2, a3, a3[0], (a3[0], a2[0]), t.symbols)


@dataclass(frozen=True)
class NDofConditions:
    """For a symbolic 3 × n Jacobian: Re â2 and Re â3 as sums of squared minors of Jω."""

    n: int
    a2: tuple[sympy.Expr, sympy.Expr]
    a3: tuple[sympy.Expr, sympy.Expr]
    a2_is_sum_of_squares: bool
    a3_is_sum_of_squares: bool


@functools.cache
def n_dof_conditions(n: int = 4) -> NDofConditions:
    Jw = matrix_symbols("w", 3, n)
    Jv = matrix_symbols("v", 3, n)
    J = Dual(np.array(Jw.tolist(), dtype=object), np.array(Jv.tolist(), dtype=object))
    a2 = n_dof.invariant_a2(J).expand()
    a3 = n_dof.invariant_a3(J).expand()
    import itertools

    sq2 = sum(
        Jw.extract([r0, r1], [i, j]).det() ** 2
        for i, j in itertools.combinations(range(n), 2)
        for r0, r1 in itertools.combinations(range(3), 2)
    )
    sq3 = sum(Jw.extract([0, 1, 2], list(c)).det() ** 2 for c in itertools.combinations(range(n), 3))
    ok2 = sympy.expand(sympy.sympify(a2.re) - sq2) == 0
    ok3 = sympy.expand(sympy.sympify(a3.re) - sq3) == 0
    return NDofConditions(
        n, (sympy.sympify(a2.re), sympy.sympify(a2.du)), (sympy.sympify(a3.re), sympy.sympify(a3.du)), ok2, ok3
    )


@dataclass(frozen=True)
class Rps3Conditions:
    """The 3-RPS conditions in (l, θ) (unexpanded SymPy expressions).

    Attributes:
        gain: ``det Jηθ``.
        rotation: ``Re â2`` of ĝ (a rotational DOF is lost where it vanishes).
        translation: ``|B|² = |Jv z|²`` with z = Jω row 1 × row 2.
    """

    actuated: tuple
    passive: tuple
    gain: sympy.Expr
    rotation: sympy.Expr
    translation: sympy.Expr


@functools.cache
def rps3_conditions() -> Rps3Conditions:
    r = rps3.rps3()
    J = r.equivalent
    Jw = sympy.Matrix(J.re.tolist())
    Jv = sympy.Matrix(J.du.tolist())
    rot = sympy.sympify(n_dof.invariant_a2(Dual(J.re, 0 * J.re)).re)
    z = Jw[0, :].T.cross(Jw[1, :].T)
    B = Jv * z
    return Rps3Conditions(r.actuated, r.passive, r.det_passive, rot, (B.T * B)[0])
