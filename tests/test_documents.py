"""The derivation documents' "Where the print differs" findings, each derived both ways: the
paper's printed form (derivations.printed, read from the OCR'd print) fails and the corrected
form holds. Independent checks: numeric roots of the cubic (SymPy nroots), and the
eigen-equation g v = λ v evaluated directly."""

from __future__ import annotations

import random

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


def test_documents_have_d_numbers_paper_references_and_no_math_in_titles():
    from derivations.documents import documents

    docs = documents()
    for name, tex in docs.items():
        assert r"\renewcommand{\theequation}{D\arabic{equation}}" in tex, name
        for title in tex.split(r"\section{")[1:]:
            assert "$" not in title.split("}", 1)[0], (name, title[:40])
        assert r"\phi" not in tex.replace(r"\varphi", ""), name
    three = docs["three_dof.tex"]
    for ref in ("(9)", "(10)", "(11)", "(12)"):
        assert rf"cf.\ paper eq.~{ref}" in three
    assert "Where the print differs" in three and "H \\left(S - 2\\right)" in three
    # n_dof: no typed-in formula; its displays are computed numbers
    assert r"\hat a_2" not in docs["n_dof.tex"].split(r"\begin{align}", 1)[1].split(r"\end{document}")[0].split("&=")[0]
