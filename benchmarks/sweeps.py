"""Closed-loop sweeps: the 3-RPS map of the built-in report (legs 0 and 1 over 0.3..1.8), batched
continuation against the per-point one; and a UR5 workspace map on a two-worker Dask cluster.

    python -m benchmarks.sweeps [--n 200] [--pointwise-n 40] [--ur5 30] [--only-ur5]
    python -m benchmarks.sweeps --memory 200    # the client's memory in chunked sweeps

Times ``sweep("3rps", ...)`` on an n×n grid with the batched continuation (the default), the
per-point continuation (``method="pointwise"``) on the smaller grid, scaled to n×n by its cost
per point, and the batched one on the smaller grid too. The first batched call (numba compiles
the Newton loop, the kernels their code) is timed separately. The share of the DOF counts (the
generated kernels, one call per sweep) is reported apart from the continuation. Target: the
200×200 map in ≤ 10 s. Not a test: nothing here fails; it says whether the two methods agree.
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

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


def _peak_rss_mb() -> float:
    """This process's peak resident set size so far, MB: Linux's VmHWM (reset when a process
    execs, so a spawned worker's own peak), else ``getrusage`` ``ru_maxrss`` (which a spawned
    process inherits from its parent on Linux)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _cpu_seconds() -> float:
    """CPU time (user + system) of this process so far, all its threads."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _cluster(tuned: bool):
    """A two-worker LocalCluster (worker processes, one thread each). ``tuned``: each worker's
    numba kernels on one thread (NUMBA_NUM_THREADS=1: two workers, two cores) and glibc's own
    malloc trimming: Dask's nanny sets MALLOC_TRIM_THRESHOLD_=65536 in its workers by default,
    which turns every large NumPy temporary of a chunk into fresh page faults."""
    import dask
    from distributed import LocalCluster

    env = {"NUMBA_NUM_THREADS": "1"} if tuned else {}
    key = "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"
    with dask.config.set({key: None} if tuned else {}):
        return LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40, env=env
        )


def _on_cluster(grid, pts: int, tuned: bool, zarr: bool) -> float:
    from distributed import Client

    label = "tuned workers" if tuned else "Dask's default workers"
    with _cluster(tuned) as cl, Client(cl) as client:
        client.run(lambda: sweep("ur5", {1: [0.0, 0.1]}, progress=False))  # warm up: load the kernels
        warm = client.run(_peak_rss_mb)
        with tempfile.TemporaryDirectory() as d:
            out = Path(d) / "ur5.zarr" if zarr else None
            rss0 = _peak_rss_mb()
            cpu0 = client.run(_cpu_seconds)
            t = time.perf_counter()
            res = sweep("ur5", grid, progress=False, scheduler=client, out=out)
            dt = time.perf_counter() - t
            cpu = sum(client.run(_cpu_seconds).values()) - sum(cpu0.values())
            rss = _peak_rss_mb()
            workers = client.run(_peak_rss_mb)
            loss = int(res.loss.sum().compute() if zarr else res.loss.sum())
            size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file()) if zarr else 0
            del res
    where = f"into Zarr ({size / 1e6:.1f} MB on disk)" if zarr else "into memory"
    print(
        f"  distributed, {label}, {where}: {dt:6.2f} s  {pts / dt:9,.0f} points/s  {loss:,} loss points; "
        f"the workers' CPU time {cpu:.1f} s ({cpu / dt:.2f} cores busy); "
        f"peak RSS: client {rss:.0f} MB ({rss0:.0f} before), workers "
        + ", ".join(f"{v:.0f}" for v in workers.values())
        + " MB ("
        + ", ".join(f"{v:.0f}" for v in warm.values())
        + " MB warmed up, before the map)"
    )
    return dt


def ur5_map(m: int = 30) -> None:
    """The UR5 workspace singularity map over joints 1–4 (m points each over [−π, π], the others at
    the default configuration) through ``sweep(..., scheduler=client)`` on two-worker
    LocalClusters, beside the same map in-process (``scheduler=None``: one chunk after another,
    the kernels on numba's threads). Peak memory is each process's peak resident set size
    (:func:`_peak_rss_mb`): the client's over its whole life (it includes the warm-up), each
    worker's since it started (the workers are started here, so it includes the imports and
    the kernels)."""
    grid = {i: np.linspace(-np.pi, np.pi, m) for i in (1, 2, 3, 4)}
    pts = m**4
    from screwsym.singularities.chunked import normalize_chunks

    ch = normalize_chunks(None, (m,) * 4)
    print(f"UR5 workspace map, joints 1-4 x {m} points = {pts:,} configurations (chunks {ch}: {np.prod(ch):,} points)")
    sweep("ur5", {i: v[:3] for i, v in grid.items()}, progress=False)  # warm-up: compile/load the kernels
    td = _on_cluster(grid, pts, tuned=True, zarr=False)
    _on_cluster(grid, pts, tuned=True, zarr=True)
    tdd = _on_cluster(grid, pts, tuned=False, zarr=False)
    cpu0 = _cpu_seconds()
    t = time.perf_counter()
    resi = sweep("ur5", grid, progress=False)
    ti = time.perf_counter() - t
    cpu = _cpu_seconds() - cpu0
    print(
        f"  in-process (scheduler=None): {ti:6.2f} s  {pts / ti:9,.0f} points/s  {int(resi.loss.sum()):,} loss "
        f"points; CPU time {cpu:.1f} s ({cpu / ti:.2f} cores busy); peak RSS {_peak_rss_mb():.0f} MB"
    )
    print(f"  in-process time / distributed time: {ti / td:.2f} (tuned workers), {ti / tdd:.2f} (default workers)")


def legs_maps(n: int = 25) -> None:
    """Closed loops from mechanism files (``[[leg]]``): the batched fronts against the per-point fill."""
    from screwsym.io import load_mechanism

    root = Path(__file__).resolve().parents[1] / "examples"
    print(f"mechanism-file closed loops, {n}x{n} over ±0.6 about the file's configuration (actuated 0 and 1)")
    for name in ("five_bar", "3rps"):
        mech = load_mechanism(root / f"{name}.toml")
        q0 = np.asarray(mech.default_configuration, dtype=float)
        grid = {k: q0[k] + np.linspace(-0.6, 0.6, n) for k in (0, 1)}
        out = {}
        for method in ("pointwise", "batched"):
            t = time.perf_counter()
            out[method] = (sweep(mech, grid, progress=False, method=method), time.perf_counter() - t)
        (a, ta), (b, tb) = out["pointwise"], out["batched"]
        print(
            f"  {name:9s} pointwise {ta:6.2f} s  batched {tb:6.2f} s  ({ta / tb:.1f}x); "
            f"{int(a.assembled.sum())} assembled; batched = pointwise: {_same(b, a)}"
        )


def memory_maps(n: int = 200) -> None:
    """The client's memory in chunked sweeps: the peak of its Python allocations (tracemalloc,
    NumPy's included; the workers are other processes) while sweeping, on a two-worker
    LocalCluster: the 3-RPS n×n (legs 0 and 1 over 0.6..1.3, chunks of n/2 × n/2) into Zarr, into
    .npz and into memory; the UR5 over joints 1 and 2 (n·10 × n·5 points) into .npz. Each after a
    small warm-up sweep of the same kind (imports, kernels)."""
    import tracemalloc

    from distributed import Client

    def peak(fn):
        tracemalloc.start()
        try:
            t = time.perf_counter()
            fn()
            return tracemalloc.get_traced_memory()[1], time.perf_counter() - t
        finally:
            tracemalloc.stop()

    v = np.linspace(0.6, 1.3, n)
    u = {1: np.linspace(-np.pi, np.pi, 10 * n), 2: np.linspace(-np.pi, np.pi, 5 * n)}
    print("client memory (tracemalloc peak) of chunked sweeps on a two-worker LocalCluster")
    with _cluster(True) as cl, Client(cl) as client, tempfile.TemporaryDirectory() as d:
        small = {0: v[:: max(1, n // 10)], 1: v[:: max(1, n // 10)]}
        for out in ("w.zarr", "w.npz", None):
            sweep("3rps", small, progress=False, scheduler=client, chunks=5, out=Path(d) / out if out else None)
        for out in ("m.zarr", "m.npz", None):
            b, dt = peak(
                lambda out=out: sweep(
                    "3rps", {0: v, 1: v}, progress=False, scheduler=client, chunks=n // 2,
                    out=Path(d) / out if out else None,
                )
            )  # fmt: skip
            print(
                f"  3-RPS {n}x{n} ({n * n:,} points) into {out or 'memory'}: "
                f"{b / 1e6:7.2f} MB  {b / n**2:6.0f} B/point  {dt:6.1f} s"
            )
        sweep("ur5", {1: u[1][:20], 2: u[2][:20]}, progress=False, scheduler=client, out=Path(d) / "w2.npz")
        pts = len(u[1]) * len(u[2])
        b, dt = peak(lambda: sweep("ur5", u, progress=False, scheduler=client, out=Path(d) / "u.npz"))
        print(
            f"  UR5 {len(u[1])}x{len(u[2])} ({pts:,} points) into .npz: "
            f"{b / 1e6:7.2f} MB  {b / pts:6.0f} B/point  {dt:6.1f} s"
        )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="grid size of the batched map (n×n)")
    ap.add_argument("--pointwise-n", type=int, default=40, help="grid size of the per-point run")
    ap.add_argument("--ur5", type=int, default=30, help="points per joint of the UR5 map (m**4 points; 0: skip)")
    ap.add_argument("--only-ur5", action="store_true", help="only the UR5 map")
    ap.add_argument("--legs", type=int, default=25, help="grid size of the mechanism-file maps (n×n; 0: skip)")
    ap.add_argument("--memory", type=int, default=0, help="only the client-memory figures, on an NxN 3-RPS map")
    args = ap.parse_args(argv)
    if args.memory:
        memory_maps(args.memory)
        return
    if args.ur5:
        ur5_map(args.ur5)
    if args.only_ur5:
        return
    if args.legs:
        legs_maps(args.legs)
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
