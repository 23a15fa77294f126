"""numba's on-disk cache across processes: every compiled kernel's first call in a process runs
under a machine-wide flock in numba's cache folder (screwsym_runtime.compiled.first_call), so
processes starting together do not write the same cache files at once. The lock logic, that the
kernels' call path takes it, and two processes compiling one kernel at once on a fresh
NUMBA_CACHE_DIR, both (and a third, loading their cache) with the NumPy kernel's results."""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
numba = pytest.importorskip("numba")
C = pytest.importorskip("screwsym_runtime.compiled")


def _held(path) -> bool:
    """Whether another open file description holds an flock on ``path``."""
    import fcntl

    with open(path, "a") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(fh, fcntl.LOCK_UN)
        return False


def test_first_call_holds_the_lock_in_the_cache_folder_once_per_function(tmp_path, monkeypatch):
    pytest.importorskip("fcntl")
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "cache"))
    lock = tmp_path / "cache" / "screwsym_kernels.lock"
    assert C._lock_path() == str(lock)
    seen = []

    def f(x):
        seen.append(_held(lock))
        return 2 * x

    def g(x):
        seen.append(_held(lock))
        return x + 1

    assert (C.first_call(f, 3), C.first_call(f, 4), C.first_call(g, 1), C.first_call(g, 1)) == (6, 8, 2, 2)
    assert seen == [True, False, True, False]  # locked at each function's first call only
    assert lock.exists() and not _held(lock)

    # a failing first call releases the lock and is not counted as done
    def h():
        seen.append(_held(lock))
        raise ValueError("boom")

    for _ in range(2):
        with pytest.raises(ValueError, match="boom"):
            C.first_call(h)
    assert seen[-2:] == [True, True] and not _held(lock)
    # a folder that cannot be created: no lock, the call still runs
    blocker = tmp_path / "file"
    blocker.write_text("")
    with C.cache_lock(str(blocker / "sub" / "x.lock")):
        pass


def _record_locks(monkeypatch):
    """A list of the paths of the cache locks taken from now on (the lock replaced by a recorder),
    every dispatcher counted as not yet called in this process."""
    entered = []

    @contextlib.contextmanager
    def recording(path):
        entered.append(path)
        yield

    monkeypatch.setattr(C, "cache_lock", recording)
    monkeypatch.setattr(C, "_CALLED", set())
    return entered


def test_the_kernels_take_the_lock_at_each_drivers_first_call(monkeypatch):
    K = pytest.importorskip("screwsym_kernels")
    entered = _record_locks(monkeypatch)
    J = np.random.default_rng(1).standard_normal((7, 6, 2))
    a = K.omega_basis_2dof(J, backend="numba")
    b = K.omega_basis_2dof(J, backend="numba")
    assert entered == [C._lock_path()]  # the serial driver, once
    big = np.random.default_rng(2).standard_normal((C.PARALLEL_MIN, 6, 2))
    K.omega_basis_2dof(big, backend="numba")
    assert len(entered) == 1  # a large batch: the same driver on threads, no first call of its own
    assert np.array_equal(a.kinds, b.kinds)
    # a large batch first: its first chunk under the lock, then the threads
    monkeypatch.setattr(C, "_CALLED", set())
    monkeypatch.setattr(C._threads, "thread_count", lambda: 2)
    K.omega_basis_2dof(big, backend="numba")
    assert len(entered) == 2


def test_each_n_dof_kernel_takes_the_lock_at_its_first_call(monkeypatch):
    """The n-DOF kernels share one driver dispatcher (compiled once per n): each n's first call
    takes the lock, as a dispatcher of its own would."""
    K = pytest.importorskip("screwsym_kernels")
    entered = _record_locks(monkeypatch)
    for n in (4, 4, 5, 6, 5):
        K.omega_basis_ndof(np.random.default_rng(n).standard_normal((3, 6, n)), backend="numba")
    assert entered == [C._lock_path()] * 3


_CHILD = """
import json, sys
import numpy as np
import screwsym_kernels as K
J = np.random.default_rng(5).standard_normal((64, 6, 2))
J[:8, :, 1] = 2.5 * J[:8, :, 0]  # degenerate rows: a self-motion each
r = K.omega_basis_2dof(J, backend="numba")
print(json.dumps({"kinds": r.kinds.tolist(), "eigenvalues": r.eigenvalues.tolist()}))
"""


def test_two_processes_compiling_a_kernel_at_once_on_a_fresh_cache_both_compute_it(tmp_path):
    """Both start together on an empty NUMBA_CACHE_DIR (one compiles and writes the cache under
    the lock, the other waits and loads it); then a third loads the cache. All three: the NumPy
    kernel's kinds, the eigenvalues to 1e-12 relative."""
    K = pytest.importorskip("screwsym_kernels")
    cache = tmp_path / "numba-cache"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(ROOT / "generated"), env.get("PYTHONPATH", "")])

    def start():
        return subprocess.Popen([sys.executable, "-c", _CHILD], cwd=ROOT, env=env, stdout=subprocess.PIPE, text=True)

    procs = [start(), start()]
    outs = [p.communicate(timeout=300)[0] for p in procs]
    outs.append(
        subprocess.run([sys.executable, "-c", _CHILD], cwd=ROOT, env=env, capture_output=True, text=True).stdout
    )
    J = np.random.default_rng(5).standard_normal((64, 6, 2))
    J[:8, :, 1] = 2.5 * J[:8, :, 0]
    ref = K.omega_basis_2dof(J, backend="numpy")
    assert (ref.kinds == K.KIND_SELF_MOTION).any()
    for out in outs:
        got = json.loads(out.strip().splitlines()[-1])
        assert np.array_equal(np.array(got["kinds"]), ref.kinds)
        lam = np.array(got["eigenvalues"])
        assert np.abs(lam - ref.eigenvalues).max() <= 1e-12 * np.abs(ref.eigenvalues).max()
    assert (cache / "screwsym_kernels.lock").exists()
    assert list(cache.rglob("*.nbi")) and list(cache.rglob("*.nbc"))


_ORDER = """
import json, sys
import numpy as np
import screwsym_kernels as K
out = {}
for n in json.loads(sys.argv[1]):
    J = np.random.default_rng(n).standard_normal((300, 6, n))
    J[::7, :3, -1] = 0.0  # some translation rows (the per-row route) beside the closed forms
    a = K.omega_basis_ndof(J, backend="numba")
    b = K.omega_basis_ndof(J, backend="numpy")
    out[n] = [
        bool(np.array_equal(a.kinds, b.kinds)),
        float(np.abs(a.eigenvalues - b.eigenvalues).max() / np.abs(b.eigenvalues).max()),
        float(np.abs(a.joint_rates - b.joint_rates).max()),
    ]
# the serial drivers came from the disk cache: loaded, none compiled here
from screwsym_runtime import omega_ndof_numba, omega_numba
drivers = (omega_numba._serial_2dof, omega_numba._serial_3dof, omega_ndof_numba._serial)
out["cache"] = [sum(sum(d.stats.cache_hits.values()) for d in drivers),
                sum(sum(d.stats.cache_misses.values()) for d in drivers)]
print(json.dumps(out))
"""


@pytest.mark.parametrize("order", [[2, 3, 4, 5, 6], [6, 5, 4, 3, 2], [4, 2, 6, 3, 5], [5, 3, 6, 2, 4]])
def test_each_kernel_in_a_fresh_process_from_the_warm_cache_in_any_order(order):
    """Each n-DOF kernel (n = 2…6) called in a new process that loads numba's warm cache, in
    several orders: the same kinds as the NumPy backend, values to a few ε (the cache once gave
    eigenvalues of 1e247), and every serial driver loaded from the cache (none compiled)."""
    for n in order:  # warm the cache in this process first (a no-op when the suite already has)
        import screwsym_kernels as K

        K.omega_basis_ndof(np.zeros((1, 6, n)) + np.eye(6)[:, :n], backend="numba")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "generated")]))
    res = subprocess.run(
        [sys.executable, "-c", _ORDER, json.dumps(order)], env=env, capture_output=True, text=True, timeout=600
    )
    assert res.returncode == 0, res.stderr[-2000:]
    got = json.loads(res.stdout.strip().splitlines()[-1])
    for n in order:
        same_kinds, dlam, dtheta = got[str(n)]
        assert same_kinds, n
        assert dlam < 1e-13 and dtheta < 1e-9, (n, dlam, dtheta)
    assert got["cache"] == [len(order), 0]  # one driver per n loaded from the cache, none compiled
