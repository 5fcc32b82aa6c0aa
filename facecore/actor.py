"""Actor: one face mesh with its colours, landmarks, named regions and edit history."""
from __future__ import annotations

import threading
import weakref
from types import MappingProxyType

import numpy as np

from . import _validate as v
from .errors import FaceError
from .regions import Region
from .targets import SparseTargets

DEFAULT_SKIN = (0.87, 0.72, 0.62)


_DERIVED: "weakref.WeakKeyDictionary[Actor, dict]" = weakref.WeakKeyDictionary()
_DERIVED_LOCK = threading.Lock()  # the app's worker threads share the cache with the GUI thread


def derived(actor: "Actor", key, compute):
    """Cache of data derived from an (immutable) actor, e.g. its adjacency or mirror map.

    Thread-safe. ``compute`` runs outside the lock (it may be long, or use the cache itself);
    if two threads compute the same key at once, the first result stored wins, so every caller
    sees one value. The typed accessors in ``facecore.topology`` own the keys shared by modules.
    """
    with _DERIVED_LOCK:
        store = _DERIVED.get(actor)
        if store is None:
            store = _DERIVED[actor] = {}
        if key in store:
            return store[key]
    value = compute()
    with _DERIVED_LOCK:
        return store.setdefault(key, value)


def frozen(array) -> np.ndarray:
    """A read-only copy of ``array`` (what an actor's arrays are: sharing them is safe)."""
    array = np.array(array, copy=True)
    array.setflags(write=False)
    return array


def _plain(value):
    """Read-only mapping views (not picklable) as dicts, recursively."""
    if isinstance(value, (MappingProxyType, dict)):
        return {key: _plain(item) for key, item in value.items()}
    return value


def _unpickle_actor(fields: dict) -> "Actor":
    return Actor(**fields)


class Actor:
    """An immutable face: changing it means making a new one (``with_points``, ``replace``).

    Attributes
    ----------
    points : (V, 3) float64, read-only
    faces : (F, 3) int64 triangles, read-only (polygons of the source file are fanned)
    colors : (V, 3) float64 RGB in [0, 1], read-only
    landmarks : mapping name -> vertex index
    regions : mapping name -> Region
    name : str
    history : tuple of Operation records applied since ``base_points``
    base_points : (V, 3) float64, the points the history starts from
    basic_parameters : mapping name -> float, the actor's own animation maxima in physical
        units (``V_MAX`` degrees, ``LIP_MAX`` mm, ...; see ``facecore.animation.BASIC_PARAMETERS``)
    targets : mapping name -> (V, 3) float64 read-only displacement of a shape target
        (a blendshape: target points minus ``points``), for target-defined parameters; given as
        a ``SparseTargets`` it is kept as it is (only the moved rows stored)
    expressions : mapping name -> {parameter: value}, the actor's own expressions (they
        extend or replace the default library's)
    shading : (V,) float64 in [0, 1] read-only, or None (1 everywhere): light baked per vertex
        (ambient occlusion: a dark mouth inside, nostrils), kept apart from ``colors`` so that
        what reads the colours as paint (face detection, hue selection) sees the paint alone;
        what shows the face (renders, exports) uses ``shown_colors``, their product
    """

    __slots__ = ("points", "faces", "colors", "landmarks", "regions", "name", "history", "_base",
                 "basic_parameters", "targets", "expressions", "shading", "__weakref__")
    _FIELDS = ("points", "faces", "colors", "landmarks", "regions", "name", "history", "base_points",
               "basic_parameters", "targets", "expressions", "shading")

    def __init__(self, points, faces, colors=None, landmarks=None, regions=None, name: str = "",
                 history=(), base_points=None, basic_parameters=None, targets=None, expressions=None,
                 shading=None, *, _trusted: bool = False):
        if _trusted:  # internal fast path: arrays already validated and frozen
            pts, fcs, cols = points, faces, colors
        else:
            pts = frozen(v.finite_points(points))
            if len(pts) == 0:
                raise FaceError("points is empty: an actor needs at least one vertex")
            fcs = frozen(v.faces_array(faces, len(pts)))
            if colors is None:
                cols = np.empty((len(pts), 3))
                cols[:] = DEFAULT_SKIN
            else:
                cols = v.finite_points(colors, "colors")
                if len(cols) != len(pts):
                    raise FaceError(f"colors must have one row per vertex ({len(pts)}), got {len(cols)}")
                if cols.size and (cols.min() < 0 or cols.max() > 1):
                    raise FaceError("colors must be RGB values in [0, 1]")
            cols = frozen(cols)
        n = len(pts)
        marks = {}
        for key, index in dict(landmarks or {}).items():
            if not isinstance(key, str) or not key:
                raise FaceError(f"landmark names must be non-empty strings, got {key!r}")
            marks[key] = v.vertex_index(index, n, f"landmark {key!r}")
        regs = {}
        for key, region in dict(regions or {}).items():
            if not isinstance(key, str) or not key:
                raise FaceError(f"region names must be non-empty strings, got {key!r}")
            if not isinstance(region, Region) or region.n_vertices != n:
                raise FaceError(f"region {key!r} must be a Region over this mesh's {n} vertices")
            regs[key] = region
        if not isinstance(name, str):
            raise FaceError(f"name must be a string, got {name!r}")
        basics = {}
        for key, value in dict(basic_parameters or {}).items():
            if not isinstance(key, str) or not key:
                raise FaceError(f"basic parameter names must be non-empty strings, got {key!r}")
            basics[key] = v.number(value, f"basic parameter {key!r}")
        shapes = {}
        if isinstance(targets, SparseTargets):   # validated when made, immutable: shared as it is
            if targets.n_vertices != n:
                raise FaceError(f"targets are over {targets.n_vertices} vertices, the mesh has {n}")
            shapes, targets = targets, None
        for key, delta in dict(targets or {}).items():
            if not isinstance(key, str) or not key:
                raise FaceError(f"target names must be non-empty strings, got {key!r}")
            if not (_trusted and isinstance(delta, np.ndarray) and not delta.flags.writeable):
                delta = frozen(v.finite_points(delta, f"target {key!r}"))
            if delta.shape != pts.shape:
                raise FaceError(f"target {key!r} must have one displacement per vertex {pts.shape}, got {delta.shape}")
            shapes[key] = delta
        own = {}
        for key, values in dict(expressions or {}).items():
            if not isinstance(key, str) or not key:
                raise FaceError(f"expression names must be non-empty strings, got {key!r}")
            values = getattr(values, "parameters", values)  # an Expression or a plain mapping
            try:
                own[key] = MappingProxyType({str(p): v.number(x, f"expression {key!r}: {p}") for p, x in dict(values).items()})
            except (TypeError, ValueError) as exc:
                if isinstance(exc, FaceError):
                    raise
                raise FaceError(f"expression {key!r} must map parameter names to numbers") from None
        if shading is not None and not (_trusted and isinstance(shading, np.ndarray) and not shading.flags.writeable):
            shading = np.asarray(shading, dtype=np.float64)
            if shading.shape != (n,):
                raise FaceError(f"shading must have one value per vertex ({n},), got {shading.shape}")
            if not np.isfinite(shading).all() or shading.min() < 0 or shading.max() > 1:
                raise FaceError("shading must be finite values in [0, 1]")
            shading = frozen(shading)
        history = tuple(history)
        base = None
        if history and base_points is not None and base_points is not pts:
            base = base_points if _trusted else frozen(v.finite_points(base_points, "base_points"))
            if base.shape != pts.shape:
                raise FaceError(f"base_points must have shape {pts.shape}, got {base.shape}")
        setter = object.__setattr__
        setter(self, "points", pts)
        setter(self, "faces", fcs)
        setter(self, "colors", cols)
        setter(self, "landmarks", MappingProxyType(marks))
        setter(self, "regions", MappingProxyType(regs))
        setter(self, "name", name)
        setter(self, "history", history)
        setter(self, "_base", base)
        setter(self, "basic_parameters", MappingProxyType(basics))
        setter(self, "targets", shapes if isinstance(shapes, SparseTargets) else MappingProxyType(shapes))
        setter(self, "expressions", MappingProxyType(own))
        setter(self, "shading", shading)

    def __setattr__(self, name, value):
        raise AttributeError("Actor is immutable: use with_points() or replace()")

    @property
    def base_points(self) -> np.ndarray:
        """(V, 3) the points before the recorded history; ``points`` when there is none."""
        return self.points if self._base is None else self._base

    @property
    def shown_colors(self) -> np.ndarray:
        """(V, 3) the colours as the face is shown: ``colors`` times ``shading`` (the colours
        themselves, read-only, when there is no shading)."""
        if self.shading is None:
            return self.colors
        shown = self.colors * self.shading[:, None]
        shown.setflags(write=False)
        return shown

    @property
    def n_vertices(self) -> int:
        """The number of vertices V."""
        return len(self.points)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) corners of the bounding box, each (3,)."""
        return self.points.min(axis=0), self.points.max(axis=0)

    def with_points(self, points) -> "Actor":
        """A new actor of the same topology with other points (history is kept as it is)."""
        pts = v.points_array(points)
        if pts.shape != self.points.shape:
            raise FaceError(f"points must have shape {self.points.shape}, got {pts.shape}")
        if not np.isfinite(pts).all():
            raise FaceError("points has non-finite coordinates")
        return self.evolve(points=frozen(pts))

    def with_basic_parameters(self, **values) -> "Actor":
        """A new actor whose basic parameters are these (merged over the current ones)."""
        return self.replace(basic_parameters={**self.basic_parameters, **values})

    def replace(self, **changes) -> "Actor":
        """A new actor with some fields changed (validated like the constructor)."""
        unknown = set(changes) - set(self._FIELDS)
        if unknown:
            raise FaceError(f"Actor has no field {sorted(unknown)[0]!r}")
        fields = {name: getattr(self, name) for name in self._FIELDS}
        fields.update(changes)
        return Actor(**fields)

    def subset(self, region) -> tuple["Actor", np.ndarray]:
        """The part of the mesh a region holds, as an actor of its own, and where it came from.

        Returns (actor, vertices): vertices (K,) int, the original number of each new vertex
        (new vertex i is old vertex ``vertices[i]``). Kept: the triangles with all three corners
        in the region, colours, the landmarks on kept vertices, every region restricted to them
        (their recorded selections are dropped: vertex numbers changed), shape targets, basic
        parameters and expressions. The history starts afresh from the cropped points.
        """
        if not isinstance(region, Region) or region.n_vertices != self.n_vertices:
            raise FaceError(f"region must be a Region over this mesh's {self.n_vertices} vertices")
        if len(region) == 0:
            raise FaceError("the region is empty: a subset needs at least one vertex")
        vertices = region.indices
        new_index = np.full(self.n_vertices, -1, dtype=np.int64)
        new_index[vertices] = np.arange(len(vertices))
        mapped = new_index[self.faces]
        faces = mapped[(mapped >= 0).all(axis=1)]
        marks = {name: int(new_index[i]) for name, i in self.landmarks.items() if new_index[i] >= 0}
        regions = {}
        for name, r in self.regions.items():
            inside = new_index[r.indices] >= 0
            regions[name] = Region(new_index[r.indices[inside]], len(vertices), r.weights[inside])
        targets = {name: delta[vertices] for name, delta in self.targets.items()}
        actor = Actor(self.points[vertices], faces, self.colors[vertices], marks, regions, self.name,
                      basic_parameters=self.basic_parameters, targets=targets, expressions=self.expressions,
                      shading=None if self.shading is None else self.shading[vertices])
        return actor, vertices.copy()

    def evolve(self, **changes) -> "Actor":
        """A new actor with some fields changed, trusting the given arrays to be validated and
        read-only already (``frozen``): the fast path for model functions whose results are known
        good; it skips the O(V) checks that ``replace`` makes. Changing only arrays, the name and
        the history (a morph step, an edit) reuses every other field as it is: no check at all."""
        if set(changes) <= {"points", "colors", "name", "history", "base_points", "shading"}:
            new = object.__new__(Actor)
            for slot in ("points", "faces", "colors", "landmarks", "regions", "name", "history", "_base",
                         "basic_parameters", "targets", "expressions", "shading"):
                object.__setattr__(new, slot, getattr(self, slot))
            for key, value in changes.items():
                if key == "base_points":
                    key, value = "_base", (None if value is None or value is changes.get("points", self.points)
                                           else value)
                object.__setattr__(new, key, value)
            if not new.history:
                object.__setattr__(new, "_base", None)
            return new
        fields = {name: getattr(self, name) for name in self._FIELDS}
        fields.update(changes)
        return Actor(_trusted=True, **fields)

    @classmethod
    def from_frozen(cls, points: np.ndarray, faces: np.ndarray, colors: np.ndarray, **fields) -> "Actor":
        """An actor from read-only arrays a model function has already validated: points (V, 3)
        float64, faces (F, 3) int64, colors (V, 3) in [0, 1] (see ``frozen``); the other fields
        are checked as usual."""
        return cls(points, faces, colors, _trusted=True, **fields)

    def __reduce__(self):
        """Pickled by its fields, mappings as plain dicts (the editor prepares morphs in a worker
        process, which needs the actors and sends the morph back)."""
        return (_unpickle_actor, ({name: _plain(getattr(self, name)) for name in self._FIELDS},))

    def __repr__(self) -> str:
        return (f"Actor({self.name!r}, {self.n_vertices} vertices, {len(self.faces)} triangles, "
                f"{len(self.landmarks)} landmarks, {len(self.regions)} regions)")
