import numpy as np
import pytest

import facecore as fc
from facecore.builtin import PRESETS
from facecore.topology import edges

REQUIRED_LANDMARKS = {
    "right_eye_inner", "right_eye_outer", "left_eye_inner", "left_eye_outer", "right_pupil", "left_pupil",
    "mouth_right", "mouth_left", "nose_tip", "chin", "right_brow_inner", "right_brow_middle", "right_brow_outer",
    "left_brow_inner", "left_brow_middle", "left_brow_outer", "jaw_right", "jaw_left",
}


def test_builtins_are_two_distinct_faces(ada, bruno):
    assert fc.builtin_actors()[-2:] == ["ada", "bruno"]
    assert 7000 < ada.n_vertices < 11000 and 17000 < bruno.n_vertices < 24000
    height = lambda a: np.ptp(a.points[:, 1])
    assert abs(height(ada) - height(bruno)) > 5


@pytest.mark.parametrize("name", list(PRESETS))
def test_resources_are_what_the_generator_makes(name):
    stored = fc.builtin_actor(name)
    fresh = fc.generate_face(**PRESETS[name])
    np.testing.assert_array_equal(stored.faces, fresh.faces)
    np.testing.assert_allclose(stored.points, fresh.points, atol=1e-9)
    assert dict(stored.landmarks) == dict(fresh.landmarks)


@pytest.mark.parametrize("name", list(PRESETS))
def test_face_anatomy(name):
    a = fc.builtin_actor(name)
    assert REQUIRED_LANDMARKS <= set(a.landmarks)
    p = lambda mark: a.points[a.landmarks[mark]]
    skin = a.regions["skin"].indices
    assert p("nose_tip")[2] == a.points[skin, 2].max()          # the nose stands out furthest
    assert p("left_pupil")[0] > 0 > p("right_pupil")[0]           # the actor's left is +X
    assert p("left_pupil")[1] > p("nose_tip")[1] > p("mouth_left")[1] > p("chin")[1]
    assert p("left_brow_middle")[1] > p("left_pupil")[1]
    assert p("mouth_left")[0] == -p("mouth_right")[0]
    spacing = p("left_pupil")[0] - p("right_pupil")[0]
    assert spacing == pytest.approx(PRESETS[name]["eye_spacing"], abs=1.5)
    assert a.landmarks["left_pupil"] in a.regions["left_eyeball"]


@pytest.mark.parametrize("name", list(PRESETS))
def test_mesh_is_clean_symmetric_and_outward(name):
    a = fc.builtin_actor(name)
    tri = a.points[a.faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    assert area.min() > 1e-4
    e = np.sort(np.concatenate([a.faces[:, [0, 1]], a.faces[:, [1, 2]], a.faces[:, [2, 0]]]), axis=1)
    _, uses = np.unique(e, axis=0, return_counts=True)
    assert uses.max() == 2                                          # manifold: no edge in 3 triangles
    mirror = fc.symmetry_map(a)
    np.testing.assert_array_equal(mirror[mirror], np.arange(a.n_vertices))
    np.testing.assert_array_equal(a.points[mirror] * [-1, 1, 1], a.points)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    near_tip = np.linalg.norm(tri.mean(axis=1) - a.points[a.landmarks["nose_tip"]], axis=1) < 3
    assert np.all(normal[near_tip, 2] > 0)                         # the nose's triangles face forward
    assert len(edges(a.faces)) > a.n_vertices


@pytest.mark.parametrize("name", list(PRESETS))
def test_colours_make_hue_selection_meaningful(name):
    a = fc.builtin_actor(name)
    hsv = fc.selection.rgb_to_hsv(a.colors)
    lips = a.regions["lips"].indices
    iris = fc.select_landmarks(a, "left_pupil", radius=5.0) & a.regions["left_eyeball"]
    assert np.median(hsv[lips, 1]) > hsv[a.regions["forehead"].indices, 1].mean()  # lips are more saturated
    assert len(iris) > 10
    red = fc.select_hue(a, 355, 12, saturation=(0.4, 1.0)) & a.regions["skin"]   # (the mouth's inside is red too)
    assert len(red & a.regions["lips"]) > 0.5 * len(red)


def test_conformation_changes_the_face():
    base = fc.generate_face(vertices=3000)
    long_nose = fc.generate_face(vertices=3000, nose_projection=30.0)
    tip = lambda a: a.points[a.landmarks["nose_tip"], 2]
    assert tip(long_nose) > tip(base) + 5
    wide = fc.generate_face(vertices=3000, head_width=180.0)
    assert np.ptp(wide.points[:, 0]) > np.ptp(base.points[:, 0]) + 20


@pytest.mark.parametrize("kwargs, message", [
    ({"nose_length": 200.0}, "nose_length must lie in"),
    ({"vertices": 10}, "vertices"),
    ({"skin": (2, 0, 0)}, "RGB"),
    ({"snout": 1.0}, "conformation parameters are"),
    ({"jaw_width": "wide"}, "must be a number"),
])
def test_bad_conformation(kwargs, message):
    with pytest.raises(fc.FaceError, match=message):
        fc.generate_face(**kwargs)


def test_unknown_builtin():
    with pytest.raises(fc.FaceError, match="built-in actors are ict, nora, omar, lee, ada, bruno"):
        fc.builtin_actor("carol")


@pytest.mark.parametrize("name", list(PRESETS))
def test_the_mouth_has_an_inside(name):
    """Parted lips show a dark red socket and the teeth, not the inside of the head's skin (a
    black slot): the parts sit behind the closed lips, the socket dark red going to near black
    at the back, the teeth off-white; the lower row turns rigidly with the jaw, the upper stays."""
    a = fc.builtin_actor(name)
    p, c = a.points, a.colors
    lip_z = min(p[a.landmarks["upper_lip"], 2], p[a.landmarks["lower_lip"], 2])
    socket, upper, lower = (a.regions[n].indices for n in ("mouth_socket", "upper_teeth", "lower_teeth"))
    for part in (socket, upper, lower):
        assert p[part, 2].max() < lip_z - 2
    back = socket[p[socket, 2] < np.percentile(p[socket, 2], 20)]
    assert c[back].sum(axis=1).max() < 0.1
    front = socket[p[socket, 2] > np.percentile(p[socket, 2], 90)]
    assert (c[front, 0] > 2.5 * c[front, 1]).all()
    assert np.median(c[upper], axis=0).min() > 0.6
    opened = fc.apply_parameters(a, {"VERTICAL_JAW": 1.0})
    np.testing.assert_allclose(opened[upper], p[upper], atol=1e-9)
    moved = opened[lower] - p[lower]
    assert np.linalg.norm(moved, axis=1).min() > 2
    d = lambda q: np.linalg.norm(q[lower][:, None] - q[lower][None], axis=2)
    np.testing.assert_allclose(d(opened), d(p), atol=1e-6)


@pytest.mark.parametrize("name", list(PRESETS))
def test_the_mouth_opens_without_a_notch_at_its_corners(name):
    """The jaw turns the lower lip's cut edge and never the upper's: the rig splits the lips by
    which cut edge a vertex is nearer along the mesh (``rig.mouth_border_halves``), the line
    between them the cut itself. Split by the two lips' mid points, two upper-edge vertices by
    the left corner (about as far from either) turned with the jaw (weight 0.13-0.15) and
    dropped 2 mm in AI: a notch in the opening's corner."""
    from facecore.animation.rig import mouth_border_halves

    a = fc.builtin_actor(name)
    upper, lower = mouth_border_halves(a)
    assert len(upper) == len(lower) > 15
    jaw = a.regions["jaw"].dense()
    assert jaw[upper].max() == 0.0 and jaw[lower].min() > 0.3
    p = a.points
    q = fc.apply_parameters(a, dict(fc.expression_library(a)["AI"].parameters))
    assert (q[upper, 1] - p[upper, 1]).min() > 0.0          # the upper edge only rises (its raisers)
    assert (q[lower, 1] - p[lower, 1]).max() < -3.0         # the lower edge drops along its length
