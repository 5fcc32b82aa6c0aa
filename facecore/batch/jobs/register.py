"""``register``: every scan onto one template mesh by dense correspondence.

Per scan (outputs folder / ID /): ``registered.hfp`` (the template's mesh, regions, landmarks
and rig with the scan's shape) and ``registered.obj`` / ``.ply``; ``weights.json`` (the face-space
weights, when the template is ICT's head, and the pose that places that face on the scan);
``fit.json`` (the fit error figures); ``preview.png`` (front and profile). The scan is read with
``load_actor(path, normalize=True)`` (its face found, brought into the face frame, in mm), so a
mesh with no face fails with that FaceError; a mesh that holds more than a head (a body) is cut
to its head and neck first (``open_scan``).
"""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ...errors import FaceError
from ..items import Item, safe_name, write_json, write_png
from ..shared import SharedActor, SharedSpace
from ..spec import Spec

OFF_SCAN_MM = 2.0  # an uncovered vertex this far from the scan was left off it by the fit (fit_figures)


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
    """(the scan normalised: its face found, in the face frame, in mm; whether it was wound
    inside out; whether it was cut to its head).

    - A mesh wound inside out (its triangles' normals point into the head, as fran_cut.vtk's
      do) comes out of ``normalize_face`` the right way out (``face.frame.wound_outward``):
      the dense fit only trusts matches whose normals agree, and on fran it kept 102 of
      ICT's vertices.
    - A mesh that holds more than a head (a whole body, a bust) is cut to its head and neck
      (``fc.crop_head``), as the dense morph expects: the template is a head, and the rest of
      a body would draw its fit away. "More than a head": over ``face.head.BODY_SHARE`` of its vertices lie
      outside the head box about the detected face (``face.head.HEAD_BOX``; MakeHuman's body
      69 %, Lee's head and shoulders 7 %, the others 0).
    """
    from ...face.frame import normalize_face
    from ...face.head import crop_head, holds_body
    from ...files.meshes import load_actor

    raw = load_actor(path)
    scan = normalize_face(raw)[0]
    flipped = not np.array_equal(scan.faces, raw.faces)
    if not holds_body(scan):
        return scan, flipped, False
    return crop_head(scan)[0], flipped, True


def template_pockets(template):
    """(V,) bool: the template's skin in pockets behind its face (``coverage.face_pockets``: the
    lid margins' inner strips, the nostrils, the lips' inner sides), which the fit lets follow
    the skin round them instead of matching them onto the scan (cached on the template).

    A scan has nothing there for them to meet (a mask or a range scan holds what a front view
    of the face shows), and the dense-morph coverage does not count them; matched all the same,
    their closest points lay on the scan's front surface, folded the strips, and the fit's fold
    relaxation re-solved the patches round them toward ICT's own shape, growing until they
    stopped folding and floating off the scan: on ada, ICT's face covered 72.4 % where she has
    one (21 % of it left over 2 mm off her), with the pockets following 85.2 % (7.9 %)."""
    from ...actor import derived
    from ...interpolation.coverage import face_pockets

    return derived(template, ("face_pockets", None), lambda: face_pockets(template))


def fit_weights(space, correspondence, rounds: int = 8):
    """(weights (M,), rotation (3, 3), translation (3,)): the face-space face and the rigid
    pose ``x = R p + t`` that put it nearest the scan, over ICT's covered skin (every vertex on
    ICT's own mesh).

    The scan was normalised on its own landmarks, the face space's mean on its own: the two
    frames differ by the eyes' height and depth (a face with wider-set eyes sits deeper) and a
    little turn, and weights fitted across them absorb that shift (``FaceSpace.fit`` gave a
    face-space sample on ICT's mesh back 17 sigma off, 9 mm rms from its own face). So the
    weights and the pose are fitted together: Gauss-Newton on
    ``sum |mean + A w - y|^2 + lambda |w|^2`` with ``y = R^T (x - t)`` the scan brought into
    the space's frame, the pose's change linearised as a small turn and shift (the modes A
    (M, 3K); lambda the ridge of ``ict.identity_fit`` on a registration, 0 on ICT's own mesh).
    Each round solves (M + 6) normal equations; A's Gram matrix is formed once.
    """
    from ... import ict
    from ...transforms import rotation_matrix

    c = correspondence
    mean = space.mean
    if c.identity:
        rows, ridge = np.arange(mean.n_vertices), 0.0
        modes = ict._mode_matrix().astype(np.float64)            # (M, 3V), its Gram cached
        gram = ict._gram()
        x = np.asarray(c.fitted)
    else:
        skin = np.zeros(mean.n_vertices, dtype=bool)
        for part in ("face", "head_and_neck"):
            skin[mean.regions[part].indices] = True
        rows, ridge = np.flatnonzero(skin & c.covered), ict.FIT_NOISE_MM ** 2
        if len(rows) < 100:
            raise FaceError(f"the registration covers only {len(rows)} skin vertices of ICT's face: too few "
                            "to fit the face space")
        modes = np.asarray(ict.identity_modes()[:, rows], dtype=np.float64).reshape(len(ict.identity_modes()), -1)
        gram = modes @ modes.T
        x = np.asarray(c.points_on_b)[rows]
    m = len(modes)
    base = np.asarray(mean.points)[rows]
    # the pose as y = x @ turn.T + shift (the scan in the space's frame), from a rigid fit first
    rotation, translation = rigid(base, x)
    turn, shift = rotation.T, -rotation.T @ translation
    weights = np.zeros(m)
    top = gram + ridge * np.eye(m)
    for _ in range(rounds):
        y = x @ turn.T + shift
        # the columns of a small turn (e_a x y) and shift (e_a) of y, (3K, 6)
        b = np.zeros((len(y), 3, 6))
        b[:, 1, 0], b[:, 2, 0] = -y[:, 2], y[:, 1]
        b[:, 0, 1], b[:, 2, 1] = y[:, 2], -y[:, 0]
        b[:, 0, 2], b[:, 1, 2] = -y[:, 1], y[:, 0]
        b[:, [0, 1, 2], [3, 4, 5]] = 1.0
        b = b.reshape(-1, 6)
        r = (y - base).reshape(-1)
        ab = modes @ b
        lhs = np.block([[top, ab], [ab.T, b.T @ b]])
        solution = np.linalg.solve(lhs, np.r_[modes @ r, b.T @ r])
        weights, step = solution[:m], solution[m:]
        # y' = y - step_turn x y - step_shift ~ exp(-step_turn) y - step_shift
        undo = rotation_matrix(-step[:3])
        turn, shift = undo @ turn, undo @ shift - step[3:]
        if np.abs(step).max() < 1e-7:
            break
    rotation = turn.T
    return weights, rotation, -rotation @ shift


def rigid(source: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R (3, 3), t (3,)): the rotation and translation with ``target ≈ source @ R.T + t``
    in least squares over (K, 3) pairs (Kabsch)."""
    mu_s, mu_t = source.mean(axis=0), target.mean(axis=0)
    u, _, vt = np.linalg.svd((target - mu_t).T @ (source - mu_s))
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    rotation = u @ d @ vt
    return rotation, mu_t - rotation @ mu_s


def fit_figures(template, correspondence, space=None, weights=None, pose=None, scan=None) -> dict:
    """The fit errors (mm): distance from the fitted template to the scan's surface over the
    covered vertices (mean, 95th percentile, max), the covered share of the template's outer
    skin (and of its face part, the template's "face" region, where it has one; and, given the
    ``scan``, ``face_coverage``: the share covered where the scan has a face, the dense-morph
    measure, ``interpolation.coverage.face_coverage``, and of that face the shares left
    uncovered off the scan's surface and on it), the share of
    the skin's triangles the fit turned over (folds), the landmark gaps, and how far the face
    space's best face (placed by ``pose`` (R, t)) is from the scan."""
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
    if scan is not None:
        from ...interpolation.coverage import face_coverage, where_b_has_a_face

        where = where_b_has_a_face(template, scan, c)
        try:
            figures["face_coverage"] = face_coverage(template, scan, c, where)
        except FaceError:           # no skin of the template where the scan has a face
            figures["face_coverage"] = None
        # why the rest is not covered: the fit left the scan's surface there (farther than the
        # 95th-percentile bound: patches the fit let go of to undo a fold, solved toward the
        # template's own shape), or it lies on the surface but its match was not trusted
        # (normals over 60 degrees apart). Measured: fran's face 0.62 off, 0.01 on
        missed = where & ~c.covered
        if where.any():
            off = c.distance[missed] > OFF_SCAN_MM
            figures["face_uncovered_off_scan"] = float(off.sum() / where.sum())
            figures["face_uncovered_on_scan"] = float((~off).sum() / where.sum())
    # triangles of the template's skin turned against their direction on the template (a fold)
    f = np.asarray(template.faces)
    f = f[skin[f].all(axis=1)]
    p0, p1 = np.asarray(template.points), np.asarray(c.fitted)
    before = np.cross(p0[f[:, 1]] - p0[f[:, 0]], p0[f[:, 2]] - p0[f[:, 0]])
    after = np.cross(p1[f[:, 1]] - p1[f[:, 0]], p1[f[:, 2]] - p1[f[:, 0]])
    figures["flipped_skin_triangles"] = float(((before * after).sum(axis=1) < 0).mean()) if len(f) else 0.0
    if c.landmark_gaps is not None and len(c.landmark_gaps):
        figures["landmark_gap_mean_mm"] = float(np.mean(c.landmark_gaps))
        figures["landmark_gap_median_mm"] = float(np.median(c.landmark_gaps))
        figures["landmark_gap_max_mm"] = float(np.max(c.landmark_gaps))
    if space is not None and weights is not None:
        rotation, translation = pose if pose is not None else (np.eye(3), np.zeros(3))
        rows = np.flatnonzero(skin & c.covered)
        placed = space.points(weights)[rows] @ rotation.T + translation
        residual = np.linalg.norm(placed - c.points_on_b[rows], axis=1)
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
    scan, flipped, cropped = open_scan(p["path"])
    correspondence = correspond(template, scan, follow=template_pockets(template))
    registered = template.evolve(points=frozen(correspondence.fitted), name=item.id, history=(), base_points=None)
    weights, *pose = fit_weights(space, correspondence) if space is not None else (None, None, None)
    figures = fit_figures(template, correspondence, space, weights, pose if weights is not None else None, scan)
    figures.update(scan_vertices=scan.n_vertices, head_cropped=cropped, turned_outward=flipped,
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
        # the pose takes the face space's face (its frame) onto the registered mesh (the scan's)
        write_json(folder / "weights.json", {"identity": np.round(weights, 8).tolist(), "template": p["template"],
                                             "rotation": np.round(pose[0], 8).tolist(),
                                             "translation_mm": np.round(pose[1], 5).tolist()})
        outputs.append(f"{item.id}/weights.json")
    write_json(folder / "fit.json", {"scan": p["path"], "template": p["template"], **figures})
    outputs.append(f"{item.id}/fit.json")
    view = renderer(f"register:{p['template']}", template, p["preview_size"], ("front", "profile"))
    write_png(folder / "preview.png", view.frame(correspondence.fitted))
    outputs.append(f"{item.id}/preview.png")
    return {"outputs": outputs, "thumbnail": f"{item.id}/preview.png", "metrics": figures}
