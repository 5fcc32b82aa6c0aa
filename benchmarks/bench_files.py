"""Opening a large OBJ: a 1.3M-vertex coloured face-sized grid (about 200 MB of text) read by
``fc.load_actor``, next to reading the file's bytes, and its peak memory against the file size.

Goal (performance issue): at most 4 s and a peak of at most 3x the file.
"""
from __future__ import annotations

import os
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

import facecore as fc
from facecore.files import obj_ply

from ._timing import table
from .bench_foundation import big_actor


def _best(function, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def run() -> str:
    actor = big_actor(1140)  # 1.3M vertices
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "big.obj"
        path.write_bytes(obj_ply.write_obj(np.asarray(actor.points), np.asarray(actor.faces),
                                           np.asarray(actor.colors), "big"))
        size = os.path.getsize(path)
        rows = []
        load, read = float("inf"), float("inf")
        for _ in range(3):  # alternately, so both see the same machine state
            load = min(load, _best(lambda: fc.load_actor(path), 1))
            read = min(read, _best(path.read_bytes, 1))
        tracemalloc.start()
        loaded = fc.load_actor(path)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert loaded.n_vertices == actor.n_vertices
        rows.append([f"{actor.n_vertices:,}", f"{size / 1e6:.0f}", load, read, load / read, peak / 1e6, peak / size,
                     "yes" if load <= 4 and peak <= 3 * size else "NO"])
    return table("Opening a large OBJ (load_actor) vs reading its bytes, best of 3",
                 ["vertices", "file MB", "load s", "read bytes s", "x read", "peak MB", "peak x file",
                  "<= 4 s, <= 3x"], rows)


if __name__ == "__main__":
    print(run())
