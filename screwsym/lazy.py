"""SymPy and mpmath on demand: float work imports neither (the CLI starts in a fraction of the
time); exact, symbolic and high-precision work does, on first use.

``from .lazy import sympy, mpmath`` gives stand-ins whose first attribute access imports the
module and caches the attribute; :func:`is_sympy`, :func:`is_mpf` and :func:`is_mpc` tell a
value of theirs without importing them (no SymPy or mpmath value can exist before its module
is imported).
"""

from __future__ import annotations

import importlib
import sys
import types

__all__ = ["sympy", "mpmath", "is_sympy", "is_mpf", "is_mpc", "lazy_module"]


class _Lazy(types.ModuleType):
    """A module imported on first attribute access (the attribute is then cached)."""

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        value = getattr(importlib.import_module(self.__name__), name)
        setattr(self, name, value)
        return value


def lazy_module(name: str) -> types.ModuleType:
    """A stand-in for module ``name`` that imports it on first use."""
    return _Lazy(name)


sympy = _Lazy("sympy")
mpmath = _Lazy("mpmath")


def is_sympy(x) -> bool:
    """``x`` is a SymPy object (``isinstance(x, sympy.Basic)``), decided without importing SymPy."""
    m = _loaded("sympy")
    return m is not None and isinstance(x, m.Basic)


def _loaded(name: str):
    m = sys.modules.get(name)
    return None if m is None or isinstance(m, _Lazy) else m


def is_mpf(x) -> bool:
    """``x`` is an ``mpmath.mpf``, decided without importing mpmath."""
    m = _loaded("mpmath")
    return m is not None and isinstance(x, m.mpf)


def is_mpc(x) -> bool:
    """``x`` is an ``mpmath.mpc``, decided without importing mpmath."""
    m = _loaded("mpmath")
    return m is not None and isinstance(x, m.mpc)
