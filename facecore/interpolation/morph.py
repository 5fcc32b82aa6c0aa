"""Morphs between two faces at full resolution (design: shape interpolation, beyond it).

``Morph(a, b)`` computes the dense correspondence of A onto B once (``correspondence.py``) and
gives every inbetween in A's mesh: u(t) = A + t (B' - A), where B' is A's mesh fitted onto B.
Nothing is resampled, so at 0 % the face is A, bit for bit, with its nostrils, lids and ears;
A's regions, landmarks, rig, targets and expressions carry over, and colours go from A's to
B's, sampled where each vertex corresponds. ``Morph(a, b, method="grid")`` is the design's
pipeline of profiles and grids (``grid_morph.py``), kept for its figures and for comparison.
"""
from __future__ import annotations

import numpy as np

from .._lazy import lazy_module
from .. import _validate as v
from ..actor import Actor, frozen
from ..errors import FaceError
from ..regions import Region
from ..topology import actor_adjacency, actor_components
from .bands import face_bands
from .correspondence import (
    Correspondence,
    correspond,
    outer_skin,
    similarity,
    surface_points,
)
from .grid_morph import CARICATURE_LIMIT, GridMorph

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
sparse = lazy_module("scipy.sparse")


class Morph:
    """Everything needed to inbetween actor A and actor B, computed once.

    Parameters
    ----------
    actor_a, actor_b : Actor
    method : "dense" (default), or "grid" / "nricp" for the design's grids (then the grid
        options ``planes``, ``m``, ``spacing``, ``region``, ``levels_a``, ``levels_b``,
        ``start_a``, ``start_b`` apply and a ``GridMorph`` is returned)
    topology : "a" (the inbetween has A's mesh) or "b" (B's mesh: the registration is made the
        other way round)
    correspondence : a saved ``Correspondence`` of A onto B, to reuse instead of computing one
    landmarks : optional ((K, 3), (K, 3)) corresponding points on A and B
    progress, cancel : callbacks for the registration (see ``correspondence.correspond``)
    """

    METHODS = ("dense", *GridMorph.METHODS)

    def __new__(cls, actor_a=None, actor_b=None, method: str = "dense", **options):
        if method in GridMorph.METHODS:
            return GridMorph(actor_a, actor_b, method=method, **options)
        if method != "dense":
            raise FaceError(f"method must be one of {', '.join(cls.METHODS)}, got {method!r}")
        return super().__new__(cls)

    def __init__(self, actor_a, actor_b, method: str = "dense", topology: str = "a",
                 correspondence: Correspondence | None = None, landmarks=None, progress=None, cancel=None):
        for name, actor in (("actor_a", actor_a), ("actor_b", actor_b)):
            if not isinstance(actor, Actor):
                raise FaceError(f"{name} must be an Actor, got {type(actor).__name__}")
        if topology not in ("a", "b"):
            raise FaceError(f"topology must be 'a' or 'b', got {topology!r}")
        self.actor_a, self.actor_b = actor_a, actor_b
        self.params = {"method": "dense", "topology": topology}
        self.topology = topology
        mesh, other = (actor_a, actor_b) if topology == "a" else (actor_b, actor_a)
        if landmarks is not None and topology == "b":
            landmarks = (landmarks[1], landmarks[0])
        self.correspondence = correspondence if correspondence is not None else correspond(
            mesh, other, landmarks=landmarks, progress=progress, cancel=cancel)
        self._mesh, self._other = mesh, other
        self._start = mesh.points
        # every t (and per-part t) lies in [-L, 1 + L]: |A + t (B' - A)| <= |A| + (1 + L) |B' - A|,
        # so ends far from float64's limit make every inbetween finite, with no check per call;
        # near it (an overflow here included), ``at`` checks each result
        with np.errstate(over="ignore", invalid="ignore"):
            self._delta = frozen(self.correspondence.fitted - mesh.points)
            reach = float(np.abs(self._start).max(initial=0.0)) + (1 + CARICATURE_LIMIT) * float(
                np.abs(self._delta).max(initial=0.0))
        self._always_finite = bool(reach < 1e300)
        self._colors_end = frozen(_end_values(mesh, other, self.correspondence, mesh.colors, other.colors))
        self._colors_delta = frozen(self._colors_end - mesh.colors)
        # the baked light blends as the colours do (a side without any counts as unshaded)
        self._shading_start = self._shading_end = self._shading_delta = None
        if mesh.shading is not None or other.shading is not None:
            lit = lambda actor: (np.ones(actor.n_vertices) if actor.shading is None else actor.shading)[:, None]
            self._shading_start = mesh.shading if mesh.shading is not None else frozen(lit(mesh)[:, 0])
            self._shading_end = frozen(_end_values(mesh, other, self.correspondence, lit(mesh), lit(other))[:, 0])
            self._shading_delta = frozen(self._shading_end - self._shading_start)
        self._parts = None

    # -- what the inbetweens are made of ------------------------------------------------------
    @property
    def mesh(self) -> Actor:
        """The actor whose mesh every inbetween has (A, or B with ``topology="b"``)."""
        return self._mesh

    @property
    def other(self) -> Actor:
        """The actor the correspondence maps ``mesh`` onto (B, or A with ``topology="b"``)."""
        return self._other

    @property
    def parts(self) -> dict[str, Region]:
        """The bands and named regions a composition can give their own t, on the inbetween's mesh."""
        if self._parts is None:
            parts = dict(face_bands(self._mesh))
            parts.update({k: r for k, r in self._mesh.regions.items() if k not in parts})
            self._parts = parts
        return self._parts

    def region_weights(self, name: str, n_points: int | None = None) -> tuple[np.ndarray | None, np.ndarray | None]:
        """((V,), (V,)) region ``name``'s weights on the inbetween's mesh from its own face and
        from the other face (sampled where each vertex corresponds); None where a face lacks it.
        (``n_points`` is the GridMorph's; here it is always the mesh's V.)"""
        own = self._mesh.regions.get(name)
        theirs = self._other.regions.get(name)
        c = self.correspondence
        sampled = None
        if theirs is not None:
            sampled = surface_points(self._other, c.triangles, c.barycentric, theirs.dense()[:, None])[:, 0]
        return (None if own is None else own.dense()), sampled

    def t_field(self, t: float, weights: dict | None = None, feather: float = 2.0) -> np.ndarray:
        """(V,) the t of every vertex: ``t``, with each named part's own t blended in over a
        feather of ``feather`` rings of edge neighbours (composition by parts)."""
        field = np.full(self._mesh.n_vertices, float(t))
        if not weights:
            return field
        adjacency = None
        for name, part_t in weights.items():
            if name not in self.parts:
                raise FaceError(f"no band or region {name!r}; the parts are: {', '.join(self.parts)}")
            part_t = v.number(part_t, f"weights[{name!r}]", -CARICATURE_LIMIT, 1 + CARICATURE_LIMIT)
            mask = self.parts[name].dense()
            if feather > 0:
                if adjacency is None:
                    adjacency = _averaging(self._mesh)
                for _ in range(int(round(4 * feather))):   # rings of neighbours, not vertices
                    mask = adjacency @ mask
            field += mask * (part_t - field)
        return field

    def points_at(self, t: float, weights: dict | None = None, feather: float = 2.0) -> np.ndarray:
        """(V, 3) the inbetween points u = A + t (B' - A) (t = 0 gives A's points exactly, t = 1
        the fitted B' exactly)."""
        t = v.number(t, "t", -CARICATURE_LIMIT, 1 + CARICATURE_LIMIT)
        if self.topology == "b":
            t, weights = 1.0 - t, {k: 1.0 - w for k, w in (weights or {}).items()}
        if not weights:
            if t == 0.0:
                return self._start.copy()
            if t == 1.0:
                return self.correspondence.fitted.copy()
            out = self._delta * t          # two passes, no temporary beyond the result
            out += self._start
            return out
        field = self.t_field(t, weights, feather)
        out = self._delta * field[:, None]
        out += self._start
        return out

    def at(self, t: float, weights: dict | None = None, feather: float = 2.0, name: str | None = None) -> Actor:
        """The inbetween Actor at t (0 = A, 1 = B), in the inbetween mesh with all its regions,
        landmarks, rig, targets and expressions; ``weights`` gives named bands or regions their
        own t (composition by parts)."""
        if self.topology == "a" and t == 0.0 and not weights and name is None:
            return self.actor_a
        t = v.number(t, "t", -CARICATURE_LIMIT, 1 + CARICATURE_LIMIT)
        tc = min(max(t if self.topology == "a" else 1.0 - t, 0.0), 1.0)  # np.clip costs µs
        start, shading = self._mesh.colors, self._shading_start
        if tc in (0.0, 1.0) or weights:
            with np.errstate(over="ignore", invalid="ignore"):   # overflow is reported below, by name
                points = self.points_at(t, weights, feather)   # a fresh array: freezing it needs no copy
            points.setflags(write=False)
            if tc in (0.0, 1.0):
                colors = start if tc == 0.0 else self._colors_end
                shading = shading if tc == 0.0 else self._shading_end
            else:
                colors = _blended(start, self._colors_delta, tc)
                shading = None if shading is None else _blended(shading, self._shading_delta, tc)
        else:   # between the ends, one t for the whole mesh (the points' t is tc then)
            points, colors, shading = self._blended_whole(tc)
        label = name or f"{self.actor_a.name}-{self.actor_b.name} {100 * t:.0f}%"
        if not self._always_finite:
            v.finite_result(points, f"the morph at t = {t}")
        return self._mesh.evolve(points=points, colors=colors, shading=shading, name=label, history=(),
                                 base_points=None)

    def _blended_whole(self, t: float) -> tuple:
        """The points (V, 3), colours (V, 3) and light (V,) or None of the inbetween at one t,
        read-only, each rounded as numpy's ``delta * t + start``, in one compiled call."""
        from .. import _kernels   # numba: loaded on the first inbetween, not with facecore

        lit = self._shading_start is not None
        light_start, light_delta = (self._shading_start, self._shading_delta) if lit else (_NO_LIGHT, _NO_LIGHT)
        start, delta, colors_start, colors_delta = (x.reshape(-1) for x in (
            self._start, self._delta, self._mesh.colors, self._colors_delta))
        points, colors, light = np.empty(len(start)), np.empty(len(start)), np.empty(len(light_start))
        _kernels.lerp3(start, delta, points, colors_start, colors_delta, colors, light_start, light_delta, light, t)
        for out in (points, colors, light):
            out.setflags(write=False)
        return points.reshape(-1, 3), colors.reshape(-1, 3), (light if lit else None)

    def correspondence_error(self) -> np.ndarray:
        """(V,) how much the correspondence stretches the surface at each vertex: the mean
        |log(edge length in B' / length in A)| of the edges around it (0 = no distortion)."""
        f = self._mesh.faces
        e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
        a = np.linalg.norm(self._start[e[:, 0]] - self._start[e[:, 1]], axis=1)
        b = np.linalg.norm(self.correspondence.fitted[e[:, 0]] - self.correspondence.fitted[e[:, 1]], axis=1)
        ok = (a > 0) & (b > 0)
        err = np.where(ok, np.abs(np.log(np.where(ok, b, 1.0) / np.where(ok, a, 1.0))), 0.0)
        n = self._mesh.n_vertices
        total = np.bincount(e.reshape(-1), np.repeat(err, 2), minlength=n)
        count = np.bincount(e.reshape(-1), np.repeat(ok, 2).astype(float), minlength=n)
        return total / np.maximum(count, 1)

    def record(self) -> dict:
        """A description for project files: the actors, the options and the correspondence
        (``Correspondence.to_record``: bytes, which the project stores as blobs), so that a
        reopened project prepares the morph at once while both faces are as they were."""
        return {"a": self.actor_a.name, "b": self.actor_b.name, **self.params,
                "fit": self.correspondence.to_record(self._mesh, self._other)}

    @classmethod
    def from_record(cls, project, record: dict, **options):
        """The Morph a project's record describes (see ``record``; grid records give a GridMorph);
        ``options``: ``progress``, ``cancel``."""
        method = record.get("method", "grid") if isinstance(record, dict) else None
        if method in GridMorph.METHODS or method == "grids":
            return GridMorph.from_record(project, {**record, "method": "grid" if method == "grids" else method},
                                         **options)
        try:
            a, b = project.actors[record["a"]], project.actors[record["b"]]
        except (KeyError, TypeError) as exc:
            raise FaceError(f"morph record {record!r} names no actor or lacks {exc}") from None
        topology = record.get("topology", "a")
        mesh, other = (a, b) if topology == "a" else (b, a)
        saved = Correspondence.from_record(record.get("fit"), mesh, other)
        return cls(a, b, topology=topology, correspondence=saved, **options)


_NO_LIGHT = np.empty(0)   # stands for a missing light layer in the compiled blend


def _blended(start: np.ndarray, delta: np.ndarray, t: float) -> np.ndarray:
    """start + t delta, read-only, of the shape of ``start`` (contiguous, read-only arrays of
    one shape), rounded as numpy's ``delta * t + start``: one compiled pass (numpy's two passes
    and its temporary made ``at`` twice as slow)."""
    from .. import _kernels   # numba: loaded on the first inbetween, not with facecore

    out = np.empty(start.shape)
    _kernels.lerp(start.reshape(-1), delta.reshape(-1), t, out.reshape(-1))
    out.setflags(write=False)
    return out


def warm_up() -> None:
    """Load the blend's compiled kernel now (from numba's cache, or compiling it), so that the
    first morph slider step does not wait for it (the editor calls this in the background)."""
    from .. import _kernels

    ends = frozen(np.zeros((2, 3)))
    _blended(ends, ends, 0.5)
    flat = ends.reshape(-1)
    _kernels.lerp3(flat, flat, np.empty(6), flat, flat, np.empty(6), flat, flat, np.empty(6), 0.5)


def _end_values(mesh: Actor, other: Actor, c: Correspondence, values_a: np.ndarray, values_b: np.ndarray) -> np.ndarray:
    """(V, C) the per-vertex values in [0, 1] (colours (V, 3), shading (V, 1)) the inbetween
    reaches at 1: B's ``values_b``, sampled where each vertex corresponds, except on A's separate
    parts (eyeballs, teeth) that correspond to B's skin, which keep ``values_a``: B has no such
    part there (Lee Perry-Smith's scan has no eyeballs), and an iris must not turn skin-coloured."""
    colors = np.clip(surface_points(other, c.triangles, c.barycentric, values_b), 0.0, 1.0)
    labels_a, labels_b = actor_components(mesh), actor_components(other)
    part_of_a = labels_a != np.argmax(np.bincount(labels_a))
    on_skin_of_b = labels_b[other.faces[c.triangles, 0]] == np.argmax(np.bincount(labels_b))
    own = part_of_a & on_skin_of_b
    colors[own] = values_a[own]
    return colors


def _averaging(actor: Actor):
    """(V, V) sparse: each vertex's value becomes the mean of itself and its neighbours."""
    adj = actor_adjacency(actor).astype(np.float64) + sparse.identity(actor.n_vertices, format="csr")
    degree = np.asarray(adj.sum(axis=1)).ravel()
    return (sparse.diags(1.0 / degree) @ adj).tocsr()


def compose(base: Actor, parts: dict, feather: float = 2.0, morphs=(), **options) -> Actor:
    """A new actor from parts of several faces: ``parts`` = {band or region name: source actor}.

    Every source is registered onto the base's mesh (a dense Morph) and placed on the base's
    face by the landmark similarity; each part takes the source's shape over its band or region,
    feathered over ``feather`` rings so the seams are smooth. The result has the base's mesh,
    every vertex and region of it, and the base's colours (a nose from B, not B's complexion).

    morphs : prepared dense Morphs to reuse: one from ``base`` (the same object, in its mesh)
        onto a part's source (the same object) stands for that source's registration, which is
        then not computed again (the editor passes the morph it prepared or the project saved).
    options : for the Morphs computed (``progress``, ``cancel``, ...).
    """
    if not isinstance(base, Actor):
        raise FaceError(f"base must be an Actor, got {type(base).__name__}")
    if not parts:
        raise FaceError("parts is empty: give at least one {part name: source actor}")
    prepared: dict[int, Morph] = {}
    for morph in morphs:
        if not isinstance(morph, Morph):
            raise FaceError(f"morphs must hold dense Morphs, got {type(morph).__name__}")
        if morph.actor_a is base and morph.topology == "a":
            prepared.setdefault(id(morph.actor_b), morph)
    morphs: dict[int, Morph] = {}
    points = base.points.copy()
    for part, source in parts.items():
        if not isinstance(source, Actor):
            raise FaceError(f"parts[{part!r}] must be an Actor, got {type(source).__name__}")
        if id(source) not in morphs:
            morphs[id(source)] = prepared.get(id(source)) or Morph(base, source, **options)
        morph = morphs[id(source)]
        placed = _placed_on(base, morph)
        weight = morph.t_field(0.0, {part: 1.0}, feather)
        points += weight[:, None] * (placed - base.points)
    name = f"{base.name} + " + ", ".join(f"{p} of {s.name}" for p, s in parts.items())
    v.finite_result(points, "the composition")
    return base.evolve(points=frozen(points), name=name, history=(), base_points=None)


def _placed_on(base: Actor, morph: Morph) -> np.ndarray:
    """(V, 3) the fitted source shape brought back onto the base by the similarity that best
    maps the fitted skin onto the base's (so a part keeps its shape and sits where the base's is)."""
    skin = outer_skin(base)
    fitted = morph.correspondence.fitted
    s, r, t, _ = similarity(fitted[skin], base.points[skin], rounds=0)
    return fitted @ r.T * s + t
