"""The printed blocks of the generated kernels: each derivation's result, through the printer and CSE.

Every function returns :class:`screwsym.codegen.PrintedBlock` objects (or a dict of them) that
the templates lay out; :mod:`derivations.registry` says which kernel uses which.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy

from screwsym import codegen
from screwsym.codegen import Block, print_block

from . import check, h_basis, metric, n_dof, rps3, symmetric_eigen


def _S(name: str) -> sympy.Symbol:
    return sympy.Symbol(name, real=True)


@functools.cache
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
    it = symmetric_eigen.root_iteration()
    root = Block(
        "step 2: the start of mu* in [sqrt 3, 2], the root of mu^3 - 3 mu - 2 |r| (a polynomial in ra = |r|)",
        (("mu", it.start),),
        prefix="n",
    )
    newton = Block("step 2: a Newton step on mu^3 - 3 mu - 2 ra", (("mu", it.newton),), prefix="n")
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
        root=root,
        newton=newton,
        diagonal=diag,
        adjugate=adjb,
        completion=comp,
        projection=proj,
        jacobi2=jac,
        rotation2=rot,
    )
    return {k: print_block(v) for k, v in blocks.items()} | {"newton_steps": it.steps}


@functools.cache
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


@functools.cache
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


@functools.cache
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


def _axis_outputs(md, a, p, c: str):
    """The twist ``p (J D a)`` of one column ``a`` of coefficients, and the axis direction and point
    of ``J D a``, named with the suffix ``c``: ``(twist outputs, axis outputs)``."""
    w = md.jacobian_re * a
    v = md.jacobian_du * a
    twist = [(f"om{i}{c}", p * w[i]) for i in range(3)] + [(f"vel{i}{c}", p * v[i]) for i in range(3)]
    w2 = codegen.nz(w.dot(w))
    pt = w.cross(v) / w2
    axis = [(f"dir{i}{c}", w[i] / sympy.sqrt(w2)) for i in range(3)] + [(f"pt{i}{c}", pt[i]) for i in range(3)]
    return twist, axis


@functools.cache
def axes_block(n: int) -> codegen.PrintedBlock:
    """Twists Jθ of the principal screws, their axis directions and points (finite pitch).

    The inputs are the column-scaled Jacobian JD (``w``, ``v``), the coefficients ``a{r}{c}`` (θ̃
    times the mantissa, in ±[1/2, 1), of θ's normalising factor: as |Jω D θ̃| = 1, the ω of
    ``JD a`` has that size, normal where the twist Jθ of the unit θ is subnormal) and the powers
    of two ``p{c}`` with ``Jθ = p (JD a)``. The axis and point of ``JD a`` are those of Jθ (a
    positive multiple); where nothing is subnormal the scaling is exact, and they are bit for bit
    those computed from Jθ.
    """
    md = metric.metric_from_jacobian(n)
    cols = [_axis_outputs(md, sympy.Matrix([_S(f"a{i}{c}") for i in range(n)]), _S(f"p{c}"), f"_{c}") for c in range(n)]
    outs = [o for twist, _ in cols for o in twist] + [o for _, axis in cols for o in axis]
    return print_block(
        Block(
            "principal twists J theta = p (J D a), axis directions w/|w| and points w x v/|w|^2 of J D a",
            tuple(outs),
            prefix="x",
        )
    )


@functools.cache
def axis_block(n: int) -> codegen.PrintedBlock:
    """:func:`axes_block` for one column (coefficients ``a{r}``, power ``p``): the compiled kernels
    call it once per principal screw (the same operations as that column's in :func:`axes_block`)."""
    md = metric.metric_from_jacobian(n)
    twist, axis = _axis_outputs(md, sympy.Matrix([_S(f"a{i}") for i in range(n)]), _S("p"), "")
    return print_block(
        Block(
            "a principal twist J theta = p (J D a), its axis direction w/|w| and point w x v/|w|^2 of J D a",
            tuple(twist + axis),
            prefix="x",
        )
    )


def rps3_blocks() -> dict[str, codegen.PrintedBlock]:
    """The 3-RPS kernel: points and their derivatives, constraints, elimination (eq. 16)."""
    from screwsym.mechanisms.closed_loop import twist_from_point_velocities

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


@functools.cache
def residual_matrix_block(n: int, gmax: bool = True) -> codegen.PrintedBlock:
    """M = Jω Jωᵀ (derivations.n_dof.residual_cubic_matrix) and max|g| = max_j |Jω,j|²
    (``gmax=False``: without it, for the compiled row, which scales by its own reference)."""
    rc = n_dof.residual_cubic_matrix(4)
    check(rc.same_charpoly, "rc.same_charpoly")
    Jw = codegen.matrix_symbols("w", 3, n)
    M = (Jw * Jw.T).applyfunc(sympy.expand)
    outs = [(f"m{i}{j}", M[i, j]) for i in range(3) for j in range(i, 3)]
    if not gmax:
        return print_block(Block("M = Jw Jw' (3 x 3)", tuple(outs), "m"))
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


# --------------------------------------------------------------------------- blocks as functions

_NOT_INPUTS = frozenset({"np", "abs", "min", "max"})


def _natural(name: str) -> tuple:
    """``w10`` after ``w2``: names compared by their letters, then their digits as numbers."""
    import re

    return tuple(int(t) if t.isdigit() else t for t in re.findall(r"\d+|\D+", name))


def block_function(name: str, block: codegen.PrintedBlock) -> dict:
    """A printed block as a function for the compiled kernels (``blocks_numba.py.jinja``): its
    name, title, ops, scalar lines, inputs (the names it reads before assigning them, in natural
    order) and outputs (the block's, in order)."""
    import ast

    assigned: set[str] = set()
    inputs: set[str] = set()
    for line in block.scalar_lines:
        (stmt,) = ast.parse(line).body
        for node in ast.walk(stmt.value):
            if isinstance(node, ast.Name) and node.id not in assigned and node.id not in _NOT_INPUTS:
                inputs.add(node.id)
        assigned.update(t.id for t in stmt.targets)
    return dict(
        name=name,
        title=block.title,
        ops=block.ops,
        lines=block.scalar_lines,
        inputs=sorted(inputs, key=_natural),
        outputs=block.outputs,
        uses_numpy=any("np." in line for line in block.scalar_lines),
    )


def compiled_eigen_blocks() -> dict:
    """The eigen-solver's printed steps (:func:`eigen_blocks`) as functions, for ``_blocks_eigen``."""
    b = eigen_blocks()
    names = ("shift", "cubic", "root", "newton", "diagonal", "adjugate", "completion", "projection")
    names += ("jacobi2", "rotation2")
    return dict(
        derivation="derivations.symmetric_eigen",
        description="The closed-form symmetric eigen-solver's printed steps as scalar functions, for numba.",
        summary="The printed steps of the stable symmetric eigen-solver (``derivations/symmetric_eigen.py``)",
        user="``screwsym_runtime.eigen_numba``",
        functions=[block_function(n, b[n]) for n in names],
        constants=[("NEWTON_STEPS", b["newton_steps"], "Newton steps after the start of step 2.")],
    )


def compiled_omega_blocks() -> dict:
    """The dual metric and the principal twists of 2 and 3 joints as functions, for ``_blocks_omega``."""
    fns = [block_function(f"metric{n}", metric_block(n)) for n in (2, 3)]
    fns += [block_function(f"modes{n}", modes_block(n)) for n in (2, 3)]
    return dict(
        derivation="derivations.metric",
        description="The dual metric and principal twists of 2- and 3-DOF Jacobians as scalar functions, for numba.",
        summary="The dual metric g = Jw'Jw, g0 = Jw'Jv + Jv'Jw and the twists J theta (``derivations/metric.py``)",
        user="``screwsym_runtime.omega_numba``",
        functions=fns,
        constants=[],
    )


def compiled_ndof_blocks() -> dict:
    """``M = JωJωᵀ`` of 4, 5 and 6 joints (:func:`residual_matrix_block`) as functions, for ``_blocks_ndof``."""
    return dict(
        derivation="derivations.n_dof",
        description="M = Jw Jw' of 4-, 5- and 6-DOF Jacobians (the residual cubic's matrix) as scalar functions.",
        summary="The residual cubic's matrix M = Jw Jw' (``derivations/n_dof.py``)",
        user="``screwsym_runtime.omega_ndof_numba``",
        functions=[block_function(f"residual{n}", residual_matrix_block(n, gmax=False)) for n in (4, 5, 6)],
        constants=[],
    )


def compiled_h_blocks() -> dict:
    """The h-basis reduction, joint rates and axes of 2 and 3 joints as functions, for ``_blocks_h``
    (the metric is ``_blocks_omega``'s)."""
    fns = []
    for n in (2, 3):
        red, back = reduction_blocks(n)
        fns += [block_function(f"reduction{n}", red), block_function(f"back{n}", back)]
    fns += [block_function("axes2", axes_block(2)), block_function("axis3", axis_block(3))]
    return dict(
        derivation="derivations.h_basis",
        description="The h-basis reduction, joint rates and axes of 2- and 3-DOF Jacobians as functions, for numba.",
        summary="The reduction T = T1 T2 T3 of the h-basis and the screws' axes (``derivations/h_basis.py``)",
        user="``screwsym_runtime.h_numba``",
        functions=fns,
        constants=[],
    )
