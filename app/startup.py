"""The editor's start: the window first, answering input, then the 3D view and the face.

pyvista (with the matplotlib its colours import) and VTK's modules take seconds to import on a
loaded machine, and the built-in actors take a while to build. So the window is built and shown
without them; once it is on screen and its event loop runs, a background job imports the view's
modules and builds the actors, and back on the GUI thread (Qt widgets are made there only) the
viewport makes its interactor, the project opens and the face is rendered. Until then the
viewport is a plain area in the background's colour, and menus, docks and workspaces answer.
The window is built with the Sculpt workspace's panels only; once the face is shown, the Morph
and Animate workspaces' panels are built behind it (or at once when the user goes there first).

With ``--verbose`` the start logs "window shown after" (on screen, the event loop running),
"interactive after" (the face shown and pickable) and the event loop's longest pause while the
background job ran (how well the window answered meanwhile).
"""
from __future__ import annotations

import importlib
import logging
import time

from PySide6 import QtCore

import facecore as fc

from .mainwindow import DEFERRED

log = logging.getLogger(__name__)

# what the viewport's interactor and its tools import, and the scipy modules that showing the
# first face uses (facecore imports them on first use): all of it off the GUI thread
VIEW_MODULES = ("pyvista", "pyvistaqt", "vtkmodules.vtkRenderingCore", "vtkmodules.vtkInteractionStyle",
                "vtkmodules.vtkRenderingAnnotation", "vtkmodules.vtkCommonCore",
                "scipy.sparse", "scipy.sparse.csgraph", "scipy.spatial")
TICK_MS = 50   # the pause meter's timer: coarse, as each tick takes the interpreter from the background job
BUILD_AFTER_MS = 500   # the other workspaces' panels are built this long after the face shows
LOADING = "Loading the 3D view and the built-in faces…"   # the status bar's until the face shows


def import_view_modules() -> None:
    """Import what the 3D view and the first face need (safe off the GUI thread: imports make
    no Qt widgets)."""
    for name in VIEW_MODULES:
        importlib.import_module(name)


def load_builtins(cancelled=lambda: False) -> list[fc.Actor]:
    """The view's modules imported, then the built-in actors of a new project (a background job)."""
    from facecore.pose_colors import pose_colors

    import_view_modules()
    actors = [fc.builtin_actor(name) for name in fc.builtin_actors()]
    # the first face's pose layer (its lips' pairs, its lashes' skin: 0.05 s, and the reading of
    # ICT's shapes, 0.1 s) made here, not in the GUI thread when the face is first shown
    pose_colors(actors[0])
    return actors


class QtPauseMeter(QtCore.QObject):
    """The longest gap between the ticks of a ``TICK_MS`` timer, less the interval: how long the
    event loop could not answer input."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.longest = 0.0
        self._last = time.perf_counter()
        self.timer = QtCore.QTimer(self)
        self.timer.setTimerType(QtCore.Qt.PreciseTimer)
        self.timer.timeout.connect(self._tick)
        self.timer.start(TICK_MS)

    @QtCore.Slot()
    def _tick(self) -> None:
        now = time.perf_counter()
        self.longest = max(self.longest, now - self._last - TICK_MS / 1000.0)
        self._last = now

    def stop(self) -> float:
        """Stop measuring; the longest pause in seconds."""
        self._tick()
        self.timer.stop()
        return self.longest


class QtStartup(QtCore.QObject):
    """Runs the start of ``window`` (a QtMainWindow, shown) from its event loop: ``then(window)``
    is called once the first project (the built-ins) is open and its face rendered; ``started``
    is the process's ``time.perf_counter()`` at launch, for the log."""

    face_shown = QtCore.Signal()

    def __init__(self, window, started: float, then=None):
        super().__init__(window)
        self.window, self.started, self.then = window, started, then
        self.meter: QtPauseMeter | None = None
        self.shown_after: float | None = None
        self.pause: float | None = None
        window.statusBar().showMessage(LOADING)   # in the first frame: the empty view is loading
        QtCore.QTimer.singleShot(0, self._wait_exposed)

    def _wait_exposed(self) -> None:
        handle = self.window.windowHandle()
        if handle is None or not handle.isExposed():
            QtCore.QTimer.singleShot(5, self._wait_exposed)
            return
        # exposed means painted (Qt paints a widget window as it is exposed); this runs from the
        # event loop, which from now on is free for input
        self.shown_after = time.perf_counter() - self.started
        log.info("window shown after %.2f s (on screen, answering input)", self.shown_after)
        self.meter = QtPauseMeter(self)
        self.window.document.jobs.start(load_builtins, self._loaded, self._failed)

    def _loaded(self, actors: list[fc.Actor]) -> None:
        self._background_done()
        window = self.window
        window.viewport.plotter   # the interactor, on the GUI thread, its modules imported
        document = window.document
        if not document.project.actors and document.path is None:   # unless the user opened something
            document.new_project(actors)
        self._finish()

    def _failed(self, message: str) -> None:
        self._background_done()
        self.window.show_error("Cannot load the built-in actors", message)
        self.window.viewport.plotter   # the view still works for files opened later
        self._finish()

    def _background_done(self) -> None:
        self.pause = self.meter.stop()
        log.info("the event loop's longest pause while the view loaded: %.0f ms", 1000 * self.pause)

    def _finish(self) -> None:
        bar = self.window.statusBar()
        if bar.currentMessage() == LOADING:   # not a message shown since (a file being opened)
            bar.clearMessage()
        if self.then is not None:
            self.then(self.window)
        QtCore.QCoreApplication.processEvents()
        log.info("interactive after %.2f s (the face shown)", time.perf_counter() - self.started)
        self._warm_up()
        self.face_shown.emit()
        # a moment after the face: a screenshot run (its shot at 300 ms) has closed by then
        QtCore.QTimer.singleShot(BUILD_AFTER_MS, self._build_workspaces)

    def _build_workspaces(self) -> None:
        """The other workspaces' panels, built behind the shown face one per turn of the event
        loop (input is answered in between), so that the first F2 or F3 does not build them:
        the window showed before them (``QtMainWindow.build_workspace``)."""
        window = self.window
        pending = [name for name in DEFERRED if not window.is_built(name)]
        if not pending or not window.isVisible():
            return
        started = time.perf_counter()
        window.build_workspace(pending[0])
        log.info("the %s workspace's panels built in %.2f s", pending[0], time.perf_counter() - started)
        QtCore.QTimer.singleShot(0, self._build_workspaces)

    def _warm_up(self) -> None:
        """The transforms' and the rig's compiled kernels (numba: seconds to load, more to
        compile the first time) load now, in the background, rather than on the user's first
        edit or slider move; started before ``face_shown``, so that a window its receivers
        close stops the job (closeEvent), and only while the window is open (``then`` may have
        closed it: a screenshot)."""
        if self.window.isVisible():
            self.window.document.jobs.start(_load_kernels, lambda _: log.info("the compiled kernels are loaded"),
                                            lambda message: log.warning("the compiled kernels: %s", message))


def _load_kernels(cancelled) -> None:
    """Every compiled kernel the editor runs: the transforms', the rig's frame, the view's normals,
    the morph's blend."""
    from facecore import mesh_normals   # here, not at the top: the window shows before they load
    from facecore.animation import frame_plan
    from facecore.interpolation import morph

    fc.transforms.warm_up(cancelled)
    if not cancelled():
        frame_plan.warm_up()
    if not cancelled():
        mesh_normals.warm_up()
    if not cancelled():
        morph.warm_up()
