"""Specs of generated code: blocks of named outputs, one joint CSE each, printed.

A :class:`Block` is a titled tuple of ``(name, expression)`` outputs; :func:`print_block`
runs one canonical CSE over all of them and prints each line with :func:`printer`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import sympy

from .printer import nz, printer, scalar_printer

__all__ = ["Block", "CseStage", "PrintedBlock", "cse_stages", "print_block", "matrix_symbols", "symbols"]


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
    #: the same assignments in :class:`~.printer.ScalarPrinter` forms (numba scalar code)
    scalar_lines: tuple[str, ...] = field(default=())


def _count_ops(exprs: Iterable[sympy.Expr]) -> int:
    return int(sum(sympy.count_ops(e) for e in exprs))


@dataclass(frozen=True)
class CseStage:
    """One stage of a block's CSE: the temporaries ``(symbol, expression)`` and the outputs
    ``(name, reduced expression)`` they feed, in order."""

    temporaries: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    outputs: tuple[tuple[str, sympy.Expr], ...]


def cse_stages(block: Block) -> tuple[CseStage, ...]:
    """The one CSE of every printed block (kernels, derive/generate modules, run-time functions,
    the C export): the outputs CSE'd together in canonical order; outputs that use earlier outputs
    of the block see them substituted; a guarded denominator ``nz(x)`` gets its ``x`` named once,
    in a first stage."""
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
    todo = []
    if guard_of:
        todo.append(([str(s) for s in guard_of.values()], list(guard_of), f"_{block.prefix}g"))
    todo.append((names, exprs, f"_{block.prefix}"))
    stages = []
    for out_names, out_exprs, prefix in todo:
        repl, reduced = sympy.cse(
            out_exprs, symbols=sympy.numbered_symbols(prefix), order="canonical", optimizations=None
        )
        stages.append(CseStage(tuple(repl), tuple(zip(out_names, reduced, strict=True))))
    return tuple(stages)


def print_block(block: Block, scalar=None) -> PrintedBlock:
    """A block's :func:`cse_stages` printed, each assignment in the NumPy forms and in the scalar
    forms of ``scalar`` (a printer; default :func:`~.printer.scalar_printer`)."""
    p, sp = printer(), scalar if scalar is not None else scalar_printer()
    lines: list[str] = []
    scalar_lines: list[str] = []
    ops = 0
    for st in cse_stages(block):
        pairs = [(str(s), e) for s, e in st.temporaries] + list(st.outputs)
        lines += [f"{n} = {p.doprint(e)}" for n, e in pairs]
        scalar_lines += [f"{n} = {sp.doprint(e)}" for n, e in pairs]
        ops += _count_ops([e for _, e in pairs])
    names = tuple(n for n, _ in block.outputs)
    return PrintedBlock(block.title, tuple(lines), ops, names, tuple(scalar_lines))


# --------------------------------------------------------------------------- templates


def matrix_symbols(prefix: str, rows: int, cols: int) -> sympy.Matrix:
    """``prefix{i}{j}`` real symbols, as used for kernel inputs (e.g. ``w01``)."""
    return sympy.Matrix(rows, cols, lambda i, j: sympy.Symbol(f"{prefix}{i}{j}", real=True))


def symbols(names: Sequence[str]) -> tuple[sympy.Symbol, ...]:
    return tuple(sympy.Symbol(n, real=True) for n in names)
