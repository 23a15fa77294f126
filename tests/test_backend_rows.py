"""Both backends on random and degenerate rows of every compiled kernel (the small version of the
200,000-row comparison in docs/performance.md): the same kinds and counts, the values within the
accuracy table's bounds of each other and of LAPACK (the ω-basis eigenvalues against
``numpy.linalg.eigvalsh`` of g = JωᵀJω, an independent route)."""

from __future__ import annotations

import numpy as np
import pytest

K = pytest.importorskip("screwsym_kernels")
pytest.importorskip("numba")

N = 3000


def _rows(n, seed):
    """Random rows and, a sixth each: a translation column, a self-motion (dependent columns),
    repeated eigenvalues of g (orthonormal Jω columns, n ≤ 3), scaled by 2**±400, a tiny Jω."""
    rng = np.random.default_rng(seed)
    J = rng.standard_normal((N, 6, n))
    q = N // 6
    J[q : 2 * q, :3, -1] = 0.0
    J[2 * q : 3 * q, :, 1] = 2.5 * J[2 * q : 3 * q, :, 0]
    if n <= 3:
        J[3 * q : 4 * q, :3, :] = np.linalg.qr(rng.standard_normal((q, 3, 3)))[0][:, :, :n]
    J[4 * q : 5 * q] *= 2.0 ** rng.integers(-400, 400, size=(q, 1, 1))
    J[5 * q : 5 * q + q // 2, :3, :] *= 1e-9
    return J


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_omega_basis_backends_agree_on_random_and_degenerate_rows(n):
    J = _rows(n, 100 + n)
    a = K.omega_basis_ndof(J, backend="numba")
    b = K.omega_basis_ndof(J, backend="numpy")
    assert np.array_equal(a.kinds, b.kinds)
    assert np.array_equal(np.bincount(a.kinds.ravel(), minlength=3), np.bincount(b.kinds.ravel(), minlength=3))
    assert np.array_equal(a.repeated, b.repeated)
    scale = np.abs(b.eigenvalues).max(axis=1, keepdims=True)
    assert (np.abs(a.eigenvalues - b.eigenvalues) <= 1e-13 * scale).all()
    # the eigenvalues against LAPACK's of g (n of them, decreasing), relative to the largest
    Jw = J[:, :3, :]
    ref = np.linalg.eigvalsh(Jw.transpose(0, 2, 1) @ Jw)[:, ::-1]
    assert (np.abs(a.eigenvalues - ref) <= 1e-12 * np.abs(ref).max(axis=1, keepdims=True)).all()
    # the twists: Ĵθ of the returned joint rates
    tw = J @ a.joint_rates
    row = np.abs(J).max(axis=(1, 2))[:, None, None]
    assert (np.abs(tw - a.twists) <= 1e-12 * row).all()
    assert (a.kinds == K.KIND_TRANSLATION).any() or n <= 3
    assert (a.kinds == K.KIND_SELF_MOTION).any()


@pytest.mark.parametrize("n", [2, 3])
def test_h_basis_backends_agree_on_random_and_degenerate_rows(n):
    J = _rows(n, 200 + n)
    f = K.h_basis_2dof if n == 2 else K.h_basis_3dof
    a, b = f(J, backend="numba"), f(J, backend="numpy")
    assert np.array_equal(a.kinds, b.kinds)
    assert np.array_equal(a.finite, b.finite)
    fin = b.finite
    scale = np.abs(np.where(fin, b.pitches, 0)).max(axis=1, keepdims=True) + 1.0
    assert (np.abs(np.where(fin, a.pitches - b.pitches, 0)) <= 1e-11 * scale).all()
    assert np.array_equal(np.isinf(a.pitches), np.isinf(b.pitches))


def test_the_backend_switch_sets_what_none_means_and_restores_it():
    """``set_backend`` / ``use_backend``: the package-wide meaning of ``backend=None`` (the NumPy
    kernel's result is then the one a ``backend="numpy"`` call gives, bit for bit), restored after
    the block, and a wrong name refused."""
    from screwsym_runtime import runtime

    J = _rows(3, 7)[:50]
    ref = K.omega_basis_3dof(J, backend="numpy")
    before = runtime.DEFAULT_BACKEND
    with K.use_backend("numpy"):
        assert runtime.use_numba(None) is False
        got = K.omega_basis_3dof(J)
        with K.use_backend("numba"):
            assert runtime.use_numba(None) is True
        assert runtime.use_numba(None) is False
    assert runtime.DEFAULT_BACKEND == before
    for a, b in zip(got, ref, strict=True):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="backend"):
        K.set_backend("fortran")
    assert runtime.DEFAULT_BACKEND == before
