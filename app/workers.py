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


def _with_figures(morph):
    """(morph, figures): a grid morph's grid error of A (most of a second at 100k vertices); a
    dense morph's share of A's face covered where B has one (``face_coverage``: the measure the
    dense fit is held to; half a second on ICT) and of its skin, or None where A has no face to
    measure (a mesh without landmarks)."""
    if isinstance(morph, fc.GridMorph):
        return morph, {"grid": fc.grid_error(morph.actor_a, morph.grid_a, region=morph.sliced[0])}
    from facecore.interpolation.correspondence import outer_skin
    from facecore.interpolation.coverage import face_coverage

    c, mesh = morph.correspondence, morph.mesh
    try:
        face = None if c.identity else face_coverage(mesh, morph.other, c)
    except fc.FaceError:
        face = None
    return morph, {"face_covered": face, "skin_covered": float(c.covered[outer_skin(mesh)].mean())}


def prepare_morph(a: fc.Actor, b: fc.Actor, options: dict, cancel=cancel_requested, reuse=None):
    """The morph of a and b (``fc.Morph`` options) with its figures (see ``_with_figures``);
    ``reuse`` (in a thread only: ``FaceDocument.reusable_morph``) gives one already prepared, or
    None to compute it."""
    morph = reuse() if reuse is not None else None
    return _with_figures(morph if morph is not None else fc.Morph(a, b, **options, cancel=cancel))


def restore_morph(a: fc.Actor, b: fc.Actor, record: dict, cancel=cancel_requested):
    """The morph a project's record describes (``fc.Morph.from_record``) with its figures; only
    the record's two actors travel to the process, not the whole project."""
    project = SimpleNamespace(actors={a.name: a, b.name: b})
    return _with_figures(fc.Morph.from_record(project, record, cancel=cancel))
