"""`make bench`: the generated kernels against the best plain NumPy/LAPACK and SciPy routes, side by side.

One run, one machine: every route is timed in the same interleaved rounds (route A, B, C, A,
B, C, ...) and the medians are compared, so a load change hits all routes alike. In each round
a route is called twice in a row and both calls are timed: the second is the steady state of
repeated calls (its memory is what its previous call just freed); the first comes seconds after
the route's last call, and on a virtual machine whose balloon driver reports free memory to
the host (this one: about 2 s after it is freed) its fresh pages must first come back from the
host, which can cost more than the computation. The targets are on the steady state; both are
printed. Ratios are baseline ÷ kernel (above 1: the kernel is faster). The compiled kernels use every core (numba's
thread count, ``compiled.run_rows``); the LAPACK routes are NumPy's batched ``eigh``/``cholesky``, which run on one.
Then the measured accuracy of each kernel and backend against mpmath (50 digits) over the
seeded families, in multiples of ε. Not a test: nothing here fails.

    python -m benchmarks.kernels [--n 1000000] [--repeat 3] [--scipy-rows 10000] [--threads T] [--no-accuracy]
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.linalg
import screwsym_kernels as K


def lapack_omega(J):
    """The best plain route: g by matmul, batched ``eigh``, V = JQ, λ0 = 2 (Jωθ)·(Jvθ)."""
    Jw = J[:, :3, :]
    g = Jw.transpose(0, 2, 1) @ Jw
    w, Q = np.linalg.eigh(g)
    w, Q = w[:, ::-1], Q[:, :, ::-1]
    V = J @ Q
    lam0 = 2.0 * (V[:, :3] * V[:, 3:]).sum(axis=1)
    return w, lam0, lam0 / (2 * w), Q, V


def eigh_g6(J):
    """``eigh`` of the 6 × 6 g alone (g by matmul): less than the ω-basis needs."""
    Jw = J[:, :3, :]
    return np.linalg.eigh(Jw.transpose(0, 2, 1) @ Jw)


def cholesky_h(J):
    """Batched pencil route: Cholesky of g, C = L⁻¹g0L⁻ᵀ, ``eigh``, back-substitute (matmul throughout)."""
    Jw, Jv = J[:, :3, :], J[:, 3:, :]
    JwT = Jw.transpose(0, 2, 1)
    g = JwT @ Jw
    g0 = JwT @ Jv
    g0 = g0 + g0.transpose(0, 2, 1)
    L = np.linalg.cholesky(g)
    Li = np.linalg.inv(L)
    C = Li @ g0 @ Li.transpose(0, 2, 1)
    mu, Y = np.linalg.eigh(C)
    X = Li.transpose(0, 2, 1) @ Y
    X /= np.linalg.norm(X, axis=1, keepdims=True)
    return mu[:, ::-1] / 2, X[:, :, ::-1]


def scipy_loop_h(J):
    out = np.empty((len(J), 3))
    for k in range(len(J)):
        Jw, Jv = J[k, :3], J[k, 3:]
        g = Jw.T @ Jw
        g0 = Jw.T @ Jv + Jv.T @ Jw
        w = scipy.linalg.eigh(g0, g, eigvals_only=False)[0]
        out[k] = w[::-1] / 2
    return out


def _floor_kernel():
    """The streaming floor of an ω-basis call: read J once, write outputs of the same sizes once."""
    import numba

    @numba.njit(parallel=True, cache=False)
    def stream(J, lam, lam0, pitch, theta, twist, kinds, repeated):
        for k in numba.prange(J.shape[0]):
            s = 0.0
            for i in range(6):
                for j in range(3):
                    s += J[k, i, j]
            for c in range(3):
                lam[k, c] = s
                lam0[k, c] = s
                pitch[k, c] = s
                kinds[k, c] = 0
                repeated[k, c] = False
                for r in range(3):
                    theta[k, r, c] = s
                for r in range(6):
                    twist[k, r, c] = s

    def floor(J):
        N = J.shape[0]
        bufs = (np.empty((N, 3)), np.empty((N, 3)), np.empty((N, 3)), np.empty((N, 3, 3)), np.empty((N, 6, 3)))
        bufs += (np.empty((N, 3), np.int8), np.empty((N, 3), np.bool_))
        stream(J, *bufs)
        return bufs

    return floor


def bandwidth(n=50_000_000, repeat=5):
    """This machine's memory bandwidth on every numba thread (GB/s, medians): reading an array,
    writing one already mapped, and writing fresh pages (which the OS zeroes first)."""
    import numba

    @numba.njit(parallel=True, cache=False)
    def read(a):
        s = 0.0
        for i in numba.prange(a.size):
            s += a[i]
        return s

    @numba.njit(parallel=True, cache=False)
    def write(a):
        for i in numba.prange(a.size):
            a[i] = 1.0

    a, b = np.ones(n), np.empty(n)
    read(a[:100])
    write(b[:100])
    routes = {"read": lambda: read(a), "write": lambda: write(b), "write fresh": lambda: write(np.empty(n))}
    ts = {k: [] for k in routes}
    for _ in range(repeat):
        for k, f in routes.items():
            t = time.perf_counter()
            f()
            ts[k].append(time.perf_counter() - t)
    return {k: 8 * n / statistics.median(v) / 1e9 for k, v in ts.items()}


def interleaved(routes, repeat):
    """Median seconds of each ``(name, f, x)`` route over ``repeat`` interleaved rounds, each
    route called twice in a row per round: ``(steady, first)``, the medians of the second calls
    (memory its previous call just freed) and of the first (after the other routes)."""
    steady = {name: [] for name, _, _ in routes}
    first = {name: [] for name, _, _ in routes}
    for _name, f, x in routes:  # warm-up (JIT or cache load, both drivers) outside the timing
        f(x[:64])
        f(x[:8192])
    for _ in range(repeat):
        for name, f, x in routes:
            for times in (first, steady):
                t = time.perf_counter()
                f(x)  # (the result is freed inside the timing, as in a loop of calls)
                times[name].append(time.perf_counter() - t)
    med = lambda d: {k: statistics.median(v) for k, v in d.items()}  # noqa: E731
    return med(steady), med(first)


def latency(f, repeat=2000, rounds=7):
    """Median over rounds of the mean time of one call (after warm-up)."""
    f()
    ts = []
    for _ in range(rounds):
        t = time.perf_counter()
        for _ in range(repeat):
            f()
        ts.append((time.perf_counter() - t) / repeat)
    return statistics.median(ts)


_COLD = """
import sys, time, numpy as np
t = time.perf_counter()
import screwsym_kernels as K
f = getattr(K, sys.argv[1])
n = int(sys.argv[2])
rng = np.random.default_rng(0)
t1 = time.perf_counter()
f(rng.standard_normal((8, 6, n)), backend="numba")
t2 = time.perf_counter()
f(rng.standard_normal((int(sys.argv[3]), 6, n)), backend="numba")
t3 = time.perf_counter()
print(t2 - t, t3 - t2)
"""

#: Every compiled kernel, by name and number of joints.
COMPILED_KERNELS = (
    ("omega_basis_2dof", 2),
    ("omega_basis_3dof", 3),
    ("h_basis_2dof", 2),
    ("h_basis_3dof", 3),
    ("omega_basis_4dof", 4),
    ("omega_basis_5dof", 5),
    ("omega_basis_6dof", 6),
)


def cold_first_call(cache_dir, name="omega_basis_3dof", n=3):
    """Seconds of a new process's first compiled call of ``name`` (import, numba import, JIT or
    cache load of the serial driver, on 8 rows), and of its first large call after that (on
    ``PARALLEL_MIN`` rows, on several threads: before the thread pool, a parallel driver's JIT)."""
    from screwsym_runtime.compiled import PARALLEL_MIN

    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    cmd = [sys.executable, "-c", _COLD, name, str(n), str(PARALLEL_MIN)]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    first, large = res.stdout.strip().splitlines()[-1].split()
    return float(first), float(large)


def cold_first_calls():
    """The first calls of every compiled kernel, each in a fresh process on an empty cache (a
    temporary ``NUMBA_CACHE_DIR``), then again from the cache it wrote."""
    print(f"first compiled calls, each kernel in a new process ({_load()} at the start)")
    print(f"  {'kernel':<18} {'cold (empty cache)':>19} {'+ threaded batch':>18} {'from the cache':>15}")
    for name, n in COMPILED_KERNELS:
        with tempfile.TemporaryDirectory() as tmp:
            cold, cold_par = cold_first_call(tmp, name, n)
            warm, _ = cold_first_call(tmp, name, n)
        print(f"  {name:<18} {cold:17.1f} s {cold_par:16.1f} s {warm:13.2f} s")
    print(f"  ({_load()} at the end; target: cold first call <= 5 s at low load)")


def _load():
    return "load average " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def speed(N, repeat, scipy_rows, threads=None):
    import numba

    if threads:
        numba.set_num_threads(threads)
    rng = np.random.default_rng(0)
    J3 = rng.standard_normal((N, 6, 3))
    J6 = rng.standard_normal((N, 6, 6))
    floor = _floor_kernel()
    o3 = K.omega_basis_3dof(J3, backend="numba")
    h3 = K.h_basis_3dof(J3, backend="numba")
    routes = [
        ("omega numba", lambda J: K.omega_basis_3dof(J, backend="numba"), J3),
        ("omega numba out=", lambda J: K.omega_basis_3dof(J, backend="numba", out=o3 if len(J) == N else None), J3),
        ("omega numpy", lambda J: K.omega_basis_3dof(J, backend="numpy"), J3),
        ("LAPACK omega", lapack_omega, J3),
        ("floor", floor, J3),
        ("h numba", lambda J: K.h_basis_3dof(J, backend="numba"), J3),
        ("h numba out=", lambda J: K.h_basis_3dof(J, backend="numba", out=h3 if len(J) == N else None), J3),
        ("h numpy", lambda J: K.h_basis_3dof(J, backend="numpy"), J3),
        ("Cholesky+eigh", cholesky_h, J3),
        ("omega6 numba", lambda J: K.omega_basis_6dof(J, backend="numba"), J6),
        ("eigh g6", eigh_g6, J6),
    ]
    nt = numba.get_num_threads()
    print(f"speed at N = {N:,}: medians of {repeat} interleaved rounds (numba threads: {nt}, ", end="")
    print(f"cores: {os.cpu_count()}; {_load()} at the start)")
    t, t1 = interleaved(routes, repeat)
    print(f"  {'':<17} {'steady':>9}  {'ns/conf.':>8}   first call of a round (after the other routes)")
    for name, _, _ in routes:
        print(f"  {name:<17} {t[name]:9.4f} s  {t[name] / N * 1e9:8.1f}   {t1[name] / N * 1e9:8.1f} ns/configuration")
    # fresh output pages after an idle pause (a VM's balloon driver may have handed them back)
    pause = {}
    for wait in (0.0, 3.0, 0.0, 3.0):
        K.omega_basis_6dof(J6)
        time.sleep(wait)
        pause.setdefault(wait, []).append(_timed(lambda J: K.omega_basis_6dof(J, backend="numba"), J6) / N * 1e9)
    print(
        f"  omega6 numba right after its previous call {min(pause[0.0]):.1f} ns/configuration, "
        f"after a 3 s idle pause {min(pause[3.0]):.1f} (fresh output pages; best of 2)"
    )
    bw = bandwidth()
    print("  memory bandwidth (numba, every thread, 400 MB): " + ", ".join(f"{k} {v:.1f} GB/s" for k, v in bw.items()))
    t_scipy = statistics.median([_timed(scipy_loop_h, J3[:scipy_rows]) for _ in range(3)]) * (N / scipy_rows)
    print(f"  {'scipy loop':<17} {t_scipy:9.4f} s  (measured on {scipy_rows:,} rows, scaled linearly)")
    o6 = K.omega_basis_6dof(J6[: N // 10], backend="numpy")  # the NumPy 6-DOF route, on a tenth
    t6n = statistics.median([_timed(lambda J: K.omega_basis_6dof(J, backend="numpy"), J6[: N // 10]) for _ in range(2)])
    print(f"  {'omega6 numpy':<17} {t6n * 10:9.4f} s  (measured on {N // 10:,} rows, scaled linearly)")
    del o6
    # N = 1 latency after warm-up
    j1 = J3[0]
    g1 = j1[:3].T @ j1[:3]
    o1 = K.omega_basis_3dof(j1)
    lat_k = latency(lambda: K.omega_basis_3dof(j1))
    lat_o = latency(lambda: K.omega_basis_3dof(j1, out=o1))
    lat_np = latency(lambda: K.omega_basis_3dof(j1, backend="numpy"), repeat=300)
    lat_e = latency(lambda: np.linalg.eigh(g1))
    print(
        f"  N = 1: omega numba {lat_k * 1e6:.2f} µs, with out= {lat_o * 1e6:.2f} µs, omega numpy "
        f"{lat_np * 1e6:.2f} µs, numpy.linalg.eigh(3x3) {lat_e * 1e6:.2f} µs"
    )
    ns = {k: v / N * 1e9 for k, v in t.items()}
    ns1 = {k: v / N * 1e9 for k, v in t1.items()}
    # (quantity, baseline ns, kernel ns, target): ratio = baseline ÷ kernel must reach ``target``
    # (``1/3``: the kernel within 3× of the baseline)
    rows = [
        ("ω-basis 3-DOF vs LAPACK route", ns["LAPACK omega"], ns["omega numba"], 10),
        ("  (NumPy backend vs LAPACK route)", ns["LAPACK omega"], ns["omega numpy"], None),
        ("h-basis 3-DOF vs Cholesky+eigh", ns["Cholesky+eigh"], ns["h numba"], 10),
        ("h-basis 3-DOF vs scipy eigh(a, b) loop", t_scipy / N * 1e9, ns["h numba"], 100),
        ("6-DOF ω-basis vs eigh of 6x6 g", ns["eigh g6"], ns["omega6 numba"], 5),
        ("  (NumPy 6-DOF vs eigh of 6x6 g)", ns["eigh g6"], t6n * 10 / N * 1e9, None),
        ("ω-basis 3-DOF vs the streaming floor", ns["floor"], ns["omega numba"], 1 / 3),
        ("N = 1 ω-basis vs one eigh(3x3)", lat_e * 1e9, lat_k * 1e9, 1 / 3),
        ("N = 1 ω-basis with out= vs one eigh(3x3)", lat_e * 1e9, lat_o * 1e9, 1 / 3),
    ]
    # the same ratios on the first calls of the rounds (the N = 1 rows are latencies: no change)
    first = {
        "ω-basis 3-DOF vs LAPACK route": (ns1["LAPACK omega"], ns1["omega numba"]),
        "h-basis 3-DOF vs Cholesky+eigh": (ns1["Cholesky+eigh"], ns1["h numba"]),
        "6-DOF ω-basis vs eigh of 6x6 g": (ns1["eigh g6"], ns1["omega6 numba"]),
        "ω-basis 3-DOF vs the streaming floor": (ns1["floor"], ns1["omega numba"]),
    }
    print(f"\nissue-14 ratios at N = {N:,}: baseline ÷ kernel (numba threads {nt}; {_load()} at the end)")
    print(f"  {'':<42} {'baseline ns':>12} {'kernel ns':>10} {'ratio':>8}  {'target':<8} met   first calls")
    for name, base, kern, target in rows:
        r = base / kern
        tgt = "" if target is None else (f">= {target:g}" if target >= 1 else f">= 1/{1 / target:g}")
        met = "" if target is None else ("yes" if r >= target else "no")
        f = f"{first[name][0] / first[name][1]:8.2f}" if name in first else ""
        print(f"  {name:<42} {base:12.1f} {kern:10.1f} {r:8.2f}  {tgt:<8} {met:<5} {f}")
    print(
        f"  with out= (no fresh output pages): ω-basis {ns['omega numba out=']:.1f}, "
        f"h-basis {ns['h numba out=']:.1f} ns/configuration"
    )


def _timed(f, x):
    t = time.perf_counter()
    f(x)
    return time.perf_counter() - t


def memory(N):
    import tracemalloc

    J = np.random.default_rng(0).standard_normal((N, 6, 3))
    print(f"\npeak memory at N = {N:,} (MB; the input itself is {J.nbytes / 1e6:.0f} MB)")
    for name, f in [
        ("omega numba", lambda J: K.omega_basis_3dof(J, backend="numba")),
        ("omega numpy", lambda J: K.omega_basis_3dof(J, backend="numpy")),
        ("LAPACK omega route", lapack_omega),
        ("h numba", lambda J: K.h_basis_3dof(J, backend="numba")),
        ("Cholesky+eigh route", cholesky_h),
    ]:
        tracemalloc.start()
        tracemalloc.reset_peak()
        f(J)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        print(f"  {name:<20} {peak / 1e6:9.1f}")


def accuracy(backend):
    from screwsym.reference import EPS, reference_h, reference_omega
    from tests.kernel_reference import family, pencil_condition

    print(f"\n--- backend {backend}")

    print("\naccuracy against mpmath (50 digits) on the same doubles, worst over 40 seeded cases")
    print(f"{'family':>10}  {'n':>2}  {'|dλ|/(ε‖g‖)':>12}  {'|dθ|gap/(ε‖g‖)':>15}  {'orth':>9}  {'LAPACK |dλ|':>12}")
    for n in (2, 3):
        for name in ["random", "gap1e-4", "gap1e-8", "gap1e-12", "triple", "graded", "rank", "scaled"]:
            rng = np.random.default_rng([7, n, len(name)])
            Js = family(name, rng, 40, n)
            res = (K.omega_basis_3dof if n == 3 else K.omega_basis_2dof)(Js, backend=backend)
            el = ev = orth = lap = 0.0
            for i, J in enumerate(Js):
                lam, _, theta, _, (g, _) = reference_omega(J)
                gn = lam[0]
                el = max(el, np.abs(res.eigenvalues[i] - lam).max() / (EPS * gn))
                gl = np.linalg.eigvalsh(J[:3].T @ J[:3])[::-1]
                lap = max(lap, np.abs(gl - lam).max() / (EPS * gn))
                Q = res.joint_rates[i]
                orth = max(orth, np.abs(Q.T @ Q - np.eye(n)).max())
                for k in range(n):
                    gap = min(abs(lam[k] - lam[j]) for j in range(n) if j != k)
                    if gap > 1e-9 * gn:
                        d = Q[:, k] if Q[:, k] @ theta[:, k] >= 0 else -Q[:, k]
                        ev = max(ev, np.linalg.norm(d - theta[:, k]) * gap / (EPS * gn))
            print(f"{name:>10}  {n:>2}  {el:12.2f}  {ev:15.2f}  {orth:9.1e}  {lap:12.2f}")
    print("\nh-basis pitches: worst |dh| / (ε cond), cond = ‖g0‖/λmin(g) (1 + λmax/max(min gap of g, λmin))")
    print(f"{'family':>10}  {'n':>2}  {'kernel':>8}  {'scipy eigh(a, b)':>16}")
    for n in (2, 3):
        for name in ["random", "gap1e-4", "graded", "scaled"]:
            rng = np.random.default_rng([3, n, len(name)])
            Js = family(name, rng, 30, n)
            res = (K.h_basis_3dof if n == 3 else K.h_basis_2dof)(Js, backend=backend)
            wk = ws = 0.0
            for i, J in enumerate(Js):
                p, _ = reference_h(J)
                cond = pencil_condition(J)
                wk = max(wk, np.abs(res.pitches[i] - p).max() / (EPS * cond))
                g = J[:3].T @ J[:3]
                g0 = J[:3].T @ J[3:] + J[3:].T @ J[:3]
                sp = scipy.linalg.eigh(g0, g, eigvals_only=True)[::-1] / 2
                ws = max(ws, np.abs(sp - p).max() / (EPS * cond))
            print(f"{name:>10}  {n:>2}  {wk:8.2f}  {ws:16.2f}")


_COLD_SINGULAR = """
import sys, time, numpy as np
t = time.perf_counter()
from screwsym_runtime import compiled, h_singular, runtime
J = np.random.default_rng(0).standard_normal((64, 6, 3))
J[:, :3, 2] = 0.0
J[0, 3:, 2] = np.cross(J[0, :3, 0], J[0, :3, 1])  # an uncoupled translation: the scalar route's row
bufs, _ = compiled.h_buffers(None, (64,), 64, 3)
t1, c1 = time.perf_counter(), time.process_time()
h_singular.compiled_rows(J, np.arange(64), runtime.resolve_rtol(None, 3), np.zeros((1, 2)), bufs)
print(time.perf_counter() - t1, time.process_time() - c1)
"""


def singular_g(N=50_000, repeat=3):
    """The h-basis on rows whose g is singular (a pure-translation column, as every 3-RPS
    configuration has) against generic rows, both backends, in the same run: the numba backend's
    degenerate rows take the compiled route (``screwsym_runtime.h_singular``), the NumPy
    backend's the policy's batched NumPy route (``runtime.h_rows``). Then the compiled route's
    cold first call (a new process, an empty cache: its compile alone)."""
    rng = np.random.default_rng(7)
    J = rng.standard_normal((N, 6, 3))
    S = J.copy()
    S[:, :3, 2] = 0.0  # a pure translation: g singular, an infinite pitch pair
    # the same rows in random joint bases (J·A): Jω's null vector along no column
    M = np.einsum("kij,kjl->kil", S, rng.standard_normal((N, 3, 3)))
    print(f"\nh-basis 3-DOF on singular-g rows (a pure-translation column) vs generic rows, N = {N:,} ({_load()})")
    for backend in ("numba", "numpy"):
        run = functools.partial(K.h_basis_3dof, backend=backend)
        run(J[:8192]), run(S[:8192]), run(M[:8192])
        tg, ts, tm = [], [], []
        for _ in range(repeat):  # interleaved rounds: a load change hits both alike
            tg.append(_timed(run, J))
            ts.append(_timed(run, S))
            tm.append(_timed(run, M))
        tg, ts, tm = min(tg), min(ts), min(tm)
        print(
            f"  {backend:<6} generic {tg / N * 1e9:9.1f} ns/row   singular g {ts / N * 1e9:9.1f} ns/row "
            f"(ratio {ts / tg:4.1f}), mixed by J·A {tm / N * 1e9:9.1f} ns/row (ratio {tm / tg:4.1f})"
            + ("   (target <= 2)" if backend == "numba" else "")
        )
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        cmd = [sys.executable, "-c", _COLD_SINGULAR]
        cold, cold_cpu = map(
            float, subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout.split()
        )
        warm, _ = map(float, subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout.split())
    print(
        f"  compiled route's first call in a new process: {cold:.1f} s cold (empty cache; {cold_cpu:.1f} CPU s), "
        f"{warm:.2f} s cached"
    )
    print(f"  ({_load()} at the end)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scipy-rows", type=int, default=10_000)
    ap.add_argument("--no-accuracy", action="store_true")
    ap.add_argument("--cold-only", action="store_true", help="only the first calls of every kernel")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: every core)")
    args = ap.parse_args(argv)
    if args.cold_only:
        cold_first_calls()
        return
    speed(args.n, args.repeat, args.scipy_rows, args.threads)
    cold_first_calls()
    memory(args.n)
    singular_g()
    if not args.no_accuracy:
        for backend in ("numpy", "numba"):
            accuracy(backend)


if __name__ == "__main__":
    main()
