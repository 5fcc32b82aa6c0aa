"""An actor's baked light (``Actor.shading``) is kept apart from its paint (``colors``): what
shows the face multiplies them (``shown_colors``), what reads the paint does not."""
import numpy as np
import pytest
import trimesh

import facecore as fc


@pytest.fixture(scope="module")
def lit_pair():
    """Two actors on one sphere's mesh, painted alike, with different baked light."""
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=50.0)
    n = len(sphere.vertices)
    colors = np.tile([0.8, 0.6, 0.5], (n, 1))
    dark = np.where(sphere.vertices[:, 2] > 0, 0.25, 1.0)       # the front half in shadow
    a = fc.Actor(sphere.vertices, sphere.faces, colors, name="a", shading=dark)
    b = fc.Actor(sphere.vertices * 1.1, sphere.faces, colors, name="b")
    return a, b, dark


def test_shown_colours_are_the_paint_under_its_light(lit_pair):
    a, b, dark = lit_pair
    np.testing.assert_allclose(a.shown_colors, a.colors * dark[:, None])
    assert b.shading is None and b.shown_colors is b.colors
    assert not a.shown_colors.flags.writeable and not a.shading.flags.writeable
    # edits keep the light with the mesh; a subset keeps its rows
    moved = a.with_points(a.points * 2)
    assert moved.shading is a.shading
    part, rows = a.subset(fc.Region(np.arange(20), a.n_vertices))
    np.testing.assert_array_equal(part.shading, dark[rows])
    with pytest.raises(fc.FaceError, match="shading must have one value per vertex"):
        a.replace(shading=np.ones(3))
    with pytest.raises(fc.FaceError, match=r"shading must be finite values in \[0, 1\]"):
        a.replace(shading=np.full(a.n_vertices, 1.5))


def test_projects_keep_the_light_and_exports_show_it(lit_pair, tmp_path):
    a, b, dark = lit_pair
    back = fc.load_project(fc.save_project(fc.Project([a, b]), tmp_path / "lit.hfp"))
    assert back.actors["b"].shading is None
    np.testing.assert_array_equal(back.actors["a"].shading, dark)
    assert back == fc.Project([a, b]) and back != fc.Project([a.replace(shading=None), b])
    # other tools have no separate light: a mesh file holds the colours as shown
    obj = fc.load_actor(fc.save_actor(a, tmp_path / "lit.ply"))
    np.testing.assert_allclose(obj.colors, a.shown_colors, atol=1 / 255)


def test_a_morph_blends_the_light_as_the_colours(lit_pair):
    a, b, dark = lit_pair
    morph = fc.Morph(a, b)
    assert morph.correspondence.identity
    assert morph.at(0.0).shading is a.shading
    np.testing.assert_allclose(morph.at(1.0).shading, 1.0)              # b is unlit
    np.testing.assert_allclose(morph.at(0.5).shading, 0.5 * (dark + 1.0))
    np.testing.assert_allclose(morph.at(0.5).colors, a.colors)          # the paint, alike, stays
