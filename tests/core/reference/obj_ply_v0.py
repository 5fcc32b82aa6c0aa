"""OBJ reading and writing that keeps the file's vertex numbering, and an exact PLY writer.

trimesh splits vertices at UV seams and reorders them; vertex numbers are how designers
select and how same-topology expression shapes line up, so OBJ gets its own reader.
Parsing is vectorised: regular expressions and numpy do the per-line work in C.
"""
from __future__ import annotations

import re

import numpy as np

from facecore.errors import FaceError

_VERTEX_LINES = re.compile(rb"^v[ \t]+([^\r\n]*?)[ \t]*\r?$", re.M)
_FACE_LINES = re.compile(rb"^f[ \t]+([^\r\n]*?)[ \t]*\r?$", re.M)
_SLASH_PARTS = re.compile(rb"/[^\s]*")
_SPACES = re.compile(rb"[ \t]+")


def _ragged_numbers(block: bytes, dtype, what: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flatten the whitespace-separated numbers of each line: (flat values, starts, counts)."""
    block = _SPACES.sub(b" ", block)
    rows = np.array(block.split(b"\n"))
    counts = np.char.count(rows, b" ") + 1
    counts[np.char.str_len(rows) == 0] = 0
    try:
        flat = np.array(block.split(), dtype=dtype)
    except ValueError as exc:
        raise FaceError(f"bad {what} line in OBJ: {exc}") from exc
    starts = np.cumsum(counts) - counts
    return flat, starts, counts


def read_obj(data: bytes) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """Parse OBJ bytes.

    Returns
    -------
    points : (V, 3) float64, in file order
    colors : (V, 3) float64 in [0, 1] when every ``v`` line carries r g b, else None
    faces : (F, 3) int64, polygons fanned into triangles, 0-based
    """
    vlines = _VERTEX_LINES.findall(data)
    if not vlines:
        raise FaceError("OBJ file has no vertices ('v' lines)")
    flat, starts, counts = _ragged_numbers(b"\n".join(vlines), np.float64, "vertex")
    if counts.min() < 3:
        bad = int(np.flatnonzero(counts < 3)[0])
        raise FaceError(f"OBJ vertex {bad + 1} has {counts[bad]} coordinates, needs 3")
    points = flat[starts[:, None] + np.arange(3)]
    colors = None
    if counts.min() >= 6:
        colors = flat[starts[:, None] + np.arange(3, 6)]
        if colors.max() > 1.0:  # some exporters write 0..255
            colors = colors / 255.0
        colors = np.clip(colors, 0.0, 1.0)

    flines = _FACE_LINES.findall(data)
    if not flines:
        raise FaceError("OBJ file has no faces ('f' lines)")
    block = _SLASH_PARTS.sub(b"", b"\n".join(flines))
    flat, starts, counts = _ragged_numbers(block, np.int64, "face")
    if counts.min() < 3:
        bad = int(np.flatnonzero(counts < 3)[0])
        raise FaceError(f"OBJ face {bad + 1} has {counts[bad]} vertices, needs at least 3")
    n = len(points)
    flat = np.where(flat < 0, flat + n, flat - 1)  # 1-based; negative = relative to the end
    # fan each k-gon into k-2 triangles (v0, vj, vj+1)
    tri_per_poly = counts - 2
    poly = np.repeat(np.arange(len(counts)), tri_per_poly)
    first_tri = np.cumsum(tri_per_poly) - tri_per_poly
    j = np.arange(len(poly)) - first_tri[poly] + 1
    base = starts[poly]
    faces = np.stack([flat[base], flat[base + j], flat[base + j + 1]], axis=1)
    return points, colors, faces


def write_obj(points: np.ndarray, faces: np.ndarray, colors: np.ndarray | None, name: str = "") -> bytes:
    """OBJ bytes with ``v x y z [r g b]`` and 1-based triangle ``f`` lines."""
    header = "# Human Factory\n" + (f"o {name}\n" if name else "")
    if colors is not None:
        vert = np.hstack([points, colors])
        vtext = ("v %.17g %.17g %.17g %.17g %.17g %.17g\n" * len(vert)) % tuple(vert.ravel())
    else:
        vtext = ("v %.17g %.17g %.17g\n" * len(points)) % tuple(points.ravel())
    ftext = ("f %d %d %d\n" * len(faces)) % tuple((faces + 1).ravel())
    return (header + vtext + ftext).encode()


def write_ply(points: np.ndarray, faces: np.ndarray, colors: np.ndarray) -> bytes:
    """Binary PLY with double-precision coordinates (exact round trip) and 8-bit colours."""
    vertex = np.empty(len(points), dtype=[("x", "<f8"), ("y", "<f8"), ("z", "<f8"),
                                          ("red", "u1"), ("green", "u1"), ("blue", "u1")])
    vertex["x"], vertex["y"], vertex["z"] = points.T
    rgb = np.round(np.clip(colors, 0, 1) * 255).astype(np.uint8)
    vertex["red"], vertex["green"], vertex["blue"] = rgb.T
    face = np.empty(len(faces), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    face["n"] = 3
    face["v"] = faces
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment Human Factory\n"
        f"element vertex {len(points)}\nproperty double x\nproperty double y\nproperty double z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    return header.encode() + vertex.tobytes() + face.tobytes()
