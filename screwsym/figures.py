"""Figures for the reports (matplotlib, Agg): principal screw axes in 3-D and the cylindroid.

Every figure has a fixed size (``FIGSIZE`` inches at ``DPI``), so its pixel size is known
(``PIXELS``); files carry no software or date metadata.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

FIGSIZE = (6.0, 5.0)
DPI = 100
PIXELS = (int(FIGSIZE[0] * DPI), int(FIGSIZE[1] * DPI))  # (width, height)

__all__ = ["FIGSIZE", "DPI", "PIXELS", "screw_axes", "cylindroid"]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _axis_of(re, du):
    """(point nearest the origin, unit direction) of a twist with ω ≠ 0."""
    w = np.asarray(re, float)
    v = np.asarray(du, float)
    ww = w @ w
    return np.cross(w, v) / ww, w / np.sqrt(ww)


def _save(fig, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, metadata={"Software": None} if path.suffix == ".png" else None)
    return path


def _finish3d(ax, pts, title):
    pts = np.asarray(pts, float).reshape(-1, 3) if len(pts) else np.zeros((1, 3))
    c = pts.mean(axis=0)
    r = max(float(np.abs(pts - c).max()), 0.5)
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.set_title(title, fontsize=10)


def screw_axes(analysis, path, *, title: str = "", extra_points=None):
    """The principal screw axes of an :class:`~screwsym.principal.Analysis` in its frame.

    Finite-pitch ω-basis screws are solid lines labelled with their pitch, the h-basis axes
    dashed (they meet at ``analysis.center``), pure translations arrows from the origin;
    ``extra_points`` (e.g. the mechanism's joints) are drawn as dots.
    """
    plt = _plt()
    fig = plt.figure(figsize=FIGSIZE)
    ax = fig.add_subplot(111, projection="3d")
    pts = [np.zeros(3)]
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    length = 1.0
    for i, m in enumerate(analysis.omega_basis):
        re = np.asarray(m.twist.re, dtype=float)
        du = np.asarray(m.twist.du, dtype=float)
        if m.kind == "screw":
            q, d = _axis_of(re, du)
            seg = np.array([q - length * d, q + length * d])
            ax.plot(*seg.T, color=colors[i % 6], lw=2, label=f"ω-basis {i + 1}: h = {float(m.pitch):.4g}")
            pts += list(seg)
        elif m.kind == "translation":
            v = du / max(np.linalg.norm(du), 1e-300)
            ax.quiver(0, 0, 0, *v, color=colors[i % 6], arrow_length_ratio=0.15, label=f"ω-basis {i + 1}: translation")
            pts.append(v)
    for j, s in enumerate(analysis.h_basis):
        if s.point is None:
            continue
        q = np.asarray(s.point, float)
        d = np.asarray(s.direction, float)
        seg = np.array([q - length * d, q + length * d])
        ax.plot(*seg.T, color="k", ls="--", lw=1, label=f"h-basis {j + 1}: h = {float(s.pitch):.4g}")
        pts += list(seg)
    if extra_points is not None:
        P = np.asarray(extra_points, float).reshape(-1, 3)
        ax.scatter(*P.T, color="0.4", s=12, label="mechanism points")
        pts += list(P)
    _finish3d(ax, pts, title or "principal screw axes")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


def cylindroid(analysis, path, *, title: str = "", samples: int = 61):
    """The cylindroid of a 2-system: the screws ``cos α V_a + sin α V_b`` of its two principal
    screws (h-basis), each drawn as a segment at its axis, coloured by pitch."""
    finite = [s for s in analysis.h_basis if s.point is not None]
    if len(finite) != 2:
        raise ValueError("cylindroid: needs a 2-system with two finite principal pitches")
    plt = _plt()
    from matplotlib import cm

    a, b = finite
    wa = np.asarray(a.twist.re, float)
    wb = np.asarray(b.twist.re, float)
    Va = np.concatenate([wa, np.asarray(a.twist.du, float)]) / np.linalg.norm(wa)
    Vb = np.concatenate([wb, np.asarray(b.twist.du, float)]) / np.linalg.norm(wb)
    fig = plt.figure(figsize=FIGSIZE)
    ax = fig.add_subplot(111, projection="3d")
    hs, pts = [], []
    alphas = np.linspace(0, np.pi, samples)
    for al in alphas:
        V = np.cos(al) * Va + np.sin(al) * Vb
        q, d = _axis_of(V[:3], V[3:])
        hs.append(float(V[:3] @ V[3:] / (V[:3] @ V[:3])))
        pts.append((q, d))
    hmin, hmax = min(hs), max(hs)
    for (q, d), h in zip(pts, hs, strict=True):
        seg = np.array([q - 0.6 * d, q + 0.6 * d])
        t = 0.5 if hmax == hmin else (h - hmin) / (hmax - hmin)
        ax.plot(*seg.T, color=cm.viridis(t), lw=1)
    for s, c in ((a, "tab:red"), (b, "tab:blue")):
        q = np.asarray(s.point, float)
        d = np.asarray(s.direction, float)
        seg = np.array([q - 0.8 * d, q + 0.8 * d])
        ax.plot(*seg.T, color=c, lw=3, label=f"principal screw h = {float(s.pitch):.4g}")
    allp = [q + t * d for q, d in pts for t in (-0.6, 0.6)]
    _finish3d(ax, allp, title or "cylindroid")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out
