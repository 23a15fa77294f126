"""n DOF: ``p̂(λ̂) = λ̂^(n−3) (λ̂³ − â1 λ̂² + â2 λ̂ − â3)`` (eq. 13), with â2, â3 by Cauchy–Binet.

``âk`` is the sum of the principal k-minors of ĝ = ĴᵀĴ. A principal minor on the joint set
I is ``det(Ĵ_Iᵀ Ĵ_I)``; by the Cauchy–Binet formula (valid over any commutative ring, so
over the dual numbers) it is the sum over k-subsets of Ĵ's three rows of squared k-minors
of Ĵ_I. Hence âk = 0 for k > 3: n − 3 roots are exactly 0 (real and dual parts), and

* ``â1 = Σ <Ĵi, Ĵi>`` (= n + 2ε Σ hi for unit screws),
* ``â2 = Σ_{i<j} <Ĵi × Ĵj, Ĵi × Ĵj>`` (the dual cross product),
* ``â3 = Σ_{i<j<k} det[Ĵi Ĵj Ĵk]²``.

Only â2 and â3 need computing, as the paper says. The factorisation and the Cauchy–Binet
forms are checked exactly (rational arithmetic) on random Jacobians for n = 4, 5, 6, and
symbolically for n = 3 (where â3 = det ĝ).
"""

from __future__ import annotations

import functools
import itertools
import random
from dataclasses import dataclass

import numpy as np
import sympy

from screwsym.codegen import matrix_symbols
from screwsym.dual import Dual, charpoly, cross, det, inner

from . import check


@dataclass(frozen=True)
class NDof:
    """Invariants of ĝ for an n-joint dual Jacobian.

    Attributes:
        checked_n: the n for which the factor λ̂^(n−3) and the forms below were verified.
        a2, a3: functions of a dual Jacobian (Dual 3 × n) giving â2 and â3 by Cauchy–Binet.
        a3_is_det_for_n3: â3 = det ĝ symbolically for a general 3 × 3 dual Jacobian.
    """

    checked_n: tuple[int, ...]
    a2: object
    a3: object
    a3_is_det_for_n3: bool


def invariant_a2(J: Dual) -> Dual:
    """â2 = Σ_{i<j} <Ĵi × Ĵj, Ĵi × Ĵj>."""
    n = J.shape[-1]
    acc = None
    for i, j in itertools.combinations(range(n), 2):
        c = cross(J[:, i], J[:, j])
        t = inner(c, c)
        acc = t if acc is None else acc + t
    return acc


def invariant_a3(J: Dual) -> Dual:
    """â3 = Σ_{i<j<k} det[Ĵi Ĵj Ĵk]² (dual)."""
    n = J.shape[-1]
    acc = None
    for idx in itertools.combinations(range(n), 3):
        d = det(J[:, list(idx)])
        t = d * d
        acc = t if acc is None else acc + t
    return acc


@dataclass(frozen=True)
class ResidualCubicMatrix:
    """The residual cubic's real part is the characteristic polynomial of ``M = Jω Jωᵀ`` (3 × 3).

    By Cauchy–Binet the sums of principal k-minors of ``JωᵀJω`` (n × n) and of ``JωJωᵀ``
    (3 × 3) are the same sums of squared k-minors of Jω: the non-zero eigenvalues of g are
    those of M, and for a unit eigenvector u of M (eigenvalue μ > 0), ``θ = Jωᵀu/√μ`` is a unit
    eigenvector of g. Its dual part is ``λ0 = θᵀg0θ = 2 (Jωθ)·(Jvθ)``. The n-DOF kernels take
    this route: a 3 × 3 eigenproblem whatever n, and the null space of Jω completed from the θ.

    Attributes:
        n: the n checked symbolically.
        M: ``Jω Jωᵀ`` in the symbols ``w{i}{j}``.
        same_charpoly: det(λI − M) equals the real part of the residual cubic (checked).
    """

    n: int
    M: sympy.Matrix
    same_charpoly: bool


@functools.cache
def residual_cubic_matrix(n: int = 4) -> ResidualCubicMatrix:
    Jw = matrix_symbols("w", 3, n)
    M = (Jw * Jw.T).applyfunc(sympy.expand)
    lam = sympy.Symbol("lambda")
    cm = sympy.expand((lam * sympy.eye(3) - M).det())
    J = Dual(np.array(Jw.tolist(), dtype=object), np.zeros((3, n), dtype=object))
    a1 = sum(sympy.expand(Jw[:, j].dot(Jw[:, j])) for j in range(n))
    a2 = sympy.sympify(invariant_a2(J).re)
    a3 = sympy.sympify(invariant_a3(J).re)
    ok = sympy.expand(cm - (lam**3 - a1 * lam**2 + a2 * lam - a3)) == 0
    return ResidualCubicMatrix(n, M, bool(ok))


def _random_rational_jacobian(n: int, rnd: random.Random) -> Dual:
    def r():
        return sympy.Rational(rnd.randint(-9, 9), rnd.randint(1, 5))

    re = np.array([[r() for _ in range(n)] for _ in range(3)], dtype=object)
    du = np.array([[r() for _ in range(n)] for _ in range(3)], dtype=object)
    return Dual(re, du)


@functools.cache
def n_dof(checked: tuple[int, ...] = (4, 5, 6)) -> NDof:
    rnd = random.Random(13)
    for n in checked:
        for _ in range(2):
            J = _random_rational_jacobian(n, rnd)
            G = J.T @ J
            cp = charpoly(G)
            # det(λ̂ I − ĝ) = Σ (−1)^k âk λ̂^(n−k): coefficients beyond k = 3 vanish
            for k in range(4, n + 1):
                check(cp.coeffs[k] == Dual(0, 0), f"â{k} ≠ 0 for n = {n}")
            a2 = cp.coeffs[2]
            a3 = cp.coeffs[3] * (-1)
            check(a2 == invariant_a2(J), "Cauchy–Binet â2")
            check(a3 == invariant_a3(J), "Cauchy–Binet â3")
    Jw = matrix_symbols("w", 3, 3)
    Jv = matrix_symbols("v", 3, 3)
    J = Dual(np.array(Jw.tolist(), dtype=object), np.array(Jv.tolist(), dtype=object))
    d1 = det(J.T @ J).expand()
    d2 = invariant_a3(J).expand()
    ok = d1 == d2
    return NDof(tuple(checked), invariant_a2, invariant_a3, bool(ok))
