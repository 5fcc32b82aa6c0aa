"""The conventions designers bring from Blender and Maya (issue 14), driven with real events."""
import numpy as np
import pytest
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc
from app.viewport import influence_colours


def select_tab(window, name, qtbot):
    """Click the tab's label, as a user does."""
    bar = window.selection_panel.tabs.tabBar()
    index = [bar.tabText(i) for i in range(bar.count())].index(name)
    qtbot.mouseClick(bar, QtCore.Qt.LeftButton, pos=bar.tabRect(index).center())
    assert window.selection_panel.tabs.currentIndex() == index


def wheel(widget, position, notches=1, modifiers=QtCore.Qt.NoModifier):
    point = QtCore.QPointF(position)
    event = QtGui.QWheelEvent(point, QtCore.QPointF(widget.mapToGlobal(point.toPoint())), QtCore.QPoint(0, 0),
                              QtCore.QPoint(0, int(120 * notches)), QtCore.Qt.NoButton, modifiers,
                              QtCore.Qt.NoScrollPhase, False)
    QtWidgets.QApplication.sendEvent(widget, event)


def type_into(qtbot, spin, text):
    spin.lineEdit().selectAll()
    qtbot.keyClicks(spin.lineEdit(), text)
    qtbot.keyClick(spin.lineEdit(), QtCore.Qt.Key_Return)


def vertex_position(window, vertex):
    window.viewport.plotter.render()
    return QtCore.QPoint(*window.viewport.display_position(vertex))


def test_falloff_on_a_box_selection_gives_facecores_soft_weights(window, qtbot):
    panel, ada = window.selection_panel, window.document.actor
    select_tab(window, "Box", qtbot)
    assert window.document.selection is None   # opening the tab selects nothing
    bounds = [-12, 12, -30, 5, 60, 200]
    for spin, value in zip(panel.box_spins, bounds):
        type_into(qtbot, spin, f"{value}")
    hard = fc.select_box(ada, *bounds)
    assert window.document.selection == hard
    # Alt+wheel over the face turns the falloff on and grows its radius
    wheel(window.viewport.plotter.interactor, QtCore.QPoint(50, 50), 1, QtCore.Qt.AltModifier)
    assert panel.falloff_box.isChecked() and panel.falloff_radius.value() == pytest.approx(11.0)
    type_into(qtbot, panel.falloff_radius, "15")
    qtbot.mouseClick(panel.falloff_connected, QtCore.Qt.LeftButton, pos=QtCore.QPoint(6, 6))
    expected = fc.soften(ada, hard, 15.0, "smooth", connected=True)
    assert window.document.selection == expected and len(expected) > len(hard)
    # the influence is drawn as the colour ramp, weight by weight
    shown = window.viewport.mesh.point_data["display"][expected.indices].astype(float)
    base = ada.colors[expected.indices] * 255
    np.testing.assert_allclose(shown, base * 0.2 + influence_colours(expected.weights) * 0.8, atol=1.0)
    # the curve changes the same core
    panel.falloff_curve.setFocus()
    qtbot.keyClick(panel.falloff_curve, QtCore.Qt.Key_Down)   # smooth -> sphere
    assert window.document.selection == fc.soften(ada, hard, 15.0, "sphere", connected=True)


def test_switching_tabs_never_changes_the_selection(window, qtbot):
    select_tab(window, "Vertices", qtbot)
    window.selection_panel.vertex_spec.setText("100-345")
    qtbot.keyClick(window.selection_panel.vertex_spec, QtCore.Qt.Key_Return)
    chosen = window.document.selection
    assert len(chosen) == 246
    for name in ("Box", "Circle", "Colour", "Sets", "Brush", "Box", "Vertices"):
        select_tab(window, name, qtbot)
        assert window.document.selection is chosen, name


def test_wheel_zooms_towards_the_point_under_the_cursor(window, qtbot):
    viewport, ada = window.viewport, window.document.actor
    target = ada.landmarks["right_mouth_corner"] if "right_mouth_corner" in ada.landmarks else ada.landmarks["chin"]
    where = vertex_position(window, target)
    point = viewport.point_under(QtCore.QPointF(where))
    before = np.array(viewport.plotter.camera.focal_point)
    distance = np.linalg.norm(np.array(viewport.plotter.camera.position) - point)
    wheel(viewport.plotter.interactor, where, 2)
    after = np.array(viewport.plotter.camera.focal_point)
    assert np.linalg.norm(after - point) < np.linalg.norm(before - point) - 1.0   # towards the point
    assert np.linalg.norm(np.array(viewport.plotter.camera.position) - point) < distance / 1.2
    # the point stays under the cursor
    renderer = viewport.plotter.renderer
    renderer.SetWorldPoint(*point, 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()
    height = viewport.plotter.ren_win.GetSize()[1]
    ratio = viewport.plotter.interactor.devicePixelRatioF()
    assert abs(x / ratio - where.x()) < 3 and abs((height - 1 - y) / ratio - where.y()) < 3


def test_double_click_sets_the_orbit_centre(window, qtbot):
    viewport, ada = window.viewport, window.document.actor
    chin = ada.landmarks["chin"]
    qtbot.mouseDClick(viewport.plotter.interactor, QtCore.Qt.LeftButton, pos=vertex_position(window, chin))
    focal = np.array(viewport.plotter.camera.focal_point)
    assert np.linalg.norm(focal - ada.points[chin]) < 4.0


def test_brush_circle_follows_the_cursor(window, qtbot):
    panel, viewport, ada = window.selection_panel, window.viewport, window.document.actor
    select_tab(window, "Brush", qtbot)
    type_into(qtbot, panel.brush_radius, "9")
    assert viewport.brush_radius == pytest.approx(9.0)
    tip = ada.landmarks["nose_tip"]
    qtbot.mouseMove(viewport.plotter.interactor, vertex_position(window, tip))
    qtbot.wait(60)
    qtbot.mouseMove(viewport.plotter.interactor, vertex_position(window, tip) + QtCore.QPoint(1, 0))
    ring = viewport._brush_ring
    assert ring is not None
    centre = ring.points.mean(axis=0)
    assert np.linalg.norm(centre - ada.points[tip]) < 4.0
    np.testing.assert_allclose(np.linalg.norm(ring.points - centre, axis=1), 9.0, rtol=1e-3)
    select_tab(window, "Vertices", qtbot)
    assert viewport._brush_ring is None
