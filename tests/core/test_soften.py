"""Proportional-editing falloff around any selection (fc.soften)."""
import numpy as np
import pytest
from facehelpers import grid_actor

import facecore as fc

# Blender's curves at q = 1 - d / radius (transform.c, calculatePropRatio)
CURVES = {
    "smooth": lambda q: 3 * q**2 - 2 * q**3,
    "sphere": lambda q: np.sqrt(2 * q - q * q),
    "root": np.sqrt,
    "linear": lambda q: q,
    "sharp": lambda q: q * q,
    "constant": lambda q: np.ones_like(q),
}


@pytest.mark.parametrize("curve", fc.selection.FALLOFFS)
def test_soften_box_on_a_strip_gives_blenders_weights(curve):
    # a 9 x 2 strip, vertex i*2 + j at (i, j, 0); the box takes the column x = 4
    strip = grid_actor(nx=9, ny=2)
    box = fc.select_box(strip, 4, 4, None, None, None, None)
    soft = fc.soften(strip, box, 3.0, curve)
    dense = soft.dense()
    x = strip.points[:, 0]
    d = np.abs(x - 4)
    expected = np.where(d < 3, CURVES[curve](np.clip(1 - d / 3, 0, 1)), 0.0)
    np.testing.assert_allclose(dense, np.maximum(expected, np.where(d < 3, 1e-6, 0)), atol=1e-9)
    assert set(np.flatnonzero(dense == 1.0)) >= set(box.indices)
    assert soft.source == {"method": "soften", "radius": 3.0, "curve": curve, "connected": False,
                           "operands": [box.source]}
    assert fc.evaluate_selection(strip, soft.source) == soft


def test_soften_connected_measures_along_the_surface():
    # a U: the arms are 1 apart in space but 5 apart along the mesh
    pts = np.array([[0, 0, 0], [0, 1, 0], [0, 2, 0], [1, 2, 0], [1, 1, 0], [1, 0, 0], [0.5, 2.5, 0]], float)
    u = fc.Actor(pts, [[0, 1, 4], [0, 4, 5], [1, 2, 6], [1, 6, 4], [4, 6, 3]])
    seed = fc.select_vertices(u, [0])
    straight = dict(zip(*(fc.soften(u, seed, 1.5, "linear").indices.tolist(),
                          fc.soften(u, seed, 1.5, "linear").weights.tolist())))
    assert straight[5] == pytest.approx(1 - 1 / 1.5) and straight[1] == pytest.approx(1 - 1 / 1.5)
    assert straight[4] == pytest.approx(1 - np.sqrt(2) / 1.5)
    along = fc.soften(u, seed, 1.5, "linear", connected=True)
    w = dict(zip(along.indices.tolist(), along.weights.tolist()))
    # 0-1 and 0-5 are edges of length 1, 0-4 a diagonal edge of sqrt 2; vertex 2 is 2 away
    assert w[1] == pytest.approx(1 / 3) and w[5] == pytest.approx(1 / 3)
    assert w[4] == pytest.approx(1 - np.sqrt(2) / 1.5)
    assert 2 not in along and 3 not in along
    # a separate part (an eyeball) right beside the selection is left alone when connected
    eye = fc.Actor(np.r_[pts, [[0.2, 0, 0.1], [0.3, 0, 0.1], [0.2, 0.1, 0.1]]],
                   np.r_[u.faces, [[7, 8, 9]]])
    assert 7 in fc.soften(eye, fc.select_vertices(eye, [0]), 1.0)
    assert 7 not in fc.soften(eye, fc.select_vertices(eye, [0]), 1.0, connected=True)


def test_soften_scales_by_the_nearest_members_weight_and_rejects_bad_input(grid):
    half = fc.select_vertices(grid, [0]).with_weights([0.5])
    soft = fc.soften(grid, half, 2.0, "linear")
    assert soft.dense()[0] == 0.5 and soft.dense()[4] == pytest.approx(0.25)  # (1, 0, 0): q = 0.5
    assert fc.soften(grid, half, 0.0, "linear").dense()[4] == 0
    with pytest.raises(fc.FaceError, match="curve must be one of"):
        fc.soften(grid, half, 1.0, "wobbly")
    with pytest.raises(fc.FaceError, match="radius"):
        fc.soften(grid, half, -1.0)


def test_soft_box_nose_moves_without_walls(ada):
    # the torn nose: a hard box pulled out leaves a step at its border, the soft one does not
    box = fc.select_box(ada, -12, 12, -30, 5, None, None)
    soft = fc.soften(ada, box, 15.0, "smooth", connected=True)
    assert len(soft) > len(box) and not soft.is_hard
    moved = fc.apply_transform(ada, "guided_translation", soft, a=[0, 0, 0], b=[0, 0, 5], percent=1.0)
    shift = moved.points[:, 2] - ada.points[:, 2]
    np.testing.assert_allclose(shift, 5 * soft.dense(), atol=1e-9)
    edges = fc.topology.edges(ada.faces)
    length = np.linalg.norm(ada.points[edges[:, 0]] - ada.points[edges[:, 1]], axis=1)
    # the smooth curve's slope is at most 1.5 / radius, and d changes by at most an edge's length
    slope = (np.abs(shift[edges[:, 0]] - shift[edges[:, 1]]) / length).max()
    hard = fc.apply_transform(ada, "guided_translation", box, a=[0, 0, 0], b=[0, 0, 5], percent=1.0)
    hard_shift = hard.points[:, 2] - ada.points[:, 2]
    assert np.abs(hard_shift[edges[:, 0]] - hard_shift[edges[:, 1]]).max() == pytest.approx(5)
    assert slope <= 5 * 1.5 / 15 + 1e-9
