"""Closed-loop sweeps: the 3-RPS map of the built-in report (legs 0 and 1 over 0.3..1.8), batched
continuation against the per-point one.

    python -m benchmarks.sweeps [--n 200] [--pointwise-n 40]

Times ``sweep("3rps", ...)`` on an n×n grid with the batched continuation (the default), the
per-point continuation (``method="pointwise"``) on the smaller grid, scaled to n×n by its cost
per point, and the batched one on the smaller grid too. The first batched call (numba compiles
the Newton loop, the kernels their code) is timed separately. The share of the DOF counts (the
generated kernels, one call per sweep) is reported apart from the continuation. Target: the
200×200 map in ≤ 10 s. Not a test: nothing here fails; it says whether the two methods agree.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import screwsym_kernels as K

from screwsym.mechanisms import get
from screwsym.singularities import sweep


def _grid(n: int):
    v = np.linspace(0.3, 1.8, n)
    return {0: v, 1: v}


class _KernelClock:
    """Time spent in ``omega_basis_ndof`` (the DOF counts) while active."""

    def __init__(self):
        self.seconds = 0.0
        self._real = K.omega_basis_ndof

    def __enter__(self):
        def timed(*args, **kwargs):
            t = time.perf_counter()
            try:
                return self._real(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - t

        K.omega_basis_ndof = timed
        return self

    def __exit__(self, *exc):
        K.omega_basis_ndof = self._real


def _run(mech, n: int, method: str):
    with _KernelClock() as clock:
        t = time.perf_counter()
        res = sweep(mech, _grid(n), progress=False, method=method)
        dt = time.perf_counter() - t
    return res, dt, clock.seconds


def _same(a, b) -> str:
    keys = ("assembled", "rotational", "translational", "self_motion")
    same = all(np.array_equal(getattr(a, k), getattr(b, k)) for k in keys)
    if a.boundary.shape != b.boundary.shape:
        return f"NO (boundary rows {len(a.boundary)} vs {len(b.boundary)})"
    db = float(np.abs(a.boundary - b.boundary).max()) if a.boundary.size else 0.0
    return f"{'yes' if same else 'NO'} (assembled, DOF counts); boundary rows {len(a.boundary)}, max |Δ| {db:.3g}"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="grid size of the batched map (n×n)")
    ap.add_argument("--pointwise-n", type=int, default=40, help="grid size of the per-point run")
    args = ap.parse_args(argv)
    mech = get("3rps")
    n, p = args.n, args.pointwise_n

    t = time.perf_counter()
    sweep(mech, _grid(6), progress=False)  # compiles the Newton loop and the kernels
    cold = time.perf_counter() - t
    print(f"3-RPS sweep, legs 0 and 1 over 0.3..1.8 (first batched call on 6x6, compiling: {cold:.2f} s)")

    res_b, tb, kb = _run(mech, n, "batched")
    print(
        f"batched   {n}x{n}: {tb:7.2f} s  {tb / n**2 * 1e3:7.3f} ms/point  "
        f"(continuation and bisection {tb - kb:.2f} s, DOF counts in the kernels {kb:.2f} s); "
        f"{int(res_b.assembled.sum())} assembled, {len(res_b.boundary)} branch ends"
    )
    res_bp, tbp, kbp = _run(mech, p, "batched")
    print(f"batched   {p}x{p}: {tbp:7.2f} s  {tbp / p**2 * 1e3:7.3f} ms/point  (DOF counts {kbp:.2f} s)")
    res_p, tp, kp = _run(mech, p, "pointwise")
    scaled = tp / p**2 * n**2
    print(
        f"pointwise {p}x{p}: {tp:7.2f} s  {tp / p**2 * 1e3:7.3f} ms/point  (DOF counts {kp:.2f} s); "
        f"scaled to {n}x{n}: {scaled:.1f} s"
    )
    print(
        f"speed-up at {n}x{n} (per-point scaled / batched): {scaled / tb:.1f}x; target <= 10 s: "
        f"{'met' if tb <= 10 else 'NOT met'} ({tb:.2f} s)"
    )
    print(f"batched = pointwise on {p}x{p}: {_same(res_bp, res_p)}")
    if p < n:
        print(
            f"(the per-point figure is scaled from {p}x{p}, where the workspace edge (failing solves, bisection) "
            f"is a larger share of the points than at {n}x{n}: an upper estimate; --pointwise-n {n} measures it)"
        )


if __name__ == "__main__":
    main()
