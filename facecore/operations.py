"""Edits as records: a transform, its parameters and its region, replayable and undoable.

An actor's ``history`` is its recipe: the ordered Operations applied since ``base_points``.
A recipe can be replayed on the base mesh, saved in a project, and applied to another actor:
by vertex numbers when the other actor has the same topology, otherwise by evaluating each
region's recorded selection on it and moving each index anchor to the nearest vertex of
its recorded position.
"""
from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from . import _validate as v
from .actor import Actor, frozen
from .errors import FaceError
from .regions import Region
from .selection import evaluate_selection, resolve_anchor, select_region, symmetry_map
from .topology import actor_kdtree
from .transforms import TRANSFORMS

# what each parameter is: "anchor" (vertex index or point), "vector" (direction), "scalar"
PARAMETERS: Mapping[str, Mapping[str, str]] = MappingProxyType({
    "percentage_to_vertex": {"reference": "anchor", "percent": "scalar"},
    "guided_translation": {"a": "anchor", "b": "anchor", "percent": "scalar"},
    "scale_to_plane": {"origin": "anchor", "normal": "vector", "factor": "scalar"},
    "variable_translation": {"translation": "vector", "variation": "scalar",
                             "acceleration": "scalar", "center": "anchor"},
    "similarity": {"rotation": "vector", "scale": "scalar", "translation": "vector"},
})
OPTIONAL = {"variable_translation": {"acceleration": 0.0, "center": None}}


def _is_index(value) -> bool:
    return isinstance(value, (numbers.Integral, np.integer)) and not isinstance(value, bool)


def _json_value(kind: str, value, name: str):
    if value is None:
        return None
    if kind == "scalar":
        return v.number(value, name)
    if kind == "anchor" and _is_index(value):
        return int(value)
    return v.real_array(value, name, "a vertex index or a point x, y, z").reshape(-1).tolist()


@dataclass(frozen=True)
class Operation:
    """One local transformation, recorded.

    transform : name in TRANSFORMS;  params : JSON-able parameters (anchors as vertex index
    or [x, y, z]);  region : the Region as selected when recorded (its ``source`` says how);
    symmetric : also apply the mirrored edit to the other half of the face;
    anchor_points : name -> [x, y, z] position of each index anchor when recorded.
    """

    transform: str
    params: Mapping
    region: Region
    symmetric: bool = False
    anchor_points: Mapping = field(default_factory=dict)

    def __post_init__(self):
        if self.transform not in PARAMETERS:
            raise FaceError(f"unknown transform {self.transform!r}; use one of {', '.join(PARAMETERS)}")
        kinds = PARAMETERS[self.transform]
        params = dict(OPTIONAL.get(self.transform, {}))
        params.update(self.params)
        unknown = set(params) - set(kinds)
        if unknown:
            raise FaceError(f"{self.transform} has no parameter {sorted(unknown)[0]!r} "
                            f"(it takes {', '.join(kinds)})")
        missing = set(kinds) - set(params)
        if missing:
            raise FaceError(f"{self.transform} needs parameter {sorted(missing)[0]!r}")
        if not isinstance(self.region, Region):
            raise FaceError(f"region must be a Region, got {type(self.region).__name__}")
        clean = {name: _json_value(kinds[name], params[name], name) for name in kinds}
        object.__setattr__(self, "params", MappingProxyType(clean))
        object.__setattr__(self, "symmetric", bool(self.symmetric))
        object.__setattr__(self, "anchor_points", MappingProxyType(dict(self.anchor_points)))

    @property
    def label(self) -> str:
        """Human-readable name, e.g. for an undo menu: 'Guided translation (120 vertices)'."""
        text = self.transform.replace("_", " ").capitalize()
        said = (self.region.source or {}).get("label") if isinstance(self.region.source, Mapping) else None
        if said:   # an operation that says what it did (normalize_face: the unit, the turn)
            return f"{text}: {said}"
        return f"{text} ({len(self.region)} vertices{', symmetric' if self.symmetric else ''})"


def record(actor: Actor, transform: str, region: Region, symmetric: bool = False, **params) -> Operation:
    """An Operation for ``actor``, remembering where its index anchors are."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    if transform in PARAMETERS:
        params = {name: resolve_anchor(actor, value, name) if PARAMETERS[transform].get(name) == "anchor" else value
                  for name, value in params.items()}
    op = Operation(transform, params, region, symmetric)
    anchors = {}
    for name, kind in PARAMETERS[transform].items():
        value = op.params[name]
        if kind == "anchor" and _is_index(value):
            anchors[name] = actor.points[v.vertex_index(value, actor.n_vertices, name)].tolist()
    return Operation(transform, op.params, region, symmetric, anchors)


def transform_points(points: np.ndarray, op: Operation, mirror: np.ndarray | None = None) -> np.ndarray:
    """Apply one operation to (V, 3) points; ``mirror`` (V,) is the symmetry map for symmetric edits."""
    function = TRANSFORMS[op.transform]
    params = {k: val for k, val in op.params.items() if val is not None}
    result = function(points, op.region, **params)
    if not op.symmetric:
        return result
    if mirror is None:
        raise FaceError("a symmetric edit needs the face's symmetry map")
    mirrored_region, mirrored_params = _mirrored(op, mirror, points)
    result_m = function(points, mirrored_region, **mirrored_params)
    # both halves move; where the two regions overlap (the midline) take the mean
    overlap = np.zeros(len(points), dtype=bool)
    overlap[op.region.indices] = True
    in_both = np.zeros(len(points), dtype=bool)
    in_both[mirrored_region.indices] = overlap[mirrored_region.indices]
    with np.errstate(over="ignore", invalid="ignore"):   # checked just below
        out = result + (result_m - points)
        out[in_both] = 0.5 * (result[in_both] + result_m[in_both])
    # each half was finite; their sum may not be (only the moved rows can change)
    v.finite_result(out[op.region.indices], f"symmetric {op.transform}")
    v.finite_result(out[mirrored_region.indices], f"symmetric {op.transform}")
    return out


def _mirrored(op: Operation, mirror: np.ndarray, points: np.ndarray) -> tuple[Region, dict]:
    partner = mirror[op.region.indices]
    keep = partner >= 0
    region = Region(partner[keep], op.region.n_vertices, op.region.weights[keep])
    params = {}
    for name, kind in PARAMETERS[op.transform].items():
        value = op.params[name]
        if value is None:
            continue
        if kind == "scalar":
            params[name] = value
        elif kind == "anchor" and _is_index(value):
            twin = int(mirror[value])
            params[name] = twin if twin >= 0 else points[value] * np.array([-1.0, 1.0, 1.0])
        else:
            params[name] = np.asarray(value) * np.array([-1.0, 1.0, 1.0])
    return region, params


def apply_operation(actor: Actor, op: Operation) -> Actor:
    """A new actor with ``op`` applied and appended to its history."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    if not isinstance(op, Operation):
        raise FaceError(f"op must be an Operation, got {type(op).__name__}")
    if op.region.n_vertices != actor.n_vertices:
        raise FaceError(f"the operation's region is over {op.region.n_vertices} vertices, "
                        f"the actor has {actor.n_vertices}: use apply_recipe for another topology")
    mirror = symmetry_map(actor) if op.symmetric else None
    points = transform_points(actor.points, op, mirror)

    return actor.evolve(points=frozen(points), history=actor.history + (op,), base_points=actor.base_points)


def apply_transform(actor: Actor, transform: str, region, symmetric: bool = False, **params) -> Actor:
    """Record and apply one local transformation: the one-call way to edit an actor."""
    if isinstance(region, str):
        region = select_region(actor, region)
    return apply_operation(actor, record(actor, transform, region, symmetric, **params))


def replay(actor: Actor, count: int | None = None) -> Actor:
    """The actor rebuilt from ``base_points`` with the first ``count`` operations of its history."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    ops = actor.history if count is None else actor.history[: v.vertex_index(count, len(actor.history) + 1, "count")]
    result = actor.evolve(points=actor.base_points, history=(), base_points=None)
    for op in ops:
        result = apply_operation(result, op)
    return result


def _same_topology(a: Region, actor: Actor, faces: np.ndarray | None) -> bool:
    return a.n_vertices == actor.n_vertices and (faces is None or np.array_equal(faces, actor.faces))


def adapt_operation(op: Operation, actor: Actor, source_faces: np.ndarray | None = None) -> Operation:
    """The operation re-targeted on ``actor``: same indices for the same topology, else the
    region's selection evaluated again and index anchors moved to the nearest vertex."""
    if _same_topology(op.region, actor, source_faces):
        return op
    if op.region.source is None:
        raise FaceError(f"{op.label}: its region was made by hand and has no selection to evaluate "
                        f"on actor {actor.name!r} of another topology")
    region = evaluate_selection(actor, op.region.source)
    tree = actor_kdtree(actor)
    params = dict(op.params)
    for name, position in op.anchor_points.items():
        params[name] = int(tree.query(position)[1])
    return record(actor, op.transform, region, op.symmetric, **params)


def apply_recipe(recipe, actor: Actor, source_faces: np.ndarray | None = None) -> Actor:
    """Apply a list of Operations (e.g. another actor's ``history``) to ``actor``.

    source_faces : (F, 3) the faces of the mesh the recipe was made on, to tell a same
    vertex count but different connectivity apart (optional).
    """
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    result = actor
    for op in recipe:
        if not isinstance(op, Operation):
            raise FaceError(f"a recipe holds Operations, got {type(op).__name__}")
        result = apply_operation(result, adapt_operation(op, result, source_faces))
    return result
