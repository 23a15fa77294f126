"""Numeric functions of SymPy matrices printed by the generator's one CSE path
(:func:`~.blocks.print_block`) and its printers, for code made at run time: a closed loop's
``η, Jηθ, Jηφ, Jω, Jv`` as a NumPy function (on floats or on arrays, which broadcast) and as the
numba scalar code of its compiled Newton solve (:mod:`screwsym.mechanisms._newton_jit`). Both are
printed from the same CSE of all the matrices, so they compute every value by the same
operations in the same order.

The text compiled is the printers' own output from the mechanism's expressions (never text read
from a file): symbols are renamed ``_q0, _q1, ...`` first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy

from .blocks import Block, print_block
from .printer import TabledPowerPrinter

__all__ = ["MatrixFunction", "matrix_function", "scalar_source"]


def _block(variables, mats, prefix: str = "c") -> tuple[Block, list[tuple[int, int]]]:
    names = {v: sympy.Symbol(f"_q{k}", real=True) for k, v in enumerate(variables)}
    outputs, shapes, k = [], [], 0
    for M in mats:
        M = sympy.Matrix(M)
        shapes.append(M.shape)
        for e in M:
            outputs.append((f"_o{k}", sympy.sympify(e).xreplace(names)))
            k += 1
    return Block("the loop functions", tuple(outputs), prefix), shapes


@dataclass(frozen=True)
class MatrixFunction:
    """``f(*values)``: the matrices' entries, flat (row-major, matrix after matrix), as floats or
    as arrays broadcast over the arguments (a constant entry stays a scalar); ``shapes``."""

    function: object
    shapes: tuple[tuple[int, int], ...]

    def __call__(self, *values):
        return self.function(*values)


def matrix_function(variables, mats) -> MatrixFunction:
    """The NumPy function of the entries of ``mats`` in ``variables`` (one CSE over all of them)."""
    block, shapes = _block(variables, mats)
    printed = print_block(block)
    args = ", ".join(f"_q{k}" for k in range(len(variables)))
    body = [f"    {line}" for line in printed.lines]
    outs = ", ".join(printed.outputs)
    src = f"def _f({args}):\n" + "\n".join(body) + f"\n    return ({outs},)\n"
    namespace: dict = {"np": np}
    exec(compile(src, "<screwsym loop functions>", "exec"), namespace)  # noqa: S102 - printed by the generator
    return MatrixFunction(namespace["_f"], tuple(shapes))


def scalar_source(variables, mats, which: dict[int, str]) -> tuple[str, list[float]]:
    """Numba scalar code ``_ev(q, <arrays>, P)`` that writes the entries of the matrices
    ``which`` names (``{index in mats: array name}``, e.g. ``{0: "e", 2: "J"}``) into those
    arrays (a column matrix into a vector), from ``q`` (the values of ``variables``), and the
    exponent table ``P`` it reads (:class:`~.printer.TabledPowerPrinter`)."""
    block, shapes = _block(variables, mats)
    pr = TabledPowerPrinter()
    printed = print_block(block, scalar=pr)
    arrays = ", ".join(which[i] for i in sorted(which))
    lines = [f"def _ev(q, {arrays}, P):"]
    lines += [f"    _q{k} = q[{k}]" for k in range(len(variables))]
    lines += [f"    {line}" for line in printed.scalar_lines]
    k = 0
    for i, (r, c) in enumerate(shapes):
        for a in range(r):
            for b in range(c):
                if i in which:
                    index = f"{a}" if c == 1 else f"{a}, {b}"
                    lines.append(f"    {which[i]}[{index}] = _o{k}")
                k += 1
    return "\n".join(lines) + "\n", pr.exponents
