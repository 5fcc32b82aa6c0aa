"""The head and neck of a mesh that holds more (a whole body, a bust): ``head_region``.

Sizes are in interocular distances d (outer eye corners), measured from the detected face,
in the face's own frame (``fit.face_axes``): an adult head is about 1.7 d wide, reaches 1.2 d
above the eyes and 1.4 d below them to the chin, and is 2.3 d deep.
"""
from __future__ import annotations

import numpy as np

from .._lazy import lazy_callable
from ..actor import Actor, derived
from ..errors import FaceError
from ..regions import Region
from .detect import FaceLandmarks, detect_landmarks
from .fit import face_axes

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
coo_matrix = lazy_callable("scipy.sparse", "coo_matrix")
connected_components = lazy_callable("scipy.sparse.csgraph", "connected_components")

# the head-and-neck box in the face frame, in interocular distances from the eyes' mid point:
# (x half width, y above the eyes, y below the eyes (the neck's cut), z behind the eyes)
HEAD_BOX = (1.25, 1.9, 2.6, 3.0)
# a mesh holds more than a head (a whole body, a bust) when over this share of its vertices
# lie outside the head box: MakeHuman's body 69 %, Lee's head and shoulders 7 %, the others 0
BODY_SHARE = 0.2


def head_region(actor: Actor, landmarks: FaceLandmarks | None = None) -> Region:
    """The head and neck as a Region: the vertices in a head-sized box about the detected face
    (``HEAD_BOX``, oriented by the face) that are connected, inside the box, to the face.

    Hands raised beside the head or clothes helpers are left out: they do not join the face
    within the box. The region's ``source`` is ``{"method": "head"}``, so
    ``fc.evaluate_selection`` finds the head again on another mesh.
    """
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    found = detect_landmarks(actor) if landmarks is None else landmarks
    inside = head_box(actor, found)
    f = actor.faces
    kept = inside[f].all(axis=1)
    edges = f[kept]
    n = actor.n_vertices
    graph = coo_matrix((np.ones(3 * len(edges)), (edges.ravel(), np.roll(edges, 1, axis=1).ravel())), shape=(n, n))
    labels = connected_components(graph, directed=False)[1]
    face_parts = np.unique(labels[found.vertices[found.on_face]] if found.on_face.any() else labels[found.vertices])
    chosen = inside & np.isin(labels, face_parts)
    return Region(np.flatnonzero(chosen), n, source={"method": "head"})


def head_box(actor: Actor, landmarks: FaceLandmarks | None = None) -> np.ndarray:
    """(V,) bool: the vertices inside the head-and-neck box about the detected face
    (``HEAD_BOX``, in the face's frame and interocular distances)."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    found = detect_landmarks(actor) if landmarks is None else landmarks
    axes = face_axes(found.points, found.on_face + 0.05)
    d = found.interocular()
    origin = 0.5 * (found.points[33] + found.points[263])
    q = (actor.points - origin) @ axes.T / d
    half, above, below, behind = HEAD_BOX
    return (np.abs(q[:, 0]) <= half) & (q[:, 1] <= above) & (q[:, 1] >= -below) & (q[:, 2] >= -behind)


def holds_body(actor: Actor, landmarks: FaceLandmarks | None = None) -> bool:
    """Whether the mesh holds more than a head and neck (a whole body, a bust): over
    ``BODY_SHARE`` of its vertices lie outside the head box about the detected face
    (``head_box``), so that ``crop_head`` is worth offering."""
    return float(head_box(actor, landmarks).mean()) < 1.0 - BODY_SHARE


def crop_head(actor: Actor, landmarks: FaceLandmarks | None = None) -> tuple[Actor, np.ndarray]:
    """``actor.subset(head_region(actor))`` with the detected landmarks carried over (so
    ``detect_landmarks`` on the head answers at once). Returns (head actor, (K,) original
    vertex numbers)."""
    found = detect_landmarks(actor) if landmarks is None else landmarks
    head, vertices = actor.subset(head_region(actor, found))
    moved = subset_landmarks(found, actor, vertices)
    if moved is not None:
        derived(head, ("face_landmarks", None), lambda: moved)
    return head, vertices


def subset_landmarks(landmarks: FaceLandmarks, actor: Actor, vertices: np.ndarray) -> FaceLandmarks | None:
    """The landmarks renumbered for ``actor.subset`` (None when a landmark's triangle was cut)."""
    new_index = np.full(actor.n_vertices, -1, dtype=np.int64)
    new_index[vertices] = np.arange(len(vertices))
    mapped = new_index[actor.faces]
    kept = (mapped >= 0).all(axis=1)
    face_index = np.full(len(actor.faces), -1, dtype=np.int64)
    face_index[kept] = np.arange(int(kept.sum()))
    triangles = face_index[landmarks.triangles]
    if (triangles < 0).any():
        return None
    rendered = None if landmarks.rendered is None else landmarks.rendered[kept]
    return FaceLandmarks(landmarks.points, triangles, landmarks.barycentric, new_index[landmarks.vertices],
                         landmarks.confidence, landmarks.on_face, landmarks.iris, landmarks.presence, landmarks.view,
                         landmarks.camera, landmarks.pixels, len(vertices), rendered)
