"""The face space of ICT-FaceKit: faces as the neutral head plus a weighted sum of identity modes.

A face is ``points = mean + sum_i w_i * mode_i`` (ICT's ``deform_mesh`` without expressions):
``mode_i`` (V, 3) mm, weights ``w`` (M,) in standard deviations (ICT draws w_i ~ N(0, 1)).
Every face of the space shares ICT's mesh, so morphs between them are exact vertex blends,
and its expression targets (offsets) stay valid on every one of them.
"""
from __future__ import annotations

import numpy as np

from . import _validate as v
from . import ict
from .actor import Actor, frozen
from .builtin import builtin_actor
from .errors import FaceError
from .interpolation.correspondence import Correspondence, correspond, same_mesh


class FaceSpace:
    """ICT's identity modes around the neutral ``ict`` actor.

    Attributes
    ----------
    mean : Actor, the neutral head (``fc.builtin_actor("ict")``)
    n_modes : int, M (the modes shipped: see ``facecore.ict``)
    """

    def __init__(self):
        self.mean = builtin_actor("ict")
        self.n_modes = ict.identity_modes().shape[0]

    def _weights(self, weights) -> np.ndarray:
        w = np.asarray(weights, dtype=np.float64)
        if w.ndim != 1 or len(w) > self.n_modes:
            raise FaceError(f"weights must be a 1D array of at most {self.n_modes} values (one per mode), "
                            f"got shape {w.shape}")
        if not np.isfinite(w).all():
            raise FaceError("weights must be finite numbers")
        return np.pad(w, (0, self.n_modes - len(w)))

    def points(self, weights) -> np.ndarray:
        """(V, 3) mm: the face at ``weights`` (M,) or fewer (the rest 0), in standard deviations."""
        return ict.identity_points(self.mean.points, self._weights(weights))

    def at(self, weights, name: str = "face") -> Actor:
        """The actor at ``weights`` (see ``points``): the mean's mesh, parts, rig and targets."""
        return self.mean.evolve(points=frozen(self.points(weights)), name=name, history=(), base_points=None)

    def sample(self, seed: int, sigma: float = 1.0, name: str | None = None) -> Actor:
        """A random face: w_i ~ N(0, sigma^2), reproducible from ``seed``."""
        return self.at(self.sample_weights(seed, sigma), name or f"face{int(seed)}")

    def sample_weights(self, seed: int, sigma: float = 1.0) -> np.ndarray:
        """(M,) the weights of ``sample(seed, sigma)``."""
        seed = int(v.number(seed, "seed"))
        sigma = v.number(sigma, "sigma")
        if sigma < 0:
            raise FaceError(f"sigma must be >= 0, got {sigma:g}")
        return np.random.default_rng(seed).standard_normal(self.n_modes) * sigma

    def _check(self, actor: Actor) -> bool:
        """Whether ``actor`` has ICT's mesh."""
        if not isinstance(actor, Actor):
            raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
        return same_mesh(actor, self.mean)

    def fit(self, actor: Actor, correspondence: Correspondence | None = None) -> np.ndarray:
        """(M,) the weights whose face is closest to ``actor`` (least squares, in the actor's frame):
        over every vertex on ICT's mesh; on another mesh over the skin of ICT's face and head that
        the dense correspondence of ICT's mean onto the actor covers (``correspondence``, else
        computed: seconds)."""
        if self._check(actor):
            return ict.identity_fit(self.mean.points, actor.points)
        corr = correspondence if correspondence is not None else correspond(self.mean, actor)
        if len(corr.points_on_b) != self.mean.n_vertices:
            raise FaceError("correspondence must map ICT's mesh onto the actor (correspond(space.mean, actor))")
        skin = np.zeros(self.mean.n_vertices, dtype=bool)
        for part in ("face", "head_and_neck"):
            skin[self.mean.regions[part].indices] = True
        rows = np.flatnonzero(skin & corr.covered)
        if len(rows) < 100:
            raise FaceError(f"the correspondence onto {actor.name!r} covers only {len(rows)} skin vertices of ICT's face")
        return ict.identity_fit(self.mean.points, corr.points_on_b, rows)

    def caricature(self, actor: Actor, k: float, name: str | None = None,
                   correspondence: Correspondence | None = None) -> Actor:
        """The actor exaggerated ``k`` times away from the mean face: mean + k (face - mean)
        (k = 1 the face itself, 0 the mean, < 0 the anti-face). On another mesh, ICT's face at
        k times the actor's fitted weights."""
        k = v.number(k, "k")
        name = name or f"{actor.name}x{k:g}"
        if not self._check(actor):
            return self.at(k * self.fit(actor, correspondence), name)
        pts = self.mean.points + k * (np.asarray(actor.points) - self.mean.points)
        return actor.evolve(points=frozen(pts), name=name, history=(), base_points=None)
