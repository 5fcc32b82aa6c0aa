"""Opening a large OBJ: a 1.3M-vertex coloured face-sized grid (about 200 MB of text) read by
``fc.load_actor``, next to reading the file's bytes, and its peak memory against the file size.

Goal (performance issue): at most 4 s and a peak of at most 3x the file.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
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


# the peak in a fresh process, from its resident high-water mark (VmHWM, kB): tracemalloc would
# miss what Arrow's own memory pool allocates, and ru_maxrss can keep the parent's across exec
PEAK = """import re, sys
import facecore as fc, pyarrow
hwm = lambda: int(re.search(r"VmHWM:\\s+(\\d+)", open("/proc/self/status").read()).group(1)) * 1024
before = hwm()
fc.load_actor(sys.argv[1])
print(hwm() - before)
"""


def _peak_bytes(path: Path) -> int:
    """Bytes the resident size grew by while ``load_actor`` read ``path`` in a fresh process."""
    done = subprocess.run([sys.executable, "-c", PEAK, str(path)], capture_output=True, text=True, check=True,
                          timeout=600)
    return int(done.stdout.split()[-1])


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
        assert fc.load_actor(path).n_vertices == actor.n_vertices
        peak = _peak_bytes(path)
        rows.append([f"{actor.n_vertices:,}", f"{size / 1e6:.0f}", load, read, load / read, peak / 1e6, peak / size,
                     "yes" if load <= 4 and peak <= 3 * size else "NO"])
    return table("Opening a large OBJ (load_actor) vs reading its bytes, best of 3",
                 ["vertices", "file MB", "load s", "read bytes s", "x read", "peak MB (resident)", "peak x file",
                  "<= 4 s, <= 3x"], rows)


if __name__ == "__main__":
    print(run())
