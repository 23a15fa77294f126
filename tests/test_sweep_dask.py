"""Chunked sweeps on Dask: the vectorised serial Jacobian against the per-point one and
modern_robotics; N-D serial sweeps on a two-worker distributed.LocalCluster and on Dask's local
schedulers against the in-process sweep, point for point; the Zarr store; closed loops seeded from
the chunk-boundary lines against the in-process fill; argument errors; lazy imports."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import modern_robotics as mr
import numpy as np
import pytest

from screwsym.errors import InputError, KindError, ShapeError
from screwsym.jacobians import dh_forward
from screwsym.mechanisms import get
from screwsym.mechanisms.base import dof_counts
from screwsym.mechanisms.serial import UR5_DH, SerialChain
from screwsym.se3 import vee
from screwsym.singularities import SweepResult, sweep

ROOT = Path(__file__).resolve().parents[1]
FIELDS = ("assembled", "rotational", "translational", "self_motion", "loss", "rotation_measure", "translation_measure")
# 4 of the UR5's 6 joints, 5·3·5·3 = 225 configurations: regular ones and losses (the elbow
# straight at q3 = 0, the wrist aligned at q5 = 0), at the UR5's regular base
UR5_BASE = [0.1, -1.2, 1.4, -0.6, 1.1, 0.3]
UR5_GRID = {
    1: np.linspace(-1.5, 1.5, 5),
    2: np.linspace(-0.5, 0.5, 3),
    4: np.linspace(-1.0, 1.0, 5),
    3: np.linspace(-2.0, 2.0, 3),
}


@pytest.fixture(scope="module")
def client():
    """Two worker processes, one thread each: the tasks, the mechanism and the results cross
    process boundaries (pickled) as on a real cluster; the workers start in about a second."""
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
        ) as cluster,
        distributed.Client(cluster) as c,
    ):
        yield c


@pytest.fixture(scope="module")
def ur5_inprocess():
    return sweep("ur5", UR5_GRID, base=UR5_BASE, progress=False)


def _assert_identical(a, b):
    """Every per-point field equal bit for bit (NaN where NaN)."""
    for f in FIELDS:
        x, y = np.asarray(getattr(a, f)), np.asarray(getattr(b, f))
        assert x.shape == y.shape == tuple(len(v) for v in a.values), f
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), f


# --------------------------------------------------------------------------- jacobian_batch


def _chains():
    S = np.array([[0, 0, 1, 0, 0, 0], [0, 1, 0, -1, 0, 0], [1, 0, 0, 0, 0.5, -0.2], [0, 0, 0, 0, 0, 1]], float)
    return [
        get("ur5"),
        get("rrr"),
        get("2r"),
        SerialChain("poe_rrrp", home_screws=S),
        SerialChain("dh_mod", dh=UR5_DH, joint_types="RRPRRP", dh_convention="modified"),
        SerialChain("dh_std_p", dh=UR5_DH, joint_types="RPRRPR"),
    ]


def _home_screws(chain) -> np.ndarray:
    """(6, n) space screws at q = 0: the PoE rows, or the DH frames' z axes at q = 0."""
    if chain.home_screws is not None:
        return np.asarray(chain.home_screws, float).T
    frames = dh_forward(chain.dh, np.zeros(chain.n_joints), chain.joint_types, chain.dh_convention)
    shift = 1 if chain.dh_convention == "modified" else 0
    cols = []
    for i, jt in enumerate(chain.joint_types):
        F = frames[i + shift]
        R, o = F.re, vee(F.du @ F.re.T)
        z = R[:, 2]
        cols.append(np.concatenate([z, np.cross(o, z)]) if jt == "R" else np.concatenate([0 * z, z]))
    return np.array(cols).T


@pytest.mark.parametrize("chain", _chains(), ids=lambda c: c.name)
def test_jacobian_batch_equals_the_per_point_jacobian_and_modern_robotics(chain):
    """(..., n) → (..., 6, n) [ω; v]: against jacobian() at every configuration (same frame and
    conventions), and against modern_robotics.JacobianSpace (PoE of the home screws)."""
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (3, 4, chain.n_joints))
    J = chain.jacobian_batch(q)
    assert J.shape == (3, 4, 6, chain.n_joints) and J.dtype == float
    Slist = _home_screws(chain)
    for pos in np.ndindex(3, 4):
        Jp = chain.jacobian(list(q[pos]))
        np.testing.assert_allclose(J[pos], np.concatenate([Jp.re, Jp.du]), rtol=0, atol=1e-12)
        np.testing.assert_allclose(J[pos], mr.JacobianSpace(Slist, q[pos]), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(chain.jacobian_batch(q[1, 2]), J[1, 2])


def test_jacobian_batch_rejects_bad_input():
    ur5 = get("ur5")
    with pytest.raises(ShapeError, match=r"q: expected joint values of shape \(\.\.\., 6\)"):
        ur5.jacobian_batch(np.zeros((4, 5)))
    with pytest.raises(KindError, match="q: expected a float array"):
        ur5.jacobian_batch(np.array([["0"] * 6]))
    with pytest.raises(InputError, match="q: expected finite numbers"):
        ur5.jacobian_batch(np.full((2, 6), np.nan))


# --------------------------------------------------------------------------- serial sweeps


def test_nd_serial_sweep_counts_equal_the_per_point_decisions(ur5_inprocess):
    """The 4-D map's shape and, at every point, the counts of the per-point path
    (jacobian() and dof_counts(): the policy's decisions through principal.decide)."""
    res = ur5_inprocess
    assert res.rotational.shape == (5, 3, 5, 3) and res.variables == (1, 2, 4, 3)
    assert 0 < res.loss.sum() < res.loss.size  # regular points and losses
    ur5 = get("ur5")
    keys = list(UR5_GRID)
    for pos in np.ndindex(res.rotational.shape):
        q = list(UR5_BASE)
        for k, i in enumerate(keys):
            q[i] = float(UR5_GRID[i][pos[k]])
        r, t = dof_counts(ur5.jacobian(q), ur5.reference_scale(q))
        assert (res.rotational[pos], res.translational[pos]) == (r, t), pos
        assert res.self_motion[pos] == 6 - r - t


def test_distributed_sweep_equals_the_in_process_one(client, ur5_inprocess):
    """On the two-worker cluster, in chunks of another shape than in-process (one chunk there):
    the same counts and measures, bit for bit: each point's arithmetic (the batched Jacobian,
    LAPACK per matrix, the kernels per configuration) does not depend on the chunk it is in."""
    assert ur5_inprocess.extra["chunks"] == (5, 3, 5, 3)
    res = sweep("ur5", UR5_GRID, base=UR5_BASE, progress=False, scheduler=client, chunks=(2, 3, 4, 2))
    assert res.extra["chunks"] == (2, 3, 4, 2)
    _assert_identical(res, ur5_inprocess)


def test_scheduler_by_address_and_zarr_output_round_trip_lazily(client, ur5_inprocess, tmp_path):
    address = client.scheduler.address
    assert address.startswith("tcp://")
    path = tmp_path / "map.zarr"
    res = sweep("ur5", UR5_GRID, base=UR5_BASE, progress=False, scheduler=address, chunks=(3, 2, 5, 2), out=str(path))
    da = pytest.importorskip("dask.array")
    # the result holds lazy arrays reading the store, not copies
    for f in FIELDS:
        assert isinstance(getattr(res, f), da.Array), f
    assert res.rotational.chunks == ((3, 2), (2, 1), (5,), (2, 1))
    _assert_identical(res, ur5_inprocess)
    again = SweepResult.load(path)
    _assert_identical(again, ur5_inprocess)
    assert again.extra["complete"] and again.values[2].tolist() == UR5_GRID[4].tolist()
    assert (again.name, again.variables, again.expected) == ("ur5", (1, 2, 4, 3), (3, 3))
    with pytest.raises(InputError, match="is the store this result reads"):
        again.save(path)
    copy = tmp_path / "copy.zarr"
    again.save(copy)
    _assert_identical(SweepResult.load(copy), ur5_inprocess)
    # the arrays read the store when computed: a value changed there shows through
    import zarr

    zarr.open_group(str(path), mode="r+")["rotational"][0, 0, 0, 0] = 9
    assert int(res.rotational[0, 0, 0, 0].compute()) == 9 and int(res.rotational[1, 0, 0, 0].compute()) == 3


@pytest.mark.parametrize("scheduler", ["threads", "processes"])
def test_local_dask_schedulers_equal_the_in_process_sweep(scheduler, ur5_inprocess):
    res = sweep("ur5", UR5_GRID, base=UR5_BASE, progress=False, scheduler=scheduler, chunks=(1, 3, 2, 3))
    _assert_identical(res, ur5_inprocess)


def test_npz_output_and_the_progress_bar_follows_the_chunks(tmp_path, monkeypatch, ur5_inprocess):
    import tqdm.auto

    steps = []

    class Bar:
        def __init__(self, *args, total=0, **kwargs):
            self.n = 0

        def update(self, k=1):
            steps.append(k)
            self.n += k

        def close(self):
            pass

    monkeypatch.setattr(tqdm.auto, "tqdm", Bar)
    path = tmp_path / "map.npz"
    res = sweep("ur5", UR5_GRID, base=UR5_BASE, progress=True, chunks=(2, 3, 5, 3), out=path)
    assert steps == [90, 90, 45]  # one update per chunk, by its points
    _assert_identical(SweepResult.load(path), ur5_inprocess)
    _assert_identical(res, ur5_inprocess)


def test_cli_sweep_with_scheduler_chunks_and_zarr(client, tmp_path, capsys, ur5_inprocess):
    from screwsym.cli import main

    out = tmp_path / "m.zarr"
    argv = ["singularities", "ur5", "--config", *map(str, UR5_BASE), "--sweep", "1", "-1.5", "1.5", "5"]
    argv += ["--sweep", "2", "-0.5", "0.5", "3", "--sweep", "4", "-1", "1", "5", "--sweep", "3", "-2", "2", "3"]
    assert main(argv + ["--scheduler", client.scheduler.address, "--chunks", "3", "--out", str(out), "--json"]) == 0
    import json

    d = json.loads(capsys.readouterr().out)
    ref = ur5_inprocess
    assert d["points"] == 225 and d["loss"] == int(ref.loss.sum()) and d["out"] == [str(out)]
    assert np.array_equal(np.asarray(d["sweep"]["translational"]), ref.translational)
    _assert_identical(SweepResult.load(out), ref)


# --------------------------------------------------------------------------- closed loops


def _agreement(a, b):
    both = a.assembled & b.assembled
    counts = [(np.asarray(getattr(a, f)) != np.asarray(getattr(b, f))).sum() for f in ("rotational", "translational")]
    return int((a.assembled != b.assembled).sum()), [int(c) for c in counts], both


def test_3rps_chunked_fill_agrees_with_the_in_process_fill(client):
    """The 3-RPS over the report's range (the branch ends inside the grid, folds), 24×24 in 9
    chunks on the cluster. Asserted: the assembled sets differ at ≤ 1% of the grid points
    (observed: 0–2 of 576), the rotational and translational counts differ at ≤ 1% (the same
    points), loss flags likewise; both find branch ends with folds."""
    grid = {0: np.linspace(0.3, 1.8, 24), 1: np.linspace(0.3, 1.8, 24)}
    a = sweep("3rps", grid, progress=False)
    b = sweep("3rps", grid, progress=False, scheduler=client, chunks=8)
    assert a.assembled.sum() > 250 and not a.assembled.all()
    n_asm, n_counts, _ = _agreement(a, b)
    assert n_asm <= 0.01 * a.assembled.size, n_asm
    assert max(n_counts) <= 0.01 * a.assembled.size, n_counts
    assert int((a.loss != b.loss).sum()) <= 0.01 * a.assembled.size
    assert (np.abs(b.boundary[:, -1]) < 0.05).any() and (np.abs(a.boundary[:, -1]) < 0.05).any()


def test_3rps_chunked_fill_equals_the_in_process_fill_where_the_branch_is_unambiguous():
    """Inside the workspace, away from the cusps where continuation along different paths ends
    on different sheets: the same assembled set and counts at every point, and the same
    solution (gain measure within 1e-12), on the threads scheduler in 16 chunks."""
    grid = {0: np.linspace(0.6, 1.3, 24), 1: np.linspace(0.6, 1.3, 24)}
    a = sweep("3rps", grid, progress=False)
    b = sweep("3rps", grid, progress=False, scheduler="threads", chunks=(6, 7))
    for f in ("assembled", "rotational", "translational", "self_motion", "loss"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    ok = a.assembled
    assert 300 < ok.sum() < ok.size  # the branch ends inside this grid too
    assert np.abs(a.gain_measure[ok] - b.gain_measure[ok]).max() <= 1e-12


def test_3rps_sweep_over_all_three_legs():
    """Closed loops in N-D too: a 3-variable grid has the grid's shape, the chunked fill equals
    the in-process one there, and at assembled points the counts are classify()'s (solving the
    passive joints afresh at that point, from the default start)."""
    from screwsym.singularities import classify

    grid = {0: np.linspace(0.7, 1.1, 4), 1: np.linspace(0.8, 1.2, 3), 2: np.linspace(0.75, 1.05, 3)}
    a = sweep("3rps", grid, progress=False)
    b = sweep("3rps", grid, progress=False, scheduler="threads", chunks=2)
    assert a.rotational.shape == (4, 3, 3) and a.assembled.sum() >= 30
    for f in ("assembled", "rotational", "translational", "self_motion"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    ok = np.argwhere(a.assembled & (a.rotational >= 0))
    for pos in map(tuple, ok[[0, len(ok) // 2, -1]]):
        L = classify("3rps", [float(grid[k][pos[k]]) for k in range(3)]).loss
        assert (a.rotational[pos], a.translational[pos], a.self_motion[pos]) == (
            L.rotational,
            L.translational,
            L.self_motion,
        )


# --------------------------------------------------------------------------- arguments, imports


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"scheduler": "thread"}, r"scheduler: expected None, 'threads', 'processes'.*got 'thread'"),
        ({"scheduler": "tcp://"}, r"scheduler: .*got 'tcp://'"),
        ({"scheduler": 8786}, r"scheduler: .*got int"),
        ({"chunks": 0}, r"chunks: chunk lengths must be ≥ 1"),
        ({"chunks": (2, 2)}, r"chunks: expected 3 positive ints"),
        ({"chunks": 2.5}, r"chunks: expected None, 'auto'"),
        ({"chunks": "big"}, r"chunks: expected None, 'auto'"),
        ({"out": "map.txt"}, r"out: expected a path ending in \.zarr .* or \.npz, got 'map.txt'"),
        ({"out": "/nonexistent-folder/map.zarr"}, r"out: the folder '/nonexistent-folder' does not exist"),
    ],
)
def test_bad_scheduler_chunks_and_out_are_input_errors(kwargs, match):
    with pytest.raises(InputError, match=match):
        sweep("ur5", {0: [0.0, 0.1], 1: [0.0], 2: [0.0, 1.0]}, progress=False, **kwargs)


def test_an_address_nobody_listens_at_is_an_input_error():
    dask = pytest.importorskip("dask")
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        with pytest.raises(InputError, match=r"scheduler: cannot connect to 'tcp://127\.0\.0\.1:9'"):
            sweep("ur5", {0: [0.0, 0.1]}, progress=False, scheduler="tcp://127.0.0.1:9")


def test_out_never_replaces_a_folder_that_is_not_a_sweep_store(tmp_path):
    d = tmp_path / "keep.zarr"
    d.mkdir()
    (d / "precious.txt").write_text("x")
    with pytest.raises(InputError, match="exists and is not a sweep store"):
        sweep("ur5", {0: [0.0, 0.1]}, progress=False, out=d)
    assert (d / "precious.txt").exists()
    with pytest.raises(InputError, match="variables: sweep between 1 and 6 variables"):
        sweep("ur5", {}, progress=False)


def test_float_work_and_in_process_sweeps_never_import_dask_distributed_or_zarr(tmp_path):
    path = tmp_path / "j.json"
    path.write_text('{"jacobian": [[1,0,0],[0,1,0],[0,0,1],[0,0.2,0],[0,0,0.3],[0.1,0,0]]}')
    code = (
        "import sys\n"
        "from screwsym.cli import main\n"
        f"assert main(['analyze', {str(path)!r}]) == 0\n"
        "import screwsym\n"
        "from screwsym.singularities import sweep\n"
        "sweep('ur5', {1: [0.0, 0.5], 2: [0.1, 0.2, 0.3]}, progress=False)\n"
        "print(sorted(m for m in ('dask', 'distributed', 'zarr') if m in sys.modules))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.strip().splitlines()[-1] == "[]"


def _client_peak(fn) -> int:
    """The peak of this process's Python allocations (NumPy's included) while ``fn()`` runs."""
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_chunked_closed_loop_sweep_keeps_no_full_grid_arrays_on_the_client(client, tmp_path):
    """The 3-RPS over 100×100 in 4 chunks on the two workers, into a Zarr store: the client's
    peak allocation grows from a 10×10 sweep by less than one full-grid Ĵ (Jω and Jv, 144 bytes
    a point: 1.44 MB) would take; the chunk-boundary lines are all it holds of the grid (396
    points). (Before, it held Ĵ, the measures and every φ of the grid: 68 MB more.)"""
    lo = {0: np.linspace(0.6, 1.3, 10), 1: np.linspace(0.6, 1.3, 10)}
    hi = {0: np.linspace(0.6, 1.3, 100), 1: np.linspace(0.6, 1.3, 100)}
    sweep("3rps", lo, progress=False, scheduler=client, chunks=5, out=tmp_path / "warm.zarr")
    small = _client_peak(lambda: sweep("3rps", lo, progress=False, scheduler=client, chunks=5, out=tmp_path / "a.zarr"))
    res = []
    big = _client_peak(
        lambda: res.append(sweep("3rps", hi, progress=False, scheduler=client, chunks=50, out=tmp_path / "b.zarr"))
    )
    full_jhat = 100 * 100 * 2 * 3 * 3 * 8
    assert big - small < full_jhat, (small, big)
    # the map is all there: a fifth of its points from each end of the continuation checked
    ref = sweep("3rps", {0: hi[0][::20], 1: hi[1][::20]}, progress=False)
    r = res[0]
    for f in ("assembled", "rotational", "translational", "self_motion"):
        assert np.array_equal(np.asarray(getattr(r, f))[::20, ::20], getattr(ref, f)), f


def test_exact_median_by_radix_selection_equals_numpy_median(monkeypatch):
    """The sheet-jump rule's median over a stored map, read in passes (forced through the
    16-bit radix passes by a small candidate limit): np.median of all the values at once."""
    import importlib

    S = importlib.import_module("screwsym.singularities.orchestrate")
    rng = np.random.default_rng(3)
    parts = [rng.exponential(0.05, k) for k in (1000, 1, 2500, 0, 777)]
    parts.append(np.full(300, parts[0][5]))  # ties across the candidates
    parts.append(np.zeros(40))
    monkeypatch.setattr(S, "_SELECT_LIMIT", 16)
    for sel in (parts, parts[:3], parts[1:2], [np.array([0.5, 0.25])]):
        assert S._exact_median(lambda sel=sel: iter(sel)) == np.median(np.concatenate(sel))
    assert S._exact_median(lambda: iter([np.zeros(0)])) is None


def test_npz_loads_with_numpy_and_equals_the_in_process_sweep(tmp_path, ur5_inprocess):
    """Serial and closed-loop sweeps into .npz (a temporary store, streamed): numpy.load reads
    every array, equal to the in-process sweep (serial: bit for bit; closed loop: the same chunked
    sweep without out); the result and SweepResult.load memory-map the large arrays."""
    path = tmp_path / "ur5.npz"
    res = sweep("ur5", UR5_GRID, base=UR5_BASE, progress=False, scheduler="threads", chunks=(2, 3, 2, 3), out=path)
    _assert_identical(res, ur5_inprocess)
    with np.load(path, allow_pickle=False) as f:
        for name in FIELDS:
            assert np.array_equal(f[name], getattr(ur5_inprocess, name), equal_nan=f[name].dtype.kind == "f"), name
        assert f["labels"].tolist() == ["1", "2", "4", "3"] and f["grid2"].tolist() == UR5_GRID[4].tolist()
        assert f["boundary"].shape == (0, 5) and f["expected"].tolist() == [3, 3]
    assert not list(tmp_path.glob(".screwsym-sweep-*"))  # the temporary store is gone
    grid = {0: np.linspace(0.3, 1.8, 16), 1: np.linspace(0.3, 1.8, 16)}
    a = sweep("3rps", grid, progress=False, scheduler="threads", chunks=(5, 6))
    b = sweep("3rps", grid, progress=False, scheduler="threads", chunks=(5, 6), out=tmp_path / "3rps.npz")
    with np.load(tmp_path / "3rps.npz", allow_pickle=False) as f:
        for name in FIELDS + ("gain_measure",):
            assert np.array_equal(f[name], getattr(a, name), equal_nan=f[name].dtype.kind == "f"), name
        assert np.array_equal(f["boundary"], a.boundary) and len(a.boundary)
    _assert_identical(b, a)
    assert not list(tmp_path.glob(".screwsym-sweep-*"))


def test_npz_from_a_store_streams_in_slabs(tmp_path):
    """A 1000×2000 store (2,000,000 points: 16 MB a float field, 46 MB for the map) written to
    .npz: the peak allocation stays under 4 slabs (8 MB; reading a slab from Zarr takes about 3),
    where gathering the map first, as before, took the whole map and its .npz bytes (199 MB).
    numpy.load reads back every value, ``loss`` the counts' rule."""
    import screwsym.singularities.chunked as C

    shape, chunks = (1000, 2000), (100, 2000)
    store = tmp_path / "big.zarr"
    attrs = {"name": "synthetic", "variables": [0, 1], "labels": ["a", "b"], "base": [0.0, 0.0], "expected": [2, 1]}
    C.create_store(store, shape, chunks, {**attrs, "chunks": list(chunks)}, (np.arange(1000.0), np.arange(2000.0)))

    def block_data(blk):
        i, j = np.meshgrid(np.arange(blk[0].start, blk[0].stop), np.arange(2000), indexing="ij")
        return {
            "assembled": (i + j) % 3 > 0,
            "rotational": ((i * 7 + j) % 4 - 1).astype(np.int8),
            "translational": ((i + j * 5) % 3 - 1).astype(np.int8),
            "self_motion": ((i * j) % 2).astype(np.int8),
            "gain_measure": np.sin(i * 0.01 + j * 1e-3),
            "rotation_measure": np.where(j % 7 == 0, np.nan, i * 1e-3 - j),
            "translation_measure": np.cos(i * j * 1e-6),
        }

    for blk in C.blocks(shape, chunks):
        C.write_block(str(store), blk, block_data(blk))
    C.finish_store(store, np.array([[1.5, 2.5, 0.01]]), {"interrupted": False})
    out = tmp_path / "big.npz"
    peak = _client_peak(lambda: C.store_to_npz(store, out))
    assert peak < 4 * C.SLAB_BYTES, peak
    with np.load(out, allow_pickle=False) as f:
        assert f["name"].item() == "synthetic" and f["boundary"].tolist() == [[1.5, 2.5, 0.01]]
        for blk in C.blocks(shape, chunks)[::3]:
            want = block_data(blk)
            for name, v in want.items():
                assert np.array_equal(f[name][blk], v, equal_nan=v.dtype.kind == "f"), name
            rot, tra, slf = want["rotational"], want["translational"], want["self_motion"]
            assert np.array_equal(f["loss"][blk], (rot >= 0) & ((rot < 2) | (tra < 1) | (slf > 0)))
    res = SweepResult.load(out)
    assert isinstance(res.gain_measure, np.memmap) and res.values[1].shape == (2000,)


def _synthetic_store(path, shape, chunks, block_data):
    """A finished sweep store of ``shape`` with the per-point fields ``block_data(block)``."""
    import screwsym.singularities.chunked as C

    attrs = {"name": "synthetic", "variables": [0, 1], "labels": ["a", "b"], "base": [0.0, 0.0], "expected": [2, 1]}
    grids = tuple(np.linspace(-1.0, 1.0, n) for n in shape)
    C.create_store(path, shape, chunks, {**attrs, "chunks": list(chunks)}, grids)
    for blk in C.blocks(shape, chunks):
        C.write_block(str(path), blk, block_data(blk))
    C.finish_store(path, np.array([[0.1, 0.2, 0.01]]), {"interrupted": False})
    return grids


def test_to_dict_refuses_maps_above_its_limit_unless_asked(tmp_path, ur5_inprocess, capsys):
    import screwsym.singularities.chunked as C

    big = tmp_path / "big.zarr"
    C.create_store(big, (1001, 1000), (100, 1000), {"name": "b", "variables": [0, 1], "labels": [], "base": [0, 0],
                   "expected": [2, 1], "chunks": [100, 1000]}, (np.arange(1001.0), np.arange(1000.0)))  # fmt: skip
    C.finish_store(big, np.zeros((0, 3)), {})
    with pytest.raises(InputError, match=r"max_points: the map has 1,001,000 points, more than max_points=1,000,000"):
        SweepResult.load(big).to_dict()
    with pytest.raises(InputError, match="pass max_points=None"):
        ur5_inprocess.to_dict(max_points=224)
    d = ur5_inprocess.to_dict(max_points=None)
    assert d == ur5_inprocess.to_dict(max_points=225) and np.array_equal(d["loss"], ur5_inprocess.loss)
    from screwsym.cli import main

    argv = ["singularities", "ur5", "--sweep", "1", "-1", "1", "100", "--sweep", "2", "-1", "1", "100"]
    assert main([*argv, "--sweep", "3", "-1", "1", "101", "--json"]) == 2  # refused before sweeping
    assert "--json: the map has 1,010,000 points" in capsys.readouterr().err


def test_plot_of_a_large_store_draws_a_strided_view_and_says_so(tmp_path, monkeypatch):
    """A 1800×1100 store (55 MB of per-point data): the figure (600×500 pixels) is drawn from
    one point in 3 along each axis (600×367), read from the store at those points, with a note
    saying so; drawing it peaks under the map's own size (drawing the whole map from memory took
    304 MB for a 1500×1300 one). A grid within the pixels is drawn whole, without a note."""
    import screwsym.figures as F

    def block_data(blk):
        i, j = np.meshgrid(np.arange(blk[0].start, blk[0].stop), np.arange(1100), indexing="ij")
        return {
            "assembled": (i - 840) ** 2 + (j - 510) ** 2 < 300**2,
            "rotational": np.where(i % 240 < 3, 1, 2).astype(np.int8),
            "translational": np.ones(i.shape, np.int8),
            "self_motion": np.zeros(i.shape, np.int8),
            "gain_measure": (i - 900) / 900.0,
            "rotation_measure": np.abs(np.sin(i * 0.0131)),
            "translation_measure": (j - 550) / 550.0,
        }

    store = tmp_path / "big.zarr"
    grids = _synthetic_store(store, (1800, 1100), (100, 1100), block_data)
    res = SweepResult.load(store)
    small = sweep("ur5", {1: np.linspace(-1, 1, 40), 2: np.linspace(-1, 1, 30)}, progress=False)
    F.plot_sweep(small, tmp_path / "s.png")  # matplotlib imported and warm
    seen = []
    draw = F.sweep_figure
    monkeypatch.setattr(F, "sweep_figure", lambda r, path, **kw: seen.append((r, kw["note"])))
    F.plot_sweep(res, tmp_path / "f.png")
    F.plot_sweep(small, tmp_path / "s.png")
    (view, note), (whole, no_note) = seen
    assert [len(v) for v in view.values] == [600, 367] and np.array_equal(view.values[1], grids[1][::3])
    assert np.array_equal(view.gain_measure, block_data((slice(0, 1800),))["gain_measure"][::3, ::3])
    assert isinstance(view.assembled, np.ndarray) and np.array_equal(view.loss, np.asarray(res.loss)[::3, ::3])
    assert note == (
        "downsampled for the figure: one point in 3 along a, one point in 3 along b "
        "(600×367 of the 1800×1100 grid points drawn)"
    )
    assert whole is small and no_note is None
    monkeypatch.setattr(F, "sweep_figure", draw)
    peak = _client_peak(lambda: F.plot_sweep(res, tmp_path / "f.png"))
    assert peak < 1800 * 1100 * 28, peak
    assert (tmp_path / "f.png").stat().st_size > 1000
