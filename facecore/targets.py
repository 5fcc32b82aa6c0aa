"""Shape targets stored sparse: only the vertices a blendshape moves (as MakeHuman stores its
morph targets), each dense (V, 3) array built on first use.

ICT's 57 expression shapes move 663k vertex rows in all, of 57 x 26,719: dense float64 they
take 36 MB per actor and 0.1-0.3 s to build; sparse, 16 MB shared by every ICT actor, and
the rig applies them as (rows, deltas) pairs without densifying anything.
"""
from __future__ import annotations

import threading
from typing import Iterator, Mapping

import numpy as np

from .errors import FaceError


class SparseTargets(Mapping):
    """Read-only {name: (V, 3) float64 offsets}, stored as {name: (rows (k,) int64 sorted unique,
    deltas (k, 3) float64)}; ``sparse(name)`` gives the pair, ``[name]`` the dense array."""

    def __init__(self, n_vertices: int, entries: Mapping):
        self.n_vertices = int(n_vertices)
        self._entries = {}
        for name, (rows, deltas) in dict(entries).items():
            if not isinstance(name, str) or not name:
                raise FaceError(f"target names must be non-empty strings, got {name!r}")
            rows = np.asarray(rows, dtype=np.int64)
            deltas = np.asarray(deltas, dtype=np.float64)
            if rows.ndim != 1 or deltas.shape != (len(rows), 3):
                raise FaceError(f"target {name!r}: rows must be (k,) and deltas (k, 3), got {rows.shape} and {deltas.shape}")
            if len(rows) and (rows.min() < 0 or rows.max() >= self.n_vertices or np.any(np.diff(rows) <= 0)):
                raise FaceError(f"target {name!r}: rows must be sorted unique vertex numbers below {self.n_vertices}")
            if not np.isfinite(deltas).all():
                raise FaceError(f"target {name!r} has non-finite offsets")
            rows.setflags(write=False)
            deltas.setflags(write=False)
            self._entries[name] = (rows, deltas)
        self._dense: dict = {}
        self._lock = threading.Lock()

    @classmethod
    def from_dense(cls, targets: Mapping, n_vertices: int) -> "SparseTargets":
        """From {name: (V, 3)} offsets: the rows that move."""
        if isinstance(targets, SparseTargets):
            return targets
        entries = {}
        for name, delta in targets.items():
            delta = np.asarray(delta, dtype=np.float64)
            rows = np.flatnonzero(np.abs(delta).max(axis=1) > 0) if len(delta) else np.zeros(0, np.int64)
            entries[name] = (rows, delta[rows])
        return cls(n_vertices, entries)

    def sparse(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(rows (k,), deltas (k, 3)) of target ``name``, read-only."""
        return self._entries[name]

    def __getitem__(self, name: str) -> np.ndarray:
        dense = self._dense.get(name)
        if dense is None:
            rows, deltas = self._entries[name]
            dense = np.zeros((self.n_vertices, 3))
            dense[rows] = deltas
            dense.setflags(write=False)
            with self._lock:
                dense = self._dense.setdefault(name, dense)
        return dense

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"SparseTargets({len(self)} targets over {self.n_vertices} vertices)"
