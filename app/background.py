"""Long work (loading a large scan, preparing a morph, composing) off the GUI thread, with a
real cancel flag, the results delivered back on the GUI thread.

One ``JobRunner`` (the document's ``jobs``) owns every running job: a running QThread must
outlive every Python reference to it, and closing the window cancels and waits for them all.
The work is a function of one argument, ``cancelled``: a callable that turns True once the job
is cancelled, to pass as facecore's ``cancel=`` (``fc.Morph``, ``fc.compose_grid``, ...), which
then stops with ``Cancelled``.

A thread is enough when the work spends its time in calls that release the interpreter (file
reading, most numpy). Work that holds it for seconds in C (the grids of a morph: scipy, triangle)
starves the GUI thread even from another thread, so ``JobRunner.start_in_process`` sends it to a
worker process instead: the job's thread only waits for it, and its Cancel sets the process's
flag (``app.workers.cancel_requested``).
"""
from __future__ import annotations

import atexit
import logging
import threading
from typing import TYPE_CHECKING

from PySide6 import QtCore

import facecore as fc
from facecore.errors import Cancelled

from . import workers

if TYPE_CHECKING:
    from concurrent.futures import ProcessPoolExecutor

log = logging.getLogger(__name__)


class Job(QtCore.QThread):
    """Runs ``work(cancelled)`` in a thread; ``succeeded(result)``, ``failed(message)`` or
    ``cancelled()`` arrive on the GUI thread (queued to the runner's receiver)."""

    succeeded = QtCore.Signal(object)
    failed = QtCore.Signal(str)
    was_cancelled = QtCore.Signal()

    def __init__(self, work, parent=None):
        super().__init__(parent)
        self.work = work
        self._cancel = threading.Event()
        self.delivered = False

    def cancel(self) -> None:
        """Ask the work to stop (it checks at least every 0.5 s); its result, if it still
        finishes, is not delivered."""
        self._cancel.set()

    def is_cancelled(self) -> bool:
        return self._cancel.is_set()

    def run(self):
        try:
            result = self.work(self.is_cancelled)
        except Cancelled:
            self.was_cancelled.emit()
        except fc.FaceError as exc:
            self.failed.emit(str(exc))
        except Exception as exc:  # never a traceback in the app: report it as a message
            log.exception("background job failed")
            self.failed.emit(f"unexpected error: {type(exc).__name__}: {exc}")
        else:
            if self.is_cancelled():
                self.was_cancelled.emit()
            else:
                self.succeeded.emit(result)

    def wait_delivered(self, timeout_ms: int = 600_000) -> bool:
        """Block until the job is done and its result (or error) has been handed to the
        callbacks, running the GUI event loop for that (scripts and tests); False on timeout.
        ``wait()`` is QThread's plain wait, which runs no events."""
        if not self.wait(timeout_ms):
            return False
        deadline = QtCore.QDeadlineTimer(5000)
        while not self.delivered and not deadline.hasExpired():
            QtCore.QCoreApplication.processEvents(QtCore.QEventLoop.AllEvents, 50)
        return self.delivered


class _Receiver(QtCore.QObject):
    """Lives on the GUI thread so that the queued signals call back there."""

    def __init__(self, job: Job, on_done, on_error, on_cancelled, release):
        super().__init__()
        self.job, self.release = job, release
        self.on_done, self.on_error, self.on_cancelled = on_done, on_error, on_cancelled

    def _deliver(self, callback, *args):
        self.job.delivered = True
        try:
            if callback is not None:
                callback(*args)
        finally:
            self.release(self.job)

    @QtCore.Slot(object)
    def done(self, result):
        self._deliver(self.on_done, result)

    @QtCore.Slot(str)
    def error(self, message):
        self._deliver(self.on_error, message)

    @QtCore.Slot()
    def cancelled(self):
        self._deliver(self.on_cancelled)


class JobRunner(QtCore.QObject):
    """Starts jobs and keeps them until they have finished."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.running: set[Job] = set()

    def start(self, work, on_done, on_error, on_cancelled=None) -> Job:
        """Run ``work(cancelled)`` off the GUI thread; then ``on_done(result)``,
        ``on_error(message)`` or ``on_cancelled()`` on the GUI thread."""
        job = Job(work)
        self.running.add(job)   # kept until its result is delivered (see _release)
        job.receiver = _Receiver(job, on_done, on_error, on_cancelled, self._release)
        job.succeeded.connect(job.receiver.done, QtCore.Qt.QueuedConnection)
        job.failed.connect(job.receiver.error, QtCore.Qt.QueuedConnection)
        job.was_cancelled.connect(job.receiver.cancelled, QtCore.Qt.QueuedConnection)
        job.start()
        return job

    def start_in_process(self, function, args: tuple, on_done, on_error, on_cancelled=None) -> Job:
        """``function(*args)`` in the worker process (both picklable, the function at the top of
        ``app.workers``, which reads the job's Cancel through ``workers.cancel_requested``); the
        result, error or cancellation comes back on the GUI thread as for ``start``."""
        return self.start(lambda cancelled: _in_process(function, args, cancelled), on_done, on_error, on_cancelled)

    def _release(self, job: Job) -> None:
        # the result is out, so the thread is at its very end: join it before letting it go
        job.wait()
        self.running.discard(job)

    def shutdown(self, timeout_ms: int = 30_000) -> None:
        """Cancel every running job and wait for their threads (the window closes)."""
        jobs = list(self.running)
        for job in jobs:
            job.cancel()
        for job in jobs:
            job.wait(timeout_ms)


# One worker process, spawned on first use (a fork would copy the GUI's Qt and OpenGL state), with
# one cancel flag: the jobs take turns in it (the lock), so the flag is always the running job's.
_POOL: ProcessPoolExecutor | None = None
_FLAG = None
_POOL_LOCK = threading.Lock()
_POLL_S = 0.05   # how soon a Cancel reaches the process


def _pool() -> tuple[ProcessPoolExecutor, object]:
    global _POOL, _FLAG
    if _POOL is None:
        # imported with the first process job: multiprocessing cost the window's start 30 ms
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        context = multiprocessing.get_context("spawn")
        _FLAG = context.Event()
        _POOL = ProcessPoolExecutor(max_workers=1, mp_context=context, initializer=workers.init,
                                    initargs=(_FLAG,))
        atexit.register(_POOL.shutdown, cancel_futures=True)
    return _POOL, _FLAG


def _in_process(function, args: tuple, cancelled):
    """Run ``function(*args)`` in the worker process, passing the job's Cancel on; its result, or
    its exception (``Cancelled`` once the flag stopped it) raised here."""
    global _POOL
    from concurrent.futures import TimeoutError as FutureTimeout
    from concurrent.futures.process import BrokenProcessPool

    with _POOL_LOCK:
        pool, flag = _pool()
        flag.clear()
        future = pool.submit(function, *args)
        try:
            while True:
                try:
                    return future.result(timeout=_POLL_S)
                except FutureTimeout:
                    if cancelled():
                        flag.set()
        except BrokenProcessPool:   # the worker died (killed, out of memory): the next job spawns anew
            _POOL = None
            raise fc.FaceError("the worker process stopped before the work was done") from None
