"""Fixtures for driving the real main window (pytest-qt). The viewport needs OpenGL: these
tests run under a virtual X display (the README's test command starts Xvfb)."""
from __future__ import annotations

import gc
import os

import pytest

if not os.environ.get("DISPLAY") and os.environ.get("QT_QPA_PLATFORM") != "offscreen":
    pytest.skip("the viewport needs a display: run under xvfb-run (make test does)", allow_module_level=True)


def pytest_collection_modifyitems(config, items):
    """Every test here drives the window: marked ``gui``, so ``pytest -m "not gui"`` leaves them out."""
    here = os.path.dirname(__file__)
    for item in items:
        if str(item.path).startswith(here + os.sep):
            item.add_marker(pytest.mark.gui)


@pytest.fixture(autouse=True)
def isolated_settings(tmp_path, monkeypatch):
    monkeypatch.setenv("HUMANFACTORY_SETTINGS", str(tmp_path / "settings.ini"))


@pytest.fixture
def window(qtbot, monkeypatch):
    from PySide6 import QtWidgets

    from app.mainwindow import QtMainWindow

    import facecore as fc

    win = QtMainWindow()  # closed below, not by qtbot: its close may ask about unsaved changes
    # the generated faces: small meshes keep the GUI tests fast (software OpenGL renders ICT's
    # 26,719 vertices twice as slowly); test_starts_on_the_builtin_actors opens the real ones
    win.document.new_project([fc.builtin_actor("ada"), fc.builtin_actor("bruno")])
    win.show()
    qtbot.waitExposed(win)
    yield win
    monkeypatch.setattr(win, "ask_save_changes", lambda: QtWidgets.QMessageBox.Discard)
    assert win.close()
    assert win.viewport.plotter._closed, "the VTK interactor outlived the window"
    win.deleteLater()
    # the editor turned automatic collection off (app/collector.py); the headless tests that
    # follow in this process run as facecore does outside the editor, with it on
    gc.enable()
