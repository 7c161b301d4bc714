"""A claim on a folder that holds where `flock` does not (docs/cluster.md: some network
file systems a cluster shares ignore or fake it): a file made by an exclusive create
(``O_CREAT | O_EXCL``, atomic on local disks and on NFS from version 3), naming its
holder (host, pid, a token), kept fresh by a heartbeat while held. A claim whose holder
is gone (the same host and no such process) or silent (its heartbeat older than
``stale_after_s``) is broken by renaming it aside, which only one breaker can win, and
claimed again. Released only by its own holder (its token).
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path

from demcal.core.errors import SetupError

CLAIM_NAME = ".claim"
STALE_AFTER_S = 60.0  # a holder that has not touched its claim for this long is gone
POLL_S = 0.2
MAX_CLAIM_BYTES = 4096


def _holder(path: Path) -> dict[str, object] | None:
    """The claim's holder as it wrote itself (None: no claim, or not yet written)."""
    try:
        with path.open("rb") as handle:
            data = json.loads(handle.read(MAX_CLAIM_BYTES) or b"null")
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _alive_here(holder: dict[str, object]) -> bool | None:
    """Whether the holder's process runs (None: it runs on another host)."""
    if holder.get("host") != socket.gethostname():
        return None
    pid = holder.get("pid")
    if not isinstance(pid, int) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def is_stale(path: Path, stale_after_s: float) -> bool:
    """A claim whose holder is gone from this host, or silent for ``stale_after_s``."""
    holder = _holder(path)
    try:
        age = time.time() - path.stat().st_mtime
    except FileNotFoundError:
        return False
    if holder is not None and _alive_here(holder) is False:
        return True
    return age > stale_after_s


def _break(path: Path, judged: dict[str, object] | None) -> None:
    """Move the stale claim ``judged`` aside. Only one of several breakers wins the
    rename; a breaker that finds it moved a fresh claim instead (made by the winner in
    between) links it back (a link never replaces a file) before it lets go."""
    aside = path.with_name(f"{path.name}.stale-{uuid.uuid4().hex[:8]}")
    try:
        os.rename(path, aside)
    except FileNotFoundError:
        return
    moved = _holder(aside)
    if judged is not None and moved is not None and moved.get("token") != judged.get("token"):
        with contextlib.suppress(FileExistsError, FileNotFoundError):
            os.link(aside, path)
    aside.unlink(missing_ok=True)


def _create(path: Path, token: str) -> bool:
    try:
        fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return False
    holder = {"host": socket.gethostname(), "pid": os.getpid(), "token": token}
    with os.fdopen(fd, "w") as handle:
        json.dump(holder, handle)
        handle.flush()
        os.fsync(handle.fileno())
    return True


@contextlib.contextmanager
def folder_claim(
    folder: Path,
    wait_s: float,
    busy: str,
    on_wait: Callable[[str], None] | None = None,
    stale_after_s: float = STALE_AFTER_S,
) -> Iterator[None]:
    """Hold the claim on ``folder``, waiting up to ``wait_s`` for its holder; SetupError
    with ``busy`` past the wait."""
    path, token = folder / CLAIM_NAME, uuid.uuid4().hex
    deadline, said = time.monotonic() + wait_s, False
    while not _create(path, token):
        judged = _holder(path)
        if is_stale(path, stale_after_s):
            _break(path, judged)
            continue
        holder = _holder(path) or {}
        who = f"demcal pid {holder.get('pid')} on {holder.get('host')}" if holder else "a demcal"
        if time.monotonic() >= deadline:
            raise SetupError(f"{folder}: {busy} (claimed by {who})")
        if not said and wait_s > 0 and on_wait is not None:
            on_wait(f"waiting up to {wait_s:g} s for {who}, which claims {folder}")
            said = True
        time.sleep(POLL_S)
    stop = threading.Event()

    def beat() -> None:  # the claim's mtime says its holder lives
        while not stop.wait(stale_after_s / 4):
            with contextlib.suppress(OSError):
                os.utime(path)

    heart = threading.Thread(target=beat, name="demcal-claim", daemon=True)
    heart.start()
    try:
        yield
    finally:
        stop.set()
        heart.join()
        mine = _holder(path)
        if mine is not None and mine.get("token") == token:  # only our own claim
            path.unlink(missing_ok=True)
