"""The 3D viewport: a pyvistaqt QtInteractor showing the edited actor, with picking tools.

pyvista (with the matplotlib it imports) costs most of the start-up, so the interactor is made,
and pyvista imported, on the first use of ``plotter``: the window shows before that.

The mesh is built once per actor (``pv.PolyData.from_regular_faces``); a dial step only
writes the new points and normals into its arrays and renders. The selection is shown as a
colour blend in the point-data colour array, also updated in place.
"""
from __future__ import annotations

import time

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets
from PySide6.QtOpenGLWidgets import QOpenGLWidget

import facecore as fc
from facecore.cameras import CAMERAS, camera_position
from facecore.pose_colors import pose_colors, shown_colors_at
from facecore.rendering import MOUTH_LIGHTING, SKIN_LIGHTING, card_faces, mouth_faces
from facecore.mesh_normals import MeshNormals
from facecore.topology import vertex_normals
from facecore.units import face_length

HIGHLIGHT = np.array([255.0, 140.0, 0.0])   # orange, like Blender's selection
# the influence of a soft selection, weight 0 -> 1: Maya's soft-selection ramp ending in the
# selection's orange, so a weight reads at a glance and full weight still means "selected"
RAMP_WEIGHTS = np.array([0.0, 0.33, 0.66, 1.0])
RAMP_COLOURS = np.array([[40.0, 70.0, 220.0], [0.0, 190.0, 170.0], [250.0, 225.0, 0.0], HIGHLIGHT])
ZOOM_STEP = 1.15   # one wheel notch
TOOLS = ("navigate", "vertex", "brush", "rubber", "anchor")
MARKER_MM = 3.0    # an anchor's sphere: its radius on an average face (face_length scales it)


def _editable(widget) -> bool:
    """A widget that takes typed text: there the digits and letters are text, not shortcuts."""
    if isinstance(widget, (QtWidgets.QLineEdit, QtWidgets.QAbstractSpinBox, QtWidgets.QTextEdit,
                           QtWidgets.QPlainTextEdit)):
        return not getattr(widget, "isReadOnly", lambda: False)()
    return isinstance(widget, QtWidgets.QComboBox) and widget.isEditable()


class QtViewKeyRouter(QtCore.QObject):
    """Keys go to the area under the mouse, as in Blender: with the cursor over the viewport, a
    plain key (1, 3, 7, F, W, O, L, Home, numpad period) is a view shortcut even while a number field
    has the keyboard focus, and the focus moves to the viewport; elsewhere the field types it.
    Undo and redo in a number field undo the edit it made, not the typing."""

    def __init__(self, viewport: "QtViewport"):
        super().__init__(viewport)
        self.viewport = viewport
        self.attached = False

    def attach(self) -> None:
        """Filter the application's events from now on. The viewport calls it once it is shown
        and has its interactor: while the window is built, thousands of events passed through
        this filter for nothing, and before the interactor exists nothing is hovered and no edit
        made. Attached during the start, the filter cost the window 0.1 s before it showed:
        handing Qt's private objects (the window's QWidgetWindow...) to Python makes PySide6
        create the wrapper classes of every widget type it might be, and their enums."""
        if not self.attached:
            QtWidgets.QApplication.instance().installEventFilter(self)
            self.attached = True

    def eventFilter(self, watched, event) -> bool:
        kind = event.type()
        if kind in (QtCore.QEvent.MouseMove, QtCore.QEvent.MouseButtonPress, QtCore.QEvent.Enter) \
                and isinstance(watched, QtWidgets.QWidget):
            # the widget the mouse is on is the one that gets these events (no interactor yet:
            # not hovered, and asking for one here would import pyvista before the window shows)
            plotter = self.viewport._plotter
            self.viewport._hovered = plotter is not None and watched is plotter.interactor
            return False
        if kind != QtCore.QEvent.ShortcutOverride or not _editable(watched):
            return False
        spin = isinstance(watched, QtWidgets.QAbstractSpinBox) or isinstance(watched.parent(), QtWidgets.QAbstractSpinBox)
        if spin and (
                event.matches(QtGui.QKeySequence.Undo) or event.matches(QtGui.QKeySequence.Redo)):
            # a number typed and entered is already an edit of the face: undo that, not the typing
            event.ignore()
            return True
        plain = not (event.modifiers() & (QtCore.Qt.ControlModifier | QtCore.Qt.AltModifier | QtCore.Qt.MetaModifier))
        if not plain or not event.text() or not self.viewport.hovered():
            return False
        self.viewport.plotter.interactor.setFocus(QtCore.Qt.ShortcutFocusReason)
        event.ignore()   # not the field's: the window's shortcut map takes the key
        return True

    def detach(self) -> None:
        app = QtWidgets.QApplication.instance()
        if app is not None and self.attached:
            app.removeEventFilter(self)
        self.attached = False


def influence_colours(weights: np.ndarray) -> np.ndarray:
    """(K,) weights in (0, 1] -> (K, 3) RGB 0-255 on the influence ramp (blue, cyan, yellow, orange)."""
    return np.stack([np.interp(weights, RAMP_WEIGHTS, RAMP_COLOURS[:, c]) for c in range(3)], axis=1)


class QtViewPlaceholder(QOpenGLWidget):
    """Holds the interactor's place until it exists, cleared to the background's colour. An
    OpenGL widget, so that the window is composited with OpenGL from its first show: the
    interactor (a QOpenGLWidget too) arriving in a window shown without one made Qt recreate the
    window's surface, and the whole window was black until the face's first frame (seconds with
    a software renderer)."""

    def __init__(self, colour: str, parent=None):
        super().__init__(parent)
        self.colour = QtGui.QColor(colour)

    def set_colour(self, colour: str) -> None:
        self.colour = QtGui.QColor(colour)
        self.update()

    def paintGL(self) -> None:
        gl = self.context().functions()
        gl.glClearColor(self.colour.redF(), self.colour.greenF(), self.colour.blueF(), 1.0)
        gl.glClear(0x4000)   # GL_COLOR_BUFFER_BIT


class QtViewport(QtWidgets.QWidget):
    """The face in 3D. Tools: navigate; vertex (click / shift-add / ctrl-remove); brush;
    rubber (drag a rectangle over visible vertices); anchor (one pick for a tool's point).
    With ``move_landmarks`` on, a press on a shown landmark drags it over the surface, whatever
    the tool; a press elsewhere does what the tool does."""

    vertex_picked = QtCore.Signal(int, str)          # vertex, mode: "replace" | "add" | "remove"
    point_picked = QtCore.Signal(int, object, str)   # nearest vertex, (3,) surface point, mode
    rectangle_selected = QtCore.Signal(object, str)  # (K,) visible vertices, mode
    anchor_picked = QtCore.Signal(int, object)       # vertex, (3,) point
    frame_rendered = QtCore.Signal(float)            # seconds the last render took
    box_changed = QtCore.Signal(object)              # (6,) bounds of the box widget
    plane_changed = QtCore.Signal(object, object)    # origin (3,), normal (3,)
    band_moved = QtCore.Signal(int, float)           # band border k dragged to height y
    falloff_wheel = QtCore.Signal(int)               # Alt+wheel notches (+ grows the falloff radius)
    orbit_centre_changed = QtCore.Signal(object)     # (3,) the point the camera now orbits
    landmark_moved = QtCore.Signal(str, int)         # a landmark dragged to vertex (released there)

    def __init__(self, parent=None):
        super().__init__(parent)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        self._plotter = None
        # until the interactor exists, an area in the background's colour holds its place
        self._placeholder = QtViewPlaceholder("#30343b", self)
        layout.addWidget(self._placeholder)
        self.background = ("#30343b", "#596273")
        self.actor: fc.Actor | None = None
        self.mesh = None   # pv.PolyData once an actor is shown
        self._mesh_actor = None
        self._drawn = {}   # VTK actor of the face -> (C,) the actor's face of each of its cells
        self._base_rgb = None
        self._shown, self._pose, self._openings = None, None, None
        self._normals: MeshNormals | None = None
        self._highlight = None
        self.tool = "navigate"
        self.show_landmarks = False
        self.show_numbers = True
        self.move_landmarks = False   # View ▸ Move landmarks
        self._landmark_cloud = None   # pv.PolyData of the shown landmarks, moved in place by a drag
        self._landmark_names: list[str] = []
        self._hover_landmark: str | None = None
        self._drag: list | None = None   # [name, vertex] while a landmark is dragged
        self._overlay_names: list[str] = []
        self._press = None
        self._last_render = 0.0
        self.box_widget = None
        self.plane_widget = None
        self.band_widgets = []
        self._wire_overlay = False
        self._picker = None
        self._default_style = None
        self.brush_radius: float | None = None   # the brush circle follows the cursor when set
        self._brush_ring = None
        self._last_hover = 0.0
        self._hovered = False
        self.orbit_about_selection = False   # View ▸ Orbit about selection
        self.key_router = QtViewKeyRouter(self)

    def showEvent(self, event) -> None:
        super().showEvent(event)
        if self._plotter is not None:
            self.key_router.attach()

    @property
    def plotter(self):
        """The pyvistaqt QtInteractor, made (and pyvista imported) on first use."""
        if self._plotter is None:
            self._make_plotter()
        return self._plotter

    @property
    def has_plotter(self) -> bool:
        """Whether the interactor exists yet (nothing to close or render before)."""
        return self._plotter is not None

    def _make_plotter(self) -> None:
        from pyvistaqt import QtInteractor
        from vtkmodules.vtkRenderingCore import vtkCellPicker

        self._plotter = QtInteractor(self)
        self.layout().replaceWidget(self._placeholder, self._plotter.interactor)
        self._placeholder.deleteLater()
        self._placeholder = None
        self.set_background(*self.background)
        self._picker = vtkCellPicker()
        self._picker.SetTolerance(0.0005)
        # pyvista registers release observers on its interactor style: the interactor swallows them
        self._plotter.iren.add_observer("LeftButtonPressEvent", self._on_press)
        self._plotter.iren.add_observer("LeftButtonReleaseEvent", self._on_release)
        self._plotter.ren_win.AddObserver("StartEvent", self._on_render_start)
        self._plotter.ren_win.AddObserver("EndEvent", self._on_render_end)
        self._plotter.add_axes(interactive=False)
        # wheel, double-click and hover reach us before VTK's interactor style
        self._plotter.interactor.installEventFilter(self)
        self._plotter.interactor.setMouseTracking(True)
        self._apply_tool()
        if self.isVisible():
            self.key_router.attach()

    # showing an actor --------------------------------------------------------------------------
    def show_actor(self, actor: fc.Actor | None, reset_camera: bool = True) -> None:
        """Build the mesh for a new actor (topology changed), or clear the view."""
        if actor is None and self._plotter is None:
            # nothing drawn yet (the interactor comes with the first face): nothing to clear
            self.actor, self.mesh, self._mesh_actor, self._drawn = None, None, None, {}
            return
        import pyvista as pv

        self.plotter.clear_actors()
        self._overlay_names = []
        self._wire_overlay = False
        self.actor = actor
        self.mesh = None
        self._drawn = {}
        if actor is None:
            self.plotter.render()
            return
        points = np.array(actor.points)
        self.mesh = pv.PolyData.from_regular_faces(points, np.asarray(actor.faces))
        # the first normals in numpy (a first face shown loads no compiled code), the next ones
        # (dial steps, played frames) compiled, from the mesh's own VTK arrays: bit for bit the same
        self._normals = MeshNormals(actor.faces, actor.n_vertices)
        self.mesh.point_data["Normals"] = vertex_normals(points, actor.faces)
        self.mesh.point_data.active_normals_name = "Normals"
        # the colours as shown at rest, and the rows that follow the pose (the light in the
        # mouth, the lashes over shut lids: facecore.pose_colors)
        self._shown = np.asarray(actor.shown_colors)
        self._pose = pose_colors(actor)
        self._openings = None if self._pose is None else self._pose.openings(points)
        self._base_rgb = shown_colors_at(actor, points) * 255.0
        self.mesh.point_data["display"] = self._base_rgb.astype(np.uint8)
        # the mouth's inside (ICT's) apart, lit as a cavity is (rendering.MOUTH_LIGHTING), as
        # the offscreen renderer draws it; both parts pick (``_drawn`` maps their cells)
        mouth = mouth_faces(actor)
        face = self.mesh if not mouth.any() else self._shared_part(pv, ~mouth)
        self._mesh_actor = self.plotter.add_mesh(face, scalars="display", rgb=True, name="face",
                                                 reset_camera=False, culling="back", **SKIN_LIGHTING)
        self._drawn = {self._mesh_actor: np.flatnonzero(~mouth)}
        if mouth.any():
            inside_actor = self.plotter.add_mesh(self._shared_part(pv, mouth), scalars="display", rgb=True,
                                                 name="mouth-inside", reset_camera=False, culling="back",
                                                 **MOUTH_LIGHTING)
            inside_actor.prop.interpolation = "gouraud"
            self._drawn[inside_actor] = np.flatnonzero(mouth)
        # the surface seen from inside (an opened mouth, an eye socket) is a dark cavity; thin
        # cards (ICT's lash strips) are seen from both sides in their own colour: their backs
        # drawn dark made a heavy black band along the lids
        cards = card_faces(actor)
        inside = self.mesh if not cards.any() else self._shared_part(pv, ~cards)
        self.plotter.add_mesh(inside, color=(0.16, 0.05, 0.05), name="face-inside", culling="front",
                              ambient=0.2, diffuse=0.5, specular=0.0, reset_camera=False, pickable=False)
        if cards.any():
            backs = self.plotter.add_mesh(self._shared_part(pv, cards), scalars="display", rgb=True, name="card-backs",
                                          culling="front", specular=0.0, reset_camera=False, pickable=False)
            backs.prop.interpolation = "gouraud"   # lit with the mesh's vertex normals, as the front
        self._mesh_actor.prop.interpolation = "gouraud"  # smooth, with our own normals (no mesh copy)
        self._highlight = None
        if reset_camera:
            self.set_camera("front")
        self._refresh_overlays()
        self.plotter.render()

    def _shared_part(self, pv, keep: np.ndarray):
        """A PolyData of the mesh's faces where ``keep`` (F,) bool that shares the mesh's points,
        normals and display colours (the same VTK arrays), so it follows every update of them."""
        part = pv.PolyData.from_regular_faces(np.zeros((1, 3)), np.asarray(self.actor.faces)[keep])
        part.SetPoints(self.mesh.GetPoints())
        data = part.GetPointData()
        data.SetNormals(self.mesh.GetPointData().GetNormals())
        data.AddArray(self.mesh.GetPointData().GetArray("display"))
        return part

    def update_actor(self, actor: fc.Actor) -> None:
        """Same topology, new points or regions: update in place."""
        if self.actor is None or self.mesh is None or actor.n_vertices != self.actor.n_vertices \
                or not np.array_equal(actor.faces, self.actor.faces):
            self.show_actor(actor, reset_camera=self.actor is None)
            return
        self.actor = actor
        self.set_points(actor.points)

    def set_points(self, points) -> None:
        """Write new (V, 3) points (and normals) into the mesh and render: one dial step."""
        if self.mesh is None:
            return
        view = np.asarray(self.mesh.points)   # VTK's points (a base ndarray: the kernel's one type)
        view[...] = points
        # from VTK's points straight into VTK's normals: no (V, 3) temporary, no second copy
        self._normals.into(view, out=np.asarray(self.mesh.point_data["Normals"]))
        self.mesh.GetPoints().Modified()
        self.mesh.GetPointData().GetNormals().Modified()
        self._follow_pose(points)
        self._refresh_overlays()
        self.plotter.render()

    def _follow_pose(self, points) -> None:
        """The rows that follow the pose (``facecore.pose_colors``): the lashes' normals over
        shut lids; their colours, recomputed when the lips' or lids' openings changed since the
        last frame (a few (C,) gaps; most frames change none)."""
        layer = self._pose
        if layer is None:
            return
        openings = layer.openings(points)
        layer.normals(self.mesh.point_data["Normals"], openings)
        if np.allclose(openings, self._openings, rtol=0.0, atol=0.01):
            return
        self._openings = openings
        self._base_rgb[layer.rows] = layer.colors(points, self._shown, openings) * 255.0
        if self._highlight is None:
            self.mesh.point_data["display"][layer.rows] = self._base_rgb[layer.rows].astype(np.uint8)
            self.mesh.GetPointData().GetArray("display").Modified()
        else:
            self._paint_highlight(self._highlight)

    def set_highlight(self, region: fc.Region | None) -> None:
        """Blend the selection's weights into the colours (orange = fully selected)."""
        if self.mesh is None or (region is None and self._highlight is None):
            return   # nothing to change: no render (the morph slider calls this every step)
        self._paint_highlight(region)
        self._refresh_overlays()
        self.plotter.render()

    def _paint_highlight(self, region: fc.Region | None) -> None:
        rgb = self._base_rgb.copy()
        if region is not None and len(region):
            if region.is_hard:
                rgb[region.indices] = rgb[region.indices] * 0.25 + HIGHLIGHT * 0.75
            else:
                rgb[region.indices] = rgb[region.indices] * 0.2 + influence_colours(region.weights) * 0.8
        self.mesh.point_data["display"][:] = rgb.astype(np.uint8)
        self.mesh.GetPointData().GetArray("display").Modified()
        self._highlight = region

    # display options ---------------------------------------------------------------------------
    def set_background(self, bottom: str, top: str) -> None:
        """A vertical gradient behind the face, ``bottom`` to ``top`` (colour names or #rrggbb)."""
        self.background = (bottom, top)
        if self._plotter is None:
            self._placeholder.set_colour(bottom)
        else:
            self._plotter.set_background(bottom, top=top)

    def set_camera(self, preset: str) -> None:
        """A preset of ``facecore.cameras.CAMERAS`` (the video's table too); "reset": the front."""
        if self._plotter is None:
            return   # no face yet: showing one frames it from the front
        if preset == "reset" or preset not in CAMERAS:
            preset = "front"
        self.plotter.camera_position = camera_position(preset, (0.0, 0.0, 0.0), 1.0)   # the direction; reset fits
        self.plotter.reset_camera()
        self.plotter.camera.zoom(1.25)
        self.plotter.render()

    def set_wireframe(self, on: bool) -> None:
        if self._mesh_actor is not None:
            for drawn in self._drawn:
                drawn.prop.show_edges = on
                drawn.prop.edge_color = "#202020"
            self.plotter.render()

    def set_smooth(self, smooth: bool) -> None:
        if self._mesh_actor is not None:
            for drawn in self._drawn:
                drawn.prop.interpolation = "gouraud" if smooth else "flat"
            self.plotter.render()

    def set_show_landmarks(self, on: bool) -> None:
        self.show_landmarks = on
        if self._plotter is not None:   # else the first face is shown with them
            self._refresh_overlays()
            self.plotter.render()

    def set_show_numbers(self, on: bool) -> None:
        self.show_numbers = on
        if self._plotter is not None:
            self._refresh_overlays()
            self.plotter.render()

    def set_move_landmarks(self, on: bool) -> None:
        """View ▸ Move landmarks: presses on a landmark drag it (shows the landmarks when on)."""
        self.move_landmarks = on
        if on and not self.show_landmarks:
            self.set_show_landmarks(True)

    def landmark_at(self, position: QtCore.QPointF, reach: float = 8.0) -> str | None:
        """The shown landmark within ``reach`` widget pixels of ``position`` (the nearest to the
        camera when several are), or None."""
        if self._landmark_cloud is None:
            return None
        renderer = self.plotter.renderer
        matrix = renderer.GetActiveCamera().GetCompositeProjectionTransformMatrix(
            renderer.GetTiledAspectRatio(), -1, 1)
        m = np.array([[matrix.GetElement(i, j) for j in range(4)] for i in range(4)])
        clip = np.c_[self._landmark_cloud.points, np.ones(len(self._landmark_names))] @ m.T
        ndc = clip[:, :3] / clip[:, 3:]
        ratio = self.plotter.interactor.devicePixelRatioF()
        width, height = self.plotter.ren_win.GetSize()
        x = (ndc[:, 0] + 1) * 0.5 * width / ratio
        y = (height - (ndc[:, 1] + 1) * 0.5 * height) / ratio
        near = np.hypot(x - position.x(), y - position.y()) <= reach
        hit = self.pick(*self._display(position)) if near.any() else None
        if hit is not None:
            # a landmark behind the surface under the cursor (the far ear, the other eye in
            # profile) is hidden there: not the one the user points at
            eye = np.array(self.plotter.camera.position)
            depth = np.linalg.norm(self._landmark_cloud.points - eye, axis=1)
            near &= depth <= np.linalg.norm(hit[1] - eye) + 0.02 * self.mesh.length
        if not near.any():
            return None
        # of the landmarks under the cursor, the front one (smallest depth)
        candidates = np.flatnonzero(near)
        return self._landmark_names[candidates[np.argmin(ndc[candidates, 2])]]

    def _show_landmark_label(self, name: str | None) -> None:
        if name == self._hover_landmark:
            return
        self._hover_landmark = name
        self.plotter.remove_actor("landmark-label", render=False)
        if name is not None:
            point = self._landmark_cloud.points[self._landmark_names.index(name)]
            self.plotter.add_point_labels([point], [name], name="landmark-label", font_size=13, point_size=1,
                                          text_color="white", shape_color="#1c1f24", shape_opacity=0.75,
                                          always_visible=True, show_points=False, reset_camera=False)
        self.plotter.render()

    def _landmark_event(self, kind, event) -> bool:
        """Hover names a landmark; with Move landmarks on, press / drag / release moves one.
        True when the event was the landmark's (VTK's style then never sees it: no rotation)."""
        if kind == QtCore.QEvent.MouseMove and self._drag is not None:
            hit = self.pick(*self._display(event.position()))
            if hit is not None:
                self._drag[1] = hit[0]
                k = self._landmark_names.index(self._drag[0])
                self._landmark_cloud.points[k] = self.mesh.points[hit[0]]   # in place: no new actor
                self._landmark_cloud.GetPoints().Modified()
                self._hover_landmark = None   # the label follows the point
                self._show_landmark_label(self._drag[0])
            return True
        if kind == QtCore.QEvent.MouseButtonRelease and self._drag is not None:
            hit = self.pick(*self._display(event.position()))
            name, vertex = self._drag
            self._drag = None
            if hit is not None:
                vertex = hit[0]
            if self.actor is not None and vertex != self.actor.landmarks.get(name):
                self.landmark_moved.emit(name, int(vertex))
            else:
                self._refresh_overlays()
                self.plotter.render()
            return True
        if kind == QtCore.QEvent.MouseMove and self.show_landmarks and not event.buttons():
            self._show_landmark_label(self.landmark_at(event.position()))
            return False
        if kind == QtCore.QEvent.MouseButtonPress and self.move_landmarks and self.show_landmarks \
                and event.button() == QtCore.Qt.LeftButton and event.modifiers() == QtCore.Qt.NoModifier:
            name = self.landmark_at(event.position())
            if name is not None:
                self._drag = [name, self.actor.landmarks[name]]
                return True
        return False

    def _refresh_overlays(self) -> None:
        self.plotter.remove_actor("landmark-label", render=False)
        for name in self._overlay_names:
            self.plotter.remove_actor(name, render=False)
        self._overlay_names = []
        if self.actor is None or self.mesh is None:
            return
        points = self.mesh.points
        self._landmark_cloud, self._landmark_names, self._hover_landmark = None, [], None
        if self.show_landmarks and self.actor.landmarks:
            import pyvista as pv

            # points only: 89 labels at once hide the face; the name shows on hover
            self._landmark_names = list(self.actor.landmarks)
            self._landmark_cloud = pv.PolyData(points[np.array(list(self.actor.landmarks.values()))])
            self.plotter.add_mesh(self._landmark_cloud, color="#4fc3f7", point_size=10, name="landmarks",
                                  render_points_as_spheres=True, reset_camera=False, pickable=False)
            self._overlay_names.append("landmarks")
        region = self._highlight
        if self.show_numbers and region is not None and 0 < len(region) <= 40:
            self.plotter.add_point_labels(points[region.indices], [str(i) for i in region.indices],
                                          name="numbers", font_size=10, point_size=6, point_color="#ff8c00",
                                          shape_opacity=0.3, always_visible=True)
            self._overlay_names.append("numbers")

    # navigation --------------------------------------------------------------------------------
    def eventFilter(self, watched, event) -> bool:
        kind = event.type()
        if self._landmark_cloud is not None and self._landmark_event(kind, event):
            return True
        if kind == QtCore.QEvent.Wheel:
            delta = event.angleDelta()
            notches = (delta.y() or delta.x()) / 120.0   # Alt turns the wheel horizontal on some systems
            if not notches:
                return True
            if event.modifiers() & QtCore.Qt.AltModifier:
                self.falloff_wheel.emit(1 if notches > 0 else -1)
            else:
                self.zoom_at(event.position(), notches)
            return True
        if kind == QtCore.QEvent.MouseButtonDblClick and event.button() == QtCore.Qt.LeftButton:
            hit = self.pick(*self._display(event.position()))
            if hit is not None:
                self.set_orbit_centre(hit[1])
            return True
        if kind == QtCore.QEvent.MouseMove and self.brush_radius is not None:
            self._hover(event.position())
        if kind == QtCore.QEvent.Leave:
            self._hovered = False
        self.orbit_about_selection = False   # View ▸ Orbit about selection
        if kind == QtCore.QEvent.Leave and self._brush_ring is not None:
            self.plotter.remove_actor("brush-ring")
            self._brush_ring = None
            self.plotter.render()
        return False

    def hovered(self) -> bool:
        """Whether the mouse is over the 3D view (the keys then belong to it)."""
        return self._hovered and self.plotter.interactor.isVisible()

    def _display(self, position: QtCore.QPointF) -> tuple[int, int]:
        """VTK display coordinates (device pixels, origin bottom-left) of a Qt widget position."""
        ratio = self.plotter.interactor.devicePixelRatioF()
        height = self.plotter.ren_win.GetSize()[1]
        return int(round(position.x() * ratio)), int(round(height - 1 - position.y() * ratio))

    def point_under(self, position: QtCore.QPointF) -> np.ndarray:
        """(3,) the surface point under a widget position, or the point on the focal plane there."""
        x, y = self._display(position)
        hit = self.pick(x, y)
        if hit is not None:
            return hit[1]
        renderer = self.plotter.renderer
        renderer.SetWorldPoint(*self.plotter.camera.focal_point, 1.0)
        renderer.WorldToDisplay()
        depth = renderer.GetDisplayPoint()[2]
        renderer.SetDisplayPoint(x, y, depth)
        renderer.DisplayToWorld()
        world = np.array(renderer.GetWorldPoint())
        return world[:3] / world[3]

    def zoom_at(self, position: QtCore.QPointF, notches: float) -> None:
        """Zoom towards the point under the cursor (Blender's zoom to mouse position): the camera
        and its focal point move towards it together, so it stays under the cursor."""
        target = self.point_under(position)
        camera = self.plotter.camera
        scale = ZOOM_STEP ** -notches
        camera.position = tuple(target + (np.array(camera.position) - target) * scale)
        camera.focal_point = tuple(target + (np.array(camera.focal_point) - target) * scale)
        self.plotter.renderer.ResetCameraClippingRange()
        self.plotter.render()

    def set_orbit_centre(self, point) -> None:
        """Orbit about ``point`` (3,): the view slides so that the point is at its centre."""
        camera = self.plotter.camera
        shift = np.asarray(point, dtype=float) - np.array(camera.focal_point)
        camera.position = tuple(np.array(camera.position) + shift)
        camera.focal_point = tuple(np.asarray(point, dtype=float))
        self.plotter.renderer.ResetCameraClippingRange()
        self.plotter.render()
        self.orbit_centre_changed.emit(np.asarray(point, dtype=float))

    def follow_selection(self, region: fc.Region | None) -> None:
        """With ``orbit_about_selection``, orbit about the selection's weighted centre."""
        if self.orbit_about_selection and region is not None and len(region) and self.mesh is not None:
            weights = region.weights / region.weights.sum()
            self.set_orbit_centre(weights @ self.mesh.points[region.indices])

    def frame(self, indices=None) -> None:
        """Fit the vertices ``indices`` (all when None or empty) in the view, looking as before."""
        if self.mesh is None:
            return
        points = self.mesh.points if indices is None or len(indices) == 0 else self.mesh.points[np.asarray(indices)]
        lo, hi = points.min(axis=0), points.max(axis=0)
        centre = (lo + hi) / 2
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 0.02 * self.mesh.length)
        camera = self.plotter.camera
        direction = np.array(camera.position) - np.array(camera.focal_point)
        direction /= np.linalg.norm(direction)
        # the bounding sphere fills the smaller view angle, with a margin
        angle = np.radians(camera.view_angle) / 2
        width, height = self.plotter.ren_win.GetSize()
        if width < height:
            angle = np.arctan(np.tan(angle) * width / max(height, 1))
        distance = 1.1 * radius / np.sin(angle)
        camera.focal_point = tuple(centre)
        camera.position = tuple(centre + direction * distance)
        self.plotter.renderer.ResetCameraClippingRange()
        self.plotter.render()
        self.orbit_centre_changed.emit(centre)

    def set_brush_radius(self, radius: float | None) -> None:
        """Show the brush as a circle of ``radius`` at the cursor on the surface (None hides it)."""
        self.brush_radius = radius
        if radius is None and self._brush_ring is not None:
            self.plotter.remove_actor("brush-ring")
            self._brush_ring = None
            self.plotter.render()

    def _hover(self, position: QtCore.QPointF) -> None:
        now = time.perf_counter()
        if now - self._last_hover < 1 / 40:  # picking on every mouse move would starve the GUI
            return
        self._last_hover = now
        self.show_brush_ring(position)

    def show_brush_ring(self, position: QtCore.QPointF) -> bool:
        """Draw the brush circle on the surface under ``position``; False when off the face."""
        hit = self.pick(*self._display(position)) if self.brush_radius is not None else None
        if hit is None:
            if self._brush_ring is not None:
                self.plotter.remove_actor("brush-ring")
                self._brush_ring = None
                self.plotter.render()
            return False
        import pyvista as pv   # pyvista is loaded with the interactor (see plotter), which exists here

        vertex, point = hit
        normal = self.mesh.point_data["Normals"][vertex]
        ring = pv.Polygon(center=tuple(point + 0.002 * self.mesh.length * normal), radius=self.brush_radius,
                          normal=tuple(normal), n_sides=64)
        if self._brush_ring is None:
            self._brush_ring = ring
            self.plotter.add_mesh(ring, style="wireframe", color="white", line_width=2, name="brush-ring",
                                  reset_camera=False, pickable=False, lighting=False)
        else:
            self._brush_ring.points[:] = ring.points   # in place: no new actor per move
            self._brush_ring.GetPoints().Modified()
        self.plotter.render()
        return True

    # tools -----------------------------------------------------------------------------------
    def set_tool(self, tool: str) -> None:
        if tool not in TOOLS:
            raise ValueError(f"unknown viewport tool {tool!r}")
        self.tool = tool
        if self._plotter is not None:   # else the interactor takes it when made
            self._apply_tool()

    def _apply_tool(self) -> None:
        from vtkmodules.vtkInteractionStyle import vtkInteractorStyleRubberBand2D

        tool = self.tool
        iren = self._plotter.iren.interactor
        if tool == "rubber":
            if self._default_style is None:
                self._default_style = iren.GetInteractorStyle()
            style = vtkInteractorStyleRubberBand2D()
            style.AddObserver("SelectionChangedEvent", self._on_rubber_band)
            iren.SetInteractorStyle(style)
        elif self._default_style is not None:
            iren.SetInteractorStyle(self._default_style)
            self._default_style = None

    def display_position(self, vertex: int) -> tuple[int, int]:
        """Widget pixel coordinates (Qt, origin top-left) of a vertex: for tests and tooltips."""
        renderer = self.plotter.renderer
        renderer.SetWorldPoint(*self.mesh.points[vertex], 1.0)
        renderer.WorldToDisplay()
        x, y, _ = renderer.GetDisplayPoint()
        ratio = self.plotter.interactor.devicePixelRatioF()
        height = self.plotter.ren_win.GetSize()[1]
        return int(round(x / ratio)), int(round((height - y) / ratio))

    def pick(self, x: int, y: int) -> tuple[int, np.ndarray] | None:
        """The vertex nearest to the surface point under VTK display position (x, y), or None."""
        if self.mesh is None:
            return None
        if not self._picker.Pick(x, y, 0, self.plotter.renderer) or self._picker.GetCellId() < 0:
            return None
        cells = self._drawn.get(self._picker.GetActor())
        if cells is None:
            return None
        position = np.array(self._picker.GetPickPosition())
        corners = np.asarray(self.actor.faces)[cells[self._picker.GetCellId()]]
        nearest = corners[np.argmin(np.linalg.norm(self.mesh.points[corners] - position, axis=1))]
        return int(nearest), position

    def _modifier_mode(self) -> str:
        iren = self.plotter.iren.interactor
        if iren.GetControlKey():
            return "remove"
        if iren.GetShiftKey():
            return "add"
        return "replace"

    def _on_press(self, *args):
        self._press = self.plotter.iren.interactor.GetEventPosition()

    def _on_release(self, *args):
        if self._press is None or self.tool in ("navigate", "rubber"):
            return
        x, y = self.plotter.iren.interactor.GetEventPosition()
        moved = abs(x - self._press[0]) + abs(y - self._press[1])
        self._press = None
        if moved > 4:  # a drag rotated the camera: not a pick
            return
        hit = self.pick(x, y)
        if hit is None:
            return
        vertex, position = hit
        mode = self._modifier_mode()
        if self.tool == "vertex":
            self.vertex_picked.emit(vertex, mode)
        elif self.tool == "brush":
            self.point_picked.emit(vertex, position, mode)
        elif self.tool == "anchor":
            self.anchor_picked.emit(vertex, position)

    def _on_rubber_band(self, style, event):
        start, end = style.GetStartPosition(), style.GetEndPosition()
        self.rectangle_selected.emit(self.visible_vertices_in(start, end), self._modifier_mode())

    def visible_vertices_in(self, start, end) -> np.ndarray:
        """(K,) vertices inside the display rectangle and not hidden behind the surface."""
        import pyvista as pv
        from vtkmodules.vtkRenderingCore import vtkSelectVisiblePoints

        if self.mesh is None:
            return np.zeros(0, dtype=np.int64)
        x0, x1 = sorted((int(start[0]), int(end[0])))
        y0, y1 = sorted((int(start[1]), int(end[1])))
        cloud = pv.PolyData(self.mesh.points.copy())
        cloud.point_data["vid"] = np.arange(self.mesh.n_points)
        visible = vtkSelectVisiblePoints()
        visible.SetInputData(cloud)
        visible.SetRenderer(self.plotter.renderer)
        visible.SelectionWindowOn()
        visible.SetSelection(x0, x1, y0, y1)
        visible.SetTolerance(0.002)
        visible.Update()
        out = pv.wrap(visible.GetOutput())
        return np.asarray(out.point_data["vid"], dtype=np.int64) if out.n_points else np.zeros(0, dtype=np.int64)

    # widgets ---------------------------------------------------------------------------------
    def show_box_widget(self, bounds) -> None:
        """The box at ``bounds`` (6,), exactly (factor 1). Showing it is not a drag: pyvista calls
        the callback once on creation, which must not select (opening the Box tab never does)."""
        self.hide_box_widget()
        placing = [True]

        def moved(box):
            if not placing[0]:
                self.box_changed.emit(np.array(box.bounds))
        self.box_widget = self.plotter.add_box_widget(moved, bounds=list(bounds), factor=1.0,
                                                      rotation_enabled=False, color="#ff8c00",
                                                      interaction_event="end")
        placing[0] = False

    def place_box_widget(self, bounds) -> None:
        if self.box_widget is not None:
            self.box_widget.PlaceWidget(list(bounds))
            self.plotter.render()

    def hide_box_widget(self) -> None:
        if self.box_widget is not None:
            self.plotter.clear_box_widgets()
            self.box_widget = None

    def show_plane_widget(self, origin, normal) -> None:
        self.hide_plane_widget()
        bounds = self.mesh.bounds if self.mesh is not None else None
        self.plane_widget = self.plotter.add_plane_widget(
            lambda n, o: self.plane_changed.emit(np.array(o), np.array(n)), normal=tuple(normal),
            origin=tuple(origin), bounds=bounds, color="#4fc3f7", interaction_event="end", tubing=False)

    def place_plane_widget(self, origin, normal) -> None:
        if self.plane_widget is not None:
            self.plane_widget.SetOrigin(*origin)
            self.plane_widget.SetNormal(*normal)
            self.plotter.render()

    def _drop_widget(self, widget) -> None:
        widgets = self.plotter.widgets.plane_widgets
        if widget in widgets:   # a closed plotter has let go of its widgets already
            widget.Off()
            widgets.remove(widget)

    def hide_plane_widget(self) -> None:
        if self.plane_widget is not None:
            self._drop_widget(self.plane_widget)
            self.plane_widget = None

    def show_band_widgets(self, levels) -> None:
        """One horizontal plane per band border, each draggable up and down only."""
        self.hide_band_widgets()
        if self.mesh is None:
            return
        bounds = self.mesh.bounds
        centre = [0.5 * (bounds[0] + bounds[1]), 0.0, 0.5 * (bounds[4] + bounds[5])]
        for k, level in enumerate(levels):
            widget = self.plotter.add_plane_widget(
                lambda n, o, k=k: self.band_moved.emit(k, float(o[1])), normal="y",
                origin=(centre[0], float(level), centre[2]), bounds=bounds, color="#f6b26b",
                normal_rotation=False, outline_translation=False, interaction_event="end", tubing=False)
            self.band_widgets.append(widget)
        self.plotter.render()

    def place_band_widgets(self, levels) -> None:
        for widget, level in zip(self.band_widgets, levels):
            origin = list(widget.GetOrigin())
            origin[1] = float(level)
            widget.SetOrigin(*origin)
        self.plotter.render()

    def hide_band_widgets(self) -> None:
        for widget in self.band_widgets:
            self._drop_widget(widget)
        self.band_widgets = []

    def show_wire_overlay(self, actor: fc.Actor | None) -> None:
        """Another surface drawn as lines over the face (a grid over its source), or None."""
        if actor is None and not self._wire_overlay:
            return   # nothing to take away: no render
        import pyvista as pv

        self.plotter.remove_actor("wire-overlay")
        self._wire_overlay = actor is not None
        if actor is not None:
            mesh = pv.PolyData.from_regular_faces(np.asarray(actor.points), np.asarray(actor.faces))
            self.plotter.add_mesh(mesh, style="wireframe", color="#ffd966", line_width=1, name="wire-overlay",
                                  reset_camera=False, pickable=False)
        self.plotter.render()

    def show_marker(self, name: str, point, color: str = "#4fc3f7") -> None:
        """A small sphere at a picked anchor (A, B, reference, centre)."""
        import pyvista as pv

        self.plotter.add_mesh(pv.Sphere(radius=self.marker_radius(), center=tuple(point)), color=color,
                              name=f"marker-{name}", reset_camera=False, pickable=False)

    def marker_radius(self) -> float:
        """An anchor sphere's radius in the shown actor's unit: MARKER_MM on an average face, so
        3 mm on a face in mm and 0.3 on one in cm, whatever else the mesh holds (a body, a bust)."""
        return face_length(self.actor, MARKER_MM) if self.actor is not None else MARKER_MM

    def hide_marker(self, name: str) -> None:
        if self._plotter is not None:   # none drawn before the interactor exists
            self._plotter.remove_actor(f"marker-{name}")

    def show_legend(self, title: str | None, low: float = 0.0, high: float = 1.0) -> None:
        """A colour bar of the influence ramp from ``low`` to ``high`` (the error map's mm), or
        none when ``title`` is None."""
        if title is None:
            if getattr(self, "_legend", None) is not None:
                self.plotter.renderer.RemoveViewProp(self._legend)
                self._legend = None
                self.plotter.render()
            return
        from vtkmodules.vtkCommonCore import vtkLookupTable   # VTK loads with the interactor
        from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor

        table = vtkLookupTable()
        table.SetNumberOfTableValues(64)
        table.SetTableRange(low, high if high > low else low + 1e-9)
        colours = influence_colours(np.linspace(1e-3, 1.0, 64)) / 255.0
        for k, (r, g, b) in enumerate(colours):
            table.SetTableValue(k, r, g, b, 1.0)
        table.Build()
        if getattr(self, "_legend", None) is None:
            self._legend = vtkScalarBarActor()
            self._legend.SetNumberOfLabels(5)
            self._legend.SetMaximumWidthInPixels(90)
            self._legend.SetMaximumHeightInPixels(260)
            # text at a size one reads: VTK otherwise fits the title to the bar's width, which
            # shrank "error (mm)" to a few unreadable pixels over the top label
            self._legend.UnconstrainedFontSizeOn()
            for text, size in ((self._legend.GetTitleTextProperty(), 14), (self._legend.GetLabelTextProperty(), 13)):
                text.SetFontSize(size)
                text.SetBold(False)
                text.SetItalic(False)
                text.SetShadow(True)
            self._legend.SetVerticalTitleSeparation(6)
            self._legend.GetPositionCoordinate().SetValue(0.88, 0.25)
            self._legend.SetWidth(0.1)
            self._legend.SetHeight(0.5)
            self.plotter.renderer.AddViewProp(self._legend)
        self._legend.SetLookupTable(table)
        self._legend.SetTitle(title)
        self._legend.SetLabelFormat("%.2g")
        self.plotter.render()

    # frame timing --------------------------------------------------------------------------
    def _on_render_start(self, *args):
        self._render_started = time.perf_counter()

    def _on_render_end(self, *args):
        started = getattr(self, "_render_started", None)
        if started is not None:
            self.frame_rendered.emit(time.perf_counter() - started)

    def close(self) -> bool:
        self.key_router.detach()
        if self._plotter is not None:
            self._plotter.close()
        return super().close()
