import re
import subprocess
import sys

import numpy as np
import pytest

import facecore as fc
from facecore.cli import build_parser, main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_info_on_builtin_and_mesh(capsys, tmp_path):
    code, out, _ = run(capsys, "info", "builtin:ada")
    assert code == 0 and "actor 'ada': 9" in out and "nose_tip=" in out and "lips (" in out
    fc.save_actor(fc.builtin_actor("bruno"), tmp_path / "b.obj")
    code, out, _ = run(capsys, "info", str(tmp_path / "b.obj"))
    assert code == 0 and "20791 vertices" in out and "landmarks (0): none" in out


def test_select_prints_the_region(capsys):
    code, out, _ = run(capsys, "select", "builtin:ada", "--vertices", "0-9", "--vertices", "20",
                       "--combine", "union")
    assert code == 0
    assert out.splitlines() == ["11 of 9914 vertices", "0-9,20"]


def test_select_sets_and_saves(capsys, tmp_path):
    out_path = tmp_path / "p.hfp"
    code, out, _ = run(capsys, "select", "builtin:ada", "--region", "lips", "--region", "upper_lip",
                       "--combine", "difference", "--name", "lower", "-o", str(out_path))
    assert code == 0
    actor = fc.load_project(out_path).actors["ada"]
    assert actor.regions["lower"] == actor.regions["lips"] - actor.regions["upper_lip"]


def test_transform_matches_facecore(capsys, tmp_path):
    ada = fc.builtin_actor("ada")
    out_path = tmp_path / "edited.ply"
    code, out, _ = run(capsys, "transform", "builtin:ada", "scale_to_plane", "--box", "-30", "30", "-200", "-90",
                       "0", "200", "--origin", "chin", "--normal", "0,0,1", "--factor", "1.3", "-o", str(out_path))
    assert code == 0 and "moved" in out
    expected = fc.scale_to_plane(ada.points, fc.select_box(ada, -30, 30, -200, -90, 0, 200),
                                 ada.landmarks["chin"], [0, 0, 1], 1.3)
    np.testing.assert_array_equal(fc.load_actor(out_path).points, expected)


def test_transform_into_project_keeps_history(capsys, tmp_path):
    out_path = tmp_path / "edited.hfp"
    code, _, _ = run(capsys, "transform", "builtin:bruno", "guided_translation", "--sphere", "nose_tip", "12",
                     "--a", "0,0,0", "--b", "0,0,4", "--percent", "1", "--symmetric", "-o", str(out_path))
    assert code == 0
    actor = fc.load_project(out_path).actors["bruno"]
    assert len(actor.history) == 1 and actor.history[0].symmetric


def test_generate(capsys, tmp_path):
    code, out, _ = run(capsys, "generate", "--vertices", "3000", "--nose-length", "60", "--name", "carl",
                       "-o", str(tmp_path / "carl.hfp"))
    assert code == 0
    assert fc.load_project(tmp_path / "carl.hfp").actors["carl"].n_vertices > 2500


@pytest.mark.parametrize("argv, message", [
    (["info", "missing.obj"], "cannot read missing.obj"),
    (["info", "notes.txt"], "cannot open 'notes.txt'"),
    (["select", "builtin:ada"], "no region given"),
    (["select", "builtin:ada", "--vertices", "0-99999"], "does not exist"),
    (["transform", "builtin:ada", "guided_translation", "--region", "nose", "--a", "nowhere", "--b", "0",
      "--percent", "1", "-o", "x.ply"], "cannot read anchor 'nowhere'"),
    (["transform", "builtin:ada", "variable_translation", "--region", "nose", "--translation", "1,2,3",
      "--variation", "3", "-o", "x.ply"], "variation must lie in"),
    (["generate", "--jaw-width", "9", "-o", "x.ply"], "jaw_width must lie in"),
    (["info", "builtin:carol"], "no built-in actor 'carol'"),
])
def test_bad_input_is_one_line_and_status_2(capsys, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


SUBCOMMANDS = sorted(build_parser().subcommands)


def test_the_command_lists_every_subcommand_with_its_help():
    assert len(SUBCOMMANDS) >= 12
    result = subprocess.run([sys.executable, "-m", "facecore", "--help"], capture_output=True, text=True)
    assert result.returncode == 0
    for sub in SUBCOMMANDS:   # the name, then its help text (on the same line or the next)
        assert re.search(rf"^\s+{re.escape(sub)}\s+\w", result.stdout, re.M), sub


@pytest.mark.parametrize("sub", SUBCOMMANDS)
def test_every_subcommand_has_help(capsys, sub):
    with pytest.raises(SystemExit) as done:
        main([sub, "--help"])
    out = capsys.readouterr().out
    assert done.value.code == 0 and out.startswith(f"usage: facecore {sub}")
    usage = build_parser().subcommands[sub].format_usage()
    options = [word.strip("[]") for word in usage.split() if word.strip("[]").startswith("--")]
    lines = out.splitlines()
    for option in options:   # every option has a help text: after it on its line, or on the next
        k = next(i for i, line in enumerate(lines) if line.lstrip().startswith(option))
        explained = re.search(r"\S\s{2,}\S", lines[k].lstrip()) or lines[k + 1].startswith(" " * 20)
        assert explained, f"{sub} {option} has no help"


def test_argparse_errors_are_one_line():
    result = subprocess.run([sys.executable, "-m", "facecore", "transform", "x.obj", "twist"],
                            capture_output=True, text=True)
    assert result.returncode == 2 and result.stderr.startswith("facecore: error:")


def test_rig_animate_say_and_export(capsys, tmp_path):
    pytest.importorskip("pyvista")   # animate and say render (an optional extra)
    code, out, _ = run(capsys, "rig", "builtin:ada")
    assert code == 0 and out.strip() == "ada: fully rigged"
    fc.save_actor(fc.builtin_actor("bruno"), tmp_path / "b.obj")
    code, out, _ = run(capsys, "rig", str(tmp_path / "b.obj"), "-o", str(tmp_path / "b.hfp"))
    assert code == 0 and "landmark 'jaw_right' is missing" in out and "wrote" in out
    assert "jaw" in fc.load_project(tmp_path / "b.hfp").actors["b"].regions
    script = tmp_path / "s.txt"
    script.write_text("script 1\ntrack emotion\n0 ease @rest\n0.3 ease @smile\n")
    code, out, err = run(capsys, "animate", "builtin:ada", "--script", str(script), "-o", str(tmp_path / "a.gif"),
                         "--fps", "10", "--size", "48x48")
    assert code == 0 and (tmp_path / "a.gif").exists() and "4/4 frames" in err
    code, out, _ = run(capsys, "say", "builtin:bruno", "kid", "-o", str(tmp_path / "k.png"), "--fps", "10",
                       "--size", "48x48", "--quiet")
    assert code == 0 and len(list(tmp_path.glob("k_*.png"))) >= 4
    code, out, _ = run(capsys, "export-gltf", "builtin:ada", "--script", str(script), "-o", str(tmp_path / "a.glb"),
                       "--point-cache", str(tmp_path / "a.pc2"))
    assert code == 0 and (tmp_path / "a.glb").exists() and (tmp_path / "a.pc2").exists()
    code, _, err = run(capsys, "say", "builtin:ada", "blorptang", "-o", str(tmp_path / "x.mp4"))
    assert code == 2 and "cannot pronounce 'blorptang'" in err and len(err.strip().splitlines()) == 1
    code, _, err = run(capsys, "animate", "builtin:ada", "-o", str(tmp_path / "x.mp4"))
    assert code == 2 and "give --script FILE" in err
