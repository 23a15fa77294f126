"""Loops that must close (issue 23), and exact and mpmath analysis of ``[[leg]]`` closed loops.

Every expected value here is computed independently of the library: the five-bar by planar
geometry (the elbows and the end point by circle intersection, its velocity from the two
distance constraints), the 3-RPS from its geometry (MATH.md section 6, or the legs file's
joints) with ``mpmath.findroot`` and implicit differentiation, in floats, mpmath or SymPy.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy

import screwsym as ss
from screwsym import policy
from screwsym.cli import main as cli_main
from screwsym.errors import InputError, LoopClosureError
from screwsym.io import load_mechanism
from screwsym.mechanisms import get
from screwsym.singularities import classify, gain_twists

EX = Path(__file__).resolve().parent.parent / "examples"

# A five-bar with rational geometry (links 5, the cranks' pivots 6 apart) whose home pose (all
# joints at 0) has every joint at a rational point: B1 = (0, 0), E1 = (3, 4), P = (3, 9);
# B2 = (6, 0), E2 = (6, 5). The platform turns with leg 2's distal link.
PYTHAGOREAN = """
name = "five-bar (rational)"
configuration = [0, 0]
[platform]
home = [[1, 0, 0, 3], [0, 1, 0, 9], [0, 0, 1, 0], [0, 0, 0, 1]]
[[leg]]
joints = [
  {type = "revolute", axis = [0, 0, 1], point = [0, 0, 0], actuated = true},
  {type = "revolute", axis = [0, 0, 1], point = [3, 4, 0]},
  {type = "revolute", axis = [0, 0, 1], point = [3, 9, 0]},
]
[[leg]]
joints = [
  {type = "revolute", axis = [0, 0, 1], point = [6, 0, 0], actuated = true},
  {type = "revolute", axis = [0, 0, 1], point = [6, 5, 0]},
]
"""


# --------------------------------------------------------------------------- independent planar five-bar


class Planar:
    """Arithmetic of one kind for the planar computations: floats, mpmath or SymPy."""

    def __init__(self, kind: str):
        self.kind = kind
        self.m = {"float": math, "mpmath": mpmath, "sympy": sympy}[kind]

    def num(self, x):
        """A number of the geometry: the decimal it is written as (as the library reads a file)."""
        if self.kind == "mpmath":
            return mpmath.mpf(repr(float(x))) if isinstance(x, float) else mpmath.mpf(x)
        if self.kind == "sympy":
            return sympy.Rational(repr(float(x))) if isinstance(x, float) else sympy.sympify(x)
        return float(x)

    def value(self, x):
        """A configuration value: a float exactly (as the library takes it), others as given."""
        if self.kind == "mpmath":
            return mpmath.mpf(x)
        if self.kind == "sympy":
            return sympy.Rational(x) if isinstance(x, float) else sympy.sympify(x)
        return float(x)

    def rot(self, t, v):
        c, s = self.m.cos(t), self.m.sin(t)
        return (c * v[0] - s * v[1], s * v[0] + c * v[1])

    def sqrt(self, x):
        return self.m.sqrt(x)

    def atan2(self, y, x):
        return self.m.atan2(y, x)


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1])


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1]


def five_bar_geometry(data: dict):
    """The five-bar's home geometry read from a file's data: pivots, elbows, end point, crank homes."""
    l1, l2 = data["leg"][0]["joints"], data["leg"][1]["joints"]
    pt = [tuple(j["point"][:2]) for j in l1] + [tuple(j["point"][:2]) for j in l2]
    return {
        "B1": pt[0],
        "E1": pt[1],
        "P": pt[2],
        "B2": pt[3],
        "E2": pt[4],
        "h1": l1[0].get("home", 0),
        "h2": l2[0].get("home", 0),
        "e1": l1[1].get("home", 0),
        "eP": l1[2].get("home", 0),
        "e2": l2[1].get("home", 0),
    }


def five_bar(geo: dict, theta, kind: str):
    """The five-bar at the crank values θ: the passive values (elbow 1, the joint at P, elbow 2)
    and Ĵ (3, 2) rows [ω; v] as lists, by planar geometry in ``kind``.

    The end point is the intersection of the circles about the elbows on home's side of E1E2;
    its velocity solves (P − Ek)·(Ṗ − Ėk) = 0, k = 1, 2; the platform turns with leg 2's distal
    link, ω = (P − E2) × (Ṗ − Ė2) / |P − E2|², and v is the velocity of its point at the origin.
    """
    K = Planar(kind)
    g = {k: (tuple(K.num(x) for x in v) if isinstance(v, tuple) else K.num(v)) for k, v in geo.items()}
    B1, B2, E1h, E2h, Ph = g["B1"], g["B2"], g["E1"], g["E2"], g["P"]
    t1, t2 = (K.value(x) for x in theta)
    r1sq, r2sq = dot(sub(Ph, E1h), sub(Ph, E1h)), dot(sub(Ph, E2h), sub(Ph, E2h))
    side = 1 if cross(sub(E2h, E1h), sub(Ph, E1h)) > 0 else -1
    c1, c2 = K.rot(t1 - g["h1"], sub(E1h, B1)), K.rot(t2 - g["h2"], sub(E2h, B2))
    E1, E2 = (B1[0] + c1[0], B1[1] + c1[1]), (B2[0] + c2[0], B2[1] + c2[1])
    d = sub(E2, E1)
    dd = dot(d, d)
    a = (r1sq - r2sq + dd) / (2 * dd)  # along d, as a fraction of |d|
    h = K.sqrt(r1sq / dd - a * a) * side  # across d, as a fraction of |d|
    P = (E1[0] + a * d[0] - h * d[1], E1[1] + a * d[1] + h * d[0])

    def turn(u, v, uh, vh):
        """The angle by which (u → v) turned from (uh → vh): one atan2 (complex arithmetic)."""
        z = (dot(u, v), cross(u, v))  # v/u
        zh = (dot(uh, vh), -cross(uh, vh))  # uh/vh
        w = (z[0] * zh[0] - z[1] * zh[1], z[0] * zh[1] + z[1] * zh[0])
        return K.atan2(w[1], w[0])

    d1, d2 = sub(P, E1), sub(P, E2)
    d1h, d2h = sub(Ph, E1h), sub(Ph, E2h)
    phi = (
        g["e1"] + turn(c1, d1, sub(E1h, B1), d1h),
        g["eP"] + turn(d1, d2, d1h, d2h),
        g["e2"] + turn(c2, d2, sub(E2h, B2), d2h),
    )
    cols = []
    for k in range(2):
        dE1 = (-c1[1], c1[0]) if k == 0 else (0, 0)
        dE2 = (-c2[1], c2[0]) if k == 1 else (0, 0)
        # [d1; d2] Ṗ = [d1·Ė1; d2·Ė2]
        det = cross(d1, d2)
        b1, b2 = dot(d1, dE1), dot(d2, dE2)
        dP = ((b1 * d2[1] - b2 * d1[1]) / det, (d1[0] * b2 - d2[0] * b1) / det)
        w = cross(d2, sub(dP, dE2)) / r2sq
        cols.append([0, 0, w, dP[0] + w * P[1], dP[1] - w * P[0], 0])
    return phi, [[cols[k][r] for k in range(2)] for r in range(6)]


def rows_of(J) -> list:
    """A Dual Jacobian's rows [ω; v] as lists."""
    return [list(r) for r in np.vstack([J.re, J.du])]


FIVE_BAR = tomllib.loads((EX / "five_bar.toml").read_text())
FIVE_GEO = five_bar_geometry(FIVE_BAR)
THETA = (1.8, 1.2)


def test_tolerance_is_the_policys_and_sits_between_printed_digits_and_1e6():
    assert policy.loop_closure_tolerance() == policy.LOOP_CLOSURE_TOL == 1e-8
    assert policy.loop_closure_tolerance(exact=True) == policy.LOOP_CLOSURE_EXACT_TOL == 1e-40
    assert policy.loop_closed([0.0, 9e-9]) and not policy.loop_closed([0.0, 1.1e-8])
    # values printed to 10 significant digits are within the tolerance on the five-bar, 1e-6 off is not
    m = load_mechanism(EX / "five_bar.toml")
    phi, _ = five_bar(FIVE_GEO, THETA, "float")
    printed = [float(f"{x:.10g}") for x in phi]
    assert max(m.loop_closure(THETA, printed)) < policy.LOOP_CLOSURE_TOL / 5
    for k in range(3):
        off = list(phi)
        off[k] += 1e-6
        assert max(m.loop_closure(THETA, off)) > 10 * policy.LOOP_CLOSURE_TOL


# --------------------------------------------------------------------------- part 1: the five-bar


def test_five_bar_closing_values_accepted_and_agree_with_planar_geometry():
    m = load_mechanism(EX / "five_bar.toml")
    phi, J = five_bar(FIVE_GEO, THETA, "float")
    errors = m.loop_closure(THETA, phi)
    assert len(errors) == 2 and max(errors) < 1e-14
    assert np.abs(np.array(rows_of(m.jacobian(THETA, phi)), float) - np.array(J, float)).max() < 1e-13
    m.jacobian_blocks(THETA, phi)
    m.reference_scale(THETA, phi)
    assert gain_twists(m, THETA, phi).gained == 0
    assert classify(m, THETA, passive=phi).kind == "regular"
    # the library's own solve finds the same passive values
    assert np.abs(np.array(m.solve_passive(THETA).phi) - np.array(phi)).max() < 1e-12


@pytest.mark.parametrize("delta", [0.4, 1e-5])
@pytest.mark.parametrize("k", [0, 1, 2])
def test_five_bar_off_values_refused_by_every_entry_point(delta, k):
    m = load_mechanism(EX / "five_bar.toml")
    phi, _ = five_bar(FIVE_GEO, THETA, "float")
    off = list(phi)
    off[k] += delta
    calls = [
        lambda: m.jacobian(THETA, off),
        lambda: m.jacobian_blocks(THETA, off),
        lambda: m.reference_scale(THETA, off),
        lambda: gain_twists(m, THETA, off),
        lambda: classify(m, THETA, passive=off),
        lambda: m.jacobian(THETA, off, kind="mpmath"),
    ]
    for call in calls:
        with pytest.raises(LoopClosureError, match=r"do not close the loops: loop 1 .* rad in rotation"):
            call()
    # the residual named is the rotation error: a revolute off by δ turns the loop by δ
    with pytest.raises(LoopClosureError, match=f"off by {delta:.3g} rad"):
        m.jacobian(THETA, off)


@pytest.mark.parametrize("command", ["analyze", "singularities", "report"])
def test_cli_refuses_five_bar_passive_values_off_by_0_4_and_1e_5(command, capsys, tmp_path):
    phi, _ = five_bar(FIVE_GEO, THETA, "float")
    out = ["-o", str(tmp_path / "r.tex")] if command == "report" else []
    for delta in (0.4, 1e-5):
        vals = [repr(x) for x in (phi[0] + delta, phi[1], phi[2])]
        args = [command, str(EX / "five_bar.toml"), *out, "--config", *map(repr, THETA), "--passive", *vals]
        assert cli_main(args) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("screwsym: error: five-bar: the passive values do not close")
        assert f"off by {delta:.3g} rad in rotation" in err
    if command != "report":  # exactly closing values: a full analysis
        args = [command, str(EX / "five_bar.toml"), "--config", *map(repr, THETA), "--passive", *map(repr, phi)]
        assert cli_main(args) == 0
        assert capsys.readouterr().err == ""


# --------------------------------------------------------------------------- part 1: the 3-RPS


def rps_geometry_mp(l, theta):
    """MATH.md section 6: Si = Bi + li (−cos θi êi + sin θi ẑ), base circumradius 1."""
    pts = []
    for i in range(3):
        g = 2 * mpmath.pi * i / 3
        e = (mpmath.cos(g), mpmath.sin(g))
        pts.append(
            (
                e[0] - l[i] * mpmath.cos(theta[i]) * e[0],
                e[1] - l[i] * mpmath.cos(theta[i]) * e[1],
                l[i] * mpmath.sin(theta[i]),
            )
        )
    return pts


def rps_passive_mp(l, start=(0.88, 0.9, 0.12)):
    """The 3-RPS passive angles at the leg lengths l: |Si − Sj|² = 3/4 by mpmath.findroot."""

    def eqs(*th):
        S = rps_geometry_mp(l, th)
        return [sum((S[i][k] - S[(i + 1) % 3][k]) ** 2 for k in range(3)) - mpmath.mpf(3) / 4 for i in range(3)]

    return list(mpmath.findroot(eqs, [mpmath.mpf(x) for x in start], tol=mpmath.mpf(10) ** (-2 * mpmath.mp.dps + 10)))


def test_3rps_passive_values_checked_against_independent_roots(capsys):
    m = get("3rps")
    l = [1, 2 / 3, 3 / 4]
    with mpmath.workdps(50):
        phi_mp = rps_passive_mp([mpmath.mpf(1), mpmath.mpf(2) / 3, mpmath.mpf(3) / 4])
    phi = [float(x) for x in phi_mp]
    assert max(m.loop_closure(l, phi)) < 1e-15
    m.jacobian(l, phi)
    assert classify(m, l, passive=phi).kind == "regular"
    assert cli_main(["example", "3rps", "--passive", *map(repr, phi)]) == 0
    capsys.readouterr()
    for delta in (0.4, 1e-5, 1e-6):
        off = [phi[0], phi[1] + delta, phi[2]]
        for call in (
            lambda off=off: m.jacobian(l, off),
            lambda off=off: m.jacobian_blocks(l, off),
            lambda off=off: m.reference_scale(l, off),
            lambda off=off: gain_twists(m, l, off),
            lambda off=off: classify(m, l, passive=off),
        ):
            with pytest.raises(
                LoopClosureError, match="3rps: the passive values do not close the loops: loop equation"
            ):
                call()
        assert cli_main(["singularities", "3rps", "--passive", *map(repr, off)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "do not close the loops" in err and "off by" in err


def test_3rps_exact_values_closing_exactly_accepted_others_refused():
    m = get("3rps")
    half, third = sympy.Rational(1, 2), sympy.pi / 3
    # the legs flat (l = 1/2, θ = 0: Si = êi/2) and symmetric upright (l = 1, cos θ = 1/(2l)): the
    # platform circumradius is exactly 1/2 in both
    assert gain_twists(m, [half] * 3, [0] * 3).gained == 3
    assert max(m.loop_closure([1, 1, 1], [third] * 3)) < 1e-45
    assert gain_twists(m, [sympy.Integer(1)] * 3, [third] * 3).gained == 0
    with pytest.raises(LoopClosureError, match="for exact values"):
        gain_twists(m, [sympy.Integer(1)] * 3, [third + sympy.Rational(1, 10**20)] * 3)
    with pytest.raises(LoopClosureError, match="for exact values"):
        # at the flat legs (a gain singularity: every θi is a gained direction) the residual of a
        # passive error is of second order, so 1e-10 leaves one of ~1e-20
        classify(m, [half] * 3, passive=[sympy.Rational(1, 10**10), 0, 0])
    # the float image of an exact closing configuration closes within the float tolerance
    m.jacobian([1.0] * 3, [math.pi / 3] * 3)
    with pytest.raises(LoopClosureError):
        m.jacobian([1.0] * 3, [math.pi / 3 + 1e-6] * 3)


def test_hybrid6_stretched_fingers_close_for_any_finger_plane():
    m = get("hybrid6")
    theta = [0.1, 0.2, -0.1, math.pi / 2, math.pi / 2, math.pi / 2]
    assert max(m.loop_closure(theta, [0, 0, 0])) < 1e-15  # every fingertip on its vertical
    with pytest.raises(LoopClosureError):
        m.jacobian_blocks(theta, [0.4, 0, 0])


# --------------------------------------------------------------------------- part 2: mpmath and SymPy legs


def test_five_bar_mpmath_50_digits_matches_planar_geometry_and_floats():
    m = load_mechanism(EX / "five_bar.toml")
    with mpmath.workdps(50):
        phi_mp, J_mp = five_bar(FIVE_GEO, THETA, "mpmath")
        sol = m.solve_passive(list(THETA), kind="mpmath")
        assert max(abs(a - b) for a, b in zip(sol.phi, phi_mp, strict=True)) < mpmath.mpf(10) ** -45
        J = m.jacobian(list(THETA), kind="mpmath")
        assert all(isinstance(x, mpmath.mpf) for row in rows_of(J) for x in row)
        err = max(abs(a - b) for ra, rb in zip(rows_of(J), J_mp, strict=True) for a, b in zip(ra, rb, strict=True))
        assert err < mpmath.mpf(10) ** -45
        # the independent passive values, given: accepted, the same Ĵ
        J2 = m.jacobian(list(THETA), phi_mp, kind="mpmath")
        assert max(
            abs(a - b) for ra, rb in zip(rows_of(J2), J_mp, strict=True) for a, b in zip(ra, rb, strict=True)
        ) < (mpmath.mpf(10) ** -45)
        res = ss.analyze(J, kind="mpmath", dps=50)
    Jf = np.array(rows_of(m.jacobian(THETA)), float)
    assert np.abs(np.array(J_mp, dtype=float) - Jf).max() < 1e-13
    fl = ss.analyze(m.jacobian(THETA))
    assert abs(float(res.omega_basis[0].eigenvalue[0]) - fl.omega_basis[0].eigenvalue[0]) < 1e-13
    assert res.partition == fl.partition


def test_cli_mpmath_mode_on_a_legs_file(capsys):
    assert cli_main(["analyze", str(EX / "five_bar.toml"), "--mode", "mpmath", "--dps", "40", "--json"]) == 0
    import json

    d = json.loads(capsys.readouterr().out)
    with mpmath.workdps(40):
        _, J = five_bar(FIVE_GEO, (1.8, 1.2), "mpmath")
        lam = J[2][0] ** 2 + J[2][1] ** 2  # Jω = (0, 0, w): the one non-zero eigenvalue of g is |w|²
        assert abs(mpmath.mpf(d["omega_basis"][0]["eigenvalue"][0]) - lam) < mpmath.mpf(10) ** -35


def rps_legs_file_jacobian_mp(data: dict, l):
    """Ĵ of examples/3rps.toml at leg lengths l, from the file's joints, independently.

    Leg i: an R joint about ai through Bi, a prismatic joint along ui, a spherical joint at Si
    (at home, where the angle is hi and the length li⁰). Then Si(θi, li) = Bi + Rot(ai, θi − hi)
    (Si⁰ − Bi + (li − li⁰) ui); the platform is rigid: |Si − Sj|² = |Si⁰ − Sj⁰|²; θ by findroot,
    θ̇ by implicit differentiation, and the twist from the three points' velocities.
    """
    mp = mpmath

    def vec(x):
        return mp.matrix([mp.mpf(repr(float(c))) for c in x])

    def unit(x):
        v = vec(x)
        return v / mp.norm(v)

    legs = []
    for leg in data["leg"]:
        R, P, S = leg["joints"]
        legs.append(
            (
                unit(R["axis"]),
                vec(R["point"]),
                mp.mpf(repr(R["home"])),
                unit(P["axis"]),
                mp.mpf(repr(P["home"])),
                vec(S["point"]),
            )
        )

    def crs(a, b):
        return mp.matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])

    def rot(a, t, x):
        return x * mp.cos(t) + crs(a, x) * mp.sin(t) + a * (a.T * x)[0] * (1 - mp.cos(t))

    def point(i, t, li):
        a, B, h, u, l0, S0 = legs[i]
        return B + rot(a, t - h, S0 - B + (li - l0) * u)

    d2 = [mp.norm(legs[i][5] - legs[(i + 1) % 3][5]) ** 2 for i in range(3)]

    def eqs(*th):
        S = [point(i, th[i], l[i]) for i in range(3)]
        return [mp.norm(S[i] - S[(i + 1) % 3]) ** 2 - d2[i] for i in range(3)]

    th = mp.findroot(eqs, [legs[i][2] for i in range(3)], tol=mp.mpf(10) ** (-2 * mp.mp.dps + 10))
    S = [point(i, th[i], l[i]) for i in range(3)]
    dS_dth = [crs(legs[i][0], S[i] - legs[i][1]) for i in range(3)]
    dS_dl = [rot(legs[i][0], th[i] - legs[i][2], legs[i][3]) for i in range(3)]
    Cth, Cl = mp.zeros(3, 3), mp.zeros(3, 3)
    for i in range(3):
        j = (i + 1) % 3
        dlt = 2 * (S[i] - S[j])
        Cth[i, i], Cth[i, j] = (dlt.T * dS_dth[i])[0], -(dlt.T * dS_dth[j])[0]
        Cl[i, i], Cl[i, j] = (dlt.T * dS_dl[i])[0], -(dlt.T * dS_dl[j])[0]
    X = -(mp.inverse(Cth) * Cl)  # θ̇ = X l̇
    J = mp.zeros(6, 3)
    for c in range(3):
        V = [dS_dl[i] * (1 if i == c else 0) + dS_dth[i] * X[i, c] for i in range(3)]
        # Ṡk = v + ω × Sk = v − [Sk] ω: nine equations in (ω, v), consistent; least squares
        A, b = mp.zeros(9, 6), mp.zeros(9, 1)
        for k in range(3):
            s = S[k]
            sk = mp.matrix([[0, -s[2], s[1]], [s[2], 0, -s[0]], [-s[1], s[0], 0]])
            for r in range(3):
                for q in range(3):
                    A[3 * k + r, q] = -sk[r, q]
                A[3 * k + r, 3 + r] = 1
                b[3 * k + r] = V[k][r]
        x = mp.lu_solve(A.T * A, A.T * b)
        for r in range(6):
            J[r, c] = x[r]
    return J


def test_spatial_legs_file_mpmath_matches_an_independent_computation():
    data = tomllib.loads((EX / "3rps.toml").read_text())
    m = load_mechanism(EX / "3rps.toml")
    l = [0.9, 0.7, 0.8]
    with mpmath.workdps(50):
        ref = rps_legs_file_jacobian_mp(data, [mpmath.mpf(x) for x in l])
        J = rows_of(m.jacobian(l, kind="mpmath"))
        err = max(abs(J[r][c] - ref[r, c]) for r in range(6) for c in range(3))
        assert err < mpmath.mpf(10) ** -40
        res = ss.analyze(m.jacobian(l, kind="mpmath"), kind="mpmath", dps=50)
    Jf = np.array(rows_of(m.jacobian(l)), float)
    assert np.abs(Jf - np.array(ref.tolist(), dtype=float)).max() < 1e-13
    fl = ss.analyze(m.jacobian(l))
    assert (
        max(abs(float(a.eigenvalue[0]) - b.eigenvalue[0]) for a, b in zip(res.omega_basis, fl.omega_basis, strict=True))
        < 1e-12
    )


def pythagorean(tmp_path):
    p = tmp_path / "rational.toml"
    p.write_text(PYTHAGOREAN)
    return load_mechanism(p), five_bar_geometry(tomllib.loads(PYTHAGOREAN))


# crank 2 turned so that its elbow is at (10, 3): the end point (7, 7), every angle's cosine rational
EXACT_CONFIGS = [(0, 0), (0, sympy.atan2(-4, 3)), (sympy.atan2(-7, 24), sympy.Integer(0))]


@pytest.mark.parametrize("theta", EXACT_CONFIGS)
def test_legs_sympy_jacobian_is_exact_and_matches_a_hand_derivation(tmp_path, theta):
    m, geo = pythagorean(tmp_path)
    phi, J = five_bar(geo, theta, "sympy")
    Js = m.jacobian(list(theta), list(phi), kind="sympy")
    got = rows_of(Js)
    assert all(isinstance(x, sympy.Basic) and not x.has(sympy.Float) for row in got for x in row)
    for a, b in zip(got, J, strict=True):
        for x, y in zip(a, b, strict=True):
            assert sympy.simplify(x - y) == 0, (x, y)
    if all(sympy.sympify(x).is_Rational for row in J for x in row):
        assert got == [[sympy.sympify(y) for y in r] for r in J]
        # the exact analysis runs on it; its one non-zero eigenvalue is |w|² exactly (on the
        # algebraic configuration screwsym.exact's h-basis stops at a rank-1 Jω over Q(√46), on
        # the hand-derived Ĵ as well: a limitation of the exact analysis, not of these entries)
        res = ss.analyze(Js)
        assert res.omega_basis[0].eigenvalue[0] == J[2][0] ** 2 + J[2][1] ** 2
    # exactly, or not at all: 1e-20 off, or the floats of the exact values, are refused
    off = list(phi)
    off[1] += sympy.Rational(1, 10**20)
    with pytest.raises(LoopClosureError, match="for exact values"):
        m.jacobian(list(theta), off, kind="sympy")
    if any(x != 0 for x in phi):  # (zeros are exact doubles)
        with pytest.raises(LoopClosureError, match="for exact values"):
            m.jacobian(list(theta), [float(x) for x in phi], kind="sympy")


def test_legs_exact_classify_and_gain(tmp_path):
    m, geo = pythagorean(tmp_path)
    theta = EXACT_CONFIGS[1]
    phi, J = five_bar(geo, theta, "sympy")
    rep = classify(m, list(theta), passive=list(phi))
    assert rep.kind == "regular" and rep.loss.rotational == 1 and rep.loss.translational == 1
    assert gain_twists(m, list(theta), list(phi)).gained == 0
    with pytest.raises(InputError, match="not solved exactly"):
        m.jacobian(list(theta), kind="sympy")


def test_3rps_sympy_jacobian_matches_a_hand_derivation():
    """The built-in 3-RPS at l = (1, 1, 1), θ = π/3 (cos θ = 1/(2l): closed exactly), exactly,
    against MATH.md's geometry differentiated by hand: θ̇ = −Cθ⁻¹ Cl l̇ from the distance
    constraints, then (ω, v) from the three spherical joints' velocities Ṡk = v + ω × Sk."""
    m = get("3rps")
    J = m.jacobian([1, 1, 1], [sympy.pi / 3] * 3, kind="sympy")
    L, T = sympy.symbols("L1:4"), sympy.symbols("T1:4")
    S = []
    for i in range(3):
        g = 2 * sympy.pi * i / 3
        e = sympy.Matrix([sympy.cos(g), sympy.sin(g), 0])
        S.append((1 - L[i] * sympy.cos(T[i])) * e + L[i] * sympy.sin(T[i]) * sympy.Matrix([0, 0, 1]))
    C = sympy.Matrix([(S[i] - S[(i + 1) % 3]).dot(S[i] - S[(i + 1) % 3]) - sympy.Rational(3, 4) for i in range(3)])
    at = {**dict.fromkeys(L, 1), **dict.fromkeys(T, sympy.pi / 3)}
    assert C.subs(at).applyfunc(sympy.simplify) == sympy.zeros(3, 1)
    X = (-(C.jacobian(T).subs(at).inv()) * C.jacobian(L).subs(at)).applyfunc(sympy.simplify)
    for c in range(3):
        V = [
            (S[k].diff(L[c]) + sum((S[k].diff(T[j]) * X[j, c] for j in range(3)), sympy.zeros(3, 1))).subs(at)
            for k in range(3)
        ]
        A, b = sympy.zeros(9, 6), sympy.zeros(9, 1)
        for k in range(3):
            s = S[k].subs(at)
            A[3 * k : 3 * k + 3, :3] = -sympy.Matrix([[0, -s[2], s[1]], [s[2], 0, -s[0]], [-s[1], s[0], 0]])
            A[3 * k : 3 * k + 3, 3:] = sympy.eye(3)
            b[3 * k : 3 * k + 3, 0] = V[k]
        x = ((A.T * A).inv() * A.T * b).applyfunc(sympy.simplify)
        got = list(J.re[:, c]) + list(J.du[:, c])
        assert all(sympy.simplify(a - y) == 0 for a, y in zip(got, x, strict=True)), (got, list(x))
    with pytest.raises(LoopClosureError, match="for exact values"):
        m.jacobian([1, 1, 1], [sympy.pi / 3 + sympy.Rational(1, 10**20)] * 3, kind="sympy")
    with pytest.raises(LoopClosureError, match="for exact values"):
        m.jacobian([1, 1, 1], [math.pi / 3] * 3, kind="sympy")
    with pytest.raises(InputError, match="not solved exactly"):
        m.jacobian([1, 1, 1], kind="sympy")
