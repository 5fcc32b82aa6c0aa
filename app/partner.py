"""The partner actor of a script: the blend an 'actor' track keys, prepared in the background."""
from __future__ import annotations

from PySide6 import QtCore

import facecore as fc



class PartnerBlend(QtCore.QObject):
    """Holds the ``fc.ActorBlend`` from the edited actor to a partner, built off the GUI thread.
    Only the latest request counts: a result that arrives after another partner was chosen is
    dropped."""

    ready = QtCore.Signal(object)        # the fc.ActorBlend now in use
    failed = QtCore.Signal(str)

    def __init__(self, jobs, parent=None):
        super().__init__(parent)
        self.jobs = jobs              # the app's JobRunner
        self.blend: fc.ActorBlend | None = None
        self.pair: tuple[fc.Actor, fc.Actor] | None = None    # (edited actor, partner) of the blend
        self.job = None
        self._request = 0

    def clear(self) -> None:
        """No partner (and cancel any blend still being prepared)."""
        self._request += 1
        if self.job is not None:
            self.job.cancel()
            self.job = None
        self.blend = self.pair = None

    def prepare(self, a: fc.Actor, b: fc.Actor, wait: bool = False) -> None:
        """Start building the blend from ``a`` to ``b``; ``ready`` follows. ``wait`` blocks until
        it is delivered (scripts and tests)."""
        self.clear()
        request = self._request

        def done(blend):
            if request == self._request:
                self.blend, self.pair = blend, (a, b)
                self.ready.emit(blend)

        job = self.job = self.jobs.start(lambda cancelled: fc.ActorBlend(a, b, cancel=cancelled), done,
                                         self.failed.emit)
        if wait:
            job.wait_delivered()
