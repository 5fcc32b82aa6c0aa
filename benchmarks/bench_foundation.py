"""Local transformations and selections on a 1M-vertex mesh, next to points.copy().

Goals (performance issue 17; the foundation issue's were 6x and 3x): a full-selection
transform within 3x the copy, a 10% selection within 2x the copy.
"""
from __future__ import annotations

import numpy as np

import facecore as fc

from ._timing import against_baseline, table


def big_actor(side: int = 1000) -> fc.Actor:
    """A wavy side x side grid (1M vertices for side = 1000) with colours."""
    i, j = np.meshgrid(np.arange(side, dtype=float), np.arange(side, dtype=float), indexing="ij")
    points = np.stack([i.ravel(), j.ravel(), 5 * np.sin(i.ravel() / 50) * np.cos(j.ravel() / 70)], axis=1)
    v = (np.arange(side - 1)[:, None] * side + np.arange(side - 1)[None, :]).ravel()
    faces = np.concatenate([np.c_[v, v + side, v + side + 1], np.c_[v, v + side + 1, v + 1]])
    rng = np.random.default_rng(0)
    return fc.Actor(points, faces, rng.random((len(points), 3)), name="bench")


def run() -> str:
    actor = big_actor()
    points = np.array(actor.points)
    n = len(points)
    copies = []
    rng = np.random.default_rng(1)
    regions = {
        "10%": fc.Region(np.sort(rng.choice(n, n // 10, replace=False)), n),
        "100%": fc.Region.full(n),
        "10% soft": fc.Region(np.sort(rng.choice(n, n // 10, replace=False)), n, rng.uniform(0.1, 1, n // 10)),
    }
    transforms = {
        "percentage_to_vertex": lambda r: fc.percentage_to_vertex(points, r, 0, 0.3),
        "guided_translation": lambda r: fc.guided_translation(points, r, 0, 5, 0.5),
        "scale_to_plane": lambda r: fc.scale_to_plane(points, r, 0, [0, 0, 1], 1.4),
        "variable_translation": lambda r: fc.variable_translation(points, r, [0, 0, 3], 0.8, 1.0),
    }
    rows = []
    for name, call in transforms.items():
        for label, region in regions.items():
            t, copy = against_baseline(lambda: call(region), points.copy, repeat=9)
            copies.append(copy)
            goal = 3.0 if label == "100%" else 2.0
            rows.append([name, label, t * 1e3, copy * 1e3, t / copy, f"<= {goal:g}", "yes" if t / copy <= goal else "NO"])
    text = table(f"Transforms, {n:,} vertices (points.copy() = {min(copies) * 1e3:.2f} ms, measured alternately)",
                 ["transform", "selected", "ms", "copy ms", "x copy", "goal", "met"], rows)
    selections = {
        "select_vertices '0-99999,500000-599999'": lambda: fc.select_vertices(actor, "0-99999,500000-599999"),
        "select_box (~10%)": lambda: fc.select_box(actor, 0, 99, 0, 999, -10, 10),
        "select_circle (pie + slice)": lambda: fc.select_circle(actor, [500, 500, -10], [500, 500, 10],
                                                                (0, 1), (30, 120), (1, 0, 0)),
        "select_hue": lambda: fc.select_hue(actor, 30, 20),
        "select_sphere r=150": lambda: fc.select_sphere(actor, [500, 500, 0], 150.0),
        "union of two 10% regions": lambda: regions["10%"] | regions["10% soft"],
    }
    rows = []
    for name, call in selections.items():
        t, copy = against_baseline(call, points.copy, repeat=3)
        rows.append([name, t * 1e3, t / copy])
    text += "\n" + table("Selections, same mesh", ["selection", "ms", "x copy"], rows)
    return text


if __name__ == "__main__":
    print(run())
