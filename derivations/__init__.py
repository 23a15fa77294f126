"""Derivations: one module per derived result, each a typed function returning a frozen dataclass.

Every result is derived here with screwsym's dual algebra and SymPy from first principles
(the paper's printed formulas are only compared against, never typed in). The generator
(:mod:`derivations.build`) turns the results into the ``screwsym_kernels`` package and the
LaTeX documents under ``generated/``.

Modules:

* :mod:`.metric` — ĝ = ĴᵀĴ from a symbolic dual Jacobian; ĝ for unit screws in
  (hi, cij, sij, dij) from the dual inner product.
* :mod:`.one_two_dof` — 1 and 2 DOF: the dual characteristic polynomial, roots,
  eigenvectors, pitches; equal to the paper's eqs. (7)–(8).
* :mod:`.three_dof` — 3 DOF: the real cubic (eq. 9), Cardan's trigonometric roots
  (eq. 10), the dual parts and pitch formula (eqs. 11–12), eigenvectors.
* :mod:`.n_dof` — n DOF: the factor λ̂^(n−3) and the residual dual cubic (eq. 13).
* :mod:`.h_basis` — the h-basis for 2 and 3 DOF (generalized eigenproblem, T1 T2 T3).
* :mod:`.symmetric_eigen` — the stable eigen-solver steps the kernels use (deviatoric
  Cardan root, adjugate eigenvector, orthonormal completion, 2×2 Jacobi rotation).
* :mod:`.rps3` — the 3-RPS specialised: its equivalent Jacobian and ĝ in (l, θ), and the
  named forms its document shows (:func:`.rps3.rps3_forms`).
* :mod:`.singularities` — loss conditions for 2, 3 and n DOF and the 3-RPS.
* :mod:`.printed` — the paper's printed formulas and 3-RPS table entries, compared with the
  derivations; :mod:`.presentation`, :mod:`.grouping` — the documents' regrouped forms (checked).
* :mod:`.documents` — the LaTeX documents: every display printed from a derived expression.
"""


class DerivationError(RuntimeError):
    """A derivation's own check failed: the derived result is wrong and nothing is generated."""


def check(condition, what: str) -> None:
    """Raise :class:`DerivationError` unless ``condition`` holds (never ``assert``: ``-O`` strips it)."""
    if not condition:
        raise DerivationError(f"derivation check failed: {what}")
