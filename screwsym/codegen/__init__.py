"""Code generation: derived SymPy expressions → NumPy kernels and LaTeX, through jinja2.

The pipeline follows STYLE.md: a *spec* (named inputs, blocks of named outputs, each block
one joint CSE), a *printer* (:class:`NumpyPrinter`, a customised SymPy NumPy printer), and
*templates* that only lay the printed code out (``screwsym/templates/*.jinja``).

Modules: :mod:`.printer`, :mod:`.blocks` (specs and CSE), :mod:`.render` (jinja2, ruff),
:mod:`.tree` (writing and diffing generated trees). Nothing here is imported by
``import screwsym`` or by the generated kernels: it is the generator's, not the runtime's.

Determinism: every CSE runs with ``order="canonical"`` and temporaries from
``numbered_symbols``; files are written with ``\\n`` line ends and formatted with the
pinned ruff; nothing depends on dict order of SymPy internals, dates or versions (the
versions and input hashes go to one ``MANIFEST.json``). :func:`write_tree` writes a whole
tree and removes files it no longer makes; :func:`diff_trees` compares two trees.
"""

from .blocks import Block, PrintedBlock, matrix_symbols, print_block, symbols
from .printer import NumpyPrinter, ScalarPrinter, nz, printer, scalar_printer, sgn
from .render import TEMPLATES, environment, format_python, render
from .tree import TreeError, diff_trees, previous_files, sha256, write_tree

__all__ = [
    "Block",
    "NumpyPrinter",
    "ScalarPrinter",
    "scalar_printer",
    "PrintedBlock",
    "print_block",
    "printer",
    "render",
    "environment",
    "format_python",
    "write_tree",
    "previous_files",
    "diff_trees",
    "sha256",
    "sgn",
    "nz",
    "matrix_symbols",
    "symbols",
    "TreeError",
    "TEMPLATES",
]
