"""The timeline: a script's tracks with their keys on a time ruler, a playhead, and a plot of
the evaluated parameter curves.

The widget holds no animation logic: it shows an ``fc.Script`` and emits the edited script
(``script_edited``) for the document to push as an undo step; the curves are
``script.evaluate`` sampled over time. The script's sounds are drawn as a waveform under the
tracks (click or drag it to scrub, like the ruler), and an audio file dropped on the timeline
is offered to the panel (``audio_dropped``).
"""
from __future__ import annotations

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

import facecore as fc

HEADER = 96          # the track-name column, pixels
RULER = 22           # the time ruler's height
ROW = 26             # one track's height
WAVE = 44            # the waveform strip's height under the tracks
AUDIO_SUFFIXES = (".wav", ".flac", ".ogg", ".oga", ".mp3", ".m4a", ".aac", ".aif", ".aiff", ".opus")
KEY_COLOURS = {"linear": "#6fa8dc", "ease": "#93c47d", "step": "#e6b85c", "kb": "#c27ba0"}


class QtTimeline(QtWidgets.QWidget):
    """Tracks and keys. Click the ruler to move the playhead (drag to scrub); click a key to
    select it (Shift adds); drag keys to move them in time; double-click a track to add a key
    there; Delete removes, Ctrl+C / Ctrl+V copy and paste at the playhead; Ctrl+wheel zooms,
    wheel scrolls; Space plays, arrows step frames."""

    script_edited = QtCore.Signal(object, str)      # the new fc.Script, what was done
    time_changed = QtCore.Signal(float)
    selection_changed = QtCore.Signal()
    add_requested = QtCore.Signal(str, float)       # track, time: the panel knows what to key
    play_toggled = QtCore.Signal()
    audio_dropped = QtCore.Signal(str, float)       # an audio file's path, the time it was dropped at

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("timeline")
        self.setFocusPolicy(QtCore.Qt.StrongFocus)
        self.setMinimumHeight(RULER + 4 * ROW + 4)
        self.script = fc.Script()
        self.time = 0.0
        self.fps = 25.0
        self.pixels_per_second = 160.0
        self.offset = 0.0                           # the time at the left edge
        self.selected: set[tuple[str, int]] = set()
        self._drag = None                           # ("scrub",) or ("keys", start_x, script before the drag, moved yet)
        self._clipboard: list[tuple[str, fc.Key]] = []
        self._wave_cache: tuple | None = None       # (what it was computed for, peaks per sound)
        self.setAcceptDrops(True)

    # model ----------------------------------------------------------------------------------
    def set_script(self, script: fc.Script) -> None:
        self.script = script
        # room for the waveform under the tracks when there is a sound
        self.setMinimumHeight(RULER + 4 * ROW + 4 + WAVE * bool(script.sounds))
        self.selected = {(t, i) for t, i in self.selected if t in script.tracks and i < len(script.tracks[t])}
        self.selection_changed.emit()
        self.update()

    def set_time(self, time: float, emit: bool = True) -> None:
        time = max(0.0, float(time))
        if time != self.time:
            self.time = time
            self._keep_visible(time)
            self.update()
            if emit:
                self.time_changed.emit(time)

    def track_names(self) -> list[str]:
        return list(self.script.tracks)

    def selected_keys(self) -> list[tuple[str, int, fc.Key]]:
        return [(t, i, self.script.tracks[t][i]) for t, i in sorted(self.selected)]

    def select(self, keys, add: bool = False) -> None:
        self.selected = (set(self.selected) if add else set()) | set(keys)
        self.selection_changed.emit()
        self.update()

    # geometry -------------------------------------------------------------------------------
    def x_of(self, time: float) -> float:
        return HEADER + (time - self.offset) * self.pixels_per_second

    def time_of(self, x: float) -> float:
        return max(0.0, self.offset + (x - HEADER) / self.pixels_per_second)

    def wave_top(self) -> int:
        """The waveform strip's top (pixels); it is there when the script has sounds."""
        return RULER + len(self.script.tracks) * ROW

    def in_wave(self, y: float) -> bool:
        return bool(self.script.sounds) and self.wave_top() <= y < self.wave_top() + WAVE

    def row_of(self, y: float) -> int | None:
        k = int((y - RULER) // ROW)
        return k if y >= RULER and 0 <= k < len(self.script.tracks) else None

    def key_at(self, pos: QtCore.QPointF):
        row = self.row_of(pos.y())
        if row is None:
            return None
        track = self.track_names()[row]
        best, best_d = None, 7.0
        for i, key in enumerate(self.script.tracks[track]):
            d = abs(self.x_of(key.time) - pos.x())
            if d <= best_d:
                best, best_d = (track, i), d
        return best

    def _keep_visible(self, time: float) -> None:
        right = self.time_of(self.width() - 10)
        if time < self.offset or time > right:
            self.offset = max(0.0, time - 0.2 * (right - self.offset))

    def zoom(self, factor: float, around: float | None = None) -> None:
        around = self.time if around is None else around
        x = self.x_of(around)
        self.pixels_per_second = float(np.clip(self.pixels_per_second * factor, 10.0, 4000.0))
        self.offset = max(0.0, around - (x - HEADER) / self.pixels_per_second)
        self.update()

    def sizeHint(self):
        return QtCore.QSize(800, RULER + max(4, len(self.script.tracks) + 1) * ROW + WAVE * bool(self.script.sounds))

    # painting -------------------------------------------------------------------------------
    def paintEvent(self, event) -> None:
        painter = QtGui.QPainter(self)
        painter.setRenderHint(QtGui.QPainter.Antialiasing)
        palette = self.palette()
        painter.fillRect(self.rect(), palette.base())
        width = self.width()
        # ruler ticks: a step that leaves at least 50 px between labels
        step = next(s for s in (0.05, 0.1, 0.25, 0.5, 1, 2, 5, 10, 30, 60) if s * self.pixels_per_second >= 50)
        painter.fillRect(QtCore.QRect(0, 0, width, RULER), palette.alternateBase())
        painter.setPen(palette.text().color())
        t = np.floor(self.offset / step) * step
        while self.x_of(t) < width:
            x = self.x_of(t)
            if x >= HEADER:
                painter.drawLine(QtCore.QPointF(x, RULER - 6), QtCore.QPointF(x, RULER))
                painter.drawText(QtCore.QPointF(x + 3, RULER - 8), f"{t:g}s")
                painter.setPen(QtGui.QPen(palette.mid().color(), 1, QtCore.Qt.DotLine))
                painter.drawLine(QtCore.QPointF(x, RULER), QtCore.QPointF(x, self.height()))
                painter.setPen(palette.text().color())
            t += step
        # tracks
        for row, name in enumerate(self.track_names()):
            top = RULER + row * ROW
            if row % 2:
                painter.fillRect(QtCore.QRect(HEADER, top, width - HEADER, ROW), palette.alternateBase())
            painter.fillRect(QtCore.QRect(0, top, HEADER, ROW), palette.button())
            painter.setPen(palette.buttonText().color())
            mode = self.script.modes[name]
            painter.drawText(QtCore.QRect(6, top, HEADER - 8, ROW), QtCore.Qt.AlignVCenter,
                             name if mode == "add" else f"{name} (over)")
            keys = self.script.tracks[name]
            painter.setPen(QtGui.QPen(palette.mid().color(), 2))
            for a, b in zip(keys, keys[1:]):   # spans: the key's interpolation colour, faint
                colour = QtGui.QColor(KEY_COLOURS[a.interpolation])
                colour.setAlpha(90)
                painter.setPen(QtGui.QPen(colour, 3))
                painter.drawLine(QtCore.QPointF(self.x_of(a.time), top + ROW / 2),
                                 QtCore.QPointF(self.x_of(b.time), top + ROW / 2))
            for i, key in enumerate(keys):
                x = self.x_of(key.time)
                if x < HEADER - 8 or x > width + 8:
                    continue
                room = self.x_of(keys[i + 1].time) - x if i + 1 < len(keys) else width
                self._paint_key(painter, x, top + ROW / 2, key, (name, i) in self.selected, room)
        if self.script.sounds:
            self._paint_wave(painter, width)
        # playhead
        x = self.x_of(self.time)
        if x >= HEADER:
            painter.setPen(QtGui.QPen(QtGui.QColor("#e06666"), 2))
            painter.drawLine(QtCore.QPointF(x, 0), QtCore.QPointF(x, self.height()))
        painter.end()

    def wave_peaks(self, width: int) -> list:
        """[(sound, (W,) peaks)] for the pixel columns from HEADER to ``width`` (cached until the
        view or the sounds change: a repaint during playback only draws)."""
        what = (self.script.sounds, self.offset, self.pixels_per_second, width)
        if self._wave_cache is None or self._wave_cache[0] != what:
            columns = np.arange(HEADER, width + 1, dtype=np.float64)
            times = self.offset + (columns - HEADER) / self.pixels_per_second
            self._wave_cache = (what, [(sound, fc.animation.envelope(sound, times)) for sound in self.script.sounds])
        return self._wave_cache[1]

    def _paint_wave(self, painter, width: int) -> None:
        top = self.wave_top()
        mid, half = top + WAVE / 2, WAVE / 2 - 3
        painter.fillRect(QtCore.QRect(0, top, width, WAVE), self.palette().alternateBase())
        painter.fillRect(QtCore.QRect(0, top, HEADER, WAVE), self.palette().button())
        painter.setPen(self.palette().buttonText().color())
        names = ", ".join(sound.name for sound in self.script.sounds)
        painter.drawText(QtCore.QRect(6, top, HEADER - 8, WAVE), QtCore.Qt.AlignVCenter | QtCore.Qt.TextWordWrap,
                         painter.fontMetrics().elidedText(names, QtCore.Qt.ElideRight, 2 * (HEADER - 8)))
        painter.setPen(QtGui.QPen(QtGui.QColor("#5fa8a0"), 1))
        painter.setBrush(QtCore.Qt.NoBrush)
        for sound, peaks in self.wave_peaks(width):
            lines = [QtCore.QLineF(HEADER + i, mid - half * p, HEADER + i, mid + half * p)
                     for i in np.flatnonzero(peaks > 0.002) for p in (float(peaks[i]),)]
            painter.drawLines(lines)
            x0, x1 = self.x_of(sound.start), self.x_of(sound.end)
            painter.drawRect(QtCore.QRectF(max(x0, HEADER), top + 1, max(0.0, x1 - max(x0, HEADER)), WAVE - 2))

    def _paint_key(self, painter, x, y, key: fc.Key, selected: bool, room: float) -> None:
        r = 6.0
        diamond = QtGui.QPolygonF([QtCore.QPointF(x, y - r), QtCore.QPointF(x + r, y), QtCore.QPointF(x, y + r),
                                   QtCore.QPointF(x - r, y)])
        painter.setBrush(QtGui.QColor("#ffffff" if selected else KEY_COLOURS[key.interpolation]))
        painter.setPen(QtGui.QPen(QtGui.QColor("#e06666" if selected else "#202020"), 2 if selected else 1))
        painter.drawPolygon(diamond)
        label = key.label or key.expression
        if label and painter.fontMetrics().horizontalAdvance(label) + 2 * r + 4 < room:   # labels never overlap
            painter.setPen(self.palette().text().color())
            painter.drawText(QtCore.QPointF(x + r + 2, y + 4), label)

    # mouse and keys -------------------------------------------------------------------------
    def mousePressEvent(self, event) -> None:
        self.setFocus()
        pos = event.position()
        if event.button() != QtCore.Qt.LeftButton:
            return
        if pos.y() < RULER or self.in_wave(pos.y()):
            self._drag = ("scrub",)
            self.set_time(self._snap(self.time_of(pos.x())))
            return
        hit = self.key_at(pos)
        shift = bool(event.modifiers() & QtCore.Qt.ShiftModifier)
        if hit is None:
            if not shift:
                self.select([])
            return
        if hit not in self.selected:
            self.select([hit], add=shift)
        self._drag = ("keys", pos.x(), self.script, False)   # the script before the drag: moves start from it

    def mouseMoveEvent(self, event) -> None:
        if self._drag is None:
            return
        pos = event.position()
        if self._drag[0] == "scrub":
            self.set_time(self._snap(self.time_of(pos.x())))
        elif self._drag[0] == "keys":
            _, x0, base, _ = self._drag
            shift = (pos.x() - x0) / self.pixels_per_second
            self._drag = ("keys", x0, base, True)
            self._preview_move(base, self.selected, shift)

    def mouseReleaseEvent(self, event) -> None:
        drag, self._drag = self._drag, None
        if drag and drag[0] == "keys" and drag[3]:
            shift = (event.position().x() - drag[1]) / self.pixels_per_second
            self.move_keys(self.selected, shift, base=drag[2])

    def mouseDoubleClickEvent(self, event) -> None:
        row = self.row_of(event.position().y())
        if row is not None and event.position().x() > HEADER:
            self.add_requested.emit(self.track_names()[row], self._snap(self.time_of(event.position().x())))

    def dragEnterEvent(self, event) -> None:
        if self._dropped_audio(event.mimeData()):
            event.acceptProposedAction()

    def dragMoveEvent(self, event) -> None:
        if self._dropped_audio(event.mimeData()):
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:
        paths = self._dropped_audio(event.mimeData())
        if paths:
            event.acceptProposedAction()
            for path in paths:
                self.audio_dropped.emit(path, self._snap(self.time_of(event.position().x())))

    @staticmethod
    def _dropped_audio(mime) -> list:
        return [url.toLocalFile() for url in mime.urls()
                if url.isLocalFile() and url.toLocalFile().lower().endswith(AUDIO_SUFFIXES)]

    def wheelEvent(self, event) -> None:
        delta = event.angleDelta().y()
        if event.modifiers() & QtCore.Qt.ControlModifier:
            self.zoom(1.25 if delta > 0 else 0.8, self.time_of(event.position().x()))
        else:
            self.offset = max(0.0, self.offset - delta / 120 * 60 / self.pixels_per_second)
            self.update()

    def keyPressEvent(self, event) -> None:
        key = event.key()
        ctrl = bool(event.modifiers() & QtCore.Qt.ControlModifier)
        if key in (QtCore.Qt.Key_Delete, QtCore.Qt.Key_Backspace):
            self.delete_selected()
        elif key == QtCore.Qt.Key_C and ctrl:
            self.copy_selected()
        elif key == QtCore.Qt.Key_V and ctrl:
            self.paste(self.time)
        elif key == QtCore.Qt.Key_Space:
            self.play_toggled.emit()
        elif key in (QtCore.Qt.Key_Left, QtCore.Qt.Key_Right):
            self.set_time(self.time + (1 if key == QtCore.Qt.Key_Right else -1) / self.fps)
        elif key in (QtCore.Qt.Key_Plus, QtCore.Qt.Key_Equal):
            self.zoom(1.25)
        elif key == QtCore.Qt.Key_Minus:
            self.zoom(0.8)
        else:
            super().keyPressEvent(event)

    def _snap(self, time: float) -> float:
        """Times land on frames."""
        return round(time * self.fps) / self.fps

    # edits: the script computes them (fc.Script's edit methods); the timeline emits the result -------
    def _emit(self, script: fc.Script, selected, what: str) -> None:
        self.selected = set(selected)
        self.script_edited.emit(script, what)

    @staticmethod
    def _keys_text(verb: str, count: int) -> str:
        return f"{verb} {count} key{'s' * (count != 1)}"

    def _preview_move(self, base: fc.Script, refs, shift: float) -> None:
        self.script, _ = base.with_moved_keys(refs, shift, self.fps)
        self.update()

    def move_keys(self, keys, shift: float, base: fc.Script | None = None) -> None:
        """Move keys [(track, index)] of ``base`` (default: the shown script) by ``shift`` seconds,
        snapped to frames."""
        script, moved = (base or self.script).with_moved_keys(keys, shift, self.fps)
        self._emit(script, moved, self._keys_text("Move", len(moved)))

    def add_key(self, track: str, key: fc.Key) -> None:
        script, ref = self.script.with_key(track, key)
        self._emit(script, [ref], f"Add key at {key.time:g} s on {track}")

    def delete_selected(self) -> None:
        if not self.selected:
            return
        count = len(self.selected)
        self._emit(self.script.without_keys(self.selected), [], self._keys_text("Delete", count))

    def replace_selected(self, **changes) -> None:
        """Change every selected key (interpolation, tension, value, ...)."""
        if not self.selected:
            return
        self._emit(self.script.with_changed_keys(self.selected, **changes), self.selected,
                   f"Change {', '.join(changes)} of " + self._keys_text("", len(self.selected)).strip())

    def copy_selected(self) -> None:
        keys = self.script.copied_keys(self.selected)
        if keys:
            self._clipboard = keys

    def paste(self, time: float) -> None:
        if not self._clipboard:
            return
        script, pasted = self.script.with_pasted_keys(self._clipboard, time, self.fps)
        self._emit(script, pasted, self._keys_text("Paste", len(self._clipboard)))


class QtCurveView(QtWidgets.QWidget):
    """The evaluated parameter values over time: the inbetweening made visible. Shares the
    timeline's time axis (set ``timeline``)."""

    def __init__(self, timeline: QtTimeline, parent=None):
        super().__init__(parent)
        self.setObjectName("curveView")
        self.timeline = timeline
        self.library = None
        self.ranges = dict(fc.AMA_PROCEDURES)
        self.setMinimumHeight(80)   # the timeline dock fits a 1280 x 800 window with its key rows
        self._cache = None

    def sample(self, samples: int = 240):
        """(times (S,), {parameter: values (S,)}) over the visible time range. Cached until the
        script, the visible range or the library changes: during playback only the playhead
        moves, and sampling costs some 25 ms a repaint."""
        tl = self.timeline
        t0, t1 = tl.time_of(HEADER), tl.time_of(max(self.width(), HEADER + 10))
        key = (t0, t1, samples)
        if self._cache is not None and self._cache[0] is tl.script and self._cache[1] is self.library \
                and self._cache[2] == key:
            return self._cache[3]
        result = self._evaluate(tl, np.linspace(t0, t1, samples), samples)
        self._cache = (tl.script, self.library, key, result)
        return result

    def _evaluate(self, tl, times, samples: int):
        values: dict[str, list] = {}
        for k, t in enumerate(times):
            for name, x in tl.script.evaluate(float(t), self.ranges, self.library).items():
                values.setdefault(name, [0.0] * samples)[k] = x
        return times, {n: np.asarray(v) for n, v in values.items() if np.any(np.asarray(v) != 0)}

    def paintEvent(self, event) -> None:
        painter = QtGui.QPainter(self)
        painter.setRenderHint(QtGui.QPainter.Antialiasing)
        palette = self.palette()
        painter.fillRect(self.rect(), palette.base())
        h = self.height()
        top, bottom = 8, h - 8
        painter.setPen(QtGui.QPen(palette.mid().color(), 1, QtCore.Qt.DashLine))
        zero = bottom - (0 + 1) / 2 * (bottom - top)
        painter.drawLine(QtCore.QPointF(HEADER, zero), QtCore.QPointF(self.width(), zero))
        painter.setPen(palette.text().color())
        painter.drawText(QtCore.QRect(4, 0, HEADER - 8, h), QtCore.Qt.AlignVCenter, "curves\n-1 .. 1")
        try:
            times, values = self.sample()
        except fc.FaceError as exc:
            painter.drawText(QtCore.QPointF(HEADER + 6, 20), str(exc))
            painter.end()
            return
        xs = np.array([self.timeline.x_of(t) for t in times])
        labelled: list[QtCore.QRectF] = []
        metrics = painter.fontMetrics()
        for k, (name, ys) in enumerate(sorted(values.items())):
            colour = QtGui.QColor.fromHsv((k * 47) % 360, 170, 230)
            painter.setPen(QtGui.QPen(colour, 1.6))
            y = bottom - (np.clip(ys, -1, 1) + 1) / 2 * (bottom - top)
            path = QtGui.QPainterPath(QtCore.QPointF(xs[0], y[0]))
            for xi, yi in zip(xs[1:], y[1:]):
                path.lineTo(xi, yi)
            painter.drawPath(path)
            peak = int(np.argmax(np.abs(ys)))
            label = name.lower()
            box = QtCore.QRectF(xs[peak] + 3, y[peak] - 3 - metrics.ascent(), metrics.horizontalAdvance(label),
                                metrics.height())
            if not any(box.intersects(other) for other in labelled):   # names never overlap
                painter.drawText(QtCore.QPointF(box.left(), y[peak] - 3), label)
                labelled.append(box)
        x = self.timeline.x_of(self.timeline.time)
        painter.setPen(QtGui.QPen(QtGui.QColor("#e06666"), 2))
        painter.drawLine(QtCore.QPointF(x, 0), QtCore.QPointF(x, h))
        painter.end()
