"""The ways of selecting a region of a face (design, section "selection of regions").

Every function takes an Actor and returns a Region whose ``source`` records the call, so
that ``evaluate_selection(other_actor, region.source)`` repeats the same selection on
another face (used when a recipe of edits is applied to a face of another topology).
"""
from __future__ import annotations

import re

import numpy as np

from ._lazy import lazy_callable, lazy_module
from . import _rows as rows
from . import _validate as v
from .actor import Actor
from .easing import smoothstep
from .errors import FaceError
from .interpolation.bands import face_bands
from .regions import SET_OPERATIONS, Region
from .topology import (
    actor_adjacency,
    actor_components,
    actor_edge_graph,
    actor_mirror_map,
)

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
csgraph = lazy_module("scipy.sparse.csgraph")
cKDTree = lazy_callable("scipy.spatial", "cKDTree")

# Blender's proportional-editing curves (and Maya's soft-selection presets), in Blender's order
FALLOFFS = ("smooth", "sphere", "root", "linear", "sharp", "constant")


def _actor(actor) -> Actor:
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    return actor


def sorted_unique(values) -> np.ndarray:
    """Sorted unique int64 values (a sort and a mask: numpy's hash-based unique is slower here)."""
    values = np.sort(np.asarray(values, dtype=np.int64).reshape(-1))
    return values[np.r_[True, values[1:] != values[:-1]]] if values.size else values


def resolve_anchor(actor: Actor, value, name: str):
    """A landmark name becomes its vertex index; vertex indices and points pass through."""
    if isinstance(value, str):
        if value not in actor.landmarks:
            known = ", ".join(sorted(actor.landmarks)) or "none"
            raise FaceError(f"{name}: actor {actor.name!r} has no landmark {value!r} (it has: {known})")
        return int(actor.landmarks[value])
    return value


def parse_anchor(text: str, actor: Actor):
    """Anchor text: a vertex number ('120'), a landmark name ('nose_tip') or a point ('1.5,0,-2')."""
    text = text.strip()
    if text.lstrip("-").isdigit():
        return int(text)
    if text in actor.landmarks:
        return int(actor.landmarks[text])
    parts = text.split(",")
    if len(parts) == 3:
        try:
            return [float(p) for p in parts]
        except ValueError:
            pass
    raise FaceError(f"cannot read anchor {text!r}: give a vertex number, a landmark name "
                    f"or a point x,y,z")


def _anchor_json(value):
    """A vertex index stays an int; a point becomes a list, for the JSON source record."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return int(value)
    return np.asarray(value, dtype=float).reshape(-1).tolist()


# 1. vertex numbers -----------------------------------------------------------------------
_RANGE = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+)\s*)?$")


def parse_vertex_spec(spec, n_vertices: int) -> np.ndarray:
    """Vertex numbers from ``"0-9,15,20-22"`` or an iterable of ints -> sorted unique (K,) int64."""
    if isinstance(spec, str):
        parts = [p for p in spec.split(",") if p.strip()]
        if not parts:
            raise FaceError(f"vertex spec {spec!r} names no vertices")
        chunks = []
        for part in parts:
            match = _RANGE.match(part)
            if not match:
                raise FaceError(f"vertex spec {spec!r}: cannot read {part.strip()!r} "
                                "(use numbers and ranges like '0-9,15')")
            lo = int(match.group(1))
            hi = int(match.group(2)) if match.group(2) is not None else lo
            if hi < lo:
                raise FaceError(f"vertex spec {spec!r}: range {lo}-{hi} runs backwards")
            if hi >= n_vertices:   # before np.arange: "0-99999999999" must not allocate 800 GB
                raise FaceError(f"vertex {max(lo, n_vertices)} does not exist: the mesh has {n_vertices} vertices (0-{n_vertices - 1})")
            chunks.append(np.arange(lo, hi + 1))
        indices = np.concatenate(chunks)
    else:
        try:
            indices = np.asarray(list(spec) if not isinstance(spec, np.ndarray) else spec)
        except TypeError as exc:
            raise FaceError(f"vertex spec must be a string like '0-9,15' or a list of ints, got {spec!r}") from exc
        if indices.size == 0:
            indices = np.zeros(0, dtype=np.int64)
        if indices.dtype.kind not in "iu" or indices.ndim != 1:
            raise FaceError(f"vertex numbers must be whole numbers, got {indices.tolist()[:5]!r}")
    bad = indices[(indices < 0) | (indices >= n_vertices)]
    if bad.size:
        raise FaceError(f"vertex {int(bad[0])} does not exist: the mesh has {n_vertices} vertices (0-{n_vertices - 1})")
    return sorted_unique(indices)


def format_vertex_spec(indices) -> str:
    """The compact text form of vertex numbers: [0, 1, 2, 3, 7] -> '0-3,7'."""
    idx = sorted_unique(indices)
    if idx.size == 0:
        return ""
    breaks = np.flatnonzero(np.diff(idx) != 1)
    starts = idx[np.r_[0, breaks + 1]]
    ends = idx[np.r_[breaks, idx.size - 1]]
    return ",".join(f"{s}" if s == e else f"{s}-{e}" for s, e in zip(starts.tolist(), ends.tolist()))


def select_vertices(actor, spec) -> Region:
    """Region of the vertices named by number: ``"0-9,15,20-22"`` or an iterable of ints."""
    actor = _actor(actor)
    indices = parse_vertex_spec(spec, actor.n_vertices)
    return Region(indices, actor.n_vertices, source={"method": "vertices", "spec": format_vertex_spec(indices)})


# 2. box --------------------------------------------------------------------------------
def select_box(actor, xmin, xmax, ymin, ymax, zmin, zmax) -> Region:
    """Vertices with xmin <= x <= xmax, ymin <= y <= ymax and zmin <= z <= zmax (inclusive)."""
    actor = _actor(actor)
    bounds = {}
    for axis, (lo, hi) in zip("xyz", ((xmin, xmax), (ymin, ymax), (zmin, zmax))):
        lo = v.number(lo, f"{axis}min") if lo is not None else -np.inf
        hi = v.number(hi, f"{axis}max") if hi is not None else np.inf
        if lo > hi:
            raise FaceError(f"{axis}min must not exceed {axis}max, got {axis}min={lo}, {axis}max={hi}")
        bounds[axis] = (lo, hi)
    p = actor.points
    mask = np.ones(len(p), dtype=bool)
    for column, (lo, hi) in enumerate(bounds.values()):
        mask &= (p[:, column] >= lo) & (p[:, column] <= hi)
    source = {"method": "box"}
    for axis, (lo, hi) in bounds.items():
        source[f"{axis}min"] = None if lo == -np.inf else lo
        source[f"{axis}max"] = None if hi == np.inf else hi
    return Region.from_mask(mask, source)


# 3. percentage and angle on a circle ---------------------------------------------------
def circle_coordinates(points, a, b, reference=(0.0, 0.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """Axial fraction s and angle (degrees) of each point about the axis a -> b.

    points : (V, 3);  a, b : (3,) the anchors;  reference : (3,) the direction of angle 0.
    Returns s : (V,) with s = ((v-a).(b-a)) / |b-a|^2 (0 at a, 1 at b), and angle : (V,) in
    [0, 360), measured from ``reference`` projected onto the plane normal to the axis,
    counter-clockwise by the right-hand rule about a -> b. Points on the axis get angle 0.
    """
    axis = b - a
    length2 = float(axis @ axis)
    if not length2 > 0:
        raise FaceError("anchors a and b coincide: the circle's axis has no direction")
    unit = axis / np.sqrt(length2)
    ref = reference - (reference @ unit) * unit
    if not np.linalg.norm(ref) > 1e-9 * np.linalg.norm(reference):
        raise FaceError(f"reference {reference.tolist()} is parallel to the axis a->b: it gives no angle 0")
    ref = ref / np.linalg.norm(ref)
    third = np.cross(unit, ref)
    rel = rows.add_vector(points, -a)
    s = rel @ axis
    s /= length2
    angle = np.degrees(np.arctan2(rel @ third, rel @ ref)) % 360.0
    return s, angle


def select_circle(actor, a, b, percent=(0.0, 1.0), angle=(0.0, 360.0), reference=(0.0, 0.0, 1.0)) -> Region:
    r"""A slice of a virtual cylinder (by ``percent``) and of a pie (by ``angle``) about the axis a -> b.

    ::

                 b  (s = 1)               angle seen looking from b towards a:
                 |                                 90
              ---+---  s = hi                      |
                 |        <- selected slice  180 --+-- 0 = reference (projected)
              ---+---  s = lo                      |
                 |                                270
                 a  (s = 0)                (counter-clockwise about a -> b)

    a, b : vertex index or 3D point, the extremes of the axis.
    percent : (lo, hi) bounds on s = ((v-a).(b-a)) / |b-a|^2, fractions of the axis (may go
        beyond [0, 1] to select past the anchors).
    angle : (lo, hi) degrees in [0, 360]; lo > hi wraps through 0; (0, 360) is the whole turn.
        Vertices on the axis itself have no angle and are kept whenever s is in range.
    """
    actor = _actor(actor)
    p = actor.points
    a, b = resolve_anchor(actor, a, "a"), resolve_anchor(actor, b, "b")
    pa = v.vertex_or_point(a, p, "a")
    pb = v.vertex_or_point(b, p, "b")
    ref = v.vector3(reference, "reference", nonzero=True)
    s_lo, s_hi = v.ordered_interval(percent, "percent")
    a_lo, a_hi = v.interval(angle, "angle")
    for name, value in (("angle[0]", a_lo), ("angle[1]", a_hi)):
        if not 0.0 <= value <= 360.0:
            raise FaceError(f"{name} must be in [0, 360] degrees, got {value}")
    whole_turn = a_hi - a_lo >= 360.0
    if whole_turn:  # the reference plays no part
        axis = pb - pa
        if not float(axis @ axis) > 0:
            raise FaceError("anchors a and b coincide: the circle's axis has no direction")
        s = (p @ axis - pa @ axis) / float(axis @ axis)
    else:
        s, ang = circle_coordinates(p, pa, pb, ref)
    mask = (s >= s_lo) & (s <= s_hi)
    if not whole_turn:
        inside = (ang >= a_lo) & (ang <= a_hi) if a_lo <= a_hi else (ang >= a_lo) | (ang <= a_hi)
        # |radial|^2 = |v - a|^2 - s^2 |b - a|^2
        length2 = float((pb - pa) @ (pb - pa))
        radial2 = rows.squared_norms(rows.add_vector(p, -pa)) - s * s * length2
        on_axis = radial2 <= 1e-18 * length2
        mask &= inside | on_axis
    source = {"method": "circle", "a": _anchor_json(a), "b": _anchor_json(b), "percent": [s_lo, s_hi],
              "angle": [a_lo, a_hi], "reference": ref.tolist()}
    return Region.from_mask(mask, source)


# 4. colour -------------------------------------------------------------------------------
def rgb_to_hsv(rgb) -> np.ndarray:
    """(V, 3) RGB in [0, 1] -> (V, 3) HSV: hue in degrees [0, 360), saturation and value in [0, 1]."""
    rgb = np.asarray(rgb, dtype=np.float64)
    r, g, b = rgb[:, 0], rgb[:, 1], rgb[:, 2]
    high = np.maximum(np.maximum(r, g), b)  # column-wise: a reduce over an axis of 3 is slow
    low = np.minimum(np.minimum(r, g), b)
    delta = high - low
    safe = np.where(delta > 0, delta, 1.0)
    hue = np.select(
        [high == r, high == g],
        [((g - b) / safe) % 6.0, (b - r) / safe + 2.0],
        (r - g) / safe + 4.0,
    ) * 60.0
    hue = np.where(delta > 0, hue % 360.0, 0.0)
    saturation = np.where(high > 0, delta / np.where(high > 0, high, 1.0), 0.0)
    return np.stack([hue, saturation, high], axis=1)


def select_hue(actor, hue, tolerance, saturation=(0.0, 1.0), value=(0.0, 1.0)) -> Region:
    """Vertices whose colour hue lies within ``tolerance`` degrees of ``hue`` (wrapping at 360).

    saturation, value : optional (lo, hi) ranges in [0, 1]. Grey vertices (saturation 0)
    have no hue and never match.
    """
    actor = _actor(actor)
    hue = v.number(hue, "hue") % 360.0
    tolerance = v.number(tolerance, "tolerance", 0.0, 180.0)
    s_lo, s_hi = v.ordered_interval(saturation, "saturation")
    v_lo, v_hi = v.ordered_interval(value, "value")
    hsv = rgb_to_hsv(actor.colors)
    gap = np.abs(hsv[:, 0] - hue)
    gap = np.minimum(gap, 360.0 - gap)
    mask = (gap <= tolerance) & (hsv[:, 1] > 1e-9)
    mask &= (hsv[:, 1] >= s_lo) & (hsv[:, 1] <= s_hi) & (hsv[:, 2] >= v_lo) & (hsv[:, 2] <= v_hi)
    source = {"method": "hue", "hue": hue, "tolerance": tolerance,
              "saturation": [s_lo, s_hi], "value": [v_lo, v_hi]}
    return Region.from_mask(mask, source)


# beyond the design: sphere / brush, landmarks, grow, shrink, mirror -----------------------
def falloff_weights(distance: np.ndarray, radius: float, falloff: str) -> np.ndarray:
    """Brush weights in (0, 1] for distances in [0, radius] (Blender's proportional-edit curves).

    distance : (K,) float, in the actor's unit  ->  (K,) float. With r = d / radius and q = 1 - r:
    smooth 3q^2 - 2q^3; sphere sqrt(1 - r^2); root sqrt(q); linear q; sharp q^2; constant 1.
    """
    r = np.clip(distance / radius, 0.0, 1.0) if radius > 0 else np.zeros_like(distance)
    if falloff == "constant":
        w = np.ones_like(r)
    elif falloff == "linear":
        w = 1.0 - r
    elif falloff == "smooth":
        w = smoothstep(1.0 - r)
    elif falloff == "sphere":
        w = np.sqrt(np.maximum(1.0 - r * r, 0.0))
    elif falloff == "root":
        w = np.sqrt(1.0 - r)
    elif falloff == "sharp":
        w = (1.0 - r) ** 2
    else:
        raise FaceError(f"falloff must be one of {', '.join(FALLOFFS)}, got {falloff!r}")
    return np.maximum(w, 1e-6)  # the rim stays selected, just barely moved


def select_sphere(actor, center, radius, geodesic: bool = False, falloff: str = "constant") -> Region:
    """Vertices within ``radius`` of ``center`` (vertex index or point): a brush.

    geodesic : measure along the mesh's edges from the vertex nearest to ``center`` (stays on
        one side of a lip or eyelid) instead of straight through space.
    falloff : weight curve from centre (1) to rim, one of FALLOFFS.
    """
    actor = _actor(actor)
    p = actor.points
    center = resolve_anchor(actor, center, "center")
    c = v.vertex_or_point(center, p, "center")
    radius = v.number(radius, "radius", 0.0)
    if falloff not in FALLOFFS:
        raise FaceError(f"falloff must be one of {', '.join(FALLOFFS)}, got {falloff!r}")
    if geodesic:
        start = int(center) if isinstance(center, (int, np.integer)) else int(
            np.argmin(rows.squared_norms(rows.add_vector(p, -c))))
        graph = actor_edge_graph(actor)
        distance = csgraph.dijkstra(graph, indices=start, limit=radius * (1 + 1e-12))
    else:
        distance = np.sqrt(rows.squared_norms(rows.add_vector(p, -c)))
    inside = np.flatnonzero(distance <= radius)
    weights = falloff_weights(distance[inside], radius, falloff)
    source = {"method": "sphere", "center": _anchor_json(center), "radius": radius,
              "geodesic": bool(geodesic), "falloff": falloff}
    return Region(inside, actor.n_vertices, weights, source)


def soften(actor, region, radius: float, curve: str = "smooth", connected: bool = False) -> Region:
    """Proportional-editing falloff around a selection (Blender's O, Maya's soft selection).

    Every vertex outside ``region`` within ``radius`` (the actor's unit) of it joins with the
    weight ``w_j * falloff(d / radius)``, where d is its distance to the nearest member j and
    w_j that member's weight; members keep their weights. curve : one of FALLOFFS.
    connected : measure d along the mesh's edges (Dijkstra from all members at once), so the
        falloff never jumps a gap (the other lip, an eyeball) and reaches only connected parts.
    region : a Region over the actor's vertices, or the name of one of its regions.
    The result records the call (``{"method": "soften", ..., "operands": [region.source]}``),
    so ``evaluate_selection`` replays it on another face.
    """
    actor = _actor(actor)
    region = _region(actor, region)
    radius = v.number(radius, "radius", 0.0)
    if curve not in FALLOFFS:
        raise FaceError(f"curve must be one of {', '.join(FALLOFFS)}, got {curve!r}")
    source = None if region.source is None else {
        "method": "soften", "radius": radius, "curve": curve, "connected": bool(connected),
        "operands": [region.source]}
    if radius == 0 or len(region) == 0 or region.is_full:
        return region.with_source(source)
    p = actor.points
    if connected:
        graph = actor_edge_graph(actor)
        distance, _, nearest = csgraph.dijkstra(graph, indices=region.indices, min_only=True,
                                                limit=radius * (1 + 1e-12), return_predecessors=True)
    else:
        distance, position = cKDTree(p[region.indices]).query(p, distance_upper_bound=radius * (1 + 1e-12))
        nearest = np.where(np.isfinite(distance), region.indices[np.minimum(position, len(region) - 1)], -1)
    dense = region.dense()
    reach = np.flatnonzero(np.isfinite(distance) & (distance < radius) & (dense == 0))
    dense[reach] = dense[nearest[reach]] * falloff_weights(distance[reach], radius, curve)
    return Region.from_weights(dense, source)


def select_landmarks(actor, names, radius: float = 0.0) -> Region:
    """The vertices of the named landmarks (with ``radius`` > 0, every vertex that close to one)."""
    actor = _actor(actor)
    names = [names] if isinstance(names, str) else list(names)
    missing = [n for n in names if n not in actor.landmarks]
    if missing:
        known = ", ".join(sorted(actor.landmarks)) or "none"
        raise FaceError(f"actor {actor.name!r} has no landmark {missing[0]!r} (it has: {known})")
    radius = v.number(radius, "radius", 0.0)
    idx = np.array([actor.landmarks[n] for n in names], dtype=np.int64)
    if radius > 0:
        hits = cKDTree(actor.points).query_ball_point(actor.points[idx], radius)
        idx = np.unique(np.concatenate([np.asarray(h, dtype=np.int64) for h in hits] + [idx]))
    return Region(idx, actor.n_vertices, source={"method": "landmarks", "names": names, "radius": radius})


def _region(actor: Actor, region) -> Region:
    if isinstance(region, str):
        if region not in actor.regions:
            raise FaceError(f"actor {actor.name!r} has no region {region!r}")
        return actor.regions[region]
    if not isinstance(region, Region) or region.n_vertices != actor.n_vertices:
        raise FaceError(f"region must be a Region over the actor's {actor.n_vertices} vertices")
    return region


def _steps(steps) -> int:
    return v.whole_number(steps, "steps", 0)


def grow_region(actor, region, steps: int = 1) -> Region:
    """Add ``steps`` rings of edge neighbours; a new vertex takes its neighbours' largest weight."""
    actor, steps = _actor(actor), _steps(steps)
    region = _region(actor, region)
    adj = actor_adjacency(actor).astype(np.float64)
    dense = region.dense()
    for _ in range(steps):
        neighbour_max = adj.multiply(dense[None, :]).max(axis=1).toarray().ravel()
        grown = np.maximum(dense, neighbour_max)
        if np.array_equal(grown, dense):   # the whole connected part is reached: more steps change nothing
            break
        dense = grown
    source = None if region.source is None else {"method": "grow", "steps": steps, "operands": [region.source]}
    return Region.from_weights(dense, source)


def shrink_region(actor, region, steps: int = 1) -> Region:
    """Remove ``steps`` rings: each step drops the vertices that have a neighbour outside."""
    actor, steps = _actor(actor), _steps(steps)
    region = _region(actor, region)
    adj = actor_adjacency(actor)
    inside = region.mask()
    for _ in range(steps):
        outside_neighbours = adj @ (~inside).astype(np.int64)
        shrunk = inside & (outside_neighbours == 0)
        if np.array_equal(shrunk, inside):
            break
        inside = shrunk
    dense = np.where(inside, region.dense(), 0.0)
    source = None if region.source is None else {"method": "shrink", "steps": steps, "operands": [region.source]}
    return Region.from_weights(dense, source)


def select_connected(actor, vertex=None) -> Region:
    """The connected part of the mesh that ``vertex`` (index or landmark) belongs to; without a
    vertex, the largest part (the face itself, without separate eyeballs, teeth or hair cards)."""
    actor = _actor(actor)
    labels = actor_components(actor)
    if vertex is None:
        label = int(np.argmax(np.bincount(labels)))
        source = {"method": "connected"}
    else:
        vertex = v.vertex_index(resolve_anchor(actor, vertex, "vertex"), actor.n_vertices, "vertex")
        label = int(labels[vertex])
        source = {"method": "connected", "vertex": vertex}
    return Region.from_mask(labels == label, source)


def symmetry_map(actor) -> np.ndarray:
    """(V,) the mirror partner of each vertex across the sagittal plane x = 0 (-1 if none)."""
    actor = _actor(actor)
    return actor_mirror_map(actor)


def mirror_region(actor, region) -> Region:
    """The mirror image of a region across the face's symmetry plane x = 0."""
    actor = _actor(actor)
    region = _region(actor, region)
    partner = symmetry_map(actor)[region.indices]
    keep = partner >= 0
    source = None if region.source is None else {"method": "mirror", "operands": [region.source]}
    return Region(partner[keep], actor.n_vertices, region.weights[keep], source)


# evaluating a recorded selection -----------------------------------------------------------
def _tuple(value):
    return None if value is None else tuple(value)


def evaluate_selection(actor, source: dict) -> Region:
    """Repeat a recorded selection (a Region's ``source``) on ``actor``."""
    actor = _actor(actor)
    if not isinstance(source, dict) or "method" not in source:
        raise FaceError(f"a selection record must be a dict with a 'method', got {source!r}")
    s = source
    method = s["method"]
    operands = [evaluate_selection(actor, o) for o in s.get("operands", [])]
    try:
        return _SELECTION_METHODS[method](actor, s, operands)
    except KeyError as exc:
        if method not in _SELECTION_METHODS:
            raise FaceError(f"unknown selection method {method!r}") from None
        raise FaceError(f"selection record {method!r} is incomplete: {exc}") from None
    except (IndexError, TypeError) as exc:
        raise FaceError(f"selection record {method!r} is incomplete: {exc}") from None


# method -> how to repeat it: (actor, record, evaluated operands) -> Region
_SELECTION_METHODS = {
    "all": lambda actor, s, ops: Region.full(actor.n_vertices),
    "vertices": lambda actor, s, ops: select_vertices(actor, s["spec"]),
    "box": lambda actor, s, ops: select_box(actor, *(s[k] for k in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax"))),
    "circle": lambda actor, s, ops: select_circle(actor, s["a"], s["b"], _tuple(s["percent"]), _tuple(s["angle"]),
                                                  s["reference"]),
    "hue": lambda actor, s, ops: select_hue(actor, s["hue"], s["tolerance"], _tuple(s["saturation"]),
                                            _tuple(s["value"])),
    "sphere": lambda actor, s, ops: select_sphere(actor, s["center"], s["radius"], s["geodesic"], s["falloff"]),
    "landmarks": lambda actor, s, ops: select_landmarks(actor, s["names"], s["radius"]),
    "region": lambda actor, s, ops: _region(actor, s["name"]),
    "connected": lambda actor, s, ops: select_connected(actor, s.get("vertex")),
    "band": lambda actor, s, ops: face_bands(actor)[s["band"]],
    "head": lambda actor, s, ops: _head_region(actor),
    "grow": lambda actor, s, ops: grow_region(actor, ops[0], s["steps"]),
    "shrink": lambda actor, s, ops: shrink_region(actor, ops[0], s["steps"]),
    "mirror": lambda actor, s, ops: mirror_region(actor, ops[0]),
    "soften": lambda actor, s, ops: soften(actor, ops[0], s["radius"], s["curve"], s["connected"]),
    "complement": lambda actor, s, ops: ~ops[0],
    **{name: (lambda name: lambda actor, s, ops: ops[0].combine(ops[1], name))(name) for name in SET_OPERATIONS},
}


def _head_region(actor) -> Region:
    from .face.head import head_region  # face detection imports the selection layer

    return head_region(actor)


def select_region(actor, name: str) -> Region:
    """A named region of the actor, recorded by name (re-evaluated by name on another actor)."""
    actor = _actor(actor)
    return _region(actor, name).with_source({"method": "region", "name": name})
