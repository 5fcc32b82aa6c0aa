"""The document: one project, the actor being edited, the working selection, one undo stack.

Widgets never change the model directly: they call the document, which pushes small undo
commands (``app.commands``) and emits signals. Every edit calls facecore.
"""
from __future__ import annotations

from pathlib import Path

from PySide6 import QtCore
from PySide6.QtGui import QUndoStack

import facecore as fc

from . import commands
from .background import JobRunner


def validate_project(project: fc.Project, name: str = "the project") -> fc.Project:
    """Check what the editor reads from a project beyond what facecore's loader checks (its
    scripts), so that nothing fails after the project is installed; raises FaceError."""
    for key, data in project.extras.get("scripts", {}).items():
        try:
            fc.animation.script_from_json(data)
        except fc.FaceError as exc:
            raise fc.FaceError(f"cannot open {name}: its script {key!r} is damaged: {exc}") from None
    return project


class FaceDocument(QtCore.QObject):
    """The open project, its undo stack and the editing state shared by every panel."""

    actors_changed = QtCore.Signal()            # an actor was added, removed or renamed
    current_changed = QtCore.Signal(str)        # another actor is being edited
    actor_changed = QtCore.Signal(str)          # an actor's points, regions or history changed
    selection_changed = QtCore.Signal()         # the working selection changed
    preview_changed = QtCore.Signal(object)     # (V, 3) points to show, or None for the actor's own
    path_changed = QtCore.Signal(object)        # Path or None
    dirty_changed = QtCore.Signal(bool)
    script_changed = QtCore.Signal(str)         # a script of the project changed (its name)
    project_changed = QtCore.Signal()           # another project was opened or started

    def __init__(self, parent=None):
        super().__init__(parent)
        self.undo_stack = QUndoStack(self)
        self.jobs = JobRunner(self)    # the one owner of the app's background work
        self.undo_stack.cleanChanged.connect(self._on_clean_changed)   # a method: disconnected when deleted
        self.project = fc.Project()
        self.current: str | None = None
        self.selection: fc.Region | None = None
        self.path: Path | None = None
        self._session = 0  # transform session: consecutive dial releases merge into one step
        self._morphs: list = []   # dense fc.Morphs prepared this session, the latest first (see reusable_morph)

    @QtCore.Slot(bool)
    def _on_clean_changed(self, clean: bool) -> None:
        self.dirty_changed.emit(not clean)

    # project-level -------------------------------------------------------------------------
    def new_project(self, actors=()) -> None:
        self.set_project(fc.Project(actors), None)

    @staticmethod
    def read(path) -> tuple[fc.Project, Path | None]:
        """Read a project or a mesh file without touching any document (safe in a worker thread):
        (the project, its path), the path None for a mesh, which becomes an unsaved project of one
        actor. Everything the editor will read is validated here, so that ``set_project`` never
        installs a project that fails later. Raises FaceError naming the file."""
        path = Path(path)
        if path.suffix.lower() == fc.PROJECT_SUFFIX:
            return validate_project(fc.load_project(path), path.name), path
        return fc.Project([fc.load_actor(path, materials=True)]), None

    def open(self, path) -> None:
        """Open a project or a mesh file; raises FaceError (the open project stays as it was)."""
        self.set_project(*self.read(path))

    def save(self, path=None) -> Path:
        """Save atomically; raises FaceError naming the file (the open project is untouched)."""
        target = Path(path) if path is not None else self.path
        if target is None:
            raise fc.FaceError("the project has no file yet: use Save As")
        if target.suffix.lower() != fc.PROJECT_SUFFIX:
            target = target.with_suffix(fc.PROJECT_SUFFIX)
        try:
            fc.save_project(self.project, target)
        except OSError as exc:   # facecore maps its own; this is the last line for anything else
            raise fc.FaceError(f"cannot save {target.name}: {exc.strerror or exc}") from None
        self.path = target
        self.undo_stack.setClean()
        self.path_changed.emit(target)
        return target

    def import_mesh(self, path) -> str:
        """Add a mesh file as a new actor (undoable); returns its name."""
        actor = fc.load_actor(path, materials=True)
        name = self.unique_name(actor.name or "actor")
        self.undo_stack.push(commands.AddActorCommand(self, actor.replace(name=name)))
        return name

    def add_actor(self, actor: fc.Actor) -> str:
        name = self.unique_name(actor.name or "actor")
        self.undo_stack.push(commands.AddActorCommand(self, actor.replace(name=name)))
        return name

    def export_mesh(self, path) -> Path:
        return fc.save_actor(self.actor, path)

    def unique_name(self, base: str) -> str:
        name, k = base, 2
        while name in self.project.actors:
            name, k = f"{base} {k}", k + 1
        return name

    def set_project(self, project: fc.Project, path: Path | None) -> None:
        """Make ``project`` the open one (saved at ``path``, or None for a new or imported one): the
        undo history holds its recorded operations (undoable back to each original), the selection
        starts afresh and every view is told."""
        self.project = project
        self.path = path
        self.selection = None
        self._morphs = []
        self.undo_stack.clear()
        self._push_history(project)
        self.actors_changed.emit()
        self.path_changed.emit(path)
        self.set_current(next(iter(project.actors), None))
        for name in ("main", *project.extras.get("scripts", {})):
            self.script_changed.emit(name)   # the timeline shows the new project's script
        self.project_changed.emit()

    def _push_history(self, project: fc.Project) -> None:
        """A reopened project's operations on the undo stack, one step each, undoable back to each
        actor's original; the stack is clean (nothing unsaved). The actors are not changed."""
        blocked = self.blockSignals(True)   # the steps' redo puts what is already there: no repaints
        try:
            for actor in project.actors.values():
                if not actor.history:
                    continue
                state = fc.replay(actor, 0)
                for k, op in enumerate(actor.history):
                    after = actor if k == len(actor.history) - 1 else fc.apply_operation(state, op)
                    self.undo_stack.push(commands.ReplaceActorCommand(self, state, after, op.label))
                    state = after
        finally:
            self.blockSignals(blocked)
        self.undo_stack.setClean()

    # the edited actor ------------------------------------------------------------------------
    @property
    def actor(self) -> fc.Actor | None:
        return self.project.actors.get(self.current) if self.current else None

    def set_current(self, name: str | None) -> None:
        if name is not None and name not in self.project.actors:
            raise fc.FaceError(f"the project has no actor {name!r}")
        if name == self.current and name is not None:
            return
        self.current = name
        self.end_session()
        self.selection = None
        self.current_changed.emit(name or "")
        self.selection_changed.emit()

    # The undo commands' primitives: they change the project and emit the signals, but push no undo
    # step, so that widgets call the undoable methods above and below instead.
    def put_actor(self, actor: fc.Actor) -> None:
        """Store ``actor`` under its name (replacing the version there); for undo commands."""
        self.project.actors[actor.name] = actor
        self.actor_changed.emit(actor.name)

    def insert_actor(self, actor: fc.Actor) -> None:
        """Add ``actor`` to the project and edit it; for undo commands."""
        self.project.actors[actor.name] = actor
        self.actors_changed.emit()
        self.set_current(actor.name)

    def remove_actor(self, name: str) -> None:
        """Take actor ``name`` out of the project (editing the first left if it was edited); for
        undo commands."""
        del self.project.actors[name]
        self.actors_changed.emit()
        if self.current == name:
            self.current = None
            self.set_current(next(iter(self.project.actors), None))

    # selection --------------------------------------------------------------------------------
    def set_selection(self, region: fc.Region | None) -> None:
        """The working selection that transforms act on (not an undo step, as in most editors)."""
        actor = self.actor
        if region is not None and (actor is None or region.n_vertices != actor.n_vertices):
            raise fc.FaceError("the selection does not belong to the edited actor")
        self.selection = region if region is None or len(region) else None
        self.end_session()
        self.selection_changed.emit()

    # regions ----------------------------------------------------------------------------------
    def add_region(self, name: str, region: fc.Region) -> None:
        actor = self._require_actor()
        name = name.strip()
        if not name:
            raise fc.FaceError("a region needs a name")
        regions = dict(actor.regions)
        regions[name] = region
        self.undo_stack.push(commands.ReplaceActorCommand(self, actor, actor.replace(regions=regions),
                                                          f"Add region {name!r}"))

    def rename_region(self, old: str, new: str) -> None:
        actor = self._require_actor()
        new = new.strip()
        if not new or new == old:
            return
        if new in actor.regions:
            raise fc.FaceError(f"there is already a region named {new!r}")
        regions = {(new if k == old else k): r for k, r in actor.regions.items()}
        self.undo_stack.push(commands.ReplaceActorCommand(self, actor, actor.replace(regions=regions),
                                                          f"Rename region {old!r} to {new!r}"))

    def delete_region(self, name: str) -> None:
        actor = self._require_actor()
        regions = {k: r for k, r in actor.regions.items() if k != name}
        self.undo_stack.push(commands.ReplaceActorCommand(self, actor, actor.replace(regions=regions),
                                                          f"Delete region {name!r}"))

    # animation: scripts, expressions, basic parameters ----------------------------------------
    def script(self, name: str = "main") -> fc.Script:
        """The project's script ``name`` (an empty one when there is none yet)."""
        stored = self.project.extras.get("scripts", {}).get(name)
        return fc.animation.script_from_json(stored) if stored else fc.Script()

    def set_script(self, script: fc.Script, text: str = "Edit script", name: str = "main") -> None:
        before = self.project.extras.get("scripts", {}).get(name)
        after = fc.animation.script_to_json(script)
        if before != after:
            self.undo_stack.push(commands.SetScriptCommand(self, name, before, after, text))

    def put_script(self, name: str, data) -> None:
        """Store script ``name`` in its JSON form ``data`` (None removes it); for undo commands."""
        scripts = dict(self.project.extras.get("scripts", {}))
        if data is None:
            scripts.pop(name, None)
        else:
            scripts[name] = data
        self.project.extras["scripts"] = scripts
        self.script_changed.emit(name)

    # the morph set-up -------------------------------------------------------------------------
    @property
    def morph_record(self) -> dict | None:
        """The project's morph set-up: ``Morph.record()`` of the last morph prepared (the two
        actors, the grid options, band borders and start points), or None."""
        return self.project.extras.get("morph")

    def set_morph_record(self, record: dict | None, text: str = "Prepare the morph") -> None:
        """Keep ``record`` as the project's morph set-up (undoable; nothing when unchanged)."""
        if record != self.morph_record:
            self.undo_stack.push(commands.SetMorphRecordCommand(self, self.morph_record, record, text))

    def put_morph_record(self, record: dict | None) -> None:
        """Store the morph set-up ``record`` (None removes it); for undo commands."""
        if record is None:
            self.project.extras.pop("morph", None)
        else:
            self.project.extras["morph"] = record

    # prepared morphs, reused -----------------------------------------------------------------
    MORPHS_KEPT = 4   # a dense morph of ICT holds a few MB: the last few prepared are enough

    def remember_morph(self, morph) -> None:
        """Keep a prepared dense morph (A's mesh) for ``reusable_morph``; others are ignored."""
        if isinstance(morph, fc.Morph) and morph.topology == "a":
            kept = [m for m in self._morphs if not (m.actor_a is morph.actor_a and m.actor_b is morph.actor_b)]
            self._morphs = [morph, *kept][:self.MORPHS_KEPT]

    def reusable_morph(self, a: fc.Actor, b: fc.Actor):
        """A function, to call off the GUI thread, that gives the dense morph of ``a`` onto ``b``
        (in a's mesh) already prepared, or None: one prepared this session (while both actors
        are the very ones it was made of: an edit makes a new actor), else the project's saved
        morph when it is of a onto b and its correspondence was made for both faces as they are
        now (``Correspondence.from_record`` checks the meshes' digests; decoding it takes a
        fraction of a second, registering again a minute)."""
        for morph in self._morphs:
            if morph.actor_a is a and morph.actor_b is b:
                return lambda: morph
        record = self.morph_record
        if not (isinstance(record, dict) and record.get("method") == "dense" and record.get("topology", "a") == "a"
                and record.get("a") == a.name and record.get("b") == b.name):
            return lambda: None

        def decode():
            from facecore.interpolation.correspondence import Correspondence

            try:
                saved = Correspondence.from_record(record.get("fit"), a, b)
            except fc.FaceError:   # damaged: computed again, as for a changed face
                return None
            return None if saved is None else fc.Morph(a, b, correspondence=saved)
        return decode

    def save_expression(self, name: str, values: dict) -> None:
        """Add or replace one of the actor's own expressions (undoable)."""
        actor = self._require_actor()
        expression = fc.Expression(name.strip(), values)   # validates the name and the values
        own = {**{k: dict(x) for k, x in actor.expressions.items()}, expression.name: dict(expression.parameters)}
        self.undo_stack.push(commands.ReplaceActorCommand(self, actor, actor.replace(expressions=own),
                                                          f"Save expression {expression.name!r}"))

    def rename_expression(self, old: str, new: str) -> None:
        actor = self._require_actor()
        library = fc.expression_library(actor)
        new = new.strip()
        if not new or new == old or old not in library:
            return
        if new in library:
            raise fc.FaceError(f"there is already an expression named {new!r}")
        fc.Expression(new, {})  # validates the name
        own = {k: dict(x) for k, x in actor.expressions.items() if k != old}
        own[new] = dict(library[old].parameters)
        self.undo_stack.push(commands.ReplaceActorCommand(self, actor, actor.replace(expressions=own),
                                                          f"Rename expression {old!r} to {new!r}"))

    def delete_expression(self, name: str) -> None:
        actor = self._require_actor()
        if name not in actor.expressions:
            raise fc.FaceError(f"{name!r} belongs to the default library: only the actor's own expressions "
                               "can be deleted")
        own = {k: dict(x) for k, x in actor.expressions.items() if k != name}
        self.undo_stack.push(commands.ReplaceActorCommand(self, actor, actor.replace(expressions=own),
                                                          f"Delete expression {name!r}"))

    def set_basic_parameter(self, name: str, value: float) -> None:
        actor = self._require_actor()
        if actor.basic_parameters.get(name) == value:
            return
        self.undo_stack.push(commands.ReplaceActorCommand(self, actor, actor.with_basic_parameters(**{name: value}),
                                                          f"Set {name} to {value:g}"))

    def move_landmark(self, name: str, vertex: int) -> None:
        """Put the edited actor's landmark ``name`` on ``vertex``: one undo step."""
        actor = self._require_actor()
        if name not in actor.landmarks:
            raise fc.FaceError(f"{actor.name!r} has no landmark {name!r}")
        if not 0 <= vertex < actor.n_vertices:
            raise fc.FaceError(f"vertex {vertex} is not on {actor.name!r} ({actor.n_vertices} vertices)")
        if actor.landmarks[name] != vertex:
            self.undo_stack.push(commands.MoveLandmarkCommand(self, actor, name, vertex))

    def auto_rig(self) -> None:
        actor = self._require_actor()
        self.undo_stack.push(commands.ReplaceActorCommand(self, actor, fc.auto_rig(actor), "Automatic rig"))

    # transforms -------------------------------------------------------------------------------
    def preview(self, transform: str, symmetric: bool, params: dict) -> None:
        """Show the transform's result without committing it (a dial is turning)."""
        op = self._operation(transform, symmetric, params)
        base = self._session_base()
        self.preview_changed.emit(fc.operations.transform_points(
            base.points, op, fc.symmetry_map(base) if symmetric else None))

    def commit(self, transform: str, symmetric: bool, params: dict) -> None:
        """One undoable step; consecutive commits of one session merge (a whole dial drag)."""
        op = self._operation(transform, symmetric, params)
        base = self._session_base()
        after = fc.apply_operation(base, op)
        self.undo_stack.push(commands.ApplyTransformCommand(self, base, after, op, self._session))
        self.preview_changed.emit(None)

    def end_session(self) -> None:
        """The next commit starts a new undo step (Apply pressed, other region or transform)."""
        self._session += 1

    def cancel_preview(self) -> None:
        self.preview_changed.emit(None)

    def _session_base(self) -> fc.Actor:
        actor = self._require_actor()
        top = self.undo_stack.command(self.undo_stack.index() - 1) if self.undo_stack.index() else None
        if isinstance(top, commands.ApplyTransformCommand) and top.session == self._session and \
                top.after is actor:
            return top.before
        return actor

    def _operation(self, transform: str, symmetric: bool, params: dict) -> fc.Operation:
        self._require_actor()
        if self.selection is None:
            raise fc.FaceError("select a region first: the transform acts on the selection")
        return fc.record(self._session_base(), transform, self.selection, symmetric, **params)

    def _require_actor(self) -> fc.Actor:
        if self.actor is None:
            raise fc.FaceError("the project has no actor: open or import a face first")
        return self.actor
