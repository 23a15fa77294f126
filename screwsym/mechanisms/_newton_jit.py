"""A compiled (numba) batched Newton solve of η(θ, φ) = 0, built per mechanism from its SymPy
loop equations: η and Jηφ printed as scalar code by the generator's CSE path and printers
(:func:`screwsym.codegen.functions.scalar_source`, the same CSE as the NumPy evaluation's), one
compiled loop over the batch.

Used by :meth:`ClosedLoopMechanism.solve_passive_batch` when numba is installed; the same
iteration as :meth:`ClosedLoopMechanism.solve_passive` (residual test, ``cond(Jηφ) > 1e14``,
steps damped to 0.5 rad, the step limit), point by point.

The iteration is plain Python in :mod:`.newton_loop`; the module written here is the printed
equations and that source, once per set of loop equations, into a file in the cache folder
(``$SCREWSYM_CACHE_DIR``, else ``$XDG_CACHE_HOME/screwsym`` or ``~/.cache/screwsym``; a
temporary folder when that is not writable), named by the hash of its text, and compiled with
``numba.njit(cache=True)``: the compilation (~10 s, most of it numba's ``linalg``) is paid once
per machine, not once per process.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
from pathlib import Path

from . import newton_loop

__all__ = ["available", "build"]


def available() -> bool:
    """Whether numba can be imported."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def _algorithm() -> str:
    """The iteration's source (:mod:`.newton_loop`), each compiled function under
    ``numba.njit(cache=True)``: the plain Python the generated module is made of."""
    parts = []
    for name, compiled in newton_loop.FUNCTIONS:
        src = inspect.getsource(getattr(newton_loop, name))
        parts.append(("@numba.njit(cache=True)\n" if compiled else "") + src)
    return "\n\n" + "\n\n".join(parts)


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


def module_source(code) -> str:
    """The text of the module: ``_ev`` and ``newton`` for the loop equations printed in ``code``
    (:func:`screwsym.codegen.functions.loop_code` of ``[η, Jηθ, Jηφ, Jω, Jv]``)."""
    import numba

    from ..codegen.functions import scalar_source

    ev, exponents = scalar_source(code, {0: "e", 2: "J"})
    m = code.shapes[0][0]
    return (
        f"# screwsym: the compiled passive solve of one mechanism (numba {numba.__version__}); generated, do not edit\n"
        "import math\n\nimport numba\nimport numpy as np\n\n"
        f"M = {m}\nP = np.array({[float(x) for x in exponents] + [0.0]!r})\n\n\n"
        "@numba.njit(cache=True)\n" + ev + _algorithm()
    )


def build(code):
    """The compiled ``newton(theta, phi, tol, max_iter, stall) -> (phi, converged, iterations,
    residual, reason)`` for the loop equations printed in ``code`` (:func:`module_source`;
    ``stall`` ≤ 0: off)."""
    src = module_source(code)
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
