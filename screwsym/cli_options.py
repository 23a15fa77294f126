"""The command line's options turned into a mechanism and its values (built-in names and files,
--config/--passive/--pose in the file's units), output paths, and JSON that is always valid."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from .errors import InputError
from .io import load_mechanism

LAYOUTS = ("omega_v", "v_omega")


def json_safe(x):
    """``x`` with NaN made ``None`` and ±inf the strings ``"inf"``/``"-inf"`` (valid JSON)."""
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_safe(v) for v in x]
    if isinstance(x, float | np.floating):
        v = float(x)
        if math.isnan(v):
            return None
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return v
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def _dumps(d) -> str:
    return json.dumps(json_safe(d), indent=2, allow_nan=False)


def resolve(target: str, *, tip=None, base=None):
    """A built-in mechanism by name, or the mechanism a file describes."""
    from .mechanisms import NAMES, get

    if target in NAMES:
        if tip is not None or base is not None:
            raise InputError("--tip/--base: only for a URDF file")
        return get(target)
    if not Path(target).exists() and Path(target).suffix.lower() not in (".json", ".toml", ".urdf"):
        raise InputError(f"{target}: neither a built-in mechanism ({', '.join(NAMES)}) nor a file")
    return load_mechanism(target, tip=tip, base=base)


def _check_config_options(mech, args) -> None:
    """--config/--passive must fit the mechanism (an option that does not apply is an error)."""
    from .io import FixedJacobian

    config = getattr(args, "config", None)
    passive = getattr(args, "passive", None)
    if isinstance(mech, FixedJacobian) and (config or passive):
        raise InputError("--config/--passive: a Jacobian file has no configuration")
    if passive is not None and not mech.n_passive:
        raise InputError(f"--passive: {mech.name} is a serial chain; it has no passive joints")
    if config is not None and len(config) != mech.n_inputs:
        what = "actuated values" if mech.n_passive else "joint values"
        raise InputError(f"--config: {mech.name} takes {mech.n_inputs} {what}, got {len(config)}")
    if passive is not None and len(passive) != mech.n_passive:
        raise InputError(f"--passive: {mech.name} has {mech.n_passive} passive values, got {len(passive)}")
    for opt, vals in (("--config", config), ("--passive", passive)):
        if vals is not None and not all(math.isfinite(v) for v in vals):
            raise InputError(f"{opt}: expected finite numbers")
    _in_units(mech, args)
    _apply_pose(mech, args)


def _in_units(mech, args) -> None:
    """--config, --passive, --pose and --sweep ranges from the file's units into radians (a warning
    for an angle beyond 2π on a radian file)."""
    from .units import angular_mask, pose_mask, to_radians, units_of, warn_large

    units = units_of(mech)
    try:
        mt, mp = angular_mask(mech)
    except (AttributeError, TypeError):
        return  # a Jacobian file: no configuration
    labels = tuple(getattr(mech, "_labels", ()))
    pose = getattr(args, "pose", None)
    for opt, vals, mask, lab in (
        ("--config", getattr(args, "config", None), mt, labels[: len(mt)]),
        ("--passive", getattr(args, "passive", None), mp, labels[len(mt) :]),
        ("--pose", pose, pose_mask(len(pose or ())), ()),
    ):
        warn_large(opt, vals, mask, units, lab)
    args.config = to_radians(getattr(args, "config", None), mt, units)
    if hasattr(args, "passive"):
        args.passive = to_radians(args.passive, mp, units)
    if pose is not None:
        args.pose = to_radians(pose, pose_mask(len(pose)), units)
    if getattr(args, "sweep_pose", None) and units == "deg":
        args.sweep_pose = [
            [c, *(str(math.radians(float(v))) if c in ("rx", "ry", "rz") else v for v in (lo, hi)), n]
            for c, lo, hi, n in args.sweep_pose
        ]
    if getattr(args, "sweep", None) and units == "deg":
        out = []
        for idx, lo, hi, n in args.sweep:
            k = int(idx) if str(idx).lstrip("-").isdigit() else -1
            ang = 0 <= k < len(mt) and mt[k]
            out.append([idx, *(str(math.radians(float(v))) if ang else v for v in (lo, hi)), n])
        args.sweep = out


def _apply_pose(mech, args) -> None:
    """``--pose`` (or a file's ``[platform] pose`` when neither --config nor --passive is given):
    ``args.config`` and ``args.passive`` from the inverse kinematics (only the actuated values
    with ``--sweep``, whose passive values are solved at every point)."""
    pose = getattr(args, "pose", None)
    if pose is not None:
        if args.config is not None or args.passive is not None:
            raise InputError("--pose: not with --config/--passive (the pose gives both)")
    elif getattr(mech, "pose", None) is not None and args.config is None and args.passive is None:
        pose = mech.pose
    else:
        return
    from .mechanisms.ik import pose_values

    theta, phi = pose_values(mech, pose)
    args.config = theta
    if not getattr(args, "sweep", None):
        args.passive = phi


def _output_path(opt: str, path: str) -> Path:
    """An output path whose folder exists and is writable (folders are never created)."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"{opt}: the folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise InputError(f"{opt}: cannot write into {str(parent)!r}")
    if p.is_dir():
        raise InputError(f"{opt}: {path!r} is a folder")
    return p


def _swap_layout(d):
    """JSON twists ``[ω; v]`` reordered to ``[v; ω]``."""
    if isinstance(d, dict):
        return {
            k: (v[3:] + v[:3] if k == "twist" and isinstance(v, list) and len(v) == 6 else _swap_layout(v))
            for k, v in d.items()
        }
    if isinstance(d, list):
        return [_swap_layout(v) for v in d]
    return d
