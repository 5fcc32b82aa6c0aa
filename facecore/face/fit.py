"""Fitting detected landmarks to MediaPipe's canonical face: pose, shape check, symmetry.

The canonical face (``resources/models/mediapipe-face/canonical_points.npy``, (468, 3) in
centimetres, +Y up, looking towards +Z, its right at -X) is in the project's frame already,
so the similarity that carries detected points onto it is the face's pose.
"""
from __future__ import annotations

import functools

import numpy as np

from ..errors import FaceError
from ..resources import resources_folder


@functools.lru_cache(maxsize=1)
def canonical_points() -> np.ndarray:
    """(468, 3) MediaPipe's canonical face (read-only), centimetres, in the project frame."""
    points = np.load(resources_folder() / "models" / "mediapipe-face" / "canonical_points.npy")
    points.setflags(write=False)
    return points


@functools.lru_cache(maxsize=1)
def mirror_map() -> np.ndarray:
    """(468,) the mirror partner of each landmark (itself on the midline)."""
    from scipy.spatial import cKDTree

    canonical = canonical_points()
    partner = cKDTree(canonical).query(canonical * np.array([-1.0, 1.0, 1.0]))[1].astype(np.int64)
    partner.setflags(write=False)
    return partner


def fit_similarity(source: np.ndarray, target: np.ndarray, weights: np.ndarray | None = None):
    """The similarity ``target ≈ scale * source @ rotation.T + translation`` (weighted least
    squares, Umeyama 1991): source, target (N, 3); weights (N,) >= 0.

    Returns (rotation (3, 3) proper, scale float > 0, translation (3,)).
    """
    p = np.asarray(source, dtype=np.float64)
    q = np.asarray(target, dtype=np.float64)
    w = np.ones(len(p)) if weights is None else np.asarray(weights, dtype=np.float64)
    if p.shape != q.shape or p.ndim != 2 or p.shape[1] != 3 or w.shape != (len(p),):
        raise FaceError(f"fit_similarity needs two (N, 3) arrays and (N,) weights, got {p.shape}, {q.shape}, {w.shape}")
    if w.sum() <= 0:
        raise FaceError("fit_similarity needs some positive weights")
    w = w / w.sum()
    mp, mq = w @ p, w @ q
    x, y = p - mp, q - mq
    u, s, vt = np.linalg.svd((x * w[:, None]).T @ y)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    flip = np.array([1.0, 1.0, d])
    rotation = (u * flip) @ vt
    rotation = rotation.T
    variance = float((w[:, None] * x * x).sum())
    if variance <= 0:
        raise FaceError("fit_similarity: the source points all coincide")
    scale = float((s * flip).sum()) / variance
    return rotation, scale, mq - scale * mp @ rotation.T


def shape_error(points: np.ndarray, weights: np.ndarray | None = None) -> float:
    """How unlike a face 468 points are: the RMS distance to the canonical face after the best
    similarity, over the canonical interocular distance (about 0.04 on real faces, 0.12 on a
    sphere)."""
    canonical = canonical_points()
    rotation, scale, translation = fit_similarity(points, canonical, weights)
    residual = canonical - (scale * points @ rotation.T + translation)
    w = np.ones(len(points)) if weights is None else np.asarray(weights, dtype=np.float64)
    rms = np.sqrt((w * (residual ** 2).sum(axis=1)).sum() / w.sum())
    return float(rms / np.linalg.norm(canonical[263] - canonical[33]))


def face_axes(points: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """(3, 3) rows: the face's right-to-left (+X), up (+Y) and looking (+Z) directions in the
    points' frame, from the canonical fit refined by a symmetry fit.

    The sagittal plane's normal is the principal direction of the differences between
    mirror-partner landmarks (the symmetry fit), turned to agree with the canonical fit's X;
    up is the canonical fit's Y made orthogonal to it.
    """
    points = np.asarray(points, dtype=np.float64)
    w = np.ones(len(points)) if weights is None else np.asarray(weights, dtype=np.float64)
    rotation, _, _ = fit_similarity(points, canonical_points(), w)
    x0, y0 = rotation[0], rotation[1]
    partner = mirror_map()
    sided = partner != np.arange(len(partner))
    d = points[sided] - points[partner[sided]]
    pair_w = np.minimum(w[sided], w[partner[sided]])
    d = d * np.sign(d @ x0)[:, None]  # each pair's difference pointing the same way
    scatter = (d * pair_w[:, None]).T @ d
    normal = np.linalg.eigh(scatter)[1][:, -1]
    if normal @ x0 < 0:
        normal = -normal
    if normal @ x0 < np.cos(np.radians(20)):  # a symmetry far from the face's pose is no symmetry
        normal = x0
    up = y0 - (y0 @ normal) * normal
    up /= np.linalg.norm(up)
    return np.stack([normal, up, np.cross(normal, up)])


def midline_offset(points: np.ndarray, axes: np.ndarray, weights: np.ndarray | None = None) -> float:
    """The sagittal plane's position along ``axes[0]``: the weighted mean of the mid points of
    mirror partners (midline points count as their own pair)."""
    w = np.ones(len(points)) if weights is None else np.asarray(weights, dtype=np.float64)
    partner = mirror_map()
    mid = 0.5 * (points + points[partner]) @ axes[0]
    pair_w = np.minimum(w, w[partner])
    return float((pair_w * mid).sum() / max(pair_w.sum(), 1e-12))
