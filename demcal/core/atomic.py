"""Atomic file writes: a reader sees the old file or the new one, never half of one.

Every writer here fails the same way: the temporary file is removed, the file named is
untouched, and the error is one `SetupError` line naming that file (a full disk, a
file-size limit, a folder that cannot be written) instead of an OSError from deep down.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from demcal.core.errors import SetupError


def _failed(path: Path, err: OSError) -> SetupError:
    return SetupError(f"{path}: cannot write it ({err.strerror or err}); nothing was written to it")


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    tmp = _written_temporary(path, data)
    try:
        os.replace(tmp, path)
    except OSError as err:
        raise _failed(path, err) from None
    finally:
        tmp.unlink(missing_ok=True)


def create_text_atomic(path: str | Path, text: str) -> bool:
    """Write ``text`` to a new file ``path`` whole or not at all: through a temporary
    file, then a hard link that fails if anything stands at ``path`` (never replaced).
    False if something was there."""
    path = Path(path)
    tmp = _written_temporary(path, text.encode("utf-8"))
    try:
        os.link(tmp, path, follow_symlinks=False)
    except FileExistsError:
        return False
    except OSError as err:
        raise _failed(path, err) from None
    finally:
        tmp.unlink(missing_ok=True)
    return True


def _written_temporary(path: Path, data: bytes) -> Path:
    """A temporary file beside ``path`` holding ``data``, flushed to disk."""
    try:
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        raise _failed(path, err) from None
    tmp = Path(name)
    try:
        os.fchmod(fd, 0o644)  # mkstemp makes it private; results are for sharing
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise _failed(path, err) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return tmp


def write_json_atomic(path: str | Path, data: Any) -> None:
    """Write ``data`` as indented JSON, atomically."""
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=False, allow_nan=False) + "\n")


def write_through_temporary(path: str | Path, write: Callable[[Path], object]) -> Path:
    """Let ``write`` produce the file at a temporary name beside ``path`` (same suffix, so
    writers that choose a format by it still do), then rename it over ``path``."""
    path = Path(path)
    # a fresh name made with O_EXCL: a link planted at a predictable name is never
    # written through
    try:
        fd, name = tempfile.mkstemp(
            prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent
        )
    except OSError as err:
        raise _failed(path, err) from None
    os.close(fd)
    tmp = Path(name)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError as err:
        raise _failed(path, err) from None
    finally:
        tmp.unlink(missing_ok=True)
    return path
