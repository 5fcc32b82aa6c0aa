import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import facecore as fc

POINTS = np.array([[0, 0, 0], [2, 0, 0], [0, 4, 0], [1, 1, 1], [3, 3, 3]], dtype=float)
SEL = fc.Region([1, 2, 3], 5)
SOFT = fc.Region([1, 2, 3], 5, [1.0, 0.5, 0.25])


def test_percentage_to_vertex_hand_computed():
    out = fc.percentage_to_vertex(POINTS, SEL, 4, 0.5)  # halfway to (3,3,3)
    np.testing.assert_allclose(out, [[0, 0, 0], [2.5, 1.5, 1.5], [1.5, 3.5, 1.5], [2, 2, 2], [3, 3, 3]])
    soft = fc.percentage_to_vertex(POINTS, SOFT, [0, 0, 8], 1.0)
    np.testing.assert_allclose(soft[1:4], [[0, 0, 8], [0, 2, 4], [0.75, 0.75, 2.75]])


def test_guided_translation_hand_computed():
    out = fc.guided_translation(POINTS, SEL, 0, 4, 0.5)  # A=(0,0,0) B=(3,3,3): d = (1.5,1.5,1.5)
    np.testing.assert_allclose(out[1:4], POINTS[1:4] + 1.5)
    np.testing.assert_array_equal(out[[0, 4]], POINTS[[0, 4]])
    soft = fc.guided_translation(POINTS, SOFT, [0, 0, 0], [0, 0, 4], 1.0)
    np.testing.assert_allclose(soft[1:4, 2], [4, 2, 2])


def test_scale_to_plane_hand_computed():
    # plane y = 1 (origin vertex 3 at y=1, normal +Y): d = y - 1
    out = fc.scale_to_plane(POINTS, SEL, 3, [0, 2, 0], 0.5)
    np.testing.assert_allclose(out[1], [2, 0.5, 0])   # d = -1 -> -0.5
    np.testing.assert_allclose(out[2], [0, 2.5, 0])   # d = 3 -> 1.5
    np.testing.assert_allclose(out[3], [1, 1, 1])     # on the plane
    flat = fc.scale_to_plane(POINTS, fc.Region.full(5), [0, 0, 0], [0, 0, 1], 0.0)
    np.testing.assert_allclose(flat[:, 2], 0.0)


def test_variable_translation_hand_computed():
    pts = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [-2, 0, 0], [9, 9, 9]], dtype=float)
    region = fc.Region([0, 1, 2, 3], 5)
    # centre = centroid (0.25, 0, 0); r = [0.25, 0.75, 1.75, 2.25] / 2.25
    out = fc.variable_translation(pts, region, [0, 0, 9], variation=1.0)
    r = np.array([0.25, 0.75, 1.75, 2.25]) / 2.25
    np.testing.assert_allclose(out[:4, 2], 9 * (1 - r))
    centred = fc.variable_translation(pts, region, [0, 0, 1], variation=0.5, center=0)
    np.testing.assert_allclose(centred[:4, 2], 1 - 0.5 * np.array([0, 1, 2, 2]) / 2)
    accel = fc.variable_translation(pts, region, [0, 0, 1], 1.0, acceleration=1.0, center=0)
    np.testing.assert_allclose(accel[:4, 2], 1 - np.array([0, 0.5, 1, 1]) ** 2)
    decel = fc.variable_translation(pts, region, [0, 0, 1], 1.0, acceleration=-1.0, center=0)
    np.testing.assert_allclose(decel[:4, 2], (1 - np.array([0, 0.5, 1, 1])) ** 2)
    rigid = fc.variable_translation(pts, region, [1, 2, 3], variation=0.0)
    np.testing.assert_allclose(rigid[:4], pts[:4] + [1, 2, 3])
    np.testing.assert_array_equal(rigid[4], pts[4])


@pytest.mark.parametrize("acceleration", [-3.0, -1.0, 0.0, 0.5, 4.0])
def test_ease_is_monotone_from_zero_to_one(acceleration):
    r = np.linspace(0, 1, 101)
    e = fc.ease(r, acceleration)
    assert e[0] == 0.0 and e[-1] == pytest.approx(1.0)
    assert np.all(np.diff(e) >= 0)


@pytest.mark.parametrize("call, message", [
    (lambda: fc.variable_translation(POINTS, SEL, [1, 0, 0], variation=1.5), "variation"),
    (lambda: fc.variable_translation(POINTS, SEL, [1, 0], variation=0.5), "translation"),
    (lambda: fc.scale_to_plane(POINTS, SEL, 0, [0, 0, 0], 2.0), "normal"),
    (lambda: fc.percentage_to_vertex(POINTS, SEL, 7, 0.5), "reference is vertex 7"),
    (lambda: fc.guided_translation(POINTS, SEL, 0, 1, "half"), "percent"),
    (lambda: fc.guided_translation(POINTS, fc.Region([1], 6), 0, 1, 0.5), "6 vertices"),
    (lambda: fc.guided_translation(POINTS[:, :2], SEL, 0, 1, 0.5), r"\(V, 3\)"),
    (lambda: fc.percentage_to_vertex(POINTS, [1, 2], 0, 0.5), "Region"),
])
def test_bad_parameters_raise_face_error(call, message):
    with pytest.raises(fc.FaceError, match=message):
        call()


def test_inputs_are_never_modified():
    pts = POINTS.copy()
    for out in (fc.percentage_to_vertex(pts, fc.Region.full(5), 0, 0.3),
                fc.guided_translation(pts, SOFT, 0, 4, 1.0),
                fc.scale_to_plane(pts, fc.Region.full(5), 0, [1, 0, 0], 3.0),
                fc.variable_translation(pts, SEL, [1, 1, 1], 0.5)):
        assert out is not pts
    np.testing.assert_array_equal(pts, POINTS)


coords = hnp.arrays(np.float64, (30, 3), elements=st.floats(-100, 100))
regions = st.lists(st.integers(0, 29), max_size=30).map(lambda idx: fc.Region(idx, 30))
weights = st.lists(st.tuples(st.integers(0, 29), st.floats(0.01, 1.0)), max_size=30).map(
    lambda pairs: fc.Region([p for p, _ in pairs], 30, [w for _, w in pairs]) if pairs else fc.Region([], 30))


@given(coords, regions | weights)
@settings(max_examples=60)
def test_identities(points, region):
    np.testing.assert_array_equal(fc.percentage_to_vertex(points, region, 0, 0.0), points)
    np.testing.assert_array_equal(fc.guided_translation(points, region, 0, 1, 0.0), points)
    np.testing.assert_array_equal(fc.scale_to_plane(points, region, 0, [0.3, 1, 0], 1.0), points)
    np.testing.assert_array_equal(fc.variable_translation(points, region, [0, 0, 0], 0.7, 2.0), points)


@given(coords, regions | weights, st.floats(-2, 2), st.floats(0, 1), st.floats(-3, 3))
@settings(max_examples=60)
def test_unselected_vertices_never_move(points, region, amount, variation, acceleration):
    outside = ~region.mask()
    results = [
        fc.percentage_to_vertex(points, region, 3, amount),
        fc.guided_translation(points, region, [0, 0, 0], [1, 2, 3], amount),
        fc.scale_to_plane(points, region, [1, 1, 1], [0, 0, 1], amount),
        fc.variable_translation(points, region, [amount, 1, 0], variation, acceleration),
    ]
    for out in results:
        np.testing.assert_array_equal(out[outside], points[outside])
        assert np.isfinite(out).all()


@given(coords, weights, st.floats(-2, 2))
@settings(max_examples=60)
def test_displacement_is_scaled_by_weight(points, region, percent):
    full = fc.Region(region.indices, 30)
    hard = fc.guided_translation(points, full, [0, 0, 0], [1, -2, 3], percent)
    soft = fc.guided_translation(points, region, [0, 0, 0], [1, -2, 3], percent)
    idx = region.indices
    np.testing.assert_allclose(soft[idx] - points[idx], (hard[idx] - points[idx]) * region.weights[:, None],
                               atol=1e-9)


def test_weighted_centroid_is_the_weighted_mean():
    from facecore.transforms import weighted_centroid

    points = np.array([[0.0, 0, 0], [4.0, 0, 0], [0.0, 8, 0], [9.0, 9, 9]])
    region = fc.Region([0, 1, 2], 4, weights=[1.0, 0.5, 0.5])
    np.testing.assert_allclose(weighted_centroid(points, region), [1.0, 2.0, 0.0])   # (0 + 2 + 0, 0 + 0 + 4) / 2
    with pytest.raises(fc.FaceError, match="empty"):
        weighted_centroid(points, fc.Region([], 4))


HUGE = np.array([[1e308, 0, 0], [1.5e308, 1, 0], [0, 0, 1], [2, 2, 2], [-1e308, 5, 5]])


@pytest.mark.parametrize("region", [fc.Region([0, 1, 3], 5), fc.Region.full(5), fc.Region([0, 1, 4], 5, [1, 0.9, 0.7])],
                         ids=["part", "full", "soft"])
@pytest.mark.parametrize("call", [
    lambda p, r: fc.guided_translation(p, r, [0, 0, 0], [1e308, 0, 0], 1.0),
    lambda p, r: fc.percentage_to_vertex(p, r, [-1.7e308, 0, 0], -1.5),
    lambda p, r: fc.scale_to_plane(p, r, [0, 0, 0], [1, 0, 0], 1.9),
    lambda p, r: fc.variable_translation(p, r, [1, 0, 0], 0.5),   # |v - c|^2 overflows
], ids=["guided", "percentage", "plane", "variable"])
def test_results_that_overflow_raise_face_error(call, region):
    """Each kernel reports a non-finite coordinate it wrote (numpy's errstate raised before)."""
    with pytest.raises(fc.FaceError, match="non-finite coordinates"):
        call(HUGE, region)


def test_a_falloff_too_steep_raises_face_error():
    """Vertices within 1e-161 of their centroid: r_max^2 is subnormal and the slope
    -variation / r_max^2 overflows."""
    points = np.array([[0, 0, 0], [1e-161, 0, 0], [0, 1e-161, 0], [5, 5, 5]])
    with pytest.raises(fc.FaceError, match="non-finite coordinates"):
        fc.variable_translation(points, fc.Region([0, 1, 2], 4), [1, 0, 0], 0.8, 1.0)
    # acceleration 0 takes r_max itself (about 1e-161): finite, the move goes ahead
    moved = fc.variable_translation(points, fc.Region([0, 1, 2], 4), [1, 0, 0], 0.8, 0.0)
    assert np.isfinite(moved).all() and moved[3].tolist() == [5, 5, 5]


TRANSFORM_KERNELS = ("percentage_rows", "translate_rows", "plane_rows", "largest_centred_square", "falloff_rows",
                     "eased_bases", "eased_rows")


def test_warm_up_compiles_what_the_edits_on_a_real_face_run():
    """The editor warms the kernels up in the background; an edit afterwards finds its compiled
    code loaded (numba compiles once per argument types: a type the warm-up missed would compile
    again on the user's first edit, seconds on this machine)."""
    from facecore import _kernels

    fc.transforms.warm_up()
    compiled = {name: len(getattr(_kernels, name).signatures) for name in TRANSFORM_KERNELS}
    assert all(compiled.values()), compiled
    face = fc.builtin_actor("ada")
    nose = fc.select_sphere(face, face.landmarks["nose_tip"], 20.0)
    for region in (nose, nose.with_weights(np.linspace(0.2, 1.0, len(nose))), fc.Region.full(face.n_vertices)):
        fc.percentage_to_vertex(face.points, region, face.landmarks["nose_tip"], 0.3)
        fc.guided_translation(face.points, region, (0, 0, 0), (0, 0, 5), 0.5)
        fc.scale_to_plane(face.points, region, (0, 0, 0), (1, 0, 0), 1.2)
        for acceleration in (0, 1, 2.5, -1.5):
            fc.variable_translation(face.points, region, (0, 0, 5), 0.8, acceleration)
    assert {name: len(getattr(_kernels, name).signatures) for name in TRANSFORM_KERNELS} == compiled


def test_warm_up_stops_when_cancelled():
    calls = []
    fc.transforms.warm_up(cancelled=lambda: calls.append(1) or True)
    assert calls == [1]
