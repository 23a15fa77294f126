"""The batched continuation of closed-loop sweeps against the per-point one (method="pointwise"),
and the batched passive solve against per-point Newton and an mpmath residual."""

from __future__ import annotations

from pathlib import Path

import mpmath
import numpy as np
import pytest

from screwsym.errors import ConvergenceError, InputError, SingularConfigurationError
from screwsym.io import load_mechanism
from screwsym.mechanisms import _newton_jit, get
from screwsym.singularities import sweep

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
BACKENDS = ["numpy"] + (["numba"] if _newton_jit.available() else [])


def _assert_same(a, b, refine=14):
    for k in ("assembled", "rotational", "translational", "self_motion", "loss"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    g0, g1 = a.gain_measure, b.gain_measure
    assert np.array_equal(np.isnan(g0), np.isnan(g1))
    ok = ~np.isnan(g0)
    assert np.abs(g0[ok] - g1[ok]).max(initial=0) <= 1e-12
    for m0, m1 in ((a.rotation_measure, b.rotation_measure), (a.translation_measure, b.translation_measure)):
        assert np.array_equal(np.isnan(m0), np.isnan(m1))
        assert np.abs(m0[~np.isnan(m0)] - m1[~np.isnan(m1)]).max(initial=0) <= 1e-10
    # the branch ends: the same segments, located within the bisection's resolution
    assert a.boundary.shape == b.boundary.shape
    if a.boundary.size:
        spacing = max(float(np.diff(v).max()) for v in a.values)
        assert np.abs(a.boundary[:, :-1] - b.boundary[:, :-1]).max() <= spacing * 2.0**-refine
        fold_a, fold_b = np.abs(a.boundary[:, -1]) < 0.05, np.abs(b.boundary[:, -1]) < 0.05
        assert np.array_equal(fold_a, fold_b)


def test_3rps_batched_equals_pointwise_across_the_workspace_edge():
    """A grid over the built-in report's range: the branch ends inside it (folds), points fail
    and are retried from other neighbours; both methods give the same map and branch ends."""
    grid = {0: np.linspace(0.3, 1.8, 16), 1: np.linspace(0.3, 1.8, 14)}
    fast = sweep("3rps", grid, progress=False, method="batched")
    slow = sweep("3rps", grid, progress=False, method="pointwise")
    assert not fast.assembled.all() and fast.assembled.sum() > 100 and len(fast.boundary) > 5
    assert (np.abs(fast.boundary[:, -1]) < 0.05).any()
    _assert_same(fast, slow)
    assert not fast.extra["interrupted"] and not slow.extra["interrupted"]


def test_3rps_batched_equals_pointwise_on_other_legs_and_base():
    mech = get("3rps")
    grid = {2: np.linspace(0.4, 1.7, 11), 0: np.linspace(0.5, 1.5, 9)}
    base = [1.1, 0.8, 0.9]
    _assert_same(
        sweep(mech, grid, base=base, progress=False, method="batched"),
        sweep(mech, grid, base=base, progress=False, method="pointwise"),
    )


def test_hybrid6_batched_equals_pointwise():
    mech = get("hybrid6")
    base = np.asarray(mech.default_configuration, dtype=float)
    grid = {0: base[0] + np.linspace(-0.6, 0.6, 7), 3: base[3] + np.linspace(-0.8, 0.8, 6)}
    fast = sweep(mech, grid, progress=False, method="batched")
    slow = sweep(mech, grid, progress=False, method="pointwise")
    assert fast.assembled.sum() > 10
    _assert_same(fast, slow)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", ["3rps", "hybrid6"])
def test_batched_solve_equals_per_point_newton(name, backend):
    """Each point: converged iff solve_passive succeeds, the same φ, and η(θ, φ) ≈ 0 evaluated
    independently at 30 digits (mpmath, not the float code under test)."""
    mech = get(name)
    rng = np.random.default_rng(3)
    base = np.asarray(mech.default_configuration, dtype=float)
    guess = np.asarray(mech.default_passive_guess, dtype=float)
    theta = base + rng.uniform(-0.7, 0.7, (40, mech.n_inputs))
    phi0 = guess + rng.uniform(-0.5, 0.5, (40, mech.n_passive))
    sol = mech.solve_passive_batch(theta, phi0, backend=backend)
    n_ok = 0
    for k in range(len(theta)):
        try:
            ref = mech.solve_passive(list(theta[k]), phi0[k])
        except (ConvergenceError, SingularConfigurationError):
            assert not sol.converged[k], k
            continue
        n_ok += 1
        assert sol.converged[k], k
        np.testing.assert_allclose(sol.phi[k], ref.phi, rtol=0, atol=1e-12)
        assert sol.iterations[k] == ref.iterations
        with mpmath.workdps(30):
            eta = mech._eval(theta[k], sol.phi[k], "mpmath")[0]
            assert float(mpmath.norm(eta)) < 1e-12
        # the blocks at the solution are those of jacobian_blocks
        Jeth, Jeph, Jwt, Jwp, Jvt, Jvp = mech.jacobian_blocks(list(theta[k]), sol.phi[k])
        np.testing.assert_allclose(sol.blocks[1][k], Jeph, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(sol.blocks[2][k], np.concatenate([Jwt, Jwp], axis=1), rtol=1e-12, atol=1e-14)
    assert 5 <= n_ok < len(theta) or name == "hybrid6"
    assert not sol.converged[sol.reason != 0].any() and sol.converged[sol.reason == 0].all()


def test_failing_solves_stop_early_with_stall():
    mech = get("3rps")
    g = np.linspace(0.3, 1.8, 6)
    theta = np.array([[a, b, 0.75] for a in g for b in g])  # partly outside the workspace
    guess = np.asarray(mech.default_passive_guess, dtype=float)
    full = mech.solve_passive_batch(theta, guess)
    out = full.reason == 1  # ran into the step limit
    assert out.sum() >= 3 and (full.iterations[out] == 60).all()
    early = mech.solve_passive_batch(theta, guess, stall=5)
    assert np.array_equal(early.converged[~out], full.converged[~out])
    assert not early.converged[out].any()
    stopped = early.iterations[out] < 60
    assert stopped.mean() > 0.8 and (early.reason[out][stopped] == 4).all()
    # and the per-point solve fails there too
    for k in np.flatnonzero(out):
        with pytest.raises(ConvergenceError):
            mech.solve_passive(list(theta[k]), guess)


def test_stall_keeps_the_map_on_the_report_grid():
    """The early stop (no new residual minimum in 30 steps) leaves the 3-RPS map unchanged."""
    grid = {0: np.linspace(0.3, 1.8, 16), 1: np.linspace(0.3, 1.8, 14)}
    _assert_same(
        sweep("3rps", grid, progress=False, method="batched", stall=30),
        sweep("3rps", grid, progress=False, method="batched"),
    )


@pytest.mark.parametrize("name", ["five_bar", "hybrid6", "3rps"])
def test_legs_batched_solve_equals_the_per_point_solve(name):
    """A mechanism file's closed loop: the batched Gauss–Newton (from starts, and by
    continuation from home) against the per-point solve, and its blocks against jacobian_blocks."""
    legs = load_mechanism(EXAMPLES / f"{name}.toml")
    rng = np.random.default_rng(3)
    q = np.asarray(legs.default_configuration) + rng.uniform(-0.15, 0.15, (12, legs.n_inputs))
    sol = legs.solve_passive_batch(q)
    starts = np.asarray(legs.default_passive_guess) + rng.uniform(-0.05, 0.05, (12, legs.n_passive))
    from_starts = legs.solve_passive_batch(q, starts)
    for i in range(len(q)):
        for batch, phi0 in ((sol, None), (from_starts, starts[i])):
            try:
                ref = np.asarray(legs.solve_passive(q[i], phi0).phi)
            except (ConvergenceError, SingularConfigurationError):
                assert not batch.converged[i] and batch.reason[i] != 0
                continue
            assert batch.converged[i] and batch.reason[i] == 0
            assert np.abs(batch.phi[i] - ref).max() <= 1e-12
            Jeth, Jeph, Jwt, Jwp, Jvt, Jvp = legs.jacobian_blocks(q[i], ref)
            n = legs.n_inputs
            for got, want in zip(
                (b[i] for b in batch.blocks),
                (Jeth, Jeph, np.hstack([Jwt, Jwp]), np.hstack([Jvt, Jvp])),
                strict=True,
            ):
                assert np.abs(got - want).max() <= 1e-12
            assert np.isnan(batch.blocks[0][~batch.converged]).all() and n == Jeth.shape[1]
    assert sol.converged.sum() >= 9


def test_legs_mechanism_sweeps_batched_as_per_point():
    """A mechanism file's closed loop sweeps by fronts (auto) with the same map as per point."""
    legs = load_mechanism(EXAMPLES / "five_bar.toml")
    base = np.asarray(legs.default_configuration, dtype=float)
    grid = {0: base[0] + np.linspace(-0.6, 0.6, 12), 1: base[1] + np.linspace(-0.6, 0.6, 12)}
    a = sweep(legs, grid, progress=False, method="pointwise")
    b = sweep(legs, grid, progress=False)  # auto: batched
    assert a.assembled.sum() > 60 and (~a.assembled).any() and a.boundary.size  # the edge is in the grid
    _assert_same(a, b)


@pytest.mark.parametrize("kw", [{"method": "fast"}, {"stall": 0}, {"stall": "10"}, {"stall": True}])
def test_bad_method_or_stall(kw):
    with pytest.raises(InputError):
        sweep("3rps", {0: np.linspace(0.9, 1.1, 3)}, progress=False, **kw)


def test_bad_backend():
    mech = get("3rps")
    with pytest.raises(InputError, match="backend"):
        mech.solve_passive_batch([[1, 0.7, 0.8]], mech.default_passive_guess, backend="gpu")


def test_an_interrupted_batched_sweep_keeps_whole_fronts(monkeypatch):
    """Ctrl-C in the middle of the batched fill: the fronts solved so far are returned."""
    mech = get("3rps")
    real = type(mech).solve_passive_batch
    calls = {"n": 0}

    def batch(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(self, *args, **kwargs)

    monkeypatch.setattr(type(mech), "solve_passive_batch", batch)
    grid = {0: np.linspace(0.8, 1.2, 9), 1: np.linspace(0.5, 0.9, 9)}
    res = sweep(mech, grid, progress=False, method="batched")
    assert res.extra["interrupted"]
    # three fronts from the seed: the points within Manhattan distance 2 of it
    seed = (int(np.argmin(np.abs(grid[0] - 1.0))), int(np.argmin(np.abs(grid[1] - 2 / 3))))
    d = np.abs(np.arange(9)[:, None] - seed[0]) + np.abs(np.arange(9)[None, :] - seed[1])
    assert np.array_equal(res.assembled, d <= 2)
    assert (res.rotational[res.assembled] == 2).all() and (res.rotational[~res.assembled] == -1).all()


@pytest.mark.skipif(not _newton_jit.available(), reason="numba is not installed")
def test_the_compiled_solve_lives_in_the_cache_folder_and_only_our_text_is_imported(tmp_path, monkeypatch):
    import sys

    import sympy

    from screwsym.codegen.functions import loop_code

    monkeypatch.setenv("SCREWSYM_CACHE_DIR", str(tmp_path))
    mech = get("3rps")
    Jeth, Jeph = mech.constraint_jacobians()
    Jw, Jv = mech.twist_jacobians()
    mats = [sympy.Matrix(mech.constraints), Jeth, Jeph, Jw, Jv]
    src = _newton_jit.module_source(loop_code(mech.variables, mats))
    assert src == _newton_jit.module_source(loop_code(mech.variables, mats))
    files = []
    for name in [k for k in sys.modules if k.startswith("screwsym_newton_")]:
        monkeypatch.delitem(sys.modules, name)
    tampered = None
    for _ in range(2):
        _newton_jit.build(loop_code(mech.variables, mats))
        files = sorted(tmp_path.glob("newton/screwsym_newton_*.py"))
        assert len(files) == 1 and files[0].read_text() == src
        if tampered is None:
            tampered = files[0]
            tampered.write_text("raise SystemExit('imported a tampered file')\n")
            for name in [k for k in sys.modules if k.startswith("screwsym_newton_")]:
                monkeypatch.delitem(sys.modules, name)


@pytest.mark.skipif(not _newton_jit.available(), reason="numba is not installed")
def test_the_compiled_solve_runs_the_plain_python_iteration(monkeypatch):
    # The generated module's iteration is newton_loop's source: run that module as Python, with
    # the loop equations from the mechanism's own per-point evaluation (not the printed scalar
    # code), and compare with the compiled solve on the same rows.
    import inspect

    from screwsym.codegen.functions import loop_code
    from screwsym.mechanisms import newton_loop

    mech = get("3rps")
    src = _newton_jit.module_source(loop_code(mech.variables, mech._loop_matrices()))
    assert "@numba.njit(cache=True)\n" + inspect.getsource(newton_loop.newton) in src
    rng = np.random.default_rng(3)
    theta = np.asarray(mech.default_actuated, float) + rng.uniform(-0.05, 0.05, (6, mech.n_actuated))
    theta[5] = [5.0, 0.1, 0.1]  # no assembly: the legs cannot reach
    phi0 = np.broadcast_to(np.asarray(mech.default_passive_guess, float), (6, mech.n_passive)).copy()

    def ev(q, e, J, P):
        eta, _, Jeph = mech.loop_equations(q[: mech.n_actuated], q[mech.n_actuated :])
        e[:] = eta
        J[:, :] = Jeph

    monkeypatch.setattr(newton_loop, "_ev", ev)
    monkeypatch.setattr(newton_loop, "M", mech.n_passive)
    phi, converged, iterations, residual, reason = newton_loop.newton(theta, phi0, 1e-12, 60, 0, None)
    got = mech.solve_passive_batch(theta, phi0, tol=1e-12, max_iter=60, backend="numba")
    assert converged[:5].all() and not converged[5]
    assert np.array_equal(got.converged, converged) and np.array_equal(got.reason, reason)
    assert np.abs(got.iterations - iterations).max() <= 1
    assert np.allclose(got.phi[:5], phi[:5], rtol=0, atol=1e-10)
    for k in range(5):  # and both close the loops: the mechanism's own residual
        assert max(mech.loop_closure(theta[k], phi[k])) < 1e-10
