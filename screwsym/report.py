"""Analysis reports: one LaTeX document per mechanism and configuration, with figures.

:func:`write_report` analyses a built-in mechanism or a Jacobian/TOML file, classifies its
singularity status, draws the principal screw axes (and, for a 2-system, the cylindroid)
next to the ``.tex`` file, and renders ``report.tex.jinja``. ``screwsym report`` is its CLI.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__, figures
from .latex import compile_pdf, escape, render_latex, vector
from .principal import Analysis, analyze

__all__ = ["write_report", "ReportFiles"]


@dataclass(frozen=True)
class ReportFiles:
    tex: Path
    figures: tuple[Path, ...]
    pdf: Path | None = None


def _singularity_context(rep=None, loss=None) -> dict | None:
    if rep is None and loss is None:
        return None
    loss = loss if loss is not None else rep.loss
    items = []
    kind = rep.kind if rep is not None else ("loss" if loss.singular else "regular")
    text = {
        "regular": "Regular: no DOF lost or gained.",
        "loss": "A loss singularity.",
        "gain": "A gain singularity.",
        "loss+gain": "A loss and gain singularity.",
    }[kind]
    if loss is not None:
        r0, t0 = loss.expected
        items.append(
            escape(
                f"rotational DOF {loss.rotational} of {r0}, translational DOF {loss.translational} of {t0}, "
                f"self-motions {loss.self_motion}"
            )
        )
        for V in loss.lost_twists:
            items.append("lost twist $" + vector(V.re) + r" + \varepsilon" + vector(V.du) + "$")
    else:
        items.append("the equivalent Jacobian does not exist here (eq. 16 needs a regular $J_{\\eta\\varphi}$)")
    if rep is not None and rep.gain is not None:
        items.append(f"gained DOF: {rep.gain.gained}")
        for j, V in enumerate(rep.gain.twists):
            items.append(
                "gained twist $"
                + vector(V.re)
                + r" + \varepsilon"
                + vector(V.du)
                + r"$ for $\dot\varphi = "
                + vector(rep.gain.passive_rates[:, j])
                + "$"
            )
    return {"kind_text": text, "items": items}


def _mechanism_points(mech, rep, J):
    """Points that show the mechanism in the figure: a closed loop's end-effector points at the
    configuration, a serial chain's joint-axis points (nearest the origin), else none."""
    import sympy

    if not mech.n_passive:
        pts = []
        for j in range(J.shape[-1]):
            w = np.asarray(J.re[:, j], float)
            v = np.asarray(J.du[:, j], float)
            if w @ w > 0:
                pts.append(np.cross(w, v) / (w @ w))
        return np.array(pts) if pts else None
    if getattr(mech, "points", None) is None:
        return None
    sub = dict(zip(mech.variables, [float(x) for x in list(rep.actuated) + list(rep.passive)], strict=True))
    return np.array([[float(sympy.sympify(c).evalf(subs=sub)) for c in P] for P in mech.points])


def _rows(a: Analysis):
    omega = [
        {
            "lam": m.eigenvalue[0],
            "lam0": m.eigenvalue[1],
            "pitch": m.pitch,
            "w": np.asarray(m.twist.re, dtype=object),
            "v": np.asarray(m.twist.du, dtype=object),
        }
        for m in a.omega_basis
    ]
    hb = [
        {"pitch": s.pitch, "w": np.asarray(s.twist.re, dtype=object), "v": np.asarray(s.twist.du, dtype=object)}
        for s in a.h_basis
    ]
    return omega, hb


def write_report(
    target: str,
    out: str | Path,
    *,
    config=None,
    passive=None,
    pdf: bool = False,
    digits: int = 6,
    version: str | None = None,
    sweep: dict | None = None,
) -> ReportFiles:
    """Write the report of ``target`` (a built-in name, a mechanism file or a mechanism) to ``out`` (.tex).

    Figures go next to it as ``<stem>-axes.png`` (and ``<stem>-cylindroid.png`` for a
    2-system), the stem with every character other than letters, digits and ``-`` made
    ``-``. ``sweep`` (``{index: values}`` of one or two actuated variables, a built-in
    not a Jacobian file) adds the singular sets of :func:`screwsym.singularities.sweep` as
    ``<stem>-sweep.png``. With ``pdf`` the document is compiled by pdflatex into the same folder.
    """
    from .errors import InputError
    from .io import FixedJacobian, load_mechanism
    from .jacobians import to_array
    from .mechanisms import NAMES, get
    from .singularities import classify

    out = Path(out)
    if out.suffix != ".tex":
        raise InputError(f"-o: the report is a .tex file, got {out.name!r}")
    out.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(target, str) and target in NAMES:
        mech = get(target)
    elif isinstance(target, str | Path):
        if not Path(target).exists():
            raise InputError(f"{target}: neither a built-in mechanism ({', '.join(NAMES)}) nor a file")
        mech = load_mechanism(target)
    else:
        mech = target  # a Mechanism object
    name = mech.name
    description = mech.description
    rep = classify(mech, config, passive=passive)
    if isinstance(mech, FixedJacobian):
        configuration = []
        J = mech.jacobian()
    elif not mech.n_passive:
        J = mech.jacobian(list(rep.actuated))
        configuration = [("joint values", rep.actuated)]
    else:
        configuration = [("actuated", rep.actuated), ("passive", rep.passive)]
        if rep.gain is not None and rep.gain.gained:
            raise InputError(f"{name}: a gain singularity at this configuration; Ĵ does not exist there")
        J = mech.jacobian([float(x) for x in rep.actuated], [float(x) for x in rep.passive])
    loss = None
    a = analyze(J, name=name)
    omega, hb = _rows(a)
    joints = _mechanism_points(mech, rep, J)
    figs = []
    safe = re.sub(r"[^A-Za-z0-9-]", "-", out.stem)  # figure names go into \\includegraphics
    ax_png = out.with_name(safe + "-axes.png")
    figures.screw_axes(a, ax_png, title=f"{name}: principal screw axes", extra_points=joints)
    figs.append({"path": ax_png.name, "caption": "Principal screw axes: ω-basis (solid), h-basis (dashed)."})
    if len([s for s in a.h_basis if s.point is not None]) == 2 and J.shape[-1] == 2:
        cy = out.with_name(safe + "-cylindroid.png")
        figures.cylindroid(a, cy, title=f"{name}: cylindroid")
        figs.append({"path": cy.name, "caption": "The cylindroid of the 2-system and its principal screws."})
    if sweep:
        from .singularities import sweep as run_sweep

        if isinstance(mech, FixedJacobian):
            raise InputError("sweep: a Jacobian file has no configuration to sweep")
        res = run_sweep(mech, sweep, base=config, progress=False)
        sw_png = out.with_name(safe + "-sweep.png")
        res.plot(sw_png, title=f"{name}: singular sets")
        labels = ", ".join(res.extra["labels"])
        figs.append(
            {
                "path": sw_png.name,
                "caption": f"Singular sets over ({labels}), the other variables at the configuration above: "
                f"{int(res.assembled.sum())} of {res.assembled.size} grid points assembled on its branch, "
                f"{len(res.boundary)} branch ends located between grid points.",
            }
        )
    arr = to_array(J) if not isinstance(J, np.ndarray) else J
    tex = render_latex(
        "report.tex.jinja",
        name=name,
        version=__version__ if version is None else version,
        description=description,
        configuration=configuration,
        jacobian=np.asarray(arr, dtype=object),
        g=np.asarray(a.metric.re, dtype=object),
        g0=np.asarray(a.metric.du, dtype=object),
        partition=a.partition,
        repeated=a.repeated,
        omega=omega,
        hbasis=hb,
        center=a.center,
        singularity=_singularity_context(rep, loss),
        figures=figs,
        digits=digits,
    )
    out.write_text(tex, encoding="utf-8")
    pdf_path = compile_pdf(out) if pdf else None
    return ReportFiles(out, tuple(out.with_name(f["path"]) for f in figs), pdf_path)
