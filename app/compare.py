"""The comparison view: a second viewport beside the main one, sharing its camera, that shows
another actor of the project."""
from __future__ import annotations

from PySide6 import QtGui, QtWidgets

from .viewport import QtViewport


class CompareView:
    """Owns the "Compare side by side" action, the "Compare with" menu and the second viewport
    (created in ``splitter`` when the action is checked, closed when it is unchecked)."""

    def __init__(self, window: QtWidgets.QMainWindow, document, viewport: QtViewport, splitter: QtWidgets.QSplitter):
        self.window, self.document, self.viewport, self.splitter = window, document, viewport, splitter
        self.view: QtViewport | None = None
        self.target: str | None = None     # the actor to compare with (None: the first other one)
        self.action = QtGui.QAction("&Compare side by side", window)
        self.action.setCheckable(True)
        self.action.setObjectName("actionCompare")
        self.action.toggled.connect(self.set_compare)
        self.menu = QtWidgets.QMenu("Compare &with", window)
        self.group = QtGui.QActionGroup(window)
        document.actors_changed.connect(self.refresh_menu)

    def set_compare(self, on: bool) -> None:
        if on and self.view is None:
            self.view = QtViewport(self.window)
            self.view.set_background(*self.viewport.background)
            self.splitter.addWidget(self.view)
            self.view.plotter.renderer.camera = self.viewport.plotter.renderer.camera
            self.viewport.plotter.iren.interactor.AddObserver(
                "InteractionEvent", lambda *a: self.view and self.view.plotter.render())
            self.refresh()
        elif not on and self.view is not None:
            self.view.close()
            self.view.setParent(None)
            self.view = None

    def refresh(self) -> None:
        """Show the target actor again (the project or the edited actor changed); nothing when off."""
        if self.view is None:
            return
        actors = self.document.project.actors
        target = actors.get(self.target) if self.target != self.document.current else None
        if target is None:
            others = [a for n, a in actors.items() if n != self.document.current]
            target = others[0] if others else self.document.actor
        self.view.show_actor(target, reset_camera=False)

    def compare_with(self, name: str) -> None:
        """Show actor ``name`` in the comparison view (turning it on)."""
        self.target = name
        if not self.action.isChecked():
            self.action.setChecked(True)
        else:
            self.refresh()

    def refresh_menu(self) -> None:
        self.menu.clear()
        for name in self.document.project.actors:
            action = self.menu.addAction(name)
            action.setCheckable(True)
            action.setChecked(name == self.target)
            self.group.addAction(action)
            action.triggered.connect(lambda checked=False, n=name: self.compare_with(n))

    def close(self) -> None:
        if self.view is not None:
            self.view.close()
