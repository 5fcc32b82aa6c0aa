"""File ▸ New: start from a chosen built-in face (Blender's startup file), picked from thumbnails.

The thumbnails are drawn with numpy, not VTK: each vertex is splatted front-most-last into a
small image with Lambert shading, a few milliseconds for a face, so the chooser opens at once.
"""
from __future__ import annotations

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc
from facecore.topology import vertex_normals

THUMBNAIL = 112   # pixels
_THUMBNAILS: dict[str, QtGui.QImage] = {}   # built-in faces never change while the app runs


def thumbnail(actor: fc.Actor, size: int = THUMBNAIL) -> QtGui.QImage:
    """A front view of the actor, (size, size) RGB: vertex colours shaded by their normals."""
    faces = np.asarray(actor.faces)
    vertex_normal = vertex_normals(np.asarray(actor.points), faces)
    # the triangles' centres as well as the vertices: three times the samples, no gaps between them
    points = np.concatenate([actor.points, np.asarray(actor.points)[faces].mean(axis=1)])
    normal = np.concatenate([vertex_normal, vertex_normal[faces].mean(axis=1)])
    colors = np.concatenate([actor.shown_colors, np.asarray(actor.shown_colors)[faces].mean(axis=1)])
    lo, hi = points.min(axis=0), points.max(axis=0)
    scale = (size - 6) / max(hi[0] - lo[0], hi[1] - lo[1], 1e-12)
    centre = (lo + hi) / 2
    x = np.round((points[:, 0] - centre[0]) * scale + size / 2).astype(np.int64)
    y = np.round((centre[1] - points[:, 1]) * scale + size / 2).astype(np.int64)
    light = np.clip(normal @ np.array([0.3, 0.4, 0.87]), 0.0, 1.0)[:, None]
    rgb = colors * (0.25 + 0.75 * light)
    facing = normal[:, 2] > -0.2   # the back of the head would show through the splats
    order = np.argsort(points[:, 2])   # far first, so the nearest vertex is written last
    order = order[facing[order]]
    image = np.zeros((size, size, 3))
    image[:] = (0.19, 0.2, 0.23)
    for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):   # 2 x 2 splats close the gaps between vertices
        xs, ys = np.clip(x[order] + dx, 0, size - 1), np.clip(y[order] + dy, 0, size - 1)
        image[ys, xs] = rgb[order]
    data = np.ascontiguousarray(np.round(image * 255).astype(np.uint8))
    qimage = QtGui.QImage(data.data, size, size, 3 * size, QtGui.QImage.Format_RGB888)
    return qimage.copy()   # own the pixels: ``data`` goes away


class QtNewFaceDialog(QtWidgets.QDialog):
    """The built-in faces as thumbnails; double-click or OK starts a project from the chosen one."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setWindowTitle("New project")
        self.list = QtWidgets.QListWidget()
        self.list.setObjectName("newFaceList")
        self.list.setViewMode(QtWidgets.QListView.IconMode)
        self.list.setIconSize(QtCore.QSize(THUMBNAIL, THUMBNAIL))
        self.list.setMovement(QtWidgets.QListView.Static)
        self.list.setResizeMode(QtWidgets.QListView.Adjust)
        self.list.setToolTip("The face the new project starts from (double-click to start)")
        for name in fc.builtin_actors():
            actor = fc.builtin_actor(name)
            if name not in _THUMBNAILS:
                _THUMBNAILS[name] = thumbnail(actor)
            item = QtWidgets.QListWidgetItem(QtGui.QIcon(QtGui.QPixmap.fromImage(_THUMBNAILS[name])), name)
            item.setToolTip(f"{name}: {actor.n_vertices} vertices, {len(actor.landmarks)} landmarks, "
                            f"{len(actor.regions)} regions")
            self.list.addItem(item)
        self.list.setCurrentRow(0)
        self.every = QtWidgets.QCheckBox("Add the other built-in faces too")
        self.every.setToolTip("Start with every built-in face as an actor, the chosen one first")
        buttons = QtWidgets.QDialogButtonBox(QtWidgets.QDialogButtonBox.Ok | QtWidgets.QDialogButtonBox.Cancel)
        buttons.button(QtWidgets.QDialogButtonBox.Ok).setToolTip("Start the new project (Enter)")
        buttons.button(QtWidgets.QDialogButtonBox.Cancel).setToolTip("Keep the open project (Esc)")
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        self.list.itemDoubleClicked.connect(lambda item: self.accept())
        layout = QtWidgets.QVBoxLayout(self)
        layout.addWidget(QtWidgets.QLabel("Start from:"))
        layout.addWidget(self.list)
        layout.addWidget(self.every)
        layout.addWidget(buttons)
        self.resize(4 * (THUMBNAIL + 24), THUMBNAIL + 150)

    def chosen(self) -> list[str]:
        """The built-in faces to start with, the chosen one first."""
        item = self.list.currentItem()
        if item is None:
            return []
        names = [item.text()]
        if self.every.isChecked():
            names += [n for n in fc.builtin_actors() if n != names[0]]
        return names
