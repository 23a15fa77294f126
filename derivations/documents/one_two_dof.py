"""The 1- and 2-DOF document (``generated/latex/one_two_dof.tex``)."""

from __future__ import annotations

import sympy

from .. import (
    one_two_dof,
    readable,
)
from ..metric import unit_screw_metric
from ._display import (
    _RAW,
    _holds,
    _matrix,
    _pretty_dual_root,
    eq,
)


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
