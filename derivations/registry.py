"""The kernel spec registry: every generated kernel declared once.

A :class:`Kernel` names its function, the derivation callables it is made from (its
``Derivation:`` line and summary come from their names and docstrings, as SymForce's
``Codegen.function`` takes them from the function), and the printed blocks its template
lays out. A :class:`Module` is one file of ``screwsym_kernels``: a template, its kernels,
and the names it exports. Adding a kernel is one derivation module, one :mod:`.blocks`
function and one entry here (plus a template, when no existing one fits).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass, field

from . import blocks, h_basis, metric, n_dof, one_two_dof, singularities, symmetric_eigen, three_dof

__all__ = ["Kernel", "Module", "MODULES", "kernels"]


@dataclass(frozen=True)
class Kernel:
    """One generated function.

    Attributes:
        function: its name in ``screwsym_kernels``.
        derivations: the derivation callables it is generated from.
        blocks: a callable returning the template's printed blocks (a dict).
        n: the number of joints it is specialised for (None: any).
    """

    function: str
    derivations: tuple[Callable, ...]
    blocks: Callable[[], dict] = dict
    n: int | None = None

    @property
    def derivation(self) -> str:
        """The derivations' qualified names, for the kernel's docstring."""
        return ", ".join(f"{f.__module__}.{f.__qualname__}" for f in self.derivations)

    @property
    def summary(self) -> str:
        """The first line of the first derivation's docstring."""
        doc = inspect.getdoc(self.derivations[0]) or ""
        return doc.splitlines()[0] if doc else self.derivations[0].__name__

    def context(self) -> dict:
        return dict(function=self.function, n=self.n, derivation=self.derivation, summary=self.summary, **self.blocks())


@dataclass(frozen=True)
class Module:
    """One generated module: ``screwsym_kernels/<name>.py`` rendered from ``template``.

    Attributes:
        exports: names besides the kernels the module defines and the package exports.
        shared: a callable returning module-level blocks (shared by its kernels).
        compiled: a numba module (``*_numba.py.jinja``): not imported by the package
            ``__init__`` (its NumPy twin imports it on first use of ``backend="numba"``), and
            its kernels are the compiled twins of the same-named NumPy kernels.
    """

    name: str
    template: str
    kernels: tuple[Kernel, ...] = ()
    exports: tuple[str, ...] = ()
    shared: Callable[[], dict] = field(default=dict)
    compiled: bool = False

    @property
    def exported(self) -> tuple[str, ...]:
        return tuple(k.function for k in self.kernels) + self.exports

    def context(self) -> dict:
        return dict(kernels=[k.context() for k in self.kernels], **self.shared())


def _omega(n: int) -> Kernel:
    closed = one_two_dof.two_dof if n == 2 else three_dof.three_dof
    return Kernel(
        f"omega_basis_{n}dof",
        (metric.metric_from_jacobian, symmetric_eigen.deviatoric_cubic, closed),
        lambda: dict(metric=blocks.metric_block(n), modes=blocks.modes_block(n)),
        n,
    )


def _h(n: int) -> Kernel:
    def b():
        red, back = blocks.reduction_blocks(n)
        return dict(metric=blocks.metric_block(n), reduction=red, back=back, axes=blocks.axes_block(n))

    return Kernel(f"h_basis_{n}dof", (h_basis.reduction, symmetric_eigen.deviatoric_cubic), b, n)


def _loss(n: int) -> Kernel:
    conditions = singularities.two_dof_condition if n == 2 else singularities.three_dof_conditions
    return Kernel(
        f"loss_invariants_{n}dof",
        (n_dof.invariant_a2, n_dof.invariant_a3, conditions),
        lambda: dict(block=blocks.invariants_block(n)),
        n,
    )


def _ndof(n: int) -> Kernel:
    return Kernel(
        f"omega_basis_{n}dof",
        (n_dof.residual_cubic_matrix, symmetric_eigen.deviatoric_cubic),
        lambda: dict(block=blocks.residual_matrix_block(n)),
        n,
    )


#: Every module of ``screwsym_kernels``, in the order the package imports them.
MODULES: tuple[Module, ...] = (
    Module("_eigen", "eigen.py.jinja", shared=blocks.eigen_blocks),
    Module("omega_basis", "omega_basis.py.jinja", (_omega(2), _omega(3))),
    Module("h_basis", "h_basis.py.jinja", (_h(2), _h(3))),
    Module("rps3", "rps3.py.jinja", exports=("rps3_jacobian", "rps3_omega_basis"), shared=blocks.rps3_blocks),
    Module(
        "loss",
        "loss.py.jinja",
        (_loss(2), _loss(3)),
        exports=("rps3_gain_measure", "LossInvariants"),
        shared=lambda: dict(gain=blocks.rps3_gain_block()),
    ),
    Module(
        "omega_ndof",
        "omega_ndof.py.jinja",
        (_ndof(4), _ndof(5), _ndof(6)),
        exports=("omega_basis_ndof",),
    ),
    # the numba twins: the same blocks printed as scalar code (ScalarPrinter), compiled lazily
    # the printed blocks the compiled kernels' plain-Python algorithms (screwsym_runtime) call
    Module("_blocks_eigen", "blocks_numba.py.jinja", shared=blocks.compiled_eigen_blocks, compiled=True),
    Module("_blocks_omega", "blocks_numba.py.jinja", shared=blocks.compiled_omega_blocks, compiled=True),
    Module("_blocks_ndof", "blocks_numba.py.jinja", shared=blocks.compiled_ndof_blocks, compiled=True),
    Module("_blocks_h", "blocks_numba.py.jinja", shared=blocks.compiled_h_blocks, compiled=True),
)


def kernels() -> dict[str, Kernel]:
    """Every declared NumPy kernel by function name (the compiled twins share the names)."""
    return {k.function: k for m in MODULES if not m.compiled for k in m.kernels}
