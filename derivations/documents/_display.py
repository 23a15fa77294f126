"""The documents' shared display helpers: numbered equations, line breaking, prose for bounds."""

from __future__ import annotations

import sympy

from screwsym.latex import equation_lines, polynomial_lines

from .. import (
    check,
    one_two_dof,
)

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


def _sci(x: float) -> str:
    """A bound such as 1.1e-05 in words for prose: "1.1 times ten to the minus 5"."""
    m, e = f"{x:.1e}".split("e")
    return f"{m} times ten to the minus {abs(int(e))}" if int(e) < 0 else f"{m} times ten to the {int(e)}"


def _holds(ok: bool, what: str, text: str) -> str:
    """The sentence for a check that the derivation made; a failed check stops the build."""
    check(ok, what)
    return text
