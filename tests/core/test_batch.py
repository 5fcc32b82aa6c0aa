"""facecore batch on a LocalCluster of 2 worker processes: register, synthesize, a killed
worker, --resume (issue: batch work beyond one machine)."""
import json
import os
import signal
import urllib.request
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from facehelpers import shared_face
from scipy.ndimage import binary_erosion, map_coordinates

import facecore as fc
from facecore.batch import parse_spec
from facecore.batch.manifest import Manifest
from facecore.cameras import PinholeCamera

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    from facecore.batch.runner import local_cluster

    cluster = local_cluster(2)      # the cluster facecore batch starts, with 2 worker processes
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def synth_spec(folder: Path, identities: int, views=("front", "three-quarter"), **extra) -> fc.batch.Spec:
    table = {"identities": identities, "seed": 11, "size": [64, 64],
             "expressions": ["rest", "smile"],
             "arkit": [{"name": "talk", "samples": 2, "ranges": {"jawOpen": [0.2, 0.8], "eyeBlinkLeft": [0.0, 1.0]}}],
             "views": list(views), **extra}
    return parse_spec({"job": "synthesize", "output": "out", "synthesize": table}, folder)


def lines(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


# the spec ----------------------------------------------------------------------------------
@pytest.mark.parametrize("data, message", [
    ({"job": "paint", "output": "o"}, "job must be one of"),
    ({"job": "synthesize", "output": "o", "synthesize": {"identities": 2, "colour": 1}}, "unknown key 'colour' in \\[synthesize\\]"),
    ({"job": "synthesize", "output": "o", "synthesize": {"identities": 0}}, r"\[synthesize\].identities must be"),
    ({"job": "synthesize", "output": "o", "synthesize": {"identities": 2, "views": ["front", "top"]}},
     r"\[synthesize\].views\[1\] = 'top'"),
    ({"job": "synthesize", "output": "o", "synthesize": {"identities": 2, "expressions": ["grin"]}},
     r"\[synthesize\].expressions\[0\] = 'grin'"),
    ({"job": "synthesize", "output": "o", "synthesize": {"identities": 2, "arkit": [{"name": "a", "ranges": {"jawOpen": [0.9, 0.1]}}]}},
     r"\[synthesize\].arkit\[0\].ranges.jawOpen must have low <= high"),
    ({"job": "register", "output": "o", "register": {"inputs": "nowhere/*.obj"}}, r"\[register\].inputs\[0\] = 'nowhere/\*.obj' matches no file"),
    ({"job": "render", "output": "o", "render": {"actors": "builtin:ada", "takes": [{"name": "t"}]}},
     r"\[render\].takes\[0\] needs one of text"),
    ({"job": "synthesize", "output": "o", "retries": -1, "synthesize": {"identities": 1}}, "retries must be"),
])
def test_spec_errors_name_the_key(tmp_path, data, message):
    with pytest.raises(fc.FaceError, match=message):
        parse_spec(data, tmp_path)


def test_spec_items_are_deterministic(tmp_path):
    from facecore.batch.jobs import synthesize

    spec = synth_spec(tmp_path, 5)
    items = synthesize.plan(spec)
    assert len(items) == 5 * (2 + 2) * 2 == 40
    assert len({i.id for i in items}) == 40 and items[0].id == "000000-rest-front-studio"
    again = synthesize.plan(synth_spec(tmp_path, 5))
    assert [(i.id, i.params) for i in items] == [(i.id, i.params) for i in again]
    jaw = {i.params["arkit"]["jawOpen"] for i in items if "arkit" in i.params}
    assert all(0.2 <= j <= 0.8 for j in jaw) and len(jaw) == 10      # 5 identities x 2 draws, each its own


def test_cli_dry_run_counts_without_a_cluster(tmp_path, capsys):
    from facecore.cli import main

    (tmp_path / "syn.toml").write_text('job = "synthesize"\noutput = "out"\n[synthesize]\nidentities = 3\n'
                                       'views = ["front", "profile"]\n')
    assert main(["batch", str(tmp_path / "syn.toml"), "--dry-run"]) == 0
    assert f"synthesize: 6 items, 0 already done, 6 to run -> {tmp_path / 'out'}" in capsys.readouterr().out
    assert not (tmp_path / "out").exists()
    assert main(["batch", str(tmp_path / "syn.toml"), "--workers", "0"]) == 2
    assert "--workers must be at least 1" in capsys.readouterr().err
    (tmp_path / "bad.toml").write_text('job = "synthesize"\noutput = "out"\n[synthesize\n')
    assert main(["batch", str(tmp_path / "bad.toml")]) == 2
    assert "is not valid TOML" in capsys.readouterr().err
    assert main(["batch", str(tmp_path)]) == 2            # a folder: read as a regular file or refused
    assert "the batch spec" in capsys.readouterr().err


def test_items_name_the_facecore_data_they_use(tmp_path):
    """The built-in template, the face space, the expression library and the landmark models
    are among an item's inputs (their files' checksums go into the manifest)."""
    from facecore.batch.data import data_checksum, data_files
    from facecore.batch.jobs import register, render, synthesize

    (tmp_path / "scan.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    spec = parse_spec({"job": "register", "output": "o", "register": {"inputs": "*.obj"}}, tmp_path)
    [item] = register.plan(spec)
    assert item.inputs == (str((tmp_path / "scan.obj").resolve()), "data:builtin:ict", "data:facespace", "data:landmarks")
    spec = parse_spec({"job": "register", "output": "o", "register": {"inputs": "*.obj", "template": "lee"}}, tmp_path)
    assert register.plan(spec)[0].inputs[1:] == ("data:builtin:lee", "data:landmarks")
    assert synthesize.plan(synth_spec(tmp_path, 1))[0].inputs == ("data:facespace", "data:expressions", "data:landmarks")
    table = {"job": "render", "output": "o", "render": {"actors": ["builtin:nora", "scan.obj"], "takes": [{"name": "t", "text": "hi"}]}}
    items = render.plan(parse_spec(table, tmp_path))
    assert [i.inputs for i in items] == [("data:builtin:nora", "data:expressions"),
                                         (str((tmp_path / "scan.obj").resolve()), "data:landmarks", "data:expressions")]
    # nora is ICT's head at her weights: ICT's data and the modes; ada is her own file
    assert set(data_files("builtin:ict")) < set(data_files("builtin:nora")) and data_files("builtin:ada") == ("actors/ada.hfp",)
    assert len({data_checksum(n) for n in ("builtin:ict", "builtin:nora", "facespace", "expressions", "landmarks")}) == 5
    with pytest.raises(fc.FaceError, match="no facecore data named 'builtin:zed'"):
        data_checksum("builtin:zed")


# register ----------------------------------------------------------------------------------
def test_the_templates_pockets_are_behind_its_face_and_follow_the_fit():
    """ICT's pockets behind its face (the lid margins' inner strips, the nostrils, the lips'
    inner sides) are outside the measured face area, lie round the eyes, nose and mouth, and
    are what ``correspond(follow=...)`` takes (a mask of A's vertices, checked first)."""
    from facecore.interpolation.correspondence import correspond
    from facecore.interpolation.coverage import face_area, face_pockets

    ict = fc.builtin_actor("ict")
    pockets = face_pockets(ict)
    assert 800 < pockets.sum() < 2000 and not (pockets & face_area(ict)).any()      # 1,243 measured
    p, marks = ict.points, ict.landmarks
    centres = np.array([p[[marks[f"{side}_eye_inner"], marks[f"{side}_eye_outer"]]].mean(axis=0)
                        for side in ("left", "right")] + [p[marks["nose_tip"]],
                                                          p[[marks["mouth_left"], marks["mouth_right"]]].mean(axis=0)])
    iod = fc.detect_landmarks(ict).interocular()
    near = np.linalg.norm(p[pockets][:, None] - centres[None], axis=2).min(axis=1) < 0.3 * iod
    assert near.mean() > 0.9          # 92.8 %: the rest are the cheeks' sides, seen edge on
    assert p[pockets, 2].min() > 0.0  # none on the back of the head (ICT's head spans z -92 .. 131 mm)
    with pytest.raises(fc.FaceError, match=r"follow must be a \(26719,\) mask"):
        correspond(ict, fc.builtin_actor("ada"), follow=np.zeros(3, dtype=bool))


# every real face of ../shared/data/faces, each topology once (ICT's identity000 is one of ICT's
# meshes; MakeHuman's is a whole body, cut to its head by the job)
SHARED_SCANS = ("ict-facekit/identity000.obj", "lee-perry-smith-head/LeePerrySmith.glb", "makehuman-hm08/base.obj",
                "mediapipe-face-geometry/canonical_face_model.obj", "mediapipe-face-geometry/face_model_with_iris.obj",
                "vtk-fran-face/fran_cut.vtk")
HEADS = {"identity000", "LeePerrySmith", "base", "face_sample", "ada"}      # whole heads: the face covered
MASKS = {"canonical_face_model", "face_model_with_iris", "fran_cut"}        # a face's front only


@pytest.mark.slow
@pytest.mark.timeout(1200)  # eight dense fits onto ICT's 26,719 vertices: ~1.5 min on 2 idle cores, more on a busy one
def test_register_the_real_faces_generated_faces_and_a_non_face(client, tmp_path):
    import trimesh
    from PIL import Image

    scans = tmp_path / "scans"
    scans.mkdir()
    for relative in SHARED_SCANS:
        source = shared_face(relative)
        (scans / source.name).write_bytes(source.read_bytes())
    # generated faces: one drawn from the face space (ICT's mesh: its weights are the known
    # answer) and the generator's ada (a mesh of her own)
    space = fc.FaceSpace()
    drawn = space.sample_weights(7)
    fc.save_actor(space.at(drawn, name="face_sample"), scans / "face_sample.obj")
    fc.save_actor(fc.builtin_actor("ada"), scans / "ada.obj")
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=80.0)
    fc.save_actor(fc.Actor(sphere.vertices, sphere.faces, name="ball"), scans / "ball.obj")
    spec = parse_spec({"job": "register", "output": "registered", "register": {
        "inputs": ["scans/*.obj", "scans/*.glb", "scans/*.vtk"], "preview_size": [96, 96], "formats": ["obj"]}},
        tmp_path)
    summary = fc.batch.run(spec, client=client, progress=False)
    records = {r["id"]: r for r in lines(spec.output / "manifest.jsonl")}
    assert set(records) == HEADS | MASKS | {"ball"}
    assert records["ball"]["status"] == "failed" and "face" in records["ball"]["error"].lower()
    assert (summary.planned, summary.done, summary.failed) == (9, 8, 1), {k: r["error"] for k, r in records.items()}
    ict = fc.builtin_actor("ict")
    fits = {}
    for name in HEADS | MASKS:
        folder = spec.output / name
        for output in ("registered.obj", "registered.hfp", "weights.json", "fit.json", "preview.png"):
            assert (folder / output).is_file(), (name, output)
        registered = fc.load_actor(folder / "registered.obj")
        assert registered.n_vertices == ict.n_vertices and np.array_equal(registered.faces, ict.faces)
        project = fc.load_project(folder / "registered.hfp")
        assert set(next(iter(project.actors.values())).regions) == set(ict.regions)
        assert len(json.loads((folder / "weights.json").read_text())["identity"]) == space.n_modes
        assert Image.open(folder / "preview.png").size == (192, 96)     # front and profile
        fits[name] = json.loads((folder / "fit.json").read_text())
    # the dense-morph issue's bounds: over the covered part a mean <= 0.5 mm and a 95th percentile
    # <= 2 mm to the scan, the landmarks within 2 % of the scan's interocular distance; 95 % of
    # the face covered where the scan has one (``face_coverage``); at most 0.05 % of the skin's
    # triangles flipped. The scans still short of one say by how much (measured), and are
    # checked to be short, so the test turns red the day they meet it.
    def fit_met(fit):
        return fit["mean_mm"] <= 0.5 and fit["p95_mm"] <= 2.0 and (
            "landmark_gap_median_mm" not in fit or fit["landmark_gap_median_mm"] <= 0.02 * fit["interocular_mm"])

    # Measured, each scan alone through this code path (coverage; mean / p95 mm; landmark gaps'
    # median; flipped): Lee 0.990, 0.30 / 1.05, 0.007; identity000 0.994; MakeHuman's head 0.984,
    # 0.35 / 1.30; ada 0.963, 0.15 / 0.68; MediaPipe's masks 0.962 and 0.967, 0.08 / 0.33 and
    # 0.09 / 0.49; fran 0.957, 0.20 / 0.70, 0.55 mm, 0.018 %. Before the fold repair stayed on
    # the scan (correspondence._fit: the data-less parts follow as rigidly as possible, the relaxed
    # patches stop growing after 4 passes, what still folds is filled a few rings at a time, every
    # skin vertex ending on the scan counts) fran covered 0.353 (0.634 of her face over 2 mm off it,
    # landmark gaps 8.3 mm), the canonical mask 0.857 (mean 0.60, p95 2.09 mm), ada 0.919 and the
    # mask with irises 0.948. A scan short of a bound goes in these two tables with by how much, and
    # is checked to be short, so that the test turns red the day it meets it.
    fit_short: dict = {}
    coverage_short: dict = {}   # name: (coverage, share of the face left off the scan)
    for name, fit in fits.items():
        assert fit_met(fit) != (name in fit_short), (name, fit_short.get(name), fit)
        assert fit["covered_vertices"] > 1000 and 80 <= fit["interocular_mm"] <= 110, (name, fit)   # in mm
        missed = fit["face_uncovered_off_scan"] + fit["face_uncovered_on_scan"]
        assert abs(fit["face_coverage"] + missed - 1.0) < 1e-4, (name, fit)
        if name in coverage_short:
            coverage, off = coverage_short[name]
            # short of the bound (red the day it is met), except within a hundredth of it, where
            # another CPU's rounding may land either side
            assert coverage - 0.05 <= fit["face_coverage"] < (0.95 if coverage < 0.94 else 1.0), (name, fit)
            assert abs(fit["face_uncovered_off_scan"] - off) <= 0.05, (name, fit)
        else:
            assert fit["face_coverage"] >= 0.95, (name, fit)
        assert fit["flipped_skin_triangles"] <= 0.0005, (name, fit)   # fran 0.018 % (was 0.058 %)
    # the body was cut to its head and neck, fran's scan (wound inside out) turned the right way
    # out (it was fitted on 102 of ICT's vertices, now on over 3,000), nothing else changed
    assert [n for n in fits if fits[n]["head_cropped"]] == ["base"]
    assert [n for n in fits if fits[n]["turned_outward"]] == ["fran_cut"]
    assert fits["base"]["scan_vertices"] < 0.6 * 19158
    # the face-space sample is on ICT's mesh: registered vertex by vertex, its weights found again
    assert fits["face_sample"]["max_mm"] == 0.0
    found = np.array(json.loads((spec.output / "face_sample" / "weights.json").read_text())["identity"])
    assert np.abs(found - drawn).max() < 1e-3, np.abs(found - drawn).max()        # was 17 sigma off before the pose fit
    csv = (spec.output / "report.csv").read_text().splitlines()
    assert len(csv) == 10 and csv[0].startswith("id,status,seconds,error,thumbnail")
    assert "ball,failed" in (spec.output / "report.csv").read_text()
    assert 'src="LeePerrySmith/preview.png"' in (spec.output / "report.html").read_text()


# synthesize --------------------------------------------------------------------------------
def _depth_mismatch(records, maps, du: float, dv: float) -> float:
    """Median |depth map at (u + du, v + dv) - landmark depth| over the visible landmarks (mm)."""
    errors = []
    for record, depth in zip(records, maps):
        marks = record["mediapipe_468"]
        uv = np.array(marks["points_2d"])
        z = np.array(marks["depth"])
        seen = np.array(marks["visible"])
        # pixel (i, j) has its centre at (j + 0.5, i + 0.5): map coordinates are v - 0.5, u - 0.5
        sampled = map_coordinates(depth.astype(float), [uv[seen, 1] - 0.5 + dv, uv[seen, 0] - 0.5 + du], order=1,
                                  cval=np.nan)
        errors.append(np.abs(sampled - z[seen]))
    errors = np.concatenate(errors)
    return float(np.nanmedian(errors))


@pytest.mark.slow
def test_synthesize_40_items_with_exact_ground_truth(client, tmp_path, capsys):
    from facecore.batch.plugin import NAME
    from facecore.batch.worker import render_contexts

    def contexts():
        return {c["pid"]: c for c in client.run(render_contexts).values()}

    spec = synth_spec(tmp_path, 5)
    before = contexts()
    summary = fc.batch.run(spec, client=client, progress=False)
    assert (summary.planned, summary.done, summary.failed) == (40, 40, 0)
    # one render context per worker process, made by its first item and reused by the rest
    after = contexts()
    ran = Counter(r["pid"] for r in summary.records)
    assert sum(ran.values()) == 40 and max(ran.values()) > 1
    for pid, n in ran.items():
        created, reused = (after[pid][k] - before[pid][k] for k in ("created", "reused"))
        assert created <= 1 and created + reused == n, (pid, n, before[pid], after[pid])
    out = spec.output
    ids = sorted(p.stem for p in (out / "images").glob("*.png"))
    assert len(ids) == 40
    records, maps = [], []
    for item in ids:
        record = json.loads((out / "landmarks" / f"{item}.json").read_text())
        camera = PinholeCamera.from_record(record["camera"])
        for name, n in (("mediapipe_468", 468), ("multipie_68", 68)):
            pts = np.array(record[name]["points_3d"])
            assert pts.shape == (n, 3)
            # the 3D landmarks project to the 2D ones under the saved camera within 0.5 px
            gap = np.linalg.norm(camera.project(pts)[:, :2] - np.array(record[name]["points_2d"]), axis=1)
            assert gap.max() <= 0.5
        with np.load(out / "maps" / f"{item}.npz") as npz:
            depth, normals = npz["depth"], npz["normals"]
        assert depth.shape == (64, 64) and normals.shape == (64, 64, 3)
        # a normal on every face pixel (silhouettes too), (0, 0, 0) on the background: no NaN
        face = np.isfinite(depth)
        seen = normals[face]
        assert np.isfinite(normals).all() and not normals[~face].any()
        assert face.sum() > 500 and np.allclose(np.linalg.norm(seen, axis=1), 1, atol=1e-4)
        assert np.median(seen[:, 2]) < -0.5             # the face looks back at the camera (z forward)
        assert sum(record["mediapipe_468"]["visible"]) > 150
        weights = json.loads((out / "weights" / f"{item}.json").read_text())
        assert len(weights["identity"]) == fc.FaceSpace().n_modes
        records.append(record)
        maps.append(depth)
    # the renderer drew what the saved camera sees: the depth map agrees with the landmarks'
    # depths best within half a pixel of where the camera puts them
    shifts = [(du, dv) for du in np.arange(-1.5, 1.51, 0.25) for dv in np.arange(-1.5, 1.51, 0.25)]
    mismatch = [_depth_mismatch(records, maps, du, dv) for du, dv in shifts]
    best = shifts[int(np.argmin(mismatch))]
    assert np.hypot(*best) <= 0.5, (best, min(mismatch))
    assert min(mismatch) < 0.6 < _depth_mismatch(records, maps, 1.5, 1.5)
    # identities differ, and an identity's weights are its own whatever the pose
    w0 = json.loads((out / "weights" / "000000-rest-front-studio.json").read_text())["identity"]
    assert w0 == json.loads((out / "weights" / "000000-talk.1-three-quarter-studio.json").read_text())["identity"]
    assert w0 != json.loads((out / "weights" / "000001-rest-front-studio.json").read_text())["identity"]

    # the same seed gives the same bytes (another run, other worker processes' order)
    again = synth_spec(tmp_path / "again", 1, views=("front",))
    (tmp_path / "again").mkdir()
    summary = fc.batch.run(again, client=client, progress=True)
    assert summary.done == 4
    now = contexts()
    assert all(now[pid]["created"] == after[pid]["created"] for pid in ran)      # none new
    # the Dask dashboard (bokeh) is served and its address printed
    assert summary.dashboard and f"dask dashboard: {summary.dashboard}\n" in capsys.readouterr().err
    with urllib.request.urlopen(summary.dashboard, timeout=30) as page:
        assert page.status == 200 and b"bokeh" in page.read().lower()
    # the worker plugin closes the contexts when a worker closes (here: when it is removed)
    client.unregister_worker_plugin(NAME)
    closed = contexts()
    assert all(c["open"] == 0 and c["closed"] == after[pid]["closed"] + after[pid]["open"] for pid, c in closed.items())
    for item in (p.stem for p in (again.output / "images").glob("*.png")):
        for folder, suffix in (("images", ".png"), ("landmarks", ".json"), ("maps", ".npz"), ("weights", ".json")):
            a = (out / folder / f"{item}{suffix}").read_bytes()
            assert a == (again.output / folder / f"{item}{suffix}").read_bytes(), (item, folder)


def _rays(camera: PinholeCamera) -> np.ndarray:
    """(H, W, 3) the pixel centres' rays in camera coordinates, scaled to depth 1 (z = 1)."""
    f, w, h = camera.focal_pixels, camera.width, camera.height
    u = (np.arange(w) + 0.5 - w / 2) / f
    v = -(np.arange(h) + 0.5 - h / 2) / f
    return np.stack(np.broadcast_arrays(u[None, :], v[:, None], np.ones((h, 1))), axis=2)


def test_normals_from_depth_known_answers():
    """Two tilted planes, one in front of the other, and a sphere: the normals are the surfaces'
    own, also on the silhouettes and along the step, never NaN; the background is (0, 0, 0)."""
    from facecore.batch.jobs.synthesize import normals_from_depth

    camera = PinholeCamera((0, 0, 0), (0, 0, 1), (0, 1, 0), 30.0, 80, 60)
    d = _rays(camera)
    # plane z = a x + b y + c: along a ray t d, t (1 - a dx - b dy) = c; its normal (a, b, -1) faces the camera
    back, front = (0.3, -0.2, 700.0), (-0.4, 0.25, 600.0)
    t_back = back[2] / (1 - back[0] * d[..., 0] - back[1] * d[..., 1])
    t_front = front[2] / (1 - front[0] * d[..., 0] - front[1] * d[..., 1])
    disc = np.hypot(d[..., 0], d[..., 1] - 0.02) < 0.09            # the front plane's patch, off-centre
    depth = np.where(disc, t_front, t_back)
    depth[:, :7] = np.nan                                           # background on the left
    n = normals_from_depth(depth.astype(np.float32), camera)
    assert n.dtype == np.float32 and np.isfinite(n).all()
    np.testing.assert_array_equal(n[:, :7], 0.0)
    step = disc & ~(np.roll(disc, 1, 0) & np.roll(disc, -1, 0) & np.roll(disc, 1, 1) & np.roll(disc, -1, 1))
    assert step.sum() > 10 and (~disc[:, 7]).all()      # the step's rim and the silhouette are checked too
    for (a, b, _), where in ((back, ~disc), (front, disc)):
        expected = np.array([a, b, -1.0]) / np.linalg.norm([a, b, -1.0])
        where = where.copy()
        where[:, :7] = False
        np.testing.assert_allclose(n[where], np.broadcast_to(expected, n[where].shape), atol=2e-4)

    # a sphere of radius 60 mm at 700 mm: n = (p - centre) / r
    centre, r = np.array([10.0, -5.0, 700.0]), 60.0
    dc = d @ centre
    dd = (d * d).sum(axis=2)
    disc2 = dc ** 2 - dd * (centre @ centre - r ** 2)
    with np.errstate(invalid="ignore"):
        t = (dc - np.sqrt(disc2)) / dd
    sphere = np.where(disc2 > 0, t, np.nan)
    n = normals_from_depth(sphere.astype(np.float32), camera)
    face = np.isfinite(sphere)
    assert np.isfinite(n).all() and np.allclose(n[~face], 0.0)
    truth = (t[..., None] * d - centre) / r
    angle = np.degrees(np.arccos(np.clip((n * truth).sum(axis=2), -1, 1)))
    np.testing.assert_allclose(np.linalg.norm(n[face], axis=1), 1.0, atol=1e-5)
    # a pixel's differences span a pixel of a surface that turns fast near the rim: measured,
    # the silhouette ring is 7.6 degrees off at the median (15.5 at most), the next 7.3 at most,
    # the rest 1.1 at most
    inner = binary_erosion(face)
    rim, next_ring, rest = face & ~inner, inner & ~binary_erosion(inner), binary_erosion(inner)
    assert rim.sum() > 40 and np.median(angle[rim]) < 10.0 and angle[rim].max() < 20.0
    assert angle[next_ring].max() < 10.0 and angle[rest].max() < 1.5


# faults ------------------------------------------------------------------------------------
@pytest.mark.slow
def test_a_killed_worker_loses_nothing(client, tmp_path):
    spec = synth_spec(tmp_path, 2, views=("front",))       # 8 items
    pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(record):
        # mid-run (both workers busy with the queue): kill the worker that did not just report
        if not killed and len(Manifest(spec.output).records) >= 3:
            victim = next(p for p in pids if p != record["pid"])
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    summary = fc.batch.run(spec, client=client, progress=False, on_record=kill_one)
    assert killed
    assert (summary.done, summary.failed) == (8, 0)
    rows = lines(spec.output / "manifest.jsonl")
    assert len(rows) == 8 and len({r["id"] for r in rows}) == 8                    # each item exactly once
    for r in rows:
        assert r["status"] == "done" and all((spec.output / p).is_file() for p in r["outputs"])
        with np.load(spec.output / f"maps/{r['id']}.npz") as npz:
            assert npz["depth"].shape == (64, 64)
    assert not [p for p in spec.output.rglob("*") if p.name.startswith(".")]          # no temporaries left
    client.wait_for_workers(2, timeout=60)


@pytest.mark.slow
def test_resume_redoes_only_what_is_missing(client, tmp_path, monkeypatch):
    spec = synth_spec(tmp_path, 2)       # 16 items

    class Stop(Exception):
        pass

    def interrupt(record):
        if len(Manifest(spec.output).records) == 6:
            raise Stop

    with pytest.raises(Stop):
        fc.batch.run(spec, client=client, progress=False, on_record=interrupt)
    first = {r["id"] for r in lines(spec.output / "manifest.jsonl")}
    assert len(first) == 6
    summary = fc.batch.run(spec, client=client, progress=False, resume=True)
    assert (summary.skipped, summary.done) == (6, 10)
    assert {r["id"] for r in summary.records}.isdisjoint(first)
    assert len(Manifest(spec.output).records) == 16
    # nothing left: a resume runs nothing; a dry run counts without a cluster
    assert fc.batch.run(spec, client=client, progress=False, resume=True).done == 0
    assert fc.batch.run(spec, progress=False, resume=True, dry_run=True).skipped == 16
    # a changed spec entry redoes its items only: the three-quarter view moved up
    moved = synth_spec(tmp_path, 2, views=("front", {"name": "three-quarter", "azimuth": 35, "elevation": 20}))
    summary = fc.batch.run(moved, client=client, progress=False, resume=True)
    assert (summary.skipped, summary.done) == (8, 8)
    assert all(r["id"].endswith("-three-quarter-studio") for r in summary.records)

    # facecore's data is an input too: rebuilt built-ins redo the items that use them, only those
    from facecore.resources import resources_folder

    real = resources_folder()
    copy = tmp_path / "resources"
    for path in real.rglob("*"):
        if path.is_file():
            (copy / path.relative_to(real)).parent.mkdir(parents=True, exist_ok=True)
            (copy / path.relative_to(real)).symlink_to(path)
    monkeypatch.setenv("HUMANFACTORY_RESOURCES", str(copy))
    assert fc.batch.run(moved, progress=False, resume=True, dry_run=True).skipped == 16    # same bytes elsewhere

    def rebuilt(relative):
        target = copy / relative
        data = target.read_bytes()
        target.unlink()
        target.write_bytes(data + b"\0")

    rebuilt("actors/ada.hfp")             # not used by synthesize
    assert fc.batch.run(moved, progress=False, resume=True, dry_run=True).skipped == 16
    rebuilt("ict/identity_modes.npy")     # the face space's modes
    assert fc.batch.run(moved, progress=False, resume=True, dry_run=True).skipped == 0


# render ------------------------------------------------------------------------------------
@pytest.mark.slow
def test_render_takes_into_videos_and_glb(client, tmp_path):
    import subprocess

    import imageio_ffmpeg
    from voice import say

    def script(expression):
        return fc.Script({"emotion": [fc.Key(0.0, "rest"), fc.Key(0.3, expression)]}).to_text()

    (tmp_path / "take.txt").write_text(script("smile"))
    (tmp_path / "voice.wav").write_bytes(say("hi there").wav())
    table = {"job": "render", "output": "takes", "render": {
        "actors": ["builtin:ada"], "takes": [{"name": "voice", "audio": "voice.wav", "text": "hi there"},
                                             {"name": "smile", "script": "take.txt"}],
        "fps": 10.0, "size": [64, 64], "gltf": True}}
    summary = fc.batch.run(parse_spec(table, tmp_path), client=client, progress=False)
    assert (summary.done, summary.failed) == (2, 0), summary.records
    out = tmp_path / "takes"
    for item, sound in (("ada-voice", True), ("ada-smile", False)):
        video = out / f"{item}.mp4"
        assert video.read_bytes()[4:8] == b"ftyp"
        probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(video)],
                               capture_output=True, text=True).stderr
        assert "Video: h264" in probe and ("Audio: aac" in probe) == sound, probe
        assert (out / f"{item}.glb").read_bytes()[:4] == b"glTF"
    # the script file is an input: editing it redoes that take only
    (tmp_path / "take.txt").write_text(script("surprise"))
    again = fc.batch.run(parse_spec(table, tmp_path), client=client, progress=False, resume=True)
    assert (again.skipped, again.done) == (1, 1) and again.records[0]["id"] == "ada-smile"
