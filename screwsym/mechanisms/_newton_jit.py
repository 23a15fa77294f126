"""A compiled (numba) batched Newton solve of η(θ, φ) = 0, built per mechanism from its SymPy
loop equations: the CSE'd η and Jηφ printed as scalar code, one compiled loop over the batch.

Used by :meth:`ClosedLoopMechanism.solve_passive_batch` when numba is installed; the same
iteration as :meth:`ClosedLoopMechanism.solve_passive` (residual test, ``cond(Jηφ) > 1e14``,
steps damped to 0.5 rad, the step limit), point by point.
"""

from __future__ import annotations

import math

import numpy as np
import sympy
from sympy.printing.pycode import PythonCodePrinter

__all__ = ["available", "build"]


def available() -> bool:
    """Whether numba can be imported."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


class _Printer(PythonCodePrinter):
    """Python code whose floating-point operations are those of the lambdified NumPy code
    evaluated on scalars: powers through ``math.pow`` (libm, as NumPy's scalar power), negative
    integer exponents as floats and square roots as ``sqrt``, exactly as ``NumPyPrinter``."""

    def __init__(self, settings=None):
        super().__init__(settings)
        self.exponents: list[float] = []

    def _print_Pow(self, expr, rational=False):
        if expr.exp.is_integer and expr.exp.is_negative:
            expr = sympy.Pow(expr.base, expr.exp.evalf(), evaluate=False)
        if (
            expr.exp == sympy.S.Half
            or (expr.is_commutative and -expr.exp is sympy.S.Half)
            or expr.exp is sympy.S.NegativeOne
        ):
            return self._hprint_Pow(expr, rational=rational, sqrt="math.sqrt")
        # the exponent from a runtime table P: LLVM would turn a constant one into products
        # (other roundings than libm's pow, which NumPy's scalar power calls)
        e = float(expr.exp) if expr.exp.is_number else None
        if e is None:
            return f"math.pow({self._print(expr.base)}, {self._print(expr.exp)})"
        if e not in self.exponents:
            self.exponents.append(e)
        return f"math.pow({self._print(expr.base)}, P[{self.exponents.index(e)}])"


def _source(variables, mats) -> tuple[str, list[float]]:
    """Scalar code ``_ev(q, e, J, P)`` writing η into e (m,) and Jηφ into J (m, m), and the
    exponents ``P`` it reads.

    ``mats`` are the matrices the lambdified function evaluates, ``[η, Jηθ, Jηφ, Jω, Jv]``: the
    common subexpressions are taken over all of them, as ``lambdify(..., cse=True)`` does, so
    that every value is computed by the same operations in the same order.
    """
    from sympy.simplify.cse_main import cse

    cses, reduced = cse(mats, list=False)
    eta, Jeph = reduced[0], reduced[2]
    m = eta.shape[0]
    pr = _Printer({"fully_qualified_modules": True, "standard": "python3"})
    names = {v: sympy.Symbol(f"_q{k}") for k, v in enumerate(variables)}
    lines = ["def _ev(q, e, J, P):"]
    lines += [f"    _q{k} = q[{k}]" for k in range(len(variables))]
    for sym, ex in cses:
        lines.append(f"    {sym} = {pr.doprint(ex.xreplace(names))}")
    for i in range(m):
        lines.append(f"    e[{i}] = {pr.doprint(sympy.sympify(eta[i, 0]).xreplace(names))}")
    for i in range(m):
        for j in range(m):
            lines.append(f"    J[{i}, {j}] = {pr.doprint(sympy.sympify(Jeph[i, j]).xreplace(names))}")
    return "\n".join(lines) + "\n", pr.exponents


def build(variables, mats):
    """The compiled ``newton(theta, phi, tol, max_iter, stall) -> (phi, converged, iterations,
    residual, reason)`` for the loop equations ``mats = [η, Jηθ, Jηφ, Jω, Jv]`` (``stall`` ≤ 0:
    off)."""
    import numba

    ns: dict = {"math": math}
    src, exponents = _source(variables, mats)
    exec(compile(src, "<screwsym-newton>", "exec"), ns)  # code printed above from SymPy
    ev = numba.njit(ns["_ev"])
    m = mats[0].shape[0]

    P = np.array(exponents + [0.0])

    @numba.njit
    def _newton(theta, phi0, tol, max_iter, stall, P):
        N, n = theta.shape
        phi = phi0.copy()
        converged = np.zeros(N, dtype=np.bool_)
        iterations = np.zeros(N, dtype=np.int64)
        residual = np.full(N, np.inf)
        reason = np.ones(N, dtype=np.int8)
        q = np.empty(n + m)
        e = np.empty(m)
        J = np.empty((m, m))
        for k in range(N):
            for j in range(n):
                q[j] = theta[k, j]
            for j in range(m):
                q[n + j] = phi[k, j]
            best = np.inf
            since = 0
            for it in range(1, max_iter + 1):
                ev(q, e, J, P)
                res = math.sqrt((e * e).sum())
                residual[k] = res
                iterations[k] = it - 1
                if res <= tol:
                    converged[k] = True
                    reason[k] = 0
                    break
                if not (np.isfinite(e).all() and np.isfinite(J).all()):
                    reason[k] = 3
                    break
                s = np.linalg.svd(J)[1]
                if s[m - 1] == 0.0 or s[0] / s[m - 1] > 1e14:
                    reason[k] = 2
                    break
                if stall > 0:
                    if res < best:
                        best = res
                        since = 0
                    else:
                        since += 1
                        if since >= stall:
                            reason[k] = 4
                            break
                step = np.linalg.solve(J, e)
                big = np.abs(step).max()
                if big > 0.5:
                    step = step * (0.5 / big)
                for j in range(m):
                    q[n + j] -= step[j]
                iterations[k] = it
                if not np.isfinite(q[n:]).all():
                    reason[k] = 3
                    break
            for j in range(m):
                phi[k, j] = q[n + j]
        return phi, converged, iterations, residual, reason

    def newton(theta, phi0, tol, max_iter, stall):
        return _newton(theta, phi0, tol, max_iter, stall, P)

    return newton
