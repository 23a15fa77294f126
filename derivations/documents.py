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

from . import check, h_basis, n_dof, one_two_dof, rps3, singularities, symmetric_eigen, three_dof

L = sympy.latex


def eq(lhs: str, rhs, label: str, note: str = "", before: str = "", width: int = 90, var=None) -> dict:
    lines = polynomial_lines(lhs, rhs, var, width=width) if var is not None else equation_lines(lhs, rhs, width=width)
    return {"lines": lines, "label": label, "note": note, "text_before": before}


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
                        r"h_1, h_2",
                        r"\tfrac12\bigl(h_1 + h_2 - d \tan\tfrac{\varphi}{2}\bigr),\ "
                        r"\tfrac12\bigl(h_1 + h_2 + d \cot\tfrac{\varphi}{2}\bigr)",
                        "eq:2dof-half",
                        note=(
                            "In the half angle (paper eqs. 7-8); the derivation checks the identity "
                            + _holds(t.matches_paper, "2-DOF half-angle identity (eqs. 7-8)", "and it holds.")
                        ),
                    ),
                ],
            },
        ],
        "notes": [],
    }


def doc_three_dof() -> dict:
    t = three_dof.three_dof()
    from .metric import unit_screw_metric

    um = unit_screw_metric(3)
    N2, N1, N0 = t.N_coefficients
    notes = [
        "Eq. (10) as printed gives the phase as $\\cos\\varphi = c_{12}c_{23}c_{31}$; the roots of eq. (9) need "
        "$\\cos\\psi = 3\\sqrt3\\,c_{12}c_{13}c_{23}/S^{3/2}$ (the printed phase "
        + ("does not" if not t.paper_phase_is_cosine_of_roots else "does")
        + " reproduce the roots at random angles).",
        "The eigenvector of eq. (12) is printed with $(1 + \\lambda_i)$; the adjugate of $(\\lambda I - g)$ has "
        f"$(\\lambda_i - 1)$: the printed vector's residual $|g v - \\lambda v|$ is {t.paper_eigenvector_residual:.3g} "
        "at $c = (0.3, -0.2, 0.5)$.",
        "The coefficient $a_1$ of eq. (12) is printed linear in the cosines; the derived $N_1$ is "
        "quadratic in them and carries the distance terms $-\\sum c_{ij}d_{ij}s_{ij}$ ($N = -p_0/2$; the paper's "
        "$a_k$ correspond to $-2N_k$).",
    ]
    return {
        "title": "Principal twists of three-degree-of-freedom motions",
        "source": "derivations/three_dof.py",
        "summary": (
            "Three unit screws with pitches $h_i$, cosines $c_{ij}$, sines $s_{ij}$ and distances $d_{ij}$ "
            "($i < j$; the paper's $c_{31}$ is $c_{13}$ here). All formulas below are computed by the derivation."
        ),
        "sections": [
            {
                "title": "The setting",
                "text": "",
                "equations": [eq("g", _matrix(um.g), "eq:3dof-g"), eq("g_0", _matrix(um.g0), "eq:3dof-g0", width=70)],
            },
            {
                "title": "The dual characteristic polynomial",
                "text": "Its real part is the paper's eq. (9)" + _holds(t.eq9_holds, "3-DOF eq. (9)", " (checked)."),
                "equations": [
                    eq(r"p(\lambda)", t.charpoly_real, "eq:3dof-p", var=t.lam),
                    eq(r"p_0(\lambda)", t.charpoly_dual, "eq:3dof-p0", var=t.lam),
                    eq(r"p(1 + \mu)", t.depressed, "eq:3dof-depressed", var=sympy.Symbol("mu", real=True)),
                ],
            },
            {
                "title": "Cardan's trigonometric roots",
                "text": "With $\\mu = 2\\sqrt{S/3}\\cos\\phi$ the depressed cubic becomes "
                "$2(S/3)^{3/2}\\cos3\\phi - 2c_{12}c_{13}c_{23}$, so:",
                "equations": [
                    eq(r"\cos\psi", t.cos_psi, "eq:3dof-psi"),
                ]
                + [eq(rf"\lambda_{k + 1}", r, f"eq:3dof-root{k + 1}") for k, r in enumerate(t.roots)],
            },
            {
                "title": "Dual parts and pitches",
                "text": "$\\lambda_0 = -p_0(\\lambda)/p'(\\lambda)$ and $h = \\lambda_0/(2\\lambda) = "
                "N(\\lambda)/(\\lambda p'(\\lambda))$ "
                "with $N = -p_0/2 = N_2\\lambda^2 + N_1\\lambda + N_0$:",
                "equations": [
                    eq(r"N_2", N2, "eq:3dof-N2"),
                    eq(r"N_1", N1, "eq:3dof-N1"),
                    eq(r"N_0", N0, "eq:3dof-N0"),
                    eq(r"h(\lambda)", r"\frac{N_2\lambda^2 + N_1\lambda + N_0}{\lambda\,p'(\lambda)}", "eq:3dof-h"),
                ],
            },
            {
                "title": "Eigenvectors",
                "text": "The third column of $\\operatorname{adj}(\\lambda I - g)$:",
                "equations": [eq(r"\theta(\lambda)", _matrix(list(t.eigenvector)), "eq:3dof-v")],
            },
        ],
        "notes": notes,
    }


def doc_n_dof() -> dict:
    n_dof.n_dof()
    return {
        "title": "Principal twists of n-degree-of-freedom motions",
        "source": "derivations/n_dof.py",
        "summary": (
            "Cauchy-Binet over the dual numbers: the principal $k$-minors of $\\hat g = \\hat J^T\\hat J$ vanish "
            "for $k > 3$, so the characteristic polynomial is $\\hat\\lambda^{n-3}$ times a residual dual cubic "
            "(checked exactly on random rational Jacobians for $n = 4, 5, 6$)."
        ),
        "sections": [
            {
                "title": "Factorisation (eq. 13)",
                "text": "",
                "equations": [
                    eq(
                        r"\det(\hat\lambda I - \hat g)",
                        r"\hat\lambda^{n-3}\bigl(\hat\lambda^3 - \hat a_1\hat\lambda^2"
                        r" + \hat a_2\hat\lambda - \hat a_3\bigr)",
                        "eq:ndof-factor",
                    ),
                    eq(r"\hat a_1", r"\sum_i \langle \hat J_i, \hat J_i\rangle", "eq:ndof-a1"),
                    eq(
                        r"\hat a_2",
                        r"\sum_{i<j} \langle \hat J_i\times\hat J_j,\ \hat J_i\times\hat J_j\rangle",
                        "eq:ndof-a2",
                    ),
                    eq(r"\hat a_3", r"\sum_{i<j<k} \det\bigl[\hat J_i\ \hat J_j\ \hat J_k\bigr]^2", "eq:ndof-a3"),
                ],
            }
        ],
        "notes": [
            "The paper writes the residual cubic with coefficients a_{n-1}, a_{n-2}, a_{n-3}; here they are "
            "-a1-hat, a2-hat, -a3-hat."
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
                "equations": [eq(rf"c_{3 - k}", c, f"eq:h3-c{3 - k}") for k, c in enumerate(p3.coefficients)],
            },
            {
                "title": "The reduction T = T1 T2 T3 (paper section 2.4)",
                "text": "$T_1$: the eigenvectors $q_i$ of $g$; $T_2 = \\Lambda^{-1/2}$, so that $T^T g\\,T = I$; "
                "$T_3$: the "
                "eigenvectors of $C = T_2T_1^Tg_0T_1T_2$, whose eigenvalues are $2h$.",
                "equations": [eq(r"C_{ij}", r"\frac{q_i^T g_0\, q_j}{\sqrt{\lambda_i\lambda_j}}", "eq:h-C")],
            },
            {
                "title": "A pure translation in the system (rank n - 1)",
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
    r = singularities.rps3_conditions()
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
                "text": "$\\det J_{\\eta\\theta}$ in the leg lengths $l_i$ and the passive angles $\\theta_i$ "
                "(expanded). "
                "The rotation and translation conditions in $(l, \\theta)$ ($\\operatorname{Re}\\hat a_2$ and "
                "$|J_vz|^2$, derivations.singularities.rps3_conditions) are too large to print usefully.",
                "equations": [eq(r"\det J_{\eta\theta}", sympy.expand(r.gain), "eq:s-rps-gain")],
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
    eqs = [eq(rf"\eta_{i + 1}", c, f"eq:r-eta{i + 1}") for i, c in enumerate(r.constraints)]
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
