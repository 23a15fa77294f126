"""Mechanism files: one loader for every format, used by the CLI, reports and the library.

:func:`load_mechanism` reads a file and returns a
:class:`~screwsym.mechanisms.base.Mechanism`:

* ``.json`` with ``"jacobian"``: a fixed Jacobian, 6 rows ``[ω; v]`` (``"layout":
  "omega_v"``, the default) or ``[v; ω]`` (``"layout": "v_omega"``), of n columns;
* ``.toml`` or ``.json`` describing a mechanism (the same structure in both):

  - ``[[joint]]`` tables (``type`` = revolute | prismatic | helical, ``axis``, ``point``,
    ``pitch`` for helical only): a serial chain, screws at home (product of exponentials);
  - ``[dh]`` (``rows = [[a, alpha, d, theta], ...]``, ``joint_types = "RRP..."``,
    ``convention = "standard" | "modified"``, ``units = "rad" | "deg"``);
  - ``[screws]`` (``frame = "space" | "body"``, ``S = [[ωx, ωy, ωz, vx, vy, vz], ...]`` and,
    for body screws, the home pose ``M``): Modern Robotics' Slist / Blist;
  - ``[platform]`` and ``[[leg]]`` tables: a closed loop as legs
    (:class:`~screwsym.mechanisms.legs.LegMechanism`);

  with ``name``, ``description`` and ``configuration`` (joint values, or the actuated
  values of a closed loop) at the top level;
* ``.urdf``: a serial chain from ``base`` to ``tip`` (links), parsed with yourdfpy.

Input is strict: an unknown key is an error naming it and listing the valid ones; a string
where a number belongs is a :class:`~screwsym.errors.KindError`; files larger than
:data:`MAX_BYTES`, nested deeper than :data:`MAX_DEPTH`, with more than :data:`MAX_COLUMNS`
joints or with integers of more than :data:`MAX_DIGITS` digits are refused. Nothing read
is evaluated.
"""

from __future__ import annotations

import difflib
import json
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .dual import Dual
from .errors import InputError, KindError, ShapeError
from .mechanisms.base import full_rank_expectation
from .mechanisms.serial import SerialChain

__all__ = [
    "MAX_BYTES",
    "MAX_COLUMNS",
    "MAX_DEPTH",
    "MAX_DIGITS",
    "FixedJacobian",
    "load_mechanism",
    "load_jacobian",
    "mechanism_from_data",
    "jacobian_from_json",
    "jacobian_from_toml",
    "parse_text",
]

MAX_BYTES = 2_000_000
"""The largest mechanism file read (bytes)."""
MAX_COLUMNS = 64
"""The most joints (Jacobian columns) of a mechanism, or legs × joints of a closed loop."""
MAX_DEPTH = 8
"""The deepest nesting of tables and arrays."""
MAX_DIGITS = 30
"""The most digits of an integer (larger ones are not coordinates)."""
MAX_NAME = 200
"""The longest name or description accepted (characters; descriptions 20× that)."""

JOINT_TYPES = ("revolute", "prismatic", "helical")
LEG_JOINT_TYPES = ("revolute", "prismatic", "helical", "spherical")
LAYOUTS = ("omega_v", "v_omega")


# --------------------------------------------------------------------------- checks


def _keys(where: str, table, allowed, required=()) -> None:
    if not isinstance(table, dict):
        raise KindError(f"{where}: expected a table, got {_tname(table)}")
    for k in table:
        if k not in allowed:
            near = difflib.get_close_matches(str(k), list(allowed), n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise InputError(f"{where}: unknown key {k!r}{hint}; valid keys: {', '.join(allowed)}")
    for k in required:
        if k not in table:
            raise InputError(f"{where}: missing key {k!r}")


def _tname(x) -> str:
    return {dict: "a table", list: "an array", str: "a string", bool: "a boolean"}.get(type(x), type(x).__name__)


def _num(where: str, x) -> float:
    """A finite real number from parsed data (int or float, never a string or a boolean)."""
    if isinstance(x, bool) or not isinstance(x, int | float):
        raise KindError(f"{where}: expected a number, got {_tname(x)} {_short(x)}")
    if isinstance(x, int) and abs(x) >= 10**MAX_DIGITS:
        raise InputError(f"{where}: number too large (more than {MAX_DIGITS} digits)")
    v = float(x)
    if not math.isfinite(v):
        raise InputError(f"{where}: expected a finite number, got {x}")
    return v


def _short(x) -> str:
    s = repr(x)
    return s if len(s) <= 40 else s[:37] + "..."


def _numbers(where: str, x, length: int | None = None) -> list[float]:
    if not isinstance(x, list):
        raise KindError(f"{where}: expected an array of numbers, got {_tname(x)} {_short(x)}")
    if length is not None and len(x) != length:
        raise ShapeError(f"{where}: expected {length} numbers, got {len(x)}")
    return [_num(f"{where}[{i}]", v) for i, v in enumerate(x)]


def _matrix(where: str, x, cols: int | None = None, rows: int | None = None, max_rows: int = MAX_COLUMNS):
    if not isinstance(x, list) or not x:
        raise KindError(f"{where}: expected an array of rows, got {_tname(x)} {_short(x)}")
    if rows is not None and len(x) != rows:
        raise ShapeError(f"{where}: expected {rows} rows, got {len(x)}")
    if len(x) > max_rows:
        raise InputError(f"{where}: too many rows ({len(x)}; at most {max_rows})")
    out = [_numbers(f"{where}[{i}]", r, cols) for i, r in enumerate(x)]
    return np.array(out, dtype=float)


def _string(where: str, x, choices=None, limit: int = MAX_NAME) -> str:
    if not isinstance(x, str):
        raise KindError(f"{where}: expected a string, got {_tname(x)} {_short(x)}")
    if choices is not None and x not in choices:
        raise InputError(f"{where}: expected one of {', '.join(repr(c) for c in choices)}, got {_short(x)}")
    if len(x) > limit:
        raise InputError(f"{where}: too long ({len(x)} characters; at most {limit})")
    if any(ord(c) < 32 and c not in "\n\t" for c in x):
        raise InputError(f"{where}: control characters are not allowed")
    return x


def _pose(where: str, x) -> np.ndarray:
    """A 4×4 rigid motion [[R, p], [0, 0, 0, 1]] with R orthonormal (to 1e-6)."""
    T = _matrix(where, x, 4, 4)
    if np.abs(T[3] - [0, 0, 0, 1]).max() > 1e-12:
        raise InputError(f"{where}: the last row of a pose must be [0, 0, 0, 1]")
    R = T[:3, :3]
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
        raise InputError(f"{where}: the rotation block is not a rotation matrix (RᵀR = I, det R = 1, to 1e-6)")
    return T


def _unit_axis(where: str, x) -> np.ndarray:
    v = np.array(_numbers(where, x, 3))
    n = float(np.linalg.norm(v))
    if n == 0.0:
        raise InputError(f"{where}: expected a non-zero direction, got {x}")
    return v / n


def _check_depth(x, limit: int = MAX_DEPTH) -> None:
    stack = [(x, 0)]
    while stack:
        v, d = stack.pop()
        if d > limit:
            raise InputError(f"input nested deeper than {limit} levels")
        if isinstance(v, dict):
            stack.extend((w, d + 1) for w in v.values())
        elif isinstance(v, list):
            stack.extend((w, d + 1) for w in v)


# --------------------------------------------------------------------------- parsing


def _read_text(path: Path) -> str:
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise InputError(f"{path}: file too large ({size} bytes; at most {MAX_BYTES})")
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if len(data) > MAX_BYTES:
        raise InputError(f"{path}: file too large (at most {MAX_BYTES} bytes)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None


def _json_int(s: str):
    if len(s.lstrip("-")) > MAX_DIGITS:
        raise InputError(f"number too large (more than {MAX_DIGITS} digits): {s[:20]}...")
    return int(s)


def _json_const(s: str):
    raise InputError(f"expected finite numbers, got {s}")


def parse_text(text: str, fmt: str, where: str = "input"):
    """Parse JSON or TOML text into plain data with the size and nesting limits applied."""
    if len(text) > MAX_BYTES:
        raise InputError(f"{where}: too large (at most {MAX_BYTES} characters)")
    try:
        if fmt == "toml":
            data = tomllib.loads(text)
        else:
            data = json.loads(text, parse_int=_json_int, parse_constant=_json_const)
    except RecursionError:
        raise InputError(f"{where}: nested too deeply (at most {MAX_DEPTH} levels)") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{where}: not valid TOML ({exc})") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{where}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    except ValueError as exc:  # e.g. an integer too long to convert
        raise InputError(f"{where}: {str(exc).splitlines()[0]}") from None
    _check_depth(data)
    return data


# --------------------------------------------------------------------------- a fixed Jacobian


@dataclass(eq=False)
class FixedJacobian:
    """A Jacobian given as numbers (a JSON file): no configuration, nothing known about its generic ranks.

    Implements the :class:`~screwsym.mechanisms.base.Mechanism` protocol: ``jacobian()``
    takes no configuration, and ``generic_ranks()`` is the full-rank expectation
    ``(min(n, 3), min(n, 6) − min(n, 3))``.
    """

    name: str
    J: Dual
    description: str = ""

    @property
    def n_inputs(self) -> int:
        return self.J.shape[-1]

    @property
    def n_passive(self) -> int:
        return 0

    @property
    def default_configuration(self) -> tuple:
        return ()

    def jacobian(self, config=None, passive=None, kind: str = "float") -> Dual:
        if config is not None and len(config):
            raise InputError(f"config: {self.name} is a Jacobian file; it has no configuration")
        if passive is not None:
            raise InputError(f"passive: {self.name} is a Jacobian file; it has no passive joints")
        return self.J if kind == "float" else self.J.to(kind)

    def reference_scale(self, config=None, passive=None) -> tuple[float, float]:
        return float(np.abs(self.J.re).max()), float(np.abs(self.J.du).max())

    def generic_ranks(self, **_) -> tuple[int, int]:
        return full_rank_expectation(self.n_inputs)


def jacobian_from_json(data) -> np.ndarray:
    """The 6×n array [ω; v] of a JSON document ``{"jacobian": [[...] × 6], "layout": ...}``."""
    if not isinstance(data, dict) or "jacobian" not in data:
        raise InputError('JSON input: expected an object with key "jacobian" (6 rows [ω; v] of n numbers)')
    _keys("JSON input", data, ("jacobian", "layout", "name", "description"))
    rows = data["jacobian"]
    layout = _string("layout", data.get("layout", "omega_v"), LAYOUTS)
    if not isinstance(rows, list) or len(rows) != 6:
        raise InputError(
            "jacobian: expected 6 rows (ωx, ωy, ωz, vx, vy, vz), got "
            + (str(len(rows)) if isinstance(rows, list) else _tname(rows))
        )
    for i, r in enumerate(rows):
        if not isinstance(r, list):
            raise InputError(f"jacobian[{i}]: expected a list of numbers, got {_tname(r)}")
        if len(r) > MAX_COLUMNS:
            raise InputError(f"jacobian[{i}]: too many columns ({len(r)}; at most {MAX_COLUMNS})")
        for j, v in enumerate(r):
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise KindError(f"jacobian[{i}][{j}]: expected a list of numbers, got {_tname(v)} {_short(v)}")
    parsed = [_numbers(f"jacobian[{i}]", r) for i, r in enumerate(rows)]
    n = len(parsed[0])
    if n == 0 or any(len(r) != n for r in parsed):
        raise InputError("jacobian: every row must have the same number n ≥ 1 of columns")
    J = np.array(parsed)
    return np.concatenate([J[3:], J[:3]]) if layout == "v_omega" else J


# --------------------------------------------------------------------------- serial chains

TOP_KEYS = ("name", "description", "configuration", "joint", "dh", "screws", "platform", "leg", "parameters")


def _name(data, default: str) -> str:
    return _string("name", data["name"]) if "name" in data else default


def _description(data, default: str) -> str:
    return _string("description", data["description"], limit=20 * MAX_NAME) if "description" in data else default


def _configuration(data, n: int, default=None):
    if "configuration" not in data:
        return default
    q = data["configuration"]
    if not isinstance(q, list):
        raise KindError(f"configuration: expected an array of {n} numbers, got {_tname(q)} {_short(q)}")
    if len(q) != n:
        raise ShapeError(f"configuration: expected {n} values (one per joint), got {len(q)}")
    return tuple(_numbers("configuration", q, n))


def _count(where: str, n: int) -> None:
    if n > MAX_COLUMNS:
        raise InputError(f"{where}: too many joints ({n}; at most {MAX_COLUMNS})")


def _joint_tables(data, name, description) -> SerialChain:
    joints = data["joint"]
    if not isinstance(joints, list) or not joints:
        raise InputError("joint: expected one or more [[joint]] tables")
    _count("joint", len(joints))
    rows = []
    for i, j in enumerate(joints):
        where = f"joint[{i}]"
        if not isinstance(j, dict):
            raise KindError(f"{where}: expected a table, got {_tname(j)}")
        t = j.get("type")
        if not isinstance(t, str) or t not in JOINT_TYPES:
            raise InputError(f"{where}.type: unknown joint type {_short(t)}; expected one of {', '.join(JOINT_TYPES)}")
        allowed = {
            "revolute": ("type", "axis", "point", "name"),
            "prismatic": ("type", "axis", "point", "name"),
            "helical": ("type", "axis", "point", "pitch", "name"),
        }[t]
        if t == "revolute" and "pitch" in j:
            raise InputError(f'{where}: a revolute joint has no pitch (use type = "helical")')
        req = ("axis",) + (("point",) if t != "prismatic" else ()) + (("pitch",) if t == "helical" else ())
        _keys(where, j, allowed, req)
        if "name" in j:
            _string(f"{where}.name", j["name"])
        w = _unit_axis(f"{where}.axis", j["axis"])
        if "point" in j:
            p = np.array(_numbers(f"{where}.point", j["point"], 3))
        if t == "prismatic":
            rows.append(np.concatenate([np.zeros(3), w]))
            continue
        h = _num(f"{where}.pitch", j["pitch"]) if t == "helical" else 0.0
        rows.append(np.concatenate([w, np.cross(p, w) + h * w]))
    n = len(rows)
    q = _configuration(data, n, (0.0,) * n)
    return SerialChain(name=name, home_screws=np.array(rows), default_configuration=q, description=description)


def _dh_table(data, name, description) -> SerialChain:
    from .jacobians import DH_CONVENTIONS

    dh = data["dh"]
    _keys("dh", dh, ("rows", "joint_types", "convention", "units"), ("rows",))
    if isinstance(dh["rows"], list):
        for i, r in enumerate(dh["rows"]):
            if isinstance(r, list) and len(r) != 4:
                raise ShapeError(f"dh.rows[{i}]: expected 4 columns (a, alpha, d, theta), got {len(r)}")
    tab = _matrix("dh.rows", dh["rows"], 4)
    _count("dh.rows", len(tab))
    n = len(tab)
    types = _string("dh.joint_types", dh.get("joint_types", "R" * n)).upper()
    if len(types) != n or set(types) - set("RP"):
        raise InputError(
            f"dh.joint_types: expected one letter R (revolute) or P (prismatic) per row ({n} rows), "
            f"got {dh.get('joint_types')!r}"
        )
    convention = _string("dh.convention", dh.get("convention", "standard"), DH_CONVENTIONS)
    units = _string("dh.units", dh.get("units", "rad"), ("rad", "deg"))
    if "configuration" not in data:
        raise InputError("configuration: a DH chain needs its joint values (configuration = [...])")
    q = np.array(_configuration(data, n))
    if units == "deg":
        tab[:, 1] = np.deg2rad(tab[:, 1])
        tab[:, 3] = np.deg2rad(tab[:, 3])
        q = np.where(np.array([c == "R" for c in types]), np.deg2rad(q), q)
    return SerialChain(
        name=name,
        dh=tab,
        joint_types=types,
        default_configuration=tuple(float(x) for x in q),
        description=description,
        dh_convention=convention,
    )


def adjoint_of_pose(T: np.ndarray) -> np.ndarray:
    """The 6×6 adjoint ``[[R, 0], [[p] R, R]]`` of a pose, acting on twists ``[ω; v]``."""
    R, p = T[:3, :3], T[:3, 3]
    P = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    A = np.zeros((6, 6))
    A[:3, :3] = R
    A[3:, 3:] = R
    A[3:, :3] = P @ R
    return A


def _screw_list(data, name, description) -> SerialChain:
    sc = data["screws"]
    if not isinstance(sc, dict):
        raise KindError(f"screws: expected a table, got {_tname(sc)}")
    frame = _string("screws.frame", sc.get("frame", "space"), ("space", "body"))
    body = frame == "body"
    _keys("screws", sc, ("frame", "S", "M") if body else ("frame", "S"), ("S", "M") if body else ("S",))
    S = _matrix("screws.S", sc["S"], 6)
    _count("screws.S", len(S))
    for i, s in enumerate(S):
        if not np.any(s):
            raise InputError(f"screws.S[{i}]: an all-zero screw")
    if frame == "body":
        S = (adjoint_of_pose(_pose("screws.M", sc["M"])) @ S.T).T
    n = len(S)
    q = _configuration(data, n, (0.0,) * n)
    return SerialChain(name=name, home_screws=S, default_configuration=q, description=description)


# --------------------------------------------------------------------------- closed loops


def _legs(data, name, description):
    from .mechanisms.legs import LegMechanism, joint, spherical

    legs_data = data["leg"]
    if not isinstance(legs_data, list) or len(legs_data) < 2:
        raise InputError("leg: a closed loop needs two or more [[leg]] tables")
    M = np.eye(4)
    if "platform" in data:
        _keys("platform", data["platform"], ("home", "name"))
        if "home" in data["platform"]:
            M = _pose("platform.home", data["platform"]["home"])
    legs, total = [], 0
    for i, leg in enumerate(legs_data):
        _keys(f"leg[{i}]", leg, ("joints", "name"), ("joints",))
        lname = _string(f"leg[{i}].name", leg["name"]) if "name" in leg else f"leg{i + 1}"
        js = leg["joints"]
        if not isinstance(js, list) or not js:
            raise InputError(f"leg[{i}].joints: expected an array of joint tables")
        out = []
        for k, j in enumerate(js):
            where = f"leg[{i}].joints[{k}]"
            if not isinstance(j, dict):
                raise KindError(f"{where}: expected a table, got {_tname(j)}")
            t = j.get("type")
            if not isinstance(t, str) or t not in LEG_JOINT_TYPES:
                raise InputError(
                    f"{where}.type: unknown joint type {_short(t)}; expected one of {', '.join(LEG_JOINT_TYPES)}"
                )
            label = _string(f"{where}.name", j["name"]) if "name" in j else f"{lname}.{t[0]}{k + 1}"
            if t == "spherical":
                _keys(where, j, ("type", "point", "name"), ("point",))
                out += spherical(_numbers(f"{where}.point", j["point"], 3), label + ".")
                continue
            if t == "revolute" and "pitch" in j:
                raise InputError(f'{where}: a revolute joint has no pitch (use type = "helical")')
            base = ("type", "axis", "point", "home", "actuated", "name")
            allowed = base + (("pitch",) if t == "helical" else ())
            req = ("axis",) + (("point",) if t != "prismatic" else ()) + (("pitch",) if t == "helical" else ())
            _keys(where, j, allowed, req)
            act = j.get("actuated", False)
            if not isinstance(act, bool):
                raise KindError(f"{where}.actuated: expected true or false, got {_tname(act)} {_short(act)}")
            point = _numbers(f"{where}.point", j["point"], 3) if "point" in j else None
            out.append(
                joint(
                    t,
                    _unit_axis(f"{where}.axis", j["axis"]),
                    point,
                    pitch=_num(f"{where}.pitch", j["pitch"]) if t == "helical" else 0.0,
                    home=_num(f"{where}.home", j["home"]) if "home" in j else 0.0,
                    actuated=act,
                    label=label,
                )
            )
        total += len(out)
        _count("leg", total)
        legs.append(out)
    n_act = sum(j.actuated for leg in legs for j in leg)
    q = _configuration(data, n_act, ())
    return LegMechanism(name, legs, platform_home=M, default_actuated=q or (), description=description)


# --------------------------------------------------------------------------- URDF


def _urdf(path: Path, text: str, tip: str | None, base: str | None) -> SerialChain:
    try:
        import yourdfpy
        from lxml import etree
    except ImportError:  # pragma: no cover - a dependency
        raise InputError("URDF input needs the yourdfpy package (pip install yourdfpy)") from None
    if re.search(r"<!\s*(DOCTYPE|ENTITY)", text, re.IGNORECASE):
        raise InputError(f"{path}: DOCTYPE and ENTITY declarations are not accepted in URDF input")
    parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=False, remove_blank_text=True)
    try:
        root = etree.fromstring(text.encode("utf-8"), parser=parser)
        etree.strip_tags(root, etree.Comment)
        robot = yourdfpy.URDF(
            robot=yourdfpy.URDF._parse_robot(xml_element=root), build_scene_graph=False, load_meshes=False
        )
    except etree.XMLSyntaxError as exc:
        raise InputError(f"{path}: not valid XML ({str(exc).splitlines()[0]})") from None
    except (ValueError, TypeError, AttributeError, KeyError) as exc:
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"{path}: not a valid URDF ({why})") from None
    joints = list(robot.robot.joints)
    links = [link.name for link in robot.robot.links]
    by_child = {}
    for jt in joints:
        if jt.child in by_child:
            raise InputError(f"{path}: link {jt.child!r} has two parent joints (a URDF is a tree)")
        by_child[jt.child] = jt
    parents = {jt.parent for jt in joints}
    roots = [lk for lk in links if lk not in by_child]
    leaves = [lk for lk in links if lk not in parents]
    for opt, v in (("--base", base), ("--tip", tip)):
        if v is not None and v not in links:
            raise InputError(f"{opt}: no link {v!r} in {path.name}; links: {', '.join(links)}")
    if base is None:
        if len(roots) != 1:
            raise InputError(f"{path}: expected one root link, found {roots}; give --base LINK")
        base = roots[0]
    if tip is None:
        if len(leaves) != 1:
            raise InputError(f"{path}: several leaf links ({', '.join(leaves)}); choose one with --tip LINK")
        tip = leaves[0]
    chain = []
    link = tip
    while link != base:
        if link not in by_child:
            raise InputError(f"--base: link {base!r} is not on the way from {tip!r} to the root")
        chain.append(by_child[link])
        link = by_child[link].parent
    chain.reverse()
    T = np.eye(4)
    rows = []
    for jt in chain:
        where = f"joint {jt.name!r}"
        O = np.asarray(jt.origin if jt.origin is not None else np.eye(4), dtype=float)
        if not np.isfinite(O).all():
            raise InputError(f"{where}: non-finite origin")
        T = T @ O
        if jt.type == "fixed":
            continue
        if jt.mimic is not None:
            raise InputError(f"{where}: mimic joints are not supported")
        if jt.type not in ("revolute", "continuous", "prismatic"):
            raise InputError(
                f"{where}: joint type {jt.type!r} is not supported (revolute, continuous, prismatic, fixed)"
            )
        axis = np.asarray(jt.axis if jt.axis is not None else [1.0, 0, 0], dtype=float)
        if not np.isfinite(axis).all() or not np.linalg.norm(axis) > 0:
            raise InputError(f"{where}: expected a finite non-zero axis, got {axis.tolist()}")
        w = T[:3, :3] @ (axis / np.linalg.norm(axis))
        p = T[:3, 3]
        rows.append(np.concatenate([np.zeros(3), w]) if jt.type == "prismatic" else np.concatenate([w, np.cross(p, w)]))
    if not rows:
        raise InputError(f"{path}: no movable joint between {base!r} and {tip!r}")
    _count(path.name, len(rows))
    n = len(rows)
    return SerialChain(
        name=robot.robot.name or path.stem,
        home_screws=np.array(rows),
        default_configuration=(0.0,) * n,
        description=f"From {path.name}: {base} to {tip} ({', '.join(jt.name for jt in chain if jt.type != 'fixed')}).",
    )


# --------------------------------------------------------------------------- entry points


def mechanism_from_data(data, name: str = "mechanism", source: str = "input"):
    """A mechanism from parsed JSON/TOML data (see the module docstring for the formats)."""
    if not isinstance(data, dict):
        raise KindError(f"{source}: expected a table/object at the top level, got {_tname(data)}")
    if "jacobian" in data:
        J = jacobian_from_json(data)
        nm = _name(data, name)
        return FixedJacobian(nm, Dual(J[:3], J[3:]), _description(data, f"A Jacobian from {source}."))
    _keys(source, data, TOP_KEYS)
    if "parameters" in data:
        raise InputError("parameters: named parameters are not supported yet; write the numbers in place of the names")
    kinds = [k for k in ("joint", "dh", "screws", "leg") if k in data]
    if len(kinds) != 1:
        raise InputError(
            f'{source}: expected exactly one of [[joint]], [dh], [screws], [[leg]] (or a JSON "jacobian"), '
            f"got {', '.join(kinds) if kinds else 'none'}"
        )
    if "platform" in data and kinds != ["leg"]:
        raise InputError("platform: a [platform] table belongs to a closed loop of [[leg]] tables")
    nm = _name(data, name)
    desc = _description(data, f"From {source}.")
    return {"joint": _joint_tables, "dh": _dh_table, "screws": _screw_list, "leg": _legs}[kinds[0]](data, nm, desc)


def load_mechanism(path, *, tip: str | None = None, base: str | None = None):
    """The mechanism a file describes (``.json``, ``.toml`` or ``.urdf``, by suffix).

    Args:
        path: the file.
        tip, base: for a URDF, the links the chain runs between (default: its one leaf and
            its root).

    Raises:
        InputError, KindError, ShapeError: the file cannot be read or is not a valid
            mechanism file; the message names the key and what was expected.
    """
    p = Path(path)
    text = _read_text(p)
    suffix = p.suffix.lower()
    if suffix == ".urdf":
        return _urdf(p, text, tip, base)
    if tip is not None or base is not None:
        raise InputError("--tip/--base: only for a URDF file")
    data = parse_text(text, "toml" if suffix == ".toml" else "json", str(p))
    return mechanism_from_data(data, p.stem, p.name)


def load_jacobian(path: str):
    """``(J, name)``: the Jacobian a file describes at its own configuration."""
    m = load_mechanism(path)
    return m.jacobian(), m.name


def jacobian_from_toml(data: dict):
    """The dual Jacobian of a mechanism described by parsed TOML data, at its configuration."""
    return mechanism_from_data(data).jacobian()
