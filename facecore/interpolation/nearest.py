"""Closest points on a triangle mesh's surface, vectorised (no loop over points or triangles).

Candidates come from a k-d tree of triangle centroids; each candidate's closest point is found
with Ericson's region tests (Real-Time Collision Detection, 5.1.5) for all pairs at once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._lazy import lazy_callable
from ..errors import FaceError

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
cKDTree = lazy_callable("scipy.spatial", "cKDTree")


@dataclass(frozen=True)
class SurfaceIndex:
    """A triangle mesh prepared for closest-point queries.

    points : (V, 3) float; faces : (F, 3) int; tree: k-d tree of the (F, 3) centroids;
    reach : (F,) the largest centroid-to-corner distance of each triangle (bounds the search).
    """

    points: np.ndarray
    faces: np.ndarray
    tree: cKDTree
    reach: float

    @classmethod
    def build(cls, points, faces) -> "SurfaceIndex":
        """The index of the triangles ``faces`` (F, 3) on ``points`` (V, 3); FaceError if empty."""
        points = np.asarray(points, dtype=np.float64)
        faces = np.asarray(faces, dtype=np.int64)
        if not len(faces):
            raise FaceError("the target surface has no triangles")
        corners = points[faces]
        centroid = corners.mean(axis=1)
        reach = float(np.sqrt(((corners - centroid[:, None]) ** 2).sum(axis=2)).max())
        return cls(points, faces, cKDTree(centroid), reach)

    def closest(self, query, k: int = 12) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """For each (N, 3) query point: the closest surface point (N, 3), its triangle (N,),
        barycentric coordinates (N, 3) and distance (N,), among the ``k`` triangles whose
        centroids are nearest (exact whenever the triangles are smaller than their spacing)."""
        query = np.asarray(query, dtype=np.float64)
        k = int(min(k, len(self.faces)))
        _, candidates = self.tree.query(query, k=k)
        candidates = candidates.reshape(len(query), k)
        corners = self.points[self.faces[candidates]]            # (N, k, 3, 3)
        point, bary = closest_on_triangles(query[:, None, :], corners[:, :, 0], corners[:, :, 1], corners[:, :, 2])
        d2 = ((point - query[:, None, :]) ** 2).sum(axis=2)
        best = np.argmin(d2, axis=1)
        rows = np.arange(len(query))
        return point[rows, best], candidates[rows, best], bary[rows, best], np.sqrt(d2[rows, best])


def closest_on_triangles(p, a, b, c) -> tuple[np.ndarray, np.ndarray]:
    """Closest point to ``p`` on triangles (a, b, c), broadcasting over leading axes (each (..., 3)).

    Returns the points (..., 3) and their barycentric coordinates (..., 3) (weights of a, b, c).
    """
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = (ab * ap).sum(-1), (ac * ap).sum(-1)
    bp = p - b
    d3, d4 = (ab * bp).sum(-1), (ac * bp).sum(-1)
    cp = p - c
    d5, d6 = (ab * cp).sum(-1), (ac * cp).sum(-1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    shape = np.broadcast_shapes(d1.shape, va.shape)
    u, v, w = np.zeros(shape), np.zeros(shape), np.zeros(shape)   # weights of a, b, c
    done = np.zeros(shape, dtype=bool)

    def take(mask, wu, wv, ww):
        nonlocal done
        mask = mask & ~done
        u[mask], v[mask], w[mask] = wu[mask] if np.ndim(wu) else wu, wv[mask] if np.ndim(wv) else wv, \
            ww[mask] if np.ndim(ww) else ww
        done |= mask

    with np.errstate(divide="ignore", invalid="ignore"):
        take((d1 <= 0) & (d2 <= 0), 1.0, 0.0, 0.0)                                   # vertex a
        take((d3 >= 0) & (d4 <= d3), 0.0, 1.0, 0.0)                                  # vertex b
        t_ab = d1 / (d1 - d3)
        take((vc <= 0) & (d1 >= 0) & (d3 <= 0), 1 - t_ab, t_ab, 0.0)                  # edge ab
        take((d6 >= 0) & (d5 <= d6), 0.0, 0.0, 1.0)                                  # vertex c
        t_ac = d2 / (d2 - d6)
        take((vb <= 0) & (d2 >= 0) & (d6 <= 0), 1 - t_ac, 0.0, t_ac)                  # edge ac
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        take((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), 0.0, 1 - t_bc, t_bc)   # edge bc
        total = va + vb + vc
        denom = np.where(np.abs(total) > 0, total, 1.0)
        take(np.ones(shape, dtype=bool), va / denom, vb / denom, vc / denom)          # inside the face
    bary = np.stack([u, v, w], axis=-1)
    point = bary[..., 0:1] * a + bary[..., 1:2] * b + bary[..., 2:3] * c
    return point, bary
