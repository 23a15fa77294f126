"""3 DOF: the real cubic (eq. 9), Cardan's trigonometric roots (eq. 10), the dual parts and
the pitch formula (eqs. 11–12), and the eigenvectors.

Setting: ĝ of three unit screws, :func:`derivations.metric.unit_screw_metric` (n = 3), in
``hi``, ``cij = cos φij``, ``sij = sin φij``, ``dij`` for i < j (so the paper's ``c31`` is
``c13`` here). The dual characteristic polynomial ``p̂ = det(λ̂I − ĝ)`` is computed with the
dual Faddeev–LeVerrier recursion (:func:`screwsym.dual.charpoly`).

Derived (and checked) here:

* ``p(λ) = λ³ − 3λ² + (3 − S)λ + (S − 2 c12 c13 c23 − 1)``, ``S = c12² + c13² + c23²`` (eq. 9);
* with λ = 1 + μ: ``μ³ − Sμ − 2 c12 c13 c23``; μ = 2√(S/3) cos φ turns it into
  ``2(S/3)^{3/2} cos 3φ − 2 c12 c13 c23``, so
  ``λk = 1 + 2√(S/3) cos((ψ − 2πk)/3)`` with ``cos ψ = 3√3 c12 c13 c23 / S^{3/2}`` (eq. 10);
* ``λ0 = −p0(λ)/p'(λ)`` and ``h = λ0/(2λ) = N(λ)/(λ p'(λ))`` with ``N = −p0/2 =
  H λ² + N1 λ + N0`` (eqs. 11–12), ``H = h1 + h2 + h3``,
  ``N1 = −2H + c12²(h1 + h2) + c13²(h1 + h3) + c23²(h2 + h3) − Σ cij dij sij`` and ``N0``
  derived below (MATH.md's form);
* eigenvectors: the columns of adj(λI − g); the third is
  ``(c12 c23 + c13(λ − 1), c12 c13 + c23(λ − 1), (λ − 1)² − c12²)``.

What the printed (OCR'd) eqs. (10)–(12) get wrong is established in :mod:`derivations.printed`
(each finding tested in ``tests/test_documents.py``): eq. (10)'s pair ``cos φ = c12 c23 c31``,
``sin φ = √(S³/27 − c12²c23²c31²)`` is not normalised, so read literally (φ from the cosine alone)
it gives wrong roots, while read as the direction of the pair (common factor ``(S/3)^{3/2}``) it is
Cardan's ψ and the roots are exact — that reading is tested, and the missing normalisation may be
an OCR loss; eq. (12)'s ``a0`` has the H-term ``H(S − 4c12c23c31)``, which differs from the derived
one by ``H(S − 2)``; ``a2`` and ``a0`` are at the scale of p0 while ``a1`` and eq. (11)'s
denominator ``λp'`` fit p0/2, so eq. (11) as printed gives 2h; ``a1`` lacks the distance terms
``−Σ cij dij sij`` (the OCR shows it linear in the cosines, but only the reading with squares,
``H(2 − S) + h1c23² + h2c31² + h3c12²``, fits the derivation, so the linear look is taken as an OCR
loss, not a claim of the print); and the eigenvector is printed with its first two components
swapped and ``(1 + λi)`` where the adjugate has ``(λi − 1)`` (``paper_eigenvector_residual`` below
is far from 0).
"""

from __future__ import annotations

import functools
import random
from dataclasses import dataclass

import numpy as np
import sympy

from screwsym.dual import Dual, charpoly

from . import check
from .metric import unit_screw_metric


@dataclass(frozen=True)
class ThreeDof:
    """The 3-DOF results (see the module docstring)."""

    lam: sympy.Symbol
    S: sympy.Expr
    charpoly_real: sympy.Expr
    charpoly_dual: sympy.Expr
    eq9_holds: bool
    depressed: sympy.Expr
    cos_psi: sympy.Expr
    roots: tuple[sympy.Expr, ...]
    roots_checked: bool
    N: sympy.Expr
    N_coefficients: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    N1_matches_math_md: bool
    pitch: sympy.Expr
    eigenvector: tuple[sympy.Expr, ...]
    eigenvector_checked: bool
    paper_eigenvector_residual: float
    paper_phase_is_cosine_of_roots: bool
    symbols: dict


def _pitches_cs(um):
    c12, c13, c23 = um.cos[(1, 2)], um.cos[(1, 3)], um.cos[(2, 3)]
    return c12, c13, c23


@functools.cache
def three_dof() -> ThreeDof:
    um = unit_screw_metric(3)
    h1, h2, h3 = um.pitches
    c12, c13, c23 = _pitches_cs(um)
    s12, s13, s23 = um.sin[(1, 2)], um.sin[(1, 3)], um.sin[(2, 3)]
    d12, d13, d23 = um.dist[(1, 2)], um.dist[(1, 3)], um.dist[(2, 3)]
    lam = sympy.Symbol("lambda", real=True)
    G = Dual(np.array(um.g.tolist(), dtype=object), np.array(um.g0.tolist(), dtype=object))
    p, p0 = charpoly(G).as_sympy(lam)
    S = c12**2 + c13**2 + c23**2
    eq9 = lam**3 - 3 * lam**2 + (3 - S) * lam + (S - 2 * c12 * c13 * c23 - 1)
    eq9_holds = sympy.expand(p - eq9) == 0
    mu = sympy.Symbol("mu", real=True)
    depressed = sympy.expand(p.subs(lam, 1 + mu))
    check(
        sympy.expand(depressed - (mu**3 - S * mu - 2 * c12 * c13 * c23)) == 0,
        "sympy.expand(depressed - (mu**3 - S * mu - 2 * c12 * c13 * c23)) == 0",
    )
    # Viète: μ = 2√(S/3) cos φ
    phi = sympy.Symbol("phi", real=True)
    Ss = sympy.Symbol("S", positive=True)
    q = sympy.Symbol("q", real=True)
    dep = mu**3 - Ss * mu - q
    viete = sympy.expand(sympy.expand_trig(dep.subs(mu, 2 * sympy.sqrt(Ss / 3) * sympy.cos(phi))))
    target = sympy.expand(sympy.expand_trig(2 * (Ss / 3) ** sympy.Rational(3, 2) * sympy.cos(3 * phi) - q))
    check(sympy.simplify(viete - target) == 0, "sympy.simplify(viete - target) == 0")
    cos_psi = 3 * sympy.sqrt(3) * c12 * c13 * c23 / S ** sympy.Rational(3, 2)
    psi = sympy.acos(cos_psi)
    roots = tuple(1 + 2 * sympy.sqrt(S / 3) * sympy.cos((psi - 2 * sympy.pi * k) / 3) for k in range(3))
    # check the roots (and that the printed phase is not right) at random angles
    rnd = random.Random(3)
    roots_ok = True
    paper_ok = True
    paper_res = 0.0
    for _ in range(4):
        vals = {x: sympy.Rational(rnd.randint(-90, 90), 100) for x in (c12, c13, c23)}
        r_num = sorted(float(sympy.re(sympy.N(r, 30))) for r in sympy.Poly(p.subs(vals), lam).nroots(n=30))
        mine = sorted(float(sympy.N(r.subs(vals), 30)) for r in roots)
        roots_ok &= max(abs(a - b) for a, b in zip(r_num, mine, strict=True)) < 1e-12
        # the printed phase cos φ = c12 c23 c31, used in the same formula
        printed = [
            float(
                sympy.N(
                    (1 + 2 * sympy.sqrt(S / 3) * sympy.cos((sympy.acos(c12 * c13 * c23) - 2 * sympy.pi * k) / 3)).subs(
                        vals
                    ),
                    30,
                )
            )
            for k in range(3)
        ]
        paper_ok &= max(abs(a - b) for a, b in zip(r_num, sorted(printed), strict=True)) < 1e-9
    N = sympy.expand(-p0 / 2)
    Np = sympy.Poly(N, lam)
    N2, N1, N0 = (sympy.expand(Np.coeff_monomial(lam**k)) for k in (2, 1, 0))
    H = h1 + h2 + h3
    check(sympy.expand(N2 - H) == 0, "sympy.expand(N2 - H) == 0")
    N1_md = (
        -2 * H
        + c12**2 * (h1 + h2)
        + c23**2 * (h2 + h3)
        + c13**2 * (h3 + h1)
        - (c12 * d12 * s12 + c13 * d13 * s13 + c23 * d23 * s23)
    )
    n1_ok = sympy.expand(N1 - N1_md) == 0
    dp = sympy.diff(p, lam)
    pitch = N / (lam * dp)
    # λ0 = −p0/p' and h = λ0/(2λ)
    check(sympy.simplify(pitch - (-p0 / dp) / (2 * lam)) == 0, "sympy.simplify(pitch - (-p0 / dp) / (2 * lam)) == 0")
    M = lam * sympy.eye(3) - um.g
    adj = M.adjugate()
    ev = tuple(sympy.expand(adj[i, 2]) for i in range(3))
    ev_ok = sympy.expand(M * sympy.Matrix(ev) - sympy.Matrix([0, 0, p])) == sympy.zeros(3, 1)
    # the printed eigenvector, with (1 + λ) in place of (λ − 1), at one numeric point
    vals = {c12: sympy.Rational(3, 10), c13: sympy.Rational(-1, 5), c23: sympy.Rational(1, 2)}
    lam1 = max(float(sympy.re(r)) for r in sympy.Poly(p.subs(vals), lam).nroots())
    g_num = np.array(um.g.subs(vals).tolist(), dtype=float)
    cc = {k: float(v) for k, v in vals.items()}
    x12, x13, x23 = cc[c12], cc[c13], cc[c23]
    pv = np.array(
        [
            (x12 * x23 + x13 * (1 + lam1)) / ((1 + lam1) ** 2 - x12**2),
            (x12 * x13 + x23 * (1 + lam1)) / ((1 + lam1) ** 2 - x12**2),
            1.0,
        ]
    )
    pv /= np.linalg.norm(pv)
    paper_res = float(np.linalg.norm(g_num @ pv - lam1 * pv))
    return ThreeDof(
        lam=lam,
        S=S,
        charpoly_real=p,
        charpoly_dual=sympy.expand(p0),
        eq9_holds=bool(eq9_holds),
        depressed=depressed,
        cos_psi=cos_psi,
        roots=roots,
        roots_checked=bool(roots_ok),
        N=N,
        N_coefficients=(N2, N1, N0),
        N1_matches_math_md=bool(n1_ok),
        pitch=pitch,
        eigenvector=ev,
        eigenvector_checked=bool(ev_ok),
        paper_eigenvector_residual=paper_res,
        paper_phase_is_cosine_of_roots=bool(paper_ok),
        symbols={
            "h": (h1, h2, h3),
            "c": (c12, c13, c23),
            "s": (s12, s13, s23),
            "d": (d12, d13, d23),
        },
    )
