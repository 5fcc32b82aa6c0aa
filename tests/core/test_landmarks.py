"""Face detection on real meshes: the 468 MediaPipe landmarks, the frame, the unit, the head.

Known answers: ICT FaceKit's own 68 Multi-PIE landmark vertices, MediaPipe's canonical face
(vertex i is landmark i), rotations and unit changes made here and undone by normalize_face.
"""
from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

import facecore as fc
from facecore.face import detect_unit, head_region, normalize_face
from facecore.face.raster import Camera, rasterize
from facecore.transforms import rotation_matrix
from tests.facehelpers import shared_face

ICT = "ict-facekit/generic_neutral_mesh.obj"
CANONICAL = "mediapipe-face-geometry/canonical_face_model.obj"
# Multi-PIE (0-based): outer and inner eye corners, mouth corners, nose tip
KEY_68 = {"right_eye_outer": 36, "right_eye_inner": 39, "left_eye_inner": 42, "left_eye_outer": 45,
          "mouth_right": 48, "mouth_left": 54, "nose_tip": 30}


@pytest.fixture(scope="module")
def ict():
    return fc.load_actor(shared_face(ICT))


@pytest.fixture(scope="module")
def ict_68(ict):
    indices = json.loads(shared_face("ict-facekit/vertex_indices.json").read_text())["idx_to_landmark_verts"]
    return ict.points[indices]


def _errors_68(actor, reference):
    found = fc.detect_landmarks(actor)
    interocular = np.linalg.norm(reference[36] - reference[45])
    return np.linalg.norm(found.multipie_68() - reference, axis=1) / interocular


@pytest.mark.slow
def test_ict_eye_mouth_corners_and_nose_tip_within_8_percent(ict, ict_68):
    errors = _errors_68(ict, ict_68)
    for name, k in KEY_68.items():
        assert errors[k] <= 0.08, f"{name}: {errors[k]:.3f} of the interocular distance"


@pytest.mark.slow
def test_ict_inner_face_points_within_5_percent(ict, ict_68):
    # brows, nose, eyes and lips (Multi-PIE 17-67) carry the rig and the morph's bands
    assert _errors_68(ict, ict_68)[17:].mean() <= 0.05


# The jaw (Multi-PIE 0-16) is the hardest part: 8.9 % of the interocular from ICT's jaw vertices
# (the inner face 3.5 %). The table's jaw points are face-oval points, which the model sees on the
# face's outline, where the rays graze: where the model's depth (the canonical face's) would put
# them behind the occluding contour nearest their ray, hidden, they go onto that contour
# (facecore.face.detect._onto_contour). The model's depth put the jaw's sides 9-13 % behind ICT's
# (jaw 10.5 %, mean 5.26 % before; identities 000-002 5.05 / 5.39 / 5.47 -> 4.82 / 5.10 / 5.28 %;
# the canonical face 4.54 -> 4.61 %, whose own depth had put its lost oval points exactly on their
# vertices). What is left is mostly height: on the
# jaw's sides the model's points lie 6-15 % lower along the outline than ICT's (the
# correspondence: on MediaPipe's canonical face the table's jaw is lower too, the test below).
# Tried and not kept (mean of the 68 on the neutral and identities 000-002):
# - PeizhiYan's mediapipe2dlib table: 5.69 / 5.35 / 5.97 / 5.92 %; ROS4HRI's jaw: mean 5.8 %;
# - every oval point on the surface nearest its ray's front hit, without the model's depth:
#   5.64 / 6.00 / 5.77 / 5.82 %; the contour searched in a 10 % reach (not 3 %): 5.01 / 5.06 /
#   5.21 / 5.16 %; the near side averaged over the reach: 5.36 / 5.61 / 5.44 / 5.53 %; the
#   contour taken even where the model's point would not be hidden: 4.85 / 4.85 / 5.17 / 5.31 %;
# - the model's depth pinned locally (by the residuals of the 8 nearest trusted hits):
#   5.11 / 4.94 / 5.45 / 5.62 %;
# - a second Face Mesh view turned 25 or 45 degrees about the face's up axis for the oval's side
#   towards it (its ray's hit, or the point nearest both rays): 5.9-6.6 % (the model puts the
#   jaw's sides further back still when it sees them);
# - Face Mesh on each crop and its mirror image, averaged: neutral 5.57, identity000 5.55 %.
@pytest.mark.slow
def test_ict_mean_68_error_within_5_percent(ict, ict_68):
    assert _errors_68(ict, ict_68).mean() <= 0.05                       # 4.87 %


def test_the_jaw_gap_lies_in_the_correspondence_not_the_detection(ict_68):
    # no detection: MediaPipe's canonical face through the 68 table against ICT's own 68, each in
    # the frame of its outer eye corners; the inner face agrees, the jaw's sides lie deeper and the
    # jaw lower
    from facecore.face.fit import canonical_points
    from facecore.face.mediapipe import MULTIPIE_PAIRS

    c = canonical_points()
    canonical_68 = 0.5 * (c[MULTIPIE_PAIRS[:, 0]] + c[MULTIPIE_PAIRS[:, 1]])

    def framed(p):
        eyes = 0.5 * (p[36] + p[45])
        return (p - eyes) / np.linalg.norm(p[45] - p[36])

    gap = framed(canonical_68) - framed(ict_68)
    assert np.linalg.norm(gap[17:], axis=1).mean() < 0.06                # 4.8 %
    assert np.linalg.norm(gap[:17], axis=1).mean() > 0.12                # 14 %: more than detection's 8.9 %
    assert (gap[[2, 3, 4, 12, 13, 14], 2] < -0.12).all()                  # 13-15 % behind ICT's jaw
    assert (gap[2:15, 1] < -0.06).all()                                   # 7-17 % below it


@pytest.mark.slow
def test_canonical_face_landmark_i_is_vertex_i():
    face = fc.load_actor(shared_face(CANONICAL))
    found = fc.detect_landmarks(face)
    interocular = np.linalg.norm(face.points[33] - face.points[263])
    errors = np.linalg.norm(found.points - face.points, axis=1) / interocular
    assert errors.mean() <= 0.05
    assert found.view == "+Z" and found.presence > 0.9
    # each point lies on its triangle: barycentric corners give the point back
    corners = face.points[face.faces[found.triangles]]
    assert np.allclose(np.einsum("nj,njd->nd", found.barycentric, corners), found.points)
    assert np.allclose(found.barycentric.sum(axis=1), 1.0) and (found.barycentric >= 0).all()
    nearest = np.linalg.norm(face.points[found.vertices] - found.points, axis=1)
    assert (nearest <= np.linalg.norm(corners - found.points[:, None], axis=2).min(axis=1) + 1e-12).all()


@pytest.mark.slow
def test_groups_and_rig_names_land_on_the_right_features(ict):
    found = fc.detect_landmarks(ict)
    p = found.points
    # the person's right is -X; lids above and below the eye; inner lips between the outer ones
    assert p[33, 0] < p[133, 0] < 0 < p[362, 0] < p[263, 0]
    assert (found.group("right_upper_lid")[1:-1, 1] > found.group("right_lower_lid")[1:-1, 1]).all()
    assert found.group("outer_upper_lip")[5, 1] > found.group("inner_upper_lip")[5, 1] >= \
        found.group("inner_lower_lip")[5, 1] > found.group("outer_lower_lip")[5, 1]
    assert p[4, 2] == p[:, 2].max() or p[4, 2] > np.percentile(p[:, 2], 99)  # the nose tip is in front
    marks = found.rig_landmarks(ict)
    assert set(fc.RIG_LANDMARKS) <= set(marks)
    assert ict.points[marks["chin"], 1] < ict.points[marks["lower_lip"], 1] < ict.points[marks["upper_lip"], 1]
    # the irises lie between their eye's corners
    assert p[33, 0] < found.iris[0, 0] < p[133, 0] and p[362, 0] < found.iris[1, 0] < p[263, 0]


@pytest.mark.slow
@pytest.mark.parametrize("rotation", [(90, 0, 0), (0, 90, 0), (0, 0, 90), (0, 180, 0)],
                         ids=["90x", "90y", "90z", "180y"])
def test_a_turned_face_comes_back_to_the_frame_within_3_degrees(ict, rotation):
    _, straight = normalize_face(ict, snap_degrees=0)
    turn = rotation_matrix(np.radians(rotation))
    _, back = normalize_face(ict.with_points(ict.points @ turn.T), snap_degrees=0)
    # the turned face's similarity undoes the turn: back.R @ turn == straight.R
    difference = back.rotation @ turn @ straight.rotation.T
    angle = np.degrees(np.arccos(np.clip((np.trace(difference) - 1) / 2, -1, 1)))
    assert angle <= 3.0
    assert back.unit == "cm"


@pytest.mark.slow
@pytest.mark.parametrize(("factor", "unit"), [(10.0, "mm"), (0.01, "m"), (1 / 2.54, "inch")])
def test_the_unit_is_found_from_the_eyes(ict, factor, unit):
    moved, similarity = normalize_face(ict.with_points(ict.points * factor))
    assert similarity.unit == unit
    assert similarity.scale == pytest.approx(fc.face.UNITS[unit])
    # the person keeps their size: ICT's eyes are 9.2 cm apart, in millimetres now
    found = fc.detect_landmarks(moved)
    assert found.interocular() == pytest.approx(10.0 * fc.detect_landmarks(ict).interocular(), rel=1e-6)


def test_a_file_without_a_human_unit_is_scaled_to_an_average_face(caplog):
    # Lee Perry-Smith's eyes are 1.69 units apart: dm would make a 1.9x life-size head
    assert detect_unit(1.69) == ("scaled", pytest.approx(90.0 / 1.69))
    assert "scaled to an average face" in caplog.text
    lee = fc.load_actor(shared_face("lee-perry-smith-head/LeePerrySmith.glb"))
    moved, similarity = normalize_face(lee)
    assert similarity.unit == "scaled" and "scaled to an average face" in similarity.describe()
    assert fc.detect_landmarks(moved).interocular() == pytest.approx(90.0, rel=1e-6)
    assert "scaled to an average face" in moved.history[-1].label


def test_detect_unit_picks_the_nearest_human_size():
    assert detect_unit(92.0) == ("mm", 1.0)
    assert detect_unit(9.2) == ("cm", 10.0)
    assert detect_unit(0.88) == ("dm", 100.0)  # MakeHuman
    assert detect_unit(0.092) == ("m", 1000.0)
    assert detect_unit(3.6) == ("inch", 25.4)
    with pytest.raises(fc.FaceError):
        detect_unit(0.0)


@pytest.mark.slow
def test_normalize_is_one_undoable_replayable_step(ict):
    moved, similarity = normalize_face(ict)
    assert similarity.describe() == "face found looking +Z; unit: cm -> mm; not turned"
    assert len(moved.history) == 1 and moved.history[0].transform == "similarity"
    assert np.allclose(moved.points, similarity.apply(ict.points))
    assert np.allclose(fc.replay(moved, 0).points, ict.points)      # undo
    assert np.allclose(fc.replay(moved).points, moved.points)        # redo
    assert np.allclose(similarity.inverse().apply(moved.points), ict.points)
    found = fc.detect_landmarks(moved)
    eyes = found.points[[33, 133, 263, 362]]
    assert abs(eyes[:, 1].mean()) < 1e-9                               # eye level at y = 0
    assert abs(found.points[4, 0]) < 3.0                               # the nose tip near x = 0 (mm)
    assert moved.landmarks["nose_tip"] == found.vertices[4]
    # the project file keeps the step
    project = fc.Project([moved])
    assert project.actors[moved.name].history[0].params["scale"] == 10.0


@pytest.mark.slow
@pytest.mark.parametrize("shape", ["sphere", "cube"])
def test_no_face_found_on_a_shape_without_one(shape):
    mesh = trimesh.creation.icosphere(4) if shape == "sphere" else trimesh.creation.box(extents=(1, 1, 1))
    if shape == "cube":
        mesh = mesh.subdivide().subdivide().subdivide()  # enough vertices to be a candidate at all
    actor = fc.Actor(np.asarray(mesh.vertices), np.asarray(mesh.faces), name=shape)
    with pytest.raises(fc.FaceError, match="no face found"):
        fc.detect_landmarks(actor)


def test_a_flat_or_tiny_mesh_is_refused_at_once():
    plane = trimesh.creation.box(extents=(1, 1, 0.001)).subdivide().subdivide().subdivide()
    with pytest.raises(fc.FaceError, match="no face found"):
        fc.detect_landmarks(fc.Actor(np.asarray(plane.vertices), np.asarray(plane.faces)))


@pytest.mark.slow
def test_lee_perry_smith_detects_and_normalizes():
    lee = fc.load_actor(shared_face("lee-perry-smith-head/LeePerrySmith.glb"))
    found = fc.detect_landmarks(lee)
    assert found.presence > 0.9 and found.on_face.sum() > 350
    marks = found.rig_landmarks(lee)
    p = lee.points
    assert p[marks["right_eye_outer"], 0] < p[marks["nose_tip"], 0] < p[marks["left_eye_outer"], 0]
    assert p[marks["chin"], 1] < p[marks["mouth_left"], 1] < p[marks["nose_tip"], 1] < p[marks["left_eye_outer"], 1]


@pytest.mark.slow
def test_makehuman_body_head_region_and_subset():
    body = fc.load_actor(shared_face("makehuman-hm08/base.obj"))
    region = head_region(body)
    head, vertices = body.subset(region)
    assert 3000 < head.n_vertices < 8000 and np.array_equal(vertices, region.indices)
    assert np.array_equal(head.points, body.points[vertices])
    lo, hi = body.bounds()
    # the head is the top of the body: its lowest vertex is above the chest
    assert body.points[vertices, 1].min() > lo[1] + 0.75 * (hi[1] - lo[1])
    found = fc.detect_landmarks(head)
    assert found.presence > 0.9
    moved, similarity = normalize_face(head)
    assert similarity.unit == "dm"
    assert 80 < fc.detect_landmarks(moved).interocular() < 100


def test_subset_keeps_colours_landmarks_and_regions():
    ada = fc.builtin_actor("ada")
    region = fc.select_box(ada, -200, 200, -40, 200, -200, 200)
    part, vertices = ada.subset(region)
    assert np.array_equal(part.colors, ada.colors[vertices])
    for name, index in part.landmarks.items():
        assert vertices[index] == ada.landmarks[name]
    assert "chin" not in part.landmarks  # the chin lies below the box
    for name, r in part.regions.items():
        assert set(vertices[r.indices]) == set(ada.regions[name].indices) & set(vertices)
    assert (vertices[part.faces] == ada.faces[np.isin(ada.faces, vertices).all(axis=1)]).all()


def test_rasteriser_knows_what_each_pixel_sees():
    # two squares, the nearer one half over the other: the z-buffer and the layers say so
    points = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0],
                       [0, -1, 1], [2, -1, 1], [2, 1, 1], [0, 1, 1]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    camera = Camera(np.eye(3), np.zeros(3), 2.0, 64)
    raster = rasterize(points, faces, camera)
    row = 32
    # 16 pixels a unit: the back square covers columns 16-47, the front one 32-63
    assert (raster.triangle[row, :16] == -1).all()
    assert ((raster.triangle[row, 17:31] >= 0) & (raster.triangle[row, 17:31] < 2)).all()  # back square
    assert (raster.triangle[row, 33:63] >= 2).all()                                           # front square
    assert np.allclose(raster.depth[row, 33:63], 1.0) and np.allclose(raster.depth[row, 17:31], 0.0)
    flat = row * 64 + 40
    assert list(raster.layer_depth[raster.layer_start[flat]:raster.layer_start[flat + 1]]) == [1.0, 0.0]
    assert raster.image[row, 40].max() > 0 and raster.image[row, 5].max() == 0
    single = rasterize(points, faces, camera, layers=False)  # the z-buffer alone sees the same
    assert np.array_equal(single.triangle, raster.triangle) and np.array_equal(single.depth, raster.depth)


def test_a_grazing_ray_goes_onto_the_nearest_occluding_contour():
    # the two squares again: the front one (depth 1, columns 32-63) occludes the back one (depth 0,
    # columns 16-47) along column 32; the back one's left side is an outline on the background
    from facecore.face.detect import _occluding_edges, _onto_contour

    points = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0],
                       [0, -1, 1], [2, -1, 1], [2, 1, 1], [0, 1, 1]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    raster = rasterize(points, faces, Camera(np.eye(3), np.zeros(3), 2.0, 64))
    edges = _occluding_edges(raster, 0.5, raster.triangle >= 0)
    row = 32
    assert edges[row, 32] and edges[row, 16] and not edges[row, 31] and not edges[row, 40]

    def onto(u, own, radius):
        at, found = _onto_contour(raster, edges, np.array([[u, row + 0.5]]), np.array([own]), radius, 0.5)
        return (at[0, 0] if found[0] else None)

    assert onto(29.5, 0.0, 4) == 32.5       # a ray just past the front square's edge: onto that edge
    assert onto(29.5, 0.0, 2) is None       # no contour within reach
    assert onto(19.5, 0.0, 14) == 16.5      # the nearest: the back square's own outline
    assert onto(19.5, 1.0, 14) == 32.5      # ... unless it lies behind the ray's hit: the front edge
    assert onto(5.5, -np.inf, 12) == 16.5   # a ray that misses: the outline nearest it


def test_legacy_vtk_and_vtp_keep_the_numbering(tmp_path):
    pv = pytest.importorskip("pyvista")
    fran = fc.load_actor(shared_face("vtk-fran-face/fran_cut.vtk"))
    reference = pv.read(shared_face("vtk-fran-face/fran_cut.vtk"))
    assert fran.n_vertices == 2205 and len(fran.faces) == 4224
    assert np.allclose(fran.points, reference.points)
    assert np.array_equal(fran.faces, reference.faces.reshape(-1, 4)[:, 1:])
    mesh = pv.Sphere(theta_resolution=10, phi_resolution=7)
    colours = (np.random.default_rng(3).random((mesh.n_points, 3)) * 255).astype(np.uint8)
    mesh.point_data["colors"] = colours
    expected = mesh.triangulate().faces.reshape(-1, 4)[:, 1:]
    for name, binary in (("a.vtk", False), ("b.vtk", True), ("c.vtp", False), ("d.vtp", True)):
        mesh.save(tmp_path / name, binary=binary)
        actor = fc.load_actor(tmp_path / name)
        assert np.allclose(actor.points, mesh.points, atol=1e-6), name
        assert np.array_equal(actor.faces, expected), name
        assert np.allclose(actor.colors * 255, colours, atol=0.01), name
    (tmp_path / "bad.vtk").write_text("# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 1\n")
    with pytest.raises(fc.FaceError, match="bad.vtk"):
        fc.load_actor(tmp_path / "bad.vtk")


@pytest.mark.slow
def test_fran_loads_normalized_in_millimetres():
    fran = fc.load_actor(shared_face("vtk-fran-face/fran_cut.vtk"), normalize=True)
    assert fran.history[0].transform == "similarity" and fran.history[0].params["scale"] == 1000.0
    found = fc.detect_landmarks(fran)
    assert 75 < found.interocular() < 100                                 # a person, in mm
    assert found.points[263, 0] > found.points[33, 0] and found.points[10, 1] > found.points[152, 1]
    assert found.points[4, 2] > found.points[[33, 263], 2].max()          # looking towards +Z


@pytest.mark.slow
def test_cli_landmarks_and_normalize(tmp_path, capsys):
    from facecore.cli import main

    source = str(shared_face(CANONICAL))
    assert main(["landmarks", source, "--json", str(tmp_path / "m.json"), "--picture", str(tmp_path / "m.png")]) == 0
    record = json.loads((tmp_path / "m.json").read_text())
    assert len(record["points"]) == 468 and len(record["multipie_68"]) == 68
    assert record["groups"]["mouth_corners"] == [61, 291] and "nose_tip" in record["landmarks"]
    assert (tmp_path / "m.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["normalize", source, "-o", str(tmp_path / "n.hfp")]) == 0
    assert "unit: cm -> mm" in capsys.readouterr().out
    moved = next(iter(fc.load_project(tmp_path / "n.hfp").actors.values()))
    assert moved.history[0].transform == "similarity"
    assert main(["landmarks", str(tmp_path / "missing.obj")]) == 2


@pytest.mark.slow
def test_a_landmark_moved_by_hand_lands_on_the_surface():
    face = fc.load_actor(shared_face(CANONICAL))
    found = fc.detect_landmarks(face)
    corrected = found.moved(face, [4], [0], [(0.2, 0.3, 0.5)])
    assert np.allclose(corrected.points[4], (0.2, 0.3, 0.5) @ face.points[face.faces[0]])
    assert corrected.triangles[4] == 0 and corrected.vertices[4] in face.faces[0] and corrected.on_face[4]
    untouched = np.arange(468) != 4
    assert np.array_equal(corrected.points[untouched], found.points[untouched])
    assert np.array_equal(found.triangles, fc.detect_landmarks(face).triangles)  # the detection is unchanged
    with pytest.raises(fc.FaceError):
        found.moved(face, [4], [0], [(0.5, 0.5, 0.5)])


def _front_normals_z(actor, found):
    corners = actor.points[actor.faces[found.triangles[found.on_face]]]
    return np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])[:, 2]


def test_a_scan_wound_inside_out_comes_into_the_frame_wound_outwards():
    # VTK's fran is wound inwards: in the frame its face's normals pointed into the head (the
    # editor drew the face as the dark inside of a cavity; the morph matched almost none of it)
    fran = fc.load_actor(shared_face("vtk-fran-face/fran_cut.vtk"))
    moved, similarity = normalize_face(fran)
    assert similarity.unit == "m"
    found = fc.detect_landmarks(moved)            # the landmarks placed by normalize_face
    assert (_front_normals_z(moved, found) > 0).mean() > 0.9
    np.testing.assert_array_equal(np.sort(moved.faces, axis=1), np.sort(fran.faces, axis=1))   # same triangles
    corners = moved.points[moved.faces[found.triangles]]
    np.testing.assert_allclose(np.einsum("kc,kcd->kd", found.barycentric, corners), found.points, atol=1e-6)
    assert np.allclose(fc.replay(moved, 0).points, fran.points)   # still one undoable step
