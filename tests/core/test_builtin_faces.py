"""The realistic built-ins: ICT-FaceKit's head, its people and face space, the Lee Perry-Smith scan."""
import time

import numpy as np
import pytest

import facecore as fc
from facecore import builtin, ict
from facecore.animation.arkit import PROCEDURE_TARGETS
from facecore.scan_mouth import front_depth
from facecore.selection import rgb_to_hsv
from facecore.topology import actor_components

from facehelpers import shared_face


@pytest.fixture(scope="module")
def ict_actor():
    return fc.builtin_actor("ict")


@pytest.fixture(scope="module")
def space():
    return fc.FaceSpace()


def test_the_list_opens_on_real_people():
    assert fc.builtin_actors() == ["ict", "nora", "omar", "lee", "ada", "bruno"]


def _clear_caches():
    for cache in (builtin._ict_base, builtin._ict_paint, ict.ict_targets, ict.identity_modes, ict._mode_matrix):
        cache.cache_clear()


@pytest.mark.parametrize("name", ["ict", "nora", "omar", "lee", "ada"])
def test_each_builtin_loads_in_under_half_a_second(name):
    """From cold caches; a face-space person after the neutral head it shares everything but its
    points and colours with (the editor opens them together)."""
    best = np.inf
    for _ in range(3):     # the best of three: the machine is shared
        _clear_caches()
        if name in builtin.ICT_PEOPLE:
            fc.builtin_actor("ict")
        start = time.perf_counter()
        fc.builtin_actor(name)
        best = min(best, time.perf_counter() - start)
    assert best < 0.5, f"{name} took {best:.2f} s"


def test_ict_is_in_the_project_frame(ict_actor):
    a = ict_actor
    p = a.points
    for side, sign in (("left", 1), ("right", -1)):
        sclera = p[a.regions[f"{side}_sclera"].indices]
        centre = ict._sphere_centre(sclera)
        assert abs(centre[1]) < 0.5                   # eye level at y = 0
        assert sign * centre[0] > 25                  # the actor's left is +X
        assert 14 < np.linalg.norm(sclera - centre, axis=1).mean() < 18   # ICT's 3 cm eyeballs, in mm
    nose = p[a.landmarks["nose_tip"]]
    assert nose[0] == 0 and nose[2] > p[a.regions["face"].indices, 2].max() - 1   # looks +Z, on x = 0
    assert 200 < np.ptp(p[:, 1]) < 400
    pupils = p[a.landmarks["left_pupil"]] - p[a.landmarks["right_pupil"]]
    assert 55 < pupils[0] < 70                         # an adult's interpupillary distance
    mirror = fc.symmetry_map(a)
    error = np.linalg.norm(a.points[mirror] * [-1, 1, 1] - a.points, axis=1)
    assert error.max() < 0.3 and (error > 0).sum() < 120     # mirror partners for symmetric editing


def test_ict_parts_are_the_documented_ranges(ict_actor):
    counts = {"face": 9409, "head_and_neck": 1839, "mouth_socket": 2046, "gums_and_tongue": 2977, "teeth": 4412,
              "left_eyeball": 1570, "right_eyeball": 1570, "left_sclera": 770, "left_iris": 800,
              "left_lacrimal_fluid": 204, "left_eye_occlusion": 152, "left_eyelashes": 684, "right_eyelashes": 684}
    for name, n in counts.items():
        assert len(ict_actor.regions[name]) == n, name
    parts = [r for n, r in ict_actor.regions.items() if n in ict.PARTS and not n.endswith(("sclera", "iris"))]
    assert sum(len(r) for r in parts) == ict_actor.n_vertices   # the parts tile the mesh


def test_ict_colours_are_believable(ict_actor):
    a = ict_actor
    c = a.shown_colors              # as the face is shown: the paint under its baked light
    hsv = rgb_to_hsv(c)
    region = lambda name: a.regions[name].indices
    lips = a.regions["lips"].indices[a.regions["lips"].weights > 0.9]
    skin = np.setdiff1d(region("face"), a.regions["lips"].indices)
    assert 200 < len(lips) < 2000
    assert np.median(hsv[lips, 1]) > np.median(hsv[skin, 1]) + 0.1    # lips redder than the skin
    assert np.median(c[lips, 0] - c[lips, 1]) > np.median(c[skin, 0] - c[skin, 1])
    paint = builtin._ict_paint()
    ball = region("left_eyeball")
    white = ball[~paint["left_iris"] & (paint["occlusion"][ball] > 0.3)]   # what the lids leave in sight
    assert len(white) > 30 and c[white].min(axis=1).mean() > 0.75      # the sclera is white
    iris = c[region("left_eyeball")]
    assert (iris.sum(axis=1) < 0.3).sum() > 5                          # a dark pupil
    blue = iris[(iris[:, 2] > iris[:, 0] + 0.1)]
    assert len(blue) > 20                                              # a coloured iris
    teeth = region("teeth")
    front_teeth = teeth[a.points[teeth, 2] > a.points[teeth, 2].max() - 3]
    assert np.median(c[front_teeth], axis=0).min() > 0.8                # off-white teeth
    gums = region("gums_and_tongue")
    lit = gums[c[gums].sum(axis=1) >= np.percentile(c[gums].sum(axis=1), 90)]
    assert (c[lit, 0] > 1.6 * c[lit, 1]).all() and c[lit].sum(axis=1).min() > 0.3   # pink-red gums and tongue
    lashes = region("left_eyelashes")
    upper = lashes[a.points[lashes, 1] > a.points[lashes, 1].mean()]
    lower = np.setdiff1d(lashes, upper)
    assert np.percentile(c[upper].sum(axis=1), 20) < 0.8                # dark upper lashes at their roots
    # the sparse lower lashes only shade the lid (their solid card read as a bruise)
    assert np.percentile(c[lower].sum(axis=1), 5) > 0.45 * np.median(c[skin].sum(axis=1))


def test_ict_mouth_inside_darkens_towards_the_back(ict_actor):
    """A real mouth's inside is dark red going to near black at the back (ICT's flat pink socket
    and tongue read as a rubber mask's): ambient occlusion is baked as the actor's shading, the
    front teeth white, the molars grey, the back of the socket nearly black."""
    a = ict_actor
    p, c = a.points, a.shown_colors
    socket = a.regions["mouth_socket"].indices
    back = socket[p[socket, 2] < np.percentile(p[socket, 2], 30)]
    assert c[back].sum(axis=1).max() < 0.15
    teeth = a.regions["teeth"].indices
    top = p[teeth, 2].max()
    front, molars = teeth[p[teeth, 2] > top - 3], teeth[p[teeth, 2] < top - 25]
    assert np.median(c[front].sum(axis=1)) > 2.2
    assert np.median(c[molars].sum(axis=1)) < 0.4 * np.median(c[front].sum(axis=1))
    tongue = a.regions["gums_and_tongue"].indices
    deep = tongue[p[tongue, 2] < top - 30]
    assert np.median(c[deep].sum(axis=1)) < 0.2
    seen = tongue[p[tongue, 2] > top - 12]                      # the tip of the tongue: dark red
    rgb = np.median(c[seen], axis=0)
    assert rgb[0] > 1.5 * rgb[1] and rgb.sum() < 1.2


def test_ict_side_teeth_sit_in_the_cheeks_shadow(ict_actor):
    """Past the front teeth the teeth are in the cheeks' shadow: lit through the open mouth,
    their cusps beside unlit hollows read as a jagged white heap from three-quarter view (99th
    percentile of their light 0.78 at 15-20 mm behind the front teeth, now 0.4 of the front's)."""
    a = ict_actor
    teeth = a.regions["teeth"].indices
    z = a.points[teeth, 2]
    shown = a.shown_colors[teeth].sum(axis=1)
    front = np.median(shown[z > z.max() - 1.5])
    assert front > 2.2                                             # the front teeth stay white
    for near, far in ((8, 15), (15, 25), (25, 60)):
        band = (z < z.max() - near) & (z >= z.max() - far)
        assert np.percentile(shown[band], 99) < 0.4 * front, (near, far)


def test_ict_nostrils_are_darker_than_the_skin(ict_actor):
    """Inside the nostrils the skin goes dark (a shallow pink pit before the occlusion)."""
    a = ict_actor
    p, c = a.points, a.shown_colors
    tip = p[a.landmarks["nose_tip"]]
    face = a.regions["face"].indices
    rel = p[face] - tip
    nostrils = face[(np.abs(rel[:, 0]) > 3) & (np.abs(rel[:, 0]) < 14) & (rel[:, 1] > -22) & (rel[:, 1] < -4)
                    & (rel[:, 2] > -25) & (rel[:, 2] < -3)]
    skin = np.median(c[face].sum(axis=1))
    assert len(nostrils) > 50
    for side in (-1, 1):
        one = nostrils[np.sign(p[nostrils, 0]) == side]
        assert np.percentile(c[one].sum(axis=1), 5) < 0.5 * skin


def test_ict_face_detection_reads_the_paint_not_the_light(ict_actor):
    """ICT's ambient occlusion is its shading, apart from its colours: the face detection (which
    rigs ICT and registers it onto scans) renders the paint, so ICT's landmarks are the same
    with the light or without it. Baked into the colours, the darker nostrils and mouth corners
    moved them (378 of the 468 by over 0.5 mm, the mean 1.2 mm) and the registration of ICT
    onto ada missed its bounds."""
    from facecore.face.detect import detect_landmarks

    a = ict_actor
    assert a.shading is not None and a.shading.min() < 0.1          # the back of the mouth: dark
    unlit = detect_landmarks(a.replace(shading=None)).points
    np.testing.assert_array_equal(detect_landmarks(a).points, unlit)
    baked = detect_landmarks(a.replace(colors=a.shown_colors, shading=None)).points
    assert np.linalg.norm(baked - unlit, axis=1).mean() > 0.5


def test_ict_lash_cards_face_one_way(ict_actor):
    """Each lash card is wound one way: every lash triangle agrees with the vertex normals at its
    corners (a few triangles of a card wound the other way turned the normals where they met
    backwards, black specks at the lashes' tips), and the upper cards face down and forward,
    towards a camera at eye level."""
    from facecore.topology import vertex_normals

    a = ict_actor
    p, f = a.points, np.asarray(a.faces)
    corners = vertex_normals(p, f)[f].sum(axis=1)
    normal = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    for side in ("left", "right"):
        lash = a.regions[f"{side}_eyelashes"].indices
        cards = np.isin(f, lash).all(axis=1)
        assert cards.sum() > 1000
        assert ((normal[cards] * corners[cards]).sum(axis=1) > 0).all(), side
        upper = cards & (p[f].mean(axis=1)[:, 1] > p[lash, 1].mean())
        assert normal[upper, 1].sum() < 0 < normal[upper, 2].sum(), side


def test_people_are_visibly_different_builds(ict_actor):
    nora, omar = fc.builtin_actor("nora"), fc.builtin_actor("omar")
    np.testing.assert_array_equal(nora.faces, ict_actor.faces)
    assert set(nora.targets) == set(ict_actor.targets) and nora.targets["jawOpen"] is ict_actor.targets["jawOpen"]
    width = lambda a: np.ptp(a.points[a.regions["face"].indices, 0])
    height = lambda a: np.ptp(a.points[a.regions["face"].indices, 1])
    ratio = lambda a: width(a) / height(a)
    assert abs(ratio(nora) - ratio(omar)) > 0.03
    assert np.abs(nora.points - omar.points).max() > 10
    assert np.linalg.norm(nora.colors[0] - omar.colors[0]) > 0.2         # skin tones differ


def test_lee_is_a_millimetre_scan_in_the_frame():
    """The scan's 9,279 vertices, then the teeth and tongue added behind its lips."""
    lee = fc.builtin_actor("lee")
    added = np.r_[lee.regions["teeth"].indices, lee.regions["tongue"].indices]
    assert lee.n_vertices == 9279 + len(added) and np.array_equal(np.sort(added), np.arange(9279, lee.n_vertices))
    tip, chin = lee.points[lee.landmarks["nose_tip"]], lee.points[lee.landmarks["chin"]]
    assert 2.2 * np.linalg.norm(tip - chin) == pytest.approx(120.0, rel=0.05)
    assert abs(tip[0]) < 3 and tip[1] < 0
    assert {p.name for p in fc.validate_rig(lee)} <= {"left_eyeball", "right_eyeball"}   # only the eyes lack


def _edges(actor):
    f = actor.faces
    return np.unique(np.sort(np.r_[f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]], axis=1), axis=0)


def test_lee_blinks_without_tearing_the_brow():
    """Lee's eyes are nearly shut (1.5-2 mm between the detected lid margins seen from the
    front); a blink closes them and leaves the brow whole: the lid regions stay below the brow
    landmarks, and no edge above the eyes stretches by half (the old rig's upper lid reached
    the brow and tore it, stretching edges there 1.9 times)."""
    from facecore.animation.rig import lid_margins

    lee = fc.builtin_actor("lee")
    p, e = lee.points, _edges(lee)
    rest = np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1)
    for side in ("left", "right"):
        brow_y = min(p[lee.landmarks[f"{side}_brow_{k}"], 1] for k in ("inner", "middle", "outer"))
        for lid in ("upper", "lower"):
            region = lee.regions[f"{side}_{lid}_eyelid"]
            assert len(region) > 50 and p[region.indices, 1].max() < brow_y - 1, (side, lid)
        shut = fc.apply_parameters(lee, {f"{side.upper()}_EYELID": 1.0})
        stretch = np.linalg.norm(shut[e[:, 0]] - shut[e[:, 1]], axis=1) / rest
        sign = 1 if side == "left" else -1
        above = (sign * p[e[:, 0], 0] > 5) & (p[e[:, 0], 1] > 5) & (p[e[:, 0], 1] < brow_y + 30)
        assert stretch[above].max() < 1.5, (side, stretch[above].max())
        upper, lower = lid_margins(lee, side)
        between = np.abs(p[upper, 0] - p[lee.landmarks[f"{side}_eye_inner"], 0]) > 0.5   # (not round the caruncle)
        upper = upper[between & (sign * (p[upper, 0] - p[lee.landmarks[f"{side}_eye_inner"], 0]) > 0)]

        def opening(q):
            """mm: seen from the front, the highest upper margin vertex above the lower margin's
            polyline (its distance from the nearest point of it, negative below it). Skin
            bridges Lee's margins, his upper lid in front: shut, it overlaps the lower one, and
            the two margins stay apart in depth (what a 3D distance measured)."""
            a, b, v = q[lower[:-1], :2], q[lower[1:], :2], q[upper][:, None, :2]
            t = np.clip(((v - a) * (b - a)).sum(-1) / np.maximum(((b - a) ** 2).sum(-1), 1e-12), 0, 1)
            near = a + t[..., None] * (b - a)
            d = np.linalg.norm(v - near, axis=-1)
            nearest = near[np.arange(len(upper)), d.argmin(axis=1)]
            return (np.sign(q[upper, 1] - nearest[:, 1]) * d.min(axis=1)).max()

        assert 1.0 < opening(p) < 4.0                       # the scan's eyes are nearly shut
        assert opening(shut) < 0.1 * opening(p), (side, opening(shut), opening(p))
        half = fc.apply_parameters(lee, {f"{side.upper()}_EYELID": 0.5})
        assert 0.3 * opening(p) < opening(half) < 0.7 * opening(p)


def _flipped(actor: fc.Actor, points: np.ndarray, faces: np.ndarray) -> int:
    """How many of the triangles ``faces`` (K, 3) turned more than 90 degrees from the actor's
    rest shape with ``points`` (V, 3)."""
    def normals(q):
        return np.cross(q[faces[:, 1]] - q[faces[:, 0]], q[faces[:, 2]] - q[faces[:, 0]])
    return int(((normals(points) * normals(actor.points)).sum(axis=1) < 0).sum())


@pytest.mark.parametrize("name", ["lee", "ada", "bruno"])
def test_a_blink_folds_no_lid_triangle(name):
    """Closing lids turn their skin by a few degrees: no triangle with a corner on a lid turns
    over (more than 90 degrees), at half and at full blink. Zero, not a small number: a
    triangle turned over shows its back, drawn dark, and 13 on each of Lee's shut eyes (his
    crease walls turned past the still skin at the crease's bottom, the overhanging lid's strip
    flattened edge-on by the lids' depth step, skin by the inner corners turning beside skin
    that stayed) were the dark notches seen near his inner corners."""
    actor = fc.builtin_actor(name)
    for side in ("left", "right"):
        weight = np.zeros(actor.n_vertices)
        for lid in ("upper", "lower"):
            region = actor.regions[f"{side}_{lid}_eyelid"]
            weight[region.indices] = np.maximum(weight[region.indices], region.weights)
        faces = actor.faces[(weight[actor.faces] > 0).any(axis=1)]
        assert len(faces) > 250
        for amount in (0.5, 1.0):
            shut = fc.apply_parameters(actor, {f"{side.upper()}_EYELID": amount})
            assert _flipped(actor, shut, faces) == 0, (side, amount)


def test_lee_lips_are_coloured_inside_their_detected_outline():
    """The scan ships without its texture: the lip colour fills the detected outer lip contour
    (the landmarks the build records are the detector's on this mesh: detected again, on the
    coloured head, its points are within 2.5 mm of them), skin outside it."""
    lee = fc.builtin_actor("lee")
    found = fc.detect_landmarks(lee)
    for part in ("upper", "lower"):
        marks = lee.points[[lee.landmarks[f"outer_{part}_lip_{k}"] for k in range(11)]]
        assert np.linalg.norm(marks - found.group(f"outer_{part}_lip"), axis=1).max() < 2.5   # mm
    p, c = lee.points, lee.colors
    d = builtin.polygon_distance(p[:, :2], builtin.lip_outline(lee))
    # the skin a front view shows (the lips' inner walls, the mouth's bag, teeth and tongue
    # behind them have colours of their own: test_lee_opens_his_mouth_onto_its_inside)
    labels = actor_components(lee)
    skin_faces = lee.faces[(labels[lee.faces] == labels[lee.landmarks["nose_tip"]]).all(axis=1)]
    front = (labels == labels[lee.landmarks["nose_tip"]]) & (p[:, 2] > p[lee.landmarks["upper_lip"], 2] - 10)
    near = np.flatnonzero(front & (np.abs(d) < 12.0))
    front[near[p[near, 2] < front_depth(p, skin_faces, p[near]) - 0.3]] = False
    lip = 0.2 * np.asarray(builtin.SCAN_SKIN) + 0.8 * np.asarray(ict.LIP_COLOR)
    inside, outside = front & (d < -1.0), front & (d > 1.0)
    assert inside.sum() > 40
    assert np.abs(c[inside] - lip).max() < 0.03
    assert np.abs(c[outside] - builtin.SCAN_SKIN).max() < 1e-9
    # the outline's own corners: the colour reaches the mouth corners and not past them
    right, left = p[lee.landmarks["outer_upper_lip_0"]], p[lee.landmarks["outer_upper_lip_10"]]
    red = front & (np.abs(c - builtin.SCAN_SKIN).max(axis=1) > 0.05)
    assert right[0] - 1.0 < p[red, 0].min() and p[red, 0].max() < left[0] + 1.0


def test_ict_targets_are_its_57_shapes_in_millimetres(ict_actor):
    assert len(ict_actor.targets) == 57 and "jawOpen" in ict_actor.targets and "cheekRaiser_R" in ict_actor.targets
    data = np.load(shared_face("ict-facekit/ict_facekit_shapes.npz"))
    for name in ("jawOpen", "eyeBlink_L", "mouthSmile_R"):
        idx = data[f"expr/{name}/indices"]
        np.testing.assert_allclose(ict_actor.targets[name][idx], data[f"expr/{name}/deltas"] * 10, atol=0.02)


def _displacement_and_artist(actor, procedure, sign):
    positive, negative, scale = PROCEDURE_TARGETS[procedure]
    values = {procedure: sign * 1.0}
    artist = sum(f * np.asarray(actor.targets[t]) for t, f in (positive if sign > 0 else negative))
    if scale == "VERTICAL_JAW":
        values["VERTICAL_JAW"] = 1.0
        artist = artist + actor.targets["jawOpen"]
    moved = fc.apply_parameters(actor, values) - actor.points
    keep = np.ones(actor.n_vertices, dtype=bool)
    if "_EYE_" in procedure:   # the eyeball turns geometrically as well (ICT's shapes move the lids only)
        for side in ("left", "right"):
            keep[actor.regions[f"{side}_eyeball"].indices] = False
    return moved[keep], artist[keep]


@pytest.mark.parametrize("procedure, sign", [(p, s) for p, (pos, neg, _) in PROCEDURE_TARGETS.items()
                                             for s, chosen in ((1, pos), (-1, neg)) if chosen])
def test_procedures_drive_the_artist_shapes(ict_actor, procedure, sign):
    moved, artist = _displacement_and_artist(ict_actor, procedure, sign)
    r = np.corrcoef(moved.ravel(), artist.ravel())[0, 1]
    assert r >= 0.95
    # at the actor's own basic parameters a procedure at 1 is the artist's shape at 1
    assert np.linalg.norm(moved) == pytest.approx(np.linalg.norm(artist), rel=0.01)


def test_basic_parameters_still_scale(ict_actor):
    a = ict_actor
    ball = a.regions["left_eyeball"].indices
    turn = lambda actor: fc.apply_parameters(actor, {"MOVE_LEFT_EYE_VERTICAL": 1.0})
    wide = a.with_basic_parameters(V_MAX=2 * a.basic_parameters["V_MAX"])
    lid = a.targets["eyeLookUp_L"]
    rows = np.flatnonzero(np.abs(lid).max(axis=1) > 0)
    np.testing.assert_allclose((turn(wide) - a.points)[rows], 2 * lid[rows], atol=1e-9)   # the lids follow twice as far
    iris = a.regions["left_iris"].indices
    rise = lambda actor: turn(actor)[iris, 1].mean() - a.points[iris, 1].mean()
    assert rise(wide) > 1.7 * rise(a) > 0                                               # the eye turns further up
    assert np.abs(turn(a)[ball] - a.points[ball]).max() > 1


def test_blink_closes_the_eye(ict_actor):
    """The landmark issue's criterion: LEFT/RIGHT_EYELID = 1 leaves at most 0.15 of the opening,
    measured between ICT's upper and lower lid vertices."""
    a = ict_actor
    closed = fc.apply_parameters(a, {"LEFT_EYELID": 1.0, "RIGHT_EYELID": 1.0})
    for side in ("left", "right"):
        up, lo = a.landmarks[f"{side}_upper_eyelid"], a.landmarks[f"{side}_lower_eyelid"]
        opening = np.linalg.norm(a.points[up] - a.points[lo])
        assert opening > 6
        assert np.linalg.norm(closed[up] - closed[lo]) <= 0.15 * opening
        lashes = a.regions[f"{side}_eyelashes"].indices
        assert np.abs(closed[lashes] - a.points[lashes]).max() > 5        # the lashes follow the lids


def test_expression_library_is_built_on_the_targets(ict_actor):
    library = fc.expression_library(ict_actor)
    o = dict(library["O"].parameters)
    assert {"mouthFunnel", "jawOpen"} <= set(o)
    points = fc.apply_parameters(ict_actor, o)
    p = lambda pts, k: pts[ict.landmark_vertex(k)]
    width = np.linalg.norm(p(points, 64) - p(points, 60))     # inner lip corners
    height = np.linalg.norm(p(points, 62) - p(points, 66))    # inner lip midpoints
    assert 0.6 < height / width < 1.6                         # O is round
    for name in ("AI", "E", "O", "laugh", "surprise"):
        pts = fc.apply_parameters(ict_actor, dict(library[name].parameters), clamp=True)
        assert np.linalg.norm(p(pts, 62) - p(pts, 66)) > 3    # the open phonemes part the lips


def _clearances(a: fc.Actor) -> dict:
    """Clearances in mm (> 0: apart) of the parts that must not cross: the inner lip margins
    (Multi-PIE 61-63 above 67-65, +1 mm: closed lips touch and press a little at rest), the
    teeth behind the lips' margins, the upper lid margins above the lower ones (-3 mm: an open
    eye), the lids' skin outside the eyeball (+0.6 mm: the lids rest on it)."""
    p = a.points
    lm = lambda k: p[ict.landmark_vertex(k)]
    out = {"lips": min(lm(u)[1] - lm(l)[1] for u, l in ((61, 67), (62, 66), (63, 65))) + 1.0,
           "teeth": min(lm(62)[2], lm(66)[2]) - p[a.regions["teeth"].indices, 2].max() - 0.5}
    lids, skin = [], []
    for upper, lower, side in (((37, 38), (41, 40), "right"), ((43, 44), (47, 46), "left")):
        lids += [lm(u)[1] - lm(l)[1] - 3.0 for u, l in zip(upper, lower)]
        sclera = p[a.regions[f"{side}_sclera"].indices]
        centre = ict._sphere_centre(sclera)
        radius = np.linalg.norm(sclera - centre, axis=1).min()
        face = p[a.regions["face"].indices]
        near = face[np.linalg.norm(face - centre, axis=1) < radius + 4]
        skin.append(np.linalg.norm(near - centre, axis=1).min() - radius + 0.6)
    out["lids"], out["lid_skin"] = min(lids), min(skin)
    return out


def test_twenty_random_faces_never_cross(space):
    assert all(c > 0 for c in _clearances(space.mean).values())
    worst = {}
    for seed in range(20):
        for k, clearance in _clearances(space.sample(seed)).items():
            worst[k] = min(worst.get(k, np.inf), clearance)
    assert all(c > 0 for c in worst.values()), worst


def test_face_space_round_trips(space, ict_actor):
    w = np.zeros(space.n_modes)
    w[:5] = [1.0, -0.5, 0.3, 2.0, -1.0]
    face = space.at(w, "test")
    np.testing.assert_allclose(space.fit(face), w, atol=1e-3)
    np.testing.assert_array_equal(space.mean.points, ict_actor.points)
    np.testing.assert_allclose(space.fit(space.mean), 0, atol=1e-6)
    a, b = space.sample(3), space.sample(3)
    np.testing.assert_array_equal(a.points, b.points)
    assert not np.array_equal(space.sample(4).points, a.points)
    np.testing.assert_allclose(space.fit(space.sample(5, sigma=0)), 0, atol=1e-6)
    twice = space.caricature(face, 2.0)
    np.testing.assert_allclose(space.fit(twice), 2 * w, atol=2e-3)
    np.testing.assert_allclose(space.caricature(face, 0.0).points, ict_actor.points, atol=1e-9)
    opened = fc.apply_parameters(face, {"VERTICAL_JAW": 1.0}) - face.points   # targets are offsets
    np.testing.assert_allclose(opened, fc.apply_parameters(ict_actor, {"VERTICAL_JAW": 1.0}) - ict_actor.points)


def test_face_space_fits_other_meshes_through_a_correspondence(space):
    """A face of the space with its vertices renumbered is another mesh; its correspondence
    (made here by hand: where each ICT vertex went) gives back the weights."""
    from facecore.interpolation.correspondence import Correspondence

    w = np.zeros(space.n_modes)
    w[:4] = [1.5, -1.0, 0.5, 0.8]
    face = space.at(w)
    order = np.random.default_rng(0).permutation(face.n_vertices)
    inverse = np.argsort(order)
    other = fc.Actor(face.points[order], inverse[face.faces], name="renumbered")
    v = face.n_vertices
    corr = Correspondence(face.points, np.zeros(v, int), np.ones((v, 3)) / 3, face.points, np.zeros(v),
                          np.ones(v, bool))
    np.testing.assert_allclose(space.fit(other, corr), w, atol=0.05)
    twice = space.caricature(other, 2.0, name="x", correspondence=corr)
    np.testing.assert_allclose(space.fit(twice), 2 * space.fit(other, corr), atol=1e-3)   # on ICT's mesh


def test_face_space_refuses_bad_input(space):
    with pytest.raises(fc.FaceError, match="must map ICT's mesh"):
        from facecore.interpolation.correspondence import Correspondence
        space.fit(fc.builtin_actor("ada"), Correspondence(*[np.zeros((3, 3))] * 5, np.ones(3, bool)))
    with pytest.raises(fc.FaceError, match="weights must be a 1D array"):
        space.at(np.zeros(space.n_modes + 1))
    with pytest.raises(fc.FaceError, match="sigma must be"):
        space.sample(1, sigma=-1)


def _skin_faces(actor):
    labels = actor_components(actor)
    return actor.faces[(labels[actor.faces] == labels[actor.landmarks["nose_tip"]]).all(axis=1)]


def test_lee_presses_his_lips_without_tearing_the_chin():
    """MBP on Lee: no skin triangle below his lips turns over, none stretches to 2.5 times its
    area, and the lip regions keep to their lips. His mesh is open between the lips (each lip's
    inner wall 36 mm from the other's along the mesh, round a mouth corner): the old build
    took it for a sealed mouth and put the lower lip's margin on the upper lip's inner wall,
    so the rig's upper lip region reached 43 mm down the chin at full weight and MBP tore it
    (69 triangles turned over, one stretched 13 times)."""
    lee = fc.builtin_actor("lee")
    p, marks = lee.points, lee.landmarks
    faces = _skin_faces(lee)
    pressed = fc.apply_parameters(lee, dict(fc.expression_library(lee)["MBP"].parameters))

    def area(q):
        return np.cross(q[faces[:, 1]] - q[faces[:, 0]], q[faces[:, 2]] - q[faces[:, 0]])

    chin = p[faces].mean(axis=1)[:, 1] < p[marks["lower_lip"], 1] - 2.0
    before, after = area(p), area(pressed)
    assert ((before * after).sum(axis=1)[chin] < 0).sum() == 0
    ratio = np.linalg.norm(after, axis=1) / np.linalg.norm(before, axis=1)
    assert ratio.max() < 2.5, ratio.max()                                  # 1.8 measured
    upper, lower = lee.regions["upper_lip"], lee.regions["lower_lip"]
    assert p[upper.indices, 1].min() > p[marks["lower_lip"], 1] - 5.0      # was 43 mm below
    assert p[lower.indices, 1].max() < p[marks["upper_lip"], 1] + 12.0
    assert p[marks["upper_lip"], 1] >= p[marks["lower_lip"], 1] - 0.5      # each on its own lip


def test_lee_opens_his_mouth_onto_its_inside():
    """The scan's own mouth bag (two sheets behind the lips, 60 mm deep) is painted as a mouth's
    inside, dark red going black down the throat (it was skin, and an open mouth showed it
    stretched pink between the lips); teeth and a tongue sit behind the lips, hidden at rest,
    inside the head (behind the skin in front of them). Measured on the numpy rasteriser's
    front view of the mouth (0.2 mm a pixel). The lips' inner walls stand 0.1-0.8 mm apart
    behind their meeting line: shut at rest (``scan_mouth.close_slit``) 10 pixels of teeth
    still show between them, at 11-12 mm either side of the middle (18 before; none at the
    renderer's closest zoom)."""
    from facecore.face.raster import Camera, rasterize, triangle_reach

    lee = fc.builtin_actor("lee")
    p, marks = lee.points, lee.landmarks
    bag = lee.regions["mouth_socket"].indices
    assert len(bag) > 300 and not np.isin(bag, _skin_faces(lee)).any()
    assert lee.colors[bag].sum(axis=1).mean() < 0.5                      # skin's is 2.05
    assert (lee.colors[bag, 0] > 2 * lee.colors[bag, 1]).all()           # red, not grey
    added = {name: lee.regions[name].indices for name in ("upper_teeth", "lower_teeth", "tongue")}
    skin = _skin_faces(lee)
    for name, idx in added.items():   # behind the skin in front of them
        assert (p[idx, 2] < front_depth(p, skin, p[idx]) - 1.0).all(), name
    part = np.zeros(lee.n_vertices, dtype=int)
    for k, name in enumerate(("mouth_socket", "upper_teeth", "lower_teeth", "tongue"), start=1):
        part[lee.regions[name].indices] = k
    library = fc.expression_library(lee)
    for pose, least in (("rest", None), ("AI", 3000), ("O", 1500), ("E", 800)):
        q = p if pose == "rest" else fc.apply_parameters(lee, dict(library[pose].parameters))
        centre = 0.5 * (q[marks["upper_lip"]] + q[marks["lower_lip"]])
        r = rasterize(q, lee.faces, Camera(np.eye(3), centre, 25.0, 240), lee.colors, layers=False,
                      reach=lambda: triangle_reach(q, lee.faces))
        hit = r.triangle >= 0
        seen = np.zeros(hit.shape, dtype=int)
        seen[hit] = part[lee.faces[r.triangle[hit]]].max(axis=1)
        if least is None:   # the shut lips hide the teeth and tongue, but for specks
            assert (seen >= 2).sum() <= 12, np.unique(seen, return_counts=True)
            continue
        assert (seen > 0).sum() > least, (pose, (seen > 0).sum())
        assert (seen == 2).sum() > 100, pose                              # the upper teeth show
        inside = r.image[seen == 1]
        assert inside.sum(axis=1).mean() < 0.6, pose                      # the bag seen is dark
