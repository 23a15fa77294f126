"""The joints of a leg: one 1-DOF joint (revolute, prismatic, helical) at the home pose, and a
spherical joint as three revolutes; what :class:`~screwsym.mechanisms.legs.LegMechanism` is built from."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["JOINT_KINDS", "LegJoint", "joint", "spherical"]

JOINT_KINDS = ("revolute", "prismatic", "helical")


@dataclass(frozen=True)
class LegJoint:
    """One 1-DOF joint of a leg at the home pose.

    Attributes:
        kind: ``"revolute"``, ``"prismatic"`` or ``"helical"``.
        screw: the unit joint screw at home, ``[ω; v]`` (6,).
        home: the joint's value at the home pose.
        actuated: an actuated (input) joint; otherwise passive.
        label: a name for tables and plots.
        point: a point on the axis (revolute, helical) or ``None``.
        pitch: the pitch of a helical joint (0 otherwise).
        axis: the axis as given, before normalisation (its decimals are the exact geometry of
            :meth:`LegMechanism.jacobian` in SymPy and mpmath), or ``None``.
    """

    kind: str
    screw: np.ndarray
    home: float = 0.0
    actuated: bool = False
    label: str = ""
    point: np.ndarray | None = None
    pitch: float = 0.0
    axis: np.ndarray | None = None


def _unit(name, v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    v = v / max(1.0, float(np.abs(v).max(initial=0.0)))  # |v| of 1e308 entries overflows: scaled first
    n = float(np.linalg.norm(v))
    if not n > 1e-12 or not math.isfinite(n):
        raise InputError(f"{name}: expected a non-zero direction, got {v.tolist()}")
    return v / n


def joint(kind: str, axis, point=None, *, pitch: float = 0.0, home: float = 0.0, actuated=False, label="") -> LegJoint:
    """A :class:`LegJoint` from its axis (and point, pitch for helical) at home."""
    if kind not in JOINT_KINDS:
        raise InputError(f"type: expected one of {', '.join(JOINT_KINDS)}, got {kind!r}")
    w = _unit(f"{label or 'joint'}.axis", axis)
    given = np.asarray(axis, dtype=float)
    if kind == "prismatic":
        return LegJoint(kind, np.concatenate([np.zeros(3), w]), float(home), bool(actuated), label, None, 0.0, given)
    p = np.asarray(point, dtype=float)
    h = float(pitch) if kind == "helical" else 0.0
    S = np.concatenate([w, np.cross(p, w) + h * w])
    return LegJoint(kind, S, float(home), bool(actuated), label, p, h, given)


def spherical(point, label: str = "") -> list[LegJoint]:
    """A spherical joint: three passive revolutes about x, y, z through ``point`` (home 0)."""
    return [joint("revolute", ax, point, label=f"{label}{c}") for ax, c in zip(np.eye(3), "xyz", strict=True)]
