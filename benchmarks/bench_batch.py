"""Batch throughput: ``synthesize`` on a LocalCluster of 1, 2 and 4 worker processes against a
single-process loop over the same items (issue: batch work beyond one machine).

Every run is warm: the loop has built its renderer and face space on one item first, and each
cluster has run one item per worker (renderer, face space, landmarks) before the timed run, so
the table compares steady-state items per second; cluster start-up is shown apart.

"cores busy" is the CPU time of the process(es) doing the items over the run's wall time: the
loop already keeps more than one core busy (llvmpipe, Mesa's software rasteriser, renders on a
thread per core), so on this 2-core machine workers can only add what is left of the cores.
"""
from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

from ._timing import table

IDENTITIES = 6
ITEMS = IDENTITIES * 8   # x 2 expressions x 2 views x 2 lightings


def _spec(folder: Path, identities: int = IDENTITIES, seed: int = 3):
    from facecore.batch import parse_spec

    return parse_spec({"job": "synthesize", "output": "out", "synthesize": {
        "identities": identities, "seed": seed, "size": [128, 128], "expressions": ["rest", "smile"],
        "views": ["front", "three-quarter"], "lighting": ["studio", "key"]}}, folder)


def _cpu_seconds() -> float:
    """CPU seconds (user + system, every thread) this process has used."""
    times = os.times()
    return times.user + times.system


def _loop(folder: Path) -> tuple[float, float]:
    """(seconds, cores busy) for the items run one after another in this process (warm)."""
    from facecore.batch.jobs import synthesize

    spec = _spec(folder)
    items = synthesize.plan(spec)
    shared = synthesize.shared(spec)
    synthesize.run(items[0], shared, folder / "warm")
    start, cpu = time.perf_counter(), _cpu_seconds()
    for item in items:
        synthesize.run(item, shared, spec.output)
    seconds = time.perf_counter() - start
    return seconds, (_cpu_seconds() - cpu) / seconds


def _cluster(folder: Path, workers: int) -> tuple[float, float, float, float]:
    """(start-up seconds, wall seconds of the run, steady items per second: from the first
    result to the last, cores busy in the workers) on a LocalCluster of ``workers`` processes."""
    import distributed

    import facecore as fc
    from facecore.batch.runner import local_cluster

    start = time.perf_counter()
    cluster = local_cluster(workers)
    client = distributed.Client(cluster)
    try:
        # one item per worker first (other seed: other ids), so every process has its renderer
        fc.batch.run(_spec(folder / "warm", identities=workers, seed=99), client=client, progress=False)
        startup = time.perf_counter() - start
        stamps = []
        cpu = sum(client.run(_cpu_seconds).values())
        summary = fc.batch.run(_spec(folder), client=client, progress=False,
                               on_record=lambda record: stamps.append(time.perf_counter()))
        assert summary.done == ITEMS, summary
        busy = (sum(client.run(_cpu_seconds).values()) - cpu) / summary.seconds
        return startup, summary.seconds, (len(stamps) - 1) / (stamps[-1] - stamps[0]), busy
    finally:
        client.close()
        cluster.close()


def run() -> str:
    root = Path(tempfile.mkdtemp(prefix="bench_batch_"))
    try:
        (root / "loop").mkdir()
        loop, loop_busy = _loop(root / "loop")
        rows = [["single-process loop", "-", f"{loop:.1f}", f"{ITEMS / loop:.2f}", f"{ITEMS / loop:.2f}", "1.00",
                 f"{loop_busy:.2f}"]]
        for workers in (1, 2, 4):
            folder = root / f"w{workers}"
            (folder / "warm").mkdir(parents=True)
            startup, seconds, steady, busy = _cluster(folder, workers)
            rows.append([f"LocalCluster, {workers} worker{'s' if workers > 1 else ''}", f"{startup:.1f}",
                         f"{seconds:.1f}", f"{ITEMS / seconds:.2f}", f"{steady:.2f}", f"{steady * loop / ITEMS:.2f}",
                         f"{busy:.2f}"])
    finally:
        shutil.rmtree(root, ignore_errors=True)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return table(f"batch synthesize: {ITEMS} items of 128 x 128 px on {os.cpu_count()} cores (load {load:.1f})",
                 ["engine", "start-up + warm-up s", "run s", "items/s (run)", "items/s (steady)",
                  "steady vs loop", "cores busy"], rows)


if __name__ == "__main__":
    print(run())
