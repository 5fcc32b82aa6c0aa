"""Materials on import: MTL diffuse colours and texture colours at each vertex's UV."""
import numpy as np
import pytest
from facehelpers import shared_face
from PIL import Image

import facecore as fc
from facecore.files import mtl

QUADS = ("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
         "vt 0.25 0.25\nvt 0.75 0.25\nvt 0.75 0.75\nvt 0.25 0.75\n")


def test_mtl_diffuse_colours_per_material_and_mean_on_the_border(tmp_path):
    (tmp_path / "look.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n# unused\nnewmtl grey\nKd 0.5\n")
    (tmp_path / "two.obj").write_text("mtllib look.mtl\n" + QUADS + "usemtl blue\nf 2 5 6 3\nusemtl red\nf 1 2 3 4\n")
    actor = fc.load_actor(tmp_path / "two.obj", materials=True)
    np.testing.assert_allclose(actor.colors[[0, 3]], [[1, 0, 0]] * 2)
    np.testing.assert_allclose(actor.colors[[4, 5]], [[0, 0, 1]] * 2)
    # file vertex 2 is a corner of both blue triangles (2,5,6)(2,6,3) and of one red one (1,2,3)
    np.testing.assert_allclose(actor.colors[1], [1 / 3, 0, 2 / 3])
    extras = mtl.read_obj_materials((tmp_path / "two.obj").read_bytes())
    assert extras.names == ("blue", "red")
    np.testing.assert_array_equal(extras.face_material, [0, 0, 1, 1])


def test_texture_colour_at_each_corners_uv_times_kd(tmp_path):
    # a 2 x 2 texture: top row red, green; bottom row blue, white (v = 0 is the bottom)
    pixels = np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]], np.uint8)
    Image.fromarray(pixels).save(tmp_path / "skin.png")
    (tmp_path / "t.mtl").write_text("newmtl skin\nKd 1 1 0.5\nmap_Kd -s 1 1 1 skin.png\n")
    (tmp_path / "t.obj").write_text("mtllib t.mtl\n" + QUADS + "usemtl skin\nf 1/1 2/2 3/3 4/4\n")
    actor = fc.load_actor(tmp_path / "t.obj", materials=True)
    # uv (0.25, 0.25) is the centre of the bottom-left pixel (blue), (0.75, 0.75) the top-right (green)
    np.testing.assert_allclose(actor.colors[[0, 1, 2, 3]], [[0, 0, 0.5], [1, 1, 0.5], [0, 1, 0], [1, 0, 0]])
    np.testing.assert_allclose(actor.colors[4], fc.actor.DEFAULT_SKIN)  # on no triangle


def test_missing_library_keeps_the_default_and_vertex_colours_win(tmp_path):
    (tmp_path / "a.obj").write_text("mtllib gone.mtl\nusemtl x\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    np.testing.assert_allclose(fc.load_actor(tmp_path / "a.obj", materials=True).colors, [fc.actor.DEFAULT_SKIN] * 3)
    (tmp_path / "c.mtl").write_text("newmtl x\nKd 0 0 1\n")
    (tmp_path / "b.obj").write_text("mtllib c.mtl\nusemtl x\nv 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\nf 1 2 3\n")
    np.testing.assert_allclose(fc.load_actor(tmp_path / "b.obj", materials=True).colors, [[1, 0, 0]] * 3)


@pytest.fixture(scope="module")
def ict():
    path = shared_face("ict-facekit/generic_neutral_mesh.obj")
    return fc.load_actor(path, materials=True), mtl.read_obj_materials(path.read_bytes())


# Kd of ICTFaceModelMaterial.mtl
ICT_KD = {"M_IrisLeft": (0.2, 0.2, 0.2), "M_GumsTongue": (0.3, 0.03, 0.06), "M_EyeLashes": (0, 0, 0),
          "M_Teeth": (0.8, 0.8, 0.8), "M_ScleraRight": (0.6, 0.6, 0.6), "M_Face": (0.6, 0.6, 0.6)}


def test_ict_comes_in_with_its_materials_not_all_skin(ict, tmp_path):
    actor, extras = ict
    assert len(extras.names) == 12
    for name, kd in ICT_KD.items():
        tri = extras.face_material == extras.names.index(name)
        others = np.unique(actor.faces[~tri])
        only = np.setdiff1d(np.unique(actor.faces[tri]), others)  # vertices of this material alone
        assert len(only) > 50, name
        np.testing.assert_allclose(actor.colors[only], np.tile(kd, (len(only), 1)), atol=1e-12, err_msg=name)
    # without materials=True, the model's loads keep the plain skin the face detection expects
    plain = fc.load_actor(shared_face("ict-facekit/generic_neutral_mesh.obj"))
    np.testing.assert_allclose(plain.colors, np.tile(fc.actor.DEFAULT_SKIN, (plain.n_vertices, 1)))
    for suffix in (".obj", ".ply"):  # export keeps them (PLY at 8 bits)
        again = fc.load_actor(fc.save_actor(actor, tmp_path / f"ict{suffix}"), materials=True)
        np.testing.assert_allclose(again.colors, actor.colors, atol=0.5 / 255 if suffix == ".ply" else 0)
