"""The mechanism protocol: what every serial chain, closed loop and loaded file provides.

A :class:`Mechanism` has ``name``, ``description``, ``n_inputs`` (joint values of a serial
chain, actuated values of a closed loop), ``n_passive`` (0 for a serial chain),
``default_configuration``, ``jacobian(config, passive=None, kind="float")`` (the space dual
Jacobian Ĵ), ``reference_scale(config, passive=None)`` (the magnitudes rank decisions are
relative to) and ``generic_ranks()`` (the generic ``(r0, t0)``). A closed loop
(:class:`ClosedLoop`) adds the passive solve and the blocks of eq. (16).

:func:`dof_counts` and :func:`estimate_generic_ranks` are the shared helpers behind
``generic_ranks``; :func:`check_configuration` is the one check of joint values (numbers
only: a string is a :class:`~screwsym.errors.KindError`, never parsed).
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
    solved at each (configurations that do not assemble are skipped).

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
                phi = mech.solve_passive(list(q)).phi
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


def reject_passive(name: str, passive) -> None:
    """A serial chain has no passive joints: ``passive`` must be ``None``."""
    if passive is not None:
        raise InputError(f"passive: {name} is a serial chain; it has no passive joints")
