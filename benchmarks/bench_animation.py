"""Animation benchmarks: ``fc.apply_parameters`` with every procedure active and
``fc.render_frame`` on the built-ins and a 100k-vertex face, and offscreen frames per second
next to a bare pyvista render of the same static mesh, measured in the same run."""
from __future__ import annotations

import numpy as np

import facecore as fc

from ._timing import against_baseline, table

ALL_ON = {name: 0.6 * hi if hi > 0 else 0.0 for name, (lo, hi) in fc.AMA_PROCEDURES.items()}


def _script() -> fc.Script:
    return fc.Script({"speech": fc.speech_track("Design, transformation and animation of human faces."),
                      "emotion": [fc.Key(0, "smile", "ease"), fc.Key(2, "surprise", "kb"), fc.Key(4, "laugh")],
                      "head": [fc.Key(0, {"HEAD_TURN": -0.3}), fc.Key(4, {"HEAD_TURN": 0.3, "HEAD_NOD": 0.2})]})


def run() -> str:
    import pyvista as pv

    from facecore.rendering import FrameRenderer

    faces = [("ada", fc.builtin_actor("ada")), ("bruno", fc.builtin_actor("bruno")),
             ("100k", fc.generate_face(vertices=92_000, name="f100k"))]
    script = _script()
    rows, render_rows = [], []
    for label, actor in faces:
        fc.apply_parameters(actor, ALL_ON)   # the per-actor precomputation, once
        points = np.asarray(actor.points)
        apply_s, copy_s = against_baseline(lambda: fc.apply_parameters(actor, ALL_ON), lambda: points.copy(), 15)
        player = fc.Player(actor, script)
        times = iter(np.linspace(0, script.duration, 10_000))
        frame_s, _ = against_baseline(lambda: player.points_at(next(times)), lambda: points.copy(), 15)
        rows.append([label, actor.n_vertices, 1e3 * apply_s, 1e3 * frame_s, 1e3 * copy_s, apply_s / copy_s,
                     "yes" if apply_s < 1 / 60 / 2 else "no", "yes" if apply_s <= 0.002 else "no"])
        with FrameRenderer(actor, (640, 480)) as renderer:
            bare = pv.Plotter(off_screen=True, window_size=(640, 480))
            bare.add_mesh(pv.PolyData.from_regular_faces(points, np.asarray(actor.faces)), color="tan",
                          smooth_shading=True)
            bare.show(auto_close=False)

            def bare_render():
                bare.render()
                bare.screenshot(return_img=True)

            frame_times = iter(np.linspace(0, script.duration, 10_000))
            ours, base = against_baseline(lambda: renderer.frame(player.points_at(next(frame_times))),
                                          bare_render, 9)
            bare.close()
        render_rows.append([label, actor.n_vertices, 1e3 * ours, 1e3 * base, 1 / ours, ours / base,
                            "yes" if ours <= 2 * base + 0.005 else "no"])
    return (table("apply_parameters (all procedures) and render_frame, best of 15",
                  ["face", "vertices", "apply ms", "render_frame ms", "numpy copy ms", "apply x copy",
                   "< half a 60 Hz frame", "<= 2 ms"], rows) + "\n"
            + table("offscreen playback frame (script + deform + normals + render + read back) vs a bare render "
                    "of the static mesh, 640x480",
                    ["face", "vertices", "frame ms", "bare render ms", "frames/s", "x bare", "<= 2x bare + 5 ms"],
                    render_rows))
