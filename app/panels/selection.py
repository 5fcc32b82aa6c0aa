"""Selection tools: one tab for each way of selecting in the design, plus brush and rubber band.

Every tool makes a facecore Region and hands it to the document as the working selection,
replacing it, adding to it (shift) or removing from it (ctrl), like every 3D editor. Below the
tabs, the falloff (Blender's proportional editing, Maya's soft selection) softens whatever the
tabs select: the panel keeps the tools' own selection as its *core* and the document gets
``fc.soften(core, ...)``, so changing the radius or the curve re-softens the same core.
Switching tabs never changes the selection; only an action of the user does.
"""
from __future__ import annotations

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc
from facecore.units import face_length, length_unit

from ..widgets import QtAnchorField, refill_combo, signals_blocked

MODES = ("replace", "add", "remove")
BRUSH_MM = 12.0   # the default brush radius on an average face
FALLOFF_MM = 10.0   # the default falloff radius on an average face
# Soft selection is on from the start, measured along the surface: a hard selection's edge tore
# the face where a transform moved it (a designer expects a nose pulled forward to blend into
# the cheeks, as in a sculpting tool), and across a gap the falloff would drag the other lip or
# lid along. 10 mm is about a nostril's width: local, yet past the tear. O turns it off.
FALLOFF_ON, FALLOFF_CONNECTED = True, True


def combine(current: fc.Region | None, region: fc.Region, mode: str) -> fc.Region:
    if current is None or mode == "replace":
        return region
    return current | region if mode == "add" else current - region


def _hint(text: str) -> QtWidgets.QLabel:
    label = QtWidgets.QLabel(text)
    label.setWordWrap(True)
    return label


def _spin(low, high, value, decimals=2, step=1.0, suffix=""):
    spin = QtWidgets.QDoubleSpinBox()
    spin.setRange(low, high)
    spin.setDecimals(decimals)
    spin.setSingleStep(step)
    spin.setValue(value)
    spin.setSuffix(suffix)
    spin.setKeyboardTracking(False)
    return spin


class QtSelectionPanel(QtWidgets.QWidget):
    """Tabs: Vertices, Box, Circle, Colour, Sets, Brush. Emits the viewport tool each tab needs."""

    tool_requested = QtCore.Signal(str)            # viewport tool: navigate, vertex, brush, rubber, anchor
    box_widget_requested = QtCore.Signal(object)   # bounds (6,) to show the box widget, None to hide
    box_widget_moved = QtCore.Signal(object)       # bounds (6,) typed in the spin boxes
    brush_circle_requested = QtCore.Signal(object)  # brush radius to draw at the cursor, None to hide
    error = QtCore.Signal(str)

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.document = document
        self.pending_anchor: QtAnchorField | None = None
        self.tabs = QtWidgets.QTabWidget()
        self.tabs.setObjectName("selectionTabs")
        self.tabs.addTab(self._vertices_tab(), "Vertices")
        self.tabs.addTab(self._box_tab(), "Box")
        self.tabs.addTab(self._circle_tab(), "Circle")
        self.tabs.addTab(self._colour_tab(), "Colour")
        self.tabs.addTab(self._sets_tab(), "Sets")
        self.tabs.addTab(self._brush_tab(), "Brush")
        self._core: fc.Region | None = None       # the tools' selection before the falloff
        self._softened: fc.Region | None = None   # what we last gave the document
        falloff = self._falloff_box()
        self.count = QtWidgets.QLabel("nothing selected")
        self.count.setObjectName("selectionCount")
        row = QtWidgets.QHBoxLayout()
        self.grow_button = QtWidgets.QPushButton("Grow")
        self.shrink_button = QtWidgets.QPushButton("Shrink")
        self.mirror_button = QtWidgets.QPushButton("Mirror")
        self.clear_button = QtWidgets.QPushButton("Clear")
        self.grow_button.setToolTip("Add one ring of neighbouring vertices to the selection")
        self.shrink_button.setToolTip("Take the selection's outer ring of vertices away")
        self.mirror_button.setToolTip("Add the mirror image of the selection across the face's middle (x = 0)")
        self.clear_button.setToolTip("Select nothing (Esc)")
        self.tabs.setToolTip("One tab for each way of selecting; switching tabs keeps the selection")
        for b in (self.grow_button, self.shrink_button, self.mirror_button, self.clear_button):
            row.addWidget(b)
        layout = QtWidgets.QVBoxLayout(self)
        layout.addWidget(self.tabs)
        layout.addWidget(falloff)
        layout.addLayout(row)
        layout.addWidget(self.count)
        self.grow_button.clicked.connect(lambda: self._apply(lambda a, s: fc.grow_region(a, s), need_selection=True))
        self.shrink_button.clicked.connect(lambda: self._apply(lambda a, s: fc.shrink_region(a, s), need_selection=True))
        self.mirror_button.clicked.connect(
            lambda: self._apply(lambda a, s: s | fc.mirror_region(a, s), need_selection=True))
        self.clear_button.clicked.connect(self.clear)
        self.tabs.currentChanged.connect(self._on_tab_changed)
        document.selection_changed.connect(self._on_selection_changed)
        document.current_changed.connect(lambda name: self._on_actor_changed())
        document.actor_changed.connect(lambda name: self._on_actor_edited())

    def _falloff_box(self) -> QtWidgets.QGroupBox:
        box = QtWidgets.QGroupBox("Falloff")
        box.setObjectName("falloffBox")
        box.setCheckable(True)
        box.setChecked(FALLOFF_ON)
        box.setToolTip("Proportional editing (on by default): soften every selection with a falloff, so "
                       "transforms blend into the face instead of tearing it (O in the viewport turns it off)")
        self.falloff_radius = _spin(0.0, 1000, FALLOFF_MM, 1, 1, " mm")   # the actor's unit: _fit_lengths
        self.falloff_radius.setObjectName("falloffRadius")
        self.falloff_radius.setToolTip("How far the falloff reaches beyond the selection, in the actor's "
                                       "unit (Alt+wheel in the viewport)")
        self.falloff_curve = QtWidgets.QComboBox()
        self.falloff_curve.setObjectName("falloffCurve")
        self.falloff_curve.addItems(list(fc.selection.FALLOFFS))
        self.falloff_curve.setToolTip("The falloff curve from the selection (1) to the radius (0)")
        self.falloff_connected = QtWidgets.QCheckBox("Connected only")
        self.falloff_connected.setObjectName("falloffConnected")
        self.falloff_connected.setToolTip("Measure along the surface: the falloff never jumps to the other "
                                          "lip, an eyeball or another separate part")
        self.falloff_connected.setChecked(FALLOFF_CONNECTED)
        row = QtWidgets.QHBoxLayout(box)
        row.setContentsMargins(6, 2, 6, 2)
        row.addWidget(QtWidgets.QLabel("Radius"))
        row.addWidget(self.falloff_radius)
        row.addWidget(self.falloff_curve)
        row.addWidget(self.falloff_connected)
        self.falloff_box = box
        box.toggled.connect(self._resoften)
        self.falloff_radius.valueChanged.connect(self._resoften)
        self.falloff_curve.currentIndexChanged.connect(self._resoften)
        self.falloff_connected.toggled.connect(self._resoften)
        return box

    def soften(self, region: fc.Region | None) -> fc.Region | None:
        """The region with the panel's falloff, or as it is when the falloff is off."""
        if region is None or not self.falloff_box.isChecked() or self.falloff_radius.value() <= 0:
            return region
        return fc.soften(self.document.actor, region, self.falloff_radius.value(),
                         self.falloff_curve.currentText(), self.falloff_connected.isChecked())

    def _resoften(self, *args) -> None:
        if self._core is None or self.document.actor is None:
            return
        try:
            self._give(self._core)
        except fc.FaceError as exc:
            self.error.emit(str(exc))

    def _give(self, core: fc.Region | None) -> None:
        self._core = core
        self._softened = self.soften(core)
        self.document.set_selection(self._softened)

    def step_falloff(self, notches: int) -> None:
        """Alt+wheel: grow (notches > 0) or shrink the radius by 10 % a notch, turning the falloff on."""
        spin = self.falloff_radius
        radius = spin.value()
        if radius > 0:
            radius = max(radius * 1.1 ** notches, 10.0 ** -spin.decimals())
        else:
            radius = face_length(self.document.actor, FALLOFF_MM) if self.document.actor is not None else 1.0
        with signals_blocked(self.falloff_box):
            self.falloff_box.setChecked(True)
        spin.setValue(round(radius, spin.decimals()))

    def toggle_falloff(self) -> None:
        self.falloff_box.setChecked(not self.falloff_box.isChecked())

    def clear(self) -> None:
        self._core = None
        self.document.set_selection(None)

    # tabs --------------------------------------------------------------------------------
    def _vertices_tab(self) -> QtWidgets.QWidget:
        page = QtWidgets.QWidget()
        form = QtWidgets.QFormLayout(page)
        self.vertex_spec = QtWidgets.QLineEdit()
        self.vertex_spec.setObjectName("vertexSpec")
        self.vertex_spec.setPlaceholderText("e.g. 0-9,15,20-22")
        self.vertex_select = QtWidgets.QPushButton("Select")
        self.vertex_spec.setToolTip("Vertex numbers and ranges, e.g. 0-9,15 (Enter selects)")
        self.vertex_select.setToolTip("Select the vertices typed beside (Enter)")
        self.vertex_spec.returnPressed.connect(self._select_vertices)
        self.vertex_select.clicked.connect(self._select_vertices)
        form.addRow("Numbers:", self.vertex_spec)
        form.addRow("", self.vertex_select)
        form.addRow(_hint("Click a vertex on the face to pick it; shift-click adds, ctrl-click removes."))
        return page

    def _box_tab(self) -> QtWidgets.QWidget:
        page = QtWidgets.QWidget()
        grid = QtWidgets.QGridLayout(page)
        self.box_spins = []
        for row, axis in enumerate("XYZ"):
            lo, hi = _spin(-1e5, 1e5, -10, step=1.0, suffix=" mm"), _spin(-1e5, 1e5, 10, step=1.0, suffix=" mm")
            lo.setObjectName(f"box{axis}min")
            hi.setObjectName(f"box{axis}max")
            lo.setToolTip(f"The box's lowest {axis}: vertices with {axis} at or above it (or drag the box's face)")
            hi.setToolTip(f"The box's highest {axis}: vertices with {axis} at or below it (or drag the box's face)")
            grid.addWidget(QtWidgets.QLabel(f"{axis} from"), row, 0)
            grid.addWidget(lo, row, 1)
            grid.addWidget(QtWidgets.QLabel("to"), row, 2)
            grid.addWidget(hi, row, 3)
            self.box_spins += [lo, hi]
            lo.valueChanged.connect(self._on_box_spins)
            hi.valueChanged.connect(self._on_box_spins)
        grid.addWidget(_hint("Drag the box's faces in the viewport, or type the six thresholds."), 3, 0, 1, 4)
        # a pair typed half way (from above to) is said here, quietly, and selects nothing yet:
        # the designer is still typing the other end, it is no error
        self.box_note = _hint("")
        self.box_note.setObjectName("boxNote")
        self.box_note.setStyleSheet("color: #e69138")
        grid.addWidget(self.box_note, 4, 0, 1, 4)
        grid.setRowStretch(5, 1)
        return page

    def _circle_tab(self) -> QtWidgets.QWidget:
        page = QtWidgets.QWidget()
        form = QtWidgets.QFormLayout(page)
        self.circle_a = QtAnchorField("A:")
        self.circle_b = QtAnchorField("B:")
        self.percent_lo = _spin(-1000, 1000, 0, 1, 5, " %")
        self.percent_hi = _spin(-1000, 1000, 100, 1, 5, " %")
        self.angle_lo = _spin(0, 360, 0, 1, 5, "°")
        self.angle_hi = _spin(0, 360, 360, 1, 5, "°")
        self.reference = QtWidgets.QComboBox()
        self.reference.addItems(["+Z (front)", "+Y (up)", "+X (left)", "-Z (back)"])
        self.percent_lo.setToolTip("Where the slice starts along the axis A→B: 0 % at A, 100 % at B")
        self.percent_hi.setToolTip("Where the slice ends along the axis A→B: 0 % at A, 100 % at B")
        self.angle_lo.setToolTip("The pie's first angle about A→B, counter-clockwise from the reference")
        self.angle_hi.setToolTip("The pie's last angle about A→B (less than the first wraps through 0°)")
        self.reference.setToolTip("The direction of angle 0 about the axis A→B")
        form.addRow(self.circle_a)
        form.addRow(self.circle_b)
        for label, lo, hi in (("Along A→B:", self.percent_lo, self.percent_hi),
                              ("Angle:", self.angle_lo, self.angle_hi)):
            row = QtWidgets.QHBoxLayout()
            row.addWidget(lo)
            row.addWidget(QtWidgets.QLabel("to"))
            row.addWidget(hi)
            form.addRow(label, row)
        form.addRow("Angle 0 at:", self.reference)
        for anchor in (self.circle_a, self.circle_b):
            anchor.changed.connect(self._select_circle)
            anchor.pick_requested.connect(self._request_anchor)
        for spin in (self.percent_lo, self.percent_hi, self.angle_lo, self.angle_hi):
            spin.valueChanged.connect(self._select_circle)
        self.reference.currentIndexChanged.connect(self._select_circle)
        return page

    def _colour_tab(self) -> QtWidgets.QWidget:
        page = QtWidgets.QWidget()
        form = QtWidgets.QFormLayout(page)
        self.hue = _spin(0, 360, 0, 1, 1, "°")
        self.hue.setWrapping(True)
        self.tolerance = _spin(0, 180, 15, 1, 1, "°")
        self.min_saturation = _spin(0, 1, 0.2, 2, 0.05)
        self.swatch = QtWidgets.QPushButton("Choose colour…")
        self.sample = QtWidgets.QPushButton("Sample on face")
        self.sample.setCheckable(True)
        self.hue.setToolTip("The hue to select, in degrees (0 red, 120 green, 240 blue)")
        self.tolerance.setToolTip("How far from the hue a vertex's colour may be, in degrees")
        self.min_saturation.setToolTip("Greyer colours than this are never selected (0 grey to 1 pure)")
        self.swatch.setToolTip("Choose the hue from a colour dialog")
        self.sample.setToolTip("Click here, then click the face to take the hue of the vertex there")
        form.addRow("Hue:", self.hue)
        form.addRow("Tolerance:", self.tolerance)
        form.addRow("Min. saturation:", self.min_saturation)
        form.addRow(self.sample, self.swatch)
        for spin in (self.hue, self.tolerance, self.min_saturation):
            spin.valueChanged.connect(self._select_hue)
        self.swatch.clicked.connect(self._choose_colour)
        self.sample.toggled.connect(lambda on: self.tool_requested.emit("anchor" if on else "vertex"))
        return page

    def _sets_tab(self) -> QtWidgets.QWidget:
        page = QtWidgets.QWidget()
        form = QtWidgets.QFormLayout(page)
        self.set_a = QtWidgets.QComboBox()
        self.set_b = QtWidgets.QComboBox()
        self.set_a.setObjectName("setA")
        self.set_b.setObjectName("setB")
        self.set_a.setToolTip("The first operand: the selection or a named region")
        self.set_b.setToolTip("The second operand: the selection or a named region")
        form.addRow("Region A:", self.set_a)
        form.addRow("Region B:", self.set_b)
        grid = QtWidgets.QGridLayout()
        self.set_buttons = {}
        for k, (op, label) in enumerate((("union", "A ∪ B"), ("intersection", "A ∩ B"), ("difference", "A − B"),
                                         ("symmetric_difference", "A △ B"), ("complement", "not A"))):
            button = QtWidgets.QPushButton(label)
            button.setObjectName(f"set_{op}")
            button.setToolTip(f"Select {label}: the {op.replace('_', ' ')} of the two operands")
            button.clicked.connect(lambda checked=False, op=op: self._set_operation(op))
            grid.addWidget(button, k // 3, k % 3)
            self.set_buttons[op] = button
        form.addRow(grid)
        form.addRow(_hint("“Selection” is the current selection; the result becomes the selection."))
        return page

    def _brush_tab(self) -> QtWidgets.QWidget:
        page = QtWidgets.QWidget()
        form = QtWidgets.QFormLayout(page)
        self.brush_radius = _spin(0.1, 1000, 12, 1, 1, " mm")
        self.brush_geodesic = QtWidgets.QCheckBox("Along the surface")
        self.brush_falloff = QtWidgets.QComboBox()
        self.brush_falloff.addItems(list(fc.selection.FALLOFFS))
        self.rubber = QtWidgets.QPushButton("Rubber band (drag a rectangle)")
        self.rubber.setCheckable(True)
        self.brush_radius.setToolTip("The brush's radius in the actor's unit (the circle at the cursor)")
        self.brush_geodesic.setToolTip("Measure the brush along the surface: it stays on one lip or eyelid")
        self.brush_falloff.setToolTip("The brush's weight from its centre (1) to its rim")
        self.rubber.setToolTip("Drag a rectangle on the face to select the visible vertices in it; "
                               "Shift adds, Ctrl removes")
        form.addRow("Radius:", self.brush_radius)
        form.addRow("", self.brush_geodesic)
        form.addRow("Falloff:", self.brush_falloff)
        form.addRow(self.rubber)
        form.addRow(_hint("Click on the face to brush; shift adds, ctrl removes. The rubber band "
                                "selects the visible vertices in a rectangle."))
        self.rubber.toggled.connect(lambda on: self.tool_requested.emit("rubber" if on else "brush"))
        self.brush_radius.valueChanged.connect(
            lambda r: self.tabs.currentIndex() == 5 and self.brush_circle_requested.emit(r))
        return page

    # model -> widgets ------------------------------------------------------------------------
    def _on_actor_changed(self) -> None:
        actor = self.document.actor
        self._refresh_region_names()
        if actor is None:
            return
        self._fit_lengths(actor)
        lo, hi = actor.bounds()
        centre, half = (lo + hi) / 2, (hi - lo) / 4
        with signals_blocked(*self.box_spins):
            for axis in range(3):
                self.box_spins[2 * axis].setValue(centre[axis] - half[axis])
                self.box_spins[2 * axis + 1].setValue(centre[axis] + half[axis])
        if self.tabs.currentIndex() == 1:
            self.box_widget_requested.emit(self.box_bounds())

    def _on_actor_edited(self) -> None:
        self._refresh_region_names()
        actor = self.document.actor
        if actor is not None and self.brush_radius.suffix() != f" {length_unit(actor)}":
            self._fit_lengths(actor)   # its unit changed (a unit conversion undone): the fields follow

    def _fit_lengths(self, actor) -> None:
        """Lengths in the actor's unit, and the brush's and the falloff's defaults proportionate to
        its face (12 and 10 mm on an average face): a face in cm does not get a 12 cm brush."""
        unit = f" {length_unit(actor)}"
        radius = face_length(actor, BRUSH_MM)
        decimals = int(np.clip(2 - np.floor(np.log10(radius)), 1, 6))
        for spin in self.box_spins:
            spin.setSuffix(unit)
            spin.setDecimals(decimals)
        falloff = face_length(actor, FALLOFF_MM)
        with signals_blocked(self.falloff_radius):   # a new actor's scale, not a user's edit
            self.falloff_radius.setDecimals(decimals)
            self.falloff_radius.setRange(0.0, falloff * 100.0)
            self.falloff_radius.setSingleStep(falloff / 10.0)
            self.falloff_radius.setValue(falloff)
            self.falloff_radius.setSuffix(unit)
        with signals_blocked(self.brush_radius):
            self.brush_radius.setDecimals(decimals)
            self.brush_radius.setRange(radius / 200.0, radius * 100.0)
            self.brush_radius.setSingleStep(radius / 12.0)
            self.brush_radius.setValue(radius)
            self.brush_radius.setSuffix(unit)

    def _refresh_region_names(self) -> None:
        actor = self.document.actor
        names = ["Selection"] + (list(actor.regions) if actor is not None else [])
        for combo in (self.set_a, self.set_b):
            refill_combo(combo, names)

    def _on_selection_changed(self) -> None:
        selection, actor = self.document.selection, self.document.actor
        if selection is not self._softened:   # chosen elsewhere (Regions, undo, clear): that is the core
            self._core, self._softened = selection, selection
        if selection is None or actor is None:
            self.count.setText("nothing selected")
        else:
            soft = "" if selection.is_hard else " (soft)"
            self.count.setText(f"{len(selection)} of {actor.n_vertices} vertices selected{soft}")

    def _on_tab_changed(self, index: int) -> None:
        tool = {0: "vertex", 1: "navigate", 2: "navigate", 3: "vertex", 4: "navigate", 5: "brush"}[index]
        if index == 5 and self.rubber.isChecked():
            tool = "rubber"
        self.tool_requested.emit(tool)
        self.box_widget_requested.emit(self.box_bounds() if index == 1 else None)
        self.brush_circle_requested.emit(self.brush_radius.value() if tool == "brush" else None)

    def activate(self) -> None:
        """Re-emit the current tab's tool (when the panel gets focus back)."""
        self._on_tab_changed(self.tabs.currentIndex())

    # viewport -> selection --------------------------------------------------------------------
    def on_vertex_picked(self, vertex: int, mode: str) -> None:
        if self.tabs.currentIndex() == 3:  # the colour tab picks a colour, not a vertex
            return
        self._apply(lambda a, s: combine(s, fc.select_vertices(a, [vertex]), mode))

    def on_point_picked(self, vertex: int, point, mode: str) -> None:
        radius = self.brush_radius.value()
        falloff = self.brush_falloff.currentText()
        geodesic = self.brush_geodesic.isChecked()
        center = vertex if geodesic else np.asarray(point)
        self._apply(lambda a, s: combine(s, fc.select_sphere(a, center, radius, geodesic, falloff), mode))

    def on_rectangle(self, vertices, mode: str) -> None:
        self._apply(lambda a, s: combine(s, fc.select_vertices(a, np.asarray(vertices, dtype=np.int64)), mode))

    def on_anchor_picked(self, vertex: int, point) -> None:
        if self.pending_anchor is not None:
            field, self.pending_anchor = self.pending_anchor, None
            field.set_vertex(vertex)
            self.tool_requested.emit("navigate")
        elif self.sample.isChecked():
            actor = self.document.actor
            hsv = fc.selection.rgb_to_hsv(actor.colors[[vertex]])[0]
            with signals_blocked(self.sample):
                self.sample.setChecked(False)
            self.hue.setValue(float(hsv[0]))
            self.tool_requested.emit("vertex")

    def on_box_widget_changed(self, bounds) -> None:
        with signals_blocked(*self.box_spins):
            for spin, value in zip(self.box_spins, bounds):
                spin.setValue(float(value))
        self._select_box()

    # selections -------------------------------------------------------------------------------
    def _apply(self, make, need_selection: bool = False) -> None:
        actor = self.document.actor
        if actor is None:
            return
        if need_selection and self._core is None:
            self.error.emit("select something first")
            return
        try:
            self._give(make(actor, self._core))
        except fc.FaceError as exc:
            self.error.emit(str(exc))

    def _select_vertices(self) -> None:
        spec = self.vertex_spec.text()
        self._apply(lambda a, s: fc.select_vertices(a, spec))

    def box_bounds(self) -> list[float]:
        return [s.value() for s in self.box_spins]

    def _on_box_spins(self) -> None:
        if self._box_pending():
            return
        self.box_widget_moved.emit(self.box_bounds())
        self._select_box()

    def _box_pending(self) -> bool:
        """Whether a pair of thresholds is crossed (from above to): then the tab says so and the
        box waits for the other end (the selection and the box widget stay as they were)."""
        bounds = self.box_bounds()
        crossed = [axis for k, axis in enumerate("XYZ") if bounds[2 * k] > bounds[2 * k + 1]]
        unit = self.box_spins[0].suffix().strip()
        self.box_note.setText("; ".join(f"{axis} from {bounds[2 * k]:g} is above to {bounds[2 * k + 1]:g} {unit}"
                                        for k, axis in enumerate("XYZ") if axis in crossed)
                              + (": the box selects once each from is at most its to" if crossed else ""))
        return bool(crossed)

    def _select_box(self) -> None:
        if self._box_pending():
            return
        bounds = self.box_bounds()
        self._apply(lambda a, s: fc.select_box(a, *bounds))

    def _select_circle(self) -> None:
        if not self.circle_a.text() or not self.circle_b.text():
            return
        reference = [(0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 0, -1)][self.reference.currentIndex()]
        percent = (self.percent_lo.value() / 100.0, self.percent_hi.value() / 100.0)
        angle = (self.angle_lo.value(), self.angle_hi.value())

        def make(actor, selection):
            return fc.select_circle(actor, self.circle_a.value(actor), self.circle_b.value(actor),
                                    percent, angle, reference)
        self._apply(make)

    def _select_hue(self) -> None:
        hue, tolerance, saturation = self.hue.value(), self.tolerance.value(), self.min_saturation.value()
        self._apply(lambda a, s: fc.select_hue(a, hue, tolerance, saturation=(saturation, 1.0)))

    def _choose_colour(self) -> None:
        colour = QtWidgets.QColorDialog.getColor(QtGui.QColor.fromHsvF(self.hue.value() / 360.0, 0.7, 0.8), self,
                                                 "Select by colour")
        if colour.isValid():
            self.hue.setValue(max(colour.hsvHueF(), 0.0) * 360.0)

    def _request_anchor(self, field) -> None:
        self.pending_anchor = field
        self.tool_requested.emit("anchor" if field is not None else "navigate")

    def _set_operation(self, op: str) -> None:
        def region(actor, selection, name):
            if name == "Selection":
                if selection is None:
                    raise fc.FaceError("the selection is empty")
                return selection
            return fc.select_region(actor, name)

        a_name, b_name = self.set_a.currentText(), self.set_b.currentText()

        def make(actor, selection):
            a = region(actor, selection, a_name)
            if op == "complement":
                return ~a
            return a.combine(region(actor, selection, b_name), op)
        self._apply(make)
