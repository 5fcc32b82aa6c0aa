"""The Expression shapes dock on ICT, driven with real mouse and key events."""
import os

import numpy as np
from PySide6 import QtCore
from PySide6.QtTest import QTest

import facecore as fc
from app.panels.shapes import GROUPS, shape_group
from tests.app.sliders import drag_handle


def test_groups_by_the_part_of_the_face():
    assert [shape_group(n) for n in ("browInnerUp", "eyeBlink_L", "jawOpen", "mouthSmile_R", "cheekPuff",
                                     "noseSneer_L", "PUFF")] == [*GROUPS, "Other"]


def test_expression_shapes_sliders_search_reset_and_undo(window, qtbot, tmp_path):
    ict = fc.builtin_actor("ict")
    window.document.new_project([ict, fc.builtin_actor("ada")])
    window.set_workspace("morph")
    dock = window.docks["Expression shapes"]
    dock.raise_()
    panel = window.expression_shapes_panel
    qtbot.waitExposed(panel)
    stack = window.document.undo_stack
    assert len(panel.sliders) == len(ict.targets) == 57
    grouped = {g: len([n for n in ict.targets if shape_group(n) == g]) for g in (*GROUPS, "Other")}
    assert all(grouped[g] > 0 for g in GROUPS) and grouped["Other"] == 0
    assert all(s.minimum() == 0 and s.maximum() == 100 and s.value() == 0 for s in panel.sliders.values())
    # search: only the blinks are left, in the Eyes box
    qtbot.keyClicks(panel.search, "blink")
    shown = [n for n, s in panel.sliders.items() if s.isVisibleTo(panel)]
    assert sorted(shown) == ["eyeBlink_L", "eyeBlink_R"]
    assert panel.boxes["Eyes"].isVisibleTo(panel) and not panel.boxes["Mouth"].isVisibleTo(panel)
    # drag eyeBlink_L to the right: a live preview, then one undo step on release
    slider = panel.sliders["eyeBlink_L"]
    qtbot.waitUntil(lambda: slider.isVisible())
    previews = drag_handle(window.document, slider, 60)
    weight = slider.value() / 100
    assert 0.1 < weight <= 1 and stack.count() == 1
    assert any(p is not None for p in previews) and previews[-1] is None
    blink = np.asarray(ict.targets["eyeBlink_L"], dtype=np.float64)
    np.testing.assert_allclose(window.document.actor.points, ict.points + weight * blink, atol=1e-5)   # mm; ICT is stored in float32
    assert panel.values["eyeBlink_L"].text() == f"{weight:.2f}"
    # the lash cards' backs are drawn in their own colour, on the very points the face shows
    backs = window.viewport.plotter.actors["card-backs"].GetMapper().GetInput()
    assert backs.GetPoints() is window.viewport.mesh.GetPoints()
    np.testing.assert_allclose(window.viewport.mesh.points, window.document.actor.points, atol=1e-4)
    # a key on another shape: its own step, adding to the first
    panel.search.clear()
    smile = panel.sliders["mouthSmile_R"]
    smile.setFocus()
    QTest.keyClick(smile, QtCore.Qt.Key_PageUp)
    assert smile.value() == 10 and stack.count() == 2
    both = ict.points + weight * blink + 0.1 * np.asarray(ict.targets["mouthSmile_R"], dtype=np.float64)
    np.testing.assert_allclose(window.document.actor.points, both, atol=1e-5)
    window.save_window_screenshot(os.environ.get("HUMANFACTORY_SHAPES_SHOT", tmp_path / "shapes.png"))
    # Reset: the face as before the shapes, every slider at 0
    qtbot.mouseClick(panel.reset_button, QtCore.Qt.LeftButton)
    assert stack.count() == 3
    np.testing.assert_allclose(window.document.actor.points, ict.points, atol=1e-5)
    assert all(s.value() == 0 for s in panel.sliders.values())
    # undo brings the shapes and their sliders back, step by step
    stack.undo()
    assert smile.value() == 10 and slider.value() == round(weight * 100)
    stack.undo()
    assert smile.value() == 0 and slider.value() == round(weight * 100)
    stack.undo()
    np.testing.assert_array_equal(window.document.actor.points, ict.points)
    assert slider.value() == 0
    # an actor without shapes: the dock says so
    window.document.set_current("ada")
    assert not panel.sliders and not panel.reset_button.isEnabled() and "no expression shapes" in panel.note.text()
