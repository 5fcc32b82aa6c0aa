"""Cutting planes and the series of them that slice a face into profiles (design: grid generation)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from ..actor import Actor


@dataclass(frozen=True)
class Plane:
    """A plane through ``origin`` with unit ``normal`` (normalised here; zero is a FaceError)."""

    origin: tuple
    normal: tuple

    def __post_init__(self):
        origin = v.vector3(self.origin, "origin")
        normal = v.vector3(self.normal, "normal", nonzero=True)
        object.__setattr__(self, "origin", tuple(origin.tolist()))
        object.__setattr__(self, "normal", tuple((normal / np.linalg.norm(normal)).tolist()))

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Signed distances (V,) of (V, 3) points: (v - O) . N."""
        n = np.asarray(self.normal)
        return points @ n - float(np.asarray(self.origin) @ n)


def _points_of(actor) -> np.ndarray:
    if isinstance(actor, Actor):
        return actor.points
    return v.points_array(actor, "actor")


MAX_PLANES = 1000   # a grid row per plane: beyond this a grid only costs memory


def parallel_planes(actor, direction, n: int) -> list[Plane]:
    """``n`` evenly spaced planes normal to ``direction`` across the actor's extent, the two
    extremes excluded (they would touch a single vertex)."""
    points = _points_of(actor)
    normal = v.vector3(direction, "direction", nonzero=True)
    normal = normal / np.linalg.norm(normal)
    n = v.whole_number(n, "n", 1, MAX_PLANES)
    s = points @ normal
    offsets = np.linspace(s.min(), s.max(), int(n) + 2)[1:-1]
    return [Plane(tuple(o * normal), tuple(normal)) for o in offsets]


def radial_planes(actor, axis_point, axis_direction, n: int, angle_range=(0.0, 180.0)) -> list[Plane]:
    """``n`` planes through an axis, like the pages of a book, at angles evenly spread over
    ``angle_range`` (degrees, end excluded). At angle 0 the plane's normal is +X made
    perpendicular to the axis (+Z when the axis runs nearly along X)."""
    _points_of(actor)
    point = v.vector3(axis_point, "axis_point")
    axis = v.vector3(axis_direction, "axis_direction", nonzero=True)
    axis = axis / np.linalg.norm(axis)
    n = v.whole_number(n, "n", 1, MAX_PLANES)
    lo, hi = v.ordered_interval(angle_range, "angle_range")
    seed = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    u = seed - (seed @ axis) * axis
    u /= np.linalg.norm(u)
    w = np.cross(axis, u)
    angles = np.radians(lo + (hi - lo) * np.arange(int(n)) / int(n))
    return [Plane(tuple(point), tuple(np.cos(a) * u + np.sin(a) * w)) for a in angles]
