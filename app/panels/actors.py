"""The actor list: which actor of the project is being edited."""
from __future__ import annotations

from PySide6 import QtCore, QtWidgets

from ..widgets import signals_blocked


class QtActorList(QtWidgets.QWidget):
    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.document = document
        self.list = QtWidgets.QListWidget()
        self.list.setObjectName("actorList")
        self.import_button = QtWidgets.QPushButton("Import mesh…")
        self.import_button.setToolTip("Add a face from an OBJ, PLY, STL, OFF or GLB file as a new actor (Ctrl+I)")
        self.list.setToolTip("The project's actors: click one to edit it")
        layout = QtWidgets.QVBoxLayout(self)
        layout.addWidget(self.list)
        layout.addWidget(self.import_button)
        self.list.currentTextChanged.connect(self._on_current_text_changed)
        document.actors_changed.connect(self.refresh)
        document.current_changed.connect(self._on_current_changed)
        document.actor_changed.connect(lambda name: self.refresh())
        self.refresh()

    def refresh(self) -> None:
        with signals_blocked(self.list):
            self.list.clear()
            for name, actor in self.document.project.actors.items():
                item = QtWidgets.QListWidgetItem(name)
                item.setToolTip(f"{actor.n_vertices} vertices, {len(actor.faces)} triangles, "
                                f"{len(actor.history)} edits")
                self.list.addItem(item)
            self._select(self.document.current)

    def _select(self, name) -> None:
        items = self.list.findItems(name or "", QtCore.Qt.MatchExactly)
        if items:
            self.list.setCurrentItem(items[0])

    def _on_current_changed(self, name: str) -> None:
        with signals_blocked(self.list):
            self._select(name)

    def _on_current_text_changed(self, name: str) -> None:
        if name and name != self.document.current:
            self.document.set_current(name)
