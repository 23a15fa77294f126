"""Principal twists: the ω-basis, the h-basis (Ball's principal screws) and DOF partitioning.

:func:`analyze` takes a dual Jacobian and returns an :class:`Analysis`:

* ``omega_basis`` — the dual eigenpairs of ``ĝ = ĴᵀĴ`` (MATH.md section 3), one
  :class:`OmegaMode` per joint: dual eigenvalue ``λ + ε λ0``, magnitude ``√λ``, pitch
  ``λ0/(2λ)``, unit joint rates ``θ`` and twist ``Ĵθ``, and its kind — ``"screw"``
  (finite pitch), ``"translation"`` (``Jωθ = 0``, canonical basis of MATH.md: eigenvectors of
  ``NᵀJvᵀJvN``) or ``"self-motion"`` (``Ĵθ = 0``). Eigenvalues decrease; a repeated
  eigenvalue gets an orthonormal basis of its eigenspace diagonalising ``g0`` there (the
  dual parts are then the eigenvalues of ``Eᵀg0E``), and ``repeated`` is set.
* ``h_basis`` — the stationary pitches of ``θᵀg0θ / (2θᵀgθ)`` (``g0θ = 2h gθ``), one
  :class:`PrincipalScrew` per joint. Finite screws (decreasing pitch) have unit joint
  rates ``|θ| = 1``, as in the paper's table (so ``|ω|`` varies from screw to screw).
  When ``g`` is singular the pencil has infinite eigenvalues: they are reported exactly
  as ``-inf``/``+inf`` pairs whose twist is the limiting pure translation ``εJvNx``
  (``x`` an eigenvector of ``BᵀgR⁻¹B``, ``B`` the coupling of the translations to the
  screws), and translations that do not couple at all get pitch ``+inf`` alone
  (MATH.md section 4). Never a large float.
* ``partition`` — the number of finite-pitch, pure-translation and self-motion DOF.

Three modes from the same code: float (NumPy), mpmath (``dps`` digits) and exact SymPy.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import mpmath
import numpy as np
import sympy

from .dual import Dual, to_kind
from .errors import InputError
from .jacobians import from_array
from .linalg import backend_for

__all__ = ["analyze", "Analysis", "OmegaMode", "PrincipalScrew", "Partition", "format_number"]


@dataclass(frozen=True)
class OmegaMode:
    """One principal twist of the ω-basis.

    Attributes:
        eigenvalue: ``(λ, λ0)``, the real and dual parts of the dual eigenvalue.
        magnitude: ``√λ = |ω|`` (for a translation, ``|v|``).
        pitch: ``λ0/(2λ)``; ``inf`` for a translation or self-motion.
        joint_rates: the unit real eigenvector θ of g.
        twist: ``Ĵθ`` as a :class:`Dual` 3-vector (ω + ε v).
        kind: ``"screw"``, ``"translation"`` or ``"self-motion"``.
        repeated: the eigenvalue is repeated (θ is one of a chosen eigenspace basis).
    """

    eigenvalue: tuple
    magnitude: object
    pitch: object
    joint_rates: np.ndarray
    twist: Dual
    kind: str
    repeated: bool = False


@dataclass(frozen=True)
class PrincipalScrew:
    """One principal screw of the h-basis.

    Attributes:
        pitch: the principal pitch; ``±inf`` for the infinite-pitch part.
        joint_rates: θ, a unit vector (for an infinite pitch, the limiting direction).
        twist: ``Ĵθ``; for infinite pitch, the limiting pure translation ``0 + ε v``.
        direction: unit axis direction (of ``v`` for infinite pitch).
        point: the axis point closest to the origin (``None`` for infinite pitch).
    """

    pitch: object
    joint_rates: np.ndarray
    twist: Dual
    direction: np.ndarray
    point: np.ndarray | None


@dataclass(frozen=True)
class Partition:
    """DOF partitioning (paper section 3.1)."""

    screw: int
    translation: int
    self_motion: int = 0


@dataclass(frozen=True)
class Analysis:
    """Everything :func:`analyze` finds for one configuration (see the module docstring)."""

    kind: str
    jacobian: Dual
    metric: Dual
    omega_basis: tuple[OmegaMode, ...]
    h_basis: tuple[PrincipalScrew, ...]
    partition: Partition
    center: np.ndarray | None = None
    repeated: bool = False
    name: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def eigenvalues(self) -> list[tuple]:
        return [m.eigenvalue for m in self.omega_basis]

    @property
    def pitches(self) -> list:
        return [m.pitch for m in self.omega_basis]

    @property
    def h_pitches(self) -> list:
        return [s.pitch for s in self.h_basis]

    def to_dict(self) -> dict:
        """The stable JSON interface (numbers as floats, infinite pitch as ``"inf"``/``"-inf"``)."""

        def num(x):
            return _json_number(x)

        def vec(v):
            return [num(x) for x in np.asarray(v, dtype=object).reshape(-1)]

        def tw(V):
            return vec(V.re) + vec(V.du)

        return {
            "name": self.name,
            "kind": self.kind,
            "omega_basis": [
                {
                    "eigenvalue": [num(m.eigenvalue[0]), num(m.eigenvalue[1])],
                    "magnitude": num(m.magnitude),
                    "pitch": num(m.pitch),
                    "twist": tw(m.twist),
                    "joint_rates": vec(m.joint_rates),
                    "kind": m.kind,
                    "repeated": m.repeated,
                }
                for m in self.omega_basis
            ],
            "h_basis": [
                {
                    "pitch": num(s.pitch),
                    "twist": tw(s.twist),
                    "joint_rates": vec(s.joint_rates),
                    "direction": vec(s.direction),
                    "point": None if s.point is None else vec(s.point),
                }
                for s in self.h_basis
            ],
            "h_basis_center": None if self.center is None else vec(self.center),
            "partition": {
                "screw": self.partition.screw,
                "translation": self.partition.translation,
                "self_motion": self.partition.self_motion,
            },
            "repeated_eigenvalues": self.repeated,
            **self.extra,
        }

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    def table(self, digits: int = 6) -> str:
        """A readable table in the paper's layout."""
        f = lambda x: format_number(x, digits)  # noqa: E731

        def tw(V):
            a = ", ".join(f(x) for x in np.asarray(V.re, dtype=object))
            b = ", ".join(f(x) for x in np.asarray(V.du, dtype=object))
            return f"({a}) + ε({b})"

        lines = []
        if self.name:
            lines.append(f"# {self.name}")
        p = self.partition
        lines.append(
            f"partition: {p.screw} finite-pitch, {p.translation} pure-translation"
            + (f", {p.self_motion} self-motion" if p.self_motion else "")
            + (" (repeated eigenvalues)" if self.repeated else "")
        )
        lines.append("ω-basis")
        lines.append(f"  {'i':>2}  {'λ':>12}  {'λ0':>12}  {'pitch':>12}  kind         twist V = ω + ε v")
        for i, m in enumerate(self.omega_basis, 1):
            lines.append(
                f"  {i:>2}  {f(m.eigenvalue[0]):>12}  {f(m.eigenvalue[1]):>12}  {f(m.pitch):>12}  "
                f"{m.kind:<11}  {tw(m.twist)}"
            )
        lines.append("h-basis (Ball's principal screws)")
        lines.append(f"  {'i':>2}  {'pitch':>12}  twist")
        for i, s in enumerate(self.h_basis, 1):
            lines.append(f"  {i:>2}  {f(s.pitch):>12}  {tw(s.twist)}")
        if self.center is not None:
            lines.append("  axes meet at (" + ", ".join(f(x) for x in self.center) + ")")
        return "\n".join(lines)


def _is_inf(x) -> bool:
    if isinstance(x, sympy.Basic):
        return x in (sympy.oo, -sympy.oo)
    try:
        return math.isinf(float(x))
    except (TypeError, ValueError):
        return False


def _json_number(x):
    if _is_inf(x):
        return "inf" if float(x) > 0 else "-inf"
    if isinstance(x, sympy.Basic):
        return float(sympy.N(x, 20))
    return float(x)


def format_number(x, digits: int = 6) -> str:
    """A number for tables: ``∞``/``-∞`` for infinite pitch, else ``digits`` significant digits."""
    if _is_inf(x):
        return "inf" if float(x) > 0 else "-inf"
    v = float(sympy.N(x, 20)) if isinstance(x, sympy.Basic) else float(x)
    if v == 0 or abs(v) < 10.0 ** (-digits - 3):
        return "0"
    return f"{v:.{digits}g}"


# --------------------------------------------------------------------------- the analysis


def _coerce_jacobian(J, kind: str | None, dps: int | None):
    if hasattr(J, "jacobian") and not isinstance(J, Dual | np.ndarray | list | tuple):
        raise InputError("J: give a mechanism's Jacobian (mechanism.jacobian(config)), not the mechanism")
    Jd = from_array(J)
    k = kind or Jd.kind
    if k not in ("float", "mpmath", "sympy"):
        raise InputError(f"kind: expected 'float', 'mpmath' or 'sympy', got {kind!r}")
    if Jd.kind != k:
        if k == "mpmath":
            with mpmath.workdps(dps or mpmath.mp.dps):
                Jd = to_kind(Jd, "mpmath")
        else:
            Jd = to_kind(Jd, k)
    # every column must move the end effector or be a self-motion of a redundant chain;
    # an all-zero column of a Jacobian is a modelling error we report
    for j in range(Jd.shape[-1]):
        col = np.concatenate(
            [np.asarray(Jd.re[..., j], dtype=object).reshape(-1), np.asarray(Jd.du[..., j], dtype=object).reshape(-1)]
        )
        if all((sympy.simplify(x) == 0) if isinstance(x, sympy.Basic) else (x == 0) for x in col):
            raise InputError(f"J: column {j} is all zero (joint {j + 1} produces no twist)")
    return Jd, k


def analyze(J, *, kind: str | None = None, dps: int = 50, rtol=None, name: str = "", scale=None):
    """Principal twists of a dual Jacobian in the ω-basis and the h-basis.

    Args:
        J: a ``(..., 6, n)`` array with rows [ω; v], or a dual ``(..., 3, n)`` Jacobian
            (e.g. from :func:`screwsym.jacobians.poe_jacobian` or a mechanism's
            ``jacobian``). Leading axes are analysed one configuration at a time and
            returned as a NumPy object array of :class:`Analysis`.
        kind: ``"float"``, ``"mpmath"`` or ``"sympy"``; default: the kind of ``J``
            (rational/symbolic input is exact).
        dps: decimal digits for ``kind="mpmath"``.
        rtol: relative tolerance for rank and repeated-eigenvalue decisions (float:
            1e-10 of ``max|g|``; mpmath: 10^(10−dps); exact mode needs none).
        name: a label for tables and JSON.
        scale: ``(g_scale, jv_scale)``, reference magnitudes for the rank decisions (of g
            and of Jv); default ``max|g|`` and ``max|Jv|`` of the input. A closed loop whose
            Ĵ cancels to ~0 needs the magnitude of the terms of eq. (16) here
            (:func:`screwsym.singularities.reference_scale`).

    Raises:
        ShapeError: J is not (..., 6, n). InputError: non-finite entries, an all-zero column.
    """
    Jd, k = _coerce_jacobian(J, kind, dps)
    if Jd.ndim > 2:
        out = np.empty(Jd.shape[:-2], dtype=object)
        for idx in np.ndindex(Jd.shape[:-2]):
            out[idx] = analyze(Jd[idx], kind=k, dps=dps, rtol=rtol, name=name, scale=scale)
        return out
    if k == "mpmath":
        with mpmath.workdps(dps):
            return _analyze_one(Jd, k, rtol, name, scale)
    return _analyze_one(Jd, k, rtol, name, scale)


def _analyze_one(J: Dual, kind: str, rtol, name: str, ref=None) -> Analysis:
    be = backend_for(kind, rtol)
    Jw = be.asarray(J.re)
    Jv = be.asarray(J.du)
    g = Jw.T @ Jw
    g0 = Jw.T @ Jv + Jv.T @ Jw
    scale = be.scale(g) if ref is None else ref[0]
    w, Q = be.eigh(g)
    groups = be.clusters(w, scale)

    modes: list[OmegaMode] = []
    screw_thetas, screw_lams = [], []
    null_basis = None
    repeated_any = False
    jv_scale = be.scale(Jv) if ref is None else ref[1]
    for grp in groups:
        lam = w[grp[0]]
        E = Q[:, grp]
        zero = be.is_zero(lam, scale)
        if zero:
            null_basis = E
            # canonical translation basis: eigenvectors of NᵀJvᵀJvN
            if len(grp) > 1:
                M = (Jv @ E).T @ (Jv @ E)
                _, Y = be.eigh(M)
                E = E @ Y
            for j in range(E.shape[1]):
                th = be.canonical_sign(E[:, j])
                v = Jv @ th
                # |Jv θ| itself, not √(eigenvalue of NᵀJvᵀJvN): the Gram matrix squares the
                # magnitudes, and its √ is only accurate to √ε·|Jv|, above the tolerance
                vn = be.sqrt(sum(x * x for x in v))
                is_self = be.is_zero(vn, jv_scale)
                zero3 = np.array([0 * x for x in v], dtype=object if be.kind != "float" else float)
                zero_val = 0 * lam
                modes.append(
                    OmegaMode(
                        eigenvalue=(zero_val, zero_val),
                        magnitude=zero_val if is_self else vn,
                        pitch=be.inf,
                        joint_rates=th,
                        twist=Dual(zero3, zero3 if is_self else v, _checked=True),
                        kind="self-motion" if is_self else "translation",
                        repeated=len(grp) > 1,
                    )
                )
            continue
        if len(grp) > 1:
            repeated_any = True
            _, Y = be.eigh(E.T @ g0 @ E)  # dual parts of a repeated root: eigenvalues of Eᵀg0E
            E = E @ Y
        for j in range(E.shape[1]):
            th = be.canonical_sign(E[:, j])
            lam0 = th @ g0 @ th if be.kind != "sympy" else sympy.simplify(th @ g0 @ th)
            V = Dual(Jw @ th, Jv @ th, _checked=True)
            pitch = lam0 / (2 * lam)
            if be.kind == "sympy":
                pitch = sympy.simplify(pitch)
            modes.append(
                OmegaMode(
                    eigenvalue=(lam, lam0),
                    magnitude=be.sqrt(lam),
                    pitch=pitch,
                    joint_rates=th,
                    twist=V,
                    kind="screw",
                    repeated=len(grp) > 1,
                )
            )
            screw_thetas.append(th)
            screw_lams.append(lam)

    part = Partition(
        screw=sum(m.kind == "screw" for m in modes),
        translation=sum(m.kind == "translation" for m in modes),
        self_motion=sum(m.kind == "self-motion" for m in modes),
    )
    h_basis, center = _h_basis(be, Jw, Jv, g, g0, screw_thetas, screw_lams, null_basis)
    return Analysis(
        kind=kind,
        jacobian=J,
        metric=Dual(g, g0, _checked=True),
        omega_basis=tuple(modes),
        h_basis=tuple(h_basis),
        partition=part,
        center=center,
        repeated=repeated_any,
        name=name,
    )


def _h_basis(be, Jw, Jv, g, g0, screw_thetas, screw_lams, N):
    """Ball's principal screws from the pencil (g0, 2g), with the infinite part exact."""
    r = len(screw_thetas)
    out: list[PrincipalScrew] = []
    if r:
        Qr = np.array(screw_thetas, dtype=object if be.kind != "float" else float).T  # n × r, gQr = Qr diag(λ)
        gR = Qr.T @ g @ Qr
        A = Qr.T @ g0 @ Qr
    m = 0 if N is None else N.shape[1]
    if m:
        B = Qr.T @ g0 @ N if r else np.zeros((0, m))
    if r:
        if m:
            Z = be.nullspace(B.T, be.scale(g0))  # r × (r − rank B)
        else:
            Z = be.asarray(np.eye(r))
        if Z.shape[1]:
            mu, Y = be.geneig(Z.T @ A @ Z, Z.T @ gR @ Z)
            X1 = Z @ Y
            for j in range(X1.shape[1]):
                x1 = X1[:, j]
                h = mu[j] / 2
                if m:
                    rhs = (2 * h) * (gR @ x1) - A @ x1
                    x2 = be.solve_lstsq(B, rhs[:, None])[:, 0]
                    th = Qr @ x1 + N @ x2
                else:
                    th = Qr @ x1
                th = be.canonical_sign(be.normalize(th))
                V = Dual(Jw @ th, Jv @ th, _checked=True)
                wn = be.sqrt(sum(x * x for x in V.re))
                d = np.array([x / wn for x in V.re], dtype=object)
                ww = sum(x * x for x in V.re)
                c = (
                    np.array(
                        [
                            V.re[1] * V.du[2] - V.re[2] * V.du[1],
                            V.re[2] * V.du[0] - V.re[0] * V.du[2],
                            V.re[0] * V.du[1] - V.re[1] * V.du[0],
                        ],
                        dtype=object,
                    )
                    / ww
                )
                if be.kind == "sympy":
                    h = sympy.simplify(h)
                    d = np.array([sympy.simplify(x) for x in d], dtype=object)
                    c = np.array([sympy.simplify(x) for x in c], dtype=object)
                out.append(PrincipalScrew(pitch=h, joint_rates=th, twist=V, direction=_f(be, d), point=_f(be, c)))
    if m:
        # limiting directions of the infinite eigenvalues: eigenvectors of Bᵀ gR⁻¹ B
        if r:
            gRi = np.array(
                [[1 / screw_lams[i] if i == j else 0 * screw_lams[i] for j in range(r)] for i in range(r)],
                dtype=object if be.kind != "float" else float,
            )
            C = B.T @ gRi @ B
        else:
            C = be.asarray(np.zeros((m, m)))
        cw, CY = be.eigh(C) if m > 1 else (np.array([C[0, 0]], dtype=object), be.asarray(np.eye(1)))
        cscale = be.scale(C)
        cref = max(abs(be.to_float(x)) for x in cw) if len(cw) else 0
        for j in range(m):
            x = N @ CY[:, j]
            x = be.canonical_sign(x)
            v = Jv @ x
            zero3 = np.array([0 * t for t in v], dtype=object if be.kind != "float" else float)
            V = Dual(zero3, v, _checked=True)
            vn = be.sqrt(sum(t * t for t in v))
            if be.to_float(vn) == 0:
                d = zero3
            else:
                d = np.array([t / vn for t in v], dtype=object)
                if be.kind == "sympy":
                    d = np.array([sympy.simplify(t) for t in d], dtype=object)
            coupled = not be.is_zero(cw[j], cscale)
            if be.kind == "float" and cref == 0:
                coupled = False
            if coupled:
                out.append(PrincipalScrew(pitch=-be.inf, joint_rates=x, twist=V, direction=_f(be, d), point=None))
                out.append(PrincipalScrew(pitch=be.inf, joint_rates=x, twist=V, direction=_f(be, d), point=None))
            else:
                out.append(PrincipalScrew(pitch=be.inf, joint_rates=x, twist=V, direction=_f(be, d), point=None))
    # order: finite decreasing pitch, then -inf/+inf, then +inf alone
    finite = [s for s in out if not _is_inf(s.pitch)]
    finite.sort(key=lambda s: -be.to_float(s.pitch))
    infinite = [s for s in out if _is_inf(s.pitch)]
    center = _common_point(be, finite)
    return finite + infinite, center


def _f(be, v):
    return np.asarray(v, dtype=float) if be.kind == "float" else np.asarray(v, dtype=object)


def _common_point(be, screws):
    """The point where the finite principal axes meet (least squares over the axes)."""
    if not screws:
        return None
    if len(screws) == 1:
        return screws[0].point
    # minimise Σ |(I − d dᵀ)(x − q)|²
    A = np.zeros((3, 3), dtype=object if be.kind != "float" else float)
    b = np.zeros(3, dtype=object if be.kind != "float" else float)
    for s in screws:
        d = s.direction
        P = np.array([[(1 if i == j else 0) - d[i] * d[j] for j in range(3)] for i in range(3)], dtype=A.dtype)
        A = A + P
        b = b + P @ s.point
    if len(screws) == 2:
        # two orthogonal lines meeting: the normal direction is free; pick the meeting point
        A = A + np.outer(
            _cross3(screws[0].direction, screws[1].direction), _cross3(screws[0].direction, screws[1].direction)
        ).astype(A.dtype)
        b = (
            b
            + np.outer(
                _cross3(screws[0].direction, screws[1].direction), _cross3(screws[0].direction, screws[1].direction)
            ).astype(A.dtype)
            @ screws[0].point
        )
    x = be.solve_lstsq(A, b[:, None])[:, 0]
    if be.kind == "sympy":
        x = np.array([sympy.simplify(t) for t in x], dtype=object)
    return _f(be, x)


def _cross3(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]], dtype=object)
