"""Mesh connectivity and symmetry, as sparse matrices and index arrays (no loops over faces)."""
from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.spatial import cKDTree

from .errors import FaceError


def edges(faces: np.ndarray) -> np.ndarray:
    """Unique undirected edges of a triangle mesh.

    faces : (F, 3) int  ->  (E, 2) int64 with edges[:, 0] < edges[:, 1], sorted
    """
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    e = np.sort(e, axis=1)
    e = e[e[:, 0] != e[:, 1]]
    return np.unique(e, axis=0)


def adjacency(faces: np.ndarray, n_vertices: int) -> sparse.csr_matrix:
    """(V, V) boolean vertex adjacency of the mesh's edges."""
    e = edges(faces)
    data = np.ones(2 * len(e), dtype=bool)
    rows = np.concatenate([e[:, 0], e[:, 1]])
    cols = np.concatenate([e[:, 1], e[:, 0]])
    return sparse.csr_matrix((data, (rows, cols)), shape=(n_vertices, n_vertices))


def edge_graph(points: np.ndarray, faces: np.ndarray) -> sparse.csr_matrix:
    """(V, V) symmetric sparse matrix of edge lengths, for geodesic (Dijkstra) distances."""
    e = edges(faces)
    length = np.linalg.norm(points[e[:, 0]] - points[e[:, 1]], axis=1)
    length = np.maximum(length, 1e-12)  # a zero weight would read as "no edge"
    n = len(points)
    graph = sparse.csr_matrix((length, (e[:, 0], e[:, 1])), shape=(n, n))
    return graph + graph.T


def mirror_map(points: np.ndarray, axis: int = 0, center: float = 0.0, tolerance: float | None = None) -> np.ndarray:
    """For each vertex, the vertex nearest to its mirror image across the plane ``x[axis] = center``.

    points : (V, 3) float  ->  (V,) int64, -1 where no vertex lies within ``tolerance`` of the
    mirror image (default: 5% of the mesh's extent, so an asymmetric scan still pairs up).
    """
    if axis not in (0, 1, 2):
        raise FaceError(f"axis must be 0, 1 or 2, got {axis!r}")
    reflected = np.array(points, dtype=np.float64, copy=True)
    reflected[:, axis] = 2.0 * center - reflected[:, axis]
    if tolerance is None:
        extent = float(np.ptp(points, axis=0).max()) if len(points) else 0.0
        tolerance = 0.05 * extent
    distance, nearest = cKDTree(points).query(reflected, distance_upper_bound=max(tolerance, 1e-12))
    return np.where(np.isfinite(distance), nearest, -1).astype(np.int64)
