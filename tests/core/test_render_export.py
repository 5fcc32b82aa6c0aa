"""Rendering (offscreen pyvista) and export (glTF morph targets, point caches)."""
import struct

import numpy as np
import pytest

import facecore as fc
from facecore.animation.export import morph_targets


def short_script():
    return fc.Script({"emotion": [fc.Key(0, "rest"), fc.Key(0.4, "smile"), fc.Key(0.8, "surprise")],
                      "speech": fc.speech_track("hi", start=0.1)})


def test_glb_has_named_targets_and_the_script_animation(ada, tmp_path):
    import pygltflib

    script = short_script()
    path = fc.export_gltf(ada, tmp_path / "ada.glb", script, fps=10)
    gltf = pygltflib.GLTF2().load(str(path))
    mesh = gltf.meshes[0]
    names = mesh.extras["targetNames"]
    library = fc.expression_library(ada)
    signed = sum(lo < 0 for lo, _ in fc.AMA_PROCEDURES.values())
    assert len(names) == len(mesh.primitives[0].targets) == len(library) + len(fc.AMA_PROCEDURES) + signed
    assert "expr:smile" in names and "ama:VERTICAL_JAW" in names and "ama:LEFT_EYELID-" in names
    sampler = gltf.animations[0].samplers[0]
    times = gltf.accessors[sampler.input]
    frames = int(np.floor(script.duration * 10 + 1e-9)) + 1
    assert times.count == frames and times.max[0] == pytest.approx((frames - 1) / 10)
    assert gltf.accessors[sampler.output].count == frames * len(names)
    # the positions and one target read back exactly (float32)
    blob = gltf.binary_blob()
    view = gltf.bufferViews[gltf.accessors[mesh.primitives[0].attributes.POSITION].bufferView]
    positions = np.frombuffer(blob[view.byteOffset:view.byteOffset + view.byteLength], dtype=np.float32)
    np.testing.assert_array_equal(positions.reshape(-1, 3), (ada.points * 0.001).astype(np.float32))   # metres
    k = names.index("expr:smile")
    view = gltf.bufferViews[gltf.accessors[mesh.primitives[0].targets[k]["POSITION"]].bufferView]
    smile = np.frombuffer(blob[view.byteOffset:view.byteOffset + view.byteLength], dtype=np.float32).reshape(-1, 3)
    np.testing.assert_allclose(smile, morph_targets(ada)["expr:smile"] * 0.001, atol=1e-7)
    assert [m.name for m in gltf.materials] == ["skin", "right_eyeball", "left_eyeball"]
    import trimesh

    scene = trimesh.load(path, process=False)
    assert sum(len(geometry.faces) for geometry in scene.geometry.values()) == len(ada.faces)
    assert np.ptp(scene.bounds, axis=0).max() < 0.5                                   # a head in metres
    with pytest.raises(fc.FaceError, match="writes .glb files"):
        fc.export_gltf(ada, tmp_path / "ada.gltf")


def test_point_cache_is_exact(ada, tmp_path):
    script = short_script()
    path = fc.export_point_cache(ada, script, tmp_path / "ada.pc2", fps=10)
    data = path.read_bytes()
    magic, version, count, start, rate, samples = struct.unpack("<12siiffi", data[:32])
    assert magic == b"POINTCACHE2\0" and version == 1 and count == ada.n_vertices
    frames = np.frombuffer(data[32:], dtype="<f4").reshape(samples, count, 3)
    assert samples == int(np.floor(script.duration * 10 + 1e-9)) + 1
    np.testing.assert_array_equal(frames[4], fc.render_frame(ada, script, 0.4).astype(np.float32))
    folder = fc.export_point_cache(ada, script, tmp_path / "frames", fps=5)
    objs = sorted(folder.glob("frame_*.obj"))
    assert len(objs) == int(np.floor(script.duration * 5 + 1e-9)) + 1
    back = fc.load_actor(objs[2])
    np.testing.assert_allclose(back.points, fc.render_frame(ada, script, 0.4), atol=1e-12)


def test_render_video_gif_and_png_sequence(ada, tmp_path):
    pytest.importorskip("pyvista")   # rendering is an optional extra
    import imageio_ffmpeg

    script = short_script()
    calls = []
    video = fc.render(ada, script, tmp_path / "ada.mp4", fps=10, size=(96, 80), views=["front", "profile"],
                      progress=lambda done, total: calls.append((done, total)))
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    count = sum(1 for _ in reader)
    frames = int(np.floor(script.duration * 10 + 1e-9)) + 1
    assert count == frames and meta["size"] == (192, 80)
    assert calls[-1] == (frames, frames)
    gif = fc.render(fc.Project([ada]), script, tmp_path / "ada.gif", fps=10, size=(64, 64), end=0.3, progress=False)
    from PIL import Image

    with Image.open(gif) as image:
        assert image.n_frames == 4
    first = fc.render(ada, script, tmp_path / "seq.png", fps=5, size=(64, 64), progress=False)
    pngs = sorted(tmp_path.glob("seq_*.png"))
    assert first == pngs[0] and len(pngs) == int(np.floor(script.duration * 5 + 1e-9)) + 1
    # the smile shows: the frame at the smile key differs from the rest frame around the mouth
    a, b = (np.asarray(Image.open(p)) for p in (pngs[0], pngs[2]))
    assert np.abs(a.astype(int) - b.astype(int)).sum() > 0
    with pytest.raises(fc.FaceError, match="the formats are"):
        fc.render(ada, script, tmp_path / "ada.avi")
    with pytest.raises(fc.FaceError, match="unknown view 'top'"):
        fc.render(ada, script, tmp_path / "ada.mp4", views=["top"], progress=False)


def test_render_inbetween_strip(ada, bruno, tmp_path):
    pytest.importorskip("pyvista")
    from PIL import Image

    from facecore.rendering import render_strip

    blend = fc.ActorBlend(ada, bruno)
    path = render_strip([blend.at(l) for l in (0, 1 / 3, 2 / 3, 1)], tmp_path / "strip.png", size=(80, 100),
                        views=["front", "three-quarter"])
    with Image.open(path) as image:
        assert image.size == (320, 200)
        pixels = np.asarray(image)[..., :3].astype(int)
    # four faces, lit, not four blank tiles
    for k in range(4):
        tile = pixels[:100, 80 * k:80 * (k + 1)]
        assert np.abs(tile - tile[0, 0]).sum(axis=2).max() > 100


def test_lash_cards_and_the_open_neck_are_drawn_from_both_sides():
    """ICT's lash strips are thin cards, and its head and neck an open shell: their faces (all
    corners in an *eyelashes region or the head_and_neck part), and only those, are drawn from
    behind in their own colour, not the dark of the mouth's inside."""
    from facecore import ict
    from facecore.rendering import card_faces

    actor = fc.builtin_actor("ict")
    cards = card_faces(actor)
    own = np.zeros(actor.n_vertices, dtype=bool)
    for part in ("left_eyelashes", "right_eyelashes", "head_and_neck"):
        a, b = ict.PARTS[part]
        own[a:b] = True
    np.testing.assert_array_equal(cards, own[actor.faces].all(axis=1))
    assert 500 < cards.sum() < 0.2 * len(actor.faces)
    assert not card_faces(fc.builtin_actor("ada")).any()


def _ict_from_below(renderer) -> np.ndarray:
    """The renderer's picture of ICT from below and to its left (60 degrees round, 25 down), where
    the open bottom of the neck shows."""
    from facecore.cameras import CameraPreset

    renderer.plotter.camera_position = [tuple(800 * CameraPreset(60.0, -25.0).direction()), (0, -80, 0), (0, 1, 0)]
    renderer.plotter.reset_camera()
    return renderer.frame()


def test_the_open_neck_is_skin_from_below():
    """Seen from below, the far shoulder's inside shows through ICT's open neck: drawn as the
    mouth's dark inside it was a black hole (about 2,000 near-black pixels); drawn in the skin's
    colour, none."""
    pytest.importorskip("pyvista")
    from facecore import rendering

    actor = fc.builtin_actor("ict")
    dark = lambda image: int((image.astype(int).sum(axis=2) < 90).sum())
    with rendering.FrameRenderer(actor, (240, 240), ["front"], background="#596273") as renderer:
        assert dark(_ict_from_below(renderer)) < 20
    lashes_only = lambda a, cards=rendering.card_faces: cards(a.replace(regions={
        k: r for k, r in a.regions.items() if k != "head_and_neck"}))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(rendering, "card_faces", lashes_only)
        with rendering.FrameRenderer(actor, (240, 240), ["front"], background="#596273") as renderer:
            assert dark(_ict_from_below(renderer)) > 300


def test_frames_light_the_mouth_and_lashes_by_the_pose():
    """A render's frames recolour what follows the pose (``facecore.pose_colors``) in every part
    drawn: no white teeth between ICT's closed lips, white teeth in AI; set_colors (a morph's
    colours) keeps the pose's light over the new colours."""
    pytest.importorskip("pyvista")
    from facecore.rendering import FrameRenderer

    actor = fc.builtin_actor("ict")
    ai = fc.apply_parameters(actor, dict(fc.expression_library(actor)["AI"].parameters), clamp=True)
    # teeth white: near grey (the skin and lips are far redder than blue) and bright
    white = lambda image: int(((image.min(axis=2) > 150) & (np.ptp(image.astype(int), axis=2) < 45)).sum())
    with FrameRenderer(actor, (200, 200), ["front"]) as renderer:
        renderer.focus(actor.points[actor.landmarks["upper_lip"]], 4.0)
        assert white(renderer.frame()) < 5
        assert white(renderer.frame(ai)) > 50
        assert white(renderer.frame(actor.points)) < 5
        renderer.set_colors(actor.shown_colors)
        assert white(renderer.frame()) < 5


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_a_failed_render_leaves_nothing_behind(ada, tmp_path, suffix):
    """The progress callback (the app's dialog, a user's script) fails at the third frame."""
    def fail(done, total):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        fc.render(ada, short_script(), tmp_path / f"x{suffix}", fps=10, size=(64, 64), progress=fail)
    assert list(tmp_path.iterdir()) == []   # neither the video nor its .part file


def test_a_renderer_shows_another_mesh_in_its_window(ada, bruno):
    """``FrameRenderer.show`` swaps the mesh in the same window (batch workers keep one render
    context for many items): the picture is the one a new renderer of that mesh draws."""
    pytest.importorskip("pyvista")
    from facecore.rendering import FrameRenderer

    with FrameRenderer(bruno, (64, 48), ("front", "profile")) as fresh:
        expected = fresh.frame()
    with FrameRenderer(ada, (64, 48), ("front", "profile")) as renderer:
        window = renderer.plotter.render_window
        first = renderer.frame()
        renderer.show(bruno)
        assert renderer.plotter.render_window is window
        shown = renderer.frame()
        with pytest.raises(fc.FaceError, match="points must have shape"):
            renderer.frame(ada.points)              # ada's mesh is gone: bruno's vertex count now
    assert np.abs(first.astype(int) - expected).mean() > 5          # ada and bruno look different
    assert np.abs(shown.astype(int) - expected).max() <= 2, np.abs(shown.astype(int) - expected).max()


def _flat_mask(renderer, actor, points, rows) -> np.ndarray:
    """(H, W) bool: the pixels of the renderer's picture at ``points`` that show the vertices
    ``rows`` (drawn white and unlit, everything else black), the renderer's colours put back."""
    flags = np.zeros((actor.n_vertices, 3))
    flags[rows] = 1.0
    props = [a.GetProperty() for r in renderer.plotter.renderers for a in r.GetActors()]
    lit = [p.GetLighting() for p in props]
    for p in props:
        p.SetLighting(False)
    pose, renderer._pose = renderer._pose, None
    renderer.set_colors(flags)
    mask = renderer.frame(points).min(axis=2) > 200
    renderer._pose = pose
    renderer.set_colors(actor.shown_colors)
    for p, on in zip(props, lit):
        p.SetLighting(on)
    return mask


def test_the_side_teeth_are_teeth_in_the_mouths_shadow():
    """From three-quarter view in AI the far side's teeth show across the mouth, deep in it.
    Lit as the skin (the three lights' highlights and shadows on ICT's coarse cusps) and dimmed
    to grey, they read as a grey-white jagged heap: their pixels nearly grey ((R - B) / mean
    0.10) and rough (the mean |Laplacian| of their light 0.15 of its mean). Lit as a cavity
    (``rendering.MOUTH_LIGHTING``), in the warm light bounced off the mouth's red: 0.42 and 0.10."""
    pytest.importorskip("pyvista")
    from facecore.rendering import MOUTH_LIGHTING, FrameRenderer, mouth_faces

    actor = fc.builtin_actor("ict")
    ai = fc.apply_parameters(actor, dict(fc.expression_library(actor)["AI"].parameters), clamp=True)
    teeth = actor.regions["teeth"].indices
    z = actor.points[teeth, 2]
    m = actor.landmarks
    with FrameRenderer(actor, (480, 480), ["three-quarter"]) as renderer:
        renderer.focus(0.5 * (ai[m["upper_lip"]] + ai[m["lower_lip"]]), 4.5)
        side = _flat_mask(renderer, actor, ai, teeth[z < z.max() - 8])
        image = renderer.frame(ai).astype(float)
        mouth = [a for a in renderer.plotter.renderer.GetActors() if a.GetMapper().GetInput().GetNumberOfCells()
                 == mouth_faces(actor).sum()]
    assert len(mouth) == 1 and mouth[0].GetProperty().GetSpecular() == MOUTH_LIGHTING["specular"]
    light = image.mean(axis=2)
    inner = side & np.roll(side, 1, 0) & np.roll(side, -1, 0) & np.roll(side, 1, 1) & np.roll(side, -1, 1)
    laplacian = np.abs(4 * light - np.roll(light, 1, 0) - np.roll(light, -1, 0) - np.roll(light, 1, 1)
                       - np.roll(light, -1, 1))
    assert side.sum() > 1000
    warmth = ((image[side, 0] - image[side, 2]) / np.maximum(light[side], 1.0)).mean()
    assert warmth > 0.3
    assert laplacian[inner].mean() < 0.12 * light[side].mean()
