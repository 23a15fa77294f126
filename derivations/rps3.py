"""The 3-RPS specialised (paper section 5, MATH.md section 6): its equivalent dual Jacobian
and ĝ in the leg lengths l and the passive angles θ.

From the mechanism's constraints η(l, θ) (rigid platform: |Si − Sj|² = 3/4) and the
platform points Si(l, θ), :class:`screwsym.jacobians.ClosedLoopMechanism` derives Jηl,
Jηθ and the twist Jacobians Jω, Jv over (l, θ) symbolically. Eliminating θ̇ (eq. 16):
``Ĵeq = (Jωl − Jωθ Jηθ⁻¹ Jηl) + ε (Jvl − Jvθ Jηθ⁻¹ Jηl)`` with ``Jηθ⁻¹ = adj(Jηθ)/det(Jηθ)``.
The kernel evaluates these blocks and the elimination in closed form; ``det Jηθ = 0`` is
the gain singularity (MATH.md section 5).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy

from screwsym.mechanisms import get


@dataclass(frozen=True)
class Rps3:
    """Symbolic 3-RPS blocks.

    Attributes:
        actuated, passive: the symbols ``l1..l3`` and ``theta1..theta3``.
        constraints: η (3).
        J_eta_actuated, J_eta_passive: ∂η/∂l and ∂η/∂θ (3 × 3).
        J_omega, J_v: 3 × 6 twist Jacobians over (l, θ).
        det_passive: det(∂η/∂θ) (zero at a gain singularity).
        equivalent: the equivalent dual Jacobian (adjugate form), a screwsym Dual.
    """

    actuated: tuple[sympy.Symbol, ...]
    passive: tuple[sympy.Symbol, ...]
    constraints: tuple[sympy.Expr, ...]
    J_eta_actuated: sympy.Matrix
    J_eta_passive: sympy.Matrix
    J_omega: sympy.Matrix
    J_v: sympy.Matrix
    det_passive: sympy.Expr
    equivalent: object
    points: tuple[sympy.Matrix, ...]


def metric(r: Rps3):
    """ĝ = ĴeqᵀĴeq in (l, θ), unexpanded (a Dual of SymPy expressions; large when expanded)."""
    J = r.equivalent
    return J.T @ J


@functools.cache
def rps3() -> Rps3:
    mech = get("3rps")
    Jeth, Jeph = mech.constraint_jacobians()
    Jw, Jv = mech.twist_jacobians()
    return Rps3(
        tuple(mech.actuated),
        tuple(mech.passive),
        tuple(mech.constraints),
        Jeth,
        Jeph,
        Jw,
        Jv,
        Jeph.det(),
        mech.jacobian_symbolic(),
        tuple(sympy.Matrix(p) for p in mech.points),
    )
