"""Mesh connectivity and symmetry, as sparse matrices and index arrays (no loops over faces)."""
from __future__ import annotations

import numpy as np

from ._lazy import lazy_callable, lazy_module
from .actor import Actor, derived
from .errors import FaceError

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
sparse = lazy_module("scipy.sparse")
csgraph = lazy_module("scipy.sparse.csgraph")
cKDTree = lazy_callable("scipy.spatial", "cKDTree")


def edges(faces: np.ndarray) -> np.ndarray:
    """Unique undirected edges of a triangle mesh.

    faces : (F, 3) int  ->  (E, 2) int64 with edges[:, 0] < edges[:, 1], sorted
    """
    first = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2]])
    second = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0]])
    lo, hi = np.minimum(first, second), np.maximum(first, second)
    keep = lo != hi
    lo, hi = lo[keep], hi[keep]
    if not len(lo):
        return np.empty((0, 2), dtype=faces.dtype)
    # unique rows as unique int64 keys lo * n + hi, sorted, then kept where they change: the
    # same rows in the same (lexicographic) order as a row-wise np.sort and np.unique(axis=0),
    # which took 0.5-0.9 s on ICT (each inbetween actor's rig recomputes its edges); numpy
    # 2.4's np.unique of the keys alone still took 0.2 s, a plain sort 3 ms
    n = int(hi.max()) + 1
    keys = np.sort(lo.astype(np.int64) * n + hi)
    changes = np.empty(len(keys), dtype=bool)
    changes[0] = True
    np.not_equal(keys[1:], keys[:-1], out=changes[1:])
    keys = keys[changes]
    out = np.empty((len(keys), 2), dtype=faces.dtype)
    np.floor_divide(keys, n, out=out[:, 0], casting="unsafe")
    np.remainder(keys, n, out=out[:, 1], casting="unsafe")
    return out


def border_vertices(faces: np.ndarray, n_vertices: int) -> np.ndarray:
    """(V,) bool, True on the mesh's open borders (the ends of edges used by one triangle only).

    faces : (F, 3) int"""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    key = e[:, 0].astype(np.int64) * n_vertices + e[:, 1]
    unique, count = np.unique(key, return_counts=True)
    single = unique[count == 1]
    out = np.zeros(n_vertices, dtype=bool)
    out[single // n_vertices] = True
    out[single % n_vertices] = True
    return out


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


def ring_centroids(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(V, 3) mean position of each vertex's edge neighbours (the vertex itself when it has none)."""
    adj = adjacency(faces, len(points)).astype(np.float64)
    degree = np.asarray(adj.sum(axis=1)).ravel()
    ring = adj @ points
    return np.where(degree[:, None] > 0, ring / np.maximum(degree, 1)[:, None], points)


def mirror_map(points: np.ndarray, faces: np.ndarray | None = None, axis: int = 0, center: float = 0.0,
               tolerance: float | None = None) -> np.ndarray:
    """For each vertex, the vertex nearest to its mirror image across the plane ``x[axis] = center``.

    points : (V, 3) float; faces : (F, 3) int, optional  ->  (V,) int64, -1 where no vertex
    lies within ``tolerance`` of the mirror image (default: 5% of the mesh's extent, so an
    asymmetric scan still pairs up). With ``faces``, coincident vertices (the two lips of a
    closed mouth) are told apart by where their edge neighbours lie.
    """
    if axis not in (0, 1, 2):
        raise FaceError(f"axis must be 0, 1 or 2, got {axis!r}")
    points = np.asarray(points, dtype=np.float64)
    if tolerance is None:
        extent = float(np.ptp(points, axis=0).max()) if len(points) else 0.0
        tolerance = 0.05 * extent
    flip = np.ones(3)
    flip[axis] = -1.0
    reflected = points * flip
    reflected[:, axis] += 2.0 * center
    k = min(8 if faces is not None else 1, len(points))
    distance, nearest = cKDTree(points).query(reflected, k=k, distance_upper_bound=max(tolerance, 1e-12))
    if k == 1 or faces is None or not len(faces):
        distance, nearest = distance.reshape(-1, k)[:, 0], nearest.reshape(-1, k)[:, 0]
    else:
        # among the candidates tied for nearest, take the one whose neighbours mirror best
        found = np.isfinite(distance)
        tie = found & (distance <= distance[:, :1] + 1e-9 * (tolerance + 1.0))
        offset = ring_centroids(points, faces) - points
        candidate = np.where(found, nearest, 0)
        mismatch = np.linalg.norm(offset[candidate] - (offset * flip)[:, None, :], axis=2)
        best = np.argmin(np.where(tie, mismatch, np.inf), axis=1)
        rows = np.arange(len(points))
        distance, nearest = distance[rows, best], candidate[rows, best]
    return np.where(np.isfinite(distance), nearest, -1).astype(np.int64)


def face_incidence(faces: np.ndarray, n_vertices: int) -> sparse.csr_matrix:
    """(V, F) sparse matrix with a 1 where vertex v is a corner of triangle f."""
    rows = faces.reshape(-1)
    cols = np.repeat(np.arange(len(faces)), 3)
    return sparse.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n_vertices, len(faces)))


def vertex_normals(points: np.ndarray, faces: np.ndarray, incidence: sparse.csr_matrix | None = None,
                   out: np.ndarray | None = None) -> np.ndarray:
    """Area-weighted unit vertex normals, (V, 3), via the sparse incidence matrix (no loops).

    Pass ``incidence = face_incidence(faces, V)`` to reuse it across calls (it depends on the
    topology only), and ``out`` (V, 3) float64 to write into (a renderer's normal array).
    Isolated vertices get the normal (0, 0, 1). Products and norms go column by column: numpy
    loops of length 3 and BLAS products with an inner dimension of 3 are several times slower.
    """
    points = np.asarray(points)  # in its own dtype, as before (float32 rows give float32 cross products)
    if incidence is None:
        incidence = face_incidence(faces, len(points))
    corners = np.ascontiguousarray(np.asarray(faces).T)  # a gather by a strided index is 3x slower
    a = np.take(points, corners[0], axis=0)
    u = np.take(points, corners[1], axis=0)
    u -= a
    w = np.take(points, corners[2], axis=0)
    w -= a
    face_normal = a  # reused: the cross product u x w, as np.cross computes it
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        np.multiply(u[:, j], w[:, k], out=face_normal[:, i])
        face_normal[:, i] -= u[:, k] * w[:, j]
    normal = incidence @ face_normal  # length = twice the area: area weighting for free
    length = normal[:, 0] * normal[:, 0]
    length += normal[:, 1] * normal[:, 1]
    length += normal[:, 2] * normal[:, 2]
    np.sqrt(length, out=length)
    empty = length == 0
    length[empty] = 1.0
    out = normal if out is None else out
    for i in range(3):
        np.divide(normal[:, i], length, out=out[:, i])
    out[empty] = (0.0, 0.0, 1.0)
    return out


# -- per-actor caches: these accessors own the keys, so no two modules spell one differently --
def actor_adjacency(actor: Actor) -> sparse.csr_matrix:
    """(V, V) boolean vertex adjacency of the actor's mesh (cached per actor)."""
    return derived(actor, "adjacency", lambda: adjacency(actor.faces, actor.n_vertices))


def actor_edge_graph(actor: Actor) -> sparse.csr_matrix:
    """(V, V) edge lengths of the actor's mesh in its unit, for geodesic distances (cached)."""
    return derived(actor, "edge_graph", lambda: edge_graph(actor.points, actor.faces))


def actor_components(actor: Actor) -> np.ndarray:
    """(V,) int the connected part of the mesh each vertex belongs to (cached)."""
    return derived(actor, "components", lambda: csgraph.connected_components(
        actor_adjacency(actor), directed=False)[1])


def actor_mirror_map(actor: Actor) -> np.ndarray:
    """(V,) the mirror partner of each vertex across x = 0, -1 if none (cached; see ``mirror_map``)."""
    return derived(actor, "mirror_map", lambda: mirror_map(actor.points, actor.faces))


def actor_kdtree(actor: Actor) -> cKDTree:
    """A k-d tree of the actor's points, for nearest-vertex queries (cached)."""
    return derived(actor, "kdtree", lambda: cKDTree(actor.points))
