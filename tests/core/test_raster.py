"""The numpy rasteriser against a brute-force answer: every pixel centre tested against every
triangle with the same float32 edge functions, so the two must agree hit for hit."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from facecore.face.raster import Camera, rasterize, triangle_reach


def _brute_force(points, faces, camera):
    """{flat pixel: [(depth, triangle), ...] nearest first} over all pixels x all triangles."""
    q = camera.project(points).astype(np.float32)
    size = camera.size
    cy, cx = np.mgrid[0:size, 0:size]
    x = cx.ravel().astype(np.float32) + np.float32(0.5)
    y = cy.ravel().astype(np.float32) + np.float32(0.5)
    hits = {}
    for t, (i, j, k) in enumerate(faces):  # a test answer: a loop over a few dozen triangles
        u0, v0 = q[i, 0], q[i, 1]
        e0x, e0y, e1x, e1y = q[j, 0] - u0, q[j, 1] - v0, q[k, 0] - u0, q[k, 1] - v0
        area = e0x * e1y - e0y * e1x
        if abs(area) <= 1e-9:
            continue
        inv = np.float32(1.0) / area
        dx, dy = x - u0, y - v0
        b1 = (dx * e1y - dy * e1x) * inv
        b2 = (e0x * dy - e0y * dx) * inv
        b0 = np.float32(1.0) - b1 - b2
        eps = np.float32(-1e-6)
        for p in np.flatnonzero((b0 >= eps) & (b1 >= eps) & (b2 >= eps)):
            z = b0[p] * q[i, 2] + b1[p] * q[j, 2] + b2[p] * q[k, 2]
            hits.setdefault(int(p), []).append((float(z), t))
    return {p: sorted(h, key=lambda zt: -zt[0]) for p, h in hits.items()}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_hit_of_every_pixel_as_brute_force_finds_them(seed):
    # triangles from a fraction of a pixel to half the picture (every box shape, and the
    # large ones expanded pixel by pixel), at depths either side of the camera's centre
    rng = np.random.default_rng(seed)
    n = 60
    centres = rng.uniform(-1.0, 1.0, (n, 1, 3))
    sizes = np.exp(rng.uniform(np.log(0.01), np.log(1.0), (n, 1, 1)))
    points = (centres + sizes * rng.uniform(-1, 1, (n, 3, 3))).reshape(-1, 3)
    faces = np.arange(3 * n).reshape(n, 3)
    camera = Camera(np.eye(3), np.zeros(3), 1.2, 48)
    expected = _brute_force(points, faces, camera)
    raster = rasterize(points, faces, camera)
    found = {}
    for p in np.flatnonzero(np.diff(raster.layer_start)):
        lo, hi = raster.layer_start[p], raster.layer_start[p + 1]
        found[int(p)] = list(zip(raster.layer_depth[lo:hi].tolist(), raster.layer_triangle[lo:hi].tolist()))
    assert found == expected
    front = rasterize(points, faces, camera, layers=False)
    covered = np.array(sorted(expected))
    assert (front.triangle.ravel() >= 0).sum() == len(covered)
    assert [front.triangle.ravel()[p] for p in covered] == [expected[p][0][1] for p in covered]
    assert np.array_equal(front.depth, raster.depth)


def test_a_crop_drops_outside_triangles_without_changing_the_picture():
    # a dense sphere seen through a window on a small part of it: with the triangles' reach the
    # rasteriser drops those outside first; nothing it draws may change
    sphere = trimesh.creation.icosphere(5)
    points, faces = np.asarray(sphere.vertices), np.asarray(sphere.faces)
    camera = Camera(np.eye(3), np.array([0.3, 0.2, 0.0]), 0.15, 96)
    reach = triangle_reach(points, faces)
    assert np.allclose(reach, np.maximum(np.linalg.norm(points[faces[:, 1]] - points[faces[:, 0]], axis=1),
                                         np.linalg.norm(points[faces[:, 2]] - points[faces[:, 0]], axis=1)))
    full = rasterize(points, faces, camera)
    asked = []
    culled = rasterize(points, faces, camera, reach=lambda: asked.append(1) or reach)
    assert asked == [1]  # the window shows a small part: the reach was used
    for name in ("image", "triangle", "depth", "normal_dot", "layer_start", "layer_triangle", "layer_depth"):
        assert np.array_equal(getattr(full, name), getattr(culled, name)), name
    whole = Camera(np.eye(3), np.zeros(3), 1.2, 96)
    asked.clear()
    rasterize(points, faces, whole, reach=lambda: asked.append(1) or reach)
    assert asked == []  # the whole mesh in view: nothing to drop, the reach is not computed
