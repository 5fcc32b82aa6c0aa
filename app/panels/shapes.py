"""The Expression shapes dock: a slider per shape target of the actor (ICT's 57 ARKit-named
expression shapes on ict, nora, omar and the random faces), grouped by the part of the face
they move, with a search box and Reset.

A shape's weight runs from 0 (none) to 1 (the artist's full shape). Moving a slider adds that
shape to the actor's points, scaled by the change of weight: the designer sculpts with the
artist's shapes (a face at rest with a hint of a smile, heavier lids). A drag previews live and
its release is one undo step, as is a click on the groove, a key, Reset. The weights belong to
the version of the actor they made, so undo brings the sliders back with the shape.
"""
from __future__ import annotations

import weakref

import numpy as np
from PySide6 import QtCore, QtWidgets

import facecore as fc
from facecore.actor import frozen
from facecore.targets import SparseTargets

from ..commands import ReplaceActorCommand
from ..widgets import signals_blocked

STEPS = 100   # slider steps per unit of weight

# group -> the name prefixes (ARKit/ICT names) of the shapes it holds, in the order shown
GROUPS = {
    "Brows": ("brow",),
    "Eyes": ("eye", "pupil"),
    "Jaw": ("jaw",),
    "Mouth": ("mouth",),
    "Cheeks": ("cheek",),
    "Nose": ("nose",),
}
OTHER = "Other"


def shape_group(name: str) -> str:
    """The group of a shape target by its ARKit/ICT name ("eyeBlink_L" -> "Eyes"); "Other"
    for a name no group claims (a designer's own target)."""
    low = name.lower()
    for group, prefixes in GROUPS.items():
        if low.startswith(prefixes):
            return group
    return OTHER


class QtExpressionShapesPanel(QtWidgets.QWidget):
    """Sliders 0..1 for the current actor's shape targets, in group boxes; a search box that
    shows only the shapes whose name contains its text; Reset (every weight back to 0)."""

    error = QtCore.Signal(str)

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.setObjectName("expressionShapesPanel")
        self.document = document
        self.sliders: dict[str, QtWidgets.QSlider] = {}
        self.values: dict[str, QtWidgets.QLabel] = {}
        self.rows: dict[str, tuple[QtWidgets.QWidget, ...]] = {}
        self.boxes: dict[str, QtWidgets.QGroupBox] = {}
        self.weights: dict[str, float] = {}
        # {actor version: its weights}: the actors are immutable, so a version is its weights
        self._made: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._drag: tuple[fc.Actor, dict] | None = None
        self._names: tuple[str, ...] = ()
        self.note = QtWidgets.QLabel()
        self.note.setWordWrap(True)
        self.search = QtWidgets.QLineEdit()
        self.search.setObjectName("shapeSearch")
        self.search.setPlaceholderText("search shapes (e.g. blink, smile, _L)")
        self.search.setClearButtonEnabled(True)
        self.search.setToolTip("Show only the shapes whose name contains this text (e.g. blink, smile, _L)")
        for button in self.search.findChildren(QtWidgets.QToolButton):   # the clear button
            button.setToolTip("Clear the search: every shape shown")
        self.search.textChanged.connect(self._on_search_changed)
        self.reset_button = QtWidgets.QPushButton("Reset")
        self.reset_button.setObjectName("resetShapes")
        self.reset_button.setToolTip("Every shape back to 0 (one undo step)")
        self.reset_button.clicked.connect(self.reset)
        top = QtWidgets.QHBoxLayout()
        top.addWidget(self.search, 1)
        top.addWidget(self.reset_button)
        self.content = QtWidgets.QWidget()
        self.content_layout = QtWidgets.QVBoxLayout(self.content)
        self.content_layout.addStretch(1)
        scroll = QtWidgets.QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setWidget(self.content)
        self.scroll = scroll
        layout = QtWidgets.QVBoxLayout(self)
        layout.addWidget(self.note)
        layout.addLayout(top)
        layout.addWidget(scroll, 1)
        document.current_changed.connect(lambda name: self.refresh())
        document.actor_changed.connect(lambda name: name == document.current and self.refresh())
        self.refresh()

    # building ---------------------------------------------------------------------------------
    def _build(self, names: tuple[str, ...]) -> None:
        """One group box per group with shapes, one row (name, slider, value) per shape."""
        for box in self.boxes.values():
            box.setParent(None)
            box.deleteLater()
        self.sliders.clear()
        self.values.clear()
        self.rows.clear()
        self.boxes.clear()
        grouped: dict[str, list[str]] = {}
        for name in names:
            grouped.setdefault(shape_group(name), []).append(name)
        for group in (*GROUPS, OTHER):
            if group not in grouped:
                continue
            box = QtWidgets.QGroupBox(group)
            box.setObjectName(f"shapes_{group}")
            grid = QtWidgets.QGridLayout(box)
            grid.setColumnStretch(1, 1)
            for row, name in enumerate(sorted(grouped[group], key=str.lower)):
                label = QtWidgets.QLabel(name)
                slider = QtWidgets.QSlider(QtCore.Qt.Horizontal)
                slider.setObjectName(f"shape_{name}")
                slider.setRange(0, STEPS)
                slider.setPageStep(STEPS // 10)
                slider.setToolTip(f"{name}: the weight of the artist's shape, 0 (none) to 1 (full); "
                                  "a drag previews, its release is one undo step")
                value = QtWidgets.QLabel("0.00")
                value.setMinimumWidth(34)
                grid.addWidget(label, row, 0)
                grid.addWidget(slider, row, 1)
                grid.addWidget(value, row, 2)
                slider.sliderPressed.connect(lambda n=name: self._on_pressed(n))
                slider.valueChanged.connect(lambda v, n=name: self._on_slider_changed(n, v))
                slider.sliderReleased.connect(lambda n=name: self._on_released(n))
                self.sliders[name], self.values[name] = slider, value
                self.rows[name] = (label, slider, value)
            self.content_layout.insertWidget(self.content_layout.count() - 1, box)
            self.boxes[group] = box
        self._names = names
        self._on_search_changed(self.search.text())

    def refresh(self) -> None:
        """Sliders for the current actor's shapes, at the weights of this version of it."""
        actor = self.document.actor
        names = tuple(actor.targets) if actor is not None else ()
        if names != self._names:
            self._build(names)
        usable = bool(names)
        self.search.setEnabled(usable)
        self.reset_button.setEnabled(usable)
        if not usable:
            self.note.setText("This actor has no expression shapes (ict, nora and omar have ICT's 57).")
            self.weights = {}
            return
        self.note.setText(f"{len(names)} expression shapes of {actor.name}, each 0 to 1; "
                          "a change adds the shape to the face (one undo step).")
        self.weights = dict(self._made.get(actor, {}))
        for name, slider in self.sliders.items():
            with signals_blocked(slider):
                slider.setValue(int(round(self.weights.get(name, 0.0) * STEPS)))
            self._show_value(name)

    def _show_value(self, name: str) -> None:
        self.values[name].setText(f"{self.sliders[name].value() / STEPS:.2f}")

    def _on_search_changed(self, text: str) -> None:
        needle = text.strip().lower()
        shown = {group: False for group in self.boxes}
        for name, widgets in self.rows.items():
            visible = needle in name.lower()
            for widget in widgets:
                widget.setVisible(visible)
            shown[shape_group(name)] |= visible
        for group, box in self.boxes.items():
            box.setVisible(shown[group])

    # model --------------------------------------------------------------------------------------
    def _shaped(self, actor: fc.Actor, changes: dict) -> np.ndarray:
        """(V, 3) the actor's points plus each shape scaled by its change of weight {name: dw}."""
        points = np.array(actor.points, dtype=np.float64)
        targets = actor.targets
        for name, dw in changes.items():
            if not dw:
                continue
            if isinstance(targets, SparseTargets):   # ICT's shapes move a few thousand rows each
                rows, delta = targets.sparse(name)
                points[rows] += dw * delta
            else:
                points += dw * np.asarray(targets[name], dtype=np.float64)
        return points

    def _commit(self, before: fc.Actor, weights: dict, changes: dict, text: str) -> None:
        after = before.evolve(points=frozen(self._shaped(before, changes)))
        self._made[after] = {n: w for n, w in weights.items() if w}
        self.document.undo_stack.push(ReplaceActorCommand(self.document, before, after, text))

    def _weights_with(self, name: str, position: int) -> dict:
        return {**self.weights, name: position / STEPS}

    # slider gestures ------------------------------------------------------------------------------
    def _on_pressed(self, name: str) -> None:
        self._drag = (self.document.actor, dict(self.weights))

    def _on_slider_changed(self, name: str, position: int) -> None:
        self._show_value(name)
        actor = self.document.actor
        if actor is None or name not in actor.targets:
            return
        change = position / STEPS - self.weights.get(name, 0.0)
        if self.sliders[name].isSliderDown() and self._drag is not None:   # preview the drag live
            start, weights = self._drag
            self.document.preview_changed.emit(self._shaped(start, {name: position / STEPS - weights.get(name, 0.0)}))
            return
        # a click on the groove, a key or the wheel: one step each
        if change:
            self._commit(actor, self._weights_with(name, position), {name: change}, f"Expression shape {name}")

    def _on_released(self, name: str) -> None:
        if self._drag is None:
            return
        start, weights = self._drag
        self._drag = None
        self.document.preview_changed.emit(None)
        change = self.sliders[name].value() / STEPS - weights.get(name, 0.0)
        if change:
            self._commit(start, {**weights, name: self.sliders[name].value() / STEPS}, {name: change},
                         f"Expression shape {name}")

    # buttons --------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Every shape back to 0: the face as it was before the shapes (one undo step)."""
        actor = self.document.actor
        if actor is None or not any(self.weights.values()):
            return
        self._commit(actor, {}, {n: -w for n, w in self.weights.items()}, "Reset the expression shapes")
