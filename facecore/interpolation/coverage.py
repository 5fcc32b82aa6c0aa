"""How much of A's skin a dense correspondence covers where B has a face (the dense-morph bound:
at least 95 %).

"Where B has a face" is the face area the landmarks bound, taken on A (the landmark pairs pin
A's contours onto B's, so it is B's face area as A's mesh has it):

- A's outer skin (``outer_skin``) inside the face oval (MediaPipe's 36-point contour from the
  hairline round the jaw), seen from the front in the face's own frame (``face_axes``): the
  surface a front view shows (not the back of the head, nor pockets behind the visible face: a
  mouth's cavity, an eye socket behind the lids, the inside of the nostrils);
- outside the eye and mouth openings (inside the lid contours and the inner lip contour there is
  no skin of B's to meet: eyeballs, a mouth's slit); an eye's opening is the hull of its lid
  contour, which a detector tracing one lid along the other (bare eye holes) does not shrink;
- whose counterpart on B is not on B's open border (a scan cut off above the chin has no face
  below its cut; a vertex that ends on the cut has no counterpart by construction);
- and not round an eye or the mouth that is open on one face and closed on the other (Lee
  Perry-Smith's closed eyes): there B has no open lids for A's to meet, and A keeps its own
  (open) lids by design (``correspondence._landmark_pairs``).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from ..actor import Actor
from ..errors import FaceError
from ..face.detect import detect_landmarks
from ..face.fit import face_axes
from ..face.mediapipe import GROUPS
from ..face.raster import Camera, rasterize
from .correspondence import (
    Correspondence,
    _border_edges,
    _landmark_pairs,
    boundary_vertices,
    outer_skin,
)

POCKET_DEPTH = 0.2   # interocular distances (18 mm on an adult): nostrils and lid folds, not the back of a head


def inside_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """(N,) bool: which (N, 2) points lie inside the closed (K, 2) polygon (even-odd rule,
    every point against every edge at once)."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    px, py = points[:, :1], points[:, 1:2]                    # (N, 1) against (K,) edges
    crosses = (a[:, 1] > py) != (b[:, 1] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = a[:, 0] + (py - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return (crosses & (px < x_at)).sum(axis=1) % 2 == 1


def face_area(actor: Actor) -> np.ndarray:
    """(V,) bool: the actor's skin inside its landmark-bounded face area, outside the eye and
    mouth openings (see the module docstring). FaceError when no face is detected on it."""
    marks = detect_landmarks(actor)
    axes = face_axes(marks.points, marks.on_face + 0.05)
    centre = marks.points.mean(axis=0)
    frame = (actor.points - centre) @ axes.T                   # (V, 3): right, up, forward
    lm = (marks.points - centre) @ axes.T
    oval = lm[GROUPS["face_oval"]]
    area = outer_skin(actor) & inside_polygon(frame[:, :2], oval[:, :2]) & _seen_from_front(actor, axes)
    for upper, lower in (("right_upper_lid", "right_lower_lid"), ("left_upper_lid", "left_lower_lid"),
                         ("inner_upper_lip", "inner_lower_lip")):
        opening = lm[np.r_[GROUPS[upper], GROUPS[lower][::-1]], :2]
        if upper.endswith("lid"):
            # an eye's opening is convex: its contour's hull. On a mesh with bare eye holes (the
            # MakeHuman head) the detector can trace half the upper lid along the lower one, and
            # the socket's inside, 35 mm behind the lids, was counted as face
            opening = opening[ConvexHull(opening).vertices]
        area &= ~inside_polygon(frame[:, :2], opening)
    return area


def _seen_from_front(actor: Actor, axes: np.ndarray, size: int = 384) -> np.ndarray:
    """(V,) bool: the vertices a front view (along the face's forward axis, ``axes`` (3, 3)
    rows right, up, forward) shows: none of the mesh lies in front of them."""
    behind, radius = _behind_front(actor, axes, size)
    return behind <= 0.01 * radius


def _behind_front(actor: Actor, axes: np.ndarray, size: int = 384) -> tuple[np.ndarray, float]:
    """((V,) how far each vertex lies behind the front-most surface of the mesh along its line
    of sight in a front view (``axes`` as ``_seen_from_front``; 0 where nothing is drawn), the
    view's radius), in the actor's unit."""
    points = actor.points
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    radius = float(np.linalg.norm(points - centre, axis=1).max()) * 1.02
    camera = Camera(axes, centre, radius, size)
    depth = rasterize(points, actor.faces, camera, layers=False).depth
    uvz = camera.project(points)
    col = np.clip(uvz[:, 0].astype(np.int64), 0, size - 1)
    row = np.clip(uvz[:, 1].astype(np.int64), 0, size - 1)
    front = depth[row, col]
    return np.where(np.isfinite(front), np.maximum(front - uvz[:, 2], 0.0), 0.0), radius


def face_pockets(actor: Actor) -> np.ndarray:
    """(V,) bool: the actor's skin in pockets behind its face: inside the face oval, hidden in a
    front view by the face itself, at most POCKET_DEPTH interocular distances behind it (the
    inner strips of the lid margins that turn in towards the eyeballs, the nostrils' insides,
    the folds in the mouth corners; not the back of the head). A scan of a face has nothing
    there for them to meet, and ``face_area`` leaves them out: the register job lets them
    follow the fit (``correspond(follow=...)``). FaceError when no face is detected."""
    marks = detect_landmarks(actor)
    axes = face_axes(marks.points, marks.on_face + 0.05)
    centre = marks.points.mean(axis=0)
    frame = (actor.points - centre) @ axes.T
    oval = ((marks.points - centre) @ axes.T)[GROUPS["face_oval"]]
    behind, radius = _behind_front(actor, axes)
    hidden = (behind > 0.01 * radius) & (behind <= POCKET_DEPTH * marks.interocular())
    return outer_skin(actor) & inside_polygon(frame[:, :2], oval[:, :2]) & hidden


def on_border(b: Actor, triangles: np.ndarray, barycentric: np.ndarray) -> np.ndarray:
    """(N,) bool: points on B's triangles (N,) at (N, 3) barycentric weights that lie on B's open
    border (on a border edge, or at a border corner)."""
    edges = _border_edges(b)[triangles] & (barycentric < 1e-9)
    corners = boundary_vertices(b)[b.faces[triangles]] & (barycentric > 1 - 1e-9)
    return edges.any(axis=1) | corners.any(axis=1)


def where_b_has_a_face(a: Actor, b: Actor, correspondence: Correspondence) -> np.ndarray:
    """(V_A,) bool: A's vertices where B has a face, the part ``face_coverage`` measures
    (``face_area`` of A, less the vertices whose counterpart is on B's border and, unless A and
    B share one mesh, A's own lids where B's eyes are closed)."""
    c = correspondence
    if c.covered.shape != (a.n_vertices,):
        raise FaceError(f"the correspondence has {c.covered.shape[0]} vertices, actor {a.name!r} {a.n_vertices}")
    where = face_area(a) & ~on_border(b, c.triangles, c.barycentric)
    if not c.identity:
        where &= ~_landmark_pairs(a, b)[2]     # A's own lids where B's eyes are closed
    return where


def face_coverage(a: Actor, b: Actor, correspondence: Correspondence, where: np.ndarray | None = None) -> float:
    """The share (0..1) of A's skin where B has a face (``where_b_has_a_face``, or the given
    (V_A,) ``where``) that the correspondence covers."""
    where = where_b_has_a_face(a, b, correspondence) if where is None else where
    if not where.any():
        raise FaceError(f"{a.name!r} has no skin where {b.name!r} has a face")
    return float(correspondence.covered[where].mean())
