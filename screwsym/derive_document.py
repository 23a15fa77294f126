"""The LaTeX document of a derivation (``screwsym derive FILE --latex``): every displayed
formula is a field of the :class:`~screwsym.derive.Derivation`, laid out by the
``derivation.tex.jinja`` template like the built-in derivation documents."""

from __future__ import annotations

import contextvars
import re

from .derive import Derivation, adjugate_form, pitch_formula
from .lazy import sympy

__all__ = ["latex_document"]


def _symbol_tex(s) -> str | None:
    """``\\mathrm{hp}`` for a multi-letter name that is not a Greek letter (SymPy prints ``hp`` as
    the product ``hp``), with its subscript; None where SymPy's own form is right."""
    from sympy.printing.conventions import split_super_sub
    from sympy.printing.latex import greek_letters_set

    base, sup, sub = split_super_sub(s.name)
    if len(base) <= 1 or base.lower() in greek_letters_set or base in ("varphi", "vartheta", "varepsilon"):
        return None
    out = rf"\mathrm{{{base}}}"
    if sub:
        out += "_{" + " ".join(sub) + "}"
    if sup:
        out += "^{" + " ".join(sup) + "}"
    return out


_RENAME: contextvars.ContextVar = contextvars.ContextVar("rename", default=None)


def _shown(e):
    """``e`` with multi-letter symbols replaced by symbols named ``\\mathrm{…}`` (for display)."""
    ren = _RENAME.get()
    if isinstance(e, str) or not ren:
        return e
    return sympy.sympify(e).xreplace(ren)


def _L(e) -> str:
    return sympy.latex(_shown(e))


def _breakable(e, width: int = 90):
    """``e`` for display: as it is when every term fits a line, else expanded into terms that do."""
    e = sympy.sympify(e)
    if len(_L(e)) <= width or all(len(_L(t)) <= width for t in sympy.Add.make_args(e)):
        return e
    if e.is_Mul and sum(1 for a in e.args if a.is_Add) == 1:
        return e  # a coefficient times one sum: equation_lines breaks inside the sum
    return sympy.expand(e)


def _eq(lhs: str, rhs, label: str, *, var=None, note: str = "", before: str = "", max_lines: int = 40) -> dict:
    from .latex import equation_lines, polynomial_lines

    rhs = _shown(rhs)
    if var is not None and sympy.sympify(rhs).has(var):
        lines = polynomial_lines(lhs, rhs, var, width=90)
        if len(lines) > max_lines:
            lines = lines[:max_lines] + [r"&\quad + \dots \text{ (%d more lines)}" % (len(lines) - max_lines)]
    else:
        lines = equation_lines(lhs, rhs if isinstance(rhs, str) else _breakable(rhs), width=90, max_lines=max_lines)
    return {"lines": lines, "label": label, "note": note, "text_before": before, "paper": ""}


def _group(items: list[tuple[str, object]], label: str, before: str = "", max_lines: int = 40) -> dict:
    """Several short equations in one align (one number), each broken as needed."""
    from .latex import equation_lines

    lines: list[str] = []
    for lhs, rhs in items:
        lines += equation_lines(lhs, _breakable(_shown(rhs)), width=90, max_lines=max_lines)
    return {"lines": lines, "label": label, "note": "", "text_before": before, "paper": ""}


def latex_document(d: Derivation, *, source: str = "") -> str:
    """The derivation ``d`` as a LaTeX document in the style of the built-in derivation documents.

    Every displayed formula is a field of ``d`` (nothing is typed in); expressions longer than
    40 lines are cut with a note of how many lines were left out.
    """
    syms = set(d.parameters) | set(d.variables) | set(d.passive) | {sympy.Symbol(k) for k in d.defaults}
    ren = {}
    for x in syms:
        t = _symbol_tex(x)
        if t is not None:
            ren[x] = sympy.Symbol(t, **x.assumptions0)
            ren[sympy.Symbol(x.name)] = ren[x]
    token = _RENAME.set(ren)
    try:
        return _latex_document(d, source)
    finally:
        _RENAME.reset(token)


def _latex_document(d: Derivation, source: str) -> str:
    from .latex import render_latex

    lam, h, n = d.lam, d.h, d.n
    closed = d.denominator != 1
    var_tex = ", ".join(f"${_L(v)}$" for v in d.variables + d.passive)
    par_tex = ", ".join(f"${_L(sympy.Symbol(k))}$ (default {float(v):g})" for k, v in d.defaults.items()) or "none"
    if not d.defaults and d.parameters:
        par_tex = ", ".join(f"${_L(p)}$" for p in d.parameters)
    N = d.explicit(sympy.Matrix(d.numerator.re.tolist())), d.explicit(sympy.Matrix(d.numerator.du.tolist()))
    jw = [(rf"(J_\omega)_{{{i + 1}{j + 1}}}", N[0][i, j]) for j in range(n) for i in range(3)]
    jv = [(rf"(J_v)_{{{i + 1}{j + 1}}}", N[1][i, j]) for j in range(n) for i in range(3)]
    setting = []
    if d.loop is not None:
        m = d.loop.J_eta_passive.shape[0]
        Ea, Ep = d.loop.J_eta_actuated, d.loop.J_eta_passive
        eth = [(rf"(J_{{\eta\theta}})_{{{i + 1}{j + 1}}}", Ea[i, j]) for i in range(m) for j in range(n)]
        eph = [(rf"(J_{{\eta\varphi}})_{{{i + 1}{j + 1}}}", Ep[i, j]) for i in range(m) for j in range(m)]
        setting += [
            _group(eth, "eq:Jeth", before="The loop equations' Jacobians, actuated:"),
            _group(eph, "eq:Jeph", before="and passive:"),
        ]
    if d.names:
        short = all(len(_L(v)) <= 4000 for v in d.names.values())
        text = (
            "The numerator $N$ of eq. (16) in adjugate form (the results below are in its named entries "
            "$W_{ij}$, $V_{ij}$"
            + ("; they stand for):" if short else "; their explicit forms are too long to print: Derivation.names):")
        )
        m = d.loop.J_eta_passive.shape[0]
        form = adjugate_form(n, m, actuated=r"\theta", passive=r"\varphi")
        setting.append(_group([(r"W + \varepsilon V", form.numerator)], "eq:named", before=text))
        if short:
            setting += [
                _group([(_L(k), v) for k, v in d.names.items() if str(k).lstrip("N")[0] == "W"], "eq:Jw", max_lines=20),
                _group([(_L(k), v) for k, v in d.names.items() if str(k).lstrip("N")[0] == "V"], "eq:Jv", max_lines=20),
            ]
    else:
        setting += [
            _group(jw, "eq:Jw", before="The rotational part of the Jacobian" + (" numerator $N$:" if closed else ":")),
            _group(jv, "eq:Jv", before="Its translational part:"),
        ]
    if closed:
        setting.append(
            _eq(
                r"\det J_{\eta\varphi}",
                d.denominator,
                "eq:detJ",
                before="The Jacobian $\\hat J$ is $N$ divided by $\\det J_{\\eta\\varphi}$ (eq. 16 in adjugate form), "
                "with",
            )
        )
    g_items = [(f"g_{{{i + 1}{j + 1}}}", d.g[i, j]) for i in range(n) for j in range(i, n)]
    g0_items = [(f"g_{{0,{i + 1}{j + 1}}}", d.g0[i, j]) for i in range(n) for j in range(i, n)]
    metric = [
        _group(g_items, "eq:g", before="The real part $g$ of the dual metric $\\hat g$ (upper triangle):"),
        _group(g0_items, "eq:g0", before="Its dual part $g_0$ (upper triangle):"),
    ]
    p, p0 = d.charpoly
    poly = [
        _eq(r"p(\lambda)", p, "eq:p", var=lam),
        _eq(r"p_0(\lambda)", p0, "eq:p0", var=lam),
    ]
    poly += [
        _group([(rf"\operatorname{{Re}}\hat a_{{{k + 1}}}", a[0])], f"eq:a{k + 1}", max_lines=20)
        for k, a in enumerate(d.invariants)
    ]
    roots = []
    if d.cardan is not None:
        c = d.cardan
        a1, P, psi = c.symbols
        roots.append(
            _eq(
                r"\lambda_{k+1}",
                c.general,
                "eq:cardan",
                before="Cardan's trigonometric roots, one formula for the three values of $k$ (0, 1 and 2), decreasing "
                "in $k$ (the three roots are real):",
            )
        )
        roots.append(_group([("a_1", c.a1), ("P", c.P), ("Q", c.Q)], "eq:PQ", before="with"))
        roots.append(_eq(r"\cos\psi", c.cos_psi_form, "eq:psi"))
    elif d.factors:
        fac = sympy.Mul(*[f**m for f, m in d.factors])
        roots.append(_eq(r"p(\lambda)", fac, "eq:pfac", before="$p$ factors over the field of its coefficients:"))
        roots.append(
            _group(
                [(rf"\lambda_{{{k + 1}}}", r) for k, r in enumerate(d.roots)],
                "eq:roots",
                before="so its roots are, factor by factor (decreasing within a factor), in closed form:",
            )
        )
    else:
        roots.append(
            _group(
                [(rf"\lambda_{{{k + 1}}}", r) for k, r in enumerate(d.roots_form)],
                "eq:roots",
                before="The roots, decreasing, in the invariants $\\hat a_k$ above:",
            )
        )
    if closed:
        roots[-1]["note"] = "These are the eigenvalues of $\\hat g$ times the square of $\\det J_{\\eta\\varphi}$."
    pf = sympy.Function("p")(lam), sympy.Function("p_0")(lam)
    pitch = [
        _eq(
            "h(\\lambda)",
            pitch_formula(pf[0], pf[1], lam),
            "eq:h",
            note="At a simple root $\\lambda$: the pitch of its principal twist.",
        ),
        _eq(r"p'(\lambda)", sympy.diff(p, lam), "eq:dp", var=lam),
    ]
    sections = [
        {
            "title": "The mechanism and its Jacobian",
            "text": f"Joint variables {var_tex}; parameters {par_tex}.",
            "equations": setting,
        },
        {"title": "The dual metric", "text": "", "equations": metric},
        {
            "title": "The dual characteristic polynomial",
            "text": "The real part $p$ and the dual part $p_0$ of the characteristic polynomial of $\\hat g$, and "
            "its coefficients, the invariants $\\hat a_k$ (from the highest power down, with alternating signs):",
            "equations": poly,
        },
        {"title": "The eigenvalues", "text": "", "equations": roots},
        {"title": "The pitch formula", "text": "", "equations": pitch},
    ]
    if d.eigenvectors is not None:
        col = [(rf"\theta_{{{i + 1}}}(\lambda)", d.eigenvectors[i, n - 1]) for i in range(n)]
        sections.append(
            {
                "title": "Eigenvectors",
                "text": "The last column of the adjugate of the characteristic matrix of $g$, an eigenvector at a "
                "simple root where it is not zero (any non-zero column is):",
                "equations": [_group(col, "eq:theta")],
            }
        )
    if d.pencil is not None:
        text = (
            "The principal pitches are the roots of:"
            if d.pencil != 0
            else (
                "The pencil vanishes identically (a singular pencil: $g$ and $g_0$ share a null vector, a pure "
                "translation of infinite pitch); the finite pitches come from the range of $g$."
            )
        )
        sections.append(
            {
                "title": "The h-basis pencil",
                "text": text,
                "equations": [_eq(r"\det(g_0 - 2hg)", d.pencil, "eq:pencil", var=h)] if d.pencil != 0 else [],
            }
        )
    sing = [_group([("0", e)], f"eq:loss{k}", before=_prose(k_text)) for k, (k_text, e) in enumerate(d.loss.items())]
    if d.gain is not None:
        sing.append(
            _group(
                [("0", d.gain)],
                "eq:gain",
                before="Gain (the passive joints move with the inputs locked) where "
                "$\\det J_{\\eta\\varphi}$ vanishes, with",
            )
        )
    sections.append({"title": "Singularity conditions", "text": "", "equations": sing})
    ev = _evaluated(d)
    if ev is not None:
        sections.append(ev)
    doc = {
        "title": f"Principal twists of {d.name}",
        "source": source or "screwsym.derive",
        "summary": f"Derived by screwsym.derive ({d.seconds:.1f} s). Every formula below is a field of the derivation.",
        "sections": sections,
        "notes": [],
    }
    # the passive symbols phi_k print as \phi; the documents write \varphi throughout
    return re.sub(r"\\phi(?![A-Za-z])", r"\\varphi", render_latex("derivation.tex.jinja", doc=doc))


def _prose(text: str) -> str:
    """A loss condition's description in words, its invariants as symbols (the condition itself is
    the display that follows)."""
    what, cond = text.split(": ", 1)
    terms = [t.strip() for t in cond.split("=")[:-1]]  # "Re a3 = Re a2 = 0": the terms that vanish
    sym = [re.sub(r"Re a(\d)", r"$\\operatorname{Re}\\hat a_{\1}$", t) for t in terms]
    sym = [t.replace("det(J^T J)", "$\\det(J^TJ)$") for t in sym]
    what = what.replace("(rank of [Jw; Jv] < n)", "(the rank of $[J_\\omega; J_v]$ drops below $n$)")
    return f"{what} where {' and '.join(sym)} {'vanish' if len(sym) > 1 else 'vanishes'}:"


def _evaluated(d: Derivation) -> dict | None:
    """The results at the file's parameters and configuration, next to the formulas: the roots
    of p from the closed forms above, and the analysis of the numeric mechanism (eigenvalues,
    pitches, principal screws: pitch, direction, point). A closed loop's passive joints are solved
    at the configuration first (on the assembly branch of home), and its roots are divided by
    ``det(Jηφ)²`` there (:attr:`Derivation.scale`). None when there is no numeric mechanism (a bare
    Jacobian) or no configuration, or the configuration does not assemble."""
    from .errors import ScrewsymError
    from .principal import analyze

    mech = getattr(d.source, "numeric", None)
    config = getattr(d.source, "default_configuration", None)
    if mech is None or config is None:
        return None
    vals = {sympy.Symbol(k, real=True): sympy.Float(v, 30) for k, v in d.defaults.items()}
    vals.update({sympy.Symbol(k): sympy.Float(v, 30) for k, v in d.defaults.items()})
    vals.update({q: sympy.Float(c, 30) for q, c in zip(d.variables, config, strict=False)})
    theta = tuple(float(c) for c in config)
    phi = ()
    try:
        if d.loop is not None:
            phi = tuple(float(x) for x in mech.solve_passive(theta).phi)
            vals.update({f: sympy.Float(x, 30) for f, x in zip(d.passive, phi, strict=True)})
            J = mech.jacobian(theta, phi)
        else:
            J = mech.jacobian(theta)
        res = analyze(J)
        scale = complex(d.evaluate(d.scale, vals)).real if d.loop is not None else 1.0
        formula = [complex(d.evaluate(r, vals)) / scale for r in d.roots]
    except (ScrewsymError, TypeError, ValueError, ZeroDivisionError):
        return None
    at = [rf"{_L(sympy.Symbol(k))} &= {_n(v)}" for k, v in d.defaults.items()]
    at += [rf"{_L(q)} &= {_n(c)}" for q, c in zip(d.variables, config, strict=False)]
    at += [rf"{_L(f)} &= {_n(x)}" for f, x in zip(d.passive, phi, strict=False)]
    roots = [rf"\lambda_{{{k + 1}}} &= {_n(f.real)}" for k, f in enumerate(formula)]
    modes = [
        rf"\lambda_{{{k + 1}}} &= {_n(m.eigenvalue[0])}, & h_{{{k + 1}}} &= {_n(m.pitch)}"
        for k, m in enumerate(res.omega_basis)
    ]
    screws = []
    for k, sc in enumerate(res.h_basis):
        s_, r_ = ", ".join(_n(x) for x in sc.direction), None if sc.point is None else ", ".join(map(_n, sc.point))
        row = rf"h_{{{k + 1}}} &= {_n(sc.pitch)}, & \mathbf{{s}}_{{{k + 1}}} &= ({s_})"
        if r_ is not None:
            row += rf", & \mathbf{{r}}_{{{k + 1}}} &= ({r_})"
        screws.append(row)

    def eq(lines, label, before):
        return {"lines": lines, "label": label, "note": "", "text_before": before, "paper": ""}

    return {
        "title": "At the file's parameters",
        "text": "",
        "equations": [
            eq(
                at,
                "eq:at-values",
                "The results at the file's parameters and its configuration (joint angles in radians, as in the "
                "formulas)" + (", the passive joints solved to close the loops:" if d.loop is not None else ":"),
            ),
            eq(
                roots,
                "eq:at-roots",
                "The roots of $p$ above, evaluated"
                + (
                    " and divided by the square of $\\det J_{\\eta\\varphi}$ there (the eigenvalues of $g$):"
                    if d.loop is not None
                    else ":"
                ),
            ),
            eq(
                modes,
                "eq:at-omega",
                "The analysis (screwsym.analyze) of the same configuration: the eigenvalues of $g$ and the "
                "pitches of the principal twists,",
            ),
            eq(
                screws,
                "eq:at-screws",
                "and the principal screws (pitch, unit direction of the axis, the axis' point nearest the origin; "
                "a translation has no point):",
            ),
        ],
    }


def _n(x) -> str:
    """A number in LaTeX: six significant digits, ``\\infty`` for infinite pitches."""
    x = float(x)
    if x == float("inf"):
        return r"\infty"
    if x == float("-inf"):
        return r"-\infty"
    if abs(x) < 1e-13:
        x = 0.0
    return f"{x:.6g}".replace("e-0", "e-").replace("e+0", "e+")
