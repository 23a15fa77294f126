"""Issue 24 (the fuzzing campaign): silent wrong answers and tracebacks, each reproducer.

Every command-line reproducer must end with exit status 2 and exactly one line on stderr
(``screwsym: error: ...``), or with a correct result; the library ones with a project error.
The generated modules' name collisions are checked against the template's own names and
against an independent evaluation (the numeric library on the same file).
"""

from __future__ import annotations

import ast
import contextlib
import importlib.util
import io as _io
import json
import sys

import numpy as np
import pytest
import screwsym_kernels as K

from screwsym import analyze, cli, io
from screwsym.errors import InputError, ScrewsymError
from screwsym.generate import module_names


def run(argv, cwd=None):
    """``cli.main(argv)`` in-process: (status, stdout, stderr)."""
    out, err = _io.StringIO(), _io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main(argv)
        except SystemExit as exc:
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def error_lines(err: str) -> list[str]:
    """stderr's lines, a progress bar's carriage-return frames removed."""
    return [ln.rsplit("\r", 1)[-1] for ln in err.split("\n") if ln.rsplit("\r", 1)[-1].strip()]


def assert_one_line_error(argv, match=None):
    rc, _, err = run(argv)
    lines = error_lines(err)
    assert rc == 2, (argv, rc, err[-2000:])
    assert len(lines) == 1 and lines[0].startswith("screwsym"), (argv, err[-2000:])
    assert "Traceback" not in err
    if match is not None:
        assert match in lines[0], lines[0]
    return lines[0]


# ---------------------------------------------------------------------------- 2. tracebacks


@pytest.mark.parametrize("digits", ["-3", "0", "1000000"])
def test_digits_out_of_range_is_one_line(digits):
    assert_one_line_error(["example", "2r", "--digits", digits], "digits")
    assert_one_line_error(["singularities", "2r", "--digits", digits], "digits")


def test_digits_in_range_prints(capsys):
    rc, out, _ = run(["example", "2r", "--digits", "3"])
    assert rc == 0 and "ω-basis" in out


def test_overflowing_actuated_values_are_one_line():
    assert_one_line_error(["example", "3rps", "--config", "1e300", "1", "1"], "cannot be evaluated")


def test_sweep_kernel_error_is_one_line():
    # the compiled kernels' InputError (not a ScrewsymError: the generated package does not import the library)
    assert_one_line_error(["singularities", "2r", "--sweep", "0", "0", "1e308", "5"], "rescale")


def test_passive_values_with_nan_jacobians_are_one_line():
    assert_one_line_error(["singularities", "3rps", "--config", "1", "1", "1", "--passive", "0", "0", "0"])


def test_urdf_axis_of_two_numbers(tmp_path):
    f = tmp_path / "a.urdf"
    f.write_text(
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
        '<parent link="a"/><child link="b"/><axis xyz="0 1"/></joint></robot>'
    )
    assert_one_line_error(["analyze", str(f)], "axis of 3 numbers")


def test_two_sweeps_into_the_same_new_store(tmp_path):
    """Two sweeps that both saw a new ``.zarr`` path: each writes its own staging store and moves
    it in when complete, so neither rebuilds the store under the other's writes, and the path
    ends as one complete sweep store (the last one's)."""
    from screwsym.singularities import chunked as C

    p = tmp_path / "m.zarr"
    a, b = C.check_out(p), C.check_out(p)  # both see a new path (two sweeps starting together)
    sa, sb = C.staging_store(a), C.staging_store(b)
    assert sa != sb and not sa.exists() and not sb.exists()
    for st, dest, n in ((sa, a, 2), (sb, b, 3)):
        C.create_store(st, (n,), (n,), {}, [np.linspace(0, 1, n)])
        C.publish_store(st, dest)
    assert C._is_sweep_store(p) and not sa.exists() and not sb.exists()
    import zarr

    assert zarr.open_group(str(p), mode="r")["grid0"].shape == (3,)


def test_second_sweep_into_an_existing_store_is_one_line(tmp_path):
    p = tmp_path / "m.zarr"
    argv = ["singularities", "2r", "--sweep", "0", "0", "1", "3", "--out", str(p), "--json"]
    rc, _, err = run(argv)
    assert rc == 0, err
    assert_one_line_error(argv, "is a folder")


@pytest.mark.parametrize("value", ["-1e-3", "-2E+2", "-.5", "-1.5e-7"])
def test_negative_scientific_numbers_are_values(value):
    rc, out, err = run(["example", "2r", "--config", value, "2", "--json"])
    assert rc == 0, err
    rc, out, err = run(["singularities", "ur5", "--config", "0.1", value, "0", "-0.6", "1.1", "0.3", "--json"])
    assert rc == 0, err


def test_usage_errors_are_one_line():
    assert_one_line_error(["example", "2r", "--config"])
    assert_one_line_error(["example", "2r", "--no-such-option"])
    assert_one_line_error(["nosuchcommand"])
    assert_one_line_error(["example", "2r", "--config", "abc"])


def test_analyze_negative_scale_is_input_error():
    J = np.random.default_rng(0).standard_normal((6, 3))
    for bad in (-1, (-1.0, 1.0), (1.0, float("nan")), "ab", (1, 2, 3), (1.0, "x")):
        with pytest.raises(InputError, match="scale"):
            analyze(J, scale=bad)
    assert analyze(J, scale=(1.0, 2.0)).partition == analyze(J).partition


@pytest.mark.parametrize(
    "kernel, n",
    [(K.omega_basis_3dof, 3), (K.h_basis_3dof, 3), (K.omega_basis_2dof, 2), (K.omega_basis_ndof, 4)],
)
def test_kernels_refuse_complex_input(kernel, n):
    J = np.random.default_rng(1).standard_normal((6, n))
    for bad in (J + 1j, J.astype(complex), np.array(J.tolist(), dtype=object) + 0j):
        with pytest.raises(K.InputError, match="complex"):
            kernel(bad, backend="numpy")
    assert np.isfinite(kernel(J, backend="numpy")[0]).all()


def test_huge_axis_is_normalised(tmp_path):
    f = tmp_path / "a.toml"
    f.write_text('[[joint]]\ntype = "revolute"\naxis = [1e308, 1e308, 0]\npoint = [0, 0, 0]\n')
    J = io.load_mechanism(f).jacobian([0.0])
    assert np.allclose(J.re[:, 0], [2**-0.5, 2**-0.5, 0], rtol=0, atol=1e-15)
    rc, out, err = run(["analyze", str(f), "--json"])
    assert rc == 0 and err == "", err
    tiny = tmp_path / "t.toml"
    tiny.write_text('[[joint]]\ntype = "revolute"\naxis = [1e-300, 0, 1e-300]\npoint = [0, 0, 0]\n')
    assert np.allclose(io.load_mechanism(tiny).jacobian([0.0]).re[:, 0], [2**-0.5, 0, 2**-0.5], atol=1e-15)


def test_legs_huge_axis_is_normalised():
    from screwsym.mechanisms.legs import joint

    assert np.allclose(joint("revolute", [0, 1e308, 1e308], [0, 0, 0]).screw[:3], [0, 2**-0.5, 2**-0.5], atol=1e-15)


def test_every_cli_error_class_is_a_screwsym_error():
    # what the command line reports: the project's errors, and the kernels' (mapped at the boundary)
    assert issubclass(InputError, ScrewsymError)
    assert set(cli._kernel_errors()) >= {K.InputError, K.SingularConfigurationError}


# ---------------------------------------------------------------------------- 1. generated names

FIVEBAR = """
name = "fivebar"
configuration = [0.1, -0.1]
[parameters]
NAME = 1.0
[[leg]]
joints = [
  { type = "revolute", axis = [0, 0, 1], point = [0, 0, 0], actuated = true },
  { type = "revolute", axis = [0, 0, 1], point = [-0.5, 1, 0] },
  { type = "revolute", axis = [0, 0, 1], point = [0.5, 2, 0] },
]
[[leg]]
joints = [
  { type = "revolute", axis = [0, 0, 1], point = ["NAME", 0, 0], actuated = true },
  { type = "revolute", axis = [0, 0, 1], point = [1.5, 1, 0] },
]
"""

R3 = """
name = "r3"
configuration = [0.3, -0.5, 0.8]
[parameters]
NAME = 0.4
[[joint]]
type = "revolute"
axis = [0, 0, 1]
point = [0, 0, 0]
[[joint]]
type = "revolute"
axis = [0, 1, 0]
point = ["NAME", 0, 0]
[[joint]]
type = "revolute"
axis = [1, 0, 1]
point = [0, "NAME", 0]
"""


#: names the fuzzing campaign found (a Jacobian off by up to 1.03, or errors) and the other locals of
#: the functions that evaluate expressions: now internal (prefixed with _), so they are free
FORMER_COLLISIONS = ["ang", "res", "eta", "D", "gain", "bad", "par", "Q", "P", "i", "batch"]


def test_module_names_come_from_the_template():
    names = module_names()
    # keyword arguments and the module's own names stay refused
    assert {"tol", "max_iter", "solve_passive", "phi0", "rtol", "jacobian", "np", "constraint_tol"} <= names
    assert not any(k.startswith("_") for k in names)
    assert not names & set(FORMER_COLLISIONS)


@pytest.mark.parametrize("name", sorted(k for k in module_names() if io.PARAMETER_NAME.fullmatch(k)))
def test_colliding_parameter_names_are_refused(name, tmp_path):
    for text in (R3, FIVEBAR):
        f = tmp_path / "m.toml"
        f.write_text(text.replace("NAME", name))
        line = assert_one_line_error(["generate", str(f), "-o", str(tmp_path / "k.py")])
        assert repr(name) in line
        assert not (tmp_path / "k.py").exists()


def _load(path, modname):
    spec = importlib.util.spec_from_file_location(modname, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[modname] = mod
    spec.loader.exec_module(mod)
    return mod


#: the former collisions among the closed-loop functions' locals (solve_passive, the loop terms):
#: the five-bar's module is checked with these (each closed-loop generate costs about a second)
CLOSED_LOOP_COLLISIONS = ["ang", "res", "eta", "D", "par", "Q", "P"]


@pytest.mark.parametrize(
    "text, q, names", [(R3, [0.3, -0.5, 0.8], FORMER_COLLISIONS), (FIVEBAR, [0.1, -0.1], CLOSED_LOOP_COLLISIONS)]
)
def test_parameter_names_near_internal_ones_give_the_same_jacobian(text, q, names, tmp_path):
    """The names that collided with the module's locals (``ang``, ``res``, ``D``, ...) and names like
    its keywords (``tol_``) are accepted; the module binds them only as ``X = _par["X"]``, and the
    Jacobian is the neutral name's (``L1``) to 1e-14, and the numeric library's."""
    jac = {}
    for name in ["L1", "tol_", "max_iter2", *names]:
        f = tmp_path / f"{name}.toml"
        f.write_text(text.replace("NAME", name))
        out = tmp_path / f"k_{name}.py"
        rc, _, err = run(["generate", str(f), "-o", str(out)])
        assert rc == 0, err
        tree = ast.parse(out.read_text())
        binds = 0
        for fn in tree.body:
            if isinstance(fn, ast.FunctionDef | ast.ClassDef):
                assert fn.name != name
            if not isinstance(fn, ast.FunctionDef):
                continue
            mine = [
                n
                for n in ast.walk(fn)
                if isinstance(n, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name for t in n.targets)
            ]
            if any(ast.unparse(n.value) == f"_par['{name}']" for n in mine):
                # where the parameter is a local: bound once, from the parameters, never an argument
                binds += 1
                assert len(mine) == 1, [ast.unparse(n) for n in mine]
                assert name not in {a.arg for a in ast.walk(fn) if isinstance(a, ast.arg)}
        assert binds >= 1
        mod = _load(out, f"issue24_{name}_{len(q)}")
        for value in (0.4, 1.1):
            if len(q) == 2:  # the closed loop: its own passive solve too
                phi = mod.solve_passive(np.array(q), **{name: value})
                assert np.abs(phi - mod.solve_passive(np.array(q), **{name: value})).max() == 0
            jac[name, value] = mod.jacobian(np.array(q), **{name: value})
            ref = io.load_mechanism(f, parameters={name: value}).jacobian(q)
            assert np.allclose(jac[name, value], np.vstack([ref.re, ref.du]), rtol=0, atol=1e-12)
    for (name, value), J in jac.items():
        assert np.abs(J - jac["L1", value]).max() <= 1e-14, name


# ---------------------------------------------------------------------------- found by the fuzz suite


@pytest.mark.parametrize("rtol", [0.0, 1.0, -1e-3, float("nan"), False, "1e-3", [1e-3]])
def test_bad_rtol_is_a_project_error(rtol):
    """The shared policy raises builtin TypeError/ValueError; analyze and the kernels raise their own."""
    J = np.random.default_rng(2).standard_normal((6, 3))
    with pytest.raises(ScrewsymError, match="rtol"):
        analyze(J, rtol=rtol)
    for kernel in (K.omega_basis_2dof, K.omega_basis_3dof, K.h_basis_3dof, K.omega_basis_ndof):
        with pytest.raises(K.InputError, match="rtol"):
            kernel(J if kernel is not K.omega_basis_2dof else J[:, :2], rtol=rtol, backend="numpy")


def test_float_passive_values_with_exact_default_actuated_values_are_a_float_analysis():
    """``singularities 3rps --passive ...`` (no --config): the default actuated values are exact
    rationals, the passive ones floats; the analysis was exact (SymPy root separation of floats:
    an ArithmeticError traceback, or minutes). It is a float one, the same as with --config."""
    import time

    from screwsym.mechanisms import get
    from screwsym.singularities import classify

    phi = [float(x) for x in get("3rps").solve_passive([1, 2 / 3, 3 / 4]).phi]
    t0 = time.perf_counter()
    argv = ["singularities", "3rps", "--passive", *map(repr, phi), "--json"]
    rc, out, err = run(argv)
    assert rc == 0, err
    assert time.perf_counter() - t0 < 30
    d = json.loads(out)
    assert d["kind"] == "regular" and d["loss"]["rotational"] == 2
    rc2, out2, _ = run(
        ["singularities", "3rps", "--config", "1", repr(2 / 3), "0.75", "--passive", *map(repr, phi), "--json"]
    )
    assert rc2 == 0 and json.loads(out2)["loss"] == d["loss"]
    assert classify("3rps", None, passive=list(phi)).kind == "regular"


def test_exact_arithmetic_failures_are_project_errors():
    from screwsym.errors import ExactError

    assert issubclass(ExactError, ScrewsymError) and issubclass(ExactError, ArithmeticError)


def test_derive_refuses_axes_with_long_irrational_lengths(tmp_path):
    """Found by the fuzz: ``derive`` of a 3-joint arm whose axes have full double-precision components
    ran for minutes (every entry carries the square root of a 34-digit rational). Refused at once;
    short components (one decimal) still derive."""
    import time

    rng = np.random.default_rng(0)
    doc = {"name": "x", "joint": []}
    for _ in range(3):
        doc["joint"].append(
            {"type": "revolute", "axis": list(rng.uniform(-10, 10, 3)), "point": list(rng.uniform(-10, 10, 3))}
        )
    f = tmp_path / "d.json"
    f.write_text(json.dumps(doc))
    t0 = time.perf_counter()
    assert_one_line_error(["derive", str(f)], "too long for an exact derivation")
    assert time.perf_counter() - t0 < 10
    doc["joint"] = doc["joint"][:2]
    for j in doc["joint"]:
        j["axis"] = [round(x, 1) for x in j["axis"]]
    f.write_text(json.dumps(doc))
    rc, out, err = run(["derive", str(f)])
    assert rc == 0 and "p(lambda)" in out, err


@pytest.mark.parametrize(
    "argv",
    [
        ["singularities", "hybrid6", "--config", "0.0", "0.0", "1e308", "-4261453602283126.5", "0.0", "0.0"],
        ["analyze", "examples/five_bar.toml", "--config", "1e300", "1e300"],
        ["singularities", "examples/five_bar.toml", "--config", "1e6", "1"],
    ],
)
def test_far_actuated_values_are_refused_not_followed_for_ever(argv, monkeypatch):
    """Found by the fuzz: a continuation from home in steps of 0.1 to 1e300 ran for ever
    (legs' solve_passive, and the fold search along the path of a built-in loop)."""
    import time
    from pathlib import Path

    monkeypatch.chdir(Path(__file__).resolve().parents[1])
    t0 = time.perf_counter()
    assert_one_line_error(argv, "continuation from home")
    assert time.perf_counter() - t0 < 20


def test_continuation_steps_bound():
    from screwsym.mechanisms.base import MAX_CONTINUATION_STEPS, continuation_steps

    assert continuation_steps("m", [0.25, 0.0], [0.0, 0.0]) == 3
    assert list(continuation_steps("m", [[0.0, 0.0], [1.0, -2.0]], [0.0, 0.0])) == [1, 20]
    assert continuation_steps("m", [MAX_CONTINUATION_STEPS * 0.1], [0.0]) == MAX_CONTINUATION_STEPS
    with pytest.raises(InputError, match="continuation"):
        continuation_steps("m", [[0.0], [1e300]], [0.0])


def test_generated_solve_passive_refuses_far_actuated_values(tmp_path):
    """The generated module's continuation: 1e300 made its step count overflow to a negative int,
    and solve_passive returned the home pose's passive values silently."""
    f = tmp_path / "fb.toml"
    f.write_text(FIVEBAR.replace("NAME", "L1"))
    out = tmp_path / "fb_kernels.py"
    rc, _, err = run(["generate", str(f), "-o", str(out)])
    assert rc == 0, err
    mod = _load(out, "issue24_fb_far")
    with pytest.raises(K.InputError, match="continuation from home"):
        mod.solve_passive(np.array([[0.1, -0.1], [1e300, 0.0]]))
    phi = mod.solve_passive(np.array([0.1, -0.1]))
    assert np.isfinite(phi).all()


def test_mpmath_svd_non_convergence_is_one_line(tmp_path):
    """Found by the fuzz: mpmath's SVD does not converge on a Jacobian with entries 1.3e154 and 1
    (a RuntimeError traceback); it is a SingularConfigurationError, one line."""
    f = tmp_path / "s.toml"
    f.write_text('[screws]\nframe = "space"\nS = [[0, 0, 1.3407807929942597e+154, 0, 0, 0], [0, 0, 0, 0, 0, 1]]\n')
    assert_one_line_error(["analyze", str(f), "--mode", "mpmath"], "did not converge")


def test_non_finite_loop_terms_are_one_line():
    """Found by the fuzz: passive values far from closing the loops gave NaN terms, and the
    reference scale's pinv raised numpy's LinAlgError. Given passive values are now checked for
    closure first (these are 0.46 off), which is the one line."""
    argv = ["example", "3rps", "--config", "1.0", "1.0", "1.4263408022833774e-296"]
    assert_one_line_error(argv + ["--passive", "0.0", "1.0", "1.7892643402270446e-15"], "do not close the loops")


def test_rtol_below_the_round_off_unit_is_refused():
    """Found by the fuzz: omega_basis_2dof(rtol=5e-324) on a rank-1 Jacobian counted round-off as
    rank and gave a NaN pitch (0/0); rtol must be at least the round-off unit."""
    J = np.array([[1.0, 1], [1, 1], [1, 1], [0, 0], [0, 0], [0, 0]])
    with pytest.raises(K.InputError, match="round-off"):
        K.omega_basis_2dof(J, rtol=5e-324, backend="numpy")
    with pytest.raises(ScrewsymError, match="rtol"):
        analyze(J, rtol=1e-300)
    assert not np.isnan(K.omega_basis_2dof(J, rtol=1e-15, backend="numpy").pitches).any()
