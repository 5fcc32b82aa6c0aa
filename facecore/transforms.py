"""The four local transformations of the design (section "local transformations").

Each is a pure function ``f(points, region, ...) -> new_points``: (V, 3) in, a new (V, 3)
out; vertices outside the region never move, and a selected vertex's displacement is
multiplied by its region weight. The cost follows the selection: one output copy plus
work on the K selected vertices only (a full selection skips the gather and scatter).
Anchors (``reference``, ``a``, ``b``, ``origin``, ``center``) are a vertex index or a 3D point;
an index is read from the input points.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from . import _rows as rows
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


# Rows per block, for the one transform still in numpy (``similarity``; the others are compiled
# row kernels, ``_kernels``): it reads, moves and writes one block of rows at a time, so the
# block of input, its output and the temporaries stay in the L2 cache. (numexpr, which fuses
# the passes, was measured too, 2.14 again for issue 17: it buffers strided columns and
# broadcasts a (V, 1) weight over (V, 3) rows slowly, so it is not a dependency.)
BLOCK = 16384
# Selected rows per gather, move and scatter for a part of the mesh (3 MB of rows: the moved
# rows stay in the L3 cache until they are scattered).
CHUNK = 131072


def _rewrite(points: np.ndarray, region: Region, move, gather: bool = True, passes: int = 3) -> np.ndarray:
    """The new (V, 3) points: the selected rows replaced by their moved values.

    ``move(rows, k0, k1, dest)`` writes into ``dest`` (k1 - k0, 3) the new values of the
    selected rows k0:k1 (in the region's order), given those rows of ``points`` (a view for a
    full selection, a gathered copy otherwise; None when ``gather`` is False). For a full
    selection ``dest`` is the output block itself, block by block (a ``move`` of one or two
    whole-array passes, ``passes`` < 3, runs at memory speed already and gets the whole array
    in one call). For a part of the mesh the output is one copy of the points, then the
    selected rows are gathered, moved and scattered ``CHUNK`` rows at a time: a numpy call
    costs microseconds, and per block of the mesh they came to more than the gather itself.
    """
    n = len(points)
    if region.is_full:
        out = np.empty((n, 3))
        block = BLOCK if passes >= 3 else max(n, 1)
        for a in range(0, n, block):
            move(points[a:a + block], a, min(a + block, n), out[a:a + block])
        return out
    out = np.array(points, dtype=np.float64, order="C", copy=True)
    idx = region.indices
    flat = region.flat_indices
    flat_out = out.reshape(-1)
    moved = np.empty((min(len(idx), CHUNK), 3))
    for k0 in range(0, len(idx), CHUNK):
        k1 = min(k0 + CHUNK, len(idx))
        rows_in = np.take(points, idx[k0:k1], axis=0) if gather else None
        dest = moved[:k1 - k0]
        move(rows_in, k0, k1, dest)
        # a flat fancy assignment runs several times faster than np.put or a row assignment
        flat_out[flat[3 * k0:3 * k1]] = dest.reshape(-1)
    return out


def _kernels():
    """The compiled row kernels (``_kernels``), imported on the first transform: numba takes
    a few tenths of a second to import, which facecore's own import does not pay."""
    from . import _kernels as kernels
    return kernels


def _vector(x) -> np.ndarray:
    """A (3,) float64 array of its own: the kernels are compiled for one array type (a view of
    read-only points would be another, and cost another compilation)."""
    return np.array(x, dtype=np.float64)


def _read_only(array: np.ndarray) -> np.ndarray:
    view = array.view()
    view.flags.writeable = False
    return view


def _source_and_output(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The (V, 3) rows a kernel reads, as a contiguous read-only view (so that every call has
    the same argument types), and the new (V, 3) array it writes in full."""
    return _read_only(np.ascontiguousarray(points, dtype=np.float64)), np.empty((len(points), 3))


def _gathered(points: np.ndarray, region: Region) -> np.ndarray:
    """(K, 3) the region's rows, in order."""
    out = np.empty((len(region), 3))
    _kernels().gather_rows(points, region.indices, out)
    return out


def _finish(bad: bool, out: np.ndarray) -> np.ndarray:
    if bad:   # numpy's errstate would have raised; _finite_checked names the transform
        raise FloatingPointError("a non-finite weight or coordinate")
    return out


def _compiled(kernel: str, points: np.ndarray, region: Region, *args) -> np.ndarray:
    """The new (V, 3) points from one of ``_kernels``' row kernels (its arguments after the
    region's rows, weights and flags: ``args``)."""
    src, out = _source_and_output(points)
    function = getattr(_kernels(), kernel)
    return _finish(function(src, region.indices, region.is_full, region.weights, region.is_hard, *args, out), out)


def weighted_centroid(points, region) -> np.ndarray:
    """The region's centroid weighted by its weights: c = sum_i w_i v_i / sum_i w_i, (3,) in the
    points' units. points : (V, 3); region : a Region over the V vertices, not empty."""
    pts = _check(points, region)
    if len(region) == 0:
        raise FaceError("the region is empty: it has no centroid")
    selected = pts if region.is_full else np.take(pts, region.indices, axis=0)
    return rows.weighted_sum(region.weights, selected) / region.weights.sum()


def percentage_to_vertex(points, region, reference, percent) -> np.ndarray:
    """Move each selected vertex towards a reference: v' = v + percent * (R - v).

    points : (V, 3);  region : Region;  reference : vertex index or (3,) point R;
    percent : float, 0 = no move, 1 = onto R, negative = away from R.
    """
    pts = _check(points, region)
    target = _vector(v.vertex_or_point(reference, pts, "reference"))
    percent = v.number(percent, "percent")
    return _compiled("percentage_rows", pts, region, percent, target, percent * target)


def guided_translation(points, region, a, b, percent) -> np.ndarray:
    """Translate the region along a guide from A to B: v' = v + percent * (B - A).

    a, b : vertex index or (3,) point;  percent : float, 0 moves nothing, 1 the whole A -> B.
    """
    pts = _check(points, region)
    pa = v.vertex_or_point(a, pts, "a")
    pb = v.vertex_or_point(b, pts, "b")
    percent = v.number(percent, "percent")
    return _compiled("translate_rows", pts, region, _vector(percent * (pb - pa)))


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
    return _compiled("plane_rows", pts, region, _vector(n), float(o @ n), factor)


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
    src, out = _source_and_output(pts)
    selected, gathered = src, False   # the rows the centroid and the largest distance read
    if center is None:
        if len(region) == 0:
            return np.array(src)
        if not region.is_full:   # the selected rows, in order: two passes read them
            selected, gathered = _read_only(_gathered(src, region)), True
        # a hard region's centroid is its mean, summed along rows of 64 points (the weighted
        # sum's matrix product makes one BLAS call per 4096 rows, a third slower)
        c = rows.mean_rows(selected) if region.is_hard else \
            rows.weighted_sum(region.weights, selected) / region.weights.sum()
    else:
        c = v.vertex_or_point(center, pts, "center")
    # r^2 = |v - c|^2 = s + |c|^2 with s = sum_j v_j (v_j - 2 c_j), computed from each row as
    # it is read; rounding is monotone, so the largest r^2 is the one of the largest s: a first
    # pass finds it, the second moves the rows
    twice = _vector(2.0 * c)
    cc = float(c @ c)
    t = _vector(t)
    kernels = _kernels()
    read = (selected, region.indices, region.is_full, gathered)
    r2_max = max(kernels.largest_centred_square(selected, region.indices, region.is_full or gathered, twice) + cc,
                 0.0) if len(region) else 0.0
    if not math.isfinite(r2_max):   # as numpy's overflow in the squares would have raised
        raise FloatingPointError("the distances overflow")
    weights = (region.weights, region.is_hard)
    if acceleration in (0.0, 1.0) or r2_max <= 0:   # one pass: no power to take
        root = acceleration == 0.0 and r2_max > 0
        scale = math.sqrt(r2_max) if root else (-variation / r2_max if r2_max > 0 else 0.0)
        if not math.isfinite(scale):
            raise FloatingPointError("the falloff's slope overflows")
        if region.is_full:
            kernels.falloff_rows(src, *weights, twice, cc, scale, root, variation, t, out)
        else:   # the weights, then the walk moves the rows by them
            moves = np.empty(len(region))
            kernels.falloff_weights(*read[:2], region.is_full or gathered, *weights, twice, cc, scale, root, variation,
                                    moves)
            kernels.translate_rows(src, region.indices, region.is_full, moves, False, t, out)
    else:   # the ease's power by numpy's vectorised one, between two passes
        bases = np.empty(len(region))
        rising = acceleration > 0
        kernels.eased_bases(*read, twice, cc, r2_max, math.sqrt(r2_max), rising, bases)
        np.power(bases, 0.5 * (1.0 + acceleration) if rising else 1.0 - acceleration, out=bases)
        kernels.eased_rows(src, region.indices, region.is_full, *weights, bases, not rising, variation, t, out)
    # the weights lie in [0, 1] and the squares did not overflow, so the rows moved by a
    # translation below 1e308 are finite; a larger one is checked
    if np.abs(t).max() >= 1e308 and not np.isfinite(out).all():
        raise FloatingPointError("the translation overflows")
    return out


def warm_up(cancelled=lambda: False) -> None:
    """Load every transform's compiled kernels now (from numba's cache, or compiling them: a few
    seconds the first time) by running each transform once on a 4-vertex mesh, for a part, a
    soft part and the whole of it, so that a user's first edit does not wait for them. The
    editor calls this in a background job once its face is shown; ``cancelled()`` is checked
    between the transforms (the editor closing stops it)."""
    points = np.eye(4, 3)
    for region in (Region([0, 1], 4), Region([0, 1], 4, weights=[0.5, 1.0]), Region(np.arange(4), 4)):
        calls = [lambda: percentage_to_vertex(points, region, 3, 0.5),
                 lambda: guided_translation(points, region, 2, 3, 0.5),
                 lambda: scale_to_plane(points, region, 3, (0.0, 0.0, 1.0), 1.5),
                 lambda: variable_translation(points, region, (1.0, 0.0, 0.0), 0.5, 0.5, center=3)]
        calls += [functools.partial(variable_translation, points, region, (1.0, 0.0, 0.0), 0.5, acceleration)
                  for acceleration in (0.0, 1.0, 0.5, -0.5)]   # the one-pass falloffs and the eased ones
        for call in calls:
            if cancelled():
                return
            call()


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
    weights = region.weights

    def move(selected, k0, k1, dest):
        moved = s * selected @ r.T + t
        if not region.is_hard:
            moved = selected + weights[k0:k1, None] * (moved - selected)
        dest[:] = moved

    return _rewrite(pts, region, move)


def _finite_checked(function):
    """Run a transform with numpy's overflow and invalid-operation flags raising: from finite
    points a non-finite result can only come through one of them, so the check costs no pass
    over the result; an actor never gets inf or NaN coordinates (v.finite_result's promise)."""
    @functools.wraps(function)
    def checked(*args, **kwargs):
        try:
            with np.errstate(over="raise", invalid="raise"):
                return function(*args, **kwargs)
        except FloatingPointError:
            raise FaceError(f"{function.__name__} gives non-finite coordinates (inf or NaN): "
                            "its parameters are too large") from None
    return checked


percentage_to_vertex = _finite_checked(percentage_to_vertex)
guided_translation = _finite_checked(guided_translation)
scale_to_plane = _finite_checked(scale_to_plane)
variable_translation = _finite_checked(variable_translation)
similarity = _finite_checked(similarity)

TRANSFORMS = {
    "percentage_to_vertex": percentage_to_vertex,
    "guided_translation": guided_translation,
    "scale_to_plane": scale_to_plane,
    "variable_translation": variable_translation,
    "similarity": similarity,
}
