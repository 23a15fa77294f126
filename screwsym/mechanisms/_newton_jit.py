"""A compiled (numba) batched Newton solve of η(θ, φ) = 0, built per mechanism from its SymPy
loop equations: η and Jηφ printed as scalar code by the generator's CSE path and printers
(:func:`screwsym.codegen.functions.scalar_source`, the same CSE as the NumPy evaluation's), one
compiled loop over the batch.

Used by :meth:`ClosedLoopMechanism.solve_passive_batch` when numba is installed; the same
iteration as :meth:`ClosedLoopMechanism.solve_passive` (residual test, ``cond(Jηφ) > 1e14``,
steps damped to 0.5 rad, the step limit), point by point.

The code is written once per set of loop equations into a module file in the cache folder
(``$SCREWSYM_CACHE_DIR``, else ``$XDG_CACHE_HOME/screwsym`` or ``~/.cache/screwsym``; a
temporary folder when that is not writable), named by the hash of its text, and compiled with
``numba.njit(cache=True)``: the compilation (~10 s, most of it numba's ``linalg``) is paid once
per machine, not once per process.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
from pathlib import Path

__all__ = ["available", "build"]


def available() -> bool:
    """Whether numba can be imported."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


_NEWTON = """

@numba.njit(cache=True)
def _surely_regular(J, A):
    # cond2(J) = s1 / sm <= |J|_F^m / |det J| (sm = |det| / (s1 ... s_(m-1)) >= |det| / s1^(m-1));
    # det by Gaussian elimination with partial pivoting in the scratch A. True only when that
    # bound is below 1e12, far from the singularity test's 1e14 even with the rounding of det;
    # otherwise (or on a zero pivot, an overflow) the SVD decides, as in the per-point solve.
    m = J.shape[0]
    fro = 0.0
    for i in range(m):
        for j in range(m):
            A[i, j] = J[i, j]
            fro += J[i, j] * J[i, j]
    det = 1.0
    for c in range(m):
        p = c
        big = abs(A[c, c])
        for r in range(c + 1, m):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                p = r
        if big == 0.0:
            return False
        if p != c:
            for j in range(m):
                t = A[c, j]
                A[c, j] = A[p, j]
                A[p, j] = t
        det *= A[c, c]
        for r in range(c + 1, m):
            f = A[r, c] / A[c, c]
            for j in range(c, m):
                A[r, j] -= f * A[c, j]
    bound = math.sqrt(fro) ** m
    return math.isfinite(bound) and bound <= 1e12 * abs(det)


@numba.njit(cache=True)
def newton(theta, phi0, tol, max_iter, stall, P):
    # P is an argument, not the global: numba would fold a global's exponents into products
    N, n = theta.shape
    m = M
    phi = phi0.copy()
    converged = np.zeros(N, dtype=np.bool_)
    iterations = np.zeros(N, dtype=np.int64)
    residual = np.full(N, np.inf)
    reason = np.ones(N, dtype=np.int8)
    q = np.empty(n + m)
    e = np.empty(m)
    J = np.empty((m, m))
    A = np.empty((m, m))
    for k in range(N):
        for j in range(n):
            q[j] = theta[k, j]
        for j in range(m):
            q[n + j] = phi[k, j]
        best = np.inf
        since = 0
        for it in range(1, max_iter + 1):
            _ev(q, e, J, P)
            res = math.sqrt((e * e).sum())
            residual[k] = res
            iterations[k] = it - 1
            if res <= tol:
                converged[k] = True
                reason[k] = 0
                break
            if not (np.isfinite(e).all() and np.isfinite(J).all()):
                reason[k] = 3
                break
            if not _surely_regular(J, A):
                s = np.linalg.svd(J)[1]
                if s[m - 1] == 0.0 or s[0] / s[m - 1] > 1e14:
                    reason[k] = 2
                    break
            if stall > 0:
                if res < best:
                    best = res
                    since = 0
                else:
                    since += 1
                    if since >= stall:
                        reason[k] = 4
                        break
            step = np.linalg.solve(J, e)
            big = np.abs(step).max()
            if big > 0.5:
                step = step * (0.5 / big)
            for j in range(m):
                q[n + j] -= step[j]
            iterations[k] = it
            if not np.isfinite(q[n:]).all():
                reason[k] = 3
                break
        for j in range(m):
            phi[k, j] = q[n + j]
    return phi, converged, iterations, residual, reason


def solve(theta, phi0, tol, max_iter, stall):
    return newton(theta, phi0, tol, max_iter, stall, P)
"""


def _cache_dir() -> Path:
    env = os.environ.get("SCREWSYM_CACHE_DIR")
    base = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "screwsym"
    d = base / "newton"
    try:
        d.mkdir(parents=True, exist_ok=True)
        probe = d / f".probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        return d
    except OSError:
        return Path(tempfile.mkdtemp(prefix="screwsym-newton-"))


def module_source(variables, mats) -> str:
    """The text of the module: ``_ev`` and ``newton`` for these loop equations."""
    import numba

    from ..codegen.functions import scalar_source

    ev, exponents = scalar_source(variables, mats, {0: "e", 2: "J"})
    m = mats[0].shape[0]
    return (
        f"# screwsym: the compiled passive solve of one mechanism (numba {numba.__version__}); generated, do not edit\n"
        "import math\n\nimport numba\nimport numpy as np\n\n"
        f"M = {m}\nP = np.array({[float(x) for x in exponents] + [0.0]!r})\n\n\n"
        "@numba.njit(cache=True)\n" + ev + _NEWTON
    )


def build(variables, mats):
    """The compiled ``newton(theta, phi, tol, max_iter, stall) -> (phi, converged, iterations,
    residual, reason)`` for the loop equations ``mats = [η, Jηθ, Jηφ, Jω, Jv]`` (``stall`` ≤ 0:
    off)."""
    src = module_source(variables, mats)
    key = hashlib.sha256(src.encode()).hexdigest()[:20]
    name = f"screwsym_newton_{key}"
    if name in sys.modules:
        return sys.modules[name].solve
    path = _cache_dir() / f"{name}.py"
    if not path.exists() or path.read_text() != src:
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(src)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.solve = _first_locked(mod.solve, path.parent / "numba-cache.lock")
    sys.modules[name] = mod
    return mod.solve


def _first_locked(solve, lock):
    """``solve``, its first call in this process under an flock on ``lock`` (next to the module
    and numba's cache of it): processes starting together do not write the cache files at once
    (as the kernels' own first calls, ``screwsym_runtime.compiled.first_call``)."""
    from screwsym_runtime.compiled import cache_lock

    done = []

    def call(*args):
        if done:
            return solve(*args)
        with cache_lock(str(lock)):
            out = solve(*args)
        done.append(True)
        return out

    call.__doc__ = solve.__doc__
    return call
