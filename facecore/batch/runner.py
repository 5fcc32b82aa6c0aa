"""Running a batch on dask.distributed: plan, skip what is done, submit, record, report.

- No client and no scheduler address: a ``LocalCluster`` of worker processes, one per core (or
  ``workers``), one thread each (VTK rendering is single-threaded; the worker module also
  serialises items within a process, so a cluster started with more threads stays safe).
- A scheduler address (``tcp://host:8786``): that cluster (dask-jobqueue, dask-kubernetes,
  ``dask ssh`` all give one). Workers need facecore installed and the inputs and outputs folder
  at the same paths (a shared filesystem).
- The job's large inputs (the face space, the template actor) are scattered once, broadcast to
  every worker, and passed to each task by reference.
- Each item is a task with ``retries`` re-runs for crashes; a worker that dies mid-task has its
  task rescheduled by the scheduler. Only the client writes the manifest, one line per result,
  so an item appears once however often it ran; its files were renamed into place before its
  result came back, so they are complete.
"""
from __future__ import annotations

import itertools
import logging
import os
import sys
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import FaceError
from .data import input_checksum
from .manifest import Manifest, item_checksum
from .spec import Spec, load_spec
from .worker import execute, job_module

log = logging.getLogger(__name__)
IN_FLIGHT = 2000   # tasks submitted ahead of the results
TEMPORARY = (".*.tmp", ".*.part.mp4", ".*.part.gif", ".*.av.mp4")   # names the atomic writers use


@dataclass
class Summary:
    """What a run did. planned: items in the spec; skipped: already done (--resume);
    done / failed: results of this run; records: this run's manifest records."""

    planned: int
    skipped: int
    done: int = 0
    failed: int = 0
    seconds: float = 0.0
    records: list = field(default_factory=list)
    report: Path | None = None
    dashboard: str | None = None


def plan(spec: Spec, resume: bool = False):
    """(items to run with their checksums, number skipped, manifest)."""
    items = job_module(spec.kind).plan(spec)
    manifest = Manifest(spec.output)
    sums: dict[str, str] = {}
    todo, skipped = [], 0
    for item in items:
        for path in item.inputs:
            if path not in sums:
                sums[path] = input_checksum(path)     # a file, or facecore's data (data:NAME)
        checksum = item_checksum(spec.kind, item.params, {p: sums[p] for p in item.inputs})
        if resume and manifest.is_done(item.id, checksum):
            skipped += 1
        else:
            todo.append((item, checksum))
    return todo, skipped, manifest


def run(spec, client=None, scheduler: str | None = None, workers: int | None = None, resume: bool = False,
        dry_run: bool = False, progress: bool = True, on_record=None) -> Summary:
    """Run the batch ``spec`` (a Spec or a TOML path); see the module docstring.

    client : a ``distributed.Client`` to use (not closed here); else ``scheduler`` (an address)
    or a LocalCluster of ``workers`` processes (default: one per core) started and stopped here.
    resume : skip the items the manifest records as done with the same checksum.
    dry_run : plan and count only. on_record(record) is called as each result is recorded.
    """
    if not isinstance(spec, Spec):
        spec = load_spec(spec)
    start = time.perf_counter()
    todo, skipped, manifest = plan(spec, resume)
    summary = Summary(planned=len(todo) + skipped, skipped=skipped)
    if dry_run or not todo:
        summary.seconds = time.perf_counter() - start
        if not dry_run:
            summary.report = _report(spec, manifest)
        return summary
    spec.output.mkdir(parents=True, exist_ok=True)
    own = None
    if client is None:
        own = _client(scheduler, workers)
        client = own
    try:
        summary.dashboard = _dashboard(client)
        if summary.dashboard and progress:
            import importlib.util

            # without bokeh the address serves only a page saying to install it
            hint = "" if importlib.util.find_spec("bokeh") else " (its plots need bokeh>=3.1 installed)"
            print(f"dask dashboard: {summary.dashboard}{hint}", file=sys.stderr)
        _submit(spec, client, todo, manifest, summary, progress, on_record)
    finally:
        if own is not None:
            cluster = getattr(own, "cluster", None)
            own.close()
            if cluster is not None:
                cluster.close()
    _discard_temporaries(spec.output)
    manifest.compact()
    summary.report = _report(spec, manifest)
    summary.seconds = time.perf_counter() - start
    return summary


def _client(scheduler: str | None, workers: int | None):
    from distributed import Client

    if scheduler:
        try:
            return Client(scheduler, timeout="30s")
        except OSError as exc:
            raise FaceError(f"cannot reach the dask scheduler at {scheduler}: {exc}") from None
    return Client(local_cluster(workers))


def local_cluster(workers: int | None = None):
    """A LocalCluster of ``workers`` processes (default: one per core), one thread each.

    Dask starts its workers with MALLOC_TRIM_THRESHOLD_ set, which makes glibc map and unmap
    every large array afresh: synthesize ran 1.6 times slower per item with it (rendering and
    numpy allocate hundreds of kB per call). The workers here start without it (their memory
    is given back when an item's arrays are freed all the same, just not page by page)."""
    import dask
    from distributed import LocalCluster

    n = workers or os.cpu_count() or 1
    if n < 1:
        raise FaceError(f"workers must be at least 1, got {n}")
    key = "distributed.nanny.pre-spawn-environ"
    environ = {k: v for k, v in (dask.config.get(key, default={}) or {}).items() if k != "MALLOC_TRIM_THRESHOLD_"}
    with dask.config.set({key: environ}):
        # a random dashboard port: several batches (or users) on one machine do not collide
        return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                            silence_logs=logging.ERROR)


def _dashboard(client) -> str | None:
    """The dashboard's address, when the scheduler serves one (it needs bokeh installed)."""
    try:
        if "dashboard" not in client.scheduler_info().get("services", {}):
            return None
        return client.dashboard_link
    except Exception:   # a scheduler that cannot say: no address rather than a wrong one
        return None


def _submit(spec: Spec, client, todo, manifest: Manifest, summary: Summary, progress: bool, on_record) -> None:
    from distributed import as_completed
    from tqdm import tqdm

    from .plugin import NAME, RenderContexts

    client.register_plugin(RenderContexts(), name=NAME)   # closes the workers' render contexts at their end
    shared = job_module(spec.kind).shared(spec)
    [shared_future] = client.scatter([shared], broadcast=True, hash=False)
    token = uuid.uuid4().hex[:8]     # task keys unique per run: a client may run a spec twice
    futures = {}
    queue = iter(todo)
    completed = as_completed()

    def submit(n: int) -> None:
        for item, checksum in itertools.islice(queue, n):
            future = client.submit(execute, spec.kind, item, shared_future, str(spec.output), checksum,
                                   key=f"{spec.kind}-{item.id}-{token}", retries=spec.retries, pure=False)
            futures[future] = (item, checksum)
            completed.add(future)

    # a window of tasks in flight, topped up as results come: a million-item job does not
    # put a million tasks on the scheduler at once
    submit(IN_FLIGHT)
    bar = tqdm(total=len(todo), unit="item", desc=spec.kind, file=sys.stderr, disable=not progress,
               dynamic_ncols=True)
    try:
        for future in completed:
            item, checksum = futures.pop(future)
            submit(1)
            try:
                record = future.result()
            except Exception as exc:   # retries used up, or the worker died too often (KilledWorker)
                record = {"id": item.id, "checksum": checksum, "status": "failed", "outputs": [], "metrics": {},
                          "thumbnail": None, "seconds": None, "error": f"{type(exc).__name__}: {exc}"}
            manifest.add(record)
            summary.records.append(record)
            if record["status"] == "done":
                summary.done += 1
            else:
                summary.failed += 1
                log.warning("item %s failed: %s", item.id, record["error"])
            bar.update(1)
            bar.set_postfix(failed=summary.failed, refresh=False)
            if on_record is not None:
                on_record(record)
    finally:
        bar.close()
        for future in futures:
            future.cancel()


def _discard_temporaries(folder: Path) -> None:
    """Remove the temporary files a killed worker left behind (never under an output's name)."""
    for pattern in TEMPORARY:
        for path in folder.rglob(pattern):
            try:
                path.unlink()
            except OSError:
                pass


def _report(spec: Spec, manifest: Manifest) -> Path | None:
    from .report import write_report

    return write_report(spec, manifest)
