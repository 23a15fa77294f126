"""The fuzz suite: mechanism files, the command line and the library entry points under random input.

The contract (README, *Testing*): the command line, run in-process through ``cli.main(argv)``
in a fresh temporary folder, ends with exit status 0 and a valid result (JSON that parses
without NaN; a table without ``nan``), or with exit status 2 and exactly one line on stderr
(``screwsym...: error: ...``); never a traceback, another status, a case running past its
deadline, or a file touched in the folder other than the named outputs. ``analyze`` returns
an analysis whose JSON has no NaN or raises a :class:`~screwsym.errors.ScrewsymError`; the
kernels return finite eigenvalues, pitches without NaN and finite twists, or raise their own
``InputError``/``SingularConfigurationError``.

Inputs: mechanism files of every kind (a JSON Jacobian; joints, DH and screw lists in TOML and
JSON; legs; URDF in UTF-8, UTF-16 and Latin-1, with and without a BOM), built valid-ish and
then damaged (a key dropped or misspelt, a value replaced by junk, bytes truncated or flipped),
every subcommand with its main options (``--config`` with negative and scientific numbers,
``--passive``, ``--json``, ``--digits``, ``--mode mpmath --dps``, ``--layout``, ``--rtol``,
``--expected``, ``--sweep`` of at most 4 points, ``--out``, ``report -o``, ``derive --latex``,
``generate -o``), and arrays of random shapes, values and dtypes. The kernels run with
``backend="numpy"`` (nothing is compiled by numba).

Profiles: by default a fixed-seed run of a few hundred cases (derandomized, part of
``make test``); ``SCREWSYM_FUZZ=long`` (``make fuzz``) runs more than 20,000 cases with fresh
random seeds. The counts and times are printed at the end of the module.
"""

from __future__ import annotations

import contextlib
import copy
import io as _io
import json
import math
import os
import re
import signal
import sys
import tempfile
import time
import traceback
from pathlib import Path

import numpy as np
import pytest
import screwsym_kernels as K
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from screwsym import analyze, cli
from screwsym.errors import ScrewsymError

LONG = os.environ.get("SCREWSYM_FUZZ", "") == "long"

#: examples per test: (fixed-seed default, long). The long counts sum to more than 20,000.
EXAMPLES = {
    "files": (120, 9000),
    "argv": (80, 5000),
    "analyze": (80, 4000),
    "kernels": (60, 4000),
}
#: the per-case deadline (seconds): a case running longer is a hang
DEADLINE = 60.0


def fuzz_settings(kind):
    n = EXAMPLES[kind][1 if LONG else 0]
    return settings(
        max_examples=n,
        derandomize=not LONG,
        deadline=None,
        database=None,
        print_blob=True,
        suppress_health_check=list(HealthCheck),
    )


STATS: dict[str, list] = {}


@pytest.fixture(scope="module", autouse=True)
def _numpy_kernels_and_summary(request):
    """The kernels' default backend is NumPy for the run (no numba compilation); a summary at the end."""
    import screwsym_kernels

    t0 = time.perf_counter()
    with screwsym_kernels.use_backend("numpy"):
        yield
    total = sum(c for c, _ in STATS.values())
    parts = ", ".join(f"{k} {c} ({t:.1f} s)" for k, (c, t) in STATS.items())
    line = f"fuzz ({'long' if LONG else 'fixed seed'}): {total} cases in {time.perf_counter() - t0:.1f} s: {parts}"
    reporter = request.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line("")
        reporter.write_line(line)
    else:
        print(line, file=sys.__stderr__)


def _count(kind, seconds):
    c, t = STATS.get(kind, (0, 0.0))
    STATS[kind] = [c + 1, t + seconds]


class CaseTimeout(BaseException):
    """A case ran past :data:`DEADLINE`."""


@contextlib.contextmanager
def deadline(seconds=DEADLINE):
    def handler(signum, frame):
        raise CaseTimeout(f"the case ran past its deadline of {seconds} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# ---------------------------------------------------------------------------- the contract


def snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    out = {}
    for root, dirs, files in os.walk(folder):
        for f in files + dirs:
            p = Path(root) / f
            st_ = p.lstat()
            out[str(p.relative_to(folder))] = (st_.st_mtime_ns, st_.st_size)
    return out


def allowed_outputs(argv: list[str]) -> list[str]:
    """The names a run may write: its named outputs and the files the README says go next to them."""
    out = []
    for opt in ("-o", "--output", "--out", "--plot", "--latex"):
        for i, a in enumerate(argv[:-1]):
            if a == opt:
                p = argv[i + 1]
                stem = p.rsplit(".", 1)[0]
                out += [p, f"{p}/", f"{stem}-", f"{stem}.pdf"]
    return out


def error_lines(err: str) -> list[str]:
    """stderr's lines; a progress bar's carriage-return frames are display, not lines."""
    return [ln.rsplit("\r", 1)[-1] for ln in err.split("\n") if ln.rsplit("\r", 1)[-1].strip()]


def _no_nan_json(text: str):
    def bad(c):
        raise AssertionError(f"JSON holds {c}")

    return json.loads(text, parse_constant=bad)


def run_cli(argv: list[str], folder: Path, inputs=(), note=b"") -> tuple[int, str, str]:
    """``cli.main(argv)`` in ``folder`` with captured output; asserts the contract."""
    before = snapshot(folder)
    out, err = _io.StringIO(), _io.StringIO()
    cwd = os.getcwd()
    os.chdir(folder)
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), deadline():
            try:
                rc = cli.main(argv)
            except SystemExit as exc:
                rc = exc.code
            except CaseTimeout as exc:
                raise AssertionError(f"{argv}: {exc}; input {note!r}") from None
            except BaseException:  # noqa: BLE001 - a traceback is a violation, reported with its text
                raise AssertionError(f"{argv}: traceback; input {note!r}\n{traceback.format_exc()}") from None
    finally:
        os.chdir(cwd)
    _count("cli", time.perf_counter() - t0)
    o, e = out.getvalue(), err.getvalue()
    assert "Traceback" not in e, (argv, e[-3000:])
    if rc == 0:
        assert o.strip(), (argv, "exit 0 without output")
        if "--json" in argv:
            _no_nan_json(o)
        else:
            assert not re.search(r"\bnan\b", o), (argv, o[-2000:])
    else:
        lines = error_lines(e)
        assert rc == 2, (argv, rc, e[-3000:])
        assert len(lines) == 1 and lines[0].startswith("screwsym") and ": error: " in lines[0], (argv, e[-3000:])
    after = snapshot(folder)
    allowed = allowed_outputs(argv) if rc == 0 else []
    for name, meta in after.items():
        if before.get(name) == meta:
            continue
        assert any(name == a or name.startswith(a) for a in allowed if a.endswith(("/", "-"))) or name in allowed, (
            argv,
            rc,
            f"touched {name!r}",
        )
    for name in before:
        if name in inputs:
            assert name in after and after[name] == before[name], (argv, f"changed or removed the input {name!r}")
    return rc, o, e


# ---------------------------------------------------------------------------- strategies

FINITE = st.floats(min_value=-10, max_value=10, allow_nan=False, allow_infinity=False)
WILD = st.one_of(
    FINITE,
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300, 1e308, -1e308, 5e-324, 1e150, 1e-150, 2**53]),
    st.integers(min_value=-(10**40), max_value=10**40),
)
NUMBER = st.one_of(FINITE, FINITE, FINITE, WILD)
JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=12),
    st.lists(FINITE, max_size=4),
    st.dictionaries(st.text(max_size=6), FINITE, max_size=2),
    WILD,
)
AXES = st.one_of(
    st.sampled_from([[0, 0, 1], [0, 1, 0], [1, 0, 0], [1, 1, 0], [0, 0, -1], [1, 0, 1]]),
    st.lists(NUMBER, min_size=3, max_size=3),
)
POINTS = st.lists(NUMBER, min_size=3, max_size=3)


def vec(n, elem=NUMBER):
    return st.lists(elem, min_size=n, max_size=n)


@st.composite
def joints_doc(draw):
    n = draw(st.integers(1, 7))
    joints = []
    for _ in range(n):
        t = draw(st.sampled_from(["revolute", "revolute", "prismatic", "helical"]))
        j = {"type": t, "axis": draw(AXES)}
        if t != "prismatic":
            j["point"] = draw(POINTS)
        if t == "helical":
            j["pitch"] = draw(NUMBER)
        joints.append(j)
    doc = {"name": draw(st.text(max_size=10)), "joint": joints}
    if draw(st.booleans()):
        doc["configuration"] = draw(vec(n))
    if draw(st.booleans()):
        doc["parameters"] = {"L1": draw(FINITE)}
        joints[0].setdefault("point", [0, 0, 0])[0] = "L1"
    return doc


@st.composite
def jacobian_doc(draw):
    n = draw(st.integers(1, 7))
    doc = {"name": "j", "jacobian": draw(st.lists(vec(n), min_size=6, max_size=6))}
    if draw(st.booleans()):
        doc["layout"] = draw(st.sampled_from(["omega_v", "v_omega", "x"]))
    return doc


@st.composite
def dh_doc(draw):
    n = draw(st.integers(1, 6))
    doc = {
        "name": "dh",
        "dh": {
            "convention": draw(st.sampled_from(["standard", "modified"])),
            "units": draw(st.sampled_from(["rad", "deg"])),
            "joint_types": "".join(draw(st.lists(st.sampled_from("RP"), min_size=n, max_size=n))),
            "rows": draw(st.lists(vec(4), min_size=n, max_size=n)),
        },
    }
    if draw(st.booleans()):
        doc["configuration"] = draw(vec(n))
    return doc


@st.composite
def screws_doc(draw):
    n = draw(st.integers(1, 6))
    frame = draw(st.sampled_from(["space", "body"]))
    doc = {"name": "s", "screws": {"frame": frame, "S": draw(st.lists(vec(6), min_size=n, max_size=n))}}
    if frame == "body":
        doc["screws"]["M"] = draw(
            st.one_of(
                st.just([[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
                st.lists(vec(4), min_size=4, max_size=4),
            )
        )
    if draw(st.booleans()):
        doc["configuration"] = draw(vec(n))
    return doc


@st.composite
def legs_doc(draw):
    """A planar five-bar (the README's), its numbers perturbed."""
    s = draw(st.sampled_from([0.0, 0.0, 1e-3, 0.1, 1.0]))
    d = lambda: draw(FINITE) * s  # noqa: E731
    doc = {
        "name": "five-bar",
        "platform": {"home": [[1, 0, 0, 0.5 + d()], [0, 1, 0, 1.8660254037844386], [0, 0, 1, 0], [0, 0, 0, 1]]},
        "leg": [
            {
                "joints": [
                    {"type": "revolute", "axis": [0, 0, 1], "point": [0, 0, 0], "actuated": True, "home": 1.5707963},
                    {"type": "revolute", "axis": [0, 0, 1], "point": [0, 1, 0], "home": -0.5235988 + d()},
                    {"type": "revolute", "axis": [0, 0, 1], "point": [0.5, 1.8660254037844386, 0]},
                ]
            },
            {
                "joints": [
                    {"type": "revolute", "axis": [0, 0, 1], "point": [1, 0, 0], "actuated": True, "home": 1.5707963},
                    {"type": "revolute", "axis": [0, 0, 1], "point": [1, 1 + d(), 0], "home": 0.5235988},
                ]
            },
        ],
    }
    if draw(st.booleans()):
        doc["configuration"] = draw(st.one_of(vec(2, FINITE), vec(2)))
    return doc


def _paths(doc, prefix=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield prefix + (i,)
            yield from _paths(v, prefix + (i,))


@st.composite
def damaged(draw, doc):
    """``doc`` with up to 3 structural damages: a value replaced by junk, a key dropped or misspelt."""
    doc = copy.deepcopy(doc)
    for _ in range(draw(st.integers(0, 3))):
        paths = list(_paths(doc))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        k = path[-1]
        how = draw(st.sampled_from(["junk", "drop", "misspell", "wrap"]))
        if how == "junk":
            parent[k] = draw(JUNK)
        elif how == "drop":
            del parent[k]
        elif how == "wrap":
            parent[k] = [parent[k]]
        elif isinstance(k, str):
            parent[k + draw(st.sampled_from(["s", "_", "x"]))] = parent.pop(k)
    return doc


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v if x is not None) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x)}" for k, x in v.items() if x is not None) + "}"
    return '""'


def to_toml(doc) -> str:
    lines = []
    tables = []
    for k, v in doc.items():
        if v is None:
            continue
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            tables += [(f"[{k}]", x) for x in v]
        else:
            lines.append(f"{json.dumps(str(k))} = {_toml_value(v)}")
    for k, t in tables:
        head = f"[{k}]" if not k.startswith("[") else f"[{k}]"
        lines.append(head.replace('"', ""))
        lines += [f"{json.dumps(str(kk))} = {_toml_value(x)}" for kk, x in t.items() if x is not None]
    return "\n".join(lines) + "\n"


@st.composite
def urdf_text(draw):
    n = draw(st.integers(1, 5))
    links = [f'<link name="l{i}"/>' for i in range(n + 1)]
    joints = []
    for i in range(n):
        t = draw(st.sampled_from(["revolute", "continuous", "prismatic", "fixed", "floating", "bogus"]))
        xyz = " ".join(repr(x) for x in draw(st.lists(FINITE, min_size=draw(st.sampled_from([3, 3, 3, 2, 4])))))
        ax = " ".join(
            repr(x) if isinstance(x, float) else str(x)
            for x in draw(st.lists(NUMBER, min_size=draw(st.sampled_from([3, 3, 3, 2, 0])), max_size=4))
        )
        lim = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if t in ("revolute", "prismatic") else ""
        joints.append(
            f'<joint name="j{i}" type="{t}"><parent link="l{i}"/><child link="l{i + 1}"/>'
            f'<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{ax}"/>{lim}</joint>'
        )
    name = draw(st.text(alphabet="abcé_<&\"' ", max_size=6)).replace("&", "&amp;").replace("<", "&lt;")
    name = name.replace('"', "&quot;")
    return f'<robot name="{name}">' + "".join(links + joints) + "</robot>"


@st.composite
def mechanism_file(draw):
    """(file name, bytes, its number of inputs or None)."""
    kind = draw(st.sampled_from(["joints", "jacobian", "dh", "screws", "legs", "urdf"]))
    if kind == "urdf":
        text = draw(urdf_text())
        enc = draw(st.sampled_from(["utf-8", "utf-8", "utf-8-sig", "utf-16", "latin-1"]))
        decl = draw(st.sampled_from(["", '<?xml version="1.0"?>', f'<?xml version="1.0" encoding="{enc}"?>']))
        try:
            data = (decl + text).encode(enc)
        except UnicodeEncodeError:
            data = (decl + text).encode("utf-8")
        name = "m.urdf"
    else:
        doc = draw(
            {"joints": joints_doc, "jacobian": jacobian_doc, "dh": dh_doc, "screws": screws_doc}.get(kind, legs_doc)()
        )
        doc = draw(damaged(doc))
        fmt = "json" if kind == "jacobian" else draw(st.sampled_from(["toml", "json"]))
        text = to_toml(doc) if fmt == "toml" else json.dumps(doc, allow_nan=True)
        data = text.encode("utf-8")
        name = f"m.{fmt}"
    how = draw(st.sampled_from(["none"] * 6 + ["truncate", "flip", "insert"]))
    if how == "truncate" and data:
        data = data[: draw(st.integers(0, len(data) - 1))]
    elif how == "flip" and data:
        i = draw(st.integers(0, len(data) - 1))
        data = data[:i] + bytes([data[i] ^ draw(st.integers(1, 255))]) + data[i + 1 :]
    elif how == "insert":
        i = draw(st.integers(0, len(data)))
        data = data[:i] + draw(st.binary(min_size=1, max_size=4)) + data[i:]
    return (
        name,
        data,
        kind,
        len(doc.get("joint", [])) if kind == "joints" and isinstance(doc.get("joint"), list) else 99,
    )


CONFIG_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["-1e-3", "1e300", "-2E+2", "-.5", "0", "abc", "1e308", "-inf", "nan", "3", "-1"]),
    FINITE.map(lambda x: f"{x:.3e}"),
)


@st.composite
def options(draw, cmd, n_inputs=None):
    """Main options of a subcommand, as argv."""
    argv = []
    if draw(st.booleans()):
        k = n_inputs if (n_inputs is not None and draw(st.booleans())) else draw(st.integers(1, 7))
        argv += ["--config"] + draw(st.lists(CONFIG_TEXT, min_size=k, max_size=k))
    if draw(st.integers(0, 5)) == 0:
        argv += ["--passive"] + draw(st.lists(CONFIG_TEXT, min_size=1, max_size=3))
    if cmd in ("analyze", "example", "singularities"):
        if draw(st.booleans()):
            argv.append("--json")
        if draw(st.integers(0, 3)) == 0:
            argv += ["--digits", str(draw(st.sampled_from([-3, 0, 1, 3, 6, 17, 50, 51, 10**6])))]
    if cmd in ("analyze", "example"):
        if draw(st.integers(0, 5)) == 0:
            argv += ["--mode", draw(st.sampled_from(["mpmath", "float", "exact"]))]
        if draw(st.integers(0, 6)) == 0:
            argv += ["--dps", str(draw(st.sampled_from([-5, 0, 14, 15, 30, 60])))]
        if draw(st.integers(0, 5)) == 0:
            argv += ["--layout", draw(st.sampled_from(["omega_v", "v_omega", "x"]))]
    if cmd == "singularities":
        if draw(st.integers(0, 4)) == 0:
            argv += ["--rtol", draw(CONFIG_TEXT)]
        if draw(st.integers(0, 5)) == 0:
            argv += ["--expected", str(draw(st.integers(-1, 4))), str(draw(st.integers(-1, 4)))]
        if draw(st.integers(0, 2)) == 0:
            for _ in range(draw(st.integers(1, 2))):
                argv += [
                    "--sweep",
                    str(draw(st.integers(-1, 6))),
                    draw(CONFIG_TEXT),
                    draw(CONFIG_TEXT),
                    str(draw(st.sampled_from([1, 2, 3, 4, 2000]))),
                ]
            if draw(st.booleans()):
                argv += ["--out", draw(st.sampled_from(["s.npz", "s.csv", "s.zarr", "s.txt", "no/s.npz"]))]
    return argv


BUILTINS = ["2r", "rrr", "ur5", "3rps", "hybrid6"]


# ---------------------------------------------------------------------------- tests


@fuzz_settings("files")
@given(f=mechanism_file(), data=st.data())
def test_fuzz_mechanism_files(f, data):
    name, blob, kind, n = f
    cmd = data.draw(st.sampled_from(["analyze"] * 4 + ["singularities"] * 2 + ["derive", "generate", "report"]))
    if cmd in ("derive", "generate") and (kind != "joints" or n > 3):
        # exact derivations of bigger or other files take minutes (not bounded: see the README)
        cmd = "analyze"
    argv = [cmd, name]
    if cmd == "generate":
        argv += ["-o", "k.py"]
    elif cmd == "report":
        argv += ["-o", "r.tex"]
    elif cmd == "derive" and data.draw(st.booleans()):
        argv += ["--latex", "d.tex"]
    if cmd in ("derive", "generate", "report"):
        # the symbolic derivation and the figures take seconds: keep them to small, parsable files
        if len(blob) > 1500 or kind == "legs":
            argv[0] = cmd = "analyze"
            argv = argv[:2]
    argv += data.draw(options(cmd if cmd in ("analyze", "singularities") else "none"))
    with tempfile.TemporaryDirectory() as d:
        (Path(d) / name).write_bytes(blob)
        run_cli(argv, Path(d), inputs=(name,), note=blob[:1500])


@fuzz_settings("argv")
@given(data=st.data())
def test_fuzz_builtins_and_options(data):
    cmd = data.draw(st.sampled_from(["example", "analyze", "singularities", "singularities", "report", "bogus"]))
    target = data.draw(st.sampled_from(BUILTINS + ["nope", "-x", ""]))
    n = {"2r": 2, "rrr": 3, "ur5": 6, "3rps": 3, "hybrid6": 6}.get(target)
    argv = [cmd, target] + data.draw(options(cmd if cmd != "report" else "none", n))
    if cmd == "report":
        if target == "hybrid6" or "--passive" in argv:
            argv[1] = target = "2r"
        argv += ["-o", data.draw(st.sampled_from(["r.tex", "r.txt", "no/r.tex"]))]
    if data.draw(st.integers(0, 20)) == 0:
        argv = data.draw(
            st.lists(st.sampled_from(["--json", "-o", "--config", "--", "-1e-3", "2r", "example"]), max_size=5)
        )
    with tempfile.TemporaryDirectory() as d:
        run_cli(argv, Path(d))


DTYPES = st.sampled_from(["float64", "float64", "float32", "int64", "complex128", "object", "bool", "str", "float16"])


@st.composite
def arrays_of(draw, trailing_choices):
    batch = tuple(draw(st.lists(st.integers(0, 3), max_size=2)))
    trailing = draw(st.sampled_from(trailing_choices))
    shape = batch + trailing
    size = int(np.prod(shape)) if shape else 1
    vals = draw(st.lists(NUMBER, min_size=size, max_size=size))
    dtype = draw(DTYPES)
    a = np.array([float(v) if not isinstance(v, int) else v for v in vals], dtype=object).reshape(shape)
    if dtype == "object":
        return a
    if dtype == "str":
        return a.astype(str)
    with np.errstate(all="ignore"):
        try:
            return a.astype(dtype)
        except (OverflowError, ValueError, TypeError):
            return a.astype(float)


JAC_SHAPES = [(6, 1), (6, 2), (6, 3), (6, 4), (6, 6), (6, 7), (5, 3), (6,), (3, 6), (6, 0)]


def _json_ok(res):
    _no_nan_json(res.to_json())


@fuzz_settings("analyze")
@given(
    J=arrays_of(JAC_SHAPES), rtol=st.one_of(st.none(), WILD), scale=st.one_of(st.none(), JUNK, st.tuples(WILD, WILD))
)
def test_fuzz_analyze(J, rtol, scale):
    t0 = time.perf_counter()
    with deadline(), np.errstate(all="ignore"):
        try:
            res = analyze(J, rtol=rtol, scale=scale)
        except ScrewsymError:
            res = None
        except CaseTimeout as exc:
            raise AssertionError(f"{J!r}: {exc}") from None
    _count("analyze", time.perf_counter() - t0)
    if res is None:
        return
    for r in np.ravel(np.asarray(res, dtype=object)) if isinstance(res, np.ndarray) else [res]:
        _json_ok(r)


KERNELS = [
    (K.omega_basis_2dof, [(6, 2), (6, 3), (6,)]),
    (K.h_basis_2dof, [(6, 2), (5, 2)]),
    (K.omega_basis_3dof, [(6, 3), (6, 2), (3, 3)]),
    (K.h_basis_3dof, [(6, 3), (6, 4)]),
    (K.omega_basis_ndof, [(6, 1), (6, 4), (6, 5), (6, 6), (6, 7)]),
]
KERNEL_ERRORS = (K.InputError, K.SingularConfigurationError)


@fuzz_settings("kernels")
@given(data=st.data(), rtol=st.one_of(st.none(), st.none(), WILD, JUNK))
def test_fuzz_kernels(data, rtol):
    kernel, shapes = data.draw(st.sampled_from(KERNELS))
    J = data.draw(arrays_of(shapes))
    t0 = time.perf_counter()
    with deadline(), np.errstate(all="ignore"):
        try:
            res = kernel(J, rtol=rtol, backend="numpy")
        except KERNEL_ERRORS:
            res = None
        except CaseTimeout as exc:
            raise AssertionError(f"{kernel.__name__}: {exc}") from None
    _count("kernels", time.perf_counter() - t0)
    if res is None:
        return
    d = res._asdict()
    if "eigenvalues" in d:
        for k in ("eigenvalues", "dual_parts", "joint_rates", "twists"):
            assert np.isfinite(d[k]).all(), (kernel.__name__, k, J)
        assert not np.isnan(d["pitches"]).any(), (kernel.__name__, J)
    else:
        assert not np.isnan(d["pitches"]).any(), (kernel.__name__, J)
        for k in ("joint_rates", "twists", "directions"):
            assert np.isfinite(d[k]).all(), (kernel.__name__, k, J)
        fin = d["finite"]
        assert np.isfinite(d["points"][..., :, :][np.broadcast_to(fin[..., None, :], d["points"].shape)]).all()
