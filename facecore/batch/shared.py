"""Large inputs sent to the workers once: actors as project bytes, decoded once per process.

An Actor keeps per-object caches (compiled rigs, locks) that do not pickle, and a face space is
a few hundred megabytes of modes already on every worker's disk (facecore's resources). So the
client scatters these small handles: ``SharedActor`` carries a built-in's name or the actor's
``.hfp`` bytes; ``SharedSpace`` names ICT's face space. ``get()`` in a worker decodes it the
first time and returns the same object to every later task of that process.
"""
from __future__ import annotations

import hashlib

_DECODED: dict = {}


class SharedActor:
    """An actor for the workers: ``SharedActor(builtin="ict")`` or ``SharedActor(actor)``."""

    def __init__(self, actor=None, builtin: str | None = None):
        if builtin is not None:
            self.builtin, self.blob = builtin, None
            self.digest = f"builtin:{builtin}"
        else:
            from ..files.project import Project, project_bytes

            self.builtin, self.blob = None, project_bytes(Project([actor]))
            self.digest = hashlib.sha256(self.blob).hexdigest()

    def get(self):
        """The actor, decoded on this process's first call."""
        if self.digest not in _DECODED:
            if self.builtin is not None:
                from ..builtin import builtin_actor

                _DECODED[self.digest] = builtin_actor(self.builtin)
            else:
                from ..files.project import project_from_bytes

                _DECODED[self.digest] = next(iter(project_from_bytes(self.blob, "template").actors.values()))
        return _DECODED[self.digest]


class SharedSpace:
    """ICT's face space (``facecore.FaceSpace``), built once per worker process."""

    digest = "facespace:ict"

    def get(self):
        """The face space, built on this process's first call."""
        if self.digest not in _DECODED:
            from ..facespace import FaceSpace

            _DECODED[self.digest] = FaceSpace()
        return _DECODED[self.digest]
