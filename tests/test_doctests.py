"""Every function of the API reference (docs/api.rst) has an example, and the examples run.

The functions are read from the reference itself: ``autofunction`` entries, the ``:members:`` of
an ``automodule``, or every function of its ``__all__`` when it lists none. Each docstring's
examples run as a doctest (NumPy kernels: no compile on a first call).
"""

import doctest
import importlib
import inspect
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def documented_functions():
    text = (ROOT / "docs" / "api.rst").read_text(encoding="utf-8")
    out = {}
    for m in re.finditer(r"^\.\. autofunction:: (\S+)", text, re.M):
        mod, _, name = m.group(1).rpartition(".")
        out[m.group(1)] = getattr(importlib.import_module(mod), name)
    for m in re.finditer(r"^\.\. automodule:: (\S+)\n((?:   :\S+:.*\n)*)", text, re.M):
        mod = importlib.import_module(m.group(1))
        members = re.search(r":members: (.+)", m.group(2))
        names = [n.strip() for n in members.group(1).split(",")] if members else list(mod.__all__)
        for n in names:
            f = getattr(mod, n)
            if inspect.isfunction(f):
                out[f"{m.group(1)}.{n}"] = f
    return out


FUNCTIONS = documented_functions()


def test_the_reference_documents_the_main_entry_points():
    for name in ("screwsym.analyze", "screwsym.derive.derive", "screwsym.singularities.classify"):
        assert name in FUNCTIONS
    assert len(FUNCTIONS) >= 75


@pytest.fixture(scope="module")
def numpy_kernels():
    import screwsym_kernels

    with screwsym_kernels.use_backend("numpy"):
        yield


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_example_runs(name, numpy_kernels):
    f = FUNCTIONS[name]
    tests = doctest.DocTestFinder(recurse=False).find(f, name, globs={})
    examples = [e for t in tests for e in t.examples]
    assert examples, f"{name} has no example in its docstring"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    assert runner.failures == 0, f"{name}: {runner.failures} failing example(s)"
