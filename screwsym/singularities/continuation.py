"""Continuation along the assembly branch over a grid (per point and batched), the sheet jumps
that mark a fold between neighbours, and the bisection that locates the branch ends."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ConvergenceError, SingularConfigurationError
from ..mechanisms.base import loop_reference_scale


def _gain_measure(Jeph) -> float:
    """det Jηφ over the product of its row norms (in [−1, 1]; 0 at a gain singularity)."""
    rows = float(np.prod(np.linalg.norm(Jeph, axis=1)))
    return float(np.linalg.det(Jeph) / rows) if rows > 0 else 0.0


def _svals(a):
    """Batched singular values (decreasing) of (..., p, q)."""
    return np.linalg.svd(a, compute_uv=False)


# --------------------------------------------------------------------------- continuation


@dataclass
class _State:
    """The continuation's shared state: the per-point arrays and the fill's bookkeeping."""

    shape: tuple
    config_at: object
    Jw: np.ndarray
    Jv: np.ndarray
    ref: np.ndarray
    gain_measure: np.ndarray
    assembled: np.ndarray
    bar: object
    phis: dict = field(default_factory=dict)
    failed_edges: list = field(default_factory=list)
    allowed: np.ndarray | None = None
    """Where the fill may go (None: the whole grid); the chunk-boundary lines of a chunked fill."""
    attempts: dict = field(default_factory=dict)
    """Solve attempts per grid position (the points the fill reached)."""


def _store(state: _State, pos, Jeth, Jeph, Jwt, Jwp, Jvt, Jvp, groups=None) -> None:
    """Eq. (16) and the measures at one assembled point (the per-point path); ``groups``: the
    mechanism's ``passive_groups`` (joints of several coordinates) for the references."""
    state.gain_measure[pos] = _gain_measure(Jeph)
    try:
        X = np.linalg.solve(Jeph, Jeth)
        state.Jw[pos] = Jwt - Jwp @ X
        state.Jv[pos] = Jvt - Jvp @ X
        state.ref[pos] = loop_reference_scale(Jwt, Jwp, Jvt, Jvp, X, groups)
    except np.linalg.LinAlgError:
        pass


def _store_batch(state: _State, positions: list, n: int, Jeth, Jeph, Jw, Jv, groups=None) -> None:
    """Eq. (16) and the measures at assembled points, from the blocks of their last Newton
    evaluation (the same expressions :meth:`jacobian_blocks` evaluates); ``groups`` as for
    :func:`_store`."""
    if not positions:
        return
    sel = tuple(np.array(positions).T)
    Jwt, Jwp, Jvt, Jvp = Jw[:, :, :n], Jw[:, :, n:], Jv[:, :, :n], Jv[:, :, n:]
    rows = np.prod(np.linalg.norm(Jeph, axis=-1), axis=-1)
    with np.errstate(all="ignore"):
        g = np.where(rows > 0, np.linalg.det(Jeph) / np.where(rows > 0, rows, 1.0), 0.0)
    state.gain_measure[sel] = g
    try:
        X = np.linalg.solve(Jeph, Jeth)
    except np.linalg.LinAlgError:  # an exactly singular Jηφ among them: point by point
        for k, pos in enumerate(positions):
            try:
                X1 = np.linalg.solve(Jeph[k], Jeth[k])
            except np.linalg.LinAlgError:
                continue
            state.Jw[pos] = Jwt[k] - Jwp[k] @ X1
            state.Jv[pos] = Jvt[k] - Jvp[k] @ X1
            state.ref[pos] = loop_reference_scale(Jwt[k], Jwp[k], Jvt[k], Jvp[k], X1, groups)
        return
    WX, VX = Jwp @ X, Jvp @ X
    state.Jw[sel] = Jwt - WX
    state.Jv[sel] = Jvt - VX
    state.ref[sel] = loop_reference_scale(Jwt, Jwp, Jvt, Jvp, X, groups)


def _queue_neighbours(state: _State, pos, phi, queued: set, attempts: dict, out: list) -> None:
    """Queue the unassembled neighbours of a solved point, starting from its solution."""
    shape = state.shape
    for k in range(len(shape)):
        for step in (-1, 1):
            nb = list(pos)
            nb[k] += step
            nb = tuple(nb)
            # a point that failed from one neighbour is tried again from another (3 at most)
            # (all coordinates checked: a chunk's fill starts from sources just outside it)
            if (
                all(0 <= nb[j] < shape[j] for j in range(len(shape)))
                and not state.assembled[nb]
                and nb not in queued
                and attempts.get(nb, 0) < 3
                and (state.allowed is None or state.allowed[nb])
            ):
                queued.add(nb)
                out.append((nb, phi, pos))


def _continue_pointwise(mech, seed, state: _State) -> None:
    """The flood fill, one ``solve_passive`` per point (a FIFO queue)."""
    _fill_pointwise(mech, state, [(seed, None, None)], {seed}, state.attempts)


def _fill_pointwise(mech, state: _State, queue: list, queued: set, attempts: dict, *, stall=None) -> None:
    """The loop of :func:`_continue_pointwise` from a given queue."""
    head = 0
    while head < len(queue):
        pos, start, origin = queue[head]
        head += 1
        queued.discard(pos)
        attempts[pos] = attempts.get(pos, 0) + 1
        if attempts[pos] == 1:
            state.bar.update()
        q = state.config_at(pos)
        try:
            sol = mech.solve_passive(list(q), start)
        except (ConvergenceError, SingularConfigurationError):
            if origin is not None:
                state.failed_edges.append((origin, pos, start))
            continue
        state.phis[pos] = np.asarray(sol.phi, dtype=float)
        _store(state, pos, *mech.jacobian_blocks(list(q), sol.phi), getattr(mech, "passive_groups", None))
        state.assembled[pos] = True
        _queue_neighbours(state, pos, sol.phi, queued, attempts, queue)


def _continue_batched(mech, seed, state: _State, *, stall=None) -> None:
    """The same flood fill by fronts: every item the previous front queued is solved in one
    batch (their starts are fixed when they are queued), then the front is replayed in queue
    order (assembled flags, attempts, the next front), exactly as the FIFO queue would."""
    _fill_batched(mech, state, [(seed, None, None)], {seed}, state.attempts, stall=stall)


def _fill_batched(mech, state: _State, front: list, queued: set, attempts: dict, *, stall=None) -> None:
    """The loop of :func:`_continue_batched` from a given front (items ``(pos, start, origin)``)."""
    n = mech.n_inputs
    while front:
        theta = np.array([state.config_at(pos) for pos, _, _ in front])
        # the seed (the first front, alone) from the mechanism's default start, as solve_passive
        # does it (a leg mechanism: continuation from its home pose); later fronts from neighbours
        # (a front queued from neighbours has every start; only the seed's front has none)
        starts = (
            None if all(start is None for _, start, _ in front) else np.array([st for _, st, _ in front], dtype=float)
        )
        sol = mech.solve_passive_batch(theta, starts, stall=stall)
        good = np.flatnonzero(sol.converged)
        _store_batch(
            state, [front[k][0] for k in good], n, *(b[good] for b in sol.blocks), getattr(mech, "passive_groups", None)
        )
        nxt: list = []
        for k, (pos, start, origin) in enumerate(front):
            queued.discard(pos)
            attempts[pos] = attempts.get(pos, 0) + 1
            if attempts[pos] == 1:
                state.bar.update()
            if not sol.converged[k]:
                if origin is not None:
                    state.failed_edges.append((origin, pos, start))
                continue
            phi = sol.phi[k].copy()
            state.phis[pos] = phi
            state.assembled[pos] = True
            _queue_neighbours(state, pos, phi, queued, attempts, nxt)
        front = nxt


def _sheet_jumps(state: _State) -> None:
    """Neighbours on different sheets of the branch (the passive solution jumps between them)
    straddle a fold too: add the segments between them, from each side towards the other."""
    phis, shape = state.phis, state.shape
    if not phis:
        return
    m = len(next(iter(phis.values())))
    grid = np.full(shape + (m,), np.nan)
    for a, phi in phis.items():
        grid[a] = phi
    # the largest change of φ to the next point along each axis (NaN where either is missing)
    jumps = []
    for k in range(len(shape)):
        d = np.full(shape, np.nan)
        lo = tuple(slice(0, -1) if j == k else slice(None) for j in range(len(shape)))
        hi = tuple(slice(1, None) if j == k else slice(None) for j in range(len(shape)))
        d[lo] = np.abs(grid[hi] - grid[lo]).max(axis=-1)
        jumps.append(d)
    steps = np.concatenate([d[np.isfinite(d)] for d in jumps])
    if steps.size:
        limit = max(10 * float(np.median(steps)), 0.2)
        big = [np.isfinite(d) & (d > limit) for d in jumps]
        if any(b.any() for b in big):
            for a in phis:  # in solve order, as the segments were always listed
                for k in range(len(shape)):
                    if big[k][a]:
                        b = tuple(a[j] + (j == k) for j in range(len(shape)))
                        state.failed_edges += [(a, b, phis[a]), (b, a, phis[b])]


def _bisect_pointwise(mech, edges, state: _State, refine: int, idx, out: list, *, stall=None) -> None:
    """Where the branch ends on each segment: bisection, continuing from the last solved point
    (a fold of the branch is a gain singularity: |det Jηφ| → 0 there); rows go to ``out``."""
    for origin, target, phi0 in edges:
        q0, q1 = state.config_at(origin), state.config_at(target)
        lo, hi, phi_lo = 0.0, 1.0, np.asarray(phi0)
        for _ in range(refine):
            mid = 0.5 * (lo + hi)
            try:
                phi_lo = mech.solve_passive(list(q0 + mid * (q1 - q0)), phi_lo).phi
                lo = mid
            except (ConvergenceError, SingularConfigurationError):
                hi = mid
        if lo == 1.0:
            continue  # reached the neighbour: no end of the branch on this segment
        qb = q0 + lo * (q1 - q0)
        _, Jeph, *_ = mech.jacobian_blocks(list(qb), phi_lo)
        out.append([qb[i] for i in idx] + [_gain_measure(Jeph)])


def _bisect_batched(mech, edges, state: _State, refine: int, idx, out: list, *, stall=None) -> None:
    """:func:`_bisect_pointwise` over all segments at once: one batched solve per halving."""
    if not edges:
        return
    q0 = np.array([state.config_at(e[0]) for e in edges])
    q1 = np.array([state.config_at(e[1]) for e in edges])
    phi_lo = np.array([np.asarray(e[2], dtype=float) for e in edges])
    lo, hi = np.zeros(len(edges)), np.ones(len(edges))
    for _ in range(refine):
        mid = 0.5 * (lo + hi)
        sol = mech.solve_passive_batch(q0 + mid[:, None] * (q1 - q0), phi_lo, stall=stall)
        ok = sol.converged
        phi_lo[ok] = sol.phi[ok]
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    keep = lo != 1.0
    if not keep.any():
        return
    qb = q0[keep] + lo[keep][:, None] * (q1[keep] - q0[keep])
    _, _, Jeph, _, _ = mech.evaluate_batch(qb, phi_lo[keep])
    rows = np.prod(np.linalg.norm(Jeph, axis=-1), axis=-1)
    with np.errstate(all="ignore"):
        g = np.where(rows > 0, np.linalg.det(Jeph) / np.where(rows > 0, rows, 1.0), 0.0)
    out.extend([qb[k, i] for i in idx] + [float(g[k])] for k in range(len(qb)))


# --------------------------------------------------------------------------- the in-process sweep


def closed_sweep(plan, bar):
    """A closed loop's grid in this process (:func:`~screwsym.singularities.sweep` without a
    scheduler): the fill from the grid point nearest the base, the sheet jumps, the bisection of
    the branch's ends, then the whole grid classified at once; Ctrl-C keeps what is done."""
    from .chunked import classify_grid, partial_path
    from .result import SweepResult

    mech, grid = plan.mech, plan.grid
    shape, n = grid.shape, mech.n_inputs
    Jw = np.full(shape + (3, n), np.nan)
    Jv = np.full(shape + (3, n), np.nan)
    ref = np.full(shape + (2,), np.nan)
    gain_measure = np.full(shape, np.nan)
    assembled = np.zeros(shape, dtype=bool)
    boundary: list = []
    interrupted = False
    state = _State(shape, grid.config_at, Jw, Jv, ref, gain_measure, assembled, bar)
    try:
        if plan.batched:
            _continue_batched(mech, grid.seed(), state, stall=plan.stall)
        else:
            _continue_pointwise(mech, grid.seed(), state)
        _sheet_jumps(state)
        if plan.refine:
            failed = state.failed_edges[: plan.max_boundary]
            edges = [e for e in failed if not (assembled[e[1]] and e[1] not in state.phis)]
            bisect = _bisect_batched if plan.batched else _bisect_pointwise
            bisect(mech, edges, state, plan.refine, grid.idx, boundary, stall=plan.stall)
        bar.update(plan.total - bar.n)
    except KeyboardInterrupt:
        # Ctrl-C: keep what is classified so far (the caller sees extra["interrupted"])
        interrupted = True
    bar.close()
    computed = None
    if interrupted:  # the points the fill reached (solved or tried); the others are not computed
        computed = assembled.copy()
        if state.attempts:
            computed[tuple(np.array(list(state.attempts)).T)] = True
    counts = classify_grid(assembled, Jw, Jv, ref, gain_measure, plan.expected, plan.rtol)
    res = SweepResult(
        name=getattr(mech, "name", ""),
        variables=grid.idx,
        values=grid.values,
        base=tuple(grid.base),
        expected=plan.expected,
        assembled=assembled,
        rotational=counts["rotational"],
        translational=counts["translational"],
        self_motion=counts["self_motion"],
        gain_measure=gain_measure,
        rotation_measure=counts["rotation_measure"],
        translation_measure=counts["translation_measure"],
        boundary=np.array(boundary, dtype=float).reshape(-1, len(grid.idx) + 1),
        extra={"labels": plan.labels, "interrupted": interrupted, "chunks": plan.chunks},
        computed=computed,
    )
    if plan.out_path is not None:
        # a partial map never replaces a complete one: it goes to the .partial name
        dest = partial_path(plan.out_path) if interrupted else plan.out_path
        res.save(dest)
        if dest.suffix.lower() == ".zarr":
            res = SweepResult.load(dest)
        res.extra["path"] = str(dest)
    return res
