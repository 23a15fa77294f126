"""The one decision procedure (screwsym.policy.decide) on cases built from their structure.

Every expected kind here comes from the construction of the Jacobian (its null space and the
translations' sizes are chosen), never from the library: graded columns (issue 23: a
translation called a self-motion when the columns were scaled by 10^±4), the unit of length,
rigid motions of the base frame, exact ties for the sign convention, and entries spread over
1e-320..1e140 (a ZeroDivisionError in the h-basis before).
"""

import numpy as np
import pytest
import screwsym_kernels as K

import screwsym
from screwsym import policy
from screwsym.errors import ScrewsymError

KIND = {K.KIND_SCREW: "screw", K.KIND_TRANSLATION: "translation", K.KIND_SELF_MOTION: "self-motion"}


def _rotation(rng):
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _structured(n, sizes, rng):
    """A 6 × n Jacobian with Jω of rank 3 and null(Jω) = span(Q₂) mapped by Jv onto orthogonal
    translations of the given ``sizes`` (0: a self-motion), plus the expected kinds."""
    Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    Q1, Q2 = Q[:, :3], Q[:, 3:]
    Jw = _rotation(rng) @ np.diag(rng.uniform(0.5, 2.0, 3)) @ Q1.T
    dirs = _rotation(rng)[:, : n - 3]
    Jv = rng.standard_normal((3, 3)) @ Q1.T + (dirs * np.asarray(sizes, float)) @ Q2.T
    expected = (
        ["screw"] * 3 + ["translation"] * sum(1 for s in sizes if s) + ["self-motion"] * sum(1 for s in sizes if not s)
    )
    return np.vstack([Jw, Jv]), expected


#: (n, translation sizes): translations of relative size 1 down to 1e-8, and self-motions
FAMILIES = [
    (4, [1.0]),
    (4, [1e-8]),
    (4, [0.0]),
    (5, [1.0, 1e-8]),
    (5, [1e-3, 0.0]),
    (5, [0.0, 0.0]),
    (6, [1.0, 1e-4, 1e-8]),
    (6, [1.0, 1e-8, 0.0]),
    (6, [1e-6, 0.0, 0.0]),
]


def _old_rule_says_self_motion(J, rtol):
    """The rule before (σ₁/σ_r factor on ‖Jv‖_F): is some translation of J below it?"""
    Jw, Jv = J[:3], J[3:]
    _, s, vt = np.linalg.svd(Jw)
    N = vt[3:].T
    b = np.linalg.svd(Jv @ N, compute_uv=False)
    return b.min() <= rtol * np.linalg.norm(Jv) * s[0] / s[2]


@pytest.mark.parametrize("n, sizes", FAMILIES)
def test_graded_columns_keep_their_kinds(n, sizes):
    """Columns scaled by 10^U(−4, 4): the kinds the construction gives, in analyze and in both
    kernel backends, for every scaling; the rule with the σ₁/σ_r factor got some wrong."""
    rng = np.random.default_rng([23, n, len(sizes), int(1e9 * sum(sizes))])
    J, expected = _structured(n, sizes, rng)
    scalings = [np.ones(n)] + [10.0 ** rng.uniform(-4, 4, n) for _ in range(12)]
    Js = np.stack([J * d[None, :] for d in scalings])
    got = [[m.kind for m in screwsym.analyze(x).omega_basis] for x in Js]
    assert all(g == expected for g in got), (expected, got)
    for backend in ("numpy", "numba"):
        kinds = K.omega_basis_ndof(Js, backend=backend).kinds
        assert [[KIND[int(k)] for k in row] for row in kinds] == [expected] * len(Js), backend
    if any(0 < s <= 1e-4 for s in sizes):  # the old rule on the same inputs: the test bites
        assert any(_old_rule_says_self_motion(x, policy.default_rtol(n)) for x in Js)


@pytest.mark.parametrize("n, sizes", FAMILIES[::2])
def test_kinds_invariant_under_rigid_motions_and_units(n, sizes):
    """The base frame moved (Ĵ → Ad·Ĵ: ω → Rω, v → Rv + p × Rω) and the unit of length changed
    (v → c·v): the same kinds."""
    rng = np.random.default_rng([24, n])
    J, expected = _structured(n, sizes, rng)
    for _ in range(6):
        R, p = _rotation(rng), rng.uniform(-3, 3, 3)
        w, v = R @ J[:3], R @ J[3:]
        v = v + np.cross(p, w, axis=0)
        for c in (1.0, 1e-6, 1e6):
            a = screwsym.analyze(np.vstack([w, c * v]))
            assert [m.kind for m in a.omega_basis] == expected
            assert [s.kind for s in a.h_basis].count("self-motion") == expected.count("self-motion")


def test_sign_convention_ties_both_backends():
    """Rows with small integer entries, whose unit θ tie in magnitude (e.g. (1, −1)/√2): both
    backends and analyze give the same θ, and the first entry within SIGN_TIE of the largest
    magnitude is positive (the stated convention)."""
    rng = np.random.default_rng(148)
    J = rng.integers(-1, 2, size=(3000, 6, 4)).astype(float)
    J = J[np.abs(J).max(axis=1).min(axis=1) > 0]  # no all-zero column
    J = J[np.linalg.matrix_rank(J) == 4][:800]  # every column moves the end effector somehow
    a = K.omega_basis_ndof(J, backend="numpy").joint_rates
    b = K.omega_basis_ndof(J, backend="numba").joint_rates
    same = np.abs(a - b).max(axis=1) < 1e-6  # (per column)
    assert same.all(), f"{(~same).sum()} columns differ between the backends"
    mags = np.abs(a)
    top = mags.max(axis=1, keepdims=True)
    first = np.argmax(mags >= top * (1 - policy.SIGN_TIE), axis=1)
    assert (np.take_along_axis(a, first[:, None, :], axis=1) > 0).all()
    ties = (mags >= top * (1 - 1e-12)).sum(axis=1) > 1
    assert ties.sum() > 100  # the sample does hold exact ties
    for k in range(0, len(J), 97):
        lib = np.stack([m.joint_rates for m in screwsym.analyze(J[k]).omega_basis], -1)
        assert np.allclose(lib, a[k], atol=1e-9)


def test_sign_index_rule():
    """policy.sign_index: the first entry within SIGN_TIE of the largest magnitude."""
    assert policy.sign_index([0.5, 0.7071067811865476, 0.7071067811865475]) == 1
    assert policy.sign_index([0.7071067811865475, 0.7071067811865476]) == 0
    assert policy.sign_index([0.7, 0.7 * (1 + 4 * policy.SIGN_TIE)]) == 1


def test_extreme_entries_never_divide_by_zero():
    """Entries log-uniform in 1e-320..1e140 (inside or at the edge of the accepted range): an
    analysis or a ScrewsymError, never a ZeroDivisionError; no NaN pitch; n kinds."""
    rng = np.random.default_rng(0)
    done = 0
    for _ in range(400):
        n = int(rng.integers(2, 7))
        J = rng.choice([-1.0, 1.0], size=(6, n)) * 10.0 ** rng.uniform(-320, 140, size=(6, n))
        try:
            a = screwsym.analyze(J)
        except ScrewsymError:
            continue
        done += 1
        pitches = [float(s.pitch) for s in a.h_basis] + [float(m.pitch) for m in a.omega_basis]
        assert not any(np.isnan(pitches))
        assert len(a.h_basis) == n and len(a.omega_basis) == n
    assert done > 100


def test_batched_equilibration_is_the_rule():
    """The kernels' batched J̃ (policy.equilibrated_rows) is the procedure's own, bit for bit."""
    rng = np.random.default_rng(5)
    for t in range(300):
        n = int(rng.integers(2, 7))
        J = rng.standard_normal((6, n)) * 10.0 ** rng.uniform(-8, 8, (1, n)) * 10.0 ** rng.uniform(-5, 5, (6, 1))
        if t % 3 == 0:
            J[:, 0] *= 1e-17
        ref = np.abs(rng.standard_normal(2)) * (t % 2)
        rt = policy.default_rtol(n)
        A, _ = policy._column_scaled(policy.FloatOps, J[:3], J[3:], rt, ref)
        assert np.array_equal(A, policy.equilibrated_rows(J[None], ref[None], rt)[0])
