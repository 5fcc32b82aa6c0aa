"""The expressions panel: the library (default and the actor's own) with rendered thumbnails."""
from __future__ import annotations

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc

from ..widgets import set_tooltips, signals_blocked
from .parameters import QtParametersPanel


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
        self.list.setMinimumHeight(96)   # one row of thumbnails: the buttons below stay in view at 800 px
        self.apply_button = QtWidgets.QPushButton("Apply")
        self.new_button = QtWidgets.QPushButton("New from sliders…")
        self.rename_button = QtWidgets.QPushButton("Rename…")
        self.delete_button = QtWidgets.QPushButton("Delete")
        self.blend_with = QtWidgets.QComboBox()
        self.blend_weight = QtWidgets.QSlider(QtCore.Qt.Horizontal)
        self.blend_weight.setRange(0, 100)
        self.blend_weight.setValue(50)
        self.blend_button = QtWidgets.QPushButton("Blend")
        set_tooltips(self, {
            "apply_button": "Set the parameter sliders to the chosen expression (double-click does too)",
            "new_button": "Save the current parameter sliders as a new expression of the actor",
            "rename_button": "Rename the chosen expression",
            "delete_button": "Delete the chosen expression from the actor",
            "blend_with": "The second expression of the blend",
            "blend_weight": "How much of the second expression: left the chosen one, right the second",
            "blend_button": "Set the sliders to the blend of the two expressions",
        })
        buttons = QtWidgets.QGridLayout()
        buttons.addWidget(self.apply_button, 0, 0)
        buttons.addWidget(self.new_button, 0, 1)
        buttons.addWidget(self.rename_button, 1, 0)
        buttons.addWidget(self.delete_button, 1, 1)
        # the blend's weight on a row of its own: beside the second expression's list and the
        # button it was squeezed to 25 px in the 240 px column of a 1280 x 800 window
        blend = QtWidgets.QGridLayout()
        blend.addWidget(QtWidgets.QLabel("with"), 0, 0)
        blend.addWidget(self.blend_with, 0, 1)
        blend.addWidget(self.blend_button, 0, 2)
        blend.addWidget(self.blend_weight, 1, 0, 1, 3)
        blend.setColumnStretch(1, 1)
        self.blend_weight.setMinimumWidth(120)
        layout = QtWidgets.QVBoxLayout(self)
        layout.addWidget(self.list, 1)
        layout.addLayout(buttons)
        layout.addLayout(blend)
        self._thumbs: dict[tuple, QtGui.QIcon] = {}
        # every item has an icon of the thumbnails' size from the start: a list in icon mode
        # does not update where its items are hit when an icon arrives and makes an item
        # taller, so clicks on every other row of thumbnails (E, O, MBP, ...) selected nothing
        blank = QtGui.QPixmap(self.list.iconSize())
        blank.fill(QtCore.Qt.transparent)
        self._blank = QtGui.QIcon(blank)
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
                item.setIcon(self._thumbs.get(self._thumb_key(name, expression), self._blank))
                self.list.addItem(item)
                self.blend_with.addItem(name)
            if current:
                found = self.list.findItems(current, QtCore.Qt.MatchExactly)
                if found:
                    self.list.setCurrentItem(found[0])
        self._pending = [n for n, e in library.items() if self._thumb_key(n, e) not in self._thumbs]
        if self._pending and self.document.actor is not None and self.isVisible():
            self._timer.start()

    def showEvent(self, event) -> None:
        super().showEvent(event)
        # thumbnails are rendered once the list is seen: at start-up, in the Sculpt workspace, a
        # render per turn of the event loop for the hidden Animate dock made the window sluggish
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
