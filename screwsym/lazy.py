"""SymPy on demand: float work never imports it (the CLI starts in a fraction of the time),
exact and symbolic work does, on first use.

``from .lazy import sympy`` gives a stand-in whose first attribute access imports SymPy and
caches the attribute; :func:`is_sympy` tells a SymPy value without importing SymPy (no
SymPy value can exist before SymPy is imported).
"""

from __future__ import annotations

import importlib
import sys
import types

__all__ = ["sympy", "is_sympy", "lazy_module"]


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


def is_sympy(x) -> bool:
    """``x`` is a SymPy object (``isinstance(x, sympy.Basic)``), decided without importing SymPy."""
    m = sys.modules.get("sympy")
    return m is not None and not isinstance(m, _Lazy) and isinstance(x, m.Basic)
