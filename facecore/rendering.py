"""Offscreen rendering of actors and scripts into images and videos (pyvista, imageio-ffmpeg).

The only facecore module that touches VTK: the model never imports it (``fc.render`` loads it
on first call), so headless use of the model stays free of VTK.

Camera presets: ``facecore.cameras.CAMERAS`` ("front", "three-quarter", "profile" = "left": the
actor's left side, "right"), the same table as the editor's viewport.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .actor import Actor
from .cameras import CAMERAS, PinholeCamera, camera_position
from .errors import FaceError
from .files.atomic import resolve_target
from .mesh_normals import MeshNormals
from .pose_colors import pose_colors, shown_colors_at
from .topology import vertex_normals

FORMATS = (".mp4", ".gif", ".png")


def _pyvista():
    import pyvista as pv  # each Plotter is made off_screen: never pyvista's global switch, which
    return pv              # would also turn the app's interactive viewports off


class FrameRenderer:
    """One offscreen window showing an actor in one or more views side by side; ``frame`` gives
    the (H, W, 3) uint8 image for new points of the same mesh."""

    def __init__(self, actor: Actor, size=(640, 480), views: Sequence[str] = ("front",), background="#2b2d31",
                 exact_depth: bool = False):
        """exact_depth: smooth edges with FXAA (a filter over the finished picture) instead of
        multisampling, whose depth buffer is one sample's, a fraction of a pixel off the pixel
        centre; ``depth`` is then exactly at the pixel centres (ground truth for ``look_through``)."""
        pv = _pyvista()
        views = list(views) or ["front"]
        bad = [vw for vw in views if vw not in CAMERAS]
        if bad:
            raise FaceError(f"unknown view {bad[0]!r}; the views are {', '.join(CAMERAS)}")
        w, h = _size(size)
        self.views = views
        self.plotter = pv.Plotter(off_screen=True, window_size=(w * len(views), h), shape=(1, len(views)),
                                  border=False, lighting="three lights")
        if exact_depth:
            self.plotter.disable_anti_aliasing()
            self.plotter.enable_anti_aliasing("fxaa")
        self.plotter.set_background(background)
        # no frustum culling: the culler asks each actor for its bounds every render, and a
        # mesh whose points moved recomputes them over its cells (VTK 9's bounds of the points
        # that cells use), a sixth of a played 100k-vertex frame; an actor out of view draws
        # no pixel, so the pictures are the same
        for renderer in self.plotter.renderers:
            renderer.GetCullers().RemoveAllItems()
        self.show(actor)

    def show(self, actor: Actor) -> None:
        """Show ``actor`` (any mesh) instead of the current one, in the same window: the render
        context is kept (batch workers reuse one across items), the views re-framed on it."""
        pv = _pyvista()
        self.plotter.clear_actors()
        self.meshes = []
        self._faces = np.asarray(actor.faces)
        self._normals = MeshNormals(self._faces, actor.n_vertices)
        # the colours as shown at rest, and those that follow the pose (the light in the mouth,
        # the lashes over shut lids: facecore.pose_colors), recomputed when the openings change
        self._shown = np.asarray(actor.shown_colors)
        self._pose = pose_colors(actor)
        self._points = np.asarray(actor.points)
        self._openings = None
        rgb = (shown_colors_at(actor) * 255).astype(np.uint8)
        cards = card_faces(actor)
        mouth = mouth_faces(actor)
        self._sides = []   # PolyData of the faces' other sides, sharing the meshes' points and normals
        self._rgb_parts = []   # the PolyData that carry the vertex colours ("rgb")
        for k, view in enumerate(self.views):
            self.plotter.subplot(0, k)
            mesh = pv.PolyData.from_regular_faces(np.array(actor.points), self._faces)
            mesh.point_data["Normals"] = vertex_normals(np.asarray(actor.points), self._faces)
            mesh.point_data.active_normals_name = "Normals"
            mesh.point_data["rgb"] = rgb
            if mouth.any():
                # the mouth's inside apart, lit as a cavity is (MOUTH_LIGHTING)
                self._lit_part(pv, mesh, mouth, rgb, culling="back", **MOUTH_LIGHTING)
                vtk_actor = self._lit_part(pv, mesh, ~mouth, rgb, culling="back", **SKIN_LIGHTING)
            else:
                vtk_actor = self.plotter.add_mesh(mesh, scalars="rgb", rgb=True, culling="back", **SKIN_LIGHTING)
                self._rgb_parts.append(mesh)
            # the same surface seen from inside (the mouth cavity when the jaw opens) is dark;
            # thin cards (eyelashes) are seen from both sides in their own colour: their backs
            # drawn dark made a heavy black band along the lids
            inside = mesh if not cards.any() else self._part(pv, mesh, ~cards)
            self.plotter.add_mesh(inside, color=(0.16, 0.05, 0.05), culling="front", ambient=0.2, diffuse=0.5,
                                  specular=0.0)
            if cards.any():
                self._lit_part(pv, mesh, cards, rgb, culling="front", specular=0.0)
            vtk_actor.prop.interpolation = "gouraud"
            self.meshes.append(mesh)
            self._place_camera(view)
        self.n_vertices = actor.n_vertices
        # numpy views of each view's VTK points and normals (base ndarrays: the kernel's one type)
        self._arrays = [(np.asarray(mesh.points), np.asarray(mesh.point_data["Normals"])) for mesh in self.meshes]
        if self._pose is not None:
            self._openings = self._pose.openings(self._points)

    def _lit_part(self, pv, mesh, keep: np.ndarray, rgb: np.ndarray, **props):
        """Draw the mesh's faces where ``keep`` (F,) bool in the vertex colours ``rgb`` (V, 3)
        uint8, lit with the mesh's vertex normals (flat shading lit each triangle alone) and
        ``props`` (add_mesh's culling, ambient, diffuse, specular ...); recoloured where it is
        drawn (add_mesh draws a copy of its colours). Returns the VTK actor."""
        part = self._part(pv, mesh, keep)
        part.point_data["rgb"] = rgb
        vtk_actor = self.plotter.add_mesh(part, scalars="rgb", rgb=True, **props)
        vtk_actor.prop.interpolation = "gouraud"
        shown = vtk_actor.mapper.dataset
        self._sides[-1] = shown
        self._rgb_parts.append(shown)
        return vtk_actor

    def _part(self, pv, mesh, keep: np.ndarray):
        """A PolyData of the mesh's faces where ``keep`` (F,) bool that shares the mesh's points
        and normals (the same VTK arrays: it follows ``frame`` with nothing copied, and its
        mapper draws from the mesh's uploaded buffers)."""
        part = pv.PolyData.from_regular_faces(np.array(mesh.points), self._faces[keep])
        part.SetPoints(mesh.GetPoints())
        part.GetPointData().SetNormals(mesh.GetPointData().GetNormals())
        self._sides.append(part)
        return part

    def _place_camera(self, view: str, zoom: float = 1.3) -> None:
        self.plotter.camera_position = camera_position(view, (0.0, 0.0, 0.0), 1.0)   # the direction; reset fits
        self.plotter.reset_camera()
        self.plotter.camera.zoom(zoom)

    def focus(self, point, zoom: float) -> None:
        """Aim every view at ``point`` (3,) and zoom in (close-ups of the mouth or eyes)."""
        for k, view in enumerate(self.views):
            self.plotter.subplot(0, k)
            self._place_camera(view, zoom)
            camera = self.plotter.camera
            shift = np.asarray(point, dtype=float) - np.asarray(camera.focal_point)
            camera.focal_point = tuple(np.asarray(camera.focal_point) + shift)
            camera.position = tuple(np.asarray(camera.position) + shift)

    def look_through(self, camera: PinholeCamera, near: float = 10.0, far: float = 10000.0) -> None:
        """Show the (single) view through ``camera``, clipping at ``near``/``far`` mm (fixed, so
        that ``depth`` reads the z-buffer with the range the picture was drawn with)."""
        w, h = self.plotter.window_size
        if len(self.views) != 1 or (w, h) != (camera.width, camera.height):
            raise FaceError(f"look_through needs a one-view renderer of {camera.width} x {camera.height} pixels, "
                            f"this one has {len(self.views)} views of {w} x {h}")
        self.plotter.subplot(0, 0)
        vtk_camera = self.plotter.camera
        vtk_camera.position = camera.position
        vtk_camera.focal_point = camera.focal_point
        vtk_camera.up = camera.view_up
        vtk_camera.view_angle = camera.fov
        vtk_camera.clipping_range = (float(near), float(far))
        self._clipping = (float(near), float(far))
        # pyvista resets the clipping range on render unless the camera is marked as set
        self.plotter.camera_set = True

    def set_lights(self, lights=None) -> None:
        """Light the scene with ``lights``: (azimuth, elevation, intensity) triples in the face
        frame (degrees as in ``facecore.cameras``; scene lights aimed at the origin); None for
        the default three-light kit."""
        pv = _pyvista()
        self.plotter.remove_all_lights()
        if lights is None:
            self.plotter.enable_3_lights()
            return
        from .cameras import CameraPreset

        for azimuth, elevation, intensity in lights:
            position = 1000.0 * CameraPreset(float(azimuth), float(elevation)).direction()
            self.plotter.add_light(pv.Light(position=tuple(position), focal_point=(0.0, 0.0, 0.0),
                                            intensity=float(intensity), light_type="scene light"))

    def depth(self) -> np.ndarray:
        """(H, W) float32 mm: the depth along the view axis of the surface seen at each pixel
        (row 0 the top), NaN where nothing is; from the last ``frame`` (after ``look_through``)."""
        from vtkmodules.util.numpy_support import vtk_to_numpy
        from vtkmodules.vtkCommonCore import vtkFloatArray

        near, far = getattr(self, "_clipping", self.plotter.camera.clipping_range)
        w, h = self.plotter.window_size
        buffer = vtkFloatArray()
        # read straight from the window: pyvista's get_image_depth goes through an image filter
        # that renders the scene again
        self.plotter.render_window.GetZbufferData(0, 0, w - 1, h - 1, buffer)
        zbuffer = vtk_to_numpy(buffer).astype(np.float64).reshape(h, w)[::-1]
        with np.errstate(divide="ignore", invalid="ignore"):
            z = -2 * near * far / ((zbuffer - 0.5) * 2 * (far - near) - near - far)   # OpenGL's depth, inverted
        z[~(zbuffer < 1.0)] = np.nan
        return z.astype(np.float32)

    def set_colors(self, colors: np.ndarray) -> None:
        """Set the mesh's vertex colours as shown at rest, (V, 3) floats in 0..1 (a morph's
        inbetween's ``shown_colors``); the pose's light (``pose_colors``) is laid over them."""
        self._shown = np.asarray(colors, dtype=np.float64)
        rgb = self._shown
        if self._pose is not None:
            rgb = np.array(rgb)
            self._openings = self._pose.openings(self._points)
            rgb[self._pose.rows] = self._pose.colors(self._points, self._shown, self._openings)
        self._write_rgb(slice(None), rgb)

    def _write_rgb(self, rows, values: np.ndarray) -> None:
        """Write colours (K, 3) in 0..1 into the vertices ``rows`` of every coloured part."""
        values = (np.asarray(values) * 255).astype(np.uint8)
        for part in self._rgb_parts:
            part.point_data["rgb"][rows] = values
            part.GetPointData().GetArray("rgb").Modified()

    def _follow_pose(self, points: np.ndarray, normals: np.ndarray) -> None:
        """The rows that follow the pose (``facecore.pose_colors``): the lashes' ``normals``
        (V, 3, written in place) over shut lids, lit as the lid under them; their colours,
        recomputed when the lips' or lids' openings changed since the last frame."""
        self._points = points
        if self._pose is None:
            return
        openings = self._pose.openings(points)
        self._pose.normals(normals, openings)
        if self._openings is not None and np.allclose(openings, self._openings, rtol=0.0, atol=0.01):
            return
        self._openings = openings
        self._write_rgb(self._pose.rows, self._pose.colors(points, self._shown, openings))

    def frame(self, points=None) -> np.ndarray:
        """(H, W, 3) uint8: the views rendered with ``points`` (V, 3) (None: as they are)."""
        if points is not None:
            points = np.asarray(points, dtype=float)
            if points.shape != (self.n_vertices, 3):
                raise FaceError(f"points must have shape {(self.n_vertices, 3)}, got {points.shape}")
            # the points copied into the first view's VTK array, the normals computed from
            # there straight into its normals (the kernel's one type of arguments, no copy);
            # other views get copies, the faces' other sides share the arrays
            first, normals = self._arrays[0]
            first[...] = points
            self._normals.into(first, out=normals)
            self._follow_pose(points, normals)
            for mesh, (p, n) in zip(self.meshes, self._arrays):
                if p is not first:
                    p[...] = first
                    n[...] = normals
                mesh.GetPoints().Modified()
                mesh.GetPointData().GetNormals().Modified()
        self.plotter.render()
        return np.asarray(self.plotter.screenshot(return_img=True))[..., :3].copy()

    def close(self) -> None:
        """Close the offscreen window and free its render context."""
        self.plotter.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# how the skin and the mouth's inside take the lights. No light reaches into a mouth straight:
# inside it is lit by what the lips and cheeks let through and bounce (the shading and the
# pose's light in its colours). Lit as the skin, the three lights' highlights and shadows on
# ICT's coarse molar cusps (white specular on teeth shaded to a third) drew the side teeth
# seen from three-quarter view as a grey-white jagged heap
SKIN_LIGHTING = dict(specular=0.15, specular_power=12)
MOUTH_LIGHTING = dict(ambient=0.45, diffuse=0.6, specular=0.0)


def mouth_faces(actor: Actor) -> np.ndarray:
    """(F,) bool: the faces of a mouth's inside, lit as a cavity (``MOUTH_LIGHTING``): all
    three corners in the regions ``pose_colors.MOUTH_INSIDE`` (ICT's mouth socket, gums and
    tongue, teeth), for an actor that has them all; none otherwise."""
    from .pose_colors import MOUTH_INSIDE

    inside = np.zeros(actor.n_vertices, dtype=bool)
    if not all(name in actor.regions for name in MOUTH_INSIDE):
        return np.zeros(len(actor.faces), dtype=bool)
    for name in MOUTH_INSIDE:
        inside[actor.regions[name].indices] = True
    return inside[np.asarray(actor.faces)].all(axis=1)


def card_faces(actor: Actor) -> np.ndarray:
    """(F,) bool: the faces drawn from behind in their own colour, not the dark of a cavity:
    the actor's thin cards, all three corners in a region named ``*eyelashes`` (ICT's lash
    strips, seen from both sides), and the open shell of the head and neck, all three corners
    in a region named ``head_and_neck`` (ICT's scalp, neck and shoulders, open at the bottom:
    the far shoulder's inside, seen through the cut in profile, drew a black hole under the neck)."""
    inside = np.zeros(actor.n_vertices, dtype=bool)
    for name, region in actor.regions.items():
        if name.endswith("eyelashes") or name == "head_and_neck":
            inside[region.indices] = True
    return inside[np.asarray(actor.faces)].all(axis=1)


def _size(size) -> tuple[int, int]:
    try:
        w, h = (int(s) for s in size)
    except (TypeError, ValueError):
        raise FaceError(f"size must be (width, height), got {size!r}") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise FaceError(f"size must be between 16 and 8192 pixels a side, got {w} x {h}")
    return w + w % 2, h + h % 2   # video encoders want even sizes


def render_image(actor: Actor, path, size=(640, 480), views: Sequence[str] = ("front",), points=None) -> Path:
    """Write one PNG of the actor (its points, or ``points``) in the given views."""
    from PIL import Image

    with FrameRenderer(actor, size, views) as renderer:
        image = renderer.frame(points)
    path = Path(path)
    Image.fromarray(image).save(path)
    return path


def render_strip(actors: Sequence[Actor], path, size=(320, 400), views: Sequence[str] = ("front",)) -> Path:
    """A PNG of several actors side by side (e.g. inbetweens at 0, 33, 66, 100 %), one row per view."""
    from PIL import Image

    rows = []
    for view in views:
        tiles = []
        for actor in actors:
            with FrameRenderer(actor, size, [view]) as renderer:
                tiles.append(renderer.frame())
        rows.append(np.concatenate(tiles, axis=1))
    path = Path(path)
    Image.fromarray(np.concatenate(rows, axis=0)).save(path)
    return path


def _progress_bar(done: int, total: int) -> None:
    """A progress bar on stderr."""
    filled = int(30 * done / max(total, 1))
    sys.stderr.write(f"\rrendering [{'#' * filled}{'.' * (30 - filled)}] {done}/{total} frames")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def render(subject, script, path, fps: float = 25.0, size=(640, 480), views: Sequence[str] = ("front",),
           start: float = 0.0, end: float | None = None, progress: bool | Callable = True, partner=None,
           cancel: Callable[[], bool] | None = None, renderer: FrameRenderer | None = None) -> Path:
    """Render ``script`` played by ``subject`` (an Actor, or a Project: its first actor) into
    ``path``: .mp4 (H.264 through imageio-ffmpeg), .gif, or a PNG sequence (a path ending in
    .png gets frame numbers: face.png -> face_0000.png, ...). With ``partner`` (an
    ``fc.ActorBlend`` or a second actor) the script's "actor" track keys the percentage l
    between the two actors. ``progress``: True draws a bar on stderr, a callable gets
    (done, total). ``cancel()`` returning True stops early (what is written so far stays).
    The script's sounds (``Script.sounds``) go into an MP4 as an AAC stream as long as the
    video; a GIF or PNG sequence has none. ``renderer``: a FrameRenderer to draw with (its
    window size and views are used, ``size`` and ``views`` ignored; it shows the subject and
    stays open: batch workers reuse one render context across takes); by default a new one,
    closed at the end. Returns the path written (the first frame's for a PNG sequence)."""
    from .animation.playback import Player, frame_times
    from .files.project import Project

    if isinstance(subject, Project):
        if not subject.actors:
            raise FaceError("the project has no actor to render")
        subject = next(iter(subject.actors.values()))
    if not isinstance(subject, Actor):
        raise FaceError(f"render needs an Actor or a Project, got {type(subject).__name__}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise FaceError(f"cannot render to {path.name}: the formats are {', '.join(FORMATS)}")
    if not path.parent.exists():
        raise FaceError(f"folder {path.parent} does not exist")
    fps = float(fps)
    player = Player(subject, script, partner=partner)
    times = frame_times(float(start), player.duration if end is None else float(end), fps)
    report = progress if callable(progress) else (_progress_bar if progress else (lambda done, total: None))
    first = player.actor_at(times[0])
    own = renderer is None
    if own:
        renderer = FrameRenderer(first, size, views)
    else:
        renderer.show(first)
        renderer.set_lights(None)
    written = path
    try:
        frames = _frames(player, renderer, times, report, cancel)
        if suffix == ".mp4":
            _write_mp4(path, frames, renderer, fps, getattr(script, "sounds", ()), float(times[0]))
        elif suffix == ".gif":
            _write_gif(path, list(frames), fps)
        else:
            written = _write_pngs(path, frames)
    finally:
        if own:
            renderer.close()
    return written


def _frames(player, renderer: FrameRenderer, times, report, cancel):
    for k, t in enumerate(times):
        if cancel is not None and cancel():
            return
        points, colors = player.points_and_colors(t)
        if colors is not None:
            renderer.set_colors(colors)
        yield renderer.frame(points)
        report(k + 1, len(times))


def _write_mp4(path: Path, frames, renderer: FrameRenderer, fps: float, sounds=(), start: float = 0.0) -> None:
    import imageio_ffmpeg

    w, h = renderer.plotter.window_size
    target = resolve_target(path)   # a symlinked output is written through, as projects are
    tmp = target.with_name(f".{target.name}.part.mp4")
    try:
        writer = imageio_ffmpeg.write_frames(str(tmp), (w, h), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                             macro_block_size=2, quality=7, ffmpeg_log_level="error")
        writer.send(None)
        n = 0
        try:
            for image in frames:
                writer.send(np.ascontiguousarray(image))
                n += 1
        finally:
            writer.close()
        if sounds and n:
            _mux_sound(tmp, sounds, start, n / fps)
        tmp.replace(target)   # atomic: a half-written video never takes the file's name
    except BaseException as exc:
        tmp.unlink(missing_ok=True)   # a failed or cancelled render leaves nothing behind
        if isinstance(exc, (OSError, RuntimeError)):
            raise FaceError(f"cannot write video {path.name}: {exc}") from None
        raise


def _mux_sound(video: Path, sounds, start: float, duration: float, rate: int = 48000) -> None:
    """Add the sounds' mix over [start, start + duration) to ``video`` as AAC (video copied)."""
    import subprocess

    import imageio_ffmpeg

    from .animation.sound import mix

    pcm = mix(sounds, start, start + duration, rate)
    out = video.with_name(video.name + ".av.mp4")
    command = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-hide_banner", "-loglevel", "error", "-i", str(video),
               "-f", "f32le", "-ar", str(rate), "-ac", "1", "-i", "pipe:0",
               "-map", "0:v", "-map", "1:a", "-c:v", "copy", "-c:a", "aac", "-b:a", "128k",
               "-t", f"{duration:.6f}", str(out)]
    result = subprocess.run(command, input=pcm.astype("<f4").tobytes(), capture_output=True)
    if result.returncode != 0:
        out.unlink(missing_ok=True)
        raise FaceError(f"cannot add the sound to {video.name}: ffmpeg says "
                        f"{result.stderr.decode(errors='replace').strip()[-300:]}")
    out.replace(video)


def _write_gif(path: Path, frames: list, fps: float) -> None:
    from PIL import Image

    if not frames:
        raise FaceError("no frame was rendered")
    images = [Image.fromarray(f) for f in frames]
    target = resolve_target(path)
    tmp = target.with_name(f".{target.name}.part.gif")
    try:
        images[0].save(tmp, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0)
        tmp.replace(target)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise FaceError(f"cannot write {path.name}: {exc.strerror or exc}") from None
        raise


def _write_pngs(path: Path, frames) -> Path:
    from PIL import Image

    first = None
    for k, image in enumerate(frames):
        target = path.with_name(f"{path.stem}_{k:04d}.png")
        Image.fromarray(image).save(target)
        first = first or target
    if first is None:
        raise FaceError("no frame was rendered")
    return first
