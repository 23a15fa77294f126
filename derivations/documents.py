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

from . import check, h_basis, n_dof, one_two_dof, presentation, printed, rps3, singularities, symmetric_eigen, three_dof

L = sympy.latex


_VARPHI = {
    sympy.Symbol("phi", real=True): sympy.Symbol("varphi", real=True),
    sympy.Symbol("phi", positive=True): sympy.Symbol("varphi", positive=True),
}


def eq(lhs: str, rhs, label: str, note: str = "", before: str = "", width: int = 90, var=None, paper: str = "") -> dict:
    """One numbered display; ``paper`` names the paper's equation it corresponds to (``"(9)"``)."""
    if isinstance(rhs, sympy.Basic):
        rhs = rhs.xreplace(_VARPHI)  # one angle symbol everywhere: \varphi
    lines = polynomial_lines(lhs, rhs, var, width=width) if var is not None else equation_lines(lhs, rhs, width=width)
    return {"lines": lines, "label": label, "note": note, "text_before": before, "paper": paper}


def _raw(expr) -> str:
    """An unevaluated expression's LaTeX in the order it was built (derived, never typed)."""
    return L(expr, order="none")


def _poly_in(var, names: list[str], coeffs) -> sympy.Expr:
    """``Σ name_k var^k`` for the named coefficients (the structure of a derived polynomial)."""
    n = len(coeffs) - 1
    return sympy.Add(*[sympy.Symbol(nm) * var ** (n - k) for k, nm in enumerate(names)])


def _matrix(M) -> str:
    return L(sympy.Matrix(M))


def doc_one_two_dof() -> dict:
    o = one_two_dof.one_dof()
    t = one_two_dof.two_dof()
    from .metric import unit_screw_metric

    um = unit_screw_metric(2)
    l1, l2 = t.eigenvalues
    return {
        "title": "Principal twists of one- and two-degree-of-freedom motions",
        "source": "derivations/one_two_dof.py",
        "summary": (
            "The dual metric of unit screws, its dual characteristic polynomial, roots, eigenvectors "
            "and pitches, derived with screwsym's dual algebra; $c = \\cos\\varphi_{12}$, "
            "$s = \\sin\\varphi_{12}$, $d = d_{12}$ (angle and distance along the common normal)."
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
                    eq(r"h", o.pitch, "eq:1dof-h"),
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
                "text": "Real part $p$ and dual part $p_0$ of $\\det(\\hat\\lambda I - \\hat g)$:",
                "equations": [
                    eq(r"p(\lambda)", t.charpoly_real, "eq:2dof-p", var=t.lam),
                    eq(r"p_0(\lambda)", t.charpoly_dual, "eq:2dof-p0", var=t.lam),
                ],
            },
            {
                "title": "Roots, eigenvectors and pitches",
                "text": "$\\lambda_0 = -p_0(\\lambda)/p'(\\lambda)$, which equals $\\theta^T g_0\\theta$ for the "
                "unit eigenvector (checked).",
                "equations": [
                    eq(r"\hat\lambda_1", l1[0] + sympy.Symbol(r"\varepsilon") * l1[1], "eq:2dof-l1"),
                    eq(r"\hat\lambda_2", l2[0] + sympy.Symbol(r"\varepsilon") * l2[1], "eq:2dof-l2"),
                    eq(r"\theta_1", _matrix(list(t.eigenvectors[0])), "eq:2dof-v1"),
                    eq(r"\theta_2", _matrix(list(t.eigenvectors[1])), "eq:2dof-v2"),
                    eq(r"h_1", t.pitches[0], "eq:2dof-h1"),
                    eq(r"h_2", t.pitches[1], "eq:2dof-h2"),
                    eq(
                        r"h_1",
                        t.half_angle[0],
                        "eq:2dof-half1",
                        paper="(8)",
                        before="In the half angle ($c = \\cos\\varphi$, $s = \\sin\\varphi$):",
                    ),
                    eq(
                        r"h_2",
                        t.half_angle[1],
                        "eq:2dof-half2",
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
    pr = printed.printed_three_dof()
    from .metric import unit_screw_metric

    um = unit_screw_metric(3)
    lam = t.lam
    names = {presentation.S: fm.S_def, presentation.H: fm.H_def}
    qn = [r"q_{2}", r"q_{1}", r"q_{0}"]
    nn = [r"N_{2}", r"N_{1}", r"N_{0}"]
    S_, H_ = presentation.S, presentation.H
    dp = sympy.diff(fm.p, lam)
    h_form = _poly_in(lam, nn, fm.N) / (lam * dp)
    check(
        sympy.simplify(h_form.subs(dict(zip([sympy.Symbol(x) for x in nn], fm.N, strict=True))).subs(names) - t.pitch)
        == 0,
        "h = N/(λp') in the named coefficients",
    )

    def tex(e) -> str:
        return L(e.xreplace({}), order="none") if not isinstance(e, str) else e

    defect = sympy.factor(pr.a0_h_defect).subs(fm.H_def, H_).subs(fm.S_def, S_)
    notes = [
        {
            "text": "Eq. (10), the phase. The print gives the pair $\\cos\\varphi = c_{12}c_{23}c_{31}$, "
            "$\\sin\\varphi = \\sqrt{S^3/27 - c_{12}^2c_{23}^2c_{31}^2}$ (the OCR loses the radical). "
            "As printed, $\\cos^2\\varphi + \\sin^2\\varphi = S^3/27$, not 1. Read literally "
            "($\\varphi = \\arccos(c_{12}c_{23}c_{31})$) the roots are "
            + ("right" if pr.literal_roots_ok else "wrong")
            + " at random cosines. Read as the direction of the pair, whose common factor is $(S/3)^{3/2}$, "
            + ("it is exactly" if pr.pair_is_scaled_psi else "it is not")
            + " Cardan's phase: $(\\cos\\varphi, \\sin\\varphi) = (S/3)^{3/2}(\\cos\\psi, \\sin\\psi)$, and the roots "
            "are " + ("exact" if pr.pair_roots_ok else "wrong") + ". This second reading is the one tested "
            "and used; the missing normalisation may be an OCR loss rather than a misprint.",
            "equations": [],
        },
        {
            "text": "Eqs. (11)-(12), the constant coefficient. The printed $a_0$ has the $H$-term "
            "$H(S - 4c_{12}c_{23}c_{31})$; its distance terms (read with $s_{ij}$, which the OCR drops) are those "
            "of $p_0$, but the derived constant coefficient $q_0$ of $p_0$ (eq. $\\ref{eq:3dof-q0}$) "
            "differs from $a_0$ by",
            "equations": [eq(r"q_0 - a_0", defect, "eq:3dof-a0-defect", paper="(12)")],
        },
        {
            "text": "Eqs. (11)-(12), the scale. The denominator of eq. (11) is $\\lambda p'(\\lambda)$ and "
            "$h = -p_0/(2\\lambda p')$, so the numerator must be $p_0/2$. The printed $a_2 = -2H$ "
            + ("equals" if pr.a2_fits_p0 else "does not equal")
            + " $q_2$ and the distance terms of $a_0$ "
            + ("equal" if pr.a0_distance_fits_p0 else "do not equal")
            + " those of $q_0$ (scale $p_0$), while $a_1$ "
            + ("fits" if pr.a1_fits_half_p0 else "does not fit")
            + " $q_1/2$ (scale $p_0/2$) up to the distance terms it lacks altogether:",
            "equations": [eq(r"a_1 - \tfrac12 q_1", pr.a1_defect, "eq:3dof-a1-defect", paper="(12)")],
            "after": "With every $a_k$ at the scale $p_0$, eq. (11) gives "
            + ("$2h$" if pr.all_p0_gives_2h else "not $2h$")
            + f" identically. As printed (eqs. 11-12) it is off by {pr.printed_pitch_error:.3g} at a random "
            f"configuration; with $a_k = q_k/2$ it is off by {pr.corrected_pitch_error:.1g}. The OCR shows $a_1$ "
            "linear in the cosines; only the quadratic reading $H(2 - S) + h_1c_{23}^2 + h_2c_{31}^2 + h_3c_{12}^2$ "
            "fits, so that is taken as an OCR loss.",
        },
        {
            "text": "The eigenvector (printed after eq. 12) has its first two components swapped and "
            "$(1 + \\lambda_i)$ where the adjugate (eq. $\\ref{eq:3dof-v}$) has $(\\lambda_i - 1)$. Residual "
            "$|g\\theta - \\lambda\\theta|/|\\theta|$ at a root, random cosines: as printed "
            f"{pr.eigenvector_residuals['printed']:.3g}; swap fixed only {pr.eigenvector_residuals['swap fixed']:.3g}; "
            f"sign fixed only {pr.eigenvector_residuals['sign fixed']:.3g}; both fixed "
            f"{pr.eigenvector_residuals['both']:.1g}. The printed vector:",
            "equations": [eq(r"\theta_i^{\mathrm{print}}", _matrix(list(pr.eigenvector)), "eq:3dof-v-print")],
        },
    ]
    roots = [
        eq(rf"\lambda_{{{k}}}", _raw(r), f"eq:3dof-root{k}", paper="(10)" if k == 2 else "")
        for k, r in enumerate(fm.roots)
    ]
    return {
        "title": "Principal twists of three-degree-of-freedom motions",
        "source": "derivations/three_dof.py",
        "summary": (
            "Three unit screws with pitches $h_i$, cosines $c_{ij}$, sines $s_{ij}$ and distances $d_{ij}$ "
            "($i < j$; the paper's $c_{31}$ is $c_{13}$ here). All formulas below are computed by the derivation "
            "(derivations/three_dof.py, grouped by derivations/presentation.py and checked equal to the expanded "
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
                "text": "$\\det(\\hat\\lambda I - \\hat g) = p(\\lambda) + \\varepsilon\\,p_0(\\lambda)$, "
                "with $\\hat\\lambda = \\lambda + \\varepsilon\\lambda_0$ expanded to first order. Its real part "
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
                "text": "With $\\mu = 2\\sqrt{S/3}\\cos(\\psi/3)$ the depressed cubic becomes "
                "$2(S/3)^{3/2}\\cos\\psi - 2c_{12}c_{13}c_{23}$ (checked), so the three real roots, $k = 0, 1, 2$, are "
                "in one form:",
                "equations": [
                    eq(r"\psi", L(sympy.acos(fm.cos_psi), inv_trig_style="full"), "eq:3dof-psi", paper="(10)")
                ]
                + roots
                + [],
            },
            {
                "title": "Dual parts and pitches",
                "text": "$\\lambda_0 = -p_0(\\lambda)/p'(\\lambda)$ and $h = \\lambda_0/(2\\lambda)$; "
                "with $N = -p_0/2 = N_2\\lambda^2 + N_1\\lambda + N_0$:",
                "equations": [eq(r"h(\lambda)", h_form, "eq:3dof-h", paper="(11)")]
                + [eq(n, c, f"eq:3dof-N{2 - k}", paper="(12)") for k, (n, c) in enumerate(zip(nn, fm.N, strict=True))],
            },
            {
                "title": "Eigenvectors",
                "text": "The third column of $\\operatorname{adj}(\\lambda I - g)$, in $\\mu = \\lambda - 1$:",
                "equations": [eq(r"\theta(\lambda)", _matrix(list(fm.eigenvector)), "eq:3dof-v")],
            },
        ],
        "notes": notes,
    }


def doc_n_dof() -> dict:
    nd = n_dof.n_dof()
    ex = presentation.n_dof_example()
    a1, a2, a3, a4 = ex.coefficients

    def dual(x):
        return _raw(sympy.Add(x[0], sympy.Mul(x[1], ex.eps, evaluate=False), evaluate=False))

    return {
        "title": "Principal twists of n-degree-of-freedom motions",
        "source": "derivations/n_dof.py",
        "summary": (
            "Cauchy-Binet over the dual numbers: the principal $k$-minors of $\\hat g = \\hat J^T\\hat J$ are sums of "
            "squared $k$-minors of the $3 \\times n$ matrix $\\hat J$, so they vanish for $k > 3$ and the "
            "characteristic polynomial is $\\hat\\lambda^{n-3}$ times a residual dual cubic "
            "$\\hat\\lambda^3 - \\hat a_1\\hat\\lambda^2 + \\hat a_2\\hat\\lambda - \\hat a_3$, with "
            "$\\hat a_1 = \\sum_i\\langle\\hat J_i, \\hat J_i\\rangle$, "
            "$\\hat a_2 = \\sum_{i<j}\\langle\\hat J_i\\times\\hat J_j, \\hat J_i\\times\\hat J_j\\rangle$ and "
            "$\\hat a_3 = \\sum_{i<j<k}\\det[\\hat J_i\\,\\hat J_j\\,\\hat J_k]^2$. The derivation checks this exactly "
            f"on random rational Jacobians for $n = {', '.join(map(str, nd.checked_n))}$ "
            + ("and, for $n = 3$, $\\hat a_3 = \\det\\hat g$ symbolically." if nd.a3_is_det_for_n3 else ".")
            + " The displays below are one of those checks, computed."
        ),
        "sections": [
            {
                "title": "The factorisation on a checked example",
                "text": "A rational $3 \\times 4$ dual Jacobian (seeded, from the derivation's check):",
                "equations": [
                    eq(r"J_\omega", _matrix(ex.jacobian_re), "eq:ndof-Jw"),
                    eq(r"J_v", _matrix(ex.jacobian_du), "eq:ndof-Jv"),
                    eq(
                        r"\det(\hat\lambda I - \hat g)",
                        _raw(ex.factored),
                        "eq:ndof-factor",
                        paper="(13)",
                        before="The dual Faddeev-LeVerrier recursion gives $\\hat a_4 = " + dual(a4) + "$ and",
                    ),
                    eq(
                        r"\sum_i\langle\hat J_i, \hat J_i\rangle",
                        dual(ex.trace),
                        "eq:ndof-a1",
                        note="equal to $\\hat a_1$ (checked).",
                    ),
                    eq(
                        r"\sum_{i<j}\langle\hat J_i\times\hat J_j, \hat J_i\times\hat J_j\rangle",
                        dual(ex.cauchy_binet[0]),
                        "eq:ndof-a2",
                        note="equal to $\\hat a_2$ (checked).",
                    ),
                    eq(
                        r"\sum_{i<j<k}\det[\hat J_i\,\hat J_j\,\hat J_k]^2",
                        dual(ex.cauchy_binet[1]),
                        "eq:ndof-a3",
                        note="equal to $\\hat a_3$ (checked).",
                    ),
                ],
            }
        ],
        "notes": [
            "Eq. (13) writes the residual cubic with coefficients $a_{n-1}, a_{n-2}, a_{n-3}$; here they are "
            "$-\\hat a_1$, $\\hat a_2$, $-\\hat a_3$. The print's $a_{n-1} = -n$ is the real part only: the dual "
            "trace is $n + 2\\varepsilon\\sum_i h_i$ for unit screws."
        ],
    }


def doc_h_basis() -> dict:
    p = h_basis.two_dof_pencil()
    p3 = h_basis.three_dof_pencil()
    rd = h_basis.rank_deficient()
    return {
        "title": "The h-basis: Ball's principal screws",
        "source": "derivations/h_basis.py",
        "summary": "Stationary pitches of $\\theta^T g_0\\theta / (2\\theta^T g\\theta)$: the roots of $\\det(g_0 - "
        "2h\\,g) = 0$.",
        "sections": [
            {
                "title": "Two degrees of freedom",
                "text": "",
                "equations": [
                    eq(r"\det(g_0 - 2h\,g)", p.pencil, "eq:h-pencil", var=p.h),
                    eq(
                        r"h_{a,b}",
                        r"p_0 \pm m",
                        "eq:h-roots",
                        note="The roots equal the cylindroid's "
                        + _holds(p.matches_cylindroid, "the 2-DOF pencil equals the cylindroid", "(checked)."),
                    ),
                    eq(r"p_0", p.p0, "eq:h-p0"),
                    eq(r"m", p.m, "eq:h-m"),
                ],
            },
            {
                "title": "Three degrees of freedom",
                "text": "$\\det(g_0 - 2h\\,g) = c_3h^3 + c_2h^2 + c_1h + c_0$ for three unit screws"
                + (" ($c_3 = -8\\det g$, checked):" if p3.leading_is_det else ":"),
                "equations": [
                    eq(rf"c_{3 - k}", c, f"eq:h3-c{3 - k}")
                    for k, c in enumerate(presentation.pencil_forms().coefficients)
                ],
            },
            {
                "title": "The reduction to normal form (paper section 2.4)",
                "text": "$T_1$: the eigenvectors $q_i$ of $g$; $T_2 = \\Lambda^{-1/2}$, so that $T^T g\\,T = I$; "
                "$T_3$: the "
                "eigenvectors of $C = T_2T_1^Tg_0T_1T_2$, whose eigenvalues are $2h$.",
                "equations": [eq(r"C_{ij}", r"\frac{q_i^T g_0\, q_j}{\sqrt{\lambda_i\lambda_j}}", "eq:h-C")],
            },
            {
                "title": "A pure translation in the system",
                "text": "In the eigenbasis of $g = \\operatorname{diag}(l_1, l_2, 0)$, $g_0 = [A, b; b^T, 0]$ "
                "($z^Tg_0z = 0$ "
                "because $J_\\omega z = 0$). If $b \\ne 0$ there is one finite pitch and a $-\\infty/+\\infty$ pair:",
                "equations": [
                    eq("h", rd.pitch, "eq:h-rank2"),
                    eq(r"\theta", _matrix(list(rd.theta)), "eq:h-rank2-theta", width=70),
                ],
            },
        ],
        "notes": [
            "The paper's 3-RPS h-basis prints $\\pm2.86\\times10^7$ for two pitches: they are exactly infinite ($g$ is "
            "singular); screwsym reports $-\\infty/+\\infty$ with the limiting translation."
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
                    eq(r"\operatorname{Re}\det\hat g\ (n=2)", c2.real_det, "eq:s-2", note="$= \\sin^2\\varphi_{12}$."),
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
                "collected by the $l_i$ with $s_i = \\sin\\theta_i$, $c_i = \\cos\\theta_i$. "
                "The rotation and translation conditions in $(l, \\theta)$ ($\\operatorname{Re}\\hat a_2$ and "
                "$|J_vz|^2$, derivations.singularities.rps3_conditions) are too large to print usefully.",
                "equations": [eq(r"\det J_{\eta\theta}", presentation.rps3_gain_form(), "eq:s-rps-gain")],
            },
        ],
        "notes": [],
    }


def doc_symmetric_eigen() -> dict:
    dc = symmetric_eigen.deviatoric_cubic()
    jr = symmetric_eigen.jacobi_rotation()
    oc = symmetric_eigen.orthonormal_completion()
    return {
        "title": "The stable closed-form symmetric eigen-solver of the kernels",
        "source": "derivations/symmetric_eigen.py",
        "summary": (
            "Shift by the mean, scale, take the best separated Cardan root, its adjugate eigenvector, "
            "deflate with an orthonormal completion, finish with a $2\\times2$ Jacobi rotation."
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
                    eq("u", _matrix(list(oc.u)), "eq:e-u"),
                    eq("w", _matrix(list(oc.w)), "eq:e-w"),
                    eq("t", jr.tangent, "eq:e-t"),
                    eq(r"e_1, e_2", r"a - t\,b,\quad d + t\,b", "eq:e-eig"),
                ],
            }
        ],
        "notes": [],
    }


def doc_rps3() -> dict:
    r = rps3.rps3()
    eqs = [eq(rf"\eta_{i + 1}", c, f"eq:r-eta{i + 1}") for i, c in enumerate(presentation.rps3_constraints())]
    eqs += [
        eq(rf"J_{{\eta\theta}}[{i + 1},{j + 1}]", r.J_eta_passive[i, j], f"eq:r-jp{i}{j}")
        for i in range(3)
        for j in range(3)
        if r.J_eta_passive[i, j] != 0
    ]
    pts = [eq(rf"S_{i + 1}", _matrix(list(P)), f"eq:r-S{i + 1}", width=70) for i, P in enumerate(r.points)]
    return {
        "title": "The 3-RPS specialised",
        "source": "derivations/rps3.py",
        "summary": (
            "Base circumradius 1, platform circumradius 1/2 (MATH.md section 6). The equivalent dual "
            "Jacobian is eq. (16) with the adjugate of $J_{\\eta\\theta}$; its entries are evaluated by the "
            "kernel rps3_jacobian from the blocks below."
        ),
        "sections": [
            {"title": "The platform points", "text": "", "equations": pts},
            {"title": "Constraints and their passive Jacobian", "text": "", "equations": eqs},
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
}


def documents() -> dict[str, str]:
    return {name: render_latex("derivation.tex.jinja", doc=f()) for name, f in DOCS.items()}


def _holds(ok: bool, what: str, text: str) -> str:
    """The sentence for a check that the derivation made; a failed check stops the build."""
    check(ok, what)
    return text
