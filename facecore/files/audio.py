"""Audio files: decode WAV, FLAC, OGG and MP3 (and anything else ffmpeg reads) into samples.

libsndfile (the ``soundfile`` package) decodes in-process; a format it does not know goes
through the ffmpeg binary that imageio-ffmpeg ships (already needed for video). Decoding
works from the file's bytes, so a sound kept inside a project decodes the same way as the
file it came from.
"""
from __future__ import annotations

import io
import os
import subprocess
from fractions import Fraction

import numpy as np

from ..errors import FaceError
from .reading import as_path, read_regular_file

MAX_AUDIO_BYTES = 256 << 20   # about 25 minutes of 44.1 kHz stereo WAV, hours of MP3
# ffmpeg decodes to this rate when libsndfile cannot read a file
_FFMPEG_RATE = 44100


def read_audio_bytes(path) -> bytes:
    """The bytes of the audio file at ``path``: a regular file of at most ``MAX_AUDIO_BYTES``;
    a missing, non-regular or larger file raises FaceError."""
    path = as_path(path, "audio file")
    if not os.path.lexists(path):
        raise FaceError(f"audio file {path} does not exist")
    return read_regular_file(path, "audio file", MAX_AUDIO_BYTES)


def decode_audio(data: bytes, name: str = "audio") -> tuple[np.ndarray, int]:
    """((N,) float32 mono samples in [-1, 1], sample rate in Hz) of an audio file's bytes.

    Stereo and multichannel files are averaged down to mono. ``name`` names the file in errors.
    """
    if not isinstance(data, (bytes, bytearray)) or not data:
        raise FaceError(f"{name} is empty: no audio data")
    try:
        import soundfile

        samples, rate = soundfile.read(io.BytesIO(bytes(data)), dtype="float32", always_2d=True)
    except ImportError:   # soundfile is a dependency, but ffmpeg alone still decodes everything
        samples, rate = _ffmpeg_decode(bytes(data), name)
    except (RuntimeError, TypeError, ValueError):   # libsndfile's "format not recognised" and kin
        samples, rate = _ffmpeg_decode(bytes(data), name)
    if samples.shape[0] == 0:
        raise FaceError(f"{name} holds no audio samples")
    return np.ascontiguousarray(samples.mean(axis=1), dtype=np.float32), int(rate)


def _ffmpeg_decode(data: bytes, name: str) -> tuple[np.ndarray, int]:
    """((N, 1) float32, rate): ffmpeg reads any container from stdin and writes raw mono floats."""
    import imageio_ffmpeg

    command = [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-i", "pipe:0",
               "-vn", "-ac", "1", "-ar", str(_FFMPEG_RATE), "-f", "f32le", "pipe:1"]
    try:
        result = subprocess.run(command, input=data, capture_output=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise FaceError(f"cannot decode {name}: ffmpeg failed ({exc})") from None
    samples = np.frombuffer(result.stdout, dtype="<f4")
    if result.returncode != 0 or samples.size == 0:
        why = result.stderr.decode(errors="replace").strip().splitlines()
        raise FaceError(f"cannot read {name}: it is not an audio file in a format this machine decodes "
                        f"(WAV, FLAC, OGG, MP3{'; ffmpeg says: ' + why[-1] if why else ''})")
    return samples.reshape(-1, 1), _FFMPEG_RATE


def resample(samples: np.ndarray, rate: int, target: int) -> np.ndarray:
    """(M,) float ``samples`` (N,) taken at ``rate`` Hz, resampled to ``target`` Hz by a
    polyphase filter (M = ceil(N * target / rate)); the up/down ratio is the exact fraction
    for the usual rates (44.1 kHz -> 16 kHz is 160/441)."""
    from scipy.signal import resample_poly

    if rate == target:
        return np.asarray(samples, dtype=np.float32)
    ratio = Fraction(int(target), int(rate)).limit_denominator(2000)
    return resample_poly(np.asarray(samples, dtype=np.float64), ratio.numerator, ratio.denominator).astype(np.float32)
