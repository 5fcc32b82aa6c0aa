"""Ambient occlusion baked into vertex colours: how much of the sky each vertex sees.

Scan tools darken the vertex colours of nostrils, the mouth's inside and the folds of the ears
by how enclosed they are; a renderer with one light and no shadows cannot, and without it a
nostril is a shallow pit and the inside of an open mouth flat pink. The occlusion of a vertex
with unit normal n is the cosine-weighted share of the directions d (n . d > 0) along which
it sees out of the mesh:

    ao(v) = sum_d max(n . d, 0) visible(v, d) / sum_d max(n . d, 0)

1 on open skin, 0 deep inside. ``visible(v, d)`` comes from a depth map: the mesh rasterised
orthographically along d (``facecore.face.raster``, numpy, no OpenGL) and v visible when
nothing in its pixel lies more than ``tolerance`` in front of it. Vectorised over the vertices;
the loop is over the directions (tens).
"""
from __future__ import annotations

import numpy as np

from .errors import FaceError


def sphere_directions(count: int) -> np.ndarray:
    """(count, 3) unit vectors spread evenly over the sphere (a Fibonacci spiral)."""
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    phi = np.pi * (1.0 + 5 ** 0.5) * k
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _camera_along(direction: np.ndarray, center: np.ndarray, half_width: float, size: int):
    """An orthographic camera looking along -direction (direction points to the viewer)."""
    from .face.raster import Camera

    toward = direction / np.linalg.norm(direction)
    helper = np.array([0.0, 1.0, 0.0]) if abs(toward[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    right = np.cross(helper, toward)
    right /= np.linalg.norm(right)
    up = np.cross(toward, right)
    return Camera(np.stack([right, up, toward]), np.asarray(center, dtype=float), float(half_width), int(size))


def ambient_occlusion(points: np.ndarray, faces: np.ndarray, normals: np.ndarray | None = None,
                      directions: int = 96, size: int = 640, tolerance: float = 1.0,
                      occluders: np.ndarray | None = None) -> np.ndarray:
    """(V,) ambient occlusion in [0, 1] of each vertex (1: sees the whole sky over its normal).

    points : (V, 3) float, any unit (``tolerance`` in the same unit);  faces : (F, 3) int;
    normals : (V, 3) unit vertex normals (area-weighted ones by default);
    directions : how many directions over the sphere;  size : the depth maps' side in pixels;
    occluders : (F,) bool, the faces that block the sky (all by default: hair cards, which
    let most light through, are left out).
    """
    from .face.raster import rasterize, vertex_normals

    points = np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    if points.ndim != 2 or points.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
        raise FaceError(f"points must be (V, 3) and faces (F, 3), got {points.shape} and {faces.shape}")
    if directions < 6:
        raise FaceError(f"directions must be at least 6, got {directions}")
    n = vertex_normals(points, faces) if normals is None else np.asarray(normals, dtype=np.float64)
    if occluders is not None:
        occluders = np.asarray(occluders, dtype=bool)
        if occluders.shape != (len(faces),):
            raise FaceError(f"occluders must be one bool per face ({len(faces)},), got {occluders.shape}")
        faces = faces[occluders]
    center = 0.5 * (points.min(axis=0) + points.max(axis=0))
    half = 0.5 * float(np.linalg.norm(np.ptp(points, axis=0))) * 1.02
    seen = np.zeros(len(points))
    total = np.zeros(len(points))
    for d in sphere_directions(directions):
        camera = _camera_along(d, center, half, size)
        raster = rasterize(points, faces, camera, layers=False)
        uvz = camera.project(points)
        col = np.clip(uvz[:, 0].astype(np.int64), 0, size - 1)
        row = np.clip(uvz[:, 1].astype(np.int64), 0, size - 1)
        front = raster.depth[row, col]
        visible = uvz[:, 2] >= front - tolerance
        weight = np.clip(n @ d, 0.0, None)
        seen += weight * visible
        total += weight
    return np.divide(seen, total, out=np.ones(len(points)), where=total > 0)
