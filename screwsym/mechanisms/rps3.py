"""The 3-RPS parallel manipulator of the paper's section 5, geometry of MATH.md section 6.

Base revolute joints at ``Bi = (cos γi, sin γi, 0)``, γ = 0, 2π/3, 4π/3 (circumradius 1), R
axes tangent to the base circle; leg i leans inward along
``ui = −cos θi êi + sin θi ẑ`` (θi the passive angle from the base plane); the spherical
joints ``Si = Bi + li ui`` lie on an equilateral platform of circumradius 1/2 (side √3/2).
Actuated: the leg lengths ``li``; passive: the R-joint angles ``θi``. The constraints keep
the platform rigid: ``|Si − Sj|² = 3/4``. The end effector is the platform, fixed by the
three points ``Si``. This geometry reproduces every number the paper prints.
"""

from __future__ import annotations

import sympy

from .closed_loop import ClosedLoopMechanism

BASE_RADIUS = sympy.Integer(1)
PLATFORM_RADIUS = sympy.Rational(1, 2)


def spherical_joint_points(l, theta):
    """The three platform points ``Si = Bi + li ui`` as SymPy 3-vectors."""
    pts = []
    for i in range(3):
        g = 2 * sympy.pi * i / 3
        e = sympy.Matrix([sympy.cos(g), sympy.sin(g), 0])
        B = BASE_RADIUS * e
        u = -sympy.cos(theta[i]) * e + sympy.sin(theta[i]) * sympy.Matrix([0, 0, 1])
        pts.append(B + l[i] * u)
    return pts


def build() -> ClosedLoopMechanism:
    """The 3-RPS mechanism with the paper's configuration l = (1, 2/3, 3/4) as default."""
    l = sympy.symbols("l1:4", positive=True)
    th = sympy.symbols("theta1:4", real=True)
    S = spherical_joint_points(l, th)
    side2 = 3 * PLATFORM_RADIUS**2  # (√3 r)² for an equilateral triangle of circumradius r
    eta = [sympy.expand((S[i] - S[(i + 1) % 3]).dot(S[i] - S[(i + 1) % 3]) - side2) for i in range(3)]
    return ClosedLoopMechanism(
        name="3rps",
        actuated=l,
        passive=th,
        constraints=tuple(eta),
        points=tuple(S),
        description=(
            "3-RPS parallel manipulator (paper section 5): base circumradius 1, platform "
            "circumradius 1/2, leg lengths actuated, R-joint angles passive."
        ),
        default_actuated=(sympy.Integer(1), sympy.Rational(2, 3), sympy.Rational(3, 4)),
        default_passive_guess=(1.0, 1.0, 0.3),
    )
