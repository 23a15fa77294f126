"""The derivation documents' "Where the print differs" findings, each derived both ways: the
paper's printed form (derivations.printed, read from the OCR'd print) fails and the corrected
form holds. Independent checks: numeric roots of the cubic (SymPy nroots), and the
eigen-equation g v = λ v evaluated directly."""

from __future__ import annotations

import random
import re

import numpy as np
import pytest
import sympy

from derivations import presentation
from derivations.printed import printed_three_dof
from derivations.three_dof import three_dof


def test_eq10_literal_reading_fails_and_the_pair_reading_gives_the_roots():
    p = printed_three_dof()
    assert not p.literal_roots_ok
    assert p.pair_roots_ok and p.pair_is_scaled_psi
    t = three_dof()
    # the printed pair is not on the unit circle: its squared norm is S³/27
    assert sympy.expand(p.pair_norm_squared - t.S**3 / 27) == 0


def test_a0_h_term_differs_by_H_times_S_minus_2():
    p = printed_three_dof()
    h1, h2, h3 = three_dof().symbols["h"]
    t = three_dof()
    assert sympy.expand(p.a0_h_defect - (h1 + h2 + h3) * (t.S - 2)) == 0
    assert p.a0_h_defect != 0


def test_eq11_scales_mixed_printed_pitch_is_wrong_and_p0_scale_gives_2h():
    p = printed_three_dof()
    assert p.a2_fits_p0 and p.a0_distance_fits_p0 and p.a1_fits_half_p0 and p.all_p0_gives_2h
    assert p.printed_pitch_error > 1e-2
    assert p.corrected_pitch_error < 1e-20


def test_printed_eigenvector_needs_both_the_swap_and_lambda_minus_one():
    r = printed_three_dof().eigenvector_residuals
    assert r["printed"] > 1e-2 and r["swap fixed"] > 1e-2 and r["sign fixed"] > 1e-2
    assert r["both"] < 1e-20


def test_uniform_cardan_roots_are_the_roots_of_the_cubic():
    f = presentation.three_dof_forms()
    t = three_dof()
    c = t.symbols["c"]
    rnd = random.Random(99)
    for _ in range(3):
        vals = {x: sympy.Rational(rnd.randint(-99, 99), 100) for x in c}
        Sv = f.S_def.subs(vals)
        psi = sympy.acos(f.cos_psi.subs(presentation.S, Sv).subs(vals))
        mine = sorted(float(sympy.N(r.doit().subs({presentation.S: Sv, presentation.PSI: psi}), 30)) for r in f.roots)
        ref = sorted(float(sympy.re(r)) for r in sympy.Poly(t.charpoly_real.subs(vals), t.lam).nroots(n=30))
        assert max(abs(a - b) for a, b in zip(mine, ref, strict=True)) < 1e-12


@pytest.fixture(scope="module")
def docs():
    from derivations.documents import documents

    return documents()


def test_documents_have_d_numbers_paper_references_and_no_math_in_titles(docs):
    for name, tex in docs.items():
        assert r"\renewcommand{\theequation}{D\arabic{equation}}" in tex, name
        for title in tex.split(r"\section{")[1:]:
            assert "$" not in title.split("}", 1)[0], (name, title[:40])
        assert r"\phi" not in tex.replace(r"\varphi", ""), name
    three = docs["three_dof.tex"]
    for ref in ("(9)", "(10)", "(11)", "(12)"):
        assert rf"cf.\ paper eq.~{ref}" in three
    assert "Where the print differs" in three and "H \\left(S - 2\\right)" in three


def _displays(doc: dict) -> list[dict]:
    out = [e for sec in doc["sections"] for e in sec["equations"]]
    return out + [e for n in doc["notes"] if isinstance(n, dict) for e in n["equations"]]


def _inline_math(text: str) -> list[str]:
    return text.split("$")[1::2]


def test_every_display_is_printed_from_a_derived_expression(docs):
    """No typed-in formula: each display holds a SymPy expression, and printing it again with the
    shared printer gives exactly the lines in the document; the document has no other display."""
    from derivations.documents import DOCS, display_lines

    for name, build in DOCS.items():
        doc = build()
        shown = _displays(doc)
        assert shown, name
        for d in shown:
            assert isinstance(d["expr"], sympy.Basic | sympy.MatrixBase), (name, d["label"])
            assert display_lines(d) == d["lines"], (name, d["label"])
            assert all(line in docs[name] for line in d["lines"]), (name, d["label"])
        assert docs[name].count(r"\begin{align}") == len(shown), name
        assert "\\[" not in docs[name] and "\\begin{equation" not in docs[name], name
        # the prose names symbols only: every formula (a relation, an operator) is a display
        for where, text in _prose(doc):
            for m in _inline_math(text):
                m = re.sub(r"\\ref\{[^}]*\}", "", m)
                if _NUMBER.fullmatch(m.strip()):
                    continue
                assert not any(op in m for op in _OPERATORS), (name, where, m)


_OPERATORS = ("=", "<", ">", r"\le", r"\ge", r"\ne", "+", "-", "/", r"\frac", r"\sum", r"\sqrt", r"\pm", r"\times")
_NUMBER = re.compile(r"[-+]?\d+(\.\d+)?(\\times10\^\{?-?\d+\}?)?")


def _prose(doc: dict):
    yield "summary", doc["summary"]
    for sec in doc["sections"]:
        yield sec["title"], sec["title"] + " " + sec["text"]
        for d in sec["equations"]:
            yield d["label"], d["text_before"] + " " + d["note"]
    for n in doc["notes"]:
        if isinstance(n, str):
            yield "note", n
            continue
        yield "note", n["text"] + " " + n.get("after", "")
        for d in n["equations"]:
            yield d["label"], d["text_before"] + " " + d["note"]


def test_the_prose_check_can_fail():
    assert any(op in "h = p_0" for op in _OPERATORS) and _NUMBER.fullmatch(r"2.86\times10^7")
    assert not _NUMBER.fullmatch("p_0 + m")


def test_a_display_of_text_is_refused():
    from derivations.documents import eq

    with pytest.raises(TypeError, match="SymPy expression"):
        eq("h", r"p_0 \pm m", "eq:x")


def test_the_print_differs_section_is_complete(docs):
    three = docs["three_dof.tex"].split(r"\section{Where the print differs}")[1]
    for label in ("eq:3dof-print-cos", "eq:3dof-kappa", "eq:3dof-a0-defect", "eq:3dof-a1-defect", "eq:3dof-2h"):
        assert rf"\label{{{label}}}" in three, label
    assert "eq:3dof-v-print" in three and "eq:3dof-v-fixed" in three
    assert "second reading is the one tested" in three
    rps = docs["rps3.tex"].split(r"\section{Where the print differs}")[1]
    assert "0.59693" in rps and "misprint of 0.59698" in rps


def test_n_dof_document_shows_the_characteristic_polynomial_of_its_jacobian(docs):
    """The n_dof document's displayed factorisation is det(λ̂I − ĝ) of its displayed Jacobian,
    computed here independently (SymPy determinant, ε² = 0)."""
    ex = presentation.n_dof_example()
    tex = docs["n_dof.tex"]
    assert sympy.latex(sympy.ImmutableMatrix(ex.jacobian_re)) in tex
    assert sympy.latex(sympy.ImmutableMatrix(ex.jacobian_du)) in tex
    lam, eps = sympy.Symbol("x"), sympy.Symbol("e")
    Jw, Jv = sympy.Matrix(ex.jacobian_re), sympy.Matrix(ex.jacobian_du)
    G = Jw.T * Jw + eps * (Jw.T * Jv + Jv.T * Jw)
    ref = sympy.expand((lam * sympy.eye(4) - G).det(method="berkowitz"))
    ref = ref.subs(eps**2, 0).subs(eps**3, 0).subs(eps**4, 0)
    ref = sympy.expand(ref).coeff(eps, 0) + eps * sympy.expand(ref).coeff(eps, 1)
    shown = sympy.expand(ex.factored.xreplace({ex.lam: lam, ex.eps: eps}).doit())
    assert sympy.expand(shown - ref) == 0
    assert sympy.latex(ex.factored, order="none") in tex
    # and the displayed invariants are those of the polynomial: â1 is minus the λ³ coefficient
    assert sympy.expand(ref).coeff(lam, 3) == -(ex.coefficients[0][0] + eps * ex.coefficients[0][1])


# ---------------------------------------------------------------------------- the 3-RPS document


def _platform_twist_fd(m, l, h=1e-5):
    """Ĵ by central differences of the loop closure: re-solve θ at l ± h e_j, the platform frame
    from its three points, ω from Ṙ Rᵀ and v = Ṡ1 + S1 × ω."""
    from screwsym.mechanisms.rps3 import spherical_joint_points

    L = sympy.symbols("l1:4")
    T = sympy.symbols("t1:4")
    pts = sympy.lambdify((L, T), [list(p) for p in spherical_joint_points(L, T)])

    th0 = m.solve_passive(l).phi

    def frame(lv):
        th = m.solve_passive(lv, th0).phi
        P = np.array(pts(lv, th), dtype=float)
        e1 = (P[1] - P[0]) / np.linalg.norm(P[1] - P[0])
        e3 = np.cross(P[1] - P[0], P[2] - P[0])
        e3 /= np.linalg.norm(e3)
        return np.column_stack([e1, np.cross(e3, e1), e3]), P[0]

    R0, S0 = frame(l)
    Jw, Jv = np.zeros((3, 3)), np.zeros((3, 3))
    for j in range(3):
        dl = np.eye(3)[j] * h
        (Rp, Sp), (Rm, Sm) = frame(np.add(l, dl)), frame(np.subtract(l, dl))
        W = (Rp - Rm) / (2 * h) @ R0.T
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        Jw[:, j] = w
        Jv[:, j] = (Sp - Sm) / (2 * h) + np.cross(S0, w)
    return Jw, Jv


@pytest.mark.parametrize("l", [[1.0, 2 / 3, 3 / 4], [1.1, 0.9, 0.8]])
def test_rps3_document_expressions_match_the_model(l):
    """The 3-RPS document's displays, evaluated at a configuration, against the float model
    (screwsym.mechanisms: its numeric Jacobian blocks) and against finite differences of the loop
    closure (η for its Jacobians, the platform pose for eq. 16's Ĵ)."""
    from derivations.rps3 import rps3_forms
    from screwsym.mechanisms import get

    f = rps3_forms()
    m = get("3rps")
    th = m.solve_passive(l).phi
    vals = f.values(l, th)
    Eth, Eph, Jwt, Jwp, Jvt, Jvp = m.jacobian_blocks(l, th)

    def num(e):
        return np.array(sympy.Matrix(e.xreplace(vals).doit()).evalf(), dtype=float).ravel()

    Jw = np.column_stack([num(e) for _, e in f.J_omega_cols])
    Jv = np.column_stack([num(e) for _, e in f.J_v_cols])
    assert np.abs(Jw - np.hstack([Jwt, Jwp])).max() <= 1e-12
    assert np.abs(Jv - np.hstack([Jvt, Jvp])).max() <= 1e-12
    # η and its Jacobians by central differences of the displayed η (in l, s, c)
    eta = sympy.lambdify((sympy.symbols("l1:4", positive=True), f.s, f.c), list(f.eta))

    def eta_at(lv, tv):
        return np.array(eta(lv, np.sin(tv), np.cos(tv)), dtype=float)

    assert np.abs(eta_at(l, th)).max() <= 1e-12
    Ea = np.array(f.J_eta_l.xreplace(vals), dtype=float)
    Eb = np.array(f.J_eta_theta.xreplace(vals), dtype=float)
    h = 1e-6
    for j in range(3):
        d = np.eye(3)[j] * h
        assert np.abs((eta_at(np.add(l, d), th) - eta_at(np.subtract(l, d), th)) / (2 * h) - Ea[:, j]).max() < 1e-8
        assert np.abs((eta_at(l, th + d) - eta_at(l, th - d)) / (2 * h) - Eb[:, j]).max() < 1e-8
    assert abs(float(f.det.xreplace(vals)) - np.linalg.det(Eb)) <= 1e-12 * abs(np.linalg.det(Eb))
    adj = np.array(f.adjugate.xreplace(vals), dtype=float)
    assert np.abs(adj - np.linalg.det(Eb) * np.linalg.inv(Eb)).max() <= 1e-12
    # the values on the loop that the displays of A and B use
    av, bv = (np.array(vals[f.matrix_symbols[k]], dtype=float).ravel() for k in "ab")
    assert [av @ av, bv @ bv, av @ bv] == pytest.approx([0.75, 0.75, 0.375], abs=1e-12)
    # eq. (16) in adjugate form from the displayed blocks, against the finite-difference twist
    Jhw = f.form.evaluate(Ea, Eb, Jw[:, :3], Jw[:, 3:])
    Jhv = f.form.evaluate(Ea, Eb, Jv[:, :3], Jv[:, 3:])
    fw, fv = _platform_twist_fd(m, l)
    assert np.abs(Jhw - fw).max() < 1e-7 and np.abs(Jhv - fv).max() < 1e-7


def test_rps3_table_v1_misprint():
    """The paper's V1 (MATH.md section 6) against screwsym.analyze on the float 3-RPS: only the dual
    part's first component differs beyond the print's rounding, and the print's own λ0 and pitch
    fit the computed value 0.59698, not the printed 0.59693."""
    from derivations.printed import PRINTED_RPS3_H1, PRINTED_RPS3_LAMBDA1, PRINTED_RPS3_V1, printed_rps3
    from screwsym import analyze
    from screwsym.mechanisms import get

    m = get("3rps")
    l = [1.0, 2 / 3, 3 / 4]
    th = m.solve_passive(l).phi
    a = analyze(m.jacobian(l, th), scale=m.reference_scale(l, th))
    V = a.omega_basis[0].twist
    w, v = np.array(V.re, dtype=float), np.array(V.du, dtype=float)
    if w @ np.array(PRINTED_RPS3_V1[0]) < 0:
        w, v = -w, -v
    off = [(p, i) for p, x in ((0, w), (1, v)) for i in range(3) if abs(x[i] - PRINTED_RPS3_V1[p][i]) > 0.5e-5]
    assert off == [(1, 0)]
    assert round(v[0], 5) == 0.59698
    r = printed_rps3()
    assert r.misprinted == ((1, 0),) and r.corrected[1][0] == 0.59698
    wp, vp = np.array(PRINTED_RPS3_V1[0]), np.array(PRINTED_RPS3_V1[1])
    vc = vp.copy()
    vc[0] = 0.59698
    # the printed λ0 = 2 ω·v and pitch ω·v/ω·ω: within rounding for the corrected entry, not for the printed
    assert abs(2 * wp @ vc - PRINTED_RPS3_LAMBDA1[1]) < 2e-5 < abs(2 * wp @ vp - PRINTED_RPS3_LAMBDA1[1])
    assert abs(wp @ vc / (wp @ wp) - PRINTED_RPS3_H1) < 2e-6 < abs(wp @ vp / (wp @ wp) - PRINTED_RPS3_H1)
