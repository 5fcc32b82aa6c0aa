"""Landmarks shown on the face and dragged to correct them (issue 10), with real mouse events."""
import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc
from facecore.interpolation.correspondence import _landmark_pairs


def activate(window, qtbot):
    """Window shortcuts need the active window (Xvfb has no window manager to give it)."""
    window.activateWindow()
    qtbot.waitUntil(lambda: QtWidgets.QApplication.activeWindow() is window, timeout=3000)


def at(window, vertex) -> QtCore.QPoint:
    window.viewport.plotter.render()
    return QtCore.QPoint(*window.viewport.display_position(vertex))


def test_landmark_shortcuts_are_their_own(window):
    bound = {}
    for action in window.findChildren(QtGui.QAction):
        for sequence in action.shortcuts():
            bound.setdefault(sequence.toString(QtGui.QKeySequence.PortableText), []).append(action)
    assert bound["L"] == [window.landmarks_action]
    assert bound["Shift+L"] == [window.move_landmarks_action]
    assert "Shift+L" in window.landmarks_action.toolTip() or "L" in window.landmarks_action.toolTip()
    assert "Drag" in window.move_landmarks_action.toolTip()


def test_drag_a_landmark_is_one_undoable_step_the_morph_uses(window, qtbot, tmp_path):
    viewport, document = window.viewport, window.document
    ada = document.actor
    assert ada.name == "ada"
    interactor = viewport.plotter.interactor
    activate(window, qtbot)
    qtbot.mouseMove(interactor, interactor.rect().center())
    qtbot.keyClick(interactor, QtCore.Qt.Key_L, QtCore.Qt.ShiftModifier)   # View ▸ Move landmarks
    assert window.move_landmarks_action.isChecked() and window.landmarks_action.isChecked()
    tip = ada.landmarks["nose_tip"]
    np.testing.assert_allclose(viewport._landmark_cloud.points, ada.points[list(ada.landmarks.values())])

    # hovering the tip names it
    start = at(window, tip)
    qtbot.mouseMove(interactor, start)
    assert viewport._hover_landmark == "nose_tip"

    # a vertex on the right cheek, well away from every landmark: the drop point
    target = fc.select_box(ada, -45, -30, -25, -15, 0, 500).indices
    target = target[np.argmax(ada.points[target, 2])]
    end = at(window, target)
    camera = viewport.plotter.camera_position
    qtbot.mousePress(interactor, QtCore.Qt.LeftButton, pos=start)
    for k in range(1, 6):
        qtbot.mouseMove(interactor, start + (end - start) * k / 5)
    qtbot.mouseRelease(interactor, QtCore.Qt.LeftButton, pos=end)
    assert viewport.plotter.camera_position == camera, "the drag rotated the camera"
    under = viewport.pick(*viewport._display(QtCore.QPointF(end)))[0]
    assert np.linalg.norm(ada.points[under] - ada.points[target]) < 3.0
    moved = document.actor
    assert moved.landmarks["nose_tip"] == under != tip
    assert {k: v for k, v in moved.landmarks.items() if k != "nose_tip"} == \
        {k: v for k, v in ada.landmarks.items() if k != "nose_tip"}
    stack = document.undo_stack
    assert stack.count() == 1 and stack.undoText() == "Move landmark nose_tip"
    # the shown point followed
    k = list(moved.landmarks).index("nose_tip")
    np.testing.assert_allclose(viewport._landmark_cloud.points[k], moved.points[under])

    stack.undo()
    assert document.actor.landmarks["nose_tip"] == tip
    np.testing.assert_allclose(viewport._landmark_cloud.points[k], ada.points[tip])
    stack.redo()
    assert document.actor.landmarks["nose_tip"] == under

    # the morph pairs the moved landmark with bruno's nose tip; the rig reads it too
    bruno = document.project.actors["bruno"]
    pa, pb, _ = _landmark_pairs(document.actor, bruno)
    pair = np.flatnonzero(np.all(np.isclose(pb, bruno.points[bruno.landmarks["nose_tip"]]), axis=1))
    assert len(pair) == 1
    np.testing.assert_allclose(pa[pair[0]], moved.points[under])
    assert not np.any(np.all(np.isclose(pa, ada.points[tip]), axis=1))
    assert fc.auto_rig(document.actor, keep=False).landmarks["nose_tip"] == under

    # a press off the landmarks still rotates, and leaving the mode turns dragging off
    qtbot.keyClick(interactor, QtCore.Qt.Key_L, QtCore.Qt.ShiftModifier)
    assert not viewport.move_landmarks
    qtbot.mousePress(interactor, QtCore.Qt.LeftButton, pos=end)
    qtbot.mouseRelease(interactor, QtCore.Qt.LeftButton, pos=end)
    assert stack.count() == 1

    # in profile (the left side), the right eye's landmarks are behind the head: not picked
    viewport.set_camera("profile")
    for name in ("right_eye_outer", "right_brow_outer", "mouth_right"):
        found = viewport.landmark_at(QtCore.QPointF(at(window, moved.landmarks[name])))
        assert found is None or not found.startswith("right"), (name, found)
    viewport.set_camera("front")
    assert viewport.landmark_at(QtCore.QPointF(at(window, moved.landmarks["chin"]))) == "chin"

    # what the user sees: the landmarks over ada, the tip on the cheek, its name on hover
    qtbot.mouseMove(interactor, at(window, under))
    viewport.plotter.screenshot(str(tmp_path / "landmarks.png"))
    assert (tmp_path / "landmarks.png").stat().st_size > 0
