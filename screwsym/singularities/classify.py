"""Loss and gain together for a mechanism at a configuration: :func:`classify`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dual import Dual
from ..lazy import is_sympy, sympy
from ..numbers import json_number
from .gain import GainSingularity, gain_twists
from .loss import LossSingularity, loss_singularity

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
                    [json_number(x) for x in col] for col in np.asarray(self.gain.passive_rates, dtype=object).T
                ],
                "twists": [[json_number(x) for x in list(V.re) + list(V.du)] for V in self.gain.twists],
            }
        return {
            "name": self.name,
            "kind": self.kind,
            "actuated": [json_number(x) for x in self.actuated],
            "passive": None if self.passive is None else [json_number(x) for x in self.passive],
            "loss": None if self.loss is None else self.loss.to_dict(),
            "gain": gain,
        }

    def table(self, digits: int = 6) -> str:
        def f(x):
            v = json_number(x)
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
    from ..mechanisms import get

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
    exact = any(is_sympy(x) for x in list(theta) + list(passive))
    passive = tuple(passive)
    gain = gain_twists(mech, list(theta), list(passive), rtol=rtol)
    loss = None
    if not gain.gained:
        if exact and not hasattr(mech, "jacobian_symbolic"):  # a loop of legs: Ĵ in exact arithmetic
            loss = loss_singularity(mech.jacobian(list(theta), list(passive), kind="sympy"), expected=exp)
        elif exact:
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
