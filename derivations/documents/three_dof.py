"""The 3-DOF document (``generated/latex/three_dof.tex``)."""

from __future__ import annotations

import sympy

from .. import (
    check,
    one_two_dof,
    presentation,
    printed,
    readable,
    three_dof,
)
from ..metric import unit_screw_metric
from ._display import (
    _RAW,
    _holds,
    _matrix,
    _poly_in,
    _pretty_dual_root,
    eq,
)


def doc_three_dof() -> dict:
    t = three_dof.three_dof()
    fm = presentation.three_dof_forms()
    rb = readable.three_dof_readable()
    pr = printed.printed_three_dof()

    um = unit_screw_metric(3)
    lam = t.lam
    dr = one_two_dof.dual_root()
    names = {presentation.S: fm.S_def, presentation.H: fm.H_def}
    qn = [r"q_{2}", r"q_{1}", r"q_{0}"]
    nn = [r"N_{2}", r"N_{1}", r"N_{0}"]
    S_, H_ = presentation.S, presentation.H
    h_form = rb.pitch
    check(
        sympy.simplify(h_form.doit().subs(dict(zip(rb.n_symbols, fm.N, strict=True))).subs(names) - t.pitch) == 0,
        "h = N/(λp') in the named coefficients",
    )

    defect = sympy.factor(pr.a0_h_defect).subs(fm.H_def, H_).subs(fm.S_def, S_)
    kappa = (S_ / 3) ** sympy.Rational(3, 2)
    norm = sympy.sqrt(sympy.factor(pr.pair_norm_squared).subs(fm.S_def, S_))
    check(sympy.simplify(norm - kappa) == 0, "the printed pair's norm is κ")
    cos_over = pr.cos_phi / kappa
    check(sympy.simplify(cos_over - fm.cos_psi) == 0, "the printed cos φ over κ is cos ψ")
    sin_named = pr.sin_phi.subs(fm.S_def, S_)
    sin_over = sympy.sqrt(sympy.expand(sin_named**2 / kappa**2))
    check(
        sympy.simplify(sin_over.subs(S_, fm.S_def) ** 2 - (1 - fm.cos_psi.subs(S_, fm.S_def) ** 2)) == 0,
        "the printed sin φ over κ is sin ψ",
    )
    norm2 = sympy.factor(pr.pair_norm_squared).subs(fm.S_def, S_)
    check(sympy.expand(norm2.subs(S_, fm.S_def) - pr.pair_norm_squared) == 0, "printed pair norm in S")
    a2p, a1p, a0p = pr.a_named
    q2_gap = sympy.expand(pr.a[0] - pr.p0_coefficients[0])
    check(q2_gap == 0 and pr.a2_fits_p0, "a2 is q2")
    ratio = sympy.cancel(-t.charpoly_dual / (lam * sympy.diff(t.charpoly_real, lam)) / t.pitch)
    check(ratio == 2 and pr.all_p0_gives_2h, "the p0 scale doubles the pitch")
    fixed = sympy.Matrix(printed._printed_eigenvector(lam, *t.symbols["c"], swap=True, shift=-1))
    ev_col = sympy.Matrix(list(t.eigenvector))
    check(
        sympy.simplify(fixed[0] * ev_col[2] - ev_col[0]) == 0 and sympy.simplify(fixed[1] * ev_col[2] - ev_col[1]) == 0,
        "the corrected printed eigenvector is the adjugate column over its last entry",
    )
    fixed = fixed.applyfunc(lambda e: sympy.factor(e.subs(lam, 1 + presentation.MU)))
    notes = [
        {
            "text": "Eq. (10), the phase. The print gives the pair (the OCR loses the radical)",
            "equations": [
                eq(r"\cos\varphi^{\mathrm{print}}", pr.cos_phi, "eq:3dof-print-cos", paper="(10)"),
                eq(r"\sin\varphi^{\mathrm{print}}", sin_named, "eq:3dof-print-sin", paper="(10)"),
                eq(
                    r"\cos^2\varphi^{\mathrm{print}} + \sin^2\varphi^{\mathrm{print}}",
                    norm2,
                    "eq:3dof-print-norm",
                    before="and, as printed, its squared norm is not 1:",
                ),
                eq(
                    r"\sqrt{\cos^2\varphi^{\mathrm{print}} + \sin^2\varphi^{\mathrm{print}}}",
                    rb.kappa_symbol,
                    "eq:3dof-kappa",
                    before="Read literally (the angle from the printed cosine alone) the roots are "
                    + ("right" if pr.literal_roots_ok else "wrong")
                    + " at random cosines. Read as the direction of the pair, both members carry the common factor "
                    "$\\kappa$ of eq. $\\ref{eq:3dof-kappa-def}$, the pair's norm (checked):",
                ),
                eq(r"\cos\varphi^{\mathrm{print}}/\kappa", sympy.cos(presentation.PSI), "eq:3dof-print-cos-k"),
                eq(
                    r"\sin\varphi^{\mathrm{print}}/\kappa",
                    sympy.sin(presentation.PSI),
                    "eq:3dof-print-sin-k",
                    note="with Cardan's $\\psi$ of eq. $\\ref{eq:3dof-psi}$ "
                    + _holds(pr.pair_is_scaled_psi, "the printed pair over κ is (cos ψ, sin ψ)", "(checked)")
                    + ", and with this "
                    "angle the roots are " + ("exact" if pr.pair_roots_ok else "wrong") + ". This second reading is "
                    "the one tested and used; the missing normalisation may be an OCR loss rather than a misprint.",
                ),
            ],
        },
        {
            "text": "Eqs. (11)-(12), the constant coefficient. The printed $a_0$, its distance terms read with the "
            "sines $s_{ij}$ that the OCR drops:",
            "equations": [
                eq(r"a_0^{\mathrm{print}}", a0p, "eq:3dof-print-a0", paper="(12)"),
                eq(
                    r"q_0 - a_0^{\mathrm{print}}",
                    defect,
                    "eq:3dof-a0-defect",
                    before="Its distance terms are those of the derived constant coefficient $q_0$ of $p_0$ "
                    "(eq. $\\ref{eq:3dof-q0}$), but its $H$-term is not:",
                ),
            ],
        },
        {
            "text": "Eqs. (11)-(12), the scale. Eq. (11) is read here with its leading minus sign, its coefficients "
            "$a_k$ those of eq. (12):",
            "equations": [
                eq(
                    r"h^{(11)}(\lambda)",
                    rb.eq11,
                    "eq:3dof-eq11",
                    style=_RAW,
                    paper="(11)",
                    note="Its denominator is that of eq. $\\ref{eq:3dof-h}$ (checked), whose numerator $N$ is half of "
                    "$p_0$, with a change of sign.",
                ),
                eq(
                    r"a_2^{\mathrm{print}}",
                    a2p,
                    "eq:3dof-print-a2",
                    paper="(12)",
                    before="The printed $a_2$ and $a_1$:",
                ),
                eq(r"a_1^{\mathrm{print}}", a1p, "eq:3dof-print-a1", paper="(12)"),
                eq(
                    r"a_2^{\mathrm{print}} - q_2",
                    q2_gap,
                    "eq:3dof-a2-gap",
                    before="The first fits $p_0$ itself, as the distance terms of $a_0$ do:",
                ),
                eq(
                    r"a_1^{\mathrm{print}} - \tfrac12 q_1",
                    pr.a1_defect,
                    "eq:3dof-a1-defect",
                    before="while $a_1$ "
                    + ("fits" if pr.a1_fits_half_p0 else "does not fit")
                    + " half of $q_1$ up to the distance terms it lacks altogether:",
                ),
                eq(
                    r"h^{(11)}(\lambda)\big|_{a_k = q_k}",
                    2 * sympy.Function("h")(lam),
                    "eq:3dof-2h",
                    before="With every coefficient at the scale of $p_0$, eq. (11) gives twice the pitch of "
                    "eq. $\\ref{eq:3dof-h}$ identically"
                    + _holds(rb.eq11_p0_scale_is_2h and ratio == 2, "eq. (11) at p0's scale is 2h", " (checked):"),
                ),
                eq(
                    r"h^{(11)}(\lambda)\big|_{a_k = q_k / 2}",
                    sympy.Function("h")(lam),
                    "eq:3dof-1h",
                    before="and at half that scale, the pitch itself"
                    + _holds(rb.eq11_half_scale_is_h, "eq. (11) at half p0's scale is h", " (checked):"),
                ),
            ],
            "after": f"As printed (eqs. 11-12) the pitch is off by {pr.printed_pitch_error:.3g} at a random "
            f"configuration; with every coefficient at half the scale of $p_0$ it is off by "
            f"{pr.corrected_pitch_error:.1g}. The OCR shows $a_1$ linear in the cosines; only the quadratic reading "
            "displayed above fits, so that is taken as an OCR loss.",
        },
        {
            "text": "The eigenvector (printed after eq. 12) has its first two components swapped, and the shift of "
            "$\\lambda_i$ in it has the wrong sign (the adjugate of eq. $\\ref{eq:3dof-v}$ has the opposite one). "
            "Residual of the eigen-equation over the vector's norm at a root, random cosines: as printed "
            f"{pr.eigenvector_residuals['printed']:.3g}; swap fixed only {pr.eigenvector_residuals['swap fixed']:.3g}; "
            f"sign fixed only {pr.eigenvector_residuals['sign fixed']:.3g}; both fixed "
            f"{pr.eigenvector_residuals['both']:.1g}. The printed vector:",
            "equations": [
                eq(r"\theta_i^{\mathrm{print}}", _matrix(list(pr.eigenvector)), "eq:3dof-v-print"),
                eq(
                    r"\theta_i^{\mathrm{fixed}}",
                    fixed,
                    "eq:3dof-v-fixed",
                    before="With both corrections, in $\\mu$ as eq. $\\ref{eq:3dof-v}$:",
                    note="It is the adjugate column over its last entry (checked).",
                ),
            ],
        },
    ]
    roots = [eq(r"\lambda_{k+1}", rb.root, "eq:3dof-roots", paper="(10)", style=_RAW)]
    return {
        "title": "Principal twists of three-degree-of-freedom motions",
        "source": "derivations/three_dof.py",
        "summary": (
            "Three unit screws with pitches $h_i$, cosines $c_{ij}$, sines $s_{ij}$ and distances $d_{ij}$ "
            "($i$ before $j$; the paper's $c_{31}$ is $c_{13}$ here). All formulas below are computed by the "
            "derivation (derivations/three_dof.py, grouped by derivations/presentation.py and checked equal to the "
            "expanded "
            "results), in the invariants $S$ and $H$ of eqs. ($\\ref{eq:3dof-S}$) and ($\\ref{eq:3dof-H}$)."
        ),
        "sections": [
            {
                "title": "The setting",
                "text": "",
                "equations": [
                    eq("g", _matrix(um.g), "eq:3dof-g"),
                    eq("g_0", _matrix(um.g0), "eq:3dof-g0", width=70),
                    eq("S", fm.S_def, "eq:3dof-S"),
                    eq("H", fm.H_def, "eq:3dof-H"),
                ],
            },
            {
                "title": "The dual characteristic polynomial",
                "text": "The characteristic polynomial of $\\hat g$ has the real part $p$ and the dual part $p_0$ "
                "(the dual part of the root enters to first order, eq. $\\ref{eq:3dof-lam0}$). Its real part "
                + _holds(t.eq9_holds, "3-DOF eq. (9)", "is the paper's eq. (9) (checked):"),
                "equations": [
                    eq(r"p(\lambda)", fm.p, "eq:3dof-p", var=lam, paper="(9)"),
                    eq(r"p(1 + \mu)", fm.depressed, "eq:3dof-depressed", var=presentation.MU),
                    eq(r"p_0(\lambda)", _poly_in(lam, qn, fm.p0), "eq:3dof-p0"),
                ]
                + [eq(q, c, f"eq:3dof-q{2 - k}") for k, (q, c) in enumerate(zip(qn, fm.p0, strict=True))],
            },
            {
                "title": "Cardan's trigonometric roots",
                "text": "Viete's substitution turns the depressed cubic (eq. $\\ref{eq:3dof-depressed}$) into a "
                "cosine of the angle $\\psi$ (checked), with",
                "equations": [
                    eq(r"\kappa", rb.kappa, "eq:3dof-kappa-def", style=_RAW),
                    eq(r"\mu", rb.viete_mu, "eq:3dof-viete-mu", style=_RAW),
                    eq(r"p(1 + \mu)", rb.viete_cubic, "eq:3dof-viete", style=_RAW),
                    eq(
                        r"\psi",
                        rb.psi,
                        "eq:3dof-psi",
                        paper="(10)",
                        style={"inv_trig_style": "full"},
                        note="So the three real roots, one for each $k$ of 0, 1 and 2, are in one form, the radical "
                        "that of eq. $\\ref{eq:3dof-viete-mu}$ (decreasing in $k$; they are named "
                        "$\\lambda_1$, $\\lambda_2$, $\\lambda_3$, the subscript 0 is kept for the dual part):",
                    ),
                ]
                + roots
                + [],
            },
            {
                "title": "Dual parts and pitches",
                "text": "The dual root of a simple root $\\lambda$ of $p$ (any of eq. $\\ref{eq:3dof-roots}$) has the "
                "dual part $\\lambda_0$:",
                "equations": [
                    eq(
                        r"\hat\lambda",
                        sympy.Symbol("lambda") + sympy.Symbol(r"\varepsilon") * sympy.Symbol("lambda_0"),
                        "eq:3dof-dual-root",
                        style=_RAW,
                    ),
                    eq(
                        r"\lambda_0",
                        _pretty_dual_root(dr.dual_part),
                        "eq:3dof-lam0",
                        before="from the first-order expansion in $\\varepsilon$ (derived for any polynomial), and the "
                        "pitch from eq. (3):",
                    ),
                    eq("h", _pretty_dual_root(dr.pitch_in_p), "eq:3dof-h-p"),
                    eq(
                        r"h(\lambda)",
                        h_form,
                        "eq:3dof-h",
                        paper="(11)",
                        style=_RAW,
                        before="With $N$ minus half of $p_0$, in its coefficients:",
                    ),
                ]
                + [eq(n, c, f"eq:3dof-N{2 - k}", paper="(12)") for k, (n, c) in enumerate(zip(nn, fm.N, strict=True))],
            },
            {
                "title": "Eigenvectors",
                "text": "The third column of the adjugate of the characteristic matrix of $g$, in the shifted "
                "variable $\\mu$ of eq. $\\ref{eq:3dof-depressed}$:",
                "equations": [eq(r"\theta(\lambda)", _matrix(list(fm.eigenvector)), "eq:3dof-v")],
            },
        ],
        "notes": notes,
    }
