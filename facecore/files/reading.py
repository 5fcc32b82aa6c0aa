"""Reading a whole input file safely: regular files only, with a size limit.

A FIFO named ``x.obj`` would block the reader forever and a symlink to ``/dev/zero`` never
ends, so anything that is not a regular file is refused before it is opened, and the size is
checked twice: from ``stat`` and while reading (a file that grows after the check).
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import FaceError

MAX_FILE_BYTES = 1 << 30   # 1 GiB: a 5M-vertex OBJ is about 300 MB
MAX_TEXT_BYTES = 16 << 20  # scripts and other text inputs


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def as_path(value, what: str = "path") -> Path:
    """``value`` (str or os.PathLike) as a Path; anything else raises FaceError."""
    try:
        path = Path(value)
    except TypeError:
        raise FaceError(f"{what} must be a file path (str or Path), got {type(value).__name__}") from None
    if "\0" in str(path):
        raise FaceError(f"{what} must not contain a NUL character, got {str(path)!r}")
    return path


def read_regular_file(path, what: str = "", limit: int | None = None) -> bytes:
    """The bytes of ``path``, a regular file (symlinks to one are fine) of at most ``limit`` bytes.

    what : how messages call the file ("project", "script", or "" for just its name);
    limit : bytes, default MAX_FILE_BYTES. Raises FaceError naming the file and the reason.
    """
    path = as_path(path)
    limit = MAX_FILE_BYTES if limit is None else int(limit)
    what = f"{what} " if what else ""
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            raise FaceError(f"cannot read {what}{path.name}: it is {_kind(info.st_mode)}, not a regular file")
        if info.st_size > limit:
            raise FaceError(f"cannot read {what}{path.name}: it has {info.st_size} bytes, more than the "
                            f"limit of {limit}")
        # O_NONBLOCK: should the path become a FIFO after the stat, opening it does not block
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        with os.fdopen(fd, "rb") as handle:
            if not stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                raise FaceError(f"cannot read {what}{path.name}: it is not a regular file")
            # read what stat promised (read(limit) would allocate the whole limit at once),
            # then go on in chunks in case the file grew since
            parts = [handle.read(info.st_size + 1)]
            total = len(parts[0])
            while total > info.st_size and total <= limit:
                chunk = handle.read(min(1 << 20, limit + 1 - total))
                if not chunk:
                    break
                parts.append(chunk)
                total += len(chunk)
            data = parts[0] if len(parts) == 1 else b"".join(parts)
    except OSError as exc:
        raise FaceError(f"cannot read {what}{path.name}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise FaceError(f"cannot read {what}{path.name}: it grew beyond the limit of {limit} bytes")
    return data


def read_text_file(path, what: str = "text file", limit: int | None = None) -> str:
    """A UTF-8 text file read with ``read_regular_file``; binary content raises FaceError."""
    data = read_regular_file(path, what, MAX_TEXT_BYTES if limit is None else limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FaceError(f"cannot read {what} {Path(path).name}: it is not UTF-8 text "
                        f"(byte {exc.start} is {data[exc.start]:#04x})") from None
