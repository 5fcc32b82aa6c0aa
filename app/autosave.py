"""Autosave and crash recovery: the open project is written every few minutes to a recovery
file beside the user's data; after a crash the next start offers it back.

- The recovery file is ``<AppDataLocation>/recovery/autosave-<PID>.hfp`` ($HUMANFACTORY_RECOVERY
  names the folder instead; tests use it), one per running editor, written atomically by
  facecore off the GUI thread. Its ``extras["recovery"]`` holds when it was saved and the
  project file it came from.
- The snapshot is taken on the GUI thread (actors are immutable, so it is a shallow copy);
  serialising and writing happen in a background job.
- A clean exit removes the file. A file whose PID no longer runs is what a crash left:
  ``recoverable()`` lists those, newest first.
"""
from __future__ import annotations

import copy
import datetime as dt
import logging
import os
import re
from dataclasses import dataclass
from pathlib import Path

import shiboken6
from PySide6 import QtCore

import facecore as fc

log = logging.getLogger(__name__)

DEFAULT_MINUTES = 2.0
RECOVERY_KEY = "recovery"
_NAME = re.compile(r"^autosave-(\d+)\.hfp$")


def autosave_minutes() -> float:
    """The autosave interval of the Preferences (minutes; 0 = off)."""
    from .recent import settings

    try:
        return max(0.0, float(settings().value("autosave_minutes", DEFAULT_MINUTES)))
    except (TypeError, ValueError):
        return DEFAULT_MINUTES


def recovery_folder() -> Path:
    override = os.environ.get("HUMANFACTORY_RECOVERY")
    if override:
        return Path(override)
    base = QtCore.QStandardPaths.writableLocation(QtCore.QStandardPaths.AppDataLocation)
    return Path(base or Path.home() / ".humanfactory") / "recovery"


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


@dataclass(frozen=True)
class Recovery:
    """A recovery file a crashed editor left: where, when it was saved, what it came from."""

    path: Path
    saved_at: dt.datetime
    source: str | None

    def describe(self) -> str:
        when = self.saved_at.astimezone().strftime("%Y-%m-%d %H:%M:%S")
        what = Path(self.source).name if self.source else "an unsaved project"
        return f"{what}, autosaved at {when}"


def recoverable(folder: Path | None = None) -> list[Recovery]:
    """Recovery files of editors that are no longer running, newest first (unreadable ones
    are skipped: they are reported when opened)."""
    folder = recovery_folder() if folder is None else folder
    found = []
    try:
        entries = list(folder.iterdir())
    except OSError:
        return found
    for path in entries:
        match = _NAME.match(path.name)
        if not match or _alive(int(match.group(1))):
            continue
        try:
            info = fc.load_project(path).extras.get(RECOVERY_KEY, {})
            saved_at = dt.datetime.fromisoformat(info["saved_at"])
            found.append(Recovery(path, saved_at, info.get("source")))
        except (fc.FaceError, KeyError, TypeError, ValueError) as exc:
            log.warning("skipping recovery file %s: %s", path.name, exc)
    return sorted(found, key=lambda r: r.saved_at, reverse=True)


def recover(recovery: Recovery) -> tuple[fc.Project, Path | None]:
    """The project of a recovery file, without its recovery note, and the file it came from."""
    from .document import validate_project

    project = validate_project(fc.load_project(recovery.path), recovery.path.name)
    project.extras.pop(RECOVERY_KEY, None)
    return project, Path(recovery.source) if recovery.source else None


def snapshot(document) -> fc.Project:
    """A copy of the document's project that later edits do not change (GUI thread)."""
    source = str(document.path) if document.path else None
    extras = copy.deepcopy(document.project.extras)
    extras[RECOVERY_KEY] = {"saved_at": dt.datetime.now(dt.timezone.utc).isoformat(), "source": source}
    return fc.Project(list(document.project.actors.values()), extras)


class QtAutosave(QtCore.QObject):
    """Saves ``document`` to its recovery file every ``minutes`` while it has unsaved changes."""

    saved = QtCore.Signal(object)     # the recovery file's Path, after each autosave
    failed = QtCore.Signal(str)

    def __init__(self, document, minutes: float = DEFAULT_MINUTES, parent=None):
        super().__init__(parent)
        self.document = document
        self.path = recovery_folder() / f"autosave-{os.getpid()}.hfp"
        self.timer = QtCore.QTimer(self)
        self.timer.timeout.connect(self.autosave_now)
        self._changes = 0           # undo-stack moves so far: any edit, undo or redo changes it
        self._saved_changes = None  # the count the recovery file holds
        self._job = None
        document.undo_stack.indexChanged.connect(self._on_index_changed)
        self.set_interval(minutes)

    @QtCore.Slot(int)
    def _on_index_changed(self, index: int) -> None:
        self._changes += 1

    def set_interval(self, minutes: float) -> None:
        """Autosave every ``minutes`` (0 turns it off)."""
        self.minutes = max(0.0, float(minutes))
        if self.minutes > 0:
            self.timer.start(max(1, int(self.minutes * 60_000)))
        else:
            self.timer.stop()

    @QtCore.Slot()
    def autosave_now(self) -> None:
        """Start a background save of the project when it changed since the last one."""
        stack = self.document.undo_stack
        if self._job is not None:
            return   # the previous one is still writing
        if stack.isClean():
            self.discard()   # nothing unsaved to recover
            return
        if self._saved_changes == self._changes:
            return
        marker = self._changes
        project, path = snapshot(self.document), self.path

        def write(cancelled):   # a recovery file is small and written whole: not cancellable
            path.parent.mkdir(parents=True, exist_ok=True)
            return fc.save_project(project, path)

        def done(result):
            if not shiboken6.isValid(self):   # the window closed while the file was written
                return
            self._job = None
            self._saved_changes = marker
            self.saved.emit(result)

        def failed(message):
            self._job = None
            log.warning("autosave failed: %s", message)
            self.failed.emit(message)

        def cancelled():
            self._job = None

        self._job = self.document.jobs.start(write, done, failed, cancelled)

    def wait(self) -> None:
        """Block until a running autosave is written (exit, tests)."""
        if self._job is not None:
            self._job.wait()

    def discard(self) -> None:
        """Remove this editor's recovery file (a clean exit, or the project was saved)."""
        self.wait()
        self._saved_changes = None
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass
        except OSError as exc:
            log.warning("cannot remove recovery file %s: %s", self.path, exc)


def ask_to_recover(parent, recovery: Recovery) -> bool:
    from PySide6 import QtWidgets

    answer = QtWidgets.QMessageBox.question(
        parent, "Recover unsaved work",
        f"Human Factory did not close normally. Recover {recovery.describe()}?\n\n"
        "No discards it.", QtWidgets.QMessageBox.Yes | QtWidgets.QMessageBox.No, QtWidgets.QMessageBox.Yes)
    return answer == QtWidgets.QMessageBox.Yes


def offer_recovery(window, ask=ask_to_recover) -> Recovery | None:
    """At start-up: offer the newest recovery file a crashed editor left (``ask(window,
    recovery)`` says yes or no); install it as an unsaved project when accepted. The offered
    file is removed once recovered or declined (older ones too), so it is offered once.
    Returns what was recovered."""
    found = recoverable()
    if not found:
        return None
    latest, accepted = found[0], ask(window, found[0])
    recovered = None
    if accepted:
        try:
            project, source = recover(latest)
        except fc.FaceError as exc:
            window.show_error(f"Cannot recover {latest.path.name}", str(exc))
        else:
            window.document.set_project(project, source)
            window.document.undo_stack.resetClean()   # recovered work is unsaved until saved
            recovered = latest
    if recovered is not None or not accepted:   # a file that failed to load stays for the user to rescue
        for recovery in found:
            try:
                recovery.path.unlink()
            except OSError as exc:
                log.warning("cannot remove recovery file %s: %s", recovery.path, exc)
    return recovered
