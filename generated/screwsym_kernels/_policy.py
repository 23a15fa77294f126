# Copied verbatim by derivations.build from screwsym/policy.py.
# Do not edit by hand: edit the source and run `make generate`.
"""The one decision policy: rank, self-motions, coupling and repeated roots.

Every numeric decision screwsym makes about a dual Jacobian ``Ĵ = Jω + ε Jv`` goes through
the functions of this module — :func:`screwsym.analyze` (float and mpmath), the generated
kernels (this file is copied verbatim into ``screwsym_kernels/_policy.py``, which is why it
imports NumPy alone), :mod:`screwsym.singularities` and :func:`screwsym.sweep`.

The decisions, for ``n`` joints (README, "How decisions are made"):

* **Rank of Jω** from its singular values σ₁ ≥ σ₂ ≥ …: σᵢ counts when
  ``σᵢ > rtol · max(σ₁, ref_ω)``. Singular values are invariant under rigid motions of the
  base frame (Jω → R Jω), and the default ``rtol`` (:func:`default_rtol`) is the round-off
  level, as in ``numpy.linalg.matrix_rank``: only what round-off cannot tell from zero is
  called zero. ``ref_ω`` is a reference magnitude (0 for a serial chain; for a closed loop
  the size of the terms of eq. 16, so that a Ĵ that cancels is not rescaled into rank).
* **Self-motions** among the directions N of null(Jω): with ``B = Jv N`` and its canonical
  basis (eigenvectors of BᵀB), a direction y is a self-motion (Ĵθ = 0) when
  ``|B y| ≤ rtol · max(‖Jv‖_F, ref_v) · κ_ω``, κ_ω = σ₁/σ_r the conditioning of the
  computed null space. Otherwise it is a pure translation.
* **Coupling** of the translations to the screws (h-basis): the cosines of the principal
  angles between range(Jω) (the screws' rotation axes) and range(B) (the translation
  velocities) — dimensionless and invariant under rigid motions and under J → J·A. A
  translation is coupled when its cosine exceeds ``rtol · (κ_ω + κ_B)``.
* **Repeated eigenvalues**: adjacent λᵢ − λᵢ₊₁ ≤ rtol · λ₁. A cluster changes only the
  choice of eigenvectors inside it (they diagonalise g0 there), never a reported value.
* **Scale**: a configuration is accepted when its largest entry lies in
  [:data:`SCALE_MIN`, :data:`SCALE_MAX`]; inside, it is scaled by the power of two at its
  largest entry (exact), so results do not depend on the scale at all. Its rotational part
  Jω must be zero or have its largest entry at least :data:`ROTATION_MIN` times the
  configuration's (below that, |Jωθ|² underflows in float arithmetic: such a Jacobian needs
  another unit of length, which scales Jv alone).

Reported values always follow from the twist ``Ĵθ = ω + ε v`` of the chosen θ:
``λ = |ω|²``, ``λ0 = 2 ω·v``, pitch ``λ0/(2λ)`` for a screw and ``+inf`` for a translation
or a self-motion.
"""

import numpy as np

__all__ = [
    "lock_columns",
    "EPS",
    "SCALE_MIN",
    "SCALE_MAX",
    "ROTATION_MIN",
    "default_rtol",
    "resolve_rtol",
    "rank_tolerance",
    "self_motion_tolerance",
    "coupling_tolerance",
    "cluster_tolerance",
    "scale_exponent",
    "in_range",
    "rotation_in_range",
    "rotation_message",
    "LOOP_CLOSURE_TOL",
    "LOOP_CLOSURE_EXACT_DPS",
    "LOOP_CLOSURE_EXACT_TOL",
    "loop_closure_tolerance",
    "loop_closed",
]

#: Machine epsilon of float64.
EPS = float(np.finfo(np.float64).eps)

#: The accepted magnitudes of a configuration's largest entry: λ = |ω|² and its products
#: stay normal floats inside (1e-150² · n and 1e150² · n do not under- or overflow).
SCALE_MIN = 1e-150
SCALE_MAX = 1e150
#: The smallest accepted ratio of the largest entry of Jω to the configuration's largest entry
#: (unless Jω is zero): |Jωθ|² of a scaled configuration stays a normal float.
ROTATION_MIN = 1e-150

#: Multiple of ``max(n, 3) · eps`` that is the default relative tolerance.
ROUNDOFF_FACTOR = 32


def default_rtol(n, eps=EPS):
    """The default relative tolerance for ``n`` joints: ``32 · max(n, 3) · eps``.

    The round-off level of the singular values and eigenvalues computed from a ``6 × n``
    Jacobian (``numpy.linalg.matrix_rank`` uses ``max(rows, cols) · eps``; the factor 32
    covers the closed-form eigen-solvers of the kernels, measured at ≤ 4 ε·cond).
    ``eps`` is 10^(1 − dps) for mpmath at ``dps`` digits.
    """
    return ROUNDOFF_FACTOR * max(int(n), 3) * eps


def resolve_rtol(rtol, n, eps=EPS):
    """``rtol`` checked (a real number in (0, 1)), or the default for ``n`` joints when ``None``.

    Raises:
        TypeError: not a number (a string is never parsed). ValueError: outside (0, 1).
    """
    if rtol is None:
        return default_rtol(n, eps)
    if isinstance(rtol, bool | str | bytes):
        raise TypeError(f"rtol: expected a number in (0, 1) or None, got {type(rtol).__name__}")
    try:
        r = float(rtol)
    except (TypeError, ValueError):
        raise TypeError(f"rtol: expected a number in (0, 1) or None, got {type(rtol).__name__}") from None
    if not (r == r and 0 < r < 1):
        raise ValueError(f"rtol: expected a number in (0, 1) or None, got {rtol!r}")
    return r if eps == EPS else rtol


def _max(a, b):
    """Elementwise maximum of arrays, or of scalars of any kind (floats, mpmath)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.maximum(a, b)
    return a if a >= b else b


def rank_tolerance(sigma_max, rtol, reference=0.0):
    """The threshold a singular value of Jω must exceed to count: ``rtol · max(σ₁, ref)``."""
    return rtol * _max(sigma_max, reference)


def self_motion_tolerance(jv_norm, kappa_omega, rtol, reference=0.0):
    """The threshold ``|Jv N y|`` must exceed for a translation (else a self-motion)."""
    return rtol * _max(jv_norm, reference) * kappa_omega


def coupling_tolerance(kappa_omega, kappa_b, rtol):
    """The threshold a principal cosine between range(Jω) and range(B) must exceed to couple."""
    return rtol * (kappa_omega + kappa_b)


def cluster_tolerance(lam_max, rtol):
    """Two adjacent eigenvalues of g closer than this are one repeated eigenvalue."""
    return rtol * lam_max


def lock_columns(vectors):
    """The h-basis's locked joints: one pivot column per self-motion (``vectors``: their joint
    rates, as decided on J itself), by Gaussian elimination with partial pivoting, in order.

    The h-basis takes its other screws from J without these columns, column-scaled. Locking pivot
    columns, rather than taking an orthogonal complement of the self-motions, mixes no columns, so
    the column scaling keeps every other column's accuracy; and a column below rtol of the others
    (a self-motion here) is locked itself instead of being scaled up to the size of the rest.
    Works on floats and mpmath numbers alike.
    """
    rows = [list(v) for v in vectors]
    piv = []
    for i, row in enumerate(rows):
        p = max((k for k in range(len(row)) if k not in piv), key=lambda k: abs(row[k]))
        piv.append(p)
        for other in rows[i + 1 :]:
            f = other[p] / row[p]
            for k in range(len(row)):
                other[k] = other[k] - f * row[k]
    return piv


def scale_exponent(largest):
    """The power-of-two exponent ``e`` with ``largest / 2**e`` in [0.5, 1) (0 for 0)."""
    return np.frexp(largest)[1]


def in_range(largest):
    """The configurations whose largest entry is accepted (see :data:`SCALE_MIN`)."""
    return (largest >= SCALE_MIN) & (largest <= SCALE_MAX)


def rotation_in_range(rotation_largest, largest):
    """The configurations whose Jω is accepted: zero, or its largest entry at least
    :data:`ROTATION_MIN` times the configuration's largest entry."""
    return (rotation_largest == 0) | (rotation_largest >= ROTATION_MIN * largest)


def rotation_message(subject: str, rotation_largest: float, largest: float) -> str:
    """The error for a configuration whose Jω is below :data:`ROTATION_MIN` of its largest entry
    (``subject`` names it: ``"configuration (3,)"``, ``"the Jacobian"``)."""
    return (
        f"{subject} has a rotational part Jω whose largest entry {rotation_largest:.3g} is "
        f"below {ROTATION_MIN:.0e} of the configuration's largest entry {largest:.3g} (|Jωθ|² would "
        "underflow); express Jv in another unit of length"
    )


# --------------------------------------------------------------------------- loop closure

#: Given passive values must close the loops to this: the closure rotation of every loop (its
#: angle, radians) and its closure displacement divided by the mechanism's length scale, each at
#: most 1e-8 (for loops given by other equations, each equation's residual over the length of its
#: gradient, the configuration's first-order distance from its solution set). Values printed to
#: 10 significant digits are off by at most 5e-11 each, so a chain of six joints with lever arms
#: up to twice the length scale closes to 6·2·1.6e-10 ≈ 2e-9 (a margin of 5); the library's own
#: passive solve closes to 1e-12 of the length scale. An error of 1e-6 in a passive angle moves
#: the loop by 1e-6 rad (a revolute turns the platform by its error, whatever its lever arm): 100
#: times the tolerance. About √eps (1.5e-8): a first-order quantity such as Ĵ evaluated at passive
#: values this far from closing is off by as much, far beyond round-off but below what matters.
LOOP_CLOSURE_TOL = 1e-8
#: Exact (SymPy) passive values are checked at this many digits ...
LOOP_CLOSURE_EXACT_DPS = 50
#: ... and must close to this (the same measures): exact values that close only to a float's
#: precision are refused, an exact analysis of them would be of another configuration.
LOOP_CLOSURE_EXACT_TOL = 1e-40


def loop_closure_tolerance(exact=False):
    """The accepted closure error (radians, or relative to the length scale) of given passive values:
    :data:`LOOP_CLOSURE_TOL`, or :data:`LOOP_CLOSURE_EXACT_TOL` for exact (SymPy) values."""
    return LOOP_CLOSURE_EXACT_TOL if exact else LOOP_CLOSURE_TOL


def loop_closed(errors, exact=False):
    """Whether closure errors (radians, or relative to the length scale) are all within tolerance."""
    tol = loop_closure_tolerance(exact)
    return all(e <= tol for e in errors)
