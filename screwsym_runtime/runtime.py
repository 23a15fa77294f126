"""What every generated kernel shares: errors, input checks, result types, conventions, and
the degenerate rows.

Hand-written (``screwsym_runtime``, imported by the generated ``screwsym_kernels``), next to
:mod:`.policy` (the decision policy the library uses too). It imports NumPy alone.

Conventions (the same as :func:`screwsym.analyze`, so kernel and library agree):

* eigenvalues decrease; a unit θ's entry of largest magnitude is positive (the first such
  entry on ties);
* the decisions are :mod:`policy`'s: rank of Jω from its singular values ``|Jωθ|`` at the
  round-off level, self-motions from ``|Jv N y|``, coupling by principal cosines, clusters by
  eigenvalue gaps; every reported value follows from the twist ``Ĵθ = ω + ε v``:
  ``λ = |ω|²``, ``λ0 = 2 ω·v``, pitch ``λ0/(2λ)`` or ``+inf`` (translation, self-motion);
* every configuration is scaled by the power of two at its largest entry (exact) and must
  have that entry in 1e-150..1e150.

Regular rows (Jω of full column rank, distinct eigenvalues) go through the generated closed
forms; the others (translations, self-motions, repeated eigenvalues) through the per-row
routines :func:`omega_rows` and :func:`h_rows` below, which implement the library's
algorithm in NumPy.
"""

import contextlib
from typing import NamedTuple

import numpy as np

from . import policy

__all__ = [
    "InputError",
    "ShapeError",
    "SingularConfigurationError",
    "KIND_SCREW",
    "KIND_TRANSLATION",
    "KIND_SELF_MOTION",
    "CHUNK",
    "OmegaBasis",
    "HBasis",
    "as_batch",
    "float_batch",
    "jacobian_batch",
    "resolve_rtol",
    "sym_stack",
    "components",
    "check_columns",
    "rows_first",
    "canonical_sign",
    "omega_rows",
    "h_rows",
    "column_exponents",
    "closed_form_ok",
    "BACKENDS",
    "use_numba",
    "write_out",
]


class InputError(ValueError):
    """A kernel argument has a wrong value (non-finite, out of range, an all-zero column)."""


class ShapeError(InputError):
    """A kernel argument has the wrong shape."""


class SingularConfigurationError(ValueError):
    """A quantity does not exist at a configuration (e.g. the 3-RPS at a gain singularity)."""


#: ``kinds`` codes of :class:`OmegaBasis` and :class:`HBasis`.
KIND_SCREW, KIND_TRANSLATION, KIND_SELF_MOTION = 0, 1, 2

#: Rows per chunk: the temporaries of one chunk stay in cache and memory stays bounded.
CHUNK = 16384


class OmegaBasis(NamedTuple):
    """The ω-basis for a batch (leading axes ``...`` as in the input).

    Attributes:
        eigenvalues: ``(..., n)`` λ = |Jωθ|², decreasing (tiny, not snapped, for a translation).
        dual_parts: ``(..., n)`` λ0 = θᵀ g0 θ = 2 (Jωθ)·(Jvθ).
        pitches: ``(..., n)`` λ0 / (2λ); ``inf`` for a translation or self-motion.
        joint_rates: ``(..., n, n)`` unit eigenvectors θ as columns.
        twists: ``(..., 6, n)`` principal twists Ĵθ as columns, rows [ω; v].
        kinds: ``(..., n)`` int8: :data:`KIND_SCREW`, :data:`KIND_TRANSLATION`,
            :data:`KIND_SELF_MOTION`.
        repeated: ``(..., n)`` bool, the eigenvalue is repeated (within ``rtol``).
    """

    eigenvalues: np.ndarray
    dual_parts: np.ndarray
    pitches: np.ndarray
    joint_rates: np.ndarray
    twists: np.ndarray
    kinds: np.ndarray
    repeated: np.ndarray


class HBasis(NamedTuple):
    """The h-basis (Ball's principal screws) for a batch: always n screws per configuration.

    Attributes:
        pitches: ``(..., n)`` finite pitches decreasing, then a ``-inf, +inf`` pair per
            translation coupled to the screws, then ``+inf`` per uncoupled translation, then
            ``+inf`` per self-motion (``kinds`` tells them apart).
        joint_rates: ``(..., n, n)`` unit θ per screw (columns); for an infinite pitch the
            limiting direction.
        twists: ``(..., 6, n)`` Ĵθ; for an infinite pitch the pure translation ``Ĵθ``
            (its ω is round-off).
        directions: ``(..., 3, n)`` unit axis directions (of v for an infinite pitch; 0 for
            a self-motion).
        points: ``(..., 3, n)`` the axis point nearest the origin; NaN for an infinite
            pitch, which has no axis (documented, test with ``finite``).
        finite: ``(..., n)`` bool, the pitch is finite.
        kinds: ``(..., n)`` int8 :data:`KIND_SCREW` (finite), :data:`KIND_TRANSLATION`
            (±inf), :data:`KIND_SELF_MOTION`.
    """

    pitches: np.ndarray
    joint_rates: np.ndarray
    twists: np.ndarray
    directions: np.ndarray
    points: np.ndarray
    finite: np.ndarray
    kinds: np.ndarray


def _where(i, batch):
    return tuple(int(k) for k in np.unravel_index(i, batch)) if batch else ()


def float_batch(name, x, trailing):
    """``x`` as a C-contiguous float64 array ``(N, *trailing)`` and the batch shape (no value checks).

    Raises:
        ShapeError: wrong trailing shape. InputError: not numeric.
    """
    if isinstance(x, str | bytes):
        raise InputError(f"{name}: expected an array of real numbers, got a string")
    try:
        a = np.asarray(x)
        if a.dtype.kind == "c" or (a.dtype == object and any(isinstance(v, complex) for v in a.flat)):
            raise InputError(f"{name}: expected an array of real numbers, got complex entries")
        if a.dtype.kind not in "biuf" and a.dtype != object:
            raise InputError(f"{name}: expected an array of real numbers, got dtype {a.dtype}")
        a = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{name}: expected an array of real numbers ({exc})") from None
    t = tuple(trailing)
    if a.ndim < len(t) or a.shape[a.ndim - len(t) :] != t:
        raise ShapeError(f"{name}: expected shape (..., {', '.join(map(str, t))}), got {a.shape}")
    batch = a.shape[: a.ndim - len(t)]
    return np.ascontiguousarray(a.reshape((-1,) + t)), batch


def as_batch(name, x, trailing):
    """``x`` as a C-contiguous float64 array ``(N, *trailing)`` and the batch shape.

    Raises:
        ShapeError: wrong trailing shape. InputError: not numeric, or non-finite entries
            (the message names the first bad configuration).
    """
    a, batch = float_batch(name, x, trailing)
    if a.size and not np.isfinite(a).all():
        bad = ~np.isfinite(a).reshape(a.shape[0], -1).all(axis=1)
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"{name}: non-finite entries in configuration {_where(i, batch)}")
    return a, batch


def jacobian_batch(name, x, n, reference=None, lo=policy.SCALE_MIN, hi=policy.SCALE_MAX):
    """A batch of ``(..., 6, n)`` Jacobians, each scaled by the power of two at its largest entry.

    Returns:
        ``(J, e, batch, ref)``: the scaled ``(N, 6, n)`` array, the exponents ``e`` (N,) (the
        input row is ``J · 2**e``), the batch shape, and the reference magnitudes ``(N, 2)``
        of Jω and Jv (scaled alike; 0 when ``reference`` is None).

    Raises:
        ShapeError, InputError: as :func:`as_batch`; a configuration whose largest entry is
        outside ``lo..hi`` (1e-150..1e150), or whose Jω is not zero but below
        ``policy.ROTATION_MIN`` of its largest entry, naming it.
    """
    J, batch = as_batch(name, x, (6, n))
    N = J.shape[0]
    big = np.abs(J).reshape(N, -1).max(axis=1) if N else np.zeros(0)
    bad = (big > 0) & ~((big >= lo) & (big <= hi))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(
            f"{name}: configuration {_where(i, batch)} has largest entry {big[i]:.3g}, outside the accepted "
            f"{lo:.0e}..{hi:.0e}; rescale it"
        )
    wbig = np.abs(J[:, :3]).reshape(N, -1).max(axis=1) if N else np.zeros(0)
    low = ~policy.rotation_in_range(wbig, big)
    if low.any():
        i = int(np.flatnonzero(low)[0])
        raise InputError(f"{name}: " + policy.rotation_message(f"configuration {_where(i, batch)}", wbig[i], big[i]))
    e = np.frexp(big)[1].astype(np.int64)
    J = np.ldexp(J, -e[:, None, None])
    if reference is None:
        ref = np.zeros((N, 2))
    else:
        r = np.asarray(reference, dtype=np.float64)
        if r.shape[-1:] != (2,):
            raise ShapeError(f"reference: expected shape (..., 2) (of Jω and of Jv), got {r.shape}")
        try:
            r = np.broadcast_to(r, batch + (2,)).reshape(N, 2)
        except ValueError:
            raise ShapeError(f"reference: shape {r.shape} does not broadcast to the batch {batch}") from None
        if not (np.isfinite(r).all() and (r >= 0).all()):
            raise InputError("reference: expected finite magnitudes >= 0")
        ref = np.ldexp(r, -e[:, None])
    return J, e, batch, ref


def resolve_rtol(rtol, n):
    """``rtol`` checked, or the policy's round-off default for ``n`` joints.

    Raises:
        InputError: not a number in (0, 1) (the policy's ``TypeError``/``ValueError``, as the
            kernels' own error).
    """
    try:
        return policy.resolve_rtol(rtol, n)
    except (TypeError, ValueError) as exc:
        raise InputError(str(exc)) from None


def sym_stack(upper, n):
    """A ``(K, n, n)`` symmetric array from its upper-triangle entries (row-major)."""
    K = upper[0].shape[0]
    out = np.empty((K, n, n))
    k = 0
    for i in range(n):
        for j in range(i, n):
            out[:, i, j] = out[:, j, i] = upper[k]
            k += 1
    return out


def components(J):
    """A chunk ``(K, r, c)`` as a C-contiguous ``(r, c, K)`` array: each entry a contiguous row."""
    return np.ascontiguousarray(J.transpose(1, 2, 0))


def check_columns(name, X, start, batch):
    """An all-zero Jacobian column (``X`` from :func:`components`) is a modelling error."""
    nonzero = (X != 0).any(axis=0)  # (n, K)
    if not nonzero.all():
        j, i = (int(k) for k in np.argwhere(~nonzero)[np.argmin(np.argwhere(~nonzero)[:, 1])])
        raise InputError(
            f"{name}: column {j} is all zero in configuration {_where(start + i, batch)} "
            f"(joint {j + 1} produces no twist)"
        )


def rows_first(a, batch, trailing):
    """A component-major result ``(*trailing, N)`` viewed as ``(*batch, *trailing)`` (no copy).

    The arrays the kernels return are such views (strided, not C-contiguous); use
    ``np.ascontiguousarray`` where a C layout matters.
    """
    return np.moveaxis(a, -1, 0).reshape(batch + tuple(trailing))


#: The sign convention for stacks, and the closed forms' conditioning gate: the policy's.
canonical_sign = policy.canonical_sign_rows
CLOSED_FORM_RATIO = policy.CLOSED_FORM_RATIO


def closed_form_ok(sigma_min, sigma_max):
    """Rows whose conditioning the closed forms resolve (see :data:`policy.CLOSED_FORM_RATIO`)."""
    return sigma_min > CLOSED_FORM_RATIO * sigma_max


def column_exponents(X):
    """Per column of a chunk ``X`` (6, n, K): the power-of-two exponent of its largest entry."""
    return np.frexp(np.abs(X).max(axis=0))[1]


# --------------------------------------------------------------------------- backends

#: The ``backend`` values of the kernels: None picks numba when it is importable.
BACKENDS = (None, "numpy", "numba")
#: What ``backend=None`` means: None (numba when importable), or "numpy"/"numba"; set it with
#: :func:`set_backend` or :func:`use_backend`.
DEFAULT_BACKEND = None
_numba_found = None
_BACKENDS = (None, "numpy", "numba")


def set_backend(backend):
    """Set what ``backend=None`` means for every kernel: ``None`` (numba when importable, the
    default), ``"numpy"`` (nothing compiled: no first-call compilation) or ``"numba"``; returns
    the previous setting.

    Raises:
        ValueError: another value.
    """
    global DEFAULT_BACKEND
    if backend not in _BACKENDS:
        raise ValueError(f"backend: expected None, 'numpy' or 'numba', got {backend!r}")
    old, DEFAULT_BACKEND = DEFAULT_BACKEND, backend
    return old


@contextlib.contextmanager
def use_backend(backend):
    """:func:`set_backend` for a ``with`` block, the previous setting restored after it."""
    old = set_backend(backend)
    try:
        yield
    finally:
        set_backend(old)


def use_numba(backend):
    """Whether a kernel call with ``backend`` runs compiled (numba) code.

    Raises:
        ValueError: ``backend`` is not None, ``"numpy"`` or ``"numba"``.
        ImportError: ``backend="numba"`` and numba is not installed.
    """
    global _numba_found
    if backend is None:
        backend = DEFAULT_BACKEND
    if backend is None or backend == "numba":
        if _numba_found is None:
            import importlib.util

            _numba_found = importlib.util.find_spec("numba") is not None
        if backend == "numba" and not _numba_found:
            raise ImportError("backend='numba': numba is not installed (pip install numba), use backend='numpy'")
        return _numba_found
    if backend == "numpy":
        return False
    raise ValueError(f"backend: expected None, 'numpy' or 'numba', got {backend!r}")


def write_out(out, res):
    """Copy a result into the caller's ``out`` (a result of the same type and shapes) and return it."""
    if out is None:
        return res
    if type(out) is not type(res):
        raise InputError(f"out: expected a {type(res).__name__} of result arrays, got {type(out).__name__}")
    for name, a, b in zip(res._fields, out, res, strict=True):
        if not isinstance(a, np.ndarray) or a.shape != b.shape or a.dtype != b.dtype:
            raise InputError(f"out.{name}: expected a {b.dtype} array {b.shape}")
        a[...] = b
    return out


# --------------------------------------------------------------------------- degenerate rows


_sign = policy.canonical_sign
_eigh_desc = policy.FloatOps.eigh
_CODES = {"screw": KIND_SCREW, "translation": KIND_TRANSLATION, "self-motion": KIND_SELF_MOTION}


def _decide(Jw, Jv, rtol, ref):
    """The policy's decisions for one scaled configuration (:func:`policy.decide`):
    ``(r, thetas, kinds, repeated)`` with the kinds as codes."""
    d = policy.decide(policy.FloatOps, Jw, Jv, rtol, tuple(ref))
    return d.r, d.thetas, [_CODES[k] for k in d.kinds], d.repeated


def _decide_batch(J, rtol, ref):
    """:func:`_decide` for a batch ``J`` (K, 6, n) at once (LAPACK on stacks), by rank.

    The same rules (the policy's functions) on stacks; rows whose null space holds translations
    and self-motions together, or with a repeated non-zero eigenvalue (both rare), go through
    :func:`_decide` one at a time. Returns ``(theta, kinds, repeated)`` shaped (K, n, n), (K, n), (K, n).
    """
    K, _, n = J.shape
    Jw, Jv = J[:, :3], J[:, 3:]
    _, s, vt = np.linalg.svd(Jw, full_matrices=True)
    sig = np.zeros((K, n))
    sig[:, : s.shape[1]] = s
    V = vt.transpose(0, 2, 1)
    r = (sig > policy.rank_tolerance(sig[:, 0], rtol, ref[:, 0])[:, None]).sum(axis=1)
    lam = sig * sig
    gaps = (lam[:, :-1] - lam[:, 1:]) <= policy.cluster_tolerance(lam[:, :1], rtol)
    within = np.arange(n - 1)[None, :] < (r - 1)[:, None]  # both members are screws
    one_by_one = (gaps & within).any(axis=1)
    # the self-motion count on the column-equilibrated J (policy.self_motion_count)
    selfm = np.zeros(K, dtype=np.int64)
    has_null = r < n
    if has_null.any():
        h = np.flatnonzero(has_null)
        se = np.zeros((len(h), n))
        sv = np.linalg.svd(policy.equilibrated_rows(J[h], ref[h], rtol), compute_uv=False)
        se[:, : sv.shape[1]] = sv
        tol = policy.self_motion_threshold(se[:, 0], rtol)
        selfm[h] = np.minimum((se <= tol[:, None]).sum(axis=1), n - r[h])
    one_by_one |= (selfm > 0) & (selfm < n - r)
    theta = np.empty((K, n, n))
    kinds = np.empty((K, n), dtype=np.int8)
    repeated = np.zeros((K, n), dtype=bool)
    for k in np.flatnonzero(one_by_one):
        _, th, kd, rep = _decide(Jw[k], Jv[k], rtol, ref[k])
        theta[k], kinds[k], repeated[k] = np.stack(th, -1), kd, rep
    for rr in np.unique(r[~one_by_one]):
        i = np.flatnonzero(~one_by_one & (r == rr))
        T = V[i].copy()
        m = n - rr
        kd = np.full((len(i), n), KIND_SCREW, dtype=np.int8)
        if m:
            N = T[:, :, rr:]
            if m > 1:
                B = Jv[i] @ N
                N = N @ np.linalg.eigh(B.transpose(0, 2, 1) @ B)[1][:, :, ::-1]
            T[:, :, rr:] = N
            kd[:, rr:] = np.where((selfm[i] == m)[:, None], KIND_SELF_MOTION, KIND_TRANSLATION)
            repeated[i, rr:] = m > 1
        theta[i] = T * canonical_sign(*[T[:, j, :] for j in range(n)])[:, None, :]
        kinds[i] = kd
    return theta, kinds, repeated


def omega_rows(J, rtol, ref):
    """The ω-basis of scaled configurations ``J`` (K, 6, n) by the policy's route (degenerate rows),
    batched by rank (:func:`_decide_batch`).

    Returns ``(lam, lam0, pitch, theta, twist, kinds, repeated)`` shaped ``(K, n)``,
    ``(K, n, n)``, ``(K, 6, n)``.
    """
    theta, kinds, repeated = _decide_batch(J, rtol, ref)
    W, V = J[:, :3] @ theta, J[:, 3:] @ theta
    lam = (W * W).sum(axis=1)
    lam0 = 2.0 * (W * V).sum(axis=1)
    screw = kinds == KIND_SCREW
    pitch = np.where(screw, lam0 / (2.0 * np.where(screw, lam, 1.0)), np.inf)
    twist = np.concatenate([W, V], axis=1)
    return lam, lam0, pitch, theta, twist, kinds, repeated


def h_rows(J, rtol, ref):
    """Ball's principal screws of scaled configurations ``J`` (K, 6, n) by the policy's route.

    The library's algorithm (:func:`screwsym.h_basis._h_basis`): the decisions of the
    ω-basis, the columns scaled by the policy's equilibration, the principal cosines between
    range(Jω) and range(B) for the coupling, the compressed pencil for the finite pitches.
    Rows without self-motions are batched by their rank and their number of coupled
    translations (:func:`_h_batch`); rows with self-motions (their joints locked first) go one
    at a time (:func:`_h_one`).

    Returns ``(pitch, theta, twist, direction, point, kinds)``.
    """
    K, _, n = J.shape
    pitch, theta = np.empty((K, n)), np.empty((K, n, n))
    kinds = np.empty((K, n), dtype=np.int8)
    _, dk, _ = _decide_batch(J, rtol, ref)
    rank = (dk == KIND_SCREW).sum(axis=1)
    selfm = (dk == KIND_SELF_MOTION).any(axis=1)
    for k in np.flatnonzero(selfm):
        for c, (h, th, kd) in enumerate(_h_one(J[k, :3], J[k, 3:], rtol, ref[k])):
            pitch[k, c], theta[k, :, c], kinds[k, c] = h, th, kd
    for r in np.unique(rank[~selfm]):
        i = np.flatnonzero(~selfm & (rank == r))
        pitch[i], theta[i], kinds[i] = _h_batch(J[i, :3], J[i, 3:], int(r), rtol, ref[i])
    # the twists, and the axes from the twists scaled by a power of two (exact; the axis and point
    # do not change): |w|² of a tiny twist would underflow (an inf direction)
    w, v = J[:, :3] @ theta, J[:, 3:] @ theta
    twist = np.concatenate([w, v], axis=1)
    finite = np.isfinite(pitch)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ew = np.frexp(np.abs(w).max(axis=1))[1][:, None, :]
        ws, vw = np.ldexp(w, -ew), np.ldexp(v, -ew)
        ww = (ws * ws).sum(axis=1)[:, None, :]
        ev = np.frexp(np.abs(v).max(axis=1))[1][:, None, :]
        vs = np.ldexp(v, -ev)
        vn = np.sqrt((vs * vs).sum(axis=1))[:, None, :]
        direction = np.where(finite[:, None, :], ws / np.sqrt(ww), vs / vn)
        direction = np.where((kinds == KIND_SELF_MOTION)[:, None, :], 0.0, direction)
        point = np.where(finite[:, None, :], np.cross(ws, vw, axis=1) / ww, np.nan)
    return pitch, theta, twist, direction, point, kinds


def _unit_rates_rows(X, e):
    """The unit θ along ``D x``, ``D = diag(2**-e)``, for stacks (X (K, n, c): joint rates of the
    column-scaled J; e (K, n)), with the sign convention. ``D x`` is first scaled by the power of
    two that brings its largest component into [1/2, 1) (exact): neither 2**-e (it overflows for a
    column whose largest entry is subnormal) nor ``D x`` (|D x|² underflows beside a translation
    whose twist is tiny) leaves the float range."""
    k = np.frexp(X)[1] - e[:, :, None]
    nz = X != 0
    top = np.where(nz, k, np.iinfo(np.int64).min).max(axis=1)
    top = np.where(nz.any(axis=1), top, 0)
    Y = np.ldexp(X, -e[:, :, None] - top[:, None, :])
    Y = Y / np.sqrt((Y * Y).sum(axis=1))[:, None, :]
    return Y * canonical_sign(*[Y[:, j, :] for j in range(Y.shape[1])])[:, None, :]


def _h_batch(Jw, Jv, r, rtol, ref):
    """Ball's principal screws of a stack of rows (K, 3, n) without self-motions whose Jω has rank
    ``r`` (the policy's): ``(pitch (K, n), theta (K, n, n), kinds (K, n))``: finite pitches
    (decreasing), (−∞, +∞) pairs, then +∞, grouped by the number of coupled translations."""
    K, _, n = Jw.shape
    t = n - r
    e = policy.column_exponents_rows(np.concatenate([Jw, Jv], axis=1), ref, rtol)[2]
    Jwt, Jvt = np.ldexp(Jw, -e[:, None, :]), np.ldexp(Jv, -e[:, None, :])
    _, s, vt = np.linalg.svd(Jwt, full_matrices=True)
    sig = np.zeros((K, n))
    sig[:, : s.shape[1]] = s
    V = vt.transpose(0, 2, 1)
    Qr, Nt = V[:, :, :r], V[:, :, r:]
    if t > 1:
        Bt = Jvt @ Nt
        Nt = Nt @ np.linalg.eigh(Bt.transpose(0, 2, 1) @ Bt)[1][:, :, ::-1]
    W = Jwt @ Qr
    Bt = Jvt @ Nt
    g0t = Jwt.transpose(0, 2, 1) @ Jvt
    g0t = g0t + g0t.transpose(0, 2, 1)
    A = Qr.transpose(0, 2, 1) @ g0t @ Qr
    Bc = W.transpose(0, 2, 1) @ Bt
    lam = sig[:, :r] ** 2
    pitch, theta = np.empty((K, n)), np.empty((K, n, n))
    kinds = np.full((K, n), KIND_TRANSLATION, dtype=np.int8)
    if r and t:
        sb = np.sqrt((Bt * Bt).sum(axis=1))
        Ds, Db = 1.0 / sig[:, :r], 1.0 / sb
        U, cs, Vt = np.linalg.svd(Ds[:, :, None] * Bc * Db[:, None, :], full_matrices=True)
        tol_c = policy.coupling_tolerance(sig[:, 0] / sig[:, r - 1], sb.max(axis=1) / sb.min(axis=1), rtol)
        coupled = (cs > tol_c[:, None]).sum(axis=1)
    else:
        coupled = np.zeros(K, dtype=np.int64)
    for k in np.unique(coupled):
        i = np.flatnonzero(coupled == k)
        q = r - k
        if r and t:
            Z = Ds[i][:, :, None] * U[i][:, :, k:]
            Wc = Db[i][:, :, None] * Vt[i][:, :k, :].transpose(0, 2, 1)
            Wu = Db[i][:, :, None] * Vt[i][:, k:, :].transpose(0, 2, 1)
        else:
            Z = np.zeros((len(i), r, r))
            Z[:, np.arange(r), np.arange(r)] = 1.0 / sig[i][:, :r]
            Wc, Wu = np.zeros((len(i), t, 0)), np.broadcast_to(np.eye(t), (len(i), t, t))
        if q:
            Zt = Z.transpose(0, 2, 1)
            M, G = Zt @ A[i] @ Z, Zt @ (lam[i][:, :, None] * Z)
            Li = np.linalg.inv(np.linalg.cholesky(G))
            C = Li @ M @ Li.transpose(0, 2, 1)
            mu, Y = np.linalg.eigh((C + C.transpose(0, 2, 1)) / 2)
            mu, Y = mu[:, ::-1], Y[:, :, ::-1]
            X1 = Z @ (Li.transpose(0, 2, 1) @ Y)
            h = mu / 2
            th = Qr[i] @ X1
            if k:
                rhs = (2 * h)[:, None, :] * (lam[i][:, :, None] * X1) - A[i] @ X1
                th = th + Nt[i] @ (np.linalg.pinv(Bc[i], rcond=EPS_LSTSQ * max(r, t)) @ rhs)
            order = np.argsort(-h, axis=1, kind="stable")
            pitch[i, :q] = np.take_along_axis(h, order, axis=1)
            theta[i, :, :q] = np.take_along_axis(_unit_rates_rows(th, e[i]), order[:, None, :], axis=2)
            kinds[i, :q] = KIND_SCREW
        c = q
        if k:
            Tc = _unit_rates_rows(Nt[i] @ Wc, e[i])
            for j in range(k):
                pitch[i, c], pitch[i, c + 1] = -np.inf, np.inf
                theta[i, :, c] = theta[i, :, c + 1] = Tc[:, :, j]
                c += 2
        if t - k:
            pitch[i, c:] = np.inf
            theta[i, :, c:] = _unit_rates_rows(Nt[i] @ Wu, e[i])
    return pitch, theta, kinds


#: The relative cut-off of ``numpy.linalg.lstsq(rcond=None)`` (eps · max(shape)), for its pseudo-inverse.
EPS_LSTSQ = float(np.finfo(np.float64).eps)


def _h_one(Jw, Jv, rtol, ref):
    """Ball's principal screws of one scaled configuration with self-motions: ``[(h, θ, kind)]``."""
    n = Jw.shape[1]
    r, thetas, kinds, _ = _decide(Jw, Jv, rtol, ref)
    selfm = [th for th, kd in zip(thetas, kinds, strict=True) if kd == KIND_SELF_MOTION]
    if len(selfm) == n:  # every joint a self-motion
        return [(np.inf, th, KIND_SELF_MOTION) for th in selfm]
    # the self-motions (the policy's, decided on J itself) locked before the column scaling: the
    # other screws are those of J without a pivot column per self-motion (a column below rtol of
    # the others is a self-motion, and the column scaling would make it as large as the rest: the
    # screws of the column-scaled J would then be that joint's own)
    locked = policy.lock_columns(selfm)
    keep = [k for k in range(n) if k not in locked]
    pitch, theta, kd = _h_batch(Jw[None][:, :, keep], Jv[None][:, :, keep], r, rtol, np.asarray(ref)[None])
    out = []
    for c in range(len(keep)):
        y = np.zeros(n)
        y[keep] = theta[0, :, c]  # (unit, and its largest entry keeps its sign: the sign convention holds)
        out.append((pitch[0, c], y, kd[0, c]))
    return out + [(np.inf, th, KIND_SELF_MOTION) for th in selfm]
