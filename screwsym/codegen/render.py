"""Rendering: the one cached jinja2 environment over ``screwsym/templates`` and ruff formatting."""

from __future__ import annotations

import functools
import subprocess
import sys
from pathlib import Path

import jinja2

__all__ = ["TEMPLATES", "environment", "render", "format_python"]

TEMPLATES = Path(__file__).resolve().parent.parent / "templates"


@functools.cache
def environment() -> jinja2.Environment:
    """The one jinja2 environment (strict undefined, trimmed blocks, trailing newline kept)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["indent_lines"] = lambda lines, n: "\n".join((" " * n + ln) if ln else "" for ln in lines)
    env.filters["format_string"] = lambda term, form: form % term
    env.filters["tree_sum"] = lambda terms: _tree(list(terms), lambda a, b: f"({a} + {b})")
    env.filters["tree_max"] = lambda terms: _tree(list(terms), lambda a, b: f"max({a}, {b})")
    return env


def _tree(terms: list[str], join) -> str:
    """``terms`` combined pairwise (a balanced tree, depth ⌈log2 n⌉) instead of left to right: the
    compiled row prelude's sums and maxima are chains the CPU otherwise waits on, one operation
    after another (no fastmath: LLVM keeps the written order). Exact either way for these uses
    (max is associative; the sum is of ±0 or NaN)."""
    if len(terms) == 1:
        return terms[0]
    h = (len(terms) + 1) // 2
    return join(_tree(terms[:h], join), _tree(terms[h:], join))


def render(template: str, **context) -> str:
    """Render ``screwsym/templates/<template>`` with the header fields every file carries."""
    return environment().get_template(template).render(template_name=template, **context)


def format_python(code: str, *, name: str = "<generated>") -> str:
    """Format generated Python with ruff (the version pinned in pyproject), deterministically."""
    try:
        res = subprocess.run(
            [sys.executable, "-m", "ruff", "format", "--line-length", "120", "--stdin-filename", "generated.py", "-"],
            input=code,
            capture_output=True,
            text=True,
            check=False,
        )
    except FileNotFoundError as exc:  # pragma: no cover - environment problem
        raise RuntimeError("ruff is needed to format generated code: pip install -e '.[test]'") from exc
    if res.returncode != 0:
        raise RuntimeError(f"ruff could not format {name}: {res.stderr.strip()}")
    return res.stdout
