"""ARKit interoperability: the 52 names, Live Link Face captures as scripts, ARKit-named glTF."""
import numpy as np
import pytest

import facecore as fc
from facecore.animation.arkit import ARKIT_TO_AMA, arkit_targets
from facecore.animation.livelink import TRACK

CSV_NAMES = [n[0].upper() + n[1:] for n in fc.ARKIT_BLENDSHAPES]
EXTRA = ["HeadYaw", "HeadPitch", "HeadRoll", "LeftEyeYaw", "LeftEyePitch", "LeftEyeRoll",
         "RightEyeYaw", "RightEyePitch", "RightEyeRoll"]


def jaw(f):   # known curves of frame f
    return 0.5 + 0.5 * np.sin(f / 7.0)


def blink(f):
    return 1.0 if 20 <= f < 26 else 0.0


def write_capture(path, frames, start="23:59:59:50", fps=60):
    """A Live Link Face CSV of the given frame numbers (from ``start``): jawOpen and eyeBlinkLeft
    follow ``jaw`` and ``blink``, the head turns 0.2 rad."""
    h, m, s, f0 = (int(x) for x in start.split(":"))
    rows = [",".join(["Timecode", "BlendShapeCount", *CSV_NAMES, *EXTRA])]
    for f in frames:
        total = (h * 3600 + m * 60 + s) * fps + f0 + f
        sec, frame = divmod(total, fps)
        code = f"{sec // 3600 % 24:02d}:{sec // 60 % 60:02d}:{sec % 60:02d}:{frame:02d}.000"
        w = np.zeros(52)
        w[CSV_NAMES.index("JawOpen")], w[CSV_NAMES.index("EyeBlinkLeft")] = jaw(f), blink(f)
        rows.append(",".join([code, "52", *[f"{x:.6f}" for x in w], "0.2", "0", "0", *["0"] * 6]))
    path.write_text("\n".join(rows) + "\n")
    return path


def test_the_52_names():
    assert len(fc.ARKIT_BLENDSHAPES) == 52 == len(set(fc.ARKIT_BLENDSHAPES))
    assert {"eyeBlinkLeft", "jawOpen", "browInnerUp", "tongueOut", "mouthSmileRight"} <= set(fc.ARKIT_BLENDSHAPES)
    ict = fc.builtin_actor("ict")
    assert arkit_targets(ict.targets, "eyeBlinkLeft") == ("eyeBlink_L",)
    assert arkit_targets(ict.targets, "browInnerUp") == ("browInnerUp_L", "browInnerUp_R")
    assert sum(bool(arkit_targets(ict.targets, n)) for n in fc.ARKIT_BLENDSHAPES) == 51   # ICT has no tongueOut


def test_capture_with_dropped_frames_over_midnight(tmp_path):
    frames = [f for f in range(60) if not 30 <= f < 34]          # four dropped frames
    path = write_capture(tmp_path / "take.csv", frames)
    times, curves, head = fc.read_live_link_csv(path)
    np.testing.assert_allclose(times, np.array(frames) / 60.0, atol=1e-9)   # past midnight, gaps kept
    np.testing.assert_allclose(curves["jawOpen"], jaw(np.array(frames)), atol=1e-6)
    np.testing.assert_allclose(head[:, 0], 0.2)
    ict = fc.builtin_actor("ict")
    script = fc.import_arkit(path, ict)
    assert len(script.tracks[TRACK]) == len(frames)
    for f in (0, 10, 22, 45):    # ICT plays the curves on its own targets
        values = script.evaluate(f / 60.0)
        assert values["jawOpen"] == pytest.approx(jaw(f), abs=1e-4)
        assert values.get("eyeBlink_L", 0.0) == pytest.approx(blink(f), abs=1e-4)
    gap = script.evaluate(31.5 / 60.0)["jawOpen"]                # a dropped frame: inbetweened
    assert gap == pytest.approx(jaw(29) + (jaw(34) - jaw(29)) * 2.5 / 5, abs=1e-4)
    turn = np.degrees(0.2) / fc.basic_parameters(ict)["TURN_MAX"]
    assert script.evaluate(0.1)["HEAD_TURN"] == pytest.approx(turn, abs=1e-5)   # keys keep 5 decimals


def test_other_actors_get_the_curves_on_the_procedures(tmp_path, ada):
    path = write_capture(tmp_path / "take.csv", range(30))
    script = fc.import_arkit(path, ada)
    values = script.evaluate(22 / 60.0)
    assert values["VERTICAL_JAW"] == pytest.approx(jaw(22), abs=1e-4)
    assert values["LEFT_EYELID"] == pytest.approx(1.0) and "RIGHT_EYELID" not in values
    assert ARKIT_TO_AMA["eyeWideLeft"] == [("LEFT_EYELID", -1.0)]
    closed = fc.apply_parameters(ada, values, clamp=True)
    assert not np.allclose(closed, ada.points)


def test_bad_captures(tmp_path):
    with pytest.raises(fc.FaceError, match="first column must be 'Timecode'"):
        fc.read_live_link_csv("Frame,JawOpen\n1,0.5\n")
    with pytest.raises(fc.FaceError, match="no ARKit blendshape columns"):
        fc.read_live_link_csv("Timecode,BlendShapeCount,Foo\n00:00:00:00.000,1,0.5\n")
    with pytest.raises(fc.FaceError, match="bad timecode"):
        fc.read_live_link_csv("Timecode,BlendShapeCount,JawOpen\nnoon,1,0.5\n")
    with pytest.raises(fc.FaceError, match="cannot read"):
        fc.read_live_link_csv(tmp_path / "missing.csv")


def test_cli_import_then_glb_with_arkit_names_in_metres(tmp_path):
    import pygltflib
    import trimesh

    from facecore.cli import main

    capture = write_capture(tmp_path / "take.csv", range(0, 60, 2))
    assert main(["import-arkit", str(capture), "--actor", "ict", "-o", str(tmp_path / "take.hfp")]) == 0
    project = fc.load_project(tmp_path / "take.hfp")
    assert list(project.extras["scripts"]) == ["capture"] and "jawOpen" in project.actors["ict"].targets
    assert main(["export-gltf", str(tmp_path / "take.hfp"), "--fps", "30", "-o", str(tmp_path / "take.glb")]) == 0
    gltf = pygltflib.GLTF2().load(str(tmp_path / "take.glb"))
    mesh = gltf.meshes[0]
    names = mesh.extras["targetNames"]
    assert names[:51] == [n for n in fc.ARKIT_BLENDSHAPES if n != "tongueOut"] and "PupilDilate_L" in names
    assert {"face", "teeth", "left_iris", "left_eyelashes", "gums_and_tongue"} <= {m.name for m in gltf.materials}
    assert len(mesh.primitives) == len(gltf.materials)
    position = gltf.accessors[mesh.primitives[0].attributes.POSITION]
    assert 0.15 < max(np.subtract(position.max, position.min)) < 0.5                 # metres
    sampler = gltf.animations[0].samplers[0]
    blob = gltf.binary_blob()
    view = gltf.bufferViews[gltf.accessors[sampler.output].bufferView]
    weights = np.frombuffer(blob[view.byteOffset:view.byteOffset + view.byteLength], np.float32).reshape(-1, len(names))
    view = gltf.bufferViews[gltf.accessors[sampler.input].bufferView]
    times = np.frombuffer(blob[view.byteOffset:view.byteOffset + view.byteLength], np.float32)
    np.testing.assert_allclose(weights[:, names.index("jawOpen")], jaw(times * 60), atol=0.03)
    assert weights[:, names.index("eyeBlinkLeft")].max() == pytest.approx(1.0, abs=1e-4)
    scene = trimesh.load(tmp_path / "take.glb", process=False)
    assert np.ptp(scene.bounds, axis=0).max() < 0.5
    assert sum(len(geometry.faces) for geometry in scene.geometry.values()) == len(project.actors["ict"].faces)
