"""LaTeX output: derivation documents and analysis reports, through jinja2 templates.

One jinja2 environment with LaTeX-safe delimiters (``((* block *))``, ``((( var )))``,
``((= comment =))``), so that TeX braces never clash with template syntax. Text from users
(names, file names, descriptions) goes through :func:`escape`, which escapes TeX's special
characters and maps the Unicode the library writes (Greek letters, ε, √, ·, …) to math;
anything else outside ASCII becomes ``?``, so that pdflatex never sees a character it
cannot typeset. Long formulas are broken across lines by :func:`equation_lines` (an
``align`` environment with one number), never as one page-wide line.
"""

from __future__ import annotations

import contextlib
import functools
import math
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import jinja2
import numpy as np
import sympy

from .codegen import TEMPLATES
from .fileio import atomic_write

__all__ = [
    "escape",
    "prose",
    "latex_environment",
    "render_latex",
    "number",
    "vector",
    "matrix",
    "equation_lines",
    "polynomial_lines",
    "compile_pdf",
    "atomic_write",
    "overfull_boxes",
    "matrix_blocks",
    "column_vector",
    "tex_engine",
]

_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "<": r"\textless{}",
    ">": r"\textgreater{}",
    "|": r"\textbar{}",
}

_UNICODE = {
    "ε": r"$\varepsilon$",
    "λ": r"$\lambda$",
    "ω": r"$\omega$",
    "θ": r"$\theta$",
    "φ": r"$\varphi$",
    "ψ": r"$\psi$",
    "η": r"$\eta$",
    "γ": r"$\gamma$",
    "μ": r"$\mu$",
    "π": r"$\pi$",
    "Σ": r"$\Sigma$",
    "√": r"$\surd$",
    "·": r"$\cdot$",
    "×": r"$\times$",
    "≤": r"$\le$",
    "≥": r"$\ge$",
    "≠": r"$\ne$",
    "≈": r"$\approx$",
    "∞": r"$\infty$",
    "−": "-",
    "–": "--",
    "—": "---",
    "’": "'",
    "“": "``",
    "”": "''",
    "²": r"$^2$",
    "³": r"$^3$",
    "¹": r"$^1$",
    "⁻": r"$^-$",
    "ᵀ": r"$^T$",
    "Ĵ": r"$\hat J$",
    "ĝ": r"$\hat g$",
    "é": r"\'e",
    "è": r"\`e",
    "ü": r"\"u",
    "ö": r"\"o",
}


def escape(text) -> str:
    """``text`` safe in LaTeX running text and in comments: specials escaped, known Unicode mapped,
    the rest ``?``, and every control character (newlines, tabs, ...) a space, so that the result
    is one line: a name can never end a ``%`` comment or start a line of its own.

    The one way user text (names, file names, descriptions, labels) reaches a ``.tex`` file: the
    templates' ``|e`` filter, and :func:`prose` for the library's own text.
    """
    out = []
    for c in str(text):
        if c in _SPECIAL:
            out.append(_SPECIAL[c])
        elif c in _UNICODE:
            out.append(_UNICODE[c])
        elif ord(c) < 128:
            out.append(c if c.isprintable() else " ")
        else:
            out.append("?")
    return "".join(out)


def prose(text) -> str:
    """Our own prose with inline math: ``$...$`` segments are kept as TeX, the rest is escaped.

    For the derivation documents' text, written in this repository; user-given text goes
    through :func:`escape` only.
    """
    parts = str(text).split("$")
    if len(parts) % 2 == 0:
        raise ValueError(f"prose: unbalanced $ in {text!r}")
    return "".join(escape(p) if k % 2 == 0 else f"${p}$" for k, p in enumerate(parts))


def number(x, digits: int = 6) -> str:
    """A number in math mode: ``\\infty`` for infinite pitch, ``0`` for tiny, else ``digits`` digits."""
    if isinstance(x, sympy.Basic):
        if x in (sympy.oo, -sympy.oo):
            return r"\infty" if x == sympy.oo else r"-\infty"
        x = float(sympy.N(x, 20))
    v = float(x)
    if math.isinf(v):
        return r"\infty" if v > 0 else r"-\infty"
    if math.isnan(v):
        return r"\text{n/a}"
    if v == 0 or abs(v) < 10.0 ** (-digits - 3):
        return "0"
    s = f"{v:.{digits}g}"
    if "e" in s:
        m, e = s.split("e")
        return rf"{m}\times 10^{{{int(e)}}}"
    return s


def vector(v, digits: int = 6) -> str:
    return r"\left(" + ",\\,".join(number(x, digits) for x in np.asarray(v, dtype=object).reshape(-1)) + r"\right)"


def matrix(a, digits: int = 5) -> str:
    a = np.asarray(a, dtype=object)
    rows = [" & ".join(number(x, digits) for x in row) for row in a]
    return r"\begin{bmatrix}" + r" \\ ".join(rows) + r"\end{bmatrix}"


def _math_width(s: str) -> float:
    """A rough width in points (10 pt Computer Modern) of a number as :func:`number` writes it."""
    if s == r"\infty" or s == r"-\infty":
        return 10.0 + 7.8 * s.startswith("-")
    mant, _, exp = s.partition(r"\times 10^")
    w = 5.0 * sum(c.isdigit() for c in mant) + 2.8 * mant.count(".") + 7.8 * mant.count("-")
    if exp:
        w += 24.0 + 3.6 * sum(c.isdigit() or c == "-" for c in exp)
    return w


def matrix_blocks(a, digits: int = 5, *, width: float = 380.0, max_cols: int | None = None) -> list[dict]:
    """``a`` split into column blocks that each fit ``width`` points of a display.

    Returns ``[{"first": 1, "last": k, "tex": "\\begin{bmatrix}...\\end{bmatrix}"}, ...]``
    (1-based column ranges). Column widths are estimated from the numbers as typeset
    (:func:`number`) plus the column separation; a matrix that fits is one block.
    """
    a = np.asarray(a, dtype=object)
    if a.ndim == 1:
        a = a.reshape(-1, 1)
    cells = [[number(x, digits) for x in row] for row in a]
    ncol = a.shape[1]
    col_w = [max(_math_width(cells[i][j]) for i in range(a.shape[0])) + 10.0 for j in range(ncol)]
    blocks, start, used = [], 0, 12.0  # the brackets
    for j in range(ncol):
        full = max_cols is not None and j - start >= max_cols
        if j > start and (used + col_w[j] > width or full):
            blocks.append((start, j))
            start, used = j, 12.0
        used += col_w[j]
    blocks.append((start, ncol))
    out = []
    for b, e in blocks:
        rows = [" & ".join(row[b:e]) for row in cells]
        out.append({"first": b + 1, "last": e, "tex": r"\begin{bmatrix}" + r" \\ ".join(rows) + r"\end{bmatrix}"})
    return out


def column_vector(v, digits: int = 6) -> str:
    """A compact column vector (``smallmatrix``) for table cells."""
    items = [number(x, digits) for x in np.asarray(v, dtype=object).reshape(-1)]
    return r"\left(\begin{smallmatrix}" + r" \\ ".join(items) + r"\end{smallmatrix}\right)"


def polynomial_lines(lhs: str, expr, var, *, width: int = 90) -> list[str]:
    """``lhs = Σ c_k var^k`` in decreasing powers, each coefficient kept together (bracketed and
    broken across lines when long) — the readable form of a characteristic polynomial."""
    poly = sympy.Poly(sympy.expand(expr), var)
    v = sympy.latex(var)
    lines: list[str] = []
    for (k,), c in sorted(poly.terms(), key=lambda kv: -kv[0][0]):
        power = "" if k == 0 else (v if k == 1 else f"{v}^{{{k}}}")
        c = sympy.sympify(c)
        if c.is_Add:
            body = equation_lines("", c, width=width)
            body[0] = body[0].split("&= ", 1)[1]
            body = [body[0]] + [ln.replace(r"&\quad ", "", 1) for ln in body[1:]]
            first = ("+ " if lines else "") + (f"{power}\\Bigl({body[0]}" if power else f"\\Bigl({body[0]}")
            body = [first] + body[1:]
            body[-1] += r"\Bigr)"
            lines += body
        else:
            t = sympy.latex(c * var**k) if k else sympy.latex(c)
            piece = t if not lines or t.startswith("-") else "+ " + t
            if lines and len(lines[-1]) + len(piece) <= width and not lines[-1].endswith(r"\Bigr)"):
                lines[-1] += " " + piece
            else:
                lines.append(piece)
    out = [f"{lhs} &= {lines[0]}"]
    out += [rf"&\quad {ln}" for ln in lines[1:]]
    return out


def equation_lines(lhs: str, rhs, *, width: int = 90, max_lines: int = 60) -> list[str]:
    """Break ``lhs = rhs`` into lines of at most ~``width`` characters of LaTeX source.

    A sum is broken between its terms (``\\\\ &\\quad + term``); a long product of a sum is
    broken inside the sum. Returns the lines of an ``align`` body (the caller adds the
    environment, the label and ``\\nonumber`` on all but the last line). Expressions that
    would need more than ``max_lines`` lines are cut with ``+\\dots`` and a note.
    """
    if isinstance(rhs, str):
        return [f"{lhs} &= {rhs}"]
    expr = sympy.sympify(rhs)
    terms = sympy.Add.make_args(expr) if expr.is_Add else (expr,)
    if len(terms) == 1 and expr.is_Mul and len(sympy.latex(expr)) > width:
        # a coefficient times a long sum: break inside the sum
        sums = [a for a in expr.args if a.is_Add]
        if sums:
            big = max(sums, key=sympy.count_ops)
            coeff = sympy.Mul(*[a for a in expr.args if a is not big])
            inner = equation_lines("", big, width=width, max_lines=max_lines)
            inner[0] = inner[0].split("&= ", 1)[1]
            out = [f"{lhs} &= {sympy.latex(coeff)}\\Bigl({inner[0]}", *inner[1:]]
            out[-1] += r"\Bigr)"
            return out
    lines: list[str] = []
    cur = ""
    ordered = sympy.Add(*terms, evaluate=False).as_ordered_terms() if len(terms) > 1 else list(terms)
    for k, t in enumerate(ordered):
        s = sympy.latex(t)
        sign = "" if k == 0 or s.startswith("-") else "+ "
        piece = sign + s
        if cur and len(cur) + len(piece) > width:
            lines.append(cur)
            cur = piece
        else:
            cur = (cur + " " + piece).strip()
    if cur:
        lines.append(cur)
    if len(lines) > max_lines:
        lines = lines[:max_lines] + [r"+ \dots \text{ (%d more lines)}" % (len(lines) - max_lines)]
    out = [f"{lhs} &= {lines[0]}"]
    out += [rf"&\quad {ln}" for ln in lines[1:]]
    return out


@functools.cache
def latex_environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        block_start_string="((*",
        block_end_string="*))",
        variable_start_string="(((",
        variable_end_string=")))",
        comment_start_string="((=",
        comment_end_string="=))",
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["e"] = escape
    env.filters["prose"] = prose
    env.filters["num"] = number
    env.filters["vec"] = vector
    env.filters["mat"] = matrix
    env.filters["blocks"] = matrix_blocks
    env.filters["col"] = column_vector
    env.filters["tex"] = lambda x: sympy.latex(sympy.sympify(x))
    return env


def render_latex(template: str, **context) -> str:
    return latex_environment().get_template(template).render(template_name=template, **context)


def tex_engine() -> str | None:
    """The path of ``pdflatex`` (None when no TeX engine is installed)."""
    return shutil.which("pdflatex")


_OVERFULL = re.compile(r"Overfull \\hbox \(([0-9.]+)pt too wide\) (.*)")


def overfull_boxes(log: str) -> list[tuple[float, str]]:
    """``(points, where)`` of every "Overfull \\hbox" in a pdflatex log."""
    return [(float(m.group(1)), m.group(2).strip()) for m in _OVERFULL.finditer(log)]


def _figures_of(tex_text: str) -> list[str]:
    """The files a document includes with ``\\includegraphics`` (plain names next to it)."""
    names = re.findall(r"\\includegraphics(?:\[[^\]]*\])?\{([^}]+)\}", tex_text)
    return [n for n in names if "/" not in n and "\\" not in n and not n.startswith(".")]


def compile_pdf(
    tex: Path, outdir: Path | None = None, *, runs: int = 2, timeout: int = 120, log: Path | None = None
) -> Path:
    """Compile ``tex`` with pdflatex (halting on the first error); returns the PDF path.

    pdflatex runs in a scratch folder on a copy of the document and the figures it includes,
    with ``-no-shell-escape``, ``-interaction=nonstopmode -halt-on-error`` and
    ``openin_any=p``/``openout_any=p`` (no reading or writing outside that folder). The PDF
    replaces ``<outdir>/<stem>.pdf`` atomically; when the compilation fails, a PDF left there
    by an earlier run is removed, so that a stale PDF never passes for this document. An
    explicit ``outdir`` is created if missing; ``log`` (a path) receives pdflatex's log.

    Raises:
        RuntimeError: no TeX engine, or a LaTeX error (the log's first error lines included).
    """
    tex = Path(tex).resolve()
    if outdir is not None:
        outdir = Path(outdir).resolve()
        outdir.mkdir(parents=True, exist_ok=True)
    else:
        outdir = tex.parent
    dest = outdir / (tex.stem + ".pdf")
    engine = tex_engine()
    try:
        if engine is None:
            raise RuntimeError("no TeX engine (pdflatex) is installed; `make setup` installs one where apt-get works")
        with tempfile.TemporaryDirectory() as tmp:
            # compile a copy under a plain name: user file names may hold TeX specials (% # \\ _)
            work = Path(tmp)
            text = tex.read_text(encoding="utf-8")
            (work / "doc.tex").write_text(text, encoding="utf-8")
            for name in _figures_of(text):
                if (tex.parent / name).is_file():
                    shutil.copyfile(tex.parent / name, work / name)
            env = {
                "PATH": "/usr/bin:/bin",
                "SOURCE_DATE_EPOCH": "0",
                "FORCE_SOURCE_DATE": "1",
                "HOME": tmp,
                "openin_any": "p",
                "openout_any": "p",
                "shell_escape": "f",
            }
            cmd = [engine, "-no-shell-escape", "-interaction=nonstopmode", "-halt-on-error", "doc.tex"]
            for _ in range(runs):
                res = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=timeout, env=env)
                if log is not None and (work / "doc.log").exists():
                    shutil.copyfile(work / "doc.log", log)
                if res.returncode != 0:
                    lines = res.stdout.splitlines()
                    err = [ln for ln in lines if ln.startswith("!")]
                    i = lines.index(err[0]) if err else max(len(lines) - 15, 0)
                    raise RuntimeError(f"LaTeX error in {tex.name}:\n" + "\n".join(lines[i : i + 8]))
            atomic_write(dest, (work / "doc.pdf").read_bytes())
    except BaseException:
        with contextlib.suppress(OSError):
            dest.unlink()
        raise
    return dest
