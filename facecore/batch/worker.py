"""What runs inside a worker process: the item wrapper and the per-process render contexts.

``execute`` runs one item of a job and returns its manifest record. A FaceError (a mesh with
no face, a take naming an unknown expression) is the item's own fault: it becomes a "failed"
record and the job goes on. Anything else (a crash, a full disk) propagates, and the scheduler
retries the item a bounded number of times.

Rendering contexts are expensive (an offscreen VTK window and the mesh uploaded: seconds) and
every synthetic face of a job shares one mesh, so each worker process keeps its renderers in a
module-level cache keyed by (mesh key, size, views) and reuses them across tasks; only the
points, camera and lights change per item. VTK is loaded on the first render, never on import.
"""
from __future__ import annotations

import logging
import os
import threading
import time
from pathlib import Path

from ..errors import FaceError

log = logging.getLogger(__name__)
_RENDERERS: dict = {}
_ONE_AT_A_TIME = threading.Lock()   # the cached renderers are not thread-safe


def renderer(key: str, actor, size, views=("front",), exact_depth: bool = False):
    """This process's FrameRenderer for ``key`` (a mesh shared by many items) at ``size``."""
    cache_key = (key, tuple(size), tuple(views), exact_depth)
    if cache_key not in _RENDERERS:
        from ..rendering import FrameRenderer   # VTK loads here, in the worker, once

        _RENDERERS[cache_key] = FrameRenderer(actor, size, views, exact_depth=exact_depth)
    return _RENDERERS[cache_key]


def job_module(kind: str):
    """The module of job ``kind`` (plan, shared, run)."""
    from .jobs import register, render, synthesize

    return {"register": register, "synthesize": synthesize, "render": render}[kind]


def execute(kind: str, item, shared, output: str, checksum: str) -> dict:
    """Run ``item`` of job ``kind`` writing into ``output``; its manifest record."""
    start = time.perf_counter()
    record = {"id": item.id, "checksum": checksum, "pid": os.getpid()}
    try:
        with _ONE_AT_A_TIME:
            result = job_module(kind).run(item, shared, Path(output))
    except FaceError as exc:
        log.info("item %s failed: %s", item.id, exc)
        record.update(status="failed", error=str(exc), outputs=[], metrics={}, thumbnail=None)
    else:
        record.update(status="done", error=None, outputs=result["outputs"], metrics=result.get("metrics", {}),
                      thumbnail=result.get("thumbnail"))
    record["seconds"] = round(time.perf_counter() - start, 4)
    return record
