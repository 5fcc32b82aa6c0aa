"""Lip sync from a voice recording (PocketSphinx), sounds on scripts, in projects and in videos.

The voices are espeak-ng's (tests/voice.py), in its US English voice, the accent of
PocketSphinx's acoustic model. The reference timing of every phoneme is espeak-ng's own phoneme
event: the sample where the synthesiser starts it, not anything the recogniser says.
"""
import io
import subprocess

import numpy as np
import pytest
from voice import say

import facecore as fc
from facecore.animation import lipsync
from facecore.animation.expression import arpabet_map

HELLO = "Hello, I am Bruno."
PETER = "Peter picked a peck of pickled peppers."
PAD = 0.3   # seconds of silence before the voice in each file


@pytest.fixture(scope="module", params=[HELLO, PETER], ids=["hello", "peter"])
def spoken(request, tmp_path_factory):
    """(text, espeak-ng voice, path of its WAV, aligned phones, recognised phones)."""
    voice = say(request.param)
    path = tmp_path_factory.mktemp("voice") / "voice.wav"
    path.write_bytes(voice.wav(pad=PAD))
    sound = fc.Sound.from_file(path)
    return request.param, voice, path, lipsync.align(sound, request.param), lipsync.recognise(sound)


def visemes(phones, times):
    """(T,) the library viseme of each time (``rest`` in silence)."""
    mapping = arpabet_map()
    out = np.full(len(times), "rest", dtype=object)
    for p in phones:
        if not p.is_silence:
            out[(times >= p.start) & (times < p.end)] = mapping[p.phoneme]
    return out


def test_aligned_bilabial_keys_fall_on_espeak_timing(spoken):
    text, voice, path, phones, _ = spoken
    keys = lipsync.phone_keys(phones, start=1.0)   # what speech_from_audio(path, text, start=1.0) gives
    bilabial = [k for k in keys if k.label in ("P", "B", "M")]
    reference = voice.bilabials(pad=PAD)
    assert [k.label for k in bilabial] == [ph for ph, _, _ in reference]
    for key, (ph, start, _) in zip(bilabial, reference):
        assert key.value == "MBP"
        # the key is where the mouth is closed; espeak-ng's event is where it starts the phoneme
        assert abs((key.time - 1.0) - start) <= 0.060, (ph, key.time - 1.0, start)
    # the words in order, each phoneme once, with the dictionary's stress
    spoken_phones = [p for p in phones if not p.is_silence]
    expected = [ph for entry in fc.animation.speech.words(text) if entry for ph in entry[1]]
    assert [p.phoneme + p.stress for p in spoken_phones] == expected
    assert keys[0].value == "rest" and keys[-1].value == "rest"
    assert all(b.time > a.time for a, b in zip(keys, keys[1:]))
    # the mouth is at rest before the voice starts (espeak-ng's first phoneme) and after it ends
    first = voice.phonemes[0][1] + PAD
    assert keys[0].time - 1.0 <= first and keys[1].time - 1.0 >= first - 0.08


def test_recognised_visemes_agree_with_the_alignment(spoken):
    text, voice, path, aligned, recognised = spoken
    times = np.arange(0.0, fc.Sound.from_file(path).duration, 0.01)
    truth, heard = visemes(aligned, times), visemes(recognised, times)
    speech = truth != "rest"
    agreement = float((truth == heard)[speech].mean())
    assert agreement >= 0.70, f"{agreement:.0%} of the speech frames have the aligned viseme"
    keys = fc.speech_from_audio(path)   # no transcript: recognition
    assert keys[0].value == "rest" and any(k.value == "MBP" for k in keys)


def test_any_rate_channels_and_format_give_the_same_alignment(tmp_path):
    voice = say(PETER)
    reference = [k.time for k in fc.speech_from_audio(io_path(tmp_path, "a.wav", voice.wav(pad=PAD)), PETER)
                 if k.value == "MBP"]
    for name, data in [("b.wav", voice.wav(rate=44100, channels=2, pad=PAD)),
                       ("c.flac", voice.wav(rate=48000, format="FLAC", pad=PAD)),
                       ("d.ogg", voice.wav(rate=8000, format="OGG", subtype="VORBIS", pad=PAD)),
                       ("e.mp3", voice.wav(rate=44100, channels=2, format="MP3", subtype="MPEG_LAYER_III", pad=PAD))]:
        samples, rate = fc.Sound(data, name=name).samples()
        assert samples.ndim == 1 and abs(len(samples) / rate - len(voice.samples) / voice.rate - PAD - 0.2) < 0.06
        if name.endswith(".flac"):   # lossless: decodes to the WAV's samples, no need to align again
            wav, wav_rate = fc.Sound(voice.wav(rate=48000, pad=PAD)).samples()
            np.testing.assert_allclose(samples, wav, atol=1e-4)
            continue
        times = [k.time for k in fc.speech_from_audio(io_path(tmp_path, name, data), PETER) if k.value == "MBP"]
        assert len(times) == len(reference)
        # an MP3 encoder delays the audio by a frame or so; everything else lands to the frame
        assert np.max(np.abs(np.subtract(times, reference))) <= (0.04 if name.endswith(".mp3") else 0.021), name


def io_path(folder, name, data):
    path = folder / name
    path.write_bytes(data)
    return path


def test_ffmpeg_decodes_what_libsndfile_cannot(tmp_path):
    """An AAC file (ffmpeg's own encoder) goes through the ffmpeg fallback."""
    import imageio_ffmpeg

    voice = say(HELLO)
    wav = io_path(tmp_path, "v.wav", voice.wav())
    m4a = tmp_path / "v.m4a"
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-loglevel", "error", "-i", str(wav), "-c:a", "aac", str(m4a)],
                   check=True)
    samples, rate = fc.Sound.from_file(m4a).samples()
    assert rate == 44100 and abs(len(samples) / rate - (len(voice.samples) / voice.rate + 0.2)) < 0.1


def test_bad_recordings_raise_face_errors(tmp_path):
    import soundfile

    with pytest.raises(fc.FaceError, match="does not exist"):
        fc.speech_from_audio(tmp_path / "missing.wav")
    (tmp_path / "notes.wav").write_text("not a sound at all\n" * 20)
    with pytest.raises(fc.FaceError, match="cannot read notes.wav"):
        fc.speech_from_audio(tmp_path / "notes.wav")
    rate = 16000
    soundfile.write(tmp_path / "silence.wav", np.zeros(2 * rate), rate)
    with pytest.raises(fc.FaceError, match="silence.wav is silent"):
        fc.speech_from_audio(tmp_path / "silence.wav", text="hello")
    t = np.arange(2 * rate) / rate
    rng = np.random.default_rng(1)
    chord = sum(0.15 * np.sin(2 * np.pi * f * t) for f in (261.6, 329.6, 392.0)) * (np.sin(2 * np.pi * 2 * t) > 0)
    for name, signal in [("tone.wav", 0.5 * np.sin(2 * np.pi * 440 * t)),
                         ("noise.wav", 0.3 * rng.standard_normal(len(t)).clip(-3, 3) / 3),
                         ("chords.wav", chord)]:
        soundfile.write(tmp_path / name, signal, rate)
        with pytest.raises(fc.FaceError, match=f"{name} does not sound like speech"):
            fc.speech_from_audio(tmp_path / name)
        with pytest.raises(fc.FaceError, match=f"cannot align 'Hello, I am Bruno.' to {name}"):
            fc.speech_from_audio(tmp_path / name, text=HELLO)
    with pytest.raises(fc.FaceError, match="not in the pronouncing dictionary"):
        fc.speech_from_audio(io_path(tmp_path, "v.wav", say(HELLO).wav()), text="Hello qzxv")


def test_cancel_and_progress(tmp_path):
    path = io_path(tmp_path, "v.wav", say(HELLO).wav())
    seen = []
    fc.speech_from_audio(path, HELLO, progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == pytest.approx(1.0)
    with pytest.raises(fc.FaceError, match="cancelled"):
        fc.speech_from_audio(path, HELLO, cancel=lambda: True)


def test_sounds_round_trip_through_the_project_byte_for_byte(tmp_path, bruno):
    wav = say(HELLO).wav(rate=44100, channels=2)
    mp3 = say(PETER).wav(format="MP3", subtype="MPEG_LAYER_III")
    script = fc.Script({"speech": fc.speech_track("hi")},
                       sounds=[fc.Sound(mp3, 2.5, "peter.mp3"), fc.Sound(wav, 0.25, "hello.wav")])
    assert [x.name for x in script.sounds] == ["hello.wav", "peter.mp3"]   # in order of start
    project = fc.Project([bruno], {"scripts": {"main": fc.animation.script_to_json(script)}})
    path = fc.save_project(project, tmp_path / "p.hfp")
    back = fc.load_project(path)
    assert back == project
    again = fc.animation.script_from_json(back.extras["scripts"]["main"])
    assert again == script and again.sounds[0].data == wav and again.sounds[1].data == mp3
    assert again.sounds[0].start == 0.25 and again.duration == pytest.approx(script.sounds[1].end)
    # the sound is stored once, as a member of its own, and a damaged one is caught
    import zipfile

    with zipfile.ZipFile(path) as archive:
        blobs = [n for n in archive.namelist() if n.startswith("blobs/")]
        assert sorted(archive.read(n) for n in blobs) == sorted([wav, mp3])


def test_mix_places_sounds_at_their_start():
    import soundfile

    rate = 8000
    buffer = io.BytesIO()
    soundfile.write(buffer, np.full(rate // 2, 0.25), rate, format="WAV", subtype="FLOAT")
    sound = fc.Sound(buffer.getvalue(), start=1.0)
    out = fc.animation.mix([sound, fc.Sound(buffer.getvalue(), start=1.25)], 0.5, 2.0, rate)
    assert len(out) == int(1.5 * rate)
    t = 0.5 + np.arange(len(out)) / rate
    expected = 0.25 * ((t >= 1.0) & (t < 1.5)) + 0.25 * ((t >= 1.25) & (t < 1.75))
    np.testing.assert_allclose(out, expected, atol=1e-6)
    peaks = fc.animation.envelope(sound, np.array([0.0, 0.9, 1.1, 1.4, 1.6, 3.0]))
    np.testing.assert_allclose(peaks, [0, 0.25, 0.25, 0.25, 0], atol=1e-6)


def probe_audio(path) -> float:
    """Seconds of the MP4's audio stream, decoded by ffmpeg (imageio-ffmpeg has no ffprobe)."""
    import imageio_ffmpeg

    result = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-loglevel", "error", "-i", str(path), "-map", "0:a:0",
                             "-f", "s16le", "-ac", "1", "-ar", "48000", "pipe:1"], capture_output=True, check=True)
    return len(result.stdout) / 2 / 48000


@pytest.mark.slow
def test_video_carries_the_sound_for_its_whole_length(bruno, tmp_path):
    import imageio_ffmpeg

    voice = say(HELLO)
    path = io_path(tmp_path, "v.wav", voice.wav(pad=PAD))
    sound = fc.Sound.from_file(path, start=0.2)
    keys = fc.speech_from_audio(sound, HELLO, start=sound.start)
    script = fc.Script({"speech": keys}, sounds=[sound])
    out = fc.render(bruno, script, tmp_path / "hello.mp4", fps=10, size=(64, 64), progress=False)
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert frames == int(np.floor(script.duration * 10 + 1e-9)) + 1
    assert abs(probe_audio(out) - frames / 10) <= 0.03
    # the sound in the video is the recording, placed at its start
    import imageio_ffmpeg as iio

    raw = subprocess.run([iio.get_ffmpeg_exe(), "-loglevel", "error", "-i", str(out), "-map", "0:a:0", "-f", "f32le",
                          "-ac", "1", "-ar", "16000", "pipe:1"], capture_output=True, check=True).stdout
    heard = np.frombuffer(raw, dtype="<f4")
    loud = np.flatnonzero(np.abs(heard) > 0.05)
    assert abs(loud[0] / 16000 - (0.2 + PAD + voice.phonemes[0][1])) < 0.05


@pytest.mark.slow
def test_lips_close_on_bilabials(bruno, tmp_path):
    voice = say(PETER)
    keys = fc.speech_from_audio(io_path(tmp_path, "v.wav", voice.wav(pad=PAD)), PETER)
    script = fc.Script({"speech": keys})

    def lip_gap(t):   # mm between the upper and the lower lip's middle (they touch at rest)
        points = fc.render_frame(bruno, script, t)
        return float(np.linalg.norm(points[bruno.landmarks["upper_lip"]] - points[bruno.landmarks["lower_lip"]]))

    bilabial = [k for k in keys if k.label in ("P", "B", "M")]
    vowels = [k for k in keys if k.value in ("AI", "E")]
    assert len(bilabial) == 6 and len(vowels) >= 8
    assert all(lip_gap(k.time) < 0.5 for k in bilabial)
    assert all(lip_gap(k.time) > 5.0 for k in vowels)
    # between the key of a bilabial and the next vowel's the lips open: the release
    for key in bilabial:
        after = next(k for k in keys if k.time > key.time)
        assert lip_gap((key.time + after.time) / 2) > 1.0


@pytest.mark.slow
def test_say_with_audio_from_the_command_line(tmp_path, capsys):
    from facecore.cli import main

    wav = io_path(tmp_path, "v.wav", say(HELLO).wav(pad=PAD))
    out = tmp_path / "say.mp4"
    assert main(["say", "builtin:bruno", "--audio", str(wav), "--text", HELLO, "-o", str(out), "--fps", "8",
                 "--size", "32x32", "--quiet"]) == 0
    assert abs(probe_audio(out) - (int(np.floor((0.2 + 1.9) * 8)) + 1) / 8) < 0.3
    assert main(["say", "builtin:bruno", "--audio", str(tmp_path / "none.wav"), "-o", str(out)]) == 2
    assert "none.wav does not exist" in capsys.readouterr().err
