"""The face space of ICT-FaceKit: faces as the neutral head plus a weighted sum of identity modes.

A face is ``points = mean + sum_i w_i * mode_i`` (ICT's ``deform_mesh`` without expressions):
``mode_i`` (V, 3) mm, weights ``w`` (M,) in standard deviations (ICT draws w_i ~ N(0, 1)).
Every face of the space shares ICT's mesh, so morphs between them are exact vertex blends,
and its expression targets (offsets) stay valid on every one of them.
"""
from __future__ import annotations

import functools

import numpy as np

from . import _validate as v
from .actor import Actor
from .errors import FaceError


@functools.lru_cache(maxsize=1)
def _mode_matrix() -> np.ndarray:
    """(M, 3V) float32 of the shipped identity modes (converted once from float16)."""
    from .ict import identity_modes

    modes = identity_modes()
    return np.ascontiguousarray(modes.reshape(len(modes), -1), dtype=np.float32)


@functools.lru_cache(maxsize=1)
def _gram() -> np.ndarray:
    a = _mode_matrix().astype(np.float64)
    return a @ a.T


class FaceSpace:
    """ICT's identity modes around the neutral ``ict`` actor.

    Attributes
    ----------
    mean : Actor, the neutral head (``fc.builtin_actor("ict")``)
    n_modes : int, M (the modes shipped: see ``facecore.ict``)
    """

    def __init__(self):
        from .builtin import _ict_base

        from .ict import identity_modes

        self.mean = _ict_base()
        self.n_modes = identity_modes().shape[0]

    def _weights(self, weights) -> np.ndarray:
        w = np.asarray(weights, dtype=np.float64)
        if w.ndim != 1 or len(w) > self.n_modes:
            raise FaceError(f"weights must be a 1D array of at most {self.n_modes} values (one per mode), got shape {w.shape}")
        if not np.isfinite(w).all():
            raise FaceError("weights must be finite numbers")
        return np.pad(w, (0, self.n_modes - len(w)))

    def points(self, weights) -> np.ndarray:
        """(V, 3) mm: the face at ``weights`` (M,) or fewer (the rest 0), in standard deviations."""
        w = self._weights(weights)
        used = np.flatnonzero(w)
        if len(used) <= 8:   # a few modes (the named people, one slider): read only those
            from .ict import identity_modes

            modes = identity_modes()
            offset = np.tensordot(w[used], modes[used].astype(np.float64), axes=1)
        else:
            offset = (w.astype(np.float32) @ _mode_matrix()).reshape(-1, 3)
        return self.mean.points + offset

    def at(self, weights, name: str = "face") -> Actor:
        """The actor at ``weights`` (see ``points``): the mean's mesh, parts, rig and targets."""
        pts = self.points(weights)
        pts.setflags(write=False)
        return self.mean._copy(points=pts, name=name, history=(), base_points=None)

    def sample(self, seed: int, sigma: float = 1.0, name: str | None = None) -> Actor:
        """A random face: w_i ~ N(0, sigma^2), reproducible from ``seed``."""
        seed = int(v.number(seed, "seed"))
        sigma = v.number(sigma, "sigma")
        if sigma < 0:
            raise FaceError(f"sigma must be >= 0, got {sigma:g}")
        w = np.random.default_rng(seed).standard_normal(self.n_modes) * sigma
        return self.at(w, name or f"face{seed}")

    def _same_mesh(self, actor: Actor, what: str) -> None:
        if not isinstance(actor, Actor):
            raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
        if actor.n_vertices != self.mean.n_vertices or not np.array_equal(actor.faces, self.mean.faces):
            raise FaceError(f"{what} of {actor.name!r} ({actor.n_vertices} vertices, not ICT's mesh) needs the dense "
                            "correspondence to ICT's mesh, which this version does not have: use a face of ICT's mesh")

    def fit(self, actor: Actor) -> np.ndarray:
        """(M,) the weights whose face is closest to ``actor``'s points (least squares over every
        vertex, in the actor's frame). ICT's mesh only (else FaceError)."""
        self._same_mesh(actor, "fitting")
        offset = (np.asarray(actor.points) - self.mean.points).reshape(-1)
        b = _mode_matrix().astype(np.float64) @ offset
        return np.linalg.solve(_gram(), b)

    def caricature(self, actor: Actor, k: float, name: str | None = None) -> Actor:
        """The actor exaggerated ``k`` times away from the mean face: mean + k (face - mean)
        (k = 1 the face itself, 0 the mean, < 0 the anti-face). ICT's mesh only."""
        self._same_mesh(actor, "a caricature")
        k = v.number(k, "k")
        pts = self.mean.points + k * (np.asarray(actor.points) - self.mean.points)
        pts.setflags(write=False)
        return actor._copy(points=pts, name=name or f"{actor.name}x{k:g}", history=(), base_points=None)
