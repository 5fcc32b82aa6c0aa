"""As-rigid-as-possible deformation with a data term (Sorkine and Alexa, "As-rigid-as-possible
surface modeling", 2007), for the dense fit's patches that fold (``correspondence._fit``).

A Laplacian regulariser keeps each vertex's Laplacian coordinates as they are, unrotated: laid
onto a surface that turns more than the patch's own shape (the wing of a nose pressed onto a
coarse mask's nose), the detail cannot turn with it and the closest points fold it. ARAP lets every
vertex's one-ring turn (and here scale) as a whole and keeps its shape in that frame:

    E(x) = Σ_edges (i, j) |(x_i - x_j) - ½ (T_i + T_j)(p_i - p_j)|²  +  Σ_i w_i |x_i - c_i|²

with p the rest shape, T_i = s_i R_i the similarity that best takes vertex i's rest edges to its
current ones (the local step: a batched 3 × 3 SVD), and c_i, w_i the matches and their weights
(the global step: one sparse least-squares solve over the free vertices, the others held).
"""
from __future__ import annotations

import numpy as np

from .._lazy import lazy_module

sparse = lazy_module("scipy.sparse")


def incidence(edges: np.ndarray, n: int) -> sparse.csr_matrix:
    """(E, n) signed incidence of (E, 2) edges: row e is +1 at edges[e, 0] and -1 at edges[e, 1]."""
    m = len(edges)
    rows = np.repeat(np.arange(m), 2)
    data = np.tile([1.0, -1.0], m)
    return sparse.csr_matrix((data, (rows, edges.reshape(-1))), shape=(m, n))


def best_similarities(rest: np.ndarray, now: np.ndarray, edges: np.ndarray, scale: tuple[float, float] | None
                      = (0.5, 2.0)) -> np.ndarray:
    """(n, 3, 3) per vertex the rotation (times a scale in ``scale``'s range, or 1 when None)
    that best takes its rest edges (``rest`` (n, 3)) to its current ones (``now`` (n, 3)) in
    the least-squares sense, over the (E, 2) edges at the vertex. A vertex without edges gets I."""
    n = len(rest)
    e0 = rest[edges[:, 0]] - rest[edges[:, 1]]                 # (E, 3)
    e1 = now[edges[:, 0]] - now[edges[:, 1]]
    outer = (e0[:, :, None] * e1[:, None, :]).reshape(-1, 9)    # e0 e1ᵀ, the covariance's terms
    m = len(edges)
    # each edge counts at both its ends: a sparse (n, E) sum (np.add.at is several times slower)
    ends = sparse.csr_matrix((np.ones(2 * m), (edges.T.reshape(-1), np.tile(np.arange(m), 2))), shape=(n, m))
    cov = ends @ outer
    length2 = ends @ (e0 ** 2).sum(axis=1)
    u, sigma, vt = np.linalg.svd(cov.reshape(n, 3, 3))          # Σ e0 e1ᵀ = U Σ Vᵀ, R = V Uᵀ
    flip = np.linalg.det(u) * np.linalg.det(vt) < 0
    u[flip, :, 2] *= -1.0                                       # a reflection: turn the weakest axis
    sigma[flip, 2] *= -1.0
    rotation = np.einsum("nji,nkj->nik", vt, u)                 # V Uᵀ
    if scale is not None:
        s = sigma.sum(axis=1) / np.maximum(length2, 1e-300)
        s = np.where(length2 > 0, np.clip(s, *scale), 1.0)
        rotation *= s[:, None, None]
    rotation[length2 == 0] = np.eye(3)
    return rotation


def edge_targets(rest: np.ndarray, transforms: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(E, 3) each edge's rest vector turned by the mean of its two ends' (n, 3, 3) transforms."""
    e0 = rest[edges[:, 0]] - rest[edges[:, 1]]
    mean = 0.5 * (transforms[edges[:, 0]] + transforms[edges[:, 1]])
    return np.einsum("eij,ej->ei", mean, e0)


def deform(rest: np.ndarray, x: np.ndarray, free: np.ndarray, edges: np.ndarray, targets: np.ndarray,
           weights: np.ndarray, stiffness: float, iterations: int, factorize,
           scale: tuple[float, float] | None = (0.5, 2.0)) -> np.ndarray:
    """(n, 3) ``x`` with its ``free`` (n,) bool vertices moved by ``iterations`` local/global steps
    of the energy above (edge terms weighted ``stiffness``², data terms ``weights``), the others held.

    rest, x : (n, 3) the rest shape and the current one; edges : (E, 2) the mesh's edges;
    targets : (k, 3) and weights : (k,) the matches of the k free vertices (weight 0: none);
    factorize(spd matrix) -> solver of it. The work is on the free vertices and two rings round
    them only: the rest of the mesh neither moves nor turns them."""
    free_ids = np.flatnonzero(free)
    if not len(free_ids):
        return x
    n = len(x)
    # the transforms of the free vertices and of their held neighbours see each one's whole star:
    # the local step runs on the free vertices and two rings round them, renumbered
    reach = free.copy()
    for _ in range(2):
        reach[edges[reach[edges].any(axis=1)].reshape(-1)] = True
    ids = np.flatnonzero(reach)
    local = np.full(n, -1)
    local[ids] = np.arange(len(ids))
    stars = local[edges[reach[edges].all(axis=1)]]
    touching = local[edges[free[edges].any(axis=1)]]              # the edges the global step moves
    sub_free = free[ids]
    inc = incidence(touching, len(ids)).tocsc()
    a_free, a_held = inc[:, np.flatnonzero(sub_free)], inc[:, np.flatnonzero(~sub_free)]
    # a piece with neither a held neighbour nor data stays put (the tiny pull to where it is)
    system = ((stiffness ** 2) * (a_free.T @ a_free) + sparse.diags(np.asarray(weights, float) + 1e-8)).tocsc()
    solve = factorize(system)
    sub_rest, sub = rest[ids], x[ids].copy()
    data = np.asarray(weights, float)[:, None] * targets + 1e-8 * x[free_ids]
    for _ in range(iterations):   # local/global steps, not a loop over vertices
        transforms = best_similarities(sub_rest, sub, stars, scale)
        d = edge_targets(sub_rest, transforms, touching) - a_held @ sub[~sub_free]
        sub[sub_free] = solve((stiffness ** 2) * (a_free.T @ d) + data)
    out = x.copy()
    out[free_ids] = sub[sub_free]
    return out
