"""Generated trees on disk: written with a MANIFEST, removed only where the MANIFEST says, diffed."""

from __future__ import annotations

import difflib
import hashlib
import json
import shutil
from collections.abc import Mapping
from pathlib import Path, PurePosixPath

from ..fileio import atomic_write

__all__ = ["TreeError", "write_tree", "previous_files", "diff_trees", "sha256"]


def sha256(data: str | bytes) -> str:
    if isinstance(data, str):
        data = data.encode()
    return hashlib.sha256(data).hexdigest()


class TreeError(RuntimeError):
    """The output folder is not a generated tree: refusing to write (and delete) there."""


def write_tree(root: Path, files: Mapping[str, str], *, manifest: Mapping | None = None) -> list[str]:
    """Write ``files`` (relative path → text) under ``root``; remove files no longer generated.

    Only files that the previous ``MANIFEST.json`` in ``root`` lists (the generator's own
    output) are ever removed; a non-empty ``root`` without such a manifest is refused, so a
    mistyped ``--out`` cannot wipe a folder. A new ``MANIFEST.json`` lists every file with its
    SHA-256 and the ``manifest`` fields. Returns the sorted list of written paths.

    Raises:
        TreeError: ``root`` is a non-empty folder that the generator did not write.
    """
    root = Path(root)
    previous = previous_files(root)
    root.mkdir(parents=True, exist_ok=True)
    entries = dict(sorted(files.items()))
    man = {
        **(dict(manifest) if manifest else {}),
        "files": {k: sha256(v) for k, v in entries.items()},
    }
    entries["MANIFEST.json"] = json.dumps(man, indent=2, sort_keys=True) + "\n"
    for rel in entries:
        _inside(root, rel, "a generated file")
    for rel in sorted(previous - set(entries)):
        p = root / rel
        if p.is_file() and not p.is_symlink():
            p.unlink()
    for rel, text in entries.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        _inside(root, rel, "a generated file")  # the folders just made: still no link out of root
        data = text.encode() if isinstance(text, str) else text
        if p.is_symlink() or not p.is_file() or p.read_bytes() != data:
            atomic_write(p, data)
    for d in sorted((p for p in root.rglob("*") if p.is_dir() and not p.is_symlink()), reverse=True):
        if d.name == "__pycache__":
            shutil.rmtree(d, ignore_errors=True)
        elif not any(d.iterdir()):
            d.rmdir()
    return sorted(entries)


def previous_files(root: Path) -> set[str]:
    """The files a previous generation listed in ``root/MANIFEST.json`` (empty for a new folder)."""
    if not root.exists():
        return set()
    if not root.is_dir():
        raise TreeError(f"{root}: not a folder")
    man = root / "MANIFEST.json"
    if man.is_file():
        try:
            data = json.loads(man.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            data = None
        if isinstance(data, dict) and isinstance(data.get("files"), dict):
            for k in data["files"]:
                _inside(root, k, f"{man}: the listed file")
            return set(data["files"]) | {"MANIFEST.json"}
    if any(p.name != "__pycache__" for p in root.iterdir()):
        raise TreeError(
            f"{root}: not empty and has no generator MANIFEST.json; refusing to write a generated tree "
            "there (give an empty or new folder)"
        )
    return set()


def _inside(root: Path, rel, what: str) -> Path:
    """``root / rel`` for a relative path ``rel`` that stays inside ``root`` when every link on
    the way is followed, and is not itself a link; else :class:`TreeError` (the generator writes
    and removes only the regular files of its own folder)."""
    if not isinstance(rel, str) or not rel or "\0" in rel or "\\" in rel:
        raise TreeError(f"{what} {rel!r} is not a relative path; refusing to write or delete it")
    parts = PurePosixPath(rel).parts
    if PurePosixPath(rel).is_absolute() or ".." in parts or "." in rel.split("/") or rel != "/".join(parts):
        raise TreeError(f"{what} {rel!r} is not a plain relative path inside {root}; refusing to write or delete it")
    base = Path(root).resolve()
    p = base.joinpath(*parts)
    if not p.resolve().is_relative_to(base) or p.is_symlink():
        raise TreeError(f"{what} {rel!r} leads out of {root} through a symbolic link; refusing to write or delete it")
    return p


def _tree(root: Path) -> dict[str, bytes]:
    return {
        p.relative_to(root).as_posix(): p.read_bytes()
        for p in sorted(Path(root).rglob("*"))
        if p.is_file() and "__pycache__" not in p.parts
    }


def diff_trees(expected: Path, actual: Path, *, limit: int = 40) -> list[str]:
    """Human-readable differences between two trees (missing, extra, changed files).

    Every file is compared by content, figures too: matplotlib and its FreeType are pinned
    (constraints.txt) and the figures carry no dates.
    """
    a, b = _tree(expected), _tree(actual)
    out: list[str] = []
    for k in sorted(set(a) - set(b)):
        out.append(f"missing in {actual}: {k}")
    for k in sorted(set(b) - set(a)):
        out.append(f"not generated any more: {k}")
    for k in sorted(set(a) & set(b)):
        if a[k] != b[k]:
            try:
                d = difflib.unified_diff(
                    b[k].decode().splitlines(), a[k].decode().splitlines(), f"{actual}/{k}", f"{expected}/{k}", n=1
                )
                out.append(f"changed: {k}\n" + "\n".join(list(d)[:limit]))
            except UnicodeDecodeError:
                out.append(f"changed (binary): {k}")
    return out
