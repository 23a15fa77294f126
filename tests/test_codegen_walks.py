"""The code generator's DAG walks give SymPy's own tree results: ``cse_stages``' scan equals
``atoms(Symbol)`` and ``atoms(nz)``, and the loop functions' renaming equals ``xreplace``, on
expressions whose subtrees are shared (a closed loop's Jacobians) and on random ones."""

import random

import sympy

from screwsym.codegen.blocks import _symbols_and_guards
from screwsym.codegen.functions import _renamed
from screwsym.codegen.printer import nz
from screwsym.mechanisms import get


def _random_expr(rng, syms, depth):
    if depth == 0:
        return rng.choice([*syms, sympy.Integer(rng.randint(-3, 3)), sympy.Rational(1, rng.randint(2, 5))])
    a, b = _random_expr(rng, syms, depth - 1), _random_expr(rng, syms, depth - 1)
    op = rng.choice(["add", "mul", "sin", "pow", "nz"])
    if op == "add":
        return a + b
    if op == "mul":
        return a * b
    if op == "sin":
        return sympy.sin(a) + sympy.cos(b)
    if op == "pow":
        return a ** rng.randint(-2, 3)
    return a / nz(b + 1)


def test_scan_and_rename_equal_sympys_tree_walks_on_random_expressions():
    rng = random.Random(5)
    syms = sympy.symbols("a b c d", real=True)
    new = {s: sympy.Symbol(f"_q{k}", real=True) for k, s in enumerate(syms[:3])}
    memo: dict = {}
    for _ in range(200):
        e = _random_expr(rng, syms, rng.randint(1, 5))
        found_syms, guards = _symbols_and_guards(e)
        assert found_syms == e.atoms(sympy.Symbol) and guards == e.atoms(nz)
        assert sympy.srepr(_renamed(e, new, memo)) == sympy.srepr(e.xreplace(new))


def test_rename_equals_xreplace_on_a_closed_loops_shared_subtrees():
    m = get("3rps")
    names = {v: sympy.Symbol(f"_q{k}", real=True) for k, v in enumerate(m.variables)}
    memo: dict = {}
    entries = [e for M in m._loop_matrices() for e in sympy.Matrix(M)]
    for e in entries:
        assert sympy.srepr(_renamed(e, names, memo)) == sympy.srepr(e.xreplace(names))
    assert len(memo) < sum(1 for e in entries for _ in sympy.preorder_traversal(e))  # subtrees shared
