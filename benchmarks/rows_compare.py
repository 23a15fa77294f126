"""Every compiled kernel on 200,000 random and degenerate rows, both backends: save the outputs of
one tree, then compare two trees' (a change of the kernels must leave them bit-identical or within
the accuracy table's bounds, and both backends must decide the same kinds and counts).

    python -m benchmarks.rows_compare save before.npz [N]     # on the tree before the change
    python -m benchmarks.rows_compare save after.npz [N]      # on the tree after it
    python -m benchmarks.rows_compare compare before.npz after.npz

The rows: standard normal J (N, 6, n) and, a sixth each, a pure-translation column, a self-motion
(dependent columns), repeated eigenvalues of g (orthonormal Jω columns, n ≤ 3), rows scaled by
2**±400, a Jω 1e-9 times the rest (half a sixth). ``tests/test_backend_rows.py`` is its small
version in the test suite. The files are large (about 1.1 GB at N = 200,000).
"""

from __future__ import annotations

import sys

import numpy as np

KERNELS = (
    (2, ("omega_basis_2dof", "h_basis_2dof")),
    (3, ("omega_basis_3dof", "h_basis_3dof")),
    (4, ("omega_basis_4dof",)),
    (5, ("omega_basis_5dof",)),
    (6, ("omega_basis_6dof",)),
)


def rows(n: int, N: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    J = rng.standard_normal((N, 6, n))
    q = N // 6
    J[q : 2 * q, :3, -1] = 0.0
    J[2 * q : 3 * q, :, 1] = 2.5 * J[2 * q : 3 * q, :, 0]
    if n <= 3:
        J[3 * q : 4 * q, :3, :] = np.linalg.qr(rng.standard_normal((q, 3, 3)))[0][:, :, :n]
    J[4 * q : 5 * q] *= 2.0 ** rng.integers(-400, 400, size=(q, 1, 1))
    J[5 * q : 5 * q + q // 2, :3, :] *= 1e-9
    return J


def save(path: str, N: int = 200_000) -> None:
    import screwsym_kernels as K

    out = {}
    for n, names in KERNELS:
        J = rows(n, N, n)
        for f in names:
            for be in ("numba", "numpy"):
                r = getattr(K, f)(J, backend=be)
                for field, a in zip(type(r)._fields, r, strict=True):
                    out[f"{f}|{be}|{field}"] = a
        print(f"{n}-DOF kernels done", flush=True)
    np.savez(path, **out)


def _same(a, b) -> bool:
    return np.array_equal(a, b, equal_nan=a.dtype.kind == "f")


def compare(old_path: str, new_path: str) -> None:
    old, new = np.load(old_path), np.load(new_path)
    for f in sorted({k.split("|")[0] for k in new.files}):
        fields = [k.split("|")[2] for k in new.files if k.startswith(f + "|numba|")]
        nb = {x: new[f"{f}|numba|{x}"] for x in fields}
        npy = {x: new[f"{f}|numpy|{x}"] for x in fields}
        counts_nb = np.bincount(nb["kinds"].ravel().astype(int), minlength=3).tolist()
        counts_np = np.bincount(npy["kinds"].ravel().astype(int), minlength=3).tolist()
        changed_nb = [x for x in fields if not _same(old[f"{f}|numba|{x}"], nb[x])]
        changed_np = [x for x in fields if not _same(old[f"{f}|numpy|{x}"], npy[x])]
        ev = "eigenvalues" if "eigenvalues" in nb else "pitches"
        a, b = nb[ev], npy[ev]
        fin = np.isfinite(a) & np.isfinite(b)
        rel = np.abs(a[fin] - b[fin]).max() / max(np.abs(b[fin]).max(), 1e-300) if fin.any() else 0.0
        print(
            f"{f:<18} kinds numba == numpy: {np.array_equal(nb['kinds'], npy['kinds'])}, counts {counts_nb} / "
            f"{counts_np}; {ev} numba vs numpy max rel {rel:.1e}; bit-identical to the old tree: numba "
            f"{not changed_nb}{'' if not changed_nb else f' (not: {changed_nb})'}, numpy "
            f"{not changed_np}{'' if not changed_np else f' (not: {changed_np})'}"
        )


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "save":
        save(sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 200_000)
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        compare(sys.argv[2], sys.argv[3])
    else:
        raise SystemExit(__doc__)
