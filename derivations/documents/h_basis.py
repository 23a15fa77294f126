"""The h-basis (Ball's principal screws) document (``generated/latex/h_basis.tex``)."""

from __future__ import annotations

import sympy

from .. import (
    h_basis,
    presentation,
    readable,
)
from ..metric import unit_screw_metric
from ._display import (
    _RAW,
    _holds,
    _poly_in,
    eq,
)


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
