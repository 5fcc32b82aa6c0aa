"""Grids: every profile resampled into m points (design, grid generation, step 2).

Paper spacing: with l_max the longest profile, grid point j of each profile lies at arc length
j * l_max / (m - 1) from its start; a shorter profile repeats its last point X_q. Normalised
spacing puts each profile's m points evenly along its own length. Arc length across the gap
between two pieces (a hole) is not counted.
"""
from __future__ import annotations

import math

import numpy as np

from .._lazy import lazy_callable
from .. import _validate as v
from ..actor import Actor
from ..errors import FaceError, stop_if_cancelled
from ..regions import Region
from .profiles import Profile, profiles

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
cKDTree = lazy_callable("scipy.spatial", "cKDTree")

SPACINGS = ("paper", "normalized", "spanning")


class Grid:
    """An (n, m) grid of points: n profiles of m points each.

    points : (n, m, 3) float
    piece : (n, m) int, which piece of its profile each point lies on (holes lie between pieces)
    sources, source_weights : (n, m, 4) vertex indices and weights of the source mesh that
        each point interpolates (None for a grid made from bare points), used to carry colours
        and regions over.
    closed : (n,) bool, which profiles are closed loops (a head) rather than arcs (a mask)
    """

    def __init__(self, points, piece=None, sources=None, source_weights=None, colors=None,
                 region_weights=None, closed=None):
        pts = np.array(points, dtype=np.float64)
        if pts.ndim != 3 or pts.shape[2] != 3 or pts.shape[0] < 1 or pts.shape[1] < 2:
            raise FaceError(f"grid points must have shape (n, m, 3) with n >= 1 and m >= 2, got {pts.shape}")
        if not np.isfinite(pts).all():
            raise FaceError("grid points must be finite")
        self.points = pts
        self.piece = np.zeros(pts.shape[:2], dtype=np.int64) if piece is None else np.asarray(piece)
        self.sources = sources
        self.source_weights = source_weights
        self.colors = colors
        self.region_weights = dict(region_weights or {})
        self.closed = np.zeros(pts.shape[0], dtype=bool) if closed is None else np.asarray(closed, dtype=bool)

    @property
    def shape(self) -> tuple[int, int]:
        """(n, m): profiles by points per profile."""
        return self.points.shape[:2]

    def with_points(self, points) -> "Grid":
        """Same structure (holes, colours, regions), other points (an inbetween)."""
        return Grid(points, self.piece, self.sources, self.source_weights, self.colors, self.region_weights,
                    self.closed)

    def triangles(self, kind: str = "quad") -> np.ndarray:
        """(T, 3) triangles over the grid's (n*m) points, leaving holes and empty cells out.

        kind : "quad" splits each cell along the same diagonal; "tri" along the shorter one.
        """
        if kind not in ("quad", "tri"):
            raise FaceError(f"kind must be 'quad' or 'tri', got {kind!r}")
        n, m = self.shape
        i, j = np.meshgrid(np.arange(n - 1), np.arange(m - 1), indexing="ij")
        i, j = i.ravel(), j.ravel()
        a, b, c, d = i * m + j, (i + 1) * m + j, (i + 1) * m + j + 1, i * m + j + 1
        same_piece = (self.piece[i, j] == self.piece[i, j + 1]) & (self.piece[i + 1, j] == self.piece[i + 1, j + 1])
        same_piece &= (self.piece[i, j] >= 0) & (self.piece[i + 1, j] >= 0)   # -1: a point inside a hole
        flat = self.points.reshape(-1, 3)
        if kind == "tri":
            shorter = np.linalg.norm(flat[a] - flat[c], axis=1) <= np.linalg.norm(flat[b] - flat[d], axis=1)
        else:
            shorter = np.ones(len(a), dtype=bool)
        first = np.where(shorter[:, None], np.c_[a, b, c], np.c_[a, b, d])
        second = np.where(shorter[:, None], np.c_[a, c, d], np.c_[b, c, d])
        tris = np.vstack([first[same_piece], second[same_piece]])
        corners = flat[tris]
        area = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
        return tris[area > 1e-12 * max(float(np.ptp(flat, axis=0).max()) ** 2, 1e-300)]

    def to_actor(self, kind: str = "quad", name: str = "grid") -> Actor:
        """The grid as a surface: colours and regions carried over from the source face."""
        flat = self.points.reshape(-1, 3)
        colors = None if self.colors is None else np.clip(self.colors.reshape(-1, 3), 0, 1)
        regions = {}
        for region_name, weights in self.region_weights.items():
            dense = weights.reshape(-1)
            regions[region_name] = Region.from_weights(np.where(dense >= 0.5, 1.0, 0.0),
                                                       {"method": "region", "name": region_name})
        return Actor(flat, self.triangles(kind), colors, regions=regions, name=name)


def _lengths(cuts: list[Profile]) -> np.ndarray:
    """(n,) every profile's ``length``, bit for bit: the segments of all pieces in one pass,
    each piece's summed as numpy sums it (``_kernels.segment_sums``)."""
    from .. import _kernels   # numba: loaded with the first slicing, not with facecore
    pieces = [q for profile in cuts for q in profile.pieces]
    sizes = np.array([len(q) for q in pieces])
    seg = np.linalg.norm(np.diff(np.concatenate(pieces), axis=0), axis=1)   # the last of a piece runs to the next
    sums = _kernels.segment_sums(seg, np.cumsum(sizes) - sizes, sizes - 1).tolist()
    out, j = [], 0
    for profile in cuts:
        total = sum(sums[j:j + len(profile.pieces)])
        j += len(profile.pieces)
        if profile.closed:   # as np.linalg.norm of a vector: the square root of its dot product
            gap = profile.pieces[-1][-1] - profile.pieces[0][0]
            total += math.sqrt(gap @ gap)
        out.append(total)
    return np.array(out)


def _resample_all(cuts: list[Profile], targets: np.ndarray, span_holes: bool = False):
    """Points at arc lengths ``targets`` (n, m) along each of the n profiles, with sources.

    All profiles are laid end to end so one cumulative sum and one search serve them all.
    With ``span_holes`` the straight way across a hole counts as length too, and points that
    fall in it get piece -1 (no surface there).
    Returns points (n, m, 3), piece (n, m), sources (n, m, 4), weights (n, m, 4).
    """
    # every piece of every profile (and a closed profile's first point again, closing it) in one
    # list, concatenated once: per profile only lists are built
    parts_p, parts_e, parts_t, piece_of, counts, sizes = [], [], [], [], [], []
    for profile in cuts:
        pieces = list(profile.pieces)
        parts_p += pieces
        parts_e += profile.edges
        parts_t += profile.t
        piece_of += range(len(pieces))
        lengths = [len(q) for q in pieces]
        counts += lengths
        size = sum(lengths)
        if profile.closed:  # the closing segment back to the start
            parts_p.append(pieces[0][:1])
            parts_e.append(profile.edges[0][:1])
            parts_t.append(profile.t[0][:1])
            piece_of.append(0 if len(pieces) == 1 else len(pieces) - 1)
            counts.append(1)
            size += 1
        sizes.append(size)
    sizes = np.array(sizes)
    first = np.cumsum(sizes) - sizes
    pts, edges, t = np.concatenate(parts_p), np.concatenate(parts_e), np.concatenate(parts_t)
    piece = np.repeat(np.array(piece_of, dtype=np.int64), counts)
    owner = np.repeat(np.arange(len(cuts)), sizes)
    seg = np.r_[np.linalg.norm(np.diff(pts, axis=0), axis=1), 0.0]   # seg[k]: from point k to k + 1
    seg[np.r_[owner[1:] != owner[:-1], True]] = 0.0                  # no segment between profiles
    across = np.r_[piece[1:] != piece[:-1], False]                  # segments across a hole
    if not span_holes:
        seg[across] = 0.0                                            # a hole adds no arc length
    cum = np.cumsum(np.r_[0.0, seg[:-1]])
    cum -= np.repeat(cum[first], sizes)                              # arc length within each profile
    total = np.repeat(np.add.reduceat(seg, first) if len(seg) else seg, 1)
    n, m = targets.shape
    s_target = np.clip(targets, 0.0, total[:, None])
    # one search: profile i's lengths are shifted by i * (longest + 1) so the keys keep increasing
    shift = float(total.max()) + 1.0
    keys = cum + owner * shift
    k = np.searchsorted(keys, (s_target + np.arange(n)[:, None] * shift).ravel(), side="right") - 1
    lo_k = np.repeat(first, m)
    hi_k = np.repeat(first + np.maximum(sizes - 2, 0), m)
    k = np.clip(k, lo_k, hi_k)
    single = np.repeat(sizes == 1, m)
    k1 = np.where(single, k, k + 1)
    length = seg[k]
    s_flat = s_target.ravel()
    u = np.where(length > 0, (s_flat - cum[k]) / np.where(length > 0, length, 1.0), 0.0)
    u = np.where(single, 0.0, np.clip(u, 0.0, 1.0))
    points = pts[k] + u[:, None] * (pts[k1] - pts[k])
    sources = np.c_[edges[k], edges[k1]]
    weights = np.c_[(1 - u) * (1 - t[k]), (1 - u) * t[k], u * (1 - t[k1]), u * t[k1]]
    piece_at = np.where(u < 1.0, piece[k], piece[k1])
    if span_holes:   # strictly inside a hole's crossing: no surface
        piece_at = np.where(across[k] & (u > 0.0) & (u < 1.0), -1, piece_at)
    return points.reshape(n, m, 3), piece_at.reshape(n, m), sources.reshape(n, m, 4), weights.reshape(n, m, 4)


def default_start(actor) -> np.ndarray:
    """(3,) where the profiles start when none is given: behind the actor's right side, at mid
    height (the rings begin there, away from the face)."""
    lo, hi = actor.bounds()
    return np.array([lo[0], 0.5 * (lo[1] + hi[1]), lo[2]])


MAX_PROFILE_POINTS = 2000   # points per profile; with MAX_PLANES a grid stays under 50 MB


def generate_grid(actor, planes, m: int, start, threshold=None, spacing: str = "paper", region=None,
                  cancel=None) -> Grid:
    """Slice ``actor`` by ``planes`` and resample every profile into ``m`` points.

    spacing : "paper" (the design: m - 1 equal steps of the longest profile, holes not
        counted, short profiles repeat their last point), "normalized" (each profile's own
        length in m - 1 equal steps, holes not counted), or "spanning" (like normalized, but the
        straight way across a hole counts, so columns stay straight past the eyes; the points
        that fall in a hole get piece -1 and no triangle).

    Returns a Grid of shape (len(planes), m); colours and named regions of the actor are
    carried over barycentrically. See ``profiles`` for start, threshold, region and cancel.
    """
    m = v.whole_number(m, "m", 2, MAX_PROFILE_POINTS)
    if spacing not in SPACINGS:
        raise FaceError(f"spacing must be one of {', '.join(SPACINGS)}, got {spacing!r}")
    cuts = profiles(actor, planes, start, threshold, region, cancel)
    stop_if_cancelled(cancel, "the grid")
    lengths = _lengths(cuts)
    l_max = float(lengths.max())
    if spacing == "spanning":   # each profile's own length, holes included
        lengths = np.array([length + p.gap_length for length, p in zip(lengths.tolist(), cuts)])
    totals = np.full(len(cuts), l_max) if spacing == "paper" else lengths
    points, piece, sources, weights = _resample_all(cuts, totals[:, None] * np.arange(m)[None, :] / (m - 1),
                                                    span_holes=spacing == "spanning")
    colors = np.einsum("nmk,nmkc->nmc", weights, actor.shown_colors[sources])
    region_weights = {name: np.einsum("nmk,nmk->nm", weights, r.dense()[sources]) for name, r in actor.regions.items()}
    return Grid(points, piece, sources, weights, colors, region_weights, [p.closed for p in cuts])


def grid_error(actor, grid, samples: int = 3, region=None) -> dict:
    """How well a grid reproduces its source: distances from grid surface to the face and back.

    Both surfaces are sampled (vertices plus ``samples`` points inside each triangle) and each
    sample's distance to the nearest sample of the other surface is taken. Returns mean and
    max of each direction and their symmetric max (a Hausdorff-style figure), in the face's
    units: {"grid_to_face_mean", "grid_to_face_max", "face_to_grid_mean", "face_to_grid_max",
    "hausdorff"}. Only the part of the face that the grid's planes span is compared, and only
    the triangles inside ``region`` (Region or name) when it is given.
    """
    if not isinstance(actor, Actor) or not isinstance(grid, Grid):
        raise FaceError("grid_error needs an Actor and a Grid")
    samples = int(v.number(samples, "samples", 0, 20))
    surface = grid.to_actor()

    def sample(points, faces):
        if samples == 0 or not len(faces):
            return points
        rng = np.random.default_rng(0)
        bary = rng.dirichlet((1, 1, 1), size=(len(faces), samples))
        inner = np.einsum("fsk,fkc->fsc", bary, points[faces]).reshape(-1, 3)
        return np.vstack([points, inner])

    faces = np.asarray(actor.faces)
    if region is not None:
        region = actor.regions[region] if isinstance(region, str) else region
        faces = faces[region.mask()[faces].all(axis=1)]
        used = np.unique(faces)
        face_pts = sample(np.asarray(actor.points), faces)
        face_pts = np.vstack([face_pts[used], face_pts[len(actor.points):]])
    else:
        face_pts = sample(np.asarray(actor.points), faces)
    grid_pts = sample(surface.points, surface.faces)
    lo, hi = grid_pts.min(axis=0), grid_pts.max(axis=0)
    pad = 1e-9 * float(np.ptp(grid_pts, axis=0).max())
    spanned = np.all((face_pts >= lo - pad) & (face_pts <= hi + pad), axis=1)
    to_face = cKDTree(face_pts).query(grid_pts)[0]
    to_grid = cKDTree(grid_pts).query(face_pts[spanned])[0]
    return {"grid_to_face_mean": float(to_face.mean()), "grid_to_face_max": float(to_face.max()),
            "face_to_grid_mean": float(to_grid.mean()) if len(to_grid) else 0.0,
            "face_to_grid_max": float(to_grid.max()) if len(to_grid) else 0.0,
            "hausdorff": float(max(to_face.max(), to_grid.max() if len(to_grid) else 0.0))}


def half_and_half(actor: Actor, other: Actor, name: str | None = None) -> Actor:
    """The design's grid comparison as one actor: ``actor``'s triangles on its x <= 0 side (the
    actor's right, the picture's left) beside ``other``'s on its x >= 0 side (the grid surface
    ``Grid.to_actor`` gives, usually). A triangle that crosses x = 0 is dropped from both.
    The points are ``actor``'s (V, 3) then ``other``'s (W, 3); colours clipped to [0, 1]."""
    if not isinstance(actor, Actor) or not isinstance(other, Actor):
        raise FaceError("half_and_half needs two Actors")
    keep_a = (actor.points[actor.faces, 0] <= 0).all(axis=1)
    keep_b = (other.points[other.faces, 0] >= 0).all(axis=1)
    points = np.vstack([actor.points, other.points])
    faces = np.vstack([actor.faces[keep_a], other.faces[keep_b] + actor.n_vertices])
    colors = np.clip(np.vstack([actor.shown_colors, other.shown_colors]), 0, 1)
    return Actor(points, faces, colors, name=name or f"{actor.name}: original | grid")
