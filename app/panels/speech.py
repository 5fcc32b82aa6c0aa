"""The speech bar: a typed sentence becomes the script's speech track from the playhead; or
the script's sound does (Lip sync from audio, which the script panel runs)."""
from __future__ import annotations

from PySide6 import QtCore, QtWidgets

import facecore as fc

from ..widgets import set_tooltips


class QtSpeechBar(QtWidgets.QWidget):
    """A line edit and a Say button; the sentence's visemes replace the 'speech' track."""

    error = QtCore.Signal(str)
    lip_sync_requested = QtCore.Signal()

    def __init__(self, document, script, timeline, parent=None):
        super().__init__(parent)
        self.document = document
        self.script = script              # () -> the fc.Script being edited
        self.timeline = timeline
        self.say_edit = QtWidgets.QLineEdit()
        self.say_edit.setObjectName("sayEdit")
        self.say_edit.setPlaceholderText("a sentence to say")
        self.say_button = QtWidgets.QPushButton("Say")
        self.lip_sync_button = QtWidgets.QPushButton("Lip sync from audio…")
        self.lip_sync_button.setObjectName("lipSyncButton")
        self.lip_sync_button.setToolTip("make the speech track from the script's sound (File ▸ Import audio…, "
                                        "or drop a file on the timeline)")
        set_tooltips(self, {
            "say_edit": "A sentence to say: it becomes the speech track from the playhead (Enter)",
            "say_button": "Turn the sentence into visemes on the speech track (Enter)",
        })
        layout = QtWidgets.QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(QtWidgets.QLabel("Say:"))
        layout.addWidget(self.say_edit, 1)
        layout.addWidget(self.say_button)
        layout.addWidget(self.lip_sync_button)
        self.say_button.clicked.connect(self.say)
        self.lip_sync_button.clicked.connect(self.lip_sync_requested)
        self.say_edit.returnPressed.connect(self.say)

    def say(self) -> None:
        text = self.say_edit.text().strip()
        if not text:
            return
        try:
            keys = fc.speech_track(text, start=self.timeline.time)
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return
        self.document.set_script(self.script().with_track("speech", keys), f"Say {text!r}")
