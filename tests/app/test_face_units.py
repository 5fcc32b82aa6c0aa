"""The editor's lengths follow the face. File ▸ Open of a mesh does what Import does: a scan in
centimetres opens at its real size in millimetres, with mm fields and face-sized tools; kept
as the file has it (Keep as it is), it gets cm fields and a brush, anchor spheres and a guided
offset proportionate to its face (the real ICT FaceKit mesh)."""
import numpy as np
import pytest
from PySide6 import QtCore

import facecore as fc
from app.panels.selection import BRUSH_MM
from app.panels.transform import GUIDED_MM, TRANSFORMS
from app.viewport import MARKER_MM
from facecore.units import face_length
from tests.app.test_main_window import click_vertex, select_tab
from tests.facehelpers import shared_face


def _anchor_sizes(window, qtbot):
    """(the radius of the sphere at an anchor A picked by a click on the face, the z of the
    guided translation's default B), in the actor's unit."""
    panel = window.transform_panel
    panel.kind.setCurrentIndex([name for name, _ in TRANSFORMS].index("guided_translation"))
    b = [float(c) for c in panel.anchors["b"].text().split(",")]
    assert b[:2] == [0.0, 0.0]
    qtbot.mouseClick(panel.anchors["a"].button, QtCore.Qt.LeftButton)
    assert window.viewport.tool == "anchor"
    click_vertex(window, qtbot, int(np.argmax(window.document.actor.points[:, 2])))
    assert panel.anchors["a"].text().isdigit()
    # pv.Sphere's poles lie on its axis (z): its z extent is exactly the diameter
    bounds = window.viewport.plotter.actors["marker-a"].GetBounds()
    return 0.5 * (bounds[5] - bounds[4]), b[2]


def _open_dialog(window, qtbot):
    qtbot.waitUntil(lambda: window.import_face_dialog is not None and window.import_face_dialog.isVisible(),
                    timeout=60000)
    return window.import_face_dialog


def test_a_face_kept_in_cm_gets_face_sized_tools(window, qtbot):
    panel = window.selection_panel
    window.docks["Transform"].show()   # the anchor spheres are drawn for the fields on show
    assert panel.brush_radius.suffix() == " mm"
    assert 9.0 < panel.brush_radius.value() < 15.0      # the built-in adult: about 12 mm
    assert panel.falloff_radius.suffix() == " mm" and 7.0 < panel.falloff_radius.value() < 13.0
    marker, offset = _anchor_sizes(window, qtbot)
    ada = window.document.actor
    assert marker == pytest.approx(face_length(ada, MARKER_MM)) and 2.0 < marker < 4.5        # about 3 mm
    assert offset == pytest.approx(face_length(ada, GUIDED_MM), rel=1e-3) and 7.0 < offset < 13.0  # about 10 mm
    window.open_file(shared_face("ict-facekit/generic_neutral_mesh.obj"), wait=True)
    dialog = _open_dialog(window, qtbot)
    assert "cm → mm" in dialog.summary.text() and dialog.windowTitle() == "Open generic_neutral_mesh.obj"
    qtbot.mouseClick(dialog.keep_button, QtCore.Qt.LeftButton)   # the file's own cm
    ict = window.document.actor
    assert list(window.document.project.actors) == [ict.name] and window.document.path is None
    assert ict.n_vertices == 26719
    assert panel.brush_radius.suffix() == " cm" and panel.box_spins[0].suffix() == " cm"
    assert panel.brush_radius.value() == pytest.approx(1.2)   # 12 mm, in cm
    # the falloff too: 1 cm, not 10 cm, which would soften the whole head
    assert panel.falloff_radius.suffix() == " cm" and panel.falloff_radius.value() == pytest.approx(1.0)
    # the translation dials too: 5 cm either way, said in cm
    dial = window.transform_panel.dials["tx"]
    assert dial.spin.suffix() == " cm" and dial.high == pytest.approx(5.0) and dial.low == -dial.high
    assert "cm" in dial.dial.toolTip()
    # an anchor's sphere is 3 mm, 0.3 cm, not a fraction of the whole head; B is 1 cm forward
    marker, offset = _anchor_sizes(window, qtbot)
    assert marker == pytest.approx(0.3) and offset == pytest.approx(1.0)
    select_tab(window, "Brush")
    click_vertex(window, qtbot, int(np.argmax(ict.points[:, 2])))
    selection = window.document.selection
    assert selection is not None and 0 < len(selection) < 0.05 * ict.n_vertices


def test_a_face_opened_from_the_file_menu_is_shown_in_mm_at_real_size(window, qtbot):
    """MediaPipe's canonical face is in cm: File ▸ Open shows what was found and Apply opens it
    upright in mm, the person's size kept, with mm tools sized to the face; Undo gives the file's
    own numbers back."""
    path = shared_face("mediapipe-face-geometry/canonical_face_model.obj")
    as_saved = fc.load_actor(path)
    window.open_file(path, wait=True)
    dialog = _open_dialog(window, qtbot)
    assert "cm → mm" in dialog.summary.text()
    qtbot.mouseClick(dialog.apply_button, QtCore.Qt.LeftButton)
    face, panel = window.document.actor, window.selection_panel
    assert list(window.document.project.actors) == ["canonical_face_model"] and window.document.path is None
    assert "unit: cm -> mm" in window.statusBar().currentMessage()
    np.testing.assert_allclose(np.ptp(face.points, axis=0).max(), 10 * np.ptp(as_saved.points, axis=0).max(),
                               rtol=1e-6)   # real size: cm -> mm, not rescaled to an average face
    assert panel.brush_radius.suffix() == " mm" and panel.box_spins[0].suffix() == " mm"
    assert panel.brush_radius.value() == pytest.approx(face_length(face, BRUSH_MM), abs=0.05)
    assert 8.0 < panel.brush_radius.value() < 16.0 and 6.0 < panel.falloff_radius.value() < 14.0   # mm, face-sized
    assert window.transform_panel.dials["tx"].spin.suffix() == " mm"
    assert window.document.undo_stack.isClean()   # a file just opened has nothing unsaved
    # the step in the History dock wraps in the dock's width: no sideways scrollbar
    window.docks["History"].raise_()
    view = window.history_view
    qtbot.waitUntil(lambda: view.isVisible(), timeout=2000)
    step = view.model().index(1, 0)
    assert step.data().startswith("Similarity: face found looking")
    assert view.visualRect(step).width() <= view.viewport().width() and view.horizontalScrollBar().maximum() == 0
    window.document.undo_stack.undo()             # the file's own numbers
    np.testing.assert_allclose(window.document.actor.points, as_saved.points, atol=1e-9)
    assert panel.brush_radius.suffix() == " cm" and window.transform_panel.dials["tx"].spin.suffix() == " cm"


def test_a_mesh_with_no_face_opens_in_mm_from_its_size(window, qtbot, tmp_path):
    """No face on it, a ball 16 units across is taken to be in cm (a head's size) and opens in
    mm, with a status line that says so and how to keep the file's numbers."""
    import trimesh

    ball = trimesh.creation.icosphere(subdivisions=3, radius=8.0)
    path = tmp_path / "ball.ply"
    fc.save_actor(fc.Actor(ball.vertices, ball.faces, name="ball"), path)
    window.open_file(path, wait=True)
    assert window.import_face_dialog is None and list(window.document.project.actors) == ["ball"]
    np.testing.assert_allclose(np.ptp(window.document.actor.points, axis=0), 10 * np.ptp(ball.vertices, axis=0))
    message = window.statusBar().currentMessage()
    assert "no face found" in message and "opened in mm" in message and "cm" in message and "Undo" in message
    assert window.selection_panel.brush_radius.suffix() == " mm"
