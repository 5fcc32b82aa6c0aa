"""The morph and animation workspaces, driven through the real window (pytest-qt)."""
import os
import subprocess
import sys

import numpy as np
import pytest
from PySide6 import QtCore, QtWidgets
from test_screenshots import assert_not_blank, image_array

import facecore as fc
from facecore.interpolation.coverage import face_coverage
from app.demo import show_demo
from facecore.topology import vertex_normals


def _morph_workspace(window, method):
    window.set_workspace("morph")
    panel = window.morph_panel
    panel.a_combo.setCurrentText("ada")
    panel.b_combo.setCurrentText("bruno")
    panel.method.setCurrentText(method)
    panel.prepare(wait=True)
    assert panel.morph is not None
    return window


@pytest.fixture
def morphing(window):
    """The morph workspace on ada and bruno with the default, dense morph."""
    assert window.morph_panel.method.currentText() == "dense"
    return _morph_workspace(window, "dense")


@pytest.fixture
def morphing_grid(window):
    """The morph workspace with the design's grids."""
    return _morph_workspace(window, "grid")


def test_dense_morph_in_the_workspace_is_full_resolution(morphing):
    panel, viewport = morphing.morph_panel, morphing.viewport
    ada = morphing.document.project.actors["ada"]
    assert isinstance(panel.morph, fc.Morph) and "dense" in panel.status.text()
    # the coverage shown is the face's where B has one, the measure the fit is held to (the share
    # of all vertices counted A's teeth, eyeballs and sockets against it: ICT -> Lee read 31 %)
    share = face_coverage(ada, panel.morph.other, panel.morph.correspondence)
    assert f"the face {100 * share:.0f} % covered" in panel.status.text()
    panel.slider.setValue(50)
    assert np.asarray(viewport.mesh.points).shape == ada.points.shape
    assert not panel.grid_check.isEnabled() and not panel.lines_check.isEnabled()
    # the error colours: how far A's fit lies from B, with the legend in mm (it said "mesh
    # units" over a unitless stretch)
    panel.error_check.setChecked(True)
    c = panel.morph.correspondence
    distance = np.where(c.covered, c.distance, 0.0)
    assert viewport._legend.GetTitle() == "error (mm)"
    assert panel.error_scale == pytest.approx(distance.max())
    np.testing.assert_allclose(viewport._highlight.weights, distance[viewport._highlight.indices] / distance.max())


def test_the_grid_options_are_enabled_only_for_the_grid_methods(window, qtbot):
    """The dense morph takes no planes, points, spacing, start points or band borders: with it
    chosen, those fields are greyed out (and the borders' planes leave the face)."""
    window.set_workspace("morph")
    panel = window.morph_panel
    grid_only = (panel.planes, panel.points, panel.spacing, panel.start_a, panel.start_b, panel.band_check,
                 *panel.band_spins)
    assert panel.method.currentText() == "dense" and not any(w.isEnabled() for w in grid_only)
    panel.method.setFocus()
    qtbot.keyClick(panel.method, QtCore.Qt.Key_Down)   # the next method: the design's grids
    assert panel.method.currentText() == "grid" and all(w.isEnabled() for w in grid_only)
    panel.band_check.setChecked(True)
    assert len(window.viewport.band_widgets) == 6
    qtbot.keyClick(panel.method, QtCore.Qt.Key_Up)
    assert panel.method.currentText() == "dense" and not panel.band_check.isChecked()
    assert window.viewport.band_widgets == []


@pytest.mark.parametrize("method", ["dense", "grid"])
def test_cancel_stops_preparing_the_morph(window, qtbot, method):
    """Cancel in the progress dialog reaches the morph in its thread (both methods check the job's
    flag between their steps): the job ends as cancelled, no morph is kept, the panel can
    prepare again."""
    window.set_workspace("morph")
    panel = window.morph_panel
    panel.a_combo.setCurrentText("ada")
    panel.b_combo.setCurrentText("bruno")
    panel.method.setCurrentText(method)
    panel.prepare()
    job = panel.job
    if method == "dense":   # the registration's progress fills the dialog's bar (it was busy only)
        qtbot.waitUntil(lambda: panel.progress.maximum() == 100 and panel.progress.value() > 0, timeout=60000)
    qtbot.mouseClick(panel.progress.findChild(QtWidgets.QPushButton), QtCore.Qt.LeftButton)   # Cancel
    assert job.is_cancelled() and job.wait_delivered()
    assert panel.morph is None and panel.status.text() == "cancelled" and panel.prepare_button.isEnabled()
    assert panel.progress is None and job not in window.document.jobs.running


def test_morph_slider_shows_morph_at_t(morphing):
    panel, viewport = morphing.morph_panel, morphing.viewport
    assert not morphing.docks["Select"].isVisible() and morphing.docks["Morph"].isVisible()
    for percent in (0, 30, 100):
        panel.slider.setValue(percent)
        expected = panel.morph.at(percent / 100)
        np.testing.assert_allclose(np.asarray(viewport.mesh.points), expected.points, atol=1e-5)
    panel.slider.setValue(130)
    assert "caricature" in panel.warning.text()
    panel.slider.setValue(40)
    assert panel.warning.text() == ""


def test_add_inbetween_compose_and_undo(morphing):
    panel, document = morphing.morph_panel, morphing.document
    panel.slider.setValue(25)
    name = panel.add_inbetween()
    assert name == "ada-bruno 25%" and name in document.project.actors
    np.testing.assert_allclose(document.project.actors[name].points, panel.morph.at(0.25).points)
    nose_row = [panel.parts.item(r, 0).text() for r in range(panel.parts.rowCount())].index("nose")
    panel.parts.item(nose_row, 1).setText("100")
    composed = panel.compose()
    expected = panel.morph.at(0.25, weights={"nose": 1.0}, feather=panel.feather.value())
    np.testing.assert_allclose(document.project.actors[composed].points, expected.points)
    document.undo_stack.undo()
    document.undo_stack.undo()
    assert name not in document.project.actors and composed not in document.project.actors
    document.undo_stack.redo()
    assert name in document.project.actors


def test_strip_grid_comparison_and_error_map(morphing_grid, tmp_path):
    morphing = morphing_grid
    panel = morphing.morph_panel
    panel.strip_check.setChecked(True)
    assert morphing.strip_view.isVisible() and morphing.strip_view.image is not None
    assert morphing.strip_view.image.width() == 8 * morphing.strip_view.image.height() * 200 // 240
    # the band is as tall as the strip drawn across it, not a fixed share of the window
    shown = morphing.strip_view.pixmap()
    assert morphing.strip_view.height() - shown.height() <= max(8, 0.1 * shown.height())
    panel.error_check.setChecked(True)
    highlight = morphing.viewport._highlight
    assert highlight is not None and highlight.weights.max() == pytest.approx(1.0)
    panel.grid_check.setChecked(True)
    assert morphing.viewport.actor.name.endswith("original | grid")
    assert "grid error of A" in panel.status.text()
    path = tmp_path / "morph.png"
    assert morphing.save_window_screenshot(path)
    assert_not_blank(path)
    strip = tmp_path / "strip.png"
    morphing.strip_view.image.save(str(strip))
    pixels = image_array(strip)
    w = pixels.shape[1] // 8
    first, last = pixels[:, :w].astype(int), pixels[:, -w:].astype(int)
    assert np.abs(first - last).mean() > 3, "the strip's ends should show different faces"


@pytest.fixture
def animating(window):
    window.set_workspace("animate")
    return window


def test_parameter_sliders_deform_like_apply_parameters(animating):
    panel = animating.parameters_panel
    ada = animating.document.actor
    panel.sliders["VERTICAL_JAW"].setValue(100)          # 0.5
    panel.spins["LEFT_ZYGOMATIC"].setValue(0.8)
    expected = fc.apply_parameters(ada, {"VERTICAL_JAW": 0.5, "LEFT_ZYGOMATIC": 0.8})
    np.testing.assert_allclose(np.asarray(animating.viewport.mesh.points), expected, atol=1e-5)
    # the step's normals, written straight into VTK's array, are the deformed mesh's
    mesh = animating.viewport.mesh
    np.testing.assert_array_equal(mesh.point_data["Normals"], vertex_normals(np.asarray(mesh.points), ada.faces))
    panel.basic["JAW_MAX"].setValue(30.0)
    assert animating.document.actor.basic_parameters["JAW_MAX"] == 30.0
    animating.document.undo_stack.undo()
    assert animating.document.actor.basic_parameters["JAW_MAX"] == ada.basic_parameters["JAW_MAX"]
    assert [panel.rig_list.item(i).text() for i in range(panel.rig_list.count())] == ["fully rigged"]


def test_define_asks_for_the_chosen_rig_part(animating, qtbot):
    """The rig check lists validate_rig's problems; Define sends the chosen one's region or
    landmark name (taken from the problem, not parsed from its sentence) and opens sculpting."""
    panel, document = animating.parameters_panel, animating.document
    ada = document.actor
    rigless = ada.replace(regions={k: r for k, r in ada.regions.items() if k not in ("jaw", "mouth")},
                          landmarks={k: x for k, x in ada.landmarks.items() if k != "chin"},
                          basic_parameters={k: x for k, x in ada.basic_parameters.items() if k != "JAW_MAX"})
    document.put_actor(rigless)
    texts = [panel.rig_list.item(i).text() for i in range(panel.rig_list.count())]
    assert texts == [p.message for p in fc.validate_rig(rigless)]
    asked = []
    panel.define_requested.connect(asked.append)
    qtbot.mouseClick(panel.define_button, QtCore.Qt.LeftButton)       # nothing chosen: the first one
    row = {p.name: i for i, p in enumerate(fc.validate_rig(rigless))}
    panel.rig_list.setCurrentRow(row["mouth"])
    qtbot.mouseClick(panel.define_button, QtCore.Qt.LeftButton)
    panel.rig_list.setCurrentRow(row["JAW_MAX"])                     # a basic parameter: not drawn
    qtbot.mouseClick(panel.define_button, QtCore.Qt.LeftButton)
    assert asked == ["chin", "mouth", "chin"]
    assert animating.workspace == "sculpt" and "'chin'" in animating.statusBar().currentMessage()


def test_create_rename_delete_an_expression(animating, qtbot):
    parameters, expressions = animating.parameters_panel, animating.expressions_panel
    parameters.set_values({"MOUTH_BEAK": 0.7, "LEFT_EYELID": 0.4})
    expressions.create("kiss")
    actor = animating.document.actor
    assert dict(actor.expressions["kiss"]) == pytest.approx({"MOUTH_BEAK": 0.7, "LEFT_EYELID": 0.4})
    assert expressions.list.findItems("kiss", QtCore.Qt.MatchExactly)
    animating.document.rename_expression("kiss", "peck")
    assert "peck" in animating.document.actor.expressions and "kiss" not in animating.document.actor.expressions
    animating.document.delete_expression("peck")
    assert not animating.document.actor.expressions
    for _ in range(3):
        animating.document.undo_stack.undo()
    assert not animating.document.actor.expressions
    with pytest.raises(fc.FaceError, match="default library"):
        animating.document.delete_expression("smile")
    # thumbnails are rendered a few at a time, off the critical path
    blank = expressions._blank.cacheKey()   # the placeholder every item has until its thumbnail
    qtbot.waitUntil(lambda: expressions.list.findItems("smile", QtCore.Qt.MatchExactly)[0].icon().cacheKey() != blank,
                    timeout=20000)


def test_timeline_keys_add_move_delete_and_undo(animating):
    script_panel, document = animating.script_panel, animating.document
    timeline = script_panel.timeline
    expressions = animating.expressions_panel
    expressions.list.setCurrentItem(expressions.list.findItems("smile", QtCore.Qt.MatchExactly)[0])
    timeline.set_time(0.4)
    script_panel.keys.add_key_at("emotion", timeline.time)
    timeline.set_time(1.2)
    expressions.list.setCurrentItem(expressions.list.findItems("surprise", QtCore.Qt.MatchExactly)[0])
    script_panel.keys.add_key_at("emotion", timeline.time)
    script = document.script()
    assert [(k.time, k.value) for k in script.tracks["emotion"]] == [(0.4, "smile"), (1.2, "surprise")]
    # drag the first key 0.2 s later with the mouse
    y = 22 + 26 // 2
    x0 = timeline.x_of(0.4)
    from PySide6.QtTest import QTest

    QTest.mousePress(timeline, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier, QtCore.QPoint(int(x0), y))
    QTest.mouseMove(timeline, QtCore.QPoint(int(x0 + 0.2 * timeline.pixels_per_second), y))
    QTest.mouseRelease(timeline, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier,
                       QtCore.QPoint(int(x0 + 0.2 * timeline.pixels_per_second), y))
    assert [k.time for k in document.script().tracks["emotion"]] == [pytest.approx(0.6), 1.2]
    # interpolation of the selected key
    script_panel.keys.interp.setCurrentText("kb")
    script_panel.keys.tension.setValue(0.5)
    script_panel.keys.apply_key_properties()
    first = document.script().tracks["emotion"][0]
    assert first.interpolation == "kb" and first.tension == 0.5
    # copy / paste at the playhead, delete
    timeline.set_time(2.0)
    timeline.copy_selected()
    timeline.paste(timeline.time)
    assert [k.time for k in document.script().tracks["emotion"]] == [pytest.approx(0.6), 1.2, 2.0]
    timeline.select([("emotion", 2)])
    QTest.keyClick(timeline, QtCore.Qt.Key_Delete)
    assert len(document.script().tracks["emotion"]) == 2
    # undo walks every edit back (delete, paste, properties, move); the text view follows
    for _ in range(4):
        document.undo_stack.undo()
    assert [k.time for k in document.script().tracks["emotion"]] == [0.4, 1.2]
    assert document.script().tracks["emotion"][0].interpolation == "linear"
    assert script_panel.text.toPlainText() == document.script().to_text()


def test_scrub_matches_render_frame_and_text_edit(animating):
    script_panel, document = animating.script_panel, animating.document
    text = "script 1\ntrack emotion add\n0 ease @rest\n1 ease @laugh\ntrack eyes\n0.5 linear LEFT_EYELID=1\n"
    script_panel.text.setPlainText(text)
    script_panel.apply_text()
    assert document.script() == fc.Script.from_text(text)
    for t in (0.25, 0.75):
        script_panel.timeline.set_time(t)
        expected = fc.render_frame(document.actor, document.script(), t)
        np.testing.assert_allclose(np.asarray(animating.viewport.mesh.points), expected, atol=1e-5)
    script_panel.text.setPlainText("script 1\ntrack emotion\n0 bogus\n")
    script_panel.apply_text()
    assert "line 3" in animating.last_error
    assert document.script() == fc.Script.from_text(text)      # a bad text changes nothing


def test_say_makes_speech_keys(animating):
    panel = animating.script_panel
    panel.timeline.set_time(0.5)
    panel.speech.say_edit.setText("kid")
    panel.speech.say()
    keys = animating.document.script().tracks["speech"]
    assert [k.label for k in keys if k.label] == ["K", "IH", "D"] and keys[0].time == 0.5
    panel.speech.say_edit.setText("blorptang")
    panel.speech.say()
    assert "cannot pronounce" in animating.last_error


def test_playback_drops_frames_and_reports_its_rate(animating, qtbot):
    """Frames that take 0.1 s to show at 50 fps: the script time keeps to the wall clock, so the
    clock skips the frames it had no time for (times still on whole frames) and reports the rate
    it really reached, not the script's."""
    import re
    import time

    panel = animating.script_panel
    qtbot.waitUntil(lambda: not animating.expressions_panel._timer.isActive(), timeout=60000)  # thumbnails done
    animating.document.set_script(fc.Script({"emotion": [fc.Key(0, "rest"), fc.Key(2.0, "smile")]}))
    panel.fps_spin.setValue(50)
    shown, messages = [], []
    panel.clock.ticked.connect(shown.append)
    panel.status.connect(messages.append)
    panel.frame_ready.connect(lambda actor, points: time.sleep(0.1))   # a slow frame
    panel.play()
    qtbot.waitUntil(lambda: not panel.playing, timeout=20000)
    assert panel.timeline.time == pytest.approx(2.0)
    assert shown, "no frame was shown while playing"
    frames = np.asarray(shown) * 50
    np.testing.assert_allclose(frames, np.round(frames), atol=1e-9)         # on whole frames
    assert np.all(np.diff(shown) >= 0.1 - 1 / 50 - 1e-9)                   # each slow frame skips the next ones
    assert len(shown) <= 2.0 / 0.1 + 1 < 2.0 * 50                           # far fewer than the script's 100
    rates = [int(m) for text in messages for m in re.findall(r"playing at (\d+) fps \(script 50 fps\)", text)]
    assert rates and max(rates) <= 11


def test_inbetween_actor_plays_with_keyed_l(animating):
    panel, document = animating.script_panel, animating.document
    document.set_script(fc.Script({"emotion": [fc.Key(0, "smile"), fc.Key(2, "surprise")],
                                   "actor": [fc.Key(0, {"l": 0.0}), fc.Key(2, {"l": 1.0})]},
                                  modes={"actor": "override"}))
    panel.partner_combo.setCurrentText("bruno")
    panel.choose_partner("bruno", wait=True)
    assert panel.blend is not None
    panel.timeline.set_time(1.0)
    expected = fc.render_frame(document.actor, document.script(), 1.0, partner=panel.blend)
    np.testing.assert_allclose(np.asarray(animating.viewport.mesh.points), expected, atol=1e-5)
    assert animating.viewport.actor.n_vertices == panel.blend.at(0.5).n_vertices


def _choose_partner_by_keys(panel, qtbot, name):
    """Pick ``name`` in the Turn into list with the keyboard, as a user does."""
    combo = panel.partner_combo
    combo.setFocus()
    while combo.currentText() != name:
        qtbot.keyClick(combo, QtCore.Qt.Key_Down)


def test_turn_into_shows_its_progress_and_cancel_stops_it(animating, qtbot):
    """Turn into registers ada onto bruno (a minute and more for a scan onto ICT): a progress
    dialog at once, a percentage from the registration, and Cancel stops the registration
    itself; no partner is kept and the list says nobody again."""
    panel = animating.script_panel
    _choose_partner_by_keys(panel, qtbot, "bruno")
    job, dialog = panel.partner.job, panel.partner_progress
    assert job is not None and dialog is not None and dialog.isVisible()
    assert "ada → bruno" in dialog.labelText()
    qtbot.waitUntil(lambda: dialog.maximum() == 100 and dialog.value() > 0, timeout=60000)
    qtbot.mouseClick(dialog.findChild(QtWidgets.QPushButton), QtCore.Qt.LeftButton)   # Cancel
    assert job.is_cancelled() and job.wait_delivered()
    assert panel.blend is None and panel.partner_progress is None and not panel.partner.preparing
    assert panel.partner_combo.currentText() == "(nobody)" and job not in animating.document.jobs.running
    assert animating.statusBar().currentMessage() == "Turn into cancelled"


def test_turn_into_reuses_the_prepared_or_saved_morph(morphing, qtbot):
    """After Prepare (ada onto bruno), Turn into bruno registers nothing again: the blend is
    the prepared morph itself; a project's saved one serves as well."""
    prepared = morphing.morph_panel.morph
    morphing.set_workspace("animate")
    script = morphing.script_panel
    _choose_partner_by_keys(script, qtbot, "bruno")
    script.partner.job.wait_delivered()
    assert script.blend is not None and script.blend.morph is prepared
    # a reopened project: its saved correspondence of ada onto bruno is decoded (a fraction of a
    # second), not registered again, and only while both faces are the ones it was made for
    from app.document import FaceDocument

    record = morphing.document.morph_record
    ada, bruno = (morphing.document.project.actors[n] for n in ("ada", "bruno"))
    fresh = FaceDocument()   # nothing prepared in memory yet
    fresh.set_project(fc.Project([ada, bruno], extras={"morph": record}), None)
    morph = fresh.reusable_morph(ada, bruno)()
    assert isinstance(morph, fc.Morph) and morph is not prepared
    np.testing.assert_array_equal(morph.correspondence.fitted, prepared.correspondence.fitted)
    assert fresh.reusable_morph(bruno, ada)() is None           # the other way round is another fit
    edited = ada.evolve(points=fc.actor.frozen(ada.points + 0.5))
    assert fresh.reusable_morph(edited, bruno)() is None        # ada changed since: registered again


def test_export_a_short_video(animating, tmp_path):
    import imageio_ffmpeg

    animating.document.set_script(fc.Script({"emotion": [fc.Key(0, "rest"), fc.Key(0.4, "smile")]}))
    animating.script_panel.fps_spin.setValue(10)
    path = animating.script_panel.export_video(tmp_path / "clip.mp4", size=(64, 64))
    reader = imageio_ffmpeg.read_frames(str(path))
    next(reader)
    assert sum(1 for _ in reader) == 5


def test_animate_screenshot_shows_keys_and_curves(window, tmp_path):
    show_demo(window, "animate")
    path = tmp_path / "animate.png"
    assert window.save_window_screenshot(path)
    assert_not_blank(path)
    timeline = window.script_panel.timeline
    assert {"speech", "emotion", "eyes", "head"} <= set(timeline.script.tracks)
    times, values = window.script_panel.curves.sample()
    assert len(values) >= 5


@pytest.mark.parametrize("workspace", ["morph", "animate"])
def test_workspace_screenshot_command_line(tmp_path, workspace):
    out = tmp_path / f"{workspace}.png"
    env = dict(os.environ, HUMANFACTORY_SETTINGS=str(tmp_path / "settings.ini"))
    result = subprocess.run([sys.executable, "-m", "app", "--screenshot", str(out), "--workspace", workspace],
                            env=env, capture_output=True, text=True, timeout=180)
    assert result.returncode == 0, result.stderr
    assert_not_blank(out)


def test_band_borders_drag_and_grid_lines(morphing_grid):
    morphing = morphing_grid
    panel, viewport = morphing.morph_panel, morphing.viewport
    panel.band_check.setChecked(True)
    assert len(viewport.band_widgets) == 6
    levels = panel.band_levels().copy()
    # a drag of the mouth border on the face arrives as band_moved
    viewport.band_moved.emit(4, float(levels[4] + 3.0))
    assert panel.band_levels()[4] == pytest.approx(levels[4] + 3.0)
    assert panel.band_spins[4].value() == pytest.approx(levels[4] + 3.0, abs=0.01)
    viewport.band_moved.emit(4, float(levels[2] + 50))            # past its neighbour: refused
    assert "must stay between" in morphing.last_error
    panel.band_check.setChecked(False)
    assert viewport.band_widgets == []
    panel.prepare(wait=True)
    np.testing.assert_allclose(panel.morph.levels[0][4], levels[4] + 3.0)
    panel.lines_check.setChecked(True)
    assert viewport._wire_overlay and viewport.actor is panel.morph.actor_a
    panel.lines_check.setChecked(False)
    assert not viewport._wire_overlay


def test_start_points_reach_the_morph(morphing_grid):
    morphing = morphing_grid
    panel = morphing.morph_panel
    panel.start_a.setText("nose_tip")
    panel.start_b.setText("0,0,-200")
    panel.prepare(wait=True)
    ada = morphing.document.project.actors["ada"]
    np.testing.assert_array_equal(panel.morph.starts[0], ada.points[ada.landmarks["nose_tip"]])
    np.testing.assert_array_equal(panel.morph.starts[1], [0, 0, -200])
    panel.start_a.setText("no_such_mark")
    panel.prepare()
    assert "cannot read anchor 'no_such_mark'" in morphing.last_error


def test_the_morph_set_up_is_saved_with_the_project(morphing_grid, tmp_path):
    """Band borders and start points are part of the project: saved with it (Morph.record) and,
    on open, shown again and prepared (Morph.from_record) without the project turning dirty."""
    morphing = morphing_grid
    panel, document = morphing.morph_panel, morphing.document
    levels = panel.band_levels().copy()
    viewport = morphing.viewport
    viewport.band_moved.emit(4, float(levels[4] + 3.0))
    panel.start_b.setText("0,0,-200")
    panel.planes.setValue(40)
    panel.prepare(wait=True)
    record = document.morph_record
    assert record == panel.morph.record() and record["planes"] == 40
    assert record["levels_a"][4] == pytest.approx(levels[4] + 3.0) and record["start_b"] == [0, 0, -200]
    path = tmp_path / "morph.hfp"
    assert morphing.save_to(path)
    morphing.new_project()
    assert panel.morph is None and document.morph_record is None
    morphing.open_file(path, wait=True)
    assert panel.job is not None and panel.job.wait_delivered()
    assert panel.morph is not None and panel.morph.record() == record
    assert panel.planes.value() == 40 and panel.start_b.text() == "0.0,0.0,-200.0"
    assert panel.band_spins[4].value() == pytest.approx(levels[4] + 3.0, abs=0.01)
    assert document.undo_stack.isClean() and document.undo_stack.count() == 0


def test_compose_parts_taken_from_other_actors(morphing):
    """Bruno's nose onto ada, in the background with a dialog; bruno, the prepared morph's B, is
    not registered onto ada again (the dialog never gets a percentage: no registration ran)."""
    panel, document = morphing.morph_panel, morphing.document
    rows = [panel.parts.item(r, 0).text() for r in range(panel.parts.rowCount())]
    panel.parts.cellWidget(rows.index("nose"), 2).setCurrentText("bruno")
    assert panel.compose() is None                 # in the background
    dialog = panel.progress
    assert dialog.isVisible() and "nose of bruno" in dialog.labelText()
    assert not panel.compose_button.isEnabled()    # no second composition meanwhile
    panel.job.wait_delivered()
    assert panel.progress is None and panel.compose_button.isEnabled()
    assert dialog.maximum() == 0                   # busy to the end: nothing was registered
    name = "ada composed"
    ada, bruno = document.project.actors["ada"], document.project.actors["bruno"]
    expected = fc.compose(ada, {"nose": bruno}, feather=panel.feather.value(), morphs=[panel.morph])
    np.testing.assert_array_equal(document.project.actors[name].points, expected.points)


def test_a_saved_script_comes_back_with_its_project(animating, tmp_path):
    document = animating.document
    script = fc.Script({"emotion": [fc.Key(0, "rest"), fc.Key(1, "smile", intensity=0.5)]})
    document.set_script(script, "a script to keep")
    path = tmp_path / "scripted.hfp"
    assert animating.save_to(path)
    document.new_project([fc.builtin_actor("ada")])
    assert animating.script_panel.timeline.script == fc.Script()
    animating.open_file(path, wait=True)
    assert document.script() == script
    assert animating.script_panel.timeline.script == script
    assert animating.script_panel.text.toPlainText() == script.to_text()
