"""The strip view under the morph workspace's viewport: the inbetweens from 0 to 100 % in one
row, rendered offscreen."""
from __future__ import annotations

import numpy as np
from PySide6 import QtGui

import facecore as fc

from .widgets import QtImageView

TILE = (200, 240)   # one inbetween's (width, height), pixels


def render_strip(actors, tile=TILE) -> np.ndarray:
    """The actors rendered offscreen side by side, left to right, one camera for all (set on the
    first actor's face): an (H, W * len(actors), 3) uint8 image."""
    from facecore.rendering import FrameRenderer   # VTK: loaded when a strip is first shown

    first = actors[0]
    with FrameRenderer(first, tile) as renderer:
        if "nose_tip" in first.landmarks:   # the faces, not the necks
            renderer.focus(first.points[first.landmarks["nose_tip"]] - [0, 15, 0], 2.2)
        tiles = []
        for actor in actors:
            renderer.set_colors(actor.colors)
            tiles.append(renderer.frame(actor.points))
    return np.ascontiguousarray(np.concatenate(tiles, axis=1))


class QtStripView(QtImageView):
    """Shows ``render_strip`` of a list of actors; hidden while there is none."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("stripView")
        self.setMinimumHeight(160)
        self.setStyleSheet("background: #2b2d31; color: #c0c0c0")
        self.hide()

    def show_actors(self, actors: list[fc.Actor] | None) -> None:
        """Render and show ``actors`` (None or empty: clear and hide)."""
        if not actors:
            self.set_image(None)
            self.hide()
            return
        image = render_strip(actors)
        h, w, _ = image.shape
        self.set_image(QtGui.QImage(image.data, w, h, 3 * w, QtGui.QImage.Format_RGB888).copy())
        self.show()
