"""Shape targets stored sparse: only the vertices a blendshape moves (as MakeHuman stores its
morph targets), each dense (V, 3) array built on first use.

ICT's 57 expression shapes move 663k vertex rows in all, of 57 x 26,719: dense float64 they
take 36 MB per actor and 0.1-0.3 s to build; sparse (float32 offsets), 10 MB shared by every
ICT actor, read on first use, and the rig applies them as (rows, deltas) pairs without
densifying anything.
"""
from __future__ import annotations

import threading
from typing import Iterator, Mapping

import numpy as np

from .errors import FaceError


class SparseTargets(Mapping):
    """Read-only {name: (V, 3) float64 offsets}, stored as {name: (rows (k,) int sorted unique,
    deltas (k, 3) float32 or float64)}; ``sparse(name)`` gives the pair, ``[name]`` the dense
    float64 array.

    ``entries`` may be a callable returning that dict, with ``names`` given: the arrays are then
    read on first use (the names alone answer ``in``, ``len`` and iteration), so an actor whose
    shapes are never played never reads them.
    """

    def __init__(self, n_vertices: int, entries, names=None):
        self.n_vertices = int(n_vertices)
        self._lock = threading.Lock()
        self._dense: dict = {}
        if callable(entries):
            if names is None:
                raise FaceError("SparseTargets with a loader needs the target names")
            self._names = tuple(str(n) for n in names)
            self._loader, self._entries = entries, None
        else:
            self._loader = None
            self._entries = self._checked(entries)
            self._names = tuple(self._entries)

    def _checked(self, entries) -> dict:
        out = {}
        for name, (rows, deltas) in dict(entries).items():
            if not isinstance(name, str) or not name:
                raise FaceError(f"target names must be non-empty strings, got {name!r}")
            rows = np.asarray(rows)
            if rows.dtype.kind not in "iu":
                raise FaceError(f"target {name!r}: rows must be vertex numbers, got dtype {rows.dtype}")
            deltas = np.asarray(deltas)
            if deltas.dtype not in (np.float32, np.float64):
                deltas = deltas.astype(np.float64)
            if rows.ndim != 1 or deltas.shape != (len(rows), 3):
                raise FaceError(f"target {name!r}: rows must be (k,) and deltas (k, 3), got {rows.shape} and {deltas.shape}")
            if len(rows) and (rows.min() < 0 or rows.max() >= self.n_vertices or np.any(np.diff(rows) <= 0)):
                raise FaceError(f"target {name!r}: rows must be sorted unique vertex numbers below {self.n_vertices}")
            if not np.isfinite(deltas).all():
                raise FaceError(f"target {name!r} has non-finite offsets")
            rows.setflags(write=False)
            deltas.setflags(write=False)
            out[name] = (rows, deltas)
        return out

    def _all(self) -> dict:
        if self._entries is None:
            with self._lock:
                if self._entries is None:
                    entries = self._checked(self._loader())
                    if tuple(entries) != self._names:
                        raise FaceError("the loaded targets are not the ones named")
                    self._entries = entries
        return self._entries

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
        return self._all()[name]

    def __getitem__(self, name: str) -> np.ndarray:
        dense = self._dense.get(name)
        if dense is None:
            rows, deltas = self._all()[name]
            dense = np.zeros((self.n_vertices, 3))
            dense[rows] = deltas
            dense.setflags(write=False)
            with self._lock:
                dense = self._dense.setdefault(name, dense)
        return dense

    def __contains__(self, name) -> bool:
        return name in self._names

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)

    def __repr__(self) -> str:
        return f"SparseTargets({len(self)} targets over {self.n_vertices} vertices)"
