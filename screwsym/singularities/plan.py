"""A sweep's arguments checked once: the grid of configurations (:class:`Grid`) and what the
sweep does with it (:class:`SweepPlan`), made by :func:`plan_sweep` for
:func:`~screwsym.singularities.sweep`; the in-process, chunked and distributed routes all read
the plan, and every worker's task carries the grid."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class Grid:
    """The points of a sweep: the swept variables (indices ``idx``, their ``values``), every other
    variable at ``base``. Point ``pos`` (one index per swept variable) is :meth:`config_at`."""

    base: np.ndarray
    idx: tuple[int, ...]
    values: tuple[np.ndarray, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)

    def config_at(self, pos, offset=None) -> np.ndarray:
        """The configuration at grid index ``pos`` (plus ``offset``: a chunk's first index)."""
        q = self.base.copy()
        for k, i in enumerate(self.idx):
            q[i] = self.values[k][pos[k] + (offset[k] if offset is not None else 0)]
        return q

    def configurations(self, block: tuple) -> np.ndarray:
        """The configurations of a block of the grid (one slice per axis): ``block shape + (n,)``."""
        sub = [self.values[k][block[k]] for k in range(len(block))]
        shape = tuple(len(v) for v in sub)
        Q = np.empty(shape + (len(self.base),))
        Q[...] = self.base
        for k, i in enumerate(self.idx):
            Q[..., i] = sub[k].reshape((1,) * k + (-1,) + (1,) * (len(shape) - k - 1))
        return Q

    def seed(self) -> tuple[int, ...]:
        """The grid point nearest ``base`` (where a closed loop's fill starts)."""
        return tuple(int(np.argmin(np.abs(self.values[k] - self.base[i]))) for k, i in enumerate(self.idx))


@dataclass(frozen=True)
class SweepPlan:
    """A checked sweep: the mechanism, its grid, the decisions' inputs and how to run it."""

    mech: object
    grid: Grid
    expected: tuple[int, int]
    rtol: float | None
    labels: list[str]
    serial: bool
    batched: bool
    """Closed loops: Newton over whole fronts (else one solve per point)."""
    stall: int | None
    refine: int
    max_boundary: int
    scheduler: object
    chunks: tuple[int, ...]
    out_path: Path | None
    total: int
    show_progress: bool

    def store_attrs(self) -> dict:
        """The attributes of the sweep's result store (JSON values)."""
        return {
            "name": str(getattr(self.mech, "name", "")),
            "variables": [int(i) for i in self.grid.idx],
            "labels": self.labels,
            "base": [float(x) for x in self.grid.base],
            "expected": [int(x) for x in self.expected],
            "chunks": list(self.chunks),
        }


def _items(variables) -> list[tuple]:
    if isinstance(variables, dict):
        return list(variables.items())
    try:
        items = [tuple(x) for x in variables]
    except TypeError:
        raise InputError("variables: expected {index: values} or (index, values) pairs") from None
    if any(len(x) != 2 for x in items):
        raise InputError("variables: expected {index: values} or (index, values) pairs")
    return items


def _grid(mech, items, base) -> Grid:
    from ..mechanisms.base import check_configuration

    nvar = mech.n_inputs
    if not 1 <= len(items) <= nvar:
        raise InputError(f"variables: sweep between 1 and {nvar} variables, got {len(items)}")
    for i, _ in items:
        if isinstance(i, bool | np.bool_) or not isinstance(i, int | np.integer):
            raise InputError(f"variables: expected integer indices, got {i!r}")
    idx = tuple(int(i) for i, _ in items)
    for i in idx:
        if not 0 <= i < nvar:
            raise InputError(f"variables: index {i} outside 0..{nvar - 1}")
    if len(set(idx)) != len(idx):
        raise InputError(f"variables: an index given twice in {list(idx)}")
    vals = tuple(np.asarray(v, dtype=float).reshape(-1) for _, v in items)
    for i, v in zip(idx, vals, strict=True):
        if not v.size or not np.isfinite(v).all():
            raise InputError(f"variables: the values of variable {i} must be finite, at least one")
    given = base if base is not None else mech.default_configuration
    q = np.asarray([float(x) for x in check_configuration("base", given, nvar, owner=mech.name)])
    return Grid(q, idx, vals)


def plan_sweep(
    mech, variables, *, base, rtol, progress, expected, refine, max_boundary, method, stall, scheduler, chunks, out
) -> SweepPlan:
    """Check :func:`~screwsym.singularities.sweep`'s arguments (each error one line, before
    anything is allocated) and make its plan."""
    from ..mechanisms import get
    from .chunked import check_out, check_point_count, check_scheduler, normalize_chunks

    if isinstance(mech, str):
        mech = get(mech)
    items = _items(variables)
    if method not in ("auto", "batched", "pointwise"):
        raise InputError(f"method: expected 'auto', 'batched' or 'pointwise', got {method!r}")
    if stall is not None and (isinstance(stall, bool) or not isinstance(stall, int | np.integer) or stall < 1):
        raise InputError(f"stall: expected a positive integer or None, got {stall!r}")
    if scheduler is not None or out is not None:
        from ..extras import require

        require("dask", f"sweep({'scheduler' if scheduler is not None else 'out'}=...)")
    scheduler = check_scheduler(scheduler)
    out_path = check_out(out)
    grid = _grid(mech, items, base)
    serial = not mech.n_passive
    if method == "batched" and not serial and not hasattr(mech, "solve_passive_batch"):
        raise InputError(f"method: {getattr(mech, 'name', 'this mechanism')!r} has no batched solve; use 'pointwise'")
    chunk_shape = normalize_chunks(chunks, grid.shape)
    # refused before anything is allocated (Python ints: no overflow with many axes)
    in_process = not serial and scheduler is None
    total = check_point_count(grid.shape, stored=out_path is not None, closed_in_process=in_process)
    names = range(mech.n_inputs) if serial else mech.variables
    return SweepPlan(
        mech=mech,
        grid=grid,
        expected=tuple(expected if expected is not None else mech.generic_ranks()),
        rtol=rtol,
        labels=[str(names[i]) for i in grid.idx],
        serial=serial,
        batched=method == "batched" or (method == "auto" and hasattr(mech, "solve_passive_batch")),
        stall=stall,
        refine=refine,
        max_boundary=max_boundary,
        scheduler=scheduler,
        chunks=chunk_shape,
        out_path=out_path,
        total=total,
        show_progress=progress if progress is not None else total > 2000,
    )
