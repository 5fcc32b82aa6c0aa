"""Profiles: the polylines where planes cut a face (design, grid generation, step 1).

An edge (v1, v2) crosses plane (O, N) when d1 and d2 = (v - O).N have different signs; the
crossing point is I = v1 + t (v2 - v1) with t = d1 / (d1 - d2) (the design's printed ratio is
wrong; this is the correct one). A vertex exactly on the plane counts as being on its positive
side, so it yields exactly one point, never two or none. The crossing points are chained
through the mesh's triangles (each crossed triangle links its two crossed edges), not sorted
by angle, so concave profiles come out right. When a cut has a closed loop beside other
pieces, only the longest loop is kept: the others are inner parts (eye sockets, nostrils, a
mouth cavity) of a scanned head.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._lazy import lazy_module
from .. import _validate as v
from ..actor import Actor, derived
from ..errors import FaceError, stop_if_cancelled
from ..regions import Region
from .planes import Plane

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
sparse = lazy_module("scipy.sparse")
csgraph = lazy_module("scipy.sparse.csgraph")

CANCEL_BATCH = 6   # parallel planes sliced together between two checks of ``cancel``


@dataclass(frozen=True)
class Profile:
    """Where one plane cuts the face: ordered pieces, from the end nearest the start point.

    pieces : tuple of (k_i, 3) float arrays, the polylines in order along the profile
    edges : tuple of (k_i, 2) int arrays, the mesh edge each point lies on
    t : tuple of (k_i,) float arrays, the point's position along its edge
    closed : bool, whether a closing segment joins the last point to the first
    """

    plane: Plane
    pieces: tuple
    edges: tuple
    t: tuple
    closed: bool

    @property
    def points(self) -> np.ndarray:
        """(K, 3) every point, piece after piece."""
        return np.vstack(self.pieces) if self.pieces else np.zeros((0, 3))

    @property
    def gap_length(self) -> float:
        """The straight lengths across the holes between consecutive pieces."""
        return sum(float(np.linalg.norm(b[0] - a[-1])) for a, b in zip(self.pieces, self.pieces[1:]))

    @property
    def length(self) -> float:
        """Arc length, without the gaps between pieces (holes), with the closing segment."""
        total = sum(float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) for p in self.pieces)
        if self.closed and self.pieces:
            total += float(np.linalg.norm(self.pieces[-1][-1] - self.pieces[0][0]))
        return total


def _topology(actor: Actor, region: Region | None):
    """Edges (E, 2), each usable triangle's three edge ids (F', 3) and the triangles (F', 3),
    cached per actor."""
    key = ("profile_topology", None if region is None else region.indices.tobytes())

    def compute():
        faces = np.asarray(actor.faces)
        if region is not None:
            inside = region.mask()
            faces = faces[inside[faces].all(axis=1)]
        corners = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
        corners = np.sort(corners, axis=1)
        edges, inverse = np.unique(corners, axis=0, return_inverse=True)
        face_edges = inverse.reshape(3, -1).T  # columns: edges v0v1, v1v2, v2v0 (winding order)
        return edges, face_edges, faces

    return derived(actor, key, compute)


def _chains(n_nodes: int, links: np.ndarray) -> list[tuple[np.ndarray, bool]]:
    """Order the nodes of a graph of degree <= 2 into chains: [(nodes in order, is_cycle)]."""
    graph = sparse.csr_matrix((np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(n_nodes, n_nodes))
    graph = ((graph + graph.T) > 0).astype(np.int8)
    degree = np.asarray(graph.sum(axis=1)).ravel()
    count, label = csgraph.connected_components(graph, directed=False)
    chains = []
    order = np.argsort(label, kind="stable")
    bounds = np.searchsorted(label[order], np.arange(count + 1))
    for c in range(count):
        members = order[bounds[c]:bounds[c + 1]]
        ends = members[degree[members] == 1]
        first = int(ends[0]) if len(ends) else int(members[0])
        walk = csgraph.depth_first_order(graph, first, directed=False, return_predecessors=False)
        chains.append((walk, len(ends) == 0 and len(members) > 2))
    return chains


def _dedupe(points, edges, t):
    """Drop consecutive repeats (a vertex on the plane is reached through several edges)."""
    if len(points) < 2:
        return points, edges, t
    keep = np.r_[True, np.any(np.diff(points, axis=0) != 0, axis=1)]
    return points[keep], edges[keep], t[keep]


def _pieces_from(points, edge_pairs, t, links, n_nodes):
    """Chain crossing nodes (points on edges) into pieces: [(points, edges, t, is_cycle)]."""
    pieces = []
    for chain, cycle in _chains(n_nodes, links):
        pts, es, ts = _dedupe(points[chain], edge_pairs[chain], t[chain])
        if cycle and len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
            pts, es, ts = pts[:-1], es[:-1], ts[:-1]
        pieces.append((pts, es, ts, cycle))
    return pieces


def plane_pieces(actor: Actor, plane: Plane, region: Region | None = None) -> list[tuple]:
    """The unordered pieces where one plane cuts the mesh: [(points, edges, t, is_cycle)]."""
    edges, face_edges, _ = _topology(actor, region)
    p = actor.points
    d = plane.distances(p)
    positive = d >= 0
    crossed = positive[edges[:, 0]] != positive[edges[:, 1]]
    crossed_ids = np.flatnonzero(crossed)
    if not len(crossed_ids):
        return []
    node = np.full(len(edges), -1)
    node[crossed_ids] = np.arange(len(crossed_ids))
    hit = crossed[face_edges]
    tri = face_edges[hit.sum(axis=1) == 2]
    pick = np.argsort(~crossed[tri], axis=1, kind="stable")[:, :2]
    links = node[np.take_along_axis(tri, pick, axis=1)]
    e = edges[crossed_ids]
    d0, d1 = d[e[:, 0]], d[e[:, 1]]
    t = d0 / (d0 - d1)
    points = p[e[:, 0]] + t[:, None] * (p[e[:, 1]] - p[e[:, 0]])
    return _pieces_from(points, e, t, links, len(crossed_ids))


def _two_true_columns(crosses: np.ndarray) -> np.ndarray:
    """(K, 2) the two True columns, in order, of each row of a (K, 3) mask with two Trues."""
    missing = np.where(~crosses[:, 0], 0, np.where(~crosses[:, 1], 1, 2))
    return np.array([[1, 2], [0, 2], [0, 1]])[missing]


def _planes_at_or_below(offsets: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``np.searchsorted(offsets, x, side="right")`` for sorted ``offsets``: how many planes lie
    at or below each value. Evenly spaced planes (``parallel_planes``) are counted by arithmetic
    and one exact correction, several times faster than a binary search over large arrays."""
    n = len(offsets)
    if n < 3:
        return np.searchsorted(offsets, x, side="right")
    step = (offsets[-1] - offsets[0]) / (n - 1)
    if step <= 0 or not np.allclose(np.diff(offsets), step, rtol=1e-9, atol=0.0):
        return np.searchsorted(offsets, x, side="right")
    k = np.clip(np.floor((x - offsets[0]) / step).astype(np.int64) + 1, 0, n)
    # rounding can be one off exactly at a plane: compare with the offsets themselves
    k -= (k > 0) & (offsets[np.maximum(k - 1, 0)] > x)
    k += (k < n) & (offsets[np.minimum(k, n - 1)] <= x)
    return k


def _triangle_links(faces, face_edges, below, first, last, run, node_of):
    """Each crossed triangle's plane rank (L,) and its two crossed edges' nodes (L, 2), in
    numpy (for a mesh whose winding is not consistent; ``_kernels.link_crossings`` otherwise)."""
    # triangles: the planes strictly between their lowest and highest corner, two crossed edges each
    c0, c1, c2 = below[faces[:, 0]], below[faces[:, 1]], below[faces[:, 2]]
    tf = np.minimum(np.minimum(c0, c1), c2)
    tl = np.maximum(np.maximum(c0, c1), c2)
    tcount = tl - tf
    tri_of = np.repeat(np.arange(len(face_edges)), tcount)
    trank = np.arange(len(tri_of)) - np.repeat(np.cumsum(tcount) - tcount, tcount) + np.repeat(tf, tcount)
    fe = face_edges[tri_of]
    r = trank[:, None]
    crosses = (first[fe] <= r) & (r < last[fe])
    two = (crosses[:, 0].astype(np.int8) + crosses[:, 1] + crosses[:, 2]) == 2
    fe, trank, crosses, tri_of = fe[two], trank[two], crosses[two], tri_of[two]
    pick = _two_true_columns(crosses)
    pair_edges = np.take_along_axis(fe, pick, axis=1)
    node_ids = node_of[run[pair_edges] + (trank[:, None] - first[pair_edges])]
    return trank, node_ids


def parallel_pieces(actor: Actor, planes: list[Plane], region: Region | None = None) -> list[list[tuple]]:
    """``plane_pieces`` for many parallel planes at once: one projection of the vertices, and
    each edge and triangle visits only the planes between its lowest and highest vertex."""
    edges, face_edges, faces = _topology(actor, region)
    p = actor.points
    normal = np.asarray(planes[0].normal)
    offsets = np.array([np.asarray(pl.origin) @ normal for pl in planes])
    order = np.argsort(offsets, kind="stable")
    sorted_offsets = offsets[order]
    s = p @ normal
    # a vertex on a plane counts as positive (s >= o): an edge crosses plane o when lo < o <= hi,
    # that is when first <= o's rank < last, with first and last the numbers of planes at or
    # below its lower and its higher end. That count only grows with s, so an edge's (and a
    # triangle's) are the least and the most of its corners': counted once per vertex, not
    # four times per edge and triangle
    below = _planes_at_or_below(sorted_offsets, s)
    # the crossings (nodes, numbered by plane, then edge) and their links through the triangles,
    # each in one compiled pass over the edges and the triangles
    from .. import _kernels   # numba: loaded with the first slicing, not with facecore
    columns = derived(actor, "points_by_coordinate", lambda: np.ascontiguousarray(p.T))
    first, last, run, node_of, node_bounds, e, t, points = _kernels.cut_edges(edges, below, s, sorted_offsets,
                                                                              columns)
    n_nodes = len(t)
    succ, pred = np.empty(n_nodes, dtype=np.int64), np.empty(n_nodes, dtype=np.int64)
    chained = None
    if _kernels.link_crossings(faces, face_edges, below, first, last, run, node_of, s, sorted_offsets, succ, pred):
        chained = (np.empty(n_nodes, dtype=np.int64), np.empty(n_nodes, dtype=np.int64), np.empty(n_nodes, dtype=bool))
        _kernels.rank_chains(succ, pred, *chained)
    result = [None] * len(planes)
    if chained is not None:
        head, position, cycle = chained
        # every plane's chains in one order, by head (node ids: a plane's chains stay together)
        # and position along the chain, as np.lexsort((position, head)) but without sorting:
        # a node goes to its chain's start (chains laid out by head) plus its position
        length = np.bincount(head, minlength=len(head))
        ordered = np.empty(len(head), dtype=np.int64)
        ordered[(np.cumsum(length) - length)[head] + position] = np.arange(len(head))
        pts_all, e_all, t_all, h_all = points[ordered], e[ordered], t[ordered], head[ordered]
        new_chain = np.r_[True, h_all[1:] != h_all[:-1]]
        keep = new_chain | np.r_[True, np.any(pts_all[1:] != pts_all[:-1], axis=1)]  # drop repeats
        pts_all, e_all, t_all, h_all, new_chain = (pts_all[keep], e_all[keep], t_all[keep], h_all[keep],
                                                   new_chain[keep])
        starts = np.flatnonzero(new_chain)
        ends = np.r_[starts[1:], len(h_all)]
        plane_of_chain = np.searchsorted(node_bounds, h_all[starts], side="right") - 1
        pieces_by_plane = [[] for _ in planes]
        for c0, c1, k in zip(starts.tolist(), ends.tolist(), plane_of_chain.tolist()):
            pts, es, ts = pts_all[c0:c1], e_all[c0:c1], t_all[c0:c1]
            is_cycle = bool(cycle[h_all[c0]]) and c1 - c0 > 2
            if is_cycle and len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
                pts, es, ts = pts[:-1], es[:-1], ts[:-1]
            pieces_by_plane[k].append((pts, es, ts, is_cycle))
        for k in range(len(planes)):
            result[order[k]] = pieces_by_plane[k]
        return result
    # the mesh's winding is not consistent: chain each plane as an undirected graph
    trank, node_ids = _triangle_links(faces, face_edges, below, first, last, run, node_of)
    link_order = np.argsort(trank, kind="stable")
    trank, node_ids = trank[link_order], node_ids[link_order]
    link_bounds = np.searchsorted(trank, np.arange(len(planes) + 1))
    for k in range(len(planes)):
        a, b = node_bounds[k], node_bounds[k + 1]
        links = node_ids[link_bounds[k]:link_bounds[k + 1]] - a
        result[order[k]] = _pieces_from(points[a:b], e[a:b], t[a:b], links, b - a) if b > a else []
    return result


def _arrange_all(cuts: list[list[tuple]], normals: np.ndarray, start: np.ndarray) -> list[tuple[list[tuple], bool]]:
    """Order and orient the pieces of each plane's profile; returns [(pieces, is_ring)].

    cuts : one list of pieces (points, edges, t, is_cycle) per plane;  normals : (P, 3).
    Angles are measured about the plane's normal around the centroid of the cut, with angle 0
    towards the start point. A ring (a closed loop, or pieces that together go most of the way
    round, e.g. a head cut through its eye holes) runs counter-clockwise about the normal from
    its point nearest the start, so that neighbouring profiles run the same way. An arc (an
    open face mask) runs from its end nearest the start.

    Every plane's points are laid end to end, so that the centroids, angles, distances to the
    start and angle steps are a few calls over all of them; per plane remain its two in-plane
    axes and the projections on them.
    """
    from .. import _kernels
    pieces_flat = [q for pieces in cuts for q in pieces]
    sizes = np.array([len(q[0]) for q in pieces_flat])
    piece_start = np.cumsum(sizes) - sizes
    allpts = np.concatenate([q[0] for q in pieces_flat])
    plane_end = np.cumsum([len(pieces) for pieces in cuts])
    row_end = np.cumsum(sizes)[plane_end - 1]             # each plane's points end there
    centres = _kernels.segment_means(allpts, row_end)      # (P, 3), as cut.mean(axis=0)
    rel = allpts - np.repeat(centres, np.diff(row_end, prepend=0), axis=0)
    across, along = np.empty(len(allpts)), np.empty(len(allpts))
    a = 0
    for k, normal in enumerate(normals):
        b = int(row_end[k])
        centre = centres[k]
        u = (start - centre) - ((start - centre) @ normal) * normal
        if np.sqrt(u @ u) < 1e-12:
            u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 0.0, 1.0])
        u = u / np.sqrt(u @ u)
        w = np.array([normal[1] * u[2] - normal[2] * u[1], normal[2] * u[0] - normal[0] * u[2],
                      normal[0] * u[1] - normal[1] * u[0]])   # normal x u (np.cross costs more for one pair)
        # one product per plane: BLAS's rounding of a row depends on where the plane's rows begin
        across[a:b] = rel[a:b] @ w
        along[a:b] = rel[a:b] @ u
        a = b
    raw = np.arctan2(across, along)
    far = allpts - start
    distance = np.einsum("ij,ij->i", far, far)
    turned = (np.diff(raw) + np.pi) % (2 * np.pi) - np.pi   # turned[i]: the unwrapped step from point i to i + 1
    nearest = np.minimum.reduceat(distance, piece_start)
    # each piece's unwrapped turning, summed as np.cumsum does (the last angle is raw[a] plus it)
    turning = _kernels.segment_totals(turned, piece_start, sizes - 1)
    result = []
    first_piece = 0
    for k in range(len(cuts)):
        oriented, turn = [], 0.0
        for j in range(first_piece, int(plane_end[k])):
            pts, es, ts, cycle = pieces_flat[j]
            a, n = int(piece_start[j]), len(pts)
            d = distance[a:a + n]
            start_angle = end_angle = raw[a] + 0.0
            if n > 1:
                end_angle = raw[a] + turning[j]
                if end_angle < start_angle:
                    pts, es, ts, d = pts[::-1], es[::-1], ts[::-1], d[::-1]
                    start_angle, end_angle = end_angle, start_angle
                turn += end_angle - start_angle
            oriented.append((pts, es, ts, cycle, start_angle % (2 * np.pi), d, nearest[j]))
        first_piece = int(plane_end[k])
        ring = any(p[3] for p in oriented) or turn > 0.85 * 2 * np.pi
        oriented.sort(key=lambda p: p[4])
        ordered = [p[:4] for p in oriented]
        if ring:
            # start at the point nearest the start point, splitting its piece there
            m = int(np.argmin([p[6] for p in oriented]))
            pts, es, ts, cycle = ordered[m]
            q = int(np.argmin(oriented[m][5]))
            if cycle:
                turn_to = np.concatenate((np.arange(q, len(pts)), np.arange(q)))
                ordered[m] = (pts[turn_to], es[turn_to], ts[turn_to], cycle)
                ordered = ordered[m:] + ordered[:m]
            else:
                head, tail = (pts[q:], es[q:], ts[q:], False), (pts[:q], es[:q], ts[:q], False)
                ordered = [head] + ordered[m + 1:] + ordered[:m] + ([tail] if q > 0 else [])
        else:
            if oriented[-1][5][-1] < oriented[0][5][0]:   # the last end is nearer the start
                ordered = [(p[::-1], e[::-1], t[::-1], c) for p, e, t, c in ordered[::-1]]
        result.append((ordered, ring))
    return result


def profiles(actor, planes, start, threshold=None, region=None, cancel=None) -> list[Profile]:
    """One Profile per plane (design step 1).

    actor : Actor;  planes : list of Plane;  start : (3,) point or vertex index, the designer's
    start point A: each profile starts at its end nearest to it.
    threshold : when the first and last points are farther apart than this, the profile is
    open; closer, it is closed. None: closed exactly when the cut is one closed loop.
    region : Region or region name: slice only the triangles inside it (e.g. "skin", without
    the eyeballs).
    cancel : None, or a callable checked once a plane; True stops with ``Cancelled``.
    """
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    planes = list(planes) if not isinstance(planes, Plane) else [planes]
    if not planes:
        raise FaceError("planes is empty: give at least one Plane")
    for k, plane in enumerate(planes):
        if not isinstance(plane, Plane):
            raise FaceError(f"planes[{k}] must be a Plane, got {type(plane).__name__}")
    a = v.vertex_or_point(start, actor.points, "start")
    if threshold is not None:
        threshold = v.number(threshold, "threshold", 0.0)
    if isinstance(region, str):
        if region not in actor.regions:
            raise FaceError(f"actor {actor.name!r} has no region {region!r}")
        region = actor.regions[region]
    # the face's size, once per actor (np.ptp down the (V, 3) columns costs more than a plane's cut)
    extent = derived(actor, "bounding_diagonal", lambda: float(np.linalg.norm(np.ptp(actor.points, axis=0))))
    normals = np.array([pl.normal for pl in planes])
    if len(planes) > 1 and np.allclose(normals, normals[0], atol=1e-12):
        # all planes at once; in batches when the caller may cancel, so that it is asked often
        batch = len(planes) if cancel is None else CANCEL_BATCH
        all_pieces = []
        for first in range(0, len(planes), batch):
            stop_if_cancelled(cancel, "slicing the profiles")
            all_pieces += parallel_pieces(actor, planes[first:first + batch], region)
    else:
        all_pieces = []
        for pl in planes:
            stop_if_cancelled(cancel, "slicing the profiles")
            all_pieces.append(plane_pieces(actor, pl, region))
    kept = []
    for k, (plane, pieces) in enumerate(zip(planes, all_pieces)):
        stop_if_cancelled(cancel, "slicing the profiles")
        if not pieces:
            raise FaceError(f"plane {k} (origin {np.round(plane.origin, 3).tolist()}, normal "
                            f"{np.round(plane.normal, 3).tolist()}) misses the face")
        # the profile's nearest point is no farther than its first one: only when that is
        # beyond the face's size is the nearest looked for
        first = pieces[0][0][0] - a
        if math.sqrt(float(first @ first)) > extent and (nearest := min(
                float(np.linalg.norm(pts - a, axis=1).min()) for pts, _, _, _ in pieces)) > extent:
            raise FaceError(f"start point {a.tolist()} is far from profile {k}: {nearest:.3g} away, "
                            f"more than the face's size {extent:.3g}")
        cycles = [q for q in pieces if q[3]]
        if cycles and len(pieces) > 1:
            # a closed loop beside others: the others are inner parts (eye sockets, nostrils,
            # a mouth cavity) seen through holes; the face's own cut is the longest loop
            longest = max(cycles, key=lambda q: float(np.linalg.norm(np.diff(q[0], axis=0), axis=1).sum()))
            pieces = [q for q in pieces if not q[3] or q is longest]
        kept.append(pieces)
    result = []
    for plane, (ordered, ring) in zip(planes, _arrange_all(kept, normals, a)):
        if threshold is None:
            closed = ring
        else:
            closed = float(np.linalg.norm(ordered[-1][0][-1] - ordered[0][0][0])) <= threshold
        result.append(Profile(plane, tuple(o[0] for o in ordered), tuple(o[1] for o in ordered),
                              tuple(o[2] for o in ordered), bool(closed)))
    return result
