"""The Dask worker plugin that closes a worker's render contexts when the worker closes.

Registered by ``runner`` on every cluster a batch runs on (idempotent: once per worker, and
Dask installs it on workers that join later, such as the replacement of a killed one).
"""
from __future__ import annotations

import asyncio
import logging

from distributed.diagnostics.plugin import WorkerPlugin

log = logging.getLogger(__name__)
NAME = "facecore-render-contexts"


class RenderContexts(WorkerPlugin):
    """At teardown, close the worker's offscreen VTK windows (``worker.close_renderers``)."""

    idempotent = True     # registering it again (every run) keeps the workers' contexts

    async def teardown(self, worker) -> None:
        """Close the worker's offscreen windows on the thread that made them."""
        from .worker import close_renderers

        # an OpenGL context belongs to the thread that made it current: close the windows on
        # the task thread that made them (one per worker here), not on the event loop's
        executor = worker.executors.get("default")
        try:
            if executor is None:
                close_renderers()
            else:
                await asyncio.wait_for(asyncio.wrap_future(executor.submit(close_renderers)), timeout=30)
        except Exception as exc:   # a worker going down anyway: say so, do not stop its close
            log.warning("closing the render contexts failed: %s", exc)
