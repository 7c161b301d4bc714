"""The command line's standard streams in a hostile environment: closed, full, or in a
locale that cannot print β.

- A closed stdout or stderr is taken by /dev/null at once: otherwise the next file
  demcal opens (a journal, a result) would get its descriptor and receive the output.
  A closed stdout is then refused in one line: the results would go nowhere.
- Text a locale cannot encode is written as escapes (``\\u03b2``), never a traceback.
- A write that fails (``/dev/full``, a closed pipe) becomes one line on stderr and
  exit code 2; a stderr that cannot be written is silenced, and the exit code speaks.
"""

from __future__ import annotations

import errno
import os
import sys

from demcal.core.text import escaped

MAX_SHOWN_PATH = 200


def _take_with_devnull(fd: int) -> bool:
    """Whether ``fd`` was closed (it now holds /dev/null)."""
    try:
        os.fstat(fd)
        return False
    except OSError:
        null = os.open(os.devnull, os.O_RDWR)
        if null != fd:
            os.dup2(null, fd)
            os.close(null)
        return True


def prepare_streams() -> str | None:
    """Make stdout and stderr safe to write; a refusal if stdout was closed."""
    stdout_closed = _take_with_devnull(1)
    stderr_closed = _take_with_devnull(2)
    if stderr_closed or sys.stderr is None:
        sys.stderr = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115 - for the run
    if stdout_closed or sys.stdout is None:
        sys.stdout = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115 - for the run
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            reconfigure(errors="backslashreplace")
    if stdout_closed:
        return (
            "standard output is closed; demcal writes its results there (redirect it to a "
            "file or to /dev/null instead)"
        )
    return None


def silence(stream: object) -> None:
    """Point the descriptor under ``stream`` at /dev/null, so that what is still buffered
    for it (flushed at exit) cannot fail again (nothing for a stream without one, such as
    a test runner's)."""
    try:
        fd = stream.fileno()  # type: ignore[attr-defined]
    except (AttributeError, OSError, ValueError):
        return
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, fd)
    os.close(null)


def is_stream_error(error: OSError) -> bool:
    """Whether ``error`` is a write to a stream that failed (no file name, a full or
    closed device) rather than a file demcal opened."""
    return error.filename is None and error.errno in (
        errno.ENOSPC,
        errno.EPIPE,
        errno.EBADF,
        errno.EIO,
    )


def os_error_line(error: OSError) -> str:
    """One line for an error of the environment (a full disk or stdout, a name too long,
    a read-only folder), the path it names cut to a readable length."""
    reason = error.strerror or str(error)
    if error.filename is None:
        return f"cannot write the output ({reason})" if is_stream_error(error) else reason
    shown = escaped(os.fsdecode(error.filename))
    if len(shown) > MAX_SHOWN_PATH:
        shown = shown[: MAX_SHOWN_PATH // 2] + "…" + shown[-MAX_SHOWN_PATH // 2 :]
    return f"{shown}: {reason}"
