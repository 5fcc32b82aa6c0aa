"""Atomic file writes: the old file stays intact until the new one is complete on disk.

The new bytes go to a temporary file beside the target (``.NAME.PID.XXXXXXXX.tmp``), are
fsynced and renamed over it. The replaced file keeps its permission bits, a symlinked path is
written through to its target (the link stays a link), and temporary files that a killed
process left behind are removed on the next save or load of the same file: the PID in their
name tells a dead writer from one still at work.
"""
from __future__ import annotations

import os
import re
import stat
import tempfile
import threading
import time
from pathlib import Path

from ..errors import FaceError
from .reading import as_path

STALE_SECONDS = 24 * 3600   # no write takes a day: older temporaries are removed whatever their PID

_active: set[str] = set()   # temporaries this process is writing right now
_lock = threading.Lock()


def _current_umask() -> int:
    # read once at import, while single-threaded: os.umask can only be read by setting it
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


def resolve_target(path) -> Path:
    """The file a write to ``path`` should replace: the final target of a symlink chain."""
    path = Path(path)
    return Path(os.path.realpath(path)) if path.is_symlink() else path


def _prefix(target: Path) -> str:
    return f".{target.name}."


_OURS = re.compile(r"^(\d+)\.[a-z0-9_]{8}$")      # PID.random, what atomic_write makes
_OLDER = re.compile(r"^[a-z0-9_]{8}$")              # random only, written before the PID was added


def _is_stale(entry: os.DirEntry, prefix: str, now: float) -> bool:
    middle = entry.name[len(prefix):-len(".tmp")]
    ours = _OURS.match(middle)
    if not ours and not _OLDER.match(middle):
        return False   # another file's temporary (e.g. of "NAME.2.hfp"), or not a temporary at all
    try:
        if now - entry.stat(follow_symlinks=False).st_mtime > STALE_SECONDS:
            return True
    except OSError:
        return False
    if not ours:
        return False
    pid = int(ours.group(1))
    if pid == os.getpid():
        with _lock:
            return os.path.abspath(entry.path) not in _active
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except OSError:   # it exists and belongs to another user
        return False
    return False


def clean_stale_temporaries(path) -> list[Path]:
    """Remove the temporaries of ``path`` left by writers that died; returns what was removed."""
    target = resolve_target(path)
    folder = target.parent if str(target.parent) else Path(".")
    prefix, now, removed = _prefix(target), time.time(), []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        if entry.name.startswith(prefix) and entry.name.endswith(".tmp") and _is_stale(entry, prefix, now):
            try:
                os.unlink(entry.path)
                removed.append(Path(entry.path))
            except OSError:
                pass
    return removed


def _mode_for(target: Path) -> int:
    """Permission bits for the new file: the replaced file's, else what a plain create gives."""
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        return 0o666 & ~_UMASK


def atomic_write(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file, fsync and rename; returns ``path``.

    A crash or a kill at any moment leaves either the old file or the new one, never a mix.
    Raises FaceError naming the file when the folder is missing, read-only or full.
    """
    path = as_path(path)
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise FaceError(f"cannot save {path}: the data must be bytes, got {type(data).__name__}")
    target = resolve_target(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise FaceError(f"cannot save {path}: folder {folder} does not exist")
    if target.is_dir():
        raise FaceError(f"cannot save {path}: it is a folder")
    clean_stale_temporaries(target)
    mode = _mode_for(target)
    tmp = None
    try:
        with _lock:   # registered before another thread's clean-up can see it
            fd, tmp = tempfile.mkstemp(prefix=f"{_prefix(target)}{os.getpid()}.", suffix=".tmp", dir=folder)
            _active.add(tmp)
        with os.fdopen(fd, "wb") as handle:
            os.fchmod(handle.fileno(), mode)
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
        _forget(tmp)
        tmp = None
    except OSError as exc:
        raise FaceError(f"cannot save {path}: {exc.strerror or exc}") from None
    finally:
        if tmp is not None:
            _discard(tmp)
    _fsync_folder(folder)
    return path


def _forget(tmp: str) -> None:
    with _lock:
        _active.discard(tmp)


def _discard(tmp: str) -> None:
    _forget(tmp)
    try:
        os.unlink(tmp)
    except OSError:
        pass


def _fsync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
