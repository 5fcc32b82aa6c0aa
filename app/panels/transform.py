"""The transform panel: one of the four local transformations, its parameters on dials.

While a dial turns the face previews the result; releasing it commits one undoable step,
and further turns of the same transform on the same selection merge into that step until
Apply is pressed (like Blender's "adjust last operation").
"""
from __future__ import annotations

import numpy as np
from PySide6 import QtCore, QtWidgets

import facecore as fc
from facecore.transforms import weighted_centroid
from facecore.units import face_length, length_unit

from ..widgets import QtAnchorField, QtDialSpin, signals_blocked

TRANSFORMS = [
    ("percentage_to_vertex", "Percentage to a vertex"),
    ("guided_translation", "Guided translation"),
    ("scale_to_plane", "Scale according to a plane"),
    ("variable_translation", "Variable translation"),
]


TRANSLATION_MM = 50.0   # the translation dials' span either way, on an average face
GUIDED_MM = 10.0        # the guided translation's default B: this far in front of A, on an average face


class QtTransformPanel(QtWidgets.QWidget):
    tool_requested = QtCore.Signal(str)
    plane_widget_requested = QtCore.Signal(object, object)  # origin, normal; (None, None) hides it
    markers_changed = QtCore.Signal(object)                  # {name: (3,) point}
    error = QtCore.Signal(str)

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.document = document
        self.pending_anchor: QtAnchorField | None = None
        self.kind = QtWidgets.QComboBox()
        self.kind.setObjectName("transformKind")
        self.kind.setToolTip("The local transformation the dials below control")
        for name, label in TRANSFORMS:
            self.kind.addItem(label, name)
        self.pages = QtWidgets.QStackedWidget()
        self.dials: dict[str, QtDialSpin] = {}
        self.anchors: dict[str, QtAnchorField] = {}
        self.pages.addWidget(self._page([("reference", "Vertex R:")], [("percent", "Percent", -100, 200, 0, " %")]))
        self.pages.addWidget(self._page([("a", "From A:"), ("b", "To B:")],
                                        [("percent_g", "Percent", -100, 200, 0, " %")]))
        self.pages.addWidget(self._scale_page())
        self.pages.addWidget(self._page([("center", "Centre:")], [
            ("tx", "X", -TRANSLATION_MM, TRANSLATION_MM, 0, " mm"), ("ty", "Y", -TRANSLATION_MM, TRANSLATION_MM, 0, " mm"),
            ("tz", "Z", -TRANSLATION_MM, TRANSLATION_MM, 0, " mm"),
            ("variation", "Variation", 0, 1, 1, ""), ("acceleration", "Accel.", -5, 5, 0, "")]))
        self.symmetric = QtWidgets.QCheckBox("Symmetric (mirror across x = 0)")
        self.symmetric.setObjectName("symmetric")
        self.symmetric.setToolTip("Apply the transform mirrored to the other side of the face as well")
        self.apply_button = QtWidgets.QPushButton("Apply")
        self.apply_button.setObjectName("applyTransform")
        self.apply_button.setToolTip("Commit the current parameters as one step; the next dial turn starts a new one")
        self.reset_button = QtWidgets.QPushButton("Reset dials")
        self.reset_button.setToolTip("Put every dial back to its neutral value (the face is not changed)")
        buttons = QtWidgets.QHBoxLayout()
        buttons.addWidget(self.reset_button)
        buttons.addWidget(self.apply_button)
        layout = QtWidgets.QVBoxLayout(self)
        layout.addWidget(self.kind)
        layout.addWidget(self.pages)
        layout.addWidget(self.symmetric)
        layout.addLayout(buttons)
        layout.addStretch(1)
        self.kind.currentIndexChanged.connect(self._on_kind_changed)
        self.apply_button.clicked.connect(self.apply)
        self.reset_button.clicked.connect(self.reset)
        self.symmetric.toggled.connect(lambda on: self.document.end_session())
        document.selection_changed.connect(self._on_selection_changed)
        document.current_changed.connect(lambda name: self._defaults())
        # an edit that changes the actor's unit (an opened scan's cm -> mm undone) resizes the dials
        document.actor_changed.connect(lambda name: name == document.current and self._unit_changed()
                                       and self._defaults())
        self._defaults()

    # building ---------------------------------------------------------------------------------
    def _page(self, anchors, dials) -> QtWidgets.QWidget:
        page = QtWidgets.QWidget()
        layout = QtWidgets.QVBoxLayout(page)
        layout.setContentsMargins(0, 0, 0, 0)
        for name, label in anchors:
            field = QtAnchorField(label, "centroid" if name == "center" else "vertex, landmark or x,y,z")
            field.setObjectName(f"anchor_{name}")
            field.pick_requested.connect(self._request_anchor)
            field.changed.connect(self._on_anchor_edited)
            self.anchors[name] = field
            layout.addWidget(field)
        grid = QtWidgets.QGridLayout()
        for k, (name, label, low, high, value, suffix) in enumerate(dials):
            dial = QtDialSpin(label, low, high, value, suffix=suffix)
            dial.setObjectName(f"dial_{name}")
            dial.previewed.connect(self._on_previewed)
            dial.committed.connect(self._on_committed)
            self.dials[name] = dial
            grid.addWidget(dial, k // 3, k % 3)
        layout.addLayout(grid)
        layout.addStretch(1)
        return page

    def _scale_page(self) -> QtWidgets.QWidget:
        page = self._page([("origin", "Plane point:")], [("factor", "Factor", -1, 3, 1, "")])
        row = QtWidgets.QHBoxLayout()
        row.addWidget(QtWidgets.QLabel("Normal:"))
        self.normal = []
        for k, value in enumerate((0.0, 0.0, 1.0)):
            spin = QtWidgets.QDoubleSpinBox()
            spin.setRange(-1, 1)
            spin.setDecimals(3)
            spin.setSingleStep(0.1)
            spin.setValue(value)
            spin.setObjectName(f"normal{'xyz'[k]}")
            spin.setToolTip(f"The scaling plane's normal, {'xyz'[k]} component")
            spin.valueChanged.connect(self._on_normal_edited)
            self.normal.append(spin)
            row.addWidget(spin)
        self.show_plane = QtWidgets.QCheckBox("Show the plane")
        self.show_plane.setChecked(True)
        self.show_plane.setToolTip("Show the scaling plane on the face; drag it to move or tilt it")
        self.show_plane.toggled.connect(self.update_plane_widget)
        page.layout().insertLayout(1, row)
        page.layout().insertWidget(2, self.show_plane)
        return page

    # parameters -------------------------------------------------------------------------------
    @property
    def transform(self) -> str:
        return self.kind.currentData()

    def params(self) -> dict:
        """The facecore parameters of the current transform, from the widgets."""
        actor = self.document.actor
        d = {name: dial.value() for name, dial in self.dials.items()}
        t = self.transform
        if t == "percentage_to_vertex":
            return {"reference": self.anchors["reference"].value(actor), "percent": d["percent"] / 100.0}
        if t == "guided_translation":
            return {"a": self.anchors["a"].value(actor), "b": self.anchors["b"].value(actor),
                    "percent": d["percent_g"] / 100.0}
        if t == "scale_to_plane":
            return {"origin": self.anchors["origin"].value(actor), "normal": [s.value() for s in self.normal],
                    "factor": d["factor"]}
        center = self.anchors["center"].value(actor) if self.anchors["center"].text() else None
        return {"translation": [d["tx"], d["ty"], d["tz"]], "variation": d["variation"],
                "acceleration": d["acceleration"], "center": center}

    def set_dial(self, name: str, value: float, commit: bool = True) -> None:
        """Set a dial as a user would (tests and scripting): preview, then commit."""
        self.dials[name].setValue(value)
        self._on_previewed(value)
        if commit:
            self._on_committed(value)

    def _run(self, method) -> None:
        try:
            method(self.transform, self.symmetric.isChecked(), self.params())
        except fc.FaceError as exc:
            self.document.cancel_preview()
            self.error.emit(str(exc))

    def _on_previewed(self, value: float) -> None:
        self._run(self.document.preview)

    def _on_committed(self, value: float) -> None:
        self._run(self.document.commit)

    def apply(self) -> None:
        """Commit the current parameters, then start a new step."""
        self._run(self.document.commit)
        self.document.end_session()

    def reset(self) -> None:
        identity = {"percent": 0, "percent_g": 0, "factor": 1, "tx": 0, "ty": 0, "tz": 0, "variation": 1,
                    "acceleration": 0}
        for name, dial in self.dials.items():
            dial.setValue(identity[name])
        self.document.end_session()

    # anchors and the plane -------------------------------------------------------------------
    def _unit_changed(self) -> bool:
        actor = self.document.actor
        return actor is not None and self.dials["tx"].spin.suffix() != f" {length_unit(actor)}"

    def _defaults(self) -> None:
        actor = self.document.actor
        for field in self.anchors.values():
            field.setText("")
        if actor is None:
            return
        # the translation dials in the actor's unit, spanning 50 mm of an average face either way
        span = face_length(actor, TRANSLATION_MM)
        decimals = int(np.clip(2 - np.floor(np.log10(span / 50.0)), 1, 6))
        for name in ("tx", "ty", "tz"):
            self.dials[name].set_range(-span, span, decimals, f" {length_unit(actor)}")
        self.anchors["reference"].setText("nose_tip" if "nose_tip" in actor.landmarks else "0,0,0")
        self.anchors["a"].setText("0,0,0")
        # 10 mm forward on an average face: 1 (cm) on raw ICT, not a 10 cm jump
        self.anchors["b"].setText(f"0,0,{face_length(actor, GUIDED_MM):.4g}")
        self._on_selection_changed()

    def _on_selection_changed(self) -> None:
        actor, selection = self.document.actor, self.document.selection
        if actor is None:
            return
        if selection is not None:
            centre = weighted_centroid(actor.points, selection)
        else:
            centre = actor.points.mean(axis=0)
        self.anchors["origin"].setText(",".join(f"{c:.2f}" for c in centre))
        self.update_plane_widget()

    def _on_kind_changed(self) -> None:
        self.pages.setCurrentIndex(self.kind.currentIndex())
        self.document.end_session()
        self.document.cancel_preview()
        self.update_plane_widget()

    def _on_anchor_edited(self) -> None:
        self.document.end_session()
        self.update_plane_widget()
        self._emit_markers()

    def _on_normal_edited(self) -> None:
        self.document.end_session()
        self.update_plane_widget()

    def _request_anchor(self, field) -> None:
        for other in self.anchors.values():
            if other is not field:
                with signals_blocked(other.button):
                    other.button.setChecked(False)
        self.pending_anchor = field
        self.tool_requested.emit("anchor" if field is not None else "navigate")

    def on_anchor_picked(self, vertex: int, point) -> None:
        if self.pending_anchor is None:
            return
        field, self.pending_anchor = self.pending_anchor, None
        field.set_vertex(vertex)
        self.tool_requested.emit("navigate")

    def on_plane_changed(self, origin, normal) -> None:
        self.anchors["origin"].setText(",".join(f"{c:.3f}" for c in origin))
        unit = np.asarray(normal) / max(np.linalg.norm(normal), 1e-12)
        with signals_blocked(*self.normal):
            for spin, c in zip(self.normal, unit):
                spin.setValue(float(c))
        self.document.end_session()

    def update_plane_widget(self) -> None:
        """Show the plane widget while "scale to plane" is chosen and the panel is visible, hide it
        otherwise (the main window calls it when the Transform dock is shown or hidden)."""
        if self.transform == "scale_to_plane" and self.show_plane.isChecked() and self.document.actor is not None \
                and self.isVisible():
            try:
                origin = self.anchors["origin"].value(self.document.actor)
                origin = self.document.actor.points[origin] if isinstance(origin, int) else origin
                self.plane_widget_requested.emit(np.asarray(origin, float), [s.value() for s in self.normal])
                return
            except fc.FaceError:
                pass
        self.plane_widget_requested.emit(None, None)

    def _emit_markers(self) -> None:
        actor = self.document.actor
        markers = {}
        for name, field in self.anchors.items():
            if actor is None or not field.text() or not field.isVisible():
                continue
            try:
                value = field.value(actor)
            except fc.FaceError:
                continue
            markers[name] = actor.points[value] if isinstance(value, int) else np.asarray(value, float)
        self.markers_changed.emit(markers)
