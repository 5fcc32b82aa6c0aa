"""Start-up of the editor: ``python -m app`` until its window shows (on screen, its event loop
answering input) and until the face is shown, next to a bare PySide6 window, to importing pyvista
alone and to importing the window's module, each in a fresh process in the same run (needs a
display: Xvfb). The editor also logs the longest pause of its event loop while the 3D view's
modules and the face load behind the window: how well it answers meanwhile.

"Window shown" is the editor's first frame on screen with its event loop running: menus,
toolbar and the Sculpt workspace's docks drawn and answering input, the 3D view an empty area in
the background's colour and the status bar saying that the view and the faces are loading (the
Morph and Animate panels are built after the face shows, or on a first F2 / F3 before that).
"Face shown" is the built-in face rendered and pickable.

Every process runs with its bytecode cached, as an installed editor has it (a warm-up round
fills a cache of its own in a temporary folder, not counted): with PYTHONDONTWRITEBYTECODE set,
each start would compile the sources again.

Goal (performance issue): the window interactive within 1.2 s.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile

import numpy as np

from ._timing import table

BARE = ("import time; start = time.perf_counter()\n"
        "from PySide6 import QtWidgets\n"
        "app = QtWidgets.QApplication([]); window = QtWidgets.QMainWindow(); window.resize(1280, 800)\n"
        "window.show(); app.processEvents()\n"
        "print(time.perf_counter() - start)\n")
PYVISTA = "import time; start = time.perf_counter(); import pyvista; print(time.perf_counter() - start)"
WINDOW_MODULE = "import time; start = time.perf_counter(); import app.mainwindow; print(time.perf_counter() - start)"


def _environment(folder: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return dict(env, PYTHONPYCACHEPREFIX=os.path.join(folder, "bytecode"),
                HUMANFACTORY_SETTINGS=os.path.join(folder, "settings.ini"),
                HUMANFACTORY_RECOVERY=os.path.join(folder, "recovery"))


def _seconds(code: str, folder: str, cwd: str | None = None) -> float:
    return float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                timeout=300, cwd=cwd, env=_environment(folder)).stdout.split()[-1])


def _editor(folder: str, cwd: str | None = None) -> tuple[float, float, float]:
    """(window shown, face shown) seconds and the event loop's longest pause while the view
    loaded (NaN when not logged), from the editor's own log; ``cwd`` a checkout to run instead."""
    log = subprocess.run([sys.executable, "-m", "app", "--verbose", "--screenshot", os.path.join(folder, "s.png")],
                         env=_environment(folder), capture_output=True, text=True, timeout=300, cwd=cwd).stderr
    shown = re.search(r"window shown after ([\d.]+) s", log)
    ready = re.search(r"interactive after ([\d.]+) s", log)
    pause = re.search(r"longest pause while the view loaded: ([\d.]+) ms", log)
    if not (shown and ready):
        raise RuntimeError(f"the editor did not log its start-up:\n{log}")
    return float(shown.group(1)), float(ready.group(1)), float(pause.group(1)) / 1000 if pause else float("nan")


def run(repeat: int = 3) -> str:
    folder = tempfile.mkdtemp()
    rows = {"bare": [], "pyvista": [], "module": [], "shown": [], "ready": [], "pause": []}
    _editor(folder)   # the warm-up: fills the bytecode cache
    load = os.getloadavg()[0]
    for _ in range(repeat):   # alternated, so that each sees the same machine state
        rows["bare"].append(_seconds(BARE, folder))
        rows["pyvista"].append(_seconds(PYVISTA, folder))
        rows["module"].append(_seconds(WINDOW_MODULE, folder))
        shown, ready, pause = _editor(folder)
        rows["shown"].append(shown)
        rows["ready"].append(ready)
        rows["pause"].append(pause)
    med = {k: float(np.median(v)) for k, v in rows.items()}
    load = (load + os.getloadavg()[0]) / 2
    return table(f"Start-up, median of {repeat} fresh processes (s), load average {load:.1f}",
                 ["editor window shown", "editor face shown", "longest pause meanwhile", "bare PySide6 window",
                  "import pyvista alone", "import app.mainwindow", "window goal", "met"],
                 [[med["shown"], med["ready"], med["pause"], med["bare"], med["pyvista"], med["module"], "<= 1.2",
                   "yes" if med["shown"] <= 1.2 else "NO"]])


if __name__ == "__main__":
    print(run())
