"""A numpy z-buffer rasteriser: orthographic views of a mesh, with what each pixel hit.

Face detection needs pictures of the mesh and, for every pixel, the surfaces under it (to put
a 2D landmark back on the surface). An orthographic camera makes that exact: the ray of pixel
(u, v) is the line along the view direction through it, so its hits are the triangles that
cover the pixel, and the front-most is the z-buffer's. No OpenGL, no display: it runs in the
CLI and in CI.

Conventions
-----------
A ``Camera`` maps a world point p to camera coordinates ``q = R (p - center)``: q.x to the right
of the picture, q.y up, q.z towards the viewer (larger is nearer). Pixel coordinates are
continuous, (0, 0) the top-left corner of the top-left pixel, u = right, v = down;
pixel (i, j) (row i, column j) has its centre at (j + 0.5, i + 0.5).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import FaceError


@dataclass(frozen=True, eq=False)
class Camera:
    """An orthographic camera.

    rotation : (3, 3) float, rows = the picture's right, up and towards-the-viewer axes in world
        coordinates (a proper rotation);  center : (3,) world point at the picture's centre;
    half_width : float > 0, half the side of the square window, in world units;
    size : int, the picture's side in pixels.
    """

    rotation: np.ndarray
    center: np.ndarray
    half_width: float
    size: int

    @property
    def scale(self) -> float:
        """Pixels per world unit."""
        return 0.5 * self.size / self.half_width

    def to_camera(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 3) camera coordinates (see the module docstring)."""
        return (np.asarray(points, dtype=np.float64) - self.center) @ self.rotation.T

    def project(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 3): pixel u, v and depth (world units, larger = nearer)."""
        q = self.to_camera(points)
        s, half = self.scale, 0.5 * self.size
        return np.stack([half + s * q[:, 0], half - s * q[:, 1], q[:, 2]], axis=1)

    def pixel_to_plane(self, pixels: np.ndarray) -> np.ndarray:
        """(N, 2) pixel coordinates -> (N, 2) camera x, y (world units)."""
        pixels = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
        s, half = self.scale, 0.5 * self.size
        return np.stack([(pixels[:, 0] - half) / s, (half - pixels[:, 1]) / s], axis=1)

    def world_of_plane(self, xy: np.ndarray, depth: float = 0.0) -> np.ndarray:
        """(N, 2) camera x, y (and a depth) -> (N, 3) world points."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        q = np.column_stack([xy, np.full(len(xy), float(depth))])
        return q @ self.rotation + self.center


@dataclass(frozen=True, eq=False)
class Raster:
    """What a camera sees: the picture and, per pixel, every surface under it.

    image : (S, S, 3) float RGB in [0, 1];  triangle : (S, S) int, the front-most triangle
    (-1 where the ray misses);  depth : (S, S) float, its camera depth (-inf on a miss);
    normal_dot : (S, S) float, |cos| of the angle between the surface normal and the view
    (1 faces the camera, near 0 grazes a silhouette, 0 on a miss).
    layers : all hits, front first within each pixel: ``layer_start`` (S*S + 1,) int offsets
    into ``layer_triangle`` (H,) int and ``layer_depth`` (H,) float (CSR by flat pixel
    index row * S + column).
    """

    camera: Camera
    image: np.ndarray
    triangle: np.ndarray
    depth: np.ndarray
    normal_dot: np.ndarray
    layer_start: np.ndarray
    layer_triangle: np.ndarray
    layer_depth: np.ndarray


def vertex_normals(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(V, 3) unit area-weighted vertex normals of (F, 3) triangles (zero for lone vertices)."""
    a, b, c = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    n = np.cross(b - a, c - a)
    out = np.zeros_like(points)
    for axis in range(3):  # sparse sums by bincount: no Python loop over faces
        out[:, axis] = np.bincount(faces.ravel(), np.repeat(n[:, axis], 3), minlength=len(points))
    length = np.linalg.norm(out, axis=1, keepdims=True)
    return np.divide(out, length, out=np.zeros_like(out), where=length > 0)


def rasterize(points: np.ndarray, faces: np.ndarray, camera: Camera, colors: np.ndarray | None = None,
              normals: np.ndarray | None = None, background: float = 0.0, layers: bool = True) -> Raster:
    """Render (V, 3) points / (F, 3) triangles through ``camera`` with a z-buffer.

    Shading is Lambert from a light near the camera, two-sided (scans are not consistently
    oriented), times the vertex colours (V, 3) in [0, 1] when given. Every triangle is
    expanded into the pixel centres of its bounding box at once (float32: the pixel tests are
    the cost). With ``layers`` one sort by (pixel, depth) gives every hit of every pixel; without,
    a scatter-maximum finds the front-most only (faster) and the layers hold just those.
    """
    size = int(camera.size)
    if size < 8 or size > 4096:
        raise FaceError(f"camera size must be between 8 and 4096 pixels, got {size}")
    points = np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    projected = camera.project(points).astype(np.float32)
    tri = projected[faces]  # (F, 3, 3)
    uv = tri[:, :, :2]
    lo = np.floor(np.minimum(np.minimum(uv[:, 0], uv[:, 1]), uv[:, 2]) - 0.5).astype(np.int32) + 1
    hi = np.floor(np.maximum(np.maximum(uv[:, 0], uv[:, 1]), uv[:, 2]) - 0.5).astype(np.int32)
    np.maximum(lo, 0, out=lo)
    np.minimum(hi, size - 1, out=hi)
    extent = hi - lo + 1
    e0 = uv[:, 1] - uv[:, 0]
    e1 = uv[:, 2] - uv[:, 0]
    area = e0[:, 0] * e1[:, 1] - e0[:, 1] * e1[:, 0]
    keep = np.flatnonzero((extent[:, 0] > 0) & (extent[:, 1] > 0) & (np.abs(area) > 1e-9))
    n_pixels = size * size
    if len(keep):
        counts = (extent[keep, 0] * extent[keep, 1]).astype(np.int64)
        total = int(counts.sum())
        if total > 40_000_000:
            raise FaceError(f"rasterising needs {total} pixel tests: the picture is too large for the mesh")
        owner = np.repeat(keep, counts)
        local = (np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(counts) - counts, counts)).astype(np.int32)
        width = extent[owner, 0]
        px = lo[owner, 0] + local % width
        py = lo[owner, 1] + local // width
        # barycentric coordinates of the pixel centres by the 2D edge functions
        corner = uv[owner, 0]
        dx = px.astype(np.float32) + np.float32(0.5) - corner[:, 0]
        dy = py.astype(np.float32) + np.float32(0.5) - corner[:, 1]
        f0, f1 = e0[owner], e1[owner]
        inv = np.float32(1.0) / area[owner]
        b1 = (dx * f1[:, 1] - dy * f1[:, 0]) * inv
        b2 = (f0[:, 0] * dy - f0[:, 1] * dx) * inv
        b0 = np.float32(1.0) - b1 - b2
        eps = np.float32(-1e-6)
        inside = np.flatnonzero((b0 >= eps) & (b1 >= eps) & (b2 >= eps))
        owner, b0, b1, b2 = owner[inside], b0[inside], b1[inside], b2[inside]
        pixel = py[inside].astype(np.int64) * size + px[inside]
        zs = tri[owner, :, 2]
        z = b0 * zs[:, 0] + b1 * zs[:, 1] + b2 * zs[:, 2]
        if layers:
            order = np.lexsort((-z, pixel))  # by pixel, nearest first
        else:
            front = np.full(n_pixels, -np.inf, dtype=z.dtype)
            np.maximum.at(front, pixel, z)
            order = np.flatnonzero(z >= front[pixel])
            order = order[np.unique(pixel[order], return_index=True)[1]]  # one winner per pixel
        pixel, owner, z = pixel[order], owner[order], z[order]
        bary = np.stack([b0[order], b1[order], b2[order]], axis=1)
        first = np.flatnonzero(np.r_[True, pixel[1:] != pixel[:-1]])
    else:
        pixel = owner = np.zeros(0, dtype=np.int64)
        z = np.zeros(0, dtype=np.float32)
        bary = np.zeros((0, 3), dtype=np.float32)
        first = np.zeros(0, dtype=np.int64)
    layer_start = np.searchsorted(pixel, np.arange(n_pixels + 1))
    triangle = np.full(n_pixels, -1, dtype=np.int64)
    depth = np.full(n_pixels, -np.inf)
    flat = pixel[first]
    triangle[flat] = owner[first]
    depth[flat] = z[first]
    image = np.full((n_pixels, 3), float(background))
    normal_dot = np.zeros(n_pixels)
    if len(first):
        if normals is None:
            normals = vertex_normals(points, faces)
        corners = faces[owner[first]]
        w = bary[first].astype(np.float64)
        n = np.einsum("kj,kjd->kd", w, normals[corners])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
        view = camera.rotation[2]
        light = view + 0.35 * camera.rotation[1] - 0.2 * camera.rotation[0]
        light /= np.linalg.norm(light)
        shade = 0.25 + 0.75 * np.abs(n @ light)
        base = np.einsum("kj,kjd->kd", w, colors[corners]) if colors is not None else np.full((len(w), 3), 0.8)
        image[flat] = np.clip(base * shade[:, None], 0.0, 1.0)
        normal_dot[flat] = np.abs(n @ view)
    return Raster(camera, image.reshape(size, size, 3), triangle.reshape(size, size), depth.reshape(size, size),
                  normal_dot.reshape(size, size), layer_start, owner, z.astype(np.float64))


def barycentric_in(points: np.ndarray, faces: np.ndarray, camera: Camera, triangles: np.ndarray,
                   pixels: np.ndarray) -> np.ndarray:
    """(N, 3) barycentric coordinates of (N, 2) pixel positions in the projections of (N,)
    triangles, clamped into the triangle (a position a fraction of a pixel outside its
    pixel's triangle lands on the nearest edge)."""
    tri = camera.project(points[faces[triangles].reshape(-1)]).reshape(-1, 3, 3)[:, :, :2]
    a = tri[:, 0]
    e0, e1 = tri[:, 1] - a, tri[:, 2] - a
    area = e0[:, 0] * e1[:, 1] - e0[:, 1] * e1[:, 0]
    area = np.where(np.abs(area) > 1e-12, area, 1e-12)
    d = np.asarray(pixels, dtype=np.float64) - a
    b1 = (d[:, 0] * e1[:, 1] - d[:, 1] * e1[:, 0]) / area
    b2 = (e0[:, 0] * d[:, 1] - e0[:, 1] * d[:, 0]) / area
    w = np.clip(np.stack([1.0 - b1 - b2, b1, b2], axis=1), 0.0, None)
    return w / np.maximum(w.sum(axis=1, keepdims=True), 1e-12)
