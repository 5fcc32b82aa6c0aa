"""Undo commands: each holds the immutable facecore actors before and after, so undo restores
the exact previous arrays."""
from __future__ import annotations

from PySide6.QtGui import QUndoCommand

import facecore as fc

TRANSFORM_ID = 1001


class ReplaceActorCommand(QUndoCommand):
    """Swap one version of an actor for another (regions, points, history)."""

    def __init__(self, document, before: fc.Actor, after: fc.Actor, text: str):
        super().__init__(text)
        self.document = document
        self.before = before
        self.after = after

    def redo(self):
        self.document.put_actor(self.after)

    def undo(self):
        self.document.put_actor(self.before)


class MoveLandmarkCommand(ReplaceActorCommand):
    """One landmark put on another vertex (a drag on the face): the rig and the morph read it."""

    def __init__(self, document, before: fc.Actor, name: str, vertex: int):
        landmarks = {**before.landmarks, name: int(vertex)}
        super().__init__(document, before, before.evolve(landmarks=landmarks), f"Move landmark {name}")
        self.name, self.vertex = name, int(vertex)


class ApplyTransformCommand(ReplaceActorCommand):
    """One local transformation; a dial drag's successive commits merge into one step."""

    def __init__(self, document, before: fc.Actor, after: fc.Actor, op: fc.Operation, session: int):
        super().__init__(document, before, after, op.label)
        self.op = op
        self.session = session

    def id(self):
        return TRANSFORM_ID

    def mergeWith(self, other) -> bool:
        if not isinstance(other, ApplyTransformCommand) or other.session != self.session \
                or other.before is not self.before:
            return False
        self.after = other.after
        self.op = other.op
        self.setText(other.op.label)
        return True


class AddActorCommand(QUndoCommand):
    def __init__(self, document, actor: fc.Actor):
        super().__init__(f"Add actor {actor.name!r}")
        self.document = document
        self.actor = actor
        self.previous = document.current

    def redo(self):
        self.document.insert_actor(self.actor)

    def undo(self):
        self.document.remove_actor(self.actor.name)
        if self.previous in self.document.project.actors:
            self.document.set_current(self.previous)


class SetMorphRecordCommand(QUndoCommand):
    """Replace the project's morph set-up (``Morph.record()``, kept in ``project.extras["morph"]``)."""

    def __init__(self, document, before, after, text: str):
        super().__init__(text)
        self.document, self.before, self.after = document, before, after

    def redo(self):
        self.document.put_morph_record(self.after)

    def undo(self):
        self.document.put_morph_record(self.before)


class SetScriptCommand(QUndoCommand):
    """Replace one of the project's scripts (kept as JSON in ``project.extras["scripts"]``)."""

    def __init__(self, document, name: str, before, after, text: str):
        super().__init__(text)
        self.document, self.name = document, name
        self.before, self.after = before, after

    def redo(self):
        self.document.put_script(self.name, self.after)

    def undo(self):
        self.document.put_script(self.name, self.before)
