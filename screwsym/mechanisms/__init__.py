"""Built-in mechanisms: the paper's 3-RPS, a three-finger hybrid, and serial arms.

:func:`get` returns a fresh mechanism by name; :data:`NAMES` lists them. Closed-loop
mechanisms are :class:`~screwsym.jacobians.ClosedLoopMechanism`, serial arms
:class:`~screwsym.mechanisms.serial.SerialChain`; both have ``jacobian(config)``.
"""

from __future__ import annotations

import functools

from ..errors import InputError
from . import hybrid6, rps3, serial
from .serial import SerialChain

_BUILDERS = {
    "3rps": rps3.build,
    "hybrid6": hybrid6.build,
    "rrr": serial.spatial_rrr,
    "2r": serial.skew_2r,
    "ur5": serial.ur5,
}
NAMES = tuple(_BUILDERS)


@functools.cache
def get(name: str):
    """The built-in mechanism ``name`` (one of :data:`NAMES`), built once and cached."""
    try:
        return _BUILDERS[name]()
    except KeyError:
        raise InputError(f"unknown example {name!r}; the built-in mechanisms are: {', '.join(NAMES)}") from None


def default_jacobian(name: str, kind: str = "float"):
    """The dual Jacobian of a built-in mechanism at its default configuration."""
    m = get(name)
    if isinstance(m, SerialChain):
        J = m.jacobian()
        return J if kind == "float" else J.to(kind)
    return m.jacobian(m.default_actuated, kind=kind)


__all__ = ["NAMES", "get", "default_jacobian", "SerialChain"]
