"""The ``screwsym`` command line.

``screwsym analyze NAME|FILE [--config ...]``
                           principal twists of a built-in mechanism or a mechanism file
                           (JSON Jacobian, TOML/JSON joints, DH, screw list, legs; URDF)
``screwsym example NAME``  a built-in mechanism (at its default configuration or --config)
``screwsym report NAME|FILE -o out.tex [--pdf]``
                           a LaTeX report (tables in the paper's layout, figures)
``screwsym singularities NAME|FILE [--config ...] [--sweep I LO HI N ...] [--plot PNG] [--out F.npz|F.csv]``
                           loss and gain singularities at a configuration, or a sweep
                           (``--json`` and ``--out`` give its per-point data and located folds)
``screwsym derive FILE [--latex out.tex [--pdf]] [--param NAME=VALUE ...]``
                           the symbolic derivation of a mechanism file (parameters as symbols)
``screwsym generate FILE -o my_kernels.py [--param NAME=VALUE ...]``
                           a NumPy kernel module for that mechanism (jacobian, omega_basis, h_basis)

They print a table, or JSON with ``--json`` (never NaN: ``null``, or ``"inf"``/``"-inf"``).
Errors are one line on stderr and exit status 2; nothing from an input file is evaluated as
code. A closed pipe (``| head``) ends the output quietly; Ctrl-C exits with status 130.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from pathlib import Path

from ._version import __version__
from .cli_options import (  # noqa: F401 (json_safe, resolve: compatibility)
    LAYOUTS,
    _check_config_options,
    _dumps,
    _output_path,
    _swap_layout,
    json_safe,
    resolve,
)
from .cli_singularities import _singularities
from .errors import InputError, ScrewsymError
from .io import jacobian_from_json, jacobian_from_toml, load_jacobian, load_mechanism  # noqa: F401 (compatibility)
from .numbers import check_digits, check_dps


def _add_config(p, passive: bool = True) -> None:
    p.add_argument("--config", type=float, nargs="+", help="joint values (serial) or actuated values (closed loop)")
    if passive:
        p.add_argument("--passive", type=float, nargs="+", help="passive values of a closed loop (default: solved)")
        p.add_argument(
            "--pose",
            type=float,
            nargs="+",
            metavar="X",
            help="a loop of legs at a platform pose: x y z rx ry rz (x y rz planar; R = Rz Ry Rx), the values "
            "from the inverse kinematics",
        )


class _Parser(argparse.ArgumentParser):
    """argparse with the README's error contract and negative numbers as values.

    A usage error is one line on stderr and exit status 2 (not the usage block); ``-1e-3``,
    ``-.5``, ``-2E+4``, ``-inf`` are values of ``--config 0.1 -1e-3``, never option flags
    (argparse's own pattern takes ``-1`` and ``-0.5`` only). Subparsers are of this class too.
    """

    NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = self.NEGATIVE_NUMBER

    def error(self, message):
        print(f"{self.prog}: error: {' '.join(str(message).split())}", file=sys.stderr)
        raise SystemExit(2)


def _parser():
    from .mechanisms import NAMES

    ap = _Parser(prog="screwsym", description="Principal twists of manipulators with dual numbers.")
    ap.add_argument("--version", action="version", version=f"screwsym {__version__}")
    sub = ap.add_subparsers(dest="cmd")
    a = sub.add_parser("analyze", help="analyse a mechanism file (JSON, TOML, URDF) or a built-in mechanism")
    a.add_argument("file", help=f"a JSON/TOML/URDF file or a built-in mechanism ({', '.join(NAMES)})")
    a.add_argument("--tip", help="URDF: the link at the end of the chain")
    a.add_argument("--base", help="URDF: the link the chain starts from")
    e = sub.add_parser("example", help=f"analyse a built-in mechanism ({', '.join(NAMES)})")
    e.add_argument("name")
    for p in (a, e):
        _add_config(p)
        p.add_argument("--json", action="store_true", help="print the stable JSON interface")
        p.add_argument("--layout", choices=LAYOUTS, help="with --json: twists as [ω; v] (default) or [v; ω]")
        p.add_argument("--digits", type=int, default=None, help="significant digits in tables, 1..17 (default 6)")
        p.add_argument("--mode", choices=("float", "mpmath"), default="float", help="evaluation mode")
        p.add_argument("--dps", type=int, default=None, help="digits for --mode mpmath, 15..1000 (default 50)")
    sg = sub.add_parser("singularities", help="loss and gain singularities of a mechanism or a Jacobian")
    sg.add_argument("target", help=f"a built-in mechanism ({', '.join(NAMES)}) or a mechanism file")
    _add_config(sg)
    sg.add_argument("--tip", help="URDF: the link at the end of the chain")
    sg.add_argument("--base", help="URDF: the link the chain starts from")
    sg.add_argument("--expected", type=int, nargs=2, metavar=("R", "T"), help="generic rotational, translational DOF")
    sg.add_argument(
        "--sweep",
        nargs=4,
        action="append",
        metavar=("INDEX", "LO", "HI", "N"),
        help="sweep variable INDEX (0-based) over N values in [LO, HI]; give once per swept variable",
    )
    sg.add_argument(
        "--sweep-pose",
        nargs=4,
        action="append",
        metavar=("COORD", "LO", "HI", "N"),
        help="a loop of legs: sweep the platform pose coordinate COORD (x y z rx ry rz; planar x y rz) over N "
        "values in [LO, HI], the other coordinates at --pose or the file's pose; give once per coordinate",
    )
    sg.add_argument("--plot", help="with --sweep (one or two variables): write the singular sets to this image")
    sg.add_argument(
        "--out",
        help="with --sweep: write the per-point data and the located folds to FILE.npz, FILE.csv "
        "(the folds in FILE-boundary.csv) or DIR.zarr (written chunk by chunk as the sweep runs)",
    )
    sg.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="with --sweep: run the chunks on a Dask scheduler: tcp://HOST:PORT (a distributed cluster), "
        "'threads' or 'processes' (default: in this process)",
    )
    sg.add_argument(
        "--chunks",
        type=int,
        nargs="+",
        metavar="N",
        help="with --sweep: chunk length along every swept variable (one N), or one N per variable",
    )
    sg.add_argument(
        "--constraints",
        action="store_true",
        help="with --sweep: also the legs' constraint wrenches at every point (a mechanism of legs; "
        "constraint singularities, docs/systems.md; about 0.1 s a point)",
    )
    sg.add_argument("--rtol", type=float, default=None, help="relative rank tolerance")
    sg.add_argument("--json", action="store_true", help="print JSON")
    sg.add_argument("--digits", type=int, default=None, help="significant digits in tables, 1..17 (default 6)")
    rp = sub.add_parser("report", help="write a LaTeX report (and --pdf) of a mechanism or a mechanism file")
    rp.add_argument("target", help=f"a built-in mechanism ({', '.join(NAMES)}) or a mechanism file")
    rp.add_argument("-o", "--output", required=True, help="the .tex file to write (figures go next to it)")
    rp.add_argument("--pdf", action="store_true", help="also compile it with pdflatex")
    rp.add_argument("--tip", help="URDF: the link at the end of the chain")
    rp.add_argument("--base", help="URDF: the link the chain starts from")
    _add_config(rp)
    rp.add_argument("--digits", type=int, default=6, help="significant digits in tables, 1..17")
    dv = sub.add_parser("derive", help="derive the closed forms of a mechanism file with [parameters] symbolically")
    dv.add_argument("file", help="a .toml/.json mechanism file")
    dv.add_argument("--latex", help="write the derivation as a LaTeX document to this .tex file")
    dv.add_argument("--pdf", action="store_true", help="with --latex: also compile it with pdflatex")
    gn = sub.add_parser("generate", help="write a NumPy kernel module for a mechanism file")
    gn.add_argument("file", help="a .toml/.json mechanism file")
    gn.add_argument(
        "-o", "--output", required=True, help="the .py module to write (--lang c: a folder for NAME.h, NAME.c)"
    )
    gn.add_argument(
        "--lang", choices=("python", "c"), default="python", help="a NumPy module (default) or a C99 library"
    )
    for p in (dv, gn):
        p.add_argument(
            "--param", action="append", default=[], metavar="NAME=VALUE", help="override a parameter's default value"
        )
    return ap


def _params(items) -> dict:
    """``--param NAME=VALUE`` options as ``{name: float}`` (names checked against the file by the loader)."""
    out = {}
    for it in items:
        name, sep, value = it.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError(f"--param: expected NAME=VALUE, got {it!r}")
        try:
            v = float(value)
        except ValueError:
            raise InputError(f"--param {name}: expected a number, got {value.strip()!r}") from None
        if not math.isfinite(v):
            raise InputError(f"--param {name}: expected a finite number, got {value.strip()!r}")
        if name in out:
            raise InputError(f"--param {name}: given twice")
        out[name] = v
    return out


def _derive(args) -> int:
    from .derive import derive
    from .derive_document import latex_document
    from .io import load_symbolic

    if args.pdf and not args.latex:
        raise InputError("--pdf: applies to --latex")
    out = _output_path("--latex", args.latex) if args.latex else None
    mech = load_symbolic(args.file, parameters=_params(args.param))
    d = derive(mech)
    p, p0 = d.charpoly
    print(f"{d.name}: n = {d.n}, joint variables {', '.join(map(str, d.variables + d.passive))}")
    print(f"parameters: {', '.join(f'{k} = {v:g}' for k, v in d.defaults.items()) or 'none'}")
    print(f"p(lambda)  = {p}")
    print(f"p0(lambda) = {p0}")
    print(f"derived in {d.seconds:.2f} s")
    if out is not None:
        try:
            from .fileio import atomic_write

            atomic_write(out, latex_document(d, source=Path(args.file).name))
        except OSError as exc:
            raise InputError(f"--latex: cannot write {args.latex!r} ({exc.strerror or exc})") from None
        print(out)
        if args.pdf:
            from .latex import compile_pdf

            try:
                print(compile_pdf(out))
            except RuntimeError as exc:
                raise InputError(_one_line(exc)) from None
    return 0


def _generate(args) -> int:
    from .generate import write_kernel_module

    if args.lang == "c":
        from .codegen.c import write_c_library

        try:
            files = write_c_library(args.output, args.file, parameters=_params(args.param))
        except OSError as exc:
            raise InputError(f"-o: cannot write into {args.output!r} ({exc.strerror or exc})") from None
        for f in files:
            print(f)
        return 0
    out = _output_path("-o", args.output)
    if out.suffix != ".py":
        raise InputError(f"-o: expected a .py file, got {out.name!r}")
    try:
        write_kernel_module(out, args.file, parameters=_params(args.param))
    except OSError as exc:
        raise InputError(f"-o: cannot write {args.output!r} ({exc.strerror or exc})") from None
    print(out)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0, 2 on bad input, 130 on Ctrl-C)."""
    try:
        return _main(argv)
    except KeyboardInterrupt:
        _quiet_stdout()
        return 130
    except BrokenPipeError:
        _quiet_stdout()
        return 141


def _quiet_stdout() -> None:
    # the reader went away: point stdout at /dev/null so that the interpreter's final flush is silent
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _main(argv) -> int:
    ap = _parser()
    args = ap.parse_args(argv)
    if args.cmd is None:
        ap.print_help()
        return 0
    from .units import flush_warnings

    try:
        if args.cmd == "singularities":
            rc = _singularities(args)
        elif args.cmd == "report":
            rc = _report(args)
        elif args.cmd == "derive":
            rc = _derive(args)
        elif args.cmd == "generate":
            rc = _generate(args)
        else:
            rc = _analyze(args)
    except (ScrewsymError, *_kernel_errors()) as exc:
        flush_warnings(False)
        print(f"screwsym: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except BaseException:
        flush_warnings(False)
        raise
    flush_warnings(rc == 0)
    return rc


def _kernel_errors() -> tuple[type[BaseException], ...]:
    """The error classes of ``screwsym_kernels`` (if it was imported): the generated package does not
    import the library, so its ``InputError`` is not a :class:`ScrewsymError`; the command line
    reports them alike."""
    K = sys.modules.get("screwsym_kernels")
    if K is None:
        return ()
    return tuple(c for c in (getattr(K, "InputError", None), getattr(K, "SingularConfigurationError", None)) if c)


def _one_line(exc) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _analyze(args) -> int:
    from .mechanisms import NAMES, get
    from .principal import analyze

    if args.layout and not args.json:
        raise InputError("--layout: applies to --json output (tables print twists as ω + ε v)")
    if args.mode != "mpmath" and args.dps is not None:
        raise InputError("--dps: applies to --mode mpmath")
    if args.json and args.digits is not None:
        raise InputError("--digits: applies to tables, not --json")
    if args.digits is not None:
        check_digits("--digits", args.digits)
    if args.cmd == "analyze":
        mech = resolve(args.file, tip=args.tip, base=args.base)
    else:
        if args.name not in NAMES:
            raise InputError(f"unknown example {args.name!r}; the built-in mechanisms are: {', '.join(NAMES)}")
        mech = get(args.name)
    _check_config_options(mech, args)
    dps = check_dps("--dps", args.dps if args.dps is not None else 50)
    # a closed loop's ranks are decided against the terms of eq. (16) (its reference_scale)
    config, passive, scale = args.config, args.passive, None
    if mech.n_passive:
        config = list(mech.default_configuration) if config is None else config
        if passive is None and args.mode != "mpmath":
            passive = mech.solve_passive(config).phi
        scale = mech.reference_scale(config, passive)
    if args.mode == "mpmath":
        import mpmath

        with mpmath.workdps(dps):
            J = mech.jacobian(config, passive, kind="mpmath")
            result = analyze(J, kind="mpmath", dps=dps, name=mech.name, scale=scale)
    else:
        J = mech.jacobian(config, passive)
        result = analyze(J, kind="float", name=mech.name, scale=scale)
    if args.json:
        d = result.to_dict()
        if args.layout == "v_omega":
            d = _swap_layout(d)
            d["layout"] = "v_omega"
        print(_dumps(d))
    else:
        print(result.table(args.digits if args.digits is not None else 6))
    return 0


def _report(args) -> int:
    from .report import write_report

    out = _output_path("-o", args.output)
    check_digits("--digits", args.digits)
    mech = resolve(args.target, tip=args.tip, base=args.base)
    _check_config_options(mech, args)
    try:
        files = write_report(
            args.target,
            out,
            config=args.config,
            passive=args.passive,
            pdf=args.pdf,
            digits=args.digits,
            tip=args.tip,
            base=args.base,
        )
    except RuntimeError as exc:  # no TeX engine, or a LaTeX error
        raise InputError(_one_line(exc)) from None
    except OSError as exc:
        raise InputError(f"-o: cannot write {args.output!r} ({exc.strerror or exc})") from None
    print(files.tex)
    for f in files.figures:
        print(f)
    if files.pdf:
        print(files.pdf)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
