"""Wavefront OBJ materials as vertex colours: which triangle uses which material (``usemtl``) and
texture coordinate (``vt``), and each MTL material's diffuse colour (``Kd``) times its diffuse
texture (``map_Kd``) where the OBJ has texture coordinates.

Actors carry one colour per vertex, so a vertex on the border of two materials (or on a UV
seam) takes the mean of the colours its triangle corners give it.
"""
from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._lazy import lazy_module
from ..errors import FaceError
from .obj_ply import block_numbers, fan_polygons

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
sparse = lazy_module("scipy.sparse")

log = logging.getLogger(__name__)

_FACE_LINES = re.compile(rb"^f[ \t]+([^\r\n]*?)[ \t]*\r?$", re.M)
_SLASH_PARTS = re.compile(rb"/[^\s]*")
_UV_LINES = re.compile(rb"^vt[ \t]+([^\r\n]*?)[ \t]*\r?$", re.M)
_UV_PARTS = re.compile(rb"-?\d+/(-?\d*)[^\s]*")  # v/vt/vn -> vt (empty when absent)
_MTLLIB = re.compile(rb"^mtllib[ \t]+([^\r\n]*?)[ \t]*\r?$", re.M)
# a face line gives b"", a usemtl line its material's name: one pass in file order
_FACE_OR_MATERIAL = re.compile(rb"^(?:f[ \t]|usemtl[ \t]+([^\r\n]*?)[ \t]*\r?$)", re.M)
_STATEMENT = re.compile(r"^[ \t]*(newmtl|Kd|map_Kd)[ \t]+([^\r\n#]*?)[ \t]*$", re.M)


@dataclass(frozen=True)
class ObjMaterials:
    """What an OBJ says about its look, triangle by triangle (triangles as ``read_obj`` fans them).

    libraries : the ``mtllib`` file names, relative to the OBJ
    names : the material names in order of first ``usemtl``
    face_material : (F,) int64 index into ``names``, -1 before any ``usemtl``
    uv : (T, 2) float64 texture coordinates (``vt``), or None
    face_uv : (F, 3) int64 0-based rows of ``uv`` at each triangle corner, or None when some
        corner has no texture coordinate
    """

    libraries: tuple[str, ...]
    names: tuple[str, ...]
    face_material: np.ndarray
    uv: np.ndarray | None
    face_uv: np.ndarray | None


def read_obj_materials(data: bytes) -> ObjMaterials:
    """The material libraries, each triangle's material and texture coordinates of OBJ bytes."""
    libraries = tuple(name.decode("utf-8", "replace") for line in _MTLLIB.findall(data) for name in line.split())
    tags = np.array(_FACE_OR_MATERIAL.findall(data), dtype=object)
    is_material = tags != b""
    line_material = np.cumsum(is_material) - 1
    used = tags[is_material].astype(bytes)
    if used.size:
        unique, first, inverse = np.unique(used, return_index=True, return_inverse=True)
        order = np.argsort(first)  # names in order of first use, as the file reads
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        names, usemtl_index = unique[order], rank[inverse.reshape(-1)]
    else:
        names, usemtl_index = np.zeros(0, bytes), np.zeros(0, np.int64)
    poly_material = np.where(line_material >= 0, np.r_[usemtl_index, -1][line_material], -1)[~is_material]
    flines = _FACE_LINES.findall(data)
    block = b"\n".join(flines)
    _, starts, counts = block_numbers(_SLASH_PARTS.sub(b"", block), np.int64, "face")
    poly, _ = fan_polygons(np.zeros(int(counts.sum()), np.int64), starts, counts)
    face_material = poly_material.astype(np.int64)[poly]
    uv = face_uv = None
    uv_lines = _UV_LINES.findall(data)
    if uv_lines:
        flat, uv_starts, uv_counts = block_numbers(b"\n".join(uv_lines), np.float64, "texture coordinate")
        if uv_counts.min() >= 2:
            uv = flat[uv_starts[:, None] + np.arange(2)]
            tex, corners = _UV_PARTS.subn(rb"\1", block)
            tex_flat = None
            if corners == int(counts.sum()):  # every corner carries v/vt
                tex_flat, tex_starts, tex_counts = block_numbers(tex, np.int64, "face")
            if tex_flat is not None and np.array_equal(tex_counts, counts):
                tex_flat = np.where(tex_flat < 0, tex_flat + len(uv), tex_flat - 1)
                if tex_flat.size and tex_flat.min() >= 0 and tex_flat.max() < len(uv):
                    face_uv = fan_polygons(tex_flat, tex_starts, tex_counts)[1]
    return ObjMaterials(libraries, tuple(n.decode("utf-8", "replace") for n in names), face_material, uv, face_uv)


@dataclass(frozen=True)
class Material:
    """One MTL material: diffuse colour (3,) in [0, 1] and the diffuse texture's path or None."""

    name: str
    diffuse: tuple[float, float, float] = (1.0, 1.0, 1.0)
    texture: Path | None = None


def read_mtl(path: Path) -> dict[str, Material]:
    """The materials of an MTL file by name (only what colours a vertex: Kd and map_Kd)."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise FaceError(f"cannot read material library {path}: {exc.strerror or exc}") from exc
    materials: dict[str, Material] = {}
    current = None
    for keyword, value in _STATEMENT.findall(text):  # a few lines per material, not per vertex
        if keyword == "newmtl":
            current = value
            materials[current] = Material(current)
        elif current is None:
            continue
        elif keyword == "Kd":
            try:
                rgb = [float(x) for x in value.split()[:3]]
            except ValueError:
                raise FaceError(f"{path.name}: material {current!r} has a bad Kd {value!r}") from None
            rgb = (rgb * 3)[:3] if len(rgb) == 1 else rgb  # "Kd 0.5" is grey
            materials[current] = Material(current, tuple(np.clip(rgb, 0.0, 1.0).tolist()),
                                          materials[current].texture)
        else:
            # the file name is the last word; options like -s 1 1 1 come before it
            materials[current] = Material(current, materials[current].diffuse, path.parent / value.split()[-1])
    return materials


def read_texture(path: Path) -> np.ndarray | None:
    """(H, W, 3) float64 RGB in [0, 1] of an image file, or None (logged) when it cannot be read."""
    try:
        from PIL import Image

        with Image.open(path) as image:
            return np.asarray(image.convert("RGB"), dtype=np.float64) / 255.0
    except (OSError, ValueError) as exc:
        log.warning("texture %s not used: %s", path, exc)
        return None


def sample_texture(image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear colour of an (H, W, 3) image at (N, 2) texture coordinates -> (N, 3).

    u runs left to right and v bottom to top (OBJ's convention); coordinates outside [0, 1]
    wrap around, as a repeating texture does.
    """
    h, w = image.shape[:2]
    x = (uv[:, 0] % 1.0) * w - 0.5
    y = (1.0 - uv[:, 1] % 1.0) * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    x0, y0 = x0.astype(np.int64), y0.astype(np.int64)
    x1, y1 = np.clip(x0 + 1, 0, w - 1), np.clip(y0 + 1, 0, h - 1)
    x0, y0 = np.clip(x0, 0, w - 1), np.clip(y0, 0, h - 1)
    top = image[y0, x0] * (1 - fx) + image[y0, x1] * fx
    bottom = image[y1, x0] * (1 - fx) + image[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def material_colors(obj_path: Path, extras: ObjMaterials, faces: np.ndarray, n_vertices: int,
                    default) -> np.ndarray | None:
    """(V, 3) vertex colours from an OBJ's materials, or None when it names no usable material.

    faces : (F, 3) int64 triangles, as ``read_obj`` fans them; default : (3,) the colour of
    triangles without a material and of vertices on no triangle.
    """
    materials: dict[str, Material] = {}
    for library in extras.libraries:
        path = obj_path.parent / library
        if not path.exists():
            log.warning("%s names material library %s, which is missing", obj_path.name, library)
            continue
        materials.update(read_mtl(path))
    known = [name in materials for name in extras.names]
    if not any(known):
        return None
    table = np.array([materials[n].diffuse if ok else default for n, ok in zip(extras.names, known)] + [default],
                     dtype=np.float64)
    corner = np.repeat(table[extras.face_material][:, None, :], 3, axis=1)  # (F, 3 corners, 3 rgb)
    if extras.face_uv is not None:
        for index, name in enumerate(extras.names):  # one pass per textured material
            texture = materials[name].texture if known[index] else None
            image = read_texture(texture) if texture is not None else None
            if image is None:
                continue
            tri = np.flatnonzero(extras.face_material == index)
            uv = extras.uv[extras.face_uv[tri].reshape(-1)]
            corner[tri] *= sample_texture(image, uv).reshape(len(tri), 3, 3)  # Kd multiplies map_Kd
    incidence = sparse.csr_matrix((np.ones(faces.size), (faces.reshape(-1), np.arange(faces.size))),
                                  shape=(n_vertices, faces.size))
    count = np.asarray(incidence.sum(axis=1)).ravel()
    colors = incidence @ corner.reshape(-1, 3)
    colors[count > 0] /= count[count > 0, None]
    colors[count == 0] = default
    return np.clip(colors, 0.0, 1.0)
