"""The LaTeX documents of the derivations: every formula rendered from a derivation result.

:func:`documents` returns ``{file name: LaTeX}`` for ``generated/latex/``. Each document
shows the setting (ĝ for the case), the dual characteristic polynomial with its real and
dual parts, the roots, eigenvectors, pitches and the h-basis, numbered, with a section on
where the result differs from the paper's printed form. Nothing here types a formula in:
the expressions are the fields of the dataclasses the derivations return. One module a
document; the shared display helpers are in :mod:`._display`.
"""

from screwsym.latex import render_latex

from ._display import display_lines, eq
from .h_basis import doc_h_basis
from .n_dof import doc_n_dof
from .one_two_dof import doc_one_two_dof
from .rps3 import doc_rps3
from .singularities import doc_singularities
from .symmetric_eigen import doc_symmetric_eigen
from .systems import doc_systems
from .three_dof import doc_three_dof

__all__ = ["DOCS", "display_lines", "documents", "eq"]

DOCS = {
    "one_two_dof.tex": doc_one_two_dof,
    "three_dof.tex": doc_three_dof,
    "n_dof.tex": doc_n_dof,
    "h_basis.tex": doc_h_basis,
    "singularities.tex": doc_singularities,
    "symmetric_eigen.tex": doc_symmetric_eigen,
    "rps3.tex": doc_rps3,
    "systems.tex": doc_systems,
}


def documents() -> dict[str, str]:
    return {name: render_latex("derivation.tex.jinja", doc=f()) for name, f in DOCS.items()}
