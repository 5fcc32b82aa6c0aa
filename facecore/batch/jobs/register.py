"""``register``: every scan onto one template mesh by dense correspondence.

Per scan (outputs folder / ID /): ``registered.hfp`` (the template's mesh, regions, landmarks
and rig with the scan's shape) and ``registered.obj`` / ``.ply``; ``weights.json`` (the face-space
weights, when the template is ICT's head); ``fit.json`` (the fit error figures); ``preview.png``
(front and profile). The scan is read with ``load_actor(path, normalize=True)`` (its face found,
brought into the face frame, in mm), so a mesh with no face fails with that FaceError.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ..items import Item, safe_name, write_json, write_png
from ..shared import SharedActor, SharedSpace
from ..spec import Spec

BODY_SHARE = 0.2   # measured share outside the head box: see open_scan


def plan(spec: Spec) -> list[Item]:
    """One item per input mesh, its id the file's stem (plus a hash of its path when two share one)."""
    items, seen = [], set()
    # the template (a file, or the built-in's data and the face space fitted with it) and the
    # landmark models that find each face are inputs of every item: a rebuilt one redoes them
    template = spec.job.template
    if template.isidentifier():
        template_inputs = (f"data:builtin:{template}",) + (("data:facespace",) if template == "ict" else ())
    else:
        template_inputs = (template,)
    template_inputs += ("data:landmarks",)
    for path in spec.job.inputs:
        stem = safe_name(Path(path).stem)
        item_id = stem if stem not in seen else f"{stem}_{hashlib.sha256(path.encode()).hexdigest()[:8]}"
        seen.add(item_id)
        items.append(Item(item_id, {"path": path, "template": spec.job.template, "formats": list(spec.job.formats),
                                    "preview_size": list(spec.job.preview_size)}, (path,) + template_inputs))
    return items


def shared(spec: Spec) -> dict:
    """The template actor (and ICT's face space when the template is ICT's head)."""
    from ...builtin import builtin_actors

    name = spec.job.template
    if name in builtin_actors():
        return {"template": SharedActor(builtin=name), "space": SharedSpace() if name == "ict" else None}
    return {"template": SharedActor(_open(name)), "space": None}


def _open(path: str):
    from ...files.meshes import load_actor
    from ...files.project import SUFFIX, load_project

    if Path(path).suffix.lower() == SUFFIX:
        return next(iter(load_project(path).actors.values()))
    return load_actor(path, normalize=True)


def open_scan(path: str):
    """(the scan normalised: its face found, in the face frame, in mm; whether it was cut to
    its head). A mesh that holds more than a head (a whole body, a bust) is cut to its head and
    neck (``fc.crop_head``), as the dense morph expects: the template is a head, and the rest
    of a body would draw its fit away. "More than a head": over BODY_SHARE of its vertices lie
    outside the head box about the detected face (``face.head.HEAD_BOX``)."""
    from ...face.head import crop_head, head_box
    from ...files.meshes import load_actor

    scan = load_actor(path, normalize=True)
    if head_box(scan).mean() >= 1.0 - BODY_SHARE:
        return scan, False
    return crop_head(scan)[0], True


def fit_figures(template, correspondence, space=None, weights=None) -> dict:
    """The fit errors (mm): distance from the fitted template to the scan's surface over the
    covered vertices (mean, 95th percentile, max), the covered share of the template's outer
    skin (and of its face part, the template's "face" region, where it has one), the landmark
    gaps, and how far the face space's best face is from the fit."""
    from ...interpolation.correspondence import outer_skin

    c = correspondence
    d = c.distance[c.covered]
    skin = outer_skin(template)
    figures = {"mean_mm": float(d.mean()) if len(d) else None,
               "p95_mm": float(np.percentile(d, 95)) if len(d) else None,
               "max_mm": float(d.max()) if len(d) else None,
               "covered_skin": float(c.covered[skin].mean()),
               "covered_vertices": int(c.covered.sum())}
    if "face" in template.regions:
        figures["covered_face"] = float(c.covered[skin & template.regions["face"].mask()].mean())
    if c.landmark_gaps is not None and len(c.landmark_gaps):
        figures["landmark_gap_mean_mm"] = float(np.mean(c.landmark_gaps))
        figures["landmark_gap_median_mm"] = float(np.median(c.landmark_gaps))
        figures["landmark_gap_max_mm"] = float(np.max(c.landmark_gaps))
    if space is not None and weights is not None:
        rows = np.flatnonzero(skin & c.covered)
        residual = np.linalg.norm(space.points(weights)[rows] - c.points_on_b[rows], axis=1)
        figures["face_space_rms_mm"] = float(np.sqrt(np.mean(residual ** 2))) if len(rows) else None
    return {k: (round(v, 5) if isinstance(v, float) else v) for k, v in figures.items()}


def run(item: Item, shared: dict, output: Path) -> dict:
    """Register one scan: normalise, correspond the template onto it, write its outputs."""
    from ...actor import frozen
    from ...face.detect import detect_landmarks
    from ...files.meshes import save_actor
    from ...files.project import Project, save_project
    from ...interpolation.correspondence import correspond
    from ..worker import renderer

    p = item.params
    template = shared["template"].get()
    space = shared["space"].get() if shared["space"] is not None else None
    scan, cropped = open_scan(p["path"])
    correspondence = correspond(template, scan)
    registered = template.evolve(points=frozen(correspondence.fitted), name=item.id, history=(), base_points=None)
    weights = space.fit(scan, correspondence) if space is not None else None
    figures = fit_figures(template, correspondence, space, weights)
    figures.update(scan_vertices=scan.n_vertices, head_cropped=cropped,
                   interocular_mm=round(float(detect_landmarks(scan).interocular()), 5))

    folder = output / item.id
    folder.mkdir(parents=True, exist_ok=True)
    outputs = []
    for fmt in p["formats"]:
        save_actor(registered, folder / f"registered.{fmt}")
        outputs.append(f"{item.id}/registered.{fmt}")
    save_project(Project([registered]), folder / "registered.hfp")
    outputs.append(f"{item.id}/registered.hfp")
    if weights is not None:
        write_json(folder / "weights.json", {"identity": np.round(weights, 8).tolist(), "template": p["template"]})
        outputs.append(f"{item.id}/weights.json")
    write_json(folder / "fit.json", {"scan": p["path"], "template": p["template"], **figures})
    outputs.append(f"{item.id}/fit.json")
    view = renderer(f"register:{p['template']}", template, p["preview_size"], ("front", "profile"))
    write_png(folder / "preview.png", view.frame(correspondence.fitted))
    outputs.append(f"{item.id}/preview.png")
    return {"outputs": outputs, "thumbnail": f"{item.id}/preview.png", "metrics": figures}
