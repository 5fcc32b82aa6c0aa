"""Start-up of the editor: ``python -m app`` until its window shows and until the face is
shown, next to a bare PySide6 window and to importing pyvista alone, each in a fresh process
in the same run (needs a display: Xvfb).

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


def _seconds(code: str) -> float:
    return float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                timeout=300).stdout.split()[-1])


def _editor(folder: str) -> tuple[float, float]:
    """(window shown, face shown) seconds, from the editor's own log."""
    env = dict(os.environ, HUMANFACTORY_SETTINGS=os.path.join(folder, "settings.ini"))
    log = subprocess.run([sys.executable, "-m", "app", "--verbose", "--screenshot", os.path.join(folder, "s.png")],
                         env=env, capture_output=True, text=True, timeout=300).stderr
    shown = re.search(r"window shown after ([\d.]+) s", log)
    ready = re.search(r"interactive after ([\d.]+) s", log)
    if not (shown and ready):
        raise RuntimeError(f"the editor did not log its start-up:\n{log}")
    return float(shown.group(1)), float(ready.group(1))


def run(repeat: int = 3) -> str:
    folder = tempfile.mkdtemp()
    rows = {"bare": [], "pyvista": [], "shown": [], "ready": []}
    for _ in range(repeat):   # alternated, so that each sees the same machine state
        rows["bare"].append(_seconds(BARE))
        rows["pyvista"].append(_seconds(PYVISTA))
        shown, ready = _editor(folder)
        rows["shown"].append(shown)
        rows["ready"].append(ready)
    med = {k: float(np.median(v)) for k, v in rows.items()}
    return table(f"Start-up, median of {repeat} fresh processes (s)",
                 ["editor window shown", "editor face shown", "bare PySide6 window", "import pyvista alone",
                  "window goal", "met"],
                 [[med["shown"], med["ready"], med["bare"], med["pyvista"], "<= 1.2",
                   "yes" if med["shown"] <= 1.2 else "NO"]])


if __name__ == "__main__":
    print(run())
