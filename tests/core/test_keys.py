import pytest
from hypothesis import given
from hypothesis import strategies as st

import facecore as fc
from facecore.animation import Key, evaluate_track


def test_exact_at_keys_and_holds_outside():
    keys = [Key(0, {"VERTICAL_JAW": 0.0}), Key(1, {"VERTICAL_JAW": 0.8}, "ease"), Key(3, {"VERTICAL_JAW": 0.2})]
    for k in keys:
        assert evaluate_track(keys, k.time)["VERTICAL_JAW"] == pytest.approx(k.values["VERTICAL_JAW"])
    assert evaluate_track(keys, -5)["VERTICAL_JAW"] == 0.0
    assert evaluate_track(keys, 9)["VERTICAL_JAW"] == 0.2


def test_linear_ease_and_step_between_keys():
    lin = [Key(0, {"a": 0.0}), Key(2, {"a": 1.0})]
    assert evaluate_track(lin, 0.5)["a"] == pytest.approx(0.25)
    ease = [Key(0, {"a": 0.0}, "ease"), Key(2, {"a": 1.0})]
    assert evaluate_track(ease, 0.5)["a"] == pytest.approx(3 * 0.25**2 - 2 * 0.25**3)
    step = [Key(0, {"a": 0.3}, "step"), Key(2, {"a": 1.0})]
    assert evaluate_track(step, 1.9)["a"] == 0.3


def test_kb_with_zero_parameters_is_catmull_rom():
    keys = [Key(t, {"a": y}, "kb") for t, y in zip((0, 1, 2, 3), (0.0, 1.0, 0.0, 1.0))]
    # Catmull-Rom on unit spacing: tangent at key 1 = (p2 - p0) / 2 = 0, at key 2 = (p3 - p1) / 2 = 0
    s = 0.5
    expected = (2 * s**3 - 3 * s**2 + 1) * 1.0 + (-2 * s**3 + 3 * s**2) * 0.0
    assert evaluate_track(keys, 1.5)["a"] == pytest.approx(expected)
    tense = [Key(t, {"a": y}, "kb", tension=1.0) for t, y in zip((0, 1, 2, 3), (0.0, 1.0, 3.0, 1.0))]
    # tension 1 gives zero tangents: the span is a plain smoothstep
    assert evaluate_track(tense, 1.25)["a"] == pytest.approx(1.0 + 2.0 * (3 * 0.25**2 - 2 * 0.25**3))


@given(st.lists(st.floats(-1, 1), min_size=2, max_size=6), st.floats(0, 1))
def test_linear_stays_between_neighbouring_keys(values, s):
    keys = [Key(i, {"a": y}) for i, y in enumerate(values)]
    i = int(s * (len(values) - 1) * 0.999)
    y = evaluate_track(keys, i + 0.5)["a"]
    assert min(values[i], values[i + 1]) - 1e-12 <= y <= max(values[i], values[i + 1]) + 1e-12


@pytest.mark.parametrize("kwargs, message", [
    ({"time": "soon", "value": {}}, "time must be a number"),
    ({"time": 0, "value": {"a": "x"}}, "value of 'a'"),
    ({"time": 0, "value": {}, "interpolation": "cubic"}, "interpolation must be one of"),
    ({"time": 0, "value": {}, "tension": 2}, r"tension must lie in \[-1.0, 1.0\]"),
    ({"time": 0, "value": 3}, "a key's value must be"),
    ({"time": 0, "value": "big smile"}, "an expression name must be a word"),
])
def test_bad_keys(kwargs, message):
    with pytest.raises(fc.FaceError, match=message):
        Key(**kwargs)


from facecore.animation import Script  # noqa: E402


def demo_script():
    return Script({
        "speech": [Key(0, {"VERTICAL_JAW": 0.5, "CLOSE_UPPER_LIP": 0.2}, label="K"),
                   Key(0.4, {"VERTICAL_JAW": 0.0}, "kb", tension=0.2, bias=-0.1)],
        "emotion": [Key(0, {"VERTICAL_JAW": 0.25}), Key(1.0, {"LEFT_ZYGOMATIC": 0.75}, "ease", label="smile")],
    }, modes={"emotion": "add"})


def test_tracks_add_and_override_with_clamping():
    script = demo_script()
    at0 = script.evaluate(0.0)
    assert at0["VERTICAL_JAW"] == pytest.approx(0.75)          # speech 0.5 + emotion 0.25
    assert script.evaluate(0.0, ranges={"VERTICAL_JAW": (0, 0.6)})["VERTICAL_JAW"] == 0.6
    over = Script({"a": [Key(0, {"x": 1.0})], "b": [Key(0, {"x": 0.25})]}, modes={"b": "override"})
    assert over.evaluate(0)["x"] == 0.25
    assert script.duration == 1.0


def test_text_round_trip_is_identical():
    script = demo_script()
    text = script.to_text()
    back = Script.from_text(text)
    assert back == script
    assert back.to_text() == text
    assert "| K" in text and "kb t=0.2 c=0 b=-0.1" in text


@pytest.mark.parametrize("text, message", [
    ("", "script is empty"),
    ("hello\n", "line 1: the first line must be 'script 1'"),
    ("script 9\n", "newer Human Factory"),
    ("script 1\n0 linear a=1\n", "line 2: a key must come after a 'track' line"),
    ("script 1\ntrack s\n0 cubic a=1\n", "line 3: a key line is"),
    ("script 1\ntrack s\nsoon linear a=1\n", "line 3: 'soon' is not a time"),
    ("script 1\ntrack s\n0 linear a=x\n", "line 3: 'x' is not a number"),
    ("script 1\ntrack s\ntrack s\n", "line 3: track 's' appears twice"),
    ("script 1\ntrack s mix\n", "line 2: a track line is"),
])
def test_bad_scripts_name_the_line(text, message):
    with pytest.raises(fc.FaceError, match=message):
        Script.from_text(text)
