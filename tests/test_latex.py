"""LaTeX output: every generated .tex compiles with a real engine, figures exist at their size,
user-given names are escaped, and the 3-RPS report shows the numbers of `screwsym example 3rps`."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from screwsym import figures
from screwsym.cli import main as cli_main
from screwsym.latex import compile_pdf, equation_lines, escape, tex_engine

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
TEX_FILES = sorted(GENERATED.rglob("*.tex"))


def _need_tex():
    if tex_engine() is None:
        pytest.fail("no TeX engine: `make tex` (or .ci/run) installs Debian's texlive; the LaTeX tests need it")


def test_there_are_derivation_documents_and_reports():
    names = {p.relative_to(GENERATED).as_posix() for p in TEX_FILES}
    for d in ("one_two_dof", "three_dof", "n_dof", "h_basis", "singularities", "symmetric_eigen", "rps3"):
        assert f"latex/{d}.tex" in names
    for r in ("3rps", "hybrid6", "ur5", "rrr", "2r"):
        assert f"reports/{r}.tex" in names


@pytest.mark.parametrize("tex", TEX_FILES, ids=lambda p: p.relative_to(GENERATED).as_posix())
def test_generated_tex_compiles(tex, tmp_path):
    _need_tex()
    pdf = compile_pdf(tex, tmp_path, runs=1)
    assert pdf.stat().st_size > 2000
    assert pdf.read_bytes()[:5] == b"%PDF-"


def test_long_formulas_are_broken_across_lines():
    for tex in TEX_FILES:
        body = tex.read_text(encoding="utf-8")
        for block in re.findall(r"\\begin\{align\}(.*?)\\end\{align\}", body, flags=re.S):
            for line in block.strip().splitlines():
                assert len(line) < 700, (tex.name, line[:80])
    # the 3-RPS gain condition is long even collected by the leg lengths: several lines, one number
    gain = (GENERATED / "latex" / "singularities.tex").read_text()
    block = gain.split(r"\label{eq:s-rps-gain}")[0].rsplit(r"\begin{align}", 1)[1]
    assert block.count(r"\nonumber") > 4


def test_equation_lines_on_a_long_sum():
    import sympy

    x = sympy.symbols("x0:40")
    lines = equation_lines("f", sum(xi**2 for xi in x), width=60)
    assert len(lines) > 5 and all(len(ln) < 120 for ln in lines)
    assert lines[0].startswith("f &= ") and lines[1].startswith(r"&\quad +")
    # a factor times a long sum is broken inside the sum, the brackets spanning the lines
    y = sympy.Symbol("y")
    lines = equation_lines("f", y * sympy.Add(*[xi**2 for xi in x]), width=60)
    assert len(lines) > 5 and lines[0].startswith(r"f &= y\Bigl(") and lines[-1].endswith(r"\Bigr)")


def test_figures_exist_with_the_expected_size():
    from matplotlib.image import imread

    pngs = sorted((GENERATED / "reports").glob("*.png"))
    assert {p.name for p in pngs} >= {"3rps-axes.png", "2r-axes.png", "2r-cylindroid.png", "ur5-axes.png"}
    for p in pngs:
        img = imread(p)
        assert img.shape[:2] == (figures.PIXELS[1], figures.PIXELS[0]), p.name
        assert img[..., :3].std() > 0.01, p.name  # not blank


def test_escape_specials_and_unicode():
    s = escape("arm_1 %#\\ & $~^{} λ̂ ε—√3 ☃")
    for bad in ("_1", " %", "#\\", " & ", "$~"):
        assert bad not in s.replace(r"\_", "").replace(r"\%", "").replace(r"\#", "").replace(r"\&", "")
    assert r"\_" in s and r"\%" in s and r"\#" in s and r"\textbackslash{}" in s and r"\&" in s
    assert r"$\lambda$" in s and r"$\varepsilon$" in s and "?" in s  # the snowman is not typeset
    assert all(ord(c) < 128 for c in s)


def test_report_of_a_file_with_special_characters_compiles(tmp_path):
    _need_tex()
    rng = np.random.default_rng(0)
    J = rng.standard_normal((6, 2))
    src = tmp_path / "my_arm%#1.json"
    src.write_text(json.dumps({"name": "arm_1 %#\\ & $~^{} Ĵ", "jacobian": J.tolist()}))
    out = tmp_path / "out dir" / "re_port%#\\x.tex"
    assert cli_main(["report", str(src), "-o", str(out), "--pdf"]) == 2  # folders are never created unasked
    out.parent.mkdir()
    assert cli_main(["report", str(src), "-o", str(out), "--pdf"]) == 0
    assert out.with_suffix(".pdf").exists()
    text = out.read_text()
    assert r"arm\_1 \%\#\textbackslash{}" in text
    # a 2-system: the cylindroid too; the sanitised figure stem carries a hash of the original one
    assert len(list(out.parent.glob("re-port---x-*-cylindroid.png"))) == 1


def test_3rps_report_shows_the_numbers_of_the_example(capsys):
    assert cli_main(["example", "3rps"]) == 0
    table = capsys.readouterr().out
    body = table.split("ω-basis")[1]
    numbers = set(re.findall(r"-?\d+\.\d+", body))
    assert len(numbers) > 20
    tex = (GENERATED / "reports" / "3rps.tex").read_text()
    missing = [x for x in numbers if x not in tex]
    assert not missing, missing
    for key in ("3.92612", "-0.919961", "-0.117159", "0.119524", "-0.176476", r"\infty"):
        assert key in tex


def test_report_cli_errors(tmp_path, capsys):
    assert cli_main(["report", "nope", "-o", str(tmp_path / "a.tex")]) == 2
    assert "neither a built-in" in capsys.readouterr().err
    assert cli_main(["report", "3rps", "-o", str(tmp_path / "a.pdf")]) == 2
    assert ".tex" in capsys.readouterr().err


def test_polynomial_lines_keep_each_coefficient_together():
    import sympy

    from screwsym.latex import polynomial_lines

    lam, a, b = sympy.symbols("lambda a b")
    lines = polynomial_lines("p", lam**3 + (a + b) * lam - a * b + 2, lam, width=60)
    assert lines[0] == r"p &= \lambda^{3}"
    assert r"\lambda\Bigl(" in lines[1] and lines[1].endswith(r"\Bigr)")
    assert lines[2].startswith(r"&\quad + \Bigl(") and lines[2].endswith(r"\Bigr)")
