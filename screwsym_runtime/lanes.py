"""The lane layout of the compiled kernels' blocks: ``BLOCK`` configurations, field ``f`` of
configuration ``i`` at ``buf[f * BLOCK + i]`` (a structure of arrays, so that a loop over the
lanes reads and writes consecutive memory and LLVM vectorises it).

A kernel's fields are named in one table of ``(name, size)`` pairs; :func:`fields` turns it into
the offsets (module-level integers, constants to numba) and the total. :func:`load9`,
:func:`store6` and :func:`store9` move consecutive fields of one lane: they take the index
``at = field * BLOCK + lane`` of the first (a computed integer, so that numba compiles each
once, not once per constant field).
"""

from .compiled import inlined

__all__ = ["BLOCK", "fields", "load9", "scale9", "store6", "store9"]

#: Configurations per block of the lane layout.
BLOCK = 64


def fields(*table):
    """The offset of each ``(name, size)`` field of ``table`` in order, then the number of fields:
    ``A, B, NF = fields(("a", 6), ("b", 1))`` gives ``0, 6, 7``.

    Raises:
        ValueError: a size below 1 or a name given twice.
    """
    names = [name for name, _ in table]
    if len(set(names)) != len(names):
        raise ValueError(f"lane fields: a name given twice in {names}")
    offsets, at = [], 0
    for name, size in table:
        if size < 1:
            raise ValueError(f"lane field {name!r}: size {size} < 1")
        offsets.append(at)
        at += size
    return (*offsets, at)


@inlined
def load9(buf, at):
    """Nine consecutive fields of a lane from index ``at`` (e.g. a 3x3 block, row-major)."""
    return (
        buf[at],
        buf[at + BLOCK],
        buf[at + 2 * BLOCK],
        buf[at + 3 * BLOCK],
        buf[at + 4 * BLOCK],
        buf[at + 5 * BLOCK],
        buf[at + 6 * BLOCK],
        buf[at + 7 * BLOCK],
        buf[at + 8 * BLOCK],
    )


@inlined
def store6(buf, at, x0, x1, x2, x3, x4, x5):
    """Six values into consecutive fields of a lane from index ``at``."""
    buf[at] = x0
    buf[at + BLOCK] = x1
    buf[at + 2 * BLOCK] = x2
    buf[at + 3 * BLOCK] = x3
    buf[at + 4 * BLOCK] = x4
    buf[at + 5 * BLOCK] = x5


@inlined
def store9(buf, at, x0, x1, x2, x3, x4, x5, x6, x7, x8):
    """Nine values into consecutive fields of a lane from index ``at``."""
    store6(buf, at, x0, x1, x2, x3, x4, x5)
    buf[at + 6 * BLOCK] = x6
    buf[at + 7 * BLOCK] = x7
    buf[at + 8 * BLOCK] = x8


@inlined
def scale9(s, x0, x1, x2, x3, x4, x5, x6, x7, x8):
    """Nine values times ``s``."""
    return x0 * s, x1 * s, x2 * s, x3 * s, x4 * s, x5 * s, x6 * s, x7 * s, x8 * s
