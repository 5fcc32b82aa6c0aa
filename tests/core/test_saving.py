"""Saving: permissions and symlinks kept, stale temporaries cleaned, kill -9 during a save,
safe file names from actor names, and the unbounded inputs that used to hang."""
from __future__ import annotations

import os
import random
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest
from facehelpers import grid_actor

import facecore as fc
from facecore.cli import main
from facecore.files import atomic
from facecore.files.names import safe_stem


def _temporaries(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


@pytest.mark.parametrize("mode", [0o644, 0o640, 0o600, 0o664])
def test_save_keeps_the_mode_of_the_file_it_replaces(tmp_path, grid, mode):
    path = fc.save_project(fc.Project([grid]), tmp_path / "p.hfp")
    os.chmod(path, mode)
    fc.save_project(fc.Project([grid.replace(name="other")]), path)
    assert stat.S_IMODE(os.stat(path).st_mode) == mode
    assert list(fc.load_project(path).actors) == ["other"]


def test_a_new_file_gets_the_umask_mode(tmp_path, grid):
    path = fc.save_actor(grid, tmp_path / "g.ply")
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o666 & ~atomic._UMASK   # not mkstemp's 0600


def test_save_writes_through_a_symlink(tmp_path, grid):
    real = tmp_path / "store" / "real.hfp"
    real.parent.mkdir()
    fc.save_project(fc.Project([grid]), real)
    os.chmod(real, 0o644)
    (tmp_path / "link.hfp").symlink_to(real)
    (tmp_path / "link2.hfp").symlink_to("link.hfp")   # a relative chain of two links
    fc.save_project(fc.Project([grid.replace(name="through")]), tmp_path / "link2.hfp")
    assert (tmp_path / "link.hfp").is_symlink() and (tmp_path / "link2.hfp").is_symlink()
    assert list(fc.load_project(real).actors) == ["through"]   # the target was updated...
    assert stat.S_IMODE(os.stat(real).st_mode) == 0o644          # ...keeping its mode
    assert _temporaries(tmp_path) == [] and _temporaries(real.parent) == []


def test_save_through_a_dangling_symlink_creates_its_target(tmp_path, grid):
    (tmp_path / "link.ply").symlink_to(tmp_path / "made.ply")
    fc.save_actor(grid, tmp_path / "link.ply")
    assert (tmp_path / "link.ply").is_symlink() and fc.load_actor(tmp_path / "made.ply").n_vertices == grid.n_vertices


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_stale_temporaries_are_cleaned_on_the_next_save_and_load(tmp_path, grid):
    path = fc.save_project(fc.Project([grid]), tmp_path / "p.hfp")
    dead = _dead_pid()
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        names = {
            "stale": f".p.hfp.{dead}.abcdefgh.tmp",             # its writer died: removed
            "live": f".p.hfp.{sleeper.pid}.abcdefgh.tmp",       # its writer still runs: kept
            "other": f".p.hfp.2.hfp.{dead}.abcdefgh.tmp",       # another file's temporary: kept
            "unrelated": ".p.hfp.notes.tmp",                    # not a temporary of ours: kept
        }
        for name in names.values():
            (tmp_path / name).write_bytes(b"x" * 100)
        fc.load_project(path)
        assert names["stale"] not in _temporaries(tmp_path)
        assert {names["live"], names["other"], names["unrelated"]} <= set(_temporaries(tmp_path))
        (tmp_path / names["stale"]).write_bytes(b"x")
        fc.save_project(fc.Project([grid]), path)
        assert names["stale"] not in _temporaries(tmp_path)
        # an old temporary from before PIDs were in the name goes once it is a day old
        old = tmp_path / ".p.hfp.k3j_x9qa.tmp"
        old.write_bytes(b"x")
        fc.load_project(path)
        assert old.exists()
        os.utime(old, (time.time() - 2 * atomic.STALE_SECONDS,) * 2)
        fc.load_project(path)
        assert not old.exists()
    finally:
        sleeper.kill()
        sleeper.wait()


def test_a_failing_temporary_file_is_a_face_error(tmp_path, grid, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(atomic.tempfile, "mkstemp", refuse)
    with pytest.raises(fc.FaceError, match="cannot save .*p.hfp: Permission denied"):
        fc.save_project(fc.Project([grid]), tmp_path / "p.hfp")
    assert list(tmp_path.iterdir()) == []


def _saver(path, project, ready_w) -> None:
    """The forked child: save variants of the project in a loop until killed."""
    try:
        os.write(ready_w, b"r")
        k = 0
        while True:
            k += 1
            project.extras["k"] = k
            fc.save_project(project, path)
    finally:
        os._exit(0)


def test_kill_during_save_leaves_a_loadable_file_and_no_temporaries(tmp_path, ada):
    """20 trials: a child process saving in a loop is killed (SIGKILL), half the time at a random
    moment after its first complete save, half the time just after its temporary file appears
    (in the write window); then the file must load and the load must remove what the kill left."""
    project = fc.Project([ada, ada.replace(name="copy")], {"k": 0})
    path = tmp_path / "faces.hfp"
    start = time.perf_counter()
    fc.save_project(project, path)
    duration = time.perf_counter() - start
    rng = random.Random(13)
    seen, left = set(), 0
    for trial in range(20):
        ready_r, ready_w = os.pipe()
        pid = os.fork()
        if pid == 0:
            _saver(path, project, ready_w)
        os.read(ready_r, 1)
        os.close(ready_r)
        os.close(ready_w)
        deadline = time.perf_counter() + 20 * duration + 10
        if trial % 2:   # at any moment after a first complete save (the file's inode changes)
            inode = os.stat(path).st_ino
            while os.stat(path).st_ino == inode and time.perf_counter() < deadline:
                time.sleep(0.001)
            time.sleep(rng.uniform(0.0, 2 * duration))
        else:           # inside the write window: once its temporary file shows up
            while not _temporaries(tmp_path) and time.perf_counter() < deadline:
                pass
            time.sleep(rng.uniform(0.0, 0.002))
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        left += bool(_temporaries(tmp_path))
        back = fc.load_project(path)   # loadable, and the load removes what the kill left
        assert list(back.actors) == ["ada", "copy"]
        assert fc.files.project.actors_equal(back.actors["copy"], project.actors["copy"])
        seen.add(back.extras["k"])
        assert _temporaries(tmp_path) == []
    assert max(seen) >= 1 and len(seen) >= 2   # the kills landed at different points of the save loop
    assert left >= 3, f"only {left} kills landed in a write window"   # so the clean-up was exercised


def test_actor_names_never_escape_the_output_folder(tmp_path, monkeypatch):
    """The design of the attack: a project whose actors are named like paths, then morph --strip."""
    ada, bruno = fc.builtin_actor("ada"), fc.builtin_actor("bruno")
    evil = fc.Project([ada.replace(name="../../ESCAPED"), bruno.replace(name="/tmp/ABSOLUTE")])
    fc.save_project(evil, tmp_path / "evil.hfp")
    assert list(fc.load_project(tmp_path / "evil.hfp").actors) == ["../../ESCAPED", "/tmp/ABSOLUTE"]  # kept as typed
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    assert main(["morph", str(tmp_path / "evil.hfp"), "builtin:bruno", "--strip", "0.5", "--method", "grid",
                 "--planes", "20", "--points", "30", "-o", "work/strip"]) == 0
    assert main(["morph", f"{tmp_path / 'evil.hfp'}", str(tmp_path / "evil.hfp"), "--strip", "0",
                 "--method", "grid", "--planes", "20", "--points", "30", "-o", "strip2"]) == 0
    written = sorted(p.name for p in (work / "work" / "strip").iterdir())
    assert written == ["_.._ESCAPED-bruno-050.ply"]
    assert sorted(p.name for p in (work / "strip2").iterdir()) == ["_.._ESCAPED-_.._ESCAPED-000.ply"]
    everything = {p.relative_to(tmp_path) for p in tmp_path.rglob("*")}
    assert not any("ESCAPED" in str(p) and not str(p).startswith("a/b/") for p in everything)


@pytest.mark.parametrize("name, stem", [("../../ESCAPED", "_.._ESCAPED"), ("/etc/passwd", "_etc_passwd"),
                                        ("..", "actor"), ("", "actor"), ("a\x00b\nc", "a_b_c"), ("CON", "_CON"),
                                        (".hidden", "hidden"), ("C:\\x", "C__x"), ("José", "José")])
def test_safe_stem(name, stem):
    assert safe_stem(name) == stem


def test_grow_region_stops_when_nothing_grows(grid):
    start = time.perf_counter()
    grown = fc.grow_region(grid, fc.select_vertices(grid, "0"), steps=10**7)
    assert time.perf_counter() - start < 2.0
    assert len(grown) == grid.n_vertices
    assert fc.shrink_region(grid, grown, steps=10**7) == fc.shrink_region(grid, grown, steps=100)


def test_numpy_scalars_in_extras_save_as_numbers(tmp_path, grid):
    extras = {"morph": {"t": np.float64(0.25), "planes": np.int64(60), "flags": np.array([True, False])}}
    back = fc.load_project(fc.save_project(fc.Project([grid], extras), tmp_path / "p.hfp"))
    assert back.extras == {"morph": {"t": 0.25, "planes": 60, "flags": [True, False]}}
    assert type(back.extras["morph"]["planes"]) is int


def test_memory_stays_within_four_times_the_decompressed_size(tmp_path):
    """A large honest project: the load's peak allocation is at most about 4x its arrays' bytes."""
    import tracemalloc
    import zipfile

    actor = grid_actor(400, 500)   # 200k vertices, 400k triangles
    path = fc.save_project(fc.Project([actor]), tmp_path / "big.hfp")
    with zipfile.ZipFile(path) as archive:
        decompressed = sum(i.file_size for i in archive.infolist())
    tracemalloc.start()
    fc.load_project(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak <= 4 * decompressed, (peak, decompressed)
