"""Work for the worker process: plain facecore functions, importable without Qt (the process is
spawned fresh and imports only this module and facecore).

The process has one cancel flag (a ``multiprocessing.Event`` handed over when it starts, see
``app.background``); ``cancel_requested`` reads it and is what the work passes to facecore as
``cancel=``, so Cancel stops a morph in the process as it does in a thread."""
from __future__ import annotations

from types import SimpleNamespace

import facecore as fc

_CANCEL = None   # the flag of the job running in this process (one at a time)


def init(flag) -> None:
    """The process's initializer: keep the shared cancel flag."""
    global _CANCEL
    _CANCEL = flag


def cancel_requested() -> bool:
    return _CANCEL is not None and _CANCEL.is_set()


def _with_grid_error(morph):
    """(morph, grid error of A) for a grid morph (most of a second at 100k vertices), (morph, None)
    for a dense one."""
    if not isinstance(morph, fc.GridMorph):
        return morph, None
    return morph, fc.grid_error(morph.actor_a, morph.grid_a, region=morph.sliced[0])


def prepare_morph(a: fc.Actor, b: fc.Actor, options: dict, cancel=cancel_requested):
    """The morph of a and b (``fc.Morph`` options) with its grid error (see ``_with_grid_error``)."""
    return _with_grid_error(fc.Morph(a, b, **options, cancel=cancel))


def restore_morph(a: fc.Actor, b: fc.Actor, record: dict, cancel=cancel_requested):
    """The morph a project's record describes (``fc.Morph.from_record``) with its grid error; only
    the record's two actors travel to the process, not the whole project."""
    project = SimpleNamespace(actors={a.name: a, b.name: b})
    return _with_grid_error(fc.Morph.from_record(project, record, cancel=cancel))
