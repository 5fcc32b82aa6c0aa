"""The editor's lengths follow the face: an imported mesh in centimetres gets cm fields and a
brush proportionate to its face (the real ICT FaceKit mesh)."""
import numpy as np

from tests.app.test_main_window import click_vertex, select_tab
from tests.facehelpers import shared_face


def test_an_imported_face_in_cm_gets_a_face_sized_brush(window, qtbot):
    panel = window.selection_panel
    assert panel.brush_radius.suffix() == " mm"
    assert 9.0 < panel.brush_radius.value() < 15.0      # the built-in adult: about 12 mm
    assert panel.falloff_radius.suffix() == " mm" and 7.0 < panel.falloff_radius.value() < 13.0
    window.open_file(shared_face("ict-facekit/generic_neutral_mesh.obj"), wait=True)
    ict = window.document.actor
    assert ict.n_vertices == 26719
    assert panel.brush_radius.suffix() == " cm" and panel.box_spins[0].suffix() == " cm"
    assert 0.9 < panel.brush_radius.value() < 1.6
    # the falloff too: about 1 cm, not 10 cm, which would soften the whole head
    assert panel.falloff_radius.suffix() == " cm" and 0.7 < panel.falloff_radius.value() < 1.4
    # the translation dials too: about 5 cm either way, said in cm
    dial = window.transform_panel.dials["tx"]
    assert dial.spin.suffix() == " cm" and 3.5 < dial.high < 7.0 and dial.low == -dial.high
    assert "cm" in dial.dial.toolTip()
    select_tab(window, "Brush")
    click_vertex(window, qtbot, int(np.argmax(ict.points[:, 2])))
    selection = window.document.selection
    assert selection is not None and 0 < len(selection) < 0.05 * ict.n_vertices
