"""1 and 2 DOF: the dual characteristic polynomial of ĝ for unit screws, its roots,
eigenvectors and pitches, shown equal to the paper's eqs. (7)–(8).

Setting (MATH.md section 3): ĝ from :func:`derivations.metric.unit_screw_metric`, i.e.
``ĝ11 = 1 + 2εh1``, ``ĝ22 = 1 + 2εh2``, ``ĝ12 = c + ε((h1 + h2)c − d s)`` with
``c = cos φ12``, ``s = sin φ12``, ``d = d12``.

A dual root ``λ̂ = λ + ελ0`` of ``p̂(λ̂) = p(λ) + ε p0(λ)`` satisfies ``p(λ) = 0`` and
``λ0 = −p0(λ)/p'(λ)`` (first-order expansion, ε² = 0); for a unit eigenvector θ of g this
equals ``θᵀ g0 θ`` (checked here symbolically for n = 2, for every root).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import sympy

from screwsym.dual import Dual, charpoly

from .metric import unit_screw_metric


@dataclass(frozen=True)
class OneDof:
    """1 DOF: ``p̂(λ̂) = λ̂ − (1 + 2εh)``; the only principal twist is the input screw, pitch h."""

    lam: sympy.Symbol
    charpoly_real: sympy.Expr
    charpoly_dual: sympy.Expr
    eigenvalue: tuple[sympy.Expr, sympy.Expr]
    pitch: sympy.Expr


@functools.cache
def one_dof() -> OneDof:
    um = unit_screw_metric(1)
    G = Dual(np.array(um.g.tolist(), dtype=object), np.array(um.g0.tolist(), dtype=object))
    lam = sympy.Symbol("lambda", real=True)
    p, p0 = charpoly(G).as_sympy(lam)
    root = sympy.solve(p, lam)[0]
    lam0 = sympy.simplify(-p0.subs(lam, root) / sympy.diff(p, lam).subs(lam, root))
    return OneDof(lam, p, p0, (root, lam0), sympy.simplify(lam0 / (2 * root)))


@dataclass(frozen=True)
class TwoDof:
    """2 DOF results.

    Attributes:
        lam: the symbol λ.
        charpoly_real, charpoly_dual: p(λ) = λ² − 2λ + 1 − c², and p0(λ).
        eigenvalues: ``((λ1, λ01), (λ2, λ02))``, λ1 = 1 + c, λ2 = 1 − c.
        eigenvectors: ``(1, 1)/√2`` and ``(1, −1)/√2``.
        pitches: ``λ0/(2λ)`` in (h1, h2, c, s, d).
        half_angle: the same pitches in the paper's half-angle form (eqs. 7–8), in φ.
        magnitudes: ``|ω| = √λ``: √2 cos(φ/2), √2 sin(φ/2) (eq. 8).
        matches_paper: the derived pitches equal eqs. (7)–(8) identically.
        dual_part_is_quadratic_form: ``−p0/p' = θᵀ g0 θ`` at both roots.
    """

    lam: sympy.Symbol
    charpoly_real: sympy.Expr
    charpoly_dual: sympy.Expr
    eigenvalues: tuple[tuple[sympy.Expr, sympy.Expr], ...]
    eigenvectors: tuple[tuple[sympy.Expr, ...], ...]
    pitches: tuple[sympy.Expr, ...]
    half_angle: tuple[sympy.Expr, ...]
    magnitudes: tuple[sympy.Expr, ...]
    matches_paper: bool
    dual_part_is_quadratic_form: bool
    symbols: dict


@functools.cache
def two_dof() -> TwoDof:
    um = unit_screw_metric(2)
    h1, h2 = um.pitches
    c, s, d = um.cos[(1, 2)], um.sin[(1, 2)], um.dist[(1, 2)]
    G = Dual(np.array(um.g.tolist(), dtype=object), np.array(um.g0.tolist(), dtype=object))
    lam = sympy.Symbol("lambda", real=True)
    p, p0 = charpoly(G).as_sympy(lam)
    roots = sorted(sympy.solve(p, lam), key=lambda r: -sympy.Poly(r, c).coeff_monomial(c))  # 1 + c first
    dp = sympy.diff(p, lam)
    eig = []
    vecs = []
    ok_q = True
    for r in roots:
        lam0 = sympy.simplify(-p0.subs(lam, r) / dp.subs(lam, r))
        M = (um.g - r * sympy.eye(2)).applyfunc(sympy.expand)
        v = M.nullspace()[0]
        v = sympy.simplify(v / sympy.sqrt((v.T * v)[0]))
        quad = sympy.simplify((v.T * um.g0 * v)[0] - lam0)
        ok_q &= quad == 0
        eig.append((sympy.expand(r), lam0))
        vecs.append(tuple(v))
    pitches = tuple(sympy.simplify(l0 / (2 * l)) for l, l0 in eig)
    # the paper's form, eqs. (7)-(8): in the angle φ
    phi = sympy.Symbol("phi", real=True)
    half = (
        (h1 + h2 - d * sympy.tan(phi / 2)) / 2,
        (h1 + h2 + d * sympy.cot(phi / 2)) / 2,
    )
    on_angle = {c: sympy.cos(phi), s: sympy.sin(phi)}
    x = sympy.Symbol("x", real=True)

    def same(a, b):  # identity in φ, checked in the half angle x = φ/2
        return sympy.simplify(sympy.expand_trig((a - b).subs(on_angle).subs(phi, 2 * x))) == 0

    matches = all(same(pi, hi) for pi, hi in zip(pitches, half, strict=True))
    # the dual eigenvalues of eq. (7): 2cos²(φ/2)(1 + ε(h1 + h2 − d tan(φ/2))) and 2sin²(φ/2)(...)
    lam7 = (
        (2 * sympy.cos(phi / 2) ** 2, 2 * sympy.cos(phi / 2) ** 2 * (h1 + h2 - d * sympy.tan(phi / 2))),
        (2 * sympy.sin(phi / 2) ** 2, 2 * sympy.sin(phi / 2) ** 2 * (h1 + h2 + d * sympy.cot(phi / 2))),
    )
    for (l, l0), (a, a0) in zip(eig, lam7, strict=True):
        matches &= same(l, a) and same(l0, a0)
    mags = (sympy.sqrt(2) * sympy.cos(phi / 2), sympy.sqrt(2) * sympy.sin(phi / 2))
    for (l, _), mg in zip(eig, mags, strict=True):
        matches &= same(l, mg**2)
    return TwoDof(
        lam,
        p,
        sympy.expand(p0),
        tuple(eig),
        tuple(vecs),
        pitches,
        half,
        mags,
        bool(matches),
        bool(ok_q),
        {"h1": h1, "h2": h2, "c": c, "s": s, "d": d, "phi": phi},
    )


@dataclass(frozen=True)
class DualRoot:
    """The dual part of a simple root and the pitch, derived for any ``p̂ = p + ε p0``.

    ``p(λ + ελ0) + ε p0(λ + ελ0)`` to first order in ε (Taylor, ε² = 0) is
    ``p(λ) + ε (p0(λ) + p'(λ) λ0)``: at a root of p the ε-part vanishes for ``λ0 = −p0/p'``.
    ``λ̂ = |ω|²(1 + 2εh)`` (eq. 3) gives ``h = λ0/(2λ)``; together ``h = −p0/(2λp')``.

    Attributes:
        lam, lam0: the symbols λ, λ0; p, p0: the functions p(λ), p0(λ).
        dual_part: ``λ0`` solved from the ε-part.
        pitch: ``h`` solved from ``λ + ελ0 = λ(1 + 2εh)``.
        pitch_in_p: ``pitch`` with ``dual_part`` substituted.
    """

    lam: sympy.Symbol
    lam0: sympy.Symbol
    p: sympy.Expr
    p0: sympy.Expr
    dual_part: sympy.Expr
    pitch: sympy.Expr
    pitch_in_p: sympy.Expr


@functools.cache
def dual_root() -> DualRoot:
    lam = sympy.Symbol("lambda", real=True)
    lam0, eps, h = sympy.symbols("lambda_0 epsilon h", real=True)
    p, p0 = sympy.Function("p"), sympy.Function("p_0")
    expansion = sympy.series(p(lam + eps * lam0) + eps * p0(lam + eps * lam0), eps, 0, 2).removeO()
    dual = sympy.expand(expansion.doit()).coeff(eps, 1)
    (l0,) = sympy.solve(dual, lam0)
    (hh,) = sympy.solve(sympy.expand(lam + eps * lam0 - lam * (1 + 2 * eps * h)).coeff(eps, 1), h)
    return DualRoot(lam, lam0, p(lam), p0(lam), l0, hh, hh.subs(lam0, l0))
