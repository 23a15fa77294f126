"""Parallel robots as their users describe them: legs by type from base and platform points.

A leg is a chain string (``"UPS"``, ``"RPS"``, ``"UPU"``, ``"RUS"``, ``"RUU"``, ``"PRS"``,
``"SPS"``; planar ``"RRR"``, ``"RPR"``, ``"PRR"``), a base attachment point (base frame) and a
platform attachment point (platform frame); :func:`leg` builds its joints, axes and home
values at the platform's home pose, :func:`parallel` the mechanism (a
:class:`~screwsym.mechanisms.legs.LegMechanism`). The joints of a type:

=======  ==========================================================================================
``UPS``  U at the base point (fixed axis ``axis``, default the base circle's tangent ẑ × a; second
         axis normal to it and to the leg), the actuated P along the leg (home value: the leg's
         length), S at the platform point (three revolutes about x, y, z).
``SPS``  as UPS: the spin of the leg about its own line is idle and left out (the base S is a U).
``RPS``  R at the base point about ``axis`` (default the tangent; normal to the leg), P, S.
``UPU``  U (``axis``, then w = axis × leg), P, U at the platform point (w, then ``axis``): Tsai's
         condition, so a 3-UPU of such legs translates.
``RUS``  the actuated R at the base point about ``axis``, U at ``elbow`` (``axis``, axis × forearm), S.
``RUU``  R at the base, U at ``elbow`` (``axis``, w = axis × forearm), U at the platform point (w,
         ``axis``): the usual equivalent chain of a Delta robot's parallelogram forearm.
``PRS``  the actuated P along ``slide`` (default ẑ; home 0) at the base point, R there about
         ``axis`` (normal to the leg), S at the platform point.
``RRR``  planar (the plane z = 0, axes ẑ): R at the base point (actuated), R at ``elbow``, R at the
         platform point.
``RPR``  planar: R, the actuated P along the leg, R.
``PRR``  planar: the actuated P along ``slide`` at the base point (home 0), R there, R at the
         platform point.
=======  ==========================================================================================

``actuated`` (the 1-based position of a letter R or P in the chain string) overrides the
default actuated joint (the first P, else the first R). A platform pose is
``(x, y, z, rx, ry, rz)``: the platform frame's origin and its orientation
``R = Rz(rz) Ry(ry) Rx(rx)`` (rotations about the fixed base axes x, then y, then z), in the
base frame; a planar mechanism's pose may be given as ``(x, y, rz)``.

:func:`stewart_gough`, :func:`rps3`, :func:`rrr3`, :func:`upu3` and :func:`delta` build the
common families. :func:`pose_values` (module :mod:`screwsym.mechanisms.ik`) gives the actuated
and passive values at a platform pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .ik import pose_matrix, pose_vector
from .leg_joints import LegJoint, joint
from .legs import LegMechanism

__all__ = [
    "LEG_TYPES",
    "PLANAR_TYPES",
    "LegSpec",
    "leg",
    "parallel",
    "pose_matrix",
    "pose_vector",
    "stewart_gough",
    "rps3",
    "rrr3",
    "upu3",
    "delta",
]

#: the spatial leg types (chain strings)
SPATIAL_TYPES = ("UPS", "SPS", "RPS", "UPU", "RUS", "RUU", "PRS")
#: the planar leg types (joints in the plane z = 0)
PLANAR_TYPES = ("RRR", "RPR", "PRR")
LEG_TYPES = SPATIAL_TYPES + PLANAR_TYPES
#: leg types that need an elbow point
ELBOW_TYPES = ("RUS", "RUU", "RRR")
#: leg types with a slider not along the leg
SLIDE_TYPES = ("PRS", "PRR")


@dataclass(frozen=True)
class LegSpec:
    """A leg as its type, base and platform attachment points and the optional axes.

    Attributes:
        type: the chain string (one of :data:`LEG_TYPES`).
        base: the base attachment point (base frame).
        platform: the platform attachment point (platform frame).
        axis: the base joint's axis (R, or U's fixed axis); default the base circle's tangent.
        elbow: the elbow point at home (base frame): RUS, RUU, RRR.
        slide: the slider direction of PRS (default ẑ) and PRR (required).
        actuated: the actuated letter's 1-based position in ``type`` (default: the first P, else R).
        name: the leg's name (joint labels start with it).
        actuated_name: the actuated joint's label (default ``l<i>`` for a P, ``theta<i>`` for an R).
    """

    type: str
    base: tuple
    platform: tuple
    axis: tuple | None = None
    elbow: tuple | None = None
    slide: tuple | None = None
    actuated: int | None = None
    name: str = ""
    actuated_name: str = ""


# --------------------------------------------------------------------------- legs


def _unit(where: str, v) -> np.ndarray:
    v = np.asarray(v, float)
    n = float(np.linalg.norm(v))
    if not (n > 1e-12 and math.isfinite(n)):
        raise InputError(f"{where}: expected a non-zero direction, got {v.tolist()}")
    return v / n


def _point(where: str, p, planar: bool) -> np.ndarray:
    v = [float(x) for x in p]
    if planar and len(v) == 2:
        v.append(0.0)
    if len(v) != 3 or not all(math.isfinite(x) for x in v):
        raise InputError(f"{where}: expected {'2 or ' if planar else ''}3 finite numbers, got {list(p)}")
    if planar and abs(v[2]) > 0:
        raise InputError(f"{where}: a planar leg's points lie in the plane z = 0, got z = {v[2]:g}")
    return np.array(v)


def _tangent(a: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The default base axis: the base circle's tangent ẑ × a (or ẑ × leg, or x̂)."""
    for v in (np.cross([0.0, 0.0, 1.0], a), np.cross([0.0, 0.0, 1.0], d)):
        if np.linalg.norm(v) > 1e-9 * max(1.0, float(np.linalg.norm(a))):
            return v / np.linalg.norm(v)
    return np.array([1.0, 0.0, 0.0])


def _normal_to(where: str, u: np.ndarray, d: np.ndarray) -> np.ndarray:
    """``u × d`` made unit (the U joint's second axis); an error when u is along d."""
    w = np.cross(u, d)
    if not np.linalg.norm(w) > 1e-9:
        raise InputError(
            f"{where}: the joint axis {np.round(u, 6).tolist()} is along the link: a U joint needs it across"
        )
    return w / np.linalg.norm(w)


def _perpendicular(where: str, u: np.ndarray, d: np.ndarray) -> None:
    if abs(float(u @ d)) > 1e-9:
        raise InputError(
            f"{where}: the revolute axis {np.round(u, 6).tolist()} must be normal to the link "
            f"{np.round(d, 6).tolist()} (its dot product is {float(u @ d):.3g})"
        )


def leg(spec: LegSpec, platform_home=None, index: int = 0) -> list[LegJoint]:
    """The joints of a leg by type at the platform's home pose (4×4, default identity).

    Raises:
        InputError: an unknown type, a missing or superfluous elbow/slide, an axis along the
            link, a revolute axis not normal to its link, or an actuated position that is not R or P.
    """
    t = spec.type.upper() if isinstance(spec.type, str) else spec.type
    lname = spec.name or f"leg{index + 1}"
    where = lname
    if t not in LEG_TYPES:
        raise InputError(f"{where}.type: unknown leg type {spec.type!r}; expected one of {', '.join(LEG_TYPES)}")
    planar = t in PLANAR_TYPES
    M = np.eye(4) if platform_home is None else np.asarray(platform_home, float)
    a = _point(f"{where}.base", spec.base, planar)
    b = _point(f"{where}.platform", spec.platform, planar)
    B = M[:3, :3] @ b + M[:3, 3]
    if planar and abs(B[2]) > 1e-12:
        raise InputError(f"{where}: the platform's home pose takes the platform point out of the plane z = 0")
    if (spec.elbow is None) == (t in ELBOW_TYPES):
        raise InputError(
            f"{where}: a {t} leg {'needs' if t in ELBOW_TYPES else 'has no'} elbow point"
            + (" (the elbow at home, base frame)" if t in ELBOW_TYPES else "")
        )
    if spec.slide is not None and t not in SLIDE_TYPES:
        raise InputError(f"{where}: a {t} leg has no slide (only {', '.join(SLIDE_TYPES)})")
    if t == "PRR" and spec.slide is None:
        raise InputError(f"{where}: a PRR leg needs slide = [x, y] (the direction of its prismatic joint)")
    if planar and spec.axis is not None:
        raise InputError(f"{where}: a planar leg's axes are ẑ (no axis)")
    e = _point(f"{where}.elbow", spec.elbow, planar) if spec.elbow is not None else None
    # the actuated letter
    if spec.actuated is None:
        act = t.index("P") if "P" in t else t.index("R")
    else:
        act = int(spec.actuated) - 1
        if not (0 <= act < len(t)) or t[act] not in "RP":
            raise InputError(
                f"{where}.actuated: expected the position (1..{len(t)}) of an R or P in {t!r}, got {spec.actuated}"
            )
    d = B - a
    if not np.linalg.norm(d) > 1e-12:
        raise InputError(f"{where}: the base and platform points coincide at home")
    z = np.array([0.0, 0.0, 1.0])
    # geometry per letter: (kind, axes, point, home) lists, one entry per letter
    letters: list[list[tuple]] = []
    if planar:
        if t == "RRR":
            letters = [[("revolute", z, a, 0.0)], [("revolute", z, e, 0.0)], [("revolute", z, B, 0.0)]]
        elif t == "RPR":
            letters = [[("revolute", z, a, 0.0)], [("prismatic", _unit(where, d), None, float(np.linalg.norm(d)))]]
            letters.append([("revolute", z, B, 0.0)])
        else:  # PRR
            s = _point(f"{where}.slide", spec.slide, True)
            letters = [[("prismatic", _unit(f"{where}.slide", s), None, 0.0)], [("revolute", z, a, 0.0)]]
            letters.append([("revolute", z, B, 0.0)])
    else:
        f = d if e is None else B - e  # the link that reaches the platform
        u = _tangent(a, d) if spec.axis is None else _unit(f"{where}.axis", spec.axis)
        sph = [("revolute", ax, B, 0.0) for ax in np.eye(3)]
        prism = [("prismatic", _unit(where, d), None, float(np.linalg.norm(d)))]
        if t in ("UPS", "SPS"):
            letters = [[("revolute", u, a, 0.0), ("revolute", _normal_to(f"{where}.axis", u, d), a, 0.0)], prism, sph]
        elif t == "RPS":
            _perpendicular(f"{where}.axis", u, d)
            letters = [[("revolute", u, a, 0.0)], prism, sph]
        elif t == "UPU":
            w = _normal_to(f"{where}.axis", u, d)
            letters = [[("revolute", u, a, 0.0), ("revolute", w, a, 0.0)], prism]
            letters.append([("revolute", w, B, 0.0), ("revolute", u, B, 0.0)])
        elif t in ("RUS", "RUU"):
            w = _normal_to(f"{where}.axis", u, f)
            letters = [[("revolute", u, a, 0.0)], [("revolute", u, e, 0.0), ("revolute", w, e, 0.0)]]
            letters.append(sph if t == "RUS" else [("revolute", w, B, 0.0), ("revolute", u, B, 0.0)])
        else:  # PRS
            s = z if spec.slide is None else _unit(f"{where}.slide", spec.slide)
            _perpendicular(f"{where}.axis", u, d)
            letters = [[("prismatic", s, None, 0.0)], [("revolute", u, a, 0.0)], sph]
    if t == "SPS":
        t = "UPS"
    out = []
    for pos, (letter, group) in enumerate(zip(t, letters, strict=True)):
        for g, (kind, axis, point, home) in enumerate(group):
            is_act = pos == act
            if is_act:
                label = spec.actuated_name or f"{'l' if letter == 'P' else 'theta'}{index + 1}"
            else:
                suffix = "xyz"[g] if letter == "S" else ("ab"[g] if letter == "U" else "")
                label = f"{lname}_{letter}{pos + 1}{suffix}"
            out.append(joint(kind, axis, point, home=home, actuated=is_act, label=label))
    return out


def parallel(name: str, legs, *, platform_home=None, pose=None, description: str = "") -> LegMechanism:
    """A parallel mechanism of legs by type (:class:`LegSpec`, or dicts of its fields).

    Args:
        name: a short name.
        legs: the legs (two or more).
        platform_home: the platform's home pose (4×4, or ``(x, y, z, rx, ry, rz)``); the legs'
            joints are built there. Default: the identity.
        pose: a default analysis pose (``(x, y, z, rx, ry, rz)``): the values there come from
            :func:`~screwsym.mechanisms.ik.pose_values`, and the mechanism's default actuated
            values are those.
        description: a paragraph for reports.
    """
    specs = [s if isinstance(s, LegSpec) else LegSpec(**s) for s in legs]
    if len(specs) < 2:
        raise InputError(f"{name}: a parallel mechanism needs two or more legs, got {len(specs)}")
    planar = [s.type.upper() in PLANAR_TYPES for s in specs if isinstance(s.type, str)]
    if any(planar) and not all(planar):
        raise InputError(f"{name}: planar and spatial legs mixed")
    M = np.eye(4)
    if platform_home is not None:
        M = np.asarray(platform_home, float)
        if M.shape != (4, 4):
            M = pose_matrix(M, planar=all(planar))
    joints = [leg(s, M, i) for i, s in enumerate(specs)]
    mech = LegMechanism(name, joints, platform_home=M, description=description)
    mech.leg_specs = tuple(specs)
    mech.planar = all(planar)
    mech.pose = None
    if pose is not None:
        mech.pose = tuple(float(x) for x in pose)
        from .ik import pose_values

        theta, _ = pose_values(mech, mech.pose)
        mech.default_actuated = tuple(float(x) for x in theta)
    return mech


# --------------------------------------------------------------------------- families


def _ring(radius: float, angles) -> list[tuple]:
    return [(radius * math.cos(g), radius * math.sin(g), 0.0) for g in angles]


def stewart_gough(
    base_radius: float = 1.0,
    platform_radius: float = 0.5,
    base_angle: float = math.radians(20),
    platform_angle: float = math.radians(20),
    height: float = 1.0,
    *,
    pose=None,
    name: str = "Stewart-Gough 6-UPS",
) -> LegMechanism:
    """A Stewart–Gough 6-UPS platform from two radii and the pair angles (radians).

    The base points are three pairs on the circle ``base_radius``, centred at 0°, 120°, 240°,
    the two points of a pair ``base_angle`` apart; the platform points three pairs on the circle
    ``platform_radius``, centred at 60°, 180°, 300°, ``platform_angle`` apart. Leg ``2k`` goes
    from the base point at ``120k° − base_angle/2`` to the platform point at
    ``120k° − 60° + platform_angle/2``, leg ``2k + 1`` from ``120k° + base_angle/2`` to
    ``120k° + 60° − platform_angle/2`` (each base pair reaches the two neighbouring platform
    pairs). At home the platform is parallel to the base at ``height``. The six leg lengths
    (prismatic joints) are actuated.
    """
    ab, ap = float(base_angle), float(platform_angle)
    legs = []
    for i in range(6):
        k, s = divmod(i, 2)
        sgn = 1.0 if s else -1.0
        gb = math.radians(120 * k) + sgn * ab / 2
        gp = math.radians(120 * k) + sgn * (math.radians(60) - ap / 2)
        legs.append(LegSpec("UPS", _ring(base_radius, [gb])[0], _ring(platform_radius, [gp])[0], name=f"leg{i + 1}"))
    home = pose_matrix([0, 0, height, 0, 0, 0])
    desc = (
        f"Stewart-Gough 6-UPS: base radius {base_radius:g}, platform radius {platform_radius:g}, pair angles "
        f"{math.degrees(ab):g} and {math.degrees(ap):g} degrees, home height {height:g}."
    )
    return parallel(name, legs, platform_home=home, pose=pose, description=desc)


def _triangle(radius):
    return _ring(radius, [math.radians(a) for a in (0, 120, 240)])


def rps3(base_radius=1.0, platform_radius=0.5, height=1.0, *, pose=None, name="3-RPS") -> LegMechanism:
    """A 3-RPS: base revolutes at 0°, 120°, 240° on ``base_radius`` about the circle's tangents,
    the actuated legs, spherical joints on ``platform_radius``; home parallel at ``height``."""
    legs = [
        LegSpec("RPS", a, b, name=f"leg{i + 1}")
        for i, (a, b) in enumerate(zip(_triangle(base_radius), _triangle(platform_radius), strict=True))
    ]
    desc = f"3-RPS: base radius {base_radius:g}, platform radius {platform_radius:g}, home height {height:g}."
    return parallel(name, legs, platform_home=pose_matrix([0, 0, height, 0, 0, 0]), pose=pose, description=desc)


def upu3(base_radius=1.0, platform_radius=0.5, height=1.2, *, pose=None, name="3-UPU (Tsai)") -> LegMechanism:
    """Tsai's translational 3-UPU: U joints with the outer axes tangent to the base circle, the
    intermediate ones normal to the leg (:func:`leg`, type ``UPU``), actuated leg lengths."""
    legs = [
        LegSpec("UPU", a, b, name=f"leg{i + 1}")
        for i, (a, b) in enumerate(zip(_triangle(base_radius), _triangle(platform_radius), strict=True))
    ]
    desc = f"Tsai's 3-UPU: base radius {base_radius:g}, platform radius {platform_radius:g}, home height {height:g}."
    return parallel(name, legs, platform_home=pose_matrix([0, 0, height, 0, 0, 0]), pose=pose, description=desc)


def delta(
    base_radius=1.0, platform_radius=0.3, arm=0.5, forearm=1.3, *, pose=None, name="Delta (3-RUU)"
) -> LegMechanism:
    """A Delta robot with each parallelogram forearm as the usual equivalent R-U-U chain:
    actuated revolutes at 0°, 120°, 240° on ``base_radius`` about the tangents, upper arms of
    length ``arm`` horizontal at home, forearms of length ``forearm`` to the platform points on
    ``platform_radius``; the platform hangs below the base at home."""
    reach = base_radius + arm - platform_radius
    if not forearm > reach:
        raise InputError(f"delta: the forearm ({forearm:g}) must be longer than {reach:g} to reach below the base")
    h = math.sqrt(forearm**2 - reach**2)
    legs = []
    for i, (a, b, e) in enumerate(
        zip(_triangle(base_radius), _triangle(platform_radius), _triangle(base_radius + arm), strict=True)
    ):
        legs.append(LegSpec("RUU", a, b, elbow=e, name=f"leg{i + 1}"))
    desc = (
        f"Delta as 3-RUU: base radius {base_radius:g}, arms {arm:g}, forearms {forearm:g}, "
        f"platform radius {platform_radius:g}."
    )
    return parallel(name, legs, platform_home=pose_matrix([0, 0, -h, 0, 0, 0]), pose=pose, description=desc)


def rrr3(
    base_radius=1.0, platform_radius=0.4, proximal=1.0, distal=0.6, *, elbow_sign=1.0, pose=None, name="planar 3-RRR"
) -> LegMechanism:
    """A planar 3-RRR: actuated revolutes at 0°, 120°, 240° on ``base_radius``, proximal links
    of length ``proximal``, distal links of length ``distal`` to the platform points on
    ``platform_radius``; at home the platform is centred with no rotation, each elbow on the side
    ``elbow_sign`` (±1, counter-clockwise from the base-to-platform line)."""
    legs = []
    for i, (a, b) in enumerate(zip(_triangle(base_radius), _triangle(platform_radius), strict=True)):
        a, b = np.array(a), np.array(b)
        dvec = b - a
        L = float(np.linalg.norm(dvec))
        if not abs(proximal - distal) < L < proximal + distal:
            raise InputError(f"rrr3: the links {proximal:g}, {distal:g} cannot reach the platform point of leg {i + 1}")
        x = (L * L + proximal**2 - distal**2) / (2 * L)
        y = math.sqrt(max(proximal**2 - x * x, 0.0))
        ux = dvec / L
        uy = np.array([-ux[1], ux[0], 0.0])
        e = a + x * ux + float(np.sign(elbow_sign) or 1.0) * y * uy
        legs.append(LegSpec("RRR", tuple(a[:2]), tuple(b[:2]), elbow=tuple(e[:2]), name=f"leg{i + 1}"))
    desc = (
        f"planar 3-RRR: base radius {base_radius:g}, platform radius {platform_radius:g}, links {proximal:g} "
        f"and {distal:g}."
    )
    return parallel(name, legs, pose=pose, description=desc)
