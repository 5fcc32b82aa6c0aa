"""Small reusable widgets: a dial with its value, and helpers for blocking signals."""
from __future__ import annotations

from contextlib import contextmanager

from PySide6 import QtCore, QtWidgets


@contextmanager
def signals_blocked(*widgets):
    """Update widgets from the model without their signals writing back (no loops)."""
    previous = [w.blockSignals(True) for w in widgets]
    try:
        yield
    finally:
        for w, was in zip(widgets, previous):
            w.blockSignals(was)


def set_tooltips(owner, tips: dict[str, str]) -> None:
    """Give ``owner``'s widgets (attribute name -> text) their tooltips in one table."""
    for name, text in tips.items():
        getattr(owner, name).setToolTip(text)


class QtDialSpin(QtWidgets.QWidget):
    """A QDial with its numeric value in an editable spin box beside it.

    ``previewed(value)`` while the dial turns or the spin box steps; ``committed(value)`` when
    the dial is released or a typed value is confirmed: one gesture, one undo step.
    """

    previewed = QtCore.Signal(float)
    committed = QtCore.Signal(float)

    STEPS = 1000

    def __init__(self, label: str, low: float, high: float, value: float = 0.0, decimals: int = 2,
                 suffix: str = "", parent=None, tip: str = ""):
        super().__init__(parent)
        self.low, self.high = float(low), float(high)
        self.label = QtWidgets.QLabel(label)
        self.label.setAlignment(QtCore.Qt.AlignHCenter)
        self.dial = QtWidgets.QDial()
        self.dial.setRange(0, self.STEPS)
        self.dial.setNotchesVisible(True)
        self.dial.setWrapping(False)
        self.dial.setFixedSize(64, 64)
        self.spin = QtWidgets.QDoubleSpinBox()
        self.spin.setRange(self.low, self.high)
        self.spin.setDecimals(decimals)
        self.spin.setSingleStep((self.high - self.low) / 100.0)
        self.spin.setSuffix(suffix)
        self.spin.setKeyboardTracking(False)
        self.spin.setAccelerated(True)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.setSpacing(2)
        layout.addWidget(self.label)
        layout.addWidget(self.dial, 0, QtCore.Qt.AlignHCenter)
        layout.addWidget(self.spin)
        self.tip = tip or f"{label.rstrip(':')}"
        self._tooltips()
        self.setValue(value)
        self.dial.valueChanged.connect(self._on_dial_changed)
        self.dial.sliderReleased.connect(self._on_dial_released)
        self.spin.valueChanged.connect(self._on_spin_changed)

    def _tooltips(self) -> None:
        self.dial.setToolTip(f"{self.tip}: turn to preview on the face, release to commit one undo step "
                             f"({self.low:g} to {self.high:g}{self.spin.suffix()})")
        self.spin.setToolTip(f"{self.tip}: type a value and press Enter to commit it")

    def set_range(self, low: float, high: float, decimals: int, suffix: str) -> None:
        """Another span and unit (a length dial on a face in cm); the value is kept, clipped."""
        self.low, self.high = float(low), float(high)
        with signals_blocked(self.dial, self.spin):
            self.spin.setDecimals(decimals)
            self.spin.setRange(self.low, self.high)
            self.spin.setSingleStep((self.high - self.low) / 100.0)
            self.spin.setSuffix(suffix)
        self.setValue(min(max(self.value(), self.low), self.high))
        self._tooltips()

    def value(self) -> float:
        return float(self.spin.value())

    def setValue(self, value: float) -> None:
        with signals_blocked(self.dial, self.spin):
            self.spin.setValue(value)
            self.dial.setValue(self._to_dial(value))

    def _to_dial(self, value: float) -> int:
        span = self.high - self.low
        return int(round((value - self.low) / span * self.STEPS)) if span > 0 else 0

    def _from_dial(self, position: int) -> float:
        return self.low + (self.high - self.low) * position / self.STEPS

    def _on_dial_changed(self, position: int) -> None:
        value = self._from_dial(position)
        with signals_blocked(self.spin):
            self.spin.setValue(value)
        if self.dial.isSliderDown():
            self.previewed.emit(self.value())
        else:  # wheel, keyboard or a click on the dial's rim: a whole gesture at once
            self.committed.emit(self.value())

    def _on_dial_released(self) -> None:
        self.committed.emit(self.value())

    def _on_spin_changed(self, value: float) -> None:
        with signals_blocked(self.dial):
            self.dial.setValue(self._to_dial(value))
        self.committed.emit(value)


class QtAnchorField(QtWidgets.QWidget):
    """A point for a transform or a selection: a vertex number, a landmark name or x,y,z,
    typed or picked on the face (``pick_requested`` asks the viewport for one pick)."""

    changed = QtCore.Signal()
    pick_requested = QtCore.Signal(object)  # self

    def __init__(self, label: str, placeholder: str = "vertex, landmark or x,y,z", parent=None):
        super().__init__(parent)
        self.label = QtWidgets.QLabel(label)
        self.label.setMinimumWidth(70)
        self.edit = QtWidgets.QLineEdit()
        self.edit.setPlaceholderText(placeholder)
        self.button = QtWidgets.QToolButton()
        self.button.setText("Pick")
        self.button.setToolTip(f"Pick {label.rstrip(':')} on the face: click here, then click a point on the face")
        self.edit.setToolTip(f"{label.rstrip(':')}: a vertex number, a landmark name (nose_tip) or x,y,z")
        self.button.setCheckable(True)
        layout = QtWidgets.QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.label)
        layout.addWidget(self.edit, 1)
        layout.addWidget(self.button)
        self.edit.editingFinished.connect(self.changed)
        self.button.clicked.connect(lambda on: self.pick_requested.emit(self if on else None))

    def text(self) -> str:
        return self.edit.text().strip()

    def set_vertex(self, vertex: int) -> None:
        with signals_blocked(self.edit):
            self.edit.setText(str(int(vertex)))
        self.button.setChecked(False)
        self.changed.emit()

    def setText(self, text: str) -> None:
        with signals_blocked(self.edit):
            self.edit.setText(text)

    def value(self, actor):
        """The anchor as facecore takes it: vertex index, or a 3D point (FaceError if unreadable)."""
        from facecore.selection import parse_anchor

        return parse_anchor(self.text(), actor)


class QtImageView(QtWidgets.QLabel):
    """A picture that keeps its aspect ratio and fills the label as the label is resized."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.image = None
        self.setAlignment(QtCore.Qt.AlignCenter)
        self.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Ignored)

    def set_image(self, image) -> None:
        """``image``: a QImage, or None to clear."""
        self.image = image
        self._fit()

    def _fit(self) -> None:
        from PySide6 import QtGui

        if self.image is None:
            self.clear()
            return
        pixmap = QtGui.QPixmap.fromImage(self.image)
        if self.width() > 10 and self.height() > 10:
            pixmap = pixmap.scaled(self.size(), QtCore.Qt.KeepAspectRatio, QtCore.Qt.SmoothTransformation)
        self.setPixmap(pixmap)

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self._fit()


def refill_combo(combo: QtWidgets.QComboBox, names, default: int | None = None) -> None:
    """Replace a combo box's items, keeping its choice when it is still there (else item
    ``default``), without emitting its signals."""
    current = combo.currentText()
    with signals_blocked(combo):
        combo.clear()
        combo.addItems(list(names))
        if current in names:
            combo.setCurrentText(current)
        elif default is not None and combo.count() > default:
            combo.setCurrentIndex(default)
