"""Items (one scan, one synthetic picture, one take) and the atomic writers their outputs use.

Every writer goes through ``facecore.files.atomic.atomic_write`` (temporary file, fsync,
rename), so a worker killed mid-item leaves no half-written file under an output's name. The
writers are byte-for-byte deterministic (sorted JSON keys, PNG without timestamps, NPZ members
dated 1980-01-01), so the same item gives the same bytes on any worker.
"""
from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..files.atomic import atomic_write


@dataclass(frozen=True)
class Item:
    """One task of a batch.

    id : str, deterministic (from the spec and the inputs), names the item's outputs;
    params : dict of plain JSON values, everything the job needs besides the shared inputs;
    inputs : (str,) the files the item reads, and ``data:NAME`` for facecore's own data it uses
        (the built-in template, the face space: ``facecore.batch.data``); their checksums go
        into the manifest.
    """

    id: str
    params: dict = field(default_factory=dict)
    inputs: tuple = ()


def write_json(path: Path, data) -> Path:
    """Plain JSON values -> compact JSON with sorted keys (the same data, the same bytes)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, json.dumps(data, sort_keys=True, separators=(",", ":")).encode())


def write_png(path: Path, image: np.ndarray) -> Path:
    """(H, W, 3) uint8 -> PNG (Pillow writes no time chunk: the same pixels, the same bytes)."""
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buffer, format="PNG")
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, buffer.getvalue())


def write_npz(path: Path, **arrays) -> Path:
    """A compressed .npz that ``np.load`` reads, with fixed member dates (np.savez stamps the
    current time, so two runs would differ in bytes)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name in sorted(arrays):
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asanyarray(arrays[name]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, member.getvalue())
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, buffer.getvalue())


def safe_name(text: str) -> str:
    """A file-name-safe id part: letters, digits, '_' and '.' kept, the rest '_'."""
    return "".join(c if c.isalnum() or c in "_." else "_" for c in text) or "item"
