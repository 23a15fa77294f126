"""The documents' readability items of issue 26 that a test can check, on the generated LaTeX
(generated/latex, rebuilt by ``python -m derivations.build``; tests/test_generated checks that it
is current). Expected numbers are the paper's printed ones (section 5 of the paper)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
import sympy

LATEX = Path(__file__).resolve().parents[1] / "generated" / "latex"


@pytest.fixture(scope="module")
def rps3():
    return (LATEX / "rps3.tex").read_text()


def _display(tex: str, label: str) -> str:
    line = next(ln for ln in tex.splitlines() if rf"\label{{{label}}}" in ln)
    return line.split("&=", 1)[1]


def test_rps3_prints_the_papers_digits(rps3):
    # the print's 1.14580 keeps its trailing zero (it was 1.1458)
    printed = _display(rps3, "eq:r-V1v-print")
    assert "1.14580" in printed and "0.59693" in printed and "-0.55239" in printed


def test_rps3_shows_g_lambda_and_pitches_at_the_papers_configuration(rps3):
    for label in ("eq:r-g-num", "eq:r-g0-num", "eq:r-lam-num", "eq:r-lam0-num", "eq:r-h-num"):
        assert rf"\label{{{label}}}" in rps3
    nums = [float(x) for x in re.findall(r"-?\d+\.\d+", _display(rps3, "eq:r-lam-num"))]
    assert abs(nums[0] - 3.92612) < 1e-5  # the paper's λ1
    nums = [float(x) for x in re.findall(r"-?\d+\.\d+", _display(rps3, "eq:r-lam0-num"))]
    assert abs(nums[0] - (-0.91996)) < 2e-5  # the paper's λ0,1 (printed to five decimals)
    h = _display(rps3, "eq:r-h-num")
    assert abs(float(re.findall(r"-?\d+\.\d+", h)[0]) - (-0.117159)) < 1e-6 and r"\infty" in h


def test_rps3_text_has_minus_signs_not_hyphens(rps3):
    # outside math, a negative number would be typeset with a hyphen
    prose = re.sub(r"\$[^$]*\$", "", rps3)
    prose = "\n".join(ln for ln in prose.splitlines() if "&=" not in ln and not ln.startswith("\\"))
    assert not re.search(r"(?<![\w$])-\d", prose)


# ------------------------------------------------------------------ the derivation documents' list


def _tex(name: str) -> str:
    return (LATEX / f"{name}.tex").read_text()


def _block(tex: str, label: str) -> str:
    """The align body of the display labelled ``label``."""
    head = tex.split(rf"\label{{{label}}}")[0]
    return head.rsplit(r"\begin{align}", 1)[1] + rf"\label{{{label}}}"


def _lines(tex: str, label: str) -> int:
    return _block(tex, label).count(r"\nonumber") + 1


def _ops(e) -> int:
    return sympy.count_ops(e, visual=False)


def _not_shortened(shown) -> bool:
    """Neither ``simplify`` nor ``factor`` of the displayed form (evaluated) has fewer operations."""
    e = shown.doit()
    return _ops(shown) <= min(_ops(sympy.simplify(e)), _ops(sympy.factor(e)), _ops(sympy.expand(e)))


def test_two_dof_principal_pitches_are_starred_and_the_inputs_keep_h1_h2():
    tex = _tex("one_two_dof")
    assert not re.search(r"^h_\{?[12]\}? &=", tex, re.M)  # h1, h2 on the left were the principal pitches
    for label in ("eq:2dof-h1", "eq:2dof-h2", "eq:2dof-half1", "eq:2dof-half2"):
        block = _block(tex, label)
        assert block.lstrip().startswith("h^*_"), label
        assert "h_{1} + h_{2}" in block, label  # the inputs' pitches, on the right only
    assert r"h^* &= h_{1}" in tex  # one DOF


def test_two_dof_forms_are_collected_one_line_and_equal_to_the_derived_ones():
    from derivations.one_two_dof import two_dof
    from derivations.readable import two_dof_forms

    t, f = two_dof(), two_dof_forms()
    tex = _tex("one_two_dof")
    for label in ("eq:2dof-p", "eq:2dof-p0", "eq:2dof-l1", "eq:2dof-l2", "eq:2dof-half1", "eq:2dof-half2"):
        assert _lines(tex, label) == 1, label
    assert r"\left(1 + c_{12}\right) \left(h_{1} + h_{2}\right) - d_{12} s_{12}" in _block(tex, "eq:2dof-l1")
    assert r"\left(1 - c_{12}\right) \left(h_{1} + h_{2}\right) + d_{12} s_{12}" in _block(tex, "eq:2dof-l2")
    assert r"\tan{\left(\frac{\varphi}{2} \right)}" in _block(tex, "eq:2dof-eq7-1")
    assert "cf.\\ paper eq.~(7)" in tex
    eps = sympy.Symbol(r"\varepsilon")
    assert sympy.simplify(f.p - t.charpoly_real) == 0 and sympy.simplify(f.p0 - t.charpoly_dual) == 0
    for new, (re_, du) in zip(f.dual_roots, t.eigenvalues, strict=True):
        e = sympy.expand(new)
        assert sympy.simplify(e.coeff(eps, 0) - re_) == 0 and sympy.simplify(e.coeff(eps, 1) - du) == 0
    for new, old in zip(f.pitches, t.pitches, strict=True):
        assert sympy.simplify(new - old) == 0
    # eq. (7)'s and eq. (8)'s forms, at random angles (c, s of the same φ)
    rnd = __import__("random").Random(7)
    h1, h2, c, s, d = (t.symbols[k] for k in ("h1", "h2", "c", "s", "d"))
    for _ in range(3):
        ph, v = rnd.uniform(0.2, 2.9), {h1: rnd.uniform(-1, 1), h2: rnd.uniform(-1, 1), d: rnd.uniform(-1, 1)}
        num = v | {c: math.cos(ph), s: math.sin(ph), f.phi: ph}
        for new, (re_, du) in zip(f.eq7, t.eigenvalues, strict=True):
            e = sympy.expand(new)
            assert abs(float(e.coeff(eps, 0).subs(num)) - float(re_.subs(num))) < 1e-12
            assert abs(float(e.coeff(eps, 1).subs(num)) - float(du.subs(num))) < 1e-12
        for new, old in zip(f.half_angle, t.pitches, strict=True):
            assert abs(float(new.subs(num)) - float(old.subs(num))) < 1e-12
    for shown in (f.p0, *f.pitches):
        assert _not_shortened(shown)


def test_three_dof_roots_are_not_named_like_the_dual_part():
    tex = _tex("three_dof")
    assert not re.search(r"\\lambda_\{?[0-2]\}? &= 1 \+", tex)  # the roots were λ0, λ1, λ2
    # λ0 on the left is the dual part only
    lhs0 = re.findall(r"\\lambda_\{?0\}? &= (.{14})", tex)
    assert lhs0 and all(r.startswith(r"- \frac{p_{0}") for r in lhs0), lhs0
    assert tex.count(r"\lambda_{k+1} &=") == 1  # one display for the three
    assert r"\label{eq:3dof-root1}" not in tex and r"\label{eq:3dof-roots}" in tex
    assert r"\hat\lambda &= \lambda + \varepsilon \lambda_{0}" in tex  # λ0 is the dual part
    assert r"\lambda_0 &= - \frac{p_{0}" in tex


def test_three_dof_one_radical_ordered_denominator_and_eq11_read_with_its_minus():
    from derivations.presentation import PSI, H, S, three_dof_forms
    from derivations.readable import three_dof_readable
    from derivations.three_dof import three_dof

    tex = _tex("three_dof")
    cardan = tex.split(r"\section{Cardan")[1].split(r"\section{Dual")[0]
    assert r"\sqrt{3} \sqrt{S}" not in tex and r"S^{\frac{3}{2}}" not in cardan
    assert r"2 \sqrt{\frac{S}{3}}" in _block(tex, "eq:3dof-viete-mu")
    assert r"2 \sqrt{\frac{S}{3}}" in _block(tex, "eq:3dof-roots")
    assert r"\lambda \left(3 \lambda^{2} - 6 \lambda + 3 - S\right)" in _block(tex, "eq:3dof-h")
    eq11 = _block(tex, "eq:3dof-eq11")
    assert r"&= - \frac{a_{2} \lambda^{2} + a_{1} \lambda + a_{0}}" in eq11 and "cf.\\ paper eq.~(11)" in tex
    # D36 was (−p0/(λp'))/h = 2, true by the definition of h: now eq. (11) at p0's scale
    assert r"\big|_{a_k = q_k} &= 2 h{\left(\lambda \right)}" in tex
    t, fm, rb = three_dof(), three_dof_forms(), three_dof_readable()
    lam = t.lam
    P0 = sympy.Poly(t.charpoly_dual, lam)
    q = [P0.coeff_monomial(lam**j) for j in (2, 1, 0)]
    e = rb.eq11.doit().subs(S, fm.S_def)
    assert sympy.simplify(e.subs(dict(zip(rb.a_symbols, q, strict=True))) - 2 * t.pitch) == 0
    assert sympy.simplify(e.subs({a: x / 2 for a, x in zip(rb.a_symbols, q, strict=True)}) - t.pitch) == 0
    # the rewritten displays equal the old ones
    N = dict(zip(rb.n_symbols, fm.N, strict=True))
    named = {S: fm.S_def, H: fm.H_def}
    assert sympy.simplify(rb.pitch.doit().subs(N).subs(named) - t.pitch) == 0
    kv = {rb.kappa_symbol: (S / 3) ** sympy.Rational(3, 2)}
    assert sympy.simplify(rb.viete_mu.doit() - fm.viete_mu) == 0
    assert sympy.simplify(rb.viete_cubic.subs(kv) - fm.viete_cubic) == 0
    assert sympy.simplify(sympy.cos(rb.psi).subs(kv) - fm.cos_psi) == 0
    for k, old in enumerate(t.roots):
        new = rb.root.doit().subs(rb.k, k).subs(S, fm.S_def).subs(PSI, sympy.acos(t.cos_psi))
        vals = {x: sympy.Rational(v, 10) for x, v in zip(t.symbols["c"], (3, -2, 5), strict=True)}
        assert abs(complex(sympy.N((new - old).subs(vals), 30))) < 1e-25


def test_n_dof_general_form_against_a_direct_computation_for_n4():
    """The general statements of the n_dof document on a generic symmetric 4 × 4 ĝ: the
    characteristic polynomial by SymPy's DomainMatrix (not the derivation's minors, Jacobi's
    formula or the dual recursion), real and dual parts to first order in ε."""
    import itertools

    from sympy.polys.matrices import DomainMatrix

    from derivations.n_dof_general import n_dof_general

    tex = _tex("n_dof")
    general = tex.split(r"\section{The general form}")[1].split(r"\section{The factorisation")[0]
    assert r"\sum_{k=0}^{n}" in general and r"\hat\lambda^{n - 3}" in general
    assert tex.index(r"\section{The general form}") < tex.index(r"\section{The factorisation")
    gen = n_dof_general()
    n, lam, eps = 4, sympy.Symbol("lam"), sympy.Symbol("eps")
    g = sympy.Matrix(n, n, lambda i, j: sympy.Symbol(f"x{min(i, j)}{max(i, j)}"))
    g0 = sympy.Matrix(n, n, lambda i, j: sympy.Symbol(f"y{min(i, j)}{max(i, j)}"))
    cp = DomainMatrix.from_Matrix(g + eps * g0).charpoly()  # det(λI − ĝ), coefficients from λ^n down
    dom = DomainMatrix.from_Matrix(g + eps * g0).domain
    coeffs = [sympy.Poly(dom.to_sympy(c), eps) for c in cp]
    for k in range(n + 1):  # (−1)^k âk, âk = Σ principal k-minors of g + ε d/dt(…)
        minors = (
            sum((g + eps * g0).extract(list(I), list(I)).det() for I in itertools.combinations(range(n), k))
            if k
            else sympy.Integer(1)
        )
        mk = sympy.Poly(sympy.expand(minors), eps)
        assert sympy.expand((-1) ** k * mk.coeff_monomial(1) - coeffs[k].coeff_monomial(1)) == 0
        assert sympy.expand((-1) ** k * mk.coeff_monomial(eps) - coeffs[k].coeff_monomial(eps)) == 0
    # the dual part's coefficients are the derivatives of the real ones along g0
    t = sympy.Symbol("t")
    for k in range(1, n + 1):
        real_k = sum(g.extract(list(I), list(I)).det() for I in itertools.combinations(range(n), k))
        moved = real_k.subs({x: x + t * y for x, y in zip(g, g0, strict=True)}, simultaneous=True)
        assert sympy.expand(sympy.diff(moved, t).subs(t, 0) - (-1) ** k * coeffs[k].coeff_monomial(eps)) == 0
    # the library's polynomial (derivation) equals the direct one
    p_direct = sum(coeffs[k].coeff_monomial(1) * lam ** (n - k) for k in range(n + 1))
    p0_direct = sum(coeffs[k].coeff_monomial(eps) * lam ** (n - k) for k in range(n + 1))
    gg, gg0 = gen.generic
    rename = {a: b for a, b in zip(list(gg) + list(gg0), list(g) + list(g0), strict=True)} | {gen.lam: lam}
    assert sympy.expand(gen.generic_p.xreplace(rename) - p_direct) == 0
    assert sympy.expand(gen.generic_p0.xreplace(rename) - p0_direct) == 0
    # the eigenbasis form: g diagonal, λ0,i = (g0)ii and h = λ0/(2λ) against mpmath at a simple root
    ls = sympy.symbols("l1:5")
    d = DomainMatrix.from_Matrix(sympy.diag(*ls) + eps * g0)
    cpd = [sympy.Poly(d.domain.to_sympy(c), eps) for c in d.charpoly()]
    p = sum(c.coeff_monomial(1) * lam ** (n - k) for k, c in enumerate(cpd))
    p0 = sum(c.coeff_monomial(eps) * lam ** (n - k) for k, c in enumerate(cpd))
    for i in range(n):
        assert sympy.cancel(-p0.subs(lam, ls[i]) / sympy.diff(p, lam).subs(lam, ls[i]) - g0[i, i]) == 0


def test_n_dof_general_pitch_rule_against_mpmath():
    """h = −p0/(2λp') (the document's rule) at each non-zero root of a random rational 3 × 5 dual
    Jacobian, against θᵀg0θ/(2θᵀgθ) at mpmath's eigenvectors of g (50 digits)."""
    import random

    import mpmath
    from sympy.polys.matrices import DomainMatrix

    from derivations.one_two_dof import dual_root

    rnd = random.Random(5)
    Jw = sympy.Matrix(3, 5, lambda i, j: sympy.Rational(rnd.randint(-9, 9), 7))
    Jv = sympy.Matrix(3, 5, lambda i, j: sympy.Rational(rnd.randint(-9, 9), 5))
    g, g0 = Jw.T * Jw, Jw.T * Jv + Jv.T * Jw
    eps = sympy.Symbol("eps")
    dm = DomainMatrix.from_Matrix(g + eps * g0)
    cs = [sympy.Poly(dm.domain.to_sympy(c), eps) for c in dm.charpoly()]
    dr = dual_root()
    lam = dr.lam
    p = sum(c.coeff_monomial(1) * lam ** (5 - k) for k, c in enumerate(cs))
    p0 = sum(c.coeff_monomial(eps) * lam ** (5 - k) for k, c in enumerate(cs))
    rule = dr.pitch_in_p.subs({dr.p: p, dr.p0: p0}).doit()
    with mpmath.workdps(50):
        G = mpmath.matrix([[mpmath.mpf(x.p) / x.q for x in row] for row in g.tolist()])
        G0 = mpmath.matrix([[mpmath.mpf(x.p) / x.q for x in row] for row in g0.tolist()])
        E, Q = mpmath.eigsy(G)
        checked = 0
        for k in range(5):
            if abs(E[k]) < mpmath.mpf("1e-30"):
                continue
            th = Q[:, k]
            ref = (th.T * G0 * th)[0] / (2 * (th.T * G * th)[0])
            got = sympy.N(rule.subs(lam, sympy.Float(mpmath.nstr(E[k], 50), 50)), 50)
            assert abs(mpmath.mpf(str(got)) - ref) < mpmath.mpf("1e-30")
            checked += 1
    assert checked == 3  # three rows: the other two roots are zero


def test_h_basis_pencils_collected_and_theta_named():
    from derivations.h_basis import rank_deficient, three_dof_pencil, two_dof_pencil
    from derivations.readable import pencil_forms

    tex = _tex("h_basis")
    assert "4 - 4 c_{12}^{2}" not in tex and r"4 \left(1 - c_{12}^{2}\right) h^{2}" in tex
    assert _lines(tex, "eq:h-pencil") == 1 and _lines(tex, "eq:h-pencil-h") <= 3
    assert _lines(tex, "eq:h3-c1") <= 4 and _lines(tex, "eq:h3-c0") <= 2  # were 17 and 15
    assert r"\frac" not in _block(tex, "eq:h-rank2-theta")  # was a nested script-size fraction
    assert _lines(tex, "eq:h-rank2") == 1 and _lines(tex, "eq:h-rank2-t") == 1
    pf = pencil_forms()
    two = two_dof_pencil().pencil
    assert sympy.simplify(pf.two_factored.doit().subs(pf.m12, pf.two_m) - two) == 0
    assert sympy.simplify(pf.two_collected.doit().subs(pf.m12, pf.two_m) - two) == 0
    for new, old in zip(pf.three[1:], three_dof_pencil().coefficients[1:], strict=True):
        assert sympy.expand(new.doit().subs(pf.m_def) - old) == 0
    rd = rank_deficient()
    assert sympy.simplify(pf.pitch.doit() - rd.pitch) == 0
    assert sympy.simplify(pf.t.doit().subs(pf.h_symbol, rd.pitch) - rd.theta[2]) == 0
    assert _not_shortened(pf.two_factored)


@pytest.mark.parametrize("which", ["r3", "fivebar"])
def test_derive_documents_end_with_results_at_the_files_parameters(which, tmp_path):
    """Serial and closed-loop derive documents: the section is there and its roots are the
    eigenvalues of g = JᵀJ by mpmath (50 digits) at the file's configuration (a closed loop's
    passive joints solved by the library, its Jacobian in mpmath)."""
    import mpmath

    from screwsym import io
    from screwsym.derive import derive
    from screwsym.derive_document import latex_document
    from tests.test_derive import FIVEBAR, R3

    path = tmp_path / f"{which}.toml"
    path.write_text({"r3": R3, "fivebar": FIVEBAR}[which])
    tex = latex_document(derive(path))
    assert r"\section{At the file's parameters}" in tex
    block = _block(tex, "eq:at-roots")
    got = sorted((float(x) for x in re.findall(r"&= (-?[\d.e+-]+)", block)), reverse=True)
    mech = io.load_mechanism(path)
    q = [0.3, -0.5, 0.8] if which == "r3" else [0.1, -0.1]
    mpmath.mp.dps = 50
    if which == "fivebar":
        phi = mech.solve_passive(q).phi
        J = mech.jacobian(q, phi, kind="mpmath")
        assert r"\varphi_{1} &=" in _block(tex, "eq:at-values")
    else:
        J = mech.jacobian(q, kind="mpmath")
    Jw = mpmath.matrix([[J.re[i, j] for j in range(J.re.shape[1])] for i in range(3)])
    ref = sorted((float(x) for x in mpmath.eigsy(Jw.T * Jw)[0]), reverse=True)
    assert len(got) == len(ref)
    for a, b in zip(got, ref, strict=True):
        assert abs(a - b) <= 5e-6 * max(1.0, abs(b))  # printed to six significant digits
