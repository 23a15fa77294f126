"""Gain singularities (paper section 4.2, eq. 14): Jηφ loses rank; the gained twists."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dual import Dual
from ..jacobians import ClosedLoopMechanism
from ..kinds import backend as backend_for
from ..lazy import is_sympy, sympy


@dataclass(frozen=True)
class GainSingularity:
    """The gained DOF at a configuration.

    Attributes:
        gained: nullity of Jηφ (0 away from a gain singularity).
        passive_rates: the basis φ̇ of null(Jηφ), one column each (orthonormal).
        twists: the gained twists ``Jωφ φ̇ + ε Jvφ φ̇`` (dual 3-vectors), one per column.
    """

    gained: int
    passive_rates: np.ndarray
    twists: tuple[Dual, ...]


def gain_twists(mech: ClosedLoopMechanism, theta, phi, *, rtol: float | None = None) -> GainSingularity:
    """The gained DOF and twists of a closed-loop mechanism at (θ, φ).

    Args:
        mech: the mechanism.
        theta, phi: the configuration. SymPy numbers (e.g. ``Rational``, ``sqrt``,
            ``acos(...)``) give an exact result; floats give one with rank decided at
            ``rtol`` (default 1e-10) relative to ``max|Jηφ|``.

    Raises:
        LoopClosureError: (θ, φ) does not close the loops (exact values: exactly, checked at 50
            digits; floats within :data:`screwsym.policy.LOOP_CLOSURE_TOL`).
    """
    theta, phi = mech.check_configuration(theta, phi)  # numbers only: a string is a KindError, never parsed
    exact = any(is_sympy(x) for x in list(theta) + list(phi))
    if exact and not hasattr(mech, "constraint_jacobians"):
        # a loop of legs: its blocks in exact arithmetic (closure checked exactly there)
        _, A, _, Jwp, _, Jvp = mech.jacobian_blocks(theta, phi, kind="sympy")
        N = backend_for("sympy").nullspace(A)
        tw = tuple(
            Dual(
                np.array([sympy.simplify(e) for e in Jwp @ N[:, j]], dtype=object),
                np.array([sympy.simplify(e) for e in Jvp @ N[:, j]], dtype=object),
                _checked=True,
            )
            for j in range(N.shape[1])
        )
        return GainSingularity(N.shape[1], N, tw)
    if exact:
        mech.check_closure(theta, phi)  # exact values must close exactly (at 50 digits, to 1e-40)
        sub = dict(zip(mech.variables, [sympy.sympify(x, strict=True) for x in list(theta) + list(phi)], strict=True))
        _, Jeph = mech.constraint_jacobians()
        Jw, Jv = mech.twist_jacobians()
        n = mech.n_actuated
        A = np.array(Jeph.subs(sub).applyfunc(sympy.simplify).tolist(), dtype=object)
        Jwp = np.array(Jw[:, n:].subs(sub).tolist(), dtype=object)
        Jvp = np.array(Jv[:, n:].subs(sub).tolist(), dtype=object)
        be = backend_for("sympy")
        N = be.nullspace(A)
        tw = []
        for j in range(N.shape[1]):
            x = N[:, j]
            tw.append(
                Dual(
                    np.array([sympy.simplify(e) for e in Jwp @ x], dtype=object),
                    np.array([sympy.simplify(e) for e in Jvp @ x], dtype=object),
                    _checked=True,
                )
            )
        return GainSingularity(N.shape[1], N, tuple(tw))
    _, Jeph, _, Jwp, _, Jvp = mech.jacobian_blocks(theta, phi)
    be = backend_for("float", rtol)
    N = be.nullspace(Jeph)
    tw = tuple(Dual(Jwp @ N[:, j], Jvp @ N[:, j]) for j in range(N.shape[1]))
    return GainSingularity(N.shape[1], N, tw)
