"""Seeded families of Jacobians with a prescribed spectrum of g = JωᵀJω for the kernel tests;
the mpmath reference itself is :mod:`screwsym.reference`."""

from __future__ import annotations

import mpmath
import numpy as np

from screwsym.reference import EPS, reference_h, reference_omega  # noqa: F401 (re-exported for the tests)


def pencil_condition(J: np.ndarray) -> float:
    """Condition measure of the principal pitches of the pencil (g0, 2g) of a (6, n) Jacobian:
    ``‖g0‖/λmin(g) · (1 + λmax(g)/max(min eigen-gap of g, λmin(g)))`` — the sensitivity of
    the reduction T2 T1ᵀ g0 T1 T2 to rounding in g0 and in the eigenvectors T1 of g."""
    g = J[:3].T @ J[:3]
    g0 = J[:3].T @ J[3:] + J[3:].T @ J[:3]
    w = np.linalg.eigvalsh(g)
    return float(np.abs(g0).max() / w[0] * (1 + w[-1] / max(np.min(np.diff(w)), w[0])))


def random_orthogonal(rng, n):
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    return q * np.sign(np.diag(r))


def jacobian_with_spectrum(rng, lam, n=3):
    """A (6, n) Jacobian whose g = JωᵀJω has (up to rounding) the eigenvalues ``lam``."""
    lam = np.asarray(lam, dtype=float)
    U = random_orthogonal(rng, 3)
    V = random_orthogonal(rng, n)
    S = np.zeros((3, n))
    for k in range(min(3, n)):
        S[k, k] = np.sqrt(lam[k])
    Jw = U @ S @ V.T
    Jv = rng.standard_normal((3, n))
    return np.concatenate([Jw, Jv], axis=0)


def family(name: str, rng, count: int, n: int = 3) -> np.ndarray:
    """Seeded families of (count, 6, n) Jacobians (MATH.md / issue 5)."""
    out = []
    for _ in range(count):
        if name == "random":
            J = rng.standard_normal((6, n))
        elif name.startswith("gap"):
            gap = float(name[3:])
            base = rng.uniform(0.5, 2.0)
            lam = [base + gap, base, rng.uniform(3.0, 4.0)][:n] if n == 3 else [base + gap, base]
            J = jacobian_with_spectrum(rng, sorted(lam, reverse=True), n)
        elif name == "triple":
            lam = 1.0 + 1e-9 * np.array([2.0, 1.0, 0.0])
            J = jacobian_with_spectrum(rng, lam, n)
        elif name == "graded":
            D = np.diag([1.0, 1e-3, 1e-4][:n])
            A = rng.standard_normal((n, n))
            S = A @ A.T + n * np.eye(n)
            Lc = np.linalg.cholesky(S)
            Jw = np.zeros((3, n))
            Jw[:n, :n] = Lc.T @ D
            J = np.concatenate([Jw, rng.standard_normal((3, n))], axis=0)
        elif name == "rank":
            lam = [rng.uniform(1, 2), rng.uniform(0.2, 0.8), 0.0][:n] if n == 3 else [rng.uniform(1, 2), 0.0]
            J = jacobian_with_spectrum(rng, sorted(lam, reverse=True), n)
        elif name == "scaled":
            J = rng.standard_normal((6, n)) * 10.0 ** rng.uniform(-6, 6)
        else:
            raise ValueError(name)
        out.append(J)
    return np.array(out)


def pencil_of_columns(Jr: np.ndarray, keep: list[int]) -> tuple[np.ndarray, list]:
    """The mpmath h-basis of the columns ``keep`` of one configuration ``Jr`` (6 × n): the pitches
    and each screw's θ (mpmath, embedded in n joint rates with 0 at the other columns)."""
    n = Jr.shape[1]
    if len(keep) == 2:
        pitches, th = reference_h(Jr[:, keep])
        cols = [[mpmath.mpf(float(x)) for x in th[:, c]] for c in range(2)]
    else:  # one column: its own screw, pitch ω·v/|ω|²
        with mpmath.workdps(50):
            w0, v0 = ([mpmath.mpf(float(x)) for x in Jr[i : i + 3, keep[0]]] for i in (0, 3))
            wv = mpmath.fsum(a * b for a, b in zip(w0, v0, strict=True))
            pitches = np.array([float(wv / mpmath.fsum(a * a for a in w0))])
        cols = [[mpmath.mpf(1)]]
    thetas = []
    for col in cols:
        x = [mpmath.mpf(0)] * n
        for i, t in zip(keep, col, strict=True):
            x[i] = t
        thetas.append(x)
    return pitches, thetas
