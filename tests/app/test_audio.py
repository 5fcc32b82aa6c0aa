"""Sounds in the editor: import and drop, the waveform that scrubs, playback in sync (through
the players' positions: there is no sound card under Xvfb), lip sync with progress and
cancel, and the sound kept in the saved project. Voices are espeak-ng's (tests/voice.py)."""
import sys
from pathlib import Path

import pytest
from PySide6 import QtCore, QtGui, QtMultimedia, QtWidgets

import facecore as fc

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from voice import say  # noqa: E402

HELLO = "Hello, I am Bruno."


@pytest.fixture
def animating(window):
    window.set_workspace("animate")
    return window


@pytest.fixture
def voice_file(tmp_path):
    path = tmp_path / "hello.wav"
    path.write_bytes(say(HELLO).wav(pad=0.3))
    return path


def drop(widget, path, x):
    """A real drop event of the file at ``path`` at ``x`` pixels on ``widget``."""
    mime = QtCore.QMimeData()
    mime.setUrls([QtCore.QUrl.fromLocalFile(str(path))])
    point = QtCore.QPointF(x, widget.height() / 2)
    for kind in (QtCore.QEvent.DragEnter, QtCore.QEvent.DragMove):
        cls = QtGui.QDragEnterEvent if kind == QtCore.QEvent.DragEnter else QtGui.QDragMoveEvent
        event = cls(point, QtCore.Qt.CopyAction, mime, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier)
        QtWidgets.QApplication.sendEvent(widget, event)
        assert event.isAccepted()
    event = QtGui.QDropEvent(point, QtCore.Qt.CopyAction, mime, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier)
    QtWidgets.QApplication.sendEvent(widget, event)
    return event


def test_import_drop_waveform_scrub_and_save(animating, voice_file, qtbot, tmp_path):
    panel, document = animating.script_panel, animating.document
    timeline = panel.timeline
    timeline.set_time(0.5)
    assert panel.import_audio(voice_file)
    sound = document.script().sounds[0]
    assert sound.start == 0.5 and sound.data == voice_file.read_bytes()
    # a drop at x puts the sound where x is on the time axis
    from app.timeline import HEADER, WAVE

    x = HEADER + (2.0 - timeline.offset) * timeline.pixels_per_second
    assert drop(timeline, voice_file, x).isAccepted()
    starts = [s.start for s in document.script().sounds]
    assert starts == [0.5, pytest.approx(2.0)]
    document.undo_stack.undo()
    assert [s.start for s in document.script().sounds] == [0.5]
    # the waveform: drawn under the tracks, loud where the voice is
    qtbot.waitUntil(lambda: timeline.height() >= timeline.wave_top() + WAVE)
    image = timeline.grab().toImage()
    top = timeline.wave_top()
    voice = say(HELLO)
    loud_t = 0.5 + 0.3 + voice.phonemes[len(voice.phonemes) // 2][1]
    quiet_t = 0.5 + 0.1
    column = lambda t: int(round(timeline.x_of(t)))   # noqa: E731
    colours = lambda t: {image.pixel(column(t), y) for y in range(top + 4, top + WAVE - 4)}   # noqa: E731
    assert len(colours(loud_t)) > len(colours(quiet_t))
    # clicking the waveform scrubs like the ruler
    qtbot.mouseClick(timeline, QtCore.Qt.LeftButton, pos=QtCore.QPoint(column(1.2), top + WAVE // 2))
    assert timeline.time == pytest.approx(1.2, abs=1 / timeline.fps)
    # keys edited on the timeline keep the sound; so does the text view
    panel.speech.say_edit.setText("hi")
    panel.speech.say()
    panel.apply_text()
    assert document.script().sounds == (sound,)
    # saved in the project byte for byte
    assert animating.save_to(tmp_path / "p.hfp")
    back = fc.animation.script_from_json(fc.load_project(tmp_path / "p.hfp").extras["scripts"]["main"])
    assert back.sounds[0].data == voice_file.read_bytes() and back.sounds[0].start == 0.5
    # not an audio file: a message, nothing added
    (tmp_path / "x.wav").write_text("no sound here\n" * 10)
    assert not panel.import_audio(tmp_path / "x.wav")
    assert "cannot read x.wav" in animating.last_error and len(document.script().sounds) == 1


def test_lip_sync_makes_editable_keys_with_progress_and_cancel(animating, voice_file, qtbot):
    panel, document = animating.script_panel, animating.document
    panel.timeline.set_time(1.0)
    panel.import_audio(voice_file)
    panel.lip_sync(0, HELLO, wait=True)
    qtbot.waitUntil(lambda: panel.lip_sync_job is None, timeout=60000)
    keys = document.script().tracks["speech"]
    expected = fc.speech_from_audio(voice_file, HELLO, start=1.0)
    assert keys == tuple(expected)
    assert document.undo_stack.undoText() == "Lip sync from hello.wav"
    # the keys are ordinary keys: select and move one
    timeline = panel.timeline
    index = next(i for i, k in enumerate(keys) if k.label == "M")
    timeline.select([("speech", index)])
    timeline.move_keys([("speech", index)], 0.04)
    moved = document.script().tracks["speech"]
    assert any(k.label == "M" and k.time == pytest.approx(timeline._snap(keys[index].time + 0.04)) for k in moved)
    # cancel: the progress dialog's Cancel stops it and nothing changes
    before = document.script()
    panel.lip_sync(0, "")
    dialog = panel.lip_sync_job.progress_dialog
    qtbot.mouseClick(dialog.findChild(QtWidgets.QPushButton), QtCore.Qt.LeftButton)
    qtbot.waitUntil(lambda: panel.lip_sync_job is None, timeout=60000)
    assert "cancelled" in animating.last_error and document.script() == before


def test_playback_keeps_the_sound_in_sync_without_a_sound_card(animating, voice_file, qtbot):
    panel, document = animating.script_panel, animating.document
    panel.timeline.set_time(0.0)
    panel.import_audio(voice_file, start=0.5)
    players = panel.sound.players()
    assert len(players) == 1
    player = players[0]
    qtbot.waitUntil(lambda: player.mediaStatus() in (QtMultimedia.QMediaPlayer.LoadedMedia,
                                                    QtMultimedia.QMediaPlayer.BufferedMedia), timeout=20000)
    assert abs(player.duration() / 1000 - document.script().sounds[0].duration) < 0.05
    # scrubbed and paused: the sound waits where the playhead says
    panel.sound.sync(1.25, playing=False)
    assert player.position() == 750
    panel.sound.sync(0.2, playing=False)   # before the sound starts: stopped
    assert player.playbackState() == QtMultimedia.QMediaPlayer.StoppedState
    messages, positions = [], []
    panel.status.connect(messages.append)
    # read after the panel's own tick handler has synced the sound to the frame's time
    panel.clock.ticked.connect(lambda t: positions.append((t, player.position(), player.playbackState())))
    panel.play()
    qtbot.waitUntil(lambda: not panel.playing, timeout=30000)
    if not panel.sound.available:   # Xvfb: frames still played, and the status bar said why it is silent
        assert any("no audio device" in m for m in messages)
    from app.audio import TOLERANCE

    # every frame shown while the sound plays had the player where the frame's time puts it
    # (a busy machine shows few frames: the clock drops the others)
    during = [(t, pos, state) for t, pos, state in positions if 0.5 < t < 0.5 + player.duration() / 1000]
    assert during, "no frame was shown while the sound played"
    for t, pos, state in during:
        assert state == QtMultimedia.QMediaPlayer.PlayingState
        assert abs(pos / 1000 - (t - 0.5)) <= TOLERANCE + 0.01
    assert panel.timeline.time == pytest.approx(document.script().duration)
    assert player.playbackState() != QtMultimedia.QMediaPlayer.PlayingState
    # the sync itself: a playing sound that drifted past the tolerance is moved to the frame's
    # time; one within it is left alone (seeking on every frame would stutter)
    panel.sound.sync(0.6, playing=True)
    qtbot.waitUntil(lambda: player.playbackState() == QtMultimedia.QMediaPlayer.PlayingState)
    seeks = panel.sound.seeks
    panel.sound.sync(1.4, playing=True)        # the frames ran ahead (0.8 s of drift)
    assert panel.sound.seeks == seeks + 1 and abs(player.position() - 900) <= 20
    position = player.position()
    panel.sound.sync(0.5 + position / 1000 + TOLERANCE / 2, playing=True)
    assert panel.sound.seeks == seeks + 1      # close enough: not moved
    panel.timeline.set_time(1.0)
    panel.pause()                              # paused inside the sound: it waits there
    assert player.playbackState() == QtMultimedia.QMediaPlayer.PausedState and player.position() == 500


def test_exported_video_carries_the_sound(animating, voice_file, tmp_path):
    import subprocess

    import imageio_ffmpeg

    panel = animating.script_panel
    panel.import_audio(voice_file, start=0.0)
    panel.fps_spin.setValue(4)   # few frames: the sound's length is what is checked
    path = panel.export_video(tmp_path / "clip.mp4", size=(32, 32))
    raw = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-loglevel", "error", "-i", str(path), "-map", "0:a:0",
                          "-f", "s16le", "-ac", "1", "-ar", "8000", "pipe:1"], capture_output=True, check=True).stdout
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert frames == int(panel.script().duration * 4 + 1e-9) + 1
    assert abs(len(raw) / 2 / 8000 - frames / 4) <= 0.03
