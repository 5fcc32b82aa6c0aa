"""The editor's lengths follow the face: an imported mesh in centimetres gets cm fields and a
brush, anchor spheres and a guided offset proportionate to its face (the real ICT FaceKit mesh)."""
import numpy as np
import pytest
from PySide6 import QtCore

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


def test_an_imported_face_in_cm_gets_face_sized_tools(window, qtbot):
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
    ict = window.document.actor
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
