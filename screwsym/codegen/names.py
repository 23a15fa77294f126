"""The names a generated kernel module (``screwsym generate``, the template ``mechanism.py.jinja``) uses."""

from __future__ import annotations

import ast
import functools

from .blocks import PrintedBlock
from .render import render

__all__ = ["module_names"]


@functools.cache
def module_names() -> frozenset[str]:
    """Every name a generated kernel module binds or uses, outside its CSE temporaries (which start
    with ``_``, as a parameter name cannot): its imports, functions, classes, constants, locals,
    arguments (``tol``, ``max_iter``, ``solve_passive``, ``ang``, ...).

    Read from the template itself: ``mechanism.py.jinja`` rendered for a serial chain and for a
    closed loop with empty expression blocks and no parameters, and parsed (:mod:`ast`). A
    parameter of that name would shadow the module's own variable inside its functions (or
    collide with a keyword argument), so :func:`screwsym.io.check_parameter_name` refuses them.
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
            parameter_names=[],
            defaults="{}",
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
        for node in ast.walk(tree):
            if isinstance(node, ast.Name):
                names.add(node.id)
            elif isinstance(node, ast.arg):
                names.add(node.arg)
            elif isinstance(node, ast.FunctionDef | ast.ClassDef):
                names.add(node.name)
            elif isinstance(node, ast.alias):
                names.add(node.asname or node.name.split(".")[0])
    return frozenset(k for k in names if not k.startswith("_"))
