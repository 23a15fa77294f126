"""C export (``screwsym generate FILE --lang c -o DIR``): compiled with the system compiler, called
through ctypes, compared with the Python module ``screwsym generate`` writes for the same file
(NumPy backend) on random configurations, to 1e-12."""

import ctypes
import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CC = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc or clang) on this machine")

ARM = """
name = "arm3"
configuration = [0.3, -0.5, 0.8]
[parameters]
L1 = 0.4
L2 = 0.7
[[joint]]
type = "revolute"
axis = [0, 0, 1]
point = [0, 0, 0]
[[joint]]
type = "helical"
axis = [0, 1, 0]
point = ["L1", 0, 0]
pitch = 0.05
[[joint]]
type = "revolute"
axis = [1, 0, 1]
point = [0, "L2", 0]
"""

PLANAR = """
name = "planar 2R"
configuration = [0.3, 0.4]
[[joint]]
type = "revolute"
axis = [0, 0, 1]
point = [0, 0, 0]
[[joint]]
type = "revolute"
axis = [0, 0, 1]
point = [0.5, 0, 0]
"""


def cli(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "screwsym.cli", *map(str, args)], capture_output=True, text=True, cwd=cwd
    )


@pytest.fixture(scope="module")
def kernels_numpy():
    import screwsym_kernels

    with screwsym_kernels.use_backend("numpy"):
        yield


def build(tmp: Path, text: str | None, file: Path | None = None):
    """(the C library via ctypes, its stem, the Python module) for a mechanism file."""
    src = file or tmp / "m.toml"
    if text is not None:
        src.write_text(text)
    out = tmp / "c"
    out.mkdir()
    r = cli("generate", src, "--lang", "c", "-o", out, cwd=tmp)
    assert r.returncode == 0, r.stderr
    h, c = (Path(x) for x in r.stdout.split())
    assert h.suffix == ".h" and c.suffix == ".c" and c.read_text().count('#include "') == 1
    assert "#include <math.h>" in c.read_text()
    lib = tmp / f"lib{c.stem}.so"
    cc = subprocess.run(
        [CC, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC", "-o", lib, c, "-lm"],
        capture_output=True,
        text=True,
    )
    assert cc.returncode == 0, cc.stderr
    r = cli("generate", src, "-o", tmp / "kernels.py", cwd=tmp)
    assert r.returncode == 0, r.stderr
    spec = importlib.util.spec_from_file_location(f"k_{c.stem}", tmp / "kernels.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return ctypes.CDLL(str(lib)), c.stem, mod


def ptr(a):
    return None if a is None else a.ctypes.data_as(ctypes.c_void_p)


def c_jacobian(lib, stem, q, params=None):
    J = np.zeros(6 * len(q))
    f = getattr(lib, f"{stem}_jacobian")
    f.restype = None
    f(ptr(np.ascontiguousarray(q, float)), ptr(params), ptr(J))
    return J.reshape(6, len(q))


def c_omega(lib, stem, J, rtol=0.0):
    n = J.shape[1]
    lam, lam0, pitch, theta = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((n, n))
    f = getattr(lib, f"{stem}_omega_basis")
    f.restype = ctypes.c_int
    f.argtypes = [ctypes.c_void_p, ctypes.c_double, *[ctypes.c_void_p] * 4]
    status = f(ptr(np.ascontiguousarray(J)), rtol, ptr(lam), ptr(lam0), ptr(pitch), ptr(theta))
    return status, lam, lam0, pitch, theta


def test_jacobian_and_omega_basis_agree_with_the_python_module(tmp_path, kernels_numpy):
    lib, stem, K = build(tmp_path, ARM)
    assert stem == "arm3"
    rng = np.random.default_rng(27)
    Q = rng.uniform(-np.pi, np.pi, (300, 3))
    ok = 0
    for q in Q:
        J = c_jacobian(lib, stem, q)
        np.testing.assert_allclose(J, K.jacobian(q), rtol=0, atol=1e-12)
        status, lam, lam0, pitch, theta = c_omega(lib, stem, J)
        w = K.omega_basis(q)
        if status == 0:
            ok += 1
            assert not np.asarray(w.repeated).any() and (np.asarray(w.kinds) == 0).all()
            np.testing.assert_allclose(lam, w.eigenvalues, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(lam0, w.dual_parts, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(pitch, w.pitches, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(theta, w.joint_rates, rtol=0, atol=1e-12)
    assert ok >= 290  # random configurations are generic
    # parameters: given, and NULL for the file's defaults
    params = np.array([0.55, 0.9])
    np.testing.assert_allclose(c_jacobian(lib, stem, Q[0], params), K.jacobian(Q[0], L1=0.55, L2=0.9), atol=1e-12)
    d = np.zeros(2)
    getattr(lib, f"{stem}_default_parameters")(ptr(d))
    assert d.tolist() == [0.4, 0.7]


def test_the_decisions_the_c_code_leaves_to_the_library(tmp_path, kernels_numpy):
    lib, stem, K = build(tmp_path, PLANAR)
    assert stem == "planar_2r"
    q = np.array([0.3, 0.4])
    J = c_jacobian(lib, stem, q)
    np.testing.assert_allclose(J, K.jacobian(q), atol=1e-12)
    # parallel axes: Jω has rank 1 and the library finds a pure translation; C says UNDECIDED
    assert c_omega(lib, stem, J)[0] == 1
    assert list(np.asarray(K.omega_basis(q).kinds)) == [0, 1]
    assert c_omega(lib, stem, J, rtol=2.0)[0] == 4  # rtol outside [eps, 1)
    bad = J.copy()
    bad[0, 0] = np.nan
    assert c_omega(lib, stem, bad)[0] == 4


def test_four_joints_export_the_jacobian_and_leave_the_basis(tmp_path, kernels_numpy):
    lib, stem, K = build(tmp_path, None, ROOT / "examples" / "scara.toml")
    rng = np.random.default_rng(5)
    for q in rng.uniform(-np.pi, np.pi, (50, 4)):
        J = c_jacobian(lib, stem, q)
        np.testing.assert_allclose(J, K.jacobian(q), rtol=0, atol=1e-12)
        assert c_omega(lib, stem, J)[0] == 3  # UNSUPPORTED: n > 3
    # the metric and the eigen-decomposition are exported for every n: checked against LAPACK
    # (on g + g0, a full symmetric matrix; g alone is of rank 1 for a SCARA)
    g, g0 = np.zeros((4, 4)), np.zeros((4, 4))
    getattr(lib, f"{stem}_metric")(ptr(J), ptr(g), ptr(g0))
    np.testing.assert_allclose(g, J[:3].T @ J[:3], atol=1e-14)
    np.testing.assert_allclose(g0, J[:3].T @ J[3:] + J[3:].T @ J[:3], atol=1e-14)
    A = g + g0
    w, V = np.zeros(4), np.zeros((4, 4))
    getattr(lib, f"{stem}_symmetric_eigen")(ptr(A), ptr(w), ptr(V))
    np.testing.assert_allclose(w, np.linalg.eigvalsh(A)[::-1], atol=1e-12)
    np.testing.assert_allclose(A @ V, V * w, atol=1e-12)


def test_closed_loops_and_missing_folders_are_one_line_errors(tmp_path):
    r = cli("generate", ROOT / "examples" / "five_bar.toml", "--lang", "c", "-o", tmp_path, cwd=tmp_path)
    assert r.returncode == 2 and "closed loops are not exported to C" in r.stderr and len(r.stderr.splitlines()) == 1
    r = cli("generate", ROOT / "examples" / "scara.toml", "--lang", "c", "-o", tmp_path / "nope", cwd=tmp_path)
    assert r.returncode == 2 and "does not exist" in r.stderr and len(r.stderr.splitlines()) == 1
