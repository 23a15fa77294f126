"""Compiled batches on several threads (``compiled.run_rows``, ``screwsym_runtime.threads``).

A batch of ``PARALLEL_MIN`` rows or more runs the serial driver on chunks, on this thread and the
pool's: each kernel's threaded batch must equal the same batch on one thread (bit for bit: a
row's result does not depend on the chunk it is in) and agree row by row with the NumPy backend
(independent code: the same kinds and flags, the same values to rounding), with a per-row
reference and into ``out=``, from several user threads at once, and after a fork; an error in a
chunk is raised.
"""

from __future__ import annotations

import multiprocessing
import threading

import numpy as np
import pytest

K = pytest.importorskip("screwsym_kernels")
pytest.importorskip("numba")

from screwsym_runtime import compiled, threads  # noqa: E402

KERNELS = {
    "omega_basis_2dof": 2,
    "omega_basis_3dof": 3,
    "h_basis_2dof": 2,
    "h_basis_3dof": 3,
    "omega_basis_4dof": 4,
    "omega_basis_5dof": 5,
    "omega_basis_6dof": 6,
}
#: Rows per batch: above the threshold, not a multiple of a chunk (the last chunk is short).
N = compiled.PARALLEL_MIN + 1000


@pytest.fixture
def four_threads(monkeypatch):
    """Batches on 4 threads whatever the machine (the pool has at least one helper), and a record
    of the chunk counts handed out."""
    chunks = []
    inner = threads.run_chunks

    def spy(work, count, n):
        chunks.append(count)
        return inner(work, count, n)

    monkeypatch.setattr(threads, "thread_count", lambda: 4)
    monkeypatch.setattr(threads, "run_chunks", spy)
    return chunks


def _batch(n, seed):
    """Random rows, every 7th with a pure-translation column (Jω column zero: g singular, the
    rows the compiled closed forms hand to the per-row routes) and every 251st with a repeated
    column (rank-deficient J: a self-motion, which the NumPy route takes one row at a time)."""
    rng = np.random.default_rng([seed, n])
    J = rng.standard_normal((N, 6, n)) * np.exp2(rng.integers(-20, 20, (N, 1, 1)))
    J[::7, :3, 0] = 0.0
    J[::251, :, n - 1] = J[::251, :, 0]
    return J


def _agree(name, J, a, b):
    """The NumPy backend's result ``a`` and the compiled one ``b`` on ``J``: equal kinds and flags,
    the same infinities and NaNs, finite values equal to rounding (1e-9 of each row's largest
    magnitude of the field; an ω-basis pitch ``λ0/(2λ)`` with its condition ``max|J|²/λ``)."""
    s2 = np.abs(J).reshape(len(J), -1).max(axis=1) ** 2
    for field, x, y in zip(a._fields, a, b, strict=True):
        if x.dtype.kind != "f":
            assert np.array_equal(x, y), (name, field)
            continue
        fin = np.isfinite(x)
        assert np.array_equal(fin, np.isfinite(y)), (name, field)
        assert np.array_equal(x[~fin], y[~fin], equal_nan=True), (name, field)
        d = np.abs(np.where(fin, x, 0.0) - np.where(fin, y, 0.0))
        if field == "pitches" and "eigenvalues" in a._fields:
            with np.errstate(over="ignore"):  # (λ = 0: an unbounded condition)
                cond = s2[:, None] / np.maximum(np.abs(a.eigenvalues), 1e-300)
            assert (d <= 1e-12 * (1.0 + np.abs(np.where(fin, x, 0.0))) * cond).all(), (name, field)
            continue
        scale = np.abs(np.where(fin, x, 0.0)).reshape(len(x), -1).max(axis=1)
        assert (d.reshape(len(x), -1).max(axis=1) <= 1e-9 * scale).all(), (name, field)


@pytest.mark.parametrize("name", list(KERNELS))
def test_a_threaded_batch_equals_the_batch_on_one_thread(name, four_threads, monkeypatch):
    """The threaded batch (several chunks; with a per-row reference too) equals the same batch in
    one call on one thread bit for bit, agrees with the NumPy backend row by row, and is the
    same again into ``out=``."""
    n = KERNELS[name]
    f = getattr(K, name)
    J = _batch(n, 1)
    ref = np.abs(np.random.default_rng(2).standard_normal((N, 2))) * np.abs(J).max(axis=(1, 2))[:, None]
    ref[::3] = 0.0
    for reference in (None, ref):
        four_threads.clear()
        got = f(J, reference=reference, backend="numba")
        assert four_threads and four_threads[0] >= 4  # the batch ran in chunks on the threads
        with monkeypatch.context() as m:
            m.setattr(threads, "thread_count", lambda: 1)
            single = f(J, reference=reference, backend="numba")
        for field, x, y in zip(got._fields, got, single, strict=True):
            assert np.array_equal(x, y, equal_nan=True), (name, field, reference is None)
        _agree(name, J, f(J, reference=reference, backend="numpy"), got)
        out = type(got)(*(np.full_like(a, 7) for a in got))
        four_threads.clear()
        again = f(J, reference=reference, backend="numba", out=out)
        assert again is out and four_threads
        for x, y in zip(got, out, strict=True):
            assert np.array_equal(x, y, equal_nan=True)


def test_the_singular_g_route_threaded(four_threads):
    """``h_singular.compiled_rows`` on more than ``PARALLEL_MIN`` rows (every row a pure
    translation column) runs in chunks and writes what the rows give one at a time."""
    from screwsym_runtime import h_singular, runtime

    J = _batch(3, 3)
    J[:, :3, 1] = 0.0  # every row: g singular
    rtol = runtime.resolve_rtol(None, 3)
    ref = compiled.reference_array(None, (N,), N)
    bufs, _ = compiled.h_buffers(None, (N,), N, 3)
    left = h_singular.compiled_rows(J, np.arange(N), rtol, ref, bufs)
    assert four_threads and four_threads[0] >= 4
    assert (left == 0).mean() > 0.8  # decided here (the rest: the NumPy route's)
    for k in range(0, N, 97):
        one, _ = compiled.h_buffers(None, (1,), 1, 3)
        code = h_singular.compiled_rows(J[k : k + 1], np.zeros(1, np.int64), rtol, ref, one)
        assert code[0] == left[k]
        if code[0] == 0:
            for x, y in zip(one, bufs, strict=True):
                assert np.array_equal(x[0], y[k], equal_nan=True)


def test_kernels_called_from_four_user_threads_at_once(four_threads):
    """Four threads calling kernels at once share the pool: each gets its own batch's result."""
    names = ["omega_basis_3dof", "h_basis_3dof", "omega_basis_6dof", "omega_basis_2dof"]
    batches = [_batch(KERNELS[m], 10 + i) for i, m in enumerate(names)]
    want = [getattr(K, m)(J, backend="numba") for m, J in zip(names, batches, strict=True)]
    got = [None] * len(names)
    start = threading.Barrier(len(names))

    def call(i):
        start.wait()
        for _ in range(3):
            got[i] = getattr(K, names[i])(batches[i], backend="numba")

    ts = [threading.Thread(target=call, args=(i,)) for i in range(len(names))]
    for t in ts:
        t.start()
    for t in ts:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in ts)
    for m, a, b in zip(names, want, got, strict=True):
        for x, y in zip(a, b, strict=True):
            assert np.array_equal(x, y, equal_nan=True), m


def _child(J, q):
    q.put(K.omega_basis_3dof(J, backend="numba").eigenvalues)


def test_a_forked_child_runs_threaded_batches(four_threads):
    """A child forked after the pool ran makes its own pool (the parent's threads are not there)."""
    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("no fork")
    J = _batch(3, 4)
    want = K.omega_basis_3dof(J, backend="numba").eigenvalues  # the pool exists now
    ctx = multiprocessing.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=_child, args=(J, q))
    p.start()
    got = q.get(timeout=120)
    p.join(timeout=60)
    assert p.exitcode == 0
    assert np.array_equal(got, want)


def test_an_error_in_a_chunk_is_raised_not_hung():
    """``run_chunks``: an exception in any chunk (on a helper or on the caller) stops the hand-out
    and is raised once the chunks under way have ended; the others ran or never started."""
    done = []

    def work(j):
        if j == 5:
            raise ValueError("chunk 5")
        done.append(j)
        return j

    with pytest.raises(ValueError, match="chunk 5"):
        threads.run_chunks(work, 40, 3)
    assert 5 not in done and len(done) < 40
    assert threads.run_chunks(lambda j: j * j, 9, 3) == [j * j for j in range(9)]


def test_run_rows_cuts_the_per_row_arguments(four_threads, monkeypatch):
    """``run_rows`` hands the driver C-contiguous views of the arrays with N rows (a one-row array
    and scalars whole), fresh ``scratch`` per chunk, returns the largest value; below
    ``PARALLEL_MIN`` rows or on one thread, one call on everything."""
    monkeypatch.setattr(compiled, "_CALLED", set())
    seen = []
    lock = threading.Lock()

    def driver(x, one, r, y, work):
        assert x.flags.c_contiguous and y.flags.c_contiguous and one.shape == (1, 2) and r == 0.5
        y[:] = 2 * x
        with lock:
            seen.append((len(x), work))  # (kept alive: distinct ids)
        return int(x[-1] % 7)

    x = np.arange(N, dtype=np.int64)
    y = np.zeros(N, np.int64)
    assert compiled.run_rows(driver, N, x, np.zeros((1, 2)), 0.5, y, scratch=lambda: (object(),)) == 6
    assert np.array_equal(y, 2 * x)
    assert sum(s for s, _ in seen) == N and len(seen) == four_threads[0] + 1  # (the first chunk: first_call)
    assert len({id(w) for _, w in seen}) == len(seen)
    seen.clear()
    y[:] = 0
    small = compiled.PARALLEL_MIN - 1
    assert compiled.run_rows(driver, small, x[:small], np.zeros((1, 2)), 0.5, y[:small], scratch=lambda: (0,)) == int(
        (small - 1) % 7
    )
    assert [s for s, _ in seen] == [small] and np.array_equal(y[:small], 2 * x[:small])


def test_the_thread_count_follows_numba(monkeypatch):
    """``thread_count``: ``numba.get_num_threads()`` (what ``numba.set_num_threads`` set in this
    thread); one thread: the batch is one call."""
    import numba

    old = numba.get_num_threads()  # (launches the layer)
    try:
        numba.set_num_threads(1)
        assert threads.thread_count() == 1
        calls = []
        monkeypatch.setattr(threads, "run_chunks", lambda *a: calls.append(a))
        J = _batch(2, 5)
        a = K.omega_basis_2dof(J, backend="numba")
        assert not calls
    finally:
        numba.set_num_threads(old)
    monkeypatch.undo()
    assert threads.thread_count() == old
    b = K.omega_basis_2dof(J, backend="numba")
    assert np.array_equal(a.eigenvalues, b.eigenvalues)
