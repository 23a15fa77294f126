"""The one decision policy: rank, self-motions, coupling and repeated roots.

Every numeric decision screwsym makes about a dual Jacobian ``Ĵ = Jω + ε Jv`` goes through
the functions of this module — :func:`screwsym.analyze` (float and mpmath), the generated
kernels (this module is ``screwsym_runtime.policy``, which both the library and the generated
``screwsym_kernels`` import: that is why it imports NumPy alone), :mod:`screwsym.singularities`
and :func:`screwsym.sweep`.

The decisions, for ``n`` joints (docs/decisions.md), all made by :func:`decide`:

* **Rank of Jω** from its singular values σ₁ ≥ σ₂ ≥ …: σᵢ counts when
  ``σᵢ > rtol · max(σ₁, ref_ω)``. Singular values are invariant under rigid motions of the
  base frame (Jω → R Jω), and the default ``rtol`` (:func:`default_rtol`) is the round-off
  level, as in ``numpy.linalg.matrix_rank``: only what round-off cannot tell from zero is
  called zero. ``ref_ω`` is a reference magnitude (0 for a serial chain; for a closed loop
  the size of the terms of eq. 16, so that a Ĵ that cancels is not rescaled into rank).
* **Self-motions** among the directions N of null(Jω): a self-motion is a null vector of the
  whole Jacobian (Ĵθ = 0), judged on the equilibrated ``J̃ = P J D``: ``P`` scales the ω and
  the v rows by the powers of two at their largest column norms (or references), so the unit
  of length does not matter, and ``D`` each column by the power of two at its size, so column
  scaling does not matter either (a column below ``rtol`` of the largest is scaled like the
  largest instead, so it stays at the round-off level, as in the rank rule). The number of
  self-motions is the number of singular values of J̃ (6 × n) with
  ``σᵢ(J̃) ≤ rtol · max(σ₁(J̃), 1)``, at most ``n − r``; their directions are those null vectors
  of J̃ (mapped back, ``θ = D ỹ``) inside null(Jω), and the other directions of null(Jω) are
  pure translations (canonical basis: eigenvectors of ``BᵀB``, ``B = Jv N``). No ``σ₁/σ_r``
  factor: a translation of relative size 1e-8 stays a translation however the columns are
  scaled. Column 2-norms make every scale invariant under rotations of the base frame.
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

from typing import NamedTuple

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
    "self_motion_threshold",
    "self_motion_count",
    "equilibration_scales",
    "column_exponents",
    "column_exponents_rows",
    "equilibrated_rows",
    "translation_gate",
    "translation_lower_bound",
    "EIGEN_ERROR",
    "MARGIN",
    "CLOSED_FORM_RATIO",
    "SIGN_TIE",
    "sign_index",
    "canonical_sign",
    "canonical_sign_rows",
    "FloatOps",
    "Decision",
    "decide",
    "coupling_tolerance",
    "cluster_tolerance",
    "pitch_tolerance",
    "scale_exponent",
    "in_range",
    "rotation_in_range",
    "rotation_message",
    "GAIN_RESIDUAL_FACTOR",
    "NEAR_GAIN_SCREEN",
    "NEAR_GAIN_RTOL",
    "gain_tolerance",
    "fold_distance_tolerance",
    "near_gain_threshold",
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
    if not (r == r and eps <= r < 1):
        # below the round-off unit a rank decision counts round-off as rank (a 0/0 pitch)
        raise ValueError(f"rtol: expected a number in [{float(eps):.3g}, 1) (the round-off unit) or None, got {rtol!r}")
    return r if eps == EPS else rtol


# --------------------------------------------------------------------------- gain (Jηφ) decisions

#: Multiple of ``sqrt(σ_max(Jηφ) · |η|)`` below which σ_min(Jηφ) is zero (see :func:`gain_tolerance`).
GAIN_RESIDUAL_FACTOR = 2.0
#: σ_min/σ_max of Jηφ at or below which the nearest fold is located (a cheap screen: the
#: verdict is taken on the located fold's distance, never on this ratio).
NEAR_GAIN_SCREEN = 0.2
#: A fold closer than this, relative to ``max(1, |θ|∞)``, makes the verdict "near gain".
NEAR_GAIN_RTOL = 1e-3


def gain_tolerance(sigma_ref, residual, rtol):
    """The singular value of Jηφ at or below which it counts as zero (a gained DOF).

    ``max(rtol · σ_ref, 2 · sqrt(σ_ref · r))`` with ``r = |η(θ, φ)|`` the residual of the passive
    values and ``σ_ref`` the larger of σ_max(Jηφ) and σ_max([Jηθ Jηφ]) (a Jηφ that vanishes as a
    whole is not its own reference): near a fold a residual ``r`` leaves the passive values
    uncertain by ``a ≈ sqrt(2 r / c)`` along the null direction (``c`` the curvature of η there,
    of the size of σ_ref), and σ_min(Jηφ) by ``c · a ≈ sqrt(2 c r)``; the factor 2 covers
    ``c ≤ 2 σ_ref``. So a solve that stopped at ``r = 1e-12`` short of a fold cannot call
    σ_min/σ_max = 1e-8 regular, and a configuration accurate to round-off (``r`` ~ 1e-16) is
    decided near the round-off level.
    """
    r = residual if residual > 0 else 0.0
    return max(rtol * sigma_ref, GAIN_RESIDUAL_FACTOR * float(np.sqrt(sigma_ref * r)))


def fold_distance_tolerance(
    theta_scale, fold_residual, sensitivity, n_variables, passive_residual=0.0, normal_size=1.0, eps=EPS
):
    """The distance (in actuated values) below which actuated values are *on* a located fold.

    The sum of three uncertainties: the located fold point's along its line, ``|F| · |e_sᵀ F′⁺|``
    (the residual of the fold system times the sensitivity of the line parameter s to it, the
    s-row of the pseudo-inverse of the fold system's Jacobian, truncated at the round-off level so
    that it stays bounded where w is not unique); the passive solution's, ``r / |Jηθᵀ u|`` (a
    residual r of η at θ is what a fold that far away leaves at best: ``uᵀη`` grows by
    ``|Jηθᵀ u|`` per unit of actuated value, u the unit left null vector of Jηφ); and the
    round-off of the actuated values, ``32 · max(N, 3) · eps · max(1, |θ|∞)`` for N variables.
    """
    conv = fold_residual * sensitivity
    solve = 0.0 if passive_residual <= 0 else (passive_residual / normal_size if normal_size > 0 else np.inf)
    return ROUNDOFF_FACTOR * max(int(n_variables), 3) * eps * max(1.0, theta_scale) + conv + solve


def near_gain_threshold(theta_scale):
    """The distance to a fold (in actuated values) within which the verdict is "near gain"."""
    return NEAR_GAIN_RTOL * max(1.0, theta_scale)


#: A sweep point's gain measure (det Jηφ over the product of its row norms, in [−1, 1]) at or
#: below which the point counts as on a gain singularity and gets no DOF counts (rtol None).
GAIN_MEASURE_MIN = 1e-12


def off_gain_measure(gain_measure, rtol=None):
    """Where a sweep's gain measure keeps a point off a gain singularity, so that Ĵ (eq. 16) and
    its DOF counts exist: ``|measure| > rtol`` (:data:`GAIN_MEASURE_MIN` for None); elementwise
    for arrays, False for NaN (a point not assembled)."""
    tol = GAIN_MEASURE_MIN if rtol is None else rtol
    return np.abs(gain_measure) > tol


def _max(a, b):
    """Elementwise maximum of arrays, or of scalars of any kind (floats, mpmath)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.maximum(a, b)
    return _max_scalar(a, b)


def _max_scalar(a, b):
    """:func:`_max` of two scalars (also the form compiled code uses: ``screwsym_runtime.h_singular_row``)."""
    return a if a >= b else b


def rank_tolerance(sigma_max, rtol, reference=0.0):
    """The threshold a singular value of Jω must exceed to count: ``rtol · max(σ₁, ref)``."""
    return rtol * _max(sigma_max, reference)


def _where(cond, a, b):
    """``a`` where ``cond`` else ``b``: elementwise for arrays, plain for scalars (floats, mpmath)."""
    if isinstance(cond, np.ndarray) or isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.where(cond, a, b)
    return _where_scalar(cond, a, b)


def _where_scalar(cond, a, b):
    """:func:`_where` of scalars (also the form compiled code uses: ``screwsym_runtime.h_singular_row``)."""
    return a if cond else b


def equilibration_scales(colmax, largest, rtol):
    """The scale of each column of the unit-balanced J for the equilibrated J̃ (see
    :func:`decide`): the column's own size, or ``largest`` (the largest column size or
    reference) for a column at or below ``rtol`` of it, which thus stays at the round-off level
    in J̃ (a column below rtol of the others counts as zero, in the rank rule and here alike).
    Elementwise on arrays."""
    return _where(colmax > rtol * largest, colmax, largest)


def self_motion_threshold(sigma_max_equilibrated, rtol):
    """A singular value of the equilibrated J̃ at or below this is a self-motion:
    ``rtol · max(σ₁(J̃), 1)`` (a column of J̃ has its size in [1/2, 1) unless it is at the
    round-off level, so σ₁(J̃) ≥ 1/2 whenever J is not all round-off)."""
    return rtol * _max(sigma_max_equilibrated, 1.0)


def self_motion_count(sigma_equilibrated, rtol, m):
    """The number of self-motions: singular values of J̃ (decreasing, n of them, zeros past 6)
    at or below :func:`self_motion_threshold`, at most ``m = n − r`` (they lie in null(Jω))."""
    tol = self_motion_threshold(sigma_equilibrated[0], rtol)
    return min(sum(1 for x in sigma_equilibrated if x <= tol), m)


#: A closed form (kernels) takes a row only when each decision holds by this factor: far beyond the
#: closed form's round-off, so its decisions are the policy's on LAPACK's singular values too.
MARGIN = 2.0

#: Below this σ_min/σ_max of Jω the closed form's eigenvectors of g (error ≈ eps·(σ₁/σ_min)²)
#: cannot resolve σ_min = |Jωθ| against the rank tolerance: such rows take the per-row SVD route.
CLOSED_FORM_RATIO = 2.0**-15


#: The closed forms' error bounds the gate allows for, in units of eps: the eigenvalues of BᵀB within
#: ``EIGEN_ERROR·eps·tr(BᵀB)`` (the eigen-solvers measure ≤ 4 ε‖M‖), and the null space N from the
#: closed-form θ within ``EIGEN_ERROR·eps·(σ₁/σ_r)²`` (their eigenvectors' error of g).
EIGEN_ERROR = 64.0


def translation_lower_bound(lam_min, trace, jv_norm, sigma_max, sigma_r):
    """A lower bound of the true σ_min(Jv N) from a closed form's computed least eigenvalue
    ``lam_min`` of BᵀB (``trace`` = tr BᵀB): its eigenvalue error and the error ``‖Jv‖·δN`` of the
    computed null space both taken off (negative: no bound). Elementwise; numba-callable."""
    b = np.sqrt(np.maximum(lam_min - EIGEN_ERROR * EPS * trace, 0.0))
    k = sigma_max / sigma_r
    return b - EIGEN_ERROR * EPS * k * k * jv_norm


def translation_gate(sigma_r, sigma_max, sigma_b, jv_norm, reference_w, reference_v, n, rtol):
    """Whether a row whose Jω has rank r (singular values ``sigma_max`` … ``sigma_r``) and whose
    null(Jω) maps to translations of least size ``sigma_b ≤ σ_min(Jv N)`` (a lower bound:
    :func:`translation_lower_bound`) certainly has no self-motion (:func:`self_motion_count` 0),
    with the margin :data:`MARGIN` (a closed form's gate).

    J̃ = P J D (:func:`decide`) with ``P = diag(2^-a, 2^-b)`` and ``D_j ≥ 1``, so σ_min(J̃) ≥
    σ_min(PJ) ≥ a'b'/(a' + b' + c') (split a unit θ into its parts in range(Jωᵀ) and null(Jω)):
    ``a' = 2^-a σ_r ≥ A = σ_r / (2 max(σ₁, ref_ω))``, ``b' = 2^-b σ_b ≥ B = σ_b / (2 max(‖Jv‖_F,
    ref_v))``, ``c' = 2^-b ‖Jv‖₂ ≤ √n``; and σ₁(J̃) ≤ ‖J̃‖_F < √(2n). So there is no self-motion
    when ``A B / (A + B + √n) > G = MARGIN·rtol·√(2n)``, written ``A > G and B (A − G) > G (A + √n)``
    (increasing in B: one translation at a time may be tested). Elementwise on arrays;
    numba-callable on floats.
    """
    g = MARGIN * rtol * np.sqrt(2.0 * n)
    c = np.sqrt(1.0 * n)
    a = sigma_r / (2.0 * np.maximum(sigma_max, reference_w))
    b = sigma_b / (2.0 * np.maximum(jv_norm, reference_v))
    return (a > g) & (b * (a - g) > g * (a + c))


def coupling_tolerance(kappa_omega, kappa_b, rtol):
    """The threshold a principal cosine between range(Jω) and range(B) must exceed to couple."""
    return rtol * (kappa_omega + kappa_b)


def cluster_tolerance(lam_max, rtol):
    """Two adjacent eigenvalues of g closer than this are one repeated eigenvalue."""
    return rtol * lam_max


def pitch_tolerance(pitch_max, jv_norm, sigma_max, sigma_min, rtol):
    """Two principal pitches closer than this coincide, and a pitch this small is zero (the
    classification of screw systems, :mod:`screwsym.systems`).

    A pitch is a length: the pencil ``g0 θ = 2h g θ`` on the screws gives it with an error of
    about ``eps · ‖g0‖ / λ_min(g) ≈ eps · ‖Jv‖₂ σ₁ / σ_r²`` (σ the singular values of Jω on the
    screws), so the tolerance is ``rtol · max(max |h|, ‖Jv‖₂ σ₁ / σ_r²)``: a repeated root of the
    symmetric-definite pencil is computed to that (not to its square root), and only what
    round-off cannot tell apart is called equal, as in the cluster rule of g.
    """
    return rtol * _max(pitch_max, jv_norm * sigma_max / (sigma_min * sigma_min))


#: Entries of a unit θ whose magnitudes lie within this relative distance of its largest one are tied
#: for the sign convention: the first of them is made positive. Far above the round-off by which two
#: computations of the same θ differ (a closed form and LAPACK, the NumPy and compiled kernels), far
#: below any difference that means something.
SIGN_TIE = 2.0**-26


def sign_index(magnitudes):
    """The entry that the sign convention makes positive: the first whose magnitude is within
    :data:`SIGN_TIE` of the largest (``magnitudes``: a sequence of floats or mpmath numbers)."""
    top = max(magnitudes)
    limit = top - top * SIGN_TIE
    return next(i for i, a in enumerate(magnitudes) if a >= limit)


def canonical_sign(v):
    """``v`` (a 1-D array of floats or mpmath numbers) flipped so that the entry chosen by
    :func:`sign_index` is positive."""
    i = sign_index([abs(x) for x in v])
    return -v if v[i] < 0 else v


def canonical_sign_rows(*q):
    """``±1`` per lane making the entry chosen by :func:`sign_index` of the vector ``q`` positive,
    for stacks (each ``q[k]`` an array of the k-th entries)."""
    a = [np.abs(x) for x in q]
    top = a[0]
    for x in a[1:]:
        top = np.maximum(top, x)
    limit = top - top * SIGN_TIE
    pick = q[-1]
    for k in range(len(q) - 2, -1, -1):
        pick = np.where(a[k] >= limit, q[k], pick)
    return np.where(pick < 0, -1.0, 1.0)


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


# --------------------------------------------------------------------------- the procedure


class FloatOps:
    """The float64 operations :func:`decide` needs (NumPy only). The library's backends
    (``screwsym.linalg``: float, mpmath, SymPy) provide the same methods for their kinds."""

    kind = "float"
    eps = EPS
    tiny = float(np.finfo(np.float64).tiny)

    @staticmethod
    def svd_right(a):
        """Singular values (n of them, decreasing, zeros past min(rows, n)) and the right singular
        vectors as the columns of an orthonormal ``n × n`` matrix."""
        a = np.asarray(a, dtype=float)
        n = a.shape[1]
        _, s, vt = np.linalg.svd(a, full_matrices=True)
        return [float(x) for x in s] + [0.0] * (n - len(s)), vt.T.copy()

    @staticmethod
    def svd(a):
        """Full SVD ``(U, s, Vt)`` of a small matrix."""
        return np.linalg.svd(np.asarray(a, dtype=float), full_matrices=True)

    @staticmethod
    def eigh(a):
        """Eigenvalues decreasing and their eigenvectors (columns) of a symmetric matrix."""
        w, q = np.linalg.eigh(a)
        return w[::-1].copy(), q[:, ::-1].copy()

    @staticmethod
    def sqrt(x):
        return float(np.sqrt(max(float(x), 0.0)))

    @staticmethod
    def canonical_sign(v):
        return canonical_sign(v)

    @staticmethod
    def is_exact_zero(x) -> bool:
        return x == 0

    @staticmethod
    def simplify(x):
        return x

    @staticmethod
    def exponent(x) -> int:
        """The power-of-two exponent ``e`` with ``|x| / 2**e`` in [1/2, 1) (0 for 0)."""
        return int(np.frexp(float(x))[1])

    @staticmethod
    def ldexp(a, e: int):
        return np.ldexp(np.asarray(a, dtype=float), e)


class Decision(NamedTuple):
    """The decisions of one configuration (ω-basis order: screws, translations, self-motions).

    Attributes:
        r: the rank of Jω. thetas: the unit joint rates of every mode. kinds: ``"screw"``,
        ``"translation"`` or ``"self-motion"`` per mode. repeated: per mode, in a cluster.
        sigma: the n singular values of Jω. sigma_b: ``|Jv θ|`` of each null direction.
        sigma_equilibrated: the singular values of the column-equilibrated J̃ (None: exact
        mode, or no null direction). rank_tolerance, self_motion_tolerance: the thresholds
        (None in exact mode).
    """

    r: int
    thetas: list
    kinds: list
    repeated: list
    sigma: list
    sigma_b: list
    sigma_equilibrated: list | None
    rank_tolerance: object
    self_motion_tolerance: object


def _norm(ops, v):
    return ops.sqrt(sum(x * x for x in v))


def _column_scaled(ops, Jw, Jv, rtol, ref):
    """The equilibrated ``J̃ = P J D`` (6 × n, by ldexp: exact) and the exponents ``e_j`` of D.

    ``P = diag(2^-a I, 2^-b I)`` balances the units: 2^a and 2^b are the powers of two at the
    largest |ω_j| (or ref_ω) and the largest |v_j| (or ref_v), so a change of the unit of length
    changes nothing. ``D = diag(2^-e_j)``, 2^e_j the power of two at the column's size
    ``max(|ω_j| 2^-a, |v_j| 2^-b)`` (:func:`equilibration_scales`), so column scaling changes
    nothing either. Column 2-norms: rotations of the base frame leave every exponent as it is.
    """
    n = Jw.shape[1]
    _, _, a, b = _column_sizes(ops, Jw, Jv, ref)
    exps = column_exponents(ops, Jw, Jv, rtol, ref)
    J = np.concatenate([ops.ldexp(np.asarray(Jw), -a), ops.ldexp(np.asarray(Jv), -b)])
    Jt = np.stack([ops.ldexp(J[:, j], -exps[j]) for j in range(n)], -1)
    return Jt, exps


def _column_sizes(ops, Jw, Jv, ref):
    """The unit-balanced column sizes ``max(|ω_j| 2^-a, |v_j| 2^-b)``, the largest of them and of
    the scaled references, and the exponents a, b (see :func:`_column_scaled`)."""
    n = Jw.shape[1]
    wn = [_norm(ops, Jw[:, j]) for j in range(n)]
    vn = [_norm(ops, Jv[:, j]) for j in range(n)]
    big_w, big_v = _max(max(wn), ref[0]), _max(max(vn), ref[1])
    a = ops.exponent(big_w) if big_w > 0 else 0
    b = ops.exponent(big_v) if big_v > 0 else 0

    def sc(x, e):
        return ops.ldexp(np.asarray([x]), -e)[0]

    cols = [_max(sc(wn[j], a), sc(vn[j], b)) for j in range(n)]
    largest = _max(max(cols), _max(sc(ref[0], a), sc(ref[1], b)))
    return cols, largest, a, b


def column_exponents(ops, Jw, Jv, rtol, ref=(0.0, 0.0)):
    """The exponents ``e_j`` of the equilibration ``D = diag(2^-e_j)`` (:func:`_column_scaled`):
    the h-basis computes on ``J D`` with these, so its columns are scaled as the decisions see
    them (unit-balanced sizes; a column at the round-off level is not scaled up)."""
    cols, largest, _, _ = _column_sizes(ops, Jw, Jv, ref)
    return [ops.exponent(equilibration_scales(c, largest, rtol)) for c in cols]


def column_exponents_rows(J, ref, rtol):
    """:func:`column_exponents` for a float stack ``J`` (K, 6, n) with references ``ref`` (K, 2),
    at once: ``(a, b, e)``, the row-block exponents (K,) and the column exponents (K, n)."""
    wn = np.sqrt((J[:, :3] * J[:, :3]).sum(axis=1))
    vn = np.sqrt((J[:, 3:] * J[:, 3:]).sum(axis=1))
    big_w, big_v = np.maximum(wn.max(axis=1), ref[:, 0]), np.maximum(vn.max(axis=1), ref[:, 1])
    a = np.where(big_w > 0, np.frexp(big_w)[1], 0)
    b = np.where(big_v > 0, np.frexp(big_v)[1], 0)
    cols = np.maximum(np.ldexp(wn, -a[:, None]), np.ldexp(vn, -b[:, None]))
    largest = np.maximum(cols.max(axis=1), np.maximum(np.ldexp(ref[:, 0], -a), np.ldexp(ref[:, 1], -b)))
    return a, b, np.frexp(equilibration_scales(cols, largest[:, None], rtol))[1]


def equilibrated_rows(J, ref, rtol):
    """:func:`_column_scaled`'s J̃ for a float stack ``J`` (K, 6, n) with references ``ref``
    (K, 2), at once (the same exponents, by the same rule)."""
    a, b, exps = column_exponents_rows(J, ref, rtol)
    P = np.concatenate([np.repeat(-a[:, None], 3, 1), np.repeat(-b[:, None], 3, 1)], axis=1)
    return np.ldexp(J, P[:, :, None] - exps[:, None, :])


def _split_null_space(ops, N, Jt, exps, s):
    """``(N_t, N_s)``: orthonormal bases of the translations and the self-motions inside span(N),
    the self-motions being the last ``s`` right singular vectors of J̃ mapped back (θ = D ỹ)."""
    n = N.shape[0]
    _, V = ops.svd_right(Jt)
    Ys = V[:, n - s :]
    Ts = np.stack([ops.ldexp(Ys[j, :], -exps[j]) for j in range(n)], 0)
    U, _, _ = ops.svd(N.T @ Ts)
    return N @ U[:, s:], N @ U[:, :s]


def _canonical(ops, Jv, N):
    """The canonical basis of span(N): eigenvectors of ``(Jv N)ᵀ(Jv N)``, decreasing |Jv θ|."""
    if N.shape[1] > 1:
        B = Jv @ N
        _, Y = ops.eigh(B.T @ B)
        N = N @ Y
    return N


def decide(ops, Jw, Jv, rtol, ref=(0.0, 0.0)) -> Decision:
    """Rank, screws and clusters, translations and self-motions of one scaled configuration.

    The one procedure (module docstring): :func:`screwsym.analyze` (float, mpmath, exact), the
    kernels' per-row route and :mod:`screwsym.singularities` call it. ``ops`` supplies the
    arithmetic of the kind (:class:`FloatOps`, or a ``screwsym.linalg`` backend); exact mode
    (``ops.kind == "sympy"``) decides every zero exactly and ignores ``rtol``.
    """
    n = Jw.shape[1]
    exact = ops.kind == "sympy"
    sig, V = ops.svd_right(Jw)
    ref_w, ref_v = ref
    if exact:
        r = sum(1 for x in sig if not ops.is_exact_zero(x))
        tol_w = None
    else:
        tol_w = rank_tolerance(sig[0], rtol, ref_w)
        r = sum(1 for x in sig if x > tol_w)
    thetas, kinds, repeated = [], [], []
    # screws: the right singular vectors (eigenvectors of g); a cluster of equal σ is rotated to
    # diagonalise g0 on its eigenspace (the dual parts are then the eigenvalues of Eᵀg0E)
    lam = [sig[i] * sig[i] for i in range(r)]
    g0 = Jw.T @ Jv + Jv.T @ Jw
    groups: list = []
    for i in range(r):
        last = lam[groups[-1][-1]] if groups else None
        if groups and (ops.is_exact_zero(last - lam[i]) if exact else last - lam[i] <= cluster_tolerance(lam[0], rtol)):
            groups[-1].append(i)
        else:
            groups.append([i])
    for grp in groups:
        E = V[:, grp]
        if len(grp) > 1:
            _, Y = ops.eigh(E.T @ g0 @ E)
            E = E @ Y
        for j in range(E.shape[1]):
            thetas.append(ops.canonical_sign(E[:, j]))
            kinds.append("screw")
            repeated.append(len(grp) > 1)
    # the null directions of Jω: translations, then self-motions
    m = n - r
    sig_b, sig_e, tol_s = [], None, None
    if m:
        N = V[:, r:]
        if exact:
            N = _canonical(ops, Jv, N)
            split = None
        else:
            Jt, exps = _column_scaled(ops, Jw, Jv, rtol, ref)
            sig_e, _ = ops.svd_right(Jt)
            tol_s = self_motion_threshold(sig_e[0], rtol)
            s = self_motion_count(sig_e, rtol, m)
            if 0 < s < m:
                Nt, Ns = _split_null_space(ops, N, Jt, exps, s)
                split = (_canonical(ops, Jv, Nt), _canonical(ops, Jv, Ns))
            else:
                N = _canonical(ops, Jv, N)
                split = (N, N[:, :0]) if s == 0 else (N[:, :0], N)
        cols = [N[:, j] for j in range(m)] if split is None else [x[:, j] for x in split for j in range(x.shape[1])]
        for j, col in enumerate(cols):
            th = ops.canonical_sign(col)
            v = Jv @ th
            sig_b.append(ops.sqrt(sum(x * x for x in v)))
            if exact:
                selfm = ops.is_exact_zero(ops.simplify(sum(x * x for x in v)))
            else:
                selfm = j >= split[0].shape[1]
            thetas.append(th)
            kinds.append("self-motion" if selfm else "translation")
            repeated.append(m > 1)
    return Decision(
        r=r,
        thetas=thetas,
        kinds=kinds,
        repeated=repeated,
        sigma=sig,
        sigma_b=sig_b,
        sigma_equilibrated=sig_e,
        rank_tolerance=tol_w,
        self_motion_tolerance=tol_s,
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
