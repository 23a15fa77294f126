"""The stable steps of the closed-form symmetric eigen-solver used by every kernel.

A textbook closed form (Cardan's trigonometric roots of the characteristic cubic, then an
eigenvector per root from a cross product of rows) loses accuracy near repeated
eigenvalues: a perturbation δ of the cubic's coefficients moves a double root by √δ, so
the eigenvalues fall to ~1e-8 and the eigenvectors of a cluster are not orthogonal. The
kernels instead derive and chain these steps, each stable:

1. **Shift and scale** (:func:`deviatoric_cubic`): ``B = A − m I`` with ``m = tr A / 3``,
   ``p2 = ½ tr B²`` (derived as minus the linear coefficient of det(μI − B)), scale
   ``s = √(p2/3)``, ``C = B/s``. Then det(μI − C) = μ³ − 3μ − 2r with ``r = det(C)/2``:
   the characteristic polynomial in normalised units.
2. **The best separated root** (:func:`root_iteration`). Viète's substitution μ = 2 cos φ
   (the identity 4cos³φ − 3cos φ = cos 3φ is checked symbolically here) gives the roots
   ``μk = 2 cos(acos(r)/3 − 2πk/3)``. For r ≥ 0 the largest root (k = 0) is at distance ≥ √3
   from the other two, for r < 0 the smallest: the chosen root is always well separated in
   normalised units, and by the symmetry μ → −μ, r → −r it is ``sgn(r) μ*(|r|)`` with μ* the
   root in [√3, 2] of μ³ − 3μ − 2|r|. The kernels compute μ* without ``acos``/``cos`` (which
   have no vector form): a degree-4 polynomial in |r| (error ≤ 2e-5, bounded here on a dense
   grid plus the Lipschitz bound between its points), then two Newton steps (quadratic
   convergence, constant ≤ 0.87 on [√3 − 1e-3, 2]: the error after them is far below an ulp;
   checked here against mpmath). Its derivative with respect to r is bounded (≤ 1/3), so it
   is accurate to a few ulps, and all of it is arithmetic, so the compiled kernels run it in
   SIMD lanes, several configurations at once.
3. **Its eigenvector** as the adjugate column of ``C − μI`` of largest norm
   (:func:`adjugate_columns`; for a symmetric matrix the columns are the cross products of
   its rows). With a gap ≥ √3 this is accurate to O(ε).
4. **Deflation**: an orthonormal completion ``u, w`` of that vector (Duff et al., "Building
   an orthonormal basis, revisited", JCGT 2017; orthonormality checked symbolically here),
   and the 2×2 projection ``[uᵀCu, uᵀCw; wᵀCw]``. Because ``v`` is accurate, the coupling
   ``vᵀCu`` is O(ε): dropping it is a backward-stable step.
5. **A 2×2 Jacobi rotation** (:func:`jacobi_rotation`) diagonalises the projection: the
   tangent ``t`` of the rotation angle is the smaller root of t² + 2τt − 1 = 0,
   τ = (d − a)/(2b), written as ``t = 2b sgn(d − a)/(|d − a| + √((d − a)² + 4b²))`` —
   no cancellation, no division by zero except 0/0 at b = 0 = d − a (guarded: t = 0).
   The eigenvectors ``c u − s w``, ``s u + c w`` are orthonormal by construction, however
   close the two eigenvalues are.

The result meets the bounds LAPACK meets: eigenvalue error ≤ a few ε‖A‖, eigenvector error
≤ a few ε‖A‖/gap, orthonormal to a few ε (tests/test_kernels.py measures it against mpmath).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy

from screwsym.codegen import sgn

from . import check


@dataclass(frozen=True)
class DeviatoricCubic:
    """Step 1–2 for a symmetric 3×3 ``A`` (upper entries ``a00 … a22``).

    Attributes:
        entries: the six symbols ``a00, a01, a02, a11, a12, a22``.
        mean: ``m = tr A / 3``.
        p2: ``½ tr B²`` (B = A − mI), equal to minus the μ coefficient of det(μI − B).
        p2_shifted: the same in the shifted diagonal ``b00, b11, b22`` (``bii = aii − m``) and
            the off-diagonal ``aij``: a sum of squares, free of the cancellation the expanded
            form suffers when A is close to a multiple of I (the triple cluster).
        shifted: the symbols ``b00, b11, b22``.
        scale: ``s = √(p2/3)`` in the symbol ``p2``.
        normalised: the symbols ``c00 … c22`` of ``C = B/s``.
        half_det: ``r = det(C)/2`` in those symbols.
        roots: ``μk = 2 cos(acos(r)/3 − 2πk/3)``, k = 0, 1, 2 (φ = acos(r)/3 as a symbol ``phi``).
        charpoly_normalised: det(μI − C) once ½ tr C² = 3 is used: ``μ³ − 3μ − 2r``.
    """

    entries: tuple[sympy.Symbol, ...]
    mean: sympy.Expr
    p2: sympy.Expr
    p2_shifted: sympy.Expr
    shifted: tuple[sympy.Symbol, ...]
    scale: sympy.Expr
    normalised: tuple[sympy.Symbol, ...]
    half_det: sympy.Expr
    roots: tuple[sympy.Expr, ...]
    charpoly_normalised: sympy.Expr


def _sym3(names):
    a00, a01, a02, a11, a12, a22 = names
    return sympy.Matrix([[a00, a01, a02], [a01, a11, a12], [a02, a12, a22]])


@functools.cache
def deviatoric_cubic() -> DeviatoricCubic:
    """Derive the shift/scale and the trigonometric roots (verified, not assumed)."""
    a = sympy.symbols("a00 a01 a02 a11 a12 a22", real=True)
    A = _sym3(a)
    mean = A.trace() / 3
    B = A - mean * sympy.eye(3)
    mu = sympy.Symbol("mu", real=True)
    cp = sympy.Poly(sympy.expand((mu * sympy.eye(3) - B).det()), mu)
    check(cp.coeff_monomial(mu**2) == 0, "cp.coeff_monomial(mu**2) == 0")  # B is traceless
    p2 = sympy.expand(-cp.coeff_monomial(mu))
    check(sympy.expand(p2 - (B * B).trace() / 2) == 0, "sympy.expand(p2 - (B * B).trace() / 2) == 0")
    q = sympy.expand(-cp.coeff_monomial(1))
    check(sympy.expand(q - B.det()) == 0, "sympy.expand(q - B.det()) == 0")
    # written with b_ii = a_ii − m as the kernels compute it (fewer operations, same value)
    c = sympy.symbols("c00 c01 c02 c11 c12 c22", real=True)
    C = _sym3(c)
    r = C.det() / 2
    # normalised cubic: ½ tr C² = 3  ⇒  det(μI − C) = μ³ − 3μ − 2 det C / 2
    cubic = mu**3 - 3 * mu - 2 * sympy.Symbol("r")
    phi = sympy.Symbol("phi", real=True)
    # Viète: μ = 2 cos φ turns the cubic into 2 (cos 3φ − r)
    sub = sympy.expand(
        sympy.expand_trig(cubic.subs(mu, 2 * sympy.cos(phi)) - 2 * (sympy.cos(3 * phi) - sympy.Symbol("r")))
    )
    check(sympy.simplify(sub) == 0, "sympy.simplify(sub) == 0")
    roots = tuple(2 * sympy.cos(phi - 2 * sympy.pi * k / 3) for k in range(3))
    bs = sympy.symbols("b00 b11 b22", real=True)
    p2_shifted = (bs[0] ** 2 + bs[1] ** 2 + bs[2] ** 2) / 2 + a[1] ** 2 + a[2] ** 2 + a[4] ** 2
    back = {bs[0]: a[0] - mean, bs[1]: a[3] - mean, bs[2]: a[5] - mean}
    check(sympy.expand(p2_shifted.subs(back) - p2) == 0, "sympy.expand(p2_shifted.subs(back) - p2) == 0")
    scale = sympy.sqrt(sympy.Symbol("p2", positive=True) / 3)
    return DeviatoricCubic(a, mean, p2, p2_shifted, bs, scale, c, sympy.expand(r), roots, cubic)


@dataclass(frozen=True)
class RootIteration:
    """Step 2 without trigonometry: ``μ* ∈ [√3, 2]`` solving ``μ³ − 3μ − 2ρ = 0`` for ρ = |r| ∈ [0, 1].

    Attributes:
        rho: the symbol ``ra`` (ρ = |r|).
        start: the starting value, a polynomial in ρ (Horner form, exact rational coefficients).
        newton: one Newton step ``μ − f(μ)/f'(μ)`` in the symbols ``mu`` and ``ra`` (derived from f).
        steps: how many Newton steps the kernels take.
        start_error: the verified bound on ``|start − μ*|`` over [0, 1].
        final_ulps: the largest error of the float iteration over the checked points, in ulps of μ*.
    """

    rho: sympy.Symbol
    start: sympy.Expr
    newton: sympy.Expr
    steps: int
    start_error: float
    final_ulps: float


#: The starting polynomial's coefficients (the degree-4 Chebyshev interpolant of μ*(ρ) on [0, 1],
#: rounded to 9 digits; only its verified error bound matters).
_START = ("1.73206086", "0.332823440", "-0.0918438700", "0.0350243800", "-0.00807080000")
_NEWTON_STEPS = 2


@functools.cache
def root_iteration() -> RootIteration:
    """Derive the Newton step from the normalised cubic and verify start bound and convergence."""
    import mpmath
    import numpy as np

    mu, ra = sympy.Symbol("mu", real=True), sympy.Symbol("ra", real=True)
    f = mu**3 - 3 * mu - 2 * ra
    # f in Horner form (no power: the same products in every backend), the step checked against f/f'
    newton = mu - (mu * (mu**2 - 3) - 2 * ra) / (3 * mu**2 - 3)
    check(sympy.simplify(newton - (mu - f / sympy.diff(f, mu))) == 0, "newton == mu - f/f'")
    coeffs = [sympy.Rational(c) for c in _START]
    start = sympy.horner(sum(c * ra**i for i, c in enumerate(coeffs)), ra)
    # the start's error on a dense grid (the root from its trigonometric form, accurate to ~1e-16),
    # and between grid points by the Lipschitz bound |d(start - μ*)/dρ| <= |start'| + |μ*'| <= 1
    n = 1 << 20
    x = np.linspace(0.0, 1.0, n + 1)
    p = np.polynomial.Polynomial([float(c) for c in coeffs])
    grid = float(np.abs(p(x) - 2.0 * np.cos(np.arccos(x) / 3.0)).max())
    dp = float(np.abs(p.deriv()(x)).max())
    check(dp + 1.0 / 3.0 <= 1.0, "dp + 1.0 / 3.0 <= 1.0")  # μ*' = 2/(3μ² − 3) <= 1/3 on [√3, 2]
    bound = grid + 1e-16 + 0.5 / n
    check(bound <= 2e-5, "bound <= 2e-5")
    # Newton: e' = f''(ξ)/(2 f'(μ)) e² with f''/(2f') = μ/(μ² − 1) <= K on [√3 − 1e-3, 2] (f' > 0 there)
    K = 1.7310508075688772 / (1.7310508075688772**2 - 1)
    check(K <= 0.87, "K <= 0.87")
    e = bound
    for _ in range(_NEWTON_STEPS):
        e = K * e * e
    check(e <= 1e-20, "e <= 1e-20")  # far below an ulp of μ* (≈ 2.2e-16)
    # the float iteration, as the kernels run it, against mpmath's root at 50 digits
    step = sympy.lambdify((mu, ra), newton, "math")
    start_f = sympy.lambdify(ra, start, "math")
    worst = 0.0
    mpmath.mp.dps = 50
    pts = [i / 256 for i in range(257)] + [1e-300, 1e-17, 1 - 2**-52, 0.5 + 2**-53, 0.9999999]
    for r in pts:
        m = start_f(r)
        for _ in range(_NEWTON_STEPS):
            m = step(m, r)
        exact = mpmath.findroot(lambda z, r=r: z**3 - 3 * z - 2 * mpmath.mpf(r), 2 * mpmath.cos(mpmath.acos(r) / 3))
        worst = max(worst, float(abs(m - exact)) / float(np.spacing(float(exact))))
    check(worst <= 2.0, "worst <= 2.0")
    return RootIteration(ra, start, newton, _NEWTON_STEPS, bound, worst)


@dataclass(frozen=True)
class AdjugateColumns:
    """Step 3: the columns of adj(C − μI) (each an eigenvector of C for the root μ).

    Attributes:
        columns: three 3-tuples of expressions in ``c00 … c22`` and ``mu``.
        identity_checked: ``(C − μI) adj(C − μI) = det(C − μI) I`` was verified.
    """

    columns: tuple[tuple[sympy.Expr, ...], ...]
    identity_checked: bool


@functools.cache
def adjugate_columns() -> AdjugateColumns:
    c = sympy.symbols("c00 c01 c02 c11 c12 c22", real=True)
    mu = sympy.Symbol("mu", real=True)
    M = _sym3(c) - mu * sympy.eye(3)
    adj = M.adjugate()
    ok = sympy.expand(M * adj - M.det() * sympy.eye(3)) == sympy.zeros(3, 3)
    cols = tuple(tuple(sympy.expand(adj[i, j]) for i in range(3)) for j in range(3))
    return AdjugateColumns(cols, bool(ok))


@dataclass(frozen=True)
class OrthonormalCompletion:
    """Step 4: ``u, w`` with ``(v, u, w)`` orthonormal, for a unit ``v`` (Duff et al. 2017).

    With σ = sgn(v2), a = −1/(σ + v2), b = v0 v1 a:
    ``u = (1 + σ v0² a, σ b, −σ v0)``, ``w = (b, σ + v1² a, −v1)``. Well defined for all unit
    v (|σ + v2| ≥ 1); verified symbolically orthonormal on the unit sphere, and right-handed
    (u × w = v).
    """

    u: tuple[sympy.Expr, ...]
    w: tuple[sympy.Expr, ...]
    checked: bool


@functools.cache
def orthonormal_completion() -> OrthonormalCompletion:
    v = sympy.symbols("v0 v1 v2", real=True)
    sg = sgn(v[2])
    a = -1 / (sg + v[2])
    b = v[0] * v[1] * a
    u = (1 + sg * v[0] ** 2 * a, sg * b, -sg * v[0])
    w = (b, sg + v[1] ** 2 * a, -v[1])
    ok = True
    for branch in (1, -1):
        sub = {sg: branch}
        U = sympy.Matrix(u).subs(sub)
        W = sympy.Matrix(w).subs(sub)
        V = sympy.Matrix(v)
        unit = {v[2] ** 2: 1 - v[0] ** 2 - v[1] ** 2}

        def z(e, unit=unit):
            return sympy.simplify(sympy.factor(sympy.expand(e)).subs(unit)) == 0

        ok &= z(U.dot(V)) and z(W.dot(V)) and z(U.dot(W)) and z(U.dot(U) - 1) and z(W.dot(W) - 1)
        ok &= all(z(x) for x in (U.cross(W) - V))
    return OrthonormalCompletion(u, w, bool(ok))


@dataclass(frozen=True)
class JacobiRotation:
    """Step 5: the rotation that diagonalises ``[[a, b], [b, d]]``.

    Attributes:
        entries: the symbols ``a, b, d``.
        tangent: ``t = 2b sgn(d − a)/(|d − a| + √((d − a)² + 4b²))``.
        cos, sin: ``c = 1/√(1 + t²)``, ``s = t c``.
        eigenvalues: ``(a − t b, d + t b)`` for the vectors ``(c, −s)`` and ``(s, c)``.
        ordered: ``d + t b ≥ a − t b`` exactly when ``d − a ≥ 0`` (so no sort is needed).
    """

    entries: tuple[sympy.Symbol, ...]
    tangent: sympy.Expr
    cos: sympy.Expr
    sin: sympy.Expr
    eigenvalues: tuple[sympy.Expr, sympy.Expr]
    checked: bool


@functools.cache
def jacobi_rotation() -> JacobiRotation:
    """Derive the stable tangent from the off-diagonal condition and verify the eigenvalues."""
    a, b, d = sympy.symbols("a b d", real=True)
    t = sympy.Symbol("t", real=True)
    # off-diagonal of [c u − s w, s u + c w]ᵀ A [...] = c s (a − d) + (c² − s²) b; divide by c²
    offdiag = t * (a - d) + (1 - t**2) * b
    sols = sympy.solve(offdiag, t)
    D = d - a
    stable = 2 * b * sgn(D) / (sympy.Abs(D) + sympy.sqrt(D**2 + 4 * b**2))
    # check on each sign branch with positive symbols: the stable form is the smaller root
    P, Bp = sympy.symbols("P B", positive=True)
    ok = True
    for sD in (1, -1):
        for sB in (1, -1):
            sub = {d: a + sD * P, b: sB * Bp}
            ts = (2 * b * sD / (P + sympy.sqrt(P**2 + 4 * Bp**2))).subs(sub)
            ok &= sympy.simplify(offdiag.subs(sub).subs(t, ts)) == 0
            ok &= any(sympy.simplify(s.subs(sub) - ts) == 0 for s in sols)
    c = 1 / sympy.sqrt(1 + t**2)
    s = t * c
    e1 = sympy.simplify((c**2 * a - 2 * c * s * b + s**2 * d) - (a - t * b))
    e2 = sympy.simplify((s**2 * a + 2 * c * s * b + c**2 * d) - (d + t * b))
    # both differences vanish on the curve offdiag = 0: reduce by it
    for e in (e1, e2):
        num = sympy.numer(sympy.together(e))
        ok &= sympy.rem(sympy.expand(num), sympy.expand(offdiag), t) == 0
    return JacobiRotation((a, b, d), stable, c, s, (a - t * b, d + t * b), bool(ok))
