"""Atomic file writes: the old file stays intact until the new one is complete on disk."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..errors import FaceError


def atomic_write(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file, fsync and rename.

    A crash or a kill at any moment leaves either the old file or the new one, never a mix.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise FaceError(f"cannot save {path}: folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        _discard(tmp)
        raise FaceError(f"cannot save {path}: {exc.strerror or exc}") from exc
    except BaseException:
        _discard(tmp)
        raise
    _fsync_folder(folder)
    return path


def _discard(tmp: str) -> None:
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
