"""The bad-input corpus: what a new user (or an attacker) may feed the API, the CLI and the loader.

Every case must end in FaceError (API) or in exit status 2 with one line ``facecore: error: ...``
(CLI), within seconds and without a large allocation: the API and project cases run under
tracemalloc and must peak below PEAK_LIMIT. CLI cases run in-process through
``facecore.cli.main``; the two cases about a process memory limit run in a subprocess.
"""
from __future__ import annotations

import io
import json
import os
import resource
import subprocess
import sys
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import pytest
from facehelpers import grid_actor
from hostile import Template, build, deep_json, npy, npy_header, with_checksum

import facecore as fc
from facecore.animation.playback import frame_times
from facecore.cli import main
from facecore.files.reading import read_regular_file

pytestmark = pytest.mark.timeout(30)
PEAK_LIMIT = 150 << 20   # bytes a bad input may make facecore allocate before refusing it


# the forged project files ---------------------------------------------------------------------
def _template_actor() -> fc.Actor:
    actor = grid_actor(6, 5, name="forged")
    soft = fc.select_sphere(actor, 12, 1.5, falloff="smooth")
    actor = fc.apply_transform(actor, "guided_translation", soft, a=0, b=1, percent=0.5)
    return actor.replace(regions={"soft": soft}, landmarks={"nose_tip": 12})


TEMPLATE = Template(_template_actor())
A0 = "arrays/actor0"


def _set(path: str, value):
    """An edit of the metadata: ``path`` like 'actors.0.regions.soft.n_vertices'."""
    def edit(meta):
        node, keys = meta, path.split(".")
        for key in keys[:-1]:
            node = node[int(key)] if isinstance(node, list) else node[key]
        node[int(keys[-1]) if isinstance(node, list) else keys[-1]] = value
    return edit


def _corrupt_deflate() -> bytes:
    data = bytearray(TEMPLATE.forge())
    with zipfile.ZipFile(io.BytesIO(bytes(data))) as archive:
        info = archive.getinfo(f"{A0}.points.npy")
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    for k in range(start + 8, start + info.compress_size - 2, 3):
        data[k] ^= 0x5A
    return with_checksum(bytes(data))


def _without_project_json() -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr("arrays/x.npy", npy(np.zeros(3)))
        archive.comment = b"\0" * 74
    return with_checksum(buffer.getvalue())


def _too_many_rows() -> bytes:
    """11 M vertices of zeros: 264 MB of points deflated into a 260 KB file."""
    rows = 11_000_000
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as archive:
        archive.writestr("project.json", json.dumps(TEMPLATE.meta))
        for name, payload in TEMPLATE.members.items():
            if name != f"{A0}.points.npy":
                archive.writestr(name, payload)
        with archive.open(f"{A0}.points.npy", "w") as member:
            member.write(npy_header((rows, 3)))
            zeros = bytes(1 << 24)
            for _ in range(rows * 24 // len(zeros)):
                member.write(zeros)
            member.write(bytes(rows * 24 % len(zeros)))
        archive.comment = b"\0" * 74
    return with_checksum(buffer.getvalue())


def _extras(value):
    return lambda meta: meta.__setitem__("extras", value)


def _nested(depth: int):
    value: list = []
    for _ in range(depth):
        value = [value]
    return value


FORGERIES = {
    "not-a-zip": lambda: b"hello, I am not a project",
    "empty": lambda: b"",
    "truncated": lambda: TEMPLATE.forge()[:-500],
    "flipped-byte": lambda: (lambda d: d[:200] + bytes([d[200] ^ 1]) + d[201:])(TEMPLATE.forge()),
    "no-checksum": lambda: TEMPLATE.forge()[:-74],
    "no-project-json": _without_project_json,
    "json-not-json": lambda: build(None, TEMPLATE.members, meta_text=b"{not json"),
    "json-not-utf8": lambda: build(None, TEMPLATE.members, meta_text=b'\xff\xfe{"a": 1}'),
    "json-200k-deep": lambda: build(None, TEMPLATE.members, meta_text=deep_json(200_000)),
    "json-150-deep-extras": lambda: TEMPLATE.forge(_extras({"deep": _nested(150)})),
    "format-wrong": lambda: TEMPLATE.forge(_set("format", "something-else")),
    "version-newer": lambda: TEMPLATE.forge(_set("version", 99)),
    "version-string": lambda: TEMPLATE.forge(_set("version", "2")),
    "version-bool": lambda: TEMPLATE.forge(_set("version", True)),
    "actors-not-list": lambda: TEMPLATE.forge(_set("actors", "ada")),
    "actor-is-int": lambda: TEMPLATE.forge(_set("actors.0", 7)),
    "actor-no-points": lambda: TEMPLATE.forge(lambda m: m["actors"][0].pop("points")),
    "points-ref-int": lambda: TEMPLATE.forge(_set("actors.0.points", 5)),
    "points-member-missing": lambda: TEMPLATE.forge(drop=[f"{A0}.points.npy"]),
    "npy-claims-1e11-rows": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy_header((10**11, 3)) + bytes(96)}),
    "npy-shape-lies-small": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy_header((2, 3)) + bytes(24 * 30)}),
    "npy-too-many-rows": _too_many_rows,
    "npy-object-pickle": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy(np.array([{"a": 1}] * 3, dtype=object))}),
    "npy-complex": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy(np.zeros((30, 3), complex))}),
    "npy-strings": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy(np.array([["a", "b", "c"]] * 30))}),
    "npy-record": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy(np.zeros(30, dtype=[("x", "f8"), ("y", "f8"), ("z", "f8")]))}),
    "npy-bad-magic": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": b"NOTNUMPY" + bytes(800)}),
    "npy-3d": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy(np.zeros((30, 3, 1)))}),
    "npy-points-2-columns": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy(np.zeros((30, 2)))}),
    "npy-empty-points": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy(np.zeros((0, 3)))}),
    "faces-float": lambda: TEMPLATE.forge(members={f"{A0}.faces.npy": npy(np.zeros((40, 3)))}),
    "faces-out-of-range": lambda: TEMPLATE.forge(members={f"{A0}.faces.npy": npy(np.full((40, 3), 999))}),
    "points-nan": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy(np.full((30, 3), np.nan))}),
    "colors-out-of-range": lambda: TEMPLATE.forge(members={f"{A0}.colors.npy": npy(np.full((30, 3), 2.0))}),
    "member-bzip2": lambda: TEMPLATE.forge(members={f"{A0}.points.npy": npy_header((10**6, 3)) + bytes(24 * 10**6)},
                                           methods={f"{A0}.points.npy": zipfile.ZIP_BZIP2}),
    "member-lzma": lambda: TEMPLATE.forge(methods={f"{A0}.faces.npy": zipfile.ZIP_LZMA}),
    "member-encrypted": lambda: TEMPLATE.forge(flags={f"{A0}.faces.npy": 0x1}),
    "deflate-corrupt": _corrupt_deflate,
    "extras-list": lambda: TEMPLATE.forge(_extras([1, 2])),
    "extras-scripts-list": lambda: TEMPLATE.forge(_extras({"scripts": ["main"]})),
    "extras-scripts-entry-int": lambda: TEMPLATE.forge(_extras({"scripts": {"main": 3}})),
    "region-n-vertices-wrong": lambda: TEMPLATE.forge(_set("actors.0.regions.soft.n_vertices", 31)),
    "region-n-vertices-string": lambda: TEMPLATE.forge(_set("actors.0.regions.soft.n_vertices", "30")),
    "region-n-vertices-huge": lambda: TEMPLATE.forge(_set("actors.0.regions.soft.n_vertices", 10**30)),
    "region-indices-out-of-range": lambda: TEMPLATE.forge(members={f"{A0}.region0.indices.npy": npy(np.arange(25, 36))}),
    "region-weights-above-1": lambda: TEMPLATE.forge(members={
        f"{A0}.region0.weights.npy": npy(np.full(len(TEMPLATE_SOFT.indices), 3.0))}),
    "region-is-string": lambda: TEMPLATE.forge(_set("actors.0.regions.soft", "everything")),
    "regions-list": lambda: TEMPLATE.forge(_set("actors.0.regions", ["soft"])),
    "op-unknown-transform": lambda: TEMPLATE.forge(_set("actors.0.history.0.transform", "explode")),
    "op-params-list": lambda: TEMPLATE.forge(_set("actors.0.history.0.params", [1, 2])),
    "op-missing-param": lambda: TEMPLATE.forge(lambda m: m["actors"][0]["history"][0]["params"].pop("percent")),
    "history-int": lambda: TEMPLATE.forge(_set("actors.0.history", 5)),
    "landmark-out-of-range": lambda: TEMPLATE.forge(_set("actors.0.landmarks.nose_tip", 30)),
    "landmark-string": lambda: TEMPLATE.forge(_set("actors.0.landmarks.nose_tip", "12")),
    "landmarks-list": lambda: TEMPLATE.forge(_set("actors.0.landmarks", [12])),
    "name-int": lambda: TEMPLATE.forge(_set("actors.0.name", 12)),
    "names-duplicate": lambda: TEMPLATE.forge(lambda m: m["actors"].append(m["actors"][0])),
    "basic-parameter-string": lambda: TEMPLATE.forge(_set("actors.0.basic_parameters", {"JAW_MAX": "wide"})),
    "expression-not-mapping": lambda: TEMPLATE.forge(_set("actors.0.expressions", {"smile": 3})),
    "target-wrong-shape": lambda: TEMPLATE.forge(_set("actors.0.targets", {"t": "actor0.t"}),
                                                 members={f"{A0}.t.npy": npy(np.zeros((29, 3)))}),
}
TEMPLATE_SOFT = _template_actor().regions["soft"]


@pytest.fixture(scope="module")
def forged(tmp_path_factory):
    folder = tmp_path_factory.mktemp("forged")
    paths = {}
    for name, make in FORGERIES.items():
        paths[name] = folder / f"{name}.hfp"
        paths[name].write_bytes(make())
    return paths


def _bounded(call):
    """Run ``call``; it must raise FaceError and allocate less than PEAK_LIMIT on the way."""
    tracemalloc.start()
    try:
        with pytest.raises(fc.FaceError) as caught:
            call()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < PEAK_LIMIT, f"peak {peak / 2**20:.0f} MB"
    return str(caught.value)


@pytest.mark.parametrize("name", list(FORGERIES))
def test_forged_project_api(forged, name):
    message = _bounded(lambda: fc.load_project(forged[name]))
    assert f"{name}.hfp" in message   # names the file


def _cli(argv) -> tuple[int, str]:
    """facecore.cli.main in-process: (exit status, what it printed on stderr)."""
    from contextlib import redirect_stderr, redirect_stdout

    err = io.StringIO()
    with redirect_stderr(err), redirect_stdout(io.StringIO()):
        try:
            status = main([str(a) for a in argv])
        except SystemExit as exc:   # argparse
            status = exc.code
    return status, err.getvalue()


def _assert_cli_error(argv):
    status, err = _cli(argv)
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and lines[0].startswith("facecore: error: "), (status, err)
    return lines[0]


@pytest.mark.parametrize("name", list(FORGERIES))
def test_forged_project_cli(forged, name):
    line = _assert_cli_error(["info", forged[name]])
    assert f"{name}.hfp" in line


# files that are not regular files, and meshes --------------------------------------------------
@pytest.fixture(scope="module")
def files(tmp_path_factory):
    import trimesh  # noqa: F401  (imported here, not under tracemalloc, which slows imports tenfold)

    d = tmp_path_factory.mktemp("files")
    os.mkfifo(d / "fifo.obj")
    os.mkfifo(d / "fifo.hfp")
    os.mkfifo(d / "fifo.txt")
    (d / "zero.obj").symlink_to("/dev/zero")
    (d / "zero.hfp").symlink_to("/dev/zero")
    (d / "zero.txt").symlink_to("/dev/zero")
    os.mkfifo(d / "fifo.csv")
    (d / "zero.csv").symlink_to("/dev/zero")
    os.mkfifo(d / "fifo.wav")
    (d / "folder.obj").mkdir()
    (d / "folder.hfp").mkdir()
    (d / "dangling.obj").symlink_to(d / "nowhere.obj")
    meshes = {
        "binary.obj": bytes(range(256)) * 40,
        "face-out-of-range.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n",
        "nan.obj": b"v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "two-vertex-face.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
        "no-faces.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\n",
        "empty.obj": b"",
        "huge-index.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n",
        "huge-count.ply": b"ply\nformat binary_little_endian 1.0\nelement vertex 100000000000\nproperty float x\n"
                          b"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                          b"end_header\n" + bytes(64),
        "truncated.ply": b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n",
        "garbage.stl": b"solid x\nfacet normal oops\n" + bytes(100),
        "garbage.glb": b"glTF" + bytes(40),
        "garbage.off": b"OFF\n3 1 0\n0 0\n",
        "mesh.xyz": b"0 0 0\n",
        "huge-points.vtk": b"# vtk DataFile Version 3.0\nx\nBINARY\nDATASET POLYDATA\nPOINTS 100000000000 float\n"
                           + bytes(64),
        "garbage.vtp": b"<VTKFile type='PolyData'><PolyData><Piece NumberOfPoints='1e99'>",
        "laughs.vtp": b'<?xml version="1.0"?><!DOCTYPE l [<!ENTITY a "aaaaaaaaaa">'
                      + b"".join(b'<!ENTITY %c "%s">' % (98 + i, b"&%c;" % (97 + i) * 10) for i in range(9))
                      + b"]><VTKFile>&j;</VTKFile>",
        "binary-script.txt": bytes(range(256)) * 4,
        "one-triangle.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "long-script.txt": b"script 1\ntrack emotion\n0 rest\n1000000000 smile\n",
        # a glTF whose buffer is another file on the machine: loaded from bytes, nothing is resolved
        "external.gltf": json.dumps({"asset": {"version": "2.0"}, "buffers": [{"uri": "/etc/passwd", "byteLength": 9}],
                                     "bufferViews": [{"buffer": 0, "byteLength": 9}],
                                     "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
                                     "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
                                     "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}).encode(),
        "binary.csv": bytes(range(256)) * 4,
        "nul.csv": b"Timecode,BlendShapeCount,JawOpen\n00:00:00:00.000,1,0\x00.5\n",
        "nan.csv": b"Timecode,BlendShapeCount,JawOpen\n00:00:00:00.000,1,0.5\n00:00:00:01.000,1,nan\n",
        "inf-time.csv": b"Timecode,BlendShapeCount,JawOpen\ninf,1,0.5\n",
    }
    for name, data in meshes.items():
        (d / name).write_bytes(data)
    (d / "a-file").write_bytes(b"in the way")
    evil = fc.builtin_actor("ada").replace(name="ada")
    fc.save_project(fc.Project([evil], {"scripts": {"main": {"version": 1, "tracks": [{"name": "e", "keys": 3}]}}}),
                    d / "bad-script.hfp")
    return d


MESH_CASES = ["fifo.obj", "zero.obj", "folder.obj", "dangling.obj", "binary.obj", "face-out-of-range.obj", "nan.obj",
              "two-vertex-face.obj", "no-faces.obj", "empty.obj", "huge-index.obj", "huge-count.ply", "truncated.ply",
              "garbage.stl", "garbage.glb", "garbage.off", "mesh.xyz", "missing.obj", "huge-points.vtk", "garbage.vtp",
              "laughs.vtp", "external.gltf"]


@pytest.mark.parametrize("name", MESH_CASES)
def test_bad_mesh_files(files, name):
    message = _bounded(lambda: fc.load_actor(files / name))
    assert name in message


@pytest.mark.parametrize("name", ["fifo.hfp", "zero.hfp", "folder.hfp", "missing.hfp"])
def test_project_paths_that_are_not_files(files, name):
    assert name in _bounded(lambda: fc.load_project(files / name))


def test_size_limit(files):
    with pytest.raises(fc.FaceError, match="more than the limit of 10"):
        read_regular_file(files / "binary.obj", limit=10)


# API cases ------------------------------------------------------------------------------------
def _ada():
    return fc.builtin_actor("ada")


def _script_to(seconds: float) -> fc.Script:
    return fc.Script({"emotion": [fc.Key(0.0, "rest"), fc.Key(seconds, "smile")]})


API_CASES = {
    "vertex-range-huge": lambda d: fc.select_vertices(_ada(), "0-99999999999"),
    "vertex-number-huge": lambda d: fc.select_vertices(_ada(), "99999999999999999999"),
    "frame-times-1e9": lambda d: frame_times(0.0, 1e9, 25),
    "frame-times-inf": lambda d: frame_times(0.0, float("inf"), 25),
    "point-cache-1e9-seconds": lambda d: fc.export_point_cache(_ada(), _script_to(1e9), d / "x.pc2"),
    "scale-to-plane-1e308": lambda d: fc.scale_to_plane(_ada().points, fc.select_region(_ada(), "chin"), 0, (0, 0, 1), 1e308),
    "apply-scale-1e308": lambda d: fc.apply_transform(_ada(), "scale_to_plane", "chin", origin="chin",
                                                      normal=(0, 0, 1), factor=1e308),
    "guided-translation-overflow": lambda d: fc.apply_transform(_ada(), "guided_translation", "chin", a=(0, 0, 0),
                                                                b=(1e308, 0, 0), percent=10.0),
    "percentage-overflow": lambda d: fc.apply_transform(_ada(), "percentage_to_vertex", "chin",
                                                        reference=(1e308, 1e308, 1e308), percent=-1e308),
    "symmetric-overflow": lambda d: fc.apply_transform(_ada(), "guided_translation", "chin", a=(0, 0, 0),
                                                       b=(1e308, 0, 0), percent=2.0, symmetric=True),
    "complex-points": lambda d: fc.Actor(np.zeros((3, 3), complex), [[0, 1, 2]]),
    "complex-list-points": lambda d: fc.Actor([[0, 0, 1j], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]),
    "complex-transform-points": lambda d: fc.scale_to_plane(np.zeros((30, 3), complex), fc.Region([0], 30),
                                                            (0, 0, 0), (0, 0, 1), 2.0),
    "complex-vector": lambda d: fc.apply_transform(_ada(), "guided_translation", "chin", a=(0, 0, 0),
                                                   b=(1j, 0, 0), percent=1.0),
    "complex-factor": lambda d: fc.apply_transform(_ada(), "scale_to_plane", "chin", origin="chin",
                                                   normal=(0, 0, 1), factor=2j),
    "complex-region-weights": lambda d: fc.Region([0, 1], 3, np.array([0.5 + 1j, 1.0])),
    "rig-one-triangle": lambda d: fc.auto_rig(fc.Actor([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])),
    "rig-degenerate": lambda d: fc.auto_rig(fc.Actor(np.zeros((30, 3)), [[i, i + 1, i + 2] for i in range(28)])),
    "rig-non-manifold": lambda d: fc.auto_rig(fc.Actor(np.random.default_rng(0).normal(size=(40, 3)),
                                                       np.random.default_rng(1).integers(0, 40, (60, 3)))),
    "rig-flat-grid": lambda d: fc.auto_rig(grid_actor(10, 10)),
    "save-extras-set": lambda d: fc.save_project(fc.Project([], {"tags": {1, 2}}), d / "set.hfp"),
    "save-extras-too-deep": lambda d: fc.save_project(fc.Project([], {"deep": _nested(150)}), d / "deep.hfp"),
    "save-extras-object": lambda d: fc.save_project(fc.Project([], {"x": object()}), d / "object.hfp"),
    "save-read-only-folder": lambda d: fc.save_project(fc.Project([]), "/proc/self/x.hfp"),
    "save-onto-folder": lambda d: fc.save_project(fc.Project([]), d / "folder.hfp"),
    "save-missing-folder": lambda d: fc.save_project(fc.Project([]), d / "nowhere" / "x.hfp"),
    "save-mesh-read-only": lambda d: fc.save_actor(_ada(), "/proc/self/x.ply"),
    "project-extras-list": lambda d: fc.Project([], [1, 2]),
    "project-path-int": lambda d: fc.load_project(5),
    "mesh-path-none": lambda d: fc.load_actor(None),
    "path-with-nul": lambda d: fc.load_actor("a\0b.obj"),
    "project-bytes-str": lambda d: fc.files.project.project_from_bytes("PK..."),
    "script-json-keys-int": lambda d: fc.animation.script_from_json({"version": 1, "tracks": [{"name": "e", "keys": 3}]}),
    "script-json-key-list": lambda d: fc.animation.script_from_json({"version": 1, "tracks": [{"name": "e", "keys": [[0]]}]}),
    "script-json-name-list": lambda d: fc.animation.script_from_json({"version": 1, "tracks": [{"name": [1], "keys": []}]}),
    "script-json-time-string": lambda d: fc.animation.script_from_json(
        {"version": 1, "tracks": [{"name": "e", "keys": [{"time": "soon", "expression": "smile"}]}]}),
    "script-json-tracks-dict": lambda d: fc.animation.script_from_json({"version": 1, "tracks": {}}),
    "grid-planes-huge": lambda d: fc.parallel_planes(_ada(), (0, 1, 0), 10**9),
    "arkit-fifo": lambda d: fc.read_live_link_csv(d / "fifo.csv"),
    "arkit-dev-zero": lambda d: fc.read_live_link_csv(d / "zero.csv"),
    "arkit-binary": lambda d: fc.read_live_link_csv(d / "binary.csv"),
    "arkit-nul-byte": lambda d: fc.read_live_link_csv(d / "nul.csv"),
    "arkit-nan-value": lambda d: fc.read_live_link_csv(d / "nan.csv"),
    "arkit-inf-timecode": lambda d: fc.read_live_link_csv(d / "inf-time.csv"),
    "arkit-fps-nan": lambda d: fc.read_live_link_csv(d / "nan.csv", fps=float("nan")),
    "sound-fifo": lambda d: fc.Sound.from_file(d / "fifo.wav"),
    "morph-planes-huge": lambda d: fc.Morph(_ada(), _ada(), method="grid", planes=10**8),
}


@pytest.mark.parametrize("name", list(API_CASES))
def test_api_cases(files, name):
    _bounded(lambda: API_CASES[name](files))


# CLI cases --------------------------------------------------------------------------------------
CLI_CASES = {
    "info-fifo": lambda d: ["info", d / "fifo.hfp"],
    "info-dev-zero": lambda d: ["info", d / "zero.hfp"],
    "info-fifo-mesh": lambda d: ["info", d / "fifo.obj"],
    "info-dev-zero-mesh": lambda d: ["info", d / "zero.obj"],
    "info-folder": lambda d: ["info", d / "folder.hfp"],
    "info-unknown-suffix": lambda d: ["info", d / "mesh.xyz"],
    "select-vertex-range-huge": lambda d: ["select", "builtin:ada", "--vertices", "0-99999999999"],
    "transform-factor-1e308": lambda d: ["transform", "builtin:ada", "scale_to_plane", "--region", "chin", "--origin",
                                         "chin", "--normal", "0,0,1", "--factor", "1e308", "-o", d / "out.hfp"],
    "transform-percent-nan": lambda d: ["transform", "builtin:ada", "guided_translation", "--region", "chin", "--a",
                                        "0,0,0", "--b", "0,0,1", "--percent", "nan", "-o", d / "out.hfp"],
    "transform-into-proc": lambda d: ["transform", "builtin:ada", "guided_translation", "--region", "chin", "--a",
                                      "0,0,0", "--b", "0,0,1", "--percent", "1", "-o", "/proc/self/out.hfp"],
    "rig-one-triangle": lambda d: ["rig", d / "one-triangle.obj", "-o", d / "rigged.hfp"],
    "animate-binary-script": lambda d: ["animate", "builtin:ada", "--script", d / "binary-script.txt", "-o", d / "x.mp4"],
    "animate-fifo-script": lambda d: ["animate", "builtin:ada", "--script", d / "fifo.txt", "-o", d / "x.mp4"],
    "animate-dev-zero-script": lambda d: ["animate", "builtin:ada", "--script", d / "zero.txt", "-o", d / "x.mp4"],
    "animate-bad-project-script": lambda d: ["animate", d / "bad-script.hfp", "-o", d / "x.mp4"],
    "gltf-point-cache-1e9": lambda d: ["export-gltf", "builtin:ada", "--script", d / "long-script.txt",
                                       "--point-cache", d / "x.pc2", "-o", d / "x.glb"],
    "morph-strip-onto-file": lambda d: ["morph", "builtin:ada", "builtin:bruno", "--planes", "20", "--points", "30",
                                        "--strip", "0.5", "-o", d / "a-file"],
    "morph-planes-huge": lambda d: ["morph", "builtin:ada", "builtin:bruno", "--method", "grid", "--planes",
                                    "100000000", "-o", d / "m.ply"],
    "grid-points-huge": lambda d: ["grid", "builtin:ada", "--points", "1000000000", "-o", d / "g.ply"],
    "compose-points-huge": lambda d: ["compose", "builtin:ada", "--part", "nose=builtin:bruno", "--method", "grid", "--points",
                                      "100000000", "-o", d / "c.ply"],
    "generate-vertices-huge": lambda d: ["generate", "--vertices", "1000000000", "-o", d / "g.ply"],
    "import-arkit-fifo": lambda d: ["import-arkit", d / "fifo.csv", "--actor", "builtin:ada", "-o", d / "capture.hfp"],
    "import-arkit-binary": lambda d: ["import-arkit", d / "binary.csv", "--actor", "builtin:ada", "-o", d / "capture.hfp"],
    "size-absurd": lambda d: ["animate", "builtin:ada", "--script", d / "long-script.txt", "--size", "x", "-o",
                              d / "x.mp4"],
}


@pytest.mark.parametrize("name", list(CLI_CASES))
def test_cli_cases(files, name):
    tracemalloc.start()
    try:
        _assert_cli_error(CLI_CASES[name](files))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < PEAK_LIMIT, f"peak {peak / 2**20:.0f} MB"


# under a process memory limit -----------------------------------------------------------------
def _limited(code: str, limit_bytes: int) -> subprocess.CompletedProcess:
    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))

    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                          preexec_fn=cap, env=env, cwd=Path(__file__).resolve().parents[2])


@pytest.mark.parametrize("name", ["npy-too-many-rows", "member-bzip2"])
def test_hostile_sizes_under_a_memory_cap(forged, name):
    """What took 2.8 GB before is refused inside 1.5 GB of address space (imports included)."""
    result = _limited(f"import sys; from facecore.cli import main; sys.exit(main(['info', {str(forged[name])!r}]))",
                      1536 << 20)
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith("facecore: error: ") and result.stderr.count("\n") == 1, result.stderr
