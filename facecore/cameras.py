"""The camera presets, one table for the editor's viewport and the video rendering.

In the face frame (README: millimetres, +Y up, the face looks towards +Z, the actor's left is
+X) a preset is a direction from the face to the camera, given by an azimuth about +Y measured
from the front (+Z) towards the actor's left (+X) and an elevation above the horizontal, both in
degrees; the view up is +Y. "profile" shows the actor's left side (the camera at +X), as "left"
does; "right" shows the other side. Plain numbers: no VTK here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import FaceError

VIEW_UP = (0.0, 1.0, 0.0)


@dataclass(frozen=True)
class CameraPreset:
    """azimuth : degrees about +Y from the front (+Z) towards +X; elevation : degrees up."""

    azimuth: float
    elevation: float

    def direction(self) -> np.ndarray:
        """(3,) unit vector from the focal point towards the camera:
        (sin a cos e, sin e, cos a cos e)."""
        a, e = np.radians(self.azimuth), np.radians(self.elevation)
        return np.array([np.sin(a) * np.cos(e), np.sin(e), np.cos(a) * np.cos(e)])


CAMERAS = {
    "front": CameraPreset(0.0, 0.0),
    "three-quarter": CameraPreset(35.0, 10.0),   # turned towards the actor's left, a little above
    "profile": CameraPreset(90.0, 0.0),          # the actor's left side
    "left": CameraPreset(90.0, 0.0),
    "right": CameraPreset(-90.0, 0.0),
}


def camera_preset(name: str) -> CameraPreset:
    """The preset called ``name``; FaceError naming the presets for any other name."""
    if name not in CAMERAS:
        raise FaceError(f"unknown view {name!r}; the views are {', '.join(CAMERAS)}")
    return CAMERAS[name]


def camera_position(name: str, focal_point, distance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(camera position (3,), focal point (3,), view up (3,)) of preset ``name`` looking at
    ``focal_point`` (3,) from ``distance`` (mm) away: pyvista's ``camera_position`` form."""
    focal = np.asarray(focal_point, dtype=float)
    return focal + float(distance) * camera_preset(name).direction(), focal, np.array(VIEW_UP)
