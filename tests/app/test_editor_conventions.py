"""The conventions designers bring from Blender and Maya (issue 14), driven with real events."""
import numpy as np
import pytest
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc
from app.panels.selection import FALLOFF_MM
from app.viewport import influence_colours
from facecore.units import face_length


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


def activate(window, qtbot):
    """Window shortcuts need the active window (Xvfb has no window manager to give it)."""
    window.activateWindow()
    qtbot.waitUntil(lambda: QtWidgets.QApplication.activeWindow() is window, timeout=3000)


def type_into(qtbot, spin, text):
    spin.lineEdit().selectAll()
    qtbot.keyClicks(spin.lineEdit(), text)
    qtbot.keyClick(spin.lineEdit(), QtCore.Qt.Key_Return)


def vertex_position(window, vertex):
    window.viewport.plotter.render()
    return QtCore.QPoint(*window.viewport.display_position(vertex))


def test_falloff_on_a_box_selection_gives_facecores_soft_weights(window, qtbot):
    """Soft selection is on from the start, face-sized and along the surface (a hard edge tore
    the face where a transform moved it); O turns it off."""
    panel, ada = window.selection_panel, window.document.actor
    select_tab(window, "Box", qtbot)
    assert window.document.selection is None   # opening the tab selects nothing
    bounds = [-12, 12, -30, 5, 60, 200]
    for spin, value in zip(panel.box_spins, bounds):
        type_into(qtbot, spin, f"{value}")
    hard = fc.select_box(ada, *bounds)
    radius = panel.falloff_radius.value()
    assert panel.falloff_box.isChecked() and panel.falloff_connected.isChecked()
    assert radius == pytest.approx(face_length(ada, FALLOFF_MM), abs=0.05) and 7.0 < radius < 13.0   # about 10 mm
    assert window.document.selection == fc.soften(ada, hard, radius, "smooth", connected=True)
    # pulled 8 mm forward, the hard box tears at its rim (an edge's one end moves 8 mm, the other
    # stays); the soft selection spreads the pull over the falloff (on ada's coarse nose base, 5
    # to 10 mm edges, an edge takes at most two thirds of it)
    moved = fc.apply_transform(ada, "variable_translation", window.document.selection,
                               translation=[0, 0, 8.0], variation=0.0)
    torn = fc.apply_transform(ada, "variable_translation", hard, translation=[0, 0, 8.0], variation=0.0)
    assert _largest_tear(ada, torn) == pytest.approx(8.0)
    assert _largest_tear(ada, moved) < 0.7 * 8.0
    # Alt+wheel over the face grows its radius by 10 %
    wheel(window.viewport.plotter.interactor, QtCore.QPoint(50, 50), 1, QtCore.Qt.AltModifier)
    shown = 0.6 * 10.0 ** -panel.falloff_radius.decimals()   # the field rounds to its decimals
    assert panel.falloff_box.isChecked() and panel.falloff_radius.value() == pytest.approx(1.1 * radius, abs=shown)
    type_into(qtbot, panel.falloff_radius, "15")
    qtbot.mouseClick(panel.falloff_connected, QtCore.Qt.LeftButton, pos=QtCore.QPoint(6, 6))   # straight-line
    expected = fc.soften(ada, hard, 15.0, "smooth", connected=False)
    assert window.document.selection == expected and len(expected) > len(hard)
    # the influence is drawn as the colour ramp, weight by weight
    shown = window.viewport.mesh.point_data["display"][expected.indices].astype(float)
    base = ada.colors[expected.indices] * 255
    np.testing.assert_allclose(shown, base * 0.2 + influence_colours(expected.weights) * 0.8, atol=1.0)
    # the curve changes the same core
    panel.falloff_curve.setFocus()
    qtbot.keyClick(panel.falloff_curve, QtCore.Qt.Key_Down)   # smooth -> sphere
    assert window.document.selection == fc.soften(ada, hard, 15.0, "sphere", connected=False)
    # O over the face: the hard selection
    activate(window, qtbot)
    interactor = window.viewport.plotter.interactor
    qtbot.mouseMove(interactor, interactor.rect().center())
    qtbot.keyClick(interactor, QtCore.Qt.Key_O)
    assert not panel.falloff_box.isChecked() and window.document.selection == hard


def test_a_box_end_typed_past_the_other_waits_quietly(window, qtbot):
    """Typing Z from 60 while Z to still reads 10 is half a box being typed, not an error: the
    tab says which pair is crossed, the selection and the box widget wait, and typing the
    other end selects."""
    panel, ada = window.selection_panel, window.document.actor
    select_tab(window, "Box", qtbot)
    hard = [-12, 12, -30, 5, -10, 10]
    for spin, value in zip(panel.box_spins, hard):
        type_into(qtbot, spin, f"{value}")
    before, error = window.document.selection, getattr(window, "last_error", None)
    type_into(qtbot, panel.box_spins[4], "60")          # Z from, past Z to (10)
    assert window.document.selection is before and getattr(window, "last_error", None) == error
    assert "Z from 60 is above to 10" in panel.box_note.text() and panel.box_note.isVisible()
    assert "must not exceed" not in window.statusBar().currentMessage()
    type_into(qtbot, panel.box_spins[5], "200")         # the other end: a box again
    assert panel.box_note.text() == ""
    expected = panel.soften(fc.select_box(ada, -12, 12, -30, 5, 60, 200))
    assert window.document.selection == expected


def _largest_tear(before, after) -> float:
    """The largest difference (mm) between how far the two ends of an edge moved."""
    f = before.faces
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    moved = after.points - before.points
    return float(np.linalg.norm(moved[edges[:, 0]] - moved[edges[:, 1]], axis=1).max())


def test_switching_tabs_never_changes_the_selection(window, qtbot):
    select_tab(window, "Vertices", qtbot)
    window.selection_panel.vertex_spec.setText("100-345")
    qtbot.keyClick(window.selection_panel.vertex_spec, QtCore.Qt.Key_Return)
    chosen = window.document.selection
    assert set(range(100, 346)) <= set(chosen.indices.tolist())   # with the falloff's soft rim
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


def hover_viewport(window, qtbot):
    interactor = window.viewport.plotter.interactor
    qtbot.mouseMove(interactor, interactor.rect().center())
    qtbot.waitUntil(window.viewport.hovered, timeout=2000)


def test_view_keys_with_a_spin_box_focused(window, qtbot):
    panel, viewport = window.selection_panel, window.viewport
    select_tab(window, "Box", qtbot)
    zmax = panel.box_spins[5]
    activate(window, qtbot)
    qtbot.mouseClick(zmax.lineEdit(), QtCore.Qt.LeftButton)
    assert QtWidgets.QApplication.focusWidget() is zmax.lineEdit() or zmax.hasFocus()
    before = zmax.value()
    hover_viewport(window, qtbot)
    qtbot.keyClick(QtWidgets.QApplication.focusWidget(), QtCore.Qt.Key_3)
    position = np.array(viewport.plotter.camera.position) - np.array(viewport.plotter.camera.focal_point)
    assert np.degrees(np.arctan2(position[0], position[2])) == pytest.approx(35, abs=1)   # three-quarter
    assert zmax.value() == before and "3" not in zmax.lineEdit().text().replace(f"{before:.2f}", "")
    # away from the viewport, a focused field types the digit
    qtbot.mouseMove(zmax.lineEdit(), QtCore.QPoint(5, 5))
    qtbot.waitUntil(lambda: not viewport.hovered(), timeout=2000)
    zmax.lineEdit().setFocus()
    zmax.lineEdit().selectAll()
    qtbot.keyClick(zmax.lineEdit(), QtCore.Qt.Key_7)
    assert zmax.lineEdit().text().startswith("7")
    after = np.array(viewport.plotter.camera.position) - np.array(viewport.plotter.camera.focal_point)
    np.testing.assert_allclose(after, position)   # no profile view


def test_redo_from_the_keyboard(window, qtbot):
    stack, ada = window.document.undo_stack, window.document.actor
    window.document.set_selection(ada.regions["nose"])
    spin = window.transform_panel.dials["percent"].spin
    activate(window, qtbot)
    qtbot.mouseClick(spin.lineEdit(), QtCore.Qt.LeftButton)
    type_into(qtbot, spin, "20")
    assert stack.count() == 1
    moved = window.document.actor.points.copy()
    qtbot.keyClick(spin.lineEdit(), QtCore.Qt.Key_Z, QtCore.Qt.ControlModifier)   # the field still has the focus
    np.testing.assert_array_equal(window.document.actor.points, ada.points)
    qtbot.keyClick(spin.lineEdit(), QtCore.Qt.Key_Z, QtCore.Qt.ControlModifier | QtCore.Qt.ShiftModifier)
    np.testing.assert_array_equal(window.document.actor.points, moved)


def test_f1_opens_the_sculpt_workspace(window, qtbot):
    window.set_workspace("animate")
    activate(window, qtbot)
    qtbot.keyClick(window, QtCore.Qt.Key_F1)
    assert window.workspace == "sculpt"


def window_shortcuts(window):
    """(sequence, action) for every shortcut of the window, its menus and its docks."""
    rows = []
    for action in window.findChildren(QtGui.QAction):
        for sequence in action.shortcuts():
            if not sequence.isEmpty():
                rows.append((sequence.toString(QtGui.QKeySequence.PortableText), action))
    return rows


def test_every_shortcut_is_listed_and_none_clash(window):
    rows = window_shortcuts(window)
    listing = "\n".join(f"{seq:18} {action.text().replace('&', '')}" for seq, action in sorted(rows, key=lambda r: r[0]))
    print(listing)   # the list, for the keyboard reference (pytest -s)
    assert len(rows) >= 20
    by_sequence = {}
    for sequence, action in rows:
        by_sequence.setdefault(sequence, []).append(action)
    clashes = {s: [a.text() for a in actions] for s, actions in by_sequence.items() if len(actions) > 1}
    assert not clashes, f"shortcuts bound more than once (Qt fires none of them): {clashes}"
    seen = by_sequence
    for sequence in ("Ctrl+Shift+Z", "F1", "F", "1", "3", "7", "O", "L", "Shift+L"):
        assert sequence in seen, sequence


CONTROLS = (QtWidgets.QAbstractButton, QtWidgets.QAbstractSpinBox, QtWidgets.QComboBox, QtWidgets.QAbstractSlider,
            QtWidgets.QLineEdit)


def controls_without_a_tooltip(window):
    missing = []
    for control in window.findChildren(QtWidgets.QWidget):
        if not isinstance(control, CONTROLS) or isinstance(control, QtWidgets.QScrollBar):
            continue
        if control.objectName().startswith(("qt_", "Scroll")):   # Qt's own dock, tab and menu buttons
            continue
        if isinstance(control, QtWidgets.QLineEdit) and isinstance(control.parent(), (QtWidgets.QAbstractSpinBox,
                                                                                      QtWidgets.QComboBox)):
            continue   # the text part of a spin box or combo box: the box has the tooltip
        if not control.toolTip().strip():
            missing.append(f"{type(control).__name__} {control.objectName()!r} "
                           f"{getattr(control, 'text', lambda: '')()!r} in {type(control.parentWidget()).__name__}")
    return missing


def test_every_control_has_a_tooltip(window):
    for name in ("sculpt", "morph", "animate"):
        window.set_workspace(name)
    missing = controls_without_a_tooltip(window)
    assert not missing, f"{len(missing)} controls without a tooltip:\n" + "\n".join(missing)
    for sequence, action in window_shortcuts(window):
        if action.text() and not action.objectName().startswith("qt_"):
            assert sequence in action.toolTip(), (action.text(), action.toolTip())


def test_frame_selected_with_f_and_numpad_period(window, qtbot):
    viewport, ada = window.viewport, window.document.actor
    window.document.set_selection(ada.regions["nose"])
    activate(window, qtbot)
    hover_viewport(window, qtbot)
    qtbot.keyClick(viewport.plotter.interactor, QtCore.Qt.Key_F)
    nose = ada.points[ada.regions["nose"].indices]
    np.testing.assert_allclose(viewport.plotter.camera.focal_point, (nose.min(0) + nose.max(0)) / 2, atol=1e-6)
    xy = np.array([viewport.display_position(v) for v in ada.regions["nose"].indices])
    size = viewport.plotter.interactor.size()
    assert xy.min() >= 0 and xy[:, 0].max() <= size.width() and xy[:, 1].max() <= size.height()
    assert np.ptp(xy[:, 1]) > 0.4 * size.height()   # the nose fills the view
    viewport.set_camera("front")
    qtbot.keyClick(viewport.plotter.interactor, QtCore.Qt.Key_Period, QtCore.Qt.KeypadModifier)
    np.testing.assert_allclose(viewport.plotter.camera.focal_point, (nose.min(0) + nose.max(0)) / 2, atol=1e-6)


def reachable(window, control) -> bool:
    """Whether a control is on screen, or in a scroll area that can bring it there."""
    top = window.rect()
    parent = control.parentWidget()
    while parent is not None and parent is not window:
        if isinstance(parent, QtWidgets.QScrollArea):
            area = parent.viewport().rect()
            corner = parent.viewport().mapTo(window, area.topLeft())
            return top.contains(QtCore.QRect(corner, area.size())) and area.height() >= 40
        parent = parent.parentWidget()
    rect = QtCore.QRect(control.mapTo(window, QtCore.QPoint(0, 0)), control.size())
    return top.contains(rect)


@pytest.mark.parametrize("workspace", ["sculpt", "morph", "animate"])
def test_every_workspace_fits_1280_by_800(window, qtbot, workspace, tmp_path):
    window.set_workspace(workspace)
    window.resize(1280, 800)
    qtbot.wait(50)
    assert window.minimumSizeHint().height() <= 800 and window.minimumSizeHint().width() <= 1280
    assert window.height() <= 800 and window.width() <= 1280
    from app.mainwindow import WORKSPACES

    hidden = []
    for title in WORKSPACES[workspace]:
        dock = window.docks[title]
        dock.raise_()   # a dock tabbed behind another (Face space behind Morph) is checked in front
        qtbot.waitUntil(lambda: not dock.visibleRegion().isEmpty(), timeout=2000)
        for control in dock.findChildren(QtWidgets.QWidget):
            if isinstance(control, CONTROLS) and control.isVisibleTo(dock) and not isinstance(
                    control, QtWidgets.QScrollBar) and not control.objectName().startswith(("qt_", "Scroll")):
                if not reachable(window, control):
                    hidden.append(f"{dock.objectName()}: {type(control).__name__} {control.objectName()!r}")
    assert not hidden, hidden
    # no slider squeezed beside its neighbours (the morph's and the expression blend's were 25 px)
    squeezed = [f"{slider.objectName() or slider.toolTip()[:40]!r}: {slider.width()} px"
                for title in WORKSPACES[workspace] for slider in window.docks[title].findChildren(QtWidgets.QSlider)
                if slider.isVisibleTo(window.docks[title]) and slider.width() < 100]
    assert not squeezed, squeezed
    window.grab().save(str(tmp_path / f"{workspace}-1280x800.png"))


GHOST_CHECK = """
import sys
from PySide6 import QtCore, QtWidgets
app = QtWidgets.QApplication(sys.argv)
import facecore as fc
from app.mainwindow import QtMainWindow

def pump(ms):
    timer = QtCore.QElapsedTimer()
    timer.start()
    while timer.elapsed() < ms:
        app.processEvents()

def covered(window):
    # every point of every shown dock belongs to it; the File and Edit menus are the menu bar's
    out = []
    for dock in window.docks.values():
        if dock.visibleRegion().isEmpty():
            continue
        box = dock.geometry()
        for x in range(box.left() + 2, box.right() - 1, 8):   # every 8 px: a tab bar is 26 px tall
            for y in range(box.top() + 2, box.bottom() - 1, 8):
                child = window.childAt(x, y)
                if not (child is dock or dock.isAncestorOf(child)):
                    out.append(f"{type(child).__name__} over the {dock.windowTitle()} dock at {x}, {y}")
    bar = window.menuBar()
    for x in range(bar.x() + 2, bar.x() + 200, 8):
        child = window.childAt(x, bar.y() + bar.height() // 2)
        if not (child is bar or bar.isAncestorOf(child)):
            out.append(f"{type(child).__name__} over the menus at {x}")
    return out

for opening in ("first", "reopened"):   # the second restores the layout the first saved on closing
    window = QtMainWindow()
    window.document.new_project([fc.builtin_actor("ada")])
    window.resize(1280, 800)
    window.show()
    pump(400)
    for workspace in ("sculpt", "morph", "animate", "sculpt"):
        window.set_workspace(workspace)
        pump(150)
        for problem in covered(window)[:3]:
            print(opening, workspace, problem)
    window.document.undo_stack.setClean()
    window.close()
    pump(100)
"""


def test_no_ghost_tab_bar_after_the_layout_is_restored(tmp_path):
    """Qt leaves the old tab bar of a tabbed pair (Regions | History) painted over the Actors list,
    and an empty one over the menus, when a saved layout is restored. Seen in a fresh process
    (under pytest-qt's application the ghost does not form): every point of every dock of the
    reopened window belongs to that dock, and the menus are the menus."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "HUMANFACTORY_SETTINGS": str(tmp_path / "settings.ini"), "PYTHONPATH": os.getcwd()}
    run = subprocess.run([sys.executable, "-c", GHOST_CHECK], env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout == "", run.stdout


def test_new_project_from_a_chosen_face(window, qtbot):
    from app.newface import QtNewFaceDialog

    def choose():
        dialog = QtWidgets.QApplication.activeModalWidget()
        assert isinstance(dialog, QtNewFaceDialog)
        assert dialog.list.item(1).icon().availableSizes()   # thumbnails
        row = [dialog.list.item(i).text() for i in range(dialog.list.count())].index("bruno")
        rect = dialog.list.visualItemRect(dialog.list.item(row))
        qtbot.mouseClick(dialog.list.viewport(), QtCore.Qt.LeftButton, pos=rect.center())
        qtbot.keyClick(dialog.list, QtCore.Qt.Key_Return)
    QtCore.QTimer.singleShot(300, choose)
    window.findChild(QtGui.QAction, "actionNew").trigger()
    assert list(window.document.project.actors) == ["bruno"]
    assert window.document.current == "bruno"


def test_history_after_reopening(window, qtbot, tmp_path):
    document, ada = window.document, window.document.actor
    document.set_selection(ada.regions["nose"])
    window.transform_panel.dials["percent"].spin.setValue(20)
    window.transform_panel.apply()
    document.set_selection(ada.regions["chin"])
    window.transform_panel.dials["percent"].spin.setValue(-10)
    edited = document.actor
    assert len(edited.history) == 2
    document.save(tmp_path / "two.hfp")
    window.open_file(tmp_path / "two.hfp", wait=True)
    view = window.history_view
    labels = [view.model().index(i, 0).data() for i in range(view.model().rowCount())]
    assert labels == ["<original>"] + [op.label for op in edited.history]
    assert document.undo_stack.isClean()
    np.testing.assert_allclose(document.actor.points, edited.points)
    activate(window, qtbot)
    qtbot.keyClick(window, QtCore.Qt.Key_Z, QtCore.Qt.ControlModifier)
    qtbot.keyClick(window, QtCore.Qt.Key_Z, QtCore.Qt.ControlModifier)
    np.testing.assert_allclose(document.actor.points, ada.points, atol=1e-9)
    assert document.actor.history == ()


def test_morph_progress_at_once_and_in_the_status_bar(window, qtbot):
    window.set_workspace("morph")
    panel = window.morph_panel
    panel.method.setCurrentText("grid")   # the design's grids: prepared in the worker process
    panel.planes.setValue(40)
    panel.points.setValue(60)
    qtbot.mouseClick(panel.prepare_button, QtCore.Qt.LeftButton)
    assert panel.progress is not None and panel.progress.isVisible()   # at once, not after a delay
    assert "Preparing the morph" in window.statusBar().currentMessage()
    qtbot.waitUntil(lambda: panel.morph is not None, timeout=180_000)
    assert panel.progress is None
    assert "prepared" in window.statusBar().currentMessage()
    # the morph was made in the worker process and came back whole
    assert panel.morph.actor_a.name == "ada" and panel.morph.at(0.5).n_vertices > 0
