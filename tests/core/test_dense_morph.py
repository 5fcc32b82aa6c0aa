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
    # slivers' edges (under a tenth of the median edge, a few in the real scans) are left out of
    # the stretch: a hundredth of a millimetre on them reads as a huge ratio
    real = la > 0.1 * np.median(la)
    return {"flipped": float(((na * nb).sum(axis=1) < 0)[live].mean()),
            "new_degenerate": int((live & (area_b <= tiny)).sum()),
            "stretch": float((lb[real] / la[real]).max())}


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


@pytest.fixture(scope="module")
def bruno_nose(ada_bruno):
    """ada with bruno's nose, bruno registered onto ada afresh."""
    ada, bruno, _ = ada_bruno
    return fc.compose(ada, {"nose": bruno})


def test_compose_keeps_the_base_mesh_whole(ada_bruno, bruno_nose):
    ada, bruno, _ = ada_bruno
    composed = bruno_nose
    assert np.array_equal(composed.faces, ada.faces) and len(composed.regions["lips"]) == len(ada.regions["lips"])
    nose = fc.face_bands(ada)["nose"].mask()
    forehead = fc.face_bands(ada)["forehead"].mask()
    assert np.abs(composed.points[nose] - ada.points[nose]).max() > 1.0
    assert np.abs(composed.points[forehead] - ada.points[forehead]).max() < 0.05


def test_compose_reuses_a_prepared_morph(ada_bruno, bruno_nose):
    """A prepared morph of the base onto a source stands for that source's registration: with
    it, a Cancel that is always set stops nothing (no registration runs) and the result is the
    composition computed afresh; without it, the registration starts and is cancelled."""
    ada, bruno, morph = ada_bruno
    always = lambda: True   # noqa: E731
    reused = fc.compose(ada, {"nose": bruno}, morphs=[morph], cancel=always)
    np.testing.assert_array_equal(reused.points, bruno_nose.points)
    with pytest.raises(Cancelled):
        fc.compose(ada, {"nose": bruno}, cancel=always)
    # a morph of another base, or onto another actor, is not taken for bruno's
    with pytest.raises(Cancelled):
        fc.compose(ada, {"nose": bruno.replace(name="bruno")}, morphs=[morph], cancel=always)
    with pytest.raises(fc.FaceError, match="dense Morphs"):
        fc.compose(ada, {"nose": bruno}, morphs=["bruno"])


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


@pytest.mark.parametrize("scale_a, scale_b, t", [(1e308, 1.7e308, 1.5),     # the ends finite, a caricature overflows
                                                 (1.7e308, -1.7e308, 0.5),  # B' - A itself overflows
                                                 (1e300, 1.2e300, 1.5)])    # far from the limit: finite, no check
def test_an_inbetween_is_finite_or_a_clear_error(scale_a, scale_b, t):
    # morph.at checks finiteness only when the ends come near float64's limit
    tri = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    a, b = fc.Actor(tri * scale_a, [[0, 1, 2]]), fc.Actor(tri * scale_b, [[0, 1, 2]])
    morph = fc.Morph(a, b)
    with np.errstate(over="ignore", invalid="ignore"):
        finite = np.isfinite(tri * scale_a + t * (tri * scale_b - tri * scale_a)).all()
    if finite:
        assert np.isfinite(morph.at(t).points).all()
    else:
        with pytest.raises(fc.FaceError, match="non-finite"):
            morph.at(t)


def test_an_inbetween_is_numpys_blend_bit_for_bit(ada_bruno):
    """``at`` blends in one compiled pass, rounded as numpy's delta * t + start: the points, the
    colours and the baked light (ICT's, on its own mesh: nora), both topologies."""
    ada, bruno, morph = ada_bruno
    ict, nora = fc.builtin_actor("ict"), fc.builtin_actor("nora")
    for a, b, m in ((ada, bruno, morph), (ict, nora, fc.Morph(ict, nora))):
        end = m.at(1.0)
        for t in (0.3, 0.77, 1e-9):
            at = m.at(t)
            assert at.points.tobytes() == ((m.correspondence.fitted - a.points) * t + a.points).tobytes()
            assert at.colors.tobytes() == ((end.colors - a.colors) * t + a.colors).tobytes()
            if a.shading is not None:
                assert at.shading.tobytes() == ((end.shading - a.shading) * t + a.shading).tobytes()
    assert ict.shading is not None
    back = fc.Morph(ict, nora, topology="b")     # nora's mesh, from 1 (nora) to 0 (ict): t' = 1 - t
    at = back.at(0.3)
    assert at.points.tobytes() == ((ict.points - nora.points) * 0.7 + nora.points).tobytes()


def test_correspondence_round_trip_and_reuse(ada_bruno):
    ada, bruno, morph = ada_bruno
    back = Correspondence.from_arrays(morph.correspondence.to_arrays(), bruno)
    np.testing.assert_array_equal(back.fitted, morph.correspondence.fitted)
    np.testing.assert_allclose(back.points_on_b, morph.correspondence.points_on_b, atol=1e-12)
    again = fc.Morph(ada, bruno, correspondence=back)
    assert again.points_at(0.3).tobytes() == morph.points_at(0.3).tobytes()


def test_a_saved_project_keeps_the_correspondence(ada_bruno, tmp_path, monkeypatch):
    """The morph record carries the fit (bytes, stored as blobs): a reopened project prepares
    the same morph at once while both faces are unchanged, and registers again once one is edited."""
    from facecore.interpolation import morph as morph_module

    ada, bruno, morph = ada_bruno
    record = morph.record()
    assert record == morph.record()                                  # byte for byte, every time
    path = tmp_path / "morph.hfp"
    fc.save_project(fc.Project([ada, bruno], extras={"morph": record}), path)
    project = fc.load_project(path)
    registered = []
    real = morph_module.correspond
    monkeypatch.setattr(morph_module, "correspond", lambda *a, **k: registered.append(1) or real(*a, **k))
    again = fc.Morph.from_record(project, project.extras["morph"])
    assert not registered and again.points_at(0.4).tobytes() == morph.points_at(0.4).tobytes()
    np.testing.assert_array_equal(again.correspondence.covered, morph.correspondence.covered)
    nose = ada.points[ada.landmarks["nose_tip"]]
    edited = fc.apply_transform(project.actors["ada"], "guided_translation", fc.select_region(ada, "nose"),
                                a=nose, b=nose + [0.0, 0.0, 2.0], percent=1.0)
    changed = fc.Project([edited, project.actors["bruno"]], extras=project.extras)
    fc.Morph.from_record(changed, project.extras["morph"])
    assert registered == [1]
    damaged = {**record, "fit": {**record["fit"], "fitted": record["fit"]["fitted"][:-8]}}
    with pytest.raises(fc.FaceError, match="damaged"):
        fc.Morph.from_record(fc.Project([ada, bruno]), damaged)


def test_eyes_keep_their_own_colours_on_a_face_without_eyeballs(ada_bruno):
    """A's separate parts that correspond to B's skin (B has no eyeballs: a scan) keep A's
    colours to the end, irises stay irises; the skin takes B's colours."""
    from facecore.topology import actor_components

    ada, bruno, _ = ada_bruno
    labels = actor_components(bruno)
    skin_only = bruno.subset(fc.Region(np.flatnonzero(labels == np.argmax(np.bincount(labels))), bruno.n_vertices))[0]
    morph = fc.Morph(ada, skin_only)
    iris = ada.regions["left_eyeball"].indices
    end = morph.at(1.0).colors
    np.testing.assert_array_equal(end[iris], ada.colors[iris])
    skin = morph.correspondence.covered
    assert np.abs(end[skin] - ada.colors[skin]).max() > 0.05          # the skin does change colour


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


def test_the_fits_solvers_solve_its_systems():
    """The fit's sparse solves on a Laplacian-regularised least-squares system like the fit's:
    the symmetric factorisation (relaxed and pulled-back patches) to rounding, and the block
    conjugate gradients (the annealed fit) to their tolerance."""
    import trimesh
    from scipy import sparse

    from facecore.interpolation.correspondence import (
        _factorize,
        _laplacian,
        conjugate_gradients,
    )

    sphere = trimesh.creation.icosphere(subdivisions=4, radius=80.0)
    actor = fc.Actor(sphere.vertices, sphere.faces, name="ball")
    lap = _laplacian(actor, np.ones(actor.n_vertices, dtype=bool))
    rng = np.random.default_rng(3)
    data = (rng.random(actor.n_vertices) < 0.7).astype(float)
    smooth = (0.3 * (lap.T @ lap)).tocsr()
    system = (smooth + sparse.diags(data + 1e-3)).tocsr()
    rhs = smooth @ actor.points + data[:, None] * (actor.points + rng.normal(0, 1.0, actor.points.shape))
    scale = np.abs(rhs).max()
    exact = _factorize(system)(rhs)
    assert np.abs(system @ exact - rhs).max() < 1e-10 * scale
    found = conjugate_gradients(system, rhs, actor.points.copy(), rtol=1e-10, maxiter=2000)
    assert np.abs(found - exact).max() < 1e-6 * scale
    # the compiled solver is numpy's, step for step: the same solution bit for bit, stopped by
    # its tolerance or after a few iterations
    from reference import conjugate_gradients_v0

    guess = actor.points + rng.normal(0, 0.5, actor.points.shape)
    for rtol, maxiter in ((1e-5, 300), (1e-5, 7), (1e-12, 40)):
        ours = conjugate_gradients(system, rhs, guess, rtol=rtol, maxiter=maxiter)
        assert np.array_equal(ours, conjugate_gradients_v0.conjugate_gradients(system, rhs, guess, rtol, maxiter))
    with pytest.raises(fc.FaceError, match=r"\(n, 3\)"):
        conjugate_gradients(system, rhs[:, :2], guess[:, :2])


def test_grid_method_is_the_designs_pipeline():
    ada, bruno = fc.builtin_actor("ada"), fc.builtin_actor("bruno")
    morph = fc.Morph(ada, bruno, method="grid", planes=24, m=40)
    assert isinstance(morph, fc.GridMorph) and morph.shape == (24, 40) or morph.shape[1] == 40
    with pytest.raises(fc.FaceError, match="method"):
        fc.Morph(ada, bruno, method="warp")


# -- the real pairs of the dense-morph issue, both faces normalised into millimetres ---------------
def _real(name: str) -> fc.Actor:
    if name == "ict":
        return fc.load_actor(shared_face("ict-facekit/generic_neutral_mesh.obj"), normalize=True)
    if name == "ict_face":   # ICT's face area (vertices 0-9408), for the MediaPipe mask
        ict = _real("ict")
        return ict.subset(fc.Region(np.arange(9409), ict.n_vertices))[0]
    if name == "lee":
        return fc.load_actor(shared_face("lee-perry-smith-head/LeePerrySmith.glb"), normalize=True)
    if name == "mediapipe":
        return fc.load_actor(shared_face("mediapipe-face-geometry/canonical_face_model.obj"), normalize=True)
    if name.startswith("ict_id"):   # ICT's identities share the generic mesh
        return fc.load_actor(shared_face(f"ict-facekit/identity{name[-3:]}.obj"), normalize=True)
    if name == "makehuman_head":
        body = fc.load_actor(shared_face("makehuman-hm08/base.obj"), normalize=True)
        return fc.crop_head(body)[0]
    return fc.builtin_actor(name)


_REAL: dict = {}


def real_pair(a_name, b_name):
    if (a_name, b_name) not in _REAL:
        a, b = _real(a_name), _real(b_name)
        _REAL[(a_name, b_name)] = (a, b, fc.Morph(a, b))
    return _REAL[(a_name, b_name)]


def _short(reason):
    return pytest.mark.xfail(strict=True, reason=reason)


# Each pair against the bounds. Those still short of them say by how much (measured), so
# the test turns red the day they are met and the mark can go.
REAL_PAIRS = [
    pytest.param(("ict", "lee")),              # none flipped, edges up to 2.2 times their length
    pytest.param(("ict_face", "mediapipe")),   # none flipped, edges up to 1.8 times
    pytest.param(("makehuman_head", "ict")),   # none flipped, edges up to 3.2 times
    pytest.param(("ada", "ict")),              # none flipped, edges up to 2.9 times
]
PAIR_IDS = ["ict-lee", "ict_face-mediapipe", "makehuman_head-ict", "ada-ict"]


@pytest.mark.slow
@pytest.mark.parametrize("pair", REAL_PAIRS, ids=PAIR_IDS)
def test_real_pairs_fit_and_stay_clean(pair):
    a, b, morph = real_pair(*pair)
    assert morph.at(0) is a
    c = morph.correspondence
    covered = c.covered
    height = float(np.ptp(b.points[:, 1]))
    assert c.distance[covered].mean() <= 0.5, "mean distance to B (mm)"
    assert np.percentile(c.distance[covered], 95) <= 2.0, "95th percentile (mm)"
    iod = fc.detect_landmarks(b).interocular()
    assert np.median(c.landmark_gaps) <= 0.02 * iod, "the landmark pairs end on each other"
    for t in (0.25, 0.5, 0.75, 1.0):
        q = quality(a, morph.points_at(t))
        assert q["flipped"] <= 0.0005 and q["new_degenerate"] == 0 and q["stretch"] <= 4.0, (t, q, height)


# Coverage "where B has a face" (facecore.interpolation.coverage): A's skin inside its face oval
# (MediaPipe's contour) that a front view in the face's frame shows, outside the eye and mouth
# openings and A's own lids where B's eyes are closed, and not matched onto B's open border.
# Pairs short of 95 % say by how much (measured).
COVERAGE_PAIRS = [("ict", "lee"), ("ict_face", "mediapipe"), ("makehuman_head", "ict"), ("ada", "ict"), ("ada", "bruno"),
                  ("ict_id000", "ict_id002")]
COVERAGE_SHORT: dict = {}   # none now: ICT's face on MediaPipe's mask went 92.5 -> 95.8 % with the ARAP settle


@pytest.mark.slow
@pytest.mark.parametrize("pair", [pytest.param(p, marks=_short(COVERAGE_SHORT[p]) if p in COVERAGE_SHORT else ())
                                  for p in COVERAGE_PAIRS], ids=lambda p: "-".join(p))
def test_real_pairs_cover_the_face(pair, ada_bruno):
    from facecore.interpolation.coverage import face_area, face_coverage

    a, b, morph = ada_bruno if pair == ("ada", "bruno") else real_pair(*pair)
    area = face_area(a)
    assert 0.1 < area[outer_skin(a)].mean() < 0.9      # the face, not the whole head nor nothing
    assert face_coverage(a, b, morph.correspondence) >= 0.95


def test_the_grid_morph_checks_cancel_often_and_stops(ada, bruno):
    """The grid set-up asks ``cancel`` once a plane and between stages: never 0.5 s apart on the
    built-ins (once their edge tables are cached: building those is one vectorised step), and a
    True stops it with Cancelled; the progress reaches 1 when it runs through."""
    import time

    asked, fractions = [], []

    def cancel():
        asked.append(time.perf_counter())
        return False

    fc.Morph(ada, bruno, method="grid", planes=24, m=40)   # the faces' edge tables, computed once per actor
    fc.Morph(ada, bruno, method="grid", planes=24, m=40, progress=fractions.append, cancel=cancel)
    assert len(asked) > 2 * 24 and np.diff(asked).max() < 0.5
    assert fractions[0] == 0.0 and fractions[-1] == 1.0 and fractions == sorted(fractions)
    with pytest.raises(Cancelled, match="cancelled"):
        fc.Morph(ada, bruno, method="grid", planes=24, m=40, cancel=lambda: len(asked) > 0 and asked.pop() > 0)
    calls = []
    with pytest.raises(Cancelled):
        fc.compose_grid(ada, {"nose": bruno}, planes=24, m=40, cancel=lambda: calls.append(1) or len(calls) > 5)
