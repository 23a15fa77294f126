"""Generate ``generated/``: the ``screwsym_kernels`` package (and, later, LaTeX) from the derivations.

Usage::

    python -m derivations.build [--out generated] [--check]

``--check`` regenerates into a temporary folder and diffs it against ``--out`` (exit 1 on
a difference, naming ``make generate`` as the fix). Generation is deterministic: same
derivations and templates give identical bytes, whatever ``PYTHONHASHSEED``.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import sympy

from screwsym import codegen
from screwsym.codegen import Block, print_block, render

from . import check, h_basis, metric, n_dof, rps3, symmetric_eigen

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "screwsym_kernels"
#: Hand-written modules of the kernel package, copied verbatim (linted with the library).
RUNTIME_SOURCES = {
    "_runtime.py": ROOT / "derivations" / "runtime" / "_runtime.py",
    "_policy.py": ROOT / "screwsym" / "policy.py",
}


# --------------------------------------------------------------------------- blocks


def _S(name: str) -> sympy.Symbol:
    return sympy.Symbol(name, real=True)


def eigen_blocks() -> dict[str, codegen.PrintedBlock]:
    """The printed steps of the stable symmetric eigen-solver."""
    dc = symmetric_eigen.deviatoric_cubic()
    adj = symmetric_eigen.adjugate_columns()
    oc = symmetric_eigen.orthonormal_completion()
    jr = symmetric_eigen.jacobi_rotation()
    check(adj.identity_checked and oc.checked and jr.checked, "adj.identity_checked and oc.checked and jr.checked")
    a00, a01, a02, a11, a12, a22 = dc.entries
    m = _S("m")
    shift = Block(
        "step 1: shift by the mean eigenvalue m = tr A/3; p2 = tr(B^2)/2 as a sum of squares",
        (
            ("m", dc.mean),
            ("b00", a00 - m),
            ("b11", a11 - m),
            ("b22", a22 - m),
            ("p2", dc.p2_shifted),
        ),
        prefix="s",
    )
    cubic = Block("step 2: r = det(C)/2 of the normalised C = B/s", (("r", dc.half_det),), prefix="r")
    # step 3: adjugate columns of C - mu I written in x_ii = c_ii - mu (the cross products of rows)
    c00, c01, c02, c11, c12, c22 = dc.normalised
    mu = _S("mu")
    x00, x11, x22 = _S("x00"), _S("x11"), _S("x22")
    back = {c00: x00 + mu, c11: x11 + mu, c22: x22 + mu}
    cols = [[sympy.expand(e.subs(back)) for e in col] for col in adj.columns]
    outs = [("x00", c00 - mu), ("x11", c11 - mu), ("x22", c22 - mu)]
    xa, xb, xc = (_S("xa0"), _S("xa1"), _S("xa2")), (_S("xb0"), _S("xb1"), _S("xb2")), (_S("xc0"), _S("xc1"), _S("xc2"))
    adj_outs = []
    for tag, col in zip("abc", cols, strict=True):
        for i in range(3):
            adj_outs.append((f"x{tag}{i}", col[i]))
    diag = Block("step 3: the diagonal of C - mu I", tuple(outs), prefix="h")
    adjb = Block(
        "step 3: the eigenvector of mu is the adjugate column of C - mu I of largest norm",
        tuple(adj_outs)
        + (
            ("na", sum(s**2 for s in xa)),
            ("nb", sum(s**2 for s in xb)),
            ("nc", sum(s**2 for s in xc)),
        ),
        prefix="j",
    )
    comp = Block(
        "step 4: orthonormal completion (u, w) of v (Duff et al. 2017)",
        tuple((f"u{i}", e) for i, e in enumerate(oc.u)) + tuple((f"w{i}", e) for i, e in enumerate(oc.w)),
        prefix="o",
    )
    C = sympy.Matrix([[c00, c01, c02], [c01, c11, c12], [c02, c12, c22]])
    U = sympy.Matrix([_S("u0"), _S("u1"), _S("u2")])
    W = sympy.Matrix([_S("w0"), _S("w1"), _S("w2")])
    proj = Block(
        "step 4: the deflated 2x2 projection [u'Cu, u'Cw; w'Cw]",
        (("d11", (U.T * C * U)[0]), ("d12", (U.T * C * W)[0]), ("d22", (W.T * C * W)[0])),
        prefix="p",
    )
    a, b, d = jr.entries
    num, den = sympy.fraction(jr.tangent)
    t = _S("t")
    jac = Block(
        "step 5: Jacobi rotation, t = tan of the angle (the smaller root; 0/0 only at b = 0 = d - a)",
        (("t", num / codegen.nz(den)),),
        prefix="q",
    )
    # cos, sin and the eigenvalues from the named t (|t| <= 1): substituting t's formula would
    # square its denominator
    rot = Block(
        "step 5: the rotation and the eigenvalues from t",
        (
            ("cs", jr.cos.subs(_S("t"), t)),
            ("sn", jr.sin.subs(_S("t"), t)),
            ("e1", jr.eigenvalues[0]),
            ("e2", jr.eigenvalues[1]),
        ),
        prefix="u",
    )
    blocks = dict(
        shift=shift,
        cubic=cubic,
        diagonal=diag,
        adjugate=adjb,
        completion=comp,
        projection=proj,
        jacobi2=jac,
        rotation2=rot,
    )
    return {k: print_block(v) for k, v in blocks.items()}


def metric_block(n: int) -> codegen.PrintedBlock:
    md = metric.metric_from_jacobian(n)
    outs = []
    for i in range(n):
        for j in range(i, n):
            outs.append((f"gr{i}{j}", md.g[i, j]))
    for i in range(n):
        for j in range(i, n):
            outs.append((f"gd{i}{j}", md.g0[i, j]))
    return print_block(Block("the dual metric: g = Jw'Jw (gr), g0 = Jw'Jv + Jv'Jw (gd)", tuple(outs), prefix="g"))


def modes_block(n: int) -> codegen.PrintedBlock:
    md = metric.metric_from_jacobian(n)
    G0 = sympy.Matrix(n, n, lambda i, j: _S(f"gd{min(i, j)}{max(i, j)}"))
    outs = []
    for c in range(n):
        th = sympy.Matrix([_S(f"t{i}{c}") for i in range(n)])
        outs.append((f"dual{c}", sympy.expand((th.T * G0 * th)[0])))
        w = md.jacobian_re * th
        v = md.jacobian_du * th
        outs += [(f"om{i}_{c}", w[i]) for i in range(3)]
        outs += [(f"vel{i}_{c}", v[i]) for i in range(3)]
    return print_block(
        Block("dual parts lam0 = theta' g0 theta and principal twists J theta = w + eps v", tuple(outs), prefix="d")
    )


def reduction_blocks(n: int) -> tuple[codegen.PrintedBlock, codegen.PrintedBlock]:
    red = h_basis.reduction(n)
    inv = {sympy.Symbol(f"l{k}", positive=True): sympy.Symbol(f"rs{k}", positive=True) ** -2 for k in range(n)}
    C = red.C.subs(inv)
    outs = tuple((f"cc{i}{j}", sympy.expand(C[i, j])) for i in range(n) for j in range(i, n))
    b1 = print_block(Block("T1 T2 reduction: C = T2 Q' g0 Q T2 with T2 = diag(1/sqrt(l)) (rs)", outs, prefix="c"))
    th = red.theta.subs(inv)
    outs = tuple((f"th{i}{c}", th[i, c]) for c in range(n) for i in range(n))
    b2 = print_block(Block("theta = T1 T2 T3: the principal screws' joint rates (unnormalised)", outs, prefix="b"))
    return b1, b2


def axes_block(n: int) -> codegen.PrintedBlock:
    """Twists Jθ of the principal screws, their axis directions and points (finite pitch)."""
    md = metric.metric_from_jacobian(n)
    outs = []
    for c in range(n):
        th = sympy.Matrix([_S(f"t{i}{c}") for i in range(n)])
        w = md.jacobian_re * th
        v = md.jacobian_du * th
        outs += [(f"om{i}_{c}", w[i]) for i in range(3)] + [(f"vel{i}_{c}", v[i]) for i in range(3)]
    for c in range(n):
        w = sympy.Matrix([_S(f"om{i}_{c}") for i in range(3)])
        v = sympy.Matrix([_S(f"vel{i}_{c}") for i in range(3)])
        w2 = codegen.nz(w.dot(w))
        outs += [(f"dir{i}_{c}", w[i] / sympy.sqrt(w2)) for i in range(3)]
        pt = w.cross(v) / w2
        outs += [(f"pt{i}_{c}", pt[i]) for i in range(3)]
    return print_block(
        Block("principal twists J theta, axis directions w/|w| and points w x v/|w|^2", tuple(outs), prefix="x")
    )


def rank_deficient_block() -> codegen.PrintedBlock:
    rd = h_basis.rank_deficient()
    check(rd.checked, "rd.checked")
    outs = (("h", rd.pitch),) + tuple((f"x{i}", rd.theta[i]) for i in range(3))
    return print_block(Block("rank-2 g, coupled translation (derivations.h_basis.rank_deficient)", outs, prefix="k"))


def rps3_blocks() -> dict[str, codegen.PrintedBlock]:
    """The 3-RPS kernel: points and their derivatives, constraints, elimination (eq. 16)."""
    from screwsym.jacobians import twist_from_point_velocities

    r = rps3.rps3()
    q = list(r.actuated) + list(r.passive)
    outs = []
    for i, Pt in enumerate(r.points):
        outs += [(f"P{i}{k}", Pt[k]) for k in range(3)]
    for j, x in enumerate(q):
        for i, Pt in enumerate(r.points):
            outs += [(f"D{j}_{i}{k}", sympy.diff(Pt[k], x)) for k in range(3)]
    outs += [(f"eta{i}", r.constraints[i]) for i in range(3)]
    outs += [(f"ea{i}{j}", r.J_eta_actuated[i, j]) for i in range(3) for j in range(3)]
    outs += [(f"ep{i}{j}", r.J_eta_passive[i, j]) for i in range(3) for j in range(3)]
    geom = print_block(
        Block("platform points Si(l, theta), dSi/dq, constraints eta and their Jacobians", tuple(outs), "a")
    )
    P = [[_S(f"P{i}{k}") for k in range(3)] for i in range(3)]
    tw = []
    for j in range(6):
        D = [[_S(f"D{j}_{i}{k}") for k in range(3)] for i in range(3)]
        w, v = twist_from_point_velocities(P, D)
        tw += [(f"jw{k}{j}", w[k]) for k in range(3)] + [(f"jv{k}{j}", v[k]) for k in range(3)]
    twist = print_block(Block("the twist of each unit joint rate from the three point velocities", tuple(tw), "t"))
    E = sympy.Matrix(3, 3, lambda i, j: _S(f"ep{i}{j}"))
    F = sympy.Matrix(3, 3, lambda i, j: _S(f"ea{i}{j}"))
    adj = E.adjugate()
    outs = [("det", sympy.expand(E.det()))]
    AF = adj * F
    outs += [(f"af{i}{j}", sympy.expand(AF[i, j])) for i in range(3) for j in range(3)]
    elim = print_block(Block("adj(J_eta_passive) J_eta_actuated and det(J_eta_passive)", tuple(outs), "e"))
    X = sympy.Matrix(3, 3, lambda i, j: _S(f"af{i}{j}") * _S("rdet"))
    Jw = sympy.Matrix(3, 6, lambda i, j: _S(f"jw{i}{j}"))
    Jv = sympy.Matrix(3, 6, lambda i, j: _S(f"jv{i}{j}"))
    Jeq_w = Jw[:, :3] - Jw[:, 3:] * X
    Jeq_v = Jv[:, :3] - Jv[:, 3:] * X
    outs = [(f"J{i}{j}", Jeq_w[i, j]) for i in range(3) for j in range(3)]
    outs += [(f"J{i + 3}{j}", Jeq_v[i, j]) for i in range(3) for j in range(3)]
    eq16 = print_block(Block("eq. (16): the equivalent dual Jacobian (rdet = 1/det)", tuple(outs), "f"))
    return dict(geometry=geom, twist=twist, elimination=elim, equivalent=eq16)


def residual_matrix_block(n: int) -> codegen.PrintedBlock:
    """M = Jω Jωᵀ (derivations.n_dof.residual_cubic_matrix) and max|g| = max_j |Jω,j|²."""
    rc = n_dof.residual_cubic_matrix(4)
    check(rc.same_charpoly, "rc.same_charpoly")
    Jw = codegen.matrix_symbols("w", 3, n)
    M = (Jw * Jw.T).applyfunc(sympy.expand)
    outs = [(f"m{i}{j}", M[i, j]) for i in range(3) for j in range(i, 3)]
    norms = [Jw[:, j].dot(Jw[:, j]) for j in range(n)]
    outs.append(("gmax", sympy.Max(*norms)))
    return print_block(Block("M = Jw Jw' (3 x 3) and max|g| = max_j |Jw_j|^2", tuple(outs), "m"))


def invariants_block(n: int) -> codegen.PrintedBlock:
    """â1..ân of ĝ by Cauchy–Binet (derivations.n_dof), kept as sums of squares.

    â2 = Σ <Ĵi × Ĵj, Ĵi × Ĵj> and â3 = det[Ĵ1 Ĵ2 Ĵ3]² with the determinant as a dual triple
    product: not expanded, so that no cancellation of the degree-6 polynomial enters
    (expanded, Re â3 of a rank-2 Jω comes out as ~1e-18 instead of ~1e-33).
    """
    from screwsym.dual import Dual, cross, inner

    md = metric.metric_from_jacobian(n)
    J = Dual(np.array(md.jacobian_re.tolist(), dtype=object), np.array(md.jacobian_du.tolist(), dtype=object))
    cols = [J[:, j] for j in range(n)]
    a1 = inner(cols[0], cols[0])
    for c in cols[1:]:
        a1 = a1 + inner(c, c)
    a2 = None
    for i in range(n):
        for j in range(i + 1, n):
            x = cross(cols[i], cols[j])
            t = inner(x, x)
            a2 = t if a2 is None else a2 + t
    inv = [a1, a2]
    if n == 3:
        d = inner(cross(cols[0], cols[1]), cols[2])
        inv.append(d * d)
        # the same as the Cauchy–Binet form of derivations.n_dof (checked on the expansion)
        ref = n_dof.invariant_a3(J).expand()
        check(
            sympy.expand(sympy.sympify((d * d).re) - sympy.sympify(ref.re)) == 0,
            "sympy.expand(sympy.sympify((d * d).re) - sympy.sympify(ref.re)) == 0",
        )
    outs = []
    for k, a in enumerate(inv, 1):
        outs += [(f"a{k}", sympy.sympify(a.re)), (f"a{k}d", sympy.sympify(a.du))]
    return print_block(Block("dual invariants by Cauchy-Binet: sums of squared (dual) minors of J", tuple(outs), "i"))


def rps3_gain_block() -> codegen.PrintedBlock:
    r = rps3.rps3()
    outs = [(f"ep{i}{j}", r.J_eta_passive[i, j]) for i in range(3) for j in range(3)]
    E = sympy.Matrix(3, 3, lambda i, j: _S(f"ep{i}{j}"))
    outs.append(("det", sympy.expand(E.det())))
    return print_block(Block("J_eta_theta of the 3-RPS and its determinant", tuple(outs), "g"))


# --------------------------------------------------------------------------- files


def python_files() -> dict[str, str]:
    eb = eigen_blocks()
    files = {}
    files[f"{PACKAGE}/_eigen.py"] = render("eigen.py.jinja", **eb)
    # the hand-written runtime and the decision policy, copied verbatim (NumPy only)
    for name, src in RUNTIME_SOURCES.items():
        files[f"{PACKAGE}/{name}"] = (
            f"# Copied verbatim by derivations.build from {src.relative_to(ROOT).as_posix()}.\n"
            "# Do not edit by hand: edit the source and run `make generate`.\n" + src.read_text(encoding="utf-8")
        )
    kernels = [
        dict(
            function=f"omega_basis_{n}dof",
            n=n,
            derivation=(
                "derivations.metric.metric_from_jacobian, derivations.symmetric_eigen, "
                + ("derivations.one_two_dof.two_dof" if n == 2 else "derivations.three_dof.three_dof")
            ),
            metric=metric_block(n),
            modes=modes_block(n),
        )
        for n in (2, 3)
    ]
    files[f"{PACKAGE}/omega_basis.py"] = render("omega_basis.py.jinja", kernels=kernels)
    hk = []
    for n in (2, 3):
        red, back = reduction_blocks(n)
        hk.append(
            dict(
                function=f"h_basis_{n}dof",
                n=n,
                derivation="derivations.h_basis.reduction, derivations.h_basis.rank_deficient, "
                + "derivations.symmetric_eigen",
                metric=metric_block(n),
                reduction=red,
                back=back,
                axes=axes_block(n),
            )
        )
    files[f"{PACKAGE}/h_basis.py"] = render("h_basis.py.jinja", kernels=hk, rank2=rank_deficient_block())
    files[f"{PACKAGE}/rps3.py"] = render("rps3.py.jinja", **rps3_blocks())
    lk = [
        dict(
            function=f"loss_invariants_{n}dof",
            n=n,
            derivation="derivations.n_dof.invariant_a2, derivations.n_dof.invariant_a3, derivations.singularities",
            block=invariants_block(n),
        )
        for n in (2, 3)
    ]
    files[f"{PACKAGE}/loss.py"] = render("loss.py.jinja", kernels=lk, gain=rps3_gain_block())
    nk = [
        dict(
            function=f"omega_basis_{n}dof",
            n=n,
            derivation="derivations.n_dof.residual_cubic_matrix, derivations.symmetric_eigen",
            block=residual_matrix_block(n),
        )
        for n in (4, 5, 6)
    ]
    files[f"{PACKAGE}/omega_ndof.py"] = render("omega_ndof.py.jinja", kernels=nk)
    files[f"{PACKAGE}/__init__.py"] = render(
        "package_init.py.jinja",
        modules=[
            ("omega_basis", [k["function"] for k in kernels]),
            ("h_basis", [k["function"] for k in hk]),
            ("rps3", ["rps3_jacobian", "rps3_omega_basis"]),
            ("loss", ["loss_invariants_2dof", "loss_invariants_3dof", "rps3_gain_measure", "LossInvariants"]),
            ("omega_ndof", [k["function"] for k in nk] + ["omega_basis_ndof"]),
        ],
    )
    return {k: codegen.format_python(v, name=k) for k, v in files.items()}


REPORTS = ("3rps", "hybrid6", "ur5", "rrr", "2r")


def latex_files() -> dict[str, str | bytes]:
    """``latex/<derivation>.tex``: the derivation documents (no kernels needed)."""
    from .documents import documents

    return {f"latex/{k}": v for k, v in documents().items()}


def report_files() -> dict[str, str | bytes]:
    """``reports/<example>.tex`` with their figures: the analyses of the built-in examples.

    They use the kernels (the 3-RPS sweep), so :func:`generate` runs this in a fresh process
    that imports the kernels it has just generated — never the installed, possibly stale or
    missing, ``generated/``.
    """
    from screwsym.report import write_report

    files: dict[str, str | bytes] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in REPORTS:
            # the 3-RPS report also maps its singular sets over two leg lengths
            sweep = {0: np.linspace(0.3, 1.8, 40), 1: np.linspace(0.3, 1.8, 40)} if name == "3rps" else None
            rep = write_report(name, Path(tmp) / f"{name}.tex", version="", sweep=sweep)
            files[f"reports/{name}.tex"] = rep.tex.read_text(encoding="utf-8")
            for fig in rep.figures:
                files[f"reports/{fig.name}"] = fig.read_bytes()
    return files


def _reports_with_fresh_kernels(kernels: dict[str, str]) -> dict[str, str | bytes]:
    """Stage 2: write ``kernels`` to a scratch folder and build the reports in a new process on them."""
    with tempfile.TemporaryDirectory() as tmp:
        pkg, out = Path(tmp) / "k", Path(tmp) / "r"
        for rel, text in kernels.items():
            (pkg / rel).parent.mkdir(parents=True, exist_ok=True)
            (pkg / rel).write_text(text, encoding="utf-8")
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(pkg), str(ROOT)]))
        res = subprocess.run(
            [sys.executable, "-m", "derivations.build", "--reports-into", str(out)],
            cwd=ROOT,
            env=env,
            capture_output=True,
            text=True,
        )
        if res.returncode:
            raise RuntimeError(f"building the reports failed:\n{res.stderr[-4000:]}")
        return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}


def compile_all(root: Path, outdir: Path) -> list[Path]:
    """Compile every generated ``.tex`` under ``root`` into ``outdir`` (pdflatex)."""
    from screwsym.latex import compile_pdf

    out = []
    for tex in sorted(Path(root).rglob("*.tex")):
        out.append(compile_pdf(tex, outdir / tex.parent.relative_to(root)))
    return out


def source_paths() -> list[Path]:
    """Everything the generated tree is made from: the derivations, the library (the reports
    analyse the examples with it), its templates and the hand-written runtime."""
    paths = sorted((ROOT / "derivations").rglob("*.py")) + sorted((ROOT / "screwsym").rglob("*.py"))
    paths += sorted((ROOT / "screwsym").rglob("*.jinja"))
    return [p for p in paths if "__pycache__" not in p.parts]


def sources_hash() -> dict[str, str]:
    """SHA-256 of every source (:func:`source_paths`), as recorded in ``MANIFEST.json``."""
    return {p.relative_to(ROOT).as_posix(): codegen.sha256(p.read_bytes()) for p in source_paths()}


def generate(out: Path) -> list[str]:
    """Write the whole generated tree into ``out``."""
    kernels = python_files()
    files = {**kernels, **latex_files(), **_reports_with_fresh_kernels(kernels)}
    manifest = {
        "generator": "derivations.build",
        "sympy": sympy.__version__,
        "jinja2": importlib.metadata.version("jinja2"),
        "ruff": importlib.metadata.version("ruff"),
        "matplotlib": importlib.metadata.version("matplotlib"),
        "sources": sources_hash(),
    }
    return codegen.write_tree(out, files, manifest=manifest)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m derivations.build", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "generated"), help="the generated tree (default: generated/)")
    ap.add_argument("--check", action="store_true", help="regenerate into a temporary folder and diff")
    ap.add_argument("--pdf", metavar="DIR", help="compile the generated .tex files into DIR (needs pdflatex)")
    ap.add_argument("--reports-into", metavar="DIR", help=argparse.SUPPRESS)  # stage 2 (internal)
    args = ap.parse_args(argv)
    if args.reports_into:
        import screwsym_kernels

        if not str(Path(screwsym_kernels.__file__).resolve()).startswith(str(Path(tempfile.gettempdir()).resolve())):
            print(f"stage 2 would use the installed kernels {screwsym_kernels.__file__}", file=sys.stderr)
            return 1
        for rel, data in report_files().items():
            p = Path(args.reports_into) / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data if isinstance(data, bytes) else data.encode())
        return 0
    out = Path(args.out)
    if args.pdf:
        from screwsym.latex import tex_engine

        if tex_engine() is None:
            print("no TeX engine (pdflatex): PDFs not built; `make setup` installs one where apt-get works")
            return 0
        pdfs = compile_all(out, Path(args.pdf))
        print(f"compiled {len(pdfs)} PDFs into {args.pdf}")
        return 0
    if args.check:
        with tempfile.TemporaryDirectory() as tmp:
            generate(Path(tmp))
            diffs = codegen.diff_trees(Path(tmp), out)
        if diffs:
            print("generated/ is stale; run `make generate`:", file=sys.stderr)
            for d in diffs:
                print(d, file=sys.stderr)
            return 1
        print(f"{out}: up to date")
        return 0
    try:
        codegen.previous_files(out)  # refuse a folder the generator did not write, before the work
        written = generate(out)
    except codegen.TreeError as exc:
        print(f"--out: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {len(written)} files under {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
