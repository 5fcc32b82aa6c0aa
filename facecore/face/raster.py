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
from typing import Callable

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
    a, b, c = (np.take(points, faces[:, k], axis=0) for k in range(3))  # np.take: rows several times faster
    n = np.cross(b - a, c - a)
    out = np.zeros_like(points)
    for axis in range(3):  # sparse sums by bincount: no Python loop over faces
        out[:, axis] = np.bincount(faces.ravel(), np.repeat(n[:, axis], 3), minlength=len(points))
    length = np.linalg.norm(out, axis=1, keepdims=True)
    return np.divide(out, length, out=np.zeros_like(out), where=length > 0)


def triangle_reach(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(F,) how far each of (F, 3) triangles reaches from its first corner: the longer of its two
    edges there (world units). Its projection lies within that distance of the corner's in any
    orthographic view, which lets ``rasterize`` drop triangles outside the picture by one corner."""
    a, b, c = (np.take(points, faces[:, k], axis=0) for k in range(3))
    return np.sqrt(np.maximum(((b - a) ** 2).sum(axis=1), ((c - a) ** 2).sum(axis=1)))


# Triangles whose pixel box is at most 8 x 8 pixels (nearly all of a dense mesh's) are tested in
# groups of one box shape, against all the box's pixel centres at once; larger ones are expanded
# one pixel centre each.
_SMALL = 8
_EPS = np.float32(-1e-6)  # pixel centres on a shared edge belong to both triangles: no cracks


def _hits_in_boxes(width, height, ids, lo_x, lo_y, u0, v0, e0x, e0y, e1x, e1y, inv, z0, z1, z2):
    """The pixel centres inside triangles ``ids`` (K,) whose boxes are all ``width`` x ``height``
    pixels: (owner, px, py, b0, b1, b2, depth) of the hits."""
    ox = np.tile(np.arange(width, dtype=np.int32), height)
    oy = np.repeat(np.arange(height, dtype=np.int32), width)
    x, y = lo_x[ids, None] + ox, lo_y[ids, None] + oy
    dx = x.astype(np.float32) + np.float32(0.5) - u0[ids, None]
    dy = y.astype(np.float32) + np.float32(0.5) - v0[ids, None]
    b1 = (dx * e1y[ids, None] - dy * e1x[ids, None]) * inv[ids, None]
    b2 = (e0x[ids, None] * dy - e0y[ids, None] * dx) * inv[ids, None]
    b0 = np.float32(1.0) - b1 - b2
    inside = np.flatnonzero((b0 >= _EPS) & (b1 >= _EPS) & (b2 >= _EPS))
    row = inside // len(ox)
    b0, b1, b2 = b0.ravel()[inside], b1.ravel()[inside], b2.ravel()[inside]
    owner = ids[row]
    z = b0 * z0[owner] + b1 * z1[owner] + b2 * z2[owner]
    return owner, x.ravel()[inside], y.ravel()[inside], b0, b1, b2, z


def _hits_expanded(ids, wx, wy, lo_x, lo_y, u0, v0, e0x, e0y, e1x, e1y, inv, z0, z1, z2):
    """The pixel centres inside triangles ``ids`` (K,), each box expanded into its pixel centres."""
    counts = (wx[ids] * wy[ids]).astype(np.int64)
    total = int(counts.sum())
    owner = np.repeat(ids, counts)
    local = (np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(counts) - counts, counts)).astype(np.int32)
    width = wx[owner]
    px = lo_x[owner] + local % width
    py = lo_y[owner] + local // width
    dx = px.astype(np.float32) + np.float32(0.5) - u0[owner]
    dy = py.astype(np.float32) + np.float32(0.5) - v0[owner]
    b1 = (dx * e1y[owner] - dy * e1x[owner]) * inv[owner]
    b2 = (e0x[owner] * dy - e0y[owner] * dx) * inv[owner]
    b0 = np.float32(1.0) - b1 - b2
    inside = np.flatnonzero((b0 >= _EPS) & (b1 >= _EPS) & (b2 >= _EPS))
    owner, b0, b1, b2 = owner[inside], b0[inside], b1[inside], b2[inside]
    z = b0 * z0[owner] + b1 * z1[owner] + b2 * z2[owner]
    return owner, px[inside], py[inside], b0, b1, b2, z


def _front_first(pixel: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The order that sorts hits by pixel, nearest (largest z) first within a pixel: one sort of
    an int64 key, the pixel in the high 32 bits and -z's float32 bits made order-preserving in
    the low ones (exact, and several times faster than a two-key lexsort)."""
    bits = (-z).astype(np.float32).view(np.int32).astype(np.int64)
    bits ^= (bits >> 31) & 0x7FFFFFFF  # negative floats: larger bits are smaller values
    return np.argsort((pixel << 32) + (bits + 2 ** 31))


def rasterize(points: np.ndarray, faces: np.ndarray, camera: Camera, colors: np.ndarray | None = None,
              normals: np.ndarray | None = None, background: float = 0.0, layers: bool = True,
              reach: np.ndarray | Callable[[], np.ndarray] | None = None) -> Raster:
    """Render (V, 3) points / (F, 3) triangles through ``camera`` with a z-buffer.

    Shading is Lambert from a light near the camera, two-sided (scans are not consistently
    oriented), times the vertex colours (V, 3) in [0, 1] when given. Each triangle is tested
    against the pixel centres of its bounding box (float32 edge functions; a centre on an edge,
    within 1e-6, belongs to it), small boxes as fixed blocks at once. One sort by (pixel, depth)
    gives every hit of every pixel (``layers``) or, without, the front-most only, with the
    layers holding just those. ``reach`` (F,) (``triangle_reach``), or a function giving it,
    lets triangles outside the picture be dropped before any of that when the picture shows a
    small part of the mesh (a head's crop on a body; it is asked for only then).
    """
    size = int(camera.size)
    if size < 8 or size > 4096:
        raise FaceError(f"camera size must be between 8 and 4096 pixels, got {size}")
    points = np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    # pixel u, v and depth in one product: the camera's rows scaled, v pointing down
    s, half = camera.scale, 0.5 * size
    axes = camera.rotation * np.array([[s], [-s], [1.0]])
    projected = ((points - camera.center) @ axes.T + np.array([half, half, 0.0])).astype(np.float32)
    u, v, depth_of = (np.ascontiguousarray(projected[:, k]) for k in range(3))
    ids, tri = np.arange(len(faces)), faces
    if reach is not None and len(faces) and ((u > 0) & (u < size) & (v > 0) & (v < size)).mean() < 0.5:
        # a triangle touching the picture has its first corner within its reach of the picture
        reach = reach() if callable(reach) else reach
        margin = np.asarray(reach, dtype=np.float32) * np.float32(camera.scale) + np.float32(1.0)
        u0, v0 = u[faces[:, 0]], v[faces[:, 0]]
        ids = np.flatnonzero((u0 > -margin) & (u0 < size + margin) & (v0 > -margin) & (v0 < size + margin))
        tri = np.take(faces, ids, axis=0)
    u0, u1, u2 = u[tri[:, 0]], u[tri[:, 1]], u[tri[:, 2]]
    v0, v1, v2 = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
    lo_x = np.maximum(np.floor(np.minimum(np.minimum(u0, u1), u2) - np.float32(0.5)).astype(np.int32) + 1, 0)
    lo_y = np.maximum(np.floor(np.minimum(np.minimum(v0, v1), v2) - np.float32(0.5)).astype(np.int32) + 1, 0)
    wx = np.minimum(np.floor(np.maximum(np.maximum(u0, u1), u2) - np.float32(0.5)).astype(np.int32), size - 1) - lo_x + 1
    wy = np.minimum(np.floor(np.maximum(np.maximum(v0, v1), v2) - np.float32(0.5)).astype(np.int32), size - 1) - lo_y + 1
    e0x, e0y, e1x, e1y = u1 - u0, v1 - v0, u2 - u0, v2 - v0
    area = e0x * e1y - e0y * e1x
    n_pixels = size * size
    live = np.flatnonzero((wx > 0) & (wy > 0) & (np.abs(area) > 1e-9))
    total = int((wx[live].astype(np.int64) * wy[live]).sum())
    if total > 40_000_000:
        raise FaceError(f"rasterising needs {total} pixel tests: the picture is too large for the mesh")
    with np.errstate(divide="ignore"):
        inv = np.float32(1.0) / area
    arrays = (lo_x, lo_y, u0, v0, e0x, e0y, e1x, e1y, inv, depth_of[tri[:, 0]], depth_of[tri[:, 1]],
              depth_of[tri[:, 2]])
    small = (wx[live] <= _SMALL) & (wy[live] <= _SMALL)
    shape = ((wx[live] - 1) * _SMALL + (wy[live] - 1)).astype(np.int8)  # one number per box shape
    grouped = live[small][np.argsort(shape[small], kind="stable")]  # radix sort: small integers
    bounds = np.r_[0, np.cumsum(np.bincount(shape[small], minlength=_SMALL * _SMALL))]
    parts = []
    for k in np.flatnonzero(np.diff(bounds)):
        parts.append(_hits_in_boxes(k // _SMALL + 1, k % _SMALL + 1, grouped[bounds[k]: bounds[k + 1]], *arrays))
    large = live[~small]
    if len(large):
        parts.append(_hits_expanded(large, wx, wy, *arrays))
    if parts:
        local, px, py, b0, b1, b2, z = (np.concatenate(column) for column in zip(*parts))
    else:
        local = px = py = np.zeros(0, dtype=np.int64)
        b0 = b1 = b2 = z = np.zeros(0, dtype=np.float32)
    pixel = py.astype(np.int64) * size + px
    order = _front_first(pixel, z)
    pixel, z = pixel[order], z[order]
    first = np.flatnonzero(np.r_[True, pixel[1:] != pixel[:-1]]) if len(pixel) else np.zeros(0, dtype=np.int64)
    if not layers:  # the z-buffer only: the front-most hit of each pixel
        order, pixel, z = order[first], pixel[first], z[first]
        first = np.arange(len(first))
    owner = ids[local[order]]
    bary = np.stack([b0[order], b1[order], b2[order]], axis=1)
    layer_start = np.zeros(n_pixels + 1, dtype=np.int64)
    np.cumsum(np.bincount(pixel, minlength=n_pixels), out=layer_start[1:])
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
        _shade(image, normal_dot, flat, bary[first], np.take(faces, owner[first], axis=0), normals, colors, camera)
    return Raster(camera, image.reshape(size, size, 3), triangle.reshape(size, size), depth.reshape(size, size),
                  normal_dot.reshape(size, size), layer_start, owner, z.astype(np.float64))


def _shade(image, normal_dot, flat, bary, corners, normals, colors, camera) -> None:
    """Fill the (S*S, 3) image and (S*S,) normal_dot at the (K,) flat pixels whose front hits
    have (K, 3) barycentric weights in triangles of (K, 3) corners: Lambert two-sided from a
    light near the camera, times the colours."""
    w = bary.astype(np.float64)
    n = _interpolate(w, normals, corners)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    view = camera.rotation[2]
    light = view + 0.35 * camera.rotation[1] - 0.2 * camera.rotation[0]
    light /= np.linalg.norm(light)
    shade = 0.25 + 0.75 * np.abs(n @ light)
    base = _interpolate(w, colors, corners) if colors is not None else np.full((len(w), 3), 0.8)
    image[flat] = np.clip(base * shade[:, None], 0.0, 1.0)
    normal_dot[flat] = np.abs(n @ view)


def _interpolate(weights: np.ndarray, values: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(K, D) the (K, 3) barycentric weights applied to (V, D) per-vertex values at (K, 3) corners
    (rows gathered by np.take: several times faster than indexing with an array)."""
    row = [np.take(values, corners[:, k], axis=0) for k in range(3)]
    return weights[:, 0:1] * row[0] + weights[:, 1:2] * row[1] + weights[:, 2:3] * row[2]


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
