"""Input checks shared by every public function: they raise FaceError naming the argument.

Checks are O(1) or O(selection) where a hot path needs it: a transform never scans all vertices
just to validate (that would cost as much as the transform itself).
"""
from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import FaceError


def _show(value, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def real_array(value, name: str, what: str) -> np.ndarray:
    """``value`` as a float64 array; complex numbers are refused (casting drops their imaginary part)."""
    if isinstance(value, np.ndarray) and value.dtype == np.float64:
        return value
    try:
        raw = np.asarray(value)
        if raw.dtype.kind == "c" or (raw.dtype.kind == "O" and any(isinstance(x, complex) for x in raw.flat)):
            raise FaceError(f"{name} must hold real numbers, got complex values")
        if raw.dtype.kind not in "biufO":
            raise TypeError(f"dtype {raw.dtype}")
        return raw.astype(np.float64, copy=False)
    except (TypeError, ValueError, OverflowError) as exc:
        if isinstance(exc, FaceError):
            raise
        raise FaceError(f"{name} must be {what}, got {_show(value)}") from None


def points_array(points, name: str = "points") -> np.ndarray:
    """Return ``points`` as a (V, 3) float64 array (no copy when it already is one)."""
    array = real_array(points, name, "a (V, 3) array of numbers")
    if array.ndim != 2 or array.shape[1] != 3:
        raise FaceError(f"{name} must have shape (V, 3), got shape {array.shape}")
    return array


def finite_points(points, name: str = "points") -> np.ndarray:
    """Like points_array, and every coordinate must be finite (a full scan: use at load time)."""
    array = points_array(points, name)
    if not np.isfinite(array).all():
        bad = int(np.flatnonzero(~np.isfinite(array).all(axis=1))[0])
        raise FaceError(f"{name} has a non-finite coordinate at vertex {bad}: {array[bad].tolist()}")
    return array


def finite_result(values: np.ndarray, what: str) -> np.ndarray:
    """``values`` unchanged when all finite; else FaceError: an operation's result must never
    hold inf or NaN (such an actor could be saved and then never loaded again)."""
    if not np.isfinite(values).all():
        raise FaceError(f"{what} gives non-finite coordinates (inf or NaN): its parameters are too large")
    return values


def faces_array(faces, n_vertices: int, name: str = "faces") -> np.ndarray:
    """Return ``faces`` as an (F, 3) int64 array whose entries index ``n_vertices`` vertices."""
    try:
        array = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise FaceError(f"{name} must be an (F, 3) array of vertex indices, got {_show(faces)}") from exc
    if array.size == 0:
        array = array.reshape(0, 3)
    if array.ndim != 2 or array.shape[1] != 3:
        raise FaceError(f"{name} must have shape (F, 3), got shape {array.shape}")
    if array.dtype.kind == "f":
        if not np.all(np.isfinite(array)) or not np.all(array == np.round(array)):
            raise FaceError(f"{name} must hold whole vertex indices")
    elif array.dtype.kind not in "iu":
        raise FaceError(f"{name} must hold integer vertex indices, got dtype {array.dtype}")
    array = array.astype(np.int64, copy=False)
    if array.size and (array.min() < 0 or array.max() >= n_vertices):
        bad = array[(array < 0) | (array >= n_vertices)][0]
        raise FaceError(f"{name} references vertex {int(bad)}, but the mesh has {n_vertices} vertices")
    return array


def vector3(value, name: str, nonzero: bool = False) -> np.ndarray:
    """Return a finite 3-vector; with ``nonzero`` its length must be positive."""
    array = real_array(value, name, "a 3D vector").reshape(-1)
    if array.shape != (3,) or not np.isfinite(array).all():
        raise FaceError(f"{name} must be a finite 3D vector, got {_show(value)}")
    if nonzero and not np.linalg.norm(array) > 0:
        raise FaceError(f"{name} must not be the zero vector, got {array.tolist()}")
    return array


def number(value, name: str, low: float | None = None, high: float | None = None) -> float:
    """Return a finite float, optionally within [low, high]."""
    # a plain float skips the abstract-class checks: per-frame callers (a morph's t, a
    # procedure's value) pass floats, and the checks cost more than their arithmetic
    if type(value) is not float and (isinstance(value, bool)
                                     or not isinstance(value, (numbers.Real, np.floating, np.integer))):
        raise FaceError(f"{name} must be a number, got {_show(value)}")
    result = float(value)
    if not math.isfinite(result):
        raise FaceError(f"{name} must be finite, got {result}")
    if (low is not None and result < low) or (high is not None and result > high):
        raise FaceError(f"{name} must lie in [{low}, {high}], got {result}")
    return result


def whole_number(value, name: str, low: int = 0, high: int | None = None, why: str = "") -> int:
    """Return ``value`` as an int in [low, high] (no upper bound when None; bools and floats
    refused); ``why`` is added to the error, e.g. " (two per band at least)"."""
    bad = isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer))
    if bad or value < low or (high is not None and value > high):
        span = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise FaceError(f"{name} must be a whole number {span}{why}, got {_show(value)}")
    return int(value)


def vertex_index(value, n_vertices: int, name: str) -> int:
    """Return ``value`` as a vertex index in [0, n_vertices)."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise FaceError(f"{name} must be a vertex index, got {_show(value)}")
    index = int(value)
    if not 0 <= index < n_vertices:
        raise FaceError(f"{name} is vertex {index}, but the mesh has {n_vertices} vertices")
    return index


def vertex_or_point(value, points: np.ndarray, name: str) -> np.ndarray:
    """Resolve a vertex index (int) or a 3D point into a 3D point."""
    if isinstance(value, (numbers.Integral, np.integer)) and not isinstance(value, bool):
        return points[vertex_index(value, len(points), name)].copy()
    return vector3(value, name)


def interval(value, name: str) -> tuple[float, float]:
    """Return a (lo, hi) pair of finite floats."""
    try:
        lo, hi = value
    except (TypeError, ValueError) as exc:
        raise FaceError(f"{name} must be a pair (lo, hi), got {_show(value)}") from exc
    return number(lo, f"{name}[0]"), number(hi, f"{name}[1]")


def ordered_interval(value, name: str) -> tuple[float, float]:
    """Like interval, and lo must not exceed hi."""
    lo, hi = interval(value, name)
    if lo > hi:
        raise FaceError(f"{name} must have lo <= hi, got ({lo}, {hi})")
    return lo, hi
