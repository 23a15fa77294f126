"""Code generation: derived SymPy expressions → NumPy kernels and LaTeX, through jinja2.

The pipeline follows STYLE.md: a *spec* (named inputs, blocks of named outputs, each block
one joint CSE), a *printer* (:class:`NumpyPrinter`, a customised SymPy NumPy printer), and
*templates* that only lay the printed code out (``screwsym/templates/*.jinja``).

Determinism: every CSE runs with ``order="canonical"`` and temporaries from
``numbered_symbols``; files are written with ``\\n`` line ends and formatted with the
pinned ruff; nothing depends on dict order of SymPy internals, dates or versions (the
versions and input hashes go to one ``MANIFEST.json``). :func:`write_tree` writes a whole
tree and removes files it no longer makes; :func:`diff_trees` compares two trees.
"""

from __future__ import annotations

import difflib
import functools
import hashlib
import json
import shutil
import subprocess
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import jinja2
import sympy
from sympy.printing.numpy import NumPyPrinter

__all__ = [
    "Block",
    "NumpyPrinter",
    "PrintedBlock",
    "print_block",
    "render",
    "environment",
    "format_python",
    "write_tree",
    "diff_trees",
    "sha256",
    "sgn",
    "nz",
    "matrix_symbols",
    "symbols",
]

TEMPLATES = Path(__file__).with_name("templates")


class sgn(sympy.Function):  # noqa: N801 - a SymPy function name
    """``sgn(x)``: +1 for x ≥ 0 (including +0), −1 otherwise — the sign a stable rotation needs.

    Unlike ``sympy.sign`` it is never 0, so ``sgn(x)·|x| = x`` and ``1/(sgn(x) + x)`` is safe
    for |x| ≤ 1. Printed as ``np.copysign(1.0, x)``.
    """

    def _eval_power(self, e):
        if e.is_integer and e.is_even:
            return sympy.Integer(1)
        return None

    @classmethod
    def eval(cls, x):
        if x.is_extended_nonnegative:
            return sympy.Integer(1)
        if x.is_extended_negative:
            return sympy.Integer(-1)
        return None


class NumpyPrinter(NumPyPrinter):
    """SymPy's NumPy printer with ``np.`` names and element-wise forms fast on arrays.

    * ``Max``/``Min`` → nested ``np.maximum``/``np.minimum`` (not ``reduce``);
    * ``x**2`` → ``x*x``, ``x**-1`` → ``1/x``, ``x**(1/2)`` → ``np.sqrt(x)``;
    * ``Piecewise`` → nested ``np.where`` (every branch must be safe to evaluate);
    * :class:`sgn` → ``np.copysign(1.0, x)``; rationals as ``(p/q)`` in double.
    """

    printmethod = "_screwsym_numpycode"

    def __init__(self):
        super().__init__({"fully_qualified_modules": False, "allow_unknown_functions": False})

    def _module_format(self, fqn, register=True):  # noqa: D401 - SymPy hook
        name = fqn.split(".")[-1]
        return "np." + name

    def _nested(self, fn: str, expr) -> str:
        args = [self._print(a) for a in expr.args]
        out = args[0]
        for a in args[1:]:
            out = f"np.{fn}({out}, {a})"
        return out

    def _print_Max(self, expr):
        return self._nested("maximum", expr)

    def _print_Min(self, expr):
        return self._nested("minimum", expr)

    def _atom(self, b) -> str:
        s = self._print(b)
        return s if (b.is_Symbol or b.is_Function or (b.is_Number and b >= 0)) else f"({s})"

    def _print_Pow(self, expr, rational=False):
        b, e = expr.as_base_exp()
        if e == 2:
            s = self._atom(b)
            return f"({s}*{s})"
        if e == -1:
            return f"(1/{self._atom(b)})"
        if e == sympy.Rational(1, 2):
            return f"np.sqrt({self._print(b)})"
        if e == -sympy.Rational(1, 2):
            return f"(1/np.sqrt({self._print(b)}))"
        if e == -2:
            s = self._atom(b)
            return f"1/({s}*{s})"
        return super()._print_Pow(expr, rational=rational)

    def _print_Rational(self, expr):
        if expr.q == 1:
            return f"{expr.p}.0"
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Integer(self, expr):
        return f"{expr.p}.0"

    def _print_Piecewise(self, expr):
        *pairs, last = expr.args
        if last.cond != sympy.true:
            raise ValueError("Piecewise for kernels needs a final (expr, True) branch")
        out = self._print(last.expr)
        for e, c in reversed(pairs):
            out = f"np.where({self._print(c)}, {self._print(e)}, {out})"
        return out

    def _print_sgn(self, expr):
        return f"np.copysign(1.0, {self._print(expr.args[0])})"

    def _print_Pi(self, expr):
        return "np.pi"


@functools.cache
def printer() -> NumpyPrinter:
    return NumpyPrinter()


@dataclass(frozen=True)
class Block:
    """A section of a kernel: named outputs computed from named inputs, one joint CSE.

    Attributes:
        title: the section comment in the generated code.
        outputs: ``(name, expression)`` pairs in output order; free symbols must be
            inputs of the kernel or outputs of earlier blocks (same names).
        prefix: prefix of the CSE temporaries (unique per kernel section).
    """

    title: str
    outputs: tuple[tuple[str, sympy.Expr], ...]
    prefix: str = "x"


@dataclass(frozen=True)
class PrintedBlock:
    title: str
    lines: tuple[str, ...]
    ops: int
    outputs: tuple[str, ...] = field(default=())


def _count_ops(exprs: Iterable[sympy.Expr]) -> int:
    return int(sum(sympy.count_ops(e) for e in exprs))


def print_block(block: Block) -> PrintedBlock:
    """CSE a block's outputs together (canonical order) and print each assignment."""
    names = [n for n, _ in block.outputs]
    # outputs may use earlier outputs of the same block: substitute so that the CSE (which
    # hoists temporaries above all outputs) sees pure functions of the block's inputs
    exprs: list[sympy.Expr] = []
    known: dict[sympy.Symbol, sympy.Expr] = {}
    for n, e in block.outputs:
        e = sympy.sympify(e).xreplace(known) if known else sympy.sympify(e)
        exprs.append(e)
        known[sympy.Symbol(n, real=True)] = e
    # a guarded denominator nz(x) is printed with x twice: name each distinct x once and
    # compute those names first
    guard_of: dict[sympy.Expr, sympy.Symbol] = {}
    for e in exprs:
        for g in sorted(e.atoms(nz), key=sympy.default_sort_key):
            if not g.args[0].is_Symbol and g.args[0] not in guard_of:
                guard_of[g.args[0]] = sympy.Symbol(f"_{block.prefix}den{len(guard_of)}", real=True)
    if guard_of:
        sub = {nz(x): nz(sym) for x, sym in guard_of.items()}
        exprs = [e.xreplace(sub) for e in exprs]
    p = printer()
    lines: list[str] = []
    ops = 0
    stages = []
    if guard_of:
        stages.append(([str(s) for s in guard_of.values()], list(guard_of), f"_{block.prefix}g"))
    stages.append((names, exprs, f"_{block.prefix}"))
    for out_names, out_exprs, prefix in stages:
        repl, reduced = sympy.cse(
            out_exprs, symbols=sympy.numbered_symbols(prefix), order="canonical", optimizations=None
        )
        lines += [f"{s} = {p.doprint(e)}" for s, e in repl]
        lines += [f"{n} = {p.doprint(e)}" for n, e in zip(out_names, reduced, strict=True)]
        ops += _count_ops([e for _, e in repl] + list(reduced))
    return PrintedBlock(block.title, tuple(lines), ops, tuple(names))


# --------------------------------------------------------------------------- templates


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
    return env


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


def sha256(data: str | bytes) -> str:
    if isinstance(data, str):
        data = data.encode()
    return hashlib.sha256(data).hexdigest()


class TreeError(RuntimeError):
    """The output folder is not a generated tree: refusing to write (and delete) there."""


def write_tree(root: Path, files: Mapping[str, str], *, manifest: Mapping | None = None) -> list[str]:
    """Write ``files`` (relative path → text) under ``root``; remove files no longer generated.

    Only files that the previous ``MANIFEST.json`` in ``root`` lists (the generator's own
    output) are ever removed; a non-empty ``root`` without such a manifest is refused, so a
    mistyped ``--out`` cannot wipe a folder. A new ``MANIFEST.json`` lists every file with its
    SHA-256 and the ``manifest`` fields. Returns the sorted list of written paths.

    Raises:
        TreeError: ``root`` is a non-empty folder that the generator did not write.
    """
    root = Path(root)
    previous = previous_files(root)
    root.mkdir(parents=True, exist_ok=True)
    entries = dict(sorted(files.items()))
    man = {
        **(dict(manifest) if manifest else {}),
        "files": {k: sha256(v) for k, v in entries.items()},
    }
    entries["MANIFEST.json"] = json.dumps(man, indent=2, sort_keys=True) + "\n"
    for rel in sorted(previous - set(entries)):
        p = root / rel
        if p.is_file():
            p.unlink()
    for rel, text in entries.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        data = text.encode() if isinstance(text, str) else text
        if not p.exists() or p.read_bytes() != data:
            p.write_bytes(data)
    for d in sorted((p for p in root.rglob("*") if p.is_dir()), reverse=True):
        if d.name == "__pycache__":
            shutil.rmtree(d, ignore_errors=True)
        elif not any(d.iterdir()):
            d.rmdir()
    return sorted(entries)


def previous_files(root: Path) -> set[str]:
    """The files a previous generation listed in ``root/MANIFEST.json`` (empty for a new folder)."""
    if not root.exists():
        return set()
    if not root.is_dir():
        raise TreeError(f"{root}: not a folder")
    man = root / "MANIFEST.json"
    if man.is_file():
        try:
            data = json.loads(man.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            data = None
        if isinstance(data, dict) and isinstance(data.get("files"), dict):
            return {k for k in data["files"] if isinstance(k, str) and ".." not in Path(k).parts} | {"MANIFEST.json"}
    if any(p.name != "__pycache__" for p in root.iterdir()):
        raise TreeError(
            f"{root}: not empty and has no generator MANIFEST.json; refusing to write a generated tree "
            "there (give an empty or new folder)"
        )
    return set()


FIGURE_SUFFIXES = (".png",)


def _tree(root: Path) -> dict[str, bytes]:
    return {
        p.relative_to(root).as_posix(): p.read_bytes()
        for p in sorted(Path(root).rglob("*"))
        if p.is_file() and "__pycache__" not in p.parts
    }


def diff_trees(expected: Path, actual: Path, *, limit: int = 40) -> list[str]:
    """Human-readable differences between two trees (missing, extra, changed files).

    Every file is compared by content, figures too: matplotlib and its FreeType are pinned
    (constraints.txt) and the figures carry no dates.
    """
    a, b = _tree(expected), _tree(actual)
    out: list[str] = []
    for k in sorted(set(a) - set(b)):
        out.append(f"missing in {actual}: {k}")
    for k in sorted(set(b) - set(a)):
        out.append(f"not generated any more: {k}")
    for k in sorted(set(a) & set(b)):
        if a[k] != b[k]:
            try:
                d = difflib.unified_diff(
                    b[k].decode().splitlines(), a[k].decode().splitlines(), f"{actual}/{k}", f"{expected}/{k}", n=1
                )
                out.append(f"changed: {k}\n" + "\n".join(list(d)[:limit]))
            except UnicodeDecodeError:
                out.append(f"changed (binary): {k}")
    return out


def matrix_symbols(prefix: str, rows: int, cols: int) -> sympy.Matrix:
    """``prefix{i}{j}`` real symbols, as used for kernel inputs (e.g. ``w01``)."""
    return sympy.Matrix(rows, cols, lambda i, j: sympy.Symbol(f"{prefix}{i}{j}", real=True))


def symbols(names: Sequence[str]) -> tuple[sympy.Symbol, ...]:
    return tuple(sympy.Symbol(n, real=True) for n in names)


class nz(sympy.Function):  # noqa: N801 - a SymPy function name
    """``nz(x)``: x, or 1 where x = 0 — a denominator guard for ratios whose numerator vanishes there.

    Printed as ``np.where(x == 0, 1.0, x)``; symbolically it is x (the guard only matters at 0/0).
    """

    def _eval_rewrite_as_Id(self, x, **kwargs):
        return x


def _print_nz(self, expr):
    x = self._print(expr.args[0])
    return f"np.where({x} == 0, 1.0, {x})"


NumpyPrinter._print_nz = _print_nz
