"""The Face space dock and File > Import animation, driven with real mouse events."""
import os

import numpy as np
from PySide6 import QtCore

import facecore as fc
from facecore import ict
from tests.app.sliders import drag_handle


def test_face_space_sliders_random_face_and_reset(window, qtbot, tmp_path):
    window.document.new_project([fc.builtin_actor("ict"), fc.builtin_actor("ada")])
    window.set_workspace("morph")
    window.docks["Face space"].raise_()
    panel = window.face_space_panel
    qtbot.waitExposed(panel)
    stack = window.document.undo_stack
    ict_actor = window.document.actor
    assert ict_actor.name == "ict" and panel.sliders[0].isEnabled()
    assert all(abs(s.value()) <= 1 for s in panel.sliders)            # the mean face: every mode near 0
    # drag mode 1 to the right: a live preview, then one undo step on release
    slider = panel.sliders[0]
    previews = drag_handle(window.document, slider, 40)
    sigma = slider.value() / 10
    assert sigma > 0.3 and stack.count() == 1
    assert any(p is not None for p in previews) and previews[-1] is None
    moved = window.document.actor
    expected = ict_actor.points + sigma * ict.identity_modes()[0].astype(np.float64)
    np.testing.assert_allclose(moved.points, expected, atol=1e-9)
    np.testing.assert_allclose(window.viewport.mesh.points, moved.points, atol=1e-4)
    # Random face: the next seed, shown, one step
    qtbot.mouseClick(panel.random_button, QtCore.Qt.LeftButton)
    assert panel.seed.value() == 1 and stack.count() == 2
    np.testing.assert_allclose(window.document.actor.points, fc.FaceSpace().sample(1).points, atol=1e-9)
    assert window.document.actor.colors is ict_actor.colors                    # only the shape changes
    # Reset: the mean face again; undo walks back step by step
    qtbot.mouseClick(panel.reset_button, QtCore.Qt.LeftButton)
    np.testing.assert_allclose(window.document.actor.points, ict_actor.points, atol=1e-9)
    stack.undo()
    stack.undo()
    np.testing.assert_array_equal(window.document.actor.points, moved.points)
    stack.undo()
    np.testing.assert_array_equal(window.document.actor.points, ict_actor.points)
    assert abs(slider.value()) <= 1
    window.save_window_screenshot(os.environ.get("HUMANFACTORY_FACE_SPACE_SHOT", tmp_path / "face_space.png"))
    # another mesh: the dock says so and does nothing
    window.document.set_current("ada")
    assert not panel.sliders[0].isEnabled() and "ICT's mesh" in panel.note.text()


def test_import_animation_makes_the_main_script(window, tmp_path):
    names = [n[0].upper() + n[1:] for n in fc.ARKIT_BLENDSHAPES]
    rows = [",".join(["Timecode", "BlendShapeCount", *names])]
    for f in range(30):
        w = np.zeros(52)
        w[names.index("JawOpen")] = f / 29
        rows.append(",".join([f"00:00:01:{f:02d}.000", "52", *[f"{x:.4f}" for x in w]]))
    path = tmp_path / "take.csv"
    path.write_text("\n".join(rows) + "\n")
    assert window.import_animation(path)
    script = window.document.script()
    assert abs(script.duration - 29 / 60) < 1e-9
    # ada has no ARKit targets: the curves drive the AMA procedures
    assert abs(script.evaluate(29 / 60)["VERTICAL_JAW"] - 1.0) < 1e-4 and window.workspace == "animate"
    window.document.undo_stack.undo()
    assert window.document.script().duration == 0
    bad = tmp_path / "bad.csv"
    bad.write_text("nonsense\n")
    window.show_error = lambda title, message: setattr(window, "last_error", message)
    assert not window.import_animation(bad) and "Timecode" in window.last_error
