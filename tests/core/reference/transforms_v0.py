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

from . import rows_v0 as rows
from facecore import _validate as v
from facecore.errors import FaceError
from facecore.regions import Region

ACCELERATION_LIMIT = 10.0


def _check(points, region) -> np.ndarray:
    pts = v.points_array(points)
    if not isinstance(region, Region):
        raise FaceError(f"region must be a Region, got {type(region).__name__}")
    if region.n_vertices != len(pts):
        raise FaceError(f"region is over {region.n_vertices} vertices but points has {len(pts)}")
    return pts


def _selected(points: np.ndarray, region: Region) -> np.ndarray:
    """(K, 3) the selected points (the points themselves, not a copy, for a full selection)."""
    return points if region.is_full else np.take(points, region.indices, axis=0)


def _write(points: np.ndarray, region: Region, moved: np.ndarray) -> np.ndarray:
    """The new (V, 3) points with the selected rows replaced by ``moved`` (K, 3)."""
    if region.is_full:
        return moved
    out = points.copy()
    np.put(out.reshape(-1), region.flat_indices, moved)
    return out


def _move_by(selected: np.ndarray, scale: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """selected + scale[:, None] * vector, (K, 3), with one allocation."""
    moved = rows.outer(scale, vector)
    moved += selected
    return moved


def percentage_to_vertex(points, region, reference, percent) -> np.ndarray:
    """Move each selected vertex towards a reference: v' = v + percent * (R - v).

    points : (V, 3);  region : Region;  reference : vertex index or (3,) point R;
    percent : float, 0 = no move, 1 = onto R, negative = away from R.
    """
    pts = _check(points, region)
    target = v.vertex_or_point(reference, pts, "reference")
    percent = v.number(percent, "percent")
    selected = _selected(pts, region)
    if region.is_hard:  # v' = (1 - p) v + p R
        moved = selected * (1.0 - percent)
        rows.add_vector(moved, percent * target, out=moved)
    else:  # v' = (1 - w p) v + w p R
        amount = region.weights * percent
        moved = rows.scale_rows(selected, 1.0 - amount)
        moved += rows.outer(amount, target)
    return _write(pts, region, moved)


def guided_translation(points, region, a, b, percent) -> np.ndarray:
    """Translate the region along a guide from A to B: v' = v + percent * (B - A).

    a, b : vertex index or (3,) point;  percent : float, 0 moves nothing, 1 the whole A -> B.
    """
    pts = _check(points, region)
    pa = v.vertex_or_point(a, pts, "a")
    pb = v.vertex_or_point(b, pts, "b")
    percent = v.number(percent, "percent")
    step = percent * (pb - pa)
    selected = _selected(pts, region)
    if region.is_hard:
        return _write(pts, region, rows.add_vector(selected, step))
    return _write(pts, region, _move_by(selected, region.weights, step))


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
    amount = selected @ n
    amount -= o @ n
    amount *= factor - 1.0
    if not region.is_hard:
        amount *= region.weights
    return _write(pts, region, _move_by(selected, amount, n))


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
        c = (region.weights @ selected) / region.weights.sum()
    else:
        c = v.vertex_or_point(center, pts, "center")
    # |v - c|^2 = |v|^2 - 2 v.c + |c|^2 needs no (K, 3) temporary of v - c
    r2 = rows.squared_norms(selected)
    r2 -= 2.0 * (selected @ c)
    r2 += c @ c
    r = np.sqrt(np.maximum(r2, 0.0, out=r2), out=r2)
    r_max = float(r.max()) if r.size else 0.0
    if r_max > 0:
        r /= r_max
    else:
        r[:] = 0.0
    w = ease(r, acceleration)
    w *= -variation
    w += 1.0
    if not region.is_hard:
        w *= region.weights
    return _write(pts, region, _move_by(selected, w, t))


def rotation_matrix(rotation_vector) -> np.ndarray:
    """(3, 3) the rotation by |r| radians about the axis r / |r| (Rodrigues); r : (3,)."""
    r = v.vector3(rotation_vector, "rotation")
    angle = float(np.linalg.norm(r))
    if angle < 1e-15:
        return np.eye(3)
    k = r / angle
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * cross + (1.0 - np.cos(angle)) * cross @ cross


def rotation_vector(matrix) -> np.ndarray:
    """(3,) the rotation vector (axis times angle, radians) of a (3, 3) rotation matrix."""
    m = np.asarray(matrix, dtype=np.float64)
    angle = float(np.arccos(np.clip((np.trace(m) - 1.0) / 2.0, -1.0, 1.0)))
    if angle < 1e-12:
        return np.zeros(3)
    if np.pi - angle < 1e-6:  # half a turn: the axis is the eigenvector of eigenvalue 1
        w, vecs = np.linalg.eigh(0.5 * (m + m.T))
        return np.pi * vecs[:, np.argmax(w)]
    axis = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / (2.0 * np.sin(angle))
    return angle * axis


def similarity(points, region: Region, rotation, scale: float, translation) -> np.ndarray:
    """v' = v + w (s R v + t - v): a rotation (rotation vector ``rotation`` (3,), radians),
    uniform ``scale`` and ``translation`` (3,). On the whole mesh it brings an imported face
    into the project frame (``fc.normalize_face``) as one undoable, replayable step."""
    pts = _check(points, region)
    r = rotation_matrix(rotation)
    s = v.number(scale, "scale")
    if s <= 0:
        raise FaceError(f"scale must be positive, got {s}")
    t = v.vector3(translation, "translation")
    selected = _selected(pts, region)
    moved = s * selected @ r.T + t
    if not region.is_hard:
        moved = selected + region.weights[:, None] * (moved - selected)
    return _write(pts, region, moved)


TRANSFORMS = {
    "percentage_to_vertex": percentage_to_vertex,
    "guided_translation": guided_translation,
    "scale_to_plane": scale_to_plane,
    "variable_translation": variable_translation,
    "similarity": similarity,
}
