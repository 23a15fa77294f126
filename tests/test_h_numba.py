"""The plain-Python compiled h-basis (``screwsym_runtime.h_numba``): its lane table, the lanes'
column scaling against Python's ``math.frexp``/``ldexp``, and the every-lane eigen-solver it uses
(``eigen_numba.eigh3_lanes_all``) against the scalar solver and LAPACK, at every scale."""

from __future__ import annotations

import math

import numpy as np
import pytest

numba = pytest.importorskip("numba")

from screwsym_runtime import eigen_numba as ce  # noqa: E402
from screwsym_runtime import h_numba as H  # noqa: E402


def test_lane_fields_unique_and_within_the_block():
    names = [name for name, _ in H._LANE_FIELDS]
    assert len(set(names)) == len(names)
    offsets = [getattr(H, "_" + name.upper()) for name in names]
    sizes = [size for _, size in H._LANE_FIELDS]
    assert offsets[0] == 0 and all(o + s == nxt for o, s, nxt in zip(offsets, sizes, offsets[1:], strict=False))
    assert offsets[-1] + sizes[-1] == H._NF


def test_lanes_column_scaling_is_ldexp_by_frexp():
    """``_column_3dof`` (branch-free, for the lanes): the exponent of a column's largest magnitude
    and the column times ``s · 2**-ec`` are Python's ``math.frexp`` and ``math.ldexp``, for
    columns whose largest entry is normal, subnormal (down to 2**-1074) or tiny beside the rest."""

    @numba.njit
    def column(s, c):
        return H._column_3dof(s, c[0], c[1], c[2], c[3], c[4], c[5])

    rng = np.random.default_rng(5)
    for scale in (1.0, 2.0**-600, 1e-300, 2.0**-1022, 1e-310, 2.0**-1060, 0.0):
        for s in (1.0, 0.5, 2.0**-7):
            col = rng.standard_normal(6) * 0.4 * scale
            col[rng.integers(6)] = 0.0
            if scale == 0.0:  # the smallest subnormals (times s = 1 only: below them is 0)
                col = np.array([0.0, 5e-324, -1e-323, 0.0, 1.5e-323, 0.0]) * (s == 1.0) + col
                if s != 1.0:
                    continue
            zero, ec, *scaled = column(s, col)
            x = col * s
            expect = math.frexp(float(np.abs(x).max()))[1]
            assert not zero and ec == expect, (scale, s)
            assert [float(v) for v in scaled] == [math.ldexp(float(v), -expect) for v in x], (scale, s)
    assert column(1.0, np.zeros(6))[0]


def test_eigh3_lanes_all_is_eigh3_on_every_lane():
    """Every lane bit for bit the scalar ``eigh3``, whatever the scale of the matrix (zero,
    subnormal, at and beyond the exact power-of-two range 2**±1021, near the largest float, inf,
    NaN); and the eigenvalues of the finite ones those of LAPACK."""

    @numba.njit
    def lanes(buf, m):  # (the lanes form is inlined into compiled callers only)
        ce.eigh3_lanes_all(buf, m, 0, 6)

    rng = np.random.default_rng(45)
    base = rng.standard_normal((20, 3, 3))
    base = base + base.transpose(0, 2, 1)
    scales = [0.0, 2.0**-1074, 1e-320, 1e-310, 2.0**-1022, 2.0**-1021, 2.0**-1020, 1.0, 2.0**1020]
    scales += [2.0**1021, 2.0**1022, 2.0**1023, 1e307]
    with np.errstate(over="ignore"):  # (2**1023 and 1e307 times the larger entries: inf)
        A = np.concatenate([base * s for s in scales])
    bad = base[:3].copy()
    bad[0, 0, 1] = bad[0, 1, 0] = np.inf
    bad[1, 2, 2] = np.nan
    bad[2, 0, 0] = -np.inf
    A = np.concatenate([A, bad, np.zeros((1, 3, 3))])
    up = np.stack([A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 1, 1], A[:, 1, 2], A[:, 2, 2]])
    n = ce.BLOCK
    for start in range(0, len(A), n):
        m = min(n, len(A) - start)
        buf = np.full(18 * n, -7.0)
        buf[: 6 * n].reshape(6, n)[:, :m] = up[:, start : start + m]
        with np.errstate(all="ignore"):
            lanes(buf, m)
        for i in range(m):
            got = buf[6 * n + i : 18 * n : n]
            scalar = np.array(ce.eigh3(*up[:, start + i]))
            assert np.array_equal(got, scalar, equal_nan=True), start + i
            a = A[start + i]
            if np.isfinite(a).all() and np.abs(a).max() < 1e300:
                ref = np.linalg.eigvalsh(a)[::-1]
                assert np.allclose(got[:3], ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max()), start + i
