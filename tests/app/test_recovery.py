"""Autosave and crash recovery, and bad files met through File > Open, Import and Save."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import facecore as fc

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def recovery_folder(tmp_path, monkeypatch):
    folder = tmp_path / "recovery"
    monkeypatch.setenv("HUMANFACTORY_RECOVERY", str(folder))
    return folder


def _edit(document) -> None:
    """The edits the killed editor makes, on ada: a transform on the chin and a new region."""
    document.set_current("ada")
    chin = fc.select_region(document.actor, "chin")
    document.set_selection(chin)
    document.commit("guided_translation", False, {"a": (0.0, 0.0, 0.0), "b": (0.0, 0.0, 4.0), "percent": 1.0})
    document.add_region("recovered chin", chin)


CHILD = textwrap.dedent("""
    import sys
    from PySide6 import QtCore, QtWidgets
    sys.path.insert(0, {tests!r})
    from test_recovery import _edit
    import app.__main__ as entry

    qapp = QtWidgets.QApplication(sys.argv[:1])

    def edit():
        window = next(w for w in QtWidgets.QApplication.topLevelWidgets() if w.objectName() == "mainWindow")
        if "ada" not in window.document.project.actors:   # the window shows before the built-ins load
            QtCore.QTimer.singleShot(200, edit)
            return
        _edit(window.document)
        print("edited", flush=True)

    QtCore.QTimer.singleShot(500, edit)
    sys.exit(entry.main([]))
""")


def test_killed_editor_is_recovered_on_the_next_start(recovery_folder, tmp_path, window, monkeypatch):
    """The editor is killed (SIGKILL) after editing; the next start offers the autosave, with
    its time, and recovering it brings the edits back as unsaved work."""
    from app.autosave import offer_recovery

    settings = tmp_path / "child-settings.ini"
    settings.write_text("[General]\nautosave_minutes=0.01\n")   # every 0.6 s
    env = {**os.environ, "HUMANFACTORY_SETTINGS": str(settings), "HUMANFACTORY_RECOVERY": str(recovery_folder),
           "PYTHONPATH": str(ROOT)}
    child = subprocess.Popen([sys.executable, "-c", CHILD.format(tests=str(Path(__file__).parent))], cwd=ROOT, env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "edited", child.stderr.read()
        autosaved = recovery_folder / f"autosave-{child.pid}.hfp"
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                if "recovered chin" in fc.load_project(autosaved).actors["ada"].regions:
                    break
            except fc.FaceError:
                pass   # not written yet
            time.sleep(0.2)
        else:
            pytest.fail("the editor never autosaved its edits")
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait()
    assert autosaved.exists()   # the kill left it

    offered = []
    recovered = offer_recovery(window, ask=lambda parent, recovery: offered.append(recovery.describe()) or True)
    assert recovered is not None and "an unsaved project, autosaved at" in offered[0]
    actor = window.document.project.actors["ada"]
    expected = fc.builtin_actor("ada")
    expected = fc.apply_transform(expected, "guided_translation", fc.select_region(expected, "chin"),
                                  a=(0.0, 0.0, 0.0), b=(0.0, 0.0, 4.0), percent=1.0)
    np.testing.assert_array_equal(actor.points, expected.points)
    assert "recovered chin" in actor.regions and "recovery" not in window.document.project.extras
    assert not window.document.undo_stack.isClean() and "*" in window.windowTitle()   # unsaved work
    assert not autosaved.exists()   # offered once
    assert offer_recovery(window, ask=lambda *a: pytest.fail("offered twice")) is None


def test_autosave_writes_off_the_gui_thread_and_a_clean_exit_removes_it(qtbot, recovery_folder, monkeypatch):
    from PySide6 import QtCore, QtWidgets

    from app.autosave import recoverable
    from app.mainwindow import QtMainWindow

    win = QtMainWindow()
    win.new_project()
    win.show()
    qtbot.waitExposed(win)
    autosave = win.autosave
    assert autosave.minutes == 2.0 and autosave.timer.interval() == 120_000   # the default
    assert autosave.path.parent == recovery_folder

    def set_interval_in_the_dialog():   # Edit > Preferences, driven like a user
        dialog = QtWidgets.QApplication.activeModalWidget()
        dialog.findChild(QtWidgets.QDoubleSpinBox, "autosaveMinutes").setValue(0.5)
        buttons = dialog.findChild(QtWidgets.QDialogButtonBox)
        qtbot.mouseClick(buttons.button(QtWidgets.QDialogButtonBox.Ok), QtCore.Qt.LeftButton)

    QtCore.QTimer.singleShot(200, set_interval_in_the_dialog)
    win.preferences_dialog()
    assert autosave.minutes == 0.5 and autosave.timer.interval() == 30_000 and autosave.timer.isActive()

    autosave.autosave_now()                     # clean: nothing to write
    assert not autosave.path.exists()
    _edit(win.document)
    with qtbot.waitSignal(autosave.saved, timeout=30_000):
        autosave.autosave_now()
        assert autosave._job is not None         # writing in a background thread
    saved = fc.load_project(autosave.path)
    assert "recovered chin" in saved.actors["ada"].regions and saved.extras["recovery"]["source"] is None
    assert recoverable() == []                  # this editor is alive: not a crash
    monkeypatch.setattr(win, "ask_save_changes", lambda: QtWidgets.QMessageBox.Discard)
    assert win.close()
    assert not autosave.path.exists()           # a clean exit removes it
    win.deleteLater()


# bad files through the File menu --------------------------------------------------------------
def test_bad_files_through_open_import_and_save_show_the_file_and_the_reason(window, tmp_path):
    os.mkfifo(tmp_path / "pipe.hfp")
    (tmp_path / "zero.obj").symlink_to("/dev/zero")
    (tmp_path / "text.hfp").write_text("not a project")
    ada = fc.builtin_actor("ada")
    fc.save_project(fc.Project([ada], {"scripts": {"main": {"version": 1, "tracks": [{"name": "x", "keys": 7}]}}}),
                    tmp_path / "bad-script.hfp")
    (tmp_path / "broken.obj").write_bytes(b"v 0 0 0\nf 1 2 3\n")
    before = window.document.project
    opened = [("pipe.hfp", "named pipe"), ("zero.obj", "character device"), ("text.hfp", "not a zip archive"),
              ("bad-script.hfp", "script 'main'"), ("broken.obj", "references vertex"), ("missing.hfp", "No such file")]
    for name, reason in opened:
        window.last_error = None
        window.open_file(tmp_path / name, wait=True)
        assert name in window.last_error and reason in window.last_error, window.last_error
        assert window.document.project is before and list(before.actors) == ["ada", "bruno"]
    for name, reason in [("zero.obj", "character device"), ("broken.obj", "references vertex")]:
        window.last_error = None
        window.import_file(tmp_path / name, wait=True)
        assert name in window.last_error and reason in window.last_error, window.last_error
        assert list(window.document.project.actors) == ["ada", "bruno"]
    _edit(window.document)
    edited = window.document.actor
    assert not window.save_to("/proc/self/faces.hfp")
    assert "faces.hfp" in window.last_error
    assert window.document.actor is edited and not window.document.undo_stack.isClean()
    assert window.document.path is None and window.document.project is before
