"""The automatic rig on the detected landmarks, on the real faces in ../shared.

Known answer: ICT FaceKit's artist blink shapes (eyeBlink_L/R.obj) say which of its vertices
are the lid margins; our blink must close the opening between them.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

import facecore as fc
from facecore.cli import main
from facecore.topology import actor_components
from tests.facehelpers import shared_face

ICT = "ict-facekit/generic_neutral_mesh.obj"


def _ict_lid_margin(neutral: fc.Actor, blink: fc.Actor) -> tuple[int, int]:
    """(upper, lower) lid-margin vertices of one eye from ICT's blink shape: an upper-lid skin
    vertex that moves a lot and a lower-lid one that moves little, the pair the artist's blink
    brings closest relative to how far apart they are open."""
    labels = actor_components(neutral)
    skin = labels == np.bincount(labels).argmax()   # the eyelashes and eyeballs are other parts
    moved = np.linalg.norm(blink.points - neutral.points, axis=1) * skin
    uppers = np.flatnonzero(moved > 0.5 * moved.max())
    lowers = np.flatnonzero(skin & (moved < 0.35 * moved.max()) & (moved > 0.02 * moved.max()))
    closed, j = cKDTree(blink.points[lowers]).query(blink.points[uppers])
    opened = np.linalg.norm(neutral.points[uppers] - neutral.points[lowers[j]], axis=1)
    k = int(np.argmin(closed / opened))
    return int(uppers[k]), int(lowers[j[k]])


@pytest.fixture(scope="module")
def raw():
    return fc.load_actor(shared_face(ICT))


@pytest.fixture(scope="module")
def rigged():
    return fc.auto_rig(fc.load_actor(shared_face(ICT), normalize=True))


def test_a_blink_closes_ict_eyes_between_its_own_lid_vertices(raw, rigged):
    actor = rigged
    assert actor.n_vertices == raw.n_vertices   # normalising keeps the numbering
    for side, shape in (("LEFT", "eyeBlink_L.obj"), ("RIGHT", "eyeBlink_R.obj")):
        upper, lower = _ict_lid_margin(raw, fc.load_actor(shared_face(f"ict-facekit/{shape}")))
        opened = np.linalg.norm(actor.points[upper] - actor.points[lower])
        assert 4.0 < opened < 12.0, (side, opened)   # mm: a real eye's opening between lid margins
        blinked = fc.apply_parameters(actor, {f"{side}_EYELID": 1.0})
        points = getattr(blinked, "points", blinked)
        closed = np.linalg.norm(points[upper] - points[lower])
        assert closed <= 0.15 * opened, (side, closed, opened)
        # the eyelashes (separate parts) follow the lids as ICT's artist moves them
        labels = actor_components(raw)
        artist = np.linalg.norm(fc.load_actor(shared_face(f"ict-facekit/{shape}")).points - raw.points, axis=1)
        # (the parts the artist's blink carries nearly whole: the lash strips, not the ring
        # of the eye-occlusion mesh of which only the top moves)
        carried = np.bincount(labels, weights=artist > 0.3 * artist.max()) >= 0.8 * np.bincount(labels)
        carried[np.bincount(labels).argmax()] = False
        lashes = np.flatnonzero(carried[labels] & (artist > 0.3 * artist.max()))
        assert len(lashes) > 200
        ours = np.linalg.norm(points[lashes] - actor.points[lashes], axis=1)
        scale = opened / np.linalg.norm(raw.points[upper] - raw.points[lower])   # ICT's cm -> mm
        assert np.median(ours / (scale * artist[lashes])) > 0.5
        # the other eye stays open
        other = "left" if side == "RIGHT" else "right"
        a, b = actor.landmarks[f"{other}_upper_eyelid"], actor.landmarks[f"{other}_lower_eyelid"]
        assert np.allclose(points[[a, b]], actor.points[[a, b]])


def test_the_rig_takes_its_lid_contours_from_detection(rigged):
    actor = rigged
    found = fc.detect_landmarks(actor)
    for side in ("right", "left"):
        for part in ("upper", "lower"):
            contour = found.vertices[found.groups[f"{side}_{part}_lid"]]
            assert [actor.landmarks[f"{side}_{part}_lid_{k}"] for k in range(len(contour))] == contour.tolist()


def test_the_lips_part_where_icts_jaw_opens_them(raw, rigged):
    """ICT's artist jawOpen shape: near the mouth, what it carries down is lower lip in our
    rig, what it leaves is upper lip."""
    labels = actor_components(raw)
    skin = labels == np.bincount(labels).argmax()
    artist = np.linalg.norm(fc.load_actor(shared_face("ict-facekit/jawOpen.obj")).points - raw.points, axis=1)
    p, marks = rigged.points, rigged.landmarks
    right, left = p[marks["mouth_right"]], p[marks["mouth_left"]]
    near = skin & (np.linalg.norm(p - 0.5 * (right + left), axis=1) < 0.4 * np.linalg.norm(left - right))
    weight = {}
    for name in ("upper_lip", "lower_lip"):
        weight[name] = np.zeros(len(p))
        weight[name][rigged.regions[name].indices] = rigged.regions[name].weights
    opened, stayed = near & (artist > 0.6 * artist.max()), near & (artist < 0.1 * artist.max())
    assert opened.sum() > 100 and stayed.sum() > 100
    assert np.mean(weight["lower_lip"][opened] > weight["upper_lip"][opened]) > 0.97
    assert np.mean(weight["upper_lip"][stayed] > weight["lower_lip"][stayed]) > 0.97
    assert [marks[f"inner_upper_lip_{k}"] for k in range(11)] == \
        fc.detect_landmarks(rigged).vertices[fc.face.GROUPS["inner_upper_lip"]].tolist()


FACES = ["ict-facekit/generic_neutral_mesh.obj", "lee-perry-smith-head/LeePerrySmith.glb",
         "mediapipe-face-geometry/canonical_face_model.obj", "vtk-fran-face/fran_cut.vtk", "makehuman-hm08/base.obj"]


@pytest.mark.parametrize("relative", FACES)
def test_rig_succeeds_on_every_shared_face(relative, tmp_path, capsys):
    # the command-line way: bring the face into the frame (the head of a whole body), then rig
    framed = tmp_path / "framed.hfp"
    head = ["--head"] if relative.startswith("makehuman") else []
    assert main(["normalize", str(shared_face(relative)), *head, "-o", str(framed)]) == 0
    out = tmp_path / "rigged.hfp"
    assert main(["rig", str(framed), "-o", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    (rigged,) = fc.load_project(out).actors.values()
    # every landmark and soft region is there; only a mesh without eyeballs lacks those
    problems = [str(p) for p in fc.validate_rig(rigged)
                if p.kind != "basic_parameter" and not (p.kind == "region" and p.name.endswith("_eyeball"))]
    assert problems == [], problems
    for name in ("jaw", "upper_lip", "lower_lip", "right_upper_eyelid", "left_lower_eyelid", "right_brow"):
        assert len(rigged.regions[name]) > 0, name
