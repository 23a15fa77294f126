"""``screwsym singularities``: loss and gain singularities at a configuration, sweeps over actuated
values and over platform poses, their tables, JSON, maps and plots."""

from __future__ import annotations

import math
import sys

import numpy as np

from .cli_options import _check_config_options, _dumps, _output_path, resolve
from .errors import InputError
from .numbers import check_digits


def _singularities(args) -> int:
    from .io import FixedJacobian
    from .singularities import SweepResult, classify, sweep
    from .singularities.chunked import partial_path

    mech = resolve(args.target, tip=args.tip, base=args.base)
    _check_config_options(mech, args)
    if args.plot and not (args.sweep or args.sweep_pose):
        raise InputError("--plot: applies to --sweep")
    if args.out and not (args.sweep or args.sweep_pose):
        raise InputError("--out: applies to --sweep")
    if args.constraints and not args.sweep:
        raise InputError("--constraints: applies to --sweep (classify reports constraint singularities by itself)")
    if args.constraints and not hasattr(mech, "leg_twists"):
        raise InputError(
            "--constraints: needs a mechanism of legs (a file with [[leg]] tables, e.g. examples/3upu.toml)"
        )
    if (args.scheduler or args.chunks) and not args.sweep:
        raise InputError(f"{'--scheduler' if args.scheduler else '--chunks'}: applies to --sweep")
    if args.json and args.digits is not None:
        raise InputError("--digits: applies to tables, not --json")
    if args.digits is not None:
        check_digits("--digits", args.digits)
    if args.rtol is not None and not (math.isfinite(args.rtol) and 0 < args.rtol < 1):
        raise InputError(f"--rtol: expected a number in (0, 1), got {args.rtol}")
    expected = tuple(args.expected) if args.expected else None
    if expected is not None and not (0 <= expected[0] <= 3 and 0 <= expected[1] <= 3):
        raise InputError(f"--expected: expected two integers in 0..3, got {list(expected)}")
    if args.sweep_pose:
        return _pose_sweep(mech, args, expected)
    if args.sweep:
        if isinstance(mech, FixedJacobian):
            raise InputError("--sweep: a Jacobian file has no configuration to sweep")
        if args.passive:
            raise InputError("--passive: not with --sweep (the passive values are solved at every point)")
        if args.plot and len(args.sweep) > 2:
            raise InputError("--plot: draws one or two swept variables")
        plot = _output_path("--plot", args.plot) if args.plot else None
        if plot is not None and plot.suffix.lower() not in (".png", ".pdf"):
            raise InputError(f"--plot: expected a .png or .pdf file, got {plot.name!r}")
        if plot is not None:
            from .extras import require

            require("plots", "--plot")
        data_out = _output_path("--out", args.out) if args.out else None
        if data_out is not None and data_out.suffix.lower() not in (".npz", ".csv", ".zarr"):
            raise InputError(f"--out: expected a .npz or .csv file or a .zarr directory, got {data_out.name!r}")
        # .zarr and .npz are written by the sweep, chunk by chunk (.csv from the result)
        store = data_out if data_out is not None and data_out.suffix.lower() in (".zarr", ".npz") else None
        variables = {}
        for idx, lo, hi, n in args.sweep:
            try:
                i, a, b, k = int(idx), float(lo), float(hi), int(n)
            except ValueError:
                raise InputError(f"--sweep: expected INDEX LO HI N, got {idx} {lo} {hi} {n}") from None
            if k < 2 or k > 1000 or not (math.isfinite(a) and math.isfinite(b)) or a == b:
                raise InputError("--sweep: need 2 ≤ N ≤ 1000 and a finite range LO ≠ HI")
            if not 0 <= i < mech.n_inputs:
                raise InputError(f"--sweep: index {i} outside 0..{mech.n_inputs - 1}")
            if i in variables:
                raise InputError(f"--sweep: variable {i} given twice")
            variables[i] = np.linspace(a, b, k)
        total = math.prod(len(v) for v in variables.values())
        if args.json and total > SweepResult.TO_DICT_MAX_POINTS:
            raise InputError(
                f"--json: the map has {total:,} points, more than {SweepResult.TO_DICT_MAX_POINTS:,} for JSON lists; "
                f"write it with --out MAP.zarr or MAP.npz instead"
            )
        kw = {"rtol": args.rtol} if args.rtol is not None else {}
        if args.chunks:
            kw["chunks"] = args.chunks[0] if len(args.chunks) == 1 else tuple(args.chunks)
        res = sweep(
            mech,
            variables,
            base=args.config,
            progress=not args.json,
            expected=expected,
            scheduler=args.scheduler,
            out=store,
            **kw,
        )
        summary = {
            "name": res.name,
            "interrupted": bool(res.extra.get("interrupted")),
            "variables": list(res.variables),
            "points": int(res.assembled.size),
            **({"computed": int(res.computed.sum())} if res.computed is not None else {}),
            "assembled": int(res.assembled.sum()),
            "loss": int(res.loss.sum()),
            "expected": list(res.expected),
            "gain_measure_range": _finite_range(res.gain_measure),
            "rotation_measure_min": _finite_min(res.rotation_measure),
            "translation_measure_min": _finite_min(res.translation_measure),
        }
        cons = None
        if args.constraints:
            from .reciprocal import CONSTRAINT_SWEEP_MAX_POINTS, constraint_sweep

            if total > CONSTRAINT_SWEEP_MAX_POINTS:
                raise InputError(f"--constraints: at most {CONSTRAINT_SWEEP_MAX_POINTS:,} points, got {total:,}")
            cons = constraint_sweep(mech, variables, base=args.config, rtol=args.rtol)
            summary["constraint_singular"] = int(cons.singular.sum())
            summary["constraint_measure_min"] = _finite_min(cons.measure)
        if plot is not None:
            from . import figures

            try:
                figures.plot_sweep(res, plot, title=f"{res.name}: singular sets")
            except OSError as exc:
                raise InputError(f"--plot: cannot write {args.plot!r} ({exc.strerror or exc})") from None
            summary["plot"] = args.plot
        if store is not None:
            summary["out"] = [str(res.extra.get("path", store))]
        elif data_out is not None:
            try:
                # an interrupted map goes to the .partial name: it never replaces a complete one
                dest = partial_path(data_out) if res.partial else data_out
                summary["out"] = [str(p) for p in res.save(dest)]
            except OSError as exc:
                raise InputError(f"--out: cannot write {args.out!r} ({exc.strerror or exc})") from None
        if args.json:
            # the summary, then the per-point data and the located folds (SweepResult.to_dict)
            extra = {} if cons is None else {"constraint_sweep": cons.to_dict()}
            print(_dumps({**summary, "sweep": res.to_dict(), **extra}))
        else:
            for k, v in summary.items():
                print(f"{k}: {v}")
        if summary["interrupted"]:
            # Ctrl-C during the sweep: what was classified is printed above, then the usual status
            where = ""
            if "out" in summary and data_out is not None and summary["out"][0] != str(data_out):
                where = f"; the partial map is in {summary['out'][0]} ({data_out} is not replaced)"
            print(f"screwsym: interrupted; the results above cover the points reached{where}", file=sys.stderr)
            return 130
        return 0
    rep = classify(mech, args.config, passive=args.passive, rtol=args.rtol, expected=expected)
    from .units import angular_mask, units_of

    degrees = angular_mask(mech) if units_of(mech) == "deg" and not isinstance(mech, FixedJacobian) else None
    print(
        _dumps(rep.to_dict())
        if args.json
        else rep.table(args.digits if args.digits is not None else 6, degrees=degrees)
    )
    return 0


def _pose_sweep(mech, args, expected) -> int:
    """``singularities --sweep-pose``: a grid of platform poses (``pose_sweep``)."""
    from dataclasses import replace

    from .singularities.pose_sweep import pose_coordinate, pose_sweep
    from .units import units_of

    if args.sweep:
        raise InputError("--sweep-pose: not with --sweep (one sweep at a time)")
    for opt in ("scheduler", "chunks"):
        if getattr(args, opt, None):
            raise InputError(f"--{opt}: not with --sweep-pose (the poses run in this process)")
    if args.pose is None and (args.config is not None or args.passive is not None) and getattr(mech, "pose", 1) is None:
        raise InputError(
            "--config/--passive: not with --sweep-pose (the values come from the poses; --pose sets the base)"
        )
    if args.plot and len(args.sweep_pose) > 2:
        raise InputError("--plot: draws one or two swept coordinates")
    plot = _output_path("--plot", args.plot) if args.plot else None
    if plot is not None and plot.suffix.lower() not in (".png", ".pdf"):
        raise InputError(f"--plot: expected a .png or .pdf file, got {plot.name!r}")
    data_out = _output_path("--out", args.out) if args.out else None
    if data_out is not None and data_out.suffix.lower() not in (".npz", ".csv"):
        raise InputError(f"--out: a pose sweep writes a .npz or .csv file, got {data_out.name!r}")
    variables = {}
    for c, lo, hi, n in args.sweep_pose:
        try:
            a, b, k = float(lo), float(hi), int(n)
        except ValueError:
            raise InputError(f"--sweep-pose: expected COORD LO HI N, got {c} {lo} {hi} {n}") from None
        if k < 2 or k > 1000 or not (math.isfinite(a) and math.isfinite(b)) or a == b:
            raise InputError("--sweep-pose: need 2 ≤ N ≤ 1000 and a finite range LO ≠ HI")
        i = pose_coordinate(mech, c)
        if i in variables:
            raise InputError(f"--sweep-pose: coordinate {c} given twice")
        variables[i] = np.linspace(a, b, k)
    kw = {"rtol": args.rtol} if args.rtol is not None else {}
    res = pose_sweep(mech, variables, base=args.pose, expected=expected, **kw)
    summary = {
        "name": res.name,
        "pose_coordinates": res.extra["labels"],
        "points": int(res.assembled.size),
        "assembled": int(res.assembled.sum()),
        "gain": int((res.assembled & (np.abs(np.nan_to_num(res.gain_measure, nan=1.0)) <= 1e-12)).sum()),
        "loss": int(res.loss.sum()),
        "expected": list(res.expected),
        "gain_measure_range": _finite_range(res.gain_measure),
        "rotation_measure_min": _finite_min(res.rotation_measure),
        "translation_measure_min": _finite_min(res.translation_measure),
    }
    if plot is not None:
        view = res
        if units_of(mech) == "deg":  # the angles drawn in the file's units
            labels = res.extra["labels"]
            vals = tuple(
                np.degrees(v) if lab in ("rx", "ry", "rz") else v for v, lab in zip(res.values, labels, strict=True)
            )
            names = [f"{lab} (deg)" if lab in ("rx", "ry", "rz") else lab for lab in labels]
            view = replace(res, values=vals, extra={**res.extra, "labels": names})
        try:
            from . import figures

            figures.plot_sweep(view, plot, title=f"{res.name}: singular sets over the platform pose")
        except OSError as exc:
            raise InputError(f"--plot: cannot write {args.plot!r} ({exc.strerror or exc})") from None
        summary["plot"] = args.plot
    if data_out is not None:
        try:
            summary["out"] = [str(p) for p in res.save(data_out)]
        except OSError as exc:
            raise InputError(f"--out: cannot write {args.out!r} ({exc.strerror or exc})") from None
    if args.json:
        print(_dumps({**summary, "sweep": res.to_dict()}))
    else:
        for k, v in summary.items():
            print(f"{k}: {v}")
    return 0


def _finite_range(a):
    if hasattr(a, "dask"):  # a map in a Zarr store: reduced chunk by chunk
        import dask.array as da

        f = da.where(da.isfinite(a), a, np.nan)
        with np.errstate(invalid="ignore"):
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                lo, hi = (float(x) for x in da.compute(da.nanmin(f), da.nanmax(f)))
        return None if not math.isfinite(lo) else [lo, hi]
    a = np.asarray(a)[np.isfinite(a)]
    return None if a.size == 0 else [float(a.min()), float(a.max())]


def _finite_min(a):
    r = _finite_range(a)
    return None if r is None else r[0]
