"""Every report and derivation document fits the page: pdflatex's log has no "Overfull \\hbox"
wider than 5 pt. The reports are built here into a scratch folder (never into generated/):
the built-in examples, the 3-RPS with a sweep figure, and a 7-joint arm (a Franka-Panda-like
chain from its published modified DH parameters) whose matrices are 7 columns wide."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from screwsym.latex import compile_pdf, overfull_boxes, tex_engine
from screwsym.mechanisms import NAMES
from screwsym.report import write_report

ROOT = Path(__file__).resolve().parent.parent
DERIVATIONS = sorted((ROOT / "generated" / "latex").glob("*.tex"))
TOLERANCE_PT = 5.0

# Franka Emika Panda, modified (Craig) DH: rows [a_(i-1), alpha_(i-1), d_i, theta_i]
PANDA = """\
name = "panda $\\\\frac{7$ & #1_x"
description = "A 7-joint arm: Franka-Panda-like modified DH parameters (metres, degrees)."
configuration = [6, -35, 11, -115, 17, 80, 29]

[dh]
convention = "modified"
units = "deg"
joint_types = "RRRRRRR"
rows = [
  [0.0,     0.0, 0.333, 0.0],
  [0.0,   -90.0, 0.0,   0.0],
  [0.0,    90.0, 0.316, 0.0],
  [0.0825, 90.0, 0.0,   0.0],
  [-0.0825, -90.0, 0.384, 0.0],
  [0.0,    90.0, 0.0,   0.0],
  [0.088,  90.0, 0.0,   0.0],
]
"""


def _need_tex():
    if tex_engine() is None:
        pytest.skip("pdflatex is not installed")


def _overfull(tex: Path, outdir: Path) -> list[tuple[float, str]]:
    log = outdir / (tex.stem + ".log")
    compile_pdf(tex, outdir, runs=1, log=log)
    return [(w, where) for w, where in overfull_boxes(log.read_text(errors="replace")) if w > TOLERANCE_PT]


def test_overfull_boxes_are_read_from_the_log():
    log = "x\nOverfull \\hbox (352.16116pt too wide) detected at line 33\ny\nOverfull \\hbox (3.5pt too wide) in par"
    assert overfull_boxes(log) == [(352.16116, "detected at line 33"), (3.5, "in par")]


def test_an_overfull_line_is_detected(tmp_path):
    """The check can fail: a matrix of 10 wide numbers on one line overflows."""
    _need_tex()
    row = " & ".join(["-0.123456789012"] * 10)
    tex = tmp_path / "wide.tex"
    tex.write_text(
        "\\documentclass{article}\\usepackage{amsmath}\\begin{document}\n"
        f"\\[\\begin{{bmatrix}}{row}\\end{{bmatrix}}\\]\n\\end{{document}}\n"
    )
    bad = _overfull(tex, tmp_path)
    assert bad and bad[0][0] > 100


@pytest.mark.parametrize("name", NAMES)
def test_builtin_report_fits(name, tmp_path):
    _need_tex()
    files = write_report(name, tmp_path / f"{name}.tex", version="")
    assert _overfull(files.tex, tmp_path) == []
    text = files.tex.read_text()
    assert "\\section{Configuration}" in text and ("joint values:" in text or "actuated:" in text)


def test_3rps_report_with_a_sweep_fits(tmp_path):
    _need_tex()
    grid = np.linspace(0.4, 1.6, 8)
    files = write_report("3rps", tmp_path / "s.tex", version="", sweep={0: grid, 1: grid})
    assert [f.name for f in files.figures] == ["s-axes.png", "s-sweep.png"]
    assert _overfull(files.tex, tmp_path) == []


def test_seven_joint_arm_report_fits_and_shows_every_column(tmp_path):
    _need_tex()
    src = tmp_path / "panda.toml"
    src.write_text(PANDA, encoding="utf-8")
    files = write_report(str(src), tmp_path / "panda.tex", version="")
    assert _overfull(files.tex, tmp_path) == []
    text = files.tex.read_text()
    # every matrix shows all 7 columns: the blocks of Ĵ (6 rows), g and g0 (7 rows) cover 1..7
    for label, nrows in ((r"\begin{bmatrix} J_\omega \\ J_v \end{bmatrix}", 6), ("\n{g}", 7), ("\n{g_0}", 7)):
        parts = text.split(label)[1:]
        cols = 0
        for p in parts:
            body = p.split(r"\begin{bmatrix}", 1)[1].split(r"\end{bmatrix}", 1)[0]
            rows = body.split(r" \\ ")
            assert len(rows) == nrows, label
            cols += rows[0].count("&") + 1
        assert cols == 7, (label, cols)
    # the configuration, in radians, q_1 ... q_7
    for i, deg in enumerate([6, -35, 11, -115, 17, 80, 29], start=1):
        assert f"$q_{{{i}}} = {np.deg2rad(deg):.6g}$" in text, i
    assert r"panda \$\textbackslash{}frac\{7\$ \& \#1\_x" in text


def _matrix_columns(text: str, label: str, nrows: int) -> int:
    """Columns shown of the matrix ``label`` (summed over its column blocks)."""
    cols = 0
    for p in text.split(label)[1:]:
        body = p.split(r"\begin{bmatrix}", 1)[1].split(r"\end{bmatrix}", 1)[0]
        rows = body.split(r" \\ ")
        assert len(rows) == nrows, label
        cols += rows[0].count("&") + 1
    return cols


def test_wide_numbers_are_split_into_column_blocks(tmp_path):
    """A 7-column Jacobian whose entries need exponents (×10^k): ĝ and g0 do not fit on one
    line, so they are split into blocks of columns — and still every column is shown."""
    _need_tex()
    rng = np.random.default_rng(7)
    J = rng.standard_normal((6, 7)) * 10.0 ** rng.integers(-7, 7, size=(6, 7))
    src = tmp_path / "wide.json"
    src.write_text(json.dumps({"name": "wide", "jacobian": J.tolist()}))
    files = write_report(str(src), tmp_path / "wide.tex", version="")
    assert _overfull(files.tex, tmp_path) == []
    text = files.tex.read_text()
    assert r"_{\text{columns }1\text{--}" in text  # it was split
    assert _matrix_columns(text, "{g}", 7) == 7 and _matrix_columns(text, "{g_0}", 7) == 7
    assert "The Jacobian was given directly" in text  # the configuration section is always there


@pytest.mark.parametrize("tex", DERIVATIONS, ids=lambda p: p.stem)
def test_derivation_document_fits(tex, tmp_path):
    _need_tex()
    assert _overfull(tex, tmp_path) == []


def test_there_are_derivation_documents():
    assert len(DERIVATIONS) >= 7
