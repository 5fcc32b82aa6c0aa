"""The app's settings and the recently opened files."""
from __future__ import annotations

import os
from pathlib import Path

from PySide6 import QtCore, QtWidgets

MAX_RECENT = 8


def settings() -> QtCore.QSettings:
    """The app's settings; $HUMANFACTORY_SETTINGS names an INI file instead (tests use it)."""
    path = os.environ.get("HUMANFACTORY_SETTINGS")
    if path:
        return QtCore.QSettings(path, QtCore.QSettings.IniFormat)
    return QtCore.QSettings("HumanFactory", "Human Factory")


class RecentFiles(QtCore.QObject):
    """The last ``MAX_RECENT`` files opened or saved (newest first, kept in the settings) and the
    "Open Recent" menu that lists them."""

    chosen = QtCore.Signal(str)      # a path picked from the menu

    def __init__(self, menu: QtWidgets.QMenu, parent=None):
        super().__init__(parent)
        self.menu = menu
        self.refresh_menu()

    def paths(self) -> list[str]:
        value = settings().value("recent", [])
        return [value] if isinstance(value, str) else list(value or [])

    def add(self, path) -> None:
        path = str(Path(path).resolve())
        recent = [path] + [p for p in self.paths() if p != path]
        settings().setValue("recent", recent[:MAX_RECENT])
        self.refresh_menu()

    def last_folder(self) -> Path:
        """Where file dialogs start: the folder of the newest file, else the working directory."""
        recent = self.paths()
        return Path(recent[0]).parent if recent else Path.cwd()

    def refresh_menu(self) -> None:
        self.menu.clear()
        for path in self.paths():
            action = self.menu.addAction(Path(path).name)
            action.setToolTip(path)
            action.triggered.connect(lambda checked=False, p=path: self.chosen.emit(p))
        self.menu.setEnabled(bool(self.paths()))
