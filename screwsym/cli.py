"""The ``screwsym`` command line.

``screwsym analyze FILE``  a Jacobian (JSON ``{"jacobian": 6×n rows [ω; v]}``) or a serial
                           chain (TOML: joint screws or a DH table, plus a configuration)
``screwsym example NAME``  a built-in mechanism at its default configuration
``screwsym report NAME|FILE -o out.tex [--pdf]``
                           a LaTeX report (tables in the paper's layout, figures)
``screwsym singularities NAME|FILE [--config ...] [--sweep I LO HI N ...] [--plot PNG]``
                           loss and gain singularities at a configuration, or a sweep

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
    sg = sub.add_parser("singularities", help="loss and gain singularities of a mechanism or a Jacobian")
    sg.add_argument("target", help=f"a built-in mechanism ({', '.join(NAMES)}) or a JSON/TOML file")
    sg.add_argument("--config", type=float, nargs="+", help="joint values (serial) or actuated values (closed loop)")
    sg.add_argument("--passive", type=float, nargs="+", help="passive values of a closed loop (default: solved)")
    sg.add_argument("--expected", type=int, nargs=2, metavar=("R", "T"), help="generic rotational, translational DOF")
    sg.add_argument(
        "--sweep",
        nargs=4,
        action="append",
        metavar=("INDEX", "LO", "HI", "N"),
        help="sweep variable INDEX (0-based) over N values in [LO, HI]; give once or twice",
    )
    sg.add_argument("--plot", help="with --sweep: write the singular sets to this image (PNG or PDF)")
    sg.add_argument("--rtol", type=float, default=None, help="relative rank tolerance (default 1e-10)")
    sg.add_argument("--json", action="store_true", help="print JSON")
    sg.add_argument("--digits", type=int, default=6, help="significant digits in tables")
    rp = sub.add_parser("report", help="write a LaTeX report (and --pdf) of a mechanism or a Jacobian file")
    rp.add_argument("target", help=f"a built-in mechanism ({', '.join(NAMES)}) or a JSON/TOML file")
    rp.add_argument("-o", "--output", required=True, help="the .tex file to write (figures go next to it)")
    rp.add_argument("--pdf", action="store_true", help="also compile it with pdflatex")
    rp.add_argument("--config", type=float, nargs="+", help="joint values (serial) or actuated values (closed loop)")
    rp.add_argument("--passive", type=float, nargs="+", help="passive values of a closed loop (default: solved)")
    rp.add_argument("--digits", type=int, default=6, help="significant digits in tables")
    args = ap.parse_args(argv)
    if args.cmd is None:
        ap.print_help()
        return 0
    try:
        if args.cmd == "singularities":
            return _singularities(args)
        if args.cmd == "report":
            from .report import write_report

            try:
                files = write_report(
                    args.target, args.output, config=args.config, passive=args.passive, pdf=args.pdf, digits=args.digits
                )
            except RuntimeError as exc:  # no TeX engine, or a LaTeX error
                print(f"screwsym: error: {exc}", file=sys.stderr)
                return 2
            print(files.tex)
            for f in files.figures:
                print(f)
            if files.pdf:
                print(files.pdf)
            return 0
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


def _singularities(args) -> int:
    from .mechanisms import NAMES
    from .singularities import classify, loss_singularity, sweep

    if args.target not in NAMES and not Path(args.target).exists():
        raise InputError(f"{args.target}: neither a built-in mechanism ({', '.join(NAMES)}) nor a file")
    if args.sweep:
        if args.target not in NAMES:
            raise InputError("--sweep needs a built-in mechanism")
        if len(args.sweep) > 2:
            raise InputError("--sweep: give one or two variables")
        variables = {}
        for idx, lo, hi, n in args.sweep:
            try:
                i, a, b, k = int(idx), float(lo), float(hi), int(n)
            except ValueError:
                raise InputError(f"--sweep: expected INDEX LO HI N, got {idx} {lo} {hi} {n}") from None
            if k < 2 or not (math.isfinite(a) and math.isfinite(b)) or a == b:
                raise InputError("--sweep: need N ≥ 2 and a finite range LO ≠ HI")
            variables[i] = np.linspace(a, b, k)
        res = sweep(args.target, variables, base=args.config, rtol=args.rtol or 1e-10, progress=not args.json)
        summary = {
            "name": res.name,
            "variables": list(res.variables),
            "points": int(res.assembled.size),
            "assembled": int(res.assembled.sum()),
            "loss": int(res.loss.sum()),
            "expected": list(res.expected),
            "gain_measure_range": _finite_range(res.gain_measure),
            "rotation_measure_min": _finite_min(res.rotation_measure),
            "translation_measure_min": _finite_min(res.translation_measure),
        }
        if args.plot:
            res.plot(args.plot)
            summary["plot"] = args.plot
        if args.json:
            print(json.dumps(summary, indent=2))
        else:
            for k, v in summary.items():
                print(f"{k}: {v}")
        return 0
    if args.target in NAMES:
        rep = classify(args.target, args.config, passive=args.passive, rtol=args.rtol, expected=args.expected)
        print(json.dumps(rep.to_dict(), indent=2) if args.json else rep.table(args.digits))
        return 0
    if args.config or args.passive:
        raise InputError("--config/--passive: a file gives its own configuration")
    J, name = load_jacobian(args.target)
    L = loss_singularity(J, expected=tuple(args.expected) if args.expected else None, rtol=args.rtol)
    from .singularities import SingularityReport

    rep = SingularityReport(name, (), None, L, None)
    print(json.dumps(rep.to_dict(), indent=2) if args.json else rep.table(args.digits))
    return 0


def _finite_range(a):
    a = np.asarray(a)[np.isfinite(a)]
    return None if a.size == 0 else [float(a.min()), float(a.max())]


def _finite_min(a):
    a = np.asarray(a)[np.isfinite(a)]
    return None if a.size == 0 else float(a.min())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
