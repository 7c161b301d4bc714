"""Exclusive locks on folders (run directories, calibration folders), by flock."""

from __future__ import annotations

import contextlib
import fcntl
import time
from collections.abc import Iterator
from pathlib import Path

from demcal.core.errors import SetupError

LOCK_NAME = ".lock"
LOCK_POLL_S = 0.5


@contextlib.contextmanager
def folder_lock(folder: Path, wait_s: float, busy: str) -> Iterator[None]:
    """Hold an exclusive lock on ``folder``, waiting up to ``wait_s`` for another holder.

    Past the wait, SetupError with ``busy`` (what the other process is doing). The lock
    goes with the process: a killed holder releases it.
    """
    handle = open(folder / LOCK_NAME, "w")  # noqa: SIM115 - held for the block
    deadline = time.monotonic() + wait_s
    try:
        while True:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() >= deadline:
                    raise SetupError(f"{folder}: {busy}") from None
                time.sleep(LOCK_POLL_S)
        yield
    finally:
        handle.close()
