"""The singularities document (``generated/latex/singularities.tex``)."""

from __future__ import annotations

from .. import (
    presentation,
    singularities,
)
from ._display import (
    eq,
)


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
