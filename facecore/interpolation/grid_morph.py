"""The design's inbetweens of two faces whose meshes differ (design: shape interpolation).

Both faces are sliced by corresponding planes and resampled into grids; grids of different
sizes are put in correspondence row by row and column by column, then blended. This is
``fc.Morph(a, b, method="grid")``, kept exactly as the design describes it (for its figures and
for comparison); the default morph is the dense correspondence of ``morph.py``.
"""
from __future__ import annotations

import numpy as np

from .._lazy import lazy_callable
from .. import _validate as v
from ..actor import Actor, frozen
from ..errors import FaceError, stop_if_cancelled
from ..landmarks import estimate_landmarks, key_levels
from ..regions import Region
from ..selection import resolve_anchor, select_connected
from .bands import BANDS, band_levels, band_planes, checked_levels
from .grid import Grid, default_start, generate_grid
from .planes import MAX_PLANES

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
cKDTree = lazy_callable("scipy.spatial", "cKDTree")

CARICATURE_LIMIT = 0.5  # t may go this far beyond [0, 1] (exaggeration, "caricature")


def correspondence(count_a: int, count_b: int) -> np.ndarray:
    """For each of the ``count_a`` rows (or columns) of the bigger grid, the row of the smaller.

    With 1-based i, row i of the bigger grid matches row
    f = trunc(((count_b - 1) i + count_a - count_b) / (count_a - 1)) of the smaller one (the
    design's formula; the same rule serves columns with m). Returns the 0-based (count_a,)
    int64 array f - 1. count_a must be >= count_b >= 1.
    """
    count_a, count_b = v.whole_number(count_a, "count_a", 1), v.whole_number(count_b, "count_b", 1)
    if count_a < count_b:
        raise FaceError(f"count_a must be the bigger count: got count_a={count_a} < count_b={count_b}")
    if count_a == 1:
        return np.zeros(1, dtype=np.int64)
    i = np.arange(1, count_a + 1, dtype=np.int64)
    return ((count_b - 1) * i + count_a - count_b) // (count_a - 1) - 1  # exact integer trunc


def _matched_indices(size_a: int, size_b: int) -> tuple[np.ndarray, np.ndarray]:
    if size_a >= size_b:
        return np.arange(size_a), correspondence(size_a, size_b)
    return correspondence(size_b, size_a), np.arange(size_b)


def corresponding_points(grid_a: Grid, grid_b: Grid) -> tuple[np.ndarray, np.ndarray, tuple]:
    """Both grids brought to the larger size in each direction: (V (N, M, 3), W (N, M, 3),
    (rows_a, rows_b, cols_a, cols_b))."""
    (na, ma), (nb, mb) = grid_a.shape, grid_b.shape
    rows_a, rows_b = _matched_indices(na, nb)
    cols_a, cols_b = _matched_indices(ma, mb)
    va = grid_a.points[rows_a][:, cols_a]
    wb = grid_b.points[rows_b][:, cols_b]
    return va, wb, (rows_a, rows_b, cols_a, cols_b)


def inbetween(grid_a: Grid, grid_b: Grid, t: float) -> Grid:
    """The inbetween grid u = v + t (w - v) (the design's text drops the t).

    It has the larger size of the two in each direction; t = 0 gives grid A exactly, t = 1
    grid B's points at the corresponding indices; t may reach CARICATURE_LIMIT beyond [0, 1].
    """
    if not isinstance(grid_a, Grid) or not isinstance(grid_b, Grid):
        raise FaceError("inbetween needs two Grids")
    t = v.number(t, "t", -CARICATURE_LIMIT, 1.0 + CARICATURE_LIMIT)
    va, wb, (rows_a, _, cols_a, _) = corresponding_points(grid_a, grid_b)
    points = wb.copy() if t == 1.0 else va + t * (wb - va)  # exact at both ends
    structure = grid_a if grid_a.shape == points.shape[:2] else None
    if structure is not None:
        return structure.with_points(points)
    piece = grid_a.piece[rows_a][:, cols_a]
    colors = None if grid_a.colors is None else grid_a.colors[rows_a][:, cols_a]
    regions = {k: w[rows_a][:, cols_a] for k, w in grid_a.region_weights.items()}
    return Grid(points, piece, colors=colors, region_weights=regions)


class GridMorph:
    """Everything needed to inbetween actor A and actor B, computed once.

    Both faces are cut by horizontal planes placed band by band at each face's own landmark
    heights (so mouth rows meet mouth rows), resampled with ``spacing`` into ``m`` points, and
    B is normalised into A's frame (nose tips aligned, scaled by the nasion-to-chin height).
    ``at(t)`` blends the grids and undoes the normalisation progressively, so at(0) is A's
    grid and at(1) is B's grid in B's own frame.

    ``progress(fraction)`` (optional) hears how far the set-up is; ``cancel()`` (optional)
    returning True stops it with ``Cancelled``, checked once a plane and between the stages (the
    nricp fit is one call and runs to its end).
    """

    METHODS = ("grid", "nricp")

    def __init__(self, actor_a, actor_b, planes: int = 64, m: int = 96, spacing: str = "normalized",
                 region="skin", method: str = "grid", levels_a=None, levels_b=None, start_a=None, start_b=None,
                 progress=None, cancel=None):
        for name, actor in (("actor_a", actor_a), ("actor_b", actor_b)):
            if not isinstance(actor, Actor):
                raise FaceError(f"{name} must be an Actor, got {type(actor).__name__}")
        planes = v.whole_number(planes, "planes", 14, MAX_PLANES, " (two per band at least)")
        if method not in self.METHODS:
            raise FaceError(f"method must be one of {', '.join(self.METHODS)}, got {method!r}")
        if method == "nricp" and spacing == "spanning":
            raise FaceError("method 'nricp' fits a surface and needs every grid point on it: use spacing "
                            "'normalized' or 'paper' (spanning puts points across the holes)")
        self.actor_a, self.actor_b = actor_a, actor_b
        self.params = {"planes": int(planes), "m": int(m), "spacing": spacing,
                       "region": region if isinstance(region, str) or region is None else None, "method": method}
        levels_a = band_levels(actor_a) if levels_a is None else checked_levels(levels_a, "levels_a")
        levels_b = band_levels(actor_b) if levels_b is None else checked_levels(levels_b, "levels_b")
        self.levels = (levels_a, levels_b)
        borders = np.r_[actor_a.points[:, 1].max(), levels_a, actor_a.points[:, 1].min()]
        counts = np.maximum(2, np.round(planes * -np.diff(borders) / np.ptp(borders))).astype(int)
        ka, kb = key_levels(actor_a), key_levels(actor_b)
        self.scale = (ka["nasion"] - ka["menton"]) / (kb["nasion"] - kb["menton"])
        self.tip_a, self.tip_b = _nose_tip(actor_a), _nose_tip(actor_b)
        regions = [_slicing_region(actor_a, region), _slicing_region(actor_b, region)]
        faces = (actor_a, actor_b)
        levels = (levels_a, levels_b)

        def cuts():
            """Both faces' planes, keeping the rows whose plane cuts both sliced surfaces."""
            planes, rows, keep = [], None, None
            for k in (0, 1):
                cut, rows = band_planes(faces[k], levels[k], counts, regions[k])
                f = np.asarray(faces[k].faces)
                f_y = faces[k].points[f[regions[k].mask()[f].all(axis=1)], 1]
                lo_y, hi_y = f_y.min(axis=1), f_y.max(axis=1)
                hits = np.array([np.any((lo_y < pl.origin[1]) & (hi_y >= pl.origin[1])) for pl in cut])
                keep = hits if keep is None else keep & hits
                planes.append(cut)
            return [[pl for pl, ok in zip(cut, keep) if ok] for cut in planes], rows[keep]

        starts = [v.vertex_or_point(resolve_anchor(face, given, name), face.points, name) if given is not None
                  else default_start(face) for face, given, name in ((actor_a, start_a, "start_a"),
                                                                      (actor_b, start_b, "start_b"))]
        self.starts = tuple(np.asarray(st, dtype=float) for st in starts)

        def grid(k, planes):
            return generate_grid(faces[k], planes[k], m, self.starts[k], spacing=spacing, region=regions[k],
                                 cancel=cancel)

        def stage(fraction):
            stop_if_cancelled(cancel, "the morph")
            if progress is not None:
                progress(float(fraction))

        stage(0.0)
        planes_ab, self.band_of_row = cuts()
        stage(0.15)
        grid_a = grid(0, planes_ab)
        stage(0.5)
        grid_b = grid(1, planes_ab)
        stage(0.85)
        self.grid_a, self.grid_b = grid_a, grid_b
        self._slice_regions = regions
        self._v = self.grid_a.points
        self._w = (self.grid_b.points - self.tip_b) * self.scale + self.tip_a   # B in A's frame
        pa, pb = self.grid_a.piece, self.grid_b.piece
        both = Grid(self._v, np.where((pa < 0) | (pb < 0), -1, pa * 100_000 + pb))   # -1: inside a hole of either
        faces = both.triangles("quad") if method == "grid" else self.grid_a.triangles("quad")
        faces = self._cut_between_lips(faces)
        if method == "nricp":
            self._w = self._register(faces)
            stage(0.95)
        self._delta = self._w - self._v
        faces.setflags(write=False)
        self._faces = faces
        self._colors_a = np.clip(self.grid_a.colors.reshape(-1, 3), 0, 1)
        self._colors_b = np.clip(self.grid_b.colors.reshape(-1, 3), 0, 1)
        self._regions = self._grid_regions()
        flat = self._v.reshape(-1, 3)
        tree = cKDTree(flat)
        inside = self._slice_regions[0]
        self._landmarks = {name: int(tree.query(actor_a.points[i])[1]) for name, i in actor_a.landmarks.items()
                           if i in inside}
        self.ring = bool(np.all(np.linalg.norm(self._v[:, 0] - self._v[:, -1], axis=1) < 1e-6 * np.ptp(flat)))
        self._parts = self._separate_parts(len(flat))
        stage(1.0)

    PARTS = ("right_eyeball", "left_eyeball")

    def _cut_between_lips(self, faces: np.ndarray) -> np.ndarray:
        """(F', 3) the grid's triangles without those that join the upper lip to the lower: the
        faces' mouths are cuts, so the inbetween's mouth can open too (either face's rig says
        which lip a grid point comes from)."""
        keep = np.ones(len(faces), dtype=bool)
        for grid in (self.grid_a, self.grid_b):
            up, low = grid.region_weights.get("upper_lip"), grid.region_weights.get("lower_lip")
            if up is None or low is None:
                continue
            up, low = np.asarray(up).reshape(-1), np.asarray(low).reshape(-1)
            side = np.where(np.maximum(up, low) > 0.2, np.sign(up - low), 0.0)[faces]
            keep &= ~((side > 0).any(axis=1) & (side < 0).any(axis=1))
        return faces[keep] if not keep.all() else faces

    def _separate_parts(self, offset: int) -> dict:
        """Eyeballs both faces have with the same mesh (the built-ins do) ride along: their
        points blend vertex by vertex and are appended after the grid's points."""
        a, b = self.actor_a, self.actor_b
        parts = {}
        for name in self.PARTS:
            ra, rb = a.regions.get(name), b.regions.get(name)
            if ra is None or rb is None or len(ra) != len(rb):
                continue
            fa, fb = np.asarray(a.faces), np.asarray(b.faces)
            local_a, local_b = np.full(a.n_vertices, -1), np.full(b.n_vertices, -1)
            local_a[ra.indices] = np.arange(len(ra))
            local_b[rb.indices] = np.arange(len(rb))
            tri_a = local_a[fa[ra.mask()[fa].all(axis=1)]]
            tri_b = local_b[fb[rb.mask()[fb].all(axis=1)]]
            if tri_a.shape != tri_b.shape or not np.array_equal(tri_a, tri_b):
                continue
            w = (np.asarray(b.points)[rb.indices] - self.tip_b) * self.scale + self.tip_a
            parts[name] = {"v": np.asarray(a.points)[ra.indices], "w": w, "faces": tri_a + offset,
                           "colors_a": np.asarray(a.shown_colors)[ra.indices], "colors_b": np.asarray(b.shown_colors)[rb.indices],
                           "landmarks": {k: int(local_a[i]) + offset for k, i in a.landmarks.items() if i in ra}}
            offset += len(ra)
        return parts

    def _register(self, faces: np.ndarray) -> np.ndarray:
        """(n, m, 3) A's grid surface fitted onto B (in A's frame) by non-rigid ICP (Amberg),
        with the landmarks both faces have pinned to each other."""
        import trimesh  # only the nricp method needs it (trimesh costs 0.3 s to import)

        source = trimesh.Trimesh(self._v.reshape(-1, 3), faces, process=False)
        b = self.actor_b
        target_points = (np.asarray(b.points) - self.tip_b) * self.scale + self.tip_a
        target = trimesh.Trimesh(target_points, np.asarray(b.faces)[self._slice_regions[1].mask()[b.faces].all(axis=1)],
                                 process=False)
        flat = self._v.reshape(-1, 3)
        tree = cKDTree(flat)
        shared = [k for k in self.actor_a.landmarks if k in b.landmarks and self.actor_a.landmarks[k] in
                  self._slice_regions[0] and b.landmarks[k] in self._slice_regions[1]]
        size = float(np.ptp(flat, axis=0).max())
        kwargs = {}
        if shared:
            kwargs = {"source_landmarks": np.array([int(tree.query(self.actor_a.points[self.actor_a.landmarks[k]])[1])
                                                    for k in shared]),
                      "target_positions": target_points[[b.landmarks[k] for k in shared]]}
        fitted = trimesh.registration.nricp_amberg(
            source, target, steps=[[0.02, 3, 0.5, 10], [0.007, 3, 0.5, 10], [0.002, 3, 0.5, 10]],
            eps=1e-4 * size, distance_threshold=0.1 * size, **kwargs)
        return np.asarray(fitted).reshape(self._v.shape)

    def correspondence_error(self) -> np.ndarray:
        """(n*m,) how much the correspondence stretches the surface at each grid point: the
        mean |log(length in B / length in A)| of the grid edges around it (0 = no distortion),
        for the app to colour."""
        v, w = self._v, self._w
        err = np.zeros(v.shape[:2])
        count = np.zeros(v.shape[:2])
        for axis in (0, 1):
            dv = np.linalg.norm(np.diff(v, axis=axis), axis=2)
            dw = np.linalg.norm(np.diff(w, axis=axis), axis=2)
            ok = (dv > 0) & (dw > 0)
            e = np.where(ok, np.abs(np.log(np.where(ok, dw, 1.0) / np.where(ok, dv, 1.0))), 0.0)
            for side in (0, 1):
                sl = [slice(None), slice(None)]
                sl[axis] = slice(side, side + e.shape[axis])
                err[tuple(sl)] += e
                count[tuple(sl)] += ok
        return (err / np.maximum(count, 1)).reshape(-1)

    def record(self) -> dict:
        """A JSON-able description for project files (the grids are recomputed on load)."""
        return {"a": self.actor_a.name, "b": self.actor_b.name, **self.params,
                "levels_a": self.levels[0].tolist(), "levels_b": self.levels[1].tolist(),
                "start_a": self.starts[0].tolist(), "start_b": self.starts[1].tolist()}

    @classmethod
    def from_record(cls, project, record: dict, **options) -> "GridMorph":
        """The Morph a project's record describes (see ``record``); ``options``: ``progress``,
        ``cancel``."""
        try:
            a, b = project.actors[record["a"]], project.actors[record["b"]]
            params = {k: record[k] for k in ("planes", "m", "spacing", "region", "method", "levels_a", "levels_b",
                                             "start_a", "start_b") if k in record}
        except (KeyError, TypeError) as exc:
            raise FaceError(f"morph record {record!r} names no actor or lacks {exc}") from None
        return cls(a, b, **params, **options)

    def _grid_regions(self) -> dict:
        n, m = self.grid_a.shape
        out = {}
        for k, name in enumerate(BANDS):
            mask = np.repeat(self.band_of_row == k, m)
            if mask.any():
                out[name] = Region.from_mask(mask, {"method": "region", "name": name})
        for name, w in self.grid_a.region_weights.items():
            mask = w.reshape(-1) >= 0.5
            if mask.any() and name not in out:
                out[name] = Region.from_mask(mask, {"method": "region", "name": name})
        return out

    def region_weights(self, name: str, n_points: int | None = None) -> tuple[np.ndarray | None, np.ndarray | None]:
        """((N,), (N,)) region ``name``'s weights at the grid points of A's and of B's grid (zero
        on the separate parts appended after them; N = ``n_points``, default the grid's size);
        None where a face lacks the region."""
        n = self.shape[0] * self.shape[1] if n_points is None else n_points

        def padded(grid):
            w = grid.region_weights.get(name)
            if w is None:
                return None
            out = np.zeros(n)
            flat = np.asarray(w, dtype=float).reshape(-1)
            out[: len(flat)] = flat
            return out

        return padded(self.grid_a), padded(self.grid_b)

    @property
    def sliced(self) -> tuple:
        """(Region of A, Region of B): what of each face was sliced into its grid."""
        return tuple(self._slice_regions)

    @property
    def parts(self) -> dict:
        """The bands and named regions a composition can give their own t, on the grid's points."""
        return dict(self._regions)

    @property
    def shape(self) -> tuple[int, int]:
        """(n, m) of the morph's grids: profiles by points per profile."""
        return self.grid_a.shape

    def t_field(self, t: float, weights: dict | None = None, feather: float = 2.0) -> np.ndarray:
        """(n, m) the t of every grid point: ``t``, with each named part's own t blended in
        over a Gaussian feather of ``feather`` grid cells (composition by parts)."""
        n, m = self.shape
        field = np.full((n, m), float(t))
        for name, part_t in (weights or {}).items():
            if name not in self._regions:
                raise FaceError(f"no band or region {name!r}; the parts are: {', '.join(self._regions)}")
            part_t = v.number(part_t, f"weights[{name!r}]", -CARICATURE_LIMIT, 1 + CARICATURE_LIMIT)
            mask = self._regions[name].mask().reshape(n, m).astype(float)
            if feather > 0:
                # imported here: scipy.ndimage costs start-up time
                from scipy.ndimage import gaussian_filter

                mask = gaussian_filter(mask, sigma=feather, mode=("nearest", "wrap" if self.ring else "nearest"))
            field += mask * (part_t - field)
        return field

    def points_at(self, t: float, weights: dict | None = None, feather: float = 2.0) -> np.ndarray:
        """(n*m, 3) the inbetween points: u = v + t (w - v), then A's frame eased to B's."""
        t = v.number(t, "t", -CARICATURE_LIMIT, 1 + CARICATURE_LIMIT)
        if weights:
            field = self.t_field(t, weights, feather)[..., None]
            blended = self._v + field * self._delta
            frame_t = field
        else:
            blended = self._v + t * self._delta
            frame_t = t
        # undo the normalisation as t goes to 1: scale about A's tip, then move the tip to B's
        scale = 1.0 + frame_t * (1.0 / self.scale - 1.0)
        tip = self.tip_a + frame_t * (self.tip_b - self.tip_a)
        return ((blended - self.tip_a) * scale + tip).reshape(-1, 3)

    def at(self, t: float, weights: dict | None = None, feather: float = 2.0, name: str | None = None):
        """The inbetween Actor at t (0 = A, 1 = B) with colours, landmarks and regions;
        ``weights`` gives named bands or regions their own t (composition by parts)."""
        points = self.points_at(t, weights, feather)
        tc = float(np.clip(t, 0.0, 1.0))
        colors = self._colors_a + tc * (self._colors_b - self._colors_a)
        faces, landmarks, regions = self._faces, self._landmarks, self._regions
        if self._parts:
            te = float((weights or {}).get("eyes", t))
            scale = 1.0 + te * (1.0 / self.scale - 1.0)
            tip = self.tip_a + te * (self.tip_b - self.tip_a)
            extra = [((p["v"] + te * (p["w"] - p["v"])) - self.tip_a) * scale + tip for p in self._parts.values()]
            points = np.vstack([points] + extra)
            colors = np.vstack([colors] + [p["colors_a"] + tc * (p["colors_b"] - p["colors_a"])
                                           for p in self._parts.values()])
            faces, landmarks, regions = self._with_parts(len(points))
        label = name or f"{self.actor_a.name}-{self.actor_b.name} {100 * t:.0f}%"
        v.finite_result(points, f"the morph at t = {t}")
        return Actor.from_frozen(frozen(points), faces, frozen(colors), landmarks=landmarks, regions=regions,
                                 name=label)

    def _with_parts(self, n_points: int):
        """Faces, landmarks and regions of the grid plus the separate parts (cached)."""
        if getattr(self, "_parts_cache", None) is None or self._parts_cache[0] != n_points:
            faces = frozen(np.vstack([self._faces] + [p["faces"] for p in self._parts.values()]))
            landmarks = dict(self._landmarks)
            regions = {k: Region(r.indices, n_points, None if r.is_hard else r.weights, r.source)
                       for k, r in self._regions.items()}
            start = self._v.shape[0] * self._v.shape[1]
            for name, p in self._parts.items():
                landmarks.update(p["landmarks"])
                regions[name] = Region(np.arange(start, start + len(p["v"])), n_points,
                                       source={"method": "region", "name": name})
                start += len(p["v"])
            self._parts_cache = (n_points, faces, landmarks, regions)
        return self._parts_cache[1:]


def _slicing_region(actor, region):
    """What to slice: the named region if the actor has it (the built-ins' "skin"), else the
    actor's largest connected part (a scan's face without its eyeballs, teeth or inner parts)."""
    if isinstance(region, str) and region in actor.regions:
        return actor.regions[region]
    if region is not None and not isinstance(region, str):
        return region
    return select_connected(actor)


def _nose_tip(actor) -> np.ndarray:
    """(3,) the nose tip: the landmark, or found from the geometry."""
    index = actor.landmarks.get("nose_tip")
    if index is None:
        index = estimate_landmarks(actor)["nose_tip"]
    return np.asarray(actor.points[index], dtype=float)


def compose_grid(base, parts: dict, feather: float = 2.0, planes: int = 64, m: int = 96, cancel=None):
    """A new actor from parts of several faces: ``parts`` = {band or region name: source actor}.

    Every source is brought onto the base's grid (a Morph from the base to it, in the base's
    frame) and each part takes the source's shape over its band or region, feathered over
    ``feather`` grid cells so the seams are smooth. The skin colours stay the base's (a nose
    from B, not B's complexion). ``cancel`` : see ``GridMorph``.
    """
    if not parts:
        raise FaceError("parts is empty: give at least one {part name: source actor}")
    morphs = {}
    result = None
    colours = None
    for part, source in parts.items():
        key = id(source)
        if key not in morphs:
            morphs[key] = GridMorph(base, source, planes=planes, m=m, cancel=cancel)
        morph = morphs[key]
        if result is None:
            result = morph._v.copy()
            colours = morph._colors_a.copy().reshape(result.shape)
        weight = morph.t_field(0.0, {part: 1.0}, feather)[..., None]
        result += weight * morph._delta
    first = next(iter(morphs.values()))
    name = f"{base.name} + " + ", ".join(f"{p} of {s.name}" for p, s in parts.items())
    points, colours = result.reshape(-1, 3), np.clip(colours.reshape(-1, 3), 0, 1)
    faces, landmarks, regions = first._faces, first._landmarks, first._regions
    if first._parts:  # the base's own eyeballs
        points = np.vstack([points] + [p["v"] for p in first._parts.values()])
        colours = np.vstack([colours] + [p["colors_a"] for p in first._parts.values()])
        faces, landmarks, regions = first._with_parts(len(points))
    v.finite_result(points, "the composition")
    return Actor.from_frozen(frozen(points), faces, frozen(colours), landmarks=landmarks, regions=regions, name=name)
