"""The distributed orchestration of a sweep: blocks of the grid in a chunked store, filled by a
Dask (or in-process) scheduler, for closed loops (continuation per block) and serial chains."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from .continuation import _bisect_batched, _bisect_pointwise, _fill_batched, _fill_pointwise, _queue_neighbours, _State
from .plan import Grid, SweepPlan
from .result import SweepResult


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass


class _Sparse:
    """A grid-shaped array held only where it was set (a dict by grid position; ``default``
    elsewhere): the client's state of a chunked fill, whose in-process part covers the
    chunk-boundary lines only, so its memory grows with the lines, not with the grid."""

    def __init__(self, default):
        self.default = default
        self.d: dict = {}

    def __getitem__(self, pos):
        return self.d.get(pos, self.default)

    def __setitem__(self, key, value):
        if key and isinstance(key[0], np.ndarray):  # a tuple of index arrays: a batch of points
            value = np.asarray(value)
            for k, pos in enumerate(zip(*(a.tolist() for a in key), strict=True)):
                self.d[pos] = np.array(value[k])
        else:
            self.d[key] = np.array(value)


class _OnLines:
    """Where the in-process part of a chunked fill may go: the chunk-boundary grid lines (the
    points with at least d − 1 coordinates on a chunk's first index) and, when the base point is
    inside a chunk, the box from that chunk's corner to it (joining it to the lines)."""

    def __init__(self, chunk_shape: tuple, box=None):
        self.chunks = chunk_shape
        self.box = box

    def __getitem__(self, pos) -> bool:
        if self.box is not None and all(lo <= p <= hi for p, (lo, hi) in zip(pos, self.box, strict=True)):
            return True
        return sum(p % c == 0 for p, c in zip(pos, self.chunks, strict=True)) >= len(pos) - 1


@dataclass(frozen=True)
class _ClosedTask:
    """What every chunk of a closed-loop sweep needs (the stores by absolute path)."""

    mech: object
    grid: Grid
    stall: int | None
    batched: bool
    expected: tuple
    rtol: float | None
    store: str
    """The result store: each chunk's points are classified and written there by its worker."""
    scratch: str
    """The fill's state per point (assembled, attempts, φ, solve order), chunked as the grid."""
    failed_limit: int
    """The failed segments a chunk returns at most (only the first ``max_boundary`` are bisected)."""


def _write_points(task: _ClosedTask, coords: tuple, Jw, Jv, ref, gain) -> None:
    """Classify assembled points and write them to the result store: the gain measure and, where
    Ĵ is defined and Jηφ regular, the DOF counts and measures (as for a grid classified at once:
    every point's arithmetic is its own)."""
    import zarr

    from .chunked import classify_grid

    k = len(gain)
    if not k:
        return
    data = {"assembled": np.ones(k, dtype=bool), "gain_measure": np.asarray(gain, dtype=float)}
    data |= classify_grid(data["assembled"], Jw, Jv, ref, gain, task.expected, task.rtol)
    for f, a in data.items():
        zarr.open_array(f"{task.store}/{f}", mode="r+").vindex[coords] = a


def _closed_block(task: _ClosedTask, item) -> dict:
    """Continue the fill inside one chunk from its sources (assembled points inside the chunk or
    next to it, with their φ). The chunk's earlier state is read from the scratch store and
    written back with the new points; the new points are classified and written to the result
    store. Returned: the new points the next round may continue from (with an unassembled
    neighbour: inside the chunk, known here, or in another chunk, flagged for the client), and
    the failed segments."""
    import zarr

    block, key0, sources = item
    offset = tuple(b.start for b in block)
    shape = tuple(b.stop - b.start for b in block)
    grid = task.grid.shape
    d, n = len(shape), task.mech.n_inputs
    S = zarr.open_group(task.scratch, mode="r+")
    assembled0 = np.asarray(S["assembled"][block])
    attempts0 = np.asarray(S["attempts"][block])

    state = _State(
        shape,
        partial(task.grid.config_at, offset=offset),
        np.full(shape + (3, n), np.nan),
        np.full(shape + (3, n), np.nan),
        np.full(shape + (2,), np.nan),
        np.full(shape, np.nan),
        assembled0.copy(),
        _NoBar(),
    )
    attempts = {tuple(int(x) for x in p): int(attempts0[tuple(p)]) for p in np.argwhere(attempts0 > 0)}
    queued: set = set()
    front: list = []
    for pos, phi in sources:
        _queue_neighbours(state, pos, phi, queued, attempts, front)
    (_fill_batched if task.batched else _fill_pointwise)(task.mech, state, front, queued, attempts, stall=task.stall)
    after = np.zeros(shape, dtype=np.int16)
    for p, a in attempts.items():
        after[p] = a
    new = list(state.phis)
    sel = tuple(np.array(new, dtype=int).reshape(-1, d).T)

    def glob(p):
        return tuple(int(p[k]) + offset[k] for k in range(d))

    # one writer per chunk: the chunk's state goes back whole
    S["assembled"][block] = state.assembled
    S["attempts"][block] = after
    zarr.open_array(f"{task.store}/computed", mode="r+")[block] = after > 0
    if new:
        phi = np.asarray(S["phi"][block])
        phi[sel] = np.array([state.phis[p] for p in new])
        S["phi"][block] = phi
        order = np.asarray(S["order"][block])
        order[sel] = key0 + np.arange(len(new))
        S["order"][block] = order
        gsel = tuple(s + o for s, o in zip(sel, offset, strict=True))
        _write_points(task, gsel, state.Jw[sel], state.Jv[sel], state.ref[sel], state.gain_measure[sel])
    # per new point and direction (axis by axis, −1 then +1): 1 an unassembled neighbour in this
    # chunk with fewer than 3 attempts, 2 a neighbour in another chunk (the client looks), 0 none
    candidates = []
    for p in new:
        flags = []
        for k in range(d):
            for step in (-1, 1):
                q = p[k] + step
                if not 0 <= q + offset[k] < grid[k]:
                    flags.append(0)
                elif not 0 <= q < shape[k]:
                    flags.append(2)
                else:
                    nb = p[:k] + (q,) + p[k + 1 :]
                    flags.append(int(not state.assembled[nb] and after[nb] < 3))
        if any(flags):
            candidates.append((glob(p), state.phis[p], flags))
    return {
        "block": block,
        "points": int(((after > 0) & (attempts0 == 0)).sum()),
        "candidates": candidates,
        "failed": [(glob(o), glob(p), start) for o, p, start in state.failed_edges[: task.failed_limit]],
    }


_SELECT_LIMIT = 1 << 20
"""Candidates gathered at most in the exact median's selection (8 MB of float64)."""


def _kth_smallest(values, k: int, total: int) -> float:
    """The k-th smallest (from 0) of the non-negative floats the arrays of ``values()`` hold
    together, reading them in passes: a radix selection on the float64 bits (ordered as the
    numbers are), 16 bits a pass, until the candidates fit in :data:`_SELECT_LIMIT`."""
    prefix, bits, count = 0, 0, total

    def cand(v):
        u = np.ascontiguousarray(v, dtype=np.float64).view(np.uint64)
        return u if bits == 0 else u[(u >> np.uint64(64 - bits)) == np.uint64(prefix)]

    while True:
        if bits == 64:  # every candidate has the same bits
            return float(np.array(prefix, dtype=np.uint64).view(np.float64))
        if count <= _SELECT_LIMIT:
            c = np.concatenate([cand(v) for v in values()] + [np.zeros(0, np.uint64)])
            return float(np.partition(c, k)[k].view(np.float64))
        hist = np.zeros(1 << 16, dtype=np.int64)
        for v in values():
            u = (cand(v) >> np.uint64(48 - bits)) & np.uint64(0xFFFF)
            hist += np.bincount(u.astype(np.intp), minlength=1 << 16)
        cum = np.cumsum(hist)
        b = int(np.searchsorted(cum, k, side="right"))
        k -= int(cum[b - 1]) if b else 0
        prefix, bits, count = (prefix << 16) | b, bits + 16, int(hist[b])


def _exact_median(values) -> float | None:
    """``np.median`` of the arrays ``values()`` yields, concatenated (non-negative finite
    floats), without holding them at once; None when there are none."""
    total = sum(len(v) for v in values())
    if not total:
        return None
    lo = _kth_smallest(values, (total - 1) // 2, total)
    if total % 2:
        return lo
    return float(np.mean(np.array([lo, _kth_smallest(values, total // 2, total)])))


def _stored_sheet_jumps(S, shape: tuple, chunk_shape: tuple, max_edges: int) -> list:
    """:func:`_sheet_jumps` over the scratch store, one chunk (and the next grid line along each
    axis) at a time: the same median step, the same segments in the same order (the solve
    order, stored per point), the first ``max_edges`` of them."""
    from .chunked import iter_blocks

    d = len(shape)

    def steps(block):
        ext = tuple(slice(b.start, min(b.stop + 1, s)) for b, s in zip(block, shape, strict=True))
        P = np.asarray(S["phi"][ext])
        size = tuple(b.stop - b.start for b in block)
        out = []
        for k in range(d):
            lo = tuple(slice(0, P.shape[j] - 1) if j == k else slice(0, size[j]) for j in range(d))
            hi = tuple(slice(1, P.shape[j]) if j == k else slice(0, size[j]) for j in range(d))
            D = np.full(size, np.nan)
            Dk = np.abs(P[hi] - P[lo]).max(axis=-1)
            D[tuple(slice(0, s) for s in Dk.shape)] = Dk
            out.append(D)
        return out, P

    def values():
        for block in iter_blocks(shape, chunk_shape):
            for D in steps(block)[0]:
                yield D[np.isfinite(D)]

    med = _exact_median(values)
    if med is None or max_edges <= 0:
        return []
    limit = max(10 * med, 0.2)
    keep = -(-max_edges // 2)
    best: list = []
    for block in iter_blocks(shape, chunk_shape):
        Ds, P = steps(block)
        order = None
        for k, D in enumerate(Ds):
            big = np.isfinite(D) & (D > limit)
            if not big.any():
                continue
            if order is None:
                order = np.asarray(S["order"][block])
            for a in map(tuple, np.argwhere(big).tolist()):
                b = tuple(a[j] + (j == k) for j in range(d))
                ga = tuple(a[j] + block[j].start for j in range(d))
                gb = tuple(b[j] + block[j].start for j in range(d))
                best.append((int(order[a]), k, ga, gb, P[a].copy(), P[b].copy()))
        if len(best) > 2 * keep:
            best.sort(key=lambda t: t[:2])
            del best[keep:]
    best.sort(key=lambda t: t[:2])
    edges = []
    for _, _, a, b, pa, pb in best[:keep]:
        edges += [(a, b, pa), (b, a, pb)]
    return edges[:max_edges]


def closed_chunked_sweep(plan: SweepPlan, bar) -> SweepResult:
    """A closed loop's grid in chunks (see :func:`sweep`). The client holds the chunk-boundary
    lines' fill, the sources of the next round (new points next to an unassembled one) and the
    first ``max_boundary`` failed segments; every chunk's state and results are in stores."""
    import shutil
    import tempfile
    from types import SimpleNamespace

    import zarr

    from . import chunked as C

    mech, grid, out_path, chunk_shape = plan.mech, plan.grid, plan.out_path, plan.chunks
    shape = grid.shape
    d, m = len(shape), mech.n_passive
    attrs = plan.store_attrs()
    tmp = None
    if out_path is not None and out_path.suffix.lower() == ".zarr":
        store = C.staging_store(out_path)  # moved onto out_path (or its .partial name) when finished
    else:  # .npz or in memory: a temporary store (next to the .npz: visible where it is)
        tmp = Path(tempfile.mkdtemp(prefix=".screwsym-sweep-", dir=out_path.parent if out_path is not None else None))
        store = (tmp / "map.zarr").resolve()
    try:
        C.create_store(store, shape, chunk_shape, attrs, grid.values)
        S = zarr.open_group(str(store), mode="r+").create_group("fill")
        S.create_array("assembled", shape=shape, chunks=chunk_shape, dtype="bool", fill_value=False)
        S.create_array("attempts", shape=shape, chunks=chunk_shape, dtype="int16", fill_value=0)
        S.create_array("phi", shape=shape + (m,), chunks=chunk_shape + (m,), dtype="float64", fill_value=np.nan)
        S.create_array("order", shape=shape, chunks=chunk_shape, dtype="int64", fill_value=-1)
        refine, max_boundary, stall = plan.refine, plan.max_boundary, plan.stall
        limit = max_boundary if refine else 0
        task = _ClosedTask(
            mech, grid, stall, plan.batched, plan.expected, plan.rtol, str(store), str(store / "fill"), limit
        )
        boundary: list = []
        interrupted = False
        try:
            with C.connect(plan.scheduler) as sched:
                failed = _closed_chunked_fill(mech, grid.seed(), task, S, chunk_shape, sched, bar)
            if refine and len(failed) < max_boundary:
                failed += _stored_sheet_jumps(S, shape, chunk_shape, max_boundary - len(failed))
            if refine:
                bisect = _bisect_batched if plan.batched else _bisect_pointwise
                where = SimpleNamespace(config_at=grid.config_at)
                bisect(mech, failed[:max_boundary], where, refine, grid.idx, boundary, stall=stall)
            bar.update(math.prod(shape) - bar.n)
        except KeyboardInterrupt:
            interrupted = True  # Ctrl-C: keep what is classified so far
        bar.close()
        C.finish_store(store, np.array(boundary, dtype=float).reshape(-1, d + 1), {"interrupted": interrupted})
        del zarr.open_group(str(store), mode="r+")["fill"]
        if out_path is not None:
            dest = C.partial_path(out_path) if interrupted else out_path
        if tmp is None:
            C.publish_store(store, dest)
            res = SweepResult.load(dest)
            res.extra["path"] = str(dest)
            return res
        if out_path is not None:
            return _store_to_npz(store, dest, {"interrupted": interrupted, "chunks": chunk_shape, "path": str(dest)})
        lazy = SweepResult.load(store)
        types = {"assembled": bool, "rotational": int, "translational": int, "self_motion": int}
        arrays = {f: np.asarray(getattr(lazy, f)).astype(types.get(f, float)) for f in C.FIELDS}
        return SweepResult(
            name=lazy.name,
            variables=grid.idx,
            values=grid.values,
            base=tuple(grid.base),
            expected=plan.expected,
            boundary=np.asarray(lazy.boundary),
            extra={"labels": plan.labels, "interrupted": interrupted, "chunks": chunk_shape},
            computed=None if lazy.computed is None else np.asarray(lazy.computed).astype(bool),
            **arrays,
        )
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            C.discard_store(store)  # not published: the sweep failed


def _store_to_npz(store: Path, path: Path, extra: dict) -> SweepResult:
    """Write a finished sweep store as a ``.npz`` file, slab by slab; the result read from it
    (memory-mapped), with ``extra`` (interrupted, chunks) added."""
    from .chunked import store_to_npz

    store_to_npz(store, path)
    res = SweepResult.load(path)
    res.extra.update(extra)
    return res


def _closed_chunked_fill(mech, seed, task: _ClosedTask, S, chunk_shape: tuple, sched, bar) -> list:
    """The fill in chunks. First, in-process, the chunk-boundary grid lines (the points with at
    least d − 1 coordinates on a chunk's first index) from the base point, into the stores; then
    every chunk continues from the assembled points on or next to it; rounds repeat while a
    chunk's new points reach an unassembled neighbour in another chunk. Returns the first
    ``task.failed_limit`` failed segments, in the order of the in-process bookkeeping."""
    import zarr

    from .chunked import block_at, block_count, run_blocks

    shape = task.grid.shape
    d, n, m = len(shape), mech.n_inputs, mech.n_passive
    fill = _fill_batched if task.batched else _fill_pointwise
    nan = np.nan
    state = _State(
        shape,
        task.grid.config_at,
        _Sparse(np.full((3, n), nan)),
        _Sparse(np.full((3, n), nan)),
        _Sparse(np.full(2, nan)),
        _Sparse(nan),
        _Sparse(False),
        bar,
    )
    attempts: dict = {}
    if d > 1:  # a line has no boundary lines to seed from: it is filled in-process
        box = None
        if not _OnLines(chunk_shape)[seed]:
            box = tuple((seed[k] // chunk_shape[k] * chunk_shape[k], seed[k]) for k in range(d))
        state.allowed = _OnLines(chunk_shape, box)
    fill(mech, state, [(seed, None, None)], {seed}, attempts, stall=task.stall)
    state.allowed = None
    # the in-process points into the stores (the scratch: their state; the result: classified)
    points, tried = list(state.phis), list(attempts)
    if tried:
        tc = tuple(np.array(tried).T)
        S["attempts"].vindex[tc] = np.array([attempts[p] for p in tried], dtype=np.int16)
        zarr.open_array(f"{task.store}/computed", mode="r+").vindex[tc] = True
    if points:
        pc = tuple(np.array(points).T)
        S["assembled"].vindex[pc] = True
        S["order"].vindex[pc] = np.arange(len(points))
        phi = np.array([state.phis[p] for p in points]).reshape(-1)
        S["phi"].vindex[tuple(np.repeat(c, m) for c in pc) + (np.tile(np.arange(m), len(points)),)] = phi
        pick = [np.array([a[p] for p in points]) for a in (state.Jw, state.Jv, state.ref, state.gain_measure)]
        _write_points(task, pc, *pick)
    failed = list(state.failed_edges[: task.failed_limit])
    if d == 1:
        return failed
    # the first round's sources: the lines' points next to an unassembled point
    sources: dict = {}
    for p in points:
        for k in range(d):
            for step in (-1, 1):
                nb = p[:k] + (p[k] + step,) + p[k + 1 :]
                if 0 <= nb[k] < shape[k] and not state.assembled[nb] and attempts.get(nb, 0) < 3:
                    c = tuple(nb[j] // chunk_shape[j] for j in range(d))
                    sources.setdefault(c, {}).setdefault(p, state.phis[p])
    del state, attempts
    per_axis = [-(-s // c) for s, c in zip(shape, chunk_shape, strict=True)]
    n_blocks = block_count(shape, chunk_shape)
    cap = math.prod(chunk_shape)
    key = len(points)  # the solve order: the lines' points, then round by round, chunk by chunk
    while sources:
        items = []
        for c in sorted(sources):
            bi = 0
            for k, per in zip(c, per_axis, strict=True):  # the block's C-order index (Python ints)
                bi = bi * per + k
            block = block_at(c, shape, chunk_shape)
            off = tuple(b.start for b in block)
            src = [(tuple(p[j] - off[j] for j in range(d)), phi) for p, phi in sources[c].items()]
            items.append((block, key + bi * cap, src))
        key += n_blocks * cap
        results: list = []
        run_blocks(_closed_block, task, items, sched, bar, results.append)
        results.sort(key=lambda r: tuple(b.start for b in r["block"]))
        # the neighbours in other chunks, as the round left them
        outside: dict = {}
        for r in results:
            for p, _, flags in r["candidates"]:
                for j, f in enumerate(flags):
                    if f == 2:
                        k, step = divmod(j, 2)
                        outside[p[:k] + (p[k] + 2 * step - 1,) + p[k + 1 :]] = False
        if outside:
            oc = tuple(np.array(list(outside)).T)
            asm, att = S["assembled"].vindex[oc], S["attempts"].vindex[oc]
            for j, nb in enumerate(outside):
                outside[nb] = bool(not asm[j] and att[j] < 3)
        sources = {}
        for r in results:
            if len(failed) < task.failed_limit:
                failed += r["failed"][: task.failed_limit - len(failed)]
            for p, phi, flags in r["candidates"]:
                for j, f in enumerate(flags):
                    k, step = divmod(j, 2)
                    nb = p[:k] + (p[k] + 2 * step - 1,) + p[k + 1 :]
                    if f == 1 or (f == 2 and outside[nb]):
                        c = tuple(nb[i] // chunk_shape[i] for i in range(d))
                        sources.setdefault(c, {}).setdefault(p, phi)
    return failed


def serial_sweep(plan: SweepPlan, bar) -> SweepResult:
    """A serial chain's grid, block by block (:func:`~screwsym.singularities.chunked.serial_block`)."""
    from . import chunked as C

    out_path = plan.out_path
    block_list = C.iter_blocks(plan.grid.shape, plan.chunks)  # made one at a time, as the blocks run
    tmp = None
    if out_path is not None and out_path.suffix.lower() == ".npz":  # a temporary store next to it, then streamed
        import tempfile

        tmp = Path(tempfile.mkdtemp(prefix=".screwsym-sweep-", dir=out_path.parent))
    if tmp is not None:
        store = (tmp / "map.zarr").resolve()
    elif out_path is not None:
        store = C.staging_store(out_path)  # moved onto out_path (or its .partial name) when finished
    else:
        store = None
    try:
        return _serial_blocks(plan, bar, block_list, store)
    finally:
        if tmp is not None:
            import shutil

            shutil.rmtree(tmp, ignore_errors=True)
        elif store is not None:
            C.discard_store(store)  # not published: the sweep failed


def _serial_blocks(plan: SweepPlan, bar, block_list, store):
    """:func:`serial_sweep` into ``store`` (None: in memory)."""
    from . import chunked as C

    grid, out_path, chunk_shape = plan.grid, plan.out_path, plan.chunks
    shape = grid.shape
    arrays = None
    if store is not None:
        C.create_store(store, shape, chunk_shape, plan.store_attrs(), grid.values)
    else:
        arrays = {
            "assembled": np.zeros(shape, dtype=bool),
            "rotational": np.full(shape, -1, dtype=int),
            "translational": np.full(shape, -1, dtype=int),
            "self_motion": np.full(shape, -1, dtype=int),
            "rotation_measure": np.full(shape, np.nan),
            "translation_measure": np.full(shape, np.nan),
            "computed": np.zeros(shape, dtype=bool),
        }

    def sink(r):
        if arrays is not None:
            for k, v in r["data"].items():
                arrays[k][r["block"]] = v

    # the workers open the store by its absolute path (they may run in another folder)
    task = C.SerialTask(plan.mech, grid, plan.expected, plan.rtol, str(store.resolve()) if store is not None else None)
    interrupted = False
    try:
        with C.connect(plan.scheduler) as sched:
            C.run_blocks(C.serial_block, task, block_list, sched, bar, sink)
    except KeyboardInterrupt:
        interrupted = True
    bar.close()
    extra = {"labels": plan.labels, "interrupted": interrupted, "chunks": chunk_shape}
    d = len(grid.idx)
    if store is not None:
        C.finish_store(store, np.zeros((0, d + 1)), {"interrupted": interrupted})
        # a partial map never replaces a complete one: it goes to the .partial name
        dest = C.partial_path(out_path) if interrupted else out_path
        extra["path"] = str(dest)
        if out_path.suffix.lower() == ".npz":
            return _store_to_npz(store, dest, extra)
        C.publish_store(store, dest)
        res = SweepResult.load(dest)
        res.extra["path"] = str(dest)
        return res
    computed = arrays.pop("computed")
    res = SweepResult(
        name=getattr(plan.mech, "name", ""),
        variables=grid.idx,
        values=grid.values,
        base=tuple(grid.base),
        expected=plan.expected,
        gain_measure=np.full(shape, np.nan),
        boundary=np.zeros((0, d + 1)),
        extra=extra,
        computed=computed if interrupted else None,
        **arrays,
    )
    return res
