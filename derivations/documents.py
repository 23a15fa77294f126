"""The LaTeX documents of the derivations: every formula rendered from a derivation result.

:func:`documents` returns ``{file name: LaTeX}`` for ``generated/latex/``. Each document
shows the setting (ĝ for the case), the dual characteristic polynomial with its real and
dual parts, the roots, eigenvectors, pitches and the h-basis, numbered, with a section on
where the result differs from the paper's printed form. Nothing here types a formula in:
the expressions are the fields of the dataclasses the derivations return.
"""

from __future__ import annotations

import sympy

from screwsym.latex import equation_lines, polynomial_lines, render_latex

from . import (
    check,
    h_basis,
    n_dof,
    n_dof_general,
    one_two_dof,
    presentation,
    printed,
    readable,
    reciprocity,
    rps3,
    singularities,
    symmetric_eigen,
    system_invariants,
    three_dof,
)
from .metric import unit_screw_metric

L = sympy.latex


_VARPHI = {
    sympy.Symbol("phi", real=True): sympy.Symbol("varphi", real=True),
    sympy.Symbol("phi", positive=True): sympy.Symbol("varphi", positive=True),
}


def _pretty_dual_root(e):
    """p'(λ) for the derivative of the function p in the dual-root rule (display only)."""
    lam = one_two_dof.dual_root().lam
    return e.xreplace({sympy.Derivative(sympy.Function("p")(lam), lam): sympy.Function(r"p^{\prime}")(lam)})


def display_lines(d: dict) -> list[str]:
    """The align lines of one display, printed from its expression (``d["expr"]``) by the shared
    printer: :func:`screwsym.latex.polynomial_lines` when a variable is given, one line in the
    order the expression was built when ``style`` is given (SymPy printer options, e.g.
    ``{"order": "none"}``), else :func:`screwsym.latex.equation_lines`."""
    expr = d["expr"]
    if isinstance(expr, sympy.Basic):
        expr = expr.xreplace(_VARPHI)  # one angle symbol everywhere: \varphi
    elif isinstance(expr, sympy.MatrixBase):
        expr = sympy.ImmutableMatrix(expr).xreplace(_VARPHI)
    if d["style"] is not None:
        return _raw_lines(d["lhs"], expr, d["style"], d["width"] if d.get("breaks") else None)
    if d["var"] is not None:
        return polynomial_lines(d["lhs"], expr, d["var"], width=d["width"])
    return equation_lines(d["lhs"], expr, width=d["width"])


def _raw_lines(lhs: str, expr, style: dict, width: int | None) -> list[str]:
    """``lhs = expr`` printed in the order the expression was built; with a ``width``, a sum longer
    than that many characters of LaTeX is broken between its terms (in that order)."""
    one = L(expr, **style)
    if width is None or len(one) <= width or not isinstance(expr, sympy.Add):
        return [f"{lhs} &= {one}"]
    lines, cur = [], ""
    for k, t in enumerate(expr.args):
        s = L(t, **style)
        piece = s if k == 0 or s.startswith("-") else "+ " + s
        if cur and len(cur) + len(piece) > width:
            lines.append(cur)
            cur = piece
        else:
            cur = (cur + " " + piece).strip()
    lines.append(cur)
    return [f"{lhs} &= {lines[0]}"] + [rf"&\quad {ln}" for ln in lines[1:]]


def eq(
    lhs: str,
    rhs,
    label: str,
    note: str = "",
    before: str = "",
    width: int = 90,
    var=None,
    paper: str = "",
    style: dict | None = None,
    breaks: bool = False,
) -> dict:
    """One numbered display of a derived expression; ``paper`` names the paper's equation (``"(9)"``).

    ``lhs`` is a name (the quantity displayed); ``rhs`` must be a SymPy expression or matrix (never
    text): the display is printed from it (:func:`display_lines`), and the dict keeps it so that a
    test can print it again and compare.
    """
    if isinstance(rhs, list | tuple):
        rhs = sympy.Matrix(rhs)
    if not isinstance(rhs, sympy.Basic | sympy.MatrixBase):
        raise TypeError(f"{label}: a display must be a SymPy expression, got {type(rhs).__name__}")
    d = {"lhs": lhs, "expr": rhs, "var": var, "width": width, "style": style, "breaks": breaks}
    d |= {"lines": display_lines(d), "label": label, "note": note, "text_before": before, "paper": paper}
    return d


_RAW = {"order": "none"}


def _poly_in(var, names: list[str], coeffs) -> sympy.Expr:
    """``Σ name_k var^k`` for the named coefficients (the structure of a derived polynomial)."""
    n = len(coeffs) - 1
    return sympy.Add(*[sympy.Symbol(nm) * var ** (n - k) for k, nm in enumerate(names)])


def _matrix(M) -> sympy.Matrix:
    return sympy.Matrix(M)


def doc_one_two_dof() -> dict:
    o = one_two_dof.one_dof()
    t = one_two_dof.two_dof()
    f = readable.two_dof_forms()

    um = unit_screw_metric(2)
    dr = one_two_dof.dual_root()
    return {
        "title": "Principal twists of one- and two-degree-of-freedom motions",
        "source": "derivations/one_two_dof.py",
        "summary": (
            "The dual metric of unit screws, its dual characteristic polynomial, roots, eigenvectors "
            "and pitches, derived with screwsym's dual algebra; $c$ and $s$ are the cosine and sine of the angle "
            "$\\varphi_{12}$ and $d$ the distance $d_{12}$ between the axes (along their common normal). The input "
            "screws' pitches are $h_1$ and $h_2$; the pitches of the principal twists are starred, $h^*_1$ and "
            "$h^*_2$, as in the paper."
        ),
        "sections": [
            {
                "title": "One degree of freedom",
                "text": "The only principal twist is the input screw.",
                "equations": [
                    eq(
                        r"\hat p(\hat\lambda)",
                        sympy.Symbol(r"\hat\lambda") - 1 - sympy.Symbol(r"\varepsilon") * (-o.charpoly_dual),
                        "eq:1dof-p",
                    ),
                    eq(r"h^*", o.pitch, "eq:1dof-h"),
                ],
            },
            {
                "title": "Two degrees of freedom: the setting",
                "text": "",
                "equations": [
                    eq(r"g", _matrix(um.g), "eq:2dof-g"),
                    eq(r"g_0", _matrix(um.g0), "eq:2dof-g0"),
                ],
            },
            {
                "title": "The dual characteristic polynomial",
                "text": "Real part $p$ and dual part $p_0$ of the characteristic polynomial of $\\hat g$, collected "
                "(checked equal to the expanded ones):",
                "equations": [
                    eq(r"p(\lambda)", f.p, "eq:2dof-p", style=_RAW),
                    eq(r"p_0(\lambda)", f.p0, "eq:2dof-p0", style=_RAW),
                ],
            },
            {
                "title": "Roots, eigenvectors and pitches",
                "text": "The dual part of a simple root, from the first-order expansion in $\\varepsilon$ (derived "
                "for any polynomial), equals the quadratic form of $g_0$ at the unit eigenvector (checked); the pitch "
                "follows from eq. (3):",
                "equations": [
                    eq(r"\lambda_0", _pretty_dual_root(dr.dual_part), "eq:2dof-lam0"),
                    eq("h^*", _pretty_dual_root(dr.pitch), "eq:2dof-h"),
                    eq(r"\hat\lambda_1", f.dual_roots[0], "eq:2dof-l1", style=_RAW),
                    eq(r"\hat\lambda_2", f.dual_roots[1], "eq:2dof-l2", style=_RAW),
                    eq(
                        r"\hat\lambda_1",
                        f.eq7[0],
                        "eq:2dof-eq7-1",
                        style=_RAW,
                        before="In the half angle of $\\varphi$ (with $c$ and $s$ its cosine and sine), as the paper "
                        "writes them (checked):",
                    ),
                    eq(r"\hat\lambda_2", f.eq7[1], "eq:2dof-eq7-2", style=_RAW, paper="(7)"),
                    eq(r"\theta_1", _matrix(list(t.eigenvectors[0])), "eq:2dof-v1"),
                    eq(r"\theta_2", _matrix(list(t.eigenvectors[1])), "eq:2dof-v2"),
                    eq(r"h^*_1", f.pitches[0], "eq:2dof-h1", style=_RAW),
                    eq(r"h^*_2", f.pitches[1], "eq:2dof-h2", style=_RAW),
                    eq(
                        r"h^*_1",
                        f.half_angle[0],
                        "eq:2dof-half1",
                        style=_RAW,
                        before="In the half angle of $\\varphi$:",
                    ),
                    eq(
                        r"h^*_2",
                        f.half_angle[1],
                        "eq:2dof-half2",
                        style=_RAW,
                        paper="(8)",
                        note="The derivation checks the identity with the pitches above"
                        + _holds(t.matches_paper, "2-DOF half-angle identity (eqs. 7-8)", " (it holds)."),
                    ),
                ],
            },
        ],
        "notes": [],
    }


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


def doc_n_dof() -> dict:
    nd = n_dof.n_dof()
    ex = presentation.n_dof_example()
    gen = n_dof_general.n_dof_general()
    dr = one_two_dof.dual_root()
    a1, a2, a3, a4 = ex.coefficients

    def dual(x):
        return sympy.Add(x[0], sympy.Mul(x[1], ex.eps, evaluate=False), evaluate=False)

    um3 = unit_screw_metric(3)
    unit_trace = dual((um3.g.trace(), sympy.factor(um3.g0.trace())))
    return {
        "title": "Principal twists of n-degree-of-freedom motions",
        "source": "derivations/n_dof.py",
        "summary": (
            "Cauchy-Binet over the dual numbers: the principal minors of order $k$ of $\\hat g$ are sums of "
            "squared minors of order $k$ of $\\hat J$, which has three rows, so they vanish beyond the third "
            "order and the characteristic polynomial is a power of $\\hat\\lambda$ times a residual dual cubic "
            "(eq. $\\ref{eq:ndof-factor}$). Its coefficients are the dual trace, the sum over pairs of columns of "
            "their squared dual cross products, and the sum over triples of their squared dual determinants "
            "(eqs. $\\ref{eq:ndof-a1}$ to $\\ref{eq:ndof-a3}$). The derivation checks this exactly on random "
            f"rational Jacobians with {', '.join(map(str, nd.checked_n[:-1]))} and {nd.checked_n[-1]} columns "
            + (
                "and, for three, that the last coefficient is the determinant of $\\hat g$ symbolically."
                if nd.a3_is_det_for_n3
                else "."
            )
            + " The general form comes first, derived on generic symbols; the example after it is one of those "
            "checks, computed."
        ),
        "sections": [
            {
                "title": "The general form",
                "text": "For any $n$, with $\\hat a_0$ one and $\\hat a_k$ the sum of the principal minors "
                "of order $k$ "
                "of $\\hat g$ (checked on a generic symmetric dual matrix of order 4, twenty symbols):",
                "equations": [
                    eq(r"\det(\hat\lambda I - \hat g)", gen.charpoly, "eq:ndof-charpoly", style=_RAW),
                    eq(
                        r"\hat a_k",
                        gen.coefficient,
                        "eq:ndof-ak",
                        style=_RAW,
                        before="Each coefficient is a dual number: with the square of $\\varepsilon$ zero, a minor of "
                        "$\\hat g$ is the minor of $g$ plus $\\varepsilon$ times its derivative along $g_0$,",
                    ),
                    eq(r"a_{0,k}", gen.a0k, "eq:ndof-a0k", style=_RAW),
                    eq(
                        r"p(\lambda)",
                        gen.real,
                        "eq:ndof-p",
                        style=_RAW,
                        before="so the real and dual parts of the characteristic polynomial are",
                    ),
                    eq(
                        r"p_0(\lambda)",
                        gen.dual,
                        "eq:ndof-p0",
                        style=_RAW,
                        note="(the coefficients from the minors and their derivatives checked against the determinant "
                        "of the characteristic matrix, its derivative along $g_0$, and the dual Faddeev-LeVerrier "
                        "recursion).",
                    ),
                    eq(
                        r"\det(\hat\lambda I - \hat g)",
                        gen.factored,
                        "eq:ndof-factor-general",
                        style=_RAW,
                        paper="(13)",
                        before="The dual Jacobian has three rows, so by Cauchy-Binet the coefficients vanish beyond "
                        "the third (checked for a generic dual Jacobian with four columns through its dual null "
                        "vector, its signed minors of order 3):",
                    ),
                    eq(
                        r"\lambda_0",
                        _pretty_dual_root(dr.dual_part),
                        "eq:ndof-lam0",
                        before="A simple root $\\lambda$ of $p$ has the dual part and the pitch (eq. 3)",
                    ),
                    eq("h", _pretty_dual_root(dr.pitch_in_p), "eq:ndof-h"),
                    eq(
                        r"p_0(\lambda)",
                        gen.p0_diagonal,
                        "eq:ndof-p0-diag",
                        style=_RAW,
                        before="In the eigenbasis of $g$, its eigenvalues $\\lambda_i$ on the diagonal,",
                    ),
                    eq(r"\lambda_{0,i}", gen.lam0_diagonal, "eq:ndof-lam0-diag", style=_RAW),
                    eq(
                        "h_i",
                        gen.pitch_diagonal,
                        "eq:ndof-h-diag",
                        style=_RAW,
                        note="at each simple root $\\lambda_i$ (checked with generic symbols for "
                        + ", ".join(map(str, gen.checked_diagonal_n[:-1]))
                        + f" and {gen.checked_diagonal_n[-1]} joints).",
                    ),
                ],
            },
            {
                "title": "The factorisation on a checked example",
                "text": "A rational dual Jacobian with four columns (seeded, from the derivation's check):",
                "equations": [
                    eq(r"J_\omega", _matrix(ex.jacobian_re), "eq:ndof-Jw"),
                    eq(r"J_v", _matrix(ex.jacobian_du), "eq:ndof-Jv"),
                    eq(
                        r"\det(\hat\lambda I - \hat g)",
                        ex.factored,
                        "eq:ndof-factor",
                        style=_RAW,
                        paper="(13)",
                        before="The dual Faddeev-LeVerrier recursion gives",
                    ),
                    eq(r"\hat a_4", dual(a4), "eq:ndof-a4", style=_RAW),
                    eq(
                        r"\sum_i\langle\hat J_i, \hat J_i\rangle",
                        dual(ex.trace),
                        "eq:ndof-a1",
                        style=_RAW,
                        note="equal to $\\hat a_1$ (checked).",
                    ),
                    eq(
                        r"\sum_{i<j}\langle\hat J_i\times\hat J_j, \hat J_i\times\hat J_j\rangle",
                        dual(ex.cauchy_binet[0]),
                        "eq:ndof-a2",
                        style=_RAW,
                        note="equal to $\\hat a_2$ (checked).",
                    ),
                    eq(
                        r"\sum_{i<j<k}\det[\hat J_i\,\hat J_j\,\hat J_k]^2",
                        dual(ex.cauchy_binet[1]),
                        "eq:ndof-a3",
                        style=_RAW,
                        note="equal to $\\hat a_3$ (checked).",
                    ),
                ],
            },
        ],
        "notes": [
            {
                "text": "Eq. (13) writes the residual cubic's coefficients with the signs of the odd ones opposite to "
                "the invariants here, and prints the first as minus the number of joints: that is its real part "
                "only. For unit screws the dual trace, here for three, is",
                "equations": [eq(r"\operatorname{tr}\hat g", unit_trace, "eq:ndof-trace", paper="(13)", style=_RAW)],
            }
        ],
    }


def doc_h_basis() -> dict:
    p = h_basis.two_dof_pencil()
    p3 = h_basis.three_dof_pencil()
    rd = h_basis.rank_deficient()
    pf = readable.pencil_forms()
    return {
        "title": "The h-basis: Ball's principal screws",
        "source": "derivations/h_basis.py",
        "summary": "The principal pitches are the stationary values of the pitch of the twist of the joint rates "
        "$\\theta$: the roots of the pencil of $g_0$ and $g$ below.",
        "sections": [
            {
                "title": "Two degrees of freedom",
                "text": "With $m_{12}$ the off-diagonal entry of $g_0$,",
                "equations": [
                    eq("m_{12}", pf.two_m, "eq:h-m12"),
                    eq(
                        r"\det(g_0 - 2h\,g)",
                        pf.two_factored,
                        "eq:h-pencil",
                        style=_RAW,
                        note="(checked equal to the expanded determinant), collected in $h$:",
                    ),
                    eq(r"\det(g_0 - 2h\,g)", pf.two_collected, "eq:h-pencil-h", style=_RAW, breaks=True),
                    eq(r"h_a", p.named_roots[1], "eq:h-roots-a", before="Its roots, in Ball's $p_0$ and $m$:"),
                    eq(
                        r"h_b",
                        p.named_roots[0],
                        "eq:h-roots-b",
                        note="The roots equal the cylindroid's "
                        + _holds(p.matches_cylindroid, "the 2-DOF pencil equals the cylindroid", "(checked)."),
                    ),
                    eq(r"p_0", p.p0, "eq:h-p0"),
                    eq(r"m", p.m, "eq:h-m"),
                ],
            },
            {
                "title": "Three degrees of freedom",
                "text": "For three unit screws, with $m_{ij}$ the off-diagonal entries of $g_0$ as in two degrees of "
                "freedom (eq. $\\ref{eq:h-m12}$):",
                "equations": [
                    eq(
                        "m_{ij}",
                        pf.m_ij,
                        "eq:h3-m",
                    ),
                    eq(r"\det(g_0 - 2h\,g)", _poly_in(p3.h, ["c_3", "c_2", "c_1", "c_0"], p3.coefficients), "eq:h3"),
                    eq(
                        r"c_3 + 8\det g",
                        sympy.expand(p3.coefficients[0] + 8 * unit_screw_metric(3).g.det()),
                        "eq:h3-lead",
                        note=_holds(
                            p3.leading_is_det,
                            "c3 = -8 det g",
                            "The leading coefficient is minus eight times the determinant of $g$ (checked).",
                        ),
                    ),
                ]
                + [eq("c_3", presentation.pencil_forms().coefficients[0], "eq:h3-c3")]
                + [
                    eq(
                        rf"c_{2 - k}",
                        c,
                        f"eq:h3-c{2 - k}",
                        style=_RAW,
                        breaks=True,
                        note="(each checked equal to the expanded coefficient)." if k == 2 else "",
                    )
                    for k, c in enumerate(pf.three[1:])
                ],
            },
            {
                "title": "The reduction to normal form (paper section 2.4)",
                "text": "$T_1$ has the unit eigenvectors $q_i$ of $g$ as columns, $\\Lambda$ holds the eigenvalues "
                "$\\lambda_i$, and $T_2$ scales the columns so that $g$ becomes the identity; $T_3$ holds the "
                "eigenvectors of $C$, the product of $T_2$, the transpose of $T_1$, $g_0$, $T_1$ and $T_2$, whose "
                "eigenvalues are twice the principal pitches:",
                "equations": [
                    eq("T_2", h_basis.named_reduction(3).T2, "eq:h-T2"),
                    eq(r"T_2\Lambda T_2", h_basis.named_reduction(3).normalised, "eq:h-T2-unit"),
                    eq(
                        "C",
                        h_basis.named_reduction(3).C,
                        "eq:h-C",
                        note="By block multiplication, $q_i$ the unit eigenvectors of $g$ and $\\lambda_i$ its "
                        "eigenvalues; "
                        + _holds(h_basis.named_reduction(3).checked, "C in q_i", "equal to the expanded entries the ")
                        + "kernels evaluate (checked).",
                    ),
                ],
            },
            {
                "title": "A pure translation in the system",
                "text": "In the eigenbasis of $g$, the null direction $z$ last; the corner of $g_0$ vanishes because "
                "the rotation of $z$ does:",
                "equations": [
                    eq("g", rd.g, "eq:h-rank2-g"),
                    eq(
                        "g_0",
                        rd.g0,
                        "eq:h-rank2-g0",
                        note="If $b$ is not zero there is one finite pitch and a pair of infinite ones of "
                        "opposite signs:",
                    ),
                    eq("h", pf.pitch, "eq:h-rank2", style=_RAW),
                    eq(
                        r"\theta",
                        pf.theta,
                        "eq:h-rank2-theta",
                        before="Its eigenvector, $t$ in the pitch $h$ above (checked equal to the one solved for):",
                    ),
                    eq("t", pf.t, "eq:h-rank2-t", style=_RAW),
                ],
            },
        ],
        "notes": [
            "The paper's 3-RPS h-basis prints two pitches of magnitude $2.86\\times10^7$ and opposite signs: they are "
            "exactly infinite ($g$ is singular); screwsym reports them as infinite, with the limiting translation."
        ],
    }


def doc_singularities() -> dict:
    c2 = singularities.two_dof_condition()
    c3 = singularities.three_dof_conditions()
    return {
        "title": "Loss and gain singularities",
        "source": "derivations/singularities.py",
        "summary": "Conditions for the loss of rotational DOF (paper section 4.1) and the 3-RPS gain condition.",
        "sections": [
            {
                "title": "Two and three degrees of freedom",
                "text": "",
                "equations": [
                    eq(
                        r"\operatorname{Re}\det\hat g\ (n=2)",
                        c2.real_det,
                        "eq:s-2",
                        note="The squared sine of $\\varphi_{12}$.",
                    ),
                    eq(
                        r"\operatorname{Re}\hat a_3\ (n=3)",
                        c3.a3[0],
                        "eq:s-3a3",
                        note="One rotational DOF is lost where it vanishes.",
                    ),
                    eq(
                        r"\operatorname{Re}\hat a_2\ (n=3)",
                        c3.a2[0],
                        "eq:s-3a2",
                        note="Two are lost where it vanishes too.",
                    ),
                    eq(r"\operatorname{Du}\hat a_3", c3.a3[1], "eq:s-3a3d"),
                ],
            },
            {
                "title": "The 3-RPS: gain",
                "text": "$\\det J_{\\eta\\theta}$ in the leg lengths $l_i$ and the passive angles $\\theta_i$, "
                "collected by the $l_i$, with $s_i$ and $c_i$ the sine and cosine of $\\theta_i$. "
                "The rotation and translation conditions in $(l, \\theta)$ ($\\operatorname{Re}\\hat a_2$ and "
                "$|J_vz|^2$, derivations.singularities.rps3_conditions) are too large to print usefully.",
                "equations": [eq(r"\det J_{\eta\theta}", presentation.rps3_gain_form(), "eq:s-rps-gain")],
            },
        ],
        "notes": [],
    }


def _sci(x: float) -> str:
    """A bound such as 1.1e-05 in words for prose: "1.1 times ten to the minus 5"."""
    m, e = f"{x:.1e}".split("e")
    return f"{m} times ten to the minus {abs(int(e))}" if int(e) < 0 else f"{m} times ten to the {int(e)}"


def doc_symmetric_eigen() -> dict:
    dc = symmetric_eigen.deviatoric_cubic()
    it = symmetric_eigen.root_iteration()
    jr = symmetric_eigen.jacobi_rotation()
    oc = symmetric_eigen.orthonormal_completion()
    return {
        "title": "The stable closed-form symmetric eigen-solver of the kernels",
        "source": "derivations/symmetric_eigen.py",
        "summary": (
            "Shift by the mean, scale, take the best separated Cardan root (by Newton steps from a "
            "polynomial start), its adjugate eigenvector, "
            "deflate with an orthonormal completion, finish with a two-by-two Jacobi rotation."
        ),
        "sections": [
            {
                "title": "Steps",
                "text": "",
                "equations": [
                    eq("m", dc.mean, "eq:e-m"),
                    eq(r"p_2", dc.p2_shifted, "eq:e-p2"),
                    eq("s", dc.scale, "eq:e-s"),
                    eq("r", dc.half_det, "eq:e-r"),
                    eq(r"\det(\mu I - C)", dc.charpoly_normalised, "eq:e-cubic"),
                ]
                + [eq(rf"\mu_{k}", x, f"eq:e-mu{k}") for k, x in enumerate(dc.roots)]
                + [
                    eq(
                        r"\mu_{\mathrm{start}}",
                        it.start.subs(it.rho, sympy.Symbol(r"\rho")),
                        "eq:e-mu-start",
                        before=(
                            "The kernels compute the best separated root without trigonometry, as "
                            "the sign of $r$ times the root in the interval from the square root of "
                            "three to two of the cubic in $\\rho$, the absolute value of $r$. They "
                            "start from this polynomial, whose error over the interval is at most "
                            + _sci(it.start_error)
                            + ":"
                        ),
                    ),
                    eq(
                        r"\mu_{j+1}",
                        it.newton.subs(
                            {it.rho: sympy.Symbol(r"\rho"), sympy.Symbol("mu", real=True): sympy.Symbol(r"\mu_{j}")}
                        ),
                        "eq:e-mu-newton",
                        before=f"and take {it.steps} Newton steps on the cubic, each",
                        note=(
                            "After them the float result is within "
                            + f"{it.final_ulps:.2f}"
                            + " units in the last place of the root computed by mpmath at 50 digits "
                            "at the checked points: every operation is arithmetic, so the compiled "
                            "kernels run it in SIMD lanes."
                        ),
                    ),
                ]
                + [
                    eq("u", _matrix(list(oc.u)), "eq:e-u"),
                    eq("w", _matrix(list(oc.w)), "eq:e-w"),
                    eq("t", jr.tangent, "eq:e-t"),
                    eq("e_1", jr.eigenvalues[0], "eq:e-eig1", before="The eigenvalues of the two-by-two block:"),
                    eq("e_2", jr.eigenvalues[1], "eq:e-eig2"),
                ],
            }
        ],
        "notes": [],
    }


def doc_rps3() -> dict:
    import numpy as np

    from screwsym.mechanisms import get

    f = rps3.rps3_forms()
    pts = [eq(rf"S_{i + 1}", f.points[i], f"eq:r-S{i + 1}", width=70) for i in range(3)]
    legs = [eq(rf"u_{i + 1}", f.u[i], f"eq:r-u{i + 1}") for i in range(3)]
    legs += [eq(rf"w_{i + 1}", f.w[i], f"eq:r-w{i + 1}") for i in range(3)]
    eta = [eq(rf"\eta_{i + 1}", e, f"eq:r-eta{i + 1}") for i, e in enumerate(f.eta)]
    alpha = [eq(sympy.latex(k), v, f"eq:r-alpha{str(k)[-3:-1]}") for k, v in f.alpha.items()]
    beta = [eq(sympy.latex(k), v, f"eq:r-beta{str(k)[-3:-1]}") for k, v in f.beta.items()]
    twist = [eq(k, f.vectors[k], f"eq:r-vec-{k}") for k in "ab"]
    twist += [eq(k, e, f"eq:r-vec-{k}") for k, e in f.cross_defs]
    twist += [eq(lhs, e, f"eq:r-loop{k}") for k, (lhs, e) in enumerate(f.on_loop)]
    twist += [
        eq(
            "A",
            f.A,
            "eq:r-A",
            before="On the loop, then, the three-point formula of the model is linear in the velocities of the "
            "points, with",
        ),
        eq("B", f.B, "eq:r-B"),
        eq(r"\omega", f.omega_rule, "eq:r-omega"),
    ]
    cols_w = [eq(lhs, e, f"eq:r-Jw{j}") for j, (lhs, e) in enumerate(f.J_omega_cols)]
    cols_v = [eq(lhs, e, f"eq:r-Jv{j}") for j, (lhs, e) in enumerate(f.J_v_cols)]
    # at the paper's configuration: the passive angles and Ĵ, eq. (16) evaluated from the blocks above
    m = get("3rps")
    l = [1.0, 2.0 / 3.0, 3.0 / 4.0]
    th = m.solve_passive(l).phi
    vals = f.values(l, th)
    Jw = np.array([[float(x) for x in sympy.Matrix(e.xreplace(vals).doit())] for _, e in f.J_omega_cols]).T
    Jv = np.array([[float(x) for x in sympy.Matrix(e.xreplace(vals).doit())] for _, e in f.J_v_cols]).T
    Ea = np.array(f.J_eta_l.xreplace(vals), dtype=float)
    Eb = np.array(f.J_eta_theta.xreplace(vals), dtype=float)
    Jhat_w = f.form.evaluate(Ea, Eb, Jw[:, :3], Jw[:, 3:])
    Jhat_v = f.form.evaluate(Ea, Eb, Jv[:, :3], Jv[:, 3:])
    J = m.jacobian(l, th)
    check(np.abs(Jhat_w - J.re).max() <= 1e-12 and np.abs(Jhat_v - J.du).max() <= 1e-12, "Ĵ at the paper's l")

    def num(a, digits=6):
        return sympy.Matrix(np.asarray(a, dtype=float)).applyfunc(
            lambda x: sympy.Float(float(x), digits) if x != 0 else sympy.Integer(0)
        )

    def fixed(a, decimals=5):
        """The print's numbers with their printed decimals (1.14580, not 1.1458)."""
        strs = [f"{float(x):.{decimals}f}" for x in a]
        return sympy.Matrix([sympy.Float(t, max(1, len(t.lstrip("-0.").replace(".", "")))) for t in strs])

    full = {"full_prec": True}

    def minus(x: str) -> str:
        """A number for the prose, in math mode (a minus sign, not a hyphen)."""
        return f"${x}$" if x.startswith("-") else x

    # ĝ, its eigenvalues λ̂ = λ + ελ0 and the pitches at the paper's configuration: the dual metric
    # of the Ĵ above, its ω-basis by screwsym.analyze (a zero eigenvalue is a translation, pitch ∞),
    # the real parts checked against NumPy's eigenvalues of g
    from screwsym import analyze

    g_num = Jhat_w.T @ Jhat_w
    g0_num = Jhat_w.T @ Jhat_v + Jhat_v.T @ Jhat_w
    an = analyze(J)
    lam_num = [float(m.eigenvalue[0]) for m in an.omega_basis]
    check(np.allclose(sorted(lam_num), np.linalg.eigvalsh(g_num), atol=1e-12), "λ of ĝ at the paper's configuration")
    # a translation's eigenvalue is zero by the decision (its computed value is round-off)
    lam_num = [x if m.kind == "screw" else 0 for x, m in zip(lam_num, an.omega_basis, strict=True)]
    lam0_num = [float(m.eigenvalue[1]) if m.kind == "screw" else 0 for m in an.omega_basis]
    h_num = sympy.Matrix(
        [[sympy.oo if m.pitch == float("inf") else sympy.Float(float(m.pitch), 6) for m in an.omega_basis]]
    )

    pr = printed.printed_rps3()
    t = {
        "print": minus(f"{pr.printed[1][0]:.5f}"),
        "model": minus(f"{pr.computed[1][0]:.6f}"),
        "lam0": minus(f"{printed.PRINTED_RPS3_LAMBDA1[1]:.5f}"),
        "lam0p": minus(f"{pr.lambda0['printed']:.5f}"),
        "lam0c": minus(f"{pr.lambda0['corrected']:.5f}"),
        "h": minus(f"{printed.PRINTED_RPS3_H1:.6f}"),
        "hp": minus(f"{pr.pitch['printed']:.6f}"),
        "hc": minus(f"{pr.pitch['corrected']:.6f}"),
        "corr": minus(f"{pr.corrected[1][0]:.5f}"),
    }
    bad = ", ".join(f"the {'dual' if part else 'real'} part's component {i + 1}" for part, i in pr.misprinted)
    return {
        "title": "The 3-RPS specialised",
        "source": "derivations/rps3.py",
        "summary": (
            "Base circumradius 1, platform circumradius 1/2 (MATH.md section 6). The leg lengths $l_i$ are actuated, "
            "the R-joint angles $\\theta_i$ passive: the paper's $J_{\\eta\\theta}$ and $J_{\\eta\\varphi}$ of "
            "eq. (16) are $J_{\\eta l}$ and $J_{\\eta\\theta}$ here. Short names $s_i$ and $c_i$ are the sine and "
            "cosine of $\\theta_i$; every display is computed by derivations/rps3.py from the mechanism model "
            "(screwsym.mechanisms.rps3) and checked against it; the kernel rps3_jacobian evaluates the same "
            "blocks."
        ),
        "sections": [
            {"title": "The platform points", "text": "", "equations": pts},
            {
                "title": "Leg directions",
                "text": "The derivatives of the points along their leg length and along their angle (over the length):",
                "equations": legs,
            },
            {
                "title": "The loop equations",
                "text": "The platform is rigid: the squared sides minus their length squared, grouped by the legs:",
                "equations": eta,
            },
            {
                "title": "The loop Jacobians, named",
                "text": "Their Jacobians in the named entries (zero entries omitted):",
                "equations": [
                    eq(r"J_{\eta l}", f.J_eta_l, "eq:r-Jel"),
                    *alpha,
                    eq(r"J_{\eta\theta}", f.J_eta_theta, "eq:r-Jet"),
                    *beta,
                    eq(
                        r"\Delta",
                        f.det,
                        "eq:r-det",
                        before="The determinant of the passive one (a gain singularity where it vanishes, "
                        "paper section 4.2) and its adjugate:",
                    ),
                    eq(
                        r"\operatorname{adj}(J_{\eta\theta})",
                        f.adjugate,
                        "eq:r-adj",
                        note="The determinant in the leg lengths and angles is the gain condition of the "
                        "singularities document.",
                    ),
                ],
            },
            {
                "title": "The platform twist",
                "text": "The model fixes the platform by its three points; with the two sides",
                "equations": twist,
            },
            {
                "title": "The twist Jacobians",
                "text": "Only leg $i$'s point moves with $l_i$ and $\\theta_i$, so the columns of $J_\\omega$ and "
                "$J_v$ over the six variables are (cross-product matrices written with a subscript cross):",
                "equations": cols_w + cols_v,
            },
            {
                "title": "The equivalent Jacobian",
                "text": "Eq. (16) in adjugate form, with the actuated and passive columns of the dual Jacobian "
                "above, named by the variables:",
                "equations": [
                    eq(r"\hat J", f.form.jacobian, "eq:r-Jhat", paper="(16)"),
                ],
            },
            {
                "title": "At the paper's configuration",
                "text": "The leg lengths and the solved passive angles, and the equivalent Jacobian from the "
                "displays above, evaluated (checked against the model's numeric Jacobian):",
                "equations": [
                    eq("l", num(l), "eq:r-l-num"),
                    eq(r"\theta", num(th), "eq:r-th-num"),
                    eq(r"\hat J_\omega", num(Jhat_w), "eq:r-Jw-num"),
                    eq(r"\hat J_v", num(Jhat_v), "eq:r-Jv-num"),
                    eq(
                        "g",
                        num(g_num),
                        "eq:r-g-num",
                        before="The dual metric $\\hat g$ there: its real part $g$ and its dual part $g_0$:",
                    ),
                    eq("g_0", num(g0_num), "eq:r-g0-num"),
                    eq(
                        r"(\lambda_1, \lambda_2, \lambda_3)",
                        num(lam_num).T,
                        "eq:r-lam-num",
                        before="its eigenvalues $\\hat\\lambda$ (real parts $\\lambda$ decreasing, dual parts "
                        "$\\lambda_0$) and the pitches $h$ of the principal twists, from the analysis (the real parts "
                        "checked against NumPy's eigenvalues of $g$):",
                    ),
                    eq(r"(\lambda_{0,1}, \lambda_{0,2}, \lambda_{0,3})", num(lam0_num).T, "eq:r-lam0-num"),
                    eq(
                        "(h_1, h_2, h_3)",
                        h_num,
                        "eq:r-h-num",
                        note="A zero $\\lambda$: a translation, pitch $\\infty$.",
                    ),
                ],
            },
        ],
        "notes": [
            {
                "text": "The table of section 5, the first principal twist. Printed (real part, dual part):",
                "equations": [
                    eq(r"\omega_1^{\mathrm{print}}", fixed(pr.printed[0]), "eq:r-V1w-print", style=full),
                    eq(r"v_1^{\mathrm{print}}", fixed(pr.printed[1]), "eq:r-V1v-print", style=full),
                    eq(
                        r"v_1",
                        num(pr.computed[1]),
                        "eq:r-V1v",
                        before="Computed (eq. 16 from the float model at the configuration above, the eigenvector of "
                        "the largest eigenvalue of $g$ by NumPy; the real part agrees with the print to its five "
                        "decimals):",
                    ),
                ],
                "after": f"Only {bad} differs by more than the print's rounding: the print has {t['print']}, "
                f"the model {t['model']}. The print's own numbers side with the model: its eigenvalue's dual part "
                f"(twice the dot product of the parts) is {t['lam0']}, and the printed twist gives {t['lam0p']}, the "
                f"corrected one {t['lam0c']}; its pitch is {t['h']}, and the printed twist gives {t['hp']}, the "
                f"corrected one {t['hc']}. So the entry is a misprint of {t['corr']}.",
            }
        ],
    }


def doc_systems() -> dict:
    r = reciprocity.reciprocity()
    v = system_invariants.system_invariants()
    from screwsym.systems import TYPES

    labels = "; ".join(f"{n}-system {lab}: {desc}" for (n, lab), desc in TYPES.items())
    return {
        "title": "Reciprocal screw systems and the classification's invariants",
        "source": "derivations/reciprocity.py, derivations/system_invariants.py",
        "summary": "The wrenches reciprocal to a twist system in dual form, why reciprocity and the principal "
        "pitches do not depend on the frame or on the basis of the system, and the pitch laws of the special "
        "systems that the labels of screwsym.systems name (docs/systems.md).",
        "sections": [
            {
                "title": "Reciprocity in dual form",
                "text": "A twist $V$ (real part $\\omega$, dual part $v$) and a wrench $\\hat w$ (force $f$, "
                "moment $m$ about the origin), both in the order [direction; moment]. Their dual inner product:",
                "equations": [
                    eq(r"\operatorname{Re}\langle V, \hat w\rangle", r.inner_real, "eq:r-re"),
                    eq(
                        r"\operatorname{Du}\langle V, \hat w\rangle",
                        r.inner_dual,
                        "eq:r-du",
                        note="The reciprocal product: the wrenches reciprocal to the columns of $\\hat J$ are those "
                        "whose dual part of $\\hat J^T \\hat w$ vanishes, a system of six less the order of $\\hat J$.",
                    ),
                    eq(
                        r"\operatorname{Du}(\hat A^T \hat A)",
                        r.motion_dual,
                        "eq:r-motion",
                        before="A rigid motion $\\hat A$ (real part $R$, dual part $[d] R$) is dual "
                        "orthogonal: the dual "
                        "part of $\\hat A^T \\hat A$ vanishes,",
                        note="so reciprocity holds in every frame.",
                    ),
                    eq(
                        r"\$_1 \circ \$_2",
                        r.two_screws,
                        "eq:r-two",
                        before="Two unit screws, $\\hat x$ of pitch $h_1$ through the origin and "
                        "the direction at angle $\\varphi$ in the plane of $\\hat x$ and $\\hat y$, of pitch $h_2$, "
                        "at distance $d$ along $\\hat z$:",
                        note="the dual part of their dual inner product (docs/MATH.md). The principal screws "
                        "of pitches $h_i$ and the wrenches on the same axes with the opposite "
                        "pitches have every product "
                        "zero: the reciprocal system's principal pitches are the negated $h_i$.",
                    ),
                ],
            },
            {
                "title": "The invariants of the classification",
                "text": "Under a rigid motion (rotation $R$, displacement $d$; two columns):",
                "equations": [
                    eq(
                        r"[d] + [d]^T",
                        v.skew_sum,
                        "eq:c-g0",
                        before="the dual part of the metric changes by a term through $[d]$ and its transpose, "
                        "plus terms "
                        "that vanish for an orthogonal $R$ (checked as a polynomial identity in the entries), and",
                        note="So $g$, $g_0$ and the pitch pencil do not depend on the frame.",
                    ),
                    eq(
                        r"\frac{\det(A^T (g_0 - 2h g) A)}{\det(g_0 - 2h g)}",
                        v.pencil_ratio,
                        "eq:c-basis",
                        note="A basis change of the columns by $A$ multiplies the pencil's determinant by the squared "
                        "determinant of $A$: the principal pitches are the screw system's.",
                    ),
                    eq(
                        r"h",
                        v.translation_pitch,
                        "eq:c-h",
                        before="One screw and one translation: $\\lambda$ times the line $\\hat x$ and "
                        "$\\mu$ times the "
                        "translation with components $a$, $b$ along $\\hat x$, $\\hat y$ has the pitch",
                    ),
                    eq(
                        r"\zeta",
                        v.translation_offset,
                        "eq:c-zeta",
                        note="on the axis at height $\\zeta$ on $\\hat z$: the pitch is proportional to "
                        "the offset, linear in "
                        "the position (II-A); no $b$ puts every pitch on one axis (I-C), no $a$ gives one pitch on "
                        "parallel axes (II-B). $a$ and $b$ are the translation's cosines with the rotation axis and "
                        "with its complement: the coupling $k$ and $k_\\perp$.",
                    ),
                    eq(
                        r"h(\alpha, \beta, \gamma)",
                        v.point_pitch,
                        "eq:c-point",
                        before="All screws of one pitch $h$ through a point $c$ (I-A3): every combination of the three "
                        "along the axes through $c$ has the pitch",
                        note="and its moment about $c$ is $h$ times its $\\omega$ (identically): its axis passes "
                        "through $c$. With a zero pitch: the spherical system.",
                    ),
                    eq(
                        r"\omega \cdot v\ (\text{planar})",
                        v.planar_product,
                        "eq:c-planar",
                        note="Rotations about axes parallel to $\\hat z$ and translations normal to it: "
                        "pitch 0 for every "
                        "combination (II-A with a zero pitch).",
                    ),
                ],
            },
            {
                "title": "The labels",
                "text": "From the rank $r$ of $J_\\omega$, the translations $t$, "
                "the coupled translations $k$, "
                "their cosines with the complement of the rotation axes $k_\\perp$ and which finite principal pitches "
                "coincide (docs/systems.md): " + labels + ". Orders 4 and 5 take the label of their reciprocal "
                "system (orders 2 and 1).",
                "equations": [],
            },
        ],
        "notes": [],
    }


DOCS = {
    "one_two_dof.tex": doc_one_two_dof,
    "three_dof.tex": doc_three_dof,
    "n_dof.tex": doc_n_dof,
    "h_basis.tex": doc_h_basis,
    "singularities.tex": doc_singularities,
    "symmetric_eigen.tex": doc_symmetric_eigen,
    "rps3.tex": doc_rps3,
    "systems.tex": doc_systems,
}


def documents() -> dict[str, str]:
    return {name: render_latex("derivation.tex.jinja", doc=f()) for name, f in DOCS.items()}


def _holds(ok: bool, what: str, text: str) -> str:
    """The sentence for a check that the derivation made; a failed check stops the build."""
    check(ok, what)
    return text
