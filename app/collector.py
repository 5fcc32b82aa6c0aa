"""Python's cyclic garbage collection on the GUI thread only.

A collection runs in whichever thread happens to allocate when a generation fills up. In a
background job (an autosave writing its zip, a morph being prepared) it may then destroy VTK
objects left in cycles by a closed view, and a VTK object's destructor takes VTK's collector
lock. If the GUI thread is inside a render at that moment, holding that lock and waiting for
the GIL to call a Python observer, neither thread can go on: the editor freezes. (Seen in the
test suite: an autosave thread in ``vtkGarbageCollector::Collect`` under ``gc_collect_main``,
the GUI thread in ``vtkRenderWindow::Render`` waiting for the GIL.)

So, as pyqtgraph does for Qt objects, automatic collection is turned off once the editor
starts, and a timer on the GUI thread collects whatever generation has filled up, with
Python's own thresholds. Reference counting still frees everything else at once, in any
thread.
"""
from __future__ import annotations

import gc

import shiboken6
from PySide6 import QtCore

INTERVAL_MS = 500
FULL_EVERY = 20   # ticks: a full collection every 10 s whatever the counts say

_collector: "QtMainThreadCollector | None" = None


class QtMainThreadCollector(QtCore.QObject):
    """Turns automatic collection off and collects on the GUI thread every ``INTERVAL_MS``."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.ticks = 0
        self.timer = QtCore.QTimer(self)
        self.timer.timeout.connect(self.collect)
        gc.disable()
        self.timer.start(INTERVAL_MS)

    @QtCore.Slot()
    def collect(self) -> None:
        """Collect the oldest generation whose count passed its threshold (as Python would), and
        everything every ``FULL_EVERY`` ticks."""
        self.ticks += 1
        if self.ticks % FULL_EVERY == 0:
            gc.collect()
            return
        counts, thresholds = gc.get_count(), gc.get_threshold()
        for generation in (2, 1, 0):
            if counts[generation] > thresholds[generation]:
                gc.collect(generation)
                return


def collect_on_gui_thread() -> QtMainThreadCollector:
    """Start the process's one collector (idempotent); call it on the GUI thread. Automatic
    collection is turned off each time, in case something turned it back on (the test suite
    does between windows, for the headless tests that follow in the same process)."""
    global _collector
    if _collector is None or not shiboken6.isValid(_collector):   # none yet, or its application is gone
        _collector = QtMainThreadCollector(QtCore.QCoreApplication.instance())
    gc.disable()
    return _collector
