"""The script panel: the timeline and curves with the transport above them, the key editor and
the speech bar below, the partner actor for inbetweens, the plain-text view and the export
buttons, and the script's sounds (imported or dropped, played in sync, lip-synced). Playback
timing (``app.playback``), sound (``app.audio``), the partner blend (``app.partner``), key
editing (``keys``), speech (``speech``) and the dialogs (``app.dialogs``) live in their own
modules."""
from __future__ import annotations

from pathlib import Path

from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc

from .. import dialogs
from ..audio import QtSoundPlayer
from ..partner import PartnerBlend
from ..playback import PlaybackClock
from ..progress import close_progress, open_progress, show_fraction
from ..timeline import QtCurveView, QtTimeline
from ..widgets import refill_combo, set_tooltips, signals_blocked
from .expressions import QtExpressionsPanel
from .keys import QtKeyEditor
from .parameters import QtParametersPanel
from .speech import QtSpeechBar


class QtScriptPanel(QtWidgets.QWidget):
    """The script level: timeline and curves, key properties, transport, speech, the partner
    actor for inbetweens, the plain-text view, export."""

    frame_ready = QtCore.Signal(object, object)   # (fc.Actor being played, (V, 3) points)
    status = QtCore.Signal(str)
    error = QtCore.Signal(str)

    def __init__(self, document, expressions: QtExpressionsPanel, parameters: QtParametersPanel, parent=None):
        super().__init__(parent)
        self.setObjectName("scriptPanel")
        self.document = document
        self.expressions = expressions
        self.parameters = parameters
        self.partner = PartnerBlend(document.jobs, self)
        self.partner_progress: QtWidgets.QProgressDialog | None = None   # open while Turn into registers
        self._player: fc.Player | None = None
        self._script: fc.Script | None = None
        self.timeline = QtTimeline()
        self.curves = QtCurveView(self.timeline)
        self.clock = PlaybackClock(lambda: self.script().duration, self)
        self.sound = QtSoundPlayer(self)
        self.lip_sync_job = None

        self.play_button = QtWidgets.QPushButton("Play")
        self.play_button.setObjectName("playButton")
        self.stop_button = QtWidgets.QPushButton("Stop")
        self.loop_check = QtWidgets.QCheckBox("Loop")
        self.fps_spin = QtWidgets.QSpinBox()
        self.fps_spin.setRange(1, 120)
        self.fps_spin.setValue(25)
        self.fps_spin.setSuffix(" fps")
        self.time_label = QtWidgets.QLabel("0.00 s")
        self.time_label.setMinimumWidth(90)
        self.keys = QtKeyEditor(self.timeline, expressions, parameters)
        self.speech = QtSpeechBar(document, self.script, self.timeline)
        self.partner_combo = QtWidgets.QComboBox()
        self.partner_combo.setObjectName("partnerCombo")
        # one row for the transport, speech and partner: the dock then fits a 1280 x 800 window
        transport = QtWidgets.QHBoxLayout()
        for widget in (self.play_button, self.stop_button, self.loop_check, self.fps_spin, self.time_label):
            transport.addWidget(widget)
        transport.addWidget(self.speech, 1)
        transport.addWidget(QtWidgets.QLabel("Turn into:"))
        transport.addWidget(self.partner_combo)

        self.text = QtWidgets.QPlainTextEdit()
        self.text.setObjectName("scriptText")
        self.text.setFont(QtGui.QFontDatabase.systemFont(QtGui.QFontDatabase.FixedFont))
        self.apply_text_button = QtWidgets.QPushButton("Apply text")
        self.export_video_button = QtWidgets.QPushButton("Export video…")
        self.export_gltf_button = QtWidgets.QPushButton("Export glTF…")
        set_tooltips(self, {
            "play_button": "Play the script from the playhead, or pause it (Space in the timeline)",
            "stop_button": "Stop and go back to the start",
            "loop_check": "Start again from the beginning at the end",
            "fps_spin": "Frames per second of playback and of exported videos",
            "partner_combo": "The actor this one turns into along the 'actor' track's l keys",
            "apply_text_button": "Read the script text on the left into the timeline (undoable)",
            "export_video_button": "Render the script to a video, GIF or PNG sequence",
            "export_gltf_button": "Export the animated face as glTF with its keys",
        })
        text_side = QtWidgets.QVBoxLayout()
        text_side.addWidget(self.text, 1)
        text_buttons = QtWidgets.QHBoxLayout()
        for widget in (self.apply_text_button, self.export_video_button, self.export_gltf_button):
            text_buttons.addWidget(widget)
        text_side.addLayout(text_buttons)

        left = QtWidgets.QWidget()
        left_layout = QtWidgets.QVBoxLayout(left)
        left_layout.setContentsMargins(0, 0, 0, 0)
        left_layout.addLayout(transport)
        left_layout.addWidget(self.timeline, 2)
        left_layout.addWidget(self.curves, 1)
        left_layout.addWidget(self.keys)
        right = QtWidgets.QWidget()
        right.setLayout(text_side)
        splitter = QtWidgets.QSplitter()
        splitter.addWidget(left)
        splitter.addWidget(right)
        splitter.setStretchFactor(0, 3)
        splitter.setStretchFactor(1, 1)
        layout = QtWidgets.QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(splitter)

        self.timeline.script_edited.connect(lambda script, what: self.document.set_script(script, what))
        self.timeline.time_changed.connect(self._on_time)
        self.timeline.play_toggled.connect(self.toggle_play)
        self.clock.ticked.connect(self._on_tick)
        self.clock.ended.connect(self._on_end)
        self.clock.playing_changed.connect(lambda on: self.play_button.setText("Pause" if on else "Play"))
        self.keys.error.connect(self.error)
        self.speech.error.connect(self.error)
        self.speech.lip_sync_requested.connect(self.lip_sync_dialog)
        self.timeline.audio_dropped.connect(self.import_audio)
        self.partner.ready.connect(self._on_partner_ready)
        self.partner.failed.connect(self._on_partner_failed)
        self.partner.progressed.connect(lambda fraction: show_fraction(self.partner_progress, fraction))
        self.partner.cancelled.connect(self._on_partner_cancelled)
        self.play_button.clicked.connect(self.toggle_play)
        self.stop_button.clicked.connect(self.stop)
        self.fps_spin.valueChanged.connect(self._on_fps)
        self.loop_check.toggled.connect(lambda on: setattr(self.clock, "loop", on))
        self.apply_text_button.clicked.connect(self.apply_text)
        self.partner_combo.currentTextChanged.connect(self.choose_partner)
        self.export_video_button.clicked.connect(self.export_video_dialog)
        self.export_gltf_button.clicked.connect(self.export_gltf_dialog)
        document.script_changed.connect(lambda name: self.reload())
        document.actors_changed.connect(self._refresh_partners)
        document.current_changed.connect(lambda name: self._actor_changed())
        document.actor_changed.connect(lambda name: name == document.current and self._actor_changed())
        self._refresh_partners()
        self.reload()

    # model ----------------------------------------------------------------------------------
    def script(self) -> fc.Script:
        """The document's script, parsed once per change (playback asks every frame)."""
        if self._script is None:
            self._script = self.document.script()
        return self._script

    @property
    def blend(self) -> fc.ActorBlend | None:
        """The blend to the partner actor that the 'actor' track keys, when one is chosen and ready."""
        return self.partner.blend

    def reload(self) -> None:
        self._script = None
        script = self.script()
        self.timeline.set_script(script)
        self.sound.set_sounds(script.sounds)
        text = script.to_text()
        if self.text.toPlainText() != text:
            with signals_blocked(self.text):
                self.text.setPlainText(text)
        self._player = None
        self.curves.update()
        self.show_frame()

    def _actor_changed(self) -> None:
        self._player = None
        self.partner.clear()
        self._close_partner_progress()
        with signals_blocked(self.partner_combo):
            self.partner_combo.setCurrentIndex(0)
        self._refresh_partners()
        self.curves.library = self.expressions.library()
        self.curves.update()

    def _refresh_partners(self) -> None:
        refill_combo(self.partner_combo, ["(nobody)"] + [n for n in self.document.project.actors
                                                          if n != self.document.current], 0)

    def choose_partner(self, name: str, wait: bool = False) -> None:
        """Turn the edited actor into actor ``name`` as the 'actor' track keys l (no such actor:
        nobody); ``wait`` blocks until the blend is ready. A registration shows its progress
        with Cancel (a minute for ICT onto a scan); a morph of the two prepared already (in the
        Morph workspace, or saved in the project) is reused."""
        self.partner.clear()
        self._close_partner_progress()
        self._player = None
        actors = self.document.project.actors
        if name not in actors or self.document.actor is None:
            self.show_frame()
            return
        a, b = self.document.actor, actors[name]
        label = f"Preparing {a.name} → {b.name}…"
        self.status.emit(label)
        self.partner_progress = open_progress(self, label, self.partner.cancel)
        try:   # the inbetween actor the playhead shows first is made in the background too
            warm = (fc.Player(a, self.script()).values_at(self.timeline.time)[1],)
        except fc.FaceError:
            warm = ()
        self.partner.prepare(a, b, wait, reuse=self.document.reusable_morph(a, b), warm=warm)

    def _close_partner_progress(self) -> None:
        close_progress(self.partner_progress)
        self.partner_progress = None

    def _on_partner_ready(self, blend) -> None:
        self._close_partner_progress()
        self._player = None
        self.document.remember_morph(blend.morph)   # Prepare, compose and the next Turn into reuse it
        a, b = self.partner.pair
        self.status.emit(f"{a.name} turns into {b.name} as the 'actor' track keys l")
        self.show_frame()

    def _on_partner_failed(self, message: str) -> None:
        self._close_partner_progress()
        self._reset_partner_combo()
        self.error.emit(message)

    def _on_partner_cancelled(self) -> None:
        self._close_partner_progress()
        self._reset_partner_combo()
        self.status.emit("Turn into cancelled")
        self.show_frame()

    def _reset_partner_combo(self) -> None:
        """Back to (nobody): no blend was made."""
        with signals_blocked(self.partner_combo):
            self.partner_combo.setCurrentIndex(0)

    def player(self) -> fc.Player | None:
        actor = self.document.actor
        if actor is None:
            return None
        if self._player is None:
            self._player = fc.Player(actor, self.script(), partner=self.blend)
        return self._player

    # frames ----------------------------------------------------------------------------------
    def show_frame(self, time_: float | None = None) -> None:
        player = self.player()
        if player is None:
            return
        t = self.timeline.time if time_ is None else time_
        try:
            actor = player.actor_at(t)
            values, _ = player.values_at(t, actor)
            points = fc.apply_parameters(actor, values, clamp=True)
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return
        self.parameters.set_values({k: x for k, x in values.items() if k in fc.AMA_PROCEDURES}, emit=False)
        self.frame_ready.emit(actor, points)

    def _on_time(self, t: float) -> None:
        self.time_label.setText(f"{t:.2f} s")
        self.curves.update()
        if not self.clock.playing:
            self.show_frame(t)

    def _on_fps(self, fps: int) -> None:
        self.timeline.fps = float(fps)
        self.clock.set_fps(fps)

    @property
    def playing(self) -> bool:
        return self.clock.playing

    def toggle_play(self) -> None:
        if self.clock.playing:
            self.pause()
        else:
            self.play()

    def play(self) -> None:
        if self.player() is None:
            return
        duration = self.script().duration
        if duration <= 0:   # nothing to play: say so, not a Play that does nothing
            self.status.emit("the script is empty: double-click a track to add a key, type the script and "
                             "Apply text, or Say a sentence")
            return
        start = self.timeline.time if self.timeline.time < duration else 0.0
        self.clock.play(start)
        self.sound.sync(start, True)
        if self.script().sounds and not self.sound.available:
            self.status.emit(self.sound.message)

    def pause(self) -> None:
        self.clock.pause()
        self.sound.sync(self.timeline.time, False)

    def stop(self) -> None:
        self.pause()
        self.timeline.set_time(0.0)

    def _on_tick(self, t: float) -> None:
        self.timeline.set_time(t, emit=False)
        self.time_label.setText(f"{t:.2f} s")
        self.curves.update()
        self.sound.sync(t, True)   # the frames' clock leads: a sound that drifted is moved back
        self.show_frame(t)
        silent = "" if self.sound.available or not self.script().sounds else f"; {self.sound.message}"
        self.status.emit(f"playing at {self.clock.rate} fps (script {self.clock.fps} fps){silent}")

    def _on_end(self, duration: float) -> None:
        self.timeline.set_time(duration, emit=False)
        self.sound.stop()
        self.show_frame(duration)

    # editing ---------------------------------------------------------------------------------
    def apply_text(self) -> None:
        try:
            script = fc.Script.from_text(self.text.toPlainText())
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return
        # the text holds the keys only: the sounds stay
        self.document.set_script(script.with_sounds(self.script().sounds), "Edit the script's text")

    # sounds -----------------------------------------------------------------------------------
    def import_audio(self, path, start: float | None = None) -> bool:
        """Add the audio file at ``path`` to the script, starting at ``start`` (default: the
        playhead); one undo step."""
        start = self.timeline.time if start is None else float(start)
        try:
            sound = fc.Sound.from_file(path, start=start)
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return False
        script = self.script()
        self.document.set_script(script.with_sounds(script.sounds + (sound,)), f"Import audio {sound.name}")
        self.status.emit(f"{sound.name}: {sound.duration:.2f} s from {start:g} s")
        return True

    def import_audio_dialog(self) -> None:
        path = dialogs.audio_path(self, Path.home())
        if path:
            self.import_audio(path)

    def lip_sync_dialog(self) -> None:
        sounds = self.script().sounds
        if not sounds:
            self.error.emit("the script has no sound: File ▸ Import audio…, or drop an audio file on the timeline")
            return
        options = dialogs.lip_sync_options(self, sounds)
        if options is not None:
            self.lip_sync(options.sound, options.transcript)

    def lip_sync(self, index: int = 0, transcript: str = "", wait: bool = False) -> None:
        """Make the speech track from the script's sound ``index`` (aligned to ``transcript``
        when given) off the GUI thread, under a progress dialog with Cancel; one undo step.
        ``wait`` blocks until done (scripts and tests)."""
        sound = self.script().sounds[index]
        progress, bridge = dialogs.task_progress(self, f"Lip sync of {sound.name}…", "lipSyncProgress")

        def work(cancelled):
            return fc.speech_from_audio(sound, transcript or None, start=sound.start, progress=bridge.moved.emit,
                                        cancel=cancelled)

        def done(keys):
            progress.close()
            self.lip_sync_job = None
            self.document.set_script(self.script().with_track("speech", keys), f"Lip sync from {sound.name}")
            self.status.emit(f"lip sync of {sound.name}: {len(keys)} keys")

        def failed(message):
            progress.close()
            self.lip_sync_job = None
            self.error.emit(message)

        job = self.lip_sync_job = self.document.jobs.start(work, done, failed, lambda: failed("lip sync was cancelled"))
        progress.canceled.connect(job.cancel)
        job.progress_dialog = progress
        if wait:
            job.wait_delivered()

    # export -----------------------------------------------------------------------------------
    def export_video(self, path, size=(480, 560), views=("front",), start=0.0, end=None) -> Path | None:
        """Render the script with a cancellable progress dialog; the file written, or None."""
        actor = self.document.actor
        if actor is None:
            return None
        try:
            written = dialogs.render_video(self, actor, self.script(), path, fps=self.fps_spin.value(), size=size,
                                           views=views, start=start, end=end, partner=self.blend)
        except fc.FaceError as exc:
            self.error.emit(str(exc))
            return None
        self.status.emit(f"wrote {written}")
        return written

    def export_video_dialog(self) -> None:
        options = dialogs.video_options(self, self.script().duration)
        if options is not None:
            self.export_video(options.path, options.size, options.views, options.start, options.end)

    def export_gltf_dialog(self) -> None:
        actor = self.document.actor
        if actor is None:
            return
        path = dialogs.gltf_path(self, actor.name)
        if path:
            try:
                fc.export_gltf(actor, path, self.script(), fps=self.fps_spin.value())
                self.status.emit(f"wrote {path}")
            except fc.FaceError as exc:
                self.error.emit(str(exc))
