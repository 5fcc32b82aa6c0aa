"""Named regions of the edited actor: create from the selection, rename, delete, select."""
from __future__ import annotations

from PySide6 import QtCore, QtWidgets

import facecore as fc

from ..widgets import signals_blocked


class QtRegionsPanel(QtWidgets.QWidget):
    error = QtCore.Signal(str)

    def __init__(self, document, parent=None):
        super().__init__(parent)
        self.document = document
        self.list = QtWidgets.QListWidget()
        self.list.setObjectName("regionList")
        self.list.setEditTriggers(QtWidgets.QAbstractItemView.DoubleClicked | QtWidgets.QAbstractItemView.EditKeyPressed)
        self.new_button = QtWidgets.QPushButton("New from selection")
        self.select_button = QtWidgets.QPushButton("Select")
        self.rename_button = QtWidgets.QPushButton("Rename")
        self.delete_button = QtWidgets.QPushButton("Delete")
        self.new_button.setToolTip("Name the current selection as a region of the actor (undoable)")
        self.select_button.setToolTip("Make the chosen region the selection (double-click renames)")
        self.rename_button.setToolTip("Rename the chosen region (F2 or double-click in the list)")
        self.delete_button.setToolTip("Delete the chosen region from the actor (undoable)")
        self.list.setToolTip("The actor's named regions with their vertex counts")
        buttons = QtWidgets.QGridLayout()
        buttons.addWidget(self.new_button, 0, 0, 1, 2)
        buttons.addWidget(self.select_button, 1, 0)
        buttons.addWidget(self.rename_button, 1, 1)
        buttons.addWidget(self.delete_button, 2, 0, 1, 2)
        layout = QtWidgets.QVBoxLayout(self)
        layout.addWidget(self.list)
        layout.addLayout(buttons)
        self.new_button.clicked.connect(self.new_from_selection)
        self.select_button.clicked.connect(self.select_current)
        self.rename_button.clicked.connect(lambda: self.list.currentItem() and self.list.editItem(self.list.currentItem()))
        self.delete_button.clicked.connect(self.delete_current)
        self.list.itemChanged.connect(self._on_item_renamed)
        document.current_changed.connect(lambda name: self.refresh())
        document.actor_changed.connect(lambda name: self.refresh())
        self.refresh()

    def refresh(self) -> None:
        actor = self.document.actor
        current = self.current_name()
        with signals_blocked(self.list):
            self.list.clear()
            if actor is None:
                return
            for name, region in actor.regions.items():
                item = QtWidgets.QListWidgetItem(f"{name}")
                item.setData(QtCore.Qt.UserRole, name)
                item.setToolTip(f"{len(region)} vertices{'' if region.is_hard else ', soft'}")
                item.setText(f"{name}  ({len(region)})")
                item.setFlags(item.flags() | QtCore.Qt.ItemIsEditable)
                self.list.addItem(item)
                if name == current:
                    self.list.setCurrentItem(item)

    def current_name(self) -> str | None:
        item = self.list.currentItem()
        return item.data(QtCore.Qt.UserRole) if item is not None else None

    def new_from_selection(self, name: str | None = None) -> None:
        selection = self.document.selection
        if selection is None:
            self.error.emit("select some vertices first")
            return
        if not name:
            name, ok = QtWidgets.QInputDialog.getText(self, "New region", "Name of the region:",
                                                      text=self._free_name("region"))
            if not ok:
                return
        try:
            self.document.add_region(name, selection)
        except fc.FaceError as exc:
            self.error.emit(str(exc))

    def _free_name(self, base: str) -> str:
        actor = self.document.actor
        name, k = base, 1
        while actor is not None and name in actor.regions:
            k += 1
            name = f"{base} {k}"
        return name

    def select_current(self) -> None:
        name = self.current_name()
        if name is not None:
            self.document.set_selection(fc.select_region(self.document.actor, name))

    def delete_current(self) -> None:
        name = self.current_name()
        if name is not None:
            self.document.delete_region(name)

    def _on_item_renamed(self, item) -> None:
        old = item.data(QtCore.Qt.UserRole)
        new = item.text().split("  (")[0].strip()
        try:
            self.document.rename_region(old, new)
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            self.refresh()
