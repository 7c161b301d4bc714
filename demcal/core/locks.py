"""Exclusive locks on folders (run directories, calibration folders), by flock.

The lock file is opened by `demcal.core.owned_files.open_owned`: a planted link, FIFO,
folder or hard link in its place is refused in one line, and it is never truncated at
open time. The holder writes its pid into it, so that a process that has to wait can
say whom it waits for.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path

from demcal.core.errors import SetupError
from demcal.core.owned_files import open_owned

LOCK_NAME = ".lock"
LOCK_POLL_S = 0.5
MAX_PID_BYTES = 32


def _try_lock(fd: int) -> bool:
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


def holder_pid(fd: int) -> int | None:
    """The pid the lock's holder wrote into the lock file (None if it wrote none)."""
    text = os.pread(fd, MAX_PID_BYTES, 0).decode("ascii", "replace").strip()
    return int(text) if text.isdigit() else None


def _holder(fd: int) -> str:
    """Who holds the lock, as a message names it."""
    pid = holder_pid(fd)
    return f"demcal pid {pid}" if pid is not None else "another demcal process"


def _record_holder(fd: int) -> None:
    # a file another user planted (and so may own) is locked but not written to
    if os.fstat(fd).st_uid == os.geteuid():
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)


@contextlib.contextmanager
def folder_lock(
    folder: Path,
    wait_s: float,
    busy: str,
    on_wait: Callable[[str], None] | None = None,
) -> Iterator[None]:
    """Hold an exclusive lock on ``folder``, waiting up to ``wait_s`` for another holder.

    When it must wait, ``on_wait`` hears once whom it waits for and how long it will.
    Past the wait, SetupError with ``busy`` (what the other process is doing). The lock
    goes with the process: a killed holder releases it.
    """
    fd = open_owned(folder / LOCK_NAME, "lock file", os.O_RDWR | os.O_CREAT)
    deadline = time.monotonic() + wait_s
    try:
        if not _try_lock(fd):
            holder = _holder(fd)
            if wait_s > 0 and on_wait is not None:
                on_wait(f"waiting up to {wait_s:g} s for {holder}, which holds {folder}")
            while not _try_lock(fd):
                if time.monotonic() >= deadline:
                    raise SetupError(f"{folder}: {busy} (held by {holder})")
                time.sleep(LOCK_POLL_S)
        _record_holder(fd)
        yield
    finally:
        os.close(fd)


def check_lock_free(folder: Path, busy: str) -> None:
    """SetupError if another process holds ``folder``'s lock now: for the checks before
    any work (nothing is created: an absent lock file is a free lock)."""
    try:
        fd = os.open(folder / LOCK_NAME, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError:
        return  # absent (free), or planted: open_owned refuses it when the lock is taken
    try:
        if not _try_lock(fd):
            holder = _holder(fd)
            raise SetupError(f"{folder}: {busy} (held by {holder})")
    finally:
        os.close(fd)  # closing releases the probe's lock
