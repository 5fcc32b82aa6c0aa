"""The script's sounds during playback (Qt Multimedia), kept in sync with the frames.

One ``QMediaPlayer`` per sound reads the sound's bytes from memory. The playback clock is
the master: frames follow the wall clock (and drop when the machine is slow), and on every
tick each player is compared with where the clock says it should be; a player more than
``TOLERANCE`` off is moved there. With no audio device (a headless machine) the players still
run and keep their positions, so the frames play and the sync can be checked, just silently;
``available`` is False and ``message`` says why.

Qt Multimedia (its FFmpeg backend, the audio devices) is loaded with the first sound, not with
the window: most sessions play none, and the window shows sooner without it.
"""
from __future__ import annotations

import logging

from PySide6 import QtCore

import facecore as fc

log = logging.getLogger(__name__)

TOLERANCE = 0.08     # seconds a sound may drift from the frames before it is moved back


def sound_position(sound: fc.Sound, time: float) -> float | None:
    """Seconds into ``sound`` at script time ``time``, or None when it is not playing then."""
    offset = time - sound.start
    return offset if 0.0 <= offset < sound.duration else None


class QtSoundPlayer(QtCore.QObject):
    """Plays ``fc.Sound``s at script times; ``sync(time, playing)`` on every frame."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.sounds: tuple = ()
        self._players: list[tuple] = []   # (fc.Sound, QMediaPlayer, QBuffer) per sound
        self._output = None      # made with the first sound
        self._available: bool | None = None
        self.seeks = 0     # corrections made (the status bar and tests read it)

    @property
    def available(self) -> bool:
        """Whether there is an audio device to play on (asked once)."""
        if self._available is None:
            from PySide6 import QtMultimedia

            self._available = bool(QtMultimedia.QMediaDevices.audioOutputs())
        return self._available

    @property
    def message(self) -> str:
        return "" if self.available else "no audio device: frames play without sound"

    def set_sounds(self, sounds) -> None:
        """Play these sounds from now on (players are made once per sound, not per frame)."""
        sounds = tuple(sounds)
        if sounds == self.sounds:
            return
        self.stop()
        for _, player, buffer in self._players:
            player.setSourceDevice(None)
            player.deleteLater()
            buffer.deleteLater()
        self._players = []
        self.sounds = sounds
        if not sounds:
            return
        from PySide6 import QtMultimedia

        if self._output is None:
            self._output = QtMultimedia.QAudioOutput(self)
        for sound in sounds:
            buffer = QtCore.QBuffer(self)
            buffer.setData(QtCore.QByteArray(sound.data))
            buffer.open(QtCore.QIODevice.ReadOnly)
            player = QtMultimedia.QMediaPlayer(self)
            player.setAudioOutput(self._output)
            player.errorOccurred.connect(lambda error, text, name=sound.name: log.warning("%s: %s", name, text))
            # the file name's suffix tells the decoder the format
            player.setSourceDevice(buffer, QtCore.QUrl(sound.name))
            self._players.append((sound, player, buffer))

    def players(self) -> list:
        return [player for _, player, _ in self._players]

    def sync(self, time: float, playing: bool) -> None:
        """Every sound where script time ``time`` puts it: playing from there (``playing``),
        or paused there; a playing sound is moved only when it drifted past TOLERANCE."""
        if not self._players:
            return
        from PySide6 import QtMultimedia   # loaded by set_sounds already

        for sound, player, _ in self._players:
            at = sound_position(sound, time)
            if at is None:
                if player.playbackState() != QtMultimedia.QMediaPlayer.StoppedState:
                    player.stop()
                continue
            target = int(round(at * 1000))
            running = player.playbackState() == QtMultimedia.QMediaPlayer.PlayingState
            if not playing or not running or abs(player.position() - target) > TOLERANCE * 1000:
                player.setPosition(target)
                self.seeks += running
            if playing and not running:
                player.play()
            elif not playing and running:
                player.pause()

    def stop(self) -> None:
        for _, player, _ in self._players:
            player.stop()
