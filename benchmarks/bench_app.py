"""Dial step in the editor: a new dial value -> transform + upload + rendered frame, next to a
bare ``plotter.render()`` of the same static mesh in the same run (needs a display: Xvfb).

Goal (editor issue): a dial step at most 2x a bare render + 5 ms at 100k vertices. The same
goal for a morph-slider step (new t -> inbetween -> rendered frame) and an animation playback
frame (evaluate the script + deform + render), each against a bare render of the mesh shown.
Goal (dense-morph issue): a slider step at most 1.3x a bare render, on real faces too (ICT -> Lee).
"""
from __future__ import annotations

import time

import numpy as np

import facecore as fc

from ._timing import table


def _median_ms(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def run() -> str:
    import os
    import tempfile

    from PySide6 import QtWidgets

    # the benchmark's window must not overwrite the designer's saved layout
    os.environ.setdefault("HUMANFACTORY_SETTINGS", os.path.join(tempfile.mkdtemp(), "settings.ini"))

    from app.mainwindow import QtMainWindow

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    faces = [("ada (built-in)", fc.builtin_actor("ada")),
             ("100k", fc.generate_face(vertices=92_000, name="f100k")),
             ("500k", fc.generate_face(vertices=420_000, name="f500k"))]
    window = QtMainWindow()
    window.resize(1280, 800)
    window.show()
    rows = []
    for label, actor in faces:
        window.document.new_project([actor])
        for _ in range(5):
            app.processEvents()
        plotter = window.viewport.plotter
        region = fc.select_box(actor, -60, 60, -200, 40, 0, 300)  # the front of the face
        window.document.set_selection(region)
        panel = window.transform_panel
        panel.kind.setCurrentIndex(3)  # variable translation: the costliest transform
        values = iter(np.linspace(-20, 20, 1000))
        bare = _median_ms(plotter.render, 15)
        step = _median_ms(lambda: panel.set_dial("tz", float(next(values)), commit=False), 15)
        transform = _median_ms(lambda: fc.variable_translation(actor.points, region, [0, 0, 3.0], 1.0), 15)
        goal = 2 * bare + 5
        rows.append([label, actor.n_vertices, len(region), bare, step, transform, goal,
                     "yes" if step <= goal else "NO"])
    text = table("Dial step (preview: transform + upload + render) vs bare render, median ms",
                 ["face", "vertices", "selected", "bare render", "dial step", "of which transform",
                  "2x bare + 5", "within"], rows)
    text += "\n" + _morph_and_playback(app, window, faces[:2])
    window.document.undo_stack.setClean()
    window.close()
    return text


def _morph_and_playback(app, window, faces) -> str:
    """Morph slider steps (ada -> each face) and playback frames (each face plays a script)."""
    rows = []
    bruno = fc.builtin_actor("bruno")
    faces = [faces[0], ("bruno (built-in)", bruno), faces[1]]
    ada = faces[0][1]
    script = fc.Script({"speech": fc.speech_track("Design, transformation and animation of human faces."),
                        "emotion": [fc.Key(0, "smile", "ease"), fc.Key(2, "surprise", "kb"), fc.Key(4, "laugh")],
                        "head": [fc.Key(0, {"HEAD_TURN": -0.3}), fc.Key(4, {"HEAD_TURN": 0.3})]})
    for label, actor in faces:
        window.document.new_project([ada, actor] if actor is not ada else [ada, bruno])
        for _ in range(3):
            app.processEvents()
        plotter = window.viewport.plotter
        # morph slider
        window.set_workspace("morph")
        panel = window.morph_panel
        panel.a_combo.setCurrentIndex(0)
        panel.b_combo.setCurrentIndex(1)
        panel.prepare(wait=True)
        morph_step, morph_bare = _slider_step(panel, plotter)
        shown = window.viewport.actor.n_vertices
        # playback
        window.set_workspace("animate")
        window.document.set_current(actor.name)
        window.document.set_script(script, "benchmark script")
        times = iter(np.linspace(0, script.duration, 4000))
        play = window.script_panel
        play.show_frame(0.0)
        frame = _median_ms(lambda: play.show_frame(float(next(times))), 15)
        play_bare = _median_ms(plotter.render, 15)
        pair = f"ada -> {actor.name}" if actor is not ada else "ada -> bruno"
        rows.append([pair, shown, morph_bare, morph_step, morph_step / morph_bare,
                     "yes" if morph_step <= 1.3 * morph_bare else "NO",
                     label, actor.n_vertices, play_bare, frame, "yes" if frame <= 2 * play_bare + 5 else "NO"])
        window.set_workspace("sculpt")
    text = table("Morph slider step and playback frame vs bare render of the mesh shown, median ms",
                 ["morph", "points", "bare", "slider step", "x bare", "<= 1.3x", "playing", "vertices", "bare",
                  "frame", "<= 2x+5"], rows)
    return text + "\n" + _real_pair_slider(app, window)


def _slider_step(panel, plotter) -> tuple[float, float]:
    """(slider step, bare render) median ms on the prepared morph of ``panel``."""
    steps = iter(list(range(0, 101)) * 20)
    step = _median_ms(lambda: panel.slider.setValue(next(steps)), 15)
    return step, _median_ms(plotter.render, 15)


def _real_pair_slider(app, window) -> str:
    """The slider step on a real pair: ICT (27k vertices, dense correspondence) -> Lee Perry-Smith."""
    ict, lee = fc.builtin_actor("ict"), fc.builtin_actor("lee")
    window.document.new_project([ict, lee])
    for _ in range(3):
        app.processEvents()
    window.set_workspace("morph")
    panel = window.morph_panel
    panel.a_combo.setCurrentIndex(0)
    panel.b_combo.setCurrentIndex(1)
    start = time.perf_counter()
    panel.prepare(wait=True)
    prepare = time.perf_counter() - start
    step, bare = _slider_step(panel, window.viewport.plotter)
    window.set_workspace("sculpt")
    return table("Morph slider step on real faces vs bare render of the mesh shown, median ms",
                 ["morph", "points", "prepare s", "bare", "slider step", "x bare", "<= 1.3x"],
                 [["ict -> lee", window.viewport.actor.n_vertices, prepare, bare, step, step / bare,
                   "yes" if step <= 1.3 * bare else "NO"]])


if __name__ == "__main__":
    print(run())
