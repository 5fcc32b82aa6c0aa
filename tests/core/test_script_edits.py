"""Script edits as the timeline makes them (move, add, delete, change, copy and paste keys): each
returns a new script and leaves the old one as it was."""
import pytest
from hypothesis import given
from hypothesis import strategies as st

import facecore as fc
from facecore.animation.script import default_mode


def _script():
    return fc.Script({"emotion": [fc.Key(0.0, "rest"), fc.Key(1.0, "smile"), fc.Key(2.0, "surprise")],
                      "actor": [fc.Key(0.0, {"l": 0.0}), fc.Key(2.0, {"l": 1.0})]},
                     modes={"actor": "override"})


def test_add_replaces_a_key_at_the_same_time_and_says_where_it_went():
    script = _script()
    added, ref = script.with_key("emotion", fc.Key(1.5, "laugh"))
    assert [(k.time, k.value) for k in added.tracks["emotion"]] == [(0, "rest"), (1, "smile"), (1.5, "laugh"),
                                                                     (2, "surprise")]
    assert ref == ("emotion", 2)
    replaced, ref = added.with_key("emotion", fc.Key(1.0, "blink"))
    assert [k.value for k in replaced.tracks["emotion"]] == ["rest", "blink", "laugh", "surprise"] and ref == (
        "emotion", 1)
    assert [k.value for k in script.tracks["emotion"]] == ["rest", "smile", "surprise"]   # unchanged


def test_new_tracks_take_the_default_mode():
    assert default_mode("actor") == "override" and default_mode("eyes") == "add"
    script, _ = fc.Script().with_key("actor", fc.Key(0.0, {"l": 0.5}))
    assert script.modes["actor"] == "override"
    script, _ = script.with_key("eyes", fc.Key(0.0, "blink"))
    assert script.modes["eyes"] == "add"


def test_move_snaps_to_frames_never_before_zero_and_resorts():
    script = _script()
    moved, refs = script.with_moved_keys([("emotion", 0)], 1.23, fps=10)
    assert [(k.time, k.value) for k in moved.tracks["emotion"]] == [(1.0, "smile"), (1.2, "rest"), (2.0, "surprise")]
    assert refs == [("emotion", 1)] and moved.modes == script.modes
    early, refs = script.with_moved_keys([("emotion", 1), ("actor", 1)], -5.0)
    assert early.tracks["emotion"][0].time == 0.0 and early.tracks["actor"][0].time == 0.0
    assert sorted(refs) == refs and len(refs) == 2


def test_delete_and_change_keys():
    script = _script()
    fewer = script.without_keys([("emotion", 1), ("actor", 0)])
    assert [k.value for k in fewer.tracks["emotion"]] == ["rest", "surprise"]
    assert [k.values["l"] for k in fewer.tracks["actor"]] == [1.0] and fewer.modes["actor"] == "override"
    changed = script.with_changed_keys([("emotion", 0), ("emotion", 2)], interpolation="kb", tension=0.5)
    assert [(k.interpolation, k.tension) for k in changed.tracks["emotion"]] == [("kb", 0.5), ("linear", 0.0),
                                                                                   ("kb", 0.5)]
    with pytest.raises(fc.FaceError, match="tension"):
        script.with_changed_keys([("emotion", 0)], tension=3.0)
    with pytest.raises(fc.FaceError, match="no key 7 on track 'emotion'"):
        script.without_keys([("emotion", 7)])


def test_paste_keeps_the_actor_track_overriding():
    """The rule the widget's paste forgot: pasting an 'actor' key into a script without that
    track makes an overriding track, so l is still a percentage, not a sum."""
    source = _script()
    clipboard = source.copied_keys([("actor", 1), ("emotion", 2)])
    assert clipboard == [("actor", fc.Key(0.0, {"l": 1.0})), ("emotion", fc.Key(0.0, "surprise"))]
    target = fc.Script({"emotion": [fc.Key(0.0, "rest")]})
    pasted, refs = target.with_pasted_keys(clipboard, 0.5)
    assert pasted.modes == {"emotion": "add", "actor": "override"}
    assert refs == [("actor", 0), ("emotion", 1)]
    assert pasted.evaluate(1.0)["l"] == 1.0
    again, _ = pasted.with_pasted_keys(clipboard, 0.5)   # the same place: replaces, never doubles
    assert again == pasted


@given(st.lists(st.floats(0, 10, allow_nan=False), min_size=1, max_size=6, unique=True),
       st.floats(-3, 3, allow_nan=False))
def test_moving_there_and_back_restores_the_script(times, shift):
    script = fc.Script({"emotion": [fc.Key(t, "smile") for t in times]})
    refs = [("emotion", i) for i in range(len(times))]
    moved, refs_after = script.with_moved_keys(refs, abs(shift))
    back, _ = moved.with_moved_keys(refs_after, -abs(shift))
    assert [k.time for k in back.tracks["emotion"]] == pytest.approx([k.time for k in script.tracks["emotion"]], abs=1e-9)


def test_edits_keep_the_scripts_sounds():
    sounds = (fc.Sound(b"RIFF not decoded here", 1.5, "voice.wav"),)   # the bytes are only carried
    script = fc.Script(_script().tracks, _script().modes, sounds)
    refs = [("emotion", 0)]
    edited = [script.with_key("eyes", fc.Key(0.5, "blink"))[0], script.without_keys(refs),
              script.with_moved_keys(refs, 0.5)[0], script.with_changed_keys(refs, interpolation="ease"),
              script.with_pasted_keys(script.copied_keys(refs), 3.0)[0], script.with_track("eyes", [])]
    assert all(e.sounds == script.sounds == sounds for e in edited)
