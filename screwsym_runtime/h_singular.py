"""Ball's principal screws of rows whose g is singular, compiled (numba): the h-basis rows the
compiled closed forms flag because Jω is rank-deficient (a pure-translation column, as in every
3-RPS configuration), a large batch in chunks on several threads (``compiled.run_rows``).

The algorithm is the NumPy route's (``runtime.h_rows``: ``_decide_batch`` for the decisions, then
``_h_batch``), step by step (:mod:`.h_singular_row`), each decision the policy's rule function
compiled and taken only where it holds by :data:`policy.MARGIN`:

* the rank r of Jω from its singular values (:func:`policy.rank_tolerance`);
* no self-motion, certainly: :func:`policy.translation_gate` on a lower bound of σ_min(Jv N)
  (:func:`policy.translation_lower_bound`, the gate the compiled 4–6-DOF kernels use), else the
  policy's own count: the least singular value of the equilibrated J̃ above
  :func:`policy.self_motion_threshold`;
* the column equilibration of :func:`policy.column_exponents_rows`
  (:func:`policy.equilibration_scales`);
* the coupled translation by its principal cosine against :func:`policy.coupling_tolerance`,
  the compressed pencil for the finite pitches, the (−∞, +∞) pair and the +∞ translation, unit
  rates with the sign convention (``rows_numba.sign2``/``sign3``).

The linear algebra is one Jacobi rotation (:mod:`.jacobi_numba`): one-sided Jacobi SVDs and a
2 × 2 symmetric eigen-solve. Every function is compiled once, for one signature: the driver
cached on disk with the other kernels (``compiled.jit``), the two steps
``compiled.called``, the small helpers ``compiled.inlined``; its cold first call compiles in
about 2× the ω 3-DOF kernel's time (docs/performance.md).

3-DOF rows of the common case (rank 2, one coupled translation: every 3-RPS configuration) run
first in lanes over blocks of rows (:mod:`.h_singular_lanes`, the same steps vectorised across
rows, bit for bit the scalar driver's results); the rows they leave go through the scalar driver
:func:`_serial` (from :func:`finish_rows`: only if at least :data:`MIN_ROWS` of them, else to the
NumPy route, so that a batch the lanes decide never compiles the scalar driver).

The compiled h-basis kernels (n = 2, 3) hand it their degenerate rows (``compiled.finish_h``; at
least :data:`MIN_ROWS` of them, else the NumPy route takes them at once). A row this route
cannot decide with certainty is left to the NumPy route (``runtime.h_rows``), which then writes
all of it: a decision within the margin of its threshold, a self-motion, Jω of rank 0 or n, two
uncoupled translations (NumPy's basis between them is LAPACK's choice), a Jacobi SVD that did not
converge.
"""

import math

import numpy as np

from .compiled import inlined, jit, pow2, run_rows
from .h_singular_lanes import LEFT as LANES_LEFT
from .h_singular_lanes import lanes as _lanes
from .h_singular_row import decisions, ldexp, screws
from .h_singular_row import exponent as _exponent
from .runtime import KIND_SCREW, KIND_TRANSLATION

__all__ = ["finish_rows", "compiled_rows", "SIZES", "MIN_ROWS"]


@inlined
def _write(A, TH, hs, k, n, e0, pitch, theta, twist, direction, point, finite, kinds):
    """Row ``k``'s results from the pitches ``hs`` and the unit θ (columns of ``TH``), as
    ``runtime.h_rows``'s last steps: the twists Ĵθ (of the unscaled row: times 2**e0), the axes and
    points from the twists scaled by a power of two (exact)."""
    for c in range(n):
        for j in range(n):
            theta[k, j, c] = TH[j, c]
        big_w = 0.0
        big_v = 0.0
        for i in range(6):
            x = 0.0
            for j in range(n):
                x += A[i, j] * TH[j, c]
            twist[k, i, c] = x  # (scaled below)
            if i < 3:
                big_w = max(big_w, abs(x))
            else:
                big_v = max(big_v, abs(x))
        h = hs[c]
        pitch[k, c] = h
        fin = math.isfinite(h)
        finite[k, c] = fin
        kinds[k, c] = KIND_SCREW if fin else KIND_TRANSLATION
        ex = -_exponent(big_w if fin else big_v)  # the axis from the twist times 2**ex
        ww = 0.0
        for i in range(3):
            y = ldexp(twist[k, i if fin else 3 + i, c], ex)
            direction[k, i, c] = y
            ww += y * y
        nw = math.sqrt(ww)
        for i in range(3):
            direction[k, i, c] /= nw
        if fin:
            w0, w1, w2 = ldexp(twist[k, 0, c], ex), ldexp(twist[k, 1, c], ex), ldexp(twist[k, 2, c], ex)
            v0, v1, v2 = ldexp(twist[k, 3, c], ex), ldexp(twist[k, 4, c], ex), ldexp(twist[k, 5, c], ex)
            point[k, 0, c] = (w1 * v2 - w2 * v1) / ww
            point[k, 1, c] = (w2 * v0 - w0 * v2) / ww
            point[k, 2, c] = (w0 * v1 - w1 * v0) / ww
        else:
            for i in range(3):
                point[k, i, c] = math.nan
        for i in range(6):
            twist[k, i, c] = ldexp(twist[k, i, c], e0)


@jit
def _serial(J, idx, rtol, ref, pitch, theta, twist, direction, point, finite, kinds, left, work, vec, e):
    """Rows ``idx`` of the batch ``J`` (N, 6, n, unscaled), one thread (numba releases the GIL, so
    threads run it side by side): each scaled by the power of two at its largest entry (as
    ``runtime.jacobian_batch``), its screws written, or ``left[m]`` the step that left it.
    ``work`` (9, 6, 3), ``vec`` (2, 3) and ``e`` (3,): the thread's work arrays (:func:`_work`)."""
    n = J.shape[2]
    A, AT, X, V, P, R, S, F, TH = work[0], work[1], work[2], work[3], work[4], work[5], work[6], work[7], work[8]
    s, hs = vec[0], vec[1]
    one_ref = ref.shape[0] == 1
    for m in range(idx.shape[0]):
        k = idx[m]
        big = 0.0
        for i in range(6):
            for j in range(n):
                big = max(big, abs(J[k, i, j]))
        e0 = _exponent(big)
        sc = pow2(-e0)
        for i in range(6):
            for j in range(n):
                A[i, j] = J[k, i, j] * sc
        kr = 0 if one_ref else k
        rw = ref[kr, 0] * sc
        rv = ref[kr, 1] * sc
        code, r = decisions(A, n, rw, rv, rtol, X, V, s, P, e, AT, R, hs)
        if code == 0:
            code = screws(A, n, r, rtol, e, AT, X, V, s, P, R, S, F, TH, hs)
        if code == 0:
            _write(A, TH, hs, k, n, e0, pitch, theta, twist, direction, point, finite, kinds)
        left[m] = code


def _work():
    """One thread's work arrays for :func:`_serial` (allocated here: no allocation compiled)."""
    return np.zeros((9, 6, 3)), np.zeros((2, 3)), np.zeros(3, np.int64)


#: The joint counts this route takes (the compiled h-basis kernels' sizes).
SIZES = (2, 3)
#: Fewer degenerate rows than this go to the NumPy route at once: their NumPy cost (about 10 µs a
#: row) is below the compiled route's first call in a process (its cache load, or its compile).
MIN_ROWS = 512
#: The code of a row the lanes left and the scalar driver did not run (:func:`compiled_rows`).
LEFT_BY_LANES = LANES_LEFT


def compiled_rows(J, i, rtol, ref, bufs, scalar_min=0):
    """The rows ``i`` of the batch ``J`` (N, 6, n, unscaled; n in :data:`SIZES`; references ``ref``
    (N, 2) or (1, 2)): their screws into ``bufs`` (the ``(N, ...)`` result arrays of
    ``compiled.h_buffers``) where this route decides them. Returns the step per row that left it to
    the NumPy route (0: decided here). 3-DOF rows go through the lanes (:mod:`.h_singular_lanes`)
    first; the rows they leave (and 2-DOF rows) through the scalar driver :func:`_serial`, if at
    least ``scalar_min`` of them (else they are left, code :data:`LEFT_BY_LANES`: the scalar
    driver's first call in a process, its cache load or compile, costs more than the NumPy route
    on a few rows). A large batch runs in chunks on several threads (``compiled.run_rows``: the
    indices and ``left`` cut; the scalar driver's chunks each with their own work arrays)."""
    idx = np.ascontiguousarray(i, dtype=np.int64)
    left = np.zeros(idx.size, np.int8)
    rtol = float(rtol)
    rest = None
    sub_idx, sub = idx, left
    if J.shape[2] == 3:
        args = (J, idx, rtol, ref, *bufs, left)
        run_rows(_lanes, idx.size, *args, cut=(1, len(args) - 1))
        rest = np.flatnonzero(left)
        if rest.size < max(1, scalar_min):
            return left
        sub_idx, sub = idx[rest], np.zeros(rest.size, np.int8)
    args = (J, sub_idx, rtol, ref, *bufs, sub)
    run_rows(_serial, sub_idx.size, *args, cut=(1, len(args) - 1), scratch=_work)
    if rest is not None:
        left[rest] = sub
    return left


def finish_rows(J, i, rtol, ref, bufs):
    """``compiled.finish_h``'s hook: the rows ``i`` that the compiled closed forms flagged
    (:data:`compiled.ROW_DEGENERATE`) through :func:`compiled_rows` (n in :data:`SIZES`, at least
    :data:`MIN_ROWS` of them); returns the indices of the rows left to the NumPy route
    (``runtime.h_rows``)."""
    if J.shape[2] not in SIZES or i.size < MIN_ROWS:
        return i
    left = compiled_rows(J, i, rtol, ref, bufs, MIN_ROWS)
    return i[left != 0]
