"""Detecting the 468 MediaPipe Face Mesh landmarks on a mesh: ``detect_landmarks``.

The mesh is rendered (``raster``: shaded, with its vertex colours), the face is found on the
pictures with BlazeFace, cropped with the roll that levels the eyes, and Face Mesh runs on the
crop; a second crop, fitted to what the first pass found, gives the final points. Each 2D point
is put on the surface by its camera ray (orthographic: the rays are the pixels' lines of
sight): the front-most hit, unless the model's depth says a hit behind it is the one it saw
(eyelashes in front of a lid, hair strands). Points whose ray hits nothing, hits far from
where the model puts it (through the slit of an open mouth), or grazes a silhouette (the jaw
line seen from the front) are kept but marked off ``on_face``: the surface vertex nearest the
model's 3D guess, or, for face-oval points the model sees on the face's outline, the
occluding contour nearest their ray. The iris model then finds the
two iris centres and refines the lid contours between the eye corners.

Where the face is not in front (+Z), the six axis views are searched, each turned by 0, 90,
180 and 270 degrees in the picture, and on whole bodies windows of the views: the face found
with the best score wins.
"""
from __future__ import annotations

import dataclasses
import functools
import logging
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from ..actor import Actor, derived
from ..errors import FaceError
from . import models
from .mediapipe import GROUPS, MULTIPIE_PAIRS, N_POINTS
from .fit import face_axes, shape_error
from .raster import Camera, Raster, barycentric_in, rasterize, triangle_reach, vertex_normals

log = logging.getLogger(__name__)

# view name -> (direction the face looks, i.e. towards the camera; the picture's up)
VIEWS: Mapping[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = MappingProxyType({
    "+Z": ((0, 0, 1), (0, 1, 0)), "-Z": ((0, 0, -1), (0, 1, 0)),
    "+X": ((1, 0, 0), (0, 1, 0)), "-X": ((-1, 0, 0), (0, 1, 0)),
    "+Y": ((0, 1, 0), (0, 0, -1)), "-Y": ((0, -1, 0), (0, 0, 1)),
})

DETECT_SIZE = 256        # whole-mesh pictures for BlazeFace
DETECT_MARGIN = 1.8      # ... with room around the mesh (BlazeFace misses a face filling its picture)
WINDOW_SIZE = 384        # pictures whose windows are searched when the face is small (a body)
FIRST_SIZE = 192         # the first crop, at Face Mesh's input size
FINAL_SIZE = 384         # the second crop, rendered at twice the input (anti-aliased input, finer hits)
CROP_SCALE = 1.5         # MediaPipe's margin around the detection or landmark box
IRIS_SCALE = 2.3         # MediaPipe's eye crop: 2.3 times the corner-to-corner distance
MIN_DETECTION = 0.5
MIN_PRESENCE = 0.9       # real faces rendered score about 1; a shaded sphere about 0.6
MAX_SHAPE_ERROR = 0.115  # RMS to the canonical face / interocular: faces 0.04 (0.1 a cut scan), spheres 0.12
EDGE_REACH = 0.03        # how far (interocular distances) a face-oval point looks for the near side of its edge
                         # or for the occluding contour nearest its ray
OUTLINE = GROUPS["face_oval"]
MIN_VERTICES = 300       # fewer cannot model a face (MediaPipe's canonical face has 468)
FRONTAL_ANGLE = 8.0      # degrees: a face turned further from the camera is looked at again, straight on
BACKGROUND = 0.0

# (person's side, outer corner, inner corner, mirrored): the iris model is trained on one eye;
# the other is mirrored into it
_EYES = (("right", 33, 133, False), ("left", 263, 362, True))
# the Face Mesh points of the iris model's first 16 contour points, per eye (MediaPipe's
# update_face_landmarks_calculator): the lower lid corner to corner, then the upper lid inside
EYE_CONTOURS = {"right": np.array([33, 7, 163, 144, 145, 153, 154, 155, 133, 246, 161, 160, 159, 158, 157, 173]),
                "left": np.array([263, 249, 390, 373, 374, 380, 381, 382, 362, 466, 388, 387, 386, 385, 384, 398])}


def _axes(view: str, roll: float = 0.0) -> np.ndarray:
    """(3, 3) camera rotation (rows right, up, towards the viewer) for a named view turned by
    ``roll`` radians (the picture's axes turn counter-clockwise by ``roll``)."""
    towards, up = (np.asarray(a, dtype=np.float64) for a in VIEWS[view])
    right = np.cross(up, towards)
    c, s = np.cos(roll), np.sin(roll)
    return np.stack([c * right + s * up, -s * right + c * up, towards])


def _rolled(rotation: np.ndarray, angle: float) -> np.ndarray:
    """The camera rotation turned about its viewing axis by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    right, up, towards = rotation
    return np.stack([c * right + s * up, -s * right + c * up, towards])


@dataclass(frozen=True, eq=False)
class FaceLandmarks:
    """The 468 MediaPipe Face Mesh landmarks placed on an actor's surface.

    Point i is Face Mesh landmark i (the numbering of MediaPipe's canonical face), so two
    faces' landmarks correspond point by point. Lengths are in the actor's unit.

    points : (468, 3) float, on the surface;  triangles : (468,) int, the triangle each lies
    on;  barycentric : (468, 3) float, its coordinates in that triangle (``points`` =
    barycentric-weighted corners);  vertices : (468,) int, the nearest corner vertex;
    confidence : (468,) float in [0, 1];  on_face : (468,) bool, the hit is trustworthy (the
    ray met the skin where the model expects it, not through an open mouth's slit or grazing
    the jaw's silhouette);  iris : (2, 3) float, the iris centres (person's right, left) on the
    surface of the eyes;  presence : float in [0, 1], Face Mesh's face-presence score;
    view : str, the axis view in which the face was found looking ("+Z": towards +Z);
    camera : the final crop's orthographic camera (rows of ``camera.rotation``: the face's
    right, up and looking direction as the detector saw it);  pixels : (468, 2) float, the
    points in that crop's picture (``camera.size`` pixels square);  n_vertices : int, the
    vertex count of the actor they were detected on;  rendered : (F,) bool or None, the
    triangles the detector rendered when it hid some (helper geometry in front of a body's
    face: only the mesh's largest connected part is rendered then), None for all.

    ``groups`` maps names to index arrays into the 468 (``facecore.face.mediapipe.GROUPS``);
    ``group(name)`` gives their points, ``multipie_68()`` the 68 Multi-PIE points,
    ``rig_landmarks()`` the vertex numbers under the names the rest of facecore uses;
    ``moved(...)`` places points elsewhere on the surface (dragging a landmark), and
    ``transformed(...)`` follows the mesh through a similarity.
    """

    points: np.ndarray
    triangles: np.ndarray
    barycentric: np.ndarray
    vertices: np.ndarray
    confidence: np.ndarray
    on_face: np.ndarray
    iris: np.ndarray
    presence: float
    view: str
    camera: Camera = field(repr=False)
    pixels: np.ndarray = field(repr=False)
    n_vertices: int = 0
    rendered: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self):
        for name in ("points", "triangles", "barycentric", "vertices", "confidence", "on_face", "iris", "pixels",
                     "rendered"):
            if getattr(self, name) is None:
                continue
            value = np.array(getattr(self, name), copy=True)
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def groups(self) -> Mapping[str, np.ndarray]:
        """Name -> (k,) indices into the 468 (MediaPipe's lists; see ``mediapipe.GROUPS``)."""
        return GROUPS

    def group(self, name: str) -> np.ndarray:
        """(k, 3) the points of a named group, in its documented order."""
        if name not in GROUPS:
            raise FaceError(f"unknown landmark group {name!r}; use one of {', '.join(GROUPS)}")
        return self.points[GROUPS[name]]

    def multipie_68(self) -> np.ndarray:
        """(68, 3) the 68 Multi-PIE (dlib / iBUG) points, 0-based in their usual order, through
        the usual MediaPipe correspondence (a point, or the mean of two)."""
        return 0.5 * (self.points[MULTIPIE_PAIRS[:, 0]] + self.points[MULTIPIE_PAIRS[:, 1]])

    def interocular(self) -> float:
        """The distance between the outer eye corners (points 33 and 263), actor units."""
        return float(np.linalg.norm(self.points[263] - self.points[33]))

    def transformed(self, rotation: np.ndarray, scale: float, translation: np.ndarray) -> "FaceLandmarks":
        """The landmarks of the same mesh after p -> scale * rotation @ p + translation (the
        surface coordinates stay, the positions move with the mesh)."""
        r = np.asarray(rotation, dtype=np.float64)
        t = np.asarray(translation, dtype=np.float64)
        move = lambda p: scale * p @ r.T + t  # noqa: E731
        cam = Camera(self.camera.rotation @ r.T, move(self.camera.center[None])[0],
                     self.camera.half_width * scale, self.camera.size)
        return FaceLandmarks(move(self.points), self.triangles, self.barycentric, self.vertices, self.confidence,
                             self.on_face, move(self.iris), self.presence, self.view, cam, self.pixels,
                             self.n_vertices, self.rendered)

    def moved(self, actor: Actor, indices, triangles, barycentric) -> "FaceLandmarks":
        """The landmarks with some points placed elsewhere on ``actor``'s surface (a designer's
        correction): indices (K,) into the 468, triangles (K,) of ``actor.faces`` and
        barycentric (K, 3) coordinates in them. The points, nearest vertices follow; the moved
        points are trusted (``on_face``, confidence 1)."""
        if actor.n_vertices != self.n_vertices:
            raise FaceError(f"the landmarks were detected on {self.n_vertices} vertices, the actor has {actor.n_vertices}")
        idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        tri = np.asarray(triangles, dtype=np.int64).reshape(-1)
        w = np.asarray(barycentric, dtype=np.float64).reshape(-1, 3)
        if not (len(idx) == len(tri) == len(w)) or (idx < 0).any() or (idx >= N_POINTS).any():
            raise FaceError("moved needs as many indices (0-467), triangles and barycentric rows")
        if (tri < 0).any() or (tri >= len(actor.faces)).any() or (w < -1e-9).any() or not np.allclose(w.sum(axis=1), 1):
            raise FaceError("moved needs triangles of the actor and barycentric rows of non-negative weights summing to 1")
        corners = actor.faces[tri]
        where = np.einsum("kj,kjd->kd", w, actor.points[corners])
        nearest = corners[np.arange(len(tri)), np.argmin(np.linalg.norm(actor.points[corners] - where[:, None], axis=2), axis=1)]
        fields = {name: np.array(getattr(self, name)) for name in
                  ("points", "triangles", "barycentric", "vertices", "confidence", "on_face")}
        fields["points"][idx], fields["triangles"][idx], fields["barycentric"][idx] = where, tri, w
        fields["vertices"][idx], fields["confidence"][idx], fields["on_face"][idx] = nearest, 1.0, True
        return dataclasses.replace(self, **fields)

    def rig_landmarks(self, actor: Actor | None = None) -> dict[str, int]:
        """Vertex numbers under facecore's landmark names (``RIG_LANDMARKS`` and those of
        ``key_levels``: eye corners, lid mid points, mouth corners, lip margins, nose tip,
        chin, jaw hinges, nasion, menton, subnasale, brows, pupils, forehead).

        The pupils are the vertices nearest the iris centres: with ``actor`` (the mesh they
        were detected on) the nearest of all vertices, else the nearest landmark's vertex.
        With ``actor`` the lip margins are the vertices nearest a fifth of the way from the
        inner lip contour's middle to the outer one's, so they stay apart on a closed mouth.
        """
        v = self.vertices
        names = {
            "right_eye_outer": 33, "right_eye_inner": 133, "left_eye_outer": 263, "left_eye_inner": 362,
            "right_upper_eyelid": 159, "right_lower_eyelid": 145, "left_upper_eyelid": 386,
            "left_lower_eyelid": 374, "mouth_right": 61, "mouth_left": 291, "upper_lip": 13, "lower_lip": 14,
            "nose_tip": 4, "chin": 199, "menton": 152, "nasion": 168, "subnasale": 2,
            "jaw_right": 234, "jaw_left": 454, "right_brow_inner": 107, "right_brow_middle": 105,
            "right_brow_outer": 70, "left_brow_inner": 336, "left_brow_middle": 334, "left_brow_outer": 300,
            "forehead": 10,
        }
        marks = {name: int(v[index]) for name, index in names.items()}
        # the lid contours, outer to inner corner: the rig closes each lid vertex by the
        # opening measured between these at its place along the eye
        for side in ("right", "left"):
            for part in ("upper", "lower"):
                for k, index in enumerate(GROUPS[f"{side}_{part}_lid"]):
                    marks[f"{side}_{part}_lid_{k}"] = int(v[index])
        # the inner lip contours, right to left corner: the rig splits the lips between them
        for part in ("upper", "lower"):
            for k, index in enumerate(GROUPS[f"inner_{part}_lip"]):
                marks[f"inner_{part}_lip_{k}"] = int(v[index])
        if actor is not None:
            if actor.n_vertices != self.n_vertices:
                raise FaceError(f"the landmarks were detected on {self.n_vertices} vertices, "
                                f"the actor has {actor.n_vertices}")
            nearest = np.argmin(((actor.points[None] - self.iris[:, None]) ** 2).sum(axis=2), axis=1)
        else:
            nearest = v[np.argmin(((self.points[None] - self.iris[:, None]) ** 2).sum(axis=2), axis=1)]
        marks["right_pupil"], marks["left_pupil"] = int(nearest[0]), int(nearest[1])
        if actor is not None:
            # a closed mouth's inner lip points meet on one vertex: the lip landmarks go a fifth
            # of the way out towards the outer contour, onto each lip's own margin
            for name, inner, outer in (("upper_lip", 13, 0), ("lower_lip", 14, 17)):
                target = 0.8 * self.points[inner] + 0.2 * self.points[outer]
                marks[name] = int(np.argmin(((actor.points - target) ** 2).sum(axis=1)))
        return marks


# ---------------------------------------------------------------------------------------------
# pictures


def _frame(points: np.ndarray, rotation: np.ndarray, margin: float = 1.08) -> tuple[np.ndarray, float]:
    """Centre (3,) and half width of the square window that holds the projected points."""
    q = points @ rotation.T
    lo, hi = q.min(axis=0), q.max(axis=0)
    centre = 0.5 * (lo + hi) @ rotation
    return centre, 0.5 * margin * float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-12))


def _resample(image: np.ndarray, centre: np.ndarray, side: float, n: int, flip: bool = False) -> np.ndarray:
    """(n, n, 3) bilinear samples of a square of ``side`` pixels about ``centre`` (u, v);
    mirrored left-right when ``flip``."""
    steps = (np.arange(n) + 0.5) / n * side - 0.5 * side
    u = centre[0] + (steps[::-1] if flip else steps)
    v = centre[1] + steps
    vv, uu = np.meshgrid(v - 0.5, u - 0.5, indexing="ij")  # pixel centres are at +0.5
    # imported here: scipy.ndimage is a noticeable part of the editor's start-up
    from scipy import ndimage

    return np.stack([ndimage.map_coordinates(image[:, :, c], [vv, uu], order=1, mode="constant", cval=BACKGROUND)
                     for c in range(3)], axis=-1)


def _downsample(image: np.ndarray, factor: int) -> np.ndarray:
    """(S / factor, S / factor, 3) means of factor x factor blocks of an (S, S, 3) picture (sums
    of strided slices: several times faster than a mean over the axes of a reshape)."""
    s = image.shape[0] // factor
    total = np.zeros((s, s, image.shape[2]))
    for dy in range(factor):
        for dx in range(factor):
            total += image[dy: s * factor: factor, dx: s * factor: factor]
    return total * (1.0 / (factor * factor))


class _Scene:
    """The actor's arrays and normals, computed once for every picture of one detection.

    keep : (F,) bool, the triangles to render (all by default); ``face_ids`` maps the scene's
    triangles back to the actor's. normals : (V, 3) the actor's vertex normals when already
    computed (a scene of whole connected parts has the same normals as the whole mesh).
    """

    def __init__(self, actor: Actor, keep: np.ndarray | None = None, normals: np.ndarray | None = None):
        self.points = actor.points
        self.face_ids = np.arange(len(actor.faces)) if keep is None else np.flatnonzero(keep)
        # the whole mesh's arrays as they are (a copy of every row costs as much as a picture)
        self.faces = actor.faces if keep is None else np.take(actor.faces, self.face_ids, axis=0)
        self.colors = actor.colors
        self.normals = vertex_normals(self.points, self.faces) if normals is None else normals
        self._components = _components(actor) if keep is None else _components(actor)[self.face_ids]
        self._vertex_components = _vertex_components(actor)
        self._reach = None

    def components(self) -> np.ndarray:
        """(F,) the connected part of the mesh each rendered triangle belongs to."""
        return self._components

    def nearest_vertices(self, part: int, targets: np.ndarray) -> np.ndarray:
        """(K,) for (K, 3) targets the nearest vertex of one connected part. A few points
        against every vertex (|p|^2 - 2 p.t, chunked): cheaper than building a k-d tree of a
        dense mesh for them (a few dozen lost points a detection)."""
        vertices = np.flatnonzero(self._vertex_components == part)  # a part is whole in every scene
        p = np.take(self.points, vertices, axis=0)
        squared = np.einsum("ij,ij->i", p, p)
        targets = np.asarray(targets, dtype=np.float64).reshape(-1, 3)
        best = np.empty(len(targets), dtype=np.int64)
        for lo in range(0, len(targets), 64):  # chunks of targets bound the (64, V) distances
            t = targets[lo: lo + 64]
            best[lo: lo + 64] = np.argmin(squared[None, :] - 2.0 * (t @ p.T), axis=1)
        return vertices[best]

    def vertex_triangle(self) -> np.ndarray:
        """(V,) one rendered triangle at each vertex (0 for vertices in none)."""
        if not hasattr(self, "_vertex_triangle"):
            owner = np.zeros(len(self.points), dtype=np.int64)
            owner[self.faces.ravel()] = np.repeat(np.arange(len(self.faces)), 3)
            self._vertex_triangle = owner
        return self._vertex_triangle

    def render(self, camera: Camera, layers: bool = False, crop: bool = False) -> Raster:
        """The raster of a camera; ``crop`` for a window on part of the mesh, where triangles
        outside it are dropped first."""
        return rasterize(self.points, self.faces, camera, self.colors, self.normals, BACKGROUND, layers,
                         reach=self.reach if crop else None)

    def reach(self) -> np.ndarray:
        """(F,) ``triangle_reach`` of the rendered triangles (computed on first use)."""
        if self._reach is None:
            self._reach = triangle_reach(self.points, self.faces)
        return self._reach


def _vertex_components(actor: Actor) -> np.ndarray:
    """(V,) the connected part of the actor's mesh each vertex belongs to (cached; a vertex in
    no triangle is a part of its own)."""
    def compute():
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        f = actor.faces
        n = actor.n_vertices
        graph = coo_matrix((np.ones(2 * len(f)), (np.r_[f[:, 0], f[:, 1]], np.r_[f[:, 1], f[:, 2]])), shape=(n, n))
        return connected_components(graph, directed=False)[1]

    return derived(actor, "vertex_components", compute)


def _components(actor: Actor) -> np.ndarray:
    """(F,) the connected part of the actor's mesh each triangle belongs to (cached)."""
    return derived(actor, "triangle_components", lambda: _vertex_components(actor)[actor.faces[:, 0]])


# ---------------------------------------------------------------------------------------------
# finding the face


@dataclass(frozen=True)
class _Candidate:
    score: float
    view: str
    camera: Camera  # the first crop's camera: eyes levelled, 1.5 times the detection box


def _candidates(camera: Camera, picture: np.ndarray, centre_px: np.ndarray, side_px: float, view: str) -> list:
    """BlazeFace on a square window of a picture, tried in the four quarter turns; each face
    becomes the camera of a crop around it."""
    window = _resample(picture, centre_px, side_px, 128) if side_px != 128 or picture.shape[0] != 128 else picture
    found = []
    for quarter in range(4):
        turned = np.rot90(window, quarter)
        for face in models.detect_faces(turned, MIN_DETECTION):
            keys = np.vstack([face["keypoints"], 0.5 * (face["box"][:2] + face["box"][2:])[None]])
            for _ in range(quarter):  # undo np.rot90: (u', v') = (v, S - u)  ->  (u, v) = (S - v', u')
                keys = np.stack([128.0 - keys[:, 1], keys[:, 0]], axis=1)
            pixels = centre_px + (keys - 64.0) * (side_px / 128.0)
            plane = camera.pixel_to_plane(pixels)
            eyes = plane[1] - plane[0]  # right eye -> left eye: the levelled picture's +x
            roll = float(np.arctan2(eyes[1], eyes[0]))
            size = max(face["box"][2] - face["box"][0], face["box"][3] - face["box"][1]) * side_px / 128.0 / camera.scale
            centre = camera.world_of_plane(plane[6:7])[0]
            crop = Camera(_rolled(camera.rotation, roll), centre, 0.5 * CROP_SCALE * size, FIRST_SIZE)
            found.append(_Candidate(face["score"], view, crop))
    return found


def _search(scene: _Scene, views) -> list[_Candidate]:
    """Faces on whole-mesh pictures of the views; windows of finer pictures if none."""
    found = []
    pictures = {}
    for view in views:
        rotation = _axes(view)
        centre, half = _frame(scene.points, rotation, DETECT_MARGIN)
        camera = Camera(rotation, centre, half, DETECT_SIZE)
        picture = scene.render(camera).image
        middle = np.array([0.5 * DETECT_SIZE] * 2)
        # the whole picture, and its middle: a mesh that is all face needs the margin around it
        for side in (DETECT_SIZE, DETECT_SIZE * 1.08 / DETECT_MARGIN):
            found += _candidates(camera, picture, middle, side, view)
        pictures[view] = (rotation, centre, half / DETECT_MARGIN * 1.08)
    if found:
        return sorted(found, key=lambda c: -c.score)
    for view, (rotation, centre, half) in pictures.items():  # a small face: a body, a bust far away
        camera = Camera(rotation, centre, half, WINDOW_SIZE)
        raster = scene.render(camera)
        covered = raster.triangle >= 0
        if _convexity(covered) > 0.85:  # a head sticks out of a body's outline; a ball has none
            continue
        side = WINDOW_SIZE / 3  # BlazeFace's 128 pixels; a body's head is 40 % of the window
        steps = np.arange(side / 2, WINDOW_SIZE - side / 2 + 1, side / 2)
        for v in steps:
            for u in steps:
                lo = np.array([u, v]) - side / 2
                window = covered[int(lo[1]): int(lo[1] + side), int(lo[0]): int(lo[0] + side)]
                # a head in a window has background around it; full or empty windows hold no face
                if 0.1 < window.mean() < 0.9:
                    found += _candidates(camera, raster.image, np.array([u, v]), side, view)
        if found:
            break
    return sorted(found, key=lambda c: -c.score)


def _convexity(mask: np.ndarray) -> float:
    """The area of a silhouette over the area of its convex hull (1 for a convex outline)."""
    from scipy.spatial import ConvexHull, QhullError

    rows, cols = np.nonzero(mask)
    if len(rows) < 10:
        return 1.0
    corners = np.concatenate([np.stack([cols + dx, rows + dy], axis=1) for dx in (0, 1) for dy in (0, 1)])
    try:
        return float(len(rows) / ConvexHull(corners).volume)
    except QhullError:
        return 1.0


# ---------------------------------------------------------------------------------------------
# landmarks on a crop


def _mesh_on(scene: _Scene, camera: Camera, layers: bool = False):
    """Render the crop and run Face Mesh: the raster, (468, 2) pixels of the raster's picture,
    (468,) the model's depth in world units (larger = nearer), presence."""
    raster = scene.render(camera, layers, crop=True)
    factor = camera.size // 192
    picture = raster.image if factor == 1 else _downsample(raster.image, factor)
    mesh, presence = models.face_mesh(picture.astype(np.float32))
    pixels = mesh[:, :2] * factor
    nearness = -mesh[:, 2] * factor / camera.scale
    return raster, pixels, nearness, presence


def _refit(camera: Camera, pixels: np.ndarray, size: int) -> Camera:
    """The crop MediaPipe takes from landmarks: levelled on the outer eye corners, the
    bounding square of the points in that frame, 1.5 times larger."""
    plane = camera.pixel_to_plane(pixels)
    eyes = plane[263] - plane[33]
    rotation = _rolled(camera.rotation, float(np.arctan2(eyes[1], eyes[0])))
    world = camera.world_of_plane(plane)
    q = (world - camera.center) @ rotation.T
    lo, hi = q[:, :2].min(axis=0), q[:, :2].max(axis=0)
    centre = camera.center + np.r_[0.5 * (lo + hi), 0.0] @ rotation
    return Camera(rotation, centre, 0.5 * CROP_SCALE * float(max(hi - lo)), size)


def _near_side(raster: Raster, pixels: np.ndarray, radius: float) -> np.ndarray:
    """(N, 2) the pixels moved onto the nearest surface within ``radius`` pixels: a contour
    point lies on an occluding edge (the jaw over the neck), and its ray may pass just behind."""
    size = raster.camera.size
    r = int(np.ceil(radius))
    offsets = np.array([(dx, dy) for dy in range(-r, r + 1) for dx in range(-r, r + 1) if dx * dx + dy * dy <= radius ** 2])
    spots = np.clip(np.floor(pixels).astype(np.int64)[:, None, :] + offsets[None], 0, size - 1)
    depth = raster.depth[spots[..., 1], spots[..., 0]]
    best = np.argmax(depth - 1e-9 * (offsets ** 2).sum(axis=1)[None], axis=1)  # the nearest, then the closest
    moved = spots[np.arange(len(pixels)), best] + 0.5
    keep = np.isneginf(depth.max(axis=1))
    return np.where(keep[:, None], pixels, moved)


def _occluding_edges(raster: Raster, jump: float, keep: np.ndarray) -> np.ndarray:
    """(S, S) bool: the near side of the picture's occluding edges, the ``keep`` pixels whose
    front hit has a 4-neighbour more than ``jump`` (world units) deeper or no hit at all (the
    jaw over the neck, a face's outline against the background)."""
    depth = raster.depth
    size = depth.shape[0]
    padded = np.pad(depth, 1, constant_values=-np.inf)
    edge = np.zeros(depth.shape, dtype=bool)
    for dy, dx in ((0, 1), (2, 1), (1, 0), (1, 2)):
        edge |= padded[dy: dy + size, dx: dx + size] < depth - jump
    return edge & keep & np.isfinite(depth)


def _onto_contour(raster: Raster, edges: np.ndarray, pixels: np.ndarray, own_depth: np.ndarray, radius: float,
                  jump: float) -> tuple[np.ndarray, np.ndarray]:
    """The occluding contour nearest each of (N, 2) pixels within ``radius`` pixels, on a
    surface not more than ``jump`` behind the pixel's own front hit (``own_depth`` (N,), -inf
    where its ray misses): (N, 2) the contour pixels' centres and (N,) bool, one was found."""
    size = raster.camera.size
    r = int(np.ceil(radius))
    offsets = np.array([(dx, dy) for dy in range(-r, r + 1) for dx in range(-r, r + 1) if dx * dx + dy * dy <= radius ** 2])
    spots = np.clip(np.floor(pixels).astype(np.int64)[:, None, :] + offsets[None], 0, size - 1)
    u, v = spots[..., 0], spots[..., 1]
    usable = edges[v, u] & (raster.depth[v, u] >= own_depth[:, None] - jump)
    best = np.argmin(np.where(usable, (offsets ** 2).sum(axis=1)[None], np.iinfo(np.int64).max), axis=1)
    rows = np.arange(len(pixels))
    return spots[rows, best] + 0.5, usable[rows, best]


def _on_surface(scene: _Scene, raster: Raster, pixels: np.ndarray, nearness: np.ndarray):
    """Cast each point's ray: (triangle, barycentric, point, confidence, on_face)."""
    camera = raster.camera
    size = camera.size
    iod_px = float(np.linalg.norm(pixels[263] - pixels[33]))
    seen = pixels
    pixels = pixels.copy()
    pixels[OUTLINE] = _near_side(raster, pixels[OUTLINE], EDGE_REACH * iod_px)
    pix = np.clip(np.floor(pixels).astype(np.int64), 0, size - 1)
    flat = pix[:, 1] * size + pix[:, 0]
    missed = raster.triangle.reshape(-1)[flat] < 0
    if missed.any():  # off the mesh: take the nearest covered pixel
        from scipy import ndimage

        _, (rows, cols) = ndimage.distance_transform_edt(raster.triangle < 0, return_indices=True)
        flat = np.where(missed, rows.reshape(-1)[flat] * size + cols.reshape(-1)[flat], flat)
    start, stop = raster.layer_start[flat], raster.layer_start[flat + 1]
    count = stop - start
    if (count == 0).all():
        raise FaceError("no face found: the crop around the face shows no surface")
    depth_front = raster.layer_depth[np.minimum(start, len(raster.layer_depth) - 1)]
    # the model's depths are relative: pin them on the front-most hits of the skin it sees best
    good = (count > 0) & (raster.normal_dot.reshape(-1)[flat] > 0.5)
    use = good if good.sum() >= 20 else count > 0
    # depth ~ offset + gain * model depth, fitted on those hits and refitted without the worst
    gain, offset = 1.0, float(np.median((depth_front - nearness)[use]))
    for _ in range(2):
        residual = np.abs(depth_front - (offset + gain * nearness))
        inlier = use & (residual <= np.percentile(residual[use], 75))
        if inlier.sum() >= 20:
            gain, offset = np.polyfit(nearness[inlier], depth_front[inlier], 1)
            gain = float(np.clip(gain, 0.5, 2.0))
            offset = float(np.median((depth_front - gain * nearness)[inlier]))
    expected = offset + gain * nearness
    plane = camera.pixel_to_plane(pixels)
    iod = float(np.linalg.norm(plane[263] - plane[33]))
    # about 11 mm on an adult: the model's depth is loose (its median error is about 5 % of the
    # interocular); the hits it must reject (through a mouth's slit, past a silhouette) are deeper
    tolerance = 0.12 * iod
    k = int(count.max())
    layer = np.minimum(start[:, None] + np.arange(k)[None], len(raster.layer_depth) - 1)
    valid = np.arange(k)[None] < count[:, None]
    component = scene.components()[raster.layer_triangle[layer]]
    # the skin is the connected part most of the face's front-most hits fall on: eyelashes,
    # eyeballs, teeth and hair cards are parts of their own in front of or behind it
    front_parts = component[:, 0][good & (count > 0)]
    skin = np.bincount(front_parts if len(front_parts) else component[:, 0]).argmax()
    on_skin = valid & (component == skin)
    has_skin = on_skin.any(axis=1)
    choice = np.where(has_skin, np.argmax(on_skin, axis=1), 0)  # the front-most skin hit
    rows = np.arange(len(pixels))
    triangle = raster.layer_triangle[layer[rows, choice]]
    hit_depth = np.where(valid[rows, choice], raster.layer_depth[layer[rows, choice]], -np.inf)
    # a ray grazing a silhouette (the jaw seen from the front) easily hits the neck behind: stricter there
    grazing = raster.normal_dot.reshape(-1)[flat] < 0.35
    agreeing = has_skin & (np.abs(hit_depth - expected) < np.where(grazing, 0.6, 1.5) * tolerance)
    weights = barycentric_in(scene.points, scene.faces, camera, triangle, pixels)
    points = np.einsum("nj,njd->nd", weights, scene.points[scene.faces[triangle]])
    lost = missed | ~agreeing
    if lost.any():  # no hit where the model sees the point: the surface vertex nearest its 3D guess
        guess = camera.world_of_plane(plane[lost]) + np.outer(expected[lost], camera.rotation[2])
        vertex = scene.nearest_vertices(skin, guess)
        triangle[lost] = scene.vertex_triangle()[vertex]
        corner = scene.faces[triangle[lost]] == vertex[:, None]
        weights[lost] = corner / corner.sum(axis=1, keepdims=True)
        points[lost] = scene.points[vertex]
    contour = np.zeros(len(pixels), dtype=bool)
    contour[OUTLINE] = lost[OUTLINE]
    if contour.any():
        # a face-oval point the model sees on the face's outline, whose ray grazes or just misses
        # the silhouette: the occluding contour nearest its ray where the model's depth puts it
        # behind that contour, hidden (the canonical face's depth, 9-13 % of the interocular
        # behind ICT's jaw on its sides). Occluding:
        # a neighbour deeper than the tolerance, as a hit past a silhouette is. The jaw's contour
        # may lie in front of what the ray hits (the neck under it), not behind (an ear's rim
        # behind the cheek it grazes)
        skin_pixels = (raster.triangle >= 0) & (scene.components()[np.maximum(raster.triangle, 0)] == skin)
        edges = _occluding_edges(raster, tolerance, skin_pixels)
        index = np.flatnonzero(contour)
        spot = np.clip(np.floor(seen[index]).astype(np.int64), 0, size - 1)
        own = raster.depth[spot[:, 1], spot[:, 0]]
        at, found = _onto_contour(raster, edges, seen[index], own, EDGE_REACH * iod_px, tolerance)
        spot = np.floor(at).astype(np.int64)
        found &= raster.depth[spot[:, 1], spot[:, 0]] > expected[index]  # the model's point would be hidden
        index, at = index[found], at[found]
        if len(index):
            on = raster.triangle[np.floor(at[:, 1]).astype(np.int64), np.floor(at[:, 0]).astype(np.int64)]
            triangle[index] = on
            weights[index] = barycentric_in(scene.points, scene.faces, camera, on, at)
            points[index] = np.einsum("nj,njd->nd", weights[index], scene.points[scene.faces[on]])
    normals = np.einsum("nj,njd->nd", weights, scene.normals[scene.faces[triangle]])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    facing = np.abs(normals @ camera.rotation[2])
    agreement = np.exp(-(((hit_depth - expected) / tolerance) ** 2))
    confidence = np.where(lost, 0.0, np.clip(facing / 0.35, 0.0, 1.0) * agreement)
    on_face = ~lost & (facing > 0.2) & (np.abs(hit_depth - expected) < tolerance)
    return triangle, weights, points, confidence, on_face


def _eyes(raster: Raster, pixels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The iris model on each eye of the final crop: the refined (468, 2) pixels (its lid
    contours replace Face Mesh's) and (2, 2) iris centre pixels (right, left)."""
    refined = pixels.copy()
    centres = []
    for side, outer, inner, flip in _EYES:
        centre = 0.5 * (pixels[outer] + pixels[inner])
        side_px = IRIS_SCALE * float(np.linalg.norm(pixels[outer] - pixels[inner]))
        crop = _resample(raster.image, centre, side_px, 64, flip=flip)
        contour, iris = models.iris(crop.astype(np.float32))

        def back(points):  # crop pixels -> raster pixels
            u = points[:, 0] / 64.0 * side_px
            u = side_px - u if flip else u
            return centre + np.stack([u, points[:, 1] / 64.0 * side_px], axis=1) - 0.5 * side_px

        # its first 16 points are the lids: the lower contour corner to corner, then the upper one
        lids = np.r_[1:8, 9:16]  # the corners stay Face Mesh's: the iris model's lie in the canthi's shadow
        refined[EYE_CONTOURS[side][lids]] = back(contour[lids])
        centres.append(back(iris[:1])[0])
    return refined, np.array(centres)


def _irises(scene: _Scene, raster: Raster, centres: np.ndarray) -> np.ndarray:
    """(2, 3) the iris centres (right, left) cast onto the surface."""
    pix = np.clip(np.floor(centres).astype(np.int64), 0, raster.camera.size - 1)
    triangle = raster.triangle[pix[:, 1], pix[:, 0]]
    if (triangle < 0).any():  # an eye without surface under its centre: the front-most anywhere
        triangle = np.where(triangle < 0, raster.triangle.max(), triangle)
    weights = barycentric_in(scene.points, scene.faces, raster.camera, triangle, centres)
    return np.einsum("nj,njd->nd", weights, scene.points[scene.faces[triangle]])


def detect_landmarks(actor: Actor, view: str | None = None) -> FaceLandmarks:
    """The 468 MediaPipe Face Mesh landmarks of the face on ``actor``'s surface.

    view : None (the default) looks from the front (+Z) first and searches the six axis views
        (each at four quarter turns, then windows of them for a small face such as a whole
        body's) when the face is not found there; a name of ``VIEWS`` ("+Z", "-Y", ...)
        searches that view only.

    Cached per actor (actors are immutable). Raises ``FaceError("no face found ...")`` when no
    view shows a face (a sphere, a cube, a blob), never landmarks in nonsense places.
    """
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    if view is not None and view not in VIEWS:
        raise FaceError(f"unknown view {view!r}; use one of {', '.join(VIEWS)}")
    if len(actor.faces) == 0:
        raise FaceError(f"no face found on {actor.name or 'the actor'}: it has no triangles to render")
    extent = np.ptp(actor.points, axis=0)
    if actor.n_vertices < MIN_VERTICES or extent.min() <= 0.01 * extent.max():
        # the coarsest face mesh there is (MediaPipe's canonical) has 468 vertices, and a flat
        # sheet shows no shaded face: answer at once rather than search every view
        raise FaceError(f"no face found on {actor.name or 'the actor'}: {actor.n_vertices} vertices spanning "
                        f"{extent.round(3).tolist()} cannot hold a face")
    return derived(actor, ("face_landmarks", view), lambda: _detect(actor, view))


def _plausible(result: FaceLandmarks) -> bool:
    return result.presence >= MIN_PRESENCE and shape_error(result.points) <= MAX_SHAPE_ERROR


def _detect(actor: Actor, view: str | None) -> FaceLandmarks:
    whole = _Scene(actor)
    parts = np.bincount(_components(actor))
    scenes = [lambda: whole]
    if len(parts) > 1:  # helper geometry may hide the face (a body's clothes helpers): the largest part alone
        # built only when needed; whole parts keep the whole mesh's vertex normals
        largest = functools.lru_cache(maxsize=1)(
            lambda: _Scene(actor, _components(actor) == parts.argmax(), whole.normals))
        scenes.append(largest)
    tried = []
    orders = [[view]] if view is not None else [["+Z"], [v for v in VIEWS if v != "+Z"]]
    best = None
    for views in orders:  # the front first, with and without helpers, then the other views
        for make_scene in scenes:
            scene = make_scene()
            candidates = _search(scene, views)
            tried += [v for v in views if v not in tried]
            for candidate in candidates[:3]:
                result = _frontal(scene, _landmarks(scene, candidate))
                if _plausible(result) and (best is None or result.presence > best.presence):
                    best, best_scene = result, scene
                if best is not None and best.presence > 0.95:
                    break
            if best is not None:
                break
        if best is not None:
            break
    if best is None:
        raise FaceError(f"no face found on {actor.name or 'the actor'}: none of the {', '.join(tried)} views "
                        "shows one")
    rendered = None
    if len(best_scene.face_ids) < len(actor.faces):
        rendered = np.zeros(len(actor.faces), dtype=bool)
        rendered[best_scene.face_ids] = True
    return FaceLandmarks(**{**best.__dict__, "n_vertices": actor.n_vertices, "rendered": rendered})


def _frontal(scene: _Scene, result: FaceLandmarks, rounds: int = 3) -> FaceLandmarks:
    """Look again, straight at the face, while it was found turned away from the camera (the
    model sees a frontal face best, and the rays then hit the skin squarely). A face seen from
    far round the side gives a rough pose, so this repeats until the pose holds."""
    for _ in range(rounds):
        if result.presence < MIN_PRESENCE:
            return result
        axes = face_axes(result.points, result.on_face + 0.05)
        if axes[2] @ result.camera.rotation[2] >= np.cos(np.radians(FRONTAL_ANGLE)):
            return result
        centre = result.points[result.on_face].mean(axis=0) if result.on_face.any() else result.points.mean(axis=0)
        camera = Camera(axes, centre, result.camera.half_width, FIRST_SIZE)
        again = _landmarks(scene, _Candidate(result.presence, result.view, camera))
        if again.presence < result.presence - 0.05:
            return result
        result = again
    return result


def _landmarks(scene: _Scene, candidate: _Candidate) -> FaceLandmarks:
    _, pixels, _, presence = _mesh_on(scene, candidate.camera)
    camera = _refit(candidate.camera, pixels, FINAL_SIZE)
    raster, pixels, nearness, presence2 = _mesh_on(scene, camera, layers=True)
    pixels, iris_pixels = _eyes(raster, pixels)
    triangle, weights, points, confidence, on_face = _on_surface(scene, raster, pixels, nearness)
    corners = scene.faces[triangle]
    distance = np.linalg.norm(scene.points[corners] - points[:, None], axis=2)
    nearest = corners[np.arange(N_POINTS), np.argmin(distance, axis=1)]
    iris = _irises(scene, raster, iris_pixels)
    return FaceLandmarks(points, scene.face_ids[triangle], weights, nearest, confidence * presence2, on_face, iris,
                         float(presence2), candidate.view, camera, pixels, len(scene.points))
