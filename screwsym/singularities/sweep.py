"""Sweeps: a grid of configurations classified, with continuation along the assembly branch,
the located ends of the branch (folds: gain singularities) and the DOF counts through the kernels."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConvergenceError, InputError, SingularConfigurationError

# --------------------------------------------------------------------------- sweeps


@dataclass(frozen=True)
class SweepResult:
    """A grid of configurations classified (:func:`sweep`).

    Arrays have the grid's shape (one axis per swept variable).

    Attributes:
        name: the mechanism's name.
        variables: indices of the swept actuated (or joint) variables.
        values: the grid values, one 1-D array per swept variable.
        base: the configuration the other variables keep.
        expected: the generic ``(r0, t0)``.
        assembled: the loops close there (closed loops; always true for serial chains).
        rotational, translational, self_motion: DOF counts (−1 where not defined).
        gain_measure: ``det Jηφ`` over the product of its row norms (closed loops; its zero
            set is the gain singularity, and it changes sign across it); NaN where not assembled.
        rotation_measure: the r0-th singular value of Jω over the reference magnitude (its
            zero set is a loss of a rotational DOF); NaN where not defined.
        translation_measure: the t0-th singular value of B over the reference magnitude.
        boundary: ``(K, v + 1)`` rows ``(swept values..., gain measure)``: where the assembly
            branch ends between grid points (closed loops; empty when nothing ends inside the
            grid). A gain measure near 0 there is a fold: a gain singularity.
    """

    name: str
    variables: tuple[int, ...]
    values: tuple[np.ndarray, ...]
    base: tuple
    expected: tuple[int, int]
    assembled: np.ndarray
    rotational: np.ndarray
    translational: np.ndarray
    self_motion: np.ndarray
    gain_measure: np.ndarray
    rotation_measure: np.ndarray
    translation_measure: np.ndarray
    boundary: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    extra: dict = field(default_factory=dict)

    @property
    def loss(self) -> np.ndarray:
        """Grid points classified as loss singularities (at ``rtol``)."""
        r0, t0 = self.expected
        ok = self.rotational >= 0
        return ok & ((self.rotational < r0) | (self.translational < t0) | (self.self_motion > 0))

    def plot(self, path, *, title: str | None = None, dpi: int | None = None):
        """Draw the singular sets (:func:`screwsym.figures.sweep_figure`; PNG/PDF by suffix)."""
        from ..figures import sweep_figure

        return sweep_figure(self, path, title=title, dpi=dpi)

    def to_dict(self) -> dict:
        """The per-point data and the located branch ends, JSON-ready (NaN → ``None``).

        ``grid`` has one list of values per swept variable; the per-point arrays
        (``assembled``, ``rotational``, ``translational``, ``self_motion``, ``loss`` and the three
        measures) are nested lists of the grid's shape (first index: first variable).
        ``boundary`` rows are ``{"at": [values...], "gain_measure": m, "fold": |m| < 0.05}``.
        """

        def arr(a):
            a = np.asarray(a)
            if a.dtype.kind == "f":
                return np.where(np.isfinite(a), a, np.nan).astype(object).tolist() if a.size else []
            return a.tolist()

        def clean(x):
            if isinstance(x, list):
                return [clean(v) for v in x]
            if isinstance(x, float) and not np.isfinite(x):
                return None
            return x

        b = np.asarray(self.boundary, float).reshape(-1, len(self.values) + 1)
        return {
            "name": self.name,
            "variables": [int(i) for i in self.variables],
            "labels": [str(x) for x in (self.extra.get("labels") or [])],
            "base": [float(x) for x in self.base],
            "expected": [int(x) for x in self.expected],
            "shape": [int(len(v)) for v in self.values],
            "grid": [[float(x) for x in v] for v in self.values],
            "assembled": np.asarray(self.assembled, bool).tolist(),
            "rotational": np.asarray(self.rotational, int).tolist(),
            "translational": np.asarray(self.translational, int).tolist(),
            "self_motion": np.asarray(self.self_motion, int).tolist(),
            "loss": np.asarray(self.loss, bool).tolist(),
            "gain_measure": clean(arr(self.gain_measure)),
            "rotation_measure": clean(arr(self.rotation_measure)),
            "translation_measure": clean(arr(self.translation_measure)),
            "boundary": [
                {
                    "at": [float(x) for x in row[:-1]],
                    "gain_measure": None if not np.isfinite(row[-1]) else float(row[-1]),
                    "fold": bool(np.isfinite(row[-1]) and abs(row[-1]) < 0.05),
                }
                for row in b
            ],
        }

    _POINT_FIELDS = (
        "assembled",
        "rotational",
        "translational",
        "self_motion",
        "loss",
        "gain_measure",
        "rotation_measure",
        "translation_measure",
    )

    def save(self, path) -> list:
        """Write the per-point data and the branch ends to ``path`` (``.npz`` or ``.csv``).

        ``.npz``: arrays ``grid0`` (``grid1``), the per-point arrays of the grid's shape,
        ``variables``, ``base``, ``expected`` and ``boundary`` (K, v + 1). ``.csv``: one row per
        grid point (the swept values, then the per-point fields; empty where undefined), and
        the branch ends in ``<stem>-boundary.csv`` (the swept values, ``gain_measure``,
        ``fold``). Files are replaced atomically; the folder must exist. Returns the paths.

        Raises:
            InputError: another suffix.
        """
        import csv
        import io as _io

        from ..latex import atomic_write

        path = Path(path)
        labels = [str(x) for x in (self.extra.get("labels") or [f"q{i}" for i in self.variables])]
        cols = [f"x{k}" for k in range(len(self.values))]
        b = np.asarray(self.boundary, float).reshape(-1, len(self.values) + 1)
        suffix = path.suffix.lower()
        if suffix == ".npz":
            buf = _io.BytesIO()
            arrays = {f"grid{k}": np.asarray(v, float) for k, v in enumerate(self.values)}
            arrays.update({f: np.asarray(getattr(self, f)) for f in self._POINT_FIELDS})
            arrays.update(
                variables=np.asarray(self.variables, int),
                labels=np.asarray(labels, dtype="U"),
                base=np.asarray(self.base, float),
                expected=np.asarray(self.expected, int),
                boundary=b,
            )
            np.savez(buf, **arrays)
            return [atomic_write(path, buf.getvalue())]
        if suffix != ".csv":
            raise InputError(f"sweep output: expected a .npz or .csv file, got {path.name!r}")

        def cell(x):
            if isinstance(x, bool | np.bool_):
                return int(x)
            if isinstance(x, float | np.floating):
                return "" if not np.isfinite(x) else repr(float(x))
            return int(x) if isinstance(x, np.integer) else x

        def table(header, rows) -> str:
            out = _io.StringIO()
            w = csv.writer(out, lineterminator="\n")
            w.writerow(header)
            w.writerows([[cell(x) for x in r] for r in rows])
            return out.getvalue()

        header = [f"{c}:{lab}" if lab else c for c, lab in zip(cols, labels, strict=False)]
        rows = []
        for pos in np.ndindex(*self.assembled.shape):
            rows.append(
                [self.values[k][pos[k]] for k in range(len(self.values))]
                + [getattr(self, f)[pos] for f in self._POINT_FIELDS]
            )
        main = table(header + list(self._POINT_FIELDS), rows)
        bpath = path.with_name(path.stem + "-boundary.csv")
        brows = [list(r[:-1]) + [r[-1], bool(np.isfinite(r[-1]) and abs(r[-1]) < 0.05)] for r in b]
        side = table(header + ["gain_measure", "fold"], brows)
        atomic_write(path, main)
        atomic_write(bpath, side)
        return [path, bpath]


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


def _store(state: _State, pos, Jeth, Jeph, Jwt, Jwp, Jvt, Jvp) -> None:
    """Eq. (16) and the measures at one assembled point (the per-point path)."""
    state.gain_measure[pos] = _gain_measure(Jeph)
    try:
        X = np.linalg.solve(Jeph, Jeth)
        state.Jw[pos] = Jwt - Jwp @ X
        state.Jv[pos] = Jvt - Jvp @ X
        state.ref[pos] = (
            max(np.abs(Jwt).max(), np.abs(Jwp @ X).max()),
            max(np.abs(Jvt).max(), np.abs(Jvp @ X).max()),
        )
    except np.linalg.LinAlgError:
        pass


def _store_batch(state: _State, positions: list, n: int, Jeth, Jeph, Jw, Jv) -> None:
    """Eq. (16) and the measures at assembled points, from the blocks of their last Newton
    evaluation (the same expressions :meth:`jacobian_blocks` evaluates)."""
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
            state.ref[pos] = (
                max(np.abs(Jwt[k]).max(), np.abs(Jwp[k] @ X1).max()),
                max(np.abs(Jvt[k]).max(), np.abs(Jvp[k] @ X1).max()),
            )
        return
    WX, VX = Jwp @ X, Jvp @ X
    state.Jw[sel] = Jwt - WX
    state.Jv[sel] = Jvt - VX
    state.ref[sel] = np.stack(
        [
            np.maximum(np.abs(Jwt).max(axis=(1, 2)), np.abs(WX).max(axis=(1, 2))),
            np.maximum(np.abs(Jvt).max(axis=(1, 2)), np.abs(VX).max(axis=(1, 2))),
        ],
        axis=-1,
    )


def _queue_neighbours(state: _State, pos, phi, queued: set, attempts: dict, out: list) -> None:
    """Queue the unassembled neighbours of a solved point, starting from its solution."""
    shape = state.shape
    for k in range(len(shape)):
        for step in (-1, 1):
            nb = list(pos)
            nb[k] += step
            nb = tuple(nb)
            # a point that failed from one neighbour is tried again from another (3 at most)
            if 0 <= nb[k] < shape[k] and not state.assembled[nb] and nb not in queued and attempts.get(nb, 0) < 3:
                queued.add(nb)
                out.append((nb, phi, pos))


def _continue_pointwise(mech, seed, state: _State) -> None:
    """The flood fill, one ``solve_passive`` per point (a FIFO queue)."""
    queue = [(seed, None, None)]
    queued = {seed}
    attempts: dict = {}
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
        _store(state, pos, *mech.jacobian_blocks(list(q), sol.phi))
        state.assembled[pos] = True
        _queue_neighbours(state, pos, sol.phi, queued, attempts, queue)


def _continue_batched(mech, seed, state: _State, *, stall=None) -> None:
    """The same flood fill by fronts: every item the previous front queued is solved in one
    batch (their starts are fixed when they are queued), then the front is replayed in queue
    order (assembled flags, attempts, the next front), exactly as the FIFO queue would."""
    n = mech.n_inputs
    front = [(seed, None, None)]
    queued = {seed}
    attempts: dict = {}
    while front:
        theta = np.array([state.config_at(pos) for pos, _, _ in front])
        # the seed (the first front, alone) from the mechanism's default start, as solve_passive
        # does it (a leg mechanism: continuation from its home pose); later fronts from neighbours
        starts = None if front[0][1] is None else np.array([start for _, start, _ in front], dtype=float)
        sol = mech.solve_passive_batch(theta, starts, stall=stall)
        good = np.flatnonzero(sol.converged)
        _store_batch(state, [front[k][0] for k in good], n, *(b[good] for b in sol.blocks))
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


def sweep(
    mech,
    variables: dict[int, np.ndarray] | list[tuple[int, np.ndarray]],
    *,
    base=None,
    rtol: float | None = None,
    progress: bool | None = None,
    expected=None,
    refine: int = 14,
    max_boundary: int = 2000,
    method: str = "auto",
    stall: int | None = None,
) -> SweepResult:
    """Classify a grid of configurations of a mechanism.

    Args:
        mech: a name, a serial chain or a closed-loop mechanism.
        variables: ``{index: values}`` for one or two swept actuated (joint) variables.
        base: the configuration of the other variables (default: the default one).
        rtol: the rank tolerance of the DOF counts (default: the policy's round-off level, as
            :func:`classify`).
        progress: show a progress bar (default: when there are more than 2000 points).
        refine: bisection steps locating where the assembly branch ends between an
            assembled grid point and a neighbour it cannot reach (0: off); the results are
            :attr:`SweepResult.boundary`, with det Jηφ there (→ 0 at a fold: a gain singularity).
        method: closed loops: ``"batched"`` (Newton steps over whole fronts of the grid at once,
            :meth:`~screwsym.mechanisms.closed_loop.ClosedLoopMechanism.solve_passive_batch`),
            ``"pointwise"`` (one ``solve_passive`` per point), or ``"auto"``: batched when the
            mechanism has a batched solve (:class:`ClosedLoopMechanism` and the leg mechanisms of
            mechanism files do). Both visit the points in the same order from the same starts.
        stall: batched only: also stop a Newton solve whose residual has not reached a new
            minimum for this many steps (None: off; every failing solve runs the step limit, as
            the per-point one does, so the two methods give the same branch).

    Closed loops are solved with continuation: a flood fill from the grid point nearest
    ``base``, each Newton solve starting from an assembled neighbour's solution, so the sweep
    follows the assembly branch of the base configuration; points it cannot reach are left
    unassembled (a point that fails is tried again from another assembled neighbour, three
    times at most). The batched method solves each front of the fill (the points the
    previous front queued) in one batch, then replays the front in queue order, so it queues
    the same points from the same starts as the per-point fill. Ĵ (eq. 16) and the DOF counts are then computed
    for the whole grid at once, through the generated kernels (``omega_basis_ndof``).
    """
    from tqdm.auto import tqdm

    from ..mechanisms import get
    from ..mechanisms.base import check_configuration

    if isinstance(mech, str):
        mech = get(mech)
    items = list(variables.items()) if isinstance(variables, dict) else list(variables)
    if method not in ("auto", "batched", "pointwise"):
        raise InputError(f"method: expected 'auto', 'batched' or 'pointwise', got {method!r}")
    if stall is not None and (isinstance(stall, bool) or not isinstance(stall, int | np.integer) or stall < 1):
        raise InputError(f"stall: expected a positive integer or None, got {stall!r}")
    if not 1 <= len(items) <= 2:
        raise InputError("variables: sweep one or two variables")
    idx = tuple(int(i) for i, _ in items)
    vals = tuple(np.asarray(v, dtype=float).reshape(-1) for _, v in items)
    serial = not mech.n_passive
    if method == "batched" and not serial and not hasattr(mech, "solve_passive_batch"):
        raise InputError(f"method: {getattr(mech, 'name', 'this mechanism')!r} has no batched solve; use 'pointwise'")
    nvar = mech.n_inputs
    for i in idx:
        if not 0 <= i < nvar:
            raise InputError(f"variables: index {i} outside 0..{nvar - 1}")
    base = np.asarray(
        [
            float(x)
            for x in check_configuration(
                "base", base if base is not None else mech.default_configuration, nvar, owner=mech.name
            )
        ]
    )
    shape = tuple(len(v) for v in vals)
    total = int(np.prod(shape))
    exp = expected if expected is not None else mech.generic_ranks()
    show = progress if progress is not None else total > 2000
    n = nvar
    Jw = np.full(shape + (3, n), np.nan)
    Jv = np.full(shape + (3, n), np.nan)
    ref = np.full(shape + (2,), np.nan)
    gain_measure = np.full(shape, np.nan)
    assembled = np.zeros(shape, dtype=bool)

    def config_at(pos):
        q = base.copy()
        for k, i in enumerate(idx):
            q[i] = vals[k][pos[k]]
        return q

    bar = tqdm(total=total, disable=not show, desc=f"sweep {getattr(mech, 'name', '')}", unit="pt")
    boundary: list = []
    interrupted = False
    try:
        if serial:
            for pos in np.ndindex(shape):
                J = mech.jacobian(list(config_at(pos)))
                Jw[pos], Jv[pos] = J.re, J.du
                ref[pos] = (np.abs(J.re).max(), np.abs(J.du).max())
                assembled[pos] = True
                bar.update()
        else:
            use_batch = method == "batched" or (method == "auto" and hasattr(mech, "solve_passive_batch"))
            state = _State(shape, config_at, Jw, Jv, ref, gain_measure, assembled, bar)
            seed = tuple(int(np.argmin(np.abs(vals[k] - base[i]))) for k, i in enumerate(idx))
            if use_batch:
                _continue_batched(mech, seed, state, stall=stall)
            else:
                _continue_pointwise(mech, seed, state)
            _sheet_jumps(state)
            if refine:
                edges = [
                    e for e in state.failed_edges[:max_boundary] if not (assembled[e[1]] and e[1] not in state.phis)
                ]
                bisect = _bisect_batched if use_batch else _bisect_pointwise
                bisect(mech, edges, state, refine, idx, boundary, stall=stall)
            bar.update(total - bar.n)
    except KeyboardInterrupt:
        # Ctrl-C: keep what is classified so far (the caller sees extra["interrupted"])
        interrupted = True
    bar.close()
    gain_tol = rtol if rtol is not None else 1e-12
    ok = assembled & np.isfinite(Jw).all(axis=(-2, -1)) & (np.abs(gain_measure) > gain_tol if not serial else True)
    rot = np.full(shape, -1, dtype=int)
    tra = np.full(shape, -1, dtype=int)
    slf = np.full(shape, -1, dtype=int)
    rot_m = np.full(shape, np.nan)
    tra_m = np.full(shape, np.nan)
    if ok.any():
        A = Jw[ok]
        V = Jv[ok]
        R = ref[ok]
        r0, t0 = exp
        # the measures: the r0-th singular value of Jω, and the t0-th of B = Jv N with N the
        # last n − r0 right singular vectors of Jω (continuous across the grid)
        _, sw, vt = np.linalg.svd(A, full_matrices=True)
        if r0 >= 1:
            rot_m[ok] = sw[:, r0 - 1] / R[:, 0]
        if t0 >= 1 and n > r0:
            N = vt[:, r0:, :].transpose(0, 2, 1)
            sb = _svals(V @ N)
            tra_m[ok] = (sb[:, t0 - 1] if sb.shape[1] >= t0 else np.zeros(len(A))) / R[:, 1]
        # the DOF counts through the generated kernels: the policy's decisions, with the same
        # reference magnitudes (eq. 16's terms) as classify()
        import screwsym_kernels as K

        kinds = K.omega_basis_ndof(np.concatenate([A, V], axis=-2), rtol=rtol, reference=R).kinds
        rot[ok] = (kinds == K.KIND_SCREW).sum(axis=-1)
        tra[ok] = (kinds == K.KIND_TRANSLATION).sum(axis=-1)
        slf[ok] = (kinds == K.KIND_SELF_MOTION).sum(axis=-1)
    return SweepResult(
        name=getattr(mech, "name", ""),
        variables=idx,
        values=vals,
        base=tuple(base),
        expected=tuple(exp),
        assembled=assembled,
        rotational=rot,
        translational=tra,
        self_motion=slf,
        gain_measure=gain_measure if not serial else np.full(shape, np.nan),
        rotation_measure=rot_m,
        translation_measure=tra_m,
        boundary=np.array(boundary, dtype=float).reshape(-1, len(idx) + 1),
        extra={
            "labels": [str((mech.variables if not serial else range(n))[i]) for i in idx],
            "interrupted": interrupted,
        },
    )
