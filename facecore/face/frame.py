"""Bringing a face into the project frame, in millimetres: ``normalize_face``.

The project frame (README, "Conventions"): millimetres, +Y up, the face looks towards +Z, the
actor's left is +X, the sagittal plane is x = 0 and y = 0 is at eye level. Depth: the outer
eye corners' mid point lies at z = 0.72 times the interocular distance, as on the built-in
heads (whose origin is about the head's centre).

The pose comes from the detected landmarks (``fit.face_axes``: the canonical fit refined by a
symmetry fit); the unit is the one of ``UNITS`` that gives the outer eye corners an adult's
distance (about 90 mm). A scan keeps its real size: only the unit changes.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import numpy as np

from ..actor import Actor, derived
from ..errors import FaceError
from ..operations import apply_transform
from ..regions import Region
from ..transforms import rotation_vector
from .detect import FaceLandmarks, detect_landmarks
from .fit import face_axes, midline_offset

log = logging.getLogger(__name__)

# unit -> millimetres per unit. Decimetres are there because MakeHuman's meshes use them.
UNITS = {"mm": 1.0, "cm": 10.0, "dm": 100.0, "m": 1000.0, "inch": 25.4}
ADULT_INTEROCULAR_MM = 90.0  # outer eye corners (exocanthion to exocanthion), adult mean
HUMAN_INTEROCULAR_MM = (65.0, 125.0)  # outside this no unit gives a human face: say so
SCALED = "scaled"  # the "unit" of a file with none of human size: scaled to an average face
EYE_DEPTH = 0.72  # z of the eye corners' mid point over the interocular distance (built-ins)


@dataclass(frozen=True, eq=False)
class Similarity:
    """p -> scale * rotation @ p + translation, and what it was found from.

    rotation : (3, 3) proper rotation;  scale : float > 0 (the unit's millimetres);
    translation : (3,) millimetres;  unit : the file's unit ("mm", "cm", "dm", "m", "inch", or
    "scaled" when none gives a human size and the face was sized to an average one);
    view : the axis view the face was found looking in ("+Z", "-Y", ...).
    """

    rotation: np.ndarray
    scale: float
    translation: np.ndarray
    unit: str = "mm"
    view: str = "+Z"

    def apply(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) points in the file's frame -> (N, 3) in the project frame."""
        return self.scale * np.asarray(points, dtype=np.float64) @ self.rotation.T + self.translation

    def inverse(self) -> "Similarity":
        """The similarity that undoes this one."""
        r = self.rotation.T
        return Similarity(r, 1.0 / self.scale, -(r @ self.translation) / self.scale, self.unit, self.view)

    @property
    def rotation_vector(self) -> np.ndarray:
        """(3,) axis times angle (radians)."""
        return rotation_vector(self.rotation)

    @property
    def angle(self) -> float:
        """The rotation's angle in degrees."""
        return float(np.degrees(np.linalg.norm(self.rotation_vector)))

    def matrix(self) -> np.ndarray:
        """(4, 4) homogeneous matrix."""
        out = np.eye(4)
        out[:3, :3] = self.scale * self.rotation
        out[:3, 3] = self.translation
        return out

    def describe(self) -> str:
        """In words, e.g. "face found looking -Y; unit: cm -> mm; turned 90° about X"."""
        r = self.rotation_vector
        angle = self.angle
        if angle < 0.05:
            turn = "not turned"
        else:
            axis = r / np.linalg.norm(r)
            main = int(np.argmax(np.abs(axis)))
            if abs(axis[main]) > 0.99:
                turn = f"turned {angle:.0f}° about {'-' if axis[main] < 0 else ''}{'XYZ'[main]}"
            else:
                turn = f"turned {angle:.1f}° about ({axis[0]:.2f}, {axis[1]:.2f}, {axis[2]:.2f})"
        if self.unit == SCALED:
            unit = f"none of human size, scaled to an average face ({self.scale:.4g} mm per unit)"
        else:
            unit = "mm" if self.unit == "mm" else f"{self.unit} -> mm"
        return f"face found looking {self.view}; unit: {unit}; {turn}"


def detect_unit(interocular: float) -> tuple[str, float]:
    """The unit (name, mm per unit) of ``UNITS`` that makes an interocular distance (outer eye
    corners, in the file's unit) nearest an adult's 90 mm, on a log scale. When even the best
    leaves the face outside the human range (65-125 mm) the file has no real unit (Lee
    Perry-Smith's eyes are 1.69 units apart): it is ``("scaled", 90 / interocular)``, sized to
    an average face, with a logged warning that says so."""
    if not np.isfinite(interocular) or interocular <= 0:
        raise FaceError(f"the interocular distance must be positive, got {interocular}")
    name = min(UNITS, key=lambda u: abs(np.log(interocular * UNITS[u] / ADULT_INTEROCULAR_MM)))
    size = interocular * UNITS[name]
    if not HUMAN_INTEROCULAR_MM[0] <= size <= HUMAN_INTEROCULAR_MM[1]:
        scale = ADULT_INTEROCULAR_MM / interocular
        log.warning("no unit gives this face a human size: its eyes are %.3g units apart (%s would make "
                    "them %.0f mm); scaled to an average face (%.0f mm between the outer eye corners, "
                    "%.4g mm per unit)", interocular, name, size, ADULT_INTEROCULAR_MM, scale)
        return SCALED, scale
    return name, UNITS[name]


def _snapped(rotation: np.ndarray, degrees: float) -> np.ndarray:
    """The nearest signed axis permutation when within ``degrees`` of ``rotation``."""
    if degrees <= 0:
        return rotation
    axes = np.zeros((3, 3))
    axes[np.arange(3), np.argmax(np.abs(rotation), axis=1)] = np.sign(rotation[np.arange(3), np.argmax(np.abs(rotation), axis=1)])
    if abs(np.linalg.det(axes) - 1.0) > 1e-9:
        return rotation
    angle = np.degrees(np.arccos(np.clip((np.trace(axes.T @ rotation) - 1) / 2, -1, 1)))
    return axes if angle <= degrees else rotation


def face_similarity(landmarks: FaceLandmarks, unit: str | None = None, snap_degrees: float = 3.0) -> Similarity:
    """The similarity that brings detected landmarks' face into the project frame, in mm.

    unit : the file's unit, or None to find it from the interocular distance (``detect_unit``);
    snap_degrees : a pose within this many degrees of the axes is taken as exactly on them
        (meshes made in a frame of their own, such as ICT's or MakeHuman's, stay unturned);
        0 keeps the fitted rotation as it is.
    """
    if not isinstance(landmarks, FaceLandmarks):
        raise FaceError(f"landmarks must be FaceLandmarks, got {type(landmarks).__name__}")
    points = landmarks.points
    weights = landmarks.on_face + 0.05
    rotation = _snapped(face_axes(points, weights), snap_degrees)
    if unit is None:
        unit, scale = detect_unit(landmarks.interocular())
    elif unit not in UNITS:
        raise FaceError(f"unknown unit {unit!r}; use one of {', '.join(UNITS)}")
    else:
        scale = UNITS[unit]
    moved = scale * points @ rotation.T
    eyes = moved[[33, 133, 263, 362]]
    x0 = scale * midline_offset(points, rotation, weights)
    iod = scale * landmarks.interocular()
    z0 = 0.5 * (moved[33, 2] + moved[263, 2]) - EYE_DEPTH * iod
    translation = -np.array([x0, eyes[:, 1].mean(), z0])
    return Similarity(rotation, float(scale), translation, unit, landmarks.view)


def wound_outward(actor: Actor, landmarks: FaceLandmarks) -> tuple[Actor, FaceLandmarks]:
    """The actor, in the frame (looking +Z), with its triangles wound so that its face's front
    faces out, and the landmarks with their barycentric coordinates following the corners.

    A mesh wound the other way round (VTK's fran scan) has every normal pointing into the head:
    the editor drew its face as the dark inside of a cavity, and the morph's matching, which
    compares normals, found almost none of it on another face. The test is the triangles the
    trusted landmarks lie on: their area-weighted normals must point forward (+Z). Returns
    (actor, landmarks), the same objects when the winding is already outward.
    """
    trusted = landmarks.on_face if landmarks.on_face.any() else np.ones(len(landmarks.triangles), bool)
    corners = actor.points[actor.faces[landmarks.triangles[trusted]]]            # (K, 3, 3)
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    if normals[:, 2].sum() >= 0.0:
        return actor, landmarks
    log.info("%s: its triangles were wound inwards; turned outwards", actor.name or "actor")
    swap = [0, 2, 1]   # each triangle the other way round; a landmark's weights swap with its corners
    return (actor.replace(faces=actor.faces[:, swap]),
            replace(landmarks, barycentric=landmarks.barycentric[:, swap]))


def normalize_face(actor: Actor, unit: str | None = None, snap_degrees: float = 3.0,
                   landmarks: FaceLandmarks | None = None) -> tuple[Actor, Similarity]:
    """The actor turned into the project frame and converted to millimetres, and the similarity.

    The face is searched in the six axis views (``detect_landmarks``), posed by its landmarks
    and sized by its unit (``face_similarity``; ``unit`` overrides the guess). The change is
    one "similarity" operation appended to the actor's history (undo: ``fc.replay(actor,
    len(actor.history) - 1)``; it replays like any edit). The new actor gets the detected
    landmarks under facecore's names (``FaceLandmarks.rig_landmarks``) where it had none, and
    ``detect_landmarks`` on it answers at once (the landmarks move with the mesh). A mesh wound
    inside out comes back wound outwards (``wound_outward``).
    """
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    found = detect_landmarks(actor) if landmarks is None else landmarks
    sim = face_similarity(found, unit, snap_degrees)
    everything = Region.full(actor.n_vertices).with_source({"method": "all", "label": sim.describe()})
    moved = apply_transform(actor, "similarity", everything, rotation=sim.rotation_vector,
                            scale=sim.scale, translation=sim.translation)
    marks = {**found.rig_landmarks(actor), **moved.landmarks}
    result = moved.evolve(landmarks=marks)
    placed = found.transformed(sim.rotation, sim.scale, sim.translation)
    result, placed = wound_outward(result, placed)
    derived(result, ("face_landmarks", None), lambda: placed)
    log.info("%s: %s", actor.name or "actor", sim.describe())
    return result, sim
