"""Live Link Face captures (Epic's iPhone app; ARKit face tracking) as scripts.

The CSV has a header ``Timecode,BlendShapeCount,EyeBlinkLeft,...,TongueOut`` (the 52 ARKit
curves, capitalised), then ``HeadYaw,HeadPitch,HeadRoll`` and the eyes' ``LeftEyeYaw`` ...
(radians). A timecode is ``HH:MM:SS:FF.fff`` (frame FF and its fraction at the capture rate,
60 fps by default) or a plain frame number.

Times are seconds from the first row. Dropped frames are gaps in the timecodes: the keys keep
their real times and the linear inbetweening bridges the gap; repeated or backward timecodes
(a clock glitch) are dropped; a timecode past midnight wraps.

An actor with ARKit targets (ICT's, named ``eyeBlink_L`` or ``eyeBlinkLeft``) plays the curves
directly; any other actor gets them through ``arkit.ARKIT_TO_AMA``. The head rotations become
HEAD_TURN / HEAD_NOD / HEAD_ROLL (yaw to the actor's left, pitch down and roll to the left
positive, each divided by the actor's TURN_MAX / NOD_MAX / ROLL_MAX). The eyes' own yaw / pitch
columns are not read: the eyeLook* curves carry the gaze.
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from ..actor import Actor
from ..errors import FaceError
from ..files.reading import read_text_file
from .arkit import ARKIT_BLENDSHAPES, arkit_to_parameters
from .expression import clamp
from .keys import Key
from .procedures import basic_parameters, parameter_ranges
from .script import Script

HEAD_COLUMNS = ("HeadYaw", "HeadPitch", "HeadRoll")
MAX_CSV_BYTES = 64 << 20   # about 40 minutes of a 60 fps capture; parsed rows take ~5x the text
TRACK = "capture"


def _seconds(code: str, fps: float) -> float:
    code = code.strip()
    parts = code.split(":")
    try:
        if len(parts) == 1:
            return float(parts[0]) / fps
        if len(parts) != 4:
            raise ValueError
        h, m, s = (int(x) for x in parts[:3])
        return h * 3600 + m * 60 + s + float(parts[3]) / fps
    except ValueError:
        raise FaceError(f"bad timecode {code!r}: expected HH:MM:SS:FF.fff or a frame number") from None


def read_live_link_csv(source, fps: float = 60.0) -> tuple[np.ndarray, dict, np.ndarray | None]:
    """Parse a Live Link Face CSV (a path, or its text).

    Returns
    -------
    times : (N,) float seconds from the first kept frame, strictly increasing
    curves : {ARKit name: (N,) float weights in [0, 1]} for the ARKit columns present
    head : (N, 3) float radians (yaw, pitch, roll), or None without head columns
    """
    if isinstance(fps, bool) or not isinstance(fps, (int, float, np.integer, np.floating)) or not 0 < fps < 1e6:
        raise FaceError(f"fps must be a number > 0, got {fps!r}")
    if isinstance(source, (str, Path)) and "\n" not in str(source):
        # a regular file of bounded size, UTF-8 (a FIFO or /dev/zero would hang or fill memory)
        text = read_text_file(source, "Live Link CSV", MAX_CSV_BYTES)
        try:
            return _parse(text, fps)
        except FaceError as exc:
            raise FaceError(f"cannot read Live Link CSV {Path(source).name}: {exc}") from None
    return _parse(str(source), fps)


def _parse(text: str, fps: float):
    try:
        rows = list(csv.reader(io.StringIO(text)))
    except csv.Error as exc:   # NUL bytes, a field over csv's size limit
        raise FaceError(f"not a readable Live Link Face CSV: {exc}") from None
    if not rows or not rows[0] or rows[0][0].strip() != "Timecode":
        raise FaceError("not a Live Link Face CSV: the first column must be 'Timecode'")
    header = [h.strip() for h in rows[0]]
    known = {name[0].upper() + name[1:]: name for name in ARKIT_BLENDSHAPES}
    columns = {known[h]: i for i, h in enumerate(header) if h in known}
    if not columns:
        raise FaceError("the CSV has no ARKit blendshape columns (EyeBlinkLeft, JawOpen, ...)")
    body = [r for r in rows[1:] if r and any(c.strip() for c in r)]
    if not body:
        raise FaceError("the CSV has a header but no frames")
    short = [i + 2 for i, r in enumerate(body) if len(r) < len(header)]
    if short:
        raise FaceError(f"CSV line {short[0]} has fewer columns than the header ({len(header)})")
    try:
        values = np.array([[float(r[i]) if r[i].strip() else 0.0 for i in range(1, len(header))] for r in body])
    except ValueError as exc:
        raise FaceError(f"the CSV has a value that is not a number ({exc})") from None
    if not np.isfinite(values).all():
        row = int(np.flatnonzero(~np.isfinite(values).all(axis=1))[0]) + 2
        raise FaceError(f"CSV line {row} has a value that is not finite (inf or nan)")
    times = np.array([_seconds(r[0], fps) for r in body])
    if not np.isfinite(times).all():
        raise FaceError(f"CSV line {int(np.flatnonzero(~np.isfinite(times))[0]) + 2} has a timecode that is not finite")
    times = times + 86400.0 * np.cumsum(np.r_[0, np.diff(times) < -43200])   # past midnight
    keep = times > np.r_[-np.inf, np.maximum.accumulate(times)[:-1]]   # later than every row before
    times, values = times[keep] - times[keep][0], values[keep]
    curves = {name: np.clip(values[:, i - 1], 0.0, 1.0) for name, i in columns.items()}
    head = None
    if all(h in header for h in HEAD_COLUMNS):
        head = np.stack([values[:, header.index(h) - 1] for h in HEAD_COLUMNS], axis=1)
    return times, curves, head


def capture_script(actor: Actor, times: np.ndarray, curves: dict, head: np.ndarray | None = None,
                   threshold: float = 1e-3) -> Script:
    """A one-track script (``TRACK``) with a linear key per frame: the curves on ``actor``'s own
    ARKit targets when it has them, else on the AMA procedures (module docstring)."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    ranges = parameter_ranges(actor)
    basics = basic_parameters(actor)
    names = list(curves)
    matrix = np.stack([np.asarray(curves[n], dtype=float) for n in names], axis=1) if names else np.zeros((len(times), 0))
    keys = []
    for k, t in enumerate(times):   # one key per frame (frames, not vertices)
        values = arkit_to_parameters(dict(zip(names, matrix[k])), actor.targets)
        if head is not None:
            yaw, pitch, roll = np.degrees(head[k])
            values["HEAD_TURN"] = yaw / basics["TURN_MAX"]
            values["HEAD_NOD"] = pitch / basics["NOD_MAX"]
            values["HEAD_ROLL"] = roll / basics["ROLL_MAX"]
        clean = {name: round(float(x), 5) for name, x in clamp(values, ranges).items()
                 if abs(values[name]) > threshold}
        keys.append(Key(float(t), clean, "linear"))
    return Script({TRACK: keys})


def import_arkit(source, actor: Actor, fps: float = 60.0) -> Script:
    """The Live Link Face CSV ``source`` as a script for ``actor``."""
    times, curves, head = read_live_link_csv(source, fps)
    return capture_script(actor, times, curves, head)
