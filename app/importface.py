"""Importing a mesh: the face found on it, brought into the frame and into millimetres, shown
before it is added ("face found looking -Y; unit: cm -> mm; turned 90° about X"), with Apply /
Keep as it is."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc
from facecore.actor import DEFAULT_SKIN, frozen

from .widgets import QtImageView

TILE = (260, 300)   # one preview's (width, height), pixels


@dataclass
class ImportedMesh:
    """A mesh file read for import: ``raw`` as the file has it; ``framed`` the same face turned
    into the frame and converted to mm (None when no face was found, ``reason`` says why)."""
    path: Path
    raw: fc.Actor
    framed: fc.Actor | None = None
    similarity: fc.Similarity | None = None
    reason: str = ""

    @property
    def changes_nothing(self) -> bool:
        """The file is already in the frame, in mm: nothing to ask."""
        s = self.similarity
        return s is not None and s.unit == "mm" and s.angle < 0.05 and float(np.linalg.norm(s.translation)) < 0.5


def read_for_import(path) -> ImportedMesh:
    """Read ``path`` and look for a face on it (seconds: run it off the GUI thread). A mesh with
    no face is still imported, as it is; a file that cannot be read raises FaceError."""
    path = Path(path)
    raw = fc.load_actor(path, materials=True)
    # the face is looked for on the plain skin, as the detection was tuned on it (a file's
    # materials, ICT's black lash strips and grey eye cards, move the lids it finds)
    plain = raw.evolve(colors=frozen(np.tile(np.asarray(DEFAULT_SKIN), (raw.n_vertices, 1))))
    try:
        framed, similarity = fc.normalize_face(plain)
    except fc.FaceError as exc:
        return ImportedMesh(path, raw, reason=str(exc))
    return ImportedMesh(path, raw, framed.evolve(colors=raw.colors), similarity)


def render_before_after(imported: ImportedMesh, tile=TILE) -> np.ndarray:
    """(H, 2 W, 3) uint8: the mesh from the front as the file has it, and as it will be."""
    from facecore.rendering import FrameRenderer   # VTK: loaded when a preview is first shown

    tiles = []
    for actor in (imported.raw, imported.framed):
        with FrameRenderer(actor, tile) as renderer:
            tiles.append(renderer.frame())
    return np.ascontiguousarray(np.concatenate(tiles, axis=1))


class QtImportFaceDialog(QtWidgets.QDialog):
    """What was found on an imported mesh, before and after, with Apply / Keep as it is.
    ``chosen`` is emitted with the actor to add (the framed one, or the file's own)."""

    chosen = QtCore.Signal(object)

    def __init__(self, imported: ImportedMesh, parent=None):
        super().__init__(parent)
        self.imported = imported
        self.setWindowTitle(f"Import {imported.path.name}")
        self.setObjectName("importFaceDialog")
        self.setWindowModality(QtCore.Qt.WindowModal)
        layout = QtWidgets.QVBoxLayout(self)
        text = imported.similarity.describe().replace("->", "→")
        self.summary = QtWidgets.QLabel(f"<b>{text[0].upper()}{text[1:]}</b>")
        self.summary.setWordWrap(True)
        layout.addWidget(self.summary)
        self.preview = QtImageView()
        self.preview.setMinimumSize(2 * TILE[0] // 2, TILE[1] // 2)
        image = render_before_after(imported)
        h, w, _ = image.shape
        self.preview.set_image(QtGui.QImage(image.data, w, h, 3 * w, QtGui.QImage.Format_RGB888).copy())
        layout.addWidget(self.preview, 1)
        captions = QtWidgets.QHBoxLayout()
        for text in ("As the file has it", f"In the frame: {self._size_text()}"):
            caption = QtWidgets.QLabel(text)
            caption.setAlignment(QtCore.Qt.AlignCenter)
            caption.setWordWrap(True)
            captions.addWidget(caption, 1)
        layout.addLayout(captions)
        buttons = QtWidgets.QDialogButtonBox()
        self.apply_button = buttons.addButton("Apply", QtWidgets.QDialogButtonBox.AcceptRole)
        self.apply_button.setToolTip("Add the face turned upright, looking forward, in millimetres "
                                     "(one undoable edit in its history)")
        self.keep_button = buttons.addButton("Keep as it is", QtWidgets.QDialogButtonBox.RejectRole)
        self.keep_button.setToolTip("Add the mesh exactly as the file has it")
        self.apply_button.setDefault(True)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        layout.addWidget(buttons)
        self.resize(2 * TILE[0] + 40, TILE[1] + 140)

    def _size_text(self) -> str:
        framed = self.imported.framed
        height = float(np.ptp(framed.points[:, 1]))
        marks = fc.detect_landmarks(framed)
        return f"{marks.interocular():.0f} mm between the outer eye corners, {height:.0f} mm high"

    def done(self, result: int) -> None:
        super().done(result)
        accepted = result == QtWidgets.QDialog.Accepted
        self.chosen.emit(self.imported.framed if accepted else self.imported.raw)
