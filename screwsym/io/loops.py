"""Closed loops from files: ``[platform]`` and ``[[leg]]`` tables."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError, KindError
from .chains import _configuration, _count, _deg
from .checks import LEG_JOINT_TYPES, _keys, _num, _numbers, _pose, _short, _string, _tname, _unit_axis

# --------------------------------------------------------------------------- closed loops


def _legs(data, name, description):
    from ..mechanisms.leg_joints import joint, spherical
    from ..mechanisms.legs import LegMechanism
    from .typed_legs import is_typed, typed_legs, with_pose

    legs_data = data["leg"]
    if not isinstance(legs_data, list) or len(legs_data) < 2:
        raise InputError("leg: a closed loop needs two or more [[leg]] tables")
    deg = _deg(data)
    if is_typed(legs_data):
        return typed_legs(data, name, description, deg=deg)
    M = np.eye(4)
    if "platform" in data:
        _keys("platform", data["platform"], ("home", "pose", "name"))
        if "home" in data["platform"]:
            M = _pose("platform.home", data["platform"]["home"])
    legs, total = [], 0
    for i, leg in enumerate(legs_data):
        _keys(f"leg[{i}]", leg, ("joints", "name"), ("joints",))
        lname = _string(f"leg[{i}].name", leg["name"]) if "name" in leg else f"leg{i + 1}"
        js = leg["joints"]
        if not isinstance(js, list) or not js:
            raise InputError(f"leg[{i}].joints: expected an array of joint tables")
        out = []
        for k, j in enumerate(js):
            where = f"leg[{i}].joints[{k}]"
            if not isinstance(j, dict):
                raise KindError(f"{where}: expected a table, got {_tname(j)}")
            t = j.get("type")
            if not isinstance(t, str) or t not in LEG_JOINT_TYPES:
                raise InputError(
                    f"{where}.type: unknown joint type {_short(t)}; expected one of {', '.join(LEG_JOINT_TYPES)}"
                )
            label = _string(f"{where}.name", j["name"]) if "name" in j else f"{lname}.{t[0]}{k + 1}"
            if t == "spherical":
                _keys(where, j, ("type", "point", "name"), ("point",))
                out += spherical(_numbers(f"{where}.point", j["point"], 3), label + ".")
                continue
            if t == "revolute" and "pitch" in j:
                raise InputError(f'{where}: a revolute joint has no pitch (use type = "helical")')
            base = ("type", "axis", "point", "home", "actuated", "name")
            allowed = base + (("pitch",) if t == "helical" else ())
            req = ("axis",) + (("point",) if t != "prismatic" else ()) + (("pitch",) if t == "helical" else ())
            _keys(where, j, allowed, req)
            act = j.get("actuated", False)
            if not isinstance(act, bool):
                raise KindError(f"{where}.actuated: expected true or false, got {_tname(act)} {_short(act)}")
            point = _numbers(f"{where}.point", j["point"], 3) if "point" in j else None
            _unit_axis(f"{where}.axis", j["axis"])  # a non-zero direction
            axis = _numbers(f"{where}.axis", j["axis"], 3)  # as written: normalised by joint()
            out.append(
                joint(
                    t,
                    axis,
                    point,
                    pitch=_num(f"{where}.pitch", j["pitch"]) if t == "helical" else 0.0,
                    home=(_num(f"{where}.home", j["home"]) * (math.pi / 180 if deg and t != "prismatic" else 1.0))
                    if "home" in j
                    else 0.0,
                    actuated=act,
                    label=label,
                )
            )
        total += len(out)
        _count("leg", total)
        legs.append(out)
    n_act = sum(j.actuated for leg in legs for j in leg)
    q = _configuration(data, n_act, ())
    if deg and q:
        act = [j.kind != "prismatic" for leg in legs for j in leg if j.actuated]
        q = tuple(math.radians(x) if a else x for x, a in zip(q, act, strict=True))
    mech = LegMechanism(name, legs, platform_home=M, default_actuated=q or (), description=description)
    return with_pose(mech, data, deg=deg)
