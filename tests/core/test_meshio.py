import numpy as np
import pytest
from facehelpers import grid_actor, shared_face

import facecore as fc


@pytest.mark.parametrize("relative, vertices", [
    ("ict-facekit/generic_neutral_mesh.obj", 26719),
    ("ict-facekit/jawOpen.obj", 26719),
    ("makehuman-hm08/base.obj", 19158),
    ("mediapipe-face-geometry/canonical_face_model.obj", 468),
    ("mediapipe-face-geometry/face_model_with_iris.obj", 478),
    ("lee-perry-smith-head/LeePerrySmith.glb", 9279),
])
def test_real_faces_load_with_the_files_vertex_count(relative, vertices):
    actor = fc.load_actor(shared_face(relative))
    assert actor.n_vertices == vertices
    assert len(actor.faces) > 0
    assert np.isfinite(actor.points).all()


def test_obj_keeps_file_order_and_fans_quads(tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\nf 2 5 3\n")
    actor = fc.load_actor(path)
    np.testing.assert_array_equal(actor.points[3], [0, 1, 0])
    np.testing.assert_array_equal(actor.faces, [[0, 1, 2], [0, 2, 3], [1, 4, 2]])


def test_ict_expression_shares_topology_with_neutral():
    neutral = fc.load_actor(shared_face("ict-facekit/generic_neutral_mesh.obj"))
    jaw = fc.load_actor(shared_face("ict-facekit/jawOpen.obj"))
    np.testing.assert_array_equal(neutral.faces, jaw.faces)
    moved = np.linalg.norm(jaw.points - neutral.points, axis=1)
    assert 0.0 < moved.max() < 10.0


@pytest.mark.parametrize("suffix", [".obj", ".ply"])
def test_save_load_round_trip_is_exact(tmp_path, ada, suffix):
    path = fc.save_actor(ada, tmp_path / f"ada{suffix}")
    back = fc.load_actor(path)
    np.testing.assert_array_equal(back.points, ada.points)
    np.testing.assert_array_equal(back.faces, ada.faces)
    np.testing.assert_allclose(back.colors, ada.colors, atol=1 / 255 if suffix == ".ply" else 0)


def test_glb_round_trip(tmp_path, ada):
    back = fc.load_actor(fc.save_actor(ada, tmp_path / "ada.glb"))
    assert back.n_vertices == ada.n_vertices
    np.testing.assert_allclose(back.points, ada.points, atol=1e-4)  # glTF stores float32
    np.testing.assert_allclose(back.colors, ada.colors, atol=1 / 255)


@pytest.mark.parametrize("text, message", [
    ("", "no vertices"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "references vertex 8"),
    ("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "non-finite"),
    ("v 0 0 zero\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "bad vertex line"),
    ("v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "coordinates"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "at least 3"),
])
def test_bad_obj_raises_face_error(tmp_path, text, message):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(fc.FaceError, match=message):
        fc.load_actor(path)


@pytest.mark.parametrize("name, data", [("bad.ply", b"ply\nformat nonsense\n"), ("bad.glb", b"glTF\x00\x01"),
                                        ("bad.stl", b"\x00" * 10), ("bad.off", b"OFF\n3 1\n")])
def test_garbage_files_raise_face_error(tmp_path, name, data):
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(fc.FaceError, match=name):
        fc.load_actor(path)


def test_missing_and_unknown_files(tmp_path):
    with pytest.raises(fc.FaceError, match="No such file"):
        fc.load_actor(tmp_path / "nothing.obj")
    with pytest.raises(fc.FaceError, match="unknown mesh format"):
        fc.load_actor(tmp_path / "face.xyz")
    with pytest.raises(fc.FaceError, match="unknown mesh format"):
        fc.save_actor(grid_actor(), tmp_path / "face.stl")


def test_stl_corners_are_merged(tmp_path, grid):
    import trimesh

    path = tmp_path / "grid.stl"
    trimesh.Trimesh(grid.points, grid.faces, process=False).export(path)
    assert fc.load_actor(path).n_vertices == grid.n_vertices


def test_ply_vertex_colours_are_read(tmp_path, grid):
    colors = np.zeros((grid.n_vertices, 3))
    colors[:, 0] = 1.0
    actor = grid.replace(colors=colors)
    back = fc.load_actor(fc.save_actor(actor, tmp_path / "red.ply"))
    np.testing.assert_allclose(back.colors, colors)


def test_actor_is_immutable_and_copies_its_input(grid):
    points = grid.points.copy()
    actor = fc.Actor(points, grid.faces)
    points[0] = 99.0
    assert actor.points[0, 0] == 0.0
    with pytest.raises(ValueError):
        actor.points[0, 0] = 5.0
    with pytest.raises(AttributeError):
        actor.name = "x"


@pytest.mark.parametrize("points, faces, message", [
    (np.zeros((0, 3)), np.zeros((0, 3), int), "empty"),
    (np.zeros((3, 2)), [[0, 1, 2]], "shape"),
    ([[0, 0, 0], [1, 0, 0], [0, np.inf, 0]], [[0, 1, 2]], "non-finite"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]], "references vertex 3"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, -1]], "references vertex -1"),
])
def test_actor_rejects_bad_arrays(points, faces, message):
    with pytest.raises(fc.FaceError, match=message):
        fc.Actor(points, faces)


def test_with_points_keeps_topology(grid):
    moved = grid.with_points(grid.points + 1.0)
    assert moved.faces is grid.faces
    np.testing.assert_array_equal(moved.points, grid.points + 1.0)
    with pytest.raises(fc.FaceError, match="shape"):
        grid.with_points(grid.points[:-1])
