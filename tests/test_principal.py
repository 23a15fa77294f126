"""Principal twists against the paper's table and independent classical oracles."""

import importlib.util
import json
import math
import subprocess
import sys
import warnings

import mpmath
import numpy as np
import pytest
import sympy
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from screwsym import analyze, screws, se3
from screwsym.cli import main
from screwsym.dual import Dual
from screwsym.errors import InputError, ShapeError
from screwsym.jacobians import serial_jacobian, to_array
from screwsym.mechanisms import default_jacobian
from screwsym.reference import reference_h, reference_omega

from .kernel_reference import pencil_of_columns

EPS = np.finfo(float).eps


random_rotation = se3.random_rotation


def printed(value: float, text: str) -> bool:
    """``value`` rounds to the paper's printed number ``text`` (same decimals)."""
    dec = len(text.split(".")[1]) if "." in text else 0
    return round(value, dec) == float(text)


def same_up_to_sign(got, want_texts):
    got = np.asarray(got, dtype=float)
    for s in (1, -1):
        if all(printed(s * g, w) for g, w in zip(got, want_texts, strict=True)):
            return True
    return False


# ----------------------------------------------------------------------------- the paper's 3-RPS table


@pytest.fixture(scope="module")
def rps_result():
    return analyze(default_jacobian("3rps"), name="3rps")


def test_3rps_omega_basis_every_printed_digit(rps_result):
    om = rps_result.omega_basis
    for mode, (lam, lam0) in zip(om, [("3.92612", "-0.91996"), ("1.87034", "0.44710"), ("0", "0")], strict=True):
        assert printed(float(mode.eigenvalue[0]), lam)
        assert printed(float(mode.eigenvalue[1]), lam0)
    assert printed(om[0].pitch, "-0.117159")
    assert printed(om[1].pitch, "0.119524")
    assert om[2].pitch == math.inf and om[2].kind == "translation"
    assert [m.kind for m in om] == ["screw", "screw", "translation"]
    # The paper prints vx of V1 as 0.59693; the computed 0.596983 differs in the 5th decimal.
    # The paper's own pitch decides it is a misprint: see test_paper_v1_misprint.
    V1 = ["1.61698", "-1.11205", "0.27354", "0.59698", "1.14580", "-0.55239"]
    V2 = ["-0.63533", "-1.06544", "-0.57580", "0.13730", "-0.28080", "-0.02015"]
    V3 = ["0", "0", "0", "0", "0", "0.90320"]
    for mode, want in zip(om, [V1, V2, V3], strict=True):
        assert same_up_to_sign(screws.to_vector(mode.twist), want)
    assert rps_result.partition.screw == 2 and rps_result.partition.translation == 1


def test_paper_v1_misprint():
    """The paper's printed pitch h1 = −0.117159 follows from V1 with vx = 0.59698, not 0.59693."""
    w = np.array([1.61698, -1.11205, 0.27354])

    def h(vx):
        return float(w @ np.array([vx, 1.14580, -0.55239]) / (w @ w))

    assert printed(h(0.59698), "-0.11716")
    assert not printed(h(0.59693), "-0.11716")


def test_3rps_h_basis_finite_pitch_and_exact_infinities(rps_result):
    hb = rps_result.h_basis
    assert printed(hb[0].pitch, "-0.17648")
    # the paper's first h-basis twist, with its unit-θ normalisation
    assert same_up_to_sign(
        screws.to_vector(hb[0].twist), ["1.10500", "-1.35959", "0", "0.55638", "0.85062", "-0.80373"]
    )
    # the paper prints ∓2.85962e7 (round-off); the exact answer is an infinite pair whose
    # limiting twist is the ω-basis pure translation (0, 0, 0) + ε(0, 0, 0.90320)
    assert [hb[1].pitch, hb[2].pitch] == [-math.inf, math.inf]
    for s in hb[1:]:
        assert same_up_to_sign(screws.to_vector(s.twist), ["0", "0", "0", "0", "0", "0.90320"])
        assert s.point is None


def test_cli_example_prints_the_paper_table(capsys):
    assert main(["example", "3rps"]) == 0
    out = capsys.readouterr().out
    for text in [
        "3.92612",
        "1.87034",
        "-0.117159",
        "0.119524",
        "1.61698",
        "-1.11205",
        "0.903204",
        "-0.176476",
        "1.105",
        "-1.35959",
    ]:
        assert text in out
    assert main(["example", "3rps", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [m["kind"] for m in data["omega_basis"]] == ["screw", "screw", "translation"]
    assert data["omega_basis"][2]["pitch"] == "inf"
    assert [s["pitch"] for s in data["h_basis"][1:]] == ["-inf", "inf"]
    assert data["partition"] == {"screw": 2, "translation": 1, "self_motion": 0}
    assert printed(data["omega_basis"][0]["eigenvalue"][1], "-0.91996")


def test_3rps_mpmath_mode_agrees(rps_result):
    with mpmath.workdps(50):
        Jm = default_jacobian("3rps", "mpmath")
    res = analyze(Jm, kind="mpmath", dps=50)
    for a, b in zip(res.omega_basis, rps_result.omega_basis, strict=True):
        assert abs(float(a.eigenvalue[0]) - b.eigenvalue[0]) < 1e-13
        assert abs(float(a.eigenvalue[1]) - b.eigenvalue[1]) < 1e-13
    assert abs(float(res.h_basis[0].pitch) - rps_result.h_basis[0].pitch) < 1e-12


# ----------------------------------------------------------------------------- the cylindroid


@settings(max_examples=40, deadline=None)
@given(
    p0=st.floats(-1, 1),
    m=st.floats(0.05, 1),
    a1=st.floats(-1.5, 1.5),
    da=st.floats(0.2, 2.9),
    seed=st.integers(0, 2**31),
)
def test_cylindroid_principal_pitches(p0, m, a1, da, seed):
    """Screws from Ball's parametrisation p(α) = p0 + m cos 2α give principal pitches p0 ± m."""
    rng = np.random.default_rng(seed)
    A = se3.motion(random_rotation(rng), rng.normal(size=3))

    def gen(alpha):
        S = screws.screw(
            [math.cos(alpha), math.sin(alpha), 0], [0, 0, -m * math.sin(2 * alpha)], p0 + m * math.cos(2 * alpha)
        )
        return se3.act(A, S)

    S1, S2 = gen(a1), gen(a1 + da)
    res = analyze(serial_jacobian([S1, S2]))
    hs = [s.pitch for s in res.h_basis]
    assert np.allclose(hs, [p0 + m, p0 - m], atol=1e-9)
    # MATH.md's closed form from the two screws' own dual angle and pitches
    ang = screws.dual_angle(S1, S2)
    phi, d = ang.re, ang.du
    h1, h2 = screws.pitch(S1), screws.pitch(S2)
    mid = 0.5 * (h1 + h2 + d / math.tan(phi))
    rad = 0.5 / math.sin(phi) * math.sqrt((h1 - h2) ** 2 + d**2)
    assert np.allclose(hs, [mid + rad, mid - rad], atol=1e-8)
    # the principal axes are the cylindroid's x and y axes, meeting at its centre
    p = se3.split(A)[1]
    assert np.allclose(res.center, p, atol=1e-8)
    assert abs(np.dot(res.h_basis[0].direction, res.h_basis[1].direction)) < 1e-9


# ----------------------------------------------------------------------------- the 3-system normal form


@settings(max_examples=30, deadline=None)
@given(h=st.lists(st.floats(-2, 2), min_size=3, max_size=3, unique=True), seed=st.integers(0, 2**31))
def test_three_system_normal_form(h, seed):
    rng = np.random.default_rng(seed)
    assume(min(abs(a - b) for i, a in enumerate(h) for b in h[i + 1 :]) >= 1e-3)
    J0 = np.zeros((6, 3))
    J0[:3] = np.eye(3)
    J0[3:] = np.diag(h)
    A = se3.motion(random_rotation(rng), rng.normal(size=3))
    cols = [se3.act(A, Dual(J0[:3, i], J0[3:, i])) for i in range(3)]
    M = rng.normal(size=(3, 3))
    while abs(np.linalg.det(M)) < 0.2:
        M = rng.normal(size=(3, 3))
    J = to_array(serial_jacobian(cols)) @ M
    res = analyze(J)
    assert np.allclose([s.pitch for s in res.h_basis], sorted(h, reverse=True), atol=1e-8)
    D = np.array([s.direction for s in res.h_basis])
    assert np.allclose(np.abs(D @ D.T), np.eye(3), atol=1e-8)
    assert np.allclose(res.center, se3.split(A)[1], atol=1e-8)
    for s in res.h_basis:
        assert np.allclose(s.point + np.dot(res.center - s.point, s.direction) * s.direction, res.center, atol=1e-8)


# ----------------------------------------------------------------------------- 2-DOF formulas (7)-(8)


@settings(max_examples=40, deadline=None)
@given(phi=st.floats(0.1, math.pi - 0.1), d=st.floats(-2, 2), h1=st.floats(-1, 1), h2=st.floats(-1, 1))
def test_two_dof_omega_basis_formulas(phi, d, h1, h2):
    if abs(phi - math.pi / 2) < 1e-3:
        return  # λ1 = λ2 there: the repeated case, tested separately
    S1 = screws.screw([1, 0, 0], [0, 0, 0], h1)
    S2 = screws.screw([math.cos(phi), math.sin(phi), 0], [0, 0, d], h2)
    res = analyze(serial_jacobian([S1, S2]))
    c2, s2 = math.cos(phi / 2) ** 2, math.sin(phi / 2) ** 2
    t = math.tan(phi / 2)
    want = {
        "plus": (2 * c2, 2 * c2 * (h1 + h2 - d * t), 0.5 * (h1 + h2 - d * t), np.array([1, 1]) / math.sqrt(2)),
        "minus": (2 * s2, 2 * s2 * (h1 + h2 + d / t), 0.5 * (h1 + h2 + d / t), np.array([1, -1]) / math.sqrt(2)),
    }
    for mode in res.omega_basis:
        key = min(want, key=lambda k: abs(want[k][0] - mode.eigenvalue[0]))
        lam, lam0, h, th = want[key]
        assert math.isclose(mode.eigenvalue[0], lam, abs_tol=1e-12)
        assert math.isclose(mode.eigenvalue[1], lam0, abs_tol=1e-10)
        assert math.isclose(mode.pitch, h, rel_tol=1e-9, abs_tol=1e-9)
        assert math.isclose(mode.magnitude, math.sqrt(lam), rel_tol=1e-12)
        assert np.allclose(np.abs(mode.joint_rates), np.abs(th), atol=1e-12)


def test_two_dof_exact_mode():
    """cos φ = 3/5, d = 1, h1 = 1/2, h2 = 0: λ̂ = 8/5 + ε0 and 2/5 + ε1 exactly (eq. 7)."""
    S1 = screws.screw(np.array([1, 0, 0], dtype=object), np.array([0, 0, 0], dtype=object), sympy.Rational(1, 2))
    S2 = screws.screw(np.array([3, 4, 0], dtype=object), np.array([0, 0, 1], dtype=object), 0)
    res = analyze(serial_jacobian([S1, S2]))
    assert res.kind == "sympy"
    assert [m.eigenvalue for m in res.omega_basis] == [(sympy.Rational(8, 5), 0), (sympy.Rational(2, 5), 1)]
    assert [m.pitch for m in res.omega_basis] == [0, sympy.Rational(5, 4)]
    # h-basis closed form: ½(h1 + h2 + d cot φ) ± ½ csc φ √((h1 − h2)² + d²), cot = 3/4, csc = 5/4
    mid = sympy.Rational(1, 2) * (sympy.Rational(1, 2) + sympy.Rational(3, 4))
    rad = sympy.Rational(5, 8) * sympy.sqrt(sympy.Rational(1, 4) + 1)
    assert [sympy.simplify(s.pitch - w) for s, w in zip(res.h_basis, [mid + rad, mid - rad], strict=True)] == [0, 0]


def test_repeated_eigenvalue_gives_a_valid_flagged_basis():
    """φ = π/2: g = I (λ repeated). The dual problem then picks the eigenvectors of g0."""
    S1 = screws.screw([1, 0, 0], [0, 0, 0], 0.5)
    S2 = screws.screw([0, 1, 0], [0, 0, 1], 0.0)
    res = analyze(serial_jacobian([S1, S2]))
    assert res.repeated and all(m.repeated for m in res.omega_basis)
    Th = np.array([m.joint_rates for m in res.omega_basis]).T
    assert np.allclose(Th.T @ Th, np.eye(2), atol=1e-14)
    g0 = res.metric.du
    off = Th.T @ g0 @ Th
    assert abs(off[0, 1]) < 1e-12  # solvability of the dual part inside the eigenspace
    # then the ω-basis coincides with the h-basis: pitches (1 ± √5)/4
    assert np.allclose(sorted(m.pitch for m in res.omega_basis), [(1 - 5**0.5) / 4, (1 + 5**0.5) / 4])
    assert np.allclose(sorted(s.pitch for s in res.h_basis), [(1 - 5**0.5) / 4, (1 + 5**0.5) / 4])


def test_exact_repeated_and_translation():
    """Exact mode: a Cartesian-plus-rotation chain with a pure translation and a zero eigenvalue."""
    J = np.array([[0, 0, 1], [0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [sympy.Rational(1, 3), 0, 0]], dtype=object)
    res = analyze(J)
    kinds = [m.kind for m in res.omega_basis]
    assert kinds.count("translation") == 1 and kinds.count("screw") == 2
    for m in res.omega_basis:
        if m.kind == "screw":
            # residuals of the exact eigenpair
            g = res.metric.re
            assert all(sympy.simplify(x) == 0 for x in (g @ m.joint_rates - m.eigenvalue[0] * m.joint_rates))


def test_self_motion_is_reported():
    S = screws.screw([0, 0, 1], [1, 0, 0], 0.0)
    T = screws.screw([1, 0, 0], [0, 0, 0], 0.2)
    res = analyze(serial_jacobian([S, S, T]))
    kinds = [m.kind for m in res.omega_basis]
    assert kinds.count("self-motion") == 1
    sm = next(m for m in res.omega_basis if m.kind == "self-motion")
    assert np.allclose(np.abs(sm.joint_rates), [1 / 2**0.5, 1 / 2**0.5, 0], atol=1e-12)
    assert res.partition.self_motion == 1


# ----------------------------------------------------------------------------- tiny twist columns


def _kernel_kinds(J, reference=None):
    """The generated kernels' ω- and h-basis kinds of one (6, n) J, for each backend (names)."""
    import screwsym_kernels as K

    names = {K.KIND_SCREW: "screw", K.KIND_TRANSLATION: "translation", K.KIND_SELF_MOTION: "self-motion"}
    n = J.shape[1]
    ok, hk = (K.omega_basis_3dof, K.h_basis_3dof) if n == 3 else (K.omega_basis_2dof, K.h_basis_2dof)
    backends = ["numpy"] + (["numba"] if importlib.util.find_spec("numba") else [])
    return {
        be: (
            [names[k] for k in ok(J, backend=be, reference=reference).kinds],
            [names[k] for k in hk(J, backend=be, reference=reference).kinds],
        )
        for be in backends
    }


def _mp_twist(J, theta):
    """The twist J θ at 50 digits of a float (6, n) J and mpmath θ: (ω, v) as mpmath lists."""
    with mpmath.workdps(50):
        tw = [mpmath.fsum(mpmath.mpf(float(J[i, j])) * theta[j] for j in range(J.shape[1])) for i in range(6)]
    return tw[:3], tw[3:]


def _mp_unit(x):
    with mpmath.workdps(50):
        n = mpmath.sqrt(mpmath.fsum(t * t for t in x))
        return [t / n for t in x]


def _check_h_screw(s, J, theta):
    """A finite h-basis screw of ``analyze`` against the mpmath unit θ (either sign) and the axis
    (ω/|ω|, ω×v/|ω|²) and twist of the 50-digit twist Jθ."""
    t = s.joint_rates
    sg = 1 if sum(float(x) * y for x, y in zip(theta, t, strict=True)) >= 0 else -1
    theta = [sg * x for x in theta]
    assert np.abs(t - np.array([float(x) for x in theta])).max() <= 1e-9
    w, v = _mp_twist(J, theta)
    with mpmath.workdps(50):
        ww = mpmath.fsum(x * x for x in w)
        d = np.array([float(x / mpmath.sqrt(ww)) for x in w])
        c = [w[1] * v[2] - w[2] * v[1], w[2] * v[0] - w[0] * v[2], w[0] * v[1] - w[1] * v[0]]
        p = np.array([float(x / ww) for x in c])
    tw = np.array([float(x) for x in w + v])
    assert np.abs(s.direction - d).max() <= 1e-12
    assert np.abs(s.point - p).max() <= 1e-12 * max(1.0, np.abs(p).max())
    got = np.concatenate([s.twist.re, s.twist.du])
    assert np.abs(got - tw).max() <= 1e-12 * np.abs(tw).max() + 4 * 2.0**-1074


def _check_omega_screws(a, J):
    """The ω-basis screws' (λ, λ0) against the 50-digit eigenpairs of g (tolerances as in
    test_float_path_agrees_with_mpmath_on_the_same_doubles)."""
    lam, lam0, _, _, _ = reference_omega(J)
    g, g0 = np.abs(a.metric.re).max(), np.abs(a.metric.du).max()
    gap = min(abs(x - y) for i, x in enumerate(lam) for y in lam[i + 1 :])
    for i, m in enumerate(a.omega_basis):
        if m.kind == "screw":
            assert abs(m.eigenvalue[0] - lam[i]) <= 64 * EPS * g
            assert abs(m.eigenvalue[1] - lam0[i]) <= 64 * EPS * (g0 + g0 * g / gap)
            assert abs(np.linalg.norm(m.joint_rates) - 1) <= 1e-15


@pytest.mark.parametrize("seed", range(3))
def test_translation_column_with_a_subnormal_twist(seed):
    """A pure-translation column (Jω = 0) whose Jv is subnormal (2**-1070 of a unit vector) beside
    two normal screws: its column scale 2**1069 overflowed (OverflowError from ldexp_scalar). By
    the policy (|Jvθ| ≤ rtol‖Jv‖κ) it is a self-motion, as in the generated kernels (both
    backends); the screws are the 50-digit pencil of the other columns (θ₃ = 0), their axes those
    of the 50-digit twist Jθ; the self-motion's magnitude is |Jv e₃|."""
    rng = np.random.default_rng([81, seed])
    J = rng.standard_normal((6, 3))
    J[:3, 2] = 0.0
    u = rng.standard_normal(3)
    J[3:, 2] = np.ldexp(u / np.abs(u).max(), -1070)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        a = analyze(J)
    kinds = (["screw", "screw", "self-motion"], ["screw", "screw", "self-motion"])
    assert ([m.kind for m in a.omega_basis], [s.kind for s in a.h_basis]) == kinds
    assert all(k == kinds for k in _kernel_kinds(J).values())
    _check_omega_screws(a, J)
    sm = a.omega_basis[2]
    assert np.array_equal(np.abs(sm.joint_rates), [0.0, 0.0, 1.0])
    with mpmath.workdps(50):
        ref = float(mpmath.sqrt(mpmath.fsum(mpmath.mpf(float(x)) ** 2 for x in J[3:, 2])))
    assert abs(sm.magnitude - ref) <= 2.0**-1074
    pitches, th = reference_h(J[:, :2])
    assert np.abs(np.array(a.h_pitches[:2]) - pitches).max() <= 1e-12 * max(1.0, np.abs(pitches).max())
    for c in range(2):
        _check_h_screw(a.h_basis[c], J, [mpmath.mpf(float(x)) for x in th[:, c]] + [mpmath.mpf(0)])
    s = a.h_basis[2]
    assert s.pitch == math.inf and np.array_equal(np.abs(s.joint_rates), [0.0, 0.0, 1.0])
    assert (s.direction == 0).all() and s.point is None
    m = analyze(J, kind="mpmath", dps=30)
    assert [x.kind for x in m.h_basis] == kinds[1] and [x.kind for x in m.omega_basis] == kinds[0]
    assert np.abs(np.array([float(x) for x in m.h_pitches[:2]]) - pitches).max() <= 1e-12 * np.abs(pitches).max()


@pytest.mark.parametrize("n", [2, 3])
def test_uncoupled_translation_with_a_tiny_twist(n):
    """The last column a pure translation, v ⊥ range(Jω) (uncoupled), with all of Jv 2**-535 of Jω:
    its twist ≈ 1e-161, |v|² subnormal. Its column scale 2**535 made |D x|² overflow (θ = 0, a NaN
    direction and RuntimeWarnings). Now: the kernels' kinds (both backends), a unit θ = e_n and
    the direction v/|v| of the 50-digit twist; the screws are the 50-digit pencil of the other
    columns; the ω-basis translation's magnitude is the 50-digit |Jv θ|."""
    rng = np.random.default_rng([82, n])
    J = rng.standard_normal((6, n))
    J[:3, n - 1] = 0.0
    w = J[:3, : n - 1]
    J[3:, n - 1] = np.cross(w[:, 0], w[:, 1] if n == 3 else rng.standard_normal(3))
    J[3:] *= 2.0**-535
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        a = analyze(J)
    kinds = ["screw"] * (n - 1) + ["translation"]
    assert [m.kind for m in a.omega_basis] == kinds and [s.kind for s in a.h_basis] == kinds
    assert all(k == (kinds, kinds) for k in _kernel_kinds(J).values())
    _check_omega_screws(a, J)
    tr = a.omega_basis[n - 1]
    assert np.array_equal(np.abs(tr.joint_rates), np.eye(n)[n - 1])
    with mpmath.workdps(50):
        v = [mpmath.mpf(float(x)) for x in J[3:, n - 1]]
        ref = float(mpmath.sqrt(mpmath.fsum(x * x for x in v)))
        d = np.array([float(x) for x in _mp_unit(v)])
    assert 1e-162 < ref < 1e-160 and abs(tr.magnitude - ref) <= 4 * EPS * ref
    pitches, thetas = pencil_of_columns(J, list(range(n - 1)))
    assert np.abs(np.array(a.h_pitches[: n - 1]) - pitches).max() <= 1e-12 * np.abs(pitches).max()
    for c, theta in enumerate(thetas):
        _check_h_screw(a.h_basis[c], J, theta)
    s = a.h_basis[n - 1]
    assert s.pitch == math.inf and s.point is None
    assert np.array_equal(np.abs(s.joint_rates), np.eye(n)[n - 1])
    assert np.abs(s.direction * np.sign(s.joint_rates[n - 1]) - d).max() <= 1e-15
    m = analyze(J, kind="mpmath", dps=30)
    assert [x.kind for x in m.h_basis] == kinds and [x.kind for x in m.omega_basis] == kinds
    assert np.abs(np.array([float(x) for x in m.h_basis[n - 1].direction]) - s.direction).max() <= 1e-15


@pytest.mark.parametrize("n", [2, 3])
@pytest.mark.parametrize("scale", [1e-16, 2.0**-600, 1e-310])
def test_h_basis_locks_a_joint_below_rtol(n, scale):
    """A generic column scaled to ``scale`` of the others: below rtol, so the policy, deciding on
    J itself, calls its joint a self-motion, in both bases, in the library and in the kernels (both
    backends). The h-basis locks that joint before its column scaling, which would make it as
    large as the rest: the other screws are the 50-digit pencil of the other columns. (The
    library's screw was that joint's own, sharing its θ with the self-motion, and the kernels'
    closed form, deciding the rank on the column-scaled Jω, called the column a screw.)"""
    import screwsym_kernels as K

    rng = np.random.default_rng([83, n])
    J = rng.standard_normal((6, n))
    J[:, 0] *= scale
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        a = analyze(J)
    kinds = ["screw"] * (n - 1) + ["self-motion"]
    assert [m.kind for m in a.omega_basis] == kinds and [s.kind for s in a.h_basis] == kinds
    assert all(k == (kinds, kinds) for k in _kernel_kinds(J).values())
    pitches, thetas = pencil_of_columns(J, list(range(1, n)))
    assert np.abs(np.array(a.h_pitches[: n - 1]) - pitches).max() <= 1e-12 * np.abs(pitches).max()
    for c, theta in enumerate(thetas):
        _check_h_screw(a.h_basis[c], J, theta)
    assert np.allclose(np.abs(a.h_basis[n - 1].joint_rates), np.eye(n)[0], rtol=0, atol=1e-15)
    kern = K.h_basis_3dof if n == 3 else K.h_basis_2dof
    for be in ["numpy"] + (["numba"] if importlib.util.find_spec("numba") else []):
        h = kern(J, backend=be)
        assert np.abs(h.pitches[: n - 1] - pitches).max() <= 1e-12 * np.abs(pitches).max(), be
        lib = np.array([s.joint_rates for s in a.h_basis[: n - 1]], dtype=float).T
        assert np.allclose(h.joint_rates[:, : n - 1], lib, rtol=0, atol=1e-12), be


@pytest.mark.parametrize("n", [2, 3])
def test_h_basis_decides_the_rank_with_the_reference(n):
    """A reference magnitude of Jω (a closed loop's terms of eq. 16) large enough to call the
    smallest singular value of Jω round-off: rank n − 1, so the h-basis has a translation, in the
    library and the kernels alike (the kernels' closed form once ignored the reference)."""
    rng = np.random.default_rng([84, n])
    J = rng.standard_normal((6, n))
    J[:, n - 1] *= 1e-3  # σ_min of Jω well below the others
    sv = np.linalg.svd(J[:3], compute_uv=False)
    ref = np.sqrt(sv[-1] * sv[-2]) / (32 * 3 * EPS)  # rtol·ref between σ_min and the next
    a = analyze(J, scale=(ref, 0.0))
    kinds = [s.kind for s in a.h_basis]
    assert [m.kind for m in a.omega_basis].count("screw") == n - 1  # r = n − 1
    assert kinds != ["screw"] * n  # (r = n − 1: a translation, coupled or not)
    for be, (ok, hk) in _kernel_kinds(J, reference=(ref, 0.0)).items():
        assert hk == kinds and ok == [m.kind for m in a.omega_basis], be


# ----------------------------------------------------------------------------- float vs mpmath at 50 digits


@pytest.mark.parametrize("seed", range(8))
def test_float_path_agrees_with_mpmath_on_the_same_doubles(seed):
    """Tolerances: |Δλ| ≤ 64 ε‖g‖, |Δλ0| ≤ 64 ε (‖g0‖ + ‖g0‖‖g‖/gap), as multiples of ε."""
    rng = np.random.default_rng(seed)
    n = 3 if seed % 2 else 2
    J = rng.normal(size=(6, n))
    f = analyze(J)
    with mpmath.workdps(50):
        m = analyze(J, kind="mpmath", dps=50)
    g = np.abs(f.metric.re).max()
    g0 = np.abs(f.metric.du).max()
    lams = [float(x.eigenvalue[0]) for x in m.omega_basis]
    gap = min(abs(a - b) for i, a in enumerate(lams) for b in lams[i + 1 :])
    for a, b in zip(f.omega_basis, m.omega_basis, strict=True):
        assert abs(a.eigenvalue[0] - float(b.eigenvalue[0])) <= 64 * EPS * g
        assert abs(a.eigenvalue[1] - float(b.eigenvalue[1])) <= 64 * EPS * (g0 + g0 * g / gap)
    for a, b in zip(f.h_basis, m.h_basis, strict=True):
        assert abs(a.pitch - float(b.pitch)) <= 1e-10 * (1 + abs(float(b.pitch)))


def test_batched_input_returns_one_analysis_per_configuration():
    rng = np.random.default_rng(0)
    J = rng.normal(size=(4, 6, 3))
    res = analyze(J)
    assert res.shape == (4,)
    for i in range(4):
        assert np.allclose(res[i].pitches, analyze(J[i]).pitches)


# ----------------------------------------------------------------------------- bad input and the CLI


@pytest.mark.parametrize(
    "J, exc, match",
    [
        (np.ones((5, 3)), ShapeError, "6, n"),
        (np.ones((6, 0)), ShapeError, "6, n"),
        (np.full((6, 2), np.nan), InputError, "finite"),
        (np.array([[1, 0], [0, 0], [0, 0], [0, 0], [0, 0], [0, 0]], dtype=float), InputError, "column 1 is all zero"),
    ],
)
def test_analyze_bad_input(J, exc, match):
    with pytest.raises(exc, match=match):
        analyze(J)


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "screwsym.cli", *args], capture_output=True, text=True)


def test_cli_errors_are_one_line(tmp_path):
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text('[[joint]]\ntype = "spherical"\naxis = [0, 0, 1]\npoint = [0, 0, 0]\n')
    bad_json = tmp_path / "bad.json"
    bad_json.write_text('{"jacobian": [[1, 0], [0, 1], [0, 0], [0, 0], [0, 0]]}')
    nan_json = tmp_path / "nan.json"
    nan_json.write_text('{"jacobian": [[1], [0], [0], [0], [0], [NaN]]}')
    zero_col = tmp_path / "zero.json"
    zero_col.write_text('{"jacobian": [[1, 0], [0, 0], [0, 0], [0, 0], [0, 0], [0, 0]]}')
    code = tmp_path / "code.json"
    code.write_text('{"jacobian": [["__import__(\\"os\\")"], [0], [0], [0], [0], [0]]}')
    for path, match in [
        (bad_toml, "unknown joint type"),
        (bad_json, "6 rows"),
        (nan_json, "finite"),
        (zero_col, "all zero"),
        (code, "list of numbers"),
        (tmp_path / "missing.json", "cannot read"),
    ]:
        r = run_cli("analyze", str(path))
        assert r.returncode == 2
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and match in lines[0], r.stderr
        assert "Traceback" not in r.stderr
    r = run_cli("example", "nope")
    assert r.returncode == 2 and "3rps" in r.stderr


def test_cli_toml_chains_match_the_library(tmp_path):
    f = tmp_path / "arm.toml"
    f.write_text(
        'name = "arm"\nconfiguration = [0.3, -0.4, 0.9]\n'
        '[[joint]]\ntype = "revolute"\naxis = [0, 0, 1]\npoint = [0, 0, 0]\n'
        '[[joint]]\ntype = "revolute"\naxis = [0, 1, 0]\npoint = [0, 0, 1]\n'
        '[[joint]]\ntype = "helical"\naxis = [0, 1, 0]\npoint = [1, 0, 1]\npitch = 0.1\n'
    )
    r = run_cli("analyze", str(f), "--json")
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    from screwsym.jacobians import poe_jacobian

    S = np.array([[0, 0, 1, 0, 0, 0], [0, 1, 0, -1, 0, 0], [0, 1, 0, -1, 0.1, 1]], dtype=float)
    want = analyze(poe_jacobian(S, [0.3, -0.4, 0.9]))
    assert np.allclose([m["eigenvalue"][0] for m in data["omega_basis"]], [m.eigenvalue[0] for m in want.omega_basis])
    dh = tmp_path / "dh.toml"
    dh.write_text(
        "configuration = [0.1, 0.2]\n[dh]\nrows = [[0, 1.5707963267948966, 0.3, 0], [0.5, 0, 0, 0]]\n"
        'joint_types = "RR"\n'
    )
    r = run_cli("analyze", str(dh))
    assert r.returncode == 0 and "ω-basis" in r.stdout
    dh.write_text("configuration = [0.1]\n[dh]\nrows = [[0, 0, 0.3]]\n")
    r = run_cli("analyze", str(dh))
    assert r.returncode == 2 and "4 columns" in r.stderr


def test_redundant_arm_self_motion_is_found_at_the_float_tolerance():
    """n = 7: a self-motion must be reported even though √(eigenvalue of NᵀJvᵀJvN) is only
    √ε-accurate — the decision uses |Jv θ| (regression: 7 of 12 seeded cases were missed)."""
    rng = np.random.default_rng([11, 7])
    for J in rng.standard_normal((12, 6, 7)):
        a = analyze(J)
        kinds = [m.kind for m in a.omega_basis]
        assert kinds.count("self-motion") == 1 and kinds.count("translation") == 3, kinds
        th = next(m.joint_rates for m in a.omega_basis if m.kind == "self-motion")
        assert np.abs(J @ th).max() < 1e-12


def test_mpmath_json_keeps_every_digit_and_low_dps_is_refused():
    """mpmath results go to JSON as decimal strings with the working precision's digits."""
    import json

    import mpmath

    from screwsym.cli import main as cli_main
    from screwsym.mechanisms import get

    with mpmath.workdps(40):
        J = get("3rps").jacobian([1, mpmath.mpf(2) / 3, mpmath.mpf(3) / 4], kind="mpmath")
        ref = mpmath.eigsy(mpmath.matrix((J.re.T @ J.re).tolist()), eigvals_only=True)
        a = analyze(J, kind="mpmath", dps=40)
    lam = json.loads(a.to_json())["omega_basis"][0]["eigenvalue"][0]
    assert isinstance(lam, str) and len(lam.replace(".", "").lstrip("0")) >= 38
    with mpmath.workdps(40):
        assert abs(mpmath.mpf(lam) - max(ref)) < mpmath.mpf(10) ** -35
    with pytest.raises(InputError, match="dps"):
        analyze(J, kind="mpmath", dps=5)
    assert cli_main(["example", "3rps", "--mode", "mpmath", "--dps", "5"]) == 2
