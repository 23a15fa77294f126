"""The screw systems document (``generated/latex/systems.tex``)."""

from __future__ import annotations

from .. import (
    reciprocity,
    system_invariants,
)
from ._display import (
    eq,
)


def doc_systems() -> dict:
    r = reciprocity.reciprocity()
    v = system_invariants.system_invariants()
    from screwsym.systems import TYPES

    labels = "; ".join(f"{n}-system {lab}: {desc}" for (n, lab), desc in TYPES.items())
    return {
        "title": "Reciprocal screw systems and the classification's invariants",
        "source": "derivations/reciprocity.py, derivations/system_invariants.py",
        "summary": "The wrenches reciprocal to a twist system in dual form, why reciprocity and the principal "
        "pitches do not depend on the frame or on the basis of the system, and the pitch laws of the special "
        "systems that the labels of screwsym.systems name (docs/systems.md).",
        "sections": [
            {
                "title": "Reciprocity in dual form",
                "text": "A twist $V$ (real part $\\omega$, dual part $v$) and a wrench $\\hat w$ (force $f$, "
                "moment $m$ about the origin), both in the order [direction; moment]. Their dual inner product:",
                "equations": [
                    eq(r"\operatorname{Re}\langle V, \hat w\rangle", r.inner_real, "eq:r-re"),
                    eq(
                        r"\operatorname{Du}\langle V, \hat w\rangle",
                        r.inner_dual,
                        "eq:r-du",
                        note="The reciprocal product: the wrenches reciprocal to the columns of $\\hat J$ are those "
                        "whose dual part of $\\hat J^T \\hat w$ vanishes, a system of six less the order of $\\hat J$.",
                    ),
                    eq(
                        r"\operatorname{Du}(\hat A^T \hat A)",
                        r.motion_dual,
                        "eq:r-motion",
                        before="A rigid motion $\\hat A$ (real part $R$, dual part $[d] R$) is dual "
                        "orthogonal: the dual "
                        "part of $\\hat A^T \\hat A$ vanishes,",
                        note="so reciprocity holds in every frame.",
                    ),
                    eq(
                        r"\$_1 \circ \$_2",
                        r.two_screws,
                        "eq:r-two",
                        before="Two unit screws, $\\hat x$ of pitch $h_1$ through the origin and "
                        "the direction at angle $\\varphi$ in the plane of $\\hat x$ and $\\hat y$, of pitch $h_2$, "
                        "at distance $d$ along $\\hat z$:",
                        note="the dual part of their dual inner product (docs/MATH.md). The principal screws "
                        "of pitches $h_i$ and the wrenches on the same axes with the opposite "
                        "pitches have every product "
                        "zero: the reciprocal system's principal pitches are the negated $h_i$.",
                    ),
                ],
            },
            {
                "title": "The invariants of the classification",
                "text": "Under a rigid motion (rotation $R$, displacement $d$; two columns):",
                "equations": [
                    eq(
                        r"[d] + [d]^T",
                        v.skew_sum,
                        "eq:c-g0",
                        before="the dual part of the metric changes by a term through $[d]$ and its transpose, "
                        "plus terms "
                        "that vanish for an orthogonal $R$ (checked as a polynomial identity in the entries), and",
                        note="So $g$, $g_0$ and the pitch pencil do not depend on the frame.",
                    ),
                    eq(
                        r"\frac{\det(A^T (g_0 - 2h g) A)}{\det(g_0 - 2h g)}",
                        v.pencil_ratio,
                        "eq:c-basis",
                        note="A basis change of the columns by $A$ multiplies the pencil's determinant by the squared "
                        "determinant of $A$: the principal pitches are the screw system's.",
                    ),
                    eq(
                        r"h",
                        v.translation_pitch,
                        "eq:c-h",
                        before="One screw and one translation: $\\lambda$ times the line $\\hat x$ and "
                        "$\\mu$ times the "
                        "translation with components $a$, $b$ along $\\hat x$, $\\hat y$ has the pitch",
                    ),
                    eq(
                        r"\zeta",
                        v.translation_offset,
                        "eq:c-zeta",
                        note="on the axis at height $\\zeta$ on $\\hat z$: the pitch is proportional to "
                        "the offset, linear in "
                        "the position (II-A); no $b$ puts every pitch on one axis (I-C), no $a$ gives one pitch on "
                        "parallel axes (II-B). $a$ and $b$ are the translation's cosines with the rotation axis and "
                        "with its complement: the coupling $k$ and $k_\\perp$.",
                    ),
                    eq(
                        r"h(\alpha, \beta, \gamma)",
                        v.point_pitch,
                        "eq:c-point",
                        before="All screws of one pitch $h$ through a point $c$ (I-A3): every combination of the three "
                        "along the axes through $c$ has the pitch",
                        note="and its moment about $c$ is $h$ times its $\\omega$ (identically): its axis passes "
                        "through $c$. With a zero pitch: the spherical system.",
                    ),
                    eq(
                        r"\omega \cdot v\ (\text{planar})",
                        v.planar_product,
                        "eq:c-planar",
                        note="Rotations about axes parallel to $\\hat z$ and translations normal to it: "
                        "pitch 0 for every "
                        "combination (II-A with a zero pitch).",
                    ),
                ],
            },
            {
                "title": "The labels",
                "text": "From the rank $r$ of $J_\\omega$, the translations $t$, "
                "the coupled translations $k$, "
                "their cosines with the complement of the rotation axes $k_\\perp$ and which finite principal pitches "
                "coincide (docs/systems.md): " + labels + ". Orders 4 and 5 take the label of their reciprocal "
                "system (orders 2 and 1).",
                "equations": [],
            },
        ],
        "notes": [],
    }
