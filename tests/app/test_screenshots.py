"""Screenshots of the main window with each selection tool active; they must not be blank.
Set HUMANFACTORY_SCREENSHOTS to a folder to keep them (to look at them)."""
import os
import subprocess
import sys

import numpy as np
import pytest
from PySide6 import QtGui

import facecore as fc


def image_array(path) -> np.ndarray:
    image = QtGui.QImage(str(path)).convertToFormat(QtGui.QImage.Format_RGB888)
    width, height = image.width(), image.height()
    bits = image.constBits()  # a view into ``image``: copy before the image goes away
    buffer = np.frombuffer(bits, dtype=np.uint8, count=image.sizeInBytes()).copy()
    return buffer.reshape(height, image.bytesPerLine())[:, : width * 3].reshape(height, width, 3)


def assert_not_blank(path):
    pixels = image_array(path)
    assert pixels.shape[0] > 300 and pixels.shape[1] > 500
    assert pixels.std() > 20, f"{path} looks blank"
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 500, f"{path} has too few colours"


@pytest.fixture
def folder(tmp_path):
    keep = os.environ.get("HUMANFACTORY_SCREENSHOTS")
    path = tmp_path if not keep else __import__("pathlib").Path(keep)
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.mark.parametrize("tab", ["Vertices", "Box", "Circle", "Colour", "Sets", "Brush"])
def test_screenshot_with_each_selection_tool(window, folder, tab):
    panel = window.selection_panel
    tabs = panel.tabs
    tabs.setCurrentIndex([tabs.tabText(i) for i in range(tabs.count())].index(tab))
    ada = window.document.actor
    if tab == "Vertices":
        window.document.set_selection(fc.select_vertices(ada, list(fc.select_region(ada, "nose").indices[:12])))
    elif tab == "Box":
        for spin, value in zip(panel.box_spins, [-25, 25, -75, -45, 40, 200]):
            spin.setValue(value)
    elif tab == "Circle":
        panel.circle_a.setText("nose_tip")
        panel.circle_b.setText("chin")
        panel.angle_lo.setValue(300)
        panel.angle_hi.setValue(60)
    elif tab == "Colour":
        panel.hue.setValue(352)
    elif tab == "Sets":
        panel.set_a.setCurrentText("lips")
        panel.set_b.setCurrentText("upper_lip")
        panel.set_buttons["difference"].click()
    elif tab == "Brush":
        panel.brush_falloff.setCurrentText("smooth")
        window.viewport.point_picked.emit(ada.landmarks["right_brow_middle"],
                                          ada.points[ada.landmarks["right_brow_middle"]], "replace")
    window.viewport.set_camera("three-quarter")
    path = folder / f"window-{tab.lower()}.png"
    assert window.save_window_screenshot(path)
    assert_not_blank(path)
    assert window.document.selection is not None and len(window.document.selection) > 0


def test_screenshot_command_line(tmp_path):
    out = tmp_path / "shot.png"
    env = dict(os.environ, HUMANFACTORY_SETTINGS=str(tmp_path / "settings.ini"))
    result = subprocess.run([sys.executable, "-m", "app", "--verbose", "--screenshot", str(out)], env=env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert_not_blank(out)
    # the window appears first, the face (and pyvista) after it
    assert result.stderr.index("window shown after") < result.stderr.index("interactive after")


def test_the_window_is_made_before_pyvista_loads(tmp_path):
    """pyvista (with matplotlib) is most of the start-up: the window is built and shown without
    it, and the viewport's interactor imports it on first use."""
    code = ("import sys\n"
            "from PySide6 import QtWidgets\n"
            "app = QtWidgets.QApplication([])\n"
            "from app.mainwindow import QtMainWindow\n"
            "window = QtMainWindow()\n"
            "window.show()\n"
            "app.processEvents()\n"
            "assert 'pyvista' not in sys.modules and 'matplotlib' not in sys.modules, 'imported early'\n"
            "assert not window.viewport.has_plotter\n"
            "window.viewport.plotter.render()\n"
            "assert 'pyvista' in sys.modules and window.viewport.has_plotter\n"
            "window.close()\n")
    env = dict(os.environ, HUMANFACTORY_SETTINGS=str(tmp_path / "settings.ini"))
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
