"""Sweeps: a grid of configurations classified, with continuation along the assembly branch,
the located ends of the branch (folds: gain singularities) and the DOF counts through the kernels."""

from __future__ import annotations

import numpy as np

from .continuation import closed_sweep
from .orchestrate import closed_chunked_sweep, serial_sweep
from .plan import plan_sweep
from .result import SweepResult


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
    scheduler=None,
    chunks=None,
    out=None,
) -> SweepResult:
    """Classify a grid of configurations of a mechanism.

    Args:
        mech: a name, a serial chain or a closed-loop mechanism.
        variables: ``{index: values}`` for the swept actuated (joint) variables: any number of
            them (at most ``n_inputs``); the result's arrays have the grid's shape, one axis per
            variable in this order.
        base: the configuration of the other variables (default: the default one).
        rtol: the rank tolerance of the DOF counts (default: the policy's round-off level, as
            :func:`classify`).
        progress: show a progress bar (default: when there are more than 2000 points); it
            advances chunk by chunk.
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
        scheduler: where the chunks run: ``None`` (in this process, one chunk after another; no
            Dask needed), ``"threads"`` or ``"processes"`` (Dask's local schedulers), a
            ``distributed.Client``, or a scheduler address ``"tcp://host:port"`` (connected for
            the sweep, then closed; an address that does not answer within 5 s,
            :data:`~screwsym.singularities.chunked.CONNECT_TIMEOUT`, is an :class:`InputError`).
            With one thread per worker, give the workers ``NUMBA_NUM_THREADS=1`` (the kernels'
            threads would oversubscribe the cores). Dask's nanny starts its workers with
            ``MALLOC_TRIM_THRESHOLD_=65536``; with chunks of 54,000 points that made chunks up to
            2.5× slower here (large temporaries turned into fresh pages), with the default
            chunks no difference was measured (Dask's config key
            ``distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_`` set to None before the
            cluster starts leaves glibc's default).
        chunks: the chunk lengths along the grid axes: ``None``/``"auto"`` (at most 16,384 points
            a chunk), one int for every axis, or one int per swept variable.
        out: ``None``, a ``.zarr`` directory or a ``.npz`` file. Zarr: every chunk is written to
            the store as it is classified (from the workers: the path must be visible to them),
            and the result's per-point arrays are lazy dask arrays reading the store, so a map
            never needs to fit in memory (:meth:`SweepResult.load` opens it again). ``.npz``:
            the chunks go to a temporary Zarr store next to the file (deleted after), which is
            then streamed into the ``.npz`` array by array, in slabs of at most 2 MB; the
            result memory-maps the file (:meth:`SweepResult.load`).

    Serial chains: each chunk builds its configurations, the batched Jacobian
    (:meth:`~screwsym.mechanisms.serial.SerialChain.jacobian_batch`) and runs the generated
    kernels. Every point's arithmetic is independent of the others in its chunk, so the result
    is the same (bit for bit) for every scheduler and chunking.

    Closed loops are solved with continuation: a flood fill from the grid point nearest
    ``base``, each Newton solve starting from an assembled neighbour's solution, so the sweep
    follows the assembly branch of the base configuration; points it cannot reach are left
    unassembled (a point that fails is tried again from another assembled neighbour, three
    times at most). The batched method solves each front of the fill (the points the
    previous front queued) in one batch, then replays the front in queue order, so it queues
    the same points from the same starts as the per-point fill. Ĵ (eq. 16) and the DOF counts are then computed
    for the whole grid at once, through the generated kernels (``omega_basis_ndof``).

    Closed loops with a ``scheduler`` (two or more variables): the chunk-boundary grid lines
    (the points with all but at most one coordinate on a chunk's first index) are filled
    first, in this process, from the base point; then every chunk continues the fill from the
    assembled points on or next to it, in parallel, and rounds repeat while a chunk reaches a
    neighbouring chunk's unassembled points. A point's Newton start may then come from another
    neighbour than in the in-process fill: the result differs only where that changes the
    solution, i.e. where the branch is ambiguous (near folds, where two sheets of solutions
    meet, or where a point is only reached after three failed attempts). Each chunk's worker
    computes eq. (16) and the counts of its new points and writes them to the store, and keeps
    the chunk's fill state (assembled, attempts, φ, solve order) in a scratch group of the store
    (deleted at the end); this process holds only the boundary lines' points, the next round's
    sources and the first ``max_boundary`` failed segments, and finds the jumps between sheets
    and bisects from the store chunk by chunk, so its memory grows with the lines, not with the
    grid. Without ``out`` (or with ``.npz``) the store is a temporary one, next to the ``.npz``
    or in the temporary folder (which distributed workers must then see). One swept variable:
    the line is filled in this process.

    Examples:
        >>> import numpy as np
        >>> from screwsym.singularities import sweep
        >>> s = sweep("2r", {1: np.linspace(-1.0, 1.0, 5)}, progress=False)
        >>> s.rotational.tolist(), s.translational.tolist()
        ([2, 2, 2, 2, 2], [0, 0, 0, 0, 0])
    """
    from tqdm.auto import tqdm

    plan = plan_sweep(
        mech,
        variables,
        base=base,
        rtol=rtol,
        progress=progress,
        expected=expected,
        refine=refine,
        max_boundary=max_boundary,
        method=method,
        stall=stall,
        scheduler=scheduler,
        chunks=chunks,
        out=out,
    )
    name = getattr(plan.mech, "name", "")
    bar = tqdm(total=plan.total, disable=not plan.show_progress, desc=f"sweep {name}", unit="pt")
    try:
        if plan.serial:
            return serial_sweep(plan, bar)
        if plan.scheduler is not None:
            return closed_chunked_sweep(plan, bar)
        return closed_sweep(plan, bar)
    except BaseException:
        if hasattr(bar, "leave"):
            bar.leave = False  # erased: an error's message is then one line (the CLI's contract)
        bar.close()
        raise
