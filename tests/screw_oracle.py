"""An independent screw-theory oracle for degenerate screw systems (mpmath, 50 digits).

Nothing here imports screwsym: the expected answers of ``tests/test_degenerate.py`` come from
classical screw theory, evaluated on the exact float input with mpmath.

The screw system of a Jacobian J (6 × n, rows [ω; v]) is S = span of its columns (dim m).
Its translations T = S ∩ {ω = 0} (dim t), its screws a complement W (dim r = rank Jω), and
s = n − m self-motions. The pitch form ω·v restricted to S is the pencil g0 θ = 2h g θ.
With orthonormal ω-coordinates on W (so g = I there) and an orthonormal basis of the
translations' v, the coupling C = ωᵀ v_T has the principal cosines between range(Jω) and
range(B) as singular values; k = rank C. A screw y ∈ W with Cᵀy ≠ 0 can be given any pitch
by adding a translation, so the finite principal pitches are the stationary values of the
pitch on ker Cᵀ (independent of the complement chosen): eigenvalues of ½ Pᵀ g0 P. The rest:
k (−∞, +∞) pairs, t − k lone +∞, s self-motions (+∞, kind "self-motion").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mpmath
import numpy as np

DPS = 50
#: singular-value ratios at or below ZERO are zero; at or above CLEAR genuine; between is
#: ambiguous (a bug in the test case, not in the code under test)
ZERO, CLEAR = 1e-12, 1e-10
INF = float("inf")


class OracleAmbiguous(AssertionError):
    """A rank decision of the oracle lies in the grey zone: the test case is badly posed."""


@dataclass
class Expected:
    """What classical screw theory says about one Jacobian."""

    n: int
    r: int  # rank Jω: finite-eigenvalue (screw) modes of the ω-basis
    t: int  # pure translations
    s: int  # self-motions
    k: int  # coupled translations
    h_pitches: list  # floats (finite as mpf->float) and ±inf, in the policy order
    h_pitches_mp: list  # finite pitches as mpf (decreasing)
    h_kinds: list
    omega_eigenvalues: list  # mpf, decreasing, n entries (exact zeros for the null space)
    omega_screw_pitches: list  # mpf, the screw modes' pitches (sorted decreasing)
    sigma_omega: list = field(default_factory=list)

    @property
    def omega_kind_counts(self) -> dict:
        return {"screw": self.r, "translation": self.t, "self-motion": self.s}


def _mat(J) -> mpmath.matrix:
    J = np.asarray(J, dtype=float)
    M = mpmath.matrix(J.shape[0], J.shape[1])
    for i in range(J.shape[0]):
        for j in range(J.shape[1]):
            M[i, j] = mpmath.mpf(float(J[i, j]))
    return M


def _svd(M):
    """Full SVD: U (p×p), singular values (list, decreasing, padded to min), V (q×q)."""
    p, q = M.rows, M.cols
    if p == 0 or q == 0:
        return None, [], mpmath.eye(q)
    U, S, V = mpmath.svd_r(M, full_matrices=True, compute_uv=True)
    sig = [S[i] for i in range(min(p, q))]
    return U, sig, V.T  # columns of V.T are right singular vectors


def _rank(sig, ref, what) -> int:
    if not sig or ref == 0:
        return 0
    r = 0
    for x in sig:
        ratio = x / ref
        if ratio >= CLEAR:
            r += 1
        elif ratio > ZERO:
            raise OracleAmbiguous(f"{what}: singular-value ratio {mpmath.nstr(ratio, 5)} is neither 0 nor clear")
    return r


def _cols(M, idx):
    out = mpmath.matrix(M.rows, len(idx))
    for jj, j in enumerate(idx):
        for i in range(M.rows):
            out[i, jj] = M[i, j]
    return out


def _rows(M, a, b):
    out = mpmath.matrix(b - a, M.cols)
    for i in range(a, b):
        for j in range(M.cols):
            out[i - a, j] = M[i, j]
    return out


def _orth(M, what):
    """An orthonormal basis of range(M) (columns) and its rank."""
    if M.cols == 0:
        return mpmath.matrix(M.rows, 0), 0
    U, sig, _ = _svd(M)
    r = _rank(sig, max(sig) if sig else 0, what)
    return _cols(U, range(r)), r


def _sym_eig(M):
    """Eigenvalues (decreasing) and eigenvectors (columns) of a symmetric mp matrix."""
    if M.rows == 0:
        return [], M
    Ms = (M + M.T) / 2
    E, Q = mpmath.eigsy(Ms)
    order = sorted(range(M.rows), key=lambda i: -E[i])
    return [E[i] for i in order], _cols(Q, order)


def oracle(J) -> Expected:
    """The classical answer for a float Jacobian ``J`` (6 × n), evaluated at 50 digits."""
    with mpmath.workdps(DPS):
        return _oracle(_mat(J))


def _oracle(M) -> Expected:
    n = M.cols
    Jw, Jv = _rows(M, 0, 3), _rows(M, 3, 6)
    # --- screw system S = range(J): rank, self-motions
    U, sigJ, _ = _svd(M)
    m = _rank(sigJ, max(sigJ), "rank J")
    s = n - m
    Sb = _cols(U, range(m))  # 6 × m orthonormal basis of S (Euclidean; only its span matters)
    Om, Vm = _rows(Sb, 0, 3), _rows(Sb, 3, 6)
    Uo, sigO, Vo = _svd(Om)
    # rank of Jω from Jω itself (the same number as rank of Om, decided once on the input)
    _, sigW, _ = _svd(Jw)
    r = _rank(sigW, max(sigW) if sigW else 0, "rank Jw")
    r_om = _rank(sigO, 1, "rank Jw on S")  # Sb is orthonormal: σ ≤ 1
    assert r_om == r, "rank of Jω on S equals rank Jω"
    t = m - r
    # translations: v of S·Z, Z = null vectors of Om
    Z = _cols(Vo, range(r, m))
    vT = Vm * Z if t else mpmath.matrix(3, 0)
    QT, rt = _orth(vT, "translations") if t else (mpmath.matrix(3, 0), 0)
    assert rt == t, "translations are independent"
    # screws: orthonormal ω coordinates y = S Z⊥ Σ⁻¹ a, ω_y = Uo[:, :r] a
    Ur = _cols(Uo, range(r))
    Vw = mpmath.matrix(3, r)
    for j in range(r):
        col = Vm * _cols(Vo, [j]) / sigO[j]
        for i in range(3):
            Vw[i, j] = col[i]
    G0 = (Ur.T * Vw + Vw.T * Ur) if r else mpmath.matrix(0, 0)
    # coupling: principal cosines between range(Jω) and range(B)
    k = 0
    P = mpmath.eye(r) if r else mpmath.matrix(0, 0)
    if r and t:
        C = Ur.T * QT  # r × t
        Uc, sigC, _ = _svd(C)
        k = 0
        for x in sigC:
            if x >= CLEAR:
                k += 1
            elif x > ZERO:
                raise OracleAmbiguous(f"coupling cosine {mpmath.nstr(x, 5)} is neither 0 nor clear")
        P = _cols(Uc, range(k, r))  # orthonormal basis of ker Cᵀ
    fin = []
    if r - k:
        fin, _ = _sym_eig(P.T * G0 * P)
        fin = [x / 2 for x in fin]
    h = [float(x) for x in fin] + [-INF, INF] * k + [INF] * (t - k) + [INF] * s
    kinds = ["screw"] * (r - k) + ["translation"] * (2 * k + t - k) + ["self-motion"] * s
    # --- ω-basis: eigenpairs of g, g0 diagonalised on clusters of g's eigenvalues
    g = Jw.T * Jw
    g0 = Jw.T * Jv + Jv.T * Jw
    lam, Q = _sym_eig(g)
    lam = [x if i < r else mpmath.mpf(0) for i, x in enumerate(lam)]
    pitches = []
    i = 0
    while i < r:
        j = i + 1
        while j < r:
            gap = (lam[j - 1] - lam[j]) / lam[0]
            if gap <= ZERO:
                j += 1
            elif gap < CLEAR:
                raise OracleAmbiguous(f"eigenvalue gap {mpmath.nstr(gap, 5)} is neither 0 nor clear")
            else:
                break
        E = _cols(Q, range(i, j))
        d, _ = _sym_eig(E.T * g0 * E)
        lam_c = sum(lam[i:j]) / (j - i)
        pitches += [x / (2 * lam_c) for x in d]
        i = j
    return Expected(
        n=n,
        r=r,
        t=t,
        s=s,
        k=k,
        h_pitches=h,
        h_pitches_mp=list(fin),
        h_kinds=kinds,
        omega_eigenvalues=lam,
        omega_screw_pitches=sorted(pitches, reverse=True),
        sigma_omega=list(sigW),
    )


def sensitivity(J, trials: int = 3, seed: int = 1) -> tuple[list, list]:
    """Largest change of each finite h-pitch and ω-basis screw pitch under random column-wise
    perturbations of size ε.

    Each column's ω and v blocks are perturbed by ε times their own norms (structural zeros,
    e.g. a prismatic column's ω, stay zero), the model of the rounding in a rigid motion, a
    basis change or a scaling. Used to set tolerances that a backward-stable method meets.
    """
    J = np.asarray(J, dtype=float)
    base = oracle(J)
    rng = np.random.default_rng(seed)
    eps = 2.0**-52
    out_h = [0.0] * len(base.h_pitches_mp)
    out_w = [0.0] * len(base.omega_screw_pitches)
    with mpmath.workdps(DPS):
        M0 = _mat(J)
        for _ in range(trials):
            M = M0.copy()
            for j in range(J.shape[1]):
                for blk in (0, 3):
                    nrm = float(np.linalg.norm(J[blk : blk + 3, j]))
                    if nrm == 0:
                        continue
                    u = rng.standard_normal(3)
                    u *= eps * nrm / np.linalg.norm(u)
                    for i in range(3):
                        M[blk + i, j] += mpmath.mpf(float(u[i]))
            e = _oracle(M)
            assert e.h_kinds == base.h_kinds, "a rounding-level perturbation changes the classical answer"
            for i, (a, b) in enumerate(zip(e.h_pitches_mp, base.h_pitches_mp, strict=True)):
                out_h[i] = max(out_h[i], float(abs(a - b)))
            for i, (a, b) in enumerate(zip(e.omega_screw_pitches, base.omega_screw_pitches, strict=True)):
                out_w[i] = max(out_w[i], float(abs(a - b)))
    return out_h, out_w


# ---------------------------------------------------------------- classical constructions


def screw(s, q, h=0.0) -> np.ndarray:
    """The unit screw column [s; q × s + h s] (s normalised)."""
    s = np.asarray(s, dtype=float)
    s = s / np.linalg.norm(s)
    q = np.asarray(q, dtype=float)
    return np.concatenate([s, np.cross(q, s) + h * s])


def prismatic(u) -> np.ndarray:
    """The pure translation column [0; u] (u normalised)."""
    u = np.asarray(u, dtype=float)
    return np.concatenate([np.zeros(3), u / np.linalg.norm(u)])


def cylindroid_pitches(h1, h2, phi, d) -> tuple:
    """Principal pitches of two screws at angle φ and distance d (mpmath closed form)."""
    with mpmath.workdps(DPS):
        h1, h2, phi, d = (mpmath.mpf(x) for x in (h1, h2, phi, d))
        c = (h1 + h2 + d * mpmath.cot(phi)) / 2
        w = mpmath.sqrt((h1 - h2) ** 2 + d**2) / (2 * mpmath.sin(phi))
        return (c + abs(w), c - abs(w))


def two_screws(h1, h2, phi, d) -> np.ndarray:
    """x̂ through 0 with pitch h1, (cos φ, sin φ, 0) through (0, 0, d) with pitch h2."""
    return np.column_stack([screw([1, 0, 0], [0, 0, 0], h1), screw([np.cos(phi), np.sin(phi), 0], [0, 0, d], h2)])


def ball_cylindroid(p0, m, alphas) -> np.ndarray:
    """Generators of Ball's cylindroid (axis z) at angles α: pitch p0 + m cos 2α.

    With principal screws x̂ (pitch pa = p0 + m) and ŷ (pb = p0 − m) through the origin, the
    combination cos α $a + sin α $b has direction (cos α, sin α, 0), axis point
    ω × v / |ω|² = (0, 0, −m sin 2α) and pitch p0 + m cos 2α.
    """
    cols = [screw([np.cos(a), np.sin(a), 0], [0, 0, -m * np.sin(2 * a)], p0 + m * np.cos(2 * a)) for a in alphas]
    return np.column_stack(cols)


def skew(d) -> np.ndarray:
    x, y, z = d
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], dtype=float)


def rigid_motion(J, R, d) -> np.ndarray:
    """J in a base frame moved by (R, d): Jω → R Jω, Jv → R Jv + [d]× R Jω."""
    J = np.asarray(J, dtype=float)
    w = R @ J[:3]
    return np.vstack([w, R @ J[3:] + skew(d) @ w])


def rotation_from_quaternion(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q)
    a, b, c, d = q
    return np.array(
        [
            [a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
            [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
            [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d],
        ]
    )
