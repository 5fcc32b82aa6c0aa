"""Test helpers shared by the suites: small hand-made meshes and the real faces in ../shared."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import facecore as fc

SHARED_FACES = Path(os.environ.get("HUMANFACTORY_SHARED", Path(__file__).resolve().parents[2] / "shared")) / "data" / "faces"


def shared_face(relative: str) -> Path:
    path = SHARED_FACES / relative
    if not path.exists():
        pytest.skip(f"real face mesh {relative} not found under {SHARED_FACES} (../shared is absent)")
    return path


def grid_actor(nx: int = 5, ny: int = 4, spacing: float = 1.0, name: str = "grid") -> fc.Actor:
    """A flat nx * ny grid in the z = 0 plane: vertex i*ny + j at (i, j, 0) * spacing."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    points = np.stack([i.ravel(), j.ravel(), np.zeros(i.size)], axis=1) * spacing
    quads = []
    for a in range(nx - 1):
        for b in range(ny - 1):
            v = a * ny + b
            quads += [[v, v + ny, v + ny + 1], [v, v + ny + 1, v + 1]]
    return fc.Actor(points, np.array(quads), name=name)
