"""Importing or opening a mesh: the face found on it, brought into the frame and into
millimetres, shown before it is added ("face found looking -Y; unit: cm -> mm; turned 90° about
X"), with Apply / Keep as it is, and "Head and neck only" for a mesh that holds a whole body.
A mesh with no face comes in in millimetres all the same, from the unit its size suggests."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc
from facecore.actor import DEFAULT_SKIN, frozen
from facecore.units import length_unit

from .widgets import QtImageView

TILE = (260, 300)   # one preview's (width, height), pixels
DECLARED_UNITS = {".glb": "m", ".gltf": "m"}   # glTF's unit is the metre, by its specification


@dataclass
class ImportedMesh:
    """A mesh file read for import.

    raw : the actor as the file has it
    framed : the same face turned into the frame and converted to mm (None when no face was
        found: ``reason`` says why, and ``in_mm`` is the mesh in mm from its unit)
    head : (raw head, framed head) when the mesh holds more than a head and neck (a whole
        body): ``crop_head``'s head and neck, as the file has it and in the frame; else None
    in_mm : with no face, the mesh scaled into mm from the unit its size (or its format)
        gives, one undoable edit (``unit``); ``raw`` itself when it is in mm already
    """
    path: Path
    raw: fc.Actor
    framed: fc.Actor | None = None
    similarity: fc.Similarity | None = None
    reason: str = ""
    head: tuple[fc.Actor, fc.Actor] | None = None
    in_mm: fc.Actor | None = None
    unit: str = "mm"

    @property
    def changes_nothing(self) -> bool:
        """The file is already in the frame, in mm, and is no body to cut: nothing to ask."""
        s = self.similarity
        return (s is not None and self.head is None and s.unit == "mm" and s.angle < 0.05
                and float(np.linalg.norm(s.translation)) < 0.5)

    def choice(self, apply: bool, head_only: bool) -> fc.Actor:
        """The actor to add: in the frame (``apply``) or as the file has it, the head and neck
        only (``head_only``, when the mesh is a body) or whole."""
        if head_only and self.head is not None:
            return self.head[1] if apply else self.head[0]
        return self.framed if apply else self.raw


def in_millimetres(actor: fc.Actor, declared: str | None = None) -> tuple[fc.Actor, str]:
    """(the actor scaled into mm, the unit it was taken to be in): ``declared`` (a format's
    unit), else the one its size suggests (``length_unit``: a head is about 2.4 interoculars of
    90 mm across). The scaling is one "similarity" edit in its history, so Undo gives the
    file's own numbers back; an actor in mm (or of no unit) comes back as it is."""
    from facecore.face.frame import UNITS

    unit = declared or length_unit(actor)
    if unit == "mm" or unit not in UNITS:
        return actor, unit
    everything = fc.Region.full(actor.n_vertices).with_source(
        {"method": "all", "label": f"no face found; unit: {unit} -> mm"})
    scaled = fc.apply_transform(actor, "similarity", everything, rotation=np.zeros(3), scale=UNITS[unit],
                                translation=np.zeros(3))
    return scaled, unit


def read_for_import(path) -> ImportedMesh:
    """Read ``path`` and look for a face on it (seconds: run it off the GUI thread). A mesh with
    no face is still imported, in mm; a file that cannot be read raises FaceError."""
    from facecore.face.head import crop_head, holds_body

    path = Path(path)
    raw = fc.load_actor(path, materials=True)
    # the face is looked for on the plain skin, as the detection was tuned on it (a file's
    # materials, ICT's black lash strips and grey eye cards, move the lids it finds)
    plain = raw.evolve(colors=frozen(np.tile(np.asarray(DEFAULT_SKIN), (raw.n_vertices, 1))))
    try:
        found = fc.detect_landmarks(plain)
        framed, similarity = fc.normalize_face(plain, landmarks=found)
    except fc.FaceError as exc:
        in_mm, unit = in_millimetres(raw, DECLARED_UNITS.get(path.suffix.lower()))
        return ImportedMesh(path, raw, reason=str(exc), in_mm=in_mm, unit=unit)
    head = None
    try:
        if holds_body(plain, found):
            # cut first, then framed: the head's own history is one similarity, as for any face
            cut, vertices = crop_head(plain, found)   # its landmarks carried over: not detected again
            head_framed = fc.normalize_face(cut)[0]
            colors = frozen(raw.colors[vertices])
            head = (cut.evolve(colors=colors), head_framed.evolve(colors=colors))
    except fc.FaceError:   # no head to cut out after all: the mesh is offered whole
        head = None
    return ImportedMesh(path, raw, framed.evolve(colors=raw.colors), similarity, head=head)


def render_front(actor: fc.Actor, tile=TILE) -> np.ndarray:
    """(H, W, 3) uint8: the actor from the front."""
    from facecore.rendering import FrameRenderer   # VTK: loaded when a preview is first shown

    with FrameRenderer(actor, tile) as renderer:
        return renderer.frame()


def render_before_after(imported: ImportedMesh, tile=TILE, head_only: bool = False) -> np.ndarray:
    """(H, 2 W, 3) uint8: the mesh from the front as the file has it, and as it will be."""
    after = imported.choice(True, head_only)
    return np.ascontiguousarray(np.concatenate([render_front(imported.raw, tile), render_front(after, tile)], axis=1))


class QtImportFaceDialog(QtWidgets.QDialog):
    """What was found on an imported mesh, before and after, with Apply / Keep as it is, and
    "Head and neck only" for a body. ``chosen`` is emitted with the actor to add (the framed
    one, or the file's own; its head and neck when that is ticked)."""

    chosen = QtCore.Signal(object)

    def __init__(self, imported: ImportedMesh, parent=None, verb: str = "Import"):
        super().__init__(parent)
        self.imported = imported
        self.setWindowTitle(f"{verb} {imported.path.name}")
        self.setObjectName("importFaceDialog")
        self.setWindowModality(QtCore.Qt.WindowModal)
        layout = QtWidgets.QVBoxLayout(self)
        text = imported.similarity.describe().replace("->", "→")
        self.summary = QtWidgets.QLabel(f"<b>{text[0].upper()}{text[1:]}</b>")
        self.summary.setWordWrap(True)
        layout.addWidget(self.summary)
        self.head_check = QtWidgets.QCheckBox("Head and neck only")
        self.head_check.setObjectName("headOnly")
        if imported.head is not None:
            kept, whole = imported.head[0].n_vertices, imported.raw.n_vertices
            self.head_check.setText(f"Head and neck only ({kept:,} of {whole:,} vertices: the mesh holds a body)")
            self.head_check.setChecked(True)   # a face editor's work is the head; a body's rest draws fits away
            self.head_check.setToolTip("Keep the head and neck and leave the rest of the body and its helper "
                                       "geometry out (facecore normalize --head)")
        else:
            self.head_check.setVisible(False)
        layout.addWidget(self.head_check)
        self.preview = QtImageView()
        self.preview.setMinimumSize(2 * TILE[0] // 2, TILE[1] // 2)
        self._tiles = {}   # head only -> the rendered after tile
        self._before = render_front(imported.raw)
        layout.addWidget(self.preview, 1)
        captions = QtWidgets.QHBoxLayout()
        self.after_caption = QtWidgets.QLabel()
        for caption in (QtWidgets.QLabel("As the file has it"), self.after_caption):
            caption.setAlignment(QtCore.Qt.AlignCenter)
            caption.setWordWrap(True)
            captions.addWidget(caption, 1)
        layout.addLayout(captions)
        buttons = QtWidgets.QDialogButtonBox()
        self.apply_button = buttons.addButton("Apply", QtWidgets.QDialogButtonBox.AcceptRole)
        self.apply_button.setToolTip("Add the face turned upright, looking forward, in millimetres "
                                     "(one undoable edit in its history)")
        self.keep_button = buttons.addButton("Keep as it is", QtWidgets.QDialogButtonBox.RejectRole)
        self.keep_button.setToolTip("Add the mesh exactly as the file has it (its own unit and pose)")
        self.apply_button.setDefault(True)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        layout.addWidget(buttons)
        self.head_check.toggled.connect(lambda on: self._show_after())
        self._show_after()
        self.resize(2 * TILE[0] + 40, TILE[1] + 160)

    @property
    def head_only(self) -> bool:
        return self.imported.head is not None and self.head_check.isChecked()

    def _show_after(self) -> None:
        """The before / after preview and the after caption, for the head-only choice shown."""
        head_only = self.head_only
        if head_only not in self._tiles:
            self._tiles[head_only] = render_front(self.imported.choice(True, head_only))
        image = np.ascontiguousarray(np.concatenate([self._before, self._tiles[head_only]], axis=1))
        h, w, _ = image.shape
        self.preview.set_image(QtGui.QImage(image.data, w, h, 3 * w, QtGui.QImage.Format_RGB888).copy())
        self.after_caption.setText(f"In the frame: {self._size_text(self.imported.choice(True, head_only))}")

    @staticmethod
    def _size_text(framed: fc.Actor) -> str:
        height = float(np.ptp(framed.points[:, 1]))
        marks = fc.detect_landmarks(framed)
        return f"{marks.interocular():.0f} mm between the outer eye corners, {height:.0f} mm high"

    def done(self, result: int) -> None:
        super().done(result)
        self.chosen.emit(self.imported.choice(result == QtWidgets.QDialog.Accepted, self.head_only))
