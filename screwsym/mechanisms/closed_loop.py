"""Closed-loop (parallel and hybrid) manipulators given by SymPy loop equations (paper appendix A).

:class:`ClosedLoopMechanism` derives Jηθ, Jηφ and the end-effector twist Jacobians
symbolically from the constraints η(θ, φ) and the end-effector pose, solves the passive
values by Newton's method, and evaluates the equivalent Jacobian of eq. (16). It implements
the :class:`~screwsym.mechanisms.base.ClosedLoop` protocol. Loops described as legs
(product of exponentials per leg) are :mod:`screwsym.mechanisms.legs`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .. import policy
from ..dual import Dual
from ..errors import ConvergenceError, InputError, LoopClosureError, SingularConfigurationError
from ..lazy import is_mpf, is_sympy, mpmath, sympy
from .base import check_configuration, estimate_generic_ranks, loop_reference_scale
from .newton import BatchSolution, PassiveSolution, nan_blocks, solve_batch

__all__ = ["BatchSolution", "ClosedLoopMechanism", "PassiveSolution", "twist_from_point_velocities"]

# below this many points a batch is evaluated point by point (the printed function on floats):
# one vectorised evaluation has a fixed cost of ~100 NumPy calls, about eight scalar ones
_SCALAR_BATCH = 6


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

    def __getstate__(self) -> dict:
        """Pickled without its caches: the compiled Newton loop (a function of a module generated
        in this process's cache folder) and the lambdified evaluations (their globals hold SymPy
        and mpmath numbers that do not all pickle). Another process, e.g. a Dask worker, rebuilds
        them on first use (the compiled loop from the disk cache)."""
        state = self.__dict__.copy()
        state["_cache"] = {}
        return state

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

    # -- the mechanism protocol ------------------------------------------------
    @property
    def n_inputs(self) -> int:
        """The number of actuated values (the columns of Ĵ)."""
        return len(self.actuated)

    @property
    def default_configuration(self) -> tuple:
        """The default actuated values."""
        return tuple(self.default_actuated)

    def reference_scale(self, config=None, passive=None) -> tuple[float, float]:
        """``(jw_scale, jv_scale)``: the largest single term of the sums of eq. (16) at (θ, φ)
        (:func:`~screwsym.mechanisms.base.loop_reference_scale`, ``X = Jηφ⁻¹ Jηθ``; φ solved if
        omitted): the size Ĵ has without cancellation, the reference for its rank.

        Raises:
            SingularConfigurationError: Jηφ is singular there.
            LoopClosureError: ``passive`` does not close the loops (:meth:`check_closure`).
        """
        theta = [
            float(x)
            for x in self._check_config("theta", self.default_actuated if config is None else config, self.n_actuated)
        ]
        phi = self.solve_passive(theta).phi if passive is None else passive
        Jeth, Jeph, Jwt, Jwp, Jvt, Jvp = self.jacobian_blocks(theta, [float(x) for x in phi])
        try:
            X = np.linalg.solve(Jeph, Jeth)
        except np.linalg.LinAlgError:
            raise SingularConfigurationError(f"{self.name}: Jηφ is singular at this configuration") from None
        return loop_reference_scale(Jwt, Jwp, Jvt, Jvp, X)

    def generic_ranks(self, *, samples: int = 4, seed: int = 0, spread: float = 0.2) -> tuple[int, int]:
        """The generic ``(r0, t0)``: the largest ranks near the default configuration
        (:func:`~screwsym.mechanisms.base.estimate_generic_ranks`)."""
        return estimate_generic_ranks(self, samples=samples, seed=seed, spread=spread)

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
            if kind == "mpmath":
                self._cache[key] = sympy.lambdify(self.variables, self._loop_matrices(), modules="mpmath", cse=True)
            else:
                f, shapes = self._numeric_batched()

                def g(*values):
                    flat = f(*values)
                    out, a = [], 0
                    for r, c in shapes:
                        out.append(np.array(flat[a : a + r * c], dtype=float).reshape(r, c))
                        a += r * c
                    return out

                self._cache[key] = g
        return self._cache[key]

    def _eval(self, theta, phi, kind: str, check: bool = True):
        f = self._numeric(kind)
        conv = (lambda x: mpmath.mpf(x)) if kind == "mpmath" else np.float64
        args = [conv(x) for x in list(theta) + list(phi)]
        try:
            # an overflow or a division by zero is an error here (a NaN, e.g. the root of a
            # negative number beyond the mechanism's range, is reported by the callers)
            with np.errstate(over="raise", divide="raise", invalid="ignore", under="ignore"):
                eta, Jeth, Jeph, Jw, Jv = f(*args)
        except (OverflowError, ZeroDivisionError, ValueError, FloatingPointError) as exc:
            raise InputError(
                f"{self.name}: the loop functions cannot be evaluated at θ = {list(map(float, theta))}, "
                f"φ = {list(map(float, phi))} ({exc.__class__.__name__}: {exc})"
            ) from None
        if kind == "mpmath":
            return tuple(mpmath.matrix(m) for m in (eta, Jeth, Jeph, Jw, Jv))
        out = tuple(np.array(m, dtype=float) for m in (eta, Jeth, Jeph, Jw, Jv))
        if check and not all(np.isfinite(m).all() for m in out):
            raise InputError(
                f"{self.name}: the loop functions are not finite at θ = {list(map(float, theta))}, "
                f"φ = {list(map(float, phi))} (outside the mechanism's range, or passive values that do not close "
                "the loops)"
            )
        return out

    def _loop_matrices(self) -> list:
        """``[η, Jηθ, Jηφ, Jω, Jv]`` as SymPy matrices (what every numeric evaluation prints)."""
        Jeth, Jeph = self.constraint_jacobians()
        Jw, Jv = self.twist_jacobians()
        return [sympy.Matrix(self.constraints), Jeth, Jeph, Jw, Jv]

    def _numeric_batched(self):
        """The loop matrices' entries as one NumPy function printed by the generator (one CSE,
        :func:`screwsym.codegen.functions.matrix_function`), flat, broadcasting over arrays
        (constant entries come back as scalars), and the matrices' shapes."""
        key = ("num", "batched")
        if key not in self._cache:
            from ..codegen.functions import matrix_function

            f = matrix_function(self.variables, self._loop_matrices())
            self._cache[key] = (f, list(f.shapes))
        return self._cache[key]

    def evaluate_batch(self, theta, phi) -> tuple[np.ndarray, ...]:
        """``(η, Jηθ, Jηφ, Jω, Jv)`` at N configurations at once.

        Args:
            theta: (N, n) actuated values.
            phi: (N, m) passive values.

        Returns:
            Arrays (N, m), (N, m, n), (N, m, m), (N, 3, n + m), (N, 3, n + m) (Jω, Jv over all
            variables, θ then φ). Entries agree with the per-point evaluation to round-off
            (NumPy's vectorised ``power`` may differ from the scalar one in the last bit).
        """
        theta = np.asarray(theta, dtype=float).reshape(-1, self.n_actuated)
        phi = np.asarray(phi, dtype=float).reshape(-1, self.n_passive)
        N = len(theta)
        f, shapes = self._numeric_batched()
        sizes = [a * b for a, b in shapes]
        out = np.empty((N, sum(sizes)))
        X = np.concatenate([theta, phi], axis=1)
        if N <= _SCALAR_BATCH:
            for k in range(N):
                out[k] = f(*[float(x) for x in X[k]])
        else:
            with np.errstate(all="ignore"):
                vals = f(*X.T)
            for j, v in enumerate(vals):
                out[:, j] = v
        res, a = [], 0
        for (r, c), sz in zip(shapes, sizes, strict=True):
            res.append(out[:, a : a + sz].reshape(N, r, c))
            a += sz
        res[0] = res[0][:, :, 0]
        return tuple(res)

    def solve_passive_batch(
        self,
        theta,
        phi0=None,
        *,
        tol: float = 1e-13,
        max_iter: int = 60,
        stall: int | None = None,
        backend: str = "auto",
    ) -> BatchSolution:
        """:meth:`solve_passive` (float) for N configurations at once: batched Newton steps.

        Each point follows the per-point iteration (same residual test, same singularity test
        ``σ_min(Jηφ) ≤ 1e-14 σ_max``, same damping of steps to 0.5 rad, same limit ``max_iter``),
        every active point's η and Jηφ evaluated in one vectorised call: the one batched
        Gauss–Newton of :func:`screwsym.mechanisms.newton.solve_batch` (steps from the SVD on
        the stack; converged points polished to round-off).

        Args:
            theta: (N, n) actuated values.
            phi0: (N, m) starts (or (m,) for all; None: the default guess, as :meth:`solve_passive`).
            tol: residual tolerance.
            max_iter: the step limit.
            stall: also stop a point whose residual has not reached a new minimum for this
                many steps (None: off, the per-point behaviour).
            backend: ``"numba"`` (η and Jηφ printed from the CSE'd expressions and compiled, the
                whole iteration in one compiled loop over the batch), ``"numpy"`` (vectorised
                lambdified evaluation per step, :func:`~screwsym.mechanisms.newton.solve_batch`), or ``"auto"``
                (numba when installed).
        """
        if backend not in ("auto", "numba", "numpy"):
            raise InputError(f"backend: expected 'auto', 'numba' or 'numpy', got {backend!r}")
        theta = np.asarray(theta, dtype=float).reshape(-1, self.n_actuated)
        N, m = len(theta), self.n_passive
        if phi0 is None:
            if not self.default_passive_guess:
                raise InputError("phi0: this mechanism has no default start; give phi0")
            phi0 = [float(x) for x in self.default_passive_guess]
        phi = np.array(np.broadcast_to(np.asarray(phi0, dtype=float), (N, m)))
        n = self.n_actuated
        from . import _newton_jit

        if backend == "numba":
            from ..extras import require

            require("fast", "backend='numba'")
        if backend == "numba" or (backend == "auto" and _newton_jit.available()):
            if "newton_jit" not in self._cache:
                self._cache["newton_jit"] = _newton_jit.build(self.variables, self._loop_matrices())
            phi, converged, iterations, residual, reason = self._cache["newton_jit"](
                np.ascontiguousarray(theta), np.ascontiguousarray(phi), float(tol), int(max_iter), int(stall or 0)
            )
            blocks = nan_blocks(N, n, m)
            if converged.any():
                _, Jeth, Jeph_, Jw, Jv = self.evaluate_batch(theta[converged], phi[converged])
                for dst, src in zip(blocks, (Jeth, Jeph_, Jw, Jv), strict=True):
                    dst[converged] = src
            return BatchSolution(phi, converged, iterations, residual, reason, blocks)

        def evaluate(th, ph):
            eta, Jeth, Jeph, Jw, Jv = self.evaluate_batch(th, ph)
            return eta, Jeph, (Jeth, Jeph, Jw, Jv)

        def blocks_of(payload, mask):
            return tuple(b[mask] for b in payload)

        return solve_batch(
            evaluate, blocks_of, theta, phi, n=n, tol=tol, max_iter=max_iter, stall=stall, singular=1e-14
        )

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
            eta, _, Jeph, _, _ = self._eval(theta, phi, kind, check=False)  # a NaN stops the loop below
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
        return check_configuration(name, x, n, owner=self.name)

    def check_configuration(self, theta, phi=None) -> tuple[list, list | None]:
        """``(theta, phi)`` checked: real numbers (float, mpmath or SymPy numbers), never text.

        Raises:
            KindError: an entry is not a number (strings are never parsed). ShapeError: the
                wrong number of values. InputError: a non-finite value.
        """
        theta = self._check_config("theta", theta, self.n_actuated)
        return theta, None if phi is None else self._check_config("phi", phi, self.n_passive)

    def loop_equations(self, theta, phi) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(η, Jηθ, Jηφ)`` at (θ, φ) in floats."""
        eta, Jeth, Jeph, _, _ = self._eval(
            self._check_config("theta", theta, self.n_actuated), self._check_config("phi", phi, self.n_passive), "float"
        )
        return eta.reshape(-1), Jeth, Jeph

    # -- loop closure ---------------------------------------------------------
    def loop_closure(self, theta, phi) -> tuple[float, ...]:
        """How far (θ, φ) is from closing the loops: per loop equation, ``|η_k| / ‖∇η_k‖``.

        The loop equations are not poses (the built-in loops' are squared distances), so each
        residual is measured as the configuration's first-order distance from that equation's
        solution set in the joint variables (radians for angles); zero when the loops close. Floats
        are evaluated in floats, mpmath numbers at the working precision, and exact (SymPy) values
        at :data:`~screwsym.policy.LOOP_CLOSURE_EXACT_DPS` digits (plus 10 guard digits).
        """
        theta, phi = self.check_configuration(theta, phi)
        if phi is None:
            raise InputError("phi: the passive values are required")
        values = list(theta) + list(phi)
        if any(is_sympy(x) for x in values):
            with mpmath.workdps(policy.LOOP_CLOSURE_EXACT_DPS + 10):
                mp = [mpmath.mpf(sympy.N(x, mpmath.mp.dps + 5)) if is_sympy(x) else mpmath.mpf(x) for x in values]
                return self._closure_errors(*self._eval(mp[: self.n_actuated], mp[self.n_actuated :], "mpmath")[:3])
        kind = "mpmath" if any(is_mpf(x) for x in values) else "float"
        return self._closure_errors(*self._eval(theta, phi, kind)[:3])

    @staticmethod
    def _closure_errors(eta, Jeth, Jeph) -> tuple[float, ...]:
        def rows(M):
            return M.tolist() if hasattr(M, "tolist") else [list(r) for r in M]

        out = []
        for r, a, b in zip(rows(eta), rows(Jeth), rows(Jeph), strict=True):
            res = abs(r[0] if isinstance(r, list) else r)
            g = sum(abs(x) ** 2 for x in list(a) + list(b))
            out.append(0.0 if res == 0 else (float(res / g**0.5) if g else math.inf))
        return tuple(out)

    def check_closure(self, theta, phi, *, errors=None, exact: bool | None = None) -> None:
        """Raise :class:`~screwsym.errors.LoopClosureError` unless (θ, φ) closes the loops within
        :func:`screwsym.policy.loop_closure_tolerance` (exact values, unless ``exact=False``: to
        1e-40 at 50 digits); ``errors`` are :meth:`loop_closure`'s, if already measured."""
        if errors is None:
            errors = self.loop_closure(theta, phi)
        if exact is None:
            exact = any(is_sympy(x) for x in list(theta) + list(phi))
        if not policy.loop_closed(errors, exact):
            k = max(range(len(errors)), key=lambda i: errors[i])
            raise LoopClosureError(
                f"{self.name}: the passive values do not close the loops: loop equation {k + 1} is off by "
                f"{errors[k]:.3g} (its residual over its gradient's length, in the joint variables' units; "
                f"tolerance {policy.loop_closure_tolerance(exact):g}{' for exact values' if exact else ''}); "
                "give passive values that close the loops, or omit them to have them solved"
            )

    # -- the equivalent Jacobian ---------------------------------------------
    def jacobian_blocks(self, theta, phi, kind: str = "float"):
        """``(Jηθ, Jηφ, Jωθ, Jωφ, Jvθ, Jvφ)`` evaluated at (θ, φ) as float (or mpmath) arrays.

        Raises:
            LoopClosureError: (θ, φ) does not close the loops (:meth:`check_closure`).
        """
        theta = self._check_config("theta", theta, self.n_actuated)
        phi = self._check_config("phi", phi, self.n_passive)
        eta, Jeth, Jeph, Jw, Jv = self._eval(theta, phi, kind)
        self.check_closure(theta, phi, errors=self._closure_errors(eta, Jeth, Jeph), exact=False)
        n = self.n_actuated
        if kind == "mpmath":

            def cols(M, a, b):
                return np.array([[M[i, j] for j in range(a, b)] for i in range(M.rows)], dtype=object)

            Jeth_a, Jeph_a = cols(Jeth, 0, Jeth.cols), cols(Jeph, 0, Jeph.cols)
            Jw_a, Jv_a = cols(Jw, 0, Jw.cols), cols(Jv, 0, Jv.cols)
        else:
            Jeth_a, Jeph_a, Jw_a, Jv_a = Jeth, Jeph, Jw, Jv
        return Jeth_a, Jeph_a, Jw_a[:, :n], Jw_a[:, n:], Jv_a[:, :n], Jv_a[:, n:]

    def jacobian(self, config=None, passive=None, kind: str = "float", *, phi=None) -> Dual:
        """The equivalent dual Jacobian (eq. 16) at the actuated values θ.

        ``Ĵeq = (Jωθ − Jωφ Jηφ⁻¹ Jηθ) + ε (Jvθ − Jvφ Jηφ⁻¹ Jηθ)``.

        Args:
            config: actuated values θ (n); default: the default configuration.
            passive: passive values φ (m); solved from the default guess if omitted
                (``phi=`` is the same, for compatibility).
            kind: ``"float"``, ``"mpmath"`` or ``"sympy"`` (exact: needs exact passive values that
                close the loops exactly, checked at 50 digits; the derived blocks at them).

        Raises:
            SingularConfigurationError: Jηφ is singular there (a gain singularity: the
                equivalent Jacobian does not exist; see :mod:`screwsym.singularities`).
            LoopClosureError: ``passive`` does not close the loops (:meth:`check_closure`).
        """
        if kind not in ("float", "mpmath", "sympy"):
            raise InputError(f"kind: expected 'float', 'mpmath' or 'sympy', got {kind!r}")
        theta = self.default_actuated if config is None else config
        phi = passive if passive is not None else phi
        theta, phi = self.check_configuration(theta, phi)
        if kind == "sympy":
            return self._jacobian_exact(theta, phi)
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

    def _jacobian_exact(self, theta, phi) -> Dual:
        """Eq. (16) exactly at exact (θ, φ) that close the loops exactly."""
        if phi is None:
            raise InputError(
                f"passive: {self.name}'s loops are not solved exactly; give exact passive values that close them "
                "(kind='sympy'), or use kind='mpmath'"
            )
        q = [x if is_sympy(x) else sympy.Rational(x) if isinstance(x, float) else sympy.sympify(x) for x in theta + phi]
        self.check_closure(q[: self.n_actuated], q[self.n_actuated :], exact=True)
        sub = dict(zip(self.variables, q, strict=True))
        Jeth, Jeph = self.constraint_jacobians()
        Jw, Jv = self.twist_jacobians()
        n = self.n_actuated

        def at(M):
            return M.subs(sub).applyfunc(sympy.simplify)

        A = at(Jeph)
        if sympy.simplify(A.det()) == 0:
            raise SingularConfigurationError(f"{self.name}: Jηφ is singular at this configuration (gain singularity)")
        X = A.LUsolve(at(Jeth)).applyfunc(sympy.simplify)
        W, V = at(Jw), at(Jv)
        re = (W[:, :n] - W[:, n:] * X).applyfunc(sympy.simplify)
        du = (V[:, :n] - V[:, n:] * X).applyfunc(sympy.simplify)
        return Dual(np.array(re.tolist(), dtype=object), np.array(du.tolist(), dtype=object))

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
