"""The simplification pipeline of ``derive`` (issue 26): the characteristic polynomial factored
first (closed-form roots of linear and quadratic factors, Cardan only for an irreducible cubic,
in one trigonometric form), sin² + cos² reduced in degree mode, multi-letter names in
``\\mathrm``, reserved names explained, and the user document's results at the file's values.

Expected values are independent: the Gram matrix of two unit axes at angle α has eigenvalues
1 ± |cos α| (and a prismatic joint adds the eigenvalue 0), evaluated in mpmath at 50 digits;
the analysis in the document is compared with mpmath's eigsy of g.
"""

from __future__ import annotations

import mpmath
import pytest
import sympy

from screwsym import io
from screwsym.derive import derive
from screwsym.derive_document import latex_document
from screwsym.errors import InputError

# an RRP chain in degrees: the second axis at the parameter angle alpha to the first, a third
# (prismatic) joint; the exact 90° of the second row can only be written in degree mode
RRP_DEG = """
name = "rrp_deg"
configuration = [30, 45, 0.5]
[parameters]
alpha = 60
dist = 0.3
[dh]
units = "deg"
joint_types = "RRP"
rows = [[0, "alpha", "dist", 0], [0, 90, 0, 0], [0, 0, 0, 0]]
"""


@pytest.fixture(scope="module")
def rrp(tmp_path_factory):
    p = tmp_path_factory.mktemp("m") / "rrp_deg.toml"
    p.write_text(RRP_DEG)
    return p, derive(p)


def _ops(e):
    return sympy.count_ops(e)


def test_degree_mode_loss_conditions_and_roots_are_minimal(rrp):
    _, d = rrp
    exprs = list(d.loss.values()) + list(d.roots)
    for e in exprs:
        assert _ops(sympy.simplify(e)) >= _ops(e), e
    # sin² + cos² of the same angle never both left (reduced to one of them)
    for e in d.loss.values():
        for a in e.atoms(sympy.sin):
            assert not (e.has(a**2) and e.has(sympy.cos(a.args[0]) ** 2)), e
    assert max(len(str(e)) for e in d.loss.values()) < 80


def test_reducible_charpoly_gives_the_factors_closed_form_roots(rrp):
    _, d = rrp
    assert d.cardan is None and d.factors  # λ (λ² − 2λ + sin²α): no Cardan
    assert not any(r.has(sympy.acos) for r in d.roots)
    alpha = next(p for p in d.parameters if p.name == "alpha")
    with mpmath.workdps(50):
        for deg in (60, 135, 20):
            c = abs(mpmath.cos(mpmath.radians(deg)))
            want = sorted([1 + c, 1 - c, mpmath.mpf(0)], reverse=True)
            got = [d.evaluate(r, {alpha: sympy.Integer(deg)}, digits=50) for r in d.roots]
            got = [mpmath.mpf(str(sympy.re(x))) for x in got]
            assert max(abs(a - b) for a, b in zip(got, want, strict=True)) < mpmath.mpf(10) ** -40


def test_cardan_only_for_an_irreducible_cubic_in_one_trig_form():
    q1, q2, q3, L = sympy.symbols("q1 q2 q3 L", real=True)
    # three revolutes with generic axes: an irreducible cubic
    import numpy as np

    from screwsym.jacobians import poe_jacobian

    S = np.array(
        [[0, 0, 1, 0, 0, 0], [0, 1, 0, 0, 0, L], [1, 0, 1, 0, L, 0]],
        dtype=object,
    )
    d = derive(poe_jacobian(S, (q1, q2, q3)), parameters=[L])
    assert d.cardan is not None and not d.factors
    k = sympy.Symbol("k", integer=True)
    assert d.cardan.general.has(k)
    # every root is a1/3 + 2√(P/3) cos((ψ − 2πk)/3): a cosine, never sin or a shifted cosine
    for kk, r in enumerate(d.roots[:3]):
        assert not any(a.args[0].has(sympy.acos) for a in r.atoms(sympy.sin)), r
        cosines = [c for c in r.atoms(sympy.cos) if c.args[0].has(sympy.acos)]
        assert len(cosines) == 1
        psi = next(iter(cosines[0].args[0].atoms(sympy.acos)))
        assert sympy.expand(cosines[0].args[0] - (psi - 2 * sympy.pi * kk) / 3) == 0
    doc = latex_document(d)
    # one display for the three roots, numbered from 1 (λ0 is the dual part of a root)
    assert doc.count(r"\lambda_{k+1} &=") == 1 and r"\lambda_{1} &=" not in doc.split("eq:cardan")[0][-600:]
    assert r"\lambda_k" not in doc and r"\lambda_{0}" not in doc.split("eq:cardan")[0]


def test_multi_letter_names_in_mathrm_and_results_at_the_file_values(rrp):
    p, d = rrp
    doc = latex_document(d, source=p.name)
    assert r"\mathrm{dist}" in doc and "d i s t" not in doc and r"dist^{2}" not in doc
    assert "At the file's parameters" in doc
    # the document's numbers: the roots at α = 60° are 1.5, 0.5, 0 (1 ± cos 60°)
    tail = doc.split("At the file's parameters")[1]
    assert r"\lambda_{1} &= 1.5" in tail and r"\lambda_{2} &= 0.5" in tail
    # the analysis' eigenvalues there, against mpmath's eigsy of g at 50 digits
    mech = io.load_mechanism(p)
    J = mech.jacobian(mech.default_configuration)
    with mpmath.workdps(50):
        A = mpmath.matrix([[mpmath.mpf(float(x)) for x in row] for row in J.re.tolist()])
        e = sorted(mpmath.eigsy(A.T * A)[0], reverse=True)
    for k, x in enumerate(e):
        shown = tail.split(rf"\lambda_{{{k + 1}}} &= ")[2].split(",")[0]
        assert abs(float(shown) - float(x)) < 1e-5


@pytest.mark.parametrize(
    ("name", "why"),
    [("h", "pitch symbol"), ("lam", "eigenvalue"), ("psi", "Cardan"), ("pi", "SymPy constant")],
)
def test_reserved_names_say_why(tmp_path, name, why):
    p = tmp_path / "m.toml"
    p.write_text(RRP_DEG.replace("dist = 0.3", f"{name} = 0.3").replace('"dist"', f'"{name}"'))
    with pytest.raises(InputError, match=why):
        derive(p)
