"""The names a generated kernel module (``screwsym generate``, the template ``mechanism.py.jinja``) uses."""

from __future__ import annotations

import ast
import functools

from .blocks import PrintedBlock
from .render import render

__all__ = ["module_names"]


#: a parameter name the template's rendering for :func:`module_names` uses, to find where
#: parameters become local variables
_SENTINEL = "Zparameter"


@functools.cache
def module_names() -> frozenset[str]:
    """The names a generated kernel module's parameters must not take, read from its template.

    ``mechanism.py.jinja`` is rendered for a serial chain and for a closed loop (empty expression
    blocks, one sentinel parameter) and parsed (:mod:`ast`). A parameter becomes a local variable
    (``L1 = par["L1"]``) of the functions that evaluate expressions; the names are:

    * every name used in those functions (a parameter of that name would shadow it: the
      Jacobian off, or an ``UnboundLocalError``), but the CSE temporaries and other internal
      names, which start with ``_`` as a parameter name cannot;
    * every argument of a public function (``tol``, ``max_iter``, ``phi0``, ``rtol``: a
      parameter of that name could not be passed as a keyword);
    * the module's own top-level names (imports, functions, classes, constants).

    :func:`screwsym.io.check_parameter_name` refuses them.
    """
    empty = PrintedBlock("", (), 0)
    names: set[str] = set()
    for m in (0, 1):
        ctx = dict(
            name="x",
            source="x.toml",
            description="x",
            n=2,
            m_passive=m,
            joint_names=["q1", "q2"],
            passive_names=["phi1"] if m else [],
            parameter_names=[_SENTINEL],
            defaults=f"{{{_SENTINEL!r}: 0.0}}",
            parameter_doc="none",
            loops=empty,
            n_loops=1,
            n_angles=1,
            newton=empty,
            q_home="(0.0, 0.0)",
            phi_home="(0.0,)",
            length_scale="1.0",
            gain=empty,
            entries=empty,
        )
        tree = ast.parse(render("mechanism.py.jinja", **ctx))
        for node in tree.body:
            if isinstance(node, ast.Import | ast.ImportFrom):
                names.update((a.asname or a.name).split(".")[0] for a in node.names)
            elif isinstance(node, ast.FunctionDef | ast.ClassDef):
                names.add(node.name)
            elif isinstance(node, ast.Assign):
                names.update(t.id for t in node.targets if isinstance(t, ast.Name))
            if isinstance(node, ast.FunctionDef) and not node.name.startswith("_"):
                a = node.args
                names.update(x.arg for x in a.posonlyargs + a.args + a.kwonlyargs)
                names.update(x.arg for x in (a.vararg, a.kwarg) if x is not None)
            if isinstance(node, ast.FunctionDef) and any(
                isinstance(t, ast.Name) and t.id == _SENTINEL
                for sub in ast.walk(node)
                if isinstance(sub, ast.Assign)
                for t in sub.targets
            ):
                for sub in ast.walk(node):
                    if isinstance(sub, ast.Name):
                        names.add(sub.id)
                    elif isinstance(sub, ast.arg):
                        names.add(sub.arg)
    return frozenset(k for k in names if not k.startswith("_") and k != _SENTINEL)
