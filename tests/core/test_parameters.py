"""Parameter level: AMA procedures, basic parameters, the rig, shape targets."""
import numpy as np
import pytest
from facehelpers import shared_face

import facecore as fc
from facecore.animation.procedures import compiled_rig
from facecore.animation.rig import sphere_centre


def eye_turn_degrees(actor, points, side="right"):
    """The rotation of the eyeball, measured from its deformed vertices (Kabsch about the centre)."""
    ball = actor.regions[f"{side}_eyeball"].indices
    c0 = sphere_centre(actor.points[ball])[0]
    c1 = sphere_centre(points[ball])[0]
    a, b = actor.points[ball] - c0, points[ball] - c1
    u, _, vt = np.linalg.svd(a.T @ b)
    r = (u @ vt).T
    return np.degrees(np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1)))


def test_design_worked_example_v_max(ada, bruno):
    # the design: V_MAX 29 for actor 1, 34 for actor 2; MOVE_RIGHT_EYE_VERTICAL 0.4
    assert ada.basic_parameters["V_MAX"] == 29 and bruno.basic_parameters["V_MAX"] == 34
    values = {"MOVE_RIGHT_EYE_VERTICAL": 0.4}
    assert eye_turn_degrees(ada, fc.apply_parameters(ada, values)) == pytest.approx(11.6, abs=1e-9)
    assert eye_turn_degrees(bruno, fc.apply_parameters(bruno, values)) == pytest.approx(13.6, abs=1e-9)
    middle = fc.inbetween_actor(ada, bruno, 0.5)
    assert middle.basic_parameters["V_MAX"] == pytest.approx(31.5)
    assert eye_turn_degrees(middle, fc.apply_parameters(middle, values)) == pytest.approx(12.6, abs=1e-9)
    # the eye looks up, and the other eye does not move
    moved = fc.apply_parameters(ada, values)
    pupil = ada.landmarks["right_pupil"]
    assert moved[pupil, 1] > ada.points[pupil, 1]
    left = ada.regions["left_eyeball"].indices
    np.testing.assert_array_equal(moved[left], ada.points[left])


def test_edited_basic_parameters_change_the_angle(ada):
    wide = ada.with_basic_parameters(V_MAX=40.0)
    assert wide.basic_parameters["V_MAX"] == 40 and ada.basic_parameters["V_MAX"] == 29
    assert eye_turn_degrees(wide, fc.apply_parameters(wide, {"MOVE_RIGHT_EYE_VERTICAL": -0.5})) == \
        pytest.approx(20.0, abs=1e-9)


def angle_about(axis_point, axis, p0, p1):
    axis = axis / np.linalg.norm(axis)
    a = (p0 - axis_point) - ((p0 - axis_point) @ axis) * axis
    b = (p1 - axis_point) - ((p1 - axis_point) @ axis) * axis
    return np.degrees(np.arctan2(np.cross(a, b) @ axis, a @ b))


def test_vertical_jaw_against_jaw_max(ada):
    assert np.array_equal(fc.apply_parameters(ada, {"VERTICAL_JAW": 0.0}), ada.points)
    chin = ada.landmarks["chin"]
    jaw = ada.regions["jaw"]
    assert jaw.weights[np.searchsorted(jaw.indices, chin)] == 1.0
    right, left = ada.points[ada.landmarks["jaw_right"]], ada.points[ada.landmarks["jaw_left"]]
    for value in (1.0, 0.5):
        opened = fc.apply_parameters(ada, {"VERTICAL_JAW": value})
        turned = angle_about(0.5 * (left + right), left - right, ada.points[chin], opened[chin])
        assert turned == pytest.approx(value * ada.basic_parameters["JAW_MAX"], abs=1e-9)
        assert opened[chin, 1] < ada.points[chin, 1]               # the chin goes down
    # the skull does not move
    crown = ada.landmarks["crown"]
    np.testing.assert_array_equal(opened[crown], ada.points[crown])


def test_lips_close_the_gap_the_jaw_left(ada):
    up, low = ada.landmarks["upper_lip"], ada.landmarks["lower_lip"]
    opened = fc.apply_parameters(ada, {"VERTICAL_JAW": 0.5})
    gap = np.linalg.norm(opened[up] - opened[low])
    assert gap > 5.0
    closed = fc.apply_parameters(ada, {"VERTICAL_JAW": 0.5, "CLOSE_UPPER_LIP": 1, "CLOSE_LOWER_LIP": 1})
    assert np.linalg.norm(closed[up] - closed[low]) < 0.02 * gap
    # halfway each: the lips meet in the middle of the gap
    assert closed[up] == pytest.approx(0.5 * (opened[up] + opened[low]), abs=0.02 * gap)


def test_eyelids_close_and_open_wide(ada):
    for side in ("left", "right"):
        up, low = ada.landmarks[f"{side}_upper_eyelid"], ada.landmarks[f"{side}_lower_eyelid"]
        name = f"{side.upper()}_EYELID"
        centre, radius = sphere_centre(ada.points[ada.regions[f"{side}_eyeball"].indices])

        def gap(points):  # the lids' opening seen from the eye's centre, degrees
            d = points[[up, low]] - centre
            return np.degrees(np.arctan2(d[0, 1], d[0, 2]) - np.arctan2(d[1, 1], d[1, 2]))

        shut = fc.apply_parameters(ada, {name: 1.0})
        assert gap(ada.points) > 30 and abs(gap(shut)) < 0.02 * gap(ada.points)
        wide = fc.apply_parameters(ada, {name: -1.0})
        assert wide[up, 1] > ada.points[up, 1]
        assert gap(wide) == pytest.approx(gap(ada.points) + 1.4 * ada.basic_parameters["EYELID_OPEN_MAX"])
        # a lid slides over the eyeball: it stays outside it
        lid = ada.regions[f"{side}_upper_eyelid"].indices
        assert np.linalg.norm(shut[lid] - centre, axis=1).min() >= radius * 0.97


def _eye_opening_margins(actor, side):
    """(upper, lower) vertices of the skin's edge around one eye (the generator cuts the eye
    open: the lid margins are the border of the skin there), split by the corners' line."""
    from facecore.topology import actor_components

    p, f = actor.points, actor.faces
    skin = actor_components(actor) == actor_components(actor)[actor.landmarks["nose_tip"]]
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    pairs, uses = np.unique(e, axis=0, return_counts=True)
    border = np.unique(pairs[uses == 1])
    centre, radius = sphere_centre(p[actor.regions[f"{side}_eyeball"].indices])
    near = border[skin[border] & (np.linalg.norm(p[border] - centre, axis=1) < 1.6 * radius)
                  & (p[border, 2] > centre[2])]
    a, b = p[actor.landmarks[f"{side}_eye_inner"]], p[actor.landmarks[f"{side}_eye_outer"]]
    line = a[1] + (p[near, 0] - a[0]) * (b[1] - a[1]) / (b[0] - a[0])
    corner = np.isin(near, [actor.landmarks[f"{side}_eye_inner"], actor.landmarks[f"{side}_eye_outer"]])
    return near[(p[near, 1] > line) & ~corner], near[(p[near, 1] < line) & ~corner]


@pytest.mark.parametrize("name", ["ada", "bruno"])
def test_a_blink_shuts_the_whole_eye_over_the_eyeball(name):
    """Along the whole opening (not only between the two mid points) the upper lid's margin
    comes down onto the lower one's, in depth too, and no lid vertex that moves goes inside
    the eyeball (where the two margins meet it would show through)."""
    actor = fc.builtin_actor(name)
    for side in ("left", "right"):
        upper, lower = _eye_opening_margins(actor, side)
        assert len(upper) > 15 and len(lower) > 15
        shut = fc.apply_parameters(actor, {f"{side.upper()}_EYELID": 1.0})
        apart = lambda pts: np.min(np.linalg.norm(pts[upper][:, None] - pts[lower][None], axis=2), axis=1)
        opening = apart(actor.points).max()
        assert opening > 10                                   # mm: an open eye
        assert apart(shut).max() < 0.01 * opening             # every upper margin vertex on the lower margin
        centre, radius = sphere_centre(actor.points[actor.regions[f"{side}_eyeball"].indices])
        moved = np.flatnonzero(np.linalg.norm(shut - actor.points, axis=1) > 1e-9)
        skin_moved = np.setdiff1d(moved, actor.regions[f"{side}_eyeball"].indices)
        assert np.linalg.norm(shut[skin_moved] - centre, axis=1).min() > radius
        half = fc.apply_parameters(actor, {f"{side.upper()}_EYELID": 0.5})
        assert 0.3 * opening < apart(half).max() < 0.7 * opening   # half way is half shut


def test_head_turn_moves_the_head_and_not_the_neck_base(ada):
    turned = fc.apply_parameters(ada, {"HEAD_TURN": 1.0})
    tip = ada.landmarks["nose_tip"]
    pivot = compiled_rig(ada).pivot
    assert angle_about(pivot, np.array([0, 1.0, 0]), ada.points[tip], turned[tip]) == \
        pytest.approx(ada.basic_parameters["TURN_MAX"], abs=1e-9)
    assert turned[tip, 0] > ada.points[tip, 0]            # towards the actor's left
    bottom = np.flatnonzero(ada.points[:, 1] < ada.points[:, 1].min() + 5)
    np.testing.assert_allclose(turned[bottom], ada.points[bottom])


def test_mouth_corner_moves_by_its_basic_parameter(ada, bruno):
    # the same parameter on two actors: each moves by its own maximum
    for actor in (ada, bruno):
        corner = actor.landmarks["mouth_left"]
        moved = fc.apply_parameters(actor, {"LEFT_RISORIUS": 1.0})
        shift = moved[corner] - actor.points[corner]
        assert np.linalg.norm(shift) == pytest.approx(actor.basic_parameters["RISORIUS_MAX"], rel=1e-9)
        assert shift[0] > 0                                    # outwards, to the actor's left
    assert ada.basic_parameters["RISORIUS_MAX"] != bruno.basic_parameters["RISORIUS_MAX"]


def test_every_procedure_moves_something_and_all_at_once_is_finite(ada):
    for name, (lo, hi) in fc.AMA_PROCEDURES.items():
        for value in (lo, hi):
            if value == 0:
                continue
            # closing the lips needs an open jaw (closed lips stay as they are)
            base = {"VERTICAL_JAW": 0.5} if name.startswith("CLOSE") else {}
            moved = fc.apply_parameters(ada, {**base, name: value})
            assert np.abs(moved - fc.apply_parameters(ada, base)).max() > 0.5, f"{name} = {value} moves nothing"
    everything = {name: hi for name, (lo, hi) in fc.AMA_PROCEDURES.items()}
    assert np.isfinite(fc.apply_parameters(ada, everything)).all()


def test_bad_values_raise_or_clamp(ada):
    with pytest.raises(fc.FaceError, match=r"VERTICAL_JAW must lie in \[0, 1\], got 1.5"):
        fc.apply_parameters(ada, {"VERTICAL_JAW": 1.5})
    with pytest.raises(fc.FaceError, match="unknown facial parameter 'JAW'"):
        fc.apply_parameters(ada, {"JAW": 0.5})
    with pytest.raises(fc.FaceError, match="must be a number"):
        fc.apply_parameters(ada, {"VERTICAL_JAW": "wide"})
    np.testing.assert_array_equal(fc.apply_parameters(ada, {"VERTICAL_JAW": 1.5}, clamp=True),
                                  fc.apply_parameters(ada, {"VERTICAL_JAW": 1.0}))


def test_validate_rig_reports_what_is_missing_and_says_it_in_words(ada, grid):
    assert fc.validate_rig(ada) == []
    problems = fc.validate_rig(ada.replace(regions={k: r for k, r in ada.regions.items() if k != "jaw"}))
    assert problems == [fc.RigProblem("region", "jaw", ("VERTICAL_JAW",),
                                      "region 'jaw' is missing: VERTICAL_JAW will do nothing")]
    assert str(problems[0]) == problems[0].message and problems[0].definable
    emptied = fc.validate_rig(ada.replace(regions={**ada.regions, "mouth": fc.Region([], ada.n_vertices)}))
    assert [(p.kind, p.name, p.procedures) for p in emptied] == [("region", "mouth", ("MOUTH_BEAK",))]
    bare = {(p.kind, p.name): p for p in fc.validate_rig(grid)}
    jaw = bare["landmark", "jaw_right"]
    assert "landmark 'jaw_right' is missing" in jaw.message and jaw.procedures and jaw.definable
    assert "basic parameter V_MAX" in bare["basic_parameter", "V_MAX"].message
    assert not bare["basic_parameter", "V_MAX"].definable


def test_automatic_rig_of_a_face_without_landmarks(ada):
    bare = fc.Actor(ada.points, ada.faces, ada.colors, name="imported")
    rigged = fc.auto_rig(bare)
    assert [p for p in fc.validate_rig(rigged) if p.kind != "basic_parameter"] == []
    # the estimated landmarks land near the generator's own (measured: eyes and mouth within
    # 12 mm, the chin 21 mm low, the hinges 32 mm off: the designer refines those)
    for name in ("mouth_left", "mouth_right", "upper_lip", "lower_lip", "left_eye_inner", "right_eye_outer",
                 "left_upper_eyelid", "right_lower_eyelid"):
        assert np.linalg.norm(rigged.points[rigged.landmarks[name]] - ada.points[ada.landmarks[name]]) < 12, name
    opened = fc.apply_parameters(rigged, {"VERTICAL_JAW": 1.0})
    chin = rigged.landmarks["chin"]
    assert opened[chin, 1] < ada.points[chin, 1] - 10


def test_a_parameter_given_as_a_shape_target(ada):
    delta = np.zeros_like(ada.points)
    jaw = ada.regions["jaw"]
    delta[jaw.indices, 1] = -4.0 * jaw.weights
    sculpted = ada.replace(targets={"VERTICAL_JAW": delta, "sneer": np.roll(delta, 3, axis=1)})
    np.testing.assert_allclose(fc.apply_parameters(sculpted, {"VERTICAL_JAW": 0.5}), ada.points + 0.5 * delta)
    assert fc.animation.parameter_ranges(sculpted)["sneer"] == (0.0, 1.0)
    np.testing.assert_allclose(fc.apply_parameters(sculpted, {"sneer": 1.0}), ada.points + np.roll(delta, 3, axis=1))
    with pytest.raises(fc.FaceError, match="target 'x' must have one displacement per vertex"):
        ada.replace(targets={"x": np.zeros((3, 3))})


def test_project_keeps_basic_parameters_targets_and_expressions(ada, tmp_path):
    delta = np.full(ada.points.shape, 0.25)
    actor = ada.with_basic_parameters(V_MAX=31.0).replace(targets={"puff": delta},
                                                           expressions={"grin": {"LEFT_ZYGOMATIC": 0.9}})
    path = fc.save_project(fc.Project([actor]), tmp_path / "rigged.hfp")
    back = fc.load_project(path).actors[actor.name]
    assert back.basic_parameters["V_MAX"] == 31.0
    np.testing.assert_array_equal(back.targets["puff"], delta)
    assert dict(back.expressions["grin"]) == {"LEFT_ZYGOMATIC": 0.9}
    assert fc.files.project.actors_equal(back, actor)


@pytest.mark.slow
def test_ict_face_procedures_move_the_areas_of_its_real_shapes():
    """The ICT FaceKit face, rigged automatically: each procedure's displacement magnitudes per
    vertex correlate with the face's own ARKit-style shape (measured: jaw 0.87, blink 0.65,
    smile 0.94, brow 0.70, pucker 0.94)."""
    folder = shared_face("ict-facekit")
    neutral = fc.load_actor(folder / "generic_neutral_mesh.obj")
    rigged = fc.auto_rig(neutral)
    assert [p for p in fc.validate_rig(rigged) if p.kind != "basic_parameter"] == []
    face = np.arange(9409)   # the face area of the model (its README)
    cases = {"jawOpen": ({"VERTICAL_JAW": 0.8}, 0.8), "eyeBlink_L": ({"LEFT_EYELID": 1.0}, 0.55),
             "eyeBlink_R": ({"RIGHT_EYELID": 1.0}, 0.55), "mouthSmile_L": ({"LEFT_ZYGOMATIC": 1.0}, 0.85),
             "mouthSmile_R": ({"RIGHT_ZYGOMATIC": 1.0}, 0.85), "browInnerUp_L": ({"MOVE_LEFT_EYEBROW": 1.0}, 0.6),
             "mouthPucker": ({"MOUTH_BEAK": 1.0}, 0.85)}
    for shape, (values, least) in cases.items():
        real = np.linalg.norm(fc.load_actor(folder / f"{shape}.obj").points - neutral.points, axis=1)[face]
        ours = np.linalg.norm(fc.apply_parameters(rigged, values) - neutral.points, axis=1)[face]
        assert np.corrcoef(real, ours)[0, 1] > least, shape
    # the real shapes as target-defined parameters: exactly the production rig
    target = fc.load_actor(folder / "jawOpen.obj")
    with_target = rigged.replace(targets={"jawOpen": target.points - neutral.points})
    np.testing.assert_allclose(fc.apply_parameters(with_target, {"jawOpen": 1.0}), target.points, atol=1e-12)
