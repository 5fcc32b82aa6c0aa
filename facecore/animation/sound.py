"""Sounds on a script's timeline: an audio file's bytes and the time it starts.

A ``Sound`` keeps the file exactly as it was (so a project saves it byte for byte) and
decodes it on demand; decoded samples are cached by content.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _validate as v
from ..errors import FaceError
from ..files.audio import decode_audio, read_audio_bytes


@functools.lru_cache(maxsize=8)
def _decoded(data: bytes, name: str) -> tuple[np.ndarray, int]:
    samples, rate = decode_audio(data, name)
    samples.setflags(write=False)   # shared by every caller through the cache
    return samples, rate


@dataclass(frozen=True)
class Sound:
    """An audio file's ``data`` (its bytes, any format ``decode_audio`` reads) starting at
    ``start`` seconds on the timeline; ``name`` is the file's name (shown and used in errors)."""

    data: bytes
    start: float = 0.0
    name: str = "sound"

    def __post_init__(self):
        if not isinstance(self.data, (bytes, bytearray)) or not self.data:
            raise FaceError(f"a sound's data must be the non-empty bytes of an audio file, got {type(self.data).__name__}")
        object.__setattr__(self, "data", bytes(self.data))
        object.__setattr__(self, "start", v.number(self.start, "start"))
        if not isinstance(self.name, str) or not self.name:
            raise FaceError(f"a sound's name must be a non-empty string, got {self.name!r}")

    @classmethod
    def from_file(cls, path, start: float = 0.0) -> "Sound":
        """The sound of the audio file at ``path``, checked to decode."""
        path = Path(path)
        sound = cls(read_audio_bytes(path), start, path.name)
        sound.samples()
        return sound

    def samples(self) -> tuple[np.ndarray, int]:
        """((N,) float32 mono samples, rate in Hz), read-only."""
        return _decoded(self.data, self.name)

    @property
    def duration(self) -> float:
        """Seconds of sound."""
        samples, rate = self.samples()
        return len(samples) / rate

    @property
    def end(self) -> float:
        """Seconds from the script's start to the sound's end."""
        return self.start + self.duration

    def __repr__(self):
        return f"Sound({self.name!r}, start={self.start:g}, {len(self.data)} bytes)"


def envelope(sound: Sound, times: np.ndarray) -> np.ndarray:
    """(K - 1,) float: the peak |sample| of ``sound`` between consecutive timeline ``times``
    (K,) seconds (increasing), 0 outside the sound; what a waveform view draws."""
    samples, rate = sound.samples()
    times = np.asarray(times, dtype=np.float64)
    edges = np.clip(np.round((times - sound.start) * rate).astype(np.int64), 0, len(samples))
    peaks = np.zeros(max(len(times) - 1, 0), dtype=np.float32)
    full = edges[1:] > edges[:-1]
    if full.any():
        # bins are contiguous, so between two non-empty bins lie only empty ones: reduceat over
        # the non-empty starts, on the samples up to the last bin's end, takes each bin's max
        starts = edges[:-1][full]
        peaks[full] = np.maximum.reduceat(np.abs(samples[: edges[1:][full][-1]]), starts)
    return peaks


def mix(sounds, start: float, end: float, rate: int = 48000) -> np.ndarray:
    """(round((end - start) * rate),) float32: the ``sounds`` placed at their start times
    and summed over the timeline span [start, end) seconds, resampled to ``rate`` Hz and
    clipped to [-1, 1] (silence where no sound plays)."""
    from ..files.audio import resample

    if end < start:
        raise FaceError(f"end ({end}) is before start ({start})")
    out = np.zeros(int(round((end - start) * rate)), dtype=np.float32)
    for sound in sounds:
        samples, own_rate = sound.samples()
        x = resample(samples, own_rate, rate)
        first = int(round((sound.start - start) * rate))   # where the sound's sample 0 lands in out
        lo, hi = max(first, 0), min(first + len(x), len(out))
        if hi > lo:
            out[lo:hi] += x[lo - first:hi - first]
    return np.clip(out, -1.0, 1.0, out=out)
