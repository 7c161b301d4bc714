"""Output paths checked before anything is drawn or written: a file with a suffix its
writer knows, in a folder that exists and can be written, not a directory, not a
device, not under /proc, /sys or /dev; or a folder that is one (or can be made)."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from demcal.core.errors import UsageError
from demcal.core.folders import check_folder
from demcal.core.owned_files import refuse_planted

SYSTEM_TREES = ("/proc", "/sys", "/dev")


def _refuse_system(path: Path, raw: object) -> None:
    resolved = os.path.realpath(path)  # no RuntimeError on a loop of links
    for tree in SYSTEM_TREES:
        if resolved == tree or resolved.startswith(tree + "/"):
            raise UsageError(f"{raw}: demcal writes no files under {tree}")


def output_file(path: str | Path, suffixes: tuple[str, ...]) -> Path:
    """``path`` if a file of one of ``suffixes`` can be written there (UsageError
    naming the path and what is allowed otherwise). An existing regular file is
    replaced whole when it is written."""
    allowed = " or ".join(suffixes)
    if str(path).strip() in ("", "."):  # typer turns an empty path into "."
        raise UsageError(f"the output path is empty: give a file name ending in {allowed}")
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise UsageError(f"{path}: the output must be a file ending in {allowed}")
    _refuse_system(path, path)
    if path.is_dir():
        raise UsageError(f"{path}: is a directory; give a file name ending in {allowed}")
    if path.exists() and not path.is_file():
        raise UsageError(f"{path}: exists and is not a regular file")
    parent = path.parent
    if not parent.is_dir():
        raise UsageError(f"{path}: its folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise UsageError(f"{path}: its folder {parent} is not writable")
    return path


def output_dir(path: str | Path) -> Path:
    """``path`` if it is, or can be made, a writable folder (UsageError otherwise)."""
    if str(path).strip() == "":
        raise UsageError("the output folder is empty: give a folder name")
    path = Path(path)
    _refuse_system(path, path)
    if path.exists() and not path.is_dir():
        raise UsageError(f"{path}: exists and is not a folder")
    existing = next(p for p in (path, *path.parents) if p.exists())
    if not existing.is_dir() or not os.access(existing, os.W_OK):
        raise UsageError(f"{path}: cannot be made ({existing} is not a writable folder)")
    check_folder(path, "output folder")  # no dangling link or loop on the way
    return path


def output_folder_files(path: str | Path, names: Iterable[str], what: str) -> Path:
    """The checks before any work of a command that writes ``names`` into the folder
    ``path``: the folder is, or can be made, writable (`output_dir`), and none of the
    names is already a folder, a link or a special file (refused now, in one line,
    rather than after the runs, when the file would be written)."""
    folder = output_dir(path)
    for name in names:
        refuse_planted(folder / name, what)
    return folder
