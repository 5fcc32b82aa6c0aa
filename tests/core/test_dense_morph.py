"""The dense morph: every vertex of A registered onto B, inbetweens in A's mesh (issue: real faces)."""
import numpy as np
import pytest
from facehelpers import shared_face

import facecore as fc
from facecore.interpolation.correspondence import Cancelled, Correspondence, outer_skin


def _normals(points, faces):
    return np.cross(points[faces[:, 1]] - points[faces[:, 0]], points[faces[:, 2]] - points[faces[:, 0]])


def quality(a: fc.Actor, points: np.ndarray) -> dict:
    """Flipped and new degenerate triangles, and the longest edge stretch, of ``points`` on A's mesh."""
    f = a.faces
    na, nb = _normals(a.points, f), _normals(points, f)
    area_a, area_b = np.linalg.norm(na, axis=1), np.linalg.norm(nb, axis=1)
    tiny = 1e-10 * np.ptp(a.points, axis=0).max() ** 2
    live = area_a > tiny
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    la = np.linalg.norm(a.points[e[:, 0]] - a.points[e[:, 1]], axis=1)
    lb = np.linalg.norm(points[e[:, 0]] - points[e[:, 1]], axis=1)
    return {"flipped": float(((na * nb).sum(axis=1) < 0)[live].mean()),
            "new_degenerate": int((live & (area_b <= tiny)).sum()),
            "stretch": float((lb[la > 0] / la[la > 0]).max())}


@pytest.fixture(scope="module")
def ada_bruno():
    ada, bruno = fc.builtin_actor("ada"), fc.builtin_actor("bruno")
    return ada, bruno, fc.Morph(ada, bruno)


def test_dense_morph_ends_and_fit(ada_bruno):
    ada, bruno, morph = ada_bruno
    assert morph.at(0) is ada
    start = morph.points_at(0.0)
    assert start.tobytes() == ada.points.tobytes()
    c = morph.correspondence
    assert c.fitted.shape == (ada.n_vertices, 3) and not c.identity
    end = morph.at(1.0)
    assert end.n_vertices == ada.n_vertices and np.array_equal(end.faces, ada.faces)
    covered = c.covered
    skin = outer_skin(ada)
    assert covered[skin].mean() >= 0.85     # ada's skin runs lower down the neck than bruno's
    assert c.distance[covered].mean() <= 0.5 and np.percentile(c.distance[covered], 95) <= 2.0   # mm
    iod = np.linalg.norm(bruno.points[bruno.landmarks["left_eye_outer"]] - bruno.points[bruno.landmarks["right_eye_outer"]])
    for name in ("nose_tip", "mouth_left", "mouth_right", "left_eye_outer", "right_eye_inner", "chin"):
        gap = np.linalg.norm(end.points[ada.landmarks[name]] - bruno.points[bruno.landmarks[name]])
        assert gap <= 0.02 * iod, name


@pytest.mark.parametrize("t", [0.25, 0.5, 0.75, 1.0])
def test_dense_inbetweens_stay_clean(ada_bruno, t):
    ada, _, morph = ada_bruno
    q = quality(ada, morph.points_at(t))
    assert q["flipped"] <= 0.0005 and q["new_degenerate"] == 0 and q["stretch"] <= 4.0


def test_dense_inbetween_carries_regions_landmarks_and_colours(ada_bruno):
    ada, bruno, morph = ada_bruno
    half = morph.at(0.5)
    assert set(half.regions) == set(ada.regions) and dict(half.landmarks) == dict(ada.landmarks)
    assert len(half.regions["lips"]) == len(ada.regions["lips"])
    # colours go from A's to B's: the irises end brown like bruno's, not skin-coloured
    iris = ada.regions["left_eyeball"].indices
    end = morph.at(1.0).colors[iris]
    assert np.abs(end - ada.colors[iris]).max() > 0.2
    blend = fc.ActorBlend(ada, bruno, morph=morph).at(0.5)
    assert blend.n_vertices == ada.n_vertices and not fc.validate_rig(blend)


def test_compose_keeps_the_base_mesh_whole(ada_bruno):
    ada, bruno, _ = ada_bruno
    composed = fc.compose(ada, {"nose": bruno})
    assert np.array_equal(composed.faces, ada.faces) and len(composed.regions["lips"]) == len(ada.regions["lips"])
    nose = fc.face_bands(ada)["nose"].mask()
    forehead = fc.face_bands(ada)["forehead"].mask()
    assert np.abs(composed.points[nose] - ada.points[nose]).max() > 1.0
    assert np.abs(composed.points[forehead] - ada.points[forehead]).max() < 0.05


def test_same_mesh_blends_vertex_by_vertex():
    a = fc.load_actor(shared_face("ict-facekit/identity000.obj"))
    b = fc.load_actor(shared_face("ict-facekit/identity002.obj"))
    morph = fc.Morph(a, b)
    assert morph.correspondence.identity
    assert morph.points_at(0).tobytes() == a.points.tobytes()
    assert morph.points_at(1).tobytes() == b.points.tobytes()
    half = morph.points_at(0.5)
    np.testing.assert_allclose(half, 0.5 * (a.points + b.points), atol=1e-12)
    q = quality(a, half)
    assert q["flipped"] == 0.0 and q["new_degenerate"] == 0


def test_correspondence_round_trip_and_reuse(ada_bruno):
    ada, bruno, morph = ada_bruno
    back = Correspondence.from_arrays(morph.correspondence.to_arrays(), bruno)
    np.testing.assert_array_equal(back.fitted, morph.correspondence.fitted)
    np.testing.assert_allclose(back.points_on_b, morph.correspondence.points_on_b, atol=1e-12)
    again = fc.Morph(ada, bruno, correspondence=back)
    assert again.points_at(0.3).tobytes() == morph.points_at(0.3).tobytes()


def test_topology_b_gives_the_inbetween_in_bs_mesh(ada_bruno):
    ada, bruno, _ = ada_bruno
    other = fc.Morph(ada, bruno, topology="b")
    assert other.at(0.5).n_vertices == bruno.n_vertices
    assert other.points_at(1.0).tobytes() == bruno.points.tobytes()


def test_cancel_stops_the_registration():
    ada, bruno = fc.builtin_actor("ada"), fc.builtin_actor("bruno")
    seen = []
    with pytest.raises(Cancelled):
        fc.Morph(ada, bruno, progress=seen.append, cancel=lambda: len(seen) >= 2)
    assert seen and seen[0] <= 0.1


def test_grid_method_is_the_designs_pipeline():
    ada, bruno = fc.builtin_actor("ada"), fc.builtin_actor("bruno")
    morph = fc.Morph(ada, bruno, method="grid", planes=24, m=40)
    assert isinstance(morph, fc.GridMorph) and morph.shape == (24, 40) or morph.shape[1] == 40
    with pytest.raises(fc.FaceError, match="method"):
        fc.Morph(ada, bruno, method="warp")
