"""Bounded reads of the files the studies take from their users (study files, the FMU's start
values), by the rules of the core's ``biped_core::util::files``: the path, links followed, must
name a regular file (not a directory, FIFO, socket or device); its size must be at most the
limit; it is opened without blocking (a FIFO put in its place cannot hang the open), checked
again through the open descriptor, and read to at most the limit plus one byte (``/proc`` files
report size 0). A refusal raises :class:`FileRefused` (a ``ValueError``) naming the path and the
reason; nothing is parsed here.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

#: The largest file read, bytes: 16 MiB, as the core's ``FileKind::limit`` for every kind.
LIMIT = 16 * 1024 * 1024


class FileRefused(ValueError):
    """A file that is not read: not a regular file, too large, or unreadable."""


def _what(mode: int) -> str | None:
    """What a file of ``mode`` is, when it is not a regular file."""
    for test, what in ((stat.S_ISREG, None), (stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device")):
        if test(mode):
            return what
    return "not a regular file"


def _check(path: Path, st: os.stat_result, limit: int) -> None:
    what = _what(st.st_mode)
    if what is not None:
        raise FileRefused(f"`{path}` is {what}, not a regular file")
    if st.st_size > limit:
        raise FileRefused(f"`{path}` is {st.st_size} bytes, more than the limit of {limit} bytes "
                          f"({limit // (1024 * 1024)} MiB)")


def read_bytes(path: str | os.PathLike, limit: int = LIMIT) -> bytes:
    """The bytes of the regular file at ``path`` (links followed) of at most ``limit`` bytes."""
    path = Path(path)
    try:
        _check(path, os.stat(path), limit)
        flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
        fd = os.open(path, flags)
    except OSError as e:
        raise FileRefused(f"cannot read `{path}`: {e.strerror or e}") from None
    try:
        # Again through the descriptor: the path may have been replaced between the two looks.
        _check(path, os.fstat(fd), limit)
        chunks, total = [], 0
        while total <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    except OSError as e:
        raise FileRefused(f"cannot read `{path}`: {e.strerror or e}") from None
    finally:
        os.close(fd)
    if total > limit:
        raise FileRefused(f"`{path}` is at least {total} bytes, more than the limit of {limit} bytes "
                          f"({limit // (1024 * 1024)} MiB)")
    return b"".join(chunks)


def read_text(path: str | os.PathLike, limit: int = LIMIT) -> str:
    """The file at ``path`` as UTF-8 text, read as :func:`read_bytes` reads it."""
    data = read_bytes(path, limit)
    try:
        return data.decode()
    except UnicodeDecodeError:
        raise FileRefused(f"`{path}` is not UTF-8 text") from None
