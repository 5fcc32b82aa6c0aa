"""The editor's start: the window shows and answers before the 3D view's modules and the face
load (app.startup), and importing the window loads none of the heavy libraries."""
from __future__ import annotations

import ast
import gc
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

import facecore as fc

ROOT = Path(__file__).resolve().parents[2]
# loaded by the background job or on first use, never by importing the window
HEAVY = ("scipy", "trimesh", "matplotlib", "pyvista", "pyvistaqt", "vtkmodules", "ai_edge_litert", "dask",
         "distributed", "bokeh", "numba", "PySide6.QtMultimedia")


def _run(code: str, tmp_path) -> str:
    env = dict(os.environ, HUMANFACTORY_SETTINGS=str(tmp_path / "settings.ini"),
               HUMANFACTORY_RECOVERY=str(tmp_path / "recovery"), PYTHONPATH=str(ROOT))
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                            timeout=180)
    assert result.returncode == 0, result.stderr
    return result.stdout.strip().splitlines()[-1]


def test_importing_the_window_loads_no_heavy_library(tmp_path):
    code = ("import sys, app.mainwindow, app.startup, app.__main__\n"
            f"print([m for m in {HEAVY!r} if m in sys.modules])\n")
    assert _run(code, tmp_path) == "[]"


# what the first window does not need: loaded behind it (facecore's names load on first use)
LATER = ("facecore.interpolation.correspondence", "facecore.interpolation.morph", "facecore.face.detect",
         "facecore.animation.inbetween", "facecore.animation.lipsync", "facecore.animation.export",
         "app.panels.morph", "app.panels.script", "app.panels.parameters", "multiprocessing")


def test_building_the_window_loads_only_what_the_sculpt_workspace_needs(tmp_path):
    code = ("import sys\nfrom PySide6 import QtWidgets\nqapp = QtWidgets.QApplication([])\n"
            "import app.mainwindow, app.startup, app.__main__\nwindow = app.mainwindow.QtMainWindow()\n"
            f"print([m for m in {LATER!r} if m in sys.modules])\n")
    assert _run(code, tmp_path) == "[]"


CHILD = """
import sys, time
from PySide6 import QtCore, QtGui, QtWidgets
qapp = QtWidgets.QApplication(sys.argv[:1])
from app.mainwindow import QtMainWindow
from app.startup import QtStartup

window = QtMainWindow()
window.show()
seen = {}

def brightness(widget):   # mean grey level of what the screen shows where the widget is
    corner = widget.mapToGlobal(QtCore.QPoint(0, 0))
    image = QtGui.QGuiApplication.primaryScreen().grabWindow(0, corner.x(), corner.y(), widget.width(),
                                                             widget.height()).toImage().convertToFormat(
        QtGui.QImage.Format_Grayscale8)
    return sum(image.bits().tobytes()) / max(1, image.sizeInBytes())

def then(window):
    # the interactor is in and the face set, not yet rendered: the rest of the window still shows
    seen["then"] = (window.workspace, list(window.document.project.actors), brightness(window.menuBar()) > 60)

startup = QtStartup(window, time.perf_counter(), then)

def use_the_window():
    if startup.shown_after is None:
        QtCore.QTimer.singleShot(5, use_the_window)
        return
    view = window.viewport
    seen["shown"] = (view.has_plotter, len(window.document.project.actors), "pyvistaqt" in sys.modules)
    window.workspace_actions["morph"].trigger()                    # F2, as the toolbar does
    seen["switched"] = (window.workspace, window.docks["Morph"].isVisible(), view.has_plotter)
    window.landmarks_action.trigger()                               # View > Show landmarks (L)
    menu = window.menuBar().actions()[2].menu()                     # View
    menu.popup(window.mapToGlobal(QtCore.QPoint(40, 40)))
    qapp.processEvents()
    seen["menu"] = (menu.title(), menu.isVisible(), view.has_plotter)
    menu.close()

def face_shown():
    view = window.viewport
    seen["face"] = (view.mesh is not None and view.mesh.n_points == window.document.actor.n_vertices,
                    window.workspace, view.show_landmarks, "landmarks" in view.plotter.actors)
    window.close()
    qapp.quit()

startup.face_shown.connect(face_shown)
QtCore.QTimer.singleShot(0, use_the_window)
qapp.exec()
print(repr(seen))
"""


def test_the_window_answers_while_the_view_and_the_face_load(tmp_path):
    """In a fresh process (pyvista not imported yet): once the window is shown, with no interactor
    and no project yet, a workspace switch, a view option and a menu work without waiting for the
    view; the built-ins then open in the workspace chosen, with the option applied, and the
    window never goes black meanwhile (an OpenGL widget arriving in a window shown without one
    made Qt recreate its surface: black until the face's first frame)."""
    seen = ast.literal_eval(_run(CHILD, tmp_path))
    assert seen["shown"] == (False, 0, False)
    assert seen["switched"] == ("morph", True, False)
    assert seen["menu"] == ("&View", True, False)
    assert seen["then"] == ("morph", fc.builtin_actors(), True)
    assert seen["face"] == (True, "morph", True, True)


@pytest.fixture
def fresh_window(qtbot, monkeypatch):
    from PySide6 import QtWidgets

    from app.mainwindow import QtMainWindow

    win = QtMainWindow()
    win.show()
    qtbot.waitExposed(win)
    yield win
    monkeypatch.setattr(win, "ask_save_changes", lambda: QtWidgets.QMessageBox.Discard)
    assert win.close()
    assert not win.viewport.has_plotter or win.viewport.plotter._closed, "the VTK interactor outlived the window"
    win.deleteLater()
    gc.enable()   # as the window fixture does: the editor turned automatic collection off


def test_a_project_opened_while_the_builtins_load_stays_open(fresh_window, qtbot, monkeypatch):
    """File > Open during the start wins: the built-ins, arriving later, do not replace it."""
    import time

    import app.startup as startup_module

    release = threading.Event()
    real = startup_module.load_builtins

    def held(cancelled):
        assert release.wait(60)
        return real(cancelled)

    monkeypatch.setattr(startup_module, "load_builtins", held)
    startup = startup_module.QtStartup(fresh_window, time.perf_counter())
    qtbot.waitUntil(lambda: startup.shown_after is not None)
    bruno = fc.builtin_actor("bruno")
    fresh_window.document.new_project([bruno])   # what File > Open does with a file of bruno
    release.set()
    with qtbot.waitSignal(startup.face_shown, timeout=120_000):
        pass
    assert list(fresh_window.document.project.actors) == ["bruno"]
    assert fresh_window.viewport.mesh.n_points == bruno.n_vertices


def test_a_failed_start_says_so_and_leaves_a_working_view(fresh_window, qtbot, monkeypatch):
    import time

    import app.startup as startup_module

    def broken(cancelled):
        raise fc.FaceError("resources/actors/ict.hfp is missing")

    shown = []
    monkeypatch.setattr(startup_module, "load_builtins", broken)
    monkeypatch.setattr(fresh_window, "show_error", lambda title, message: shown.append((title, message)))
    startup = startup_module.QtStartup(fresh_window, time.perf_counter())
    with qtbot.waitSignal(startup.face_shown, timeout=60_000):
        pass
    assert shown == [("Cannot load the built-in actors", "resources/actors/ict.hfp is missing")]
    assert fresh_window.viewport.has_plotter
    fresh_window.document.new_project([fc.builtin_actor("ada")])   # a file opened next shows
    assert fresh_window.viewport.mesh.n_points == fresh_window.document.actor.n_vertices


def test_the_other_workspaces_panels_are_built_on_first_use(fresh_window, qtbot):
    """The window opens with the Sculpt panels only; the Morph panels are built when Morph first
    shows, from the document as it is then, and answer it from there on; a panel read before
    (``window.parameters_panel``) builds its workspace at once."""
    window = fresh_window
    assert not window.is_built("morph") and not window.is_built("animate")
    assert window.docks["Morph"].widget().widget() is None   # the dock's scroll area, empty
    assert not window.viewport.key_router.attached            # no interactor yet: no key routing
    window.document.new_project([fc.builtin_actor("ada"), fc.builtin_actor("bruno")])
    assert window.viewport.key_router.attached
    window.workspace_actions["morph"].trigger()
    assert window.is_built("morph") and not window.is_built("animate")
    panel = window.morph_panel
    assert window.docks["Morph"].widget().widget() is panel and panel.isVisible()
    assert [panel.a_combo.itemText(i) for i in range(panel.a_combo.count())] == ["ada", "bruno"]
    window.document.add_actor(fc.builtin_actor("ada"))
    assert panel.a_combo.count() == 3                           # connected to the document
    sliders = window.parameters_panel.sliders                  # read: the animate panels are built
    assert window.is_built("animate") and set(sliders) == set(fc.AMA_PROCEDURES)
    window.parameters_panel.error.emit("a test message")        # its signals reach the window
    assert window.last_error == "a test message"
