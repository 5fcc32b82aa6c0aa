"""A scanned head's mouth as its mesh has it: the lips, their insides, the mouth's bag.

The Lee Perry-Smith scan looks like a closed mouth, but its mesh is open between the lips:
each lip rolls back into the mouth (the upper lip's inner wall lies 0.1-0.3 mm from the lower
one's over the first 4 mm behind the lips' meeting line, and along the midline one is 36 mm
from the other over the mesh, round a mouth corner), and behind them hang two separate
sheets, the mouth's bag, 60 mm deep. Read as a sealed mouth, its lip landmarks were guessed
on the wrong lip and the bag was painted skin: the rig tore the chin in MBP and an open
mouth showed the bag stretched pink between the lips.

``lip_margin_vertices`` finds each lip's margin on the midline from the lips' own sides of
the mesh, ``close_slit`` shuts the hair's breadth between the lips' inner walls, ``mouth_parts`` the separate parts behind the lips, ``front_depth`` the skin in
front of a point (what the teeth are tucked behind). Vectorised.
"""
from __future__ import annotations

import numpy as np

from .errors import FaceError


def lip_margin_vertices(points: np.ndarray, graph, upper_seed: int, lower_seed: int, mouth: np.ndarray,
                        reach: float) -> tuple[int, int]:
    """(upper, lower): the vertex numbers of the two lips' margins on the midline, each the
    lowest (upper lip) or highest (lower lip) vertex of its own lip near ``mouth`` (3,), its
    lip told by the mesh (nearer, along it, ``upper_seed`` or ``lower_seed``: vertices of each
    lip's outer surface, the Face Mesh points 0 and 17).

    points (V, 3) mm; graph (V, V) sparse edge lengths; reach mm, the mouth's half height
    searched. Along a lip's inner wall the wall runs level for some millimetres before it
    turns into the mouth: of the vertices within 0.3 mm of the lowest (highest) the front-most
    is the margin, where the lips meet."""
    from scipy.sparse.csgraph import dijkstra

    p = np.asarray(points, dtype=np.float64)
    near = np.flatnonzero((np.abs(p[:, 0] - mouth[0]) < 1.0) & (np.abs(p[:, 1] - mouth[1]) < reach)
                          & (np.abs(p[:, 2] - mouth[2]) < 2 * reach))
    if not len(near):
        raise FaceError(f"no vertex on the midline near the mouth at {np.round(mouth, 1)}")
    d = dijkstra(graph, indices=[upper_seed, lower_seed], limit=8 * reach)
    out = []
    for side, sign in ((d[0] < d[1], -1.0), (d[1] < d[0], 1.0)):
        own = near[side[near]]
        if not len(own):
            raise FaceError("a lip has no vertex on the midline by the mouth: the seeds are not on the lips")
        extreme = own[np.abs(p[own, 1] - (sign * p[own, 1]).max() * sign) < 0.3]
        out.append(int(extreme[np.argmax(p[extreme, 2])]))
    return out[0], out[1]


def close_slit(points: np.ndarray, upper: np.ndarray, lower: np.ndarray, gap: float,
               overlap: float = 0.05, reach: float = 1.5) -> np.ndarray:
    """(V, 3) the points with the slit between two lips' inner walls shut: each vertex of
    ``upper`` (K,) less than ``gap`` mm above the ``lower`` (L,) wall (its height there: the
    mean y of the lower wall's 3 vertices nearest in x and z, within ``reach`` mm) moves down
    to ``overlap`` mm past the middle between them (in y only), and each of ``lower`` likewise
    up, so that the walls cross and no line of sight passes between them. Lee's walls stand
    0.1-0.8 mm apart for 4 mm behind the lips' meeting line, and the front teeth showed
    through as white specks between his shut lips."""
    from scipy.spatial import cKDTree

    p0 = np.asarray(points, dtype=np.float64)
    p = p0.copy()
    for own, other, sign in ((upper, lower, -1.0), (lower, upper, 1.0)):
        d, k = cKDTree(p0[other][:, [0, 2]]).query(p0[own][:, [0, 2]], k=3)
        y = p0[own, 1]
        there = p0[other, 1][k].mean(axis=1)
        near = (d.max(axis=1) < reach) & (sign * (there - y) >= 0) & (np.abs(there - y) < gap)
        target = 0.5 * (y + there) + sign * overlap
        # only ever towards the other lip
        p[own[near], 1] = (np.minimum(y, target) if sign < 0 else np.maximum(y, target))[near]
    return p


def mouth_parts(points: np.ndarray, labels: np.ndarray, skin: int, box_lo: np.ndarray, box_hi: np.ndarray,
                front: float) -> np.ndarray:
    """(K,) the vertices of the separate parts (``labels`` (V,) int, ``skin`` the skin's label)
    lying wholly in the box [box_lo, box_hi] (3,) and behind ``front`` (mm, z): a scan's mouth
    bag, between the cheeks, under the nose, above the chin, behind the lips."""
    p = np.asarray(points)
    n = int(labels.max()) + 1
    lo = np.full((n, 3), np.inf)
    hi = np.full((n, 3), -np.inf)
    np.minimum.at(lo, labels, p)
    np.maximum.at(hi, labels, p)
    inside = (lo >= box_lo).all(axis=1) & (hi <= box_hi).all(axis=1) & (hi[:, 2] < front)
    inside[skin] = False
    return np.flatnonzero(inside[labels])


def front_depth(points: np.ndarray, faces: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """(Q,) z of the front-most point of the surface (points (V, 3), faces (F, 3)) on the line
    along Z through each query (Q, 3), -inf where it meets none: the skin a ray from the query
    towards +Z leaves the head through, or the skin the query pokes out of. A (Q, T)
    barycentric test over the T triangles in the queries' box (a few thousand: the mouth's),
    256 queries at a time."""
    p = np.asarray(points, dtype=np.float64)
    q = np.asarray(queries, dtype=np.float64)
    if len(q) > 256:
        return np.concatenate([front_depth(p, faces, q[k:k + 256]) for k in range(0, len(q), 256)])
    t = p[np.asarray(faces)]
    lo, hi = q[:, :2].min(axis=0), q[:, :2].max(axis=0)
    box = ((t[:, :, :2].max(axis=1) >= lo) & (t[:, :, :2].min(axis=1) <= hi)).all(axis=1)
    t = t[box]
    a, b, c = t[:, 0], t[:, 1], t[:, 2]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    ok = np.abs(det) > 1e-12
    a, b, c, det = a[ok], b[ok], c[ok], det[ok]
    dx, dy = q[:, None, 0] - a[None, :, 0], q[:, None, 1] - a[None, :, 1]
    w1 = (dx * (c[:, 1] - a[:, 1]) - dy * (c[:, 0] - a[:, 0])) / det
    w2 = (dy * (b[:, 0] - a[:, 0]) - dx * (b[:, 1] - a[:, 1])) / det
    inside = (w1 >= 0) & (w2 >= 0) & (w1 + w2 <= 1)
    z = a[:, 2] + w1 * (b[:, 2] - a[:, 2]) + w2 * (c[:, 2] - a[:, 2])
    return np.where(inside, z, -np.inf).max(axis=1, initial=-np.inf)
