"""Lip-sync benchmark: ``fc.speech_from_audio`` on about 10 s of speech (espeak-ng's US English
voice), with the transcript (forced alignment, the target: at most 5 s) and without
(phoneme recognition), next to decoding and resampling the same file, measured in the same run."""
from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import facecore as fc
from facecore.animation import lipsync
from facecore.files.audio import decode_audio, resample

from ._timing import best_time, table

TEXT = ("Animators start from dialogue that has already been recorded. The mouth shapes follow the voice, "
        "and every key can still be moved by hand. Peter picked a peck of pickled peppers, and Bruno said hello.")


def run() -> str:
    if shutil.which("espeak-ng") is None:
        return "### Lip sync\n\nespeak-ng is not installed: no voice to align (make system-packages)\n"
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "voice.wav"
        subprocess.run(["espeak-ng", "-v", "en-us", "-w", str(path), TEXT], check=True)
        sound = fc.Sound.from_file(path)
        samples, rate = sound.samples()
        decode_s = best_time(lambda: resample(decode_audio(sound.data)[0], rate, lipsync.RATE), 3)
        align_s = best_time(lambda: fc.speech_from_audio(path, TEXT), 3)
        recognise_s = best_time(lambda: fc.speech_from_audio(path), 3)
        keys = fc.speech_from_audio(path, TEXT)
    rows = [[f"{sound.duration:.1f}", "aligned (transcript)", align_s, align_s / sound.duration,
             "yes" if align_s <= 5.0 else "no", len(keys)],
            [f"{sound.duration:.1f}", "recognised (no transcript)", recognise_s, recognise_s / sound.duration, "", ""],
            [f"{sound.duration:.1f}", "baseline: decode + resample to 16 kHz", decode_s, decode_s / sound.duration,
             "", ""]]
    return table("Lip sync from audio (best of 3)", ["audio s", "what", "seconds", "x real time", "<= 5 s", "keys"],
                 rows)
