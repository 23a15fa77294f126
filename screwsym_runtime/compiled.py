"""What the numba-compiled kernels share: the JIT settings, the on-disk cache, and the Python side
of a compiled call (input shape, result buffers, a large batch in chunks on several threads:
:func:`run_rows`, the per-row route for the rows the compiled closed form flags, the errors).

Hand-written (part of ``screwsym_runtime``, imported by the generated ``_compiled_*`` modules of
``screwsym_kernels``), and only when the numba backend is used (``backend=None`` picks numba
when it is importable): importing ``screwsym_kernels`` imports neither numba nor this module,
and nothing is compiled before the first call (numba's lazy dispatch).

The on-disk cache (:func:`cache_folder`) is keyed by the sources of everything compiled: numba
checks only the file of the function it loads (its modification time and size), not the
modules that function calls or inlines, so every function compiled with :data:`jit` is cached
in a folder named by a hash of all of them (this package and ``screwsym_kernels``): a change in
any source moves every kernel to a new folder, and no stale callee is ever loaded.

A compiled kernel works row by row: it reads one configuration, checks it (finite, the scale
range, no all-zero column), scales it by the power of two at its largest entry (exact, as
``runtime.jacobian_batch``), runs the generated scalar closed form, undoes the scaling and
writes a status per row: :data:`ROW_OK`, :data:`ROW_DEGENERATE` (the policy's per-row route
``runtime.omega_rows`` / ``h_rows`` takes it, exactly as in the NumPy kernels), or an input
error (then the NumPy kernel is called on the input to raise its own, identical, error).
"""

import contextlib
import functools
import hashlib
import importlib.util
import math
import os
import tempfile

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.core.extending import intrinsic

from . import threads as _threads
from .runtime import (
    HBasis,
    InputError,
    OmegaBasis,
    ShapeError,
    float_batch,
    h_rows,
    jacobian_batch,
    omega_rows,
    resolve_rtol,
)

__all__ = [
    "jit",
    "cache_base",
    "cache_key",
    "cache_folder",
    "PARALLEL_CHUNK",
    "PARALLEL_CHUNK_MIN",
    "run_rows",
    "first_call",
    "cache_lock",
    "frexp_exponent",
    "pow2",
    "pow2_normal",
    "pow2_wide",
    "exponent_normal",
    "wide_vectors",
    "inlined",
    "called",
    "ROW_OK",
    "ROW_DEGENERATE",
    "ROW_NONFINITE",
    "ROW_RANGE",
    "ROW_ZERO_COLUMN",
    "PARALLEL_MIN",
    "batch_array",
    "reference_array",
    "omega_buffers",
    "h_buffers",
    "finish_omega",
    "finish_h",
    "run_kernel",
]

_HERE = os.path.dirname(os.path.abspath(__file__))


def cache_base():
    """numba's cache folder for the kernels, before the key: ``NUMBA_CACHE_DIR`` when set, else
    ``__pycache__/numba`` next to this package where it is writable, else a user cache folder."""
    if numba.config.CACHE_DIR:
        return numba.config.CACHE_DIR
    if os.access(_HERE, os.W_OK):
        return os.path.join(_HERE, "__pycache__", "numba")
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache") or tempfile.gettempdir()
    return os.path.join(home, "screwsym_kernels", "numba")


def _compiled_sources():
    """The source files every compiled kernel is made of: this package's and the generated
    ``screwsym_kernels``' (located, not imported), in a fixed order."""
    folders = [_HERE]
    spec = importlib.util.find_spec("screwsym_kernels")
    if spec is not None and spec.submodule_search_locations:
        folders += list(spec.submodule_search_locations)
    return [os.path.join(d, f) for d in folders for f in sorted(os.listdir(d)) if f.endswith(".py")]


@functools.cache
def cache_key():
    """A hash of every source a compiled kernel depends on (:func:`_compiled_sources`): names and bytes."""
    h = hashlib.sha256()
    for path in _compiled_sources():
        with open(path, "rb") as fh:
            h.update(os.path.basename(path).encode() + b"\0" + fh.read() + b"\0")
    return h.hexdigest()[:20]


def cache_folder():
    """The folder numba caches the kernels in: :func:`cache_base` / :func:`cache_key`."""
    return os.path.join(cache_base(), cache_key())


def _compiler(**options):
    """A decorator compiling with numba's ``njit(cache=True, error_model="numpy", **options)``,
    cached in :func:`cache_folder` (numba fixes a function's cache folder when it is decorated:
    ``numba.config.CACHE_DIR`` is set for that moment only, then restored)."""

    def decorate(f):
        old = numba.config.CACHE_DIR
        numba.config.CACHE_DIR = cache_folder()
        try:
            return numba.njit(cache=True, error_model="numpy", **options)(f)
        finally:
            numba.config.CACHE_DIR = old

    return decorate


#: The JIT settings of every compiled function: cached on disk (in :func:`cache_folder`), IEEE
#: arithmetic (no fastmath), NumPy's error model (x/0 is inf, as in the NumPy kernels), and the
#: GIL released while it runs (the batch drivers run on several threads at once: :func:`run_rows`;
#: only the call from Python changes, not the compiled code).
jit = _compiler(nogil=True)


def inlined(f):
    """Compile ``f``, a function called only from compiled code, for LLVM to inline into every
    caller (numba's ``forceinline``: the ``alwaysinline`` attribute), with :data:`jit`'s arithmetic.

    numba compiles it once per signature (type inference and lowering once, however many callers,
    unlike ``inline="always"``, which repeats them at every call site), with no CPython or C
    wrapper and no cache entry of its own (its callers' cached code holds it); LLVM then inlines
    it into each caller's module, where a loop over lanes that calls it still vectorises (LLVM
    inlines no numba callee of this size on its own, and a loop with a call does not vectorise).
    """
    return numba.njit(error_model="numpy", forceinline=True, no_cpython_wrapper=True, no_cfunc_wrapper=True)(f)


def called(f):
    """Compile ``f``, a function called only from compiled code, to be called (not inlined), with
    :data:`jit`'s arithmetic: typed and lowered once, no CPython or C wrapper, no cache entry of its
    own (its callers' cached code holds it). For a large step called from one driver: LLVM then
    optimises the step and the driver apart (inlined, the larger function costs more to optimise)."""
    return numba.njit(error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)(f)


#: The most rows in a chunk of a batch on several threads (:func:`run_rows`); the chunks are
#: handed out to the threads as they come free (dynamic scheduling: a core slowed by other work
#: takes fewer), instead of one equal share each.
PARALLEL_CHUNK = 8192
#: The fewest rows in a chunk (below, the Python call per chunk starts to count).
PARALLEL_CHUNK_MIN = 1024


@intrinsic
def wide_vectors(typingctx):
    """Let LLVM's loop vectoriser use vectors of up to 512 bits in the calling function.

    LLVM's x86 tuning for the AVX-512 server cores caps auto-vectorised loops at 256 bits
    (``prefer-vector-width``); this sets the function attribute that lifts the cap, for the calling
    function only (a CPU without 512-bit vectors uses its own widest). The lanes are independent
    rows and there is no fastmath, so every lane's arithmetic and result is the same at any width:
    only the speed changes. (llvmlite accepts only enum attributes by name, so the string attribute
    goes into its set directly.)
    """

    def codegen(context, builder, signature, args):
        set.add(builder.function.attributes, '"prefer-vector-width"="512"')
        return context.get_dummy_value()

    return types.void(), codegen


@intrinsic
def _bits(typingctx, x):
    """The IEEE bits of a float64 as an int64 (a bit cast, no conversion)."""
    if x != types.float64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _float(typingctx, b):
    """The float64 with the IEEE bits of an int64 (a bit cast)."""
    if b != types.int64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@inlined
def frexp_exponent(x):
    """``math.frexp(x)[1]`` for a finite x (0 for 0) from the exponent bits (libm's frexp is a call)."""
    b = (_bits(x) >> 52) & 0x7FF
    if b == 0:  # zero or subnormal
        return 0 if x == 0 else math.frexp(x)[1]
    return b - 1022


@inlined
def pow2(e):
    """``2.0**e`` exactly (``math.ldexp(1.0, e)``), by the exponent bits where 2**e is a normal float."""
    if -1022 <= e <= 1023:
        return _float(np.int64(e + 1023) << 52)
    return math.ldexp(1.0, e)


@inlined
def pow2_normal(e):
    """``2.0**e`` for ``-1022 <= e <= 1023`` (a normal power), from the exponent bits with no
    branch: the form SIMD lanes use (:func:`pow2` covers every e)."""
    return _float((np.int64(e) + 1023) << 52)


@inlined
def pow2_wide(e):
    """``2.0**e`` for ``-2044 <= e <= 1023`` with no branch (the SIMD lanes' form of :func:`pow2`
    where 2**e may be subnormal): the product of two normal powers, exact down to 2**-1074 and
    rounded as ``math.ldexp(1.0, e)`` below it (to 0)."""
    e1 = min(max(e, -1022), 1023)
    return pow2_normal(e1) * pow2_normal(min(max(e - e1, -1022), 0))


@inlined
def exponent_normal(x):
    """``math.frexp(x)[1]`` for a normal ``x >= 0`` (-1022 for 0 and subnormals), from the
    exponent bits with no branch (:func:`frexp_exponent` covers every x)."""
    return ((_bits(x) >> 52) & 0x7FF) - 1022


#: Row status codes written by the compiled kernels.
ROW_OK, ROW_DEGENERATE, ROW_NONFINITE, ROW_RANGE, ROW_ZERO_COLUMN = 0, 1, 2, 3, 4

#: Batches smaller than this run on one thread (the threads' start-up costs more than it saves).
PARALLEL_MIN = 4096


def _lock_path():
    """The lock file in the kernels' cache folder, before the key (:func:`cache_base`): one lock
    for every key."""
    return os.path.join(cache_base(), "screwsym_kernels.lock")


@contextlib.contextmanager
def cache_lock(path):
    """An exclusive ``flock`` on the file ``path`` (created, with its folder): every process and
    thread of the machine taking it waits for the others. No lock where ``fcntl`` is missing
    (Windows) or the file cannot be opened (a read-only folder: nothing is cached there either)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover (Windows)
        yield
        return
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        fh = open(path, "a")  # noqa: SIM115 - closed below, after the lock is released
    except OSError:
        yield
        return
    with fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


_CALLED = set()  # the ids of the dispatchers this process has called once (module-level: they live on)


def first_call(dispatcher, *args):
    """``dispatcher(*args)``; this process's first call of each dispatcher under :func:`cache_lock`.

    The first call compiles the dispatcher (and the functions it calls) or loads them from
    numba's disk cache, and writes the cache files. Processes starting together would otherwise
    write the same files at once, and one can then load another's half-written machine code
    (seen as wrong kinds from a 6-DOF kernel after a two-worker sweep). The kernels convert
    their inputs to one set of types, so later calls run the loaded code: a set lookup.
    """
    key = id(dispatcher)
    if key in _CALLED:
        return dispatcher(*args)
    with cache_lock(_lock_path()):
        out = dispatcher(*args)
    _CALLED.add(key)
    return out


def run_rows(serial, N, *args, rows_per_item=1, cut=None, scratch=None):
    """``serial(*args)`` on a batch of ``N`` rows, on :func:`.threads.thread_count` threads from
    ``N >= PARALLEL_MIN`` rows: the driver (compiled without the GIL) on chunks of the rows, views
    of every per-row argument, handed out to this thread and the pool's as they come free
    (:func:`.threads.run_chunks`). Returns the largest value the driver returned (its largest row
    status; None for a driver that returns nothing).

    The per-row arguments are those at the indices ``cut``; by default every array with ``N``
    rows (the Jacobians, the results, the statuses, a reference with one row per configuration;
    not ``rtol`` nor a one-row reference). The views of C-contiguous arrays are C-contiguous: the
    driver's one compiled signature. ``scratch``: a function returning more arguments, fresh for
    each chunk (work arrays of a thread), appended after ``args``. Chunks: about eight a thread,
    from :data:`PARALLEL_CHUNK_MIN` to :data:`PARALLEL_CHUNK` rows, a multiple of
    ``rows_per_item`` (the driver's block). The driver's first call in a process runs under the
    cache lock (:func:`first_call`): on the first chunk, before the others fan out."""
    if N < PARALLEL_MIN and scratch is None:  # (the small batches' path: nothing more per call)
        return first_call(serial, *args)
    extra = scratch if scratch is not None else tuple
    if N < PARALLEL_MIN:
        return first_call(serial, *args, *extra())
    threads = _threads.thread_count()
    if threads == 1:
        return first_call(serial, *args, *extra())
    if cut is None:
        cut = [i for i, a in enumerate(args) if isinstance(a, np.ndarray) and a.shape[:1] == (N,)]
    size = min(PARALLEL_CHUNK, max(PARALLEL_CHUNK_MIN, N // (8 * threads)))
    size = -(-size // rows_per_item) * rows_per_item
    starts = range(0, N, size)

    def chunk_args(j):
        a = list(args)
        for i in cut:
            a[i] = args[i][starts[j] : starts[j] + size]
        return (*a, *extra())

    first = []
    if id(serial) not in _CALLED:  # compiled or loaded, under the lock, before the threads start
        first.append(first_call(serial, *chunk_args(0)))
    rest = _threads.run_chunks(lambda j: serial(*chunk_args(j + len(first))), len(starts) - len(first), threads)
    values = [v for v in first + rest if v is not None]
    return max(values) if values else None


def batch_array(name, x, n):
    """``x`` as a C-contiguous float64 ``(N, 6, n)`` array and the batch shape (finiteness, range
    and columns are checked by the compiled kernel, row by row).

    Raises:
        ShapeError: wrong trailing shape. InputError: not numeric.
    """
    return float_batch(name, x, (6, n))


_NO_REFERENCE = np.zeros((1, 2))  # read only by the kernels


def reference_array(reference, batch, N):
    """The unscaled reference magnitudes ``(N, 2)``, or ``(1, 2)`` zeros when ``reference`` is None."""
    if reference is None:
        return _NO_REFERENCE
    r = np.asarray(reference, dtype=np.float64)
    if r.shape[-1:] != (2,):
        raise ShapeError(f"reference: expected shape (..., 2) (of Jω and of Jv), got {r.shape}")
    try:
        r = np.ascontiguousarray(np.broadcast_to(r, batch + (2,)).reshape(N, 2))
    except ValueError:
        raise ShapeError(f"reference: shape {r.shape} does not broadcast to the batch {batch}") from None
    if not (np.isfinite(r).all() and (r >= 0).all()):
        raise InputError("reference: expected finite magnitudes >= 0")
    return r if N else np.zeros((1, 2))


def _buffers(out, cls, specs, batch, N):
    if out is None:
        return tuple(np.empty((N,) + t, dtype=d) for t, d in specs), None
    if not isinstance(out, cls):
        raise InputError(f"out: expected a {cls.__name__} of result arrays (e.g. a previous result), got {type(out)}")
    views = []
    for name, a, (t, d) in zip(cls._fields, out, specs, strict=True):
        if (
            not (isinstance(a, np.ndarray) and a.dtype == d and a.shape == batch + t and a.flags.c_contiguous)
            or not a.flags.writeable
        ):
            raise InputError(f"out.{name}: expected a writeable C-contiguous {np.dtype(d).name} array {batch + t}")
        views.append(a.reshape((N,) + t))
    return tuple(views), out


def omega_buffers(out, batch, N, n):
    """The ``(N, ...)`` result arrays of an ω-basis: fresh, or views of the caller's ``out``."""
    f, i8, b = np.float64, np.int8, np.bool_
    specs = (((n,), f), ((n,), f), ((n,), f), ((n, n), f), ((6, n), f), ((n,), i8), ((n,), b))
    return _buffers(out, OmegaBasis, specs, batch, N)


def h_buffers(out, batch, N, n):
    """The ``(N, ...)`` result arrays of an h-basis: fresh, or views of the caller's ``out``."""
    f, i8, b = np.float64, np.int8, np.bool_
    specs = (((n,), f), ((n, n), f), ((6, n), f), ((3, n), f), ((3, n), f), ((n,), b), ((n,), i8))
    return _buffers(out, HBasis, specs, batch, N)


def _check_status(status, worst, numpy_kernel, jacobian, rtol, reference):
    """Rows flagged as input errors: the NumPy kernel raises its own error on the input."""
    if worst >= ROW_NONFINITE:
        numpy_kernel(jacobian, rtol=rtol, reference=reference, backend="numpy")
        raise InputError("jacobian: invalid configuration (non-finite, out of range or an all-zero column)")
    return np.flatnonzero(status == ROW_DEGENERATE)


def _degenerate(J, i, n, reference, ref):
    Js, e, _, refs = jacobian_batch("jacobian", J[i], n, None if reference is None else ref[i])
    return Js, e, refs


def finish_omega(bufs, out, status, worst, batch, n, J, rtol, reference, ref, numpy_kernel, jacobian):
    """Errors, the degenerate rows through ``runtime.omega_rows`` (the NumPy kernels' route), the result."""
    if worst != ROW_OK:
        i = _check_status(status, worst, numpy_kernel, jacobian, rtol, reference)
        if i.size:
            lam, lam0, pitch, theta, twist, kinds, repeated = bufs
            Js, e, refs = _degenerate(J, i, n, reference, ref)
            o = omega_rows(Js, rtol, refs)
            lam[i] = np.ldexp(o[0], 2 * e[:, None])
            lam0[i] = np.ldexp(o[1], 2 * e[:, None])
            pitch[i] = o[2]
            theta[i] = o[3]
            twist[i] = np.ldexp(o[4], e[:, None, None])
            kinds[i] = o[5]
            repeated[i] = o[6]
    if out is not None:
        return out
    trailing = ((n,), (n,), (n,), (n, n), (6, n), (n,), (n,))
    return OmegaBasis(*(a.reshape(batch + t) for a, t in zip(bufs, trailing, strict=True)))


def finish_h(bufs, out, status, worst, batch, n, J, rtol, reference, ref, numpy_kernel, jacobian):
    """Errors, the degenerate rows (those :mod:`.h_singular` decides compiled, the others through
    ``runtime.h_rows``, the NumPy kernels' route), the result."""
    if worst != ROW_OK:
        i = _check_status(status, worst, numpy_kernel, jacobian, rtol, reference)
        if i.size:
            from .h_singular import finish_rows  # (imports this module)

            i = finish_rows(J, i, rtol, ref, bufs)
        if i.size:
            pitch, theta, twist, direction, point, finite, kinds = bufs
            Js, e, refs = _degenerate(J, i, n, reference, ref)
            o = h_rows(Js, rtol, refs)
            pitch[i] = o[0]
            theta[i] = o[1]
            twist[i] = np.ldexp(o[2], e[:, None, None])
            direction[i] = o[3]
            point[i] = o[4]
            finite[i] = np.isfinite(o[0])
            kinds[i] = o[5]
    if out is not None:
        return out
    trailing = ((n,), (n, n), (6, n), (3, n), (3, n), (n,), (n,))
    return HBasis(*(a.reshape(batch + t) for a, t in zip(bufs, trailing, strict=True)))


def run_kernel(basis, jacobian, rtol, reference, out, n, serial, rows_per_item, numpy_kernel):
    """A compiled kernel's call from Python, for ``basis`` ``"omega"`` or ``"h"``: the batch and
    its references checked (:func:`batch_array`, :func:`reference_array`), the result buffers
    (``out``'s or new), the driver ``serial`` on every row (:func:`run_rows`, in chunks of a
    multiple of ``rows_per_item``), then the errors, the degenerate rows and the result
    (:func:`finish_omega` / :func:`finish_h`; ``numpy_kernel`` raises an input error as itself)."""
    J, batch = batch_array("jacobian", jacobian, n)
    rtol = resolve_rtol(rtol, n)
    N = J.shape[0]
    ref = reference_array(reference, batch, N)
    buffers, finish = (omega_buffers, finish_omega) if basis == "omega" else (h_buffers, finish_h)
    bufs, out = buffers(out, batch, N, n)
    status = np.empty(N, np.int8)
    worst = run_rows(serial, N, J, rtol, ref, *bufs, status, rows_per_item=rows_per_item)
    return finish(bufs, out, status, worst, batch, n, J, rtol, reference, ref, numpy_kernel, jacobian)
