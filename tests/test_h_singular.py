"""The compiled route for h-basis rows with a singular g (``screwsym_runtime.h_singular``).

Against independent references: mpmath at 50 digits on the same doubles (the finite principal
pitches are the roots of det(g0 − 2h g), a polynomial of degree below n when g is singular, and
each screw's θ spans the null space of g0 − 2h g there), classical constructions (a normal form
of two screws with known pitches and a prismatic joint, moved by a rigid motion and mixed by
J → J·A; the paper's 3-RPS configuration), and the NumPy route on 20,000 rank-deficient rows
(the same kinds and counts: the decisions are the policy's). Error bounds are multiples of ε
times the pencil's condition ``‖Jv‖₂ σ₁/σ_r²`` (``policy.pitch_tolerance``'s measure).
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

K = pytest.importorskip("screwsym_kernels")
pytest.importorskip("numba")

from screwsym_runtime import compiled, h_singular, policy, runtime  # noqa: E402

EPS = policy.EPS


def _route(J, reference=None):
    """The compiled route on every row of ``J`` (N, 6, n): its buffers and the rows it left."""
    J = np.ascontiguousarray(J, dtype=float)
    N, _, n = J.shape
    bufs, _ = compiled.h_buffers(None, (N,), N, n)
    ref = compiled.reference_array(reference, (N,), N)
    codes = h_singular.compiled_rows(J, np.arange(N), runtime.resolve_rtol(None, n), ref, bufs)
    return runtime.HBasis(*bufs), np.flatnonzero(codes)


def _rotation(rng):
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _skew(p):
    return np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])


def _move(J, R, p):
    """J in a base frame moved by (R, p): ω → Rω, v → Rv + p × Rω."""
    w, v = R @ J[:3], R @ J[3:]
    return np.vstack([w, v + _skew(p) @ w])


def _condition(J):
    """The pencil's condition ``‖Jv‖₂ σ₁/σ_r²`` (σ of Jω on its range) and σ_r/σ₁."""
    s = np.linalg.svd(J[:3], compute_uv=False)
    s = s[s > 1e-12 * s[0]]
    return np.linalg.norm(J[3:], 2) * s[0] / s[-1] ** 2, s[-1] / s[0]


# --------------------------------------------------------------------------- the mpmath oracle


def _oracle(J):
    """The finite principal pitches (decreasing) of one double row, and per pitch the screw's axis
    direction and point, at 50 digits: roots of det(g0 − μ g) (μ = 2h) from its values at n + 1
    points; θ the null vector of g0 − μ g (its smallest singular vector)."""
    with mpmath.workdps(50):
        n = J.shape[1]
        Jw, Jv = mpmath.matrix(J[:3].tolist()), mpmath.matrix(J[3:].tolist())
        g = Jw.T * Jw
        g0 = Jw.T * Jv + Jv.T * Jw
        mus = [mpmath.mpf(k) for k in range(-n, n + 1)][: n + 1]
        vals = [mpmath.det(g0 - mu * g) for mu in mus]
        V = mpmath.matrix([[mu**k for k in range(n + 1)] for mu in mus])
        c = mpmath.lu_solve(V, mpmath.matrix(vals))
        big = max(abs(x) for x in c)
        deg = max(k for k in range(n + 1) if abs(c[k]) > mpmath.mpf(10) ** -35 * big)
        roots = mpmath.polyroots([c[k] for k in range(deg, -1, -1)], maxsteps=200, extraprec=200) if deg else []
        out = []
        for mu in sorted((mpmath.re(x) for x in roots), reverse=True):
            _, _, Vt = mpmath.svd_r(g0 - mu * g)
            th = Vt[n - 1, :].T
            w, v = Jw * th, Jv * th
            ww = sum(x * x for x in w)
            d = [float(x / mpmath.sqrt(ww)) for x in w]
            pt = [float((w[(i + 1) % 3] * v[(i + 2) % 3] - w[(i + 2) % 3] * v[(i + 1) % 3]) / ww) for i in range(3)]
            out.append((float(mu / 2), np.array(d), np.array(pt)))
        return out


def _translation_rows(rng, N, n):
    """Random rows with a pure-translation column (the last): g singular, the translation coupled."""
    J = rng.standard_normal((N, 6, n))
    J[:, :3, -1] = 0.0
    return J


@pytest.mark.parametrize("n, mixed", [(2, False), (3, False), (3, True)])
def test_finite_pitches_axes_and_pairs_against_mpmath(n, mixed):
    """Mixed: the rows in random joint bases (J → J·A, A Gaussian), so that Jω's null vector
    A⁻¹e_n lies along no column (the Jacobi SVDs rotate every pair): the same screws (the oracle's
    on the unmixed row), the translation still the unmixed row's last column, θ along A⁻¹e_n."""
    rng = np.random.default_rng(10 + n + 7 * mixed)
    T = _translation_rows(rng, 40, n)
    A = rng.standard_normal((len(T), n, n)) if mixed else np.broadcast_to(np.eye(n), (len(T), n, n))
    J = T @ A
    res, left = _route(J)
    assert left.size == 0
    worst = 0.0
    for k in range(len(J)):
        # (mixed: the oracle on the unmixed row, the screws depending on the columns' span only; J·A
        # in doubles is that span within eps·cond(A), and has no exactly singular g)
        ref = _oracle(T[k])
        assert len(ref) == n - 2  # one coupled translation: a (−∞, +∞) pair, n − 2 finite pitches
        cond, _ = _condition(J[k])
        tol = 64 * EPS * (1 + cond) * (np.linalg.cond(A[k]) if mixed else 1)
        for c, (h, d, pt) in enumerate(ref):
            assert res.finite[k, c] and res.kinds[k, c] == K.KIND_SCREW
            err = abs(res.pitches[k, c] - h) / tol
            worst = max(worst, err)
            assert err <= 1
            assert min(np.abs(res.directions[k, :, c] - d).max(), np.abs(res.directions[k, :, c] + d).max()) <= tol
            assert np.abs(res.points[k, :, c] - pt).max() <= tol * (1 + np.abs(pt).max())
        # the pair: the translation column's own direction, the same θ for −∞ and +∞
        assert list(res.pitches[k, n - 2 :]) == [-math.inf, math.inf]
        assert (res.kinds[k, n - 2 :] == K.KIND_TRANSLATION).all() and not res.finite[k, n - 2 :].any()
        t = T[k, 3:, -1] / np.linalg.norm(T[k, 3:, -1])
        th = np.linalg.solve(A[k], np.eye(n)[-1])
        th /= np.linalg.norm(th)
        # (mixed: the direction and θ through A's solve, within eps times its condition)
        bound = 1e-14 * (np.linalg.cond(A[k]) if mixed else 1)
        for c in (n - 2, n - 1):
            assert min(np.abs(res.directions[k, :, c] - t).max(), np.abs(res.directions[k, :, c] + t).max()) <= bound
            assert np.isnan(res.points[k, :, c]).all()
        assert np.array_equal(res.joint_rates[k, :, n - 2], res.joint_rates[k, :, n - 1])
        assert np.abs(res.joint_rates[k, :, n - 1]) == pytest.approx(np.abs(th), abs=max(1e-15, bound))
    assert n == 2 or worst > 0  # the bound is exercised, not vacuous


# --------------------------------------------------------------------------- classical constructions


def _normal_form(ha, hb, d):
    """Screws (x; ha x), (y; hb y) and a prismatic joint along d: the columns of a 6 × 3 J."""
    x, y, z = np.eye(3)
    return np.column_stack([np.r_[x, ha * x], np.r_[y, hb * y], np.r_[np.zeros(3), d]])


def test_normal_form_with_an_uncoupled_translation_moved_and_mixed():
    """Two screws of pitches ha, hb about x, y and a translation along z (orthogonal to both
    rotation axes: uncoupled): the principal screws are those two and a +∞ translation along z,
    whatever the base frame and the joint basis (J → J·A)."""
    rng = np.random.default_rng(3)
    rows, expect = [], []
    for _ in range(200):
        ha, hb = rng.uniform(-2, 2, 2)
        R, p = _rotation(rng), rng.uniform(-3, 3, 3)
        A = _rotation(rng) @ np.diag(rng.uniform(0.5, 2, 3)) @ _rotation(rng)  # cond(A) ≤ 4
        rows.append(_move(_normal_form(ha, hb, np.array([0, 0, rng.uniform(0.5, 2)])), R, p) @ A)
        expect.append((ha, hb, R, p))
    res, left = _route(np.array(rows))
    assert left.size == 0
    for k, (ha, hb, R, p) in enumerate(expect):
        cond, _ = _condition(rows[k])
        tol = 64 * EPS * (1 + cond) * np.linalg.cond(rows[k][:3, :2])
        top, low = max(ha, hb), min(ha, hb)
        assert res.pitches[k, :2] == pytest.approx([top, low], abs=tol)
        assert res.pitches[k, 2] == math.inf and res.kinds[k, 2] == K.KIND_TRANSLATION
        for c, axis in ((0, 0 if ha >= hb else 1), (1, 1 if ha >= hb else 0)):
            d = R[:, axis]
            assert min(np.abs(res.directions[k, :, c] - d).max(), np.abs(res.directions[k, :, c] + d).max()) <= 1e-9
            # (the axis may move along z × d: a translation along z added to the screw keeps its
            # pitch, so the axis point is the algorithm's choice, not the construction's)
            pt = p - np.dot(p, d) * d
            off = res.points[k, :, c] - pt
            assert abs(np.dot(off, d)) <= 1e-9 and abs(np.dot(off, R[:, 2])) <= 1e-9
        z = R[:, 2]
        assert min(np.abs(res.directions[k, :, 2] - z).max(), np.abs(res.directions[k, :, 2] + z).max()) <= 1e-12


def test_normal_form_with_a_coupled_translation():
    """A translation along d = (dx, 0, dz) couples to the rotation about x: the pitch hb of the
    screw about y (a translation along d adds nothing to it) and a (−∞, +∞) pair along d."""
    rng = np.random.default_rng(4)
    for _ in range(50):
        ha, hb = rng.uniform(-2, 2, 2)
        d = np.array([rng.uniform(0.3, 1), 0.0, rng.uniform(-1, 1)])
        R, p = _rotation(rng), rng.uniform(-3, 3, 3)
        J = _move(_normal_form(ha, hb, d), R, p) @ rng.standard_normal((3, 3))
        res, left = _route(J[None])
        assert left.size == 0
        cond, _ = _condition(J)
        assert res.pitches[0, 0] == pytest.approx(hb, abs=64 * EPS * (1 + cond))
        assert list(res.pitches[0, 1:]) == [-math.inf, math.inf]
        y, dn = R[:, 1], R @ d / np.linalg.norm(d)
        assert min(np.abs(res.directions[0, :, 0] - y).max(), np.abs(res.directions[0, :, 0] + y).max()) <= 1e-9
        for c in (1, 2):
            assert min(np.abs(res.directions[0, :, c] - dn).max(), np.abs(res.directions[0, :, c] + dn).max()) <= 1e-12


def test_the_papers_3rps_configuration():
    """The 3-RPS at l = (1, 2/3, 3/4): Ball's finite principal pitch −0.17648 (the paper, section 5)
    and the (−∞, +∞) pair of its coupled translation along z (V3 = ε(0, 0, 0.90320)), from the
    compiled route (the NumPy route agrees)."""
    from screwsym.mechanisms import get

    sol = get("3rps").solve_passive((1, 2 / 3, 3 / 4))
    J = K.rps3_jacobian([1, 2 / 3, 3 / 4], sol.phi)
    res, left = _route(J[None])
    assert left.size == 0
    assert res.pitches[0, 0] == pytest.approx(-0.17648, abs=5e-6)
    assert list(res.pitches[0, 1:]) == [-math.inf, math.inf]
    assert np.abs(res.directions[0, :, 1:]) == pytest.approx(np.array([[0, 0], [0, 0], [1, 1]]), abs=1e-12)
    lib = K.h_basis_3dof(J, backend="numba")  # one row: the NumPy route (below MIN_ROWS)
    assert lib.pitches[0] == pytest.approx(res.pitches[0, 0], abs=1e-14) and list(lib.kinds) == list(res.kinds[0])


def test_invariance_under_rigid_motions_and_joint_bases():
    """Pitches are invariant under rigid motions of the base frame and J → J·A; the axes move with
    the frame (directions by R, up to sign)."""
    rng = np.random.default_rng(5)
    J = _translation_rows(rng, 300, 3)
    R = [_rotation(rng) for _ in J]
    M = np.array([_move(J[k], R[k], rng.uniform(-2, 2, 3)) @ rng.standard_normal((3, 3)) for k in range(len(J))])
    a, la = _route(J)
    b, lb = _route(M)
    assert la.size == 0 and lb.size == 0
    for k in range(len(J)):
        cond, _ = _condition(J[k])
        cm, _ = _condition(M[k])
        tol = 64 * EPS * (1 + cond + cm)
        assert b.pitches[k, 0] == pytest.approx(a.pitches[k, 0], abs=tol)
        assert list(b.pitches[k, 1:]) == [-math.inf, math.inf]
        for c in range(3):
            d = R[k] @ a.directions[k, :, c]
            assert min(np.abs(b.directions[k, :, c] - d).max(), np.abs(b.directions[k, :, c] + d).max()) <= 1e-8


# --------------------------------------------------------------------------- the NumPy route's decisions


def _families(rng, N, n):
    """Rank-deficient rows, a family per slice: a translation column; a translation orthogonal to
    the rotations (uncoupled, n = 3); two translation columns (n = 3); a self-motion (dependent
    columns); dependent Jω columns with a free Jv (the 3-RPS's kind); columns scaled by powers of
    two and rows by 2**±300; a translation column at the rank tolerance; a translation column mixed
    by a random joint basis (J → J·A)."""
    J = rng.standard_normal((N, 6, n))
    f = np.arange(N) % 8
    J[:, :3, -1] = 0.0
    if n == 3:
        u = f == 1
        J[u, 3:, 2] = np.cross(J[u, :3, 0], J[u, :3, 1]) * rng.uniform(0.5, 2, (u.sum(), 1))
        J[f == 2, :3, 1] = 0.0
    s = f == 3
    J[s, :, -1] = 1.5 * J[s, :, 0] - (0.5 * J[s, :, 1] if n == 3 else 0.0)
    m = f == 4
    J[m, :3, -1] = J[m, :3, 0] - 2.0 * J[m, :3, 1 % (n - 1)] if n == 3 else 3.0 * J[m, :3, 0]
    c = f == 5
    J[c] *= 2.0 ** rng.integers(-30, 30, (c.sum(), 1, n))
    J[c] *= 2.0 ** rng.integers(-300, 300, (c.sum(), 1, 1))
    t = f == 6
    J[t, :3, -1] = rng.standard_normal((t.sum(), 3)) * 10.0 ** rng.uniform(-17, -11, (t.sum(), 1))
    w = f == 7
    A = rng.standard_normal((w.sum(), n, n))
    J[w] = J[w] @ A
    mix = np.ones(N)  # the condition of the mixing (the values' error grows with it)
    mix[w] = np.linalg.cond(A)
    return J, f, mix


@pytest.mark.parametrize("n", [2, 3])
def test_decisions_and_values_as_the_numpy_route_on_rank_deficient_rows(n, monkeypatch):
    rng = np.random.default_rng(20 + n)
    J, fam, mix = _families(rng, 20_000, n)
    f = K.h_basis_2dof if n == 2 else K.h_basis_3dof
    seen = []
    inner = h_singular.compiled_rows

    def spy(*args):
        codes = inner(*args)
        seen.append(int((codes == 0).sum()))
        return codes

    monkeypatch.setattr(h_singular, "compiled_rows", spy)
    a, b = f(J, backend="numba"), f(J, backend="numpy")
    assert seen and seen[0] > len(J) // 2  # the kernel's degenerate rows went through the hook
    assert np.array_equal(a.kinds, b.kinds)
    assert np.array_equal(a.finite, b.finite)
    assert np.array_equal(np.isposinf(a.pitches), np.isposinf(b.pitches))
    assert np.array_equal(np.isneginf(a.pitches), np.isneginf(b.pitches))
    # which rows the compiled route took: nearly all but the self-motions and uncertain ones
    _, left = _route(J)
    took = np.ones(len(J), bool)
    took[left] = False
    selfm = (b.kinds == K.KIND_SELF_MOTION).any(axis=1)
    assert not took[selfm].any()  # self-motions: the NumPy route's (columns 2**60 apart included)
    assert selfm[fam == 3].all()
    for k in (0, 4, 5, 7):
        assert took[(fam == k) & ~selfm].mean() > 0.9, k
    if n == 3:
        assert took[fam == 1].mean() > 0.9
    assert (a.kinds == K.KIND_SELF_MOTION).any() and (a.kinds == K.KIND_TRANSLATION).any()
    # values: pitches within the pencil's condition, directions and θ within it too
    fin = b.finite
    cond = np.array([_condition(J[k])[0] for k in range(len(J))])
    tol = 256 * EPS * (1 + cond * mix)[:, None] * (1 + np.abs(np.where(fin, b.pitches, 0)))
    with np.errstate(invalid="ignore"):
        assert (np.abs(np.where(fin, a.pitches - b.pitches, 0)) <= tol).all()
    sel = took[:, None] & fin
    dd = np.abs(a.directions - b.directions).max(axis=1)
    assert (dd[sel] <= (1e-6 * np.ones_like(tol))[sel]).all()
    inf = took[:, None] & ~fin & (a.kinds == K.KIND_TRANSLATION)
    assert (dd[inf] <= 1e-9).all()
    assert np.allclose(J @ a.joint_rates, a.twists, rtol=0, atol=1e-12 * np.abs(J).max())


def test_the_lanes_decide_as_the_scalar_route_bit_for_bit():
    """The lanes (``h_singular_lanes``: 3-DOF, rank 2, a coupled translation) run the scalar
    route's steps in its order of operations: on every row both decide, the same bits; the rows
    the lanes leave are the scalar route's other branches (or a power of two out of range)."""
    from screwsym_runtime import h_singular_lanes

    rng = np.random.default_rng(30)
    J, fam, _ = _families(rng, 8_000, 3)
    J = np.ascontiguousarray(J)
    N = len(J)
    rtol = runtime.resolve_rtol(None, 3)
    ref = compiled.reference_array(None, (N,), N)
    idx = np.arange(N)
    a, _ = compiled.h_buffers(None, (N,), N, 3)
    b, _ = compiled.h_buffers(None, (N,), N, 3)
    la, lb = np.zeros(N, np.int8), np.zeros(N, np.int8)
    h_singular._serial(J, idx, rtol, ref, *a, la, *h_singular._work())
    h_singular_lanes.lanes(J, idx, rtol, ref, *b, lb)
    both = (la == 0) & (lb == 0)
    assert not (lb == 0)[la != 0].any()  # nothing decided by the lanes alone
    assert both[fam == 0].mean() > 0.9 and both[fam == 7].mean() > 0.9 and both[fam == 4].mean() > 0.5
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x[both].view(np.uint8), y[both].view(np.uint8))
    assert not both[fam == 1].any()  # an uncoupled translation: the scalar route's pencil of two
