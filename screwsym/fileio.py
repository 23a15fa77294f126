"""Output files: one atomic writer for every file screwsym writes, and the checks of output paths.

:func:`atomic_write` writes a temporary file in the destination's folder, flushes it to disk
(``fsync``) and renames it onto the destination with ``os.replace``. A reader sees the old
content or the new one, never a truncated file; a symbolic link at the destination is replaced
by the new file (its target is never written); an existing regular file keeps its permission
bits, a new one gets ``0o666`` less the umask.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path

from .errors import InputError

__all__ = ["atomic_write", "atomic_output", "refuse_symlink"]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _mode_for(path: Path) -> int:
    """The permission bits a new ``path`` gets: an existing regular file's, else 0o666 less the umask."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return 0o666 & ~_umask()
    return stat.S_IMODE(st.st_mode) if stat.S_ISREG(st.st_mode) else 0o666 & ~_umask()


def _fsync_folder(folder: Path) -> None:
    with contextlib.suppress(OSError):  # the rename itself onto the disk (not possible everywhere)
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)


@contextlib.contextmanager
def atomic_output(path):
    """``with atomic_output(path) as tmp``: write the file ``tmp`` (a new empty file in the same
    folder); on success it is flushed to disk, given ``path``'s mode (:func:`atomic_write`) and
    renamed onto ``path``; on an exception (Ctrl-C too) it is removed and ``path`` is untouched."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    mode = _mode_for(path)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + path.name[:80] + ".", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_folder(folder)


def atomic_write(path, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8) to ``path`` atomically; returns ``path``.

    A temporary file in the same folder, ``fsync``, then ``os.replace`` onto ``path``: the
    destination has either its old content or the new one; a symlink there is replaced by a
    regular file (the link's target is untouched); an existing regular file's mode is kept.
    The folder must exist (it is never created).
    """
    path = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    with atomic_output(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(raw)
    return path


def refuse_symlink(opt: str, path) -> Path:
    """``path``, unless it is a symbolic link (dangling or not): then :class:`InputError`.

    For outputs that are written in place rather than replaced (a ``.zarr`` directory store):
    writing through a link would create or change its target elsewhere.
    """
    p = Path(path)
    if p.is_symlink():
        raise InputError(f"{opt}: {str(p)!r} is a symbolic link; give the real path (outputs never go through links)")
    return p
