"""The threads a compiled batch runs on: one pool per process, its size, and the hand-out of chunks.

The compiled batch drivers release the GIL (``compiled.jit`` compiles them ``nogil``), so Python
threads run them side by side on chunks of a batch (``compiled.run_rows``): no numba ``prange``
driver, whose compile (the parfor pipeline, then LLVM optimising the whole serial driver again)
cost more than the serial driver's own. The calling thread works too: it and ``threads - 1``
helpers from the pool take the next chunk as they come free (dynamic scheduling: a core slowed by
other work takes fewer).

The pool is created at the first parallel batch (one thread per helper, at most
``NUMBA_NUM_THREADS - 1``) and shared by every thread of the process: callers in several threads
at once queue their helpers on it, and each caller works through its own chunks whether or not
its helpers have started (a helper that starts late finds none left; one that has not started
when the chunks run out is cancelled). A forked child starts with no pool (the parent's threads
do not exist there) and makes its own.
"""

import os
import threading
from concurrent.futures import ThreadPoolExecutor, wait

import numba

__all__ = ["thread_count", "run_chunks"]

_pool = None
_pool_lock = threading.Lock()


def thread_count():
    """The threads a batch may use: numba's (``numba.get_num_threads()``: ``NUMBA_NUM_THREADS``,
    or what ``numba.set_num_threads`` set in this thread). Its first call in a process launches
    numba's threading layer (about 0.1 s, once; only for a batch of ``PARALLEL_MIN`` rows or more)."""
    return numba.get_num_threads()


def _helpers():
    """The process's pool (created at the first call)."""
    global _pool
    with _pool_lock:
        if _pool is None:
            size = max(1, numba.config.NUMBA_NUM_THREADS - 1)
            _pool = ThreadPoolExecutor(size, thread_name_prefix="screwsym-rows")
        return _pool


def _forget_pool():
    """In a forked child: the parent's pool threads are not there; the next batch makes a pool."""
    global _pool, _pool_lock
    _pool = None
    _pool_lock = threading.Lock()


os.register_at_fork(after_in_child=_forget_pool)


def run_chunks(work, count, threads):
    """``[work(j) for j in range(count)]``, the calls on ``threads`` threads at once (this one and
    ``threads - 1`` helpers from the pool), each thread taking the next ``j`` as it comes free.

    An exception in any call stops the hand-out; it is raised here once every call under way has
    returned (no call is left running, none waits forever)."""
    results = [None] * count
    nxt = iter(range(count))
    lock = threading.Lock()
    failed = []

    def loop():
        while not failed:
            with lock:
                j = next(nxt, None)
            if j is None:
                return
            try:
                results[j] = work(j)
            except BaseException:
                failed.append(True)
                raise

    helpers = []
    try:
        pool = _helpers()
        for _ in range(min(threads, count) - 1):
            helpers.append(pool.submit(loop))
    except RuntimeError:  # the interpreter is shutting down: no new threads; this one does it all
        pass
    try:
        loop()
    finally:
        for f in helpers:
            f.cancel()  # not started: nothing left for it
        wait(helpers)
    for f in helpers:
        if not f.cancelled():
            f.result()  # a helper's exception
    return results
