"""The exceptions screwsym raises, and the input checks that raise them.

Every error a user can provoke with bad input is a subclass of :class:`ScrewsymError`
and of the matching builtin (``ValueError`` or ``TypeError``), with a message naming
the argument and what was expected.
"""

from __future__ import annotations

import numbers

import numpy as np


class ScrewsymError(Exception):
    """Base class of every error screwsym raises on purpose."""


class InputError(ScrewsymError, ValueError):
    """An argument has the wrong value (zero direction, non-finite entry, ...)."""


class ShapeError(InputError):
    """An argument has the wrong shape."""


class KindError(ScrewsymError, TypeError):
    """An argument has a type screwsym cannot compute with."""


class DualDivisionError(ScrewsymError, ZeroDivisionError):
    """Division by a dual number whose real part is zero (it has no inverse)."""


class ExactError(ScrewsymError, ArithmeticError):
    """Exact (SymPy) arithmetic cannot decide a sign, an order or a multiplicity on this input."""


class SingularConfigurationError(ScrewsymError, ValueError):
    """A quantity does not exist at this configuration (e.g. J_eta_phi is singular)."""


class ConvergenceError(ScrewsymError, ValueError):
    """An iterative solve (the passive-joint Newton solve) did not converge."""


def _is_symbolic(x) -> bool:
    from .lazy import is_sympy

    return is_sympy(x)


def check_finite(name: str, arr) -> None:
    """Raise :class:`InputError` if a numeric array holds NaN or infinity.

    Object arrays of SymPy or mpmath values are checked element by element; symbolic
    entries are accepted as they are.
    """
    a = np.asarray(arr)
    if a.dtype.kind in "fc":
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(a))[0]
            raise InputError(
                f"{name}: expected finite numbers, got {a[tuple(bad)]} at index {tuple(int(i) for i in bad)}"
            )
        return
    if a.dtype.kind in "iub":
        return
    if a.dtype == object:
        from .lazy import is_mpc, is_mpf

        for idx, v in np.ndenumerate(a):
            if is_mpf(v) or is_mpc(v):
                import mpmath

                if not mpmath.isfinite(v):
                    raise InputError(f"{name}: expected finite numbers, got {v} at index {idx}")
            elif isinstance(v, numbers.Number):
                if not np.isfinite(complex(v)):
                    raise InputError(f"{name}: expected finite numbers, got {v} at index {idx}")
            elif _is_symbolic(v):
                if v.has(*_sympy_nonfinite()):
                    raise InputError(f"{name}: expected finite values, got {v} at index {idx}")
            else:
                raise KindError(f"{name}: cannot compute with {type(v).__name__} entries (index {idx})")
        return
    raise KindError(f"{name}: expected numbers, got an array of dtype {a.dtype}")


def _sympy_nonfinite():
    import sympy

    return (sympy.oo, -sympy.oo, sympy.zoo, sympy.nan)


def check_shape(name: str, arr, trailing: tuple[int | None, ...]) -> None:
    """Raise :class:`ShapeError` unless ``arr.shape`` ends with ``trailing``.

    ``None`` in ``trailing`` matches any length.
    """
    shape = np.shape(arr)
    k = len(trailing)
    ok = len(shape) >= k and all(t is None or s == t for s, t in zip(shape[len(shape) - k :], trailing, strict=True))
    if not ok:
        want = "(..., " + ", ".join("n" if t is None else str(t) for t in trailing) + ")"
        raise ShapeError(f"{name}: expected shape {want}, got {shape}")


class LoopClosureError(InputError):
    """Given passive values do not close a closed loop's equations (within the policy's tolerance)."""


def checked_rtol(rtol, n, eps=None):
    """:func:`screwsym.policy.resolve_rtol` with the project's errors (the policy module is shared
    with the generated kernels and raises builtin ones).

    Raises:
        KindError: not a number. InputError: outside (0, 1).
    """
    from . import policy

    try:
        return policy.resolve_rtol(rtol, n) if eps is None else policy.resolve_rtol(rtol, n, eps)
    except TypeError as exc:
        raise KindError(str(exc)) from None
    except ValueError as exc:
        raise InputError(str(exc)) from None
