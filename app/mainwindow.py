"""The main window: viewport in the middle, panels in docks, menus, status bar, and the
connections between them. Files go through the document (``app.document``), dialogs are in
``app.dialogs``; the comparison view, the recent files and the strip view have their own modules."""
from __future__ import annotations

import logging
from pathlib import Path

from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc

from . import dialogs
from .autosave import QtAutosave, autosave_minutes
from .collector import collect_on_gui_thread
from .compare import CompareView
from .document import FaceDocument
from .importface import ImportedMesh, QtImportFaceDialog, read_for_import
from .panels.actors import QtActorList
from .panels.regions import QtRegionsPanel
from .panels.selection import QtSelectionPanel
from .panels.transform import QtTransformPanel
from .recent import RecentFiles, settings
from .stripview import QtStripView
from .viewport import QtViewport

log = logging.getLogger(__name__)

WORKSPACES = {
    "sculpt": ("Actors", "Regions", "Select", "Transform", "History"),
    "morph": ("Actors", "Morph", "Face space", "Expression shapes", "History"),
    "animate": ("Actors", "Parameters", "Expressions", "Timeline", "History"),
}
# the docks whose panels are built when their workspace first shows (or a panel is first used):
# the window opens on Sculpt, and building these six took a third of the time before it showed
DEFERRED = {
    "morph": ("Morph", "Face space", "Expression shapes"),
    "animate": ("Parameters", "Expressions", "Timeline"),
}


class _Deferred:
    """A panel of a workspace built on first use: reading ``window.morph_panel`` builds the
    morph workspace's panels (``QtMainWindow.build_workspace``) if they are not built yet."""

    def __init__(self, workspace: str):
        self.workspace = workspace

    def __set_name__(self, owner, name: str) -> None:
        self.attribute = "_" + name

    def __get__(self, window, owner=None):
        if window is None:
            return self
        if self.attribute not in window.__dict__:
            window.build_workspace(self.workspace)
        return window.__dict__[self.attribute]


def _tip(action: QtGui.QAction, what: str | None = None) -> None:
    """The action's tooltip: what it does, with its shortcuts (Qt's default is the bare text)."""
    keys = " or ".join(k.toString(QtGui.QKeySequence.NativeText) for k in action.shortcuts() if not k.isEmpty())
    text = what or action.text().replace("&", "").rstrip("…")
    action.setToolTip(f"{text} ({keys})" if keys else text)


def _unique(*sequences) -> list[QtGui.QKeySequence]:
    """Key sequences without repeats: a sequence bound twice is ambiguous and fires nothing
    (the platform's Redo is Ctrl+Shift+Z on Linux already)."""
    out, seen = [], set()
    for sequence in sequences:
        for key in (QtGui.QKeySequence.keyBindings(sequence) if isinstance(sequence, QtGui.QKeySequence.StandardKey)
                    else [QtGui.QKeySequence(sequence)]):
            text = key.toString(QtGui.QKeySequence.PortableText)
            if text and text not in seen:
                seen.add(text)
                out.append(key)
    return out


class QtMainWindow(QtWidgets.QMainWindow):
    morph_panel = _Deferred("morph")
    face_space_panel = _Deferred("morph")
    expression_shapes_panel = _Deferred("morph")
    parameters_panel = _Deferred("animate")
    expressions_panel = _Deferred("animate")
    script_panel = _Deferred("animate")

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("mainWindow")
        self.setWindowTitle("Human Factory")
        collect_on_gui_thread()   # background jobs must never destroy VTK objects (a freeze)
        self.setDockOptions(QtWidgets.QMainWindow.AnimatedDocks | QtWidgets.QMainWindow.AllowTabbedDocks)
        self.document = FaceDocument(self)
        self.autosave = QtAutosave(self.document, autosave_minutes(), self)
        self.viewport = QtViewport(self)
        self.splitter = QtWidgets.QSplitter()
        self.splitter.addWidget(self.viewport)
        self.central = QtWidgets.QSplitter(QtCore.Qt.Vertical)   # the views above, the morph strip below
        self.central.addWidget(self.splitter)
        self.setCentralWidget(self.central)
        self.last_error: str | None = None
        self.import_face_dialog: QtImportFaceDialog | None = None   # open while an import asks
        self._fps = 0.0

        self.actor_list = QtActorList(self.document)
        self.regions_panel = QtRegionsPanel(self.document)
        self.selection_panel = QtSelectionPanel(self.document)
        self.transform_panel = QtTransformPanel(self.document)
        self.history_view = QtWidgets.QUndoView(self.document.undo_stack)
        self.history_view.setEmptyLabel("<original>")
        # a long step ("similarity: face found looking -Y; unit: cm -> mm; ...") wraps in the
        # dock's width instead of widening the list under a sideways scrollbar
        self.history_view.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarAlwaysOff)
        self.history_view.setWordWrap(True)
        self.history_view.setResizeMode(QtWidgets.QListView.Adjust)
        self.docks = {}
        self.compare = CompareView(self, self.document, self.viewport, self.splitter)
        self._dock("Actors", self.actor_list, QtCore.Qt.LeftDockWidgetArea)
        self._dock("Regions", self.regions_panel, QtCore.Qt.LeftDockWidgetArea)
        self._dock("Select", self.selection_panel, QtCore.Qt.RightDockWidgetArea)
        self._dock("Transform", self.transform_panel, QtCore.Qt.RightDockWidgetArea)
        self._dock("History", self.history_view, QtCore.Qt.LeftDockWidgetArea)
        self.tabifyDockWidget(self.docks["Regions"], self.docks["History"])
        self.docks["Regions"].raise_()
        self.resizeDocks([self.docks["Actors"], self.docks["Regions"]], [160, 320], QtCore.Qt.Vertical)
        self.resizeDocks([self.docks["Actors"], self.docks["Select"]], [230, 400], QtCore.Qt.Horizontal)
        self.docks["Select"].setMinimumWidth(390)
        self.docks["Transform"].setMinimumWidth(390)
        # the other workspaces' docks, empty until their panels are built (build_workspace)
        self._built: set[str] = set()
        self._dock("Morph", None, QtCore.Qt.RightDockWidgetArea)
        self._dock("Parameters", None, QtCore.Qt.RightDockWidgetArea)
        self._dock("Expressions", None, QtCore.Qt.LeftDockWidgetArea)
        self._dock("Timeline", None, QtCore.Qt.BottomDockWidgetArea)
        self._dock("Face space", None, QtCore.Qt.RightDockWidgetArea)
        self._dock("Expression shapes", None, QtCore.Qt.RightDockWidgetArea)
        # hidden before they are tabbed: Qt 6.12 leaves a ghost of the tab bar of visible docks
        # tabbed and then hidden before the first layout, painted over the Actors list in Sculpt
        for title in ("Morph", "Face space", "Expression shapes"):
            self.docks[title].hide()
        self.tabifyDockWidget(self.docks["Morph"], self.docks["Face space"])
        self.tabifyDockWidget(self.docks["Face space"], self.docks["Expression shapes"])
        self.docks["Morph"].setMinimumWidth(390)
        self.docks["Parameters"].setMinimumWidth(390)
        self.strip_view = QtStripView()
        self.central.addWidget(self.strip_view)
        self.workspace = "sculpt"

        self._build_status_bar()
        self._build_menus()
        self._build_workspace_bar()
        self._connect()
        self.selection_panel.activate()
        self._restore_settings()
        self.set_workspace("sculpt")
        self._update_title()

    # layout ----------------------------------------------------------------------------------
    def _dock(self, title: str, widget: QtWidgets.QWidget | None, area) -> QtWidgets.QDockWidget:
        """A dock of ``widget`` in a scroll area; with None, an empty one that ``_fill`` fills."""
        dock = QtWidgets.QDockWidget(title, self)
        dock.setObjectName(f"dock{title}")
        # every dock scrolls: a tall panel never forces the window past a laptop's 800 px
        scroll = QtWidgets.QScrollArea()
        scroll.setObjectName(f"scroll{title}")
        scroll.setWidgetResizable(True)
        scroll.setFrameShape(QtWidgets.QFrame.NoFrame)
        scroll.setMinimumHeight(60)
        if area != QtCore.Qt.BottomDockWidgetArea:   # side docks scroll down, never sideways
            scroll.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarAlwaysOff)
        dock.setWidget(scroll)
        dock.setFeatures(QtWidgets.QDockWidget.DockWidgetMovable | QtWidgets.QDockWidget.DockWidgetFloatable
                         | QtWidgets.QDockWidget.DockWidgetClosable)
        self.addDockWidget(area, dock)
        self.docks[title] = dock
        if widget is not None:
            self._fill(title, widget)
        return dock

    def _fill(self, title: str, widget: QtWidgets.QWidget) -> None:
        scroll = self.docks[title].widget()
        scroll.setWidget(widget)
        if scroll.horizontalScrollBarPolicy() == QtCore.Qt.ScrollBarAlwaysOff:
            scroll.setMinimumWidth(widget.minimumSizeHint().width() + scroll.verticalScrollBar().sizeHint().width())

    def build_workspace(self, name: str) -> None:
        """Build the panels of workspace ``name`` ("morph", "animate") into their docks, once:
        on its first show, or when one of its panels is first used (``window.morph_panel``).
        They start from the document as it is then, as a panel built with the window would be
        after the signals it received."""
        if name in self._built or name not in DEFERRED:
            return
        self._built.add(name)
        if name == "morph":
            from .panels.facespace import QtFaceSpacePanel
            from .panels.morph import QtMorphPanel
            from .panels.shapes import QtExpressionShapesPanel

            self._morph_panel = QtMorphPanel(self.document)
            self._face_space_panel = QtFaceSpacePanel(self.document)
            self._expression_shapes_panel = QtExpressionShapesPanel(self.document)
            panels = (self._morph_panel, self._face_space_panel, self._expression_shapes_panel)
            self._connect_morph()
        else:
            from .panels.expressions import QtExpressionsPanel
            from .panels.parameters import QtParametersPanel
            from .panels.script import QtScriptPanel

            self._parameters_panel = QtParametersPanel(self.document)
            self._expressions_panel = QtExpressionsPanel(self.document, self._parameters_panel)
            self._script_panel = QtScriptPanel(self.document, self._expressions_panel, self._parameters_panel)
            panels = (self._parameters_panel, self._expressions_panel, self._script_panel)
            self._connect_animate()
        for title, panel in zip(DEFERRED[name], panels):
            self._fill(title, panel)

    def is_built(self, name: str) -> bool:
        """Whether workspace ``name``'s panels exist (Sculpt's always do)."""
        return name not in DEFERRED or name in self._built

    def _build_status_bar(self) -> None:
        bar = self.statusBar()
        self.vertex_label = QtWidgets.QLabel("no actor")
        self.selected_label = QtWidgets.QLabel("")
        self.fps_label = QtWidgets.QLabel("")
        for label in (self.vertex_label, self.selected_label, self.fps_label):
            label.setContentsMargins(8, 0, 8, 0)
            bar.addPermanentWidget(label)

    def _build_workspace_bar(self) -> None:
        bar = self.addToolBar("Workspaces")
        bar.setObjectName("workspaceBar")
        bar.setMovable(False)
        group = QtGui.QActionGroup(self)
        self.workspace_actions = {}
        for key, (name, label) in enumerate((("sculpt", "Sculpt"), ("morph", "Morph"), ("animate", "Animate"))):
            action = QtGui.QAction(label, self)
            action.setCheckable(True)
            action.setObjectName(f"workspace_{name}")
            action.setShortcut(QtGui.QKeySequence(f"F{key + 1}"))
            action.setToolTip(f"{label} workspace (F{key + 1})")
            action.triggered.connect(lambda checked=False, n=name: self.set_workspace(n))
            group.addAction(action)
            bar.addAction(action)
            self.workspace_actions[name] = action

    def set_workspace(self, name: str) -> None:
        """Show the docks of one workspace: sculpt (selection and transforms), morph (inbetweens
        and composition), animate (parameters, expressions, timeline)."""
        if name not in WORKSPACES:
            raise fc.FaceError(f"no workspace {name!r}; the workspaces are {', '.join(WORKSPACES)}")
        self.build_workspace(name)   # before its docks show: never an empty dock on screen
        previous, self.workspace = self.workspace, name
        self.workspace_actions[name].setChecked(True)
        shown = WORKSPACES[name]
        for title, dock in self.docks.items():
            dock.setVisible(title in shown)
        if name == "sculpt":
            self.docks["Regions"].raise_()   # in front of the History tab it shares
            # the transform's dials whole, the selection's tabs above them (they fit 800 px)
            needed = self.transform_panel.minimumSizeHint().height() + 8
            self.resizeDocks([self.docks["Transform"]], [needed], QtCore.Qt.Vertical)
        if name == "animate":
            # tall enough for every row of the timeline's controls, up to 55 % of the window
            needed = self.script_panel.minimumSizeHint().height() + 8
            self.resizeDocks([self.docks["Timeline"]], [max(340, min(needed, int(0.55 * self.height())))],
                             QtCore.Qt.Vertical)
            # the expressions' thumbnails get the left column's room: actors and history stay short
            self.resizeDocks([self.docks[t] for t in ("Actors", "History", "Expressions")], [100, 80, 400],
                             QtCore.Qt.Vertical)
            self.script_panel.show_frame()
        elif self.is_built("animate"):
            self.script_panel.pause()
        if name != "morph":
            self.strip_view.hide()
            self.viewport.hide_band_widgets()
            self.viewport.show_wire_overlay(None)
        elif self.strip_view.image is not None:
            self.strip_view.show()
        if previous != name and name != "animate" and not (name == "morph" and self.morph_panel.morph):
            self.viewport.show_actor(self.document.actor, reset_camera=False)
            self.viewport.set_highlight(self.document.selection)
        if name == "morph" and self.morph_panel.morph is not None:
            self.morph_panel.update_view()
        QtCore.QTimer.singleShot(0, self.hide_ghost_tab_bars)   # once the layout has placed the docks

    def hide_ghost_tab_bars(self) -> None:
        """Move off the window the tab bars Qt left behind: restoring the window state over tabbed
        docks leaves the old bar of a tabbed pair (Regions | History) painted over the Actors list,
        and an empty one over the File menu. A live bar sits right under the dock of its current
        tab. Moved off, not hidden, as Qt parks its unused bars: should Qt use one again, its next
        layout puts it back in view."""
        docks = [dock for dock in self.docks.values() if dock.isVisible() and not dock.isFloating()]
        inside = self.rect()
        for bar in self.findChildren(QtWidgets.QTabBar, options=QtCore.Qt.FindDirectChildrenOnly):
            place = bar.geometry()
            if not bar.isVisible() or not inside.intersects(place):
                continue
            if bar.count() == 0 or not any(dock.windowTitle() == bar.tabText(bar.currentIndex())
                                           and abs(place.left() - dock.geometry().left()) <= 2
                                           and abs(place.top() - dock.geometry().bottom()) <= 8 for dock in docks):
                bar.move(-place.width() - 1000, -place.height() - 1000)

    def showEvent(self, event) -> None:
        super().showEvent(event)
        QtCore.QTimer.singleShot(0, self.hide_ghost_tab_bars)

    def _action(self, menu, text, slot=None, shortcut=None, checkable=False, checked=False, name=None):
        action = QtGui.QAction(text, self)
        if shortcut is not None:
            action.setShortcut(shortcut)
        if checkable:
            action.setCheckable(True)
            action.setChecked(checked)
        if slot is not None:
            (action.toggled if checkable else action.triggered).connect(slot)
        if name:
            action.setObjectName(name)
        menu.addAction(action)
        _tip(action)
        return action

    def _build_menus(self) -> None:
        bar = self.menuBar()
        Key = QtGui.QKeySequence
        file = bar.addMenu("&File")
        self._action(file, "&New…", self.new_dialog, Key.New, name="actionNew")
        self._action(file, "&Open…", self.open_dialog, Key.Open, name="actionOpen")
        self.recent = RecentFiles(file.addMenu("Open &Recent"), self)
        self._action(file, "&Save", self.save, Key.Save, name="actionSave")
        self._action(file, "Save &As…", self.save_as_dialog, Key("Ctrl+Shift+S"), name="actionSaveAs")
        file.addSeparator()
        self._action(file, "&Import mesh…", self.import_dialog, Key("Ctrl+I"), name="actionImport")
        self._action(file, "Import &animation…", self.import_animation_dialog, name="actionImportAnimation")
        self._action(file, "&Export mesh…", self.export_dialog, Key("Ctrl+E"), name="actionExport")
        self._action(file, "Import &audio…", lambda: self.script_panel.import_audio_dialog(), name="actionImportAudio")
        self._action(file, "Screens&hot…", self.screenshot_dialog, Key("F12"), name="actionScreenshot")
        file.addSeparator()
        self._action(file, "&Quit", self.close, Key.Quit, name="actionQuit")

        edit = bar.addMenu("&Edit")
        undo = self.document.undo_stack.createUndoAction(self, "&Undo")
        undo.setShortcuts(_unique(Key.Undo))
        redo = self.document.undo_stack.createRedoAction(self, "&Redo")
        redo.setShortcuts(_unique("Ctrl+Shift+Z", Key.Redo))
        undo.setObjectName("actionUndo")
        redo.setObjectName("actionRedo")
        _tip(undo, "Undo the last edit")
        _tip(redo, "Redo the edit undone last")
        edit.addAction(undo)
        edit.addAction(redo)
        edit.addSeparator()
        self._action(edit, "Clear selection", lambda: self.document.set_selection(None), Key("Esc"))
        self._action(edit, "&Preferences…", self.preferences_dialog, Key.Preferences)

        view = bar.addMenu("&View")
        self._action(view, "&Front", lambda: self.viewport.set_camera("front"), Key("1"))
        self._action(view, "&Three-quarter", lambda: self.viewport.set_camera("three-quarter"), Key("3"))
        self._action(view, "&Profile", lambda: self.viewport.set_camera("profile"), Key("7"))
        self._action(view, "&Reset camera", lambda: self.viewport.set_camera("reset"), Key("Home"))
        frame = self._action(view, "&Frame selected", self.frame_selected, name="actionFrameSelected")
        frame.setShortcuts([Key("F"), Key(QtCore.Qt.KeypadModifier | QtCore.Qt.Key_Period)])
        _tip(frame, "Fit the selection in the view, or the whole face when nothing is selected")
        self.orbit_action = self._action(view, "&Orbit about selection", self._set_orbit_about_selection,
                                         checkable=True, name="actionOrbitSelection")
        _tip(self.orbit_action, "Orbit about the selection's centre as it changes (double-click a point "
                                "to orbit about it)")
        self._action(view, "Proportional &editing (falloff)", self.selection_panel.toggle_falloff, Key("O"),
                     name="actionFalloff")
        view.addSeparator()
        self.wireframe_action = self._action(view, "&Wireframe", self.viewport.set_wireframe, Key("W"),
                                             checkable=True, name="actionWireframe")
        self._action(view, "&Smooth shading", self.viewport.set_smooth, checkable=True, checked=True)
        self.landmarks_action = self._action(view, "Show &landmarks", self._set_show_landmarks, Key("L"),
                                             checkable=True, name="actionLandmarks")
        _tip(self.landmarks_action, "Draw the actor's named landmarks on the face; hover one for its name")
        self.move_landmarks_action = self._action(view, "&Move landmarks", self._set_move_landmarks,
                                                  Key("Shift+L"), checkable=True, name="actionMoveLandmarks")
        _tip(self.move_landmarks_action, "Drag a landmark over the face to correct it (one undoable step; the "
                                         "rig and the morph use it); a press off the landmarks rotates as usual")
        self._action(view, "Show vertex &numbers (small selections)", self.viewport.set_show_numbers,
                     checkable=True, checked=True)
        view.addAction(self.compare.action)
        view.addMenu(self.compare.menu)
        view.addSeparator()
        for dock in self.docks.values():
            view.addAction(dock.toggleViewAction())

        help_menu = bar.addMenu("&Help")
        # F1 is the Sculpt workspace (F1 F2 F3 in a row), so the reference is Ctrl+F1
        self._action(help_menu, "&Keyboard reference", lambda: dialogs.keyboard_reference(self), Key("Ctrl+F1"),
                     name="actionKeys")
        self._action(help_menu, "&About Human Factory", lambda: dialogs.about(self))

    def _connect(self) -> None:
        d, v = self.document, self.viewport
        d.current_changed.connect(self._on_current_changed)
        self.recent.chosen.connect(lambda path: self.maybe_save() and self.open_file(path))
        d.actor_changed.connect(self._on_actor_changed)
        d.selection_changed.connect(self._on_selection_changed)
        d.preview_changed.connect(self._on_preview)
        d.dirty_changed.connect(lambda dirty: self._update_title())
        d.path_changed.connect(lambda path: self._update_title())
        v.frame_rendered.connect(self._on_frame)
        for panel in (self.selection_panel, self.transform_panel):
            panel.tool_requested.connect(v.set_tool)
            panel.error.connect(self.show_status_error)
        self.regions_panel.error.connect(self.show_status_error)
        v.vertex_picked.connect(self.selection_panel.on_vertex_picked)
        v.landmark_moved.connect(self._on_landmark_moved)
        v.point_picked.connect(self.selection_panel.on_point_picked)
        v.rectangle_selected.connect(self.selection_panel.on_rectangle)
        v.anchor_picked.connect(self._on_anchor_picked)
        v.box_changed.connect(self.selection_panel.on_box_widget_changed)
        self.selection_panel.box_widget_requested.connect(self._on_box_widget_requested)
        self.selection_panel.box_widget_moved.connect(v.place_box_widget)
        self.selection_panel.brush_circle_requested.connect(v.set_brush_radius)
        v.falloff_wheel.connect(self.selection_panel.step_falloff)
        self.transform_panel.plane_widget_requested.connect(self._on_plane_widget_requested)
        self.transform_panel.markers_changed.connect(self._on_markers)
        v.plane_changed.connect(self.transform_panel.on_plane_changed)
        self.actor_list.import_button.clicked.connect(self.import_dialog)
        self.docks["Select"].visibilityChanged.connect(lambda on: on and self.selection_panel.activate())
        self.docks["Transform"].visibilityChanged.connect(lambda on: self.transform_panel.update_plane_widget())
        for workspace, titles in DEFERRED.items():   # a dock shown from the View menu: its panel too
            for title in titles:
                self.docks[title].visibilityChanged.connect(
                    lambda on, w=workspace: on and self.build_workspace(w))

    def _connect_morph(self) -> None:
        v, m = self.viewport, self._morph_panel
        m.show_actor.connect(self._show_other_actor)
        m.show_error_map.connect(self._show_error_map)
        m.show_strip.connect(self._show_strip)
        m.show_bands.connect(self._show_bands)
        m.show_overlay.connect(v.show_wire_overlay)
        v.band_moved.connect(m.on_band_moved)
        m.status_message.connect(lambda text: self.statusBar().showMessage(text, 8000))
        for panel in (m, self._face_space_panel, self._expression_shapes_panel):
            panel.error.connect(self.show_status_error)

    def _connect_animate(self) -> None:
        parameters, expressions, script = self._parameters_panel, self._expressions_panel, self._script_panel
        for panel in (parameters, expressions, script):
            panel.error.connect(self.show_status_error)
        parameters.values_changed.connect(self._on_parameter_values)
        parameters.define_requested.connect(self._define_rig_part)
        expressions.apply_requested.connect(parameters.set_values)
        script.frame_ready.connect(self._on_animation_frame)
        script.status.connect(lambda text: self.statusBar().showMessage(text, 3000))

    # document -> view ------------------------------------------------------------------------
    def _on_current_changed(self, name: str) -> None:
        actor = self.document.actor
        self.viewport.show_actor(actor)
        self.viewport.set_wireframe(self.wireframe_action.isChecked())
        self._update_vertex_label()
        self.compare.refresh()

    def _on_actor_changed(self, name: str) -> None:
        if name == self.document.current:
            self.viewport.update_actor(self.document.actor)
            self.viewport.set_highlight(self.document.selection)
            self._update_vertex_label()

    def _on_selection_changed(self) -> None:
        self.viewport.set_highlight(self.document.selection)
        self.viewport.follow_selection(self.document.selection)
        sel = self.document.selection
        self.selected_label.setText(f"{len(sel)} selected" if sel is not None else "")

    def frame_selected(self) -> None:
        """View ▸ Frame selected (F, numpad period): the selection fills the view."""
        selection = self.document.selection
        self.viewport.frame(None if selection is None else selection.indices)

    def _set_show_landmarks(self, on: bool) -> None:
        self.viewport.set_show_landmarks(on)
        if not on:   # nothing shown to drag
            self.move_landmarks_action.setChecked(False)

    def _set_move_landmarks(self, on: bool) -> None:
        if on:
            self.landmarks_action.setChecked(True)
        self.viewport.set_move_landmarks(on)

    def _on_landmark_moved(self, name: str, vertex: int) -> None:
        try:
            self.document.move_landmark(name, vertex)
        except fc.FaceError as exc:
            self.show_status_error(str(exc))

    def _set_orbit_about_selection(self, on: bool) -> None:
        self.viewport.orbit_about_selection = on
        self.viewport.follow_selection(self.document.selection)

    def _on_preview(self, points) -> None:
        self.viewport.set_points(self.document.actor.points if points is None else points)

    def _on_frame(self, seconds: float) -> None:
        if seconds > 0:
            self._fps = 0.8 * self._fps + 0.2 * (1.0 / seconds) if self._fps else 1.0 / seconds
            self.fps_label.setText(f"{self._fps:.0f} fps")

    def _show_other_actor(self, actor) -> None:
        """An actor that is not the document's (an inbetween, a comparison) in the viewport."""
        if self.workspace == "morph":
            self.viewport.update_actor(actor)

    def _show_bands(self, levels) -> None:
        if levels is None or self.workspace != "morph":
            self.viewport.hide_band_widgets()
        elif len(self.viewport.band_widgets) == len(levels):
            self.viewport.place_band_widgets(levels)
        else:
            self.viewport.show_band_widgets(levels)

    def _on_parameter_values(self, values: dict) -> None:
        actor = self.document.actor
        if actor is None or self.workspace != "animate":
            return
        try:
            self.viewport.update_actor(actor)
            self.viewport.set_points(fc.apply_parameters(actor, values, clamp=True))
        except fc.FaceError as exc:
            self.show_status_error(str(exc))

    def _on_animation_frame(self, actor, points) -> None:
        if self.workspace != "animate":
            return
        if self.viewport.actor is not actor:
            self.viewport.update_actor(actor)
        self.viewport.set_points(points)

    def _define_rig_part(self, name: str) -> None:
        self.set_workspace("sculpt")
        self.docks["Select"].raise_()
        self.statusBar().showMessage(f"select {name or 'the missing part'} with the selection tools, then save it "
                                     f"in Regions as {name!r}" if name else
                                     "select the missing part, then save it in Regions under its rig name", 10000)

    def _show_strip(self, actors) -> None:
        from .panels.morph import STRIP

        labels = [f"{round(100 * t)} %" for t in STRIP] if actors and len(actors) == len(STRIP) else None
        self.strip_view.show_actors(actors, labels)
        if actors:   # the band as tall as the strip drawn across it (a fixed share left it mostly empty)
            total = self.central.height()
            band = min(self.strip_view.height_for_width(self.central.width()), int(0.38 * total))
            self.central.setSizes([total - band, band])

    def _show_error_map(self, region) -> None:
        """The correspondence error as colours, with their legend (mm for the dense morph)."""
        self.viewport.set_highlight(region)
        scale = self.morph_panel.error_scale if region is not None else None
        self.viewport.show_legend(None if scale is None else self.morph_panel.error_title, 0.0, scale or 1.0)

    def _on_anchor_picked(self, vertex: int, point) -> None:
        if self.transform_panel.pending_anchor is not None:
            self.transform_panel.on_anchor_picked(vertex, point)
        else:
            self.selection_panel.on_anchor_picked(vertex, point)

    def _on_box_widget_requested(self, bounds) -> None:
        if bounds is None:
            self.viewport.hide_box_widget()
        else:
            self.viewport.show_box_widget(bounds)

    def _on_plane_widget_requested(self, origin, normal) -> None:
        if origin is None:
            self.viewport.hide_plane_widget()
        else:
            self.viewport.show_plane_widget(origin, normal)

    def _on_markers(self, markers: dict) -> None:
        for name in ("reference", "a", "b", "origin", "center"):
            if name in markers:
                self.viewport.show_marker(name, markers[name])
            else:
                self.viewport.hide_marker(name)

    def _update_vertex_label(self) -> None:
        actor = self.document.actor
        self.vertex_label.setText(f"{actor.name}: {actor.n_vertices} vertices, {len(actor.faces)} triangles"
                                  if actor is not None else "no actor")

    def _update_title(self) -> None:
        name = self.document.path.name if self.document.path else "untitled"
        self.setWindowTitle(f"{name}[*] — Human Factory")
        self.setWindowModified(not self.document.undo_stack.isClean())

    # files ------------------------------------------------------------------------------------
    def new_project(self, with_builtins: bool = True, names=None) -> None:
        """A new project of the built-in faces ``names`` (all of them by default, or none)."""
        if not self.maybe_save():
            return
        if names is None:
            names = fc.builtin_actors() if with_builtins else []
        self.document.new_project([fc.builtin_actor(name) for name in names])

    def new_dialog(self) -> None:
        """File ▸ New: start from a built-in face chosen from thumbnails (Blender's startup file)."""
        if not self.maybe_save():
            return
        from .newface import QtNewFaceDialog

        dialog = QtNewFaceDialog(self)
        if dialog.exec() == QtWidgets.QDialog.Accepted and dialog.chosen():
            self.document.new_project([fc.builtin_actor(name) for name in dialog.chosen()])
            self.statusBar().showMessage(f"new project from {dialog.chosen()[0]}", 4000)

    def open_dialog(self) -> None:
        if not self.maybe_save():
            return
        path = dialogs.open_path(self, self.recent.last_folder())
        if path:
            self.open_file(path)

    def open_file(self, path, wait: bool = False, ask: bool = True) -> None:
        """Open a project or mesh in the background; errors show a message, the open project stays.
        A mesh opens as File ▸ Import brings it in (``import_file``), as a new unsaved project of
        that one actor: its face found, shown in the frame in millimetres at its real size, with
        Apply / Keep as it is (``ask`` False: applied without asking, for ``--screenshot``)."""
        path = Path(path)
        if path.suffix.lower() != fc.PROJECT_SUFFIX:
            def place(actor):
                self.document.set_project(fc.Project([actor]), None)
                self.recent.add(path)
                return self.document.current

            self._start(f"Opening {path.name}…", lambda: read_for_import(path),
                        lambda imported: self._imported(imported, place, "Open", ask), f"Cannot open {path.name}",
                        wait)
            return

        def done(result):
            self.document.set_project(*result)
            self.recent.add(path)
            self.statusBar().showMessage(f"opened {path.name}", 4000)

        self._start(f"Opening {path.name}…", lambda: FaceDocument.read(path), done, f"Cannot open {path.name}", wait)

    def import_dialog(self) -> None:
        path = dialogs.import_path(self, self.recent.last_folder())
        if path:
            self.import_file(path)

    def import_file(self, path, wait: bool = False) -> None:
        """Import a mesh in the background, looking for its face; when the face needs turning or
        its unit converting, ``import_face_dialog`` shows what was found, with Apply / Keep as it is."""
        path = Path(path)
        self._start(f"Importing {path.name}…", lambda: read_for_import(path),
                    lambda imported: self._imported(imported, self.document.add_actor, "Import"),
                    f"Cannot import {path.name}", wait)

    def _imported(self, imported: ImportedMesh, place, verb: str, ask: bool = True) -> None:
        """What to do with a mesh read for import or open: ``place(actor)`` (adds it to the
        project, or opens it as one) once it is known which; says in the status bar what became
        of the file."""
        done = "opened" if verb == "Open" else "imported"
        if imported.framed is None:
            name = place(imported.in_mm)
            if imported.unit == "mm":
                text = f"{name}: no face found ({imported.reason}); {done} as it is, in mm"
            elif imported.in_mm is imported.raw:
                text = f"{name}: no face found ({imported.reason}); {done} as it is (its size gives no unit)"
            else:
                text = (f"{name}: no face found ({imported.reason}); {done} in mm, taking the file to be in "
                        f"{imported.unit} (Edit ▸ Undo keeps the file's own numbers)")
            self.statusBar().showMessage(text, 10000)
            return
        if imported.changes_nothing or not ask:
            actor = imported.choice(True, head_only=True)
            name = place(actor)
            self.statusBar().showMessage(self._import_text(name, imported, actor, done), 8000)
            return
        self.import_face_dialog = QtImportFaceDialog(imported, self, verb)
        self.import_face_dialog.chosen.connect(lambda actor: self._import_chosen(actor, place, done))
        self.import_face_dialog.open()

    def _import_chosen(self, actor: fc.Actor, place, done: str = "imported") -> None:
        dialog, self.import_face_dialog = self.import_face_dialog, None
        name = place(actor)
        if dialog is not None:   # what became of the file, in the status bar (the dialog has gone)
            self.statusBar().showMessage(self._import_text(name, dialog.imported, actor, done), 8000)

    @staticmethod
    def _import_text(name: str, imported: ImportedMesh, actor: fc.Actor, done: str = "imported") -> str:
        """The status line of an imported or opened face: what was done to it."""
        framed = actor is imported.framed or (imported.head is not None and actor is imported.head[1])
        text = f"{name}: {imported.similarity.describe()}" if framed else f"{name}: {done} as the file has it"
        if imported.head is not None and any(actor is part for part in imported.head):
            text += f"; head and neck only ({actor.n_vertices:,} of {imported.raw.n_vertices:,} vertices)"
        return text

    def import_animation_dialog(self) -> None:
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Import animation (Live Link Face CSV)",
                                                        str(self.recent.last_folder()), "Live Link Face CSV (*.csv)")
        if path:
            self.import_animation(path)

    def import_animation(self, path) -> bool:
        """A Live Link Face capture as the main script on the current actor (one undo step)."""
        path = Path(path)
        actor = self.document.actor
        try:
            if actor is None:
                raise fc.FaceError("there is no actor to animate")
            script = fc.import_arkit(path, actor)
        except fc.FaceError as exc:
            self.show_error(f"Cannot import {path.name}", str(exc))
            return False
        self.document.set_script(script, f"Import animation {path.name}")
        self.set_workspace("animate")
        self.statusBar().showMessage(f"{path.name}: {len(next(iter(script.tracks.values())))} frames, "
                                     f"{script.duration:.1f} s", 5000)
        return True

    def save(self) -> bool:
        if self.document.path is None:
            return self.save_as_dialog()
        return self.save_to(self.document.path)

    def save_as_dialog(self) -> bool:
        path = dialogs.save_project_path(self, self.recent.last_folder())
        return self.save_to(path) if path else False

    def save_to(self, path) -> bool:
        try:
            saved = self.document.save(path)
        except fc.FaceError as exc:
            self.show_error("Cannot save", str(exc))
            return False
        self.recent.add(saved)
        self.statusBar().showMessage(f"saved {saved.name}", 4000)
        return True

    def export_dialog(self) -> None:
        if self.document.actor is None:
            return
        path = dialogs.export_mesh_path(self, self.recent.last_folder(), self.document.current)
        if path:
            self.export_file(path)

    def export_file(self, path) -> bool:
        try:
            self.document.export_mesh(path)
        except fc.FaceError as exc:
            self.show_error("Cannot export", str(exc))
            return False
        return True

    def screenshot_dialog(self) -> None:
        path = dialogs.screenshot_path(self, self.recent.last_folder())
        if path:
            self.viewport.plotter.screenshot(str(path))

    def save_window_screenshot(self, path) -> bool:
        """The whole main window as a PNG."""
        QtWidgets.QApplication.processEvents()
        self.viewport.plotter.render()
        return self.grab().save(str(path), "PNG")

    def maybe_save(self) -> bool:
        """True when it is fine to drop the open project (saved, discarded, or nothing to lose)."""
        if self.document.undo_stack.isClean():
            return True
        choice = self.ask_save_changes()
        if choice == QtWidgets.QMessageBox.Save:
            return self.save()
        return choice == QtWidgets.QMessageBox.Discard

    def ask_save_changes(self):
        return dialogs.ask_save_changes(self)

    def _start(self, label: str, work, done, error_title: str, wait: bool) -> None:
        progress = QtWidgets.QProgressDialog(label, None, 0, 0, self)
        progress.setWindowModality(QtCore.Qt.WindowModal)
        progress.setMinimumDuration(0)
        progress.setCancelButton(None)
        # shown now, before the worker takes the interpreter: a delayed dialog came seconds late
        progress.show()
        self.statusBar().showMessage(label)
        QtWidgets.QApplication.processEvents(QtCore.QEventLoop.ExcludeUserInputEvents)

        def finished(result):
            progress.close()
            self.statusBar().showMessage(f"{label.rstrip('…')}: done", 4000)
            done(result)

        def failed(message):
            progress.close()
            self.statusBar().showMessage(f"{label.rstrip('…')}: failed", 6000)
            self.show_error(error_title, message)

        job = self.document.jobs.start(lambda cancelled: work(), finished, failed)
        if wait:
            job.wait_delivered()

    # messages -----------------------------------------------------------------------------------
    def show_error(self, title: str, message: str) -> None:
        """A message box that does not block (window-modal): a bad file never ends the session."""
        self.last_error = message
        log.warning("%s: %s", title, message)
        dialogs.error_box(self, title, message)

    def show_status_error(self, message: str) -> None:
        self.last_error = message
        self.statusBar().showMessage(message, 6000)

    def preferences_dialog(self) -> None:
        current = dialogs.Preferences(self.background, self.autosave.minutes)
        chosen = dialogs.preferences(self, current)
        if chosen is not None:
            self.set_background(chosen.background)
            settings().setValue("background", chosen.background)
            self.autosave.set_interval(chosen.autosave_minutes)
            settings().setValue("autosave_minutes", chosen.autosave_minutes)

    def set_background(self, name: str) -> None:
        """The viewports' background: a key of ``dialogs.BACKGROUNDS`` ("dark", "light")."""
        if name not in dialogs.BACKGROUNDS:
            raise fc.FaceError(f"no background {name!r}; the backgrounds are {', '.join(dialogs.BACKGROUNDS)}")
        self.background = name
        for view in (self.viewport, self.compare.view):
            if view is not None:
                view.set_background(*dialogs.BACKGROUNDS[name])
                if view.isVisible():
                    view.plotter.render()

    # settings ------------------------------------------------------------------------------------
    def _restore_settings(self) -> None:
        s = settings()
        geometry = s.value("geometry")
        if geometry is not None:
            self.restoreGeometry(geometry)
        else:   # no larger than the screen: a laptop's 1280 x 800 gets the whole window on it
            screen = QtGui.QGuiApplication.primaryScreen()
            room = screen.availableGeometry().size() if screen is not None else QtCore.QSize(1480, 900)
            self.resize(min(1480, room.width()), min(900, room.height()))
        state = s.value("windowState")
        if state is not None:
            # the docks hidden first (set_workspace shows the workspace's): restoring over shown
            # tabbed docks leaves a ghost of their old tab bar painted over the Actors list
            for dock in self.docks.values():
                dock.hide()
            self.restoreState(state)
        background = s.value("background", "dark")
        self.set_background(background if background in dialogs.BACKGROUNDS else "dark")

    def _save_settings(self) -> None:
        s = settings()
        s.setValue("geometry", self.saveGeometry())
        s.setValue("windowState", self.saveState())

    def closeEvent(self, event) -> None:
        if not self.maybe_save():
            event.ignore()
            return
        self._save_settings()
        if self.is_built("animate"):
            self.script_panel.pause()
            self.expressions_panel.shutdown()
        self.document.jobs.shutdown()
        self.compare.close()
        self.viewport.close()
        self.autosave.discard()   # a clean exit: nothing to recover
        event.accept()
