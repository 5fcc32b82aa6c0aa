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


@dataclass(frozen=True)
class PinholeCamera:
    """A perspective camera: the ground truth of a synthetic picture (the renderer is set from it).

    position, focal_point, view_up : (3,) world (mm); fov : the vertical field of view, degrees;
    width, height : the picture in pixels. Camera coordinates of a world point p:
    ``q = R (p - position)`` with R's rows right, up and forward (towards the focal point);
    pixel coordinates are continuous, (0, 0) the top-left corner of the top-left pixel, u right,
    v down: u = W/2 + f q_x / q_z, v = H/2 - f q_y / q_z, f = (H/2) / tan(fov/2) pixels
    (VTK's projection, whose view angle is vertical).
    """

    position: tuple
    focal_point: tuple
    view_up: tuple
    fov: float
    width: int
    height: int

    @classmethod
    def looking_at(cls, preset: CameraPreset, focal_point, distance: float, fov: float, width: int,
                   height: int) -> "PinholeCamera":
        """The camera ``distance`` mm from ``focal_point`` (3,) in the preset's direction."""
        focal = np.asarray(focal_point, dtype=float)
        position = focal + float(distance) * preset.direction()
        return cls(tuple(map(float, position)), tuple(map(float, focal)), VIEW_UP, float(fov), int(width), int(height))

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) rows: right, up, forward (unit, world coordinates); up is made orthogonal."""
        forward = np.subtract(self.focal_point, self.position)
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, self.view_up)
        right /= np.linalg.norm(right)
        return np.stack([right, np.cross(right, forward), forward])

    @property
    def focal_pixels(self) -> float:
        """f, the focal length in pixels."""
        return 0.5 * self.height / np.tan(np.radians(self.fov) / 2)

    @property
    def intrinsics(self) -> np.ndarray:
        """(3, 3) K of the usual form (v down): [[f, 0, W/2], [0, f, H/2], [0, 0, 1]] applied to
        (x, -y, z) camera coordinates."""
        f = self.focal_pixels
        return np.array([[f, 0.0, self.width / 2], [0.0, f, self.height / 2], [0.0, 0.0, 1.0]])

    def to_camera(self, points) -> np.ndarray:
        """(N, 3) world -> (N, 3) camera coordinates (x right, y up, z forward = depth, mm)."""
        return (np.asarray(points, dtype=np.float64) - np.asarray(self.position)) @ self.rotation.T

    def project(self, points) -> np.ndarray:
        """(N, 3) world -> (N, 3): pixel u, v and depth z (mm along the view axis)."""
        q = self.to_camera(points)
        f = self.focal_pixels
        return np.stack([self.width / 2 + f * q[:, 0] / q[:, 2], self.height / 2 - f * q[:, 1] / q[:, 2], q[:, 2]],
                        axis=1)

    def record(self) -> dict:
        """Plain numbers for a JSON file (``from_record`` reads them back)."""
        return {"position": list(self.position), "focal_point": list(self.focal_point), "view_up": list(self.view_up),
                "fov": self.fov, "width": self.width, "height": self.height,
                "intrinsics": self.intrinsics.tolist(), "rotation": self.rotation.tolist()}

    @classmethod
    def from_record(cls, record: dict) -> "PinholeCamera":
        """The camera of a ``record`` dict (FaceError naming what is missing)."""
        try:
            return cls(tuple(record["position"]), tuple(record["focal_point"]), tuple(record["view_up"]),
                       float(record["fov"]), int(record["width"]), int(record["height"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise FaceError(f"a camera record needs position, focal_point, view_up, fov, width, height: {exc}") from None
