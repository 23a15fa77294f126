"""The shipped mechanism files against independent routes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from screwsym.io import load_mechanism
from screwsym.mechanisms import get

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
# the file lists the actuated values per leg (θ1, ψ1, θ2, ψ2, θ3, ψ3); the built-in θ1..3, ψ1..3
PERM = [0, 3, 1, 4, 2, 5]


@pytest.mark.parametrize("shift", [0.0, 0.03, -0.05])
def test_hybrid_legs_file_equals_the_symbolic_built_in(shift):
    """examples/hybrid6.toml (legs R-R-R-S, loops closed on the object's pose) gives the
    Jacobian of screwsym.mechanisms.hybrid6 (fingertip distance constraints, eq. 16) — two
    independent formulations of the same mechanism."""
    legs = load_mechanism(EXAMPLES / "hybrid6.toml")
    ref = get("hybrid6")
    q = np.asarray(legs.default_configuration, dtype=float) + shift
    qr = np.empty(6)
    qr[PERM] = q
    J = legs.jacobian(q)
    Jr = ref.jacobian(qr, ref.solve_passive(list(qr), ref.default_passive_guess).phi)
    A = np.concatenate([J.re, J.du])
    B = np.concatenate([Jr.re, Jr.du])[:, PERM]
    assert np.abs(A - B).max() <= 1e-11 * np.abs(B).max()
