"""Face-proportionate default sizes and the actor's length unit (the editor's fields)."""
from __future__ import annotations

import numpy as np
import pytest

import facecore as fc
from facecore.units import face_length, interocular, length_unit
from tests.facehelpers import shared_face


def test_default_sizes_follow_the_face_and_its_unit():
    ada = fc.builtin_actor("ada")                      # a built-in: millimetres
    assert length_unit(ada) == "mm"
    in_cm = ada.with_points(ada.points / 10.0)
    assert length_unit(in_cm) == "cm"
    assert face_length(in_cm, 12.0) == pytest.approx(face_length(ada, 12.0) / 10.0)
    assert face_length(ada, 12.0) == pytest.approx(12.0 * interocular(ada)[0] / 90.0)
    assert 9.0 < face_length(ada, 12.0) < 15.0         # an adult face: about 12 mm


def test_the_default_brush_no_longer_takes_icts_whole_head():
    ict = fc.load_actor(shared_face("ict-facekit/generic_neutral_mesh.obj"))   # centimetres, no landmarks
    assert length_unit(ict) == "cm"
    tip = int(np.argmax(ict.points[:, 2]))
    brush = fc.select_sphere(ict, ict.points[tip], face_length(ict, 12.0))
    assert 0 < len(brush) < 0.05 * ict.n_vertices


def test_a_face_without_eye_landmarks_gets_lengths_in_its_unit():
    # raw ICT (cm, no landmarks): its extent only names the unit, 12 mm is 1.2 exactly, and so is
    # every default size the editor derives (brush, anchor sphere, guided offset)
    ict = fc.load_actor(shared_face("ict-facekit/generic_neutral_mesh.obj"))
    assert not ict.landmarks and interocular(ict)[1] is False
    for mm in (12.0, 10.0, 3.0):
        assert face_length(ict, mm) == pytest.approx(mm / 10.0)
    in_mm = ict.with_points(ict.points * 10.0)
    assert length_unit(in_mm) == "mm" and face_length(in_mm, 12.0) == pytest.approx(12.0)
    # with measured eyes the length follows the face: ada's 12 mm is 12 mm of her interocular / 90
    ada = fc.builtin_actor("ada")
    assert interocular(ada)[1] and face_length(ada, 3.0) == pytest.approx(3.0 * interocular(ada)[0] / 90.0)
