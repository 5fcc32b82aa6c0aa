"""The partner actor of a script: the blend an 'actor' track keys, prepared in the background."""
from __future__ import annotations

from PySide6 import QtCore

import facecore as fc

from .progress import ProgressRelay


class PartnerBlend(QtCore.QObject):
    """Holds the ``fc.ActorBlend`` from the edited actor to a partner, built off the GUI thread.
    Only the latest request counts: a result that arrives after another partner was chosen is
    dropped. The registration's progress arrives as ``progressed`` (0 to 1); ``cancel`` stops
    it within half a second (facecore's ``cancel=``), and ``cancelled`` follows."""

    ready = QtCore.Signal(object)        # the fc.ActorBlend now in use
    failed = QtCore.Signal(str)
    progressed = QtCore.Signal(float)    # the fraction of the registration done
    cancelled = QtCore.Signal()          # the blend being prepared was cancelled

    def __init__(self, jobs, parent=None):
        super().__init__(parent)
        self.jobs = jobs              # the app's JobRunner
        self.blend: fc.ActorBlend | None = None
        self.pair: tuple[fc.Actor, fc.Actor] | None = None    # (edited actor, partner) of the blend
        self.job = None
        self._request = 0
        self._relay = ProgressRelay(self)   # from the job's thread to this (GUI) thread
        self._relay.advanced.connect(self._on_progress)

    def clear(self) -> None:
        """No partner (and cancel any blend still being prepared, quietly)."""
        self._request += 1
        if self.job is not None:
            self.job.cancel()
            self.job = None
        self.blend = self.pair = None

    def cancel(self) -> None:
        """Stop preparing the blend (the registration stops at its next check); ``cancelled``."""
        if self.job is not None:
            self.clear()
            self.cancelled.emit()

    @property
    def preparing(self) -> bool:
        return self.job is not None

    def _on_progress(self, fraction: float) -> None:
        if self.job is not None:
            self.progressed.emit(fraction)

    def prepare(self, a: fc.Actor, b: fc.Actor, wait: bool = False, reuse=None, warm=()) -> None:
        """Start building the blend from ``a`` to ``b``; ``ready`` (or ``failed``) follows.
        ``reuse`` : a function giving the dense morph of a onto b already prepared, or None
        (``FaceDocument.reusable_morph``, called in the job's thread), so that the registration
        is not made again. ``warm`` : the l values whose inbetween actors to make in the job too
        (the playhead's: rigging one took 2 s on ICT, which froze the window when it showed).
        ``wait`` blocks until the result is delivered (scripts and tests)."""
        self.clear()
        request = self._request
        report = self._relay.advanced.emit

        def work(cancelled):
            morph = reuse() if reuse is not None else None
            if morph is None:
                morph = fc.Morph(a, b, progress=report, cancel=cancelled)
            blend = fc.ActorBlend(a, b, morph=morph)
            for l in warm:
                if cancelled():
                    break
                blend.at(l)   # cached in the blend
            return blend

        def done(blend):
            if request == self._request:
                self.job = None
                self.blend, self.pair = blend, (a, b)
                self.ready.emit(blend)

        def failed(message):
            if request == self._request:
                self.job = None
                self.failed.emit(message)

        job = self.job = self.jobs.start(work, done, failed)
        if wait:
            job.wait_delivered()
