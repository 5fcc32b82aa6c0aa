"""Dial step in the editor: a new dial value -> transform + upload + rendered frame, next to a
bare ``plotter.render()`` of the same static mesh in the same run (needs a display: Xvfb).

Goal (editor issue): a dial step at most 2x a bare render + 5 ms at 100k vertices.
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
    window.document.undo_stack.setClean()
    window.close()
    return table("Dial step (preview: transform + upload + render) vs bare render, median ms",
                 ["face", "vertices", "selected", "bare render", "dial step", "of which transform",
                  "2x bare + 5", "within"], rows)


if __name__ == "__main__":
    print(run())
