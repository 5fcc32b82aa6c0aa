"""Fast row-wise arithmetic on (K, 3) arrays.

numpy broadcasts a (3,) vector over a (K, 3) array with an inner loop of length 3, which
runs 3-5x slower than a plain copy. These helpers view the contiguous (K, 3) block as rows
of 3 * BLOCK numbers and broadcast a tiled (3 * BLOCK,) vector instead, so every inner loop
is long; a per-row scalar is repeated into the result's own buffer. Each helper allocates
at most its (K, 3) result: fresh large arrays cost page faults, so temporaries are avoided.
"""
from __future__ import annotations

import numpy as np

BLOCK = 64
_ONES3 = np.ones(3)


def _blocked(function, rows: np.ndarray, vector: np.ndarray, out: np.ndarray) -> np.ndarray:
    whole = (len(rows) // BLOCK) * BLOCK
    if whole:
        function(rows[:whole].reshape(-1, 3 * BLOCK), np.tile(vector, BLOCK), out=out[:whole].reshape(-1, 3 * BLOCK))
    if whole < len(rows):
        function(rows[whole:], vector, out=out[whole:])
    return out


def add_vector(rows: np.ndarray, vector: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """rows + vector: (K, 3) + (3,) -> (K, 3); ``out`` may be ``rows`` (in place)."""
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    return _blocked(np.add, rows, vector, np.empty_like(rows) if out is None else out)


def outer(scale: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """scale[:, None] * vector: (K,) x (3,) -> a new (K, 3)."""
    out = np.repeat(np.asarray(scale, dtype=np.float64), 3).reshape(-1, 3)
    return _blocked(np.multiply, out, vector, out)


def scale_rows(rows: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """rows * scale[:, None]: (K, 3) * (K,) -> a new (K, 3)."""
    out = np.repeat(np.asarray(scale, dtype=np.float64), 3).reshape(-1, 3)
    out *= rows
    return out


def squared_norms(rows: np.ndarray) -> np.ndarray:
    """|row|^2 for each row: (K, 3) -> (K,)."""
    return np.square(rows) @ _ONES3
