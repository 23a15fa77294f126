"""The symmetric eigen-solver document (``generated/latex/symmetric_eigen.tex``)."""

from __future__ import annotations

import sympy

from .. import (
    symmetric_eigen,
)
from ._display import (
    _matrix,
    _sci,
    eq,
)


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
