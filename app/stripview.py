"""The strip view under the morph workspace's viewport: the inbetweens from 0 to 100 % in one
row, rendered offscreen."""
from __future__ import annotations

import numpy as np
from PySide6 import QtCore, QtGui

import facecore as fc

from .widgets import QtImageView

TILE = (200, 240)   # one inbetween's (width, height), pixels


def render_strip(actors, tile=TILE) -> np.ndarray:
    """The actors rendered offscreen side by side, left to right, one camera for all that shows
    every whole head: an (H, W * len(actors), 3) uint8 image."""
    from facecore.rendering import FrameRenderer   # VTK: loaded when a strip is first shown

    first = actors[0]
    with FrameRenderer(first, tile) as renderer:
        # whole heads: one camera that holds every inbetween (B may be the larger head)
        lo = np.min([actor.points.min(axis=0) for actor in actors], axis=0)
        hi = np.max([actor.points.max(axis=0) for actor in actors], axis=0)
        first_size = float(np.linalg.norm(np.ptp(first.points, axis=0)))
        renderer.focus((lo + hi) / 2, 1.45 * first_size / max(float(np.linalg.norm(hi - lo)), 1e-12))
        tiles = []
        for actor in actors:
            renderer.set_colors(actor.shown_colors)
            tiles.append(renderer.frame(actor.points))
    return np.ascontiguousarray(np.concatenate(tiles, axis=1))


class QtStripView(QtImageView):
    """Shows ``render_strip`` of a list of actors; hidden while there is none."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("stripView")
        self.setMinimumHeight(80)
        self.setStyleSheet("background: #2b2d31; color: #c0c0c0")
        self.setToolTip("The inbetweens from A (0 %) to B (100 %)")
        self.labels: list[str] = []
        self.hide()

    def show_actors(self, actors: list[fc.Actor] | None, labels: list[str] | None = None) -> None:
        """Render and show ``actors`` (None or empty: clear and hide), each tile with its label
        (the morph's percentage) along its bottom edge."""
        if not actors:
            self.set_image(None)
            self.hide()
            return
        image = render_strip(actors)
        h, w, _ = image.shape
        picture = QtGui.QImage(image.data, w, h, 3 * w, QtGui.QImage.Format_RGB888).copy()
        if labels:
            tile = w // len(actors)
            painter = QtGui.QPainter(picture)
            font = painter.font()
            font.setPixelSize(max(12, h // 12))
            font.setBold(True)
            painter.setFont(font)
            painter.setPen(QtGui.QColor("#f0f0f0"))
            for k, label in enumerate(labels):
                painter.drawText(QtCore.QRect(k * tile, h - h // 8, tile, h // 8), QtCore.Qt.AlignCenter, label)
            painter.end()
        self.labels = list(labels or [])
        self.set_image(picture)
        self.show()

    def height_for_width(self, width: int) -> int:
        """The height that shows the strip whole at ``width`` pixels (at least the minimum)."""
        if self.image is None:
            return self.minimumHeight()
        return max(self.minimumHeight(), -(-width * self.image.height() // self.image.width()))
