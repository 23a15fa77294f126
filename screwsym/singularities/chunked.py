"""Chunked sweeps: the grid split into blocks, each classified on its own (in-process, on a local
Dask scheduler, or on a ``distributed`` cluster), the blocks written straight to a Zarr store.

Nothing here imports dask, distributed or zarr at import time: :func:`~screwsym.singularities.sweep`
without ``scheduler`` and ``out`` never imports them.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import policy
from ..errors import InputError

TARGET_POINTS = 1 << 14
"""Points per chunk at most when ``chunks`` is not given: a 6-joint arm's chunk peaks at about 45 MB
of temporaries (the kernels' included), and is as fast per point as larger ones."""

MAX_CHUNK_POINTS = 1 << 18
"""Points per chunk at most when ``chunks`` is given (262,144: about 0.7 GB of temporaries for a
6-joint arm's chunk)."""

SCHEDULERS = ("threads", "processes")
CONNECT_TIMEOUT = 5.0
"""Seconds a scheduler address has to answer (``Client(address, timeout=...)``) before the sweep
fails with an :class:`InputError`, instead of Dask's default wait of 30 s."""
_ADDRESS = re.compile(r"^(tcp|tls|inproc|ucx|ws|wss)://[^\s/:]+(:\d{1,5})?/?$")

# the per-point fields of a stored sweep: (dtype, fill value)
FIELDS = {
    "assembled": ("bool", False),
    "rotational": ("int8", -1),
    "translational": ("int8", -1),
    "self_motion": ("int8", -1),
    "gain_measure": ("float64", np.nan),
    "rotation_measure": ("float64", np.nan),
    "translation_measure": ("float64", np.nan),
}
COMPUTED = ("computed", "bool", False)
"""The points a sweep reached (solved or tried), stored beside :data:`FIELDS`: an interrupted
sweep's other points are *not computed* (never "not assembled")."""
STORE_FORMAT = "screwsym-sweep/1"


# --------------------------------------------------------------------------- arguments


def normalize_chunks(chunks, shape: tuple) -> tuple[int, ...]:
    """One chunk length per grid axis (a regular grid of blocks, the last ones possibly shorter).

    ``None``/``"auto"``: about :data:`TARGET_POINTS` points per block, splitting the leading axes
    first; an int: that length along every axis; a sequence: one length per swept variable.

    Raises:
        InputError: anything else (names the argument and what was expected).
    """
    d = len(shape)
    if chunks is None or (isinstance(chunks, str) and chunks == "auto"):
        out = [1] * d
        left = TARGET_POINTS
        for k in range(d - 1, -1, -1):
            out[k] = max(1, min(shape[k], left))
            left = max(1, left // out[k])
        return tuple(out)
    if isinstance(chunks, bool | np.bool_) or isinstance(chunks, str | bytes | float | dict):
        raise InputError(f"chunks: expected None, 'auto', a positive int or {d} positive ints, got {chunks!r}")
    given = chunks
    if isinstance(chunks, int | np.integer):
        chunks = (int(chunks),) * d
    try:
        items = list(chunks)
    except TypeError:
        raise InputError(f"chunks: expected None, 'auto', an int or {d} ints, got {chunks!r}") from None
    if len(items) != d or any(isinstance(c, bool | np.bool_) or not isinstance(c, int | np.integer) for c in items):
        raise InputError(f"chunks: expected {d} positive ints (one chunk length per swept variable), got {chunks!r}")
    if any(c < 1 for c in items):
        raise InputError(f"chunks: chunk lengths must be ≥ 1, got {given!r}")
    out = tuple(min(int(c), s) for c, s in zip(items, shape, strict=True))
    if math.prod(out) > MAX_CHUNK_POINTS:
        raise InputError(
            f"chunks: {'×'.join(map(str, out))} = {math.prod(out):,} points a chunk, more than {MAX_CHUNK_POINTS:,} "
            f"(a chunk's temporaries take about 3 kB a point); give shorter chunk lengths"
        )
    return out


def iter_blocks(shape: tuple, chunks: tuple):
    """The blocks of the grid in C order (the last axis fastest), as tuples of slices, one at a
    time: the whole list is never built (a 10⁹-point grid has 6·10⁴ blocks, a 10¹² one 6·10⁷)."""
    ranges = [[slice(j, min(j + c, s)) for j in range(0, s, c)] for s, c in zip(shape, chunks, strict=True)]
    for b in itertools.product(*ranges):
        yield tuple(b)


def blocks(shape: tuple, chunks: tuple) -> list[tuple[slice, ...]]:
    """:func:`iter_blocks` as a list (for small grids)."""
    return list(iter_blocks(shape, chunks))


def block_at(coords: tuple, shape: tuple, chunks: tuple) -> tuple[slice, ...]:
    """The block with chunk coordinates ``coords`` (one chunk index per axis)."""
    return tuple(slice(k * c, min((k + 1) * c, s)) for k, c, s in zip(coords, chunks, shape, strict=True))


def block_count(shape: tuple, chunks: tuple) -> int:
    """How many blocks the grid has (a Python int: no overflow)."""
    return math.prod(-(-s // c) for s, c in zip(shape, chunks, strict=True))


MAX_POINTS_IN_MEMORY = 50_000_000
"""A sweep whose result is held in memory has at most this many points (its per-point arrays take
about 41 bytes a point: 2 GB here); larger maps are written chunk by chunk to a store
(``out="map.zarr"`` or ``"map.npz"``)."""

MAX_POINTS_FILL_IN_MEMORY = 2_000_000
"""A closed loop's fill in this process (no ``scheduler``) has at most this many points: it holds
Ĵ's blocks, φ and the fill's bookkeeping for every point (about 0.7 kB a point: 1.4 GB here).
Larger grids are filled chunk by chunk with a ``scheduler`` into a store."""

MAX_POINTS_STORED = 10**12
"""A sweep written to a store has at most this many points (29 bytes a point as ``.npz``: 29 TB)."""


def check_point_count(shape: tuple, *, stored: bool, closed_in_process: bool) -> int:
    """The grid's point count (a Python int), or :class:`InputError` above the limit that applies:
    :data:`MAX_POINTS_FILL_IN_MEMORY` for a closed loop filled in this process,
    :data:`MAX_POINTS_IN_MEMORY` for a result held in memory, :data:`MAX_POINTS_STORED` for a store."""
    total = math.prod(int(s) for s in shape)
    size = "×".join(str(int(s)) for s in shape)
    if closed_in_process and total > MAX_POINTS_FILL_IN_MEMORY:
        raise InputError(
            f"variables: the {size} grid has {total:,} points, more than {MAX_POINTS_FILL_IN_MEMORY:,} for a closed "
            f"loop's fill in this process; fill it chunk by chunk on a scheduler into a store (scheduler='threads' "
            f"and out='map.zarr'; on the command line --scheduler threads --out MAP.zarr)"
        )
    if not stored and total > MAX_POINTS_IN_MEMORY:
        raise InputError(
            f"variables: the {size} grid has {total:,} points, more than {MAX_POINTS_IN_MEMORY:,} held in memory; "
            f"write it chunk by chunk to a store (out='map.zarr' or 'map.npz'; on the command line --out MAP.zarr)"
        )
    if total > MAX_POINTS_STORED:
        raise InputError(
            f"variables: the {size} grid has {total:,} points, more than {MAX_POINTS_STORED:,} for a store"
        )
    return total


def check_scheduler(scheduler):
    """``None``, ``"threads"``, ``"processes"``, a ``distributed.Client`` or an address.

    Raises:
        InputError: another value (a string that is neither a scheduler name nor an address
            ``scheme://host[:port]``, or an object that is not a Client).
    """
    if scheduler is None:
        return None
    if isinstance(scheduler, str):
        if scheduler in SCHEDULERS or _ADDRESS.match(scheduler):
            return scheduler
        raise InputError(
            f"scheduler: expected None, 'threads', 'processes', a distributed.Client or an address "
            f"like 'tcp://host:8786', got {scheduler!r}"
        )
    if type(scheduler).__name__ == "Client" and type(scheduler).__module__.startswith("distributed"):
        return scheduler
    raise InputError(
        f"scheduler: expected None, 'threads', 'processes', a distributed.Client or an address, "
        f"got {type(scheduler).__name__}"
    )


def check_out(out) -> Path | None:
    """``None``, a ``.zarr`` directory or a ``.npz`` file.

    Raises:
        InputError: another suffix, a missing parent folder, a ``.zarr`` path that is a symbolic
            link, or an existing path that is not a sweep store (it is never deleted).
    """
    if out is None:
        return None
    if not isinstance(out, str | Path):
        raise InputError(f"out: expected None or a path ending in .zarr or .npz, got {type(out).__name__}")
    path = Path(out)
    suffix = path.suffix.lower()
    if suffix not in (".zarr", ".npz"):
        raise InputError(f"out: expected a path ending in .zarr (chunked, lazily read) or .npz, got {path.name!r}")
    if not path.parent.is_dir():
        raise InputError(f"out: the folder {str(path.parent)!r} does not exist")
    for p in (path, partial_path(path)):  # an interrupted sweep writes the second
        if suffix == ".zarr":
            from ..fileio import refuse_symlink

            refuse_symlink("out", p)
            if p.exists() and (not p.is_dir() or not _is_sweep_store(p)):
                raise InputError(f"out: {str(p)!r} exists and is not a sweep store of screwsym; not replacing it")
        elif p.is_dir():
            raise InputError(f"out: {str(p)!r} is a folder")
    return path


def partial_path(path) -> Path:
    """Where an interrupted sweep's output goes instead of ``path``: ``map.partial.npz`` for
    ``map.npz`` (``.zarr`` alike), so that a partial map never replaces a complete one."""
    path = Path(path)
    return path.with_name(path.stem + ".partial" + path.suffix)


def staging_store(path) -> Path:
    """A new, absent path next to ``path`` for a store that :func:`publish_store` moves there."""
    import uuid

    path = Path(path).absolute()
    return path.with_name(f".{path.name[:80]}.{uuid.uuid4().hex[:12]}.tmp")


def publish_store(staging: Path, dest: Path) -> Path:
    """Move the finished store ``staging`` to ``dest`` (a previous sweep store there is replaced:
    renamed aside, the new one renamed in, the old one deleted; anything else is refused)."""
    import os
    import shutil
    import uuid

    dest = Path(dest)
    if dest.is_symlink() or (dest.exists() and not (dest.is_dir() and _is_sweep_store(dest))):
        raise InputError(f"out: {str(dest)!r} exists and is not a sweep store of screwsym; not replacing it")
    old = None
    if dest.exists():
        old = dest.with_name(f".{dest.name[:80]}.{uuid.uuid4().hex[:12]}.old")
        os.rename(dest, old)
    os.rename(staging, dest)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    return dest


def discard_store(staging: Path) -> None:
    """Remove a staging store that was not published (a failed or abandoned write)."""
    import shutil

    if Path(staging).is_dir() and not Path(staging).is_symlink():
        shutil.rmtree(staging, ignore_errors=True)


def _is_sweep_store(path: Path) -> bool:
    import json

    try:
        meta = json.loads((path / "zarr.json").read_text())
    except (OSError, ValueError):
        return False
    return meta.get("attributes", {}).get("format") == STORE_FORMAT


# --------------------------------------------------------------------------- the store


def create_store(path: Path, shape: tuple, chunks: tuple, attrs: dict, values) -> None:
    """An empty sweep store: one array per per-point field (chunked as the sweep), the grids."""
    import zarr

    g = zarr.open_group(str(path), mode="w")
    g.attrs.update({**attrs, "format": STORE_FORMAT, "complete": False})
    for name, (dtype, fill) in FIELDS.items():
        g.create_array(name, shape=shape, chunks=chunks, dtype=dtype, fill_value=fill)
    g.create_array(COMPUTED[0], shape=shape, chunks=chunks, dtype=COMPUTED[1], fill_value=COMPUTED[2])
    for k, v in enumerate(values):
        g.create_array(f"grid{k}", shape=v.shape, dtype="float64")[...] = v


def write_block(path: str, block: tuple, data: dict) -> None:
    """Write one block's per-point fields into the store (a block is one Zarr chunk: no two
    writers share a chunk), the ``computed`` flag last. In the main thread a Ctrl-C during the
    writes is held until they are done: a block is in the store whole or not at all."""
    import zarr

    with _sigint_deferred():
        for name, a in sorted(data.items(), key=lambda kv: kv[0] == COMPUTED[0]):
            zarr.open_array(f"{path}/{name}", mode="r+")[block] = a


@contextlib.contextmanager
def _sigint_deferred():
    """SIGINT held during the block (main thread only; elsewhere a no-op), then delivered to the
    handler it would have reached (Python's: KeyboardInterrupt)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list = []
    old = signal.signal(signal.SIGINT, lambda sig, frame: got.append(frame))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        if got and callable(old):
            old(signal.SIGINT, got[0])


def finish_store(path: Path, boundary: np.ndarray, extra: dict) -> None:
    import zarr

    g = zarr.open_group(str(path), mode="r+")
    g.create_array("boundary", shape=boundary.shape, dtype="float64", overwrite=True)[...] = boundary
    g.attrs.update({**extra, "complete": True})


def open_store(path) -> dict:
    """The store's fields as lazy dask arrays (read chunk by chunk on demand) and its attributes."""
    import dask.array as da
    import zarr

    path = Path(path)
    if not path.is_dir() or not _is_sweep_store(path):
        raise InputError(f"path: {str(path)!r} is not a sweep store written by screwsym (a .zarr directory)")
    g = zarr.open_group(str(path), mode="r")
    attrs = g.attrs.asdict()
    arrays = {name: da.from_zarr(str(path), component=name) for name in FIELDS}
    d = len(attrs["variables"])
    values = tuple(np.asarray(g[f"grid{k}"][...]) for k in range(d))
    boundary = np.asarray(g["boundary"][...]) if "boundary" in g else np.zeros((0, d + 1))
    # an interrupted sweep's reached points (a complete one reached them all: None)
    partial = bool(attrs.get("interrupted")) and COMPUTED[0] in g
    computed = da.from_zarr(str(path), component=COMPUTED[0]) if partial else None
    return {"attrs": attrs, "arrays": arrays, "values": values, "boundary": boundary, "computed": computed}


SLAB_BYTES = 1 << 21
"""The part of an array :func:`store_to_npz` reads at once, at most (2 MB; reading it from Zarr
takes about three times that, the compressed chunks and their decoded copies included)."""


def _slabs(shape: tuple, itemsize: int, chunks: tuple | None = None):
    """Index tuples cutting an array of ``shape`` into consecutive C-order slabs of at most
    :data:`SLAB_BYTES` (at least one element along the axis that is cut; whole chunks along it
    when a chunk fits, so no chunk is decoded twice)."""
    rest, j = 1, len(shape)
    while j > 0 and rest * shape[j - 1] * itemsize <= SLAB_BYTES:
        rest *= shape[j - 1]
        j -= 1
    if j == 0:
        yield ()
        return
    axis = j - 1
    step = max(1, SLAB_BYTES // (rest * itemsize))
    if chunks is not None and step >= chunks[axis]:
        step -= step % chunks[axis]
    for lead in np.ndindex(*shape[:axis]):
        for s in range(0, shape[axis], step):
            yield lead + (slice(s, min(s + step, shape[axis])),)


def store_to_npz(store: Path, path: Path) -> Path:
    """Write a finished sweep store as a ``.npz`` file (the layout of :meth:`SweepResult.save`,
    uncompressed members), array by array and slab by slab: the zip members are written as
    streams, each with its ``.npy`` header first, so about one slab is in memory at a time.
    ``loss`` is computed slab by slab from the counts. The file is replaced atomically."""
    import zipfile

    import zarr
    from numpy.lib import format as npy

    g = zarr.open_group(str(store), mode="r")
    a = g.attrs.asdict()
    d = len(a["variables"])
    r0, t0 = (int(x) for x in a["expected"])
    shape = tuple(g["assembled"].shape)
    counts = [g["rotational"], g["translational"], g["self_motion"]]

    def loss(idx):
        rot, tra, slf = (np.asarray(c[idx]) for c in counts)
        return (rot >= 0) & ((rot < r0) | (tra < t0) | (slf > 0))

    streamed = {f: (np.dtype(dt), lambda idx, f=f: np.asarray(g[f][idx])) for f, (dt, _) in FIELDS.items()}
    streamed["loss"] = (np.dtype(bool), loss)
    interrupted = bool(a.get("interrupted"))
    if interrupted and COMPUTED[0] in g:
        streamed[COMPUTED[0]] = (np.dtype(bool), lambda idx: np.asarray(g[COMPUTED[0]][idx]))
    from ..fileio import atomic_output

    with atomic_output(path) as tmp:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED, allowZip64=True) as zf:

            def small(name, arr):
                with zf.open(name + ".npy", "w", force_zip64=True) as fh:
                    npy.write_array(fh, np.asarray(arr), allow_pickle=False)

            for k in range(d):
                small(f"grid{k}", np.asarray(g[f"grid{k}"][...], dtype=float))
            for name, (dtype, read) in streamed.items():
                with zf.open(name + ".npy", "w", force_zip64=True) as fh:
                    header = {"descr": npy.dtype_to_descr(dtype), "fortran_order": False, "shape": shape}
                    npy.write_array_header_2_0(fh, header)
                    # the same slabs for every field (loss holds three counts and temporaries)
                    for idx in _slabs(shape, 8, tuple(g["assembled"].chunks)):
                        fh.write(np.ascontiguousarray(read(idx), dtype=dtype).data)
            small("variables", np.asarray(a["variables"], int))
            small("labels", np.asarray([str(x) for x in a.get("labels") or []], dtype="U"))
            small("name", np.asarray(a["name"], dtype="U"))
            small("base", np.asarray(a["base"], float))
            small("expected", np.asarray(a["expected"], int))
            if interrupted:
                small("interrupted", np.asarray(True))
            small(
                "boundary",
                np.asarray(g["boundary"][...], float).reshape(-1, d + 1) if "boundary" in g else np.zeros((0, d + 1)),
            )
    return path


def read_npz(path: Path) -> dict:
    """The members of a ``.npz`` file by name: the large uncompressed ones memory-mapped
    (read-only, read from the file as they are used), the others read."""
    import struct
    import zipfile

    from numpy.lib import format as npy

    out = {}
    with zipfile.ZipFile(path) as zf, open(path, "rb") as raw:
        for info in zf.infolist():
            name = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
            if info.compress_type != zipfile.ZIP_STORED or info.file_size < 1 << 16:
                with zf.open(info) as fh:
                    out[name] = npy.read_array(fh, allow_pickle=False)
                continue
            raw.seek(info.header_offset)
            local = raw.read(30)
            n, e = struct.unpack("<HH", local[26:30])
            raw.seek(info.header_offset + 30 + n + e)
            version = npy.read_magic(raw)
            if version not in ((1, 0), (2, 0)):
                with zf.open(info) as fh:
                    out[name] = npy.read_array(fh, allow_pickle=False)
                continue
            read = npy.read_array_header_1_0 if version == (1, 0) else npy.read_array_header_2_0
            shape, fortran, dtype = read(raw)
            if dtype.hasobject:
                raise ValueError(f"{info.filename}: an object array")
            order = "F" if fortran else "C"
            out[name] = np.memmap(path, dtype=dtype, mode="r", offset=raw.tell(), shape=shape, order=order)
    return out


# --------------------------------------------------------------------------- serial blocks


def classify_grid(assembled, Jw, Jv, ref, gain, expected, rtol) -> dict:
    """:func:`classify_points` over a closed loop's grid: the points assembled, finite and off a
    gain singularity (:func:`screwsym.policy.off_gain_measure`) classified with their reference magnitudes;
    ``rotational``, ``translational``, ``self_motion`` −1 and the measures NaN elsewhere."""
    shape = assembled.shape
    ok = assembled & np.isfinite(Jw).all(axis=(-2, -1)) & policy.off_gain_measure(gain, rtol)
    out = {k: np.full(shape, -1, dtype=int) for k in ("rotational", "translational", "self_motion")}
    out |= {k: np.full(shape, np.nan) for k in ("rotation_measure", "translation_measure")}
    if ok.any():
        c = classify_points(Jw[ok], Jv[ok], ref[ok], expected, rtol)
        for k, a in out.items():
            a[ok] = c[k]
    return out


def classify_points(A: np.ndarray, V: np.ndarray, R: np.ndarray, expected, rtol) -> dict:
    """The DOF counts and the measures of Ĵ = A + εV (m, 3, n) with reference magnitudes R (m, 2).

    The measures: the r0-th singular value of Jω, and the t0-th of B = Jv N with N the last
    n − r0 right singular vectors of Jω; the counts through the generated kernels
    (``omega_basis_ndof``): the policy's decisions, as :func:`~screwsym.singularities.classify`.
    """
    import screwsym_kernels as K

    m, n = len(A), A.shape[-1]
    r0, t0 = expected
    rot_m = np.full(m, np.nan)
    tra_m = np.full(m, np.nan)
    _, sw, vt = np.linalg.svd(A, full_matrices=True)
    if r0 >= 1:
        rot_m = sw[:, r0 - 1] / R[:, 0]
    if t0 >= 1 and n > r0:
        N = vt[:, r0:, :].transpose(0, 2, 1)
        sb = np.linalg.svd(V @ N, compute_uv=False)
        tra_m = (sb[:, t0 - 1] if sb.shape[1] >= t0 else np.zeros(m)) / R[:, 1]
    kinds = K.omega_basis_ndof(np.concatenate([A, V], axis=-2), rtol=rtol, reference=R).kinds
    return {
        "rotational": (kinds == K.KIND_SCREW).sum(axis=-1),
        "translational": (kinds == K.KIND_TRANSLATION).sum(axis=-1),
        "self_motion": (kinds == K.KIND_SELF_MOTION).sum(axis=-1),
        "rotation_measure": rot_m,
        "translation_measure": tra_m,
    }


@dataclass(frozen=True)
class SerialTask:
    """What every block of a serial sweep needs (pickled once per task: small)."""

    mech: object
    grid: object
    """The sweep's :class:`~screwsym.singularities.plan.Grid`."""
    expected: tuple
    rtol: float | None
    store: str | None = None


def serial_block(task: SerialTask, block: tuple) -> dict:
    """Classify one block: its configurations, the batched Jacobian, the kernels. With a store
    the block is written there and only its size comes back; else its arrays (block shape)."""
    Q = task.grid.configurations(block)
    shape, n = Q.shape[:-1], Q.shape[-1]
    if hasattr(task.mech, "jacobian_batch"):
        J = task.mech.jacobian_batch(Q.reshape(-1, n))
    else:  # a serial mechanism without the vectorised Jacobian: point by point
        Js = [task.mech.jacobian(list(q)) for q in Q.reshape(-1, n)]
        J = np.array([np.concatenate([np.asarray(j.re, float), np.asarray(j.du, float)]) for j in Js]).reshape(-1, 6, n)
    A, V = J[:, :3, :], J[:, 3:, :]
    R = np.stack([np.abs(A).max(axis=(1, 2)), np.abs(V).max(axis=(1, 2))], axis=-1)
    data = {k: v.reshape(shape) for k, v in classify_points(A, V, R, task.expected, task.rtol).items()}
    data["assembled"] = np.ones(shape, dtype=bool)
    data[COMPUTED[0]] = np.ones(shape, dtype=bool)
    if task.store is not None:
        write_block(task.store, block, data)
        return {"block": block, "points": int(np.prod(shape))}
    return {"block": block, "points": int(np.prod(shape)), "data": data}


# --------------------------------------------------------------------------- running blocks


WINDOW = 256
"""Blocks handed to a scheduler at once: the blocks are made one at a time and at most this many
are pending (a grid's block list is never built whole)."""


def run_blocks(fn, task, items, scheduler, bar, sink) -> None:
    """Run ``fn(task, item)`` for every item (any iterable, consumed lazily) on ``scheduler``
    (None, ``"threads"``, ``"processes"`` or a connected ``distributed.Client``); each result goes
    to ``sink`` as it arrives and the progress bar advances by its ``"points"``, so the caller holds
    one block of results at a time (distributed) or only the blocks' small summaries (with a store).
    At most :data:`WINDOW` items are pending on a scheduler at a time.

    Workers starting together do not write numba's cache files at once: the compiled kernels
    and the closed loops' compiled Newton solve take a machine-wide lock around their first
    call in each process (``screwsym_runtime.compiled.first_call``)."""
    items = iter(items)
    if scheduler is None:
        for it in items:
            r = fn(task, it)
            sink(r)
            bar.update(r["points"])
        return
    if isinstance(scheduler, str):
        import dask
        from dask.callbacks import Callback

        def posttask(key, result, dsk, state, worker_id):
            if isinstance(result, dict) and "points" in result:
                bar.update(result["points"])

        while batch := list(itertools.islice(items, WINDOW)):
            parts = [dask.delayed(fn, pure=False)(task, it) for it in batch]
            with Callback(posttask=posttask):
                results = dask.compute(*parts, scheduler=scheduler)
            for r in results:
                sink(r)
        return
    from distributed import as_completed

    # the task object is sent once, not once per block
    [shared] = scheduler.scatter([task], broadcast=True, hash=False)
    live = {scheduler.submit(fn, shared, it, pure=False) for it in itertools.islice(items, WINDOW)}
    # the client's own loop: a Client connected for the sweep is not the default client (as_completed
    # without a loop looks for one: 'No clients found')
    queue = as_completed(list(live), loop=scheduler.loop)
    try:
        for fut in queue:
            live.discard(fut)
            r = fut.result()
            fut.release()
            sink(r)
            bar.update(r["points"])
            nxt = next(items, None)
            if nxt is not None:
                f = scheduler.submit(fn, shared, nxt, pure=False)
                live.add(f)
                queue.add(f)
    finally:  # interrupted (Ctrl-C) or failed: the chunks not yet run are cancelled
        scheduler.cancel([f for f in live if not f.done()])


class connect:
    """``with connect(scheduler) as s``: ``s`` is None, a local scheduler's name or a Client
    (connected to an address for the duration, and closed after)."""

    def __init__(self, scheduler):
        self.scheduler = scheduler
        self.own = None

    def __enter__(self):
        s = self.scheduler
        if not isinstance(s, str) or s in SCHEDULERS:
            return s
        from distributed import Client

        try:
            self.own = Client(s, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            why = " ".join(str(exc).split())[:200] or type(exc).__name__
            raise InputError(
                f"scheduler: cannot connect to {s!r} within {CONNECT_TIMEOUT:g} s (is a scheduler running?): {why}"
            ) from None
        return self.own

    def __exit__(self, *exc):
        if self.own is not None:
            self.own.close()
