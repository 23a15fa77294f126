"""Gain singularities: gained passive motion and twist, exact and float."""

import numpy as np
import sympy

from screwsym.mechanisms import get
from screwsym.singularities import gain_twists


def test_3rps_gain_twist_exact_and_by_definition(rps_gain_configuration):
    m = get("3rps")
    L, t = rps_gain_configuration
    res = gain_twists(m, [L] * 3, [t] * 3)
    assert res.gained >= 1
    sub = dict(zip(m.variables, [L] * 3 + [t] * 3, strict=True))
    _, Jeph = m.constraint_jacobians()
    A = Jeph.subs(sub)
    for j in range(res.gained):
        phid = sympy.Matrix(res.passive_rates[:, j])
        # definition 1: the passive motion keeps the loops closed to first order
        assert all(sympy.simplify(e) == 0 for e in A * phid)
        # definition 2: with the actuators locked every platform point moves as v + ω × P
        V = res.twists[j]
        w, v = sympy.Matrix(V.re), sympy.Matrix(V.du)
        for P in m.points:
            Pd = sum((P.diff(ph) * phid[k] for k, ph in enumerate(m.passive)), sympy.zeros(3, 1))
            lhs = (Pd - v - w.cross(P)).subs(sub)
            assert all(sympy.simplify(e) == 0 for e in lhs)
        assert any(sympy.simplify(e) != 0 for e in list(w) + list(v))


def test_float_gain_agrees_and_regular_configurations_gain_nothing(rps_gain_configuration):
    m = get("3rps")
    L, t = (float(x) for x in rps_gain_configuration)
    exact = gain_twists(m, [rps_gain_configuration[0]] * 3, [rps_gain_configuration[1]] * 3)
    fl = gain_twists(m, [L] * 3, [t] * 3)
    assert fl.gained == exact.gained >= 1
    # the same space of gained twists: stacking both bases does not raise the rank
    a = np.array([np.concatenate([V.re, V.du]) for V in fl.twists])
    b = np.array([[float(x) for x in list(V.re) + list(V.du)] for V in exact.twists])
    r = np.linalg.matrix_rank(b, tol=1e-9)
    assert np.linalg.matrix_rank(np.vstack([a, b]), tol=1e-9) == r
    phi = m.solve_passive([1, 2 / 3, 3 / 4]).phi
    assert gain_twists(m, [1, 2 / 3, 3 / 4], phi).gained == 0
