"""Shown colours that follow the pose (facecore.pose_colors): the mouth's inside lit through the
lips' opening, the lashes over a shut eye fading into the lid. Measured on pictures drawn by
the numpy rasteriser (facecore.face.raster: the vertex colours under a light at the camera)."""
import numpy as np
import pytest

import facecore as fc
from facecore.face.raster import Camera, rasterize, triangle_reach
from facecore.pose_colors import pose_colors, shown_colors_at
from facecore.topology import vertex_normals

ICT_PEOPLE = ("ict", "nora", "omar")


@pytest.fixture(scope="module")
def people():
    return {name: fc.builtin_actor(name) for name in ICT_PEOPLE}


def _pixels_of(actor, points, colors, part, centre, half_width, normals=None):
    """(the picture (S, S, 3), (S, S) bool: the pixels showing a triangle of ``part`` (V,) bool)."""
    r = rasterize(points, actor.faces, Camera(np.eye(3), centre, half_width, 240), colors, normals=normals,
                  layers=False, reach=lambda: triangle_reach(points, actor.faces))
    hit = r.triangle >= 0
    on = np.zeros_like(hit)
    on[hit] = part[np.asarray(actor.faces)[r.triangle[hit]]].all(axis=1)
    return r.image, on


def _teeth_seen(actor, points, colors):
    """(how many pixels of teeth show from the front, their mean colour (R + G + B))."""
    teeth = np.zeros(actor.n_vertices, dtype=bool)
    teeth[actor.regions["teeth"].indices] = True
    image, on = _pixels_of(actor, points, colors, teeth, points[actor.landmarks["upper_lip"]], 20.0)
    return int(on.sum()), float(image[on].sum(axis=1).mean()) if on.any() else 0.0


@pytest.mark.parametrize("name", ICT_PEOPLE)
def test_closed_lips_hide_the_teeth_and_open_ones_show_them(people, name):
    """ICT's lips stand 0.8 mm apart at rest: with the baked light alone the front teeth seen
    through the slit drew a white line between closed lips (their mean colour 1.7-2.2 of 3); lit
    through the lips' opening they are dark (0.17-0.22), and as bright as before once the mouth
    opens (AI)."""
    a = people[name]
    library = fc.expression_library(a)
    _, before = _teeth_seen(a, a.points, a.shown_colors)
    count, after = _teeth_seen(a, a.points, shown_colors_at(a))
    assert count > 100 and before > 1.5          # the slit shows teeth, and baked they were white
    assert after < 0.3
    smile = fc.apply_parameters(a, dict(library["smile"].parameters), clamp=True)
    assert _teeth_seen(a, smile, shown_colors_at(a, smile))[1] < 0.4
    points = fc.apply_parameters(a, dict(library["AI"].parameters), clamp=True)
    count, lit = _teeth_seen(a, points, shown_colors_at(a, points))
    # (a little less blue: the teeth deep in the mouth take its warm light, ``_teeth_in_shadow``)
    assert count > 1000 and lit >= 0.95 * _teeth_seen(a, points, a.shown_colors)[1] > 1.0


def _lash_strip_contrast(actor, lit: bool) -> float:
    """Over the shut left eye, |lashes - lid| / lid of the mean colours (lit from the camera) of
    the upper lashes' lower half, past the seam where they lie over the lower lid, and of the
    lid's skin up to 5 pixels (0.6 mm) under them; ``lit``: with the pose's colours and normals."""
    points = fc.apply_parameters(actor, {"LEFT_EYELID": 1.0, "RIGHT_EYELID": 1.0})
    m = actor.landmarks
    lash = actor.regions["left_eyelashes"].indices
    upper = np.zeros(actor.n_vertices, dtype=bool)
    upper[lash[actor.points[lash, 1] > actor.points[lash, 1].mean()]] = True
    normals, colors = vertex_normals(points, actor.faces), actor.shown_colors
    if lit:
        layer = pose_colors(actor)
        layer.normals(normals, layer.openings(points))
        colors = shown_colors_at(actor, points)
    centre = 0.5 * (points[m["left_eye_inner"]] + points[m["left_eye_outer"]])
    image, on = _pixels_of(actor, points, colors, upper, centre, 14.0, normals)
    rows, cols = np.nonzero(on)
    top, bottom = np.full(on.shape[1], on.shape[0]), np.full(on.shape[1], -1)
    np.minimum.at(top, cols, rows)
    np.maximum.at(bottom, cols, rows)
    row = np.arange(on.shape[0])[:, None]
    strip = on & (row > 0.5 * (top + bottom)[None, :])
    lid = (row > bottom + 1) & (row <= bottom + 5) & (bottom >= 0) & ~on
    lashes, skin = image[strip].mean(axis=0), image[lid].mean(axis=0)
    return float(np.abs(lashes - skin).sum() / skin.sum())


@pytest.mark.parametrize("name", ICT_PEOPLE)
def test_shut_lashes_lie_on_the_lid_as_its_skin(people, name):
    """A blink lays ICT's upper lash cards flat over the lower lid: as painted (dark roots,
    half skin by the tips) they read as a brown strip there (contrast 0.35-0.40 with the lid
    under them); shut, they fade into the lid's skin and are lit as it (0.002-0.08)."""
    a = people[name]
    assert _lash_strip_contrast(a, lit=False) > 0.3
    assert _lash_strip_contrast(a, lit=True) < 0.15


def test_at_rest_only_the_mouths_inside_changes(people):
    """Open eyes keep the lashes as painted (ICT's look, and the paint detection reads, are
    main's); the pose only dims the mouth's inside behind closed lips; the paint is untouched.
    Actors with none of the parts the layer changes have no pose layer."""
    a = people["ict"]
    layer = pose_colors(a)
    at_rest = shown_colors_at(a)
    mouth = np.zeros(a.n_vertices, dtype=bool)
    mouth[layer.rows[layer.mouth]] = True
    np.testing.assert_array_equal(at_rest[~mouth], a.shown_colors[~mouth])
    assert (at_rest[mouth] <= a.shown_colors[mouth]).all()
    assert (at_rest[mouth].sum(axis=1) < 0.11 * a.shown_colors[mouth].sum(axis=1) + 1e-9).all()
    normals = vertex_normals(a.points, a.faces)
    kept = normals.copy()
    layer.normals(normals, layer.openings(a.points))
    np.testing.assert_array_equal(normals, kept)
    assert len(layer.upper) >= 10 and np.median(layer.rest_gap) < 1.0     # the lips' slit, across the mouth
    assert pose_colors(fc.builtin_actor("ada")) is None    # her lips meet at rest, her lids have no lash cards


def test_face_space_faces_follow_their_pose():
    """The layer comes from the regions, landmarks and targets every ICT face shares: a random
    face's teeth are dark behind its closed lips, lit when its mouth opens (AI)."""
    face = fc.FaceSpace().sample(7)
    assert _teeth_seen(face, face.points, shown_colors_at(face))[1] < 0.3
    points = fc.apply_parameters(face, dict(fc.expression_library(face)["AI"].parameters), clamp=True)
    assert _teeth_seen(face, points, shown_colors_at(face, points))[1] > 1.0


def test_a_scan_with_a_mouth_of_its_own_shows_it():
    """Lee's lips are open between them, his mouth's own bag behind (found since the membrane
    layer was made for him, when his mouth was taken for sealed): no pose layer darkens his
    stretched skin any more; his open mouth shows its painted inside as it is
    (test_builtin_faces.py::test_lee_opens_his_mouth_onto_its_inside)."""
    lee = fc.builtin_actor("lee")
    assert "mouth_socket" in lee.regions and pose_colors(lee) is None
    points = fc.apply_parameters(lee, dict(fc.expression_library(lee)["AI"].parameters))
    np.testing.assert_array_equal(shown_colors_at(lee, points), lee.shown_colors)


def _lower_half_of_the_shut_lashes(actor):
    """(the picture of ICT's shut left eye lit from the camera with the pose's colours and lash
    normals, (S, S) bool: the pixels of the lower half of the lashes' strip, where they lie over
    the lower lid, whatever shows there, the lashes or the lid's skin between them)."""
    from scipy import ndimage

    points = fc.apply_parameters(actor, {"LEFT_EYELID": 1.0, "RIGHT_EYELID": 1.0})
    m = actor.landmarks
    lash = np.zeros(actor.n_vertices, dtype=bool)
    lash[actor.regions["left_eyelashes"].indices] = True
    normals = vertex_normals(points, actor.faces)
    layer = pose_colors(actor)
    layer.normals(normals, layer.openings(points))
    centre = 0.5 * (points[m["left_eye_inner"]] + points[m["left_eye_outer"]])
    image, on = _pixels_of(actor, points, shown_colors_at(actor, points), lash, centre, 14.0, normals)
    rows, cols = np.nonzero(on)
    top, bottom = np.full(on.shape[1], on.shape[0]), np.full(on.shape[1], -1)
    np.minimum.at(top, cols, rows)
    np.maximum.at(bottom, cols, rows)
    row = np.arange(on.shape[0])[:, None]
    lower = (row > 0.5 * (top + bottom)[None, :]) & (row <= bottom[None, :]) & (bottom >= 0)[None, :]
    return image, ndimage.binary_erosion(lower)


@pytest.mark.parametrize("name", ICT_PEOPLE)
def test_a_shut_lid_is_one_clean_skin(people, name):
    """Shut, the upper lashes lie over the lower lid, faded into its skin; the lid's skin shows
    between them. The skin under the lashes was in their shadow (the cards counted as occluders
    of its ambient light: 0.3 of its sky, 0.7 without), so the strip was a mottled patch of
    light lashes and dark skin: over its lower half the light varied by 11-15 % of its mean
    (3.0-3.3 % at a scale of a few pixels); now 5.5-7.5 % (1.1-1.4 %)."""
    from scipy import ndimage

    image, lower = _lower_half_of_the_shut_lashes(people[name])
    light = image.mean(axis=2)
    fine = light - ndimage.gaussian_filter(light, 2.0)
    assert lower.sum() > 3000
    assert light[lower].std() < 0.09 * light[lower].mean()
    assert fine[lower].std() < 0.02 * light[lower].mean()


@pytest.mark.parametrize("name", ICT_PEOPLE)
def test_the_gum_between_the_lower_front_teeth_is_in_their_shadow(people, name):
    """In O the lower lip drops off the lower incisors, and the gum between the two central
    ones reaches up between them: lit through the lips as the teeth are, a pink wedge (its
    light 0.63-0.65 of the teeth's, nearly all of it pink). The gum that near a second tooth is
    in the gap between the two, dark: 0.31-0.35 of the teeth's light, a sixth of it pink."""
    from scipy import ndimage

    a = people[name]
    points = fc.apply_parameters(a, dict(fc.expression_library(a)["O"].parameters), clamp=True)
    gums, teeth = (np.isin(np.arange(a.n_vertices), a.regions[part].indices) for part in ("gums_and_tongue", "teeth"))
    colors = shown_colors_at(a, points)
    centre = points[a.landmarks["lower_lip"]] + (0.0, 3.0, 0.0)
    image, on_gums = _pixels_of(a, points, colors, gums, centre, 8.0)
    _, on_teeth = _pixels_of(a, points, colors, teeth, centre, 8.0)
    # gum with teeth left and right of it in its row and above it (across a gap of a few pixels)
    left = np.maximum.accumulate(on_teeth, axis=1)
    right = np.maximum.accumulate(on_teeth[:, ::-1], axis=1)[:, ::-1]
    wide = ndimage.binary_dilation(on_teeth, structure=np.ones((1, 7), bool))
    above = np.maximum.accumulate(ndimage.binary_erosion(wide, iterations=2), axis=0)
    between = on_gums & left & right & above
    light = image.mean(axis=2)
    pink = between & (light > 0.25) & (image[..., 0] > 1.2 * image[..., 2])
    assert between.sum() > 300
    assert light[between].mean() < 0.45 * light[on_teeth].mean()
    assert pink.sum() < 0.3 * between.sum()
