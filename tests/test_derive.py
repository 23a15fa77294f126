"""Deriving and generating for one's own mechanism: [parameters], screwsym.derive, kernel modules, LaTeX.

Two mechanisms written as files here: a spatial 3R with link lengths L1, L2 as parameters, and
a planar five-bar (a closed loop of two [[leg]]s) with the base width D as a parameter. The
oracle is the numeric library (the same file read with the numbers substituted, solved and
analysed by ``screwsym.analyze``) and NumPy's eigenvalues, never the code under test.
"""

from __future__ import annotations

import importlib.util
import math
import re
import sys

import numpy as np
import pytest
import sympy

from screwsym import analyze, cli, io
from screwsym.derive import cardan_roots, derive, pitch_formula, principal_pitch_pencil
from screwsym.errors import InputError, KindError
from screwsym.generate import kernel_module
from screwsym.latex import tex_engine

R3 = """
name = "r3"
configuration = [0.3, -0.5, 0.8]
[parameters]
L1 = 0.4
L2 = 0.7
[[joint]]
type = "revolute"
axis = [0, 0, 1]
point = [0, 0, 0]
[[joint]]
type = "revolute"
axis = [0, 1, 0]
point = ["L1", 0, 0]
[[joint]]
type = "revolute"
axis = [1, 0, 1]
point = [0, "L2", 0]
"""

FIVEBAR = """
name = "fivebar"
configuration = [0.1, -0.1]
[parameters]
D = 1.0
[[leg]]
joints = [
  { type = "revolute", axis = [0, 0, 1], point = [0, 0, 0], actuated = true },
  { type = "revolute", axis = [0, 0, 1], point = [-0.5, 1, 0] },
  { type = "revolute", axis = [0, 0, 1], point = [0.5, 2, 0] },
]
[[leg]]
joints = [
  { type = "revolute", axis = [0, 0, 1], point = ["D", 0, 0], actuated = true },
  { type = "revolute", axis = [0, 0, 1], point = [1.5, 1, 0] },
]
"""

KIND = {"screw": 0, "translation": 1, "self-motion": 2}
TIMINGS = {}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("mech")
    (d / "r3.toml").write_text(R3)
    (d / "fivebar.toml").write_text(FIVEBAR)
    return d


@pytest.fixture(scope="module")
def derived(files):
    out = {}
    for name in ("r3", "fivebar"):
        out[name] = derive(files / f"{name}.toml")
        TIMINGS[name] = out[name].seconds
    return out


def _load_module(path, name):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def kernels(files, tmp_path_factory):
    d = tmp_path_factory.mktemp("kern")
    mods = {}
    for name in ("r3", "fivebar"):
        out = d / f"{name}_kernels.py"
        assert cli.main(["generate", str(files / f"{name}.toml"), "-o", str(out)]) == 0
        mods[name] = (_load_module(out, f"{name}_kernels_test"), out)
    return mods


# ---------------------------------------------------------------------------- parameters in files


def test_parameter_names_stand_for_numbers(files, tmp_path):
    literal = R3.replace('"L1"', "0.4").replace('"L2"', "0.7").split("[[joint]]", 1)
    p = tmp_path / "lit.toml"
    p.write_text(literal[0].split("[parameters]")[0] + "[[joint]]" + literal[1])
    q = [0.3, -0.5, 0.8]
    a, b = io.load_mechanism(files / "r3.toml").jacobian(q), io.load_mechanism(p).jacobian(q)
    assert np.array_equal(a.re, b.re) and np.array_equal(a.du, b.du)
    c = io.load_mechanism(files / "r3.toml", parameters={"L1": 1.5}).jacobian(q)
    assert not np.allclose(c.du, a.du)


@pytest.mark.parametrize(
    "params, err, match",
    [
        ("q1 = 1", InputError, "reserved"),
        ("lambda = 1", InputError, "reserved"),
        ("__import__ = 1", InputError, "parameter name must be"),
        ("'L 1' = 1", InputError, "parameter name must be"),
        ("print = 1", InputError, "reserved"),
        ("base = 1", InputError, "reserved"),  # a joint's name
        ('L1 = "0.4"', KindError, "expected a number"),
    ],
)
def test_bad_parameters(params, err, match):
    text = f'[parameters]\n{params}\n[[joint]]\nname = "base"\ntype = "revolute"\naxis = [0, 0, 1]\npoint = [0, 0, 0]\n'
    with pytest.raises(err, match=match):
        io.mechanism_from_data(io.parse_text(text, "toml"))


def test_only_declared_names_and_never_text():
    base = '[parameters]\nL1 = 1\n[[joint]]\ntype = "revolute"\naxis = [0, 0, 1]\npoint = [0, 0, {}]\n'
    for bad in ('"L2"', '"L1 + 1"', '"1.0"', "\"__import__('os')\""):
        with pytest.raises(KindError, match="expected a number or a parameter name"):
            io.mechanism_from_data(io.parse_text(base.format(bad), "toml"))
    with pytest.raises(InputError, match="no such parameter"):
        io.mechanism_from_data(io.parse_text(base.format('"L1"'), "toml"), parameters={"L9": 1.0})


def test_symbolic_parameters_are_real_symbols(files):
    m = io.load_symbolic(files / "r3.toml")
    assert [str(s) for s in m.parameters] == ["L1", "L2"] and all(s.is_real for s in m.parameters)
    free = set().union(*(sympy.sympify(e).free_symbols for e in m.jacobian.du.ravel()))
    assert {"L1", "L2"} <= {str(s) for s in free}


# ---------------------------------------------------------------------------- derivation vs numbers


def _values(d, q, phi, params):
    sub = dict(zip(d.variables, q, strict=True)) | dict(zip(d.passive, phi, strict=True))
    sub |= {s: params[str(s)] for s in d.parameters}
    return {k: sympy.Float(v, 30) for k, v in sub.items()}


def _num(e, sub, d=None):
    """``e`` at ``sub``; a closed loop's named entries W_ij, V_ij are evaluated through ``d.names``."""
    if d is not None and d.names:
        named = {k: sympy.N(v.subs(sub), 30) for k, v in d.names.items()}
        e = sympy.sympify(e).subs(named)
    return complex(sympy.N(sympy.sympify(e).subs(sub), 30))


SAMPLES = {
    "r3": [([0.3, -0.5, 0.8], {"L1": 0.4, "L2": 0.7}), ([-1.1, 0.9, 2.0], {"L1": 1.3, "L2": -0.25})],
    "fivebar": [([0.1, -0.1], {"D": 1.0}), ([0.25, 0.05], {"D": 1.2})],
}


def _numeric(files, name, q, params):
    mech = io.load_mechanism(files / f"{name}.toml", parameters=params)
    phi = mech.solve_passive(q).phi if mech.n_passive else []
    J = mech.jacobian(q, phi) if mech.n_passive else mech.jacobian(q)
    return mech, list(phi), J


@pytest.mark.parametrize("name", ["r3", "fivebar"])
def test_roots_and_pitch_formula_against_numbers(files, derived, name):
    d = derived[name]
    for q, params in SAMPLES[name]:
        _, phi, J = _numeric(files, name, q, params)
        sub = _values(d, q, phi, params)
        scale = _num(d.scale, sub).real
        lam = [_num(r, sub, d) for r in d.roots]
        assert all(abs(x.imag) < 1e-20 for x in lam)
        lam = np.array([x.real for x in lam]) / scale
        g = J.re.T @ J.re
        ref = np.sort(np.linalg.eigvalsh(g))[::-1]
        assert np.all(np.diff(lam) <= 1e-12), "roots are not decreasing"
        assert np.abs(lam - ref).max() <= 1e-12 * max(1.0, ref[0])
        a = analyze(J)
        for mode in a.omega_basis:
            if mode.kind != "screw":
                continue
            k = int(np.argmin(np.abs(lam - float(mode.eigenvalue[0]))))
            h = _num(d.pitch.subs(d.lam, sympy.Float(lam[k] * scale, 30)), sub, d).real
            assert abs(h - float(mode.pitch)) <= 1e-12 * max(1.0, abs(h))


def test_closed_loop_named_entries_and_loop_results(files, derived):
    """The five-bar in named entries: N's symbols stand for its explicit entries, the loop results
    are eq. (16)'s pieces, and expand=True gives the same polynomial once the names are substituted."""
    d = derived["fivebar"]
    assert d.names and d.loop is not None and d.gain is not None
    assert all(str(k)[0] in "WV" for k in d.names)
    lp = d.loop
    m = lp.J_eta_passive.shape[0]
    assert (lp.J_eta_passive * lp.adjugate - lp.det * sympy.eye(m)).applyfunc(sympy.simplify) == sympy.zeros(m, m)


def test_expand_gives_the_named_results_explicitly():
    """A small SymPy closed loop (one actuated, one passive joint): expand=True derives in the joint
    variables, and the named form with its map substituted is the same polynomial, exactly."""
    from screwsym.mechanisms.closed_loop import ClosedLoopMechanism
    from screwsym.trig import reduce_trig

    t, f = sympy.symbols("t f", real=True)
    c, s_ = sympy.cos(t + f), sympy.sin(t + f)
    mech = ClosedLoopMechanism(
        name="toy",
        actuated=(t,),
        passive=(f,),
        constraints=(sympy.sin(f) - sympy.sin(t) / 2,),
        rotation=sympy.Matrix([[c, -s_, 0], [s_, c, 0], [0, 0, 1]]),
        position=sympy.Matrix([sympy.cos(t) + sympy.cos(f), sympy.sin(f), sympy.sin(t)]),
        default_actuated=(sympy.Rational(1, 3),),
        default_passive_guess=(0.2,),
    )
    d, e = derive(mech), derive(mech, expand=True)
    assert d.names and not e.names and d.loop is not None and e.loop is not None
    for k in range(2):
        assert reduce_trig(d.explicit(d.charpoly[k]) - e.charpoly[k]) == 0
    assert reduce_trig(d.explicit(d.pencil) - e.pencil) == 0
    # and both against the numbers: λ of the float model at a closed configuration
    phi = mech.solve_passive([0.4]).phi
    J = mech.jacobian([0.4], phi)
    vals = {t: 0.4, f: float(phi[0])}
    lam = float(d.evaluate(d.roots[0], vals) / d.evaluate(d.scale, vals))
    assert abs(lam - float(J.re[:, 0] @ J.re[:, 0])) <= 1e-12


def test_derive_3rps_named_against_analyze():
    """derive("3rps") (the built-in SymPy loop, named entries) at the paper's configuration
    (MATH.md section 6) against screwsym.analyze on the float model: λ, pitches, det Jηφ, the
    eigenvector of λ1 and the finite root of the h-basis pencil."""
    from screwsym.mechanisms import get

    d = derive("3rps")
    m = get("3rps")
    l = [1.0, 2 / 3, 3 / 4]
    phi = m.solve_passive(l).phi
    J = m.jacobian(l, phi)
    a = analyze(J, scale=m.reference_scale(l, phi))
    vals = dict(zip(d.variables, l, strict=True)) | dict(zip(d.passive, phi, strict=True))
    scale = float(d.evaluate(d.scale, vals))
    Jeph = m.jacobian_blocks(l, phi)[1]
    assert abs(float(d.evaluate(d.gain, vals)) - np.linalg.det(Jeph)) <= 1e-12 * abs(np.linalg.det(Jeph))
    # the named entries stand for N = det Jηφ · Ĵ (the model's Ĵ: Jηφ⁻¹ by np.linalg.solve)
    Nre = np.array([[float(d.evaluate(x, vals)) for x in row] for row in d.numerator.re])
    Ndu = np.array([[float(d.evaluate(x, vals)) for x in row] for row in d.numerator.du])
    assert np.abs(Nre / scale**0.5 * np.sign(np.linalg.det(Jeph)) - J.re).max() <= 1e-12
    assert np.abs(Ndu / scale**0.5 * np.sign(np.linalg.det(Jeph)) - J.du).max() <= 1e-12
    lam = [complex(d.evaluate(r, vals)) for r in d.roots]
    assert max(abs(x.imag) for x in lam) <= 1e-20
    lam = np.array([x.real for x in lam])
    want = np.array([float(mo.eigenvalue[0]) for mo in a.omega_basis])
    assert np.abs(lam / scale - want).max() <= 1e-12 * want[0]
    assert d.generic_rank == 2  # the third root is 0 on the loop (a pure translation)
    for k in range(2):
        h = float(d.evaluate(d.pitch.subs(d.lam, sympy.Float(lam[k], 30)), vals))
        assert abs(h - float(a.pitches[k])) <= 1e-12
    # the eigenvector of λ1: a non-zero column of adj(λ1 I − g) is parallel to analyze's joint rates
    adj = d.eigenvectors.subs(d.lam, sympy.Float(lam[0], 30))
    col = np.array([float(d.evaluate(adj[i, 2], vals)) for i in range(3)])
    theta = np.array([float(x) for x in a.omega_basis[0].joint_rates])
    assert np.linalg.norm(np.cross(col / np.linalg.norm(col), theta / np.linalg.norm(theta))) <= 1e-10
    # the pencil vanishes at the finite principal pitch (g is singular: the others are infinite)
    hf = float(a.h_pitches[0])
    at = [abs(float(d.evaluate(d.pencil.subs(d.h, x), vals))) for x in (hf, hf + 0.1)]
    assert at[0] <= 1e-10 * at[1]


def test_cardan_uniform_form_and_library_functions():
    lam = sympy.Symbol("lambda", real=True)
    # a cubic with known roots 3 > 1 > -2, in the one trigonometric formula
    c = cardan_roots(sympy.expand(2 * (lam - 3) * (lam - 1) * (lam + 2)), lam)
    vals = [float(sympy.N(r, 30)) for r in c.roots]
    assert np.allclose(vals, [3, 1, -2], atol=1e-14, rtol=0)
    s_a1, s_P, s_psi = c.symbols
    for k in range(3):
        assert (
            sympy.simplify(
                c.form[k] - (s_a1 / 3 + 2 * sympy.sqrt(s_P / 3) * sympy.cos(s_psi / 3 - 2 * sympy.pi * k / 3))
            )
            == 0
        )
    with pytest.raises(InputError):
        cardan_roots(lam**2 - 1, lam)
    p, p0 = sympy.Function("p")(lam), sympy.Function("p0")(lam)
    assert sympy.simplify(pitch_formula(p, p0, lam) + p0 / (2 * lam * sympy.diff(p, lam))) == 0
    # the cylindroid (MATH.md section 4): x through 0 and a screw at angle phi through (0, 0, d)
    phi, dd = sympy.Rational(1, 3), sympy.Rational(2, 5)
    c2, s2 = sympy.cos(phi), sympy.sin(phi)
    J = [[1, c2], [0, s2], [0, 0], [0, -dd * s2], [0, dd * c2], [0, 0]]
    h = sympy.Symbol("h", real=True)
    roots = sorted(float(r) for r in sympy.Poly(principal_pitch_pencil(J, h), h).nroots(n=30))
    m = float(dd / (2 * sympy.sin(phi)))
    p0m = float(dd * sympy.cot(phi) / 2)
    assert np.allclose(roots, [p0m - m, p0m + m], rtol=1e-13, atol=0)


def test_derive_symbolic_jacobian():
    # a symbolic Jacobian directly, with a parameter symbol
    a, t = sympy.symbols("a t", real=True)
    J = [[1, sympy.cos(t)], [0, sympy.sin(t)], [0, 0], [0, -a * sympy.sin(t)], [0, a * sympy.cos(t)], [0, 0]]
    d = derive(J, parameters=[a])
    assert d.parameters == (a,) and d.variables == (t,)
    assert d.n == 2 and d.gain is None and len(d.roots) == 2


# ---------------------------------------------------------------------------- generated kernels


@pytest.mark.parametrize("name", ["r3", "fivebar"])
def test_generated_kernels_agree_with_analyze(files, kernels, name):
    mod, _ = kernels[name]
    for q, params in SAMPLES[name]:
        _, phi, J = _numeric(files, name, q, params)
        args = (q, phi) if phi else (q,)
        Jk = mod.jacobian(*args, **params)
        assert Jk.shape == (6, len(q))
        assert np.abs(Jk - np.concatenate([J.re, J.du])).max() <= 1e-12
        a = analyze(J)
        ob, hb = mod.omega_basis(*args, **params), mod.h_basis(*args, **params)
        lam = np.array([float(m.eigenvalue[0]) for m in a.omega_basis])
        assert np.abs(ob.eigenvalues - lam).max() <= 1e-12 * max(1.0, lam[0])
        assert [KIND[m.kind] for m in a.omega_basis] == ob.kinds.tolist()
        assert [KIND[s.kind] for s in a.h_basis] == hb.kinds.tolist()
        for got, want in ((ob.pitches, a.pitches), (hb.pitches, a.h_pitches)):
            want = np.array([float(x) for x in want])
            fin = np.isfinite(want)
            assert np.array_equal(np.isfinite(got), fin) and np.array_equal(got[~fin], want[~fin])
            assert np.abs(got[fin] - want[fin]).max(initial=0) <= 1e-12


def test_kernels_broadcast_over_q_and_parameters(kernels):
    mod, _ = kernels["r3"]
    rng = np.random.default_rng(1)
    q = rng.uniform(-2, 2, (4, 1, 3))
    L1 = np.linspace(0.2, 1.0, 5)
    J = mod.jacobian(q, L1=L1, L2=0.7)
    assert J.shape == (4, 5, 6, 3)
    for i, j in ((0, 0), (3, 4)):
        assert np.array_equal(J[i, j], mod.jacobian(q[i, 0], L1=L1[j], L2=0.7))
    assert mod.h_basis(q, L1=L1).pitches.shape == (4, 5, 3)
    with pytest.raises(ValueError, match="not a parameter"):
        mod.jacobian(q, L3=1.0)


def test_closed_loop_kernel_checks_the_loops(files, kernels):
    mod, _ = kernels["fivebar"]
    _, phi, _ = _numeric(files, "fivebar", [0.1, -0.1], {"D": 1.0})
    with pytest.raises(ValueError, match="does not close the loops"):
        mod.jacobian([0.1, -0.1], np.array(phi) + 0.1)


def test_closed_loop_kernel_solves_the_loops_on_the_library_branch(files, kernels):
    """jacobian(q) without phi solves the loops (batched Newton by continuation from home): the
    same branch as the library's solve_passive, the same equivalent Jacobian."""
    mod, _ = kernels["fivebar"]
    rng = np.random.default_rng(7)
    q = rng.uniform(-0.5, 0.5, (40, 2))
    D = rng.uniform(0.9, 1.2, 40)
    phi = mod.solve_passive(q, D=D)
    J = mod.jacobian(q, D=D)
    assert phi.shape == (40, 3) and J.shape == (40, 6, 2)
    assert np.array_equal(J, mod.jacobian(q, phi, D=D))
    for i in range(len(q)):
        mech = io.load_mechanism(files / "fivebar.toml", parameters={"D": float(D[i])})
        lib = np.asarray(mech.solve_passive(q[i]).phi)
        # two solutions of the same loops, each to a residual of 1e-12: the same branch
        assert np.abs(lib - phi[i]).max() <= 1e-9
        Jn = mech.jacobian(q[i], list(phi[i]))
        assert np.abs(np.concatenate([Jn.re, Jn.du]) - J[i]).max() <= 1e-12
    # a start near the solution converges to it; a point outside the workspace is an error
    assert np.abs(mod.solve_passive(q[:5], phi[:5] + 0.05, D=D[:5]) - phi[:5]).max() <= 1e-10
    with pytest.raises(mod.ConvergenceError, match="configuration 1"):
        mod.solve_passive([[0.1, -0.1], [3.0, -3.0]])
    with pytest.raises(mod.ConvergenceError):
        mod.jacobian([3.0, -3.0])
    # the closure rotation is checked by its angle (1/2 vee(R - R') vanishes at a half-turn):
    # a half-turn of the last joint gives 1 - cos(pi) = 2
    turned = np.array(mod.solve_passive([0.1, -0.1])) + [0.0, 0.0, np.pi]
    with pytest.raises(ValueError, match=r"closure rotation 2\)"):
        mod.jacobian([0.1, -0.1], turned)


def test_generated_module_is_deterministic_and_imports_numpy_only(files, kernels, tmp_path):
    for name in ("r3", "fivebar"):
        _, path = kernels[name]
        again = tmp_path / f"{name}.py"
        assert cli.main(["generate", str(files / f"{name}.toml"), "-o", str(again)]) == 0
        assert again.read_bytes() == path.read_bytes()
        assert (
            kernel_module(io.load_symbolic(files / f"{name}.toml"), source=f"{name}.toml").encode() == path.read_bytes()
        )
        text = path.read_text()
        imports = {ln.split()[1] for ln in text.splitlines() if ln.startswith(("import ", "from "))}
        assert imports == {"numpy", "screwsym_kernels"}


# ---------------------------------------------------------------------------- LaTeX and the CLI


@pytest.mark.parametrize("name", ["r3", "fivebar"])
def test_latex_export(files, derived, tmp_path, name):
    out = tmp_path / f"{name}.tex"
    args = ["derive", str(files / f"{name}.toml"), "--latex", str(out)]
    if tex_engine() is not None:
        args.append("--pdf")
    assert cli.main(args) == 0
    tex = out.read_text()
    assert "\\begin{align}" in tex and "Cardan" in tex if name == "r3" else "\\det J_{\\eta\\varphi}" in tex
    # as in the built-in documents: the prose names symbols only (every formula is a display of a
    # field of the derivation), and one symbol for the passive angles
    body = tex.split("\\begin{document}", 1)[1]
    prose = re.sub(r"\\begin\{align\}.*?\\end\{align\}", "", body, flags=re.S)
    for m in prose.split("$")[1::2]:
        assert not any(op in m for op in ("=", "<", ">", "+", "-", "/", r"\frac", r"\sum", r"\le", r"\ge")), m
    assert "\\phi" not in tex and ("\\varphi_{1}" in tex) == (name == "fivebar")
    if tex_engine() is None:
        pytest.skip("no pdflatex: the document was written but not compiled")
    assert (tmp_path / f"{name}.pdf").stat().st_size > 0


def test_big_spatial_loops_are_refused_at_once(tmp_path, capsys):
    """examples/3rps.toml has 12 passive joints: its symbolic eq. (16) would not finish (the
    12×12 adjugate), so derive and generate say so at once instead of running for ever."""
    from pathlib import Path

    f = Path(__file__).resolve().parents[1] / "examples" / "3rps.toml"
    with pytest.raises(InputError, match="12 passive joints"):
        derive(str(f))
    assert cli.main(["generate", str(f), "-o", str(tmp_path / "k.py")]) == 2
    assert "at most 6 passive joints" in capsys.readouterr().err and not (tmp_path / "k.py").exists()


def test_cli_param_override(files, tmp_path, capsys):
    out = tmp_path / "k.py"
    assert cli.main(["generate", str(files / "r3.toml"), "-o", str(out), "--param", "L1=2.5"]) == 0
    assert '"L1": 2.5' in out.read_text()
    assert cli.main(["generate", str(files / "r3.toml"), "-o", str(out), "--param", "L9=1"]) == 2
    assert "no such parameter" in capsys.readouterr().err


def test_report_timings(derived):
    # derive() times, recorded for the report (not a performance assertion)
    assert all(math.isfinite(t) and t > 0 for t in TIMINGS.values())
    print({k: round(v, 2) for k, v in TIMINGS.items()})


def test_readme_tour_runs(tmp_path, monkeypatch):
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    sec = text.split("## Deriving and generating for your own mechanism")[1].split("\n## ")[0]
    (tmp_path / "arm3.toml").write_text(sec.split("```toml")[1].split("```")[0])
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(sec.split("```python")[1].split("```")[0], "README.md", "exec"), namespace)
    d = namespace["d"]
    assert d.cardan is not None and [str(s) for s in d.parameters] == ["L1", "L2"]
    assert cli.main(["generate", "arm3.toml", "-o", "arm3_kernels.py", "--param", "L1=0.5"]) == 0
