"""The n-DOF document (``generated/latex/n_dof.tex``)."""

from __future__ import annotations

import sympy

from .. import (
    n_dof,
    n_dof_general,
    one_two_dof,
    presentation,
)
from ..metric import unit_screw_metric
from ._display import (
    _RAW,
    _matrix,
    _pretty_dual_root,
    eq,
)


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
