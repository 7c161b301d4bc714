"""The one door every input file comes through: regular files only, a size limit
checked before anything is read, and text that must be UTF-8.

A FIFO would block a reader forever and ``/dev/zero`` would fill the memory, so
anything that is not a regular file (after links are followed) is refused by name;
so is a file larger than its kind allows. A regular file cannot block, so no read
here needs a time limit.
"""

from __future__ import annotations

import hashlib
import os
import stat
from collections.abc import Iterator
from pathlib import Path

from demcal.core.errors import DemcalError, ReadError

# What a file of each kind may weigh (bytes).
MAX_CASE_BYTES = 1_000_000
MAX_CONFIG_BYTES = 100_000
MAX_DUMP_BYTES = 2_000_000_000
MAX_TABLE_BYTES = 50_000_000
MAX_LOG_BYTES = 500_000_000  # LIGGGHTS' screen of a long run, thermo rows and all
CHUNK_BYTES = 1 << 20  # what one read takes

_KINDS = {
    stat.S_ISDIR: "a directory",
    stat.S_ISFIFO: "a FIFO (named pipe)",
    stat.S_ISCHR: "a character device",
    stat.S_ISBLK: "a block device",
    stat.S_ISSOCK: "a socket",
}


def regular_file(
    path: str | Path, what: str, max_bytes: int, error: type[DemcalError] = ReadError
) -> int:
    """The size of ``path`` if it is a regular file of at most ``max_bytes``; ``error``
    naming the file, what it was to be (``what``) and what it is otherwise."""
    try:
        info = os.stat(path)
    except OSError as err:
        raise error(f"{path}: cannot read {what} ({err.strerror})") from None
    for is_kind, name in _KINDS.items():
        if is_kind(info.st_mode):
            raise error(f"{path}: {what} must be a regular file, not {name}")
    if not stat.S_ISREG(info.st_mode):
        raise error(f"{path}: {what} must be a regular file")
    if info.st_size > max_bytes:
        raise error(f"{path}: {what} is {info.st_size} bytes; it may be at most {max_bytes}")
    return info.st_size


def _chunks(
    path: str | Path, what: str, max_bytes: int, error: type[DemcalError]
) -> Iterator[bytes]:
    """The bytes of a regular file (see `regular_file`) in chunks, never more than
    ``max_bytes`` in all even if the file grows while it is read."""
    regular_file(path, what, max_bytes, error)
    try:
        # O_NONBLOCK: were a FIFO swapped in after the check, opening it cannot hang
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as err:
        raise error(f"{path}: cannot read {what} ({err.strerror})") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise error(f"{path}: {what} must be a regular file")
        read = 0
        while chunk := os.read(fd, CHUNK_BYTES):
            read += len(chunk)
            if read > max_bytes:
                raise error(f"{path}: {what} grew past {max_bytes} bytes while it was read")
            yield chunk
    except OSError as err:
        raise error(f"{path}: cannot read {what} ({err.strerror})") from None
    finally:
        os.close(fd)


def read_bytes(
    path: str | Path, what: str, max_bytes: int, error: type[DemcalError] = ReadError
) -> bytes:
    """The bytes of a regular file (see `regular_file`); never more than ``max_bytes``
    even if the file grows while it is read."""
    return b"".join(_chunks(path, what, max_bytes, error))


def sha256_of(
    path: str | Path, what: str, max_bytes: int, error: type[DemcalError] = ReadError
) -> str:
    """The sha256 of a regular file's bytes (see `regular_file`), read in chunks so that a
    dump of a gigabyte is hashed without being held in memory."""
    digest = hashlib.sha256()
    for chunk in _chunks(path, what, max_bytes, error):
        digest.update(chunk)
    return digest.hexdigest()


def read_text(
    path: str | Path, what: str, max_bytes: int, error: type[DemcalError] = ReadError
) -> str:
    """The UTF-8 text of a regular file; a UTF-16 or binary file is refused by name."""
    data = read_bytes(path, what, max_bytes, error)
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise error(f"{path}: {what} is UTF-16 text; save it as UTF-8")
    if b"\x00" in data:
        raise error(f"{path}: {what} is binary, not text")
    try:
        return data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as err:
        raise error(
            f"{path}: {what} is not UTF-8 text (byte {err.start} is 0x{data[err.start]:02x})"
        ) from None
