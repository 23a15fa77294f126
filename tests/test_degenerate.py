"""Degenerate screw systems against classical screw theory (issue 11).

Every expected value comes from ``tests/screw_oracle.py`` (its own mpmath implementation of
the pitch pencil on the screw system, 50 digits) or a classical closed form (the cylindroid,
Ball's parametrisation, the 3-system normal form, the paper's 3-RPS table), never from
screwsym. Each case is checked as given, then under random rigid motions of the base frame,
random basis changes J → J·A (cond(A) < 30) and column scalings 1e-3..1e3 (h-basis and
counts only), and scales J → s·J (2^e, e ∈ [−480, 480], and arbitrary s in 1e-150..1e150),
for ``analyze`` (float and mpmath), the generated kernels and ``loss_singularity``.

Test ids name the classical case; test names name the transformation; assertion messages
start with ``case / transformation / function``.

To run this file against another checkout (e.g. /work/main), the worktree's pyproject
(``pythonpath = ["."]``) and pytest's rootdir insertion must not put this worktree's screwsym
first::

    cd /work/main && PYTHONPATH=/work/main:/work/main/generated .venv/bin/python -m pytest -q \
        -p no:cacheprovider -c /work/main/pyproject.toml --rootdir /work/main \
        --import-mode=importlib /work/wt/verify/tests/test_degenerate.py
"""

from __future__ import annotations

import math
from collections import Counter
from functools import cache

import numpy as np
import pytest
import screwsym_kernels as K
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import screwsym
from screwsym.errors import InputError
from screwsym.mechanisms import get
from screwsym.singularities import loss_singularity

from .screw_oracle import (
    ball_cylindroid,
    cylindroid_pitches,
    oracle,
    prismatic,
    rigid_motion,
    rotation_from_quaternion,
    screw,
    sensitivity,
    two_screws,
)

INF = math.inf
S, T, M = "screw", "translation", "self-motion"
KIND_NAMES = {K.KIND_SCREW: S, K.KIND_TRANSLATION: T, K.KIND_SELF_MOTION: M}
# no shrinking (the message names the failing transformation; shrinking costs minutes on failures)
PROP = settings(
    deadline=None,
    derandomize=True,
    max_examples=6,
    phases=(Phase.explicit, Phase.generate),
    report_multiple_bugs=False,
    suppress_health_check=list(HealthCheck),
)

# ---------------------------------------------------------------------------- the cases


def _cols(*c):
    return np.column_stack(c)


def _rps():
    D = get("3rps").jacobian((1, 2 / 3, 3 / 4))
    return np.vstack([np.asarray(D.re, dtype=float), np.asarray(D.du, dtype=float)])


def _seven_r():
    rng = np.random.default_rng(7)
    return _cols(*[screw(rng.standard_normal(3), rng.standard_normal(3), 0.0) for _ in range(7)])


_u = np.array([1.0, 2.0, 2.0]) / 3
_q = np.array([1.0, -1.0, 0.5])
_cyl = [float(x) for x in cylindroid_pitches(0.1, -0.3, 0.7, 0.4)]
_A = two_screws(0.1, -0.3, 0.7, 0.4)


def _near(phi, h1=0.0, h2=0.0, d=1.0):
    return (two_screws(h1, h2, phi, d), [float(x) for x in cylindroid_pitches(h1, h2, phi, d)], [S, S])


# name -> (J, classical h-pitches in the policy order, classical h kinds)
CASES = {
    "2R parallel": (_cols(screw([0, 0, 1], [0, 0, 0]), screw([0, 0, 1], [1, 0, 0])), [0.0, INF], [S, T]),
    "planar 3R": (
        _cols(screw([0, 0, 1], [0, 0, 0]), screw([0, 0, 1], [1, 0, 0]), screw([0, 0, 1], [1.6, 0.7, 0])),
        [0.0, INF, INF],
        [S, T, T],
    ),
    "2H parallel pitch 0.2": (
        _cols(screw([0, 0, 1], [0, 0, 0], 0.2), screw([0, 0, 1], [1, 0, 0], 0.2)),
        [0.2, INF],
        [S, T],
    ),
    "2H parallel pitches 0.1/0.3": (
        _cols(screw([0, 0, 1], [0, 0, 0], 0.1), screw([0, 0, 1], [1, 0, 0], 0.3)),
        [-INF, INF],
        [T, T],
    ),
    "3H parallel pitches 0.1/0.2/0.4": (
        _cols(screw([0, 0, 1], [0, 0, 0], 0.1), screw([0, 0, 1], [1, 0, 0], 0.2), screw([0, 0, 1], [0, 1, 0], 0.4)),
        [-INF, INF, INF],
        [T, T, T],
    ),
    "cylindrical RP": (_cols(screw([0, 0, 1], [0, 0, 0]), prismatic([0, 0, 1])), [-INF, INF], [T, T]),
    "coaxial duplicate R": (_cols(screw(_u, _q), screw(_u, _q + 4 * _u)), [0.0, INF], [S, M]),
    "exact duplicate columns": (_cols(_A[:, 0], _A[:, 0], _A[:, 1]), _cyl + [INF], [S, S, M]),
    "coaxial duplicate + skew screw": (
        _cols(screw(_u, _q, 0.1), screw(_u, _q - 3 * _u, 0.1), screw([0, 1, 0], [0, 0, 1], -0.2)),
        None,  # cylindroid of the two distinct screws, computed below
        [S, S, M],
    ),
    "nearly parallel 1e-3": _near(1e-3),
    "nearly parallel 1e-5": _near(1e-5),
    "nearly parallel 1e-6 helical": _near(1e-6, 0.1, 0.3, 0.5),
    "nearly parallel 1e-8": _near(1e-8),
    "skew pair (cylindroid)": (_A, _cyl, [S, S]),
    "Ball cylindroid p0=0.2 m=0.5": (ball_cylindroid(0.2, 0.5, [0.3, 1.1]), [0.7, -0.3], [S, S]),
    "RP perpendicular": (_cols(screw([0, 0, 1], [0, 0, 0]), prismatic([1, 0, 0])), [0.0, INF], [S, T]),
    "RP oblique": (_cols(screw([0, 0, 1], [0, 0, 0]), prismatic([1, 0, 1])), [-INF, INF], [T, T]),
    "RRP planar": (
        _cols(screw([0, 0, 1], [0, 0, 0]), screw([0, 0, 1], [1, 0, 0]), prismatic([1, 0, 0])),
        [0.0, INF, INF],
        [S, T, T],
    ),
    "RRP P along axes": (
        _cols(screw([0, 0, 1], [0, 0, 0]), screw([0, 0, 1], [1, 0, 0]), prismatic([0, 0, 1])),
        [-INF, INF, INF],
        [T, T, T],
    ),
    "PPP": (_cols(prismatic([1, 0, 0]), prismatic([1, 1, 0]), prismatic([0, 1, 1])), [INF, INF, INF], [T, T, T]),
    "PRR intersecting": (
        _cols(prismatic([1, 0, 0]), screw([0, 0, 1], [0.5, 0, 0], 0.3), screw([0, 1, 0], [0.5, 0, 0], -0.1)),
        [0.3, -0.1, INF],
        [S, S, T],
    ),
    "PRR skew": (
        _cols(prismatic([1, 0, 0]), screw([0, 0, 1], [2, 0, 0], 0.3), screw([0, 1, 0], [-1, 0, 0], -0.1)),
        [float(x) for x in cylindroid_pitches(0.3, -0.1, math.pi / 2, 3.0)] + [INF],
        [S, S, T],
    ),
    "PRR coupled": (
        _cols(prismatic([0, 0, 1]), screw([0, 0, 1], [0, 0, 0]), screw([1, 0, 0], [0, 1, 0], 0.25)),
        [0.25, -INF, INF],
        [S, T, T],
    ),
    "PPR helical": (
        _cols(prismatic([1, 0, 0]), prismatic([0, 1, 0]), screw([0, 0, 1], [1, 2, 0], 0.5)),
        [0.5, INF, INF],
        [S, T, T],
    ),
    "PPR coupled": (
        _cols(prismatic([1, 0, 0]), prismatic([0, 1, 0]), screw([1, 0, 0], [0, 1, 2])),
        [-INF, INF, INF],
        [T, T, T],
    ),
    "3-system normal form": (
        _cols(screw([1, 0, 0], [0, 0, 0], 0.3), screw([0, 1, 0], [0, 0, 0], -0.2), screw([0, 0, 1], [0, 0, 0], 0.7)),
        [0.7, 0.3, -0.2],
        [S, S, S],
    ),
    "3-RPS l=(1,2/3,3/4)": (_rps(), [-0.176476, -INF, INF], [S, T, T]),
    "7R redundant": (_seven_r(), [-INF, INF] * 3 + [INF], [T] * 6 + [M]),
}

NAMES = list(CASES)
SMALL = [c for c in NAMES if CASES[c][0].shape[1] <= 3]
# classical tolerance of each case's stated answer (the paper prints 6 digits)
CLASSICAL_TOL = {"3-RPS l=(1,2/3,3/4)": 1e-6}


@cache
def expected(case):
    """The oracle's answer on the case's float Jacobian and its rounding sensitivities."""
    J = CASES[case][0]
    e = oracle(J)
    sh, sw = sensitivity(J)
    return e, sh, sw


def oracle_of(case, J, label):
    """The oracle on a transformed float input (its rounding included), checked against the
    classical kinds of the case: the transformation must not change the classical answer."""
    e0, _, _ = expected(case)
    e = oracle(J)
    assert (e.h_kinds, e.r, e.t, e.s, e.k) == (e0.h_kinds, e0.r, e0.t, e0.s, e0.k), f"{label}: oracle changed"
    for a, b in zip(e.h_pitches_mp, e0.h_pitches_mp, strict=True):  # invariance of the classical answer
        assert abs(float(a - b)) <= 1e-6 * max(1.0, abs(float(b))), f"{label}: oracle pitch {a} vs {b}"
    return e


def h_tol(e, sens, factor):
    return [1e-9 * max(abs(float(h)), 1.0) + factor * s for h, s in zip(e.h_pitches_mp, sens, strict=True)]


def w_tol(e, sens, factor):
    return [1e-9 * max(abs(float(h)), 1.0) + factor * s for h, s in zip(e.omega_screw_pitches, sens, strict=True)]


# ---------------------------------------------------------------------------- checkers


def _f(x):
    return float(x)


def check_no_nan(label, **arrays):
    for name, a in arrays.items():
        a = np.asarray(a, dtype=object).reshape(-1)
        bad = [x for x in a if x is not None and math.isnan(_f(x))]
        assert not bad, f"{label}: NaN in {name}"


def check_h(label, pitches, kinds, e, tol, missing):
    """Pitches in the policy order: finite decreasing, (−∞, +∞) pairs, lone +∞, self-motions."""
    p = [_f(x) for x in pitches]
    assert len(p) == e.n, f"{label}: h-basis has {len(p)} entries, expected n = {e.n}: got {p}, classical {e.h_pitches}"
    assert not any(math.isnan(x) for x in p), f"{label}: NaN pitch {p}"
    nf = e.r - e.k
    fin = [x for x in p if math.isfinite(x)]
    assert len(fin) == nf, f"{label}: {len(fin)} finite pitches, classical {nf}: got {p}, classical {e.h_pitches}"
    assert p[nf:] == e.h_pitches[nf:], f"{label}: infinite part {p[nf:]}, classical {e.h_pitches[nf:]} (got {p})"
    for i in range(nf):
        err = abs(p[i] - float(e.h_pitches_mp[i]))
        assert err <= tol[i], f"{label}: pitch {i} = {p[i]!r}, classical {float(e.h_pitches_mp[i])!r} (err {err:.3g})"
    if kinds is None:
        missing.append(label)
        return
    k = [KIND_NAMES.get(x, x) if not isinstance(x, str) else x for x in np.asarray(kinds).tolist()]
    assert k == e.h_kinds, f"{label}: h kinds {k}, classical {e.h_kinds} (pitches {p})"


def check_omega(label, kinds, pitches, eigenvalues, e, tol, scale2=1.0, check_values=True):
    kc = Counter(KIND_NAMES.get(x, x) if not isinstance(x, str) else x for x in kinds)
    want = {k: v for k, v in e.omega_kind_counts.items() if v}
    assert dict(kc) == want, f"{label}: ω-basis kinds {dict(kc)}, classical {want}"
    p = [_f(x) for x in pitches]
    assert not any(math.isnan(x) for x in p), f"{label}: NaN ω pitch {p}"
    kk = [KIND_NAMES.get(x, x) if not isinstance(x, str) else x for x in kinds]
    for x, kind in zip(p, kk, strict=True):
        if kind != S:
            assert x == INF, f"{label}: a {kind} with pitch {x}"
        else:
            assert math.isfinite(x), f"{label}: a screw mode with pitch {x}"
    if not check_values:
        return
    fin = sorted((x for x, kind in zip(p, kk, strict=True) if kind == S), reverse=True)
    for i, (a, b) in enumerate(zip(fin, e.omega_screw_pitches, strict=True)):
        assert abs(a - float(b)) <= tol[i], f"{label}: ω pitch {a!r}, classical {float(b)!r}"
    lam = sorted((_f(x) / scale2 for x in eigenvalues), reverse=True)
    lmax = float(e.omega_eigenvalues[0]) if e.r else 0.0
    for a, b in zip(lam, e.omega_eigenvalues, strict=True):
        assert abs(a - float(b)) <= 1e-11 * lmax + 1e-300 / scale2, f"{label}: ω eigenvalues {lam}, classical " + str(
            [float(x) for x in e.omega_eigenvalues]
        )


class Checks:
    """Runs independent checks and reports every failure at once (one line each), so one
    broken function does not hide the state of the others."""

    def __init__(self, input_error_ok: bool | None = None, why: str = ""):
        self.errors = []
        self.input_error_ok = input_error_ok  # None: not expected at all (propagates)
        self.why = why

    def __call__(self, what, fn, *args, **kw):
        try:
            return fn(*args, **kw)
        except InputError as exc:
            if self.input_error_ok is None:
                raise
            if not self.input_error_ok:
                self.errors.append(f"{what}: InputError ({exc}) though {self.why}")
        except AssertionError as exc:
            self.errors.append(str(exc).split("\n")[0])
        except Exception as exc:  # a crash is a failure of that function, reported with the others
            self.errors.append(f"{what}: {type(exc).__name__}: {str(exc)[:200]}")
        return None

    def done(self):
        if self.errors:
            raise AssertionError(f"{len(self.errors)} check(s) failed:\n  " + "\n  ".join(self.errors))


def run_analyze(label, J, e, htol, wtol, missing, ck, *, scale2=1.0, omega_values=True, **kw):
    L = label + " / analyze" + (f"(kind={kw['kind']})" if "kind" in kw else "")
    a = ck(L, screwsym.analyze, J, **kw)
    if a is None:
        return

    def h_part():
        hk = [getattr(s, "kind", None) for s in a.h_basis]
        check_h(L + " h-basis", [s.pitch for s in a.h_basis], None if None in hk else hk, e, htol, missing)
        for s in a.h_basis:
            check_no_nan(L + " h-basis", joint_rates=s.joint_rates, twist=list(s.twist.re) + list(s.twist.du))
            if s.point is not None:
                check_no_nan(L + " h-basis", point=s.point)

    def w_part():
        om = a.omega_basis
        ev = [m.eigenvalue[0] for m in om]
        check_omega(L + " ω-basis", [m.kind for m in om], [m.pitch for m in om], ev, e, wtol, scale2, omega_values)
        for m in om:
            check_no_nan(L + " ω-basis", eigenvalue=m.eigenvalue, twist=list(m.twist.re) + list(m.twist.du))

    def partition():
        p = a.partition
        got = (p.screw, p.translation, p.self_motion)
        assert got == (e.r, e.t, e.s), f"{L} partition {got}, classical (r, t, s) = {(e.r, e.t, e.s)}"

    ck(L + " h-basis", h_part)
    ck(L + " ω-basis", w_part)
    ck(L + " partition", partition)


def _omega_kernel(n):
    return {2: K.omega_basis_2dof, 3: K.omega_basis_3dof}.get(n, K.omega_basis_ndof)


def _h_kernel(n):
    return {2: K.h_basis_2dof, 3: K.h_basis_3dof}.get(n)


def check_omega_row(label, ob, i, e, wtol, scale2=1.0, omega_values=True):
    """Row i of an OmegaBasis batch."""
    kinds, pitches, lam = ob.kinds[i].tolist(), ob.pitches[i].tolist(), ob.eigenvalues[i].tolist()
    check_omega(label, kinds, pitches, lam, e, wtol, scale2, omega_values)
    for name in ("eigenvalues", "dual_parts", "joint_rates", "twists"):
        assert not np.isnan(getattr(ob, name)[i]).any(), f"{label}: NaN in {name}"


def check_h_row(label, hb, i, e, htol, missing):
    """Row i of an HBasis batch."""
    kinds = getattr(hb, "kinds", None)
    check_h(label, hb.pitches[i].tolist(), None if kinds is None else kinds[i], e, htol, missing)
    fin = np.isfinite(hb.pitches[i])
    assert (hb.finite[i] == fin).all(), f"{label}: finite flags {hb.finite[i]} vs pitches {hb.pitches[i]}"
    for name in ("joint_rates", "twists", "directions"):
        assert not np.isnan(getattr(hb, name)[i]).any(), f"{label}: NaN in {name}"
    assert not np.isnan(hb.points[i][:, fin]).any(), f"{label}: NaN point of a finite-pitch screw"


def run_kernels(label, J, e, htol, wtol, missing, ck, scale2=1.0, omega_values=True):
    n = J.shape[1]
    ow = _omega_kernel(n)
    ck(
        f"{label} / {ow.__name__}",
        lambda: check_omega_row(f"{label} / {ow.__name__}", ow(J[None]), 0, e, wtol, scale2, omega_values),
    )
    if n <= 3:
        L = f"{label} / omega_basis_ndof"
        ck(L, lambda: check_omega_row(L, K.omega_basis_ndof(J[None]), 0, e, wtol, scale2, omega_values))
        hk = _h_kernel(n)
        ck(
            f"{label} / {hk.__name__}",
            lambda: check_h_row(f"{label} / {hk.__name__}", hk(J[None]), 0, e, htol, missing),
        )


def run_loss(label, J, e, ck):
    def f():
        L = loss_singularity(J, with_analysis=False)
        got = (L.rotational, L.translational, L.self_motion)
        assert got == (e.r, e.t, e.s), f"{label} / loss_singularity (r, t, s) = {got}, classical {(e.r, e.t, e.s)}"

    ck(f"{label} / loss_singularity", f)


def run_all(label, J, e, htol, wtol, missing, *, omega_values=True, scale2=1.0, ck=None):
    ck = ck or Checks()
    run_analyze(label, J, e, htol, wtol, missing, ck, omega_values=omega_values, scale2=scale2)
    run_kernels(label, J, e, htol, wtol, missing, ck, omega_values=omega_values, scale2=scale2)
    run_loss(label, J, e, ck)
    ck.done()


def finish(missing):
    if missing:
        pytest.skip(f"pitches and counts pass; kinds not available yet in: {sorted(set(missing))[:3]} ...")


# ---------------------------------------------------------------------------- the oracle itself


@pytest.mark.parametrize("case", NAMES)
def test_oracle_matches_classical(case):
    """The mpmath oracle reproduces each case's classical (hand-derived or closed-form) answer."""
    J, h, kinds = CASES[case]
    e, _, _ = expected(case)
    assert e.h_kinds == kinds, f"{case}: oracle kinds {e.h_kinds}, classical {kinds}"
    assert len(e.h_pitches) == J.shape[1]
    if h is None:
        return
    tol = CLASSICAL_TOL.get(case, 1e-12)
    for a, b in zip(e.h_pitches, h, strict=True):
        if math.isinf(b):
            assert a == b, f"{case}: oracle {e.h_pitches}, classical {h}"
        else:
            assert abs(a - b) <= tol * max(1.0, abs(b)), f"{case}: oracle {e.h_pitches}, classical {h}"


def test_oracle_coaxial_skew_is_a_cylindroid():
    """The coaxial-duplicate case reduces to the cylindroid of its two distinct screws."""
    J = CASES["coaxial duplicate + skew screw"][0]
    e = oracle(J[:, [0, 2]])
    e3, _, _ = expected("coaxial duplicate + skew screw")
    assert e3.h_pitches[:2] == pytest.approx(e.h_pitches, rel=1e-12)


def test_oracle_ball_parametrisation():
    """Generators of Ball's cylindroid at any two angles give back p0 ± m."""
    for a1, a2 in [(0.1, 0.9), (-0.4, 1.3), (0.2, 0.25)]:
        e = oracle(ball_cylindroid(-0.1, 0.35, [a1, a2]))
        assert e.h_pitches == pytest.approx([0.25, -0.45], abs=1e-12)


def test_oracle_3_system_invariance():
    """The normal form moved rigidly and mixed by a basis change gives back ha, hb, hc."""
    rng = np.random.default_rng(3)
    J = CASES["3-system normal form"][0]
    R = rotation_from_quaternion(rng.standard_normal(4))
    Jm = rigid_motion(J, R, rng.standard_normal(3) * 3) @ rng.standard_normal((3, 3))
    assert oracle(Jm).h_pitches == pytest.approx([0.7, 0.3, -0.2], abs=1e-12)


# ---------------------------------------------------------------------------- the cases as given


@pytest.mark.parametrize("case", NAMES)
def test_analyze_float(case):
    J = CASES[case][0]
    e, sh, sw = expected(case)
    missing, ck = [], Checks()
    run_analyze(f"{case} / as given", J, e, h_tol(e, sh, 100), w_tol(e, sw, 100), missing, ck)
    ck.done()
    finish(missing)


@pytest.mark.parametrize("case", SMALL)
def test_analyze_mpmath(case):
    J = CASES[case][0]
    e, sh, sw = expected(case)
    missing, ck = [], Checks()
    run_analyze(f"{case} / as given", J, e, h_tol(e, sh, 100), w_tol(e, sw, 100), missing, ck, kind="mpmath", dps=30)
    ck.done()
    finish(missing)


@pytest.mark.usefixtures("kernel_backend")
@pytest.mark.parametrize("case", NAMES)
def test_kernels(case):
    J = CASES[case][0]
    e, sh, sw = expected(case)
    missing, ck = [], Checks()
    run_kernels(f"{case} / as given", J, e, h_tol(e, sh, 100), w_tol(e, sw, 100), missing, ck)
    ck.done()
    finish(missing)


@pytest.mark.parametrize("case", NAMES)
def test_loss_singularity(case):
    J = CASES[case][0]
    e, _, _ = expected(case)
    ck = Checks()
    run_loss(f"{case} / as given", J, e, ck)
    ck.done()


def test_3rps_paper_table():
    """The paper's 3-RPS h-basis: one finite pitch −0.176476 and an exact (−∞, +∞) pair."""
    a = screwsym.analyze(CASES["3-RPS l=(1,2/3,3/4)"][0])
    p = [float(s.pitch) for s in a.h_basis]
    assert len(p) == 3 and p[1:] == [-INF, INF], f"3-RPS h-basis {p}"
    assert p[0] == pytest.approx(-0.176476, abs=1e-6)


@pytest.mark.usefixtures("kernel_backend")
@pytest.mark.parametrize(
    "case", ["3-RPS l=(1,2/3,3/4)", "PRR coupled", "3-system normal form", "exact duplicate columns", "PPR helical"]
)
def test_column_scaled_1e_minus_11(case):
    """A 3-DOF Jacobian with one column scaled by 1e-11 has the same span: same h-basis, counts."""
    J = CASES[case][0].copy()
    J[:, 2] *= 1e-11
    e, sh, _ = expected(case)
    missing, ck = [], Checks()
    label = f"{case} / column 3 × 1e-11"
    run_analyze(label, J, e, h_tol(e, sh, 1e3), None, missing, ck, omega_values=False)
    ck(label, lambda: check_h_row(label + " / h_basis_3dof", K.h_basis_3dof(J[None]), 0, e, h_tol(e, sh, 1e3), missing))
    run_loss(label, J, e, ck)
    ck.done()
    finish(missing)


# ---------------------------------------------------------------------------- transformations

quaternions = st.tuples(*[st.floats(-1, 1) for _ in range(4)]).filter(lambda q: sum(x * x for x in q) > 0.01)
translations = st.tuples(*[st.floats(-5.77, 5.77) for _ in range(3)])


@pytest.mark.usefixtures("kernel_backend")
@pytest.mark.parametrize("case", NAMES)
def test_rigid_motion(case):
    """Frame invariance: R Jω, R Jv + [d]× R Jω (|d| ≤ 10) leaves every count, kind and pitch."""
    J0 = CASES[case][0]
    _, sh, sw = expected(case)
    missing = []

    @PROP
    @given(q=quaternions, d=translations)
    def run(q, d):
        J = rigid_motion(J0, rotation_from_quaternion(q), np.array(d))
        label = f"{case} / rigid motion q={np.round(q, 3).tolist()} d={np.round(d, 3).tolist()}"
        et = oracle_of(case, J, label)
        run_all(label, J, et, h_tol(et, sh, 1e3), w_tol(et, sw, 1e3), missing)

    run()
    finish(missing)


def _orthogonal(rng, n):
    Q, R = np.linalg.qr(rng.standard_normal((n, n)))
    return Q * np.sign(np.diag(R))


@pytest.mark.usefixtures("kernel_backend")
@pytest.mark.parametrize("case", NAMES)
def test_basis_change(case):
    """J → J·A with cond(A) < 30: the h-basis (a span property) and all counts are unchanged."""
    J0 = CASES[case][0]
    n = J0.shape[1]
    _, sh, _ = expected(case)
    missing = []

    @PROP
    @given(seed=st.integers(0, 2**32 - 1), logc=st.floats(0, math.log(29)))
    def run(seed, logc):
        rng = np.random.default_rng(seed)
        sig = np.exp(np.linspace(0, logc, n))
        A = _orthogonal(rng, n) @ np.diag(sig) @ _orthogonal(rng, n)
        label = f"{case} / J·A cond {sig[-1]:.1f} seed {seed}"
        J = J0 @ A
        et = oracle_of(case, J, label)
        run_all(label, J, et, h_tol(et, sh, 3e4), None, missing, omega_values=False)

    run()
    finish(missing)


@pytest.mark.usefixtures("kernel_backend")
@pytest.mark.parametrize("case", NAMES)
def test_column_scaling(case):
    """J → J·diag(c), c in 1e-3..1e3: the h-basis and all counts are unchanged."""
    J0 = CASES[case][0]
    n = J0.shape[1]
    e, sh, _ = expected(case)
    ht = h_tol(e, sh, 1e3)
    missing = []

    @PROP
    @given(ex=st.lists(st.floats(-3, 3), min_size=n, max_size=n))
    def run(ex):
        J = J0 * (10.0 ** np.array(ex))
        label = f"{case} / column scaling 10^{np.round(ex, 2).tolist()}"
        run_all(label, J, e, ht, None, missing, omega_values=False)

    run()
    finish(missing)


def _scaled(label, J0, s, e, ht, wt, missing):
    """s·J: pitches unchanged, eigenvalues × s²; InputError allowed only outside 1e-150..1e150."""
    J = J0 * s
    big = float(np.abs(J).max())
    inside = 1e-150 <= big <= 1e150
    ck = Checks(input_error_ok=not inside, why=f"max|J| = {big:.3g} is inside 1e-150..1e150")
    run_all(label, J, e, ht, wt, missing, scale2=s * s, ck=ck)


@pytest.mark.usefixtures("kernel_backend")
@pytest.mark.parametrize("case", NAMES)
def test_scale_power_of_two(case):
    """J → 2^e J, e in [−480, 480]: exact scaling; pitches unchanged, eigenvalues × 4^e."""
    J0 = CASES[case][0]
    e, sh, sw = expected(case)
    ht, wt = h_tol(e, sh, 100), w_tol(e, sw, 100)
    missing = []

    @PROP
    @given(ex=st.integers(-480, 480))
    def run(ex):
        _scaled(f"{case} / scale 2^{ex}", J0, 2.0**ex, e, ht, wt, missing)

    run()
    for ex in (-480, 480):  # the ends, always
        _scaled(f"{case} / scale 2^{ex}", J0, 2.0**ex, e, ht, wt, missing)
    finish(missing)


@pytest.mark.usefixtures("kernel_backend")
@pytest.mark.parametrize("case", NAMES)
def test_scale_general(case):
    """J → s J, s = 10^x, x in [−150, 150] (not a power of two): pitches unchanged."""
    J0 = CASES[case][0]
    e, sh, sw = expected(case)
    ht, wt = h_tol(e, sh, 1e3), w_tol(e, sw, 1e3)
    missing = []

    @PROP
    @given(x=st.floats(-150, 150))
    def run(x):
        _scaled(f"{case} / scale 10^{x:.4g}", J0, 10.0**x, e, ht, wt, missing)

    run()
    for x in (-149.7, -100.3, 99.1, 149.2):
        _scaled(f"{case} / scale 10^{x}", J0, 10.0**x, e, ht, wt, missing)
    finish(missing)


@pytest.mark.usefixtures("kernel_backend")
@pytest.mark.parametrize("n", [2, 3, 7])
def test_kernel_batch_with_tiny_and_huge_rows(n):
    """One batch holding every n-DOF case as given, at 2^-400, at 2^400 and at 1e-140: each row
    is decided on its own (a tiny row in a normal batch is not a row of self-motions)."""
    cases = [c for c in NAMES if CASES[c][0].shape[1] == n]
    rows, meta = [], []
    for c in cases:
        for s in (1.0, 2.0**-400, 2.0**400, 1e-140):
            rows.append(CASES[c][0] * s)
            meta.append((c, s))
    X = np.stack(rows)
    missing, ck = [], Checks()
    ow = _omega_kernel(n)
    ob = ck(ow.__name__ + " batch", ow, X)
    hk = _h_kernel(n)
    hb = ck(hk.__name__ + " batch", hk, X) if hk else None
    for i, (c, s) in enumerate(meta):
        e, sh, sw = expected(c)
        label = f"{c} / batch row {i} scale {s:.3g}"
        if ob is not None:
            ck(label, check_omega_row, f"{label} / {ow.__name__}", ob, i, e, w_tol(e, sw, 1e3), s * s)
        if hb is not None:
            ck(label, check_h_row, f"{label} / {hk.__name__}", hb, i, e, h_tol(e, sh, 1e3), missing)
    ck.done()
    finish(missing)
