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


def scale_rows(rows: np.ndarray, scale: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """rows * scale[:, None]: (K, 3) * (K,) -> a new (K, 3) or ``out``, column by column."""
    out = np.empty((len(rows), 3)) if out is None else out
    for j in range(3):
        np.multiply(rows[:, j], scale, out=out[:, j])
    return out


def squared_norms(rows: np.ndarray) -> np.ndarray:
    """|row|^2 for each row: (K, 3) -> (K,) (BLAS: the selections' rounding)."""
    return np.square(rows) @ _ONES3


# OpenBLAS runs a long product with an inner dimension of 3 on several threads, and on a busy
# machine waiting for them costs 10-50x the product itself; blocks this size stay on one thread.
PRODUCT_ROWS = 4096


def times_matrix(rows: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """rows @ matrix: (K, 3) @ (3, 3) -> a new (K, 3), block by block."""
    rows = np.asarray(rows, dtype=np.float64)
    out = np.empty((len(rows), matrix.shape[1]))
    for a in range(0, len(rows), PRODUCT_ROWS):
        np.matmul(rows[a:a + PRODUCT_ROWS], matrix, out=out[a:a + PRODUCT_ROWS])
    return out


def matrix_times(matrix: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """matrix @ columns: (3, 3) @ (3, K) -> a new (3, K), block by block."""
    out = np.empty((matrix.shape[0], columns.shape[1]))
    for a in range(0, columns.shape[1], PRODUCT_ROWS):
        np.matmul(matrix, columns[:, a:a + PRODUCT_ROWS], out=out[:, a:a + PRODUCT_ROWS])
    return out


def weighted_sum(weights: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """weights @ rows: (K,) . (K, 3) -> (3,), block by block."""
    total = np.zeros(3)
    for a in range(0, len(rows), PRODUCT_ROWS):
        total += weights[a:a + PRODUCT_ROWS] @ rows[a:a + PRODUCT_ROWS]
    return total


def mean_rows(rows: np.ndarray) -> np.ndarray:
    """The mean row of (K, 3) rows, (3,), K > 0: summed as rows of 64 points (192 numbers), a
    long contiguous inner loop (numpy sums a (K, 3) array down its columns three numbers at a
    time, several times slower than a copy)."""
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    whole = (len(rows) // BLOCK) * BLOCK
    total = rows[whole:].sum(axis=0)
    if whole:
        total = total + rows[:whole].reshape(-1, 3 * BLOCK).sum(axis=0).reshape(BLOCK, 3).sum(axis=0)
    return total / len(rows)
