"""The morph workspace: two actors, a prepared ``fc.Morph``, the morph slider, the strip of
inbetweens, composition by parts, the grid comparison and the correspondence-error map."""
from __future__ import annotations

import numpy as np
from PySide6 import QtCore, QtWidgets

import facecore as fc
from facecore.interpolation.bands import checked_levels
from facecore.interpolation.grid import half_and_half
from facecore.units import length_unit

from .. import workers
from ..progress import ProgressRelay, close_progress, open_progress, show_fraction
from ..widgets import QtAnchorField, refill_combo, set_tooltips, signals_blocked

STRIP = (0.0, 0.2, 0.4, 0.5, 0.6, 0.8, 0.9, 1.0)
BORDERS = ("brows", "eyes", "mid-nose", "nose tip", "mouth", "chin")



def _dense_summary(morph, figures: dict) -> str:
    """The status line of a prepared dense morph: how much of A's face B covers (the share of
    A's face where B has one: A's teeth, eyeballs and the back of a head B lacks do not count
    against it), of its skin, and how far the fit lies from B."""
    c = morph.correspondence
    if c.identity:
        return "same mesh: vertex by vertex"
    face, skin = figures.get("face_covered"), figures.get("skin_covered")
    covered = (f"the face {100 * face:.0f} % covered (the skin {100 * skin:.0f} %)" if face is not None
               else f"the skin {100 * skin:.0f} % covered")
    gap = c.distance[c.covered].mean() if c.covered.any() else 0.0
    return (f"dense: {morph.mesh.n_vertices:,} vertices, {covered}, mean distance to {morph.other.name} "
            f"{gap:.2f} {length_unit(morph.other)}")


class QtMorphPanel(QtWidgets.QWidget):
    """Choose A and B, prepare the morph off the GUI thread, slide between them."""

    show_actor = QtCore.Signal(object)          # an fc.Actor for the viewport (None: the document's)
    show_error_map = QtCore.Signal(object)      # a Region of error weights, or None
    show_strip = QtCore.Signal(object)          # a list of actors, or None
    status_message = QtCore.Signal(str)         # what a long operation is doing, for the status bar
    show_bands = QtCore.Signal(object)          # (6,) border heights to draw as draggable planes, or None
    show_overlay = QtCore.Signal(object)        # an actor drawn as lines over the face, or None
    error = QtCore.Signal(str)
    prepared = QtCore.Signal()

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.setObjectName("morphPanel")
        self.document = document
        self.morph: fc.Morph | None = None
        self.error_scale: float | None = None   # the error map's largest value (its legend's top)
        self.error_title = "error"               # and what it measures, in what unit
        self._grid_views_of, self._grid_views_cache = None, None
        self.job = None
        self.progress: QtWidgets.QProgressDialog | None = None
        self._progress = ProgressRelay(self)
        self._progress.advanced.connect(self._on_progress)
        self.a_combo, self.b_combo = QtWidgets.QComboBox(), QtWidgets.QComboBox()
        self.a_combo.setObjectName("morphA")
        self.b_combo.setObjectName("morphB")
        self.planes = QtWidgets.QSpinBox()
        self.planes.setRange(14, 600)
        self.planes.setValue(64)
        self.points = QtWidgets.QSpinBox()
        self.points.setRange(8, 600)
        self.points.setValue(96)
        self.spacing = QtWidgets.QComboBox()
        self.spacing.addItems(["normalized", "paper", "spanning"])
        self.spacing.setToolTip("normalized: each profile in equal steps of its own length; paper: the design's "
                                "steps of the longest profile; spanning: holes counted, columns straight past the eyes")
        self.method = QtWidgets.QComboBox()
        self.method.addItems(["dense", "grid", "nricp"])
        self.method.setToolTip("dense: every vertex of A registered onto B, the inbetween in A's full mesh "
                               "(the default); grid: the design's profiles and grids (the settings below); "
                               "nricp: A's grid fitted onto B")
        self.band_actor = QtWidgets.QComboBox()
        self.band_actor.addItems(["A", "B"])
        self.band_check = QtWidgets.QCheckBox("Show the band borders (drag them on the face)")
        self.band_check.setObjectName("bandCheck")
        self.band_spins = []
        for name in BORDERS:
            spin = QtWidgets.QDoubleSpinBox()
            spin.setRange(-10000.0, 10000.0)
            spin.setDecimals(2)
            spin.setKeyboardTracking(False)
            spin.setToolTip(f"height of the {name} border")
            self.band_spins.append(spin)
        self.band_reset = QtWidgets.QPushButton("From landmarks")
        self.start_a, self.start_b = QtAnchorField("Start on A:"), QtAnchorField("Start on B:")
        for field in (self.start_a, self.start_b):
            field.button.hide()   # typed: the viewport shows the inbetween here, not A or B
            field.edit.setPlaceholderText("vertex, landmark or x,y,z (default: behind the actor's right)")
        self.levels: dict[str, np.ndarray] = {}    # actor name -> (6,) borders the designer set
        self.prepare_button = QtWidgets.QPushButton("Prepare morph")
        self.prepare_button.setObjectName("prepareMorph")
        self.status = QtWidgets.QLabel("not prepared")
        self.status.setWordWrap(True)

        self.slider = QtWidgets.QSlider(QtCore.Qt.Horizontal)
        self.slider.setObjectName("morphSlider")
        self.slider.setRange(-50, 150)
        self.slider.setValue(50)
        self.slider.setTickInterval(10)
        self.slider.setTickPosition(QtWidgets.QSlider.TicksBelow)
        self.percent = QtWidgets.QSpinBox()
        self.percent.setRange(-50, 150)
        self.percent.setSuffix(" %")
        self.percent.setValue(50)
        self.warning = QtWidgets.QLabel("")
        self.warning.setStyleSheet("color: #e69138")
        self.strip_check = QtWidgets.QCheckBox("Strip view (0 … 100 %)")
        self.strip_check.setObjectName("stripView")
        self.grid_check = QtWidgets.QCheckBox("Compare A with its grid (left original, right grid)")
        self.lines_check = QtWidgets.QCheckBox("Grid lines over A")
        self.error_check = QtWidgets.QCheckBox("Correspondence-error colours")
        self.add_button = QtWidgets.QPushButton("Add inbetween as actor")
        self.add_button.setObjectName("addInbetween")

        self.parts = QtWidgets.QTableWidget(0, 3)
        self.parts.setObjectName("morphParts")
        self.parts.setHorizontalHeaderLabels(["part", "own %", "or from"])
        self.parts.setToolTip("Give a part its own percentage between A and B, or take it whole from any actor "
                              "of the project (nose from B, mouth from C); sources take precedence")
        self.parts.horizontalHeader().setStretchLastSection(True)
        self.parts.verticalHeader().setVisible(False)
        self.parts.setMinimumHeight(150)
        self.feather = QtWidgets.QDoubleSpinBox()
        self.feather.setRange(0.0, 20.0)
        self.feather.setValue(2.0)
        self.feather.setSuffix(" cells")
        self.compose_button = QtWidgets.QPushButton("Compose as new actor")
        set_tooltips(self, {
            "a_combo": "Actor A: the face at 0 %", "b_combo": "Actor B: the face at 100 %",
            "planes": "How many cutting planes (profiles) each grid has",
            "points": "How many points each profile is resampled to",
            "band_actor": "Whose band borders the spin boxes below show and set",
            "band_check": "Show the 6 band borders as planes on the face, to drag up and down",
            "band_reset": "Place the band borders from the actor's landmarks again",
            "prepare_button": "Build the grids of A and B and their correspondence (in the background)",
            "slider": "The inbetween shown: 0 % is A, 100 % is B; beyond them a caricature",
            "percent": "The inbetween shown, typed: 0 % is A, 100 % is B",
            "strip_check": "Show the inbetweens from 0 to 100 % side by side below the view",
            "grid_check": "The design's check: A's original on the left half, its grid on the right",
            "lines_check": "Draw A's grid as lines over A",
            "error_check": "Colour the face by how far A's fit lies from B's surface, in mm (the grids: how much "
                           "the correspondence stretches the surface), with a legend",
            "add_button": "Add the inbetween shown as a new actor of the project (undoable)",
            "feather": "How softly the composed parts blend into each other, in bands",
            "compose_button": "Make a new actor from parts, each at its own percentage or from another actor",
            "parts": "Each band or region of the face: its percentage, or an actor to take it whole from",
        })
        self.compose_button.setObjectName("composeActor")

        form = QtWidgets.QFormLayout()
        form.addRow("Actor A:", self.a_combo)
        form.addRow("Actor B:", self.b_combo)
        form.addRow("Method:", self.method)
        form.addRow("Planes:", self.planes)
        form.addRow("Points per profile:", self.points)
        form.addRow("Spacing:", self.spacing)
        setup = QtWidgets.QGroupBox("Set-up")
        setup_layout = QtWidgets.QVBoxLayout(setup)
        setup_layout.addLayout(form)
        bands = QtWidgets.QGridLayout()
        bands.addWidget(QtWidgets.QLabel("Bands of:"), 0, 0)
        bands.addWidget(self.band_actor, 0, 1)
        bands.addWidget(self.band_reset, 0, 2)
        for k, (name, spin) in enumerate(zip(BORDERS, self.band_spins)):
            bands.addWidget(QtWidgets.QLabel(f"{name}:"), 1 + k // 2, 2 * (k % 2))   # two borders a row
            bands.addWidget(spin, 1 + k // 2, 2 * (k % 2) + 1)
        setup_layout.addWidget(self.start_a)
        setup_layout.addWidget(self.start_b)
        setup_layout.addWidget(self.band_check)
        setup_layout.addLayout(bands)
        setup_layout.addWidget(self.prepare_button)
        setup_layout.addWidget(self.status)
        slide = QtWidgets.QGroupBox("Morph")
        slide_layout = QtWidgets.QVBoxLayout(slide)
        row = QtWidgets.QHBoxLayout()
        row.addWidget(QtWidgets.QLabel("A"))
        row.addWidget(self.slider, 1)
        row.addWidget(QtWidgets.QLabel("B"))
        row.addWidget(self.percent)
        slide_layout.addLayout(row)
        slide_layout.addWidget(self.warning)
        for widget in (self.strip_check, self.grid_check, self.lines_check, self.error_check, self.add_button):
            slide_layout.addWidget(widget)
        compose = QtWidgets.QGroupBox("Composition by parts")
        compose_layout = QtWidgets.QVBoxLayout(compose)
        compose_layout.addWidget(QtWidgets.QLabel("A part's own percentage overrides the slider there:"))
        compose_layout.addWidget(self.parts)
        feather_row = QtWidgets.QFormLayout()
        feather_row.addRow("Feather:", self.feather)
        compose_layout.addLayout(feather_row)
        compose_layout.addWidget(self.compose_button)
        layout = QtWidgets.QVBoxLayout(self)
        for box in (setup, slide, compose):
            layout.addWidget(box)
        layout.addStretch(1)
        self._set_ready(False)
        self._show_method_options(self.method.currentText())

        self.method.currentTextChanged.connect(self._show_method_options)
        self.prepare_button.clicked.connect(self.prepare)
        self.slider.valueChanged.connect(self._on_slider)
        self.percent.valueChanged.connect(self.slider.setValue)
        self.strip_check.toggled.connect(self._update_strip)
        self.grid_check.toggled.connect(self.update_view)
        self.lines_check.toggled.connect(self.update_view)
        self.band_check.toggled.connect(self.update_view)
        self.band_actor.currentIndexChanged.connect(lambda i: self._load_band_spins())
        self.a_combo.currentTextChanged.connect(lambda name: self._load_band_spins())
        self.b_combo.currentTextChanged.connect(lambda name: self._load_band_spins())
        self.band_reset.clicked.connect(self._reset_bands)
        for k, spin in enumerate(self.band_spins):
            spin.valueChanged.connect(lambda value, k=k: self._on_band_spin(k, value))
        self.error_check.toggled.connect(self.update_view)
        self.add_button.clicked.connect(self.add_inbetween)
        self.compose_button.clicked.connect(self.compose)
        document.actors_changed.connect(self.refresh)
        document.project_changed.connect(self._on_project_changed)
        self.refresh()

    # actors --------------------------------------------------------------------------------
    def refresh(self) -> None:
        names = list(self.document.project.actors)
        refill_combo(self.a_combo, names, 0)
        refill_combo(self.b_combo, names, 1)
        self._load_band_spins()

    def _show_method_options(self, method: str) -> None:
        """The grids' options (planes, points, spacing, start points, band borders) enabled only
        for the methods that build grids: the dense morph takes none of them."""
        grids = method != "dense"
        for widget in (self.planes, self.points, self.spacing, self.start_a, self.start_b, self.band_check,
                       self.band_actor, self.band_reset, *self.band_spins):
            widget.setEnabled(grids)
        if not grids and self.band_check.isChecked():
            self.band_check.setChecked(False)   # the borders' planes leave the face

    def _set_ready(self, ready: bool) -> None:
        for widget in (self.slider, self.percent, self.strip_check, self.grid_check, self.lines_check, self.error_check,
                       self.add_button, self.parts, self.feather, self.compose_button):
            widget.setEnabled(ready)

    @property
    def t(self) -> float:
        return self.slider.value() / 100.0

    # preparing (off the GUI thread) ---------------------------------------------------------
    def prepare(self, wait: bool = False) -> None:
        actors = self.document.project.actors
        a, b = actors.get(self.a_combo.currentText()), actors.get(self.b_combo.currentText())
        if a is None or b is None:
            self.error.emit("choose two actors of the project")
            return
        try:
            starts = [field.value(actor) if field.text() else None
                      for field, actor in ((self.start_a, a), (self.start_b, b))]
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return
        method = self.method.currentText()
        if method == "dense":   # the registration says how far it is (the grids, in a process, cannot)
            options = {"progress": self._progress.advanced.emit}
            # a morph of a onto b prepared already (by Turn into, or saved in the project) is reused
            reuse = self.document.reusable_morph(a, b)
            self._run_preparation(a, b, True, lambda *args, cancel: workers.prepare_morph(*args, cancel, reuse),
                                  (a, b, options), wait)
            return
        else:
            options = dict(planes=self.planes.value(), m=self.points.value(), spacing=self.spacing.currentText(),
                           method=method, levels_a=self.levels.get(a.name), levels_b=self.levels.get(b.name),
                           start_a=starts[0], start_b=starts[1])
        self._run_preparation(a, b, method == "dense", workers.prepare_morph, (a, b, options), wait)

    def restore(self, record: dict, wait: bool = False) -> None:
        """Show a saved morph set-up (``Morph.record()``: actors, grid options, band borders,
        start points) in the fields and prepare its morph (``Morph.from_record``)."""
        project = self.document.project
        try:
            a, b = project.actors[record["a"]], project.actors[record["b"]]
        except (KeyError, TypeError):
            self.error.emit(f"the project's morph set-up names actors it does not have: {record!r}")
            return
        self.a_combo.setCurrentText(a.name)
        self.b_combo.setCurrentText(b.name)
        self.planes.setValue(int(record.get("planes", self.planes.value())))
        self.points.setValue(int(record.get("m", self.points.value())))
        self.spacing.setCurrentText(record.get("spacing", self.spacing.currentText()))
        self.method.setCurrentText(record.get("method", self.method.currentText()))
        for name, key in ((a.name, "levels_a"), (b.name, "levels_b")):
            if key in record:
                self.levels[name] = np.asarray(record[key], dtype=float)
        for field, key in ((self.start_a, "start_a"), (self.start_b, "start_b")):
            if key in record:   # repr: the exact floats, so Prepare again gives the same morph
                field.setText(",".join(repr(float(x)) for x in record[key]))
        self._load_band_spins()
        dense = record.get("method", "grid") == "dense"
        self._run_preparation(a, b, dense, workers.restore_morph, (a, b, record), wait)

    def _run_preparation(self, a: fc.Actor, b: fc.Actor, dense: bool, function, args: tuple, wait: bool) -> None:
        """Run ``function(*args)`` (of ``app.workers``) in the background under a cancellable
        progress dialog: a dense morph in a thread, a grid morph in the worker process."""
        self._open_progress(f"Preparing the morph of {a.name} and {b.name}…")
        self.status.setText("preparing…")
        self.prepare_button.setEnabled(False)
        jobs = self.document.jobs
        if dense:   # a thread is enough: the registration's numpy and sparse solves release the interpreter
            self.job = jobs.start(lambda cancelled: function(*args, cancel=cancelled),
                                  self._prepared, self._failed, self._close_progress)
        else:   # the grids hold the interpreter for seconds in C, which froze the window from a thread
            self.job = jobs.start_in_process(function, args, self._prepared, self._failed, self._close_progress)
        if wait:
            self.job.wait_delivered()

    def _open_progress(self, label: str, on_cancel=None) -> None:
        """The cancellable progress dialog of a long job, shown at once (``app.progress``); its
        Cancel calls ``on_cancel`` (default ``_cancel``, a preparation's)."""
        self.status_message.emit(label)
        self.progress = open_progress(self, label, on_cancel or self._cancel)

    def _on_project_changed(self) -> None:
        """Another project: its morph set-up, if it saved one, comes back; else nothing is prepared."""
        if self.job is not None:
            self.job.cancel()
        self.morph = None
        self.levels = {}
        self._set_ready(False)
        self.status.setText("not prepared")
        self.show_strip.emit(None)
        record = self.document.morph_record
        if record is not None:
            self.restore(record)

    def _on_progress(self, fraction: float) -> None:
        """The dialog's bar from busy to a percentage once the registration reports one."""
        show_fraction(self.progress, fraction)

    def _cancel(self) -> None:
        """The progress dialog's Cancel: the morph stops at its next check (well within a second)."""
        if self.job is not None:
            self.job.cancel()
        self.status.setText("cancelled")
        self.prepare_button.setEnabled(True)

    def _close_progress(self) -> None:
        close_progress(self.progress)
        self.progress = None

    def _prepared(self, result) -> None:
        morph, figures = result
        self._close_progress()
        self.prepare_button.setEnabled(True)
        self.morph = morph
        self.document.remember_morph(morph)
        self.document.set_morph_record(morph.record(), f"Prepare the morph of {morph.actor_a.name} and "
                                                       f"{morph.actor_b.name}")
        grid_error = self.grid_error = figures.get("grid")
        if grid_error is None:
            self.status.setText(_dense_summary(morph, figures))
        else:
            n, m = morph.shape
            self.status.setText(f"{n} × {m} grid; grid error of A: mean {grid_error['face_to_grid_mean']:.2f}, "
                                f"Hausdorff {grid_error['hausdorff']:.2f} (mesh units)")
        self.status_message.emit(f"Morph of {morph.actor_a.name} and {morph.actor_b.name} prepared")
        self.parts.setRowCount(0)
        for name in morph.parts:
            row = self.parts.rowCount()
            self.parts.insertRow(row)
            item = QtWidgets.QTableWidgetItem(name)
            item.setFlags(item.flags() & ~QtCore.Qt.ItemIsEditable)
            self.parts.setItem(row, 0, item)
            self.parts.setItem(row, 1, QtWidgets.QTableWidgetItem(""))
            source = QtWidgets.QComboBox()
            source.setToolTip(f"Take the {name} whole from another actor (— uses its percentage)")
            source.addItems(["—"] + [n for n in self.document.project.actors if n != morph.actor_a.name])
            self.parts.setCellWidget(row, 2, source)
        self._set_ready(True)
        is_grid = isinstance(morph, fc.GridMorph)
        for widget in (self.grid_check, self.lines_check):   # only grids have these views
            widget.setEnabled(is_grid)
            if not is_grid:
                with signals_blocked(widget):
                    widget.setChecked(False)
        self.prepared.emit()
        self.update_view()
        self._update_strip()

    def _failed(self, message: str) -> None:
        self._close_progress()
        self.prepare_button.setEnabled(True)
        self.status.setText("failed")
        self.error.emit(message)

    # sliding -------------------------------------------------------------------------------
    def _on_slider(self, value: int) -> None:
        with signals_blocked(self.percent):
            self.percent.setValue(value)
        self.warning.setText("caricature: beyond the two actors" if not 0 <= value <= 100 else "")
        self.update_view()

    def inbetween(self) -> fc.Actor:
        return self.morph.at(self.t)

    def part_weights(self) -> dict:
        """{part: t} of the parts given their own percentage."""
        weights = {}
        for row in range(self.parts.rowCount()):
            text = self.parts.item(row, 1).text().strip().rstrip("%").strip()
            if text:
                try:
                    weights[self.parts.item(row, 0).text()] = float(text) / 100.0
                except ValueError:
                    raise fc.FaceError(f"part {self.parts.item(row, 0).text()!r}: {text!r} is not a percentage") from None
        return weights

    # band borders ----------------------------------------------------------------------------
    def band_target(self) -> fc.Actor | None:
        combo = self.a_combo if self.band_actor.currentIndex() == 0 else self.b_combo
        return self.document.project.actors.get(combo.currentText())

    def band_levels(self) -> np.ndarray | None:
        actor = self.band_target()
        if actor is None:
            return None
        if actor.name not in self.levels:
            try:
                return fc.band_levels(actor)
            except fc.FaceError:
                return None
        return self.levels[actor.name]

    def _load_band_spins(self) -> None:
        levels = self.band_levels()
        for k, spin in enumerate(self.band_spins):
            with signals_blocked(spin):
                spin.setValue(float(levels[k]) if levels is not None else 0.0)
        if self.band_check.isChecked():
            self.update_view()

    def _reset_bands(self) -> None:
        actor = self.band_target()
        if actor is not None:
            self.levels.pop(actor.name, None)
            self._load_band_spins()
            self.show_bands.emit(self.band_levels() if self.band_check.isChecked() else None)

    def set_band(self, k: int, height: float) -> None:
        """Move border k of the edited actor's bands (a drag on the face or the spin box); the
        borders keep their order. The next Prepare uses them."""
        actor, levels = self.band_target(), self.band_levels()
        if actor is None or levels is None:
            return
        if abs(height - levels[k]) < 1e-9:
            return   # the widget reports where it already is
        levels = levels.copy()
        levels[k] = height
        try:
            checked_levels(levels, "the band borders")
        except fc.FaceError:
            self.error.emit(f"the {BORDERS[k]} border must stay between its neighbours")
            self._load_band_spins()
            return
        self.levels[actor.name] = levels
        with signals_blocked(self.band_spins[k]):
            self.band_spins[k].setValue(height)
        self.status.setText("band borders changed: prepare the morph again")

    def _on_band_spin(self, k: int, value: float) -> None:
        self.set_band(k, value)
        if self.band_check.isChecked():
            self.show_bands.emit(self.band_levels())

    def on_band_moved(self, k: int, height: float) -> None:
        self.set_band(k, height)

    def _grid_views(self) -> tuple[fc.Actor, fc.Actor]:
        """A's grid as a surface and the half original / half grid comparison, made once per
        morph (they do not change with the slider)."""
        if self._grid_views_of is not self.morph:
            grid = self.morph.grid_a.to_actor(name="grid")
            self._grid_views_cache = (grid, half_and_half(self.morph.actor_a, grid))
            self._grid_views_of = self.morph
        return self._grid_views_cache

    def update_view(self) -> None:
        """Ask the viewport for what the check boxes choose: the band borders, the grid lines, the
        grid comparison or the inbetween at the slider (the main window calls it when the morph
        workspace is shown again)."""
        if self.band_check.isChecked():
            actor = self.band_target()
            if actor is not None:
                self.show_overlay.emit(None)
                self.show_actor.emit(actor)
                self.show_error_map.emit(None)
                self.show_bands.emit(self.band_levels())
                return
        self.show_bands.emit(None)
        if self.morph is None:
            return
        try:
            if self.lines_check.isChecked():   # the face first: a new mesh clears the overlays
                self.show_actor.emit(self.morph.actor_a)
                self.show_overlay.emit(self._grid_views()[0])
                self.show_error_map.emit(None)
                return
            self.show_overlay.emit(None)
            if self.grid_check.isChecked():
                self.show_actor.emit(self._grid_views()[1])
                self.show_error_map.emit(None)
                return
            actor = self.inbetween()
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return
        self.show_actor.emit(actor)
        if self.error_check.isChecked():
            err = np.zeros(actor.n_vertices)
            values, self.error_title = self.error_values()
            self.error_scale = float(values.max()) if values.size else 0.0   # the legend's top
            err[: len(values)] = values / max(self.error_scale, 1e-12)
            self.show_error_map.emit(fc.Region.from_weights(err))
        else:
            self.show_error_map.emit(None)

    def error_values(self) -> tuple[np.ndarray, str]:
        """What the error colours show, (values (V,) or (n*m,), the legend's title): for the
        dense morph how far each vertex's fit lies from the other face's surface, in that face's
        unit (mm for faces in the frame; 0 where it has no counterpart); for the grids how much
        the correspondence stretches the surface (|log| of the edges' length ratio, no unit)."""
        morph = self.morph
        if isinstance(morph, fc.GridMorph):
            return morph.correspondence_error(), "stretch"
        c = morph.correspondence
        return np.where(c.covered, c.distance, 0.0), f"error ({length_unit(morph.other)})"

    def _update_strip(self) -> None:
        if self.morph is None or not self.strip_check.isChecked():
            self.show_strip.emit(None)
            return
        self.show_strip.emit([self.morph.at(t) for t in STRIP])

    # results -------------------------------------------------------------------------------
    def add_inbetween(self) -> str | None:
        if self.morph is None:
            return None
        a, b = self.morph.actor_a.name, self.morph.actor_b.name
        return self.document.add_actor(self.morph.at(self.t, name=f"{a}-{b} {round(100 * self.t)}%"))

    def part_sources(self) -> dict:
        """{part: source actor} of the parts taken whole from another actor."""
        actors = self.document.project.actors
        sources = {}
        for row in range(self.parts.rowCount()):
            combo = self.parts.cellWidget(row, 2)
            if combo is not None and combo.currentText() in actors:
                sources[self.parts.item(row, 0).text()] = actors[combo.currentText()]
        return sources

    def compose(self, wait: bool = False) -> str | None:
        """A new actor: parts taken from other actors (``fc.compose`` onto A, off the GUI
        thread), or else parts at their own percentage of this morph."""
        if self.morph is None:
            return None
        base, name = self.morph.actor_a, f"{self.morph.actor_a.name} composed"
        try:
            sources = self.part_sources()
            if sources:
                feather, planes, m = self.feather.value(), self.planes.value(), self.points.value()
                result = {}

                def finished():
                    self._close_progress()
                    self.compose_button.setEnabled(True)

                def done(actor):
                    finished()
                    result["name"] = self.document.add_actor(actor.replace(name=name))
                    self.status_message.emit(f"{result['name']} composed")

                def failed(message):
                    finished()
                    self.error.emit(message)

                if isinstance(self.morph, fc.GridMorph):
                    def work(cancelled):
                        return fc.compose_grid(base, sources, feather=feather, planes=planes, m=m, cancel=cancelled)
                else:
                    report = self._progress.advanced.emit
                    # a source A was already registered onto (this morph's B, a Turn into's
                    # partner, the project's saved morph) is not registered again
                    distinct = {id(source): source for source in sources.values()}.values()
                    finders = [self.document.reusable_morph(base, source) for source in distinct]

                    def work(cancelled):
                        morphs = [m for m in (find() for find in finders) if m is not None]
                        return fc.compose(base, sources, feather=feather, morphs=morphs, cancel=cancelled,
                                          progress=report)
                # each other source is registered onto A (a minute for a scan onto ICT): a dialog
                # that says so, with Cancel, and no second composition started meanwhile
                parts = ", ".join(f"{part} of {source.name}" for part, source in sources.items())
                self._open_progress(f"Composing {name}: {parts}…", lambda: self.job is not None and self.job.cancel())
                self.compose_button.setEnabled(False)
                job = self.job = self.document.jobs.start(work, done, failed, finished)
                if wait:
                    job.wait_delivered()
                return result.get("name")
            weights = self.part_weights()
            if not weights:
                raise fc.FaceError("give at least one part its own percentage or a source actor")
            actor = self.morph.at(self.t, weights=weights, feather=self.feather.value(), name=name)
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return None
        return self.document.add_actor(actor)
