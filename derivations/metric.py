"""The dual metric ĝ = ĴᵀĴ (paper eq. 2–3, MATH.md section 2), derived with the dual algebra.

Two forms:

* :func:`metric_from_jacobian` — ĝ of a general ``3 × n`` dual Jacobian with symbolic
  entries ``w{i}{j}``, ``v{i}{j}`` (row i, column j of Jω and Jv): the kernels' first block.
* :func:`unit_screw_metric` — ĝ of n unit screws in terms of their pitches ``hi`` and the
  dual angle between axes i and j, ``cij = cos φij``, ``sij = sin φij``, ``dij``. The entry
  ``<$i, $j>`` is derived from two unit screws placed along the common normal (axis i = x
  through 0, axis j at angle φ about z through (0, 0, d)), which is no loss of generality
  because ĝ is frame invariant.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import sympy

from screwsym.codegen import matrix_symbols
from screwsym.dual import Dual, inner
from screwsym.screws import screw

from . import check


@dataclass(frozen=True)
class MetricDerivation:
    """ĝ = g + ε g0 of a symbolic dual Jacobian.

    Attributes:
        n: number of joints.
        jacobian_re, jacobian_du: Jω and Jv (3 × n symbols ``w{i}{j}``, ``v{i}{j}``).
        g: the real part JωᵀJω (n × n).
        g0: the dual part JωᵀJv + JvᵀJω (n × n).
    """

    n: int
    jacobian_re: sympy.Matrix
    jacobian_du: sympy.Matrix
    g: sympy.Matrix
    g0: sympy.Matrix


@functools.cache
def metric_from_jacobian(n: int) -> MetricDerivation:
    """ĝ = ĴᵀĴ for a 3 × n dual Jacobian with symbolic entries, by dual matrix product."""
    Jw = matrix_symbols("w", 3, n)
    Jv = matrix_symbols("v", 3, n)
    J = Dual(np.array(Jw.tolist(), dtype=object), np.array(Jv.tolist(), dtype=object))
    G = (J.T @ J).expand()
    g = sympy.Matrix(G.re.tolist())
    g0 = sympy.Matrix(G.du.tolist())
    check(g == g.T and g0 == g0.T, "g == g.T and g0 == g0.T")
    return MetricDerivation(n, Jw, Jv, g, g0)


@dataclass(frozen=True)
class UnitScrewEntry:
    """``<$i, $j>`` for unit screws (paper eq. 1 applied to two screws)."""

    real: sympy.Expr
    dual: sympy.Expr


@functools.cache
def unit_screw_inner_product() -> UnitScrewEntry:
    """Derive ``<$i, $j> = cos φ + ε((hi + hj) cos φ − d sin φ)`` from two placed unit screws."""
    phi, d, hi, hj = sympy.symbols("phi d h_i h_j", real=True)
    si = screw([1, 0, 0], [0, 0, 0], hi)
    sj = screw([sympy.cos(phi), sympy.sin(phi), 0], [0, 0, d], hj)
    ip = inner(si, sj)
    return UnitScrewEntry(
        sympy.expand(sympy.trigsimp(sympy.sympify(ip.re))), sympy.expand(sympy.trigsimp(sympy.sympify(ip.du)))
    )


@dataclass(frozen=True)
class UnitScrewMetric:
    """ĝ of n unit screws in (hi, cij, sij, dij).

    Attributes:
        n: number of screws.
        pitches: the symbols ``h1..hn``.
        cos, sin, dist: dicts ``(i, j) → cij, sij, dij`` symbols for i < j (1-based).
        g, g0: real and dual parts of ĝ.
    """

    n: int
    pitches: tuple[sympy.Symbol, ...]
    cos: dict
    sin: dict
    dist: dict
    g: sympy.Matrix
    g0: sympy.Matrix


@functools.cache
def unit_screw_metric(n: int) -> UnitScrewMetric:
    """ĝ for n unit screws, each off-diagonal entry from :func:`unit_screw_inner_product`."""
    entry = unit_screw_inner_product()
    phi, d, hi, hj = sympy.symbols("phi d h_i h_j", real=True)
    h = sympy.symbols(f"h1:{n + 1}", real=True)
    c, s, dd = {}, {}, {}
    g = sympy.zeros(n, n)
    g0 = sympy.zeros(n, n)
    for i in range(n):
        g[i, i] = 1
        g0[i, i] = 2 * h[i]
        for j in range(i + 1, n):
            c[(i + 1, j + 1)] = sympy.Symbol(f"c{i + 1}{j + 1}", real=True)
            s[(i + 1, j + 1)] = sympy.Symbol(f"s{i + 1}{j + 1}", real=True)
            dd[(i + 1, j + 1)] = sympy.Symbol(f"d{i + 1}{j + 1}", real=True)
            sub = {hi: h[i], hj: h[j], d: dd[(i + 1, j + 1)]}
            re = entry.real.subs(sub).subs(sympy.cos(phi), c[(i + 1, j + 1)])
            du = entry.dual.subs(sub).subs({sympy.cos(phi): c[(i + 1, j + 1)], sympy.sin(phi): s[(i + 1, j + 1)]})
            g[i, j] = g[j, i] = re
            g0[i, j] = g0[j, i] = du
    return UnitScrewMetric(n, h, c, s, dd, g, g0)
