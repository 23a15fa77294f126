"""The mechanism protocol: what every serial chain, closed loop and loaded file provides.

A :class:`Mechanism` has ``name``, ``description``, ``n_inputs`` (joint values of a serial
chain, actuated values of a closed loop), ``n_passive`` (0 for a serial chain),
``default_configuration``, ``jacobian(config, passive=None, kind="float")`` (the space dual
Jacobian Ĵ), ``reference_scale(config, passive=None)`` (the magnitudes rank decisions are
relative to) and ``generic_ranks()`` (the generic ``(r0, t0)``). A closed loop
(:class:`ClosedLoop`) adds the passive solve and the blocks of eq. (16).

:func:`dof_counts` and :func:`estimate_generic_ranks` are the shared helpers behind
``generic_ranks``; :func:`loop_reference_scale` is every closed loop's ``reference_scale`` (the
largest single term of eq. 16); :func:`check_configuration` is the one check of joint values
(numbers only: a string is a :class:`~screwsym.errors.KindError`, never parsed).
"""

from __future__ import annotations

import numbers
from typing import Protocol, runtime_checkable

import numpy as np

from ..dual import Dual
from ..errors import ConvergenceError, InputError, KindError, ShapeError, SingularConfigurationError, check_finite
from ..lazy import is_mpf, is_sympy

__all__ = [
    "Mechanism",
    "ClosedLoop",
    "check_configuration",
    "dof_counts",
    "estimate_generic_ranks",
    "full_rank_expectation",
    "loop_reference_scale",
]


@runtime_checkable
class Mechanism(Protocol):
    """A manipulator whose dual Jacobian can be evaluated at a configuration."""

    name: str
    description: str

    @property
    def n_inputs(self) -> int:
        """Number of inputs: joint values (serial) or actuated values (closed loop)."""
        ...

    @property
    def n_passive(self) -> int:
        """Number of passive joint values (0 for a serial chain)."""
        ...

    @property
    def default_configuration(self) -> tuple:
        """The inputs used when none are given."""
        ...

    def jacobian(self, config=None, passive=None, kind: str = "float") -> Dual:
        """The space dual Jacobian (3, n_inputs) at ``config`` (default: the default configuration)."""
        ...

    def reference_scale(self, config=None, passive=None) -> tuple[float, float]:
        """``(jw_scale, jv_scale)``: the magnitudes the ranks of Jω and Jv are decided against."""
        ...

    def generic_ranks(self, *, samples: int = 4, seed: int = 0, spread: float = 0.2) -> tuple[int, int]:
        """The generic ``(r0, t0)``: rotational and translational DOF at a regular configuration."""
        ...


@runtime_checkable
class ClosedLoop(Mechanism, Protocol):
    """A mechanism with passive joints closed by loop equations η(θ, φ) = 0 (paper appendix A)."""

    @property
    def variables(self) -> tuple:
        """The actuated then the passive variables (symbols or names)."""
        ...

    def solve_passive(self, theta, phi0=None, *, kind: str = "float", tol=None, max_iter: int = 60):
        """The passive values closing the loops (a :class:`PassiveSolution`)."""
        ...

    def jacobian_blocks(self, theta, phi, kind: str = "float"):
        """``(Jηθ, Jηφ, Jωθ, Jωφ, Jvθ, Jvφ)`` at (θ, φ), Jηφ square."""
        ...


def _is_number(x) -> bool:
    if isinstance(x, bool | np.bool_):
        return False
    return (
        isinstance(x, numbers.Real | np.integer | np.floating)
        or is_mpf(x)
        or (is_sympy(x) and x.is_number and x.is_real is not False)
    )


def check_configuration(name: str, x, n: int, *, exact: bool = True, owner: str = "") -> list:
    """The values ``x`` as a list of ``n`` real numbers (floats, mpmath, or SymPy numbers if ``exact``).

    Raises:
        KindError: an entry is not a number (a string, bytes, None, a symbol, ...); text is
            never parsed.
        ShapeError: not a flat sequence of ``n`` values. InputError: a non-finite value.
    """
    where = f" for {owner}" if owner else ""
    if isinstance(x, str | bytes | dict) or x is None:
        raise KindError(f"{name}: expected a sequence of {n} numbers{where}, got {type(x).__name__}")
    if isinstance(x, np.ndarray):
        items = list(x.reshape(-1)) if x.ndim == 1 else None
    else:
        try:
            items = list(x)
        except TypeError:
            raise KindError(f"{name}: expected a sequence of {n} numbers{where}, got {type(x).__name__}") from None
    if items is None or any(isinstance(v, list | tuple | np.ndarray) for v in items):
        raise ShapeError(f"{name}: expected {n} values{where}, got shape {np.shape(x)}")
    if len(items) != n:
        raise ShapeError(f"{name}: expected {n} values{where}, got {len(items)}")
    for i, v in enumerate(items):
        if not _is_number(v):
            raise KindError(f"{name}[{i}]: expected a real number{where}, got {type(v).__name__} {v!r:.40}")
        if is_sympy(v) and not exact:
            raise KindError(f"{name}[{i}]: expected a float{where} (this mechanism computes in floats), got {v}")
    check_finite(name, np.array(items, dtype=object))
    return items


def full_rank_expectation(n: int) -> tuple[int, int]:
    """``(min(n, 3), min(n, 6) − min(n, 3))``: the ranks of a Jacobian with nothing known about it."""
    r0 = min(n, 3)
    return r0, min(n, 6) - r0


def loop_reference_scale(Jwt, Jwp, Jvt, Jvp, X, groups=None) -> tuple[float, float] | np.ndarray:
    """``(ref_ω, ref_v)`` of a closed loop: the largest single term of the sums of eq. (16).

    Column k of ``Ĵeq = Jωθ − Jωφ X + ε (Jvθ − Jvφ X)`` is a sum of twists: the actuated
    joint's own column and, for every passive joint j, its column times its rate ``X[j, k]``.
    The references are the largest 2-norm of one such term:

    * ``ref_ω = max_k max(‖Jωθ[:, k]‖, max_j ‖Jωφ[:, j]‖ · |X[j, k]|)`` (j over the passive
      joints; a joint of several coordinates, below, contributes its summed twist);
    * ``ref_v`` the same of the v parts, each taken as the velocity of the body point at the
      terms' centre ``c`` (below) rather than at the frame's origin. It is 0 only when every
      term is a rotation about an axis through one point (a spherical loop): then Jv, at that
      point, is 0 too.

    A term is a product, never a sum, so it cannot cancel: it is small only when the joint
    rates or the joint screws are, i.e. when the mechanism itself is small, whatever Ĵ sums
    to. (The size of a *product of blocks*, ``|Jωφ X|``, does cancel: in a translational
    platform, Tsai's 3-UPU, the passive revolutes of each leg turn by equal and opposite
    rates, so ``Jωφ X`` and ``Jωθ`` are round-off and so was the reference, which then
    counted round-off as rank.) Each 2-norm of a sum of terms is at most the number of
    terms times this reference, so the reference bounds the round-off of Ĵ as the old one
    did, up to that factor.

    Invariance under a rigid motion ``(R, t)`` of the base frame: X (joint rates per
    actuated rate) does not change, ω columns become ``R ω`` (2-norms kept), and v columns
    ``R v + t × R ω``. The v parts are therefore measured at the point ``c`` minimising
    ``Σ ‖v + ω × c‖²`` over all terms (least squares, ``Σ (|ω|² I − ω ωᵀ) c = Σ ω × v``):
    that point moves with the mechanism (``c → R c + t``) and ``v + ω × c → R (v + ω × c)``,
    so ``ref_v`` is invariant too; where the normal matrix is singular (all ω parallel or
    zero) the terms do not change along its null directions, so the choice within them does
    not matter. ``ref_v`` does not grow with the distance of the origin: the round-off of
    Jv at a far origin (``|t|`` times the ω terms) is the frame's, as for a serial chain.

    A joint of several coordinates (a spherical joint given as three revolutes through one
    point, a universal joint as two) is one joint: its term is its own twist, the sum over
    its coordinates (``groups``). Its coordinates' individual rates depend on how its axes
    were chosen (a spherical joint's are the base frame's x, y, z at home), its twist does
    not; without grouping, the references of a loop with spherical joints would change with
    the frame.

    Args:
        Jwt, Jvt: (..., 3, n) the actuated joints' columns; Jwp, Jvp: (..., 3, m) the
            passive ones; X: (..., m, n) ``Jηφ⁻¹ Jηθ`` (or ``Jηφ⁺ Jηθ``). Leading dimensions
            are a batch.
        groups: the passive joints as lists of passive column indices (0..m−1) covering
            every column once; default one joint per column.

    Returns:
        ``(ref_ω, ref_v)`` as floats, or for a batch an array (..., 2).
    """
    Jwt, Jwp, Jvt, Jvp, X = (np.asarray(a, dtype=float) for a in (Jwt, Jwp, Jvt, Jvp, X))
    m = Jwp.shape[-1]
    G = np.eye(m)  # (m, joints): the coordinates of each passive joint
    if groups is not None:
        G = np.zeros((m, len(groups)))
        for g, cols in enumerate(groups):
            G[list(cols), g] = 1.0
        if not (G.sum(axis=1) == 1).all():
            raise InputError(f"groups: expected every passive column 0..{m - 1} in exactly one group, got {groups}")
    # the terms as (..., 3, T) twists: the actuated columns, then Σ_{j in g} Jφ[:, j] X[j, k] over (g, k)
    Wp = np.einsum("...ij,jg,...jk->...igk", Jwp, G, X)
    Vp = np.einsum("...ij,jg,...jk->...igk", Jvp, G, X)
    shape = Wp.shape[:-3] + (3, -1)
    W = np.concatenate([Jwt, Wp.reshape(shape)], axis=-1)
    V = np.concatenate([Jvt, Vp.reshape(shape)], axis=-1)
    # the centre c: (Σ |ω|² I − ω ωᵀ) c = Σ ω × v
    N = np.sum(W * W, axis=(-2, -1))[..., None, None] * np.eye(3) - np.einsum("...it,...jt->...ij", W, W)
    b = np.sum(np.cross(W, V, axis=-2), axis=-1)
    scale = np.trace(N, axis1=-2, axis2=-1)[..., None, None]
    if not (np.isfinite(N).all() and np.isfinite(b).all()):
        raise InputError(
            "the loop's Jacobian terms are not finite here (|ω|² overflows or an entry is NaN): outside the "
            "mechanism's range, or passive values that do not close the loops"
        )
    with np.errstate(all="ignore"):
        c = np.einsum("...ij,...j->...i", np.linalg.pinv(N / np.where(scale > 0, scale, 1.0), rcond=1e-12), b)
        c = c / np.where(scale[..., 0] > 0, scale[..., 0], 1.0)
    Vc = V + np.cross(W, c[..., :, None], axis=-2)
    ref = np.stack([np.linalg.norm(W, axis=-2).max(axis=-1), np.linalg.norm(Vc, axis=-2).max(axis=-1)], axis=-1)
    if ref.ndim == 1:
        return float(ref[0]), float(ref[1])
    return ref


def dof_counts(J: Dual, scale: tuple | None = None, rtol=None) -> tuple[int, int]:
    """``(r, t)`` of a float dual Jacobian: r = rank Jω, t = rank B (B = Jv N, N = null Jω).

    The decisions of :func:`screwsym.analyze` itself (:mod:`screwsym.policy`), with ``scale``
    the reference magnitudes ``(ref_ω, ref_v)`` (a closed loop's terms of eq. 16) and
    ``rtol`` the policy's round-off default when ``None``.
    """
    from ..principal import decide

    _, _, _, dec = decide(J, "float", rtol, scale)
    return dec.r, sum(k == "translation" for k in dec.kinds)


def estimate_generic_ranks(mech, *, samples: int = 4, seed: int = 0, spread: float = 0.2) -> tuple[int, int]:
    """The largest ``(r + t, r)`` over the default configuration and ``samples − 1`` random ones near it.

    The inputs are perturbed uniformly by ``spread``; a closed loop's passive values are
    solved at each (configurations that do not assemble are skipped) and then closed to
    round-off (:func:`_closed_to_roundoff`): the passive solve stops at a residual of up to
    1e-12, and Ĵ at a loop that far from closed carries rotations of that size, which in a
    translational platform (the Delta file) the rank rule would count.

    Raises:
        ConvergenceError: no configuration near the default one could be evaluated.
    """
    rng = np.random.default_rng(seed)
    base = np.asarray([float(x) for x in mech.default_configuration], dtype=float)
    best = None
    for i in range(samples):
        q = base if i == 0 else base + spread * rng.uniform(-1, 1, base.shape)
        try:
            if mech.n_passive:
                phi = _closed_to_roundoff(mech, list(q), mech.solve_passive(list(q)))
                J = mech.jacobian(list(q), phi)
                sc = mech.reference_scale(list(q), phi)
            else:
                J = mech.jacobian(list(q))
                sc = mech.reference_scale(list(q))
        except (ConvergenceError, SingularConfigurationError):
            continue
        r, t = dof_counts(J, sc)
        key = (r + t, r)
        if best is None or key > best[0]:
            best = (key, (r, t))
    if best is None:
        raise ConvergenceError(f"{mech.name}: no regular configuration found near the default one")
    return best[1]


def _closed_to_roundoff(mech, theta: list, sol):
    """The passive values of ``sol`` improved by at most three more Newton steps towards a
    residual 1000 times smaller (kept as they are when the steps do not get there: the loop
    is then already closed to round-off)."""
    try:
        return mech.solve_passive(theta, sol.phi, tol=float(sol.residual) * 1e-3, max_iter=3).phi
    except (ConvergenceError, SingularConfigurationError):
        return sol.phi


def reject_passive(name: str, passive) -> None:
    """A serial chain has no passive joints: ``passive`` must be ``None``."""
    if passive is not None:
        raise InputError(f"passive: {name} is a serial chain; it has no passive joints")


#: The longest continuation from home, in steps of 0.1 of the actuated values (a path of 10,000
#: radians or length units): actuated values further away (``--config 1e300``) would take
#: forever, step by step, and are refused.
MAX_CONTINUATION_STEPS = 100_000


def continuation_steps(name: str, theta, start, step: float = 0.1):
    """The number of continuation steps of at most ``step`` from ``start`` to each ``theta`` (int, or
    an int array for a batch ``(N, n)``).

    Raises:
        InputError: more than :data:`MAX_CONTINUATION_STEPS` (names the farthest configuration).
    """
    theta = np.asarray(theta, dtype=float)
    dist = np.abs(theta - np.asarray(start, dtype=float)).max(axis=-1, initial=0.0)
    far = dist / step > MAX_CONTINUATION_STEPS
    if np.any(far):
        d = float(np.max(dist))
        raise InputError(
            f"{name}: actuated values {d:.3g} from home; the continuation from home follows at most "
            f"{MAX_CONTINUATION_STEPS * step:g} (in steps of {step:g})"
        )
    steps = np.maximum(1, np.ceil(dist / step)).astype(int)
    return int(steps) if steps.ndim == 0 else steps
