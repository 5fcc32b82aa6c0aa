"""The dense fit's block conjugate gradients (``correspondence.conjugate_gradients``) as they
stood in numpy before their compiled kernel (issue 17), kept verbatim: the tests compare the
kernel's solution with this one, bit for bit."""
from __future__ import annotations

import numpy as np
from scipy import sparse


def _column_dots(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(k,) the dot products of the columns of two (n, k) arrays (einsum: no (n, k) temporary)."""
    return np.einsum("ij,ij->j", u, v)


def conjugate_gradients(matrix: sparse.csr_matrix, rhs: np.ndarray, x: np.ndarray, rtol: float = 1e-5,
                        maxiter: int = 300) -> np.ndarray:
    inv_diag = 1.0 / np.where(matrix.diagonal() > 0, matrix.diagonal(), 1.0)[:, None]
    x = x.copy()
    r = rhs - matrix @ x
    z = inv_diag * r
    p = z.copy()
    rz = _column_dots(r, z)
    limit = (rtol * np.linalg.norm(rhs, axis=0)) ** 2
    for _ in range(maxiter):   # iterations of the solver, not a loop over vertices
        if np.all(_column_dots(r, r) <= limit):
            break
        q = matrix @ p
        pq = _column_dots(p, q)
        alpha = rz / np.where(pq != 0, pq, 1.0)
        x += alpha * p
        r -= alpha * q
        np.multiply(inv_diag, r, out=z)
        rz_new = _column_dots(r, z)
        p *= rz_new / np.where(rz != 0, rz, 1.0)
        p += z
        rz = rz_new
    return x
