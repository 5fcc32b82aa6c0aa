"""Lip sync from a voice recording: the phonemes of a sound and their times, by PocketSphinx,
turned into the keys of a speech track.

Two ways, as Rhubarb Lip Sync does:

- with the transcript, **forced alignment**: the words are aligned to the audio first, then
  the phonemes within them (PocketSphinx's two passes, ``set_align_text`` then
  ``set_alignment``), which places each phoneme to the 10 ms frame;
- without it, **phoneme recognition**: PocketSphinx's phone-loop search with its English
  phone language model (``allphone``), which needs no words but makes more mistakes.

Everything runs offline: the ``pocketsphinx`` package ships the US English acoustic model,
the dictionary and the phone language model. Audio of any rate and channel count is
resampled to the 16 kHz mono 16-bit the model was trained on.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from .. import _validate as v
from ..errors import FaceError
from ..files.audio import resample
from .expression import arpabet_map
from .keys import Key
from .sound import Sound
from .speech import _STRESS_INTENSITY, words

log = logging.getLogger(__name__)

RATE = 16000            # what the acoustic model was trained on
FRAME = 0.01            # PocketSphinx's frame step, seconds
_SILENT_PEAK = 10 ** (-50 / 20)    # -50 dBFS: below this all through, a file is silence
_MIN_PHONEMES = 3       # speech has at least this many different phonemes ...
_MAX_SHARE = 0.4        # ... and none of them makes more than this share of what was heard
_PAUSE = 0.15           # silences at least this long bring the mouth to rest
_REST_LEAD = 0.06       # the mouth leaves rest this long before a word's first phoneme
# weight of the phone language model against the acoustics in recognition: low, because the
# phone bigrams pull towards common sequences that a careful (or synthetic) voice does not follow
LANGUAGE_WEIGHT = 1.0


@dataclass(frozen=True)
class Phone:
    """One phoneme of a recording: ARPAbet ``phoneme`` (no stress digit; "SIL" for silence
    and noise) from ``start`` to ``end`` seconds of the audio; ``stress`` its digit when a
    transcript gave it ("" otherwise)."""

    phoneme: str
    start: float
    end: float
    stress: str = ""

    @property
    def is_silence(self) -> bool:
        """Whether the phone is a pause (phoneme SIL)."""
        return self.phoneme == "SIL"


def _pcm(sound: Sound) -> bytes:
    """16 kHz mono 16-bit little-endian bytes of ``sound``, checked to hold sound."""
    samples, rate = sound.samples()
    peak = float(np.abs(samples).max()) if len(samples) else 0.0
    if peak < _SILENT_PEAK:
        raise FaceError(f"{sound.name} is silent (its loudest sample is {20 * np.log10(max(peak, 1e-12)):.0f} dBFS)")
    x = resample(samples, rate, RATE).astype(np.float64)
    # Digital silence (exact zeros) has no spectrum: the model's cepstral normalisation then
    # sees -inf energies and the alignment collapses. A fixed, inaudible noise floor (-70 dBFS,
    # seeded: the same file always gives the same keys) stands in for a microphone's.
    x += 3e-4 * np.random.default_rng(0).standard_normal(len(x))
    return np.clip(np.round(x * 32767), -32768, 32767).astype("<i2").tobytes()


def _check_speech(phones: list, name: str) -> None:
    """FaceError unless the recognised ``phones`` look like speech.

    A voice-activity detector calls a steady tone or music voice, so the test is on what the
    phone recogniser makes of the sound: speech gives many different phonemes (a sentence
    uses a dozen or more, none much more often than the others), while a tone, a chord or
    a drum comes out as no phoneme or one or two repeated (music as F UW F AH M ...).
    """
    heard = [p.phoneme for p in phones if not p.is_silence]
    if not heard:
        raise FaceError(f"{name} does not sound like speech: no phoneme was heard in it")
    counts = np.unique(heard, return_counts=True)[1]
    if len(counts) < _MIN_PHONEMES or counts.max() > _MAX_SHARE * len(heard):
        raise FaceError(f"{name} does not sound like speech: it was heard as {' '.join(heard[:12])}"
                        f"{' ...' if len(heard) > 12 else ''}")


def _decoder(**options):
    from pocketsphinx import Decoder

    # lm=None: the 30 MB word language model is not needed for alignment or phone search
    return Decoder(lm=None, loglevel="FATAL", **options)   # failures come back as results, not logs


def _run(decoder, pcm: bytes, progress: Callable, done: float, cancel) -> None:
    """One decoding pass over the whole of ``pcm``; ``progress(done)`` after it.

    The utterance goes in at once (``full_utt``): the model's cepstral mean is then the whole
    recording's, as in training; fed in pieces, PocketSphinx falls back to a running estimate,
    which on a short clip misplaces phonemes. So progress and cancel act between passes (a
    cancel during a pass discards its result).
    """
    def check():
        if cancel is not None and cancel():
            raise FaceError("lip sync was cancelled")

    check()
    decoder.start_utt()
    decoder.process_raw(pcm, False, True)
    decoder.end_utt()
    check()
    progress(done)


def align(sound: Sound, text: str, pronunciations: Mapping | None = None,
          progress: Callable[[float], None] | None = None, cancel: Callable[[], bool] | None = None) -> list:
    """[Phone] of ``sound`` saying ``text``: forced alignment of the words, then of the
    phonemes within them. Stress digits come from the dictionary. FaceError when the audio
    is silent or cannot be aligned to the text (a recording that is not speech cannot)."""
    said = [w for w in words(text, pronunciations) if w is not None]
    if not said:
        raise FaceError(f"there is nothing to say in {text!r}")
    progress = progress or (lambda fraction: None)
    pcm = _pcm(sound)
    decoder = _decoder()
    # every word gets its own dictionary entry, so the text's pronunciation (and a word
    # spelled in ARPAbet) is the one aligned: hf0, hf1, ... cannot clash with real words
    names = []
    for k, (_, phones) in enumerate(said):
        names.append(f"hf{k}")
        decoder.add_word(names[-1], " ".join(ph.rstrip("012") for ph in phones), k == len(said) - 1)
    decoder.set_align_text(" ".join(names))
    _run(decoder, pcm, progress, 0.5, cancel)
    if decoder.hyp() is None:
        raise FaceError(f"cannot align {text!r} to {sound.name}: the recording does not seem to say it")
    try:
        decoder.set_alignment()
    except RuntimeError:
        raise FaceError(f"cannot align {text!r} to {sound.name}: the recording does not seem to say it") from None
    _run(decoder, pcm, progress, 1.0, cancel)
    alignment = decoder.get_alignment()
    stresses = {name: [ph[len(ph.rstrip("012")):] for ph in phones] for name, (_, phones) in zip(names, said)}
    out = []
    for word in alignment.words():
        digits = stresses.get(word.name, [])
        for k, phone in enumerate(word):
            name = phone.name if word.name in stresses else "SIL"
            out.append(Phone(name, phone.start * FRAME, (phone.start + phone.duration) * FRAME,
                             digits[k] if k < len(digits) else ""))
    return _merged_silences(out)


def recognise(sound: Sound, progress: Callable[[float], None] | None = None,
              cancel: Callable[[], bool] | None = None) -> list:
    """[Phone] of ``sound`` by phoneme recognition (no transcript). FaceError when the audio is
    silent or is not speech."""
    from pocketsphinx import get_model_path

    progress = progress or (lambda fraction: None)
    pcm = _pcm(sound)
    known = set(arpabet_map())
    decoder = _decoder(allphone=get_model_path("en-us/en-us-phone.lm.bin"), backtrace=False,
                       beam=1e-20, pbeam=1e-20, lw=LANGUAGE_WEIGHT)
    _run(decoder, pcm, progress, 1.0, cancel)
    out = [Phone(s.word if s.word in known else "SIL", s.start_frame * FRAME, (s.end_frame + 1) * FRAME)
           for s in decoder.seg() or ()]
    _check_speech(out, sound.name)
    return _merged_silences(out)


def _merged_silences(phones: list) -> list:
    """Consecutive silences (PocketSphinx gives silence and noise fillers apart) as one."""
    out: list = []
    for p in phones:
        if out and p.is_silence and out[-1].is_silence:
            out[-1] = Phone("SIL", out[-1].start, p.end)
        else:
            out.append(p)
    return out


def phone_keys(phones: Sequence[Phone], start: float = 0.0, interpolation: str = "ease") -> list:
    """Keys of a speech track for ``phones``, the audio starting at ``start`` seconds of the
    timeline: one key per phoneme at its middle (its mouth shape from the library, ``label``
    the phoneme, intensity by stress as ``speech_track``), a rest key before the first and
    after the last, and the mouth at rest through every silence of at least 0.15 s."""
    start = v.number(start, "start")
    mapping = arpabet_map()
    spoken = [p for p in phones if not p.is_silence]
    if not spoken:
        raise FaceError("there is no phoneme to make keys from")

    def at(t):   # to the tenth of a millisecond, like speech_track: the text form stays readable
        return round(start + t, 4)

    keys = [Key(at(max(0.0, spoken[0].start - _REST_LEAD)), "rest", interpolation)]
    last_spoken = spoken[-1]
    for k, p in enumerate(phones):
        if p.is_silence:
            if spoken[0].start < p.start < last_spoken.start and p.end - p.start >= _PAUSE:
                keys.append(Key(at(p.start + _REST_LEAD), "rest", interpolation))
                keys.append(Key(at(max(p.start + _REST_LEAD, p.end - _REST_LEAD)), "rest", interpolation))
            continue
        keys.append(Key(at((p.start + p.end) / 2), mapping[p.phoneme], interpolation, label=p.phoneme,
                        intensity=_STRESS_INTENSITY.get(p.stress, 1.0)))
    keys.append(Key(at(last_spoken.end + _REST_LEAD), "rest", interpolation))
    # a pause's rest keys may land on a neighbouring phoneme's time in very short phones:
    # keep times strictly increasing by dropping the later of two equal times
    out = [keys[0]]
    for key in keys[1:]:
        if key.time > out[-1].time:
            out.append(key)
    return out


def speech_from_audio(path, text: str | None = None, start: float = 0.0, pronunciations: Mapping | None = None,
                      interpolation: str = "ease", progress: Callable[[float], None] | None = None,
                      cancel: Callable[[], bool] | None = None) -> list:
    """Keys of a speech track timed to the voice in the audio file (or ``Sound``) ``path``
    (WAV, FLAC, OGG, MP3, ...; any rate; mono or stereo), the audio starting at ``start``
    seconds of the timeline. With ``text`` (the transcript) the phonemes are force-aligned;
    without it they are recognised. ``progress(fraction)`` is called as decoding goes;
    ``cancel()`` returning True stops it with FaceError. FaceError for a missing file, an
    unreadable format, silence or a recording that is not speech."""
    sound = path if isinstance(path, Sound) else Sound.from_file(path)
    if text is not None and not str(text).strip():
        text = None
    phones = align(sound, text, pronunciations, progress, cancel) if text is not None else \
        recognise(sound, progress, cancel)
    log.info("lip sync of %s: %d phonemes", sound.name, sum(not p.is_silence for p in phones))
    return phone_keys(phones, start, interpolation)
