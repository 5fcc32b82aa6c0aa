"""The animation workspace: facial-parameter sliders with the actor's basic parameters and rig
check, the expression library, and the script panel (timeline, curves, playback, speech,
inbetween actors, export). The panels call facecore; the document holds what is saved."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc

from ..background import run_in_background
from ..timeline import QtCurveView, QtTimeline
from ..widgets import refill_combo, signals_blocked

SLIDER_STEPS = 200


class QtParametersPanel(QtWidgets.QWidget):
    """One slider per AMA procedure (range from ``fc.AMA_PROCEDURES``), the basic parameters,
    and the rig checker."""

    values_changed = QtCore.Signal(dict)
    define_requested = QtCore.Signal(str)        # a missing rig region or landmark to define
    error = QtCore.Signal(str)

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.setObjectName("parametersPanel")
        self.document = document
        self.sliders: dict[str, QtWidgets.QSlider] = {}
        self.spins: dict[str, QtWidgets.QDoubleSpinBox] = {}
        grid = QtWidgets.QGridLayout()
        grid.setColumnStretch(1, 1)
        for row, (name, (lo, hi)) in enumerate(fc.AMA_PROCEDURES.items()):
            label = QtWidgets.QLabel(name.replace("_", " ").lower())
            slider = QtWidgets.QSlider(QtCore.Qt.Horizontal)
            slider.setObjectName(f"param_{name}")
            slider.setRange(int(lo * SLIDER_STEPS), int(hi * SLIDER_STEPS))
            spin = QtWidgets.QDoubleSpinBox()
            spin.setRange(lo, hi)
            spin.setSingleStep(0.05)
            spin.setDecimals(2)
            spin.setKeyboardTracking(False)
            grid.addWidget(label, row, 0)
            grid.addWidget(slider, row, 1)
            grid.addWidget(spin, row, 2)
            self.sliders[name], self.spins[name] = slider, spin
            slider.valueChanged.connect(lambda v, n=name: self._on_slider(n, v))
            spin.valueChanged.connect(lambda v, n=name: self._on_spin(n, v))
        sliders = QtWidgets.QWidget()
        sliders.setLayout(grid)
        reset = QtWidgets.QPushButton("Reset all to rest")
        reset.clicked.connect(lambda: self.set_values({}))
        self.basic: dict[str, QtWidgets.QDoubleSpinBox] = {}
        basic_form = QtWidgets.QFormLayout()
        for name, (unit, what) in fc.BASIC_PARAMETERS.items():
            spin = QtWidgets.QDoubleSpinBox()
            spin.setObjectName(f"basic_{name}")
            spin.setRange(0.0, 1000.0)
            spin.setDecimals(2)
            spin.setSuffix(f" {'°' if unit == 'degrees' else unit}")
            spin.setKeyboardTracking(False)
            spin.setToolTip(what)
            spin.valueChanged.connect(lambda v, n=name: self._on_basic(n, v))
            basic_form.addRow(f"{name}:", spin)
            self.basic[name] = spin
        basic_box = QtWidgets.QGroupBox("Basic parameters of the actor")
        basic_box.setLayout(basic_form)
        self.rig_list = QtWidgets.QListWidget()
        self.rig_list.setObjectName("rigChecker")
        self.rig_list.setMinimumHeight(90)
        self.auto_rig_button = QtWidgets.QPushButton("Automatic rig")
        self.define_button = QtWidgets.QPushButton("Define with the selection tools")
        rig_box = QtWidgets.QGroupBox("Rig check")
        rig_layout = QtWidgets.QVBoxLayout(rig_box)
        rig_layout.addWidget(self.rig_list)
        buttons = QtWidgets.QHBoxLayout()
        buttons.addWidget(self.auto_rig_button)
        buttons.addWidget(self.define_button)
        rig_layout.addLayout(buttons)
        content = QtWidgets.QWidget()
        layout = QtWidgets.QVBoxLayout(content)
        layout.addWidget(sliders)
        layout.addWidget(reset)
        layout.addWidget(basic_box)
        layout.addWidget(rig_box)
        layout.addStretch(1)
        scroll = QtWidgets.QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setWidget(content)
        outer = QtWidgets.QVBoxLayout(self)
        outer.setContentsMargins(0, 0, 0, 0)
        outer.addWidget(scroll)
        self.auto_rig_button.clicked.connect(self._auto_rig)
        self.define_button.clicked.connect(self._define)
        document.current_changed.connect(lambda name: self.refresh_actor())
        document.actor_changed.connect(lambda name: name == document.current and self.refresh_actor())
        self.refresh_actor()

    def values(self) -> dict:
        return {n: s.value() for n, s in self.spins.items() if s.value() != 0}

    def set_values(self, values: dict, emit: bool = True) -> None:
        for name, spin in self.spins.items():
            with signals_blocked(spin, self.sliders[name]):
                x = float(values.get(name, 0.0))
                spin.setValue(x)
                self.sliders[name].setValue(int(round(x * SLIDER_STEPS)))
        if emit:
            self.values_changed.emit(self.values())

    def _on_slider(self, name: str, position: int) -> None:
        with signals_blocked(self.spins[name]):
            self.spins[name].setValue(position / SLIDER_STEPS)
        self.values_changed.emit(self.values())

    def _on_spin(self, name: str, value: float) -> None:
        with signals_blocked(self.sliders[name]):
            self.sliders[name].setValue(int(round(value * SLIDER_STEPS)))
        self.values_changed.emit(self.values())

    def _on_basic(self, name: str, value: float) -> None:
        try:
            self.document.set_basic_parameter(name, value)
        except fc.FaceError as exc:
            self.error.emit(str(exc))

    def refresh_actor(self) -> None:
        actor = self.document.actor
        self.rig_list.clear()
        if actor is None:
            return
        basics = fc.basic_parameters(actor)
        for name, spin in self.basic.items():
            with signals_blocked(spin):
                spin.setValue(basics.get(name, 0.0))
        problems = fc.validate_rig(actor)
        for line in problems or ["fully rigged"]:
            self.rig_list.addItem(line)

    def _auto_rig(self) -> None:
        try:
            self.document.auto_rig()
        except fc.FaceError as exc:
            self.error.emit(str(exc))

    def _define(self) -> None:
        item = self.rig_list.currentItem() or self.rig_list.item(0)
        text = item.text() if item else ""
        name = text.split("'")[1] if text.count("'") >= 2 else ""
        self.define_requested.emit(name)


class QtExpressionsPanel(QtWidgets.QWidget):
    """The library (default and the actor's own) with thumbnails: apply, blend, new from the
    sliders, rename, delete."""

    apply_requested = QtCore.Signal(dict)        # parameter values for the sliders
    error = QtCore.Signal(str)

    def __init__(self, document, parameters: QtParametersPanel, parent=None):
        super().__init__(parent)
        self.setObjectName("expressionsPanel")
        self.document = document
        self.parameters = parameters
        self.list = QtWidgets.QListWidget()
        self.list.setObjectName("expressionList")
        self.list.setIconSize(QtCore.QSize(56, 56))
        self.list.setViewMode(QtWidgets.QListView.IconMode)
        self.list.setResizeMode(QtWidgets.QListView.Adjust)
        self.list.setGridSize(QtCore.QSize(78, 82))
        self.list.setMovement(QtWidgets.QListView.Static)
        self.list.setMinimumHeight(180)
        self.apply_button = QtWidgets.QPushButton("Apply")
        self.new_button = QtWidgets.QPushButton("New from sliders…")
        self.rename_button = QtWidgets.QPushButton("Rename…")
        self.delete_button = QtWidgets.QPushButton("Delete")
        self.blend_with = QtWidgets.QComboBox()
        self.blend_weight = QtWidgets.QSlider(QtCore.Qt.Horizontal)
        self.blend_weight.setRange(0, 100)
        self.blend_weight.setValue(50)
        self.blend_button = QtWidgets.QPushButton("Blend")
        buttons = QtWidgets.QGridLayout()
        buttons.addWidget(self.apply_button, 0, 0)
        buttons.addWidget(self.new_button, 0, 1)
        buttons.addWidget(self.rename_button, 1, 0)
        buttons.addWidget(self.delete_button, 1, 1)
        blend = QtWidgets.QHBoxLayout()
        blend.addWidget(QtWidgets.QLabel("with"))
        blend.addWidget(self.blend_with, 1)
        blend.addWidget(self.blend_weight, 1)
        blend.addWidget(self.blend_button)
        layout = QtWidgets.QVBoxLayout(self)
        layout.addWidget(self.list, 1)
        layout.addLayout(buttons)
        layout.addLayout(blend)
        self._thumbs: dict[tuple, QtGui.QIcon] = {}
        self._renderer = self._renderer_actor = None   # one offscreen window for the thumbnails
        self._pending: list[str] = []
        self._timer = QtCore.QTimer(self)
        self._timer.setInterval(0)
        self._timer.timeout.connect(self._render_next_thumbnail)
        self.apply_button.clicked.connect(self.apply_selected)
        self.list.itemDoubleClicked.connect(lambda item: self.apply_selected())
        self.new_button.clicked.connect(self._new_dialog)
        self.rename_button.clicked.connect(self._rename_dialog)
        self.delete_button.clicked.connect(self._delete)
        self.blend_button.clicked.connect(self.blend_selected)
        document.current_changed.connect(lambda name: self.refresh())
        document.actor_changed.connect(lambda name: name == document.current and self.refresh())
        self.refresh()

    def library(self) -> dict:
        actor = self.document.actor
        return fc.expression_library(actor) if actor is not None else fc.expression_library()

    def refresh(self) -> None:
        library = self.library()
        current = self.selected_name()
        with signals_blocked(self.list, self.blend_with):
            self.list.clear()
            self.blend_with.clear()
            for name, expression in library.items():
                item = QtWidgets.QListWidgetItem(name)
                item.setToolTip(f"{expression.kind}: " + ", ".join(f"{k.lower()} {x:g}"
                                                                   for k, x in expression.parameters.items()))
                icon = self._thumbs.get(self._thumb_key(name, expression))
                if icon is not None:
                    item.setIcon(icon)
                self.list.addItem(item)
                self.blend_with.addItem(name)
            if current:
                found = self.list.findItems(current, QtCore.Qt.MatchExactly)
                if found:
                    self.list.setCurrentItem(found[0])
        self._pending = [n for n, e in library.items() if self._thumb_key(n, e) not in self._thumbs]
        if self._pending and self.document.actor is not None:
            self._timer.start()

    def _thumb_key(self, name, expression):
        actor = self.document.actor
        return (id(actor), name, tuple(sorted(expression.parameters.items())))

    def _render_next_thumbnail(self) -> None:
        """One thumbnail per event-loop turn, so the window stays responsive."""
        actor = self.document.actor
        if not self._pending or actor is None:
            self._timer.stop()
            return
        from facecore.rendering import FrameRenderer

        name = self._pending.pop(0)
        library = self.library()
        if name not in library:
            return
        expression = library[name]
        if self._renderer_actor is not actor:
            if self._renderer is not None:
                self._renderer.close()
            self._renderer = FrameRenderer(actor, (112, 112))
            self._renderer.focus(actor.points[actor.landmarks["nose_tip"]] if "nose_tip" in actor.landmarks
                                 else actor.points.mean(axis=0), 1.6)
            self._renderer_actor = actor
        image = self._renderer.frame(fc.apply_parameters(actor, expression.parameters, clamp=True))
        h, w, _ = image.shape
        qimage = QtGui.QImage(np.ascontiguousarray(image).data, w, h, 3 * w, QtGui.QImage.Format_RGB888).copy()
        icon = QtGui.QIcon(QtGui.QPixmap.fromImage(qimage))
        self._thumbs[self._thumb_key(name, expression)] = icon
        found = self.list.findItems(name, QtCore.Qt.MatchExactly)
        if found:
            found[0].setIcon(icon)

    def shutdown(self) -> None:
        """Stop rendering thumbnails and let go of the offscreen window (the main window closes)."""
        self._timer.stop()
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = self._renderer_actor = None

    def selected_name(self) -> str | None:
        item = self.list.currentItem()
        return item.text() if item else None

    def apply_selected(self) -> None:
        name = self.selected_name()
        if name:
            self.apply_requested.emit(dict(self.library()[name].parameters))

    def blend_selected(self) -> None:
        name, other = self.selected_name(), self.blend_with.currentText()
        if not name or not other:
            return
        library = self.library()
        w = self.blend_weight.value() / 100.0
        mixed = fc.animation.blend([(library[name], 1 - w), (library[other], w)])
        self.apply_requested.emit(dict(mixed.parameters))

    def create(self, name: str) -> None:
        try:
            self.document.save_expression(name, self.parameters.values())
        except fc.FaceError as exc:
            self.error.emit(str(exc))

    def _new_dialog(self) -> None:
        name, ok = QtWidgets.QInputDialog.getText(self, "New expression", "Name of the expression:")
        if ok and name.strip():
            self.create(name)

    def _rename_dialog(self) -> None:
        old = self.selected_name()
        if not old:
            return
        new, ok = QtWidgets.QInputDialog.getText(self, "Rename expression", "New name:", text=old)
        if ok:
            try:
                self.document.rename_expression(old, new)
            except fc.FaceError as exc:
                self.error.emit(str(exc))

    def _delete(self) -> None:
        name = self.selected_name()
        if name:
            try:
                self.document.delete_expression(name)
            except fc.FaceError as exc:
                self.error.emit(str(exc))


class QtScriptPanel(QtWidgets.QWidget):
    """The script level: timeline and curves, key properties, transport, speech, the partner
    actor for inbetweens, the plain-text view, export."""

    frame_ready = QtCore.Signal(object, object)   # (fc.Actor being played, (V, 3) points)
    status = QtCore.Signal(str)
    error = QtCore.Signal(str)

    def __init__(self, document, expressions: QtExpressionsPanel, parameters: QtParametersPanel, parent=None):
        super().__init__(parent)
        self.setObjectName("scriptPanel")
        self.document = document
        self.expressions = expressions
        self.parameters = parameters
        self.blend: fc.ActorBlend | None = None
        self._player: fc.Player | None = None
        self._playing = False
        self._play_start = (0.0, 0.0)          # (wall clock, script time)
        self._frames = []
        self._script: fc.Script | None = None
        self.timeline = QtTimeline()
        self.curves = QtCurveView(self.timeline)
        self.timer = QtCore.QTimer(self)
        self.timer.setTimerType(QtCore.Qt.PreciseTimer)
        self.timer.timeout.connect(self._tick)

        self.play_button = QtWidgets.QPushButton("Play")
        self.play_button.setObjectName("playButton")
        self.stop_button = QtWidgets.QPushButton("Stop")
        self.loop_check = QtWidgets.QCheckBox("Loop")
        self.fps_spin = QtWidgets.QSpinBox()
        self.fps_spin.setRange(1, 120)
        self.fps_spin.setValue(25)
        self.fps_spin.setSuffix(" fps")
        self.time_label = QtWidgets.QLabel("0.00 s")
        self.time_label.setMinimumWidth(90)
        transport = QtWidgets.QHBoxLayout()
        for widget in (self.play_button, self.stop_button, self.loop_check, self.fps_spin, self.time_label):
            transport.addWidget(widget)
        transport.addStretch(1)

        self.track_combo = QtWidgets.QComboBox()
        self.track_combo.setEditable(True)
        self.track_combo.setObjectName("trackCombo")
        self.track_combo.addItems(["emotion", "speech", "eyes", "head", "actor"])
        self.add_key_button = QtWidgets.QPushButton("Add key at playhead")
        self.add_key_button.setObjectName("addKey")
        self.key_source = QtWidgets.QComboBox()
        self.key_source.addItems(["selected expression", "current sliders"])
        self.l_spin = QtWidgets.QDoubleSpinBox()
        self.l_spin.setRange(-0.5, 1.5)
        self.l_spin.setSingleStep(0.1)
        self.l_spin.setToolTip("the value of l for keys on the 'actor' track")
        keys_row = QtWidgets.QHBoxLayout()
        keys_row.addWidget(QtWidgets.QLabel("Track:"))
        keys_row.addWidget(self.track_combo)
        keys_row.addWidget(self.key_source)
        keys_row.addWidget(QtWidgets.QLabel("l:"))
        keys_row.addWidget(self.l_spin)
        keys_row.addWidget(self.add_key_button)
        keys_row.addStretch(1)

        self.interp = QtWidgets.QComboBox()
        self.interp.setObjectName("keyInterpolation")
        self.interp.addItems(list(fc.animation.INTERPOLATIONS))
        self.tension, self.continuity, self.bias = (QtWidgets.QDoubleSpinBox() for _ in range(3))
        for spin in (self.tension, self.continuity, self.bias):
            spin.setRange(-1.0, 1.0)
            spin.setSingleStep(0.1)
        self.intensity = QtWidgets.QDoubleSpinBox()
        self.intensity.setRange(-10.0, 10.0)
        self.intensity.setSingleStep(0.1)
        self.intensity.setValue(1.0)
        self.apply_key_button = QtWidgets.QPushButton("Apply to selected keys")
        props = QtWidgets.QHBoxLayout()
        for label, widget in (("Interpolation:", self.interp), ("t", self.tension), ("c", self.continuity),
                              ("b", self.bias), ("intensity", self.intensity)):
            props.addWidget(QtWidgets.QLabel(label))
            props.addWidget(widget)
        props.addWidget(self.apply_key_button)
        props.addStretch(1)

        self.say_edit = QtWidgets.QLineEdit()
        self.say_edit.setObjectName("sayEdit")
        self.say_edit.setPlaceholderText("type a sentence: it becomes the speech track from the playhead")
        self.say_button = QtWidgets.QPushButton("Say")
        self.partner_combo = QtWidgets.QComboBox()
        self.partner_combo.setObjectName("partnerCombo")
        say_row = QtWidgets.QHBoxLayout()
        say_row.addWidget(QtWidgets.QLabel("Say:"))
        say_row.addWidget(self.say_edit, 1)
        say_row.addWidget(self.say_button)
        say_row.addWidget(QtWidgets.QLabel("Turn into:"))
        say_row.addWidget(self.partner_combo)

        self.text = QtWidgets.QPlainTextEdit()
        self.text.setObjectName("scriptText")
        self.text.setFont(QtGui.QFontDatabase.systemFont(QtGui.QFontDatabase.FixedFont))
        self.apply_text_button = QtWidgets.QPushButton("Apply text")
        self.export_video_button = QtWidgets.QPushButton("Export video…")
        self.export_gltf_button = QtWidgets.QPushButton("Export glTF…")
        text_side = QtWidgets.QVBoxLayout()
        text_side.addWidget(self.text, 1)
        text_buttons = QtWidgets.QHBoxLayout()
        for widget in (self.apply_text_button, self.export_video_button, self.export_gltf_button):
            text_buttons.addWidget(widget)
        text_side.addLayout(text_buttons)

        left = QtWidgets.QWidget()
        left_layout = QtWidgets.QVBoxLayout(left)
        left_layout.setContentsMargins(0, 0, 0, 0)
        left_layout.addLayout(transport)
        left_layout.addWidget(self.timeline, 2)
        left_layout.addWidget(self.curves, 1)
        left_layout.addLayout(keys_row)
        left_layout.addLayout(props)
        left_layout.addLayout(say_row)
        right = QtWidgets.QWidget()
        right.setLayout(text_side)
        splitter = QtWidgets.QSplitter()
        splitter.addWidget(left)
        splitter.addWidget(right)
        splitter.setStretchFactor(0, 3)
        splitter.setStretchFactor(1, 1)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(splitter)

        self.timeline.script_edited.connect(lambda script, what: self.document.set_script(script, what))
        self.timeline.time_changed.connect(self._on_time)
        self.timeline.add_requested.connect(self.add_key_at)
        self.timeline.play_toggled.connect(self.toggle_play)
        self.timeline.selection_changed.connect(self._show_selected_key)
        self.play_button.clicked.connect(self.toggle_play)
        self.stop_button.clicked.connect(self.stop)
        self.fps_spin.valueChanged.connect(self._on_fps)
        self.add_key_button.clicked.connect(lambda: self.add_key_at(self.track_combo.currentText(),
                                                                    self.timeline.time))
        self.apply_key_button.clicked.connect(self.apply_key_properties)
        self.say_button.clicked.connect(self.say)
        self.say_edit.returnPressed.connect(self.say)
        self.apply_text_button.clicked.connect(self.apply_text)
        self.partner_combo.currentTextChanged.connect(self._on_partner)
        self.export_video_button.clicked.connect(self.export_video_dialog)
        self.export_gltf_button.clicked.connect(self.export_gltf_dialog)
        document.script_changed.connect(lambda name: self.reload())
        document.actors_changed.connect(self._refresh_partners)
        document.current_changed.connect(lambda name: self._actor_changed())
        document.actor_changed.connect(lambda name: name == document.current and self._actor_changed())
        self._refresh_partners()
        self.reload()

    # model ----------------------------------------------------------------------------------
    def script(self) -> fc.Script:
        """The document's script, parsed once per change (playback asks every frame)."""
        if self._script is None:
            self._script = self.document.script()
        return self._script

    def reload(self) -> None:
        self._script = None
        script = self.script()
        self.timeline.set_script(script)
        text = script.to_text()
        if self.text.toPlainText() != text:
            with signals_blocked(self.text):
                self.text.setPlainText(text)
        self._player = None
        self.curves.update()
        self.show_frame()

    def _actor_changed(self) -> None:
        self._player = None
        self.blend = None
        with signals_blocked(self.partner_combo):
            self.partner_combo.setCurrentIndex(0)
        self._refresh_partners()
        self.curves.library = self.expressions.library()
        self.curves.update()

    def _refresh_partners(self) -> None:
        refill_combo(self.partner_combo, ["(nobody)"] + [n for n in self.document.project.actors
                                                          if n != self.document.current], 0)

    def _on_partner(self, name: str, wait: bool = False) -> None:
        self.blend = None
        self._player = None
        actors = self.document.project.actors
        if name not in actors or self.document.actor is None:
            self.show_frame()
            return
        a, b = self.document.actor, actors[name]
        self.status.emit(f"preparing {a.name} → {b.name}…")

        def done(blend):
            if self.partner_combo.currentText() == name:
                self.blend = blend
                self._player = None
                self.status.emit(f"{a.name} turns into {b.name} as the 'actor' track keys l")
                self.show_frame()

        job = run_in_background(lambda: fc.ActorBlend(a, b), done, self.error.emit)
        self._partner_job = job
        if wait:
            job.wait()

    def player(self) -> fc.Player | None:
        actor = self.document.actor
        if actor is None:
            return None
        if self._player is None:
            self._player = fc.Player(actor, self.script(), partner=self.blend)
        return self._player

    # frames ----------------------------------------------------------------------------------
    def show_frame(self, time_: float | None = None) -> None:
        player = self.player()
        if player is None:
            return
        t = self.timeline.time if time_ is None else time_
        try:
            actor = player.actor_at(t)
            values, _ = player.values_at(t, actor)
            points = fc.apply_parameters(actor, values, clamp=True)
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return
        self.parameters.set_values({k: x for k, x in values.items() if k in fc.AMA_PROCEDURES}, emit=False)
        self.frame_ready.emit(actor, points)

    def _on_time(self, t: float) -> None:
        self.time_label.setText(f"{t:.2f} s")
        self.curves.update()
        if not self._playing:
            self.show_frame(t)

    def _on_fps(self, fps: int) -> None:
        self.timeline.fps = float(fps)
        if self._playing:
            self.timer.setInterval(int(1000 / fps))

    def toggle_play(self) -> None:
        if self._playing:
            self.pause()
        else:
            self.play()

    def play(self) -> None:
        if self.player() is None:
            return
        duration = self.script().duration
        start = self.timeline.time if self.timeline.time < duration else 0.0
        self._play_start = (time.perf_counter(), start)
        self._frames = []
        self._playing = True
        self.play_button.setText("Pause")
        self.timer.start(int(1000 / self.fps_spin.value()))

    def pause(self) -> None:
        self._playing = False
        self.timer.stop()
        self.play_button.setText("Play")

    def stop(self) -> None:
        self.pause()
        self.timeline.set_time(0.0)

    def _tick(self) -> None:
        """One playback frame: the script time follows the wall clock, so a slow frame drops
        the ones it missed instead of slowing the script down."""
        wall, start = self._play_start
        fps = self.fps_spin.value()
        t = start + (time.perf_counter() - wall)
        t = round(t * fps) / fps
        duration = self.script().duration
        if t > duration:
            if self.loop_check.isChecked() and duration > 0:
                self._play_start = (time.perf_counter(), 0.0)
                t = 0.0
            else:
                self.timeline.set_time(duration, emit=False)
                self.show_frame(duration)
                self.pause()
                return
        self.timeline.set_time(t, emit=False)
        self.time_label.setText(f"{t:.2f} s")
        self.curves.update()
        self.show_frame(t)
        now = time.perf_counter()
        self._frames = [f for f in self._frames if now - f < 1.0] + [now]
        self.status.emit(f"playing at {len(self._frames)} fps (script {fps} fps)")

    # editing ---------------------------------------------------------------------------------
    def add_key_at(self, track: str, t: float) -> None:
        track = track.strip()
        if not track or any(c.isspace() for c in track):
            self.error.emit("a track name is one word")
            return
        try:
            if track == "actor":
                key = fc.Key(t, {"l": self.l_spin.value()})
            elif self.key_source.currentIndex() == 0 and self.expressions.selected_name():
                key = fc.Key(t, self.expressions.selected_name(), self.interp.currentText(),
                             intensity=self.intensity.value())
            else:
                key = fc.Key(t, self.parameters.values(), self.interp.currentText())
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return
        self.timeline.add_key(track, key)

    def _show_selected_key(self) -> None:
        keys = self.timeline.selected_keys()
        if len(keys) == 1:
            key = keys[0][2]
            with signals_blocked(self.interp, self.tension, self.continuity, self.bias, self.intensity):
                self.interp.setCurrentText(key.interpolation)
                self.tension.setValue(key.tension)
                self.continuity.setValue(key.continuity)
                self.bias.setValue(key.bias)
                self.intensity.setValue(key.intensity)

    def apply_key_properties(self) -> None:
        try:
            self.timeline.replace_selected(interpolation=self.interp.currentText(), tension=self.tension.value(),
                                           continuity=self.continuity.value(), bias=self.bias.value(),
                                           intensity=self.intensity.value())
        except fc.FaceError as exc:
            self.error.emit(str(exc))

    def say(self) -> None:
        text = self.say_edit.text().strip()
        if not text:
            return
        try:
            keys = fc.speech_track(text, start=self.timeline.time)
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return
        self.document.set_script(self.script().with_track("speech", keys), f"Say {text!r}")

    def apply_text(self) -> None:
        try:
            script = fc.Script.from_text(self.text.toPlainText())
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return
        self.document.set_script(script, "Edit the script's text")

    # export -----------------------------------------------------------------------------------
    def export_video(self, path, size=(480, 560), views=("front",), start=0.0, end=None) -> Path | None:
        """Render with a cancellable progress dialog; the event loop keeps running between frames."""
        actor = self.document.actor
        if actor is None:
            return None
        progress = QtWidgets.QProgressDialog("Rendering…", "Cancel", 0, 100, self)
        progress.setWindowModality(QtCore.Qt.WindowModal)
        progress.setMinimumDuration(200)

        def report(done, total):
            progress.setMaximum(total)
            progress.setValue(done)
            QtWidgets.QApplication.processEvents()

        try:
            written = fc.render(actor, self.script(), path, fps=self.fps_spin.value(), size=size, views=list(views),
                                start=start, end=end, partner=self.blend, progress=report,
                                cancel=progress.wasCanceled)
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return None
        finally:
            progress.close()
        self.status.emit(f"wrote {written}")
        return written

    def export_video_dialog(self) -> None:
        dialog = QtWidgets.QDialog(self)
        dialog.setWindowTitle("Export video")
        form = QtWidgets.QFormLayout(dialog)
        width, height = QtWidgets.QSpinBox(), QtWidgets.QSpinBox()
        for spin, value in ((width, 480), (height, 560)):
            spin.setRange(16, 4096)
            spin.setValue(value)
        views = QtWidgets.QLineEdit("front,three-quarter")
        start, end = QtWidgets.QDoubleSpinBox(), QtWidgets.QDoubleSpinBox()
        duration = self.script().duration
        for spin, value in ((start, 0.0), (end, duration)):
            spin.setRange(0.0, max(duration, 0.0))
            spin.setValue(value)
        form.addRow("Width:", width)
        form.addRow("Height:", height)
        form.addRow("Views:", views)
        form.addRow("From (s):", start)
        form.addRow("To (s):", end)
        buttons = QtWidgets.QDialogButtonBox(QtWidgets.QDialogButtonBox.Ok | QtWidgets.QDialogButtonBox.Cancel)
        form.addRow(buttons)
        buttons.accepted.connect(dialog.accept)
        buttons.rejected.connect(dialog.reject)
        if dialog.exec() != QtWidgets.QDialog.Accepted:
            return
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export video", "script.mp4",
                                                        "MP4 (*.mp4);;GIF (*.gif);;PNG sequence (*.png)")
        if path:
            self.export_video(path, (width.value(), height.value()),
                              [v.strip() for v in views.text().split(",") if v.strip()], start.value(), end.value())

    def export_gltf_dialog(self) -> None:
        actor = self.document.actor
        if actor is None:
            return
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export glTF", f"{actor.name}.glb", "glTF binary (*.glb)")
        if path:
            try:
                fc.export_gltf(actor, path, self.script(), fps=self.fps_spin.value())
                self.status.emit(f"wrote {path}")
            except fc.FaceError as exc:
                self.error.emit(str(exc))
