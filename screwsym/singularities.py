"""Singularities (paper section 4, MATH.md section 5): loss and gain, numeric and exact.

* **Loss** (:func:`loss_singularity`): the end effector cannot twist about some screws in
  spite of full actuation. The rotational DOF are ``r = rank Jω`` (the non-zero eigenvalues
  of g), the translational DOF ``t = rank B`` with ``B = Jv N`` the dual parts of the
  pure-translation twists (N an orthonormal basis of null Jω), and ``n − r − t`` joint
  motions are self-motions (``Ĵθ = 0``). Against the expected (generic) ``(r0, t0)`` the
  report gives the lost rotational and translational DOF and the twists no longer
  attainable: rotations about any axis parallel to a unit ``s`` in null(Jωᵀ), and pure
  translations ``0 + εu`` for unit ``u`` in null(Bᵀ).
* **Gain** (:func:`gain_twists`): Jηφ loses rank; with the actuators locked the passive
  joints move along ``φ̇ ∈ null(Jηφ)`` and the end effector twists about
  ``V = Jωφ φ̇ + ε Jvφ φ̇`` (eq. 14).
* :func:`classify` does both for a built-in or user mechanism at a configuration;
  :func:`sweep` classifies a grid of configurations (batched through the generated
  kernels for 2- and 3-DOF systems) and :meth:`SweepResult.plot` draws the singular sets.

Decisions are those of :func:`screwsym.analyze` (:mod:`screwsym.policy`): singular values of
Jω and of B at the round-off level ``rtol`` (default ``32·max(n, 3)·eps``), relative to
reference magnitudes of Jω and Jv — those of Ĵ itself for a serial chain, and for a closed
loop those of the terms of eq. (16) (``Jωθ`` and ``Jωφ Jηφ⁻¹ Jηθ``), so that a Ĵ that
cancels to ~1e-17 is recognised as lost rather than rescaled into a full rank. SymPy input
is decided exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mpmath
import numpy as np
import sympy

from . import policy
from .dual import Dual
from .errors import ConvergenceError, InputError, SingularConfigurationError
from .jacobians import ClosedLoopMechanism, from_array
from .kinds import backend as backend_for
from .numbers import json_number
from .principal import Analysis, analyze

__all__ = [
    "GainSingularity",
    "gain_twists",
    "LossSingularity",
    "loss_singularity",
    "reference_scale",
    "generic_ranks",
    "SingularityReport",
    "classify",
    "SweepResult",
    "sweep",
]


# --------------------------------------------------------------------------- loss


@dataclass(frozen=True)
class LossSingularity:
    """DOF counts at a configuration and what is lost against the expected ones.

    Attributes:
        n: number of actuated joints.
        rotational, translational, self_motion: r = rank Jω, t = rank B, n − r − t.
        expected: the generic ``(r0, t0)`` of the manipulator.
        lost_rotational, lost_translational: ``max(0, r0 − r)``, ``max(0, t0 − t)``.
        lost: DOF lost in all, ``max(0, r0 + t0 − r − t)`` (a rotation can turn into a
            translation: then a rotational DOF is lost but none in all).
        unattainable_rotations: ``(3, k)`` unit directions s: no attainable twist has an
            angular velocity component along s (null Jωᵀ).
        unattainable_translations: ``(3, j)`` unit u: the pure translation ``0 + εu`` is not
            attainable (null Bᵀ).
        self_motions: ``(n, s)`` orthonormal joint rates with ``Ĵθ = 0``.
        analysis: the principal-twist analysis at the configuration (same tolerances).
    """

    n: int
    rotational: int
    translational: int
    self_motion: int
    expected: tuple[int, int]
    lost_rotational: int
    lost_translational: int
    lost: int
    unattainable_rotations: np.ndarray
    unattainable_translations: np.ndarray
    self_motions: np.ndarray
    analysis: Analysis | None = None

    @property
    def singular(self) -> bool:
        """A loss singularity: a rotational or translational DOF, or DOF in all, is lost."""
        return bool(self.lost or self.lost_rotational or self.lost_translational)

    @property
    def lost_twists(self) -> tuple[Dual, ...]:
        """The lost twists as principal twists: ``0 + εu`` (pitch ∞) for each lost translation
        direction, then ``s + ε0`` for each lost rotation direction (any parallel axis and any
        pitch is lost with it)."""
        out = []
        U = self.unattainable_translations
        z = np.zeros(3, dtype=U.dtype)
        if self.lost_translational or self.lost:
            out += [Dual(z, U[:, j], _checked=True) for j in range(U.shape[1])]
        S = self.unattainable_rotations
        if self.lost_rotational:
            out += [Dual(S[:, j], np.zeros(3, dtype=S.dtype), _checked=True) for j in range(S.shape[1])]
        return tuple(out)

    def to_dict(self) -> dict:
        def mat(a):
            return [[_num(x) for x in col] for col in np.asarray(a, dtype=object).T]

        return {
            "singular": self.singular,
            "rotational": self.rotational,
            "translational": self.translational,
            "self_motion": self.self_motion,
            "expected": list(self.expected),
            "lost_rotational": self.lost_rotational,
            "lost_translational": self.lost_translational,
            "lost": self.lost,
            "unattainable_rotations": mat(self.unattainable_rotations),
            "unattainable_translations": mat(self.unattainable_translations),
            "self_motions": mat(self.self_motions),
        }


_num = json_number


def _full_rank_expectation(n: int) -> tuple[int, int]:
    r0 = min(n, 3)
    return r0, min(n, 6) - r0


def loss_singularity(
    J,
    *,
    expected: tuple[int, int] | None = None,
    kind: str | None = None,
    rtol=None,
    scale: tuple | None = None,
    dps: int = 50,
    with_analysis: bool = True,
) -> LossSingularity:
    """Loss-singularity classification of a dual Jacobian.

    Args:
        J: ``(6, n)`` [ω; v] array or dual ``(3, n)`` Jacobian (SymPy entries: exact).
        expected: the generic ``(r0, t0)``; default full rank, ``(min(n, 3), min(n, 6) − r0)``
            (:func:`generic_ranks` gives a mechanism's own).
        kind: ``"float"``, ``"mpmath"`` or ``"sympy"`` (default: that of J).
        rtol: relative rank tolerance (see the module docstring); default the round-off level.
        scale: ``(jw_scale, jv_scale)`` reference magnitudes of Jω and Jv; default those of Ĵ.
        with_analysis: also run :func:`screwsym.analyze` with the same tolerances.
    """
    Jd = from_array(J)
    if Jd.ndim != 2:
        raise InputError(f"J: one configuration at a time (shape (3, n)), got {Jd.shape}; use sweep() for many")
    k = kind or Jd.kind
    if k == "mpmath":
        with mpmath.workdps(dps):
            return _loss(Jd, expected, k, rtol, scale, dps, with_analysis)
    return _loss(Jd, expected, k, rtol, scale, dps, with_analysis)


def _complement(be, M, rank: int):
    """An orthonormal basis (columns) of the orthogonal complement of range(M) in R³ (M 3 × c)."""
    if be.kind == "sympy":
        return be.nullspace(M.T) if M.shape[1] else be.asarray(np.eye(3, dtype=int))
    if M.shape[1] == 0:
        return be.asarray(np.eye(3))
    U, _, _ = be.svd(M)
    return U[:, rank:]


def _loss(Jd, expected, k, rtol, scale, dps, with_analysis):
    from .dual import to_kind
    from .principal import decide

    if Jd.kind == "float" and k == "mpmath" and rtol is None:
        rtol = policy.default_rtol(Jd.shape[-1])  # doubles are known to float precision (as analyze)
    if Jd.kind != k:
        Jd = to_kind(Jd, k)
    # the decisions of analyze itself (screwsym.policy): rank of Jω, translations, self-motions
    be, Jw, Jv, dec = decide(Jd, k, rtol, scale)
    n = Jw.shape[1]
    r = dec.r
    T = [th for th, kd in zip(dec.thetas, dec.kinds, strict=True) if kd == "translation"]
    selfm = [th for th, kd in zip(dec.thetas, dec.kinds, strict=True) if kd == "self-motion"]
    t = len(T)
    dt = float if be.kind == "float" else object
    S = _complement(be, Jw, r)  # 3 × (3 − r): directions no attainable ω has a component along
    BT = Jv @ np.stack(T, -1) if T else np.zeros((3, 0), dtype=dt)
    U = _complement(be, BT, t)  # 3 × (3 − t): pure translations not attainable
    self_m = np.stack(selfm, -1) if selfm else np.zeros((n, 0), dtype=dt)
    r0, t0 = expected if expected is not None else _full_rank_expectation(n)
    S = np.stack([be.canonical_sign(S[:, j]) for j in range(S.shape[1])], -1) if S.shape[1] else S
    U = np.stack([be.canonical_sign(U[:, j]) for j in range(U.shape[1])], -1) if U.shape[1] else U
    ana = analyze(Jd, kind=k, dps=dps, rtol=rtol, scale=scale) if with_analysis else None
    return LossSingularity(
        n=n,
        rotational=r,
        translational=t,
        self_motion=len(selfm),
        expected=(int(r0), int(t0)),
        lost_rotational=max(0, r0 - r),
        lost_translational=max(0, t0 - t),
        lost=max(0, r0 + t0 - r - t),
        unattainable_rotations=S,
        unattainable_translations=U,
        self_motions=self_m,
        analysis=ana,
    )


def reference_scale(mech, theta, phi=None) -> tuple[float, float]:
    """``(jw_scale, jv_scale)``: the magnitudes rank decisions are relative to (``mech.reference_scale``).

    For a closed loop, the magnitudes of the terms of eq. (16) at (θ, φ):
    ``max(|Jωθ|, |Jωφ X|)`` and ``max(|Jvθ|, |Jvφ X|)`` with ``X = Jηφ⁻¹ Jηθ``, the size Ĵ
    would have without cancellation; for a serial chain ``max|Jω|``, ``max|Jv|`` of Ĵ.
    """
    return mech.reference_scale(theta, phi)


def _mechanism_jacobian(mech, config):
    """(J, scale, theta, phi) of a mechanism at ``config`` (default: its default configuration)."""
    theta = tuple(mech.default_configuration if config is None else config)
    if not mech.n_passive:
        return mech.jacobian(theta), mech.reference_scale(theta), theta, None
    theta = [float(x) for x in theta]
    phi = mech.solve_passive(theta).phi
    return mech.jacobian(theta, phi), mech.reference_scale(theta, phi), tuple(theta), phi


def generic_ranks(mech, *, samples: int = 4, seed: int = 0, spread: float = 0.2) -> tuple[int, int]:
    """The generic ``(r0, t0)`` of a mechanism (``mech.generic_ranks``): the largest ranks over
    random configurations near its default one (closed loops: actuated values perturbed by
    ``spread``, passive solved)."""
    if isinstance(mech, str):
        from .mechanisms import get

        mech = get(mech)
    return mech.generic_ranks(samples=samples, seed=seed, spread=spread)


@dataclass(frozen=True)
class GainSingularity:
    """The gained DOF at a configuration.

    Attributes:
        gained: nullity of Jηφ (0 away from a gain singularity).
        passive_rates: the basis φ̇ of null(Jηφ), one column each (orthonormal).
        twists: the gained twists ``Jωφ φ̇ + ε Jvφ φ̇`` (dual 3-vectors), one per column.
    """

    gained: int
    passive_rates: np.ndarray
    twists: tuple[Dual, ...]


def gain_twists(mech: ClosedLoopMechanism, theta, phi, *, rtol: float | None = None) -> GainSingularity:
    """The gained DOF and twists of a closed-loop mechanism at (θ, φ).

    Args:
        mech: the mechanism.
        theta, phi: the configuration. SymPy numbers (e.g. ``Rational``, ``sqrt``,
            ``acos(...)``) give an exact result; floats give one with rank decided at
            ``rtol`` (default 1e-10) relative to ``max|Jηφ|``.
    """
    theta, phi = mech.check_configuration(theta, phi)  # numbers only: a string is a KindError, never parsed
    exact = any(isinstance(x, sympy.Basic) for x in list(theta) + list(phi))
    if exact:
        sub = dict(zip(mech.variables, [sympy.sympify(x, strict=True) for x in list(theta) + list(phi)], strict=True))
        _, Jeph = mech.constraint_jacobians()
        Jw, Jv = mech.twist_jacobians()
        n = mech.n_actuated
        A = np.array(Jeph.subs(sub).applyfunc(sympy.simplify).tolist(), dtype=object)
        Jwp = np.array(Jw[:, n:].subs(sub).tolist(), dtype=object)
        Jvp = np.array(Jv[:, n:].subs(sub).tolist(), dtype=object)
        be = backend_for("sympy")
        N = be.nullspace(A)
        tw = []
        for j in range(N.shape[1]):
            x = N[:, j]
            tw.append(
                Dual(
                    np.array([sympy.simplify(e) for e in Jwp @ x], dtype=object),
                    np.array([sympy.simplify(e) for e in Jvp @ x], dtype=object),
                    _checked=True,
                )
            )
        return GainSingularity(N.shape[1], N, tuple(tw))
    _, Jeph, _, Jwp, _, Jvp = mech.jacobian_blocks(theta, phi)
    be = backend_for("float", rtol)
    N = be.nullspace(Jeph)
    tw = tuple(Dual(Jwp @ N[:, j], Jvp @ N[:, j]) for j in range(N.shape[1]))
    return GainSingularity(N.shape[1], N, tw)


# --------------------------------------------------------------------------- classification


@dataclass(frozen=True)
class SingularityReport:
    """Loss and gain at one configuration of a mechanism (:func:`classify`).

    Attributes:
        name: the mechanism's name.
        actuated, passive: the configuration (passive ``None`` for a serial chain).
        loss: the loss classification, or ``None`` at a gain singularity (eq. 16 has no
            equivalent Jacobian there).
        gain: the gained DOF and twists (closed loops), else ``None``.
    """

    name: str
    actuated: tuple
    passive: tuple | None
    loss: LossSingularity | None
    gain: GainSingularity | None

    @property
    def kind(self) -> str:
        """``"gain"``, ``"loss"``, ``"loss+gain"`` or ``"regular"``."""
        g = bool(self.gain and self.gain.gained)
        lo = bool(self.loss and self.loss.singular)
        return {(True, True): "loss+gain", (True, False): "gain", (False, True): "loss"}.get((g, lo), "regular")

    def to_dict(self) -> dict:
        gain = None
        if self.gain is not None:
            gain = {
                "gained": self.gain.gained,
                "passive_rates": [
                    [_num(x) for x in col] for col in np.asarray(self.gain.passive_rates, dtype=object).T
                ],
                "twists": [[_num(x) for x in list(V.re) + list(V.du)] for V in self.gain.twists],
            }
        return {
            "name": self.name,
            "kind": self.kind,
            "actuated": [_num(x) for x in self.actuated],
            "passive": None if self.passive is None else [_num(x) for x in self.passive],
            "loss": None if self.loss is None else self.loss.to_dict(),
            "gain": gain,
        }

    def table(self, digits: int = 6) -> str:
        def f(x):
            v = _num(x)
            return "0" if abs(v) < 10.0 ** (-digits - 3) else f"{v:.{digits}g}"

        def vec(v):
            return "(" + ", ".join(f(x) for x in v) + ")"

        lines = [f"# {self.name}: {self.kind}"]
        lines.append("actuated " + vec(self.actuated))
        if self.passive is not None:
            lines.append("passive  " + vec(self.passive))
        L = self.loss
        if L is not None:
            r0, t0 = L.expected
            lines.append(
                f"loss: rotational DOF {L.rotational} of {r0}, translational DOF {L.translational} of {t0}"
                + (f", {L.self_motion} self-motion(s)" if L.self_motion else "")
            )
            if L.singular:
                lines.append(
                    f"  lost: {L.lost_rotational} rotational, {L.lost_translational} translational, {L.lost} in all"
                )
                for V in L.lost_twists:
                    lines.append(f"  lost twist {vec(V.re)} + ε{vec(V.du)}")
                for j in range(L.self_motions.shape[1]):
                    lines.append(f"  self-motion θ̇ = {vec(L.self_motions[:, j])}")
        else:
            lines.append("loss: not defined at a gain singularity (Jηφ is singular)")
        G = self.gain
        if G is not None:
            lines.append(f"gain: {G.gained} gained DOF")
            for j, V in enumerate(G.twists):
                lines.append(f"  gained φ̇ = {vec(G.passive_rates[:, j])}: twist {vec(V.re)} + ε{vec(V.du)}")
        return "\n".join(lines)


def classify(mech, config=None, *, passive=None, rtol=None, expected=None) -> SingularityReport:
    """Loss and gain classification of a mechanism at a configuration.

    Args:
        mech: a built-in name or a :class:`~screwsym.mechanisms.base.Mechanism` (serial
            chain, closed loop, or a mechanism file's, :func:`screwsym.io.load_mechanism`).
        config: joint values (serial) or actuated values (closed loop); default: the
            mechanism's default configuration.
        passive: the passive values of a closed loop; default: solved (Newton), and the
            analysis is then in floats. Exact (SymPy) ``config`` with exact ``passive`` gives
            an exact analysis.
        expected: the generic ``(r0, t0)``; default ``mech.generic_ranks()``.

    Raises:
        KindError: a configuration value is not a number (text is never parsed).
    """
    from .mechanisms import get

    if isinstance(mech, str):
        mech = get(mech)
    exp = expected if expected is not None else mech.generic_ranks()
    if not mech.n_passive:
        q = tuple(mech.default_configuration if config is None else config)
        J = mech.jacobian(list(q), passive)
        return SingularityReport(mech.name, q, None, loss_singularity(J, expected=exp, rtol=rtol), None)
    theta = mech.default_configuration if config is None else config
    theta, passive = mech.check_configuration(theta, passive)  # numbers only, never text
    theta = tuple(theta)
    if passive is None:
        # the passive values are solved numerically: the analysis is then in floats
        theta = tuple(float(x) for x in theta)
        passive = tuple(float(x) for x in mech.solve_passive(list(theta)).phi)
    exact = any(isinstance(x, sympy.Basic) for x in list(theta) + list(passive))
    passive = tuple(passive)
    gain = gain_twists(mech, list(theta), list(passive), rtol=rtol)
    loss = None
    if not gain.gained:
        if exact:
            sub = dict(zip(mech.variables, [sympy.sympify(x, strict=True) for x in theta + passive], strict=True))
            Js = mech.jacobian_symbolic()
            J = Dual(
                np.array([[sympy.simplify(x.subs(sub)) for x in row] for row in Js.re], dtype=object),
                np.array([[sympy.simplify(x.subs(sub)) for x in row] for row in Js.du], dtype=object),
            )
            loss = loss_singularity(J, expected=exp)
        else:
            th = [float(x) for x in theta]
            ph = [float(x) for x in passive]
            J = mech.jacobian(th, ph)
            loss = loss_singularity(J, expected=exp, rtol=rtol, scale=mech.reference_scale(th, ph))
    return SingularityReport(mech.name, theta, passive, loss, gain)


# --------------------------------------------------------------------------- sweeps


@dataclass(frozen=True)
class SweepResult:
    """A grid of configurations classified (:func:`sweep`).

    Arrays have the grid's shape (one axis per swept variable).

    Attributes:
        name: the mechanism's name.
        variables: indices of the swept actuated (or joint) variables.
        values: the grid values, one 1-D array per swept variable.
        base: the configuration the other variables keep.
        expected: the generic ``(r0, t0)``.
        assembled: the loops close there (closed loops; always true for serial chains).
        rotational, translational, self_motion: DOF counts (−1 where not defined).
        gain_measure: ``det Jηφ`` over the product of its row norms (closed loops; its zero
            set is the gain singularity, and it changes sign across it); NaN where not assembled.
        rotation_measure: the r0-th singular value of Jω over the reference magnitude (its
            zero set is a loss of a rotational DOF); NaN where not defined.
        translation_measure: the t0-th singular value of B over the reference magnitude.
        boundary: ``(K, v + 1)`` rows ``(swept values..., gain measure)``: where the assembly
            branch ends between grid points (closed loops; empty when nothing ends inside the
            grid). A gain measure near 0 there is a fold: a gain singularity.
    """

    name: str
    variables: tuple[int, ...]
    values: tuple[np.ndarray, ...]
    base: tuple
    expected: tuple[int, int]
    assembled: np.ndarray
    rotational: np.ndarray
    translational: np.ndarray
    self_motion: np.ndarray
    gain_measure: np.ndarray
    rotation_measure: np.ndarray
    translation_measure: np.ndarray
    boundary: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    extra: dict = field(default_factory=dict)

    @property
    def loss(self) -> np.ndarray:
        """Grid points classified as loss singularities (at ``rtol``)."""
        r0, t0 = self.expected
        ok = self.rotational >= 0
        return ok & ((self.rotational < r0) | (self.translational < t0) | (self.self_motion > 0))

    def plot(self, path, *, title: str | None = None, dpi: int | None = None):
        """Draw the singular sets (:func:`screwsym.figures.sweep_figure`; PNG/PDF by suffix)."""
        from .figures import sweep_figure

        return sweep_figure(self, path, title=title, dpi=dpi)

    def to_dict(self) -> dict:
        """The per-point data and the located branch ends, JSON-ready (NaN → ``None``).

        ``grid`` has one list of values per swept variable; the per-point arrays
        (``assembled``, ``rotational``, ``translational``, ``self_motion``, ``loss`` and the three
        measures) are nested lists of the grid's shape (first index: first variable).
        ``boundary`` rows are ``{"at": [values...], "gain_measure": m, "fold": |m| < 0.05}``.
        """

        def arr(a):
            a = np.asarray(a)
            if a.dtype.kind == "f":
                return np.where(np.isfinite(a), a, np.nan).astype(object).tolist() if a.size else []
            return a.tolist()

        def clean(x):
            if isinstance(x, list):
                return [clean(v) for v in x]
            if isinstance(x, float) and not np.isfinite(x):
                return None
            return x

        b = np.asarray(self.boundary, float).reshape(-1, len(self.values) + 1)
        return {
            "name": self.name,
            "variables": [int(i) for i in self.variables],
            "labels": [str(x) for x in (self.extra.get("labels") or [])],
            "base": [float(x) for x in self.base],
            "expected": [int(x) for x in self.expected],
            "shape": [int(len(v)) for v in self.values],
            "grid": [[float(x) for x in v] for v in self.values],
            "assembled": np.asarray(self.assembled, bool).tolist(),
            "rotational": np.asarray(self.rotational, int).tolist(),
            "translational": np.asarray(self.translational, int).tolist(),
            "self_motion": np.asarray(self.self_motion, int).tolist(),
            "loss": np.asarray(self.loss, bool).tolist(),
            "gain_measure": clean(arr(self.gain_measure)),
            "rotation_measure": clean(arr(self.rotation_measure)),
            "translation_measure": clean(arr(self.translation_measure)),
            "boundary": [
                {
                    "at": [float(x) for x in row[:-1]],
                    "gain_measure": None if not np.isfinite(row[-1]) else float(row[-1]),
                    "fold": bool(np.isfinite(row[-1]) and abs(row[-1]) < 0.05),
                }
                for row in b
            ],
        }

    _POINT_FIELDS = (
        "assembled",
        "rotational",
        "translational",
        "self_motion",
        "loss",
        "gain_measure",
        "rotation_measure",
        "translation_measure",
    )

    def save(self, path) -> list:
        """Write the per-point data and the branch ends to ``path`` (``.npz`` or ``.csv``).

        ``.npz``: arrays ``grid0`` (``grid1``), the per-point arrays of the grid's shape,
        ``variables``, ``base``, ``expected`` and ``boundary`` (K, v + 1). ``.csv``: one row per
        grid point (the swept values, then the per-point fields; empty where undefined), and
        the branch ends in ``<stem>-boundary.csv`` (the swept values, ``gain_measure``,
        ``fold``). Files are replaced atomically; the folder must exist. Returns the paths.

        Raises:
            InputError: another suffix.
        """
        import csv
        import io as _io

        from .latex import atomic_write

        path = Path(path)
        labels = [str(x) for x in (self.extra.get("labels") or [f"q{i}" for i in self.variables])]
        cols = [f"x{k}" for k in range(len(self.values))]
        b = np.asarray(self.boundary, float).reshape(-1, len(self.values) + 1)
        suffix = path.suffix.lower()
        if suffix == ".npz":
            buf = _io.BytesIO()
            arrays = {f"grid{k}": np.asarray(v, float) for k, v in enumerate(self.values)}
            arrays.update({f: np.asarray(getattr(self, f)) for f in self._POINT_FIELDS})
            arrays.update(
                variables=np.asarray(self.variables, int),
                labels=np.asarray(labels, dtype="U"),
                base=np.asarray(self.base, float),
                expected=np.asarray(self.expected, int),
                boundary=b,
            )
            np.savez(buf, **arrays)
            return [atomic_write(path, buf.getvalue())]
        if suffix != ".csv":
            raise InputError(f"sweep output: expected a .npz or .csv file, got {path.name!r}")

        def cell(x):
            if isinstance(x, bool | np.bool_):
                return int(x)
            if isinstance(x, float | np.floating):
                return "" if not np.isfinite(x) else repr(float(x))
            return int(x) if isinstance(x, np.integer) else x

        def table(header, rows) -> str:
            out = _io.StringIO()
            w = csv.writer(out, lineterminator="\n")
            w.writerow(header)
            w.writerows([[cell(x) for x in r] for r in rows])
            return out.getvalue()

        header = [f"{c}:{lab}" if lab else c for c, lab in zip(cols, labels, strict=False)]
        rows = []
        for pos in np.ndindex(*self.assembled.shape):
            rows.append(
                [self.values[k][pos[k]] for k in range(len(self.values))]
                + [getattr(self, f)[pos] for f in self._POINT_FIELDS]
            )
        main = table(header + list(self._POINT_FIELDS), rows)
        bpath = path.with_name(path.stem + "-boundary.csv")
        brows = [list(r[:-1]) + [r[-1], bool(np.isfinite(r[-1]) and abs(r[-1]) < 0.05)] for r in b]
        side = table(header + ["gain_measure", "fold"], brows)
        atomic_write(path, main)
        atomic_write(bpath, side)
        return [path, bpath]


def _gain_measure(Jeph) -> float:
    """det Jηφ over the product of its row norms (in [−1, 1]; 0 at a gain singularity)."""
    rows = float(np.prod(np.linalg.norm(Jeph, axis=1)))
    return float(np.linalg.det(Jeph) / rows) if rows > 0 else 0.0


def _svals(a):
    """Batched singular values (decreasing) of (..., p, q)."""
    return np.linalg.svd(a, compute_uv=False)


def sweep(
    mech,
    variables: dict[int, np.ndarray] | list[tuple[int, np.ndarray]],
    *,
    base=None,
    rtol: float | None = None,
    progress: bool | None = None,
    expected=None,
    refine: int = 14,
    max_boundary: int = 2000,
) -> SweepResult:
    """Classify a grid of configurations of a mechanism.

    Args:
        mech: a name, a serial chain or a closed-loop mechanism.
        variables: ``{index: values}`` for one or two swept actuated (joint) variables.
        base: the configuration of the other variables (default: the default one).
        rtol: the rank tolerance of the DOF counts (default: the policy's round-off level, as
            :func:`classify`).
        progress: show a progress bar (default: when there are more than 2000 points).
        refine: bisection steps locating where the assembly branch ends between an
            assembled grid point and a neighbour it cannot reach (0: off); the results are
            :attr:`SweepResult.boundary`, with det Jηφ there (→ 0 at a fold: a gain singularity).

    Closed loops are solved point by point with continuation: a flood fill from the grid
    point nearest ``base``, each Newton solve starting from an assembled neighbour's
    solution, so the sweep follows the assembly branch of the base configuration; points
    it cannot reach are left unassembled. Ĵ (eq. 16) and the DOF counts are then computed
    for the whole grid at once, through the generated kernels (``omega_basis_ndof``).
    """
    from tqdm.auto import tqdm

    from .mechanisms import get
    from .mechanisms.base import check_configuration

    if isinstance(mech, str):
        mech = get(mech)
    items = list(variables.items()) if isinstance(variables, dict) else list(variables)
    if not 1 <= len(items) <= 2:
        raise InputError("variables: sweep one or two variables")
    idx = tuple(int(i) for i, _ in items)
    vals = tuple(np.asarray(v, dtype=float).reshape(-1) for _, v in items)
    serial = not mech.n_passive
    nvar = mech.n_inputs
    for i in idx:
        if not 0 <= i < nvar:
            raise InputError(f"variables: index {i} outside 0..{nvar - 1}")
    base = np.asarray(
        [
            float(x)
            for x in check_configuration(
                "base", base if base is not None else mech.default_configuration, nvar, owner=mech.name
            )
        ]
    )
    shape = tuple(len(v) for v in vals)
    total = int(np.prod(shape))
    exp = expected if expected is not None else mech.generic_ranks()
    show = progress if progress is not None else total > 2000
    n = nvar
    Jw = np.full(shape + (3, n), np.nan)
    Jv = np.full(shape + (3, n), np.nan)
    ref = np.full(shape + (2,), np.nan)
    gain_measure = np.full(shape, np.nan)
    assembled = np.zeros(shape, dtype=bool)

    def config_at(pos):
        q = base.copy()
        for k, i in enumerate(idx):
            q[i] = vals[k][pos[k]]
        return q

    bar = tqdm(total=total, disable=not show, desc=f"sweep {getattr(mech, 'name', '')}", unit="pt")
    boundary: list = []
    if serial:
        for pos in np.ndindex(shape):
            J = mech.jacobian(list(config_at(pos)))
            Jw[pos], Jv[pos] = J.re, J.du
            ref[pos] = (np.abs(J.re).max(), np.abs(J.du).max())
            assembled[pos] = True
            bar.update()
    else:
        # continuation: flood-fill from the grid point nearest the base configuration, each
        # Newton solve starting from an assembled neighbour's solution, so that the whole
        # sweep stays on the assembly branch of the default configuration
        seed = tuple(int(np.argmin(np.abs(vals[k] - base[i]))) for k, i in enumerate(idx))
        queue = [(seed, None, None)]
        queued = {seed}
        phis: dict = {}
        attempts: dict = {}
        failed_edges = []
        while queue:
            pos, start, origin = queue.pop(0)
            queued.discard(pos)
            attempts[pos] = attempts.get(pos, 0) + 1
            if attempts[pos] == 1:
                bar.update()
            q = config_at(pos)
            try:
                sol = mech.solve_passive(list(q), start)
            except (ConvergenceError, SingularConfigurationError):
                if origin is not None:
                    failed_edges.append((origin, pos, start))
                continue
            phis[pos] = np.asarray(sol.phi, dtype=float)
            Jeth, Jeph, Jwt, Jwp, Jvt, Jvp = mech.jacobian_blocks(list(q), sol.phi)
            gain_measure[pos] = _gain_measure(Jeph)
            assembled[pos] = True
            try:
                X = np.linalg.solve(Jeph, Jeth)
                Jw[pos] = Jwt - Jwp @ X
                Jv[pos] = Jvt - Jvp @ X
                ref[pos] = (
                    max(np.abs(Jwt).max(), np.abs(Jwp @ X).max()),
                    max(np.abs(Jvt).max(), np.abs(Jvp @ X).max()),
                )
            except np.linalg.LinAlgError:
                pass
            for k in range(len(shape)):
                for step in (-1, 1):
                    nb = list(pos)
                    nb[k] += step
                    nb = tuple(nb)
                    # a point that failed from one neighbour is tried again from another (3 at most)
                    if 0 <= nb[k] < shape[k] and not assembled[nb] and nb not in queued and attempts.get(nb, 0) < 3:
                        queued.add(nb)
                        queue.append((nb, sol.phi, pos))
        # where the branch ends between an assembled point and a neighbour it could not reach:
        # bisect along the segment, continuing from the last solved point (a fold of the
        # branch is a gain singularity: |det Jηφ| → 0 there)
        # neighbours on different sheets of the branch (the passive solution jumps between
        # them) straddle a fold too: continue from each side towards the other
        steps = [
            np.abs(phis[a] - phis[b]).max()
            for a in phis
            for k in range(len(shape))
            if (b := tuple(a[j] + (j == k) for j in range(len(shape)))) in phis
        ]
        if steps:
            typical = float(np.median(steps))
            for a in phis:
                for k in range(len(shape)):
                    b = tuple(a[j] + (j == k) for j in range(len(shape)))
                    if b in phis and np.abs(phis[a] - phis[b]).max() > max(10 * typical, 0.2):
                        failed_edges += [(a, b, phis[a]), (b, a, phis[b])]
        if refine:
            for origin, target, phi0 in failed_edges[:max_boundary]:
                if assembled[target] and target not in phis:
                    continue
                q0, q1 = config_at(origin), config_at(target)
                lo, hi, phi_lo = 0.0, 1.0, np.asarray(phi0)
                for _ in range(refine):
                    mid = 0.5 * (lo + hi)
                    try:
                        phi_lo = mech.solve_passive(list(q0 + mid * (q1 - q0)), phi_lo).phi
                        lo = mid
                    except (ConvergenceError, SingularConfigurationError):
                        hi = mid
                if lo == 1.0:
                    continue  # reached the neighbour: no end of the branch on this segment
                qb = q0 + lo * (q1 - q0)
                _, Jeph, *_ = mech.jacobian_blocks(list(qb), phi_lo)
                boundary.append([qb[i] for i in idx] + [_gain_measure(Jeph)])
        bar.update(total - bar.n)
    bar.close()
    gain_tol = rtol if rtol is not None else 1e-12
    ok = assembled & np.isfinite(Jw).all(axis=(-2, -1)) & (np.abs(gain_measure) > gain_tol if not serial else True)
    rot = np.full(shape, -1, dtype=int)
    tra = np.full(shape, -1, dtype=int)
    slf = np.full(shape, -1, dtype=int)
    rot_m = np.full(shape, np.nan)
    tra_m = np.full(shape, np.nan)
    if ok.any():
        A = Jw[ok]
        V = Jv[ok]
        R = ref[ok]
        r0, t0 = exp
        # the measures: the r0-th singular value of Jω, and the t0-th of B = Jv N with N the
        # last n − r0 right singular vectors of Jω (continuous across the grid)
        _, sw, vt = np.linalg.svd(A, full_matrices=True)
        if r0 >= 1:
            rot_m[ok] = sw[:, r0 - 1] / R[:, 0]
        if t0 >= 1 and n > r0:
            N = vt[:, r0:, :].transpose(0, 2, 1)
            sb = _svals(V @ N)
            tra_m[ok] = (sb[:, t0 - 1] if sb.shape[1] >= t0 else np.zeros(len(A))) / R[:, 1]
        # the DOF counts through the generated kernels: the policy's decisions, with the same
        # reference magnitudes (eq. 16's terms) as classify()
        import screwsym_kernels as K

        kinds = K.omega_basis_ndof(np.concatenate([A, V], axis=-2), rtol=rtol, reference=R).kinds
        rot[ok] = (kinds == K.KIND_SCREW).sum(axis=-1)
        tra[ok] = (kinds == K.KIND_TRANSLATION).sum(axis=-1)
        slf[ok] = (kinds == K.KIND_SELF_MOTION).sum(axis=-1)
    return SweepResult(
        name=getattr(mech, "name", ""),
        variables=idx,
        values=vals,
        base=tuple(base),
        expected=tuple(exp),
        assembled=assembled,
        rotational=rot,
        translational=tra,
        self_motion=slf,
        gain_measure=gain_measure if not serial else np.full(shape, np.nan),
        rotation_measure=rot_m,
        translation_measure=tra_m,
        boundary=np.array(boundary, dtype=float).reshape(-1, len(idx) + 1),
        extra={"labels": [str((mech.variables if not serial else range(n))[i]) for i in idx]},
    )
