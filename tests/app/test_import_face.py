"""Importing a mesh says what was found on it, with a before / after preview, and Apply / Keep
as it is (real clicks on the real dialog)."""
import numpy as np
import pytest
from PySide6 import QtCore

import facecore as fc
from facecore.transforms import rotation_matrix
from tests.facehelpers import shared_face

CANONICAL = "mediapipe-face-geometry/canonical_face_model.obj"   # MediaPipe's face, in cm


@pytest.fixture
def lying_face(tmp_path):
    """MediaPipe's canonical face turned 90° about X (looking down -Y), as a file: (path, actor)."""
    face = fc.load_actor(shared_face(CANONICAL))
    turned = face.evolve(points=face.points @ rotation_matrix([np.pi / 2, 0.0, 0.0]).T)
    path = tmp_path / "lying.obj"
    fc.save_actor(turned, path)
    return path, fc.load_actor(path)


def _dialog(window, qtbot):
    qtbot.waitUntil(lambda: window.import_face_dialog is not None and window.import_face_dialog.isVisible(),
                    timeout=30000)
    return window.import_face_dialog


def test_apply_brings_the_face_upright_in_millimetres(window, qtbot, lying_face):
    path, as_saved = lying_face
    window.import_file(path, wait=True)
    dialog = _dialog(window, qtbot)
    text = dialog.summary.text()
    assert "looking -Y" in text and "cm → mm" in text and "90° about" in text
    assert (dialog.preview.image.width(), dialog.preview.image.height()) == (520, 300)   # before | after
    assert "lying" not in window.document.project.actors            # nothing added before the answer
    qtbot.mouseClick(dialog.apply_button, QtCore.Qt.LeftButton)
    assert window.import_face_dialog is None
    actor = window.document.actor
    assert window.document.current == "lying"
    assert "lying: face found looking -Y; unit: cm -> mm" in window.statusBar().currentMessage()   # said, not silent
    marks = fc.detect_landmarks(actor)
    assert 80 < marks.interocular() < 110                          # a person's size, in mm
    assert abs(marks.points[33, 1]) < 5 and marks.points[4, 2] > marks.points[33, 2]   # eyes at y 0, nose forward
    np.testing.assert_allclose(np.ptp(actor.points, axis=0).max(), 10 * np.ptp(as_saved.points, axis=0).max(),
                               rtol=1e-6)                           # cm -> mm: the person keeps its size
    assert actor.history and actor.history[-1].transform == "similarity"   # an edit: undoable, replayable
    window.document.undo_stack.undo()
    assert "lying" not in window.document.project.actors


def test_keep_as_it_is_adds_the_file_unchanged(window, qtbot, lying_face):
    path, as_saved = lying_face
    window.import_file(path, wait=True)
    qtbot.mouseClick(_dialog(window, qtbot).keep_button, QtCore.Qt.LeftButton)
    np.testing.assert_array_equal(window.document.actor.points, as_saved.points)
    assert not window.document.actor.history
    assert window.statusBar().currentMessage() == "lying: imported as the file has it"


def test_a_mesh_with_no_face_is_imported_as_it_is(window, qtbot, tmp_path):
    import trimesh

    ball = trimesh.creation.icosphere(subdivisions=3, radius=80.0)
    path = tmp_path / "ball.ply"
    fc.save_actor(fc.Actor(ball.vertices, ball.faces, name="ball"), path)
    window.import_file(path, wait=True)
    assert window.import_face_dialog is None and window.document.current == "ball"
    assert "imported as it is" in window.statusBar().currentMessage()
    assert "no face" in window.statusBar().currentMessage()


def test_a_body_is_offered_as_its_head_and_neck(window, qtbot):
    """MakeHuman's base.obj is a whole body with its helper geometry: the dialog offers "Head and
    neck only", ticked, and previews what each choice adds; Apply adds the head and neck alone,
    upright and in mm."""
    window.import_file(shared_face("makehuman-hm08/base.obj"), wait=True)
    dialog = _dialog(window, qtbot)
    raw = dialog.imported.raw
    assert dialog.head_check.isVisible() and dialog.head_check.isChecked()
    assert f"of {raw.n_vertices:,} vertices" in dialog.head_check.text()
    head_preview = dialog.preview.image.copy()
    qtbot.mouseClick(dialog.head_check, QtCore.Qt.LeftButton, pos=QtCore.QPoint(6, 6))   # the whole body
    assert not dialog.head_check.isChecked() and dialog.preview.image != head_preview
    qtbot.mouseClick(dialog.head_check, QtCore.Qt.LeftButton, pos=QtCore.QPoint(6, 6))
    assert dialog.head_check.isChecked() and dialog.preview.image == head_preview
    qtbot.mouseClick(dialog.apply_button, QtCore.Qt.LeftButton)
    head = window.document.actor
    assert head.n_vertices < 0.5 * raw.n_vertices
    assert "head and neck only" in window.statusBar().currentMessage()
    assert head.history and head.history[-1].transform == "similarity"   # one undoable edit, as any import
    marks = fc.detect_landmarks(head)
    assert 80 < marks.interocular() < 110                                # a person's size, in mm
    assert 180 < np.ptp(head.points[:, 1]) < 400                         # a head and neck, not a body
