"""Long work (loading a large scan) off the GUI thread, results delivered back on it."""
from __future__ import annotations

import logging

from PySide6 import QtCore

import facecore as fc

log = logging.getLogger(__name__)


class Job(QtCore.QThread):
    """Runs ``work()`` in a thread; ``succeeded(result)`` or ``failed(message)`` arrive on the GUI thread."""

    succeeded = QtCore.Signal(object)
    failed = QtCore.Signal(str)

    def __init__(self, work, parent=None):
        super().__init__(parent)
        self.work = work

    def run(self):
        try:
            result = self.work()
        except fc.FaceError as exc:
            self.failed.emit(str(exc))
        except Exception as exc:  # never a traceback in the app: report it as a message
            log.exception("background job failed")
            self.failed.emit(f"unexpected error: {type(exc).__name__}: {exc}")
        else:
            self.succeeded.emit(result)

    def wait(self, *args) -> bool:
        """Block until done and deliver its result (scripts and tests)."""
        done = super().wait(*args)
        QtCore.QCoreApplication.processEvents()
        return done


class _Receiver(QtCore.QObject):
    """Lives on the GUI thread so that queued signals call back there."""

    def __init__(self, on_done, on_error):
        super().__init__()
        self.on_done, self.on_error = on_done, on_error

    @QtCore.Slot(object)
    def done(self, result):
        self.on_done(result)

    @QtCore.Slot(str)
    def error(self, message):
        self.on_error(message)


_RUNNING: set = set()   # a running QThread must outlive every Python reference to it


def run_in_background(work, on_done, on_error) -> Job:
    job = Job(work)
    _RUNNING.add(job)
    job.finished.connect(lambda: _RUNNING.discard(job))
    job.receiver = _Receiver(on_done, on_error)
    job.succeeded.connect(job.receiver.done, QtCore.Qt.QueuedConnection)
    job.failed.connect(job.receiver.error, QtCore.Qt.QueuedConnection)
    job.start()
    return job
