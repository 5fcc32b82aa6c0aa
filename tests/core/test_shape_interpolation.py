import numpy as np
import pytest
from facehelpers import shared_face
from hypothesis import given
from hypothesis import strategies as st

import facecore as fc
from facecore.interpolation.bands import BANDS, band_levels, face_bands
from facecore.interpolation.grid import Grid, generate_grid, grid_error
from facecore.interpolation.grid_morph import GridMorph, compose_grid, correspondence, inbetween
from facecore.interpolation.planes import Plane, parallel_planes, radial_planes
from facecore.interpolation.profiles import profiles


def hemisphere(rings=40, segments=80, radius=10.0, hole=None):
    """A hemisphere z >= 0 of a given radius (optionally with a hole around the pole)."""
    theta = np.linspace(0, np.pi / 2, rings)[1:]
    phi = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    pts = radius * np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1).reshape(-1, 3)
    pts = np.vstack([[0, 0, radius], pts])
    faces = [np.c_[np.zeros(segments, int), 1 + np.arange(segments), 1 + (np.arange(segments) + 1) % segments]]
    for r in range(rings - 2):
        a = 1 + r * segments + np.arange(segments)
        b = a + segments
        an, bn = 1 + r * segments + (np.arange(segments) + 1) % segments, b - np.arange(segments) + \
            (np.arange(segments) + 1) % segments
        faces += [np.c_[a, b, bn], np.c_[a, bn, an]]
    faces = np.vstack(faces)
    if hole is not None:
        keep = np.linalg.norm(pts[faces].mean(axis=1)[:, :2] - hole[0], axis=1) > hole[1]
        faces = faces[keep]
    return fc.Actor(pts, faces, name="hemisphere")


def test_profiles_of_a_hemisphere_are_exact_circles():
    dome = hemisphere()
    planes = [Plane((0, 0, h), (0, 0, 1)) for h in (1.0, 4.0, 7.5)]
    for h, profile in zip((1.0, 4.0, 7.5), profiles(dome, planes, [-20, 0, 0])):
        pts = profile.points
        assert profile.closed and len(profile.pieces) == 1
        np.testing.assert_allclose(pts[:, 2], h, atol=1e-12)                      # on the plane
        radius = np.linalg.norm(pts[:, :2], axis=1)
        assert radius.max() <= np.sqrt(100 - h * h) + 1e-9                          # on the chords
        assert radius.min() >= np.sqrt(100 - h * h) * np.cos(np.pi / 80) - 0.05
        assert np.argmin(np.linalg.norm(pts - [-20, 0, h], axis=1)) == 0             # starts nearest A


def test_profile_points_lie_on_mesh_edges(ada):
    profile = profiles(ada, [Plane((0, -30, 0), (0, 1, 0))], [0, 0, -200], region="skin")[0]
    e, t = np.vstack(profile.edges), np.concatenate(profile.t)
    on_edge = ada.points[e[:, 0]] + t[:, None] * (ada.points[e[:, 1]] - ada.points[e[:, 0]])
    np.testing.assert_allclose(on_edge, profile.points, atol=1e-9)
    np.testing.assert_allclose(profile.points[:, 1], -30, atol=1e-9)
    assert np.all((t >= 0) & (t <= 1))


def test_vertices_on_the_plane_give_one_point_each():
    # a flat strip cut exactly through a row of its vertices
    x, y = np.meshgrid(np.arange(5.0), np.arange(3.0), indexing="ij")
    pts = np.c_[x.ravel(), y.ravel(), np.zeros(15)]
    v = (np.arange(4)[:, None] * 3 + np.arange(2)[None, :]).ravel()
    faces = np.vstack([np.c_[v, v + 3, v + 4], np.c_[v, v + 4, v + 1]])
    strip = fc.Actor(pts, faces)
    profile = profiles(strip, [Plane((0, 1, 0), (0, 1, 0))], [-1, 1, 0])[0]
    np.testing.assert_allclose(profile.points, [[0, 1, 0], [1, 1, 0], [2, 1, 0], [3, 1, 0], [4, 1, 0]])
    assert not profile.closed


def test_holes_split_the_profile_into_ordered_pieces():
    """Two holes on the circle z = 8.5 (at +y and -y) leave two arcs. The profile is open (less
    than 0.85 of a turn is left), so it runs from its end nearest the start point A (at 180°):
    the end just past the -y hole, through A's side, across the +y hole, round the far side to
    the other end; the angle falls all the way (one direction) and each gap is at a hole."""
    dome = hemisphere()
    r = np.sqrt(100 - 8.5 ** 2)
    centres = dome.points[dome.faces].mean(axis=1)[:, :2]
    keep = (np.linalg.norm(centres - [0, r], axis=1) > 1.5) & (np.linalg.norm(centres - [0, -r], axis=1) > 1.5)
    holed = fc.Actor(dome.points, dome.faces[keep])
    profile = profiles(holed, [Plane((0, 0, 8.5), (0, 0, 1))], [-20, 0, 8.5])[0]
    assert len(profile.pieces) == 2 and not profile.closed

    def degrees(points):
        return np.degrees(np.arctan2(points[..., 1], points[..., 0])) % 360

    first, second = profile.pieces
    assert 250 < degrees(first[0]) < 270 and 270 < degrees(second[-1]) < 290   # the ends, either side of -y
    assert 90 < degrees(first[-1]) < 120 and 60 < degrees(second[0]) < 90      # the gap, either side of +y
    turning = np.diff(np.unwrap(np.radians(degrees(profile.points))))
    assert np.all(turning < 0)                                                  # one way round
    full = profiles(dome, [Plane((0, 0, 8.5), (0, 0, 1))], [-20, 0, 8.5])[0]
    assert profile.length + profile.gap_length < full.length


def test_arc_length_spacing_is_exact_on_polylines():
    """An L-shaped wall (4 mm along x, then 3 mm along y, 2 mm high) cut at half height: the cut
    is the L, 7 mm long, and 8 points in equal arc-length steps are the L's whole millimetres,
    the corner among them."""
    path = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [4, 1], [4, 2], [4, 3]], dtype=float)
    n = len(path)
    points = np.vstack([np.c_[path, np.zeros(n)], np.c_[path, np.full(n, 2.0)]])   # bottom row, top row
    k = np.arange(n - 1)
    faces = np.vstack([np.c_[k, k + 1, k + n + 1], np.c_[k, k + n + 1, k + n]])
    wall = fc.Actor(points, faces, name="L")
    plane = Plane((0, 0, 1), (0, 0, 1))
    profile = profiles(wall, [plane], [-1, 0, 1])[0]
    assert not profile.closed and profile.length == pytest.approx(7.0, abs=1e-12)
    grid = generate_grid(wall, [plane], 8, [-1, 0, 1], spacing="normalized")
    np.testing.assert_allclose(grid.points[0], np.c_[path, np.ones(n)], atol=1e-12)


def test_paper_spacing_repeats_the_last_point_of_short_profiles(ada):
    planes = [Plane((0, -20, 0), (0, 1, 0)), Plane((0, -150, 0), (0, 1, 0))]  # the neck is shorter
    grid = generate_grid(ada, planes, 50, [0, 0, -300], region="skin", threshold=0.0)
    lengths = [p.length for p in profiles(ada, planes, [0, 0, -300], threshold=0.0, region="skin")]
    short = int(np.argmin(lengths))
    steps = np.linalg.norm(np.diff(grid.points[short], axis=0), axis=1)
    assert steps[-1] == 0.0
    longest = grid.points[int(np.argmax(lengths))]
    step = np.linalg.norm(np.diff(longest, axis=0), axis=1)
    assert step.max() <= max(lengths) / 49 + 1e-9


def test_grid_reproduces_the_builtin_face(ada):
    grid = generate_grid(ada, parallel_planes(ada, (0, 1, 0), 60), 120, [0, 0, -300], spacing="normalized",
                         region="skin")
    error = grid_error(ada, grid, region="skin")
    assert error["grid_to_face_mean"] < 1.5 and error["face_to_grid_mean"] < 1.5   # mm
    surface = grid.to_actor()
    assert surface.n_vertices == 60 * 120 and np.isfinite(surface.points).all()
    lips = surface.regions["lips"]
    assert len(lips) > 10
    assert fc.selection.rgb_to_hsv(surface.colors[lips.indices])[:, 1].mean() > 0.3  # red lips carried over


@given(st.integers(1, 60), st.integers(1, 60))
def test_correspondence_matches_the_formula(a, b):
    big, small = max(a, b), min(a, b)
    f = correspondence(big, small)
    assert len(f) == big and f[0] == 0 and f[-1] == small - 1
    assert np.all(np.diff(f) >= 0) and np.all(np.diff(f) <= 1)
    for i in range(1, big + 1):
        expected = int(((small - 1) * i + big - small) / (big - 1)) if big > 1 else 1
        assert f[i - 1] == expected - 1


def test_inbetween_ends_and_sizes():
    rng = np.random.default_rng(0)
    a, b = Grid(rng.normal(size=(7, 10, 3))), Grid(rng.normal(size=(4, 12, 3)))
    np.testing.assert_array_equal(inbetween(a, b, 0).points, a.points[:, correspondence(12, 10)])
    one = inbetween(a, b, 1).points
    assert one.shape == (7, 12, 3)
    np.testing.assert_array_equal(one, b.points[correspondence(7, 4)])
    with pytest.raises(fc.FaceError, match="t must lie in"):
        inbetween(a, b, 2.0)


def on_grid(morph, actor):
    """The inbetween's grid points (the eyeballs, when both faces have them, come after)."""
    return actor.points[: morph.shape[0] * morph.shape[1]]


def test_morph_of_a_face_with_itself_is_its_grid(ada):
    morph = GridMorph(ada, ada, planes=30, m=40)
    for t in (0.0, 0.3, 1.0):
        np.testing.assert_allclose(on_grid(morph, morph.at(t)), morph.grid_a.points.reshape(-1, 3), atol=1e-9)


def test_morph_between_the_builtins(ada, bruno):
    morph = GridMorph(ada, bruno, planes=40, m=60)
    np.testing.assert_allclose(on_grid(morph, morph.at(0)), morph.grid_a.points.reshape(-1, 3), atol=1e-9)
    np.testing.assert_allclose(on_grid(morph, morph.at(1)), morph.grid_b.points.reshape(-1, 3), atol=1e-9)
    half = morph.at(0.5)
    eyes = len(ada.regions["left_eyeball"]) + len(ada.regions["right_eyeball"])
    assert half.n_vertices == morph.shape[0] * 60 + eyes                     # the eyeballs ride along
    np.testing.assert_allclose(morph.at(1).points[half.regions["left_eyeball"].indices],
                               bruno.points[bruno.regions["left_eyeball"].indices], atol=1e-9)
    assert half.landmarks["left_pupil"] in half.regions["left_eyeball"]
    mid_height = np.ptp(half.points[:, 1])
    assert min(np.ptp(morph.at(0).points[:, 1]), np.ptp(morph.at(1).points[:, 1])) <= mid_height
    assert "nose_tip" in half.landmarks and "lips" in half.regions and "nose" in half.regions
    e = np.sort(np.concatenate([half.faces[:, [0, 1]], half.faces[:, [1, 2]], half.faces[:, [2, 0]]]), axis=1)
    assert np.unique(e, axis=0, return_counts=True)[1].max() <= 2   # a manifold surface


def test_bands_follow_the_landmarks_and_stitch(ada):
    bands = face_bands(ada)
    assert list(bands) == list(BANDS)
    assert sum(len(r) for r in bands.values()) == ada.n_vertices
    levels = band_levels(ada)
    eye = ada.points[ada.landmarks["left_eye_outer"], 1]
    assert abs(levels[1] - np.mean(ada.points[[ada.landmarks[k] for k in ("right_eye_inner", "right_eye_outer",
                                                                      "left_eye_inner", "left_eye_outer")], 1])) < 1e-9
    assert abs(levels[4] - ada.points[ada.landmarks["mouth_left"], 1]) < 1e-9
    assert eye > levels[2]
    morph = GridMorph(ada, ada, planes=30, m=40)
    rows = morph.band_of_row
    assert np.all(np.diff(rows) >= 0)   # one grid, band after band: border rows are shared, no cracks


def test_composition_by_parts(ada, bruno):
    composed = compose_grid(ada, {"nose": bruno}, feather=1.5, planes=40, m=60)
    morph = GridMorph(ada, bruno, planes=40, m=60)
    nose = morph._regions["nose"].indices
    forehead = morph._regions["forehead"].indices
    base = on_grid(morph, morph.at(0))
    target_in_a = morph._w.reshape(-1, 3)
    assert np.abs(composed.points[nose] - base[nose]).max() > 1.0
    np.testing.assert_allclose(composed.points[forehead], base[forehead], atol=0.05)  # only the feather tail
    assert np.median(np.linalg.norm(composed.points[nose] - target_in_a[nose], axis=1)) < \
        np.median(np.linalg.norm(base[nose] - target_in_a[nose], axis=1))


@pytest.mark.parametrize("call, message", [
    (lambda a: profiles(a, [Plane((0, 999, 0), (0, 1, 0))], [0, 0, 0]), "misses the face"),
    (lambda a: generate_grid(a, [Plane((0, 0, 0), (0, 1, 0))], 1, [0, 0, 0]), "m must be"),
    (lambda a: profiles(a, [], [0, 0, 0]), "planes is empty"),
    (lambda a: Plane((0, 0, 0), (0, 0, 0)), "normal must not be the zero vector"),
    (lambda a: profiles(a, [Plane((0, 0, 0), (0, 1, 0))], [1e6, 0, 0]), "far from profile 0"),
    (lambda a: generate_grid(a, [Plane((0, 0, 0), (0, 1, 0))], 10, [0, 0, 0], spacing="even"), "spacing"),
])
def test_degenerate_input(ada, call, message):
    with pytest.raises(fc.FaceError, match=message):
        call(ada)


def test_radial_planes_are_pages_of_a_book(ada):
    pages = radial_planes(ada, (0, 0, 0), (0, 1, 0), 6, (0, 180))
    normals = np.array([p.normal for p in pages])
    np.testing.assert_allclose(normals[:, 1], 0, atol=1e-12)
    np.testing.assert_allclose(np.degrees(np.arccos(np.clip(normals @ normals[0], -1, 1))), [0, 30, 60, 90, 120, 150])


def test_grids_of_real_faces(tmp_path):
    ict = fc.load_actor(shared_face("ict-facekit/generic_neutral_mesh.obj"))
    grid = generate_grid(ict, parallel_planes(ict, (0, 1, 0), 50), 100, [-20, 0, -20], spacing="normalized")
    error = grid_error(ict, grid)
    size = float(np.ptp(ict.points, axis=0).max())
    assert error["grid_to_face_mean"] < 0.02 * size
    mask = fc.load_actor(shared_face("mediapipe-face-geometry/canonical_face_model.obj"))
    grid = generate_grid(mask, parallel_planes(mask, (0, 1, 0), 30), 40, [-20, 0, 0], spacing="normalized")
    assert grid_error(mask, grid)["grid_to_face_mean"] < 0.03 * float(np.ptp(mask.points, axis=0).max())


def test_band_selections_replay_on_another_face(ada, bruno):
    nose_band = face_bands(ada)["nose"]
    assert fc.evaluate_selection(bruno, nose_band.source) == face_bands(bruno)["nose"]


def test_batched_parallel_planes_match_one_plane_at_a_time(bruno):
    from facecore.interpolation.profiles import parallel_pieces, plane_pieces

    planes = parallel_planes(bruno, (0, 1, 0), 25)
    skin = bruno.regions["skin"]
    for many, plane in zip(parallel_pieces(bruno, planes, skin), planes):
        one = plane_pieces(bruno, plane, skin)
        key = lambda pieces: sorted((len(p[0]), round(float(p[0].sum()), 9)) for p in pieces)
        assert key(many) == key(one)


def test_morph_between_real_faces_of_different_topology():
    head = fc.load_actor(shared_face("ict-facekit/generic_neutral_mesh.obj"))
    mask = fc.load_actor(shared_face("mediapipe-face-geometry/canonical_face_model.obj"))
    morph = GridMorph(head, mask, planes=40, m=60)
    assert morph.grid_a.closed.any() and not morph.grid_b.closed.any()   # a head against a mask
    for t in (0.25, 0.5, 0.75):
        actor = morph.at(t)
        assert np.isfinite(actor.points).all() and len(actor.faces) > 1000
        e = np.sort(np.concatenate([actor.faces[:, [0, 1]], actor.faces[:, [1, 2]], actor.faces[:, [2, 0]]]), axis=1)
        assert np.unique(e, axis=0, return_counts=True)[1].max() <= 2  # a valid manifold surface
        lo, hi = actor.bounds()
        size_a, size_b = np.ptp(morph.at(0).points[:, 1]), np.ptp(morph.at(1).points[:, 1])
        assert min(size_a, size_b) * 0.8 <= hi[1] - lo[1] <= max(size_a, size_b) * 1.2


def test_select_connected_drops_separate_parts(ada):
    skin = fc.select_connected(ada)
    assert skin == ada.regions["skin"].with_source(None) or len(skin) == len(ada.regions["skin"])
    assert len(fc.select_connected(ada, "left_pupil")) == len(ada.regions["left_eyeball"])


def test_nricp_morph_fits_a_onto_b(ada, bruno):
    morph = GridMorph(ada, bruno, planes=24, m=40, method="nricp")
    at_one = morph.at(1.0).points
    # every fitted point lies close to B's surface
    from scipy.spatial import cKDTree

    gap = cKDTree(np.asarray(bruno.points)).query(at_one)[0]
    assert np.median(gap) < 3.0
    assert morph.at(0.0).n_vertices == at_one.shape[0]


def test_correspondence_error_map_and_project_record(ada, bruno, tmp_path):
    morph = GridMorph(ada, bruno, planes=24, m=40)
    error = morph.correspondence_error()
    assert error.shape == (morph.shape[0] * morph.shape[1],) and np.all(error >= 0)
    assert np.allclose(GridMorph(ada, ada, planes=24, m=40).correspondence_error(), 0.0, atol=1e-6)
    project = fc.Project([ada, bruno], extras={"morphs": [morph.record()]})
    back = fc.load_project(fc.save_project(project, tmp_path / "m.hfp"))
    again = fc.Morph.from_record(back, back.extras["morphs"][0])
    np.testing.assert_allclose(again.at(0.4).points, morph.at(0.4).points)
    with pytest.raises(fc.FaceError, match="names no actor"):
        fc.Morph.from_record(back, {"a": "carol", "b": "bruno"})


def test_morph_with_band_borders_of_the_designers(ada, bruno, tmp_path):

    levels = band_levels(ada)
    moved = levels.copy()
    moved[4] += 4.0                                   # the mouth border 4 mm higher on A
    morph = GridMorph(ada, bruno, planes=24, m=40, levels_a=moved)
    np.testing.assert_array_equal(morph.levels[0], moved)
    np.testing.assert_array_equal(morph.levels[1], band_levels(bruno))
    # the mouth row of A's grid sits at the border the designer chose
    rows = morph.grid_a.points[:, :, 1].mean(axis=1)
    assert np.min(np.abs(rows - moved[4])) < 1e-6
    project = fc.Project([ada, bruno], extras={"morphs": [morph.record()]})
    back = fc.load_project(fc.save_project(project, tmp_path / "m.hfp"))
    np.testing.assert_allclose(fc.Morph.from_record(back, back.extras["morphs"][0]).levels[0], moved)
    with pytest.raises(fc.FaceError, match="levels_b must be 6 band borders from top to bottom"):
        GridMorph(ada, bruno, levels_b=levels[::-1])


@given(st.integers(3, 300), st.floats(-100, 100), st.floats(0.01, 10), st.lists(st.floats(-3000, 3000), max_size=60))
def test_counting_planes_by_arithmetic_matches_a_binary_search(n, first, step, values):
    from facecore.interpolation.profiles import _planes_at_or_below

    offsets = first + step * np.arange(n)
    x = np.array(values + list(offsets) + list(np.nextafter(offsets, -np.inf)) + list(np.nextafter(offsets, np.inf)))
    np.testing.assert_array_equal(_planes_at_or_below(offsets, x), np.searchsorted(offsets, x, side="right"))
    uneven = np.sort(np.r_[offsets, offsets[0] + 0.5 * step])
    np.testing.assert_array_equal(_planes_at_or_below(uneven, x), np.searchsorted(uneven, x, side="right"))


def test_spanning_spacing_keeps_columns_straight_across_a_hole():
    # a hole off the pole: the plane z = 9 cuts through it
    dome = hemisphere(hole=((4.0, 0.0), 1.2))
    plane = Plane((0, 0, 9.0), (0, 0, 1))
    cut = profiles(dome, [plane], [-20, 0, 9.0], threshold=0.0)[0]
    assert len(cut.pieces) == 2 and cut.gap_length > 1.0
    grid = generate_grid(dome, [plane], 41, [-20, 0, 9.0], threshold=0.0, spacing="spanning")
    points, piece = grid.points[0], grid.piece[0]
    inside = piece == -1
    assert inside.any() and not inside.all()
    # evenly spaced along the profile with the hole's chord counted
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = cut.length + cut.gap_length
    assert steps.sum() <= total + 1e-9 and steps.max() <= total / 40 + 1e-9
    # the points in the hole lie on its chord, and no triangle touches them
    a, b = cut.pieces[0][-1], cut.pieces[1][0]
    chord = (points[inside] - a) @ (b - a) / ((b - a) @ (b - a))
    np.testing.assert_allclose(a + chord[:, None] * (b - a), points[inside], atol=1e-9)
    two_rows = generate_grid(dome, [plane, Plane((0, 0, 9.1), (0, 0, 1))], 41, [-20, 0, 9.0], threshold=0.0,
                             spacing="spanning")
    holes = np.flatnonzero(two_rows.piece.reshape(-1) == -1)
    assert len(holes) and not np.isin(two_rows.triangles(), holes).any()


def test_spanning_morph_leaves_the_holes_of_either_face_open(ada, bruno):
    morph = GridMorph(ada, bruno, spacing="spanning")
    in_a = morph.grid_a.piece.reshape(-1) == -1
    in_b = morph.grid_b.piece.reshape(-1) == -1
    assert in_a.any() and in_b.any()
    half = morph.at(0.5)
    grid_faces = half.faces[np.all(half.faces < in_a.size, axis=1)]
    assert not np.isin(grid_faces, np.flatnonzero(in_a | in_b)).any()
    assert np.isfinite(half.points).all()
    with pytest.raises(fc.FaceError, match="method 'nricp' fits a surface"):
        GridMorph(ada, bruno, spacing="spanning", method="nricp")


def test_half_and_half_keeps_each_side_of_its_own_mesh():
    """Two 3 x 2 strips of squares across x = 0: the first keeps its x <= 0 triangles, the second
    its x >= 0 ones; the triangles across the middle of neither are kept."""
    from facecore.interpolation.grid import half_and_half

    xs, ys = np.meshgrid([-2.0, -1.0, 1.0, 2.0], [0.0, 1.0, 2.0])
    points = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    quads = [(r * 4 + c, r * 4 + c + 1, r * 4 + c + 5, r * 4 + c + 4) for r in range(2) for c in range(3)]
    faces = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    left = fc.Actor(points, faces, name="left")
    right = fc.Actor(points + [0, 0, 5.0], faces, name="right")
    both = half_and_half(left, right)
    assert both.n_vertices == 2 * len(points) and both.name == "left: original | grid"
    first, second = both.faces[both.faces < len(points)].reshape(-1, 3), both.faces[both.faces >= len(points)]
    assert len(both.faces) == 8 and len(first) == 4   # 2 squares a side, 2 triangles each
    assert np.all(both.points[first, 0] <= 0) and np.all(both.points[first, 2] == 0)
    assert np.all(both.points[second, 0] >= 0) and np.all(both.points[second, 2] == 5)
