"""Face detection benchmark: ``fc.detect_landmarks`` on real faces and on a 100k-vertex face
(ICT subdivided once), next to one offscreen VTK render of the same mesh, measured in the
same run (issue 10: at most 1 s for 100k vertices on this 2-core machine)."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

import facecore as fc
from facecore.face.detect import _Scene

from ._timing import against_baseline, table

SHARED = Path(os.environ.get("HUMANFACTORY_SHARED", Path(__file__).resolve().parents[2] / "shared")) / "data" / "faces"


def _faces():
    ict = fc.load_actor(SHARED / "ict-facekit" / "generic_neutral_mesh.obj")
    import trimesh

    vertices, faces = trimesh.remesh.subdivide(ict.points, ict.faces)
    dense = fc.Actor(vertices, faces, name="ict-100k")
    return [("canonical", fc.load_actor(SHARED / "mediapipe-face-geometry" / "canonical_face_model.obj")),
            ("ICT", ict), ("ICT subdivided", dense)]


def run() -> str:
    import pyvista as pv

    if not SHARED.exists():
        return f"### Face detection\n\n(skipped: {SHARED} not found)\n"
    rows = []
    for label, actor in _faces():
        found = fc.detect_landmarks(actor)

        def detect():
            fresh = actor.with_points(actor.points)  # detection is cached per actor: a new one each time
            fc.detect_landmarks(fresh)

        plotter = pv.Plotter(off_screen=True, window_size=(640, 640))
        plotter.add_mesh(pv.PolyData.from_regular_faces(np.asarray(actor.points), np.asarray(actor.faces)),
                         color="tan", smooth_shading=True)
        plotter.show(auto_close=False)

        def vtk_render():
            plotter.render()
            plotter.screenshot(return_img=True)

        ours, base = against_baseline(detect, vtk_render, 3)
        scene = _Scene(actor)
        raster_s, _ = against_baseline(lambda: scene.render(found.camera, True), vtk_render, 3)
        plotter.close()
        rows.append([label, actor.n_vertices, len(actor.faces), ours, 1e3 * raster_s, 1e3 * base, ours / base,
                     "yes" if ours <= 1.0 else "no"])
    return table("Face detection (fc.detect_landmarks, face in front) vs one offscreen VTK render, 640x640",
                 ["face", "vertices", "triangles", "detect s", "one 384 px raster ms", "VTK render ms",
                  "detect / render", "<= 1 s"], rows)
