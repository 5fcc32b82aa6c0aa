"""The app's dialogs: file choosers, preferences, the export options, progress while rendering,
messages. Each is a function that shows the dialog and returns what the user chose (None or
False when cancelled), so the windows and panels only decide what to do with it."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from PySide6 import QtCore, QtWidgets

import facecore as fc
from facecore.files.names import safe_stem

MESH_FILTER = "Meshes (*.obj *.ply *.stl *.off *.glb *.gltf)"
PROJECT_FILTER = "Human Factory projects (*.hfp)"
KEYS = """<table>
<tr><td><b>Left drag</b></td><td>rotate</td></tr>
<tr><td><b>Middle drag</b> / <b>Shift + left drag</b></td><td>pan</td></tr>
<tr><td><b>Wheel</b> / <b>right drag</b></td><td>zoom (towards the cursor)</td></tr>
<tr><td><b>Double-click</b> the face</td><td>orbit about that point</td></tr>
<tr><td><b>F</b> / <b>numpad .</b></td><td>frame the selection</td></tr>
<tr><td><b>O</b>, <b>Alt+wheel</b></td><td>falloff (proportional editing) on / off, its radius</td></tr>
<tr><td colspan=2><i>With the mouse over the face, plain keys are view keys even while a field has the focus</i></td></tr>
<tr><td><b>Click</b> (Vertices tool)</td><td>pick a vertex; Shift adds, Ctrl removes</td></tr>
<tr><td><b>Ctrl+Z</b> / <b>Ctrl+Shift+Z</b></td><td>undo / redo</td></tr>
<tr><td><b>Ctrl+O</b>, <b>Ctrl+S</b>, <b>Ctrl+Shift+S</b></td><td>open, save, save as</td></tr>
<tr><td><b>1</b>, <b>3</b>, <b>7</b></td><td>front, three-quarter, profile view</td></tr>
<tr><td><b>Home</b></td><td>reset the camera</td></tr>
<tr><td><b>W</b></td><td>wireframe</td></tr>
<tr><td><b>L</b>, <b>Shift+L</b></td><td>show landmarks (hover for a name), move landmarks (drag one over the face)</td></tr>
<tr><td><b>Esc</b></td><td>clear the selection</td></tr>
<tr><td><b>F1</b>, <b>F2</b>, <b>F3</b></td><td>sculpt, morph, animate workspace</td></tr>
<tr><td><b>Ctrl+F1</b></td><td>this keyboard reference</td></tr>
<tr><td colspan=2><i>Timeline (click it first)</i></td></tr>
<tr><td><b>Space</b></td><td>play / pause</td></tr>
<tr><td><b>Left</b> / <b>Right</b></td><td>one frame back / on</td></tr>
<tr><td><b>Double-click</b> a track</td><td>add a key there</td></tr>
<tr><td><b>Delete</b>, <b>Ctrl+C</b>, <b>Ctrl+V</b></td><td>delete, copy, paste keys (at the playhead)</td></tr>
<tr><td><b>Ctrl+wheel</b>, <b>+</b> / <b>-</b></td><td>zoom the time axis</td></tr>
</table>"""
BACKGROUNDS = {"dark": ("#30343b", "#596273"), "light": ("#e8e8e8", "white")}   # (bottom, top) of the gradient


# files ------------------------------------------------------------------------------------------
def _chosen(path: str) -> Path | None:
    return Path(path) if path else None


def open_path(parent, folder: Path) -> Path | None:
    """A project or a mesh to open."""
    path, _ = QtWidgets.QFileDialog.getOpenFileName(parent, "Open", str(folder),
                                                    f"{PROJECT_FILTER};;{MESH_FILTER};;All files (*)")
    return _chosen(path)


def import_path(parent, folder: Path) -> Path | None:
    path, _ = QtWidgets.QFileDialog.getOpenFileName(parent, "Import mesh", str(folder), f"{MESH_FILTER};;All files (*)")
    return _chosen(path)


def save_project_path(parent, folder: Path) -> Path | None:
    path, _ = QtWidgets.QFileDialog.getSaveFileName(parent, "Save project", str(folder / "faces.hfp"), PROJECT_FILTER)
    return _chosen(path)


def export_mesh_path(parent, folder: Path, name: str) -> Path | None:
    # the actor's name is the user's text: as a file name it must stay in the folder
    path, _ = QtWidgets.QFileDialog.getSaveFileName(parent, "Export mesh", str(folder / f"{safe_stem(name)}.ply"),
                                                    "PLY (*.ply);;OBJ (*.obj);;glTF binary (*.glb)")
    return _chosen(path)


def screenshot_path(parent, folder: Path) -> Path | None:
    path, _ = QtWidgets.QFileDialog.getSaveFileName(parent, "Screenshot of the viewport", str(folder / "face.png"),
                                                    "PNG (*.png)")
    return _chosen(path)


def gltf_path(parent, name: str) -> Path | None:
    path, _ = QtWidgets.QFileDialog.getSaveFileName(parent, "Export glTF", f"{safe_stem(name)}.glb",
                                                    "glTF binary (*.glb)")
    return _chosen(path)


# questions and messages -------------------------------------------------------------------------
def ask_save_changes(parent):
    """Save, Discard or Cancel (a QMessageBox.StandardButton)."""
    return QtWidgets.QMessageBox.question(
        parent, "Unsaved changes", "The project has unsaved changes. Save them?",
        QtWidgets.QMessageBox.Save | QtWidgets.QMessageBox.Discard | QtWidgets.QMessageBox.Cancel,
        QtWidgets.QMessageBox.Save)


def error_box(parent, title: str, message: str) -> QtWidgets.QMessageBox:
    """A message box that does not block (window-modal): a bad file never ends the session."""
    box = QtWidgets.QMessageBox(QtWidgets.QMessageBox.Warning, title, message, QtWidgets.QMessageBox.Ok, parent)
    box.setObjectName("errorBox")
    box.setAttribute(QtCore.Qt.WA_DeleteOnClose)
    box.open()
    return box


def about(parent) -> None:
    QtWidgets.QMessageBox.about(parent, "About Human Factory",
                                f"<h3>Human Factory {fc.__version__}</h3><p>Design, transform and animate "
                                "3D human faces, after Magnenat-Thalmann, Minh, de Angelis and Thalmann.</p>"
                                + fc.builtin.CREDITS_HTML)


def keyboard_reference(parent) -> None:
    QtWidgets.QMessageBox.information(parent, "Keyboard reference", KEYS)


def _ask(parent, title: str, rows, read):
    """A modal form of ``rows`` [(label, widget)] with OK and Cancel: ``read()`` (the values,
    taken while the form's widgets still exist) when accepted, else None."""
    dialog = QtWidgets.QDialog(parent)
    dialog.setWindowTitle(title)
    form = QtWidgets.QFormLayout(dialog)
    for label, widget in rows:
        form.addRow(label, widget)
    buttons = QtWidgets.QDialogButtonBox(QtWidgets.QDialogButtonBox.Ok | QtWidgets.QDialogButtonBox.Cancel)
    form.addRow(buttons)
    buttons.accepted.connect(dialog.accept)
    buttons.rejected.connect(dialog.reject)
    try:
        return read() if dialog.exec() == QtWidgets.QDialog.Accepted else None
    finally:
        dialog.deleteLater()


@dataclass(frozen=True)
class Preferences:
    """What the Preferences dialog sets: the viewport background and the autosave interval."""

    background: str          # a key of BACKGROUNDS ("dark", "light")
    autosave_minutes: float  # 0 = no autosave


def preferences(parent, current: Preferences) -> Preferences | None:
    """The preferences chosen, starting from ``current``, or None when cancelled."""
    choice = QtWidgets.QComboBox()
    choice.setObjectName("backgroundCombo")
    for name in BACKGROUNDS:
        choice.addItem(name.capitalize(), name)
    choice.setCurrentIndex(max(0, choice.findData(current.background)))
    autosave = QtWidgets.QDoubleSpinBox()
    autosave.setObjectName("autosaveMinutes")
    autosave.setRange(0.0, 120.0)
    autosave.setDecimals(1)
    autosave.setSuffix(" min")
    autosave.setSpecialValueText("off")
    autosave.setValue(current.autosave_minutes)
    autosave.setToolTip("Save the open project to a recovery file this often, for after a crash")
    rows = [("Viewport background:", choice), ("Autosave every:", autosave)]
    return _ask(parent, "Preferences", rows, lambda: Preferences(choice.currentData(), autosave.value()))


# video export -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class VideoOptions:
    """What the export dialog asks: the frame size (pixels), the camera views, the time range (s)."""

    size: tuple[int, int]
    views: tuple[str, ...]
    start: float
    end: float
    path: Path


def video_options(parent, duration: float) -> VideoOptions | None:
    """Ask for the size, views and range of a script ``duration`` s long, then the file."""
    width, height = QtWidgets.QSpinBox(), QtWidgets.QSpinBox()
    for spin, value in ((width, 480), (height, 560)):
        spin.setRange(16, 4096)
        spin.setValue(value)
    views = QtWidgets.QLineEdit("front,three-quarter")
    start, end = QtWidgets.QDoubleSpinBox(), QtWidgets.QDoubleSpinBox()
    for spin, value in ((start, 0.0), (end, duration)):
        spin.setRange(0.0, max(duration, 0.0))
        spin.setValue(value)
    chosen = _ask(parent, "Export video", [("Width:", width), ("Height:", height), ("Views:", views),
                                           ("From (s):", start), ("To (s):", end)],
                  lambda: ((width.value(), height.value()), tuple(v.strip() for v in views.text().split(",") if v.strip()),
                           start.value(), end.value()))
    if chosen is None:
        return None
    path, _ = QtWidgets.QFileDialog.getSaveFileName(parent, "Export video", "script.mp4",
                                                    "MP4 (*.mp4);;GIF (*.gif);;PNG sequence (*.png)")
    if not path:
        return None
    return VideoOptions(*chosen, Path(path))


def render_video(parent, actor: fc.Actor, script: fc.Script, path, *, fps: int, size=(480, 560), views=("front",),
                 start=0.0, end=None, partner=None) -> Path:
    """``fc.render`` under a cancellable progress dialog; the event loop keeps running between
    frames. Returns the file written; raises FaceError (cancelled, bad options)."""
    progress = QtWidgets.QProgressDialog("Rendering…", "Cancel", 0, 100, parent)
    progress.setWindowModality(QtCore.Qt.WindowModal)
    progress.setMinimumDuration(200)

    def report(done, total):
        progress.setMaximum(total)
        progress.setValue(done)
        QtWidgets.QApplication.processEvents()

    try:
        return fc.render(actor, script, path, fps=fps, size=size, views=list(views), start=start, end=end,
                         partner=partner, progress=report, cancel=progress.wasCanceled)
    finally:
        progress.close()


# audio ------------------------------------------------------------------------------------------
AUDIO_FILTER = "Audio (*.wav *.flac *.ogg *.mp3 *.m4a *.aac *.aiff *.opus)"


def audio_path(parent, folder: Path) -> Path | None:
    path, _ = QtWidgets.QFileDialog.getOpenFileName(parent, "Import audio", str(folder),
                                                    f"{AUDIO_FILTER};;All files (*)")
    return _chosen(path)


@dataclass(frozen=True)
class LipSyncOptions:
    """What the lip-sync dialog asks: which of the script's sounds, and its transcript ("" for none)."""

    sound: int
    transcript: str


def lip_sync_options(parent, sounds) -> LipSyncOptions | None:
    """Ask which sound to lip-sync and, optionally, what it says."""
    dialog = QtWidgets.QDialog(parent)
    dialog.setObjectName("lipSyncDialog")
    dialog.setWindowTitle("Lip sync from audio")
    form = QtWidgets.QFormLayout(dialog)
    which = QtWidgets.QComboBox()
    which.addItems([f"{s.name} (from {s.start:g} s, {s.duration:.1f} s long)" for s in sounds])
    transcript = QtWidgets.QLineEdit()
    transcript.setObjectName("transcriptEdit")
    transcript.setPlaceholderText("optional: what is said (aligned, more exact than recognition)")
    form.addRow("Sound:", which)
    form.addRow("Transcript:", transcript)
    buttons = QtWidgets.QDialogButtonBox(QtWidgets.QDialogButtonBox.Ok | QtWidgets.QDialogButtonBox.Cancel)
    form.addRow(buttons)
    buttons.accepted.connect(dialog.accept)
    buttons.rejected.connect(dialog.reject)
    if dialog.exec() != QtWidgets.QDialog.Accepted:
        return None
    return LipSyncOptions(which.currentIndex(), transcript.text().strip())


def task_progress(parent, label: str, name: str) -> tuple[QtWidgets.QProgressDialog, "ProgressBridge"]:
    """A window-modal progress dialog for work on another thread, and the bridge the work
    reports its fraction done through (``bridge.moved.emit(fraction)``, from any thread)."""
    progress = QtWidgets.QProgressDialog(label, "Cancel", 0, 100, parent)
    progress.setObjectName(name)
    progress.setWindowModality(QtCore.Qt.WindowModal)
    progress.setMinimumDuration(0)
    progress.setAutoClose(False)
    progress.setValue(0)
    return progress, ProgressBridge(progress)


class ProgressBridge(QtCore.QObject):
    """Carries progress from a worker thread to a progress dialog (a queued signal)."""

    moved = QtCore.Signal(float)

    def __init__(self, dialog: QtWidgets.QProgressDialog):
        super().__init__(dialog)
        self.moved.connect(lambda fraction: dialog.setValue(int(round(100 * fraction))), QtCore.Qt.QueuedConnection)
