"""Vertex normals of one mesh frame after frame (the offscreen renderer's, the editor's view):
``topology.vertex_normals`` in one compiled pass over the faces and one over the vertices.

``MeshNormals(faces, n_vertices).into(points, out)`` computes what ``vertex_normals(points,
faces, face_incidence(faces, V), out=out)`` computes, bit for bit: each face's normal (the cross
product (b - a) x (c - a) as numpy's columns compute it), added to its corners' sums in the
order of the faces (the order in which the incidence matrix's product added them: its rows'
entries sorted by face, a corner named twice in one face counted as one entry of weight 2),
then each sum divided by its length, (0, 0, 1) where the length is 0. numpy needed three
gathers, a (F, 3) temporary and a sparse product: five times the time on a 100k-vertex face.

The kernel is compiled for one type of each argument: C-contiguous, writable float64 points,
sums and normals (V, 3) and int64 faces (F, 3). ``MeshNormals`` keeps its faces and sums so;
``into`` takes the points and the normals as they are when they are so (a renderer's own VTK
arrays: ``np.asarray`` of their numpy views) and converts them once otherwise. Importing this
module does not load numba: the kernel is imported on the first ``into``, or by ``warm_up``
(the editor's background warm-up).
"""
from __future__ import annotations

import numpy as np

from ._lazy import lazy_module
from .errors import FaceError

kernel = lazy_module("facecore._normals_kernel")


def _kernel_ready(a: np.ndarray, dtype) -> bool:
    """Whether ``a`` is of the one type the kernel is compiled for (no conversion needed)."""
    return (type(a) is np.ndarray and a.dtype == dtype and a.ndim == 2 and a.flags.c_contiguous
            and a.flags.writeable and a.flags.aligned)


class MeshNormals:
    """Area-weighted unit vertex normals of the mesh ``faces`` (F, 3) int over ``n_vertices``
    vertices, for one set of points after another (module docstring)."""

    def __init__(self, faces, n_vertices: int):
        faces = np.array(faces, dtype=np.int64, order="C")   # a copy of its own: writable, int64
        if faces.ndim != 2 or faces.shape[1] != 3:
            raise FaceError(f"faces must have shape (F, 3), got {faces.shape}")
        if len(faces) and (faces.min() < 0 or faces.max() >= n_vertices):
            raise FaceError(f"faces name vertices outside 0..{n_vertices - 1}")
        self.faces, self.n_vertices = faces, int(n_vertices)
        self._sums = np.empty((self.n_vertices, 3))

    def into(self, points, out: np.ndarray | None = None) -> np.ndarray:
        """(V, 3) float64 unit normals of ``points`` (V, 3), written into ``out`` when given
        (a float64 (V, 3) array, e.g. a VTK array's numpy view) and returned."""
        shape = (self.n_vertices, 3)
        points = np.asarray(points)
        if points.shape != shape:
            raise FaceError(f"points must have shape {shape}, got {points.shape}")
        if not _kernel_ready(points, np.float64):
            points = np.array(points, dtype=np.float64, order="C")
        if out is None:
            out = np.empty(shape)
        target = np.asarray(out)
        if target.shape != shape:
            raise FaceError(f"out must have shape {shape}, got {target.shape}")
        direct = _kernel_ready(target, np.float64)
        result = target if direct else np.empty(shape)
        kernel.vertex_normals(points, self.faces, self._sums, result)
        if not direct:
            target[...] = result
        return out


def warm_up() -> None:
    """Load the kernel now (from numba's cache, or compiling it: seconds the first time) with
    the one type of its arguments, on a single triangle."""
    MeshNormals(np.array([[0, 1, 2]]), 3).into(np.eye(3))
