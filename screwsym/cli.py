"""The ``screwsym`` command line.

``screwsym analyze FILE``  a Jacobian (JSON ``{"jacobian": 6×n rows [ω; v]}``) or a serial
                           chain (TOML: joint screws or a DH table, plus a configuration)
``screwsym example NAME``  a built-in mechanism at its default configuration

Both print a table, or the stable JSON interface with ``--json``. Errors are one line on
stderr and exit status 2; nothing from the input file is evaluated as code.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tomllib
from pathlib import Path

import numpy as np

from . import __version__
from .errors import InputError, ScrewsymError
from .jacobians import dh_jacobian, poe_jacobian, serial_jacobian
from .screws import screw, twist

JOINT_TYPES = ("revolute", "prismatic", "helical")


def _numbers(name: str, x, length: int | None = None) -> list[float]:
    """A list of real numbers from parsed JSON/TOML (no strings, no expressions)."""
    if not isinstance(x, list) or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in x):
        raise InputError(f"{name}: expected a list of numbers, got {x!r}")
    if length is not None and len(x) != length:
        raise InputError(f"{name}: expected {length} numbers, got {len(x)}")
    if not all(math.isfinite(v) for v in x):
        raise InputError(f"{name}: expected finite numbers, got {x!r}")
    return [float(v) for v in x]


def jacobian_from_json(data) -> np.ndarray:
    """The 6×n array of a JSON document ``{"jacobian": [[...] × 6]}``."""
    if not isinstance(data, dict) or "jacobian" not in data:
        raise InputError('JSON input: expected an object with key "jacobian" (6 rows [ω; v] of n numbers)')
    rows = data["jacobian"]
    if not isinstance(rows, list) or len(rows) != 6:
        raise InputError(
            f"jacobian: expected 6 rows (ωx, ωy, ωz, vx, vy, vz), got {len(rows) if isinstance(rows, list) else rows!r}"
        )
    parsed = [_numbers(f"jacobian[{i}]", r) for i, r in enumerate(rows)]
    n = len(parsed[0])
    if n == 0 or any(len(r) != n for r in parsed):
        raise InputError("jacobian: every row must have the same number n ≥ 1 of columns")
    return np.array(parsed)


def jacobian_from_toml(data: dict):
    """The dual Jacobian of a serial chain described in TOML.

    Either ``[[joint]]`` tables (``type`` = revolute | prismatic | helical, ``axis``,
    ``point``, ``pitch`` for helical), the screws at home when ``configuration`` is given
    (product of exponentials) or at the current configuration otherwise; or a ``[dh]``
    table with ``rows`` = [[a, alpha, d, theta], ...] and ``joint_types`` = "RRP...",
    with a top-level ``configuration``.
    """
    if "joint" in data and "dh" in data:
        raise InputError("TOML input: give either [[joint]] tables or a [dh] table, not both")
    q = data.get("configuration")
    if "joint" in data:
        joints = data["joint"]
        if not isinstance(joints, list) or not joints:
            raise InputError("joint: expected one or more [[joint]] tables")
        screws = []
        for i, j in enumerate(joints):
            if not isinstance(j, dict):
                raise InputError(f"joint[{i}]: expected a table")
            unknown = set(j) - {"type", "axis", "point", "pitch", "name"}
            if unknown:
                raise InputError(f"joint[{i}]: unknown keys {sorted(unknown)}")
            t = j.get("type")
            if t not in JOINT_TYPES:
                raise InputError(f"joint[{i}].type: unknown joint type {t!r}; expected one of {', '.join(JOINT_TYPES)}")
            axis = _numbers(f"joint[{i}].axis", j.get("axis"), 3)
            if t == "prismatic":
                s = screw(axis, [0, 0, 0]).re
                screws.append(twist(0 * s, s))
                continue
            point = _numbers(f"joint[{i}].point", j.get("point"), 3)
            if t == "helical":
                if "pitch" not in j:
                    raise InputError(f"joint[{i}]: a helical joint needs a pitch")
                pitch = _numbers(f"joint[{i}].pitch", [j["pitch"]], 1)[0]
            else:
                pitch = 0.0
            screws.append(screw(axis, point, pitch))
        if q is None:
            return serial_jacobian(screws)
        q = _numbers("configuration", q, len(screws))
        return poe_jacobian(np.array([np.concatenate([s.re, s.du]) for s in screws]), q)
    if "dh" in data:
        dh = data["dh"]
        if not isinstance(dh, dict) or "rows" not in dh:
            raise InputError("dh: expected a table with rows = [[a, alpha, d, theta], ...]")
        rows = dh["rows"]
        if not isinstance(rows, list) or not rows:
            raise InputError("dh.rows: expected a list of rows [a, alpha, d, theta]")
        for i, r in enumerate(rows):
            if not isinstance(r, list) or len(r) != 4:
                raise InputError(f"dh.rows[{i}]: expected 4 columns (a, alpha, d, theta), got {r!r}")
        tab = np.array([_numbers(f"dh.rows[{i}]", r, 4) for i, r in enumerate(rows)])
        types = dh.get("joint_types", "R" * len(rows))
        if q is None:
            raise InputError("configuration: a DH chain needs its joint values")
        q = _numbers("configuration", q, len(rows))
        return dh_jacobian(tab, q, types)
    raise InputError("TOML input: expected [[joint]] tables or a [dh] table")


def load_jacobian(path: str):
    """The Jacobian described by a JSON or TOML file (by extension; JSON otherwise)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    if p.suffix.lower() == ".toml":
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"{path}: not valid TOML ({exc})") from None
        return jacobian_from_toml(data), data.get("name", p.stem)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    return jacobian_from_json(data), (data.get("name") if isinstance(data.get("name"), str) else p.stem)


def _emit(result, as_json: bool, digits: int) -> None:
    print(result.to_json() if as_json else result.table(digits))


def main(argv: list[str] | None = None) -> int:
    from .mechanisms import NAMES, default_jacobian
    from .principal import analyze

    ap = argparse.ArgumentParser(prog="screwsym", description="Principal twists of manipulators with dual numbers.")
    ap.add_argument("--version", action="version", version=f"screwsym {__version__}")
    sub = ap.add_subparsers(dest="cmd")
    a = sub.add_parser("analyze", help="analyse a Jacobian (JSON) or a serial chain (TOML)")
    a.add_argument("file")
    e = sub.add_parser("example", help=f"analyse a built-in mechanism ({', '.join(NAMES)})")
    e.add_argument("name")
    for p in (a, e):
        p.add_argument("--json", action="store_true", help="print the stable JSON interface")
        p.add_argument("--digits", type=int, default=6, help="significant digits in tables")
        p.add_argument("--mode", choices=("float", "mpmath"), default="float", help="evaluation mode")
        p.add_argument("--dps", type=int, default=50, help="digits for --mode mpmath")
    args = ap.parse_args(argv)
    if args.cmd is None:
        ap.print_help()
        return 0
    try:
        if args.cmd == "analyze":
            J, name = load_jacobian(args.file)
        else:
            if args.mode == "mpmath":
                import mpmath

                with mpmath.workdps(args.dps):
                    J = default_jacobian(args.name, "mpmath")
            else:
                J = default_jacobian(args.name)
            name = args.name
        result = analyze(J, kind=args.mode, dps=args.dps, name=name)
        _emit(result, args.json, args.digits)
    except ScrewsymError as exc:
        print(f"screwsym: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
