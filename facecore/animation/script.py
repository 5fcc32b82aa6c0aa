"""Scripts: named tracks of keys, combined into parameter values at any time, and their
plain-text form (diff-able, human-editable, like the design's scripts).

Tracks combine in order: an "add" track adds its values to what the tracks before it gave, an
"override" track replaces them; with ``ranges`` the sums are clamped to each parameter's range.

Text form, one key a line (``#`` starts a comment)::

    script 1
    track speech add
    0.00 linear VERTICAL_JAW=0.5 CLOSE_UPPER_LIP=0.2 | K
    0.40 kb t=0.2 c=0 b=-0.1 VERTICAL_JAW=0
"""
from __future__ import annotations

from typing import Mapping

from ..errors import FaceError
from .keys import INTERPOLATIONS, Key, evaluate_track

MODES = ("add", "override")
TEXT_VERSION = 1


class Script:
    """Tracks of keys: {track name: [Key, ...]}, with a combining mode per track."""

    def __init__(self, tracks: Mapping | None = None, modes: Mapping | None = None):
        self.tracks: dict[str, tuple] = {}
        self.modes: dict[str, str] = {}
        for name, keys in dict(tracks or {}).items():
            if not isinstance(name, str) or not name or any(c.isspace() for c in name):
                raise FaceError(f"track names must be non-empty words, got {name!r}")
            keys = list(keys)
            if not all(isinstance(k, Key) for k in keys):
                raise FaceError(f"track {name!r} must hold Keys")
            self.tracks[name] = tuple(sorted(keys, key=lambda k: k.time))
            mode = dict(modes or {}).get(name, "add")
            if mode not in MODES:
                raise FaceError(f"track {name!r}: mode must be one of {', '.join(MODES)}, got {mode!r}")
            self.modes[name] = mode

    @property
    def duration(self) -> float:
        times = [k.time for keys in self.tracks.values() for k in keys]
        return max(times) if times else 0.0

    def evaluate(self, time: float, ranges: Mapping | None = None) -> dict:
        """{parameter: value} at ``time``; clamped to ``ranges`` {name: (lo, hi)} when given."""
        result: dict[str, float] = {}
        for name, keys in self.tracks.items():
            values = evaluate_track(keys, time)
            for parameter, value in values.items():
                if self.modes[name] == "override" or parameter not in result:
                    result[parameter] = value
                else:
                    result[parameter] += value
        for parameter, (lo, hi) in dict(ranges or {}).items():
            if parameter in result:
                result[parameter] = min(max(result[parameter], lo), hi)
        return result

    def __eq__(self, other):
        return isinstance(other, Script) and self.tracks == other.tracks and self.modes == other.modes

    # text form ------------------------------------------------------------------------------
    def to_text(self) -> str:
        lines = [f"script {TEXT_VERSION}"]
        for name, keys in self.tracks.items():
            lines.append(f"track {name} {self.modes[name]}")
            for k in keys:
                parts = [f"{k.time:g}", k.interpolation]
                if k.interpolation == "kb":
                    parts += [f"t={k.tension:g}", f"c={k.continuity:g}", f"b={k.bias:g}"]
                parts += [f"{p}={x!r}" for p, x in k.values.items()]
                if k.label:
                    parts.append(f"| {k.label}")
                lines.append(" ".join(parts))
        return "\n".join(lines) + "\n"

    @classmethod
    def from_text(cls, text: str) -> "Script":
        """Parse the text form; errors name the line."""
        tracks: dict[str, list] = {}
        modes: dict[str, str] = {}
        current = None
        seen_header = False
        for number, raw in enumerate(text.splitlines(), start=1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue

            def fail(why):
                raise FaceError(f"script line {number}: {why}: {raw.strip()!r}")

            words = line.split()
            if not seen_header:
                if words[0] != "script" or len(words) != 2 or not words[1].isdigit():
                    fail("the first line must be 'script 1'")
                if int(words[1]) > TEXT_VERSION:
                    fail(f"written by a newer Human Factory (script {words[1]})")
                seen_header = True
                continue
            if words[0] == "track":
                if len(words) not in (2, 3) or (len(words) == 3 and words[2] not in MODES):
                    fail("a track line is 'track NAME [add|override]'")
                current = words[1]
                if current in tracks:
                    fail(f"track {current!r} appears twice")
                tracks[current], modes[current] = [], words[2] if len(words) == 3 else "add"
                continue
            if current is None:
                fail("a key must come after a 'track' line")
            body, _, label = line.partition("|")
            words = body.split()
            if len(words) < 2 or words[1] not in INTERPOLATIONS:
                fail(f"a key line is 'TIME INTERPOLATION NAME=VALUE ...' ({', '.join(INTERPOLATIONS)})")
            try:
                time = float(words[0])
            except ValueError:
                fail(f"{words[0]!r} is not a time")
            shape = {"t": 0.0, "c": 0.0, "b": 0.0}
            values = {}
            for word in words[2:]:
                name, eq, value = word.partition("=")
                if not eq:
                    fail(f"{word!r} is not NAME=VALUE")
                try:
                    number_value = float(value)
                except ValueError:
                    fail(f"{value!r} is not a number")
                if name in shape and words[1] == "kb" and name not in values:
                    shape[name] = number_value
                else:
                    values[name] = number_value
            try:
                tracks[current].append(Key(time, values, words[1], shape["t"], shape["c"], shape["b"],
                                           label.strip() or None))
            except FaceError as exc:
                fail(str(exc))
        if not seen_header:
            raise FaceError("script is empty: the first line must be 'script 1'")
        return cls(tracks, modes)
