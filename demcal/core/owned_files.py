"""Files demcal writes into (a lock, a journal, a screen log): opened so that a file
planted in their place cannot be harmed or hang demcal.

- a symbolic link is never followed (``O_NOFOLLOW``): a lock linked to someone's file
  must not truncate or lock that file;
- a FIFO, socket, device or folder is refused before anything is written
  (``O_NONBLOCK``, so that opening a FIFO cannot block, then ``fstat``);
- a file with other hard links is refused: writing to it would write to the other name;
- nothing is truncated at open time (no ``O_TRUNC``): a file is emptied only after it has
  passed these checks.

Each refusal is a `SetupError` of one line naming the file and what it is.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from demcal.core.errors import SetupError
from demcal.core.folders import make_folder

_SAFE = os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC
_KINDS = (
    (stat.S_ISLNK, "a symbolic link"),
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISCHR, "a device"),
    (stat.S_ISBLK, "a device"),
)


def _kind(mode: int) -> str | None:
    return next((name for test, name in _KINDS if test(mode)), None)


def _refusal(path: Path, what: str, err: OSError | None = None) -> SetupError:
    try:
        st = os.lstat(path)
    except OSError:
        st = None
    if st is not None and (kind := _kind(st.st_mode)) is not None:
        return SetupError(
            f"{path}: the {what} is {kind}; demcal writes only into files and folders "
            "of its own (remove it and run again)"
        )
    if st is not None and st.st_nlink > 1:
        return SetupError(
            f"{path}: the {what} has {st.st_nlink - 1} other hard link(s); demcal writes "
            "only into files of its own (remove it and run again)"
        )
    reason = err.strerror if err is not None else "not a regular file"
    return SetupError(f"{path}: cannot open the {what} ({reason})")


def open_owned(path: str | Path, what: str, flags: int) -> int:
    """A descriptor of the regular file ``path``, opened with ``flags`` (created 0o644 if
    ``os.O_CREAT`` is among them), never through a link and never a special file."""
    path = Path(path)
    if flags & os.O_TRUNC:
        raise ValueError("open_owned never truncates at open time; use replace_owned")
    try:
        fd = os.open(path, flags | _SAFE, 0o644)
    except OSError as err:
        raise _refusal(path, what, err) from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode) or st.st_nlink > 1:
        os.close(fd)
        raise _refusal(path, what)
    return fd


def replace_owned(path: str | Path, what: str) -> int:
    """A descriptor of ``path`` emptied for writing: the file is opened (or created) by
    `open_owned`'s rules and only then truncated."""
    fd = open_owned(path, what, os.O_WRONLY | os.O_CREAT)
    os.ftruncate(fd, 0)
    return fd


def refuse_planted(path: str | Path, what: str) -> None:
    """SetupError if something stands at ``path`` that `open_owned` would refuse (a
    link, a special file, a folder, a file with other hard links): checked before any
    work, so that nothing is written first. Nothing if ``path`` is absent."""
    path = Path(path)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as err:
        raise _refusal(path, what, err) from None
    if not stat.S_ISREG(st.st_mode) or st.st_nlink > 1:
        raise _refusal(path, what)


def refuse_link(path: str | Path, what: str) -> None:
    """SetupError if ``path`` is a symbolic link (a folder demcal writes into must be the
    folder itself, not a way into another)."""
    if os.path.islink(path):
        raise _refusal(Path(path), what)


def create_folder(path: str | Path, what: str) -> None:
    """Make the folder ``path`` (and its parents) that demcal will write into:
    SetupError if a link was planted in its place (a folder of demcal's is never a way
    into another), or if it cannot be made or written."""
    path = Path(path)
    refuse_link(path, what)
    make_folder(path, what)
    if not os.access(path, os.W_OK):
        raise SetupError(f"{path}: the {what} is not writable")
