"""Scripts: named tracks of keys, combined into parameter values at any time, and their
plain-text form (diff-able, human-editable, like the design's scripts).

Tracks combine in order: an "add" track adds its values to what the tracks before it gave, an
"override" track replaces them; with ``ranges`` the sums are clamped to each parameter's range
(playing a script always clamps: ``fc.render_frame``). A track named "actor" is special: its
parameter ``l`` keys the percentage between two actors (``fc.ActorBlend``) and is not a facial
parameter. A script also carries sounds (``fc.Sound``: an audio file's bytes and its start
time), which play with it and go into its video; the text form holds the keys only.

Text form, one key a line (``#`` starts a comment)::

    script 1
    track speech add
    0.00 linear @etc | K
    0.08 linear @E *0.8 | IH
    0.40 kb t=0.2 c=0 b=-0.1 VERTICAL_JAW=0

``@NAME`` names a library expression, ``*X`` is the key's intensity, ``NAME=VALUE`` are
parameter values, ``| LABEL`` ends the line with the key's label.
"""
from __future__ import annotations

from typing import Mapping

from ..errors import FaceError
from .expression import clamp
from .keys import INTERPOLATIONS, Key, evaluate_track
from .sound import Sound

MODES = ("add", "override")
TEXT_VERSION = 1
SAME_TIME = 1e-9    # seconds: keys closer than this on one track are at the same time


def default_mode(track: str) -> str:
    """The mode a new track gets: the 'actor' track overrides (l is a percentage between two
    actors, never a sum), every other track adds."""
    return "override" if track == "actor" else "add"


def _on_frame(time: float, fps: float | None) -> float:
    """``time`` (s) no earlier than 0, rounded to a whole frame when ``fps`` is given."""
    time = max(0.0, float(time))
    return round(time * fps) / fps if fps else time


class Script:
    """Tracks of keys: {track name: [Key, ...]}, with a combining mode per track, and
    ``sounds`` (a tuple of ``Sound``, in order of start)."""

    def __init__(self, tracks: Mapping | None = None, modes: Mapping | None = None, sounds=()):
        self.tracks: dict[str, tuple] = {}
        self.modes: dict[str, str] = {}
        sounds = tuple(sounds or ())
        if not all(isinstance(x, Sound) for x in sounds):
            raise FaceError("a script's sounds must be Sounds")
        self.sounds: tuple = tuple(sorted(sounds, key=lambda x: x.start))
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
        """The last key's time, or the end of the last sound if that is later."""
        times = [k.time for keys in self.tracks.values() for k in keys] + [x.end for x in self.sounds]
        return max(times) if times else 0.0

    def evaluate(self, time: float, ranges: Mapping | None = None, library: Mapping | None = None) -> dict:
        """{parameter: value} at ``time``; clamped to ``ranges`` {name: (lo, hi)} when given;
        named expressions come from ``library`` (default: the default library)."""
        result: dict[str, float] = {}
        for name, keys in self.tracks.items():
            values = evaluate_track(keys, time, library)
            for parameter, value in values.items():
                if self.modes[name] == "override" or parameter not in result:
                    result[parameter] = value
                else:
                    result[parameter] += value
        return clamp(result, ranges or {})

    def __eq__(self, other):
        return (isinstance(other, Script) and self.tracks == other.tracks and self.modes == other.modes
                and self.sounds == other.sounds)

    def expressions_used(self) -> set:
        """The names of the expressions the script's keys refer to."""
        return {k.value for keys in self.tracks.values() for k in keys if isinstance(k.value, str)}

    def with_track(self, name: str, keys, mode: str | None = None) -> "Script":
        """A new script with track ``name`` set to ``keys`` (added last, or replaced in place);
        ``mode`` None keeps the track's mode, or gives a new track ``default_mode(name)``."""
        tracks, modes = dict(self.tracks), dict(self.modes)
        tracks[name] = list(keys)
        modes[name] = mode if mode is not None else self.modes.get(name, default_mode(name))
        return Script(tracks, modes, self.sounds)

    def with_sounds(self, sounds) -> "Script":
        """A new script with the same tracks and ``sounds`` instead of its own."""
        return Script(self.tracks, self.modes, sounds)

    # edits: each returns a new script ---------------------------------------------------------
    # A key is referred to as (track, index) into ``tracks[track]``, which is sorted by time; the
    # edits that place keys also return where the placed keys ended up, for a selection to follow.
    def _refs(self, refs) -> list[tuple[str, int]]:
        out = []
        for ref in refs:
            track, index = ref
            if track not in self.tracks or not 0 <= index < len(self.tracks[track]):
                raise FaceError(f"the script has no key {index!r} on track {track!r}")
            out.append((track, index))
        return sorted(set(out))

    def _placed(self, tracks: dict, placed) -> tuple["Script", list[tuple[str, int]]]:
        """The script of ``tracks`` {name: [Key]} and the (track, index) of its keys at the list
        positions ``placed`` [(track, position)], found by the same stable sort by time that
        ``Script`` does (so equal keys are told apart)."""
        modes = {name: self.modes.get(name, default_mode(name)) for name in tracks}
        refs = []
        for track, position in placed:
            keys = tracks[track]
            order = sorted(range(len(keys)), key=lambda j: keys[j].time)
            refs.append((track, order.index(position)))
        return Script(tracks, modes, self.sounds), refs

    def with_key(self, track: str, key: Key) -> tuple["Script", tuple[str, int]]:
        """``key`` added on ``track`` (replacing a key at the same time there; a new track gets
        ``default_mode``): (the new script, the key's (track, index))."""
        if not isinstance(key, Key):
            raise FaceError(f"with_key needs a Key, got {key!r}")
        tracks = {n: list(k) for n, k in self.tracks.items()}
        tracks[track] = [k for k in tracks.get(track, []) if abs(k.time - key.time) > SAME_TIME] + [key]
        script, (ref,) = self._placed(tracks, [(track, len(tracks[track]) - 1)])
        return script, ref

    def without_keys(self, refs) -> "Script":
        """The keys ``refs`` [(track, index)] removed (their tracks stay, perhaps empty)."""
        gone = set(self._refs(refs))
        return Script({n: [k for j, k in enumerate(ks) if (n, j) not in gone] for n, ks in self.tracks.items()},
                      self.modes, self.sounds)

    def with_moved_keys(self, refs, shift: float, fps: float | None = None) -> tuple["Script", list[tuple[str, int]]]:
        """The keys ``refs`` moved by ``shift`` seconds (never before 0; on whole frames when
        ``fps`` is given): (the new script, the moved keys' (track, index))."""
        refs = self._refs(refs)
        shift = float(shift)
        chosen = set(refs)
        tracks = {n: [k for j, k in enumerate(ks) if (n, j) not in chosen] for n, ks in self.tracks.items()}
        moved = []
        for track, index in refs:
            key = self.tracks[track][index]
            tracks[track].append(key.with_changes(time=_on_frame(key.time + shift, fps)))
            moved.append((track, len(tracks[track]) - 1))
        return self._placed(tracks, moved)

    def with_changed_keys(self, refs, **changes) -> "Script":
        """Every key of ``refs`` with ``changes`` (interpolation, tension, intensity, ...;
        ``Key.with_changes`` checks them)."""
        tracks = {n: list(k) for n, k in self.tracks.items()}
        for track, index in self._refs(refs):
            tracks[track][index] = tracks[track][index].with_changes(**changes)
        return Script(tracks, self.modes, self.sounds)

    def copied_keys(self, refs) -> list[tuple[str, Key]]:
        """The keys ``refs`` as a clipboard: [(track, key)] with times from the earliest (0 s)."""
        refs = self._refs(refs)
        if not refs:
            return []
        first = min(self.tracks[t][i].time for t, i in refs)
        return [(t, self.tracks[t][i].with_changes(time=self.tracks[t][i].time - first)) for t, i in refs]

    def with_pasted_keys(self, clipboard, time: float, fps: float | None = None) -> tuple["Script", list[tuple[str, int]]]:
        """A clipboard of ``copied_keys`` put back from ``time`` (s), each key replacing one at the
        same time on its track; a track the script lacks is made with ``default_mode`` (so a
        pasted 'actor' track overrides): (the new script, the pasted keys' (track, index))."""
        tracks = {n: list(k) for n, k in self.tracks.items()}
        pasted: dict[str, list[Key]] = {}
        for track, key in clipboard:
            new = key.with_changes(time=_on_frame(time + key.time, fps))
            # a key pasted earlier at the same time and track is replaced too
            pasted[track] = [k for k in pasted.get(track, []) if abs(k.time - new.time) > SAME_TIME] + [new]
        placed = []
        for track, new_keys in pasted.items():
            old = [k for k in tracks.get(track, []) if all(abs(k.time - n.time) > SAME_TIME for n in new_keys)]
            tracks[track] = old + new_keys
            placed += [(track, len(old) + j) for j in range(len(new_keys))]
        return self._placed(tracks, sorted(placed))

    # text form ------------------------------------------------------------------------------
    def to_text(self) -> str:
        """The script as text (format ``script N`` / ``track NAME MODE`` / one key a line), which
        ``Script.from_text`` reads back exactly."""
        lines = [f"script {TEXT_VERSION}"]
        for name, keys in self.tracks.items():
            lines.append(f"track {name} {self.modes[name]}")
            for k in keys:
                time = f"{k.time:g}"
                parts = [time if float(time) == k.time else repr(k.time), k.interpolation]
                if k.interpolation == "kb":
                    parts += [f"t={k.tension:g}", f"c={k.continuity:g}", f"b={k.bias:g}"]
                if isinstance(k.value, str):
                    parts.append(f"@{k.value}")
                if k.intensity != 1.0:
                    parts.append(f"*{k.intensity!r}")
                if not isinstance(k.value, str):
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
            expression, intensity = None, 1.0
            for word in words[2:]:
                if word.startswith("@"):
                    if expression is not None or values:
                        fail("a key has either one @EXPRESSION or NAME=VALUE pairs")
                    expression = word[1:]
                    continue
                if word.startswith("*"):
                    try:
                        intensity = float(word[1:])
                    except ValueError:
                        fail(f"{word!r} is not an intensity (*NUMBER)")
                    continue
                if expression is not None:
                    fail("a key has either one @EXPRESSION or NAME=VALUE pairs")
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
                tracks[current].append(Key(time, values if expression is None else expression, words[1], shape["t"],
                                           shape["c"], shape["b"], label.strip() or None, intensity))
            except FaceError as exc:
                fail(str(exc))
        if not seen_header:
            raise FaceError("script is empty: the first line must be 'script 1'")
        return cls(tracks, modes)


def script_to_json(script: Script) -> dict:
    """The JSON form kept in project files (``Project.extras["scripts"]``); each sound's
    file is its ``bytes``, which the project file stores as a member of its own."""
    def key_json(k: Key) -> dict:
        entry = {"time": k.time, "interpolation": k.interpolation}
        if isinstance(k.value, str):
            entry["expression"] = k.value
        else:
            entry["values"] = dict(k.values)
        for name, default in (("tension", 0.0), ("continuity", 0.0), ("bias", 0.0), ("intensity", 1.0)):
            if getattr(k, name) != default:
                entry[name] = getattr(k, name)
        if k.label:
            entry["label"] = k.label
        return entry

    data = {"version": TEXT_VERSION, "tracks": [{"name": name, "mode": script.modes[name],
                                                 "keys": [key_json(k) for k in keys]}
                                                for name, keys in script.tracks.items()]}
    if script.sounds:
        data["sounds"] = [{"name": x.name, "start": x.start, "data": x.data} for x in script.sounds]
    return data


def script_from_json(data) -> Script:
    """Inverse of ``script_to_json``; a malformed entry raises FaceError naming the track."""
    if not isinstance(data, dict) or not isinstance(data.get("tracks"), list):
        raise FaceError("a script in JSON is {'version': 1, 'tracks': [...]}")
    tracks, modes = {}, {}
    for entry in data["tracks"]:
        try:
            name = entry["name"]
            tracks[name] = [Key(k["time"], k["expression"] if "expression" in k else k.get("values", {}),
                                k.get("interpolation", "linear"), k.get("tension", 0.0), k.get("continuity", 0.0),
                                k.get("bias", 0.0), k.get("label"), k.get("intensity", 1.0)) for k in entry["keys"]]
            modes[name] = entry.get("mode", "add")
        except (KeyError, TypeError, AttributeError, ValueError) as exc:   # FaceError too: name the track
            what = entry.get("name", "?") if isinstance(entry, dict) else entry
            raise FaceError(f"script track {what!r} is malformed ({exc})") from None
    sounds = []
    if not isinstance(data.get("sounds", []), list):
        raise FaceError("a script's sounds must be a list")
    for entry in data.get("sounds", []):
        try:
            sounds.append(Sound(entry["data"], entry.get("start", 0.0), entry.get("name", "sound")))
        except (KeyError, TypeError, AttributeError, ValueError) as exc:
            raise FaceError(f"a sound of the script is malformed ({exc})") from None
    return Script(tracks, modes, sounds)
