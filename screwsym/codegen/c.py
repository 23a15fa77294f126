"""C99 export of a mechanism file (``screwsym generate FILE --lang c -o DIR``): ``NAME.h`` and ``NAME.c``.

What is exported, libm only:

* ``NAME_jacobian(q, params, J)`` — the space dual Jacobian, 6 × n row-major, rows [ω; v],
  printed by SymPy's C99 printer from the same block as the Python module's ``jacobian``
  (:func:`screwsym.generate.kernel_module`: the same outputs, one CSE with the same options and
  temporaries, then renamed to C locals); ``NAME_default_parameters``;
* ``NAME_metric(J, g, g0)`` — ``g = JωᵀJω``, ``g0 = JωᵀJv + JvᵀJω``;
* ``NAME_symmetric_eigen(A, w, V)`` — a cyclic Jacobi eigen-decomposition (decreasing);
* ``NAME_omega_basis(J, rtol, lam, lam0, pitch, theta)`` — the ω-basis where every decision of
  :mod:`screwsym.policy` is generic: the default ``rtol`` (``ROUNDOFF_FACTOR · max(n, 3) · EPS``),
  the repeated-eigenvalue rule (:func:`~screwsym.policy.cluster_tolerance`), the sign rule
  (:data:`~screwsym.policy.SIGN_TIE`), values from the twist ``Ĵθ``; the constants are written
  from the policy module. It returns a status instead of deciding where the library would
  decide something non-generic: ``UNDECIDED`` when Jω may lack full rank (``λ_n ≤ rtol·λ₁``;
  above that ``σ_n/σ₁ > √rtol``, full rank for the policy's rank rule whatever the round-off),
  ``REPEATED`` for a repeated eigenvalue, ``UNSUPPORTED`` for n > 3.

Not exported: the h-basis (Ball's principal screws), translations and self-motions (rank-
deficient Jω, every n > 3), the choice of eigenvectors inside a repeated eigenvalue, and closed
loops (their passive solve and eq. (16)): for those, the C status says to use screwsym.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import InputError
from ..lazy import sympy
from .render import render

__all__ = ["c_library", "write_c_library", "c_identifier"]


def c_identifier(name: str) -> str:
    """A mechanism's name as a C identifier prefix (lower case, ``[a-z0-9_]``, a letter first).

    Examples:
        >>> from screwsym.codegen.c import c_identifier
        >>> c_identifier("Five-bar 2"), c_identifier("3-RPS")
        ('five_bar_2', 'm_3_rps')
    """
    s = re.sub(r"[^a-z0-9_]", "_", str(name).lower()).strip("_") or "mechanism"
    return s if s[0].isalpha() else "m_" + s


def _printer():
    from sympy.printing.c import C99CodePrinter

    class Printer(C99CodePrinter):
        # floats as their shortest round-tripping decimal, rationals as exact quotients of doubles
        def _print_Float(self, x):
            return repr(float(x))

        def _print_Rational(self, x):
            return f"{float(x.p)!r}/{float(x.q)!r}" if x.q != 1 else repr(float(x.p))

    # no M_PI / M_SQRT2 (POSIX, not C99): a table without them
    return Printer({"math_macros": {sympy.Symbol("_screwsym_none"): "_screwsym_none"}})


def _jacobian_lines(mech, n: int):
    """The Jacobian's block (the Python module's: ``_J{i}{j}`` outputs, prefix ``j``), CSE'd by
    :func:`screwsym.codegen.cse_stages` as every printed block is, printed as C statements in C
    local names."""
    from .blocks import Block, cse_stages

    J = mech.jacobian
    outs = [(f"_J{i}{j}", J.re[i, j]) for i in range(3) for j in range(n)]
    outs += [(f"_J{i + 3}{j}", J.du[i, j]) for i in range(3) for j in range(n)]
    stages = cse_stages(Block("the Jacobian", tuple(outs), "j"))
    rename = {s: sympy.Symbol(f"q_{k}", real=True) for k, s in enumerate(mech.actuated)}
    rename |= {s: sympy.Symbol(f"p_{k}", real=True) for k, s in enumerate(mech.parameters)}
    p = _printer()
    lines = []
    for st in stages:
        rename |= {s: sympy.Symbol(f"t_{str(s).lstrip('_')}", real=True) for s, _ in st.temporaries}
        lines += [f"const double {rename[s]} = {p.doprint(e.xreplace(rename))};" for s, e in st.temporaries]
        for name, e in st.outputs:
            r, j = int(name[2]), int(name[3:])
            lines.append(f"J[{r * n + j}] = {p.doprint(sympy.sympify(e).xreplace(rename))};")
    return lines


def _refuse_closed_loop():
    raise InputError(
        "--lang c: closed loops are not exported to C (their passive solve is not); "
        "use the Python module (--lang python)"
    )


def c_library(mech, *, source: str = "input") -> tuple[str, str, str]:
    """``(stem, header, source)`` of the C library of a :class:`~screwsym.io.SymbolicMechanism`.

    Raises:
        InputError: a closed loop (only serial chains are exported to C).

    Examples:
        >>> from pathlib import Path
        >>> import screwsym.io
        >>> from screwsym.codegen.c import c_library
        >>> m = screwsym.io.load_symbolic(Path(screwsym.__file__).resolve().parents[1] / "examples" / "scara.toml")
        >>> stem, header, source = c_library(m)
        >>> stem, "void scara_jacobian(" in header, "#include <math.h>" in source
        ('scara', True, True)
    """
    from .. import policy
    from .._version import __version__
    from ..generate import _text

    if mech.n_passive:
        _refuse_closed_loop()
    n = mech.n_inputs
    stem = c_identifier(mech.name)
    ctx = dict(
        name=_text(mech.name).replace("*/", "* /"),
        description=_text(" ".join(mech.description.split())).replace("*/", "* /") or f"The mechanism {stem}.",
        source=_text(source).replace("*/", "* /"),
        version=__version__,
        n=n,
        n_params=len(mech.parameters),
        prefix=f"{stem}_",
        macro=stem.upper(),
        guard=f"SCREWSYM_{stem.upper()}_H",
        header=f"{stem}.h",
        joint_names=[str(s) for s in mech.actuated],
        parameter_doc=", ".join(f"{k} [{float(v)!r}]" for k, v in mech.defaults.items()) or "none",
        defaults=[repr(float(mech.defaults[str(s)])) for s in mech.parameters],
        joint_locals=[f"q_{k}" for k in range(n)],
        parameter_locals=[f"p_{k}" for k in range(len(mech.parameters))],
        title="the joint screws at q: columns [w; v] of the space Jacobian",
        lines=_jacobian_lines(mech, n),
        eps=float(policy.EPS).hex(),
        roundoff_factor=float(policy.ROUNDOFF_FACTOR).hex(),
        sign_tie=float(policy.SIGN_TIE).hex(),
    )
    return stem, render("mechanism.h.jinja", **ctx), render("mechanism.c.jinja", **ctx)


def write_c_library(folder, source, *, parameters=None) -> list[Path]:
    """Read the mechanism file ``source`` symbolically and write ``NAME.h`` and ``NAME.c`` into
    ``folder`` (which must exist; files written atomically). Returns the two paths.

    Examples:
        >>> import tempfile
        >>> from pathlib import Path
        >>> import screwsym
        >>> from screwsym.codegen.c import write_c_library
        >>> scara = Path(screwsym.__file__).resolve().parents[1] / "examples" / "scara.toml"
        >>> files = write_c_library(tempfile.mkdtemp(), scara)
        >>> [f.name for f in files]
        ['scara.h', 'scara.c']
    """
    from ..fileio import atomic_write
    from ..io import load_mechanism, load_symbolic

    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"-o: the folder {str(folder)!r} does not exist (with --lang c, -o is a folder)")
    if load_mechanism(source, parameters=parameters).n_passive:  # refused before the symbolic read
        _refuse_closed_loop()
    mech = load_symbolic(source, parameters=parameters)
    stem, header, code = c_library(mech, source=Path(source).name)
    return [atomic_write(folder / f"{stem}.h", header), atomic_write(folder / f"{stem}.c", code)]
