"""Regions: weighted sets of vertices of one mesh, and their set algebra.

A region is a fuzzy set over the V vertices of a mesh: vertex ``i`` belongs with weight
``w_i`` in (0, 1] (1 = fully affected by a transform), and vertices outside have weight 0.
The set operators use the standard fuzzy-set rules, so De Morgan's laws and idempotence hold:

=============  ========  =============================
operator       name      weight of vertex i
=============  ========  =============================
``a | b``      union     max(a_i, b_i)
``a & b``      inter.    min(a_i, b_i)
``a - b``      diff.     min(a_i, 1 - b_i)
``a ^ b``      sym.diff  max(min(a_i, 1-b_i), min(b_i, 1-a_i))
``~a``         compl.    1 - a_i
=============  ========  =============================

Vertices whose resulting weight is 0 are dropped. For hard regions (all weights 1) these
are the ordinary set operations.
"""
from __future__ import annotations

import numpy as np

from ._validate import real_array
from .errors import FaceError

# The fuzzy-set rules over weights in [0, 1] (the table in the module docstring); the operators,
# selection records, the CLI and the editor all go through it.
SET_OPERATIONS = {
    "union": np.maximum,
    "intersection": np.minimum,
    "difference": lambda a, b: np.minimum(a, 1.0 - b),
    "symmetric_difference": lambda a, b: np.maximum(np.minimum(a, 1.0 - b), np.minimum(b, 1.0 - a)),
}


class Region:
    """An immutable weighted vertex set over a mesh of ``n_vertices`` vertices.

    Attributes
    ----------
    indices : (K,) int64, sorted, unique
    weights : (K,) float64 in (0, 1]
    n_vertices : int, the size V of the mesh the region belongs to
    source : dict or None, a JSON description of how the region was selected (so that the
        selection can be evaluated again on another face), or None for hand-made regions.
    """

    __slots__ = ("indices", "weights", "n_vertices", "source", "is_hard", "is_full", "_flat")

    def __init__(self, indices, n_vertices: int, weights=None, source: dict | None = None):
        n_vertices = int(n_vertices)
        if n_vertices < 0:
            raise FaceError(f"n_vertices must be >= 0, got {n_vertices}")
        idx = np.asarray(indices)
        if idx.size == 0:
            idx = np.zeros(0, dtype=np.int64)
        if idx.ndim != 1 or idx.dtype.kind not in "iu":
            raise FaceError(f"indices must be a 1D array of vertex numbers, got dtype {idx.dtype} shape {idx.shape}")
        idx = idx.astype(np.int64, copy=False)
        if idx.size and (idx.min() < 0 or idx.max() >= n_vertices):
            bad = int(idx[(idx < 0) | (idx >= n_vertices)][0])
            raise FaceError(f"region references vertex {bad}, but the mesh has {n_vertices} vertices")
        if weights is None:
            w = np.ones(idx.shape, dtype=np.float64)
        else:
            w = real_array(weights, "weights", "an array of numbers in (0, 1]")
            if w.shape != idx.shape:
                raise FaceError(f"weights must have the shape of indices {idx.shape}, got {w.shape}")
            if not np.all((w > 0) & (w <= 1)):
                raise FaceError("region weights must lie in (0, 1]")
        order = np.argsort(idx, kind="stable")
        idx, w = idx[order], w[order]
        if idx.size > 1 and np.any(idx[1:] == idx[:-1]):
            # duplicates keep their largest weight
            keep_last = np.r_[idx[1:] != idx[:-1], True]
            w = np.maximum.reduceat(w, np.r_[0, np.flatnonzero(idx[1:] != idx[:-1]) + 1])
            idx = idx[keep_last]
        idx.setflags(write=False)
        w.setflags(write=False)
        object.__setattr__(self, "indices", idx)
        object.__setattr__(self, "weights", w)
        object.__setattr__(self, "n_vertices", n_vertices)
        object.__setattr__(self, "source", source)
        # flags the transforms use to skip the weight product and the gather/scatter
        object.__setattr__(self, "is_hard", bool(np.all(w == 1.0)))
        object.__setattr__(self, "is_full", idx.size == n_vertices)
        object.__setattr__(self, "_flat", None)

    def __setattr__(self, name, value):
        raise AttributeError("Region is immutable")

    def __reduce__(self):
        return (Region, (np.array(self.indices), self.n_vertices, np.array(self.weights), self.source))

    # construction -----------------------------------------------------------------
    @classmethod
    def from_weights(cls, dense, source: dict | None = None) -> "Region":
        """Region from a dense (V,) weight array; entries <= 0 are outside, > 1 clipped to 1."""
        dense = np.asarray(dense, dtype=np.float64)
        idx = np.flatnonzero(dense > 0)
        return cls(idx, len(dense), np.minimum(dense[idx], 1.0), source)

    @classmethod
    def from_mask(cls, mask, source: dict | None = None) -> "Region":
        """Hard region from a (V,) boolean mask."""
        mask = np.asarray(mask, dtype=bool)
        return cls(np.flatnonzero(mask), len(mask), None, source)

    @classmethod
    def full(cls, n_vertices: int) -> "Region":
        """Every vertex of a mesh of ``n_vertices``, at weight 1."""
        return cls(np.arange(n_vertices), n_vertices, None, {"method": "all"})

    @property
    def flat_indices(self) -> np.ndarray:
        """(3K,) indices of the selected coordinates in a flattened (V, 3) array (cached)."""
        if self._flat is None:
            flat = (np.repeat(self.indices * 3, 3).reshape(-1, 3) + np.arange(3)).reshape(-1)
            flat.setflags(write=False)
            object.__setattr__(self, "_flat", flat)
        return self._flat

    def dense(self) -> np.ndarray:
        """(V,) float64 weights, 0 outside the region."""
        out = np.zeros(self.n_vertices)
        out[self.indices] = self.weights
        return out

    def mask(self) -> np.ndarray:
        """(V,) bool membership."""
        out = np.zeros(self.n_vertices, dtype=bool)
        out[self.indices] = True
        return out

    def with_source(self, source: dict | None) -> "Region":
        """The same vertices and weights, recorded as made by ``source`` (a selection record)."""
        return Region(self.indices, self.n_vertices, self.weights, source)

    def with_weights(self, weights) -> "Region":
        """The same vertices with other weights (K,) in 0..1 (None: all 1)."""
        return Region(self.indices, self.n_vertices, weights, self.source)

    # algebra ------------------------------------------------------------------------
    def _pair(self, other) -> tuple[np.ndarray, np.ndarray]:
        if not isinstance(other, Region):
            raise FaceError(f"a region can only be combined with a region, got {type(other).__name__}")
        if other.n_vertices != self.n_vertices:
            raise FaceError(
                f"regions belong to different meshes ({self.n_vertices} and {other.n_vertices} vertices)"
            )
        return self.dense(), other.dense()

    def combine(self, other: "Region", method: str) -> "Region":
        """This region combined with ``other`` by a set operation named in ``SET_OPERATIONS``
        (union, intersection, difference, symmetric_difference); the result records both sources."""
        if method not in SET_OPERATIONS:
            raise FaceError(f"unknown set operation {method!r}; expected one of {', '.join(SET_OPERATIONS)}")
        a, b = self._pair(other)
        source = None
        if self.source is not None and other.source is not None:
            source = {"method": method, "operands": [self.source, other.source]}
        return Region.from_weights(SET_OPERATIONS[method](a, b), source)

    def __or__(self, other):
        return self.combine(other, "union")

    def __and__(self, other):
        return self.combine(other, "intersection")

    def __sub__(self, other):
        return self.combine(other, "difference")

    def __xor__(self, other):
        return self.combine(other, "symmetric_difference")

    def __invert__(self):
        source = None if self.source is None else {"method": "complement", "operands": [self.source]}
        return Region.from_weights(1.0 - self.dense(), source)

    # protocol -----------------------------------------------------------------------
    def __len__(self) -> int:
        return int(self.indices.size)

    def __contains__(self, vertex) -> bool:
        i = np.searchsorted(self.indices, vertex)
        return bool(i < self.indices.size and self.indices[i] == vertex)

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, Region)
            and self.n_vertices == other.n_vertices
            and np.array_equal(self.indices, other.indices)
            and np.array_equal(self.weights, other.weights)
        )

    def __hash__(self):
        return hash((self.n_vertices, self.indices.tobytes(), self.weights.tobytes()))

    def __repr__(self) -> str:
        kind = "hard" if self.is_hard else "soft"
        return f"Region({len(self)} of {self.n_vertices} vertices, {kind})"
