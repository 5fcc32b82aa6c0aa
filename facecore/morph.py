"""Inbetweens of two faces whose meshes differ (design: shape interpolation).

Both faces are sliced by corresponding planes and resampled into grids; grids of different
sizes are put in correspondence row by row and column by column, then blended.
"""
from __future__ import annotations

import numpy as np

from . import _validate as v
from .errors import FaceError
from .grid import Grid

CARICATURE_LIMIT = 0.5  # t may go this far beyond [0, 1] (exaggeration, "caricature")


def correspondence(count_a: int, count_b: int) -> np.ndarray:
    """For each of the ``count_a`` rows (or columns) of the bigger grid, the row of the smaller.

    With 1-based i, row i of the bigger grid matches row
    f = trunc(((count_b - 1) i + count_a - count_b) / (count_a - 1)) of the smaller one (the
    design's formula; the same rule serves columns with m). Returns the 0-based (count_a,)
    int64 array f - 1. count_a must be >= count_b >= 1.
    """
    for name, value in (("count_a", count_a), ("count_b", count_b)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise FaceError(f"{name} must be a whole number >= 1, got {value!r}")
    count_a, count_b = int(count_a), int(count_b)
    if count_a < count_b:
        raise FaceError(f"count_a must be the bigger count: got count_a={count_a} < count_b={count_b}")
    if count_a == 1:
        return np.zeros(1, dtype=np.int64)
    i = np.arange(1, count_a + 1, dtype=np.int64)
    return ((count_b - 1) * i + count_a - count_b) // (count_a - 1) - 1  # exact integer trunc


def _matched_indices(size_a: int, size_b: int) -> tuple[np.ndarray, np.ndarray]:
    if size_a >= size_b:
        return np.arange(size_a), correspondence(size_a, size_b)
    return correspondence(size_b, size_a), np.arange(size_b)


def corresponding_points(grid_a: Grid, grid_b: Grid) -> tuple[np.ndarray, np.ndarray, tuple]:
    """Both grids brought to the larger size in each direction: (V (N, M, 3), W (N, M, 3),
    (rows_a, rows_b, cols_a, cols_b))."""
    (na, ma), (nb, mb) = grid_a.shape, grid_b.shape
    rows_a, rows_b = _matched_indices(na, nb)
    cols_a, cols_b = _matched_indices(ma, mb)
    va = grid_a.points[rows_a][:, cols_a]
    wb = grid_b.points[rows_b][:, cols_b]
    return va, wb, (rows_a, rows_b, cols_a, cols_b)


def inbetween(grid_a: Grid, grid_b: Grid, t: float) -> Grid:
    """The inbetween grid u = v + t (w - v) (the design's text drops the t).

    It has the larger size of the two in each direction; t = 0 gives grid A exactly, t = 1
    grid B's points at the corresponding indices; t may reach CARICATURE_LIMIT beyond [0, 1].
    """
    if not isinstance(grid_a, Grid) or not isinstance(grid_b, Grid):
        raise FaceError("inbetween needs two Grids")
    t = v.number(t, "t", -CARICATURE_LIMIT, 1.0 + CARICATURE_LIMIT)
    va, wb, (rows_a, _, cols_a, _) = corresponding_points(grid_a, grid_b)
    points = va + t * (wb - va)
    structure = grid_a if grid_a.shape == points.shape[:2] else None
    if structure is not None:
        return structure.with_points(points)
    piece = grid_a.piece[rows_a][:, cols_a]
    colors = None if grid_a.colors is None else grid_a.colors[rows_a][:, cols_a]
    regions = {k: w[rows_a][:, cols_a] for k, w in grid_a.region_weights.items()}
    return Grid(points, piece, colors=colors, region_weights=regions)
