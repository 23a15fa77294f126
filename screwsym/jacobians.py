"""Dual Jacobians ``Ĵ = Jω + ε Jv`` of serial, parallel and hybrid manipulators, and ĝ = ĴᵀĴ.

A dual Jacobian is a :class:`~screwsym.dual.Dual` of shape ``(..., 3, n)``: column i is the
twist (as a dual 3-vector) produced by a unit rate of joint i. :func:`from_array` and
:func:`to_array` convert to and from the ``(..., 6, n)`` layout with rows [ω; v].

Serial chains: :func:`serial_jacobian` (joint screws at the current configuration),
:func:`poe_jacobian` (product of exponentials) and :func:`dh_jacobian` (standard
Denavit–Hartenberg). Closed loops: :class:`ClosedLoopMechanism` (paper appendix A, eq. 16).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import mpmath
import numpy as np
import sympy

from .dual import Dual, _call, coefficient_kind, cross
from .errors import (
    ConvergenceError,
    InputError,
    ShapeError,
    SingularConfigurationError,
    check_finite,
    check_shape,
)
from .screws import _has_symbolic, screw, twist
from .se3 import act, exp_twist, skew, vee

__all__ = [
    "from_array",
    "to_array",
    "metric",
    "serial_jacobian",
    "poe_jacobian",
    "dh_jacobian",
    "dh_forward",
    "revolute",
    "prismatic",
    "helical",
    "twist_from_point_velocities",
    "ClosedLoopMechanism",
    "PassiveSolution",
]


# --------------------------------------------------------------------------- layout


def from_array(J, name: str = "jacobian") -> Dual:
    """A dual Jacobian from a ``(..., 6, n)`` array with rows [ω; v].

    Raises:
        ShapeError: not of shape (..., 6, n) with n ≥ 1. InputError: non-finite entries.
    """
    if isinstance(J, Dual):
        if J.shape[-2:-1] != (3,):
            raise ShapeError(f"{name}: expected a dual Jacobian of shape (..., 3, n), got {J.shape}")
        return J
    a = np.array(J, dtype=object) if _has_symbolic(J) else np.asarray(J)
    if a.ndim < 2 or a.shape[-2] != 6 or a.shape[-1] < 1:
        raise ShapeError(f"{name}: expected shape (..., 6, n) with rows [ω; v] and n ≥ 1, got {a.shape}")
    if a.dtype.kind not in "fiuO":
        raise InputError(f"{name}: expected numbers, got dtype {a.dtype}")
    check_finite(name, a)
    return Dual(a[..., :3, :], a[..., 3:, :])


def to_array(J: Dual) -> np.ndarray:
    """The ``(..., 6, n)`` array [Jω; Jv] of a dual Jacobian."""
    return np.concatenate([J.re, J.du], axis=-2)


def metric(J) -> Dual:
    """The dual metric ``ĝ = ĴᵀĴ = g + ε g0`` with ``g = JωᵀJω``, ``g0 = JωᵀJv + JvᵀJω``."""
    J = from_array(J)
    return J.T @ J


# --------------------------------------------------------------------------- serial chains


def revolute(axis, point) -> Dual:
    """The joint screw of a revolute joint (pitch 0)."""
    return screw(axis, point, 0)


def helical(axis, point, pitch) -> Dual:
    """The joint screw of a helical joint of the given pitch."""
    return screw(axis, point, pitch)


def prismatic(axis) -> Dual:
    """The joint screw of a prismatic joint: ``0 + ε s`` with ``s`` the unit axis."""
    s = screw(axis, [0, 0, 0], 0).re
    return twist(0 * s, s)


def _stack_columns(cols: Sequence[Dual]) -> Dual:
    if not cols:
        raise ShapeError("screws: expected at least one joint screw")
    for i, c in enumerate(cols):
        if not isinstance(c, Dual) or c.shape[-1:] != (3,):
            raise ShapeError(f"screws[{i}]: expected a dual 3-vector (a joint screw)")
    kind = max((c.kind for c in cols), key=lambda k: {"float": 0, "mpmath": 1, "sympy": 2}[k])
    cols = [c.to(kind) for c in cols]
    return Dual(np.stack([c.re for c in cols], axis=-1), np.stack([c.du for c in cols], axis=-1))


def serial_jacobian(screws: Sequence[Dual]) -> Dual:
    """The dual Jacobian of a serial chain whose joint screws (current configuration) are given."""
    return _stack_columns(list(screws))


def _home_screws(home) -> list[Dual]:
    if isinstance(home, Dual):
        if home.shape[-2:-1] != (3,):
            raise ShapeError(f"home_screws: expected a dual (3, n) Jacobian, got {home.shape}")
        return [home[..., i] for i in range(home.shape[-1])]
    if isinstance(home, np.ndarray) or (isinstance(home, list | tuple) and home and not isinstance(home[0], Dual)):
        a = np.array(home, dtype=object) if _has_symbolic(home) else np.asarray(home)
        check_shape("home_screws", a, (None, 6))
        check_finite("home_screws", a)
        return [Dual(a[i, :3], a[i, 3:]) for i in range(a.shape[0])]
    return list(home)


def _joint_values(name: str, q, n: int):
    a = np.array(q, dtype=object) if _has_symbolic(q) else np.asarray(q)
    if a.ndim == 0 or a.shape[-1] != n:
        raise ShapeError(f"{name}: expected {n} joint values (shape (..., {n})), got shape {a.shape}")
    check_finite(name, a)
    if a.dtype != object:
        a = a.astype(float)
    return a


def poe_jacobian(home_screws, q) -> Dual:
    """The space dual Jacobian of a chain given by its home screws and joint values.

    Column i is ``Ad(e^{[S1]q1} ⋯ e^{[S(i−1)]q(i−1)}) S_i`` (Lynch & Park, eq. 5.11).

    Args:
        home_screws: a list of dual 3-vectors, an ``(n, 6)`` array of [ω; v] rows, or a
            dual ``(3, n)`` matrix of the screws at q = 0.
        q: joint values ``(..., n)`` (floats, mpmath or SymPy); leading axes are a batch.
    """
    S = _home_screws(home_screws)
    q = _joint_values("q", q, len(S))
    cols = [S[0] + 0 * Dual(np.zeros(q.shape[:-1] + (3,)))] if q.ndim > 1 else [S[0]]
    T = None
    for i in range(1, len(S)):
        E = exp_twist(S[i - 1], q[..., i - 1])
        T = E if T is None else T @ E
        cols.append(act(T, S[i]))
    return _stack_columns(cols)


def _dh_link(a, alpha, d, theta, kind: str) -> Dual:
    """Dual orthogonal matrix of Rz(θ) Tz(d) Tx(a) Rx(α) (standard DH)."""
    c, s = _call(kind, "cos", theta), _call(kind, "sin", theta)
    ca, sa = _call(kind, "cos", alpha), _call(kind, "sin", alpha)
    R = np.array([[c, -s * ca, s * sa], [s, c * ca, -c * sa], [0 * c, sa + 0 * c, ca + 0 * c]], dtype=object)
    p = np.array([a * c, a * s, d + 0 * c], dtype=object)
    if kind == "float":
        R, p = R.astype(float), p.astype(float)
    return Dual(R, skew(p) @ R, _checked=True)


def _dh_table(dh, joint_types: str):
    a = np.array(dh, dtype=object) if _has_symbolic(dh) else np.asarray(dh)
    if a.ndim != 2 or a.shape[1] != 4:
        raise ShapeError(f"dh: expected an (n, 4) table of rows (a, alpha, d, theta), got shape {a.shape}")
    check_finite("dh", a)
    if a.dtype != object:
        a = a.astype(float)
    if len(joint_types) != a.shape[0] or set(joint_types) - set("RP"):
        raise InputError(
            f"joint_types: expected one letter R (revolute) or P (prismatic) per DH row "
            f"({a.shape[0]} rows), got {joint_types!r}"
        )
    return a


def dh_forward(dh, q, joint_types: str | None = None) -> list[Dual]:
    """The frames ``T_0 = I, T_1, …, T_n`` of a standard DH chain at joint values ``q``.

    Args:
        dh: ``(n, 4)`` rows ``(a, alpha, d, theta)``: ``theta`` is the offset added to a
            revolute joint's value, ``d`` the offset added to a prismatic joint's value.
        q: ``n`` joint values.
        joint_types: a string of ``R``/``P``, one per row (default all revolute).
    """
    if joint_types is None:
        joint_types = "R" * (np.shape(dh)[0] if np.ndim(dh) == 2 else 0)
    tab = _dh_table(dh, joint_types)
    n = tab.shape[0]
    q = _joint_values("q", q, n)
    if q.ndim != 1:
        raise ShapeError(f"q: dh_forward takes one configuration of shape ({n},), got {q.shape}")
    kind = (
        "sympy"
        if (q.dtype == object and coefficient_kind(q) == "sympy") or tab.dtype == object
        else ("mpmath" if q.dtype == object else "float")
    )
    frames = [Dual(np.eye(3), np.zeros((3, 3))).to(kind)]
    for i in range(n):
        a, alpha, d, theta = tab[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        frames.append(frames[-1] @ _dh_link(a, alpha, d, theta, kind))
    return frames


def dh_jacobian(dh, q, joint_types: str | None = None) -> Dual:
    """The space dual Jacobian of a standard DH chain: joint i moves about ``z_(i−1)``.

    Column i is the unit screw along ``z_(i−1)`` through ``o_(i−1)`` (revolute) or the
    translation along ``z_(i−1)`` (prismatic). See :func:`dh_forward` for the table.

    Raises:
        ShapeError: the table does not have 4 columns, or ``q`` has the wrong length.
    """
    if np.ndim(dh) != 2:
        raise ShapeError(f"dh: expected an (n, 4) table of rows (a, alpha, d, theta), got shape {np.shape(dh)}")
    joint_types = joint_types or "R" * np.shape(dh)[0]
    frames = dh_forward(dh, q, joint_types)
    cols = []
    for i, jt in enumerate(joint_types):
        R = frames[i].re
        o = vee(frames[i].du @ R.T)
        z = R[:, 2]
        if jt == "R":
            cols.append(Dual(z, cross(Dual(o), Dual(z)).re))
        else:
            cols.append(Dual(0 * z, z))
    return _stack_columns(cols)


# --------------------------------------------------------------------------- closed loops


def twist_from_point_velocities(P: Sequence, dP: Sequence):
    """The twist ``(ω, v)`` of a rigid body from three non-collinear points and their velocities.

    Solves ``Ṗk = v + ω × Pk`` exactly with rational operations only (so it stays exact for
    SymPy): with ``a = P2 − P1``, ``b = P3 − P1``, ``c = a × b``, the components of ω on
    a, b come from ``c·ȧ = (a·b)(ω·a) − (a·a)(ω·b)``, ``c·ḃ = (b·b)(ω·a) − (a·b)(ω·b)``,
    the one on c from ``ω·c = b·ȧ``; then ``v = Ṗ1 + P1 × ω``.

    Args:
        P: the three points (each a length-3 sequence or array, any coefficient kind).
        dP: their velocities (same layout).

    Returns:
        ``(omega, v)`` as arrays of shape (3,).
    """
    P1, P2, P3 = (np.asarray(p, dtype=object) for p in P)
    V1, V2, V3 = (np.asarray(p, dtype=object) for p in dP)

    def dot(x, y):
        return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]

    def crs(x, y):
        return np.array([x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]], dtype=object)

    a, b = P2 - P1, P3 - P1
    da, db = V2 - V1, V3 - V1
    c = crs(a, b)
    cc = dot(c, c)
    ab, aa, bb = dot(a, b), dot(a, a), dot(b, b)
    r1, r2 = dot(c, da), dot(c, db)
    # [[ab, -aa], [bb, -ab]] [wa, wb]^T = [r1, r2]^T, determinant aa*bb - ab^2 = |c|^2
    wa = (-ab * r1 + aa * r2) / cc
    wb = (-bb * r1 + ab * r2) / cc
    wc = dot(b, da)
    # ω = wa a* + wb b* + wc c*, reciprocal basis a* = (b × c)/cc, b* = (c × a)/cc, c* = c/cc
    omega = (wa * crs(b, c) + wb * crs(c, a) + wc * c) / cc
    v = V1 + crs(P1, omega)
    return omega, v


@dataclass(frozen=True)
class PassiveSolution:
    """The passive joint values that close the loops, and how they were found."""

    phi: np.ndarray
    iterations: int
    residual: float


@dataclass(eq=False)
class ClosedLoopMechanism:
    """A parallel or hybrid manipulator (paper appendix A).

    Args:
        name: a short name.
        actuated: the actuated joint symbols θ (n of them).
        passive: the passive joint symbols φ (m of them).
        constraints: m expressions η(θ, φ) that vanish when the loops close.
        points: three non-collinear end-effector points as SymPy 3-vectors in (θ, φ);
            they fix the end-effector pose. Give either ``points`` or
            ``rotation`` + ``position``.
        rotation: the end-effector rotation matrix R(θ, φ) (3×3 SymPy matrix).
        position: the end-effector origin p(θ, φ) (SymPy 3-vector).
        description: a paragraph for reports and the CLI.
        default_actuated, default_passive_guess: a configuration and a start for the
            passive solve, used by examples and the CLI.
    """

    name: str
    actuated: tuple[sympy.Symbol, ...]
    passive: tuple[sympy.Symbol, ...]
    constraints: tuple[sympy.Expr, ...]
    points: tuple[sympy.Matrix, ...] | None = None
    rotation: sympy.Matrix | None = None
    position: sympy.Matrix | None = None
    description: str = ""
    default_actuated: tuple = ()
    default_passive_guess: tuple = ()
    _cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self.actuated = tuple(self.actuated)
        self.passive = tuple(self.passive)
        self.constraints = tuple(sympy.sympify(c) for c in self.constraints)
        if len(self.constraints) != len(self.passive):
            raise InputError(
                f"constraints: expected one constraint per passive variable ({len(self.passive)}), "
                f"got {len(self.constraints)}"
            )
        if (self.points is None) == (self.rotation is None or self.position is None):
            raise InputError("give the end effector either as three points or as rotation + position")
        if self.points is not None and len(self.points) != 3:
            raise InputError(f"points: expected three end-effector points, got {len(self.points)}")

    @property
    def n_actuated(self) -> int:
        return len(self.actuated)

    @property
    def n_passive(self) -> int:
        return len(self.passive)

    @property
    def variables(self) -> tuple[sympy.Symbol, ...]:
        return self.actuated + self.passive

    # -- symbolic derivation ------------------------------------------------
    def constraint_jacobians(self) -> tuple[sympy.Matrix, sympy.Matrix]:
        """``(Jηθ, Jηφ)``: the partial derivatives of η, derived symbolically."""
        if "Jeta" not in self._cache:
            eta = sympy.Matrix(self.constraints)
            self._cache["Jeta"] = (eta.jacobian(self.actuated), eta.jacobian(self.passive))
        return self._cache["Jeta"]

    def twist_jacobians(self) -> tuple[sympy.Matrix, sympy.Matrix]:
        """``(Jω, Jv)`` over all variables (θ then φ), derived symbolically (3 × (n + m))."""
        if "Jtw" in self._cache:
            return self._cache["Jtw"]
        qs = self.variables
        Jw = sympy.zeros(3, len(qs))
        Jv = sympy.zeros(3, len(qs))
        if self.points is not None:
            P = [sympy.Matrix(p) for p in self.points]
            for j, q in enumerate(qs):
                dP = [p.diff(q) for p in P]
                w, v = twist_from_point_velocities([list(p) for p in P], [list(d) for d in dP])
                Jw[:, j] = sympy.Matrix(list(w))
                Jv[:, j] = sympy.Matrix(list(v))
        else:
            R = sympy.Matrix(self.rotation)
            p = sympy.Matrix(self.position)
            for j, q in enumerate(qs):
                W = R.diff(q) * R.T
                w = sympy.Matrix([W[2, 1], W[0, 2], W[1, 0]])
                Jw[:, j] = w
                Jv[:, j] = p.diff(q) + p.cross(w)
        self._cache["Jtw"] = (Jw, Jv)
        return Jw, Jv

    def _numeric(self, kind: str):
        key = ("num", kind)
        if key not in self._cache:
            Jeth, Jeph = self.constraint_jacobians()
            Jw, Jv = self.twist_jacobians()
            exprs = [sympy.Matrix(self.constraints), Jeth, Jeph, Jw, Jv]
            modules = "mpmath" if kind == "mpmath" else "numpy"
            self._cache[key] = sympy.lambdify(self.variables, exprs, modules=modules, cse=True)
        return self._cache[key]

    def _eval(self, theta, phi, kind: str):
        f = self._numeric(kind)
        conv = (lambda x: mpmath.mpf(x)) if kind == "mpmath" else float
        args = [conv(x) for x in list(theta) + list(phi)]
        eta, Jeth, Jeph, Jw, Jv = f(*args)
        if kind == "mpmath":
            return tuple(mpmath.matrix(m) for m in (eta, Jeth, Jeph, Jw, Jv))
        return tuple(np.array(m, dtype=float) for m in (eta, Jeth, Jeph, Jw, Jv))

    # -- passive solve --------------------------------------------------------
    def solve_passive(
        self, theta, phi0=None, *, kind: str = "float", tol: float | None = None, max_iter: int = 60
    ) -> PassiveSolution:
        """Newton's method on η(θ, φ) = 0 for the passive variables φ.

        Args:
            theta: the actuated values (n).
            phi0: the start (default: the mechanism's default guess).
            kind: ``"float"`` or ``"mpmath"`` (at the current ``mpmath.mp.dps``).
            tol: residual tolerance (default 1e-13 for floats, 10^(5−dps) for mpmath).

        Raises:
            SingularConfigurationError: Jηφ is singular on the way (a gain singularity, or a
                bad start).
            ConvergenceError: no convergence in ``max_iter`` steps.
        """
        theta = self._check_config("theta", theta, self.n_actuated)
        if phi0 is None:
            if not self.default_passive_guess:
                raise InputError("phi0: this mechanism has no default start; give phi0")
            phi0 = self.default_passive_guess
        phi = list(self._check_config("phi0", phi0, self.n_passive))
        if kind == "mpmath":
            tol = tol if tol is not None else mpmath.mpf(10) ** (5 - mpmath.mp.dps)
            phi = [mpmath.mpf(x) for x in phi]
        elif kind == "float":
            tol = tol if tol is not None else 1e-13
        else:
            raise InputError(f"kind: expected 'float' or 'mpmath', got {kind!r}")
        res = float("inf")
        for it in range(1, max_iter + 1):
            eta, _, Jeph, _, _ = self._eval(theta, phi, kind)
            if kind == "mpmath":
                res = mpmath.norm(eta)
                if res <= tol:
                    return PassiveSolution(np.array(phi, dtype=object), it - 1, float(res))
                try:
                    step = mpmath.lu_solve(Jeph, eta)
                except ZeroDivisionError as exc:
                    raise SingularConfigurationError(
                        f"{self.name}: Jηφ is singular at φ = {[float(x) for x in phi]} (a gain singularity "
                        "or a bad start); the passive solve cannot proceed"
                    ) from exc
                phi = [phi[i] - step[i] for i in range(len(phi))]
            else:
                eta = eta.reshape(-1)
                res = float(np.linalg.norm(eta))
                if res <= tol:
                    return PassiveSolution(np.array(phi, dtype=float), it - 1, res)
                if np.linalg.cond(Jeph) > 1e14:
                    raise SingularConfigurationError(
                        f"{self.name}: Jηφ is singular at φ = {np.round(phi, 6).tolist()} (a gain "
                        "singularity or a bad start); the passive solve cannot proceed"
                    )
                step = np.linalg.solve(Jeph, eta)
                # damped step: never move a passive angle by more than 0.5 rad at once
                big = np.max(np.abs(step))
                if big > 0.5:
                    step = step * (0.5 / big)
                phi = list(np.asarray(phi, dtype=float) - step)
            if not all(np.isfinite(float(x)) for x in phi):
                break
        raise ConvergenceError(
            f"{self.name}: the passive solve did not converge in {max_iter} steps from φ0 = "
            f"{[float(x) for x in np.atleast_1d(phi0)]} (residual {float(res):.3g}); "
            "the actuated values may be outside the workspace — try another phi0"
        )

    def _check_config(self, name, x, n):
        a = np.array(x, dtype=object) if _has_symbolic(x) else np.asarray(x, dtype=object)
        if a.ndim != 1 or a.shape[0] != n:
            raise ShapeError(f"{name}: expected {n} values for {self.name}, got shape {a.shape}")
        check_finite(name, np.asarray(a, dtype=object))
        return list(a)

    # -- the equivalent Jacobian ---------------------------------------------
    def jacobian_blocks(self, theta, phi, kind: str = "float"):
        """``(Jηθ, Jηφ, Jωθ, Jωφ, Jvθ, Jvφ)`` evaluated at (θ, φ) as float (or mpmath) arrays."""
        theta = self._check_config("theta", theta, self.n_actuated)
        phi = self._check_config("phi", phi, self.n_passive)
        _, Jeth, Jeph, Jw, Jv = self._eval(theta, phi, kind)
        n = self.n_actuated
        if kind == "mpmath":

            def cols(M, a, b):
                return np.array([[M[i, j] for j in range(a, b)] for i in range(M.rows)], dtype=object)

            Jeth_a, Jeph_a = cols(Jeth, 0, Jeth.cols), cols(Jeph, 0, Jeph.cols)
            Jw_a, Jv_a = cols(Jw, 0, Jw.cols), cols(Jv, 0, Jv.cols)
        else:
            Jeth_a, Jeph_a, Jw_a, Jv_a = Jeth, Jeph, Jw, Jv
        return Jeth_a, Jeph_a, Jw_a[:, :n], Jw_a[:, n:], Jv_a[:, :n], Jv_a[:, n:]

    def jacobian(self, theta, phi=None, kind: str = "float") -> Dual:
        """The equivalent dual Jacobian (eq. 16) at the actuated values θ.

        ``Ĵeq = (Jωθ − Jωφ Jηφ⁻¹ Jηθ) + ε (Jvθ − Jvφ Jηφ⁻¹ Jηθ)``.

        Args:
            theta: actuated values (n).
            phi: passive values (m); solved from the default guess if omitted.
            kind: ``"float"`` or ``"mpmath"``.

        Raises:
            SingularConfigurationError: Jηφ is singular there (a gain singularity: the
                equivalent Jacobian does not exist; see :mod:`screwsym.singularities`).
        """
        if phi is None:
            phi = self.solve_passive(theta, kind=kind).phi
        Jeth, Jeph, Jwt, Jwp, Jvt, Jvp = self.jacobian_blocks(theta, phi, kind)
        if kind == "mpmath":
            A = mpmath.matrix(Jeph.tolist())
            if abs(mpmath.det(A)) <= mpmath.mpf(10) ** (10 - mpmath.mp.dps) * mpmath.mnorm(A, 1) ** A.rows:
                raise SingularConfigurationError(
                    f"{self.name}: Jηφ is singular at this configuration (gain singularity)"
                )
            X = mpmath.inverse(A) * mpmath.matrix(Jeth.tolist())
            X = np.array(X.tolist(), dtype=object)
        else:
            if np.linalg.cond(Jeph) > 1e13:
                raise SingularConfigurationError(
                    f"{self.name}: Jηφ is singular at this configuration (gain singularity); "
                    "the equivalent Jacobian does not exist there"
                )
            X = np.linalg.solve(Jeph, Jeth)
        return Dual(Jwt - Jwp @ X, Jvt - Jvp @ X)

    def jacobian_symbolic(self) -> Dual:
        """The equivalent dual Jacobian as SymPy expressions in (θ, φ) (adjugate form of Jηφ⁻¹)."""
        if "Jeq_sym" not in self._cache:
            Jeth, Jeph = self.constraint_jacobians()
            Jw, Jv = self.twist_jacobians()
            n = self.n_actuated
            adj, det = Jeph.adjugate(), Jeph.det()
            X = (adj * Jeth) / det
            re = Jw[:, :n] - Jw[:, n:] * X
            du = Jv[:, :n] - Jv[:, n:] * X
            self._cache["Jeq_sym"] = Dual(np.array(re.tolist(), dtype=object), np.array(du.tolist(), dtype=object))
        return self._cache["Jeq_sym"]
