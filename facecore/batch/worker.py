"""What runs inside a worker process: the item wrapper and the per-process render contexts.

``execute`` runs one item of a job and returns its manifest record. A FaceError (a mesh with
no face, a take naming an unknown expression) is the item's own fault: it becomes a "failed"
record and the job goes on. Anything else (a crash, a full disk) propagates, and the scheduler
retries the item a bounded number of times.

Rendering contexts are expensive (an offscreen VTK window: a second or more) and every item of
a job draws at one size, so each worker process keeps one render context per (size, views,
depth mode) in a module-level cache and reuses it across tasks: only the mesh (when an item
shows another one: ``FrameRenderer.show``), points, camera and lights change per item. At most
``MAX_CONTEXTS`` stay open (two jobs on one cluster: the older one's is closed). VTK is loaded on
the first render, never on import. ``RenderContexts`` (a Dask worker plugin, ``plugin.py``)
closes them when the worker closes; ``render_contexts()`` counts them.
"""
from __future__ import annotations

import logging
import os
import threading
import time
from collections import OrderedDict
from pathlib import Path

from ..errors import FaceError

log = logging.getLogger(__name__)
MAX_CONTEXTS = 2
_RENDERERS: OrderedDict = OrderedDict()   # (size, views, exact_depth) -> [mesh key, FrameRenderer]
_COUNTS = {"created": 0, "closed": 0, "reused": 0}
_ONE_AT_A_TIME = threading.Lock()   # the cached renderers are not thread-safe


def renderer(key: str, actor, size, views=("front",), exact_depth: bool = False):
    """This process's FrameRenderer at ``size`` x ``views`` showing ``actor``, the mesh that
    ``key`` names (many items share one: "ict"); made on the first call, reused after."""
    cache_key = (tuple(size), tuple(views), exact_depth)
    entry = _RENDERERS.get(cache_key)
    if entry is None:
        from ..rendering import FrameRenderer   # VTK loads here, in the worker, once

        while len(_RENDERERS) >= MAX_CONTEXTS:
            _RENDERERS.popitem(last=False)[1][1].close()
            _COUNTS["closed"] += 1
        entry = _RENDERERS[cache_key] = [key, FrameRenderer(actor, size, views, exact_depth=exact_depth)]
        _COUNTS["created"] += 1
    else:
        _RENDERERS.move_to_end(cache_key)
        _COUNTS["reused"] += 1
        if entry[0] != key:
            entry[1].show(actor)
            entry[0] = key
    return entry[1]


def close_renderers() -> int:
    """Close this process's render contexts (at worker teardown); how many were open."""
    n = len(_RENDERERS)
    with _ONE_AT_A_TIME:
        while _RENDERERS:
            _RENDERERS.popitem(last=False)[1][1].close()
            _COUNTS["closed"] += 1
    return n


def render_contexts() -> dict:
    """This process's render contexts: {"created", "closed", "reused" (calls that found one
    made), "open", "pid"}."""
    return {**_COUNTS, "open": len(_RENDERERS), "pid": os.getpid()}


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
