import json
import os
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import facecore as fc
from facecore.files import project as proj


@pytest.fixture(scope="module")
def edited_project(ada, bruno):
    lips = fc.select_hue(ada, 350, 15, saturation=(0.3, 1))
    a = fc.apply_transform(ada, "variable_translation", lips, translation=[0, 0, 2], variation=0.5,
                           acceleration=1.5, symmetric=True)
    a = a.replace(regions={**a.regions, "soft": fc.select_sphere(a, a.landmarks["nose_tip"], 20, falloff="smooth")})
    return fc.Project([a, bruno])


def test_round_trip_is_exact(tmp_path, edited_project):
    path = fc.save_project(edited_project, tmp_path / "faces.hfp")
    back = fc.load_project(path)
    assert list(back.actors) == ["ada", "bruno"]
    assert back == edited_project
    ada = back.actors["ada"]
    assert ada.history[0].symmetric and ada.history[0].params["acceleration"] == 1.5
    np.testing.assert_array_equal(fc.replay(ada).points, ada.points)
    assert not ada.regions["soft"].is_hard


def test_file_is_a_zip_with_readable_metadata(tmp_path, edited_project):
    path = fc.save_project(edited_project, tmp_path / "faces.hfp")
    with zipfile.ZipFile(path) as archive:
        meta = json.loads(archive.read("project.json"))
        assert meta["format"] == "human-factory-project" and meta["version"] == proj.VERSION
        assert meta["actors"][0]["history"][0]["transform"] == "variable_translation"
        assert any(name.endswith(".npy") for name in archive.namelist())


def test_save_is_atomic(tmp_path, edited_project, monkeypatch):
    path = tmp_path / "faces.hfp"
    fc.save_project(edited_project, path)
    before = path.read_bytes()

    def crash(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", crash)
    with pytest.raises(fc.FaceError, match="No space left"):
        fc.save_project(fc.Project([edited_project.actors["bruno"]]), path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["faces.hfp"]  # no temporary file left behind


def test_save_into_missing_folder(tmp_path, edited_project):
    with pytest.raises(fc.FaceError, match="does not exist"):
        fc.save_project(edited_project, tmp_path / "nowhere" / "faces.hfp")


@pytest.fixture(scope="module")
def small_bytes():
    from facehelpers import grid_actor

    return proj.project_bytes(fc.Project([grid_actor()]))


@given(data=st.data())
@settings(max_examples=150, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_any_corruption_is_detected(small_bytes, data):
    damaged = bytearray(small_bytes)
    kind = data.draw(st.sampled_from(["flip", "truncate", "insert"]))
    if kind == "flip":
        at = data.draw(st.integers(0, len(damaged) - 1))
        damaged[at] ^= data.draw(st.integers(1, 255))
    elif kind == "truncate":
        damaged = damaged[: data.draw(st.integers(0, len(damaged) - 1))]
    else:
        at = data.draw(st.integers(0, len(damaged)))
        damaged[at:at] = data.draw(st.binary(min_size=1, max_size=8))
    with pytest.raises(fc.FaceError, match="cannot open project"):
        proj.project_from_bytes(bytes(damaged))


def _rewrite(data: bytes, edit) -> bytes:
    """A validly checksummed file whose project.json has been changed by ``edit``."""
    import hashlib
    import io

    source = zipfile.ZipFile(io.BytesIO(data))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as target:
        for info in source.infolist():
            payload = source.read(info)
            if info.filename == "project.json":
                payload = json.dumps(edit(json.loads(payload))).encode()
            target.writestr(info, payload)
        target.comment = b"\0" * proj._DIGEST_LENGTH
    raw = bytearray(out.getvalue())
    raw[-proj._DIGEST_LENGTH:] = proj._DIGEST_TAG + hashlib.sha256(bytes(raw[:-proj._DIGEST_LENGTH])).hexdigest().encode()
    return bytes(raw)


def test_newer_and_foreign_files(small_bytes, tmp_path):
    newer = _rewrite(small_bytes, lambda m: {**m, "version": proj.VERSION + 1})
    with pytest.raises(fc.FaceError, match="newer Human Factory"):
        proj.project_from_bytes(newer)
    foreign = _rewrite(small_bytes, lambda m: {**m, "format": "something-else"})
    with pytest.raises(fc.FaceError, match="not a Human Factory project"):
        proj.project_from_bytes(foreign)
    broken = _rewrite(small_bytes, lambda m: {**m, "actors": [{"name": "x"}]})
    with pytest.raises(fc.FaceError, match="damaged"):
        proj.project_from_bytes(broken)
    text = tmp_path / "notes.hfp"
    text.write_text("hello")
    with pytest.raises(fc.FaceError, match="not a Human Factory project"):
        fc.load_project(text)
    with pytest.raises(fc.FaceError, match="No such file"):
        fc.load_project(tmp_path / "missing.hfp")


def test_project_names_are_unique(ada):
    with pytest.raises(fc.FaceError, match="already has an actor named 'ada'"):
        fc.Project([ada, ada])
    renamed = fc.Project()
    renamed.add(ada, "ada 2")
    assert renamed.actors["ada 2"].name == "ada 2"
