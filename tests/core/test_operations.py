import numpy as np
import pytest

import facecore as fc


def test_apply_transform_records_history_and_replays(ada):
    nose = fc.select_region(ada, "nose")
    one = fc.apply_transform(ada, "guided_translation", nose, a="nose_tip",
                             b=[0, 0, 500], percent=0.01)
    two = fc.apply_transform(one, "scale_to_plane", fc.select_region(one, "chin"), origin=ada.landmarks["chin"],
                             normal=[0, 0, 1], factor=1.5)
    assert len(two.history) == 2
    np.testing.assert_array_equal(two.base_points, ada.points)
    np.testing.assert_array_equal(fc.replay(two).points, two.points)
    np.testing.assert_array_equal(fc.replay(two, 1).points, one.points)
    np.testing.assert_array_equal(fc.replay(two, 0).points, ada.points)
    direct = fc.guided_translation(ada.points, nose, ada.landmarks["nose_tip"], [0, 0, 500], 0.01)
    np.testing.assert_array_equal(one.points, direct)


def test_symmetric_edit_moves_both_halves_as_mirror_images(ada):
    cheek = fc.select_region(ada, "right_cheek")
    edited = fc.apply_transform(ada, "guided_translation", cheek, symmetric=True, a=[0, 0, 0], b=[-5, 2, 1],
                                percent=1.0)
    left_region = ada.regions["left_cheek"]   # the rig's soft cheeks: each vertex moves by its weight
    left, right = left_region.indices, cheek.indices
    np.testing.assert_allclose(edited.points[right] - ada.points[right], cheek.weights[:, None] * [-5, 2, 1])
    np.testing.assert_allclose(edited.points[left] - ada.points[left], left_region.weights[:, None] * [5, 2, 1])
    mirror = fc.symmetry_map(edited)
    np.testing.assert_allclose(edited.points[mirror] * [-1, 1, 1], edited.points, atol=1e-9)


def test_symmetric_edit_keeps_the_midline_on_the_midline(ada):
    nose = fc.select_region(ada, "nose")
    edited = fc.apply_transform(ada, "guided_translation", nose, symmetric=True, a=[0, 0, 0], b=[3, 0, 0],
                                percent=1.0)
    midline = nose.indices[ada.points[nose.indices, 0] == 0.0]
    assert len(midline) > 5
    np.testing.assert_allclose(edited.points[midline, 0], 0.0)


def test_recipe_applies_to_same_and_other_topology(ada, bruno):
    box = fc.select_box(ada, -30, 30, -200, -95, 0, 200)  # chin
    edited = fc.apply_transform(ada, "variable_translation", box, translation=[0, 0, 6], variation=1.0)
    same = fc.apply_recipe(edited.history, ada)
    np.testing.assert_array_equal(same.points, edited.points)
    other = fc.apply_recipe(edited.history, bruno)
    moved = np.linalg.norm(other.points - bruno.points, axis=1)
    expected = fc.select_box(bruno, -30, 30, -200, -95, 0, 200)
    np.testing.assert_array_equal(np.flatnonzero(moved > 0), expected.indices[moved[expected.indices] > 0])
    assert moved.max() == pytest.approx(6.0, rel=0.05)


def test_recipe_with_hand_made_region_needs_same_topology(ada, bruno):
    hand = fc.Region([1, 2, 3], ada.n_vertices)
    edited = fc.apply_transform(ada, "guided_translation", hand, a=0, b=1, percent=1)
    with pytest.raises(fc.FaceError, match="made by hand"):
        fc.apply_recipe(edited.history, bruno)


def test_operation_validation(ada):
    region = fc.select_region(ada, "nose")
    with pytest.raises(fc.FaceError, match="unknown transform"):
        fc.Operation("twist", {}, region)
    with pytest.raises(fc.FaceError, match="needs parameter 'percent'"):
        fc.Operation("guided_translation", {"a": 0, "b": 1}, region)
    with pytest.raises(fc.FaceError, match="no parameter 'angle'"):
        fc.Operation("guided_translation", {"a": 0, "b": 1, "percent": 1, "angle": 3}, region)
