"""The four local transformations of the design (section "local transformations").

Each is a pure function ``f(points, region, ...) -> new_points``: (V, 3) in, a new (V, 3)
out; vertices outside the region never move, and a selected vertex's displacement is
multiplied by its region weight. The cost follows the selection: one output copy plus
work on the K selected vertices only (a full selection skips the gather and scatter).
Anchors (``reference``, ``a``, ``b``, ``origin``, ``center``) are a vertex index or a 3D point;
an index is read from the input points.
"""
from __future__ import annotations

import numpy as np

from . import _validate as v
from .errors import FaceError
from .regions import Region

ACCELERATION_LIMIT = 10.0


def _check(points, region) -> np.ndarray:
    pts = v.points_array(points)
    if not isinstance(region, Region):
        raise FaceError(f"region must be a Region, got {type(region).__name__}")
    if region.n_vertices != len(pts):
        raise FaceError(f"region is over {region.n_vertices} vertices but points has {len(pts)}")
    return pts


def _selected(points: np.ndarray, region: Region) -> np.ndarray:
    """(K, 3) the selected points (a view, not a copy, for a full selection)."""
    return points if region.is_full else points[region.indices]


def _displace(points: np.ndarray, region: Region, displacement: np.ndarray) -> np.ndarray:
    """points + weight * displacement on the region; displacement is (K, 3) or (3,), may be reused."""
    if not region.is_hard:
        displacement = displacement * region.weights[:, None]
    if region.is_full:
        return np.add(points, displacement)
    out = points.copy()
    if len(region):
        out[region.indices] += displacement
    return out


def percentage_to_vertex(points, region, reference, percent) -> np.ndarray:
    """Move each selected vertex towards a reference: v' = v + percent * (R - v).

    points : (V, 3);  region : Region;  reference : vertex index or (3,) point R;
    percent : float, 0 = no move, 1 = onto R, negative = away from R.
    """
    pts = _check(points, region)
    target = v.vertex_or_point(reference, pts, "reference")
    percent = v.number(percent, "percent")
    selected = _selected(pts, region)
    displacement = np.subtract(target, selected)
    displacement *= percent
    return _displace(pts, region, displacement)


def guided_translation(points, region, a, b, percent) -> np.ndarray:
    """Translate the region along a guide from A to B: v' = v + percent * (B - A).

    a, b : vertex index or (3,) point;  percent : float, 0 moves nothing, 1 the whole A -> B.
    """
    pts = _check(points, region)
    pa = v.vertex_or_point(a, pts, "a")
    pb = v.vertex_or_point(b, pts, "b")
    percent = v.number(percent, "percent")
    step = percent * (pb - pa)
    if region.is_hard:
        return _displace(pts, region, step)
    return _displace(pts, region, np.broadcast_to(step, (len(region), 3)))


def scale_to_plane(points, region, origin, normal, factor) -> np.ndarray:
    """Scale the region's distance to a plane: v' = v + (factor - 1) * d * n, d = (v - origin) . n.

    origin : vertex index or (3,) point on the plane;  normal : (3,) non-zero (normalised here);
    factor : 1 = identity, 0 = flatten onto the plane, 2 = twice as far, negative = mirror.
    """
    pts = _check(points, region)
    o = v.vertex_or_point(origin, pts, "origin")
    n = v.vector3(normal, "normal", nonzero=True)
    n = n / np.linalg.norm(n)
    factor = v.number(factor, "factor")
    selected = _selected(pts, region)
    distance = selected @ n
    distance -= o @ n
    distance *= factor - 1.0
    return _displace(pts, region, distance[:, None] * n)


def ease(r, acceleration: float) -> np.ndarray:
    """Monotone curve on [0, 1] with ease(0) = 0 and ease(1) = 1.

    acceleration a = 0: linear, ease(r) = r;
    a > 0: accelerating, ease(r) = r^(1 + a) (slow start near the centre);
    a < 0: decelerating, ease(r) = 1 - (1 - r)^(1 - a) (fast start).
    """
    r = np.asarray(r, dtype=np.float64)
    if acceleration > 0:
        return r ** (1.0 + acceleration)
    if acceleration < 0:
        return 1.0 - (1.0 - r) ** (1.0 - acceleration)
    return r


def variable_translation(points, region, translation, variation, acceleration=0.0, center=None) -> np.ndarray:
    """Translate with a falloff from a centre: v' = v + w * translation, w = 1 - variation * ease(r).

    r = |v - c| / r_max, c = the region's weighted centroid (or ``center``: vertex index or
    point) and r_max the largest such distance in the region (r = 0 when it is 0).
    translation : (3,);  variation : in [0, 1], 0 = rigid translation, 1 = the periphery stays;
    acceleration : in [-10, 10], see ``ease``.
    """
    pts = _check(points, region)
    t = v.vector3(translation, "translation")
    variation = v.number(variation, "variation", 0.0, 1.0)
    acceleration = v.number(acceleration, "acceleration", -ACCELERATION_LIMIT, ACCELERATION_LIMIT)
    selected = _selected(pts, region)
    if center is None:
        if len(region) == 0:
            return pts.copy()
        c = np.average(selected, axis=0, weights=region.weights)
    else:
        c = v.vertex_or_point(center, pts, "center")
    r = np.sqrt(np.einsum("ij,ij->i", selected - c, selected - c))
    r_max = float(r.max()) if r.size else 0.0
    r = r / r_max if r_max > 0 else np.zeros_like(r)
    w = 1.0 - variation * ease(r, acceleration)
    return _displace(pts, region, w[:, None] * t)


TRANSFORMS = {
    "percentage_to_vertex": percentage_to_vertex,
    "guided_translation": guided_translation,
    "scale_to_plane": scale_to_plane,
    "variable_translation": variable_translation,
}
