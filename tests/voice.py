"""Synthetic speech for the lip-sync tests: espeak-ng says a sentence, and tells when it says
each phoneme.

The timings are espeak-ng's own: its library reports a phoneme event, with the sample it
starts at, for every phoneme it synthesises (``espeakINITIALIZE_PHONEME_EVENTS``), so the
reference comes from the synthesiser, not from the recogniser under test. The library is
reached through ctypes (the Debian package espeak-ng installs ``libespeak-ng.so.1``).
"""
from __future__ import annotations

import ctypes
import ctypes.util
import functools
import io
from dataclasses import dataclass

import numpy as np
import pytest

_SYNCHRONOUS = 2          # espeak_AUDIO_OUTPUT: AUDIO_OUTPUT_SYNCHRONOUS
_PHONEME_EVENTS = 0x0001  # espeakINITIALIZE_PHONEME_EVENTS
_EVENT_WORD, _EVENT_PHONEME = 1, 7
_POS_CHARACTER = 1
# espeak-ng's names of the bilabials (its phoneme table for English)
BILABIALS = {"p": "P", "b": "B", "m": "M"}


class _Id(ctypes.Union):
    _fields_ = [("number", ctypes.c_int), ("name", ctypes.c_char_p), ("string", ctypes.c_char * 8)]


class _Event(ctypes.Structure):   # espeak_EVENT in speak_lib.h
    _fields_ = [("type", ctypes.c_int), ("unique_identifier", ctypes.c_uint), ("text_position", ctypes.c_int),
                ("length", ctypes.c_int), ("audio_position", ctypes.c_int), ("sample", ctypes.c_int),
                ("user_data", ctypes.c_void_p), ("id", _Id)]


_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int, ctypes.POINTER(_Event))


@dataclass
class Voice:
    """``samples`` (N,) int16 at ``rate`` Hz, and ``phonemes`` [(espeak-ng phoneme, start s)]
    in order, ``words`` [start s] of each word."""

    samples: np.ndarray
    rate: int
    phonemes: list
    words: list

    def wav(self, rate: int | None = None, channels: int = 1, subtype: str = "PCM_16", format: str = "WAV",
            pad: float = 0.0) -> bytes:
        """The voice as an audio file's bytes, optionally resampled, in several channels,
        with ``pad`` seconds of silence before (timings shift by ``pad``)."""
        import soundfile
        from scipy.signal import resample_poly

        x = self.samples.astype(np.float64) / 32768
        x = np.concatenate([np.zeros(int(round(pad * self.rate))), x, np.zeros(int(0.2 * self.rate))])
        out_rate = rate or self.rate
        if out_rate != self.rate:
            from math import gcd

            g = gcd(out_rate, self.rate)
            x = resample_poly(x, out_rate // g, self.rate // g)
        x = np.repeat(x[:, None], channels, axis=1)
        buffer = io.BytesIO()
        soundfile.write(buffer, x, out_rate, subtype=subtype, format=format)
        return buffer.getvalue()

    def bilabials(self, pad: float = 0.0) -> list:
        """[(ARPAbet P/B/M, start s, end s)]: each bilabial and when the next phoneme starts."""
        out = []
        for k, (name, t) in enumerate(self.phonemes):
            if name in BILABIALS:
                out.append((BILABIALS[name], t + pad, self.phonemes[k + 1][1] + pad))
        return out


@functools.lru_cache(maxsize=None)
def _library():
    name = ctypes.util.find_library("espeak-ng") or "libespeak-ng.so.1"
    try:
        lib = ctypes.CDLL(name)
    except OSError:
        pytest.skip("espeak-ng is not installed (Debian package espeak-ng; `make test` installs it)")
    rate = lib.espeak_Initialize(_SYNCHRONOUS, 0, None, _PHONEME_EVENTS)
    if rate <= 0:
        pytest.skip("espeak-ng could not start (no voice data)")
    lib.espeak_SetVoiceByName(b"en-us")   # the accent of PocketSphinx's model
    return lib, rate


@functools.lru_cache(maxsize=None)
def say(text: str, speed: int = 175) -> Voice:
    """espeak-ng saying ``text`` at ``speed`` words a minute."""
    lib, rate = _library()
    chunks, phonemes, words = [], [], []

    def on_audio(wav, n, events):
        if wav and n > 0:
            chunks.append(np.ctypeslib.as_array(wav, (n,)).copy())
        k = 0
        while events[k].type != 0:
            event = events[k]
            if event.type == _EVENT_PHONEME:
                phonemes.append((event.id.string.decode(), event.sample / rate))
            elif event.type == _EVENT_WORD:
                words.append(event.sample / rate)
            k += 1
        return 0

    callback = _CALLBACK(on_audio)   # kept alive until synthesis returns
    lib.espeak_SetSynthCallback(callback)
    lib.espeak_SetParameter(1, speed, 0)   # espeakRATE, absolute
    data = text.encode()
    lib.espeak_Synth(data, len(data) + 1, 0, _POS_CHARACTER, 0, 0, None, None)
    lib.espeak_Synchronize()
    return Voice(np.concatenate(chunks), rate, phonemes, words)
