"""The key editor under the timeline: add a key at the playhead, edit the selected keys'
interpolation, tension, continuity, bias and intensity."""
from __future__ import annotations

from PySide6 import QtCore, QtWidgets

import facecore as fc

from ..widgets import set_tooltips, signals_blocked


class QtKeyEditor(QtWidgets.QWidget):
    """Adds keys to ``timeline`` (from the selected expression, the sliders, or ``l`` on the
    'actor' track) and edits the properties of its selected keys."""

    error = QtCore.Signal(str)

    def __init__(self, timeline, expressions, parameters, parent=None):
        super().__init__(parent)
        self.timeline = timeline
        self.expressions = expressions
        self.parameters = parameters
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
        set_tooltips(self, {
            "track_combo": "The track the new key goes on (type a name for a new track)",
            "add_key_button": "Add a key on the track at the playhead (double-click a track does too)",
            "key_source": "What the new key holds: the chosen expression or the current sliders",
            "interp": "How the selected keys ease into the next: linear, ease, step, Kochanek–Bartels",
            "tension": "Kochanek–Bartels tension t: -1 round, 1 tight",
            "continuity": "Kochanek–Bartels continuity c: 0 smooth, ±1 corners",
            "bias": "Kochanek–Bartels bias b: -1 early, 1 late overshoot",
            "intensity": "How strongly the selected keys play their expression (1 as made)",
            "apply_key_button": "Give the selected keys this interpolation and intensity (undoable)",
        })
        props = QtWidgets.QHBoxLayout()
        for label, widget in (("Interpolation:", self.interp), ("t", self.tension), ("c", self.continuity),
                              ("b", self.bias), ("intensity", self.intensity)):
            props.addWidget(QtWidgets.QLabel(label))
            props.addWidget(widget)
        props.addWidget(self.apply_key_button)
        props.addStretch(1)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addLayout(keys_row)
        layout.addLayout(props)

        self.add_key_button.clicked.connect(lambda: self.add_key_at(self.track_combo.currentText(),
                                                                    self.timeline.time))
        self.apply_key_button.clicked.connect(self.apply_key_properties)
        timeline.add_requested.connect(self.add_key_at)
        timeline.selection_changed.connect(self.show_selected_key)

    def add_key_at(self, track: str, t: float) -> None:
        """A key on ``track`` at time ``t`` (s): ``l`` on the 'actor' track, else the selected
        expression or the sliders' values, with the chosen interpolation."""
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

    def show_selected_key(self) -> None:
        """The properties of the one selected key in the editors (several: left as they are)."""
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
