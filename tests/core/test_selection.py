import numpy as np
import pytest
from facehelpers import grid_actor
from hypothesis import given
from hypothesis import strategies as st

import facecore as fc


def line_actor(points, colors=None):
    points = np.asarray(points, dtype=float)
    faces = np.array([[0, 1, 2]]) if len(points) >= 3 else np.zeros((0, 3), int)
    return fc.Actor(points, faces, colors)


def test_select_vertices_by_string_and_list(grid):
    r = fc.select_vertices(grid, "0-3, 7,10-11")
    np.testing.assert_array_equal(r.indices, [0, 1, 2, 3, 7, 10, 11])
    assert r.source == {"method": "vertices", "spec": "0-3,7,10-11"}
    np.testing.assert_array_equal(fc.select_vertices(grid, [5, 2, 2]).indices, [2, 5])


@pytest.mark.parametrize("spec, message", [("0-25", "vertex 20 does not exist"), ("5-2", "backwards"),
                                           ("a,b", "cannot read"), ([1.5], "whole numbers"), ("", "no vertices")])
def test_select_vertices_errors(grid, spec, message):
    with pytest.raises(fc.FaceError, match=message):
        fc.select_vertices(grid, spec)


def test_select_box_is_inclusive(grid):
    # grid vertex i*4 + j sits at (i, j, 0)
    r = fc.select_box(grid, 1, 2, 0, 1, 0, 0)
    np.testing.assert_array_equal(r.indices, [4, 5, 8, 9])
    with pytest.raises(fc.FaceError, match="xmin must not exceed xmax"):
        fc.select_box(grid, 3, 2, 0, 1, 0, 0)


def test_select_circle_hand_computed():
    # axis from a = (0,0,0) to b = (0,0,10); reference +X so angle 0 is +X, 90 is +Y
    pts = [[0, 0, 0], [0, 0, 10], [1, 0, 5], [0, 1, 5], [-1, 0, 5], [0, -1, 5], [1, 0, 12], [1, 1, 2], [0, 0, 4]]
    actor = line_actor(pts)
    s, ang = fc.selection.circle_coordinates(actor.points, actor.points[0], actor.points[1], np.array([1.0, 0, 0]))
    np.testing.assert_allclose(s, [0, 1, 0.5, 0.5, 0.5, 0.5, 1.2, 0.2, 0.4])
    np.testing.assert_allclose(ang[2:8], [0, 90, 180, 270, 0, 45])
    half = fc.select_circle(actor, 0, 1, percent=(0.3, 1.0), angle=(0, 180), reference=(1, 0, 0))
    np.testing.assert_array_equal(half.indices, [1, 2, 3, 4, 8])  # 1 and 8 lie on the axis
    wrap = fc.select_circle(actor, 0, 1, percent=(0.1, 0.6), angle=(260, 50), reference=(1, 0, 0))
    np.testing.assert_array_equal(wrap.indices, [2, 5, 7, 8])
    whole = fc.select_circle(actor, [0, 0, 0], [0, 0, 10], percent=(0, 1.5))
    assert len(whole) == 9


def test_select_circle_errors(grid):
    with pytest.raises(fc.FaceError, match="coincide"):
        fc.select_circle(grid, 0, 0)
    with pytest.raises(fc.FaceError, match="parallel"):
        fc.select_circle(grid, [0, 0, 0], [0, 0, 1], angle=(0, 90), reference=(0, 0, 2))
    with pytest.raises(fc.FaceError, match=r"angle\[1\]"):
        fc.select_circle(grid, 0, 1, angle=(0, 400))
    with pytest.raises(fc.FaceError, match="lo <= hi"):
        fc.select_circle(grid, 0, 1, percent=(0.8, 0.2))


def test_select_hue_wraps_and_skips_grey():
    colors = [[1, 0, 0], [1, 0, 0.1], [0.6, 0.6, 0.6], [0, 1, 0], [1, 0.1, 0], [0.5, 0, 0]]
    actor = fc.Actor(np.eye(6, 3) * np.arange(1, 7)[:, None], [[0, 1, 2]], colors)
    # hues: 0, 354, grey, 120, 6, 0 (dark)
    np.testing.assert_array_equal(fc.select_hue(actor, 0, 7).indices, [0, 1, 4, 5])
    np.testing.assert_array_equal(fc.select_hue(actor, 355, 2).indices, [1])
    np.testing.assert_array_equal(fc.select_hue(actor, 0, 7, value=(0.8, 1.0)).indices, [0, 1, 4])
    assert 2 not in fc.select_hue(actor, 0, 180)
    with pytest.raises(fc.FaceError, match="tolerance"):
        fc.select_hue(actor, 0, 200)


def test_rgb_to_hsv_known_values():
    hsv = fc.selection.rgb_to_hsv(np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0.5, 0.25, 0.25]]))
    np.testing.assert_allclose(hsv[:, 0], [0, 120, 240, 60, 0])
    np.testing.assert_allclose(hsv[:, 1], [1, 1, 1, 1, 0.5])


def test_select_sphere_euclidean_geodesic_and_falloff():
    strip = grid_actor(nx=7, ny=1 + 1)  # a 7 x 2 strip
    r = fc.select_sphere(strip, [3, 0, 0], 1.0)
    np.testing.assert_array_equal(r.indices, [4, 6, 7, 8])  # (2,0) (3,0) (3,1) (4,0)
    soft = fc.select_sphere(strip, [3, 0, 0], 2.0, falloff="linear")
    w = dict(zip(soft.indices.tolist(), soft.weights.tolist()))
    assert w[6] == 1.0 and w[8] == pytest.approx(0.5) and w[4] == pytest.approx(0.5)
    # a U-shaped strip: the two arms are 1 apart in space but far apart along the mesh
    pts = np.array([[0, 0, 0], [0, 1, 0], [0, 2, 0], [1, 2, 0], [1, 1, 0], [1, 0, 0],
                    [0.5, 2.5, 0]], float)
    faces = [[0, 1, 4], [0, 4, 5], [1, 2, 6], [1, 6, 4], [4, 6, 3]]
    u = fc.Actor(pts, faces)
    assert 5 in fc.select_sphere(u, 0, 1.01)
    geo = fc.select_sphere(u, 0, 1.01, geodesic=True)
    np.testing.assert_array_equal(geo.indices, [0, 1, 5])


def test_grow_shrink_mirror_landmarks(grid):
    seed = fc.select_vertices(grid, [5])
    grown = fc.grow_region(grid, seed)
    # (1,1) and its six edge neighbours: the grid's diagonals run from (i,j) to (i+1,j+1)
    np.testing.assert_array_equal(grown.indices, [0, 1, 4, 5, 6, 9, 10])
    # the corner 0 keeps all its neighbours inside, so it stays
    np.testing.assert_array_equal(fc.shrink_region(grid, grown).indices, [0, 5])
    centred = fc.Actor(grid.points - [2, 0, 0], grid.faces, landmarks={"tip": 9})
    mirrored = fc.mirror_region(centred, fc.select_vertices(centred, [0, 5]))
    np.testing.assert_array_equal(mirrored.indices, [13, 16])  # (-2,0)->(2,0), (-1,1)->(1,1)
    np.testing.assert_array_equal(fc.select_landmarks(centred, "tip").indices, [9])
    with pytest.raises(fc.FaceError, match="no landmark 'nose'"):
        fc.select_landmarks(centred, "nose")


def test_selections_replay_on_another_actor(ada, bruno):
    lips = fc.select_hue(ada, 350, 15, saturation=(0.3, 1))
    nose_box = fc.select_box(ada, -15, 15, -40, 10, 80, 200)
    combined = (nose_box | fc.select_sphere(ada, "chin", 15)) - lips
    again = fc.evaluate_selection(ada, combined.source)
    assert again == combined
    on_bruno = fc.evaluate_selection(bruno, fc.select_box(ada, -15, 15, -40, 10, 80, 200).source)
    assert on_bruno.n_vertices == bruno.n_vertices and len(on_bruno) > 50


def test_builtin_regions_are_sensible(ada):
    lips = fc.select_hue(ada, 355, 20, saturation=(0.35, 1))
    overlap = len(lips & ada.regions["lips"]) / len(ada.regions["lips"])
    assert overlap > 0.5
    right = ada.regions["right_eyeball"]
    assert ada.points[right.indices, 0].max() < 0  # the actor's right is -X
    assert fc.mirror_region(ada, right) == ada.regions["left_eyeball"]


@given(st.floats(-1, 1), st.floats(0, 1))
def test_circle_selection_partitions_the_turn(shift, split):
    rng = np.random.default_rng(1)
    actor = fc.Actor(rng.normal(size=(50, 3)), [[0, 1, 2]])
    cut = 360 * split
    axis = dict(a=[shift, 0, -2], b=[0, shift, 2], percent=(-1, 2), reference=(1, 0, 0))
    a = fc.select_circle(actor, angle=(0, cut), **axis)
    b = fc.select_circle(actor, angle=(cut, 360), **axis)
    assert len(a | b) == 50
