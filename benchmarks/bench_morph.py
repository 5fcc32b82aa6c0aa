"""Profile extraction and grids next to trimesh's slicing; morph.at next to a numpy copy.

Goal (shape-interpolation issue): the whole pipeline (intersections, chaining into ordered
profiles, arc-length resampling into the grid) at least 5x faster than
``trimesh.intersections.mesh_multiplane``, which returns only unordered segments.
"""
from __future__ import annotations

import numpy as np
import trimesh

import facecore as fc
from facecore.interpolation.grid import generate_grid
from facecore.interpolation.grid_morph import GridMorph
from facecore.interpolation.planes import parallel_planes

from ._timing import against_baseline, table


def run() -> str:
    rows = []
    for label, vertices in (("100k faces", 52_000), ("1M faces", 510_000)):
        face = fc.generate_face(vertices=vertices, name=label)
        skin = face.replace(regions={"skin": face.regions["skin"]})
        mesh = trimesh.Trimesh(np.array(face.points), np.array(face.faces), process=False)
        for n in (50, 200):
            planes = parallel_planes(face, (0, 1, 0), n)
            heights = np.array([p.origin[1] for p in planes])
            lo, hi = face.bounds()
            start = [lo[0], 0.5 * (lo[1] + hi[1]), lo[2]]

            def ours():
                generate_grid(skin, planes, 120, start, spacing="normalized", region="skin")

            def theirs():
                trimesh.intersections.mesh_multiplane(mesh, plane_origin=[0, 0, 0], plane_normal=[0, 1, 0],
                                                      heights=heights)

            t_ours, t_theirs = against_baseline(ours, theirs, repeat=3)
            rows.append([label, len(face.faces), n, t_ours * 1e3, t_theirs * 1e3, t_theirs / t_ours,
                         "yes" if t_theirs / t_ours >= 5 else "NO"])
    text = table("Profiles + grid (ours, whole pipeline) vs trimesh mesh_multiplane (segments only), ms",
                 ["mesh", "triangles", "planes", "ours", "trimesh", "speed-up", ">= 5x"], rows)
    a, b = fc.builtin_actor("ada"), fc.builtin_actor("bruno")
    rows = []
    for planes, m in ((250, 200), (800, 625)):
        morph = GridMorph(a, b, planes=planes, m=m)
        points = morph.points_at(0.3)
        t_at, t_copy = against_baseline(lambda: morph.at(0.3), points.copy, repeat=9)
        rows.append([f"{morph.shape[0]} x {morph.shape[1]}", morph.shape[0] * morph.shape[1], t_at * 1e3,
                     t_copy * 1e3, t_at / t_copy])
    text += "\n" + table("grid morph.at(t) (the design's method) vs a numpy copy of its points, ms",
                         ["grid", "points", "morph.at", "copy", "x copy"], rows)
    return text


if __name__ == "__main__":
    print(run())
