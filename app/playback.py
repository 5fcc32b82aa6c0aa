"""The playback clock: script time that follows the wall clock, one tick per frame."""
from __future__ import annotations

import time

from PySide6 import QtCore


class PlaybackClock(QtCore.QObject):
    """Ticks at ``fps`` while playing. The script time follows the wall clock, so a slow frame
    drops the frames it missed instead of slowing the script down; times are rounded to whole
    frames. ``duration()`` is asked on every tick (the script may be edited while it plays)."""

    ticked = QtCore.Signal(float)        # script time (s) of the frame to show
    ended = QtCore.Signal(float)         # reached the end without looping: the last time (s); paused
    playing_changed = QtCore.Signal(bool)

    def __init__(self, duration, parent=None):
        super().__init__(parent)
        self.duration = duration
        self.fps = 25
        self.loop = False
        self.playing = False
        self._start = (0.0, 0.0)          # (wall clock, script time)
        self._frames: list[float] = []    # wall-clock times of the frames shown in the last second
        self.timer = QtCore.QTimer(self)
        self.timer.setTimerType(QtCore.Qt.PreciseTimer)
        self.timer.timeout.connect(self._tick)

    @property
    def rate(self) -> int:
        """Frames shown in the last second of wall-clock time."""
        return len(self._frames)

    def set_fps(self, fps: int) -> None:
        self.fps = fps
        if self.playing:
            self.timer.setInterval(int(1000 / fps))

    def play(self, start: float) -> None:
        """Play from script time ``start`` (s)."""
        self._start = (time.perf_counter(), start)
        self._frames = []
        self.playing = True
        self.playing_changed.emit(True)
        self.timer.start(int(1000 / self.fps))

    def pause(self) -> None:
        self.playing = False
        self.timer.stop()
        self.playing_changed.emit(False)

    def _tick(self) -> None:
        wall, start = self._start
        t = start + (time.perf_counter() - wall)
        t = round(t * self.fps) / self.fps
        duration = self.duration()
        if t > duration:
            if self.loop and duration > 0:
                self._start = (time.perf_counter(), 0.0)
                t = 0.0
            else:
                self.ended.emit(duration)
                self.pause()
                return
        now = time.perf_counter()
        self._frames = [f for f in self._frames if now - f < 1.0] + [now]
        self.ticked.emit(t)
