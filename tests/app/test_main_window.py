import numpy as np
import pytest
from PySide6 import QtCore, QtWidgets

import facecore as fc


def select_tab(window, name):
    tabs = window.selection_panel.tabs
    tabs.setCurrentIndex([tabs.tabText(i) for i in range(tabs.count())].index(name))


def hard_selection(window, qtbot):
    """Turn the falloff (on by default) off with O over the face: the tools' own selections,
    to compare with facecore's selection functions."""
    assert window.selection_panel.falloff_box.isChecked()
    interactor = window.viewport.plotter.interactor
    window.activateWindow()   # window shortcuts need the active window (Xvfb has no window manager)
    qtbot.waitUntil(lambda: QtWidgets.QApplication.activeWindow() is window, timeout=3000)
    qtbot.mouseMove(interactor, interactor.rect().center())
    qtbot.keyClick(interactor, QtCore.Qt.Key_O)
    assert not window.selection_panel.falloff_box.isChecked()


def test_starts_on_the_builtin_actors(window):
    window.new_project()                          # what File > New and the editor's start open
    assert list(window.document.project.actors) == fc.builtin_actors()
    assert window.actor_list.list.count() == 6 and window.document.current == "ict"
    np.testing.assert_array_equal(window.viewport.mesh.points, window.document.actor.points)
    assert "26719 vertices" in window.vertex_label.text()


def test_switching_actor_shows_its_mesh(window, qtbot):
    window.actor_list.list.setCurrentRow(1)
    assert window.document.current == "bruno"
    assert window.viewport.mesh.n_points == window.document.actor.n_vertices


def click_vertex(window, qtbot, vertex, modifier=QtCore.Qt.NoModifier):
    window.viewport.plotter.render()
    x, y = window.viewport.display_position(vertex)
    qtbot.mouseClick(window.viewport.plotter.interactor, QtCore.Qt.LeftButton, modifier, QtCore.QPoint(x, y))


def test_click_picks_the_vertex_under_the_mouse(window, qtbot):
    select_tab(window, "Vertices")
    hard_selection(window, qtbot)
    ada = window.document.actor
    tip = ada.landmarks["nose_tip"]
    click_vertex(window, qtbot, tip)
    assert window.document.selection is not None
    picked = window.document.selection.indices
    assert len(picked) == 1
    assert np.linalg.norm(ada.points[picked[0]] - ada.points[tip]) < 3.0  # the vertex under the cursor
    chin = ada.landmarks["chin"]
    click_vertex(window, qtbot, chin, QtCore.Qt.ShiftModifier)
    assert len(window.document.selection) == 2
    click_vertex(window, qtbot, chin, QtCore.Qt.ControlModifier)
    assert len(window.document.selection) == 1


def test_vertex_numbers_field(window, qtbot):
    select_tab(window, "Vertices")
    hard_selection(window, qtbot)
    window.selection_panel.vertex_spec.setText("0-9, 20")
    qtbot.mouseClick(window.selection_panel.vertex_select, QtCore.Qt.LeftButton)
    np.testing.assert_array_equal(window.document.selection.indices, list(range(10)) + [20])
    assert window.selected_label.text() == "11 selected"
    window.selection_panel.vertex_spec.setText("0-999999")
    qtbot.mouseClick(window.selection_panel.vertex_select, QtCore.Qt.LeftButton)
    assert "does not exist" in window.last_error


def test_box_tool_matches_facecore(window, qtbot):
    select_tab(window, "Box")
    hard_selection(window, qtbot)
    assert window.viewport.box_widget is not None
    bounds = [-20, 20, -60, 0, 60, 200]
    for spin, value in zip(window.selection_panel.box_spins, bounds):
        spin.setValue(value)
    assert window.document.selection == fc.select_box(window.document.actor, *bounds)
    window.selection_panel.on_box_widget_changed(np.array([-10, 10, -40, 10, 50, 200]))
    assert window.document.selection == fc.select_box(window.document.actor, -10, 10, -40, 10, 50, 200)
    assert window.selection_panel.box_spins[0].value() == -10


def test_circle_tool_matches_facecore(window, qtbot):
    select_tab(window, "Circle")
    hard_selection(window, qtbot)
    panel = window.selection_panel
    panel.circle_a.setText("nose_tip")
    panel.circle_b.set_vertex(window.document.actor.landmarks["chin"])
    panel.percent_lo.setValue(20)
    panel.percent_hi.setValue(90)
    panel.angle_lo.setValue(300)
    panel.angle_hi.setValue(60)
    ada = window.document.actor
    expected = fc.select_circle(ada, "nose_tip", "chin", (0.2, 0.9), (300, 60), (0, 0, 1))
    assert window.document.selection == expected and len(expected) > 0


def test_circle_anchor_picked_on_the_face(window, qtbot):
    select_tab(window, "Circle")
    panel = window.selection_panel
    qtbot.mouseClick(panel.circle_a.button, QtCore.Qt.LeftButton)
    assert window.viewport.tool == "anchor"
    click_vertex(window, qtbot, window.document.actor.landmarks["chin"])
    assert panel.circle_a.text().isdigit()
    assert window.viewport.tool == "navigate"


def test_colour_tool_matches_facecore(window, qtbot):
    select_tab(window, "Colour")
    hard_selection(window, qtbot)
    panel = window.selection_panel
    panel.tolerance.setValue(12)
    panel.min_saturation.setValue(0.4)
    panel.hue.setValue(350)
    expected = fc.select_hue(window.document.actor, 350, 12, saturation=(0.4, 1.0))
    assert window.document.selection == expected
    regions = window.document.actor.regions
    lips, red = regions["lips"], regions["lips"] | regions["mouth_socket"]   # the mouth's inside is red too
    assert len(expected & red) == len(expected) and len(expected & lips) > 0.95 * len(lips)


def test_colour_sampled_on_the_face(window, qtbot):
    select_tab(window, "Colour")
    panel = window.selection_panel
    panel.sample.setChecked(True)
    assert window.viewport.tool == "anchor"
    lip = window.document.actor.landmarks["upper_lip"]
    window.viewport.anchor_picked.emit(lip, window.document.actor.points[lip])
    hue = fc.selection.rgb_to_hsv(window.document.actor.colors[[lip]])[0, 0]
    assert panel.hue.value() == pytest.approx(hue, abs=0.01)


def test_set_operations_between_regions(window, qtbot):
    select_tab(window, "Sets")
    hard_selection(window, qtbot)
    panel = window.selection_panel
    ada = window.document.actor
    panel.set_a.setCurrentText("lips")
    panel.set_b.setCurrentText("upper_lip")
    panel.set_buttons["difference"].click()
    assert window.document.selection == ada.regions["lips"] - ada.regions["upper_lip"]
    panel.set_a.setCurrentText("Selection")
    panel.set_b.setCurrentText("nose")
    panel.set_buttons["union"].click()
    assert window.document.selection == (ada.regions["lips"] - ada.regions["upper_lip"]) | ada.regions["nose"]
    panel.set_a.setCurrentText("nose")
    panel.set_buttons["complement"].click()
    assert window.document.selection == ~ada.regions["nose"]


def test_brush_and_rubber_band(window, qtbot):
    select_tab(window, "Brush")
    hard_selection(window, qtbot)
    panel = window.selection_panel
    panel.brush_radius.setValue(10)
    panel.brush_falloff.setCurrentText("smooth")
    assert window.viewport.tool == "brush"
    ada = window.document.actor
    click_vertex(window, qtbot, ada.landmarks["chin"])
    selection = window.document.selection
    assert selection is not None and not selection.is_hard
    assert ada.landmarks["chin"] in selection
    panel.rubber.setChecked(True)
    assert window.viewport.tool == "rubber"
    cx, cy = window.viewport.plotter.ren_win.GetSize()
    visible = window.viewport.visible_vertices_in((cx * 0.4, cy * 0.4), (cx * 0.6, cy * 0.6))
    assert len(visible) > 20
    assert np.all(ada.points[visible, 2] > 0)  # only the front of the face can be seen
    window.viewport.rectangle_selected.emit(visible, "replace")
    assert len(window.document.selection) == len(visible)


def test_regions_panel_create_rename_delete_undo(window):
    window.selection_panel.vertex_spec.setText("100-120")
    window.selection_panel.vertex_select.click()
    window.regions_panel.new_from_selection("patch")
    assert "patch" in window.document.actor.regions
    window.document.rename_region("patch", "cheek patch")
    assert "cheek patch" in window.document.actor.regions
    window.document.delete_region("cheek patch")
    assert "cheek patch" not in window.document.actor.regions
    window.document.undo_stack.undo()
    window.document.undo_stack.undo()
    assert "patch" in window.document.actor.regions
    assert window.regions_panel.list.count() == len(window.document.actor.regions)


TRANSFORM_CASES = [
    ("percentage_to_vertex", {"reference": "nose_tip"}, "percent", 40.0,
     lambda a, r: fc.percentage_to_vertex(a.points, r, a.landmarks["nose_tip"], 0.4)),
    ("guided_translation", {"a": "0,0,0", "b": "0,5,10"}, "percent_g", 50.0,
     lambda a, r: fc.guided_translation(a.points, r, [0, 0, 0], [0, 5, 10], 0.5)),
    ("scale_to_plane", {"origin": "chin"}, "factor", 1.8,
     lambda a, r: fc.scale_to_plane(a.points, r, a.landmarks["chin"], [0, 0, 1], 1.8)),
    ("variable_translation", {"center": ""}, "tz", 8.0,
     lambda a, r: fc.variable_translation(a.points, r, [0, 0, 8.0], 1.0, 0.0)),
]


@pytest.mark.parametrize("transform, anchors, dial, value, expected", TRANSFORM_CASES,
                         ids=[c[0] for c in TRANSFORM_CASES])
def test_each_transform_through_its_dial(window, transform, anchors, dial, value, expected):
    ada = window.document.actor
    region = fc.select_region(ada, "chin")
    window.document.set_selection(region)
    panel = window.transform_panel
    panel.kind.setCurrentIndex([t for t, _ in __import__("app.panels.transform", fromlist=["x"]).TRANSFORMS]
                               .index(transform))
    for name, text in anchors.items():
        panel.anchors[name].setText(text)
    panel.set_dial(dial, value)
    edited = window.document.actor
    np.testing.assert_array_equal(edited.points, expected(ada, region))
    np.testing.assert_array_equal(window.viewport.mesh.points, edited.points)
    assert edited.history[-1].transform == transform
    assert window.isWindowModified()
    window.document.undo_stack.undo()
    np.testing.assert_array_equal(window.document.actor.points, ada.points)
    assert window.document.actor is ada
    window.document.undo_stack.redo()
    np.testing.assert_array_equal(window.document.actor.points, expected(ada, region))


def test_a_dial_drag_is_one_undo_step(window, qtbot):
    ada = window.document.actor
    window.document.set_selection(fc.select_region(ada, "nose"))
    panel = window.transform_panel
    panel.kind.setCurrentIndex(1)
    dial = panel.dials["percent_g"]
    dial.dial.setSliderDown(True)
    for position in (520, 560, 600, 640):
        dial.dial.setValue(position)  # previews while the dial is held
    assert window.document.undo_stack.count() == 0
    np.testing.assert_array_equal(window.document.actor.points, ada.points)
    assert not np.array_equal(window.viewport.mesh.points, ada.points)
    dial.dial.setSliderDown(False)
    dial.dial.sliderReleased.emit()
    dial.dial.setSliderDown(True)
    dial.dial.setValue(700)
    dial.dial.setSliderDown(False)
    dial.dial.sliderReleased.emit()
    assert window.document.undo_stack.count() == 1  # both releases merged into one step
    step = dial.value() / 100.0
    b = [float(c) for c in panel.anchors["b"].text().split(",")]   # the default: 10 mm of an average face forward
    expected = fc.guided_translation(ada.points, fc.select_region(ada, "nose"), [0, 0, 0], b, step)
    np.testing.assert_array_equal(window.document.actor.points, expected)
    panel.apply()
    panel.set_dial("percent_g", 10.0)
    assert window.document.undo_stack.count() == 2
    assert "Guided translation" in window.document.undo_stack.undoText()


def test_symmetric_edit_from_the_panel(window):
    ada = window.document.actor
    window.document.set_selection(fc.select_region(ada, "right_cheek"))
    panel = window.transform_panel
    panel.kind.setCurrentIndex(1)
    panel.symmetric.setChecked(True)
    panel.set_dial("percent_g", 30.0)
    b = [float(c) for c in panel.anchors["b"].text().split(",")]
    expected = fc.apply_transform(ada, "guided_translation", fc.select_region(ada, "right_cheek"), symmetric=True,
                                  a=[0, 0, 0], b=b, percent=0.3)
    np.testing.assert_array_equal(window.document.actor.points, expected.points)


def test_transform_without_selection_reports_it(window):
    window.transform_panel.set_dial("percent", 30.0)
    assert "select a region first" in window.last_error
    assert window.document.undo_stack.count() == 0


def test_save_and_reopen_project(window, tmp_path, qtbot):
    ada = window.document.actor
    window.document.set_selection(fc.select_region(ada, "nose"))
    window.transform_panel.kind.setCurrentIndex(1)
    window.transform_panel.set_dial("percent_g", 20.0)
    edited = window.document.project
    path = tmp_path / "faces.hfp"
    assert window.save_to(path)
    assert not window.isWindowModified()
    assert window.windowTitle().startswith("faces.hfp")
    window.new_project()
    assert window.document.path is None
    window.open_file(path, wait=True)
    assert window.document.project == edited
    assert window.recent.paths()[0] == str(path.resolve())


def test_corrupted_file_shows_an_error_and_keeps_the_project(window, tmp_path, qtbot):
    before = window.document.project
    bad = tmp_path / "broken.hfp"
    good = tmp_path / "good.hfp"
    window.save_to(good)
    data = bytearray(good.read_bytes())
    data[len(data) // 2] ^= 0xFF
    bad.write_bytes(bytes(data))
    window.open_file(bad, wait=True)
    boxes = [w for w in window.findChildren(QtWidgets.QMessageBox) if w.isVisible()]
    assert boxes and "damaged" in boxes[0].text()
    assert window.document.project is before
    boxes[0].close()
    window.open_file(tmp_path / "missing.obj", wait=True)
    assert "No such file" in window.last_error


def test_import_and_export_mesh(window, qtbot, tmp_path):
    path = tmp_path / "bust.ply"
    fc.save_actor(fc.builtin_actor("bruno"), path)
    window.import_file(path, wait=True)
    # bruno stands 4° off the frame his landmarks give: the import asks; keep him as he is
    qtbot.waitUntil(lambda: window.import_face_dialog is not None, timeout=30000)
    qtbot.mouseClick(window.import_face_dialog.keep_button, QtCore.Qt.LeftButton)
    assert "bust" in window.document.project.actors
    assert window.document.current == "bust"
    out = tmp_path / "out.obj"
    assert window.export_file(out)
    np.testing.assert_array_equal(fc.load_actor(out).points, window.document.actor.points)
    window.document.undo_stack.undo()
    assert "bust" not in window.document.project.actors


def test_closing_with_unsaved_changes_asks(window, monkeypatch):
    ada = window.document.actor
    window.document.set_selection(fc.select_region(ada, "nose"))
    window.transform_panel.kind.setCurrentIndex(1)
    window.transform_panel.set_dial("percent_g", 20.0)
    asked = []
    monkeypatch.setattr(window, "ask_save_changes", lambda: asked.append(1) or QtWidgets.QMessageBox.Cancel)
    assert not window.close()
    assert asked and window.isVisible()


def test_view_options(window):
    window.wireframe_action.setChecked(True)
    assert window.viewport._mesh_actor.prop.show_edges
    window.landmarks_action.setChecked(True)
    assert "landmarks" in window.viewport._overlay_names
    window.compare.action.setChecked(True)
    assert window.compare.view is not None and window.compare.view.actor.name == "bruno"
    window.compare.action.setChecked(False)
    assert window.compare.view is None
    names = [a.text() for a in window.compare.menu.actions()]
    assert names == ["ada", "bruno"]
    window.compare.menu.actions()[1].trigger()
    assert window.compare.action.isChecked() and window.compare.view.actor.name == "bruno"
    window.compare.action.setChecked(False)


def test_scaling_plane_widget_and_fields_stay_in_sync(window):
    ada = window.document.actor
    window.document.set_selection(fc.select_region(ada, "chin"))
    panel = window.transform_panel
    panel.kind.setCurrentIndex(2)  # scale according to a plane
    assert window.viewport.plane_widget is not None
    window.viewport.plane_changed.emit(np.array([0.0, -90.0, 60.0]), np.array([0.0, 0.0, 2.0]))
    assert [s.value() for s in panel.normal] == [0.0, 0.0, 1.0]
    assert panel.anchors["origin"].text() == "0.000,-90.000,60.000"
    panel.set_dial("factor", 1.5)
    expected = fc.scale_to_plane(ada.points, fc.select_region(ada, "chin"), [0, -90, 60], [0, 0, 1], 1.5)
    np.testing.assert_array_equal(window.document.actor.points, expected)
    panel.kind.setCurrentIndex(0)
    assert window.viewport.plane_widget is None


def test_the_background_preference_is_read_at_start(qtbot, monkeypatch):
    """The Preferences dialog saves the background; the next window starts with it."""
    from app import dialogs
    from app.mainwindow import QtMainWindow
    from app.recent import settings

    settings().setValue("background", "light")
    window = QtMainWindow()
    try:
        window.new_project()
        window.show()
        qtbot.waitExposed(window)
        assert window.background == "light" and window.viewport.background == dialogs.BACKGROUNDS["light"]
        window.compare.action.setChecked(True)
        assert window.compare.view.background == dialogs.BACKGROUNDS["light"]
        monkeypatch.setattr(dialogs, "preferences", lambda parent, current: dialogs.Preferences("dark", 2.0))
        window.preferences_dialog()
        assert settings().value("background") == "dark"
        assert window.viewport.background == window.compare.view.background == dialogs.BACKGROUNDS["dark"]
        image = window.viewport.plotter.screenshot(return_img=True)
        assert image[2, image.shape[1] // 2].max() < 128          # the top of a dark gradient
    finally:
        window.compare.action.setChecked(False)
        window.document.undo_stack.setClean()
        window.close()


def test_the_viewport_lights_the_mouth_by_the_pose(window):
    """The viewport shows ICT's teeth dark behind its closed lips and white in AI (the colours
    that follow the pose, ``facecore.pose_colors``), a selection's highlight drawn over them."""
    ict = fc.builtin_actor("ict")
    window.document.new_project([ict])
    viewport = window.viewport
    teeth = ict.regions["teeth"].indices
    front = teeth[ict.points[teeth, 2] > ict.points[teeth, 2].max() - 1.5]
    shown = lambda: np.asarray(viewport.mesh.point_data["display"])[front].astype(int).sum(axis=1).mean()
    assert shown() < 0.12 * 765
    ai = fc.apply_parameters(ict, dict(fc.expression_library(ict)["AI"].parameters), clamp=True)
    viewport.set_points(ai)
    assert shown() > 0.7 * 765
    viewport.set_highlight(ict.regions["lips"])
    viewport.set_points(ict.points)
    assert shown() < 0.12 * 765
    lips = ict.regions["lips"].indices
    highlighted = np.asarray(viewport.mesh.point_data["display"])[lips].astype(int)
    assert np.abs(highlighted - ict.shown_colors[lips] * 255).sum(axis=1).mean() > 60   # still highlighted


def test_the_viewport_lights_the_mouths_inside_as_the_renderer_does(window):
    """ICT's mouth inside is drawn apart, lit as a cavity (``rendering.MOUTH_LIGHTING``, as the
    offscreen renderer draws it), on the face's own points and colours; a click into the open
    mouth picks a vertex of its inside there, a click on the nose the nose's."""
    from facecore.rendering import MOUTH_LIGHTING, mouth_faces

    ict = fc.builtin_actor("ict")
    window.document.new_project([ict])
    viewport = window.viewport
    inside = viewport.plotter.actors["mouth-inside"]
    part = inside.GetMapper().GetInput()
    assert part.GetNumberOfCells() == mouth_faces(ict).sum() > 5000
    assert inside.prop.specular == MOUTH_LIGHTING["specular"] and inside.prop.ambient == MOUTH_LIGHTING["ambient"]
    assert part.GetPoints() is viewport.mesh.GetPoints()
    assert part.GetPointData().GetArray("display") is viewport.mesh.GetPointData().GetArray("display")
    ai = fc.apply_parameters(ict, dict(fc.expression_library(ict)["AI"].parameters), clamp=True)
    viewport.set_points(ai)
    inside_rows = np.concatenate([ict.regions[name].indices for name in ("mouth_socket", "gums_and_tongue", "teeth")])
    m = ict.landmarks
    for vertex, rows in (((m["upper_lip"], m["lower_lip"]), inside_rows), ((m["nose_tip"],), ict.regions["face"].indices)):
        (x0, y0), (x1, y1) = viewport.display_position(vertex[0]), viewport.display_position(vertex[-1])
        hit = viewport.pick(*viewport._display(QtCore.QPointF(0.5 * (x0 + x1), 0.5 * (y0 + y1))))
        assert hit is not None and hit[0] in rows
        assert np.linalg.norm(ai[hit[0]] - hit[1]) < 3.0      # the picked vertex is where the click hit
