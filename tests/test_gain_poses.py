"""Gain singularities reached from the actuated values alone (issue 23).

Every expected value here comes from geometry computed in the test, never from the library:
the Stewart–Gough platform's leg lengths by inverse kinematics and its gained twist from the
null space of the legs' line matrix (reciprocal product); the five-bar's and the 3-RRR's fold
cranks from planar triangles, their gained twists from the instantaneous centre of the
platform with the cranks locked, and the distances to the fold by bisection and by a
constrained minimisation on the planar geometry.
"""

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize, minimize_scalar

from screwsym.cli import main as cli_main
from screwsym.errors import ConvergenceError, InputError
from screwsym.io import load_mechanism
from screwsym.mechanisms.legs import LegMechanism, joint, spherical
from screwsym.singularities import classify, gain_twists
from screwsym.singularities.fold import fold_on_path

EX = "examples/five_bar.toml"


def _same_screw(V, want, tol=1e-7):
    """The 6-vector twist ``[ω; v]`` of a Dual is parallel to ``want`` (either sign)."""
    a = np.concatenate([np.asarray(V.re, float), np.asarray(V.du, float)])
    a, b = a / np.linalg.norm(a), np.asarray(want, float) / np.linalg.norm(want)
    return min(np.linalg.norm(a - b), np.linalg.norm(a + b)) <= tol


def _rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# --------------------------------------------------------------------------- Stewart–Gough at Fichter's pose

# Fichter's 6-6 platform: base pairs at 120° k ± 10° (radius 1), platform pairs at 120° k ± 50°
# (radius 1/2), leg i from base point i to platform point i; singular with the platform turned
# 90° about the vertical, at any height (Fichter 1986)
_ANG_B = [120 * k + s * 10 for k in range(3) for s in (-1, 1)]
_ANG_P = [120 * k + s * 50 for k in range(3) for s in (-1, 1)]
BASE = np.array([[math.cos(math.radians(a)), math.sin(math.radians(a)), 0.0] for a in _ANG_B])
PLAT = 0.5 * np.array([[math.cos(math.radians(a)), math.sin(math.radians(a)), 0.0] for a in _ANG_P])
HEIGHT = 1.0


def _leg_lengths(psi, h=HEIGHT):
    """Inverse kinematics: the six leg lengths with the platform turned ψ at height h."""
    return [float(np.linalg.norm(_rz(psi) @ p + [0, 0, h] - b)) for b, p in zip(BASE, PLAT, strict=True)]


def _line_matrix_null_twist(psi, h=HEIGHT):
    """The twist ``[ω; v]`` reciprocal to all six leg lines (d, b × d): ``d·v + (b × d)·ω = 0``."""
    rows = []
    for b, p in zip(BASE, PLAT, strict=True):
        d = _rz(psi) @ p + [0, 0, h] - b
        d /= np.linalg.norm(d)
        rows.append(np.concatenate([np.cross(b, d), d]))  # acting on [ω; v]
    _, s, vt = np.linalg.svd(np.array(rows))
    assert s[-1] < 1e-12 * s[0] and s[-2] > 1e-3 * s[0]  # the pose is singular, nullity 1
    return vt[-1]


def _stewart(psi_home, h=HEIGHT):
    """A 6-UPS (36 joints) with its home at the platform turned ``psi_home``: universal joints at the
    base (axes ⟂ the leg), the actuated prismatic along it, a spherical joint at the platform."""
    R, t = _rz(psi_home), np.array([0.0, 0.0, h])
    legs = []
    for i, (b, p) in enumerate(zip(BASE, PLAT, strict=True)):
        pw = R @ p + t
        d = pw - b
        L = float(np.linalg.norm(d))
        d /= L
        a1 = np.cross([0.0, 0.0, 1.0], d)
        a1 /= np.linalg.norm(a1)
        legs.append(
            [
                joint("revolute", a1, b),
                joint("revolute", np.cross(d, a1), b),
                joint("prismatic", d, home=L, actuated=True, label=f"l{i + 1}"),
                *spherical(pw, f"s{i + 1}"),
            ]
        )
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = R, t
    return LegMechanism("6-UPS", legs, M)


def test_stewart_at_fichters_pose_from_the_leg_lengths_is_a_gain():
    m = _stewart(math.radians(70))  # a regular home
    lengths = _leg_lengths(math.pi / 2)
    rep = classify(m, lengths)
    assert rep.kind == "gain" and rep.gain.gained == 1
    # the branch from home reached Fichter's pose itself
    T = m.platform_pose(lengths, list(rep.passive))
    assert np.allclose(T[:3, :3], _rz(math.pi / 2), atol=1e-9) and np.allclose(T[:3, 3], [0, 0, HEIGHT], atol=1e-9)
    assert _same_screw(rep.gain.twists[0], _line_matrix_null_twist(math.pi / 2))
    assert rep.fold is not None and rep.fold.distance <= rep.fold.tolerance < 1e-11


def test_stewart_with_fichters_pose_as_home_is_accepted_and_gains_there():
    m = _stewart(math.pi / 2)  # singular home: accepted
    rep = classify(m)
    assert rep.kind == "gain" and rep.gain.gained == 1
    assert np.allclose(rep.actuated, _leg_lengths(math.pi / 2), atol=1e-12)
    assert _same_screw(rep.gain.twists[0], _line_matrix_null_twist(math.pi / 2))


def _stewart_pose(x):
    """Fichter's pose moved by x = (translation, rotation vector): leg lengths, R, t."""
    from scipy.spatial.transform import Rotation

    R = Rotation.from_rotvec(x[3:]).as_matrix() @ _rz(math.pi / 2)
    t = np.array([0.0, 0.0, HEIGHT]) + x[:3]
    return np.array([np.linalg.norm(R @ p + t - b) for b, p in zip(BASE, PLAT, strict=True)]), R, t


def _lines(x):
    """The line matrix at the pose x, acting on twists [ω; v] (reciprocal product)."""
    _, R, t = _stewart_pose(x)
    rows = []
    for b, p in zip(BASE, PLAT, strict=True):
        d = R @ p + t - b
        d /= np.linalg.norm(d)
        rows.append(np.concatenate([np.cross(b, d), d]))
    return np.array(rows)


def _line_det(x):
    return float(np.linalg.det(_lines(x)))


@pytest.mark.parametrize("deg", [89.0, 89.9])
def test_stewart_turned_short_of_fichters_pose_is_near_gain_at_the_distance_to_the_singular_set(deg):
    m = _stewart(math.radians(70))
    lengths = np.array(_leg_lengths(math.radians(deg)))
    rep = classify(m, list(lengths))
    assert rep.kind == "near gain" and rep.gain.gained == 0 and rep.loss is not None
    # the nearest singular leg lengths: minimise over platform poses with a singular line matrix
    # (in units of 1e-3 about Fichter's pose, so that SLSQP works on numbers of order 1)
    sc = 1e-3
    r = minimize(
        lambda y: float(np.sum((_stewart_pose(sc * y)[0] - lengths) ** 2)) / sc**2,
        np.zeros(6),
        constraints=[{"type": "eq", "fun": lambda y: _line_det(sc * y) / sc}],
        method="SLSQP",
        options={"ftol": 1e-16, "maxiter": 500},
    )
    assert r.success and abs(_line_det(sc * r.x)) < 1e-12
    true = sc * math.sqrt(r.fun)
    assert abs(rep.fold.distance / true - 1) < 1e-6, (rep.fold.distance, true)
    # the twist about to be gained: the line matrix's null twist at that nearest singular pose
    assert _same_screw(rep.fold.twist, np.linalg.svd(_lines(sc * r.x))[2][-1], tol=1e-6)


# --------------------------------------------------------------------------- the five-bar file

# examples/five_bar.toml: cranks at O1 = (0, 0) and O2 = (1, 0), all links 1, the platform the
# distal link of leg 2; home cranks (π/2, π/2). P, Q are the crank tips.
HOME5 = np.array([math.pi / 2, math.pi / 2])


def _tips(t1, t2):
    return np.array([math.cos(t1), math.sin(t1)]), np.array([1 + math.cos(t2), math.sin(t2)])


def _pq(t):
    P, Q = _tips(*t)
    return float(np.linalg.norm(Q - P))


def _fold_crank2(t1):
    """θ2 with the distal links aligned (|PQ| = 2), on the home branch's side (θ2 < π/2)."""
    return brentq(lambda t2: _pq((t1, t2)) - 2.0, 0.0, math.pi / 2, xtol=1e-16, rtol=1e-15)


@pytest.mark.parametrize("t1", [2 * math.pi / 3, 2.2])
def test_five_bar_fold_from_the_cranks_is_a_gain_with_the_planar_twist(t1):
    m = load_mechanism(EX)
    theta = np.array([t1, _fold_crank2(t1)])
    # the segment from home stays inside the workspace up to the fold (planar check)
    assert all(_pq(HOME5 + s * (theta - HOME5)) < 2 for s in np.linspace(0, 1, 200)[:-1])
    rep = classify(m, list(theta))
    assert rep.kind == "gain" and rep.gain.gained == 1
    P, Q = _tips(*theta)
    # the platform point where the aligned distal links meet, and the twist with the cranks locked:
    # P and Q fixed, the platform (distal link 2) turns about Q
    X = m.platform_pose(list(theta), list(rep.passive))[:3, 3]
    assert np.allclose(X[:2], (P + Q) / 2, atol=1e-9)
    assert _same_screw(rep.gain.twists[0], [0, 0, 1, Q[1], -Q[0], 0])
    # the symptom of issue 23: Newton stops short of the fold, and gain_twists still calls it a gain
    phi = m.solve_passive(list(theta)).phi
    assert gain_twists(m, list(theta), list(phi)).gained == 1


def _nearest_fold_distance(theta, span=1e-3):
    """The distance from θ to the fold curve |PQ| = 2, minimised along the curve (θ2 of θ1)."""
    # in u = (a − θ1)/span: the bounded method's tolerance is relative to |x| too
    r = minimize_scalar(
        lambda u: math.hypot(span * u, _fold_crank2(theta[0] + span * u) - theta[1]),
        bounds=(-1.0, 1.0),
        method="bounded",
        options={"xatol": 1e-10},
    )
    return r.fun


@pytest.mark.parametrize("t1", [2 * math.pi / 3, 2.2])
def test_five_bar_a_known_distance_inside_the_fold_is_near_gain(t1):
    m = load_mechanism(EX)
    fold = np.array([t1, _fold_crank2(t1)])
    theta = fold - [1e-4, 0.0]
    assert _pq(theta) < 2  # inside the workspace
    rep = classify(m, list(theta))
    assert rep.kind == "near gain" and rep.gain.gained == 0 and rep.loss is not None
    true = _nearest_fold_distance(theta)
    assert abs(rep.fold.distance / true - 1) < 1e-8, (rep.fold.distance, true)
    assert rep.fold.along == "normal"
    # the fold point it names is on the fold curve, and the twist about to be gained is the planar one
    assert abs(_pq(rep.fold.actuated) - 2) < 1e-12
    _, Q = _tips(*rep.fold.actuated)
    assert _same_screw(rep.fold.twist, [0, 0, 1, Q[1], -Q[0], 0])
    d = rep.to_dict()
    assert d["kind"] == "near gain" and d["fold"]["distance"] == pytest.approx(rep.fold.distance)


@pytest.mark.parametrize("offset", [1e-13, -1e-13, -1e-8])
def test_five_bar_within_the_passive_solves_accuracy_of_the_fold_is_a_gain(offset):
    """Cranks 1e-13 from the fold (either side: Newton's residual, ~1e-12, cannot tell them from
    it) are a gain; 1e-8 inside is a near gain at the planar distance."""
    m = load_mechanism(EX)
    t1 = 2.2
    theta = np.array([t1 + offset, _fold_crank2(t1)])
    rep = classify(m, list(theta))
    if abs(offset) < 1e-12:
        assert rep.kind == "gain" and rep.fold.distance <= rep.fold.tolerance < 1e-10
    else:
        assert rep.kind == "near gain" and rep.fold.tolerance < rep.fold.distance
        assert abs(rep.fold.distance / _nearest_fold_distance(theta, span=10 * abs(offset)) - 1) < 1e-5


def test_cli_json_of_a_near_gain(capsys):
    theta = np.array([2 * math.pi / 3, math.pi / 3]) - [1e-4, 0.0]
    assert cli_main(["singularities", EX, "--config", *(repr(float(x)) for x in theta), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["kind"] == "near gain" and d["gain"]["gained"] == 0 and d["loss"] is not None
    F = d["fold"]
    assert F["along"] == "normal" and F["tolerance"] < F["distance"] <= F["near_threshold"]
    assert abs(F["distance"] / _nearest_fold_distance(theta) - 1) < 1e-8
    assert abs(_pq(F["actuated"]) - 2) < 1e-12 and len(F["twist"]) == 6


def test_five_bar_beyond_the_fold_names_the_fold_on_the_path():
    m = load_mechanism(EX)
    t1 = 2 * math.pi / 3
    theta = np.array([t1 + 1e-4, _fold_crank2(t1)])
    assert _pq(theta) > 2  # outside: no assembly
    with pytest.raises(ConvergenceError, match="ends at a fold"):
        classify(m, list(theta))
    F, phi, t = fold_on_path(m, theta)
    assert phi is None and F.along == "path"
    # bisection on the planar geometry along the same segment from home
    s = brentq(lambda s: _pq(HOME5 + s * (theta - HOME5)) - 2, 0.5, 1.0, xtol=1e-15)
    true = (1 - s) * float(np.linalg.norm(theta - HOME5))
    assert abs(F.distance / true - 1) < 1e-6, (F.distance, true)


def test_five_bar_regular_pose_is_regular():
    m = load_mechanism(EX)
    for theta in ([1.8, 1.2], [1.5, 1.0], [2.0, 1.1]):
        rep = classify(m, theta)
        assert rep.kind == "regular" and rep.gain.gained == 0 and not rep.near_gain
        assert "regular" in rep.table() and "near gain" not in rep.table()
        if rep.fold is not None:  # σ_min/σ_max of Jηφ below the screen: the fold it names is the planar one
            true = _nearest_fold_distance(theta, span=0.5)
            assert true > 1e-2 and abs(rep.fold.distance / true - 1) < 1e-6


FOLD_HOME_TOML = """name = "five-bar at its fold"
[platform]
home = [[1, 0, 0, 0.5], [0, 1, 0, {h}], [0, 0, 1, 0], [0, 0, 0, 1]]
[[leg]]
joints = [
  {{type = "revolute", axis = [0, 0, 1], point = [0, 0, 0], actuated = true, home = {t1}}},
  {{type = "revolute", axis = [0, 0, 1], point = [-0.5, {h}, 0]}},
  {{type = "revolute", axis = [0, 0, 1], point = [0.5, {h}, 0]}},
]
[[leg]]
joints = [
  {{type = "revolute", axis = [0, 0, 1], point = [1, 0, 0], actuated = true, home = {t2}}},
  {{type = "revolute", axis = [0, 0, 1], point = [1.5, {h}, 0]}},
]
"""


def _fold_home_file(tmp_path):
    # the symmetric fold: cranks (2π/3, π/3), tips (−1/2, √3/2) and (3/2, √3/2), distal links aligned
    f = tmp_path / "fold.toml"
    f.write_text(FOLD_HOME_TOML.format(h=repr(math.sqrt(3) / 2), t1=repr(2 * math.pi / 3), t2=repr(math.pi / 3)))
    return f


def test_a_file_whose_home_is_singular_is_accepted_and_gains_at_home(tmp_path, capsys):
    f = _fold_home_file(tmp_path)
    m = load_mechanism(f)
    rep = classify(m)
    assert rep.kind == "gain" and rep.gain.gained == 1
    assert _same_screw(rep.gain.twists[0], [0, 0, 1, math.sqrt(3) / 2, -1.5, 0])
    assert cli_main(["singularities", str(f), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["kind"] == "gain" and d["gain"]["gained"] == 1 and d["fold"]["distance"] <= d["fold"]["tolerance"]
    assert cli_main(["singularities", str(f)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].endswith(": gain") and "gained φ̇" in out
    # away from the singular home the continuation leaves along the gained rate: a known distance
    # inside the fold is near gain, the distance as the planar minimisation gives it
    theta = np.array([2 * math.pi / 3 - 1e-4, math.pi / 3])
    rep = classify(m, list(theta))
    assert rep.kind == "near gain"
    assert abs(rep.fold.distance / _nearest_fold_distance(theta) - 1) < 1e-8
    assert cli_main(["singularities", str(f), "--config", *(repr(float(x)) for x in theta)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].endswith(": near gain") and "near gain: distance 7.07e-05" in out
    # beyond it (|PQ| > 2): the branch ends at the home fold itself, 1e-4 before the cranks
    theta = np.array([2 * math.pi / 3 + 1e-4, math.pi / 3])
    assert _pq(theta) > 2
    with pytest.raises(ConvergenceError, match="ends at a fold"):
        classify(m, list(theta))
    F, _, _ = fold_on_path(m, theta)
    assert abs(F.distance / 1e-4 - 1) < 1e-6 and np.allclose(F.actuated, m.home_actuated, atol=1e-12)


def test_a_redundant_passive_joint_is_still_refused():
    z = [0, 0, 1]
    legs = [
        [
            joint("revolute", z, [0, 0, 0], actuated=True, home=math.pi / 2),
            joint("revolute", z, [0, 1, 0]),
            joint("revolute", z, [0, 1, 0]),  # the same axis twice: never determined by the loop
            joint("revolute", z, [0.5, 1.8660254037844386, 0]),
        ],
        [joint("revolute", z, [1, 0, 0], actuated=True, home=math.pi / 2), joint("revolute", z, [1, 1, 0])],
    ]
    M = np.eye(4)
    M[:3, 3] = [0.5, 1.8660254037844386, 0]
    with pytest.raises(InputError, match="redundant"):
        LegMechanism("five-bar, doubled joint", legs, M)


# --------------------------------------------------------------------------- a planar 3-RRR

# base pivots A on the unit circle, platform points at radius 0.3, distal links 0.5. The fold pose:
# the platform at c = (0.02, 0.01) turned 0.1, the three distal lines concurrent at C; elbows
# B = P + 0.5 (P − C)/|P − C|, proximal links |B − A|.
A3 = np.array([[math.cos(a), math.sin(a)] for a in np.radians([260, 20, 140])])
P3 = 0.3 * np.array([[math.cos(a), math.sin(a)] for a in np.radians([210, 330, 90])])
L2 = 0.5
FOLD3 = (np.array([0.02, 0.01]), 0.1)
C3 = FOLD3[0] + np.array([0.05, 0.03])


def _rot2(p):
    return np.array([[math.cos(p), -math.sin(p)], [math.sin(p), math.cos(p)]])


def _plat3(c, psi):
    return np.asarray(c) + P3 @ _rot2(psi).T


B3 = np.array([p + L2 * (p - C3) / np.linalg.norm(p - C3) for p in _plat3(*FOLD3)])
L1 = np.linalg.norm(B3 - A3, axis=1)


def _elbows(c, psi):
    """Inverse kinematics: each elbow where the circles about A (L1) and P (L2) meet, the one
    nearer the fold pose's (the same working modes)."""
    out = []
    for a, p, l1, b0 in zip(A3, _plat3(c, psi), L1, B3, strict=True):
        d = float(np.linalg.norm(p - a))
        e = (p - a) / d
        x = (l1**2 - L2**2 + d**2) / (2 * d)
        y = math.sqrt(l1**2 - x**2)
        nrm = np.array([-e[1], e[0]])
        out.append(min((a + x * e + y * nrm, a + x * e - y * nrm), key=lambda q: np.linalg.norm(q - b0)))
    return np.array(out)


def _cranks(B):
    return np.array([math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(A3, B, strict=True)])


def _rrr(pose):
    B, P, th = _elbows(*pose), _plat3(*pose), _cranks(_elbows(*pose))
    z = [0, 0, 1]
    legs = [
        [
            joint("revolute", z, [*a, 0], actuated=True, home=t),
            joint("revolute", z, [*b, 0]),
            joint("revolute", z, [*p, 0]),
        ]
        for a, b, p, t in zip(A3, B, P, th, strict=True)
    ]
    M = np.eye(4)
    M[:2, :2], M[:2, 3] = _rot2(pose[1]), pose[0]
    return LegMechanism("3-RRR", legs, M)


def _concurrency(pose):
    """det of the three distal lines (homogeneous coordinates): 0 when they meet in a point."""
    B, P = _elbows(pose[:2], pose[2]), _plat3(pose[:2], pose[2])
    lines = [np.cross([*b, 1.0], [*p, 1.0]) for b, p in zip(B, P, strict=True)]
    return float(np.linalg.det(np.array([ln / np.linalg.norm(ln) for ln in lines])))


THETA3 = _cranks(B3)
HOME3 = (FOLD3[0] + np.array([0.03, -0.02]), FOLD3[1] + 0.08)


def test_rrr_fold_from_the_cranks_is_a_gain_about_the_concurrency_point():
    m = _rrr(HOME3)
    rep = classify(m, list(THETA3))
    assert rep.kind == "gain" and rep.gain.gained == 1
    T = m.platform_pose(list(THETA3), list(rep.passive))
    assert np.allclose(T[:2, 3], FOLD3[0], atol=1e-9) and abs(math.atan2(T[1, 0], T[0, 0]) - FOLD3[1]) < 1e-9
    # with the cranks locked the platform turns about the point where the distal lines meet
    assert _same_screw(rep.gain.twists[0], [0, 0, 1, C3[1], -C3[0], 0])


def test_rrr_with_the_fold_as_home_gains_at_home():
    rep = classify(_rrr(FOLD3))
    assert rep.kind == "gain" and np.allclose(rep.actuated, THETA3, atol=1e-14)
    assert _same_screw(rep.gain.twists[0], [0, 0, 1, C3[1], -C3[0], 0])


def test_rrr_a_known_distance_from_the_fold_is_near_gain():
    m = _rrr(HOME3)
    theta = THETA3 - [1e-4, 0, 0]
    rep = classify(m, list(theta))
    assert rep.kind == "near gain"
    # the nearest fold by a constrained minimisation over platform poses with concurrent distal lines
    # (in units of 1e-4 about the fold pose, so that SLSQP works on numbers of order 1)
    x0 = np.array([*FOLD3[0], FOLD3[1]])

    def pose(y):
        return x0 + 1e-4 * np.asarray(y)

    r = minimize(
        lambda y: float(np.sum((_cranks(_elbows(pose(y)[:2], pose(y)[2])) - theta) ** 2)) * 1e8,
        np.zeros(3),
        constraints=[{"type": "eq", "fun": lambda y: 1e4 * _concurrency(pose(y))}],
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 200},
    )
    assert r.success and abs(_concurrency(pose(r.x))) < 1e-12
    true = 1e-4 * math.sqrt(r.fun)
    assert true <= 1e-4 * (1 + 1e-9)
    assert abs(rep.fold.distance / true - 1) < 1e-6, (rep.fold.distance, true)


# --------------------------------------------------------------------------- a symbolic closed loop


def test_3rps_from_its_leg_lengths_at_a_fold_where_jeph_vanishes_is_a_gain():
    """The built-in 3-RPS at legs 1/2 (passive angles 0): Jηφ is zero as a whole there, so its own
    σ_max is no reference; the verdict is a gain of the nullity SymPy finds for the exact Jηφ."""
    import sympy

    from screwsym.mechanisms import get

    m = get("3rps")
    sub = {s: sympy.Rational(1, 2) for s in m.actuated} | {s: 0 for s in m.passive}
    eta = sympy.Matrix(m.constraints)
    assert all(sympy.simplify(e.subs(sub)) == 0 for e in eta)  # the loops close there
    nullity = len(m.passive) - eta.jacobian(m.passive).subs(sub).applyfunc(sympy.simplify).rank()
    assert nullity >= 1
    rep = classify(m, [0.5, 0.5, 0.5])
    assert rep.kind == "gain" and rep.gain.gained == nullity


def test_a_sweep_from_a_singular_home_assembles_the_workspace_side(tmp_path):
    from screwsym.singularities import sweep

    m = load_mechanism(_fold_home_file(tmp_path))
    grid = np.linspace(1.8, 2.09, 6)
    res = sweep(m, {0: grid})
    # every grid point is inside the workspace by the planar test (|PQ| < 2), and is assembled
    assert all(_pq((t, math.pi / 3)) < 2 for t in grid)
    assert bool(np.all(res.assembled))


def test_3rps_nearest_fold_is_the_same_in_both_descriptions_and_singular_by_sympy():
    """The fold nearest the paper's 3-RPS pose, located on the symbolic built-in and on the legs
    file: one distance; at the located point SymPy's η and det Jηφ (30 digits) vanish."""
    import sympy

    from screwsym.mechanisms import get
    from screwsym.singularities import nearest_fold

    theta = [1.0, 2 / 3, 0.75]
    m = get("3rps")
    F = nearest_fold(m, theta, m.solve_passive(theta).phi)
    legs = load_mechanism("examples/3rps.toml")
    G = nearest_fold(legs, theta, legs.solve_passive(theta).phi)
    assert abs(F.distance / G.distance - 1) < 1e-9 and 0 < F.distance < 0.2
    sub = dict(zip(m.variables, [sympy.Float(x, 30) for x in list(F.actuated) + list(F.passive)], strict=True))
    eta = sympy.Matrix(m.constraints)
    J = eta.jacobian(m.passive).subs(sub).evalf(30)
    assert max(abs(e) for e in eta.subs(sub).evalf(30)) < 1e-13
    assert abs(J.det()) < 1e-12 * max(abs(x) for x in J) ** 3
    # and the line from θ to it is the singular set's normal there: θ − θ* ∥ Jηθᵀ u
    Jth = np.array(eta.jacobian(m.actuated).subs(sub).evalf(30).tolist(), dtype=float)
    u = np.linalg.svd(np.array(J.tolist(), dtype=float))[0][:, -1]
    n = Jth.T @ u
    e = np.asarray(theta) - F.actuated
    assert np.linalg.norm(np.cross(n / np.linalg.norm(n), e / np.linalg.norm(e))) < 1e-7
