"""Closed loops described as legs: each leg a serial chain (product of exponentials) from the
base to a common platform, the platform the end effector.

Every joint is given at the home pose, where each joint has its ``home`` value; leg i's
platform pose is ``T_i(q) = e^{[S_1](q_1 − h_1)} ⋯ e^{[S_k](q_k − h_k)} M`` with ``M`` the
platform's home pose. The loops close when every leg puts the platform at the same pose:
the loop equations are, for each leg i after the first, the displacement
``D_i = T_i T_1⁻¹ = I`` in the minimal form ``η_i = (½ vee(R_D − R_Dᵀ), p_D)`` (6 numbers).
Their derivative along a joint is exact: ``dD = [V] D`` for a joint of leg i and
``dD = −D [V]`` for one of leg 1, with ``V`` the joint's current space screw.

Planar and spherical loops have redundant equations (a planar loop 3 of its 6): the passive
values are solved by Gauss–Newton in the least-squares sense, and the equivalent Jacobian
of eq. (16) uses ``X = Jηφ⁺ Jηθ``; Jηφ must have full column rank. For the generic
algorithms (gain singularities, sweeps) :meth:`LegMechanism.jacobian_blocks` returns the
equations projected onto their range at home (``m`` rows, a square Jηφ): the same ``X`` at
every closed configuration.

Given passive values must close the loops (:meth:`LegMechanism.check_closure`: every closure
rotation and displacement within :data:`screwsym.policy.LOOP_CLOSURE_TOL`). The loops are also
evaluated in mpmath and SymPy (``jacobian(..., kind="mpmath" | "sympy")``,
``solve_passive(kind="mpmath")``), with the geometry's decimals taken exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..dual import Dual
from ..errors import ConvergenceError, InputError, SingularConfigurationError
from ..kinds import convert
from ..lazy import mpmath, sympy
from ..se3 import screw_exp, skew, vee_antisymmetric
from .base import check_configuration, continuation_steps, estimate_generic_ranks, loop_reference_scale
from .leg_joints import LegJoint, joint, spherical
from .legs_kinds import KindsMixin, _mp
from .newton import POLISH_STEPS, BatchSolution, PassiveSolution, solve_batch

__all__ = ["LegJoint", "LegMechanism", "joint", "spherical"]


@dataclass(eq=False)
class LegMechanism(KindsMixin):
    """A closed loop of legs from the base to one platform (implements the ClosedLoop protocol).

    Args:
        name: a short name.
        legs: per leg, its joints from the base out (:class:`LegJoint`).
        platform_home: the platform's 4×4 pose at home (default identity).
        default_actuated: the default actuated values (default: their home values).
        description: a paragraph for reports.

    Raises:
        InputError: fewer than two legs, no actuated joint, a passive joint the loops never
            determine (Jηφ rank-deficient at home and at the configurations next to it), or the
            loops leave fewer motions than there are actuated joints. A singular home (a gain
            singularity: Jηφ deficient at home only) is accepted; a continuation from it leaves
            along the gained passive rate.
    """

    name: str
    legs: list[list[LegJoint]]
    platform_home: np.ndarray = field(default_factory=lambda: np.eye(4))
    default_actuated: tuple = ()
    description: str = ""
    points: None = None
    _P: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        if len(self.legs) < 2:
            raise InputError(f"{self.name}: a closed loop needs at least two legs, got {len(self.legs)}")
        self._joints = [(i, k, j) for i, leg in enumerate(self.legs) for k, j in enumerate(leg)]
        act = [t for t in self._joints if t[2].actuated]
        pas = [t for t in self._joints if not t[2].actuated]
        if not act:
            raise InputError(f"{self.name}: no actuated joint (mark the inputs with actuated = true)")
        if not pas:
            raise InputError(f"{self.name}: no passive joint: the legs cannot close a loop")
        # variable index of each (leg, joint)
        self._var = {}
        for v, (i, k, _) in enumerate(act + pas):
            self._var[(i, k)] = v
        self._n, self._m = len(act), len(pas)
        self._labels = tuple(j.label or f"leg{i + 1}.q{k + 1}" for i, k, j in act + pas)
        self._home = np.array([j.home for _, _, j in act + pas], dtype=float)
        M = np.asarray(self.platform_home, dtype=float)
        self._MR, self._Mp = M[:3, :3], M[:3, 3]
        if not self.default_actuated:
            self.default_actuated = tuple(self._home[: self._n])
        self.default_actuated = tuple(
            float(x) for x in check_configuration("configuration", self.default_actuated, self._n, exact=False)
        )
        _, Jeta = self._evaluate(self._home)
        Uphi, sv_phi, Vphi = np.linalg.svd(Jeta[:, self._n :])
        U, sv, _ = np.linalg.svd(Jeta)
        tol = 1e-9 * max(sv[0], 1e-300)
        rank_phi = int(np.sum(sv_phi > tol))
        if int(np.sum(sv > tol)) > self._m:
            raise InputError(
                f"{self.name}: the loops leave fewer motions than the {self._n} actuated joints "
                f"({int(np.sum(sv > tol))} independent loop equations for {self._m} passive joints): "
                "check the geometry at home and which joints are actuated"
            )
        self._P = U[:, : self._m]
        self._home_null = None
        if rank_phi < self._m:
            # a singular home (a gain singularity) is accepted; a passive joint that the loops never
            # determine (Jηφ deficient at the regular configurations next to home too) is not
            Jeta_near = self._regular_near_home(tol)
            if Jeta_near is None:
                raise InputError(
                    f"{self.name}: the loops do not determine the passive joints (Jηφ has rank {rank_phi} of "
                    f"{self._m} at home and at the configurations next to it): a passive joint is redundant"
                )
            self._P = np.linalg.svd(Jeta_near)[0][:, : self._m]  # the range of the loop equations there
            self._home_null = (Uphi[:, self._m - 1], Vphi[-1])

    def _regular_near_home(self, tol: float, tries: int = 4) -> np.ndarray | None:
        """Jη at a closed configuration about 0.01 from home, along a random direction of the loops'
        tangent space, where Jηφ has full rank; None if none of ``tries`` is (a redundant joint)."""
        rng = np.random.default_rng(0)
        scale = max(1.0, self.legs_scale())
        for _ in range(tries):
            _, Jeta = self._evaluate(self._home)
            _, sv, Vt = np.linalg.svd(Jeta)
            N = Vt[int(np.sum(sv > tol)) :].T  # the tangent space of the loops at home
            t = N @ rng.standard_normal(N.shape[1])
            q = self._home + 0.01 * t / float(np.abs(t).max())
            for _ in range(30):  # back onto the loops: minimum-norm Gauss–Newton in all variables
                _, Jeta = self._evaluate(q)
                eta = self._last[0]
                if float(np.linalg.norm(eta)) <= 1e-12 * scale:
                    break
                q = q - np.linalg.lstsq(Jeta, eta, rcond=1e-12)[0]
            else:
                continue
            s = np.linalg.svd(Jeta[:, self._n :], compute_uv=False)
            if s[-1] > 1e-6 * s[0]:
                return Jeta
        return None

    def _leave_singular_home(self, theta) -> np.ndarray:
        """The first Newton start of a continuation from a singular home towards θ: home moved along
        the gained passive rate w (its sign as the SVD gives it) by the amount ``a`` of the local
        model ``uᵀη ≈ uᵀJηθ Δθ + ½ c a² = 0`` (u, w the null vectors of Jηφ at home)."""
        u, w = self._home_null
        n, phi = self._n, self._home[self._n :]
        h = 1e-6
        _, Jp = self._evaluate(np.concatenate([self._home[:n], phi + h * w]))
        _, Jm = self._evaluate(np.concatenate([self._home[:n], phi - h * w]))
        c = float(u @ ((Jp[:, n:] - Jm[:, n:]) @ w)) / (2 * h)
        _, Jeta = self._evaluate(self._home)
        b = float(u @ (Jeta[:, :n] @ (np.asarray(theta, float) - self._home[:n])))
        a = math.sqrt(abs(2 * b / c)) if c != 0 else 0.0
        return phi + a * w

    # -- the protocol ----------------------------------------------------------
    @property
    def n_actuated(self) -> int:
        return self._n

    @property
    def n_inputs(self) -> int:
        return self._n

    @property
    def n_passive(self) -> int:
        return self._m

    @property
    def variables(self) -> tuple[str, ...]:
        """Labels of the actuated then the passive joints."""
        return self._labels

    @property
    def default_configuration(self) -> tuple:
        return tuple(self.default_actuated)

    @property
    def home_actuated(self) -> tuple:
        """The actuated joints' home values (where the passive solve's continuation starts)."""
        return tuple(self._home[: self._n])

    @property
    def default_passive_guess(self) -> tuple:
        """The passive joints' home values (the start of the passive solve)."""
        return tuple(self._home[self._n :])

    def check_configuration(self, theta, phi=None):
        """``(theta, phi)`` checked, as given: real numbers (float, mpmath or SymPy numbers), never text.

        Raises:
            KindError: an entry is not a number (strings are never parsed). ShapeError: the
                wrong number of values. InputError: a non-finite value.
        """
        theta = check_configuration("theta", theta, self._n, owner=self.name)
        if phi is not None:
            phi = check_configuration("phi", phi, self._m, owner=self.name)
        return theta, phi

    _values = check_configuration

    def _floats(self, theta, phi=None):
        """``(theta, phi)`` checked, as lists of floats."""
        theta, phi = self.check_configuration(theta, phi)
        return [float(x) for x in theta], None if phi is None else [float(x) for x in phi]

    # -- kinematics ---------------------------------------------------------------
    def _evaluate(self, q):
        """``(twist columns of the platform through leg 1 (6, n+m), Jη (6(L−1), n+m))`` at one
        configuration q (n + m,), with ``(η, poses)`` kept in ``_last``: :meth:`_evaluate_batch`
        on a stack of one."""
        eta, Jp, Jeta, poses = self._evaluate_batch(np.asarray(q, dtype=float)[None])
        self._last = (eta[0], [(R[0], p[0]) for R, p in poses])
        return Jp[0], Jeta[0]

    def _evaluate_batch(self, q):
        """:meth:`_evaluate` for N configurations q (N, n + m): ``(η, Jp, Jη, poses)`` stacked."""
        N, nv = q.shape[0], self._n + self._m
        poses, cols = [], []
        for i, leg in enumerate(self.legs):
            R, p = np.broadcast_to(np.eye(3), (N, 3, 3)), np.zeros((N, 3))
            c = {}
            for k, j in enumerate(leg):
                S = j.screw
                w = R @ S[:3]
                c[self._var[(i, k)]] = np.concatenate([w, np.cross(p, w) + R @ S[3:]], axis=-1)
                Rk, pk = screw_exp(S, q[:, self._var[(i, k)]] - j.home)
                p = (R @ pk[..., None])[..., 0] + p
                R = R @ Rk
            poses.append((R @ self._MR, (R @ self._Mp) + p))
            cols.append(c)
        self._cols = cols  # per leg, the joints' current twists, (N, 6) each (leg_twists)
        Jp = np.zeros((N, 6, nv))
        for v, V in cols[0].items():
            Jp[:, :, v] = V
        R0, p0 = poses[0]
        eta, Jeta = [], []
        for i in range(1, len(self.legs)):
            Ri, pi = poses[i]
            RD = Ri @ np.swapaxes(R0, -1, -2)
            pD = pi - (RD @ p0[..., None])[..., 0]
            eta.append(np.concatenate([vee_antisymmetric(RD), pD], axis=-1))
            J = np.zeros((N, 6, nv))
            for v, V in cols[i].items():
                W = skew(V[:, :3])
                J[:, :, v] += np.concatenate(
                    [vee_antisymmetric(W @ RD), (W @ pD[..., None])[..., 0] + V[:, 3:]], axis=-1
                )
            for v, V in cols[0].items():
                J[:, :, v] -= np.concatenate(
                    [vee_antisymmetric(RD @ skew(V[:, :3])), (RD @ V[:, 3:, None])[..., 0]], axis=-1
                )
            Jeta.append(J)
        return np.concatenate(eta, axis=-1), Jp, np.concatenate(Jeta, axis=-2), poses

    def evaluate_batch(self, theta, phi) -> tuple[np.ndarray, ...]:
        """``(η, Jηθ, Jηφ, Jω, Jv)`` at N configurations at once, as :meth:`jacobian_blocks`
        (the loop equations projected onto their range at home; η all 6 (L − 1) of them).

        Args:
            theta: (N, n) actuated values.
            phi: (N, m) passive values.

        Returns:
            Arrays (N, 6 (L − 1)), (N, m, n), (N, m, m), (N, 3, n + m), (N, 3, n + m) (Jω, Jv
            over all variables, θ then φ); they agree with the per-point evaluation to round-off.
        """
        theta = np.asarray(theta, dtype=float).reshape(-1, self._n)
        phi = np.asarray(phi, dtype=float).reshape(-1, self._m)
        eta, Jp, Jeta, _ = self._evaluate_batch(np.concatenate([theta, phi], axis=-1))
        E = self._P.T @ Jeta
        n = self._n
        return eta, E[:, :, :n], E[:, :, n:], Jp[:, :3], Jp[:, 3:]

    def solve_passive_batch(
        self, theta, phi0=None, *, tol=None, max_iter: int = 60, stall: int | None = None
    ) -> BatchSolution:
        """:meth:`solve_passive` for N configurations at once: batched Gauss–Newton steps.

        Each point follows the per-point iteration (residual ``|η| ≤ tol``, the closure rotation
        checked, the singular test ``σ_min(Jηφ) ≤ 1e-12 σ_max``, steps damped to 0.5, at most
        ``max_iter`` steps), the least-squares steps from the SVD of each Jηφ, so the solutions
        agree with the per-point ones to round-off. ``phi0=None``: continuation from the home
        pose per point (steps of at most 0.1 of the actuated values), as :meth:`solve_passive`.

        Args:
            theta: (N, n) actuated values.
            phi0: (N, m) starts, (m,) for all, or None (continuation from home).
            tol: residual tolerance (default 1e-12 times the mechanism's length scale).
            max_iter: the step limit.
            stall: also stop a point whose residual has not reached a new minimum for this
                many steps (None: off, the per-point behaviour).

        Returns:
            A :class:`~screwsym.mechanisms.closed_loop.BatchSolution` (``reason``: 0 converged,
            1 step limit or a half-turn, 2 Jηφ singular, 3 non-finite, 4 stalled), its blocks
            those of :meth:`evaluate_batch` at the solutions.
        """
        theta = np.asarray(theta, dtype=float).reshape(-1, self._n)
        N, n, m = len(theta), self._n, self._m
        scale = max(1.0, float(np.abs(self.legs_scale())))
        tol = 1e-12 * scale if tol is None else float(tol)
        if phi0 is not None:
            phi = np.array(np.broadcast_to(np.asarray(phi0, dtype=float), (N, m)))
            return self._newton_batch(theta, phi, tol, max_iter, stall)
        start = self._home[:n]
        steps = continuation_steps(self.name, theta, start)
        phi = np.tile(self._home[n:], (N, 1))
        if self._home_null is not None:  # a singular home: each continuation leaves it as solve_passive does
            for i in np.flatnonzero(np.any(theta != start, axis=1)):
                phi[i] = self._leave_singular_home(start + (theta[i] - start) / steps[i])
        alive = np.ones(N, dtype=bool)
        sol = None
        iterations = np.zeros(N, dtype=int)
        for k in range(1, int(steps.max(initial=1)) + 1):
            rows = np.flatnonzero(alive & (steps > k))
            if rows.size:  # an intermediate step of the continuation
                t = start + (theta[rows] - start) * (k / steps[rows])[:, None]
                mid = self._newton_batch(t, phi[rows], 1e-9 * scale, max_iter, stall)
                phi[rows] = mid.phi
                iterations[rows] += mid.iterations
                alive[rows[~mid.converged]] = False
        # the last step of every point at its own tolerance (the failed ones once more, to report)
        sol = self._newton_batch(theta, phi, tol, max_iter, stall)
        conv = sol.converged & alive
        reason = np.where(alive, sol.reason, np.maximum(sol.reason, 1)).astype(np.int8)
        reason[conv] = 0
        blocks = tuple(np.where(conv.reshape((-1,) + (1,) * (b.ndim - 1)), b, np.nan) for b in sol.blocks)
        return BatchSolution(sol.phi, conv, iterations + sol.iterations, sol.residual, reason, blocks)

    def _newton_batch(self, theta, phi, tol, max_iter, stall) -> BatchSolution:
        n = self._n

        def evaluate(th, ph):
            eta, Jp, Jeta, poses = self._evaluate_batch(np.concatenate([th, ph], axis=-1))
            return eta, Jeta[:, :, n:], (Jp, Jeta, poses)

        def accept(payload, mask):
            # a closed loop puts every leg's platform at the same rotation (the minimal form also
            # vanishes at a half-turn)
            poses = payload[2]
            R0 = poses[0][0][mask]
            closed = np.ones(len(R0), dtype=bool)
            for Ri, _ in poses[1:]:
                closed &= np.abs(Ri[mask] - R0).max(axis=(1, 2)) < 1e-6
            return closed

        def blocks_of(payload, mask):
            Jp, Jeta, _ = payload
            E = self._P.T @ Jeta[mask]
            return E[:, :, :n], E[:, :, n:], Jp[mask, :3], Jp[mask, 3:]

        return solve_batch(
            evaluate, blocks_of, theta, phi, n=n, tol=tol, max_iter=max_iter, stall=stall, singular=1e-12, accept=accept
        )

    #: Newton steps taken past the solve's tolerance while each halves the loops' residual.
    POLISH_STEPS = POLISH_STEPS

    def _polish(self, theta, phi, eta, Jeta, res):
        """``(φ, residual)`` after up to :data:`POLISH_STEPS` more Newton steps, each kept only if it
        halves the residual: the loops closed to round-off, not to the solve's tolerance (a residual
        of 1e-12 of the length scale left Jω of a translational platform at ~1e-13, round-off that
        the rank decision then counted). The last evaluation is left at the returned φ."""
        for _ in range(self.POLISH_STEPS):
            if res == 0:
                break
            cand = phi - np.linalg.lstsq(Jeta[:, self._n :], eta, rcond=None)[0]
            eta2, _, Jeta2 = self._full(theta, cand)
            res2 = float(np.linalg.norm(eta2))
            if not res2 <= 0.5 * res:
                self._full(theta, phi)
                break
            phi, eta, Jeta, res = cand, eta2, Jeta2, res2
        return phi, res

    def _full(self, theta, phi):
        q = np.concatenate([np.asarray(theta, float), np.asarray(phi, float)])
        Jp, Jeta = self._evaluate(q)
        return self._last[0], Jp, Jeta

    def loop_equations(self, theta, phi) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(η, Jηθ, Jηφ)`` at (θ, φ): all 6 (L − 1) loop equations (least-squares form, not projected)."""
        theta, phi = self.check_configuration(theta, phi)
        eta, _, Jeta = self._full(theta, phi)
        return eta, Jeta[:, : self._n], Jeta[:, self._n :]

    def loop_residual(self, theta, phi) -> np.ndarray:
        """The loop equations η(θ, φ) (6 per leg after the first); zero when the loops close."""
        theta, phi = self._floats(theta, phi)
        return self._full(theta, phi)[0]

    def joint_frames(self, theta, phi) -> list[list[tuple[np.ndarray, np.ndarray]]]:
        """Per leg, the pose ``(R, p)`` of the frame each joint moves in (the product of the joints
        before it), then the leg's end: ``len(leg) + 1`` poses per leg, the first the identity."""
        q = np.concatenate([np.asarray(theta, float), np.asarray(phi, float)])
        out = []
        for i, leg in enumerate(self.legs):
            R, p = np.eye(3), np.zeros(3)
            frames = [(R, p)]
            for k, j in enumerate(leg):
                Rk, pk = screw_exp(j.screw, q[self._var[(i, k)]] - j.home)
                R, p = R @ Rk, R @ pk + p
                frames.append((R, p))
            out.append(frames)
        return out

    def platform_pose(self, theta, phi, leg: int = 0) -> np.ndarray:
        """The 4×4 platform pose through leg ``leg`` (0-based) at (θ, φ)."""
        theta, phi = self._floats(theta, phi)
        self._full(theta, phi)
        R, p = self._last[1][leg]
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, p
        return T

    def _newton(self, theta, phi, tol, max_iter):
        phi = np.asarray(phi, dtype=float).copy()
        res = math.inf
        for it in range(max_iter + 1):
            eta, _, Jeta = self._full(theta, phi)
            res = float(np.linalg.norm(eta))
            if res <= tol:
                R0 = self._last[1][0][0]
                if all(np.abs(Ri - R0).max() < 1e-6 for Ri, _ in self._last[1]):
                    phi, res = self._polish(theta, phi, eta, Jeta, res)
                    return PassiveSolution(phi, it, res)
                break  # a spurious zero of the minimal form (a half-turn): not closed
            if it == max_iter:
                break
            A = Jeta[:, self._n :]
            s = np.linalg.svd(A, compute_uv=False)
            if s[-1] <= 1e-12 * s[0]:
                raise SingularConfigurationError(
                    f"{self.name}: Jηφ loses rank at φ = {np.round(phi, 6).tolist()} (a gain singularity "
                    "or a bad start); the passive solve cannot proceed"
                )
            step = np.linalg.lstsq(A, eta, rcond=None)[0]
            big = float(np.abs(step).max())
            if big > 0.5:
                step *= 0.5 / big
            phi -= step
            if not np.isfinite(phi).all():
                break
        raise ConvergenceError(
            f"{self.name}: the passive solve did not converge (residual {res:.3g}); the actuated values "
            "may be outside the workspace"
        )

    def solve_passive(self, theta, phi0=None, *, kind: str = "float", tol=None, max_iter: int = 60):
        """The passive values closing the loops at the actuated values θ (Gauss–Newton, least squares).

        From ``phi0`` if given; otherwise by continuation from the home pose (the actuated
        values moved towards θ in steps of at most 0.1, each solve starting from the last),
        so the solution is on the assembly branch of home. ``kind="mpmath"``: that float
        solution refined by Gauss–Newton at the working precision (the geometry's decimals taken
        exactly, see :meth:`jacobian`), to ``tol`` (default ``10^(5 − dps)`` times the length scale).

        Raises:
            ConvergenceError, SingularConfigurationError: as for
                :meth:`ClosedLoopMechanism.solve_passive`.
            InputError: ``kind="sympy"`` (the loops are not solved exactly: give exact passive
                values to :meth:`jacobian`).
        """
        if kind == "mpmath":
            return self._solve_passive_mpmath(theta, phi0, tol, max_iter)
        if kind == "sympy":
            raise InputError(
                f"kind: {self.name}'s loops are not solved exactly; give exact passive values that close them "
                "(e.g. from the geometry) to jacobian(..., kind='sympy'), or solve with kind='mpmath'"
            )
        if kind != "float":
            raise InputError(f"kind: expected 'float', 'mpmath' or 'sympy', got {kind!r}")
        theta, phi0 = self._floats(theta, phi0)
        scale = max(1.0, float(np.abs(self.legs_scale())))
        tol = 1e-12 * scale if tol is None else float(tol)
        theta = np.asarray(theta, float)
        if phi0 is not None:
            return self._newton(theta, phi0, tol, max_iter)
        start = self._home[: self._n]
        steps = continuation_steps(self.name, theta, start)
        phi, its = self._home[self._n :], 0
        if self._home_null is not None and np.any(theta != start):
            phi = self._leave_singular_home(start + (theta - start) / steps)
        for s in range(1, steps + 1):
            t = start + (theta - start) * (s / steps)
            sol = self._newton(t, phi, tol if s == steps else 1e-9 * scale, max_iter)
            phi, its = sol.phi, its + sol.iterations
        return PassiveSolution(phi, its, sol.residual)

    def legs_scale(self) -> float:
        """A length scale of the mechanism (the largest coordinate of a joint point or the platform)."""
        pts = [np.abs(j.point).max() for leg in self.legs for j in leg if j.point is not None]
        return max(pts + [float(np.abs(self._Mp).max()), 1e-300])

    # -- loop closure ---------------------------------------------------------
    def _closure_float(self) -> tuple[float, ...]:
        """:meth:`loop_closure` from the poses of the last float evaluation (``self._last``)."""
        eta, poses = self._last
        scale = self.legs_scale()
        R0 = poses[0][0]
        out = []
        for i in range(1, len(self.legs)):
            RD = poses[i][0] @ R0.T
            a = eta[6 * (i - 1) : 6 * (i - 1) + 3]
            ang = math.atan2(float(np.linalg.norm(a)), (float(np.trace(RD)) - 1) / 2)
            out += [ang, float(np.linalg.norm(eta[6 * (i - 1) + 3 : 6 * i])) / scale]
        return tuple(out)

    def jacobian_blocks(self, theta, phi, kind: str = "float"):
        """``(Jηθ, Jηφ, Jωθ, Jωφ, Jvθ, Jvφ)`` at (θ, φ): the loop equations projected onto their
        range at home (Jηφ square), and the platform's twist through the first leg; in ``kind``
        (``"float"``, ``"mpmath"`` or ``"sympy"``: object arrays, the projection's doubles exactly).

        Raises:
            LoopClosureError: (θ, φ) does not close the loops (:meth:`check_closure`).
        """
        n = self._n
        if kind == "float":
            theta, phi = self._floats(theta, phi)
            _, Jp, Jeta = self._full(theta, phi)
            self.check_closure(theta, phi, errors=self._closure_float(), exact=False)
            E = self._P.T @ Jeta
            return E[:, :n], E[:, n:], Jp[:3, :n], Jp[:3, n:], Jp[3:, :n], Jp[3:, n:]
        if kind not in ("mpmath", "sympy"):
            raise InputError(f"kind: expected 'float', 'mpmath' or 'sympy', got {kind!r}")
        theta, phi = self._values(theta, phi)
        Jp, Jeta, *_ = self._evaluate_closed(theta, phi, kind)
        E = self._tidy(convert(self._P.T, kind) @ Jeta, kind)
        Jp = self._tidy(Jp, kind)
        return E[:, :n], E[:, n:], Jp[:3, :n], Jp[:3, n:], Jp[3:, :n], Jp[3:, n:]

    def leg_twists(self, theta, phi, kind: str = "float") -> list[np.ndarray]:
        """Per leg, the twists ``[ω; v]`` of its joints at (θ, φ) (6 × k, the leg's joint order,
        actuated and passive), in ``kind``; the loops must close (:meth:`check_closure`)."""
        if kind == "float":
            theta, phi = self._floats(theta, phi)
            self._full(theta, phi)
            self.check_closure(theta, phi, errors=self._closure_float(), exact=False)
            cols = [{v: V[0] for v, V in c.items()} for c in self._cols]
        else:
            theta, phi = self._values(theta, phi)
            self._evaluate_closed(theta, phi, kind)
            cols = self._kind_cols
        out = [np.stack([cols[i][self._var[(i, k)]] for k in range(len(leg))], -1) for i, leg in enumerate(self.legs)]
        return [self._tidy(T, kind) for T in out]

    def _x(self, theta, phi):
        eta, Jp, Jeta = self._full(theta, phi)
        self.check_closure(theta, phi, errors=self._closure_float(), exact=False)
        A, B = Jeta[:, self._n :], Jeta[:, : self._n]
        s = np.linalg.svd(A, compute_uv=False)
        if s[-1] <= 1e-13 * s[0]:
            raise SingularConfigurationError(
                f"{self.name}: Jηφ loses rank at this configuration (a gain singularity); the equivalent "
                "Jacobian does not exist there"
            )
        X = np.linalg.lstsq(A, B, rcond=None)[0]
        return X, Jp

    def _x_kind(self, Jeta, kind: str):
        """``X = Jηφ⁺ Jηθ`` in ``kind``: least squares by Householder QR (mpmath), or exactly from
        independent rows of the loop equations (SymPy; at a closed configuration they are consistent)."""
        n, m = self._n, self._m
        singular = SingularConfigurationError(
            f"{self.name}: Jηφ loses rank at this configuration (a gain singularity); the equivalent "
            "Jacobian does not exist there"
        )
        if kind == "mpmath":
            be = _mp()
            _, sv, _ = be.svd(Jeta[:, n:])
            if min(sv) <= mpmath.mpf(10) ** (10 - mpmath.mp.dps) * max(sv):
                raise singular
            return be.solve_lstsq(Jeta[:, n:], Jeta[:, :n])
        J = sympy.Matrix(self._tidy(Jeta, kind).tolist())
        A, B = J[:, n:], J[:, :n]
        _, rows = A.T.rref()
        if len(rows) < m:
            raise singular
        X = A.extract(list(rows), list(range(m))).LUsolve(B.extract(list(rows), list(range(n))))
        return np.array(X.applyfunc(sympy.simplify).tolist(), dtype=object)

    def jacobian(self, config=None, passive=None, kind: str = "float") -> Dual:
        """The equivalent dual Jacobian (eq. 16, ``X = Jηφ⁺ Jηθ``) at the actuated values θ.

        ``kind="mpmath"`` and ``"sympy"`` evaluate the loops in that kind: the product of
        exponentials of the legs with the geometry's decimals taken exactly (each float's
        shortest repr: a file's ``0.4`` is 2/5) and the axes made exactly unit. mpmath solves the
        passive values if not given (:meth:`solve_passive`); SymPy needs exact passive values that
        close the loops exactly (checked at 50 digits).

        Raises:
            LoopClosureError: ``passive`` does not close the loops (:meth:`check_closure`).
            SingularConfigurationError: Jηφ loses rank (a gain singularity).
        """
        if kind not in ("float", "mpmath", "sympy"):
            raise InputError(f"kind: expected 'float', 'mpmath' or 'sympy', got {kind!r}")
        theta, phi = self._values(self.default_actuated if config is None else config, passive)
        if kind != "float":
            if phi is None:
                phi = self.solve_passive(theta, kind=kind).phi
            Jp, Jeta, *_ = self._evaluate_closed(theta, phi, kind)
            X = self._x_kind(Jeta, kind)
            n = self._n
            J = self._tidy(Jp[:, :n] - Jp[:, n:] @ X, kind)
            return Dual(J[:3], J[3:])
        theta, phi = self._floats(theta, phi)
        if phi is None:
            phi = self.solve_passive(theta).phi
        X, Jp = self._x(theta, phi)
        n = self._n
        J = Jp[:, :n] - Jp[:, n:] @ X
        return Dual(J[:3], J[3:])

    def reference_scale(self, config=None, passive=None) -> tuple[float, float]:
        """The largest single term of the sums of eq. (16) (:func:`~screwsym.mechanisms.base.loop_reference_scale`):
        the joint screws of the legs times their rates, which cannot cancel, at (θ, φ) (φ solved if omitted).

        Raises:
            LoopClosureError: ``passive`` does not close the loops (:meth:`check_closure`).
        """
        theta, phi = self._floats(self.default_actuated if config is None else config, passive)
        if phi is None:
            phi = self.solve_passive(theta).phi
        X, Jp = self._x(theta, phi)
        n = self._n
        return loop_reference_scale(Jp[:3, :n], Jp[:3, n:], Jp[3:, :n], Jp[3:, n:], X, self.passive_groups)

    @property
    def passive_groups(self) -> list[list[int]]:
        """The passive joints as groups of passive columns: consecutive passive revolutes of a
        leg through one point (a spherical or universal joint) are one joint, every other passive
        joint its own (the terms of :func:`~screwsym.mechanisms.base.loop_reference_scale`)."""
        groups: list[list[int]] = []
        prev = None
        for i, k, j in self._joints:
            if j.actuated:
                prev = None
                continue
            col = self._var[(i, k)] - self._n
            if (
                prev is not None
                and prev[0] == i
                and j.kind == prev[1].kind == "revolute"
                and np.array_equal(j.point, prev[1].point)
            ):
                groups[-1].append(col)
            else:
                groups.append([col])
            prev = (i, j)
        return groups

    def generic_ranks(self, *, samples: int = 4, seed: int = 0, spread: float = 0.2) -> tuple[int, int]:
        """The generic ``(r0, t0)`` near the default configuration."""
        return estimate_generic_ranks(self, samples=samples, seed=seed, spread=spread)
