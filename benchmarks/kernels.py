"""`make bench`: the generated kernels against the NumPy/LAPACK and SciPy routes, side by side.

Prints the median wall time of each route on N = 10⁴, 10⁵, 10⁶ configurations of random 3-DOF
dual Jacobians and the ratios, then the measured accuracy of each kernel against mpmath
(50 digits) over the seeded families, in multiples of ε. Not a test: nothing here fails.

    python -m benchmarks.kernels [--sizes 10000 100000 1000000] [--repeat 5] [--scipy-max 100000]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import scipy.linalg
import screwsym_kernels as K


def lapack_omega(J):
    """The route a NumPy user would write: eigh on the stacked g, then dual parts and twists."""
    Jw, Jv = J[:, :3, :], J[:, 3:, :]
    g = np.einsum("kai,kaj->kij", Jw, Jw)
    g0 = np.einsum("kai,kaj->kij", Jw, Jv)
    g0 = g0 + g0.transpose(0, 2, 1)
    w, Q = np.linalg.eigh(g)
    w, Q = w[:, ::-1], Q[:, :, ::-1]
    lam0 = np.einsum("kic,kij,kjc->kc", Q, g0, Q)
    twists = J @ Q
    return w, lam0, lam0 / (2 * w), Q, twists


def lapack_omega6(J):
    """The NumPy route for a 6-DOF arm: eigh on the 6 × 6 g, then dual parts and twists."""
    return lapack_omega(J)


def cholesky_h(J):
    """Batched NumPy route for the pencil: Cholesky of g, C = L⁻¹g0L⁻ᵀ, eigh, back-substitute."""
    Jw, Jv = J[:, :3, :], J[:, 3:, :]
    g = np.einsum("kai,kaj->kij", Jw, Jw)
    g0 = np.einsum("kai,kaj->kij", Jw, Jv)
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


def median_time(f, x, repeat):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f(x)
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def peak_memory(f, x):
    """Peak bytes NumPy allocates while ``f(x)`` runs (tracemalloc sees NumPy's allocations)."""
    import tracemalloc

    tracemalloc.start()
    tracemalloc.reset_peak()
    f(x)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def memory(N):
    J = np.random.default_rng(0).standard_normal((N, 6, 3))
    print(f"\npeak memory at N = {N} (MB; the input itself is {J.nbytes / 1e6:.0f} MB)")
    rows = [
        ("omega kernel", K.omega_basis_3dof),
        ("LAPACK omega route", lapack_omega),
        ("h kernel", K.h_basis_3dof),
        ("Cholesky+eigh route", cholesky_h),
    ]
    for name, f in rows:
        print(f"  {name:<20} {peak_memory(f, J) / 1e6:9.1f}")


def speed(sizes, repeat, scipy_max):
    rng = np.random.default_rng(0)
    print("speed: median seconds over", repeat, "runs (random 3-DOF Jacobians, float64)")
    hdr = f"{'N':>9}  {'omega kernel':>12}  {'LAPACK eigh':>12}  {'ratio':>6}  {'h kernel':>10}  "
    hdr += f"{'Cholesky+eigh':>13}  {'ratio':>6}  {'scipy loop':>10}  {'ratio':>7}"
    print(hdr)
    for N in sizes:
        J = rng.standard_normal((N, 6, 3))
        rep = repeat if N <= 100_000 else max(3, repeat // 2)
        K.omega_basis_3dof(J[:100])
        t_ok = median_time(K.omega_basis_3dof, J, rep)
        t_ol = median_time(lapack_omega, J, rep)
        t_hk = median_time(K.h_basis_3dof, J, rep)
        t_hc = median_time(cholesky_h, J, rep)
        if N <= scipy_max:
            t_hs = median_time(scipy_loop_h, J, 1)
            s_txt = f"{t_hs:10.3f}  {t_hs / t_hk:7.1f}"
        else:
            # the loop is linear in N: measured on scipy_max rows and scaled
            t_hs = median_time(scipy_loop_h, J[:scipy_max], 1) * N / scipy_max
            s_txt = f"{t_hs:9.2f}*  {t_hs / t_hk:7.1f}"
        print(
            f"{N:>9}  {t_ok:12.4f}  {t_ol:12.4f}  {t_ol / t_ok:6.2f}  {t_hk:10.4f}  {t_hc:13.4f}  "
            f"{t_hc / t_hk:6.2f}  {s_txt}"
        )
    print("(* scipy loop measured on", scipy_max, "rows and scaled linearly)")
    print("\n6-DOF ω-basis (residual cubic: a 3 × 3 eigenproblem + QR of the null space) vs eigh of the 6 × 6 g")
    print(f"{'N':>9}  {'6-DOF kernel':>12}  {'LAPACK eigh':>12}  {'ratio':>6}")
    for N in sizes:
        J6 = rng.standard_normal((N, 6, 6))
        rep = repeat if N <= 100_000 else max(3, repeat // 2)
        K.omega_basis_6dof(J6[:100])
        t_k = median_time(K.omega_basis_6dof, J6, rep)
        t_l = median_time(lapack_omega6, J6, rep)
        print(f"{N:>9}  {t_k:12.4f}  {t_l:12.4f}  {t_l / t_k:6.2f}")
    print("targets: omega ratio >= 3 at 1e6; h vs Cholesky+eigh >= 2; h vs scipy loop >= 10")


def accuracy():
    from screwsym.reference import EPS, reference_h, reference_omega
    from tests.kernel_reference import family, pencil_condition

    print("\naccuracy against mpmath (50 digits) on the same doubles, worst over 40 seeded cases")
    print(f"{'family':>10}  {'n':>2}  {'|dλ|/(ε‖g‖)':>12}  {'|dθ|gap/(ε‖g‖)':>15}  {'orth':>9}  {'LAPACK |dλ|':>12}")
    for n in (2, 3):
        for name in ["random", "gap1e-4", "gap1e-8", "gap1e-12", "triple", "graded", "rank", "scaled"]:
            rng = np.random.default_rng([7, n, len(name)])
            Js = family(name, rng, 40, n)
            res = (K.omega_basis_3dof if n == 3 else K.omega_basis_2dof)(Js)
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
            res = (K.h_basis_3dof if n == 3 else K.h_basis_2dof)(Js)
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scipy-max", type=int, default=100_000)
    ap.add_argument("--no-accuracy", action="store_true")
    args = ap.parse_args(argv)
    speed(args.sizes, args.repeat, args.scipy_max)
    memory(max(args.sizes))
    if not args.no_accuracy:
        accuracy()


if __name__ == "__main__":
    main()
