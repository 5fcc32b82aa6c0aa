"""An actor's length unit and face-proportionate default sizes, for the fields of the editor.

``length_unit(actor)`` names the unit its coordinates are in ("mm" once ``normalize_face``
brought it into the frame; else the unit found from the eyes, or "units" when none fits);
``face_length(actor, mm)`` is a length given in millimetres for an average adult face
(interocular 90 mm) expressed in this actor's coordinates, proportionate to its face: a
12 mm brush is 12 mm on an average face in mm, 1.2 on one in cm, and a child's is smaller
(where the face has eye landmarks to measure it by; else it is the length in its unit).
Both use only landmarks already on the actor (no detection: the GUI thread calls them).
"""
from __future__ import annotations

import numpy as np

from .actor import Actor
from .errors import FaceError

AVERAGE_INTEROCULAR_MM = 90.0   # outer eye corners of an adult (as ``face.frame``)
_EXTENT_PER_INTEROCULAR = 2.4   # mean bounding-box side over interocular (ICT 2.9, ada 2.4, MediaPipe 1.6)


def interocular(actor: Actor) -> tuple[float, bool]:
    """(distance between the outer eye corners in the actor's units, measured): from its
    landmarks (measured True), else estimated from the mesh's mean extent (a head, a face
    mask or a bust is about 2.4 interoculars across on average; measured False)."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    marks = actor.landmarks
    if "right_eye_outer" in marks and "left_eye_outer" in marks:
        d = float(np.linalg.norm(actor.points[marks["right_eye_outer"]] - actor.points[marks["left_eye_outer"]]))
        if d > 0:
            return d, True
    extent = float(np.ptp(actor.points, axis=0).mean()) if actor.n_vertices else 0.0
    if extent <= 0:
        raise FaceError(f"actor {actor.name!r} has no extent: no face size to scale by")
    return extent / _EXTENT_PER_INTEROCULAR, False


def face_length(actor: Actor, mm: float) -> float:
    """``mm`` millimetres on an average face, as a length in this actor's units: scaled by its
    measured interocular distance, or, with no eye landmarks to measure, converted into the unit
    its size suggests (12 mm is 1.2 on a face in cm). The mesh's extent only names the unit: a
    head, a face mask and a bust differ by nearly twice in extent per interocular (ICT 2.9,
    MediaPipe's mask 1.6), too much to size a tool by."""
    from .face.frame import UNITS

    d, measured = interocular(actor)
    unit = length_unit(actor)
    if measured or unit not in UNITS:
        return float(mm) * d / AVERAGE_INTEROCULAR_MM
    return float(mm) / UNITS[unit]


def length_unit(actor: Actor) -> str:
    """The name of the actor's length unit: "mm" after ``normalize_face``, else the unit that
    gives its eyes the nearest adult distance ("cm", "m", ...), or "units" when its measured
    eyes are no human distance apart in any (a file with no real unit)."""
    from .face.frame import HUMAN_INTEROCULAR_MM, UNITS

    if any(op.transform == "similarity" and isinstance(op.region.source, dict) and "label" in op.region.source
           for op in actor.history):
        return "mm"
    d, measured = interocular(actor)
    name = min(UNITS, key=lambda u: abs(np.log(d * UNITS[u] / AVERAGE_INTEROCULAR_MM)))
    if measured and not HUMAN_INTEROCULAR_MM[0] <= d * UNITS[name] <= HUMAN_INTEROCULAR_MM[1]:
        return "units"
    return name
