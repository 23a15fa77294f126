"""The 3-RPS document (``generated/latex/rps3.tex``)."""

from __future__ import annotations

import sympy

from .. import (
    check,
    printed,
    rps3,
)
from ._display import (
    eq,
)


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
