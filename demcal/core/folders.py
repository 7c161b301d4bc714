"""Folders demcal makes: only where the user named them, never at a link's target.

``Path.mkdir(parents=True)`` after ``resolve()`` follows a dangling link to wherever it
points and builds that tree there (a case's ``--out`` could make a folder at the
filesystem's root); ``resolve()`` raises ``RuntimeError`` on a loop of links. Here a
path is walked one component at a time with ``lstat``: a link to an existing folder is
the user's own layout and is passed through; a dangling link, a loop or a file in the
middle is one `SetupError` line; what is missing is made one component at a time, each
under a folder already checked. Paths are made absolute without resolving links.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from demcal.core.errors import SetupError


def absolute(path: str | Path) -> Path:
    """``path`` made absolute without following any link (no ``resolve``)."""
    return Path(os.path.abspath(os.fspath(path)))


def _missing_from(path: Path, what: str, raw: object) -> int:
    """How many leading components of ``path`` exist (each a folder or a link to one);
    SetupError on a dangling link, a loop or a non-folder among them."""
    parts = path.parts
    for i in range(1, len(parts) + 1):
        here = Path(*parts[:i])
        try:
            st = os.lstat(here)
        except FileNotFoundError:
            return i - 1
        except OSError as err:
            raise _refusal(raw, what, here, err) from None
        if stat.S_ISLNK(st.st_mode):
            try:
                st = os.stat(here)
            except OSError as err:
                if err.errno == errno.ELOOP:
                    raise SetupError(
                        f"{raw}: {here} is a loop of symbolic links; name the {what} "
                        "by a path without it"
                    ) from None
                target = os.readlink(here)
                raise SetupError(
                    f"{raw}: {here} is a symbolic link to {target}, which does not exist; "
                    f"demcal makes the {what} only where you name it (remove the link or "
                    "make its folder)"
                ) from None
        if not stat.S_ISDIR(st.st_mode):
            raise SetupError(f"{raw}: {here} exists and is not a folder (for the {what})")
    return len(parts)


def _refusal(raw: object, what: str, here: Path, err: OSError) -> SetupError:
    if err.errno == errno.ELOOP:
        return SetupError(f"{raw}: {here} is a loop of symbolic links (for the {what})")
    return SetupError(f"{raw}: cannot reach {here} for the {what} ({err.strerror})")


def check_folder(path: str | Path, what: str) -> Path:
    """``path`` (absolute) if the folder exists or can be made there by `make_folder`,
    without making anything: for the checks before any work."""
    full = absolute(path)
    _missing_from(full, what, path)
    return full


def make_folder(path: str | Path, what: str) -> Path:
    """Make the folder ``path`` and the parents it lacks (see the module docstring);
    return it absolute. SetupError of one line naming the path otherwise."""
    full = absolute(path)
    have = _missing_from(full, what, path)
    parts = full.parts
    for i in range(have + 1, len(parts) + 1):
        here = Path(*parts[:i])
        try:
            os.mkdir(here, 0o755)
        except FileExistsError:  # made meanwhile: check it as one found
            _missing_from(here, what, path)
        except OSError as err:
            raise SetupError(f"{path}: cannot create the {what} ({err.strerror})") from None
    return full
