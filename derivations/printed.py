"""The paper's printed 3-DOF formulas (eqs. 10–12 and the eigenvector), as read from the OCR'd
print, each compared with the derivation of :mod:`derivations.three_dof`.

These are the only formulas typed in from the paper, and only to show where the print differs:
the documents display them next to the derived forms, and ``tests/test_documents.py`` checks
each finding. Readings of the OCR (the scan loses superscripts, radicals and some letters):

* eq. (10): ``λi = 1 + (2√3/3)√S cos((φ + 2π(i − 1))/3)`` with the pair
  ``cos φ = c12 c23 c31``, ``sin φ = √(S³/27 − c12² c23² c31²)``. Read literally (``cos φ`` alone)
  it is not a cosine and gives wrong roots; read as the direction of the pair — both carry the
  common factor ``(S/3)^{3/2}``, so ``φ = atan2(sin φ, cos φ)`` — it is exactly Cardan's ψ.
* eq. (11): ``hi = −(a2 λi² + a1 λi + a0) / (3λi³ − 6λi² + (3 − S)λi)``; the denominator is
  ``λ p'(λ)``, so the numerator must be ``p0/2`` (``h = −p0/(2λp')``).
* eq. (12): ``a2 = −2H``, ``a1 = H(2 − S) + h1c23² + h2c31² + h3c12²``,
  ``a0 = H(S − 4c12c23c31) + 2d12s12(c23c31 − c12) + 2d31s31(c12c23 − c31) + 2d23s23(c12c31 − c23)``
  (the OCR shows ``a1`` linear in the cosines and no ``sij`` in ``a0``; the squares and the sines
  are read in, since only with them does any term fit the derivation).
* the eigenvector: ``θi = ((c12c31 + c23(1 + λi))/((1 + λi)² − c12²),
  (c12c23 + c31(1 + λi))/((1 + λi)² − c12²), 1)``.
"""

from __future__ import annotations

import functools
import random
from dataclasses import dataclass

import sympy

from . import check
from .three_dof import three_dof


@dataclass(frozen=True)
class PrintedThreeDof:
    """The printed forms and what the derivation says about each.

    Attributes:
        cos_phi, sin_phi: eq. (10)'s printed pair (cos φ, sin φ).
        pair_norm_squared: ``cos²φ + sin²φ`` as printed (``S³/27``, not 1).
        pair_is_scaled_psi: ``(cos φ, sin φ) = (S/3)^{3/2} (cos ψ, sin ψ)`` exactly.
        literal_roots_ok: the literal reading ``φ = arccos(c12c23c31)`` gives roots of eq. (9).
        pair_roots_ok: the pair's direction ``φ = atan2(sin φ, cos φ)`` gives roots of eq. (9).
        a: the printed ``(a2, a1, a0)``; a_named: the same in the symbols H and S, as printed.
        p0_coefficients: the derived ``(p0[λ²], p0[λ], p0[1])``.
        a0_h_defect: derived ``p0[1]`` minus printed ``a0``, distance terms cancelling: ``H(S − 2)``.
        a1_defect: printed ``a1`` minus ``p0[λ]/2``: the distance terms ``−Σ cij dij sij``.
        a2_fits_p0, a0_distance_fits_p0, a1_fits_half_p0: which scale each printed coefficient fits.
        all_p0_gives_2h: ``−p0/(λ p') = 2h`` identically (the a = p0 scale doubles the pitch).
        printed_pitch_error: |h(eq. 11, 12 as printed) − h| at a random point (far from 0).
        corrected_pitch_error: the same with ``a = p0/2`` (0 up to round-off).
        eigenvector: the printed vector (a function of λ).
        eigenvector_residuals: ``|gv − λv|/|v|`` at a root for the printed vector, with only the
            swap fixed, with only (1 + λ) → (λ − 1) fixed, and with both fixed.
    """

    cos_phi: sympy.Expr
    sin_phi: sympy.Expr
    pair_norm_squared: sympy.Expr
    pair_is_scaled_psi: bool
    literal_roots_ok: bool
    pair_roots_ok: bool
    a: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    a_named: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    p0_coefficients: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    a0_h_defect: sympy.Expr
    a1_defect: sympy.Expr
    a2_fits_p0: bool
    a0_distance_fits_p0: bool
    a1_fits_half_p0: bool
    all_p0_gives_2h: bool
    printed_pitch_error: float
    corrected_pitch_error: float
    eigenvector: tuple[sympy.Expr, ...]
    eigenvector_residuals: dict


def _printed_eigenvector(lam, c12, c13, c23, *, swap: bool, shift: int):
    """The printed vector (swap=False, shift=+1 for (1 + λ)); swap/shift=-1 apply the corrections."""
    x = lam + shift if shift == 1 else lam - 1
    den = x**2 - c12**2
    first = (c12 * c13 + c23 * x) / den
    second = (c12 * c23 + c13 * x) / den
    return (second, first, sympy.Integer(1)) if swap else (first, second, sympy.Integer(1))


@functools.cache
def printed_three_dof() -> PrintedThreeDof:
    t = three_dof()
    lam = t.lam
    h1, h2, h3 = t.symbols["h"]
    c12, c13, c23 = t.symbols["c"]
    s12, s13, s23 = t.symbols["s"]
    d12, d13, d23 = t.symbols["d"]
    S = t.S
    H = h1 + h2 + h3
    p = t.charpoly_real
    dp = sympy.diff(p, lam)
    # eq. (10)
    cos_phi = c12 * c23 * c13
    sin_phi = sympy.sqrt(S**3 / 27 - c12**2 * c23**2 * c13**2)
    norm2 = sympy.expand(cos_phi**2 + sin_phi**2)
    # the pair over the common factor (S/3)^{3/2} is (cos ψ, sin ψ): checked in S > 0 and q = c12 c13 c23
    Ss, q = sympy.Symbol("S", positive=True), sympy.Symbol("q", real=True)
    k3 = (Ss / 3) ** sympy.Rational(3, 2)
    cpsi = 3 * sympy.sqrt(3) * q / Ss ** sympy.Rational(3, 2)
    check(sympy.simplify(t.cos_psi - cpsi.subs(Ss, S).subs(q, c12 * c13 * c23)) == 0, "cos ψ in (S, q)")
    scaled = sympy.simplify(q / k3 - cpsi) == 0 and sympy.simplify((Ss**3 / 27 - q**2) / k3**2 - (1 - cpsi**2)) == 0
    rnd = random.Random(10)
    literal_ok = pair_ok = True
    for _ in range(4):
        vals = {x: sympy.Rational(rnd.randint(-90, 90), 100) for x in (c12, c13, c23)}
        ref = sorted(float(sympy.re(r)) for r in sympy.Poly(p.subs(vals), lam).nroots(n=30))
        Sv = S.subs(vals)
        for phi, flag in (
            (sympy.acos(cos_phi.subs(vals)), "literal"),
            (sympy.atan2(sin_phi.subs(vals), cos_phi.subs(vals)), "pair"),
        ):
            got = sorted(
                float(sympy.N(1 + 2 * sympy.sqrt(3) / 3 * sympy.sqrt(Sv) * sympy.cos((phi + 2 * sympy.pi * i) / 3), 30))
                for i in range(3)
            )
            ok = max(abs(a - b) for a, b in zip(ref, got, strict=True)) < 1e-12
            if flag == "literal":
                literal_ok &= ok
            else:
                pair_ok &= ok
    # eqs. (11)-(12)
    a2 = -2 * H
    a1 = H * (2 - S) + h1 * c23**2 + h2 * c13**2 + h3 * c12**2
    a0 = (
        H * (S - 4 * c12 * c23 * c13)
        + 2 * d12 * s12 * (c23 * c13 - c12)
        + 2 * d13 * s13 * (c12 * c23 - c13)
        + 2 * d23 * s23 * (c12 * c13 - c23)
    )
    # the same printed coefficients in the invariants H and S as symbols (for display, as printed)
    from .presentation import H as Hs
    from .presentation import S as Ss_

    a_named = (
        -2 * Hs,
        Hs * (2 - Ss_) + h1 * c23**2 + h2 * c13**2 + h3 * c12**2,
        Hs * (Ss_ - 4 * c12 * c23 * c13)
        + 2 * d12 * s12 * (c23 * c13 - c12)
        + 2 * d13 * s13 * (c12 * c23 - c13)
        + 2 * d23 * s23 * (c12 * c13 - c23),
    )
    for x, y in zip(a_named, (a2, a1, a0), strict=True):
        check(sympy.expand(x.subs({Hs: H, Ss_: S}) - y) == 0, "printed a_k in H, S")
    P0 = sympy.Poly(t.charpoly_dual, lam)
    q2, q1, q0 = (sympy.expand(P0.coeff_monomial(lam**k)) for k in (2, 1, 0))
    dist = {d12: 0, d13: 0, d23: 0}
    a0_h_defect = sympy.factor(sympy.expand(q0 - a0))
    a1_defect = sympy.expand(a1 - q1 / 2)
    a2_fits_p0 = sympy.expand(a2 - q2) == 0
    a0_dist_fits = sympy.expand((q0 - q0.subs(dist)) - (a0 - a0.subs(dist))) == 0
    a1_fits_half = sympy.expand(a1 - (q1 / 2).subs(dist)) == 0
    two_h = sympy.simplify(-t.charpoly_dual / (lam * dp) - 2 * t.pitch) == 0
    # eq. (11) as printed vs the pitch, at a random point (λ a root of eq. 9)
    vals = {
        c12: sympy.Rational(3, 10),
        c13: sympy.Rational(-1, 5),
        c23: sympy.Rational(1, 2),
        s12: sympy.sqrt(1 - sympy.Rational(9, 100)),
        s13: sympy.sqrt(1 - sympy.Rational(1, 25)),
        s23: sympy.sqrt(1 - sympy.Rational(1, 4)),
        h1: sympy.Rational(1, 5),
        h2: sympy.Rational(-2, 5),
        h3: sympy.Rational(7, 10),
        d12: sympy.Rational(1, 2),
        d13: sympy.Rational(-3, 10),
        d23: sympy.Rational(4, 5),
    }
    lam1 = max(sympy.re(r) for r in sympy.Poly(p.subs(vals), lam).nroots(n=30))

    def at(e):
        return complex(sympy.N(e.subs(vals).subs(lam, lam1), 30)).real

    h_true = at(t.pitch)
    h_print = at(-(a2 * lam**2 + a1 * lam + a0) / (lam * dp))
    h_fixed = at(-(q2 / 2 * lam**2 + q1 / 2 * lam + q0 / 2) / (lam * dp))
    # the eigenvector
    from .metric import unit_screw_metric

    g = unit_screw_metric(3).g.subs(vals)
    res = {}
    for name, swap, shift in (
        ("printed", False, 1),
        ("swap fixed", True, 1),
        ("sign fixed", False, -1),
        ("both", True, -1),
    ):
        v = sympy.Matrix(_printed_eigenvector(lam, c12, c13, c23, swap=swap, shift=shift)).subs(vals).subs(lam, lam1)
        v = v.evalf(30)
        res[name] = float(sympy.N((g * v - lam1 * v).norm() / v.norm(), 30))
    check(res["both"] < 1e-20, "the corrected printed eigenvector is an eigenvector")
    return PrintedThreeDof(
        cos_phi=cos_phi,
        sin_phi=sin_phi,
        pair_norm_squared=norm2,
        pair_is_scaled_psi=bool(scaled),
        literal_roots_ok=bool(literal_ok),
        pair_roots_ok=bool(pair_ok),
        a=(a2, a1, a0),
        a_named=a_named,
        p0_coefficients=(q2, q1, q0),
        a0_h_defect=a0_h_defect,
        a1_defect=a1_defect,
        a2_fits_p0=bool(a2_fits_p0),
        a0_distance_fits_p0=bool(a0_dist_fits),
        a1_fits_half_p0=bool(a1_fits_half),
        all_p0_gives_2h=bool(two_h),
        printed_pitch_error=abs(h_print - h_true),
        corrected_pitch_error=abs(h_fixed - h_true),
        eigenvector=_printed_eigenvector(lam, c12, c13, c23, swap=False, shift=1),
        eigenvector_residuals=res,
    )


# --------------------------------------------------------------------------- the 3-RPS table (section 5)

#: The paper's table for the 3-RPS at l = (1, 2/3, 3/4) (MATH.md section 6), as printed: λ̂1 and the
#: first principal twist V1 = ω + ε v, and its pitch.
PRINTED_RPS3_L = (1.0, 2.0 / 3.0, 3.0 / 4.0)
PRINTED_RPS3_LAMBDA1 = (3.92612, -0.91996)
PRINTED_RPS3_V1 = ((1.61698, -1.11205, 0.27354), (0.59693, 1.14580, -0.55239))
PRINTED_RPS3_H1 = -0.117159


@dataclass(frozen=True)
class PrintedRps3:
    """The printed V1 against the float 3-RPS model (eq. 16 from screwsym.mechanisms, eigenvector of
    g by NumPy), and against the print's own λ0 = 2 ω·v and pitch h = ω·v / ω·ω.

    Attributes:
        printed, computed: V1 as ``(ω, v)`` (the computed one with the sign of the printed ω).
        misprinted: the entries ``(part, index)`` whose printed value differs from the computed one
            by more than the print's rounding (half a unit in the fifth decimal).
        corrected: the printed V1 with those entries rounded from the computed values.
        lambda0, pitch: ``{"printed": …, "corrected": …}``: 2 ω·v and ω·v / ω·ω of each V1.
    """

    printed: tuple
    computed: tuple
    misprinted: tuple
    corrected: tuple
    lambda0: dict
    pitch: dict


@functools.cache
def printed_rps3() -> PrintedRps3:
    import numpy as np

    from screwsym.mechanisms import get

    m = get("3rps")
    l = list(PRINTED_RPS3_L)
    phi = m.solve_passive(l).phi
    J = m.jacobian(l, phi)
    w, V = np.linalg.eigh(J.re.T @ J.re)
    th = V[:, np.argmax(w)]
    om, v = J.re @ th, J.du @ th
    if om @ np.array(PRINTED_RPS3_V1[0]) < 0:
        om, v = -om, -v
    computed = (tuple(float(x) for x in om), tuple(float(x) for x in v))
    bad = tuple(
        (part, i)
        for part in (0, 1)
        for i in range(3)
        if abs(PRINTED_RPS3_V1[part][i] - computed[part][i]) > 0.5e-5 + 1e-12
    )
    corr = [list(PRINTED_RPS3_V1[0]), list(PRINTED_RPS3_V1[1])]
    for part, i in bad:
        corr[part][i] = round(computed[part][i], 5)
    corrected = (tuple(corr[0]), tuple(corr[1]))

    def lam0(V1):
        return 2 * float(np.dot(V1[0], V1[1]))

    def pitch(V1):
        return float(np.dot(V1[0], V1[1]) / np.dot(V1[0], V1[0]))

    return PrintedRps3(
        PRINTED_RPS3_V1,
        computed,
        bad,
        corrected,
        {"printed": lam0(PRINTED_RPS3_V1), "corrected": lam0(corrected)},
        {"printed": pitch(PRINTED_RPS3_V1), "corrected": pitch(corrected)},
    )
