"""Turns of row sets, the arithmetic of the rig's rotations (``procedures``, ``frame_plan``).

Rows are (K, 3) points, or their coordinates as (3, K) columns where every product is a long
contiguous loop; angles in radians; axes unit (3,) vectors. Each helper says which layout it
takes.
"""
from __future__ import annotations

import math

import numpy as np

from .._rows import matrix_times

def rotation_matrix(axis, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` radians about the unit ``axis`` (right-handed)."""
    return np.array(rotation_entries(axis, angle))


def rotation_entries(axis, angle: float) -> list:
    """``rotation_matrix``'s entries, [3][3] floats (a frame makes its turns one array)."""
    x, y, z = (float(a) for a in axis)
    c, s = math.cos(angle), math.sin(angle)
    t = 1 - c
    # c I + s [k]x + (1 - c) k k^T, entry by entry: a frame builds seven of these, and numpy's
    # small-array calls cost more than the arithmetic
    return [[c + t * (x * x), t * (x * y) - s * z, t * (x * z) + s * y],
            [t * (y * x) + s * z, c + t * (y * y), t * (y * z) - s * x],
            [t * (z * x) - s * y, t * (z * y) + s * x, c + t * (z * z)]]


def _cross_matrix(axis: np.ndarray) -> np.ndarray:
    """(3, 3) [k]x: [k]x @ r = k x r."""
    return np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])


def _rodrigues_terms(r: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The parts of a turn of (3, K) offsets ``r`` about the unit ``axis`` (Rodrigues):
    R(phi) r = along + cos(phi) ortho + sin(phi) cross, with along = k (k . r), ortho = r - along
    and cross = k x r, each (3, K). Coordinates as rows keep every product a long contiguous loop."""
    along = matrix_times(axis[:, None] * axis, r)
    return along, r - along, matrix_times(_cross_matrix(axis), r)


# sin x = sum_k (-1)^k x^(2k+1) / (2k+1)!, to x^21: for |x| <= 1.5 the first term left out is
# below 5e-19, under the rounding of the sum
_SIN_SERIES = tuple((-1) ** k / math.factorial(2 * k + 1) for k in range(11))
_SERIES_LIMIT = 1.5
# the largest x^2 for which the first n terms leave out less than 2^-60 of x (the term after
# them, x^(2n+1) / (2n+1)!, is the most left out): smaller angles take fewer terms
_TERMS_UP_TO = {n: (math.factorial(2 * n + 1) * 2.0 ** -60) ** (1 / n) for n in range(2, 12)}


def _sin_cos(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K,) sin and cos of ``angles`` (K,) radians. Up to 1.5 rad (every turn of the rig at
    its basic parameters) sin is its Taylor series by Horner's rule, to the term the largest
    angle needs, and cos = sqrt(1 - sin^2) (cos > 0 there): two dozen vectorised multiply-adds
    at most cost a tenth of numpy's sin and cos per row on this workload, and agree with them
    to a few 1e-16. Beyond, numpy's."""
    x2 = angles * angles
    largest = float(x2.max()) if len(angles) else np.inf
    if largest > _SERIES_LIMIT ** 2:
        return np.sin(angles), np.cos(angles)
    terms = next(n for n, limit in _TERMS_UP_TO.items() if largest <= limit or n == len(_SIN_SERIES))
    s = x2 * _SIN_SERIES[terms - 1]
    for c in _SIN_SERIES[terms - 2:0:-1]:
        s += c
        s *= x2
    s += 1.0
    s *= angles
    c = np.multiply(s, s, out=x2)
    np.subtract(1.0, c, out=c)
    return s, np.sqrt(c, out=c)


def _combine(base: np.ndarray, ortho: np.ndarray, cross: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(3, K) base + cos(angles) ortho + sin(angles) cross."""
    sin, cos = _sin_cos(angles)
    out = ortho * cos
    out += base
    out += cross * sin
    return out


def _turn_rows(rows: np.ndarray, centre: np.ndarray, axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(3, K): (K, 3) ``rows`` turned about the axis through ``centre`` by per-row ``angles`` (K,)."""
    r = rows.T - centre[:, None]
    along, ortho, cross = _rodrigues_terms(r, axis)
    along += centre[:, None]
    return _combine(along, ortho, cross, angles)


def _axis_angle(matrix: np.ndarray) -> tuple[np.ndarray, float]:
    """(unit axis (3,), angle in radians) of the rotation ``matrix`` (3, 3)."""
    m = matrix.tolist()   # the trace and arccos of Python floats: numpy's scalar calls cost more
    angle = math.acos(min(max((m[0][0] + m[1][1] + m[2][2] - 1) / 2, -1.0), 1.0))
    if angle < 1e-12:
        return np.array([1.0, 0, 0]), 0.0
    axis = np.array([m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]])
    return axis / math.sqrt(axis.dot(axis)), angle   # np.linalg.norm's sum and root, without its checks


def _flat(indices: np.ndarray) -> np.ndarray:
    """(3K,) the coordinates of rows ``indices`` in a flattened (V, 3) array."""
    return (3 * indices[:, None] + np.arange(3)).ravel()


def _flat_by_coordinate(indices: np.ndarray) -> np.ndarray:
    """(3, K) the x, y and z coordinates of rows ``indices`` in a flattened (V, 3) array."""
    return 3 * indices[None, :] + np.arange(3)[:, None]
