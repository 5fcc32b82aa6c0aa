"""The rig: what the AMA procedures need of an actor, in one place.

A rig is nothing but named landmarks, named soft regions and basic parameters on the actor
itself, so the designer refines it with the ordinary selection tools. ``auto_rig`` makes a
first rig from the face's geometry (the built-in actors come with theirs); ``validate_rig``
says in words what is missing.

Rig landmarks (vertex numbers)
    jaw_right, jaw_left            the jaw hinges: the jaw turns about the line through them
    right_eye_inner/_outer, left_eye_inner/_outer      eye corners
    right_upper_eyelid, right_lower_eyelid, left_...    mid points of the lid margins
    mouth_right, mouth_left        mouth corners
    upper_lip, lower_lip           mid points of the lip margins (on the midline)
    nose_tip, chin                 (from ``estimate_landmarks`` when absent)
    {side}_{upper,lower}_lid_{k}   the detected lid contours (k = 0..8, outer to inner corner):
                                   the blink closes the opening between them
    inner_{upper,lower}_lip_{k}    the detected inner lip contours (k = 0..10, right to left):
                                   the lips part midway between them

Rig regions (soft: weight 1 moves fully, less moves less)
    jaw                            turns with VERTICAL_JAW
    upper_lip, lower_lip           the lips and the skin they pull (CLOSE_*_LIP, COMPRESSED_LIP,
                                   *_LIP_RAISER); lips pull nothing across the mouth
    mouth                          the lips and around them (MOUTH_BEAK)
    right_mouth_corner, left_...   the corner and the skin it drags (ZYGOMATIC, RISORIUS, DEPRESSOR)
    right_cheek, left_cheek        the cheek a smile raises
    right_upper_eyelid, right_lower_eyelid, left_...   the lids (EYELID)
    right_eyeball, left_eyeball    turned rigidly about their centre (MOVE_*_EYE_*)
    right_brow, left_brow          the brows and the forehead skin above (MOVE_*_EYEBROW)
    head                           what the head rotations turn (1 on the head, fading down
                                   the neck)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._lazy import lazy_module
from ..actor import Actor
from ..easing import smooth_between
from ..errors import FaceError
from ..landmarks import detected_landmarks, estimate_landmarks
from ..regions import Region
from ..selection import falloff_weights
from ..topology import actor_components, actor_edge_graph

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
csgraph = lazy_module("scipy.sparse.csgraph")

SIDES = (("right", -1.0), ("left", 1.0))
INNER_LIP_POINTS = 11   # points per detected inner lip contour (landmarks inner_{upper,lower}_lip_{0..10})

RIG_LANDMARKS = ("jaw_right", "jaw_left", "right_eye_inner", "right_eye_outer", "left_eye_inner",
                 "left_eye_outer", "right_upper_eyelid", "right_lower_eyelid", "left_upper_eyelid",
                 "left_lower_eyelid", "mouth_right", "mouth_left", "upper_lip", "lower_lip", "nose_tip", "chin")

RIG_REGIONS = ("jaw", "upper_lip", "lower_lip", "mouth", "right_mouth_corner", "left_mouth_corner",
               "right_cheek", "left_cheek", "right_upper_eyelid", "right_lower_eyelid", "left_upper_eyelid",
               "left_lower_eyelid", "right_eyeball", "left_eyeball", "right_brow", "left_brow", "head")

# name -> (unit, what it is); defaults come from the face's own size (``default_basic_parameters``)
BASIC_PARAMETERS = {
    "JAW_MAX": ("degrees", "jaw opening at VERTICAL_JAW = 1"),
    "V_MAX": ("degrees", "vertical eye rotation at MOVE_*_EYE_VERTICAL = ±1"),
    "H_MAX": ("degrees", "horizontal eye rotation at MOVE_*_EYE_HORIZONTAL = ±1"),
    "EYELID_OPEN_MAX": ("degrees", "extra opening of the upper lid at *_EYELID = -1"),
    "LIP_MAX": ("mm", "lip raise / press displacement at 1"),
    "BEAK_MAX": ("mm", "forward push of the lips at MOUTH_BEAK = 1"),
    "PUCKER": ("fraction", "how much MOUTH_BEAK = 1 narrows the mouth"),
    "SMILE_MAX": ("mm", "mouth-corner pull at *_ZYGOMATIC = 1"),
    "RISORIUS_MAX": ("mm", "mouth-corner stretch at *_RISORIUS = 1"),
    "DEPRESSOR_MAX": ("mm", "mouth-corner drop at *_DEPRESSOR = 1 (beyond the AMA model: sad mouths)"),
    "BROW_MAX": ("mm", "brow raise at MOVE_*_EYEBROW = ±1"),
    "NOD_MAX": ("degrees", "head nod at HEAD_NOD = ±1"),
    "TURN_MAX": ("degrees", "head turn at HEAD_TURN = ±1"),
    "ROLL_MAX": ("degrees", "head roll at HEAD_ROLL = ±1"),
}


# procedure -> (landmarks, regions) it needs; validate_rig words its report from this
PROCEDURE_NEEDS = {
    "VERTICAL_JAW": (("jaw_right", "jaw_left"), ("jaw",)),
    "CLOSE_UPPER_LIP": (("upper_lip", "lower_lip"), ("upper_lip",)),
    "CLOSE_LOWER_LIP": (("upper_lip", "lower_lip"), ("lower_lip",)),
    "COMPRESSED_LIP": (("upper_lip", "lower_lip"), ("upper_lip", "lower_lip")),
    "MOUTH_BEAK": (("mouth_right", "mouth_left"), ("mouth",)),
    **{f"{S}_LIP_RAISER": (("mouth_right", "mouth_left"), ("upper_lip",)) for S in ("LEFT", "RIGHT")},
    **{f"{S}_ZYGOMATIC": ((f"mouth_{s}",), (f"{s}_mouth_corner", f"{s}_cheek")) for S, s in
       (("LEFT", "left"), ("RIGHT", "right"))},
    **{f"{S}_{M}": ((f"mouth_{s}",), (f"{s}_mouth_corner",)) for S, s in (("LEFT", "left"), ("RIGHT", "right"))
       for M in ("RISORIUS", "DEPRESSOR")},
    **{f"{S}_EYELID": ((f"{s}_eye_inner", f"{s}_eye_outer", f"{s}_upper_eyelid", f"{s}_lower_eyelid"),
                       (f"{s}_upper_eyelid", f"{s}_lower_eyelid", f"{s}_eyeball")) for S, s in
       (("LEFT", "left"), ("RIGHT", "right"))},
    **{f"MOVE_{S}_EYE_{d}": ((), (f"{s}_eyeball",)) for S, s in (("LEFT", "left"), ("RIGHT", "right"))
       for d in ("HORIZONTAL", "VERTICAL")},
    **{f"MOVE_{S}_EYEBROW": ((), (f"{s}_brow",)) for S, s in (("LEFT", "left"), ("RIGHT", "right"))},
    **{name: (("jaw_right", "jaw_left", "chin"), ("head",)) for name in ("HEAD_NOD", "HEAD_TURN", "HEAD_ROLL")},
}


def face_scale(actor: Actor) -> float:
    """A face's size: nose tip to chin, times 2.2 (about nasion to menton; 120 mm on an adult)."""
    marks = _midline(actor)
    p = actor.points
    return 2.2 * float(np.linalg.norm(p[marks["nose_tip"]] - p[marks["chin"]]))


def default_basic_parameters(actor: Actor) -> dict:
    """Basic parameters of an average adult, lengths scaled to this face's size."""
    mm = face_scale(actor) / 120.0
    return {"JAW_MAX": 22.0, "V_MAX": 30.0, "H_MAX": 38.0, "EYELID_OPEN_MAX": 9.0,
            "LIP_MAX": 4.0 * mm, "BEAK_MAX": 7.0 * mm, "PUCKER": 0.3, "SMILE_MAX": 13.0 * mm,
            "RISORIUS_MAX": 7.0 * mm, "DEPRESSOR_MAX": 6.0 * mm, "BROW_MAX": 8.0 * mm, "NOD_MAX": 25.0, "TURN_MAX": 50.0, "ROLL_MAX": 20.0}


def _midline(actor: Actor) -> dict:
    marks = dict(actor.landmarks)
    if "nose_tip" not in marks or "chin" not in marks:
        estimated = estimate_landmarks(actor)
        marks.setdefault("nose_tip", estimated["nose_tip"])
        marks.setdefault("chin", estimated["chin"])
        marks.setdefault("mouth", estimated["mouth"])
        marks.setdefault("nasion", estimated["nasion"])
    return marks


@dataclass(frozen=True)
class RigProblem:
    """One thing the AMA procedures miss on an actor.

    kind : "landmark", "region" (missing or empty) or "basic_parameter" (not set: the default
    is used); name : the landmark, region or basic parameter; procedures : the procedures that
    need it (sorted names); message : the same in one English sentence (``str(problem)``)."""

    kind: str
    name: str
    procedures: tuple[str, ...]
    message: str

    @property
    def definable(self) -> bool:
        """A landmark or region the designer can define with the selection tools."""
        return self.kind in ("landmark", "region")

    def __str__(self) -> str:
        return self.message


def validate_rig(actor: Actor) -> list[RigProblem]:
    """What the AMA procedures miss on this actor, one ``RigProblem`` each ([] = fully rigged)."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    problems = []
    for name in RIG_LANDMARKS:
        if name not in actor.landmarks:
            users = tuple(sorted(p for p, (marks, _) in PROCEDURE_NEEDS.items() if name in marks))
            problems.append(RigProblem("landmark", name, users, f"landmark {name!r} is missing"
                                       + (f" ({', '.join(users)} need it)" if users else "")))
    for name in RIG_REGIONS:
        region = actor.regions.get(name)
        users = tuple(sorted(p for p, (_, regions) in PROCEDURE_NEEDS.items() if name in regions))
        if region is None:
            problems.append(RigProblem("region", name, users, f"region {name!r} is missing"
                                       + (f": {', '.join(users)} will do nothing" if users else "")))
        elif len(region) == 0:
            problems.append(RigProblem("region", name, users,
                                       f"region {name!r} is empty: {', '.join(users) or 'nothing'} will do nothing"))
    for name, (unit, what) in BASIC_PARAMETERS.items():
        if name not in actor.basic_parameters:
            problems.append(RigProblem("basic_parameter", name, (),
                                       f"basic parameter {name} ({unit}, {what}) is not set: the default is used"))
    return problems


# the automatic first rig -------------------------------------------------------------------
MIN_RIG_VERTICES = 20


def auto_rig(actor: Actor, keep: bool = True) -> Actor:
    """The actor with a first rig made from its geometry: landmarks estimated where absent,
    rig regions built from the landmarks, default basic parameters. With ``keep`` (the
    default) what the actor already has is kept; ``keep=False`` rebuilds every rig region."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    if actor.n_vertices < MIN_RIG_VERTICES or len(actor.faces) < MIN_RIG_VERTICES:
        raise FaceError(f"actor {actor.name!r} has {actor.n_vertices} vertices and {len(actor.faces)} triangles: "
                        f"too few to find a face on (an automatic rig needs at least {MIN_RIG_VERTICES} of each)")
    try:
        # the detected face's points where the actor has none of its own, the geometric guesses
        # only for what detection does not give (or when no face is found)
        marks = {**estimate_rig_landmarks(actor), **(detected_landmarks(actor) or {}), **dict(actor.landmarks)}
    except FaceError:
        raise
    except (ValueError, IndexError) as exc:   # degenerate geometry: empty candidate sets, zero sizes
        raise FaceError(f"cannot rig actor {actor.name!r}: its mesh is degenerate or not a face "
                        f"({type(exc).__name__}: {exc})") from None
    if not face_scale(actor.replace(landmarks=marks)) > 0:
        raise FaceError(f"cannot rig actor {actor.name!r}: its nose tip and chin coincide (a degenerate mesh)")
    landmarked = actor.replace(landmarks=marks)
    built = rig_regions(landmarked)
    regions = dict(actor.regions)
    for name, region in built.items():
        if not keep or name not in regions:
            regions[name] = region
    basics = {**default_basic_parameters(landmarked), **dict(actor.basic_parameters)}
    return landmarked.replace(regions=regions, basic_parameters=basics)


def _eyeball_parts(actor: Actor, centre_guess: np.ndarray, scale: float) -> np.ndarray:
    """Indices of the separate mesh parts that look like this eye's eyeball (round, about
    24 mm across, near the guessed centre), or an empty array."""
    labels = actor_components(actor)
    p = actor.points
    order = np.argsort(labels, kind="stable")
    bounds = np.flatnonzero(np.r_[True, np.diff(labels[order]) != 0, True])
    best = np.zeros(0, dtype=np.int64)
    best_d = np.inf
    for a, b in zip(bounds[:-1], bounds[1:]):
        idx = order[a:b]
        if len(idx) < 20 or len(idx) > 0.2 * len(p):
            continue
        span = np.ptp(p[idx], axis=0)
        if not (0.12 * scale < span.max() < 0.3 * scale and span.min() > 0.5 * span.max()):
            continue
        d = float(np.linalg.norm(p[idx].mean(axis=0) - centre_guess))
        if d < 0.15 * scale and d < best_d:
            best, best_d = idx, d
    return best


def sphere_centre(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares sphere through (K, 3) points -> (centre (3,), radius)."""
    a = np.c_[2 * points, np.ones(len(points))]
    b = (points ** 2).sum(axis=1)
    sol = np.linalg.lstsq(a, b, rcond=None)[0]
    centre = sol[:3]
    return centre, float(np.sqrt(max(sol[3] + centre @ centre, 0.0)))


def _front_vertex(p: np.ndarray, allowed: np.ndarray, x: float, y: float, reach: float) -> int:
    """The most forward allowed vertex near the vertical line (x, y)."""
    d2 = (p[allowed, 0] - x) ** 2 + (p[allowed, 1] - y) ** 2
    near = d2 < reach ** 2
    if not near.any():
        return int(allowed[np.argmin(d2)])
    cand = allowed[near]
    return int(cand[np.argmax(p[cand, 2])])


def estimate_rig_landmarks(actor: Actor) -> dict:
    """Rig landmarks from face proportions around the midline landmarks (nose tip, mouth, chin),
    and from the eyeballs when the mesh has them as separate parts. A first guess for the
    designer to refine."""
    p = actor.points
    marks = _midline(actor)
    s = face_scale(actor)
    tip = p[marks["nose_tip"]]
    mid_x = float(tip[0])
    mouth = p[marks["mouth"]] if "mouth" in marks else p[marks.get("upper_lip", marks["chin"])]
    labels = actor_components(actor)
    face = np.flatnonzero(labels == labels[marks["nose_tip"]])
    front = face[p[face, 2] >= tip[2] - 0.45 * s]   # >=: never empty, the tip itself is in it
    out = dict(marks)
    y_eye = float(tip[1] + 0.3 * s)
    for tag, side in SIDES:
        guess = np.array([mid_x + side * 0.26 * s, y_eye, tip[2] - 0.3 * s])
        ball = _eyeball_parts(actor, guess, s)
        if len(ball):
            centre = sphere_centre(p[ball])[0]
            out.setdefault(f"{tag}_pupil", int(ball[np.argmax(p[ball, 2])]))
        else:
            centre = guess
        half = 0.125 * s
        for name, dx, dy in (("eye_inner", -side * half, 0.0), ("eye_outer", side * half, 0.02 * s),
                             ("upper_eyelid", 0.0, 0.045 * s), ("lower_eyelid", 0.0, -0.045 * s)):
            out.setdefault(f"{tag}_{name}", _front_vertex(p, front, centre[0] + dx, centre[1] + dy, 0.03 * s))
        for name, u in (("inner", -0.8), ("middle", 0.0), ("outer", 0.8)):
            out.setdefault(f"{tag}_brow_{name}", _front_vertex(p, front, centre[0] + side * u * 0.15 * s,
                                                               centre[1] + 0.14 * s, 0.03 * s))
        out.setdefault(f"mouth_{tag}", _front_vertex(p, front, mid_x + side * 0.2 * s, mouth[1] + 0.01 * s, 0.03 * s))
        # the hinge: in front of the ear, a little below the eyes, at the side of the head
        level = face[np.abs(p[face, 1] - (y_eye - 0.3 * s)) < 0.06 * s]
        level = level[side * (p[level, 0] - mid_x) > 0]
        if len(level):
            z_h = max(float(centre[2] - 0.55 * s), float(p[level, 2].min()))
            target = np.array([mid_x + side * np.abs(p[level, 0] - mid_x).max(), y_eye - 0.3 * s, z_h])
            out.setdefault(f"jaw_{tag}", int(level[np.argmin(((p[level] - target) ** 2).sum(axis=1))]))
    near_mouth = front[(np.abs(p[front, 0] - mid_x) < 0.03 * s) & (np.abs(p[front, 1] - mouth[1]) < 0.08 * s)]
    on_midline = near_mouth[np.abs(p[near_mouth, 0] - mid_x) < 0.004 * s]
    if len(on_midline) >= 2:   # the lip landmarks on the midline keep the rig symmetric
        near_mouth = on_midline
    if len(near_mouth):
        # the lip margins: the midline vertices closest to the mouth line from above and below
        dy = p[near_mouth, 1] - mouth[1]
        above, below = near_mouth[dy >= 0], near_mouth[dy < 0]
        if len(above):
            out.setdefault("upper_lip", int(above[np.argmin(p[above, 1])]))
        if len(below):
            out.setdefault("lower_lip", int(below[np.argmax(p[below, 1])]))
    out.pop("mouth", None)
    return out


def mouth_border_halves(actor: Actor) -> tuple[np.ndarray, np.ndarray] | None:
    """(upper, lower): the vertices of the two lips' cut edges, when the mouth is a cut in the
    mesh (the generator's faces): the open border through the landmarks ``upper_lip`` and
    ``lower_lip`` split at the mouth corners (``mouth_right``, ``mouth_left``, left out of
    both); None when the lips' margins are not on one border loop with the corners between
    them (a scan, ICT)."""
    from scipy import sparse

    from ..topology import border_vertices

    marks = actor.landmarks
    names = ("upper_lip", "lower_lip", "mouth_right", "mouth_left")
    if any(name not in marks for name in names):
        return None
    up, low, right, left = (int(marks[name]) for name in names)
    n = actor.n_vertices
    on = border_vertices(actor.faces, n)
    if not on[[up, low, right, left]].all():
        return None
    f = np.asarray(actor.faces)
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    key, count = np.unique(e[:, 0].astype(np.int64) * n + e[:, 1], return_counts=True)
    single = key[count == 1]
    a, b = single // n, single % n
    # the border with the corners taken out: the two lips' edges fall apart
    keep = ~np.isin(a, [right, left]) & ~np.isin(b, [right, left])
    graph = sparse.coo_matrix((np.ones(keep.sum()), (a[keep], b[keep])), shape=(n, n))
    labels = csgraph.connected_components(graph, directed=False)[1]
    if labels[up] == labels[low]:
        return None
    upper, lower = np.flatnonzero(labels == labels[up]), np.flatnonzero(labels == labels[low])
    ends = lambda side: set(np.r_[a[np.isin(b, side)], b[np.isin(a, side)]].tolist())
    if not ({right, left} <= ends(upper) and {right, left} <= ends(lower)):
        return None
    return upper, lower


def _nearer(actor: Actor, a: int, b: int, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """(V,) geodesic distances from vertex a and from vertex b (inf beyond ``limit``): along the
    surface, a lip is far from the other lip (the mouth is a cut) and a lid from the other lid."""
    graph = actor_edge_graph(actor)
    d = csgraph.dijkstra(graph, indices=[a, b], limit=limit)
    return d[0], d[1]


LID_POINTS = 9   # points per detected lid contour (landmarks {side}_{upper,lower}_lid_{0..8}, outer to inner)


def mesh_path(actor: Actor, stops, limit: float = np.inf) -> np.ndarray:
    """(K,) vertices of the shortest mesh path through the vertex numbers ``stops`` in turn
    (each stop once; consecutive equal stops are one); a leg longer than ``limit`` (the
    actor's unit) is the straight jump between its stops. Dijkstra from every stop at once;
    each leg is read back from its predecessors, a walk over the leg's few vertices."""
    stops = [int(s) for k, s in enumerate(stops) if k == 0 or int(s) != int(stops[k - 1])]
    if len(stops) < 2:
        return np.asarray(stops, dtype=np.int64)
    _, pred = csgraph.dijkstra(actor_edge_graph(actor), indices=stops[:-1], limit=limit,
                               return_predecessors=True)
    path = [stops[0]]
    for leg, (a, b) in enumerate(zip(stops[:-1], stops[1:])):
        back, v = [], b
        while v != a and v >= 0:   # -9999: b unreachable from a, the leg is the jump a -> b
            back.append(v)
            v = pred[leg, v]
        path += back[::-1] if v == a else [b]
    return np.asarray(path, dtype=np.int64)


def lid_margins(actor: Actor, tag: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(upper, lower) vertex paths of one eye's lid margins, outer to inner corner, or None
    when the actor lacks the detected lid contours. Each margin is the mesh path from the
    rig's outer eye corner through the detected contour points to its inner corner: the
    detector's 9 points are too few to interpolate a margin's curve between, and its own
    corner points may sit a vertex or two in along one lid (where that lid's margin still
    opens); the rig corners are the designer's, and both lids meet there."""
    marks = actor.landmarks
    names = [f"{tag}_eye_outer", f"{tag}_eye_inner"] + [f"{tag}_{part}_lid_{k}" for part in ("upper", "lower")
                                                        for k in range(LID_POINTS)]
    if any(n not in marks for n in names):
        return None
    outer, inner = marks[f"{tag}_eye_outer"], marks[f"{tag}_eye_inner"]
    x = actor.points[:, 0]
    lo, hi = sorted((x[outer], x[inner]))
    # a leg joins neighbouring contour points (a few mm); the limit keeps Dijkstra local
    reach = 0.25 * face_scale(actor)
    # along the surface, a point of one lid's margin is nearer that lid's mid point than
    # the other's (the eye is a cut between them)
    d_up, d_low = _nearer(actor, marks[f"{tag}_upper_eyelid"], marks[f"{tag}_lower_eyelid"], reach)
    out = []
    for part, own, other in (("upper", d_up, d_low), ("lower", d_low, d_up)):
        # the detector's points beyond the rig's corners (on the caruncle, or past the outer
        # corner) would send the path out and back, and a point it put on the other lid
        # (near a corner, where the lids are close) across the eye: they are left out
        stops = np.array([marks[f"{tag}_{part}_lid_{k}"] for k in range(1, LID_POINTS - 1)])
        stops = stops[(x[stops] > lo) & (x[stops] < hi) & (own[stops] < other[stops])]
        out.append(mesh_path(actor, [outer, *stops, inner], reach))
    return out[0], out[1]


def _nearer_paths(actor: Actor, a: np.ndarray, b: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """(V,) geodesic distances from the nearest of the vertices a (K,) and of b (L,), inf
    beyond ``limit``; the vertices in both (the eye corners) are left out of both."""
    graph = actor_edge_graph(actor)
    shared = np.intersect1d(a, b)
    a, b = np.setdiff1d(a, shared), np.setdiff1d(b, shared)
    if not len(a) or not len(b):
        inf = np.full(actor.n_vertices, np.inf)
        return inf, inf.copy()
    return (csgraph.dijkstra(graph, indices=a, limit=limit, min_only=True),
            csgraph.dijkstra(graph, indices=b, limit=limit, min_only=True))


def _along_x(p: np.ndarray, path: np.ndarray, depth: float) -> tuple[np.ndarray, np.ndarray]:
    """(V,) y and z of a lid margin's path (K,) at every vertex's x (p (V, 3)), read off the
    path's vertices between its ends (the eye corners: a path may go round a corner, out and
    back) and no more than ``depth`` behind them (nor into the skin folded back into a
    corner), sorted by x, constant beyond the corners."""
    lo, hi = sorted((p[path[0], 0], p[path[-1], 0]))
    back = min(p[path[0], 2], p[path[-1], 2]) - depth
    path = path[(p[path, 0] >= lo) & (p[path, 0] <= hi) & (p[path, 2] >= back)]
    q = p[path[np.argsort(p[path, 0], kind="stable")]]
    return np.interp(p[:, 0], q[:, 0], q[:, 1]), np.interp(p[:, 0], q[:, 0], q[:, 2])


def _lid_parts(p: np.ndarray, labels: np.ndarray, skin: np.ndarray, loose: np.ndarray, w_upper: np.ndarray,
               w_lower: np.ndarray, size: float) -> tuple[np.ndarray, np.ndarray]:
    """(V,) upper and lower lid weights for the separate small parts that sit on a lid (the
    eyelashes of ICT and of most game heads): a loose part (not skin, not an eyeball) smaller
    than ``size``, touching the skin, whose vertices nearly all lie nearest to one lid's skin,
    moves rigidly with that lid's margin (the largest lid weight under it). p (V, 3), labels
    (V,) parts, skin and loose (V,) bool."""
    from scipy.spatial import cKDTree

    out = np.zeros((2, len(p)))
    others = np.flatnonzero(loose)
    if not len(others) or not ((w_upper > 0) | (w_lower > 0)).any():
        return out[0], out[1]
    dist, near = cKDTree(p[skin]).query(p[others])
    skin_idx = np.flatnonzero(skin)[near]
    part = labels[others]
    n_parts = int(labels.max()) + 1
    count = np.bincount(part, minlength=n_parts)
    closest = np.full(n_parts, np.inf)
    np.minimum.at(closest, part, dist)
    lo, hi = np.full((n_parts, 3), np.inf), np.full((n_parts, 3), -np.inf)
    np.minimum.at(lo, part, p[others])
    np.maximum.at(hi, part, p[others])
    span = hi - lo
    # a lash strip runs along its lid, wider than tall: the parts inside a scan's eye socket
    # (Lee's, as tall as wide) stay where they are
    small = (count > 0) & (span.max(axis=1) < size) & (closest < 0.01 * size) & (span[:, 0] > 1.5 * span[:, 1])
    # the part's roots (its vertices on the skin) say which lid it grows from
    root = dist < 0.03 * size
    roots = np.bincount(part, weights=root, minlength=n_parts)
    on = [np.bincount(part, weights=root & (w[skin_idx] > 0.2), minlength=n_parts) for w in (w_upper, w_lower)]
    for row, w in enumerate((w_upper, w_lower)):
        strongest = np.zeros(n_parts)
        np.maximum.at(strongest, part[root], w[skin_idx[root]])
        # most roots on this lid, few on the other (a lash strip reaches the corners; the ring
        # of an eye-occlusion mesh sits on both lids and stays)
        fits = small & (roots > 0) & (on[row] >= 0.6 * roots) & (on[1 - row] <= 0.25 * roots)
        out[row, others] = np.where(fits[part], strongest[part], 0.0)
    return out[0], out[1]


def rig_regions(actor: Actor) -> dict:
    """The rig regions built from the actor's rig landmarks (see the module docstring)."""
    p = actor.points
    marks = actor.landmarks
    missing = [m for m in RIG_LANDMARKS if m not in marks]
    if missing:
        raise FaceError(f"actor {actor.name!r} lacks the rig landmarks {', '.join(missing)}: run auto_rig first")
    s = face_scale(actor)
    x, y, z = p.T
    labels = actor_components(actor)
    skin = labels == labels[marks["nose_tip"]]
    P = {k: p[i] for k, i in marks.items()}
    regions: dict[str, Region] = {}

    def soft(name, weights):
        regions[name] = Region.from_weights(np.where(weights > 1e-3, weights, 0.0),
                                            {"method": "rig", "name": name})

    # mouth geometry: the line through the corners and the lip midpoints
    cr, cl = P["mouth_right"], P["mouth_left"]
    mid_x = 0.5 * (cr[0] + cl[0])
    half_w = max(0.5 * abs(cl[0] - cr[0]), 1e-6)
    u = (x - mid_x) / half_w
    y_mid = 0.5 * (P["upper_lip"][1] + P["lower_lip"][1])
    y_corner = np.interp(x, [cr[0], cl[0]], [cr[1], cl[1]])
    across = np.sqrt(np.clip(1 - u * u, 0, 1))
    y_line = y_corner + (y_mid - 0.5 * (cr[1] + cl[1])) * across
    inner = [(marks.get(f"inner_upper_lip_{k}"), marks.get(f"inner_lower_lip_{k}")) for k in range(INNER_LIP_POINTS)]
    if all(a is not None and b is not None for a, b in inner):
        # the split between the lips: midway between the detected inner lip contours, along
        # the mouth (the corners' line beyond them)
        ups, lows = (p[[c[j] for c in inner]] for j in (0, 1))
        xs, ys = 0.5 * (ups[:, 0] + lows[:, 0]), 0.5 * (ups[:, 1] + lows[:, 1])
        order = np.argsort(xs)
        inside = (x > xs.min()) & (x < xs.max())
        y_line = np.where(inside, np.interp(x, xs[order], ys[order]), y_line)
    front = skin & (z > P["nose_tip"][2] - 0.45 * s)
    edges_of_mouth = mouth_border_halves(actor)
    if edges_of_mouth is None:
        d_up, d_low = _nearer(actor, marks["upper_lip"], marks["lower_lip"], 0.6 * s)
    else:
        # nearer one lip's whole cut edge than the other's: near a corner the two lips' mid
        # points are about as far, and skin on the lower lip by bruno's corners went with the
        # upper one (no jaw: a notch in the opening's corner)
        d_up, d_low = _nearer_paths(actor, *edges_of_mouth, 0.6 * s)
        # ... and the line between the lips is the cut itself, corner to corner (the detected
        # inner contours stood 2 mm and more above bruno's cut by the corners: the upper lip's
        # edge there turned with the jaw)
        cut = p[np.r_[edges_of_mouth[0], marks["mouth_right"], marks["mouth_left"]]]
        order = np.argsort(cut[:, 0])
        inside = (x > cut[:, 0].min()) & (x < cut[:, 0].max())
        y_line = np.where(inside, np.interp(x, cut[order, 0], cut[order, 1]), y_line)
    upper_side = (d_up < d_low) | (np.isinf(d_low) & (y >= y_line))
    lower_side = (d_low < d_up) | (np.isinf(d_up) & (y < y_line))
    lateral = 1 - smooth_between(1.0, 1.6, np.abs(u))
    h_up = 0.7 * max(P["nose_tip"][1] - y_mid, 1e-6)
    h_low = 0.6 * max(y_mid - P["chin"][1], 1e-6)
    upper = front & upper_side & (np.abs(u) < 1.6)
    lower = front & lower_side & (np.abs(u) < 1.6)
    soft("upper_lip", upper * lateral * (1 - smooth_between(0.15 * h_up, h_up, y - y_line)))
    soft("lower_lip", lower * lateral * (1 - smooth_between(0.15 * h_low, h_low, y_line - y)))
    r_mouth = np.hypot(u / 1.7, (y - y_mid) / (0.9 * half_w))
    soft("mouth", front * (1 - smooth_between(0.5, 1.0, r_mouth)))
    for tag, side in SIDES:
        corner = P[f"mouth_{tag}"]
        d = np.linalg.norm(p - corner, axis=1)
        soft(f"{tag}_mouth_corner", front * (d < 1.3 * half_w) * falloff_weights(d, 1.3 * half_w, "smooth"))
        cheek = corner + np.array([side * 0.45 * half_w, 0.16 * s, 0.0])
        d = np.hypot(x - cheek[0], y - cheek[1])
        soft(f"{tag}_cheek", front * (d < 0.22 * s) * falloff_weights(d, 0.22 * s, "smooth"))
    # the jaw: below the mouth line, in front of the hinges, fading down the neck
    hinge = 0.5 * (P["jaw_right"] + P["jaw_left"])
    below = np.where(np.abs(u) < 1.3, lower_side | (y < y_line - 0.02 * s), y < y_line - 0.02 * s)
    below = below & (y < y_line + 0.05 * s)
    down = np.clip((y_line - y) / (0.08 * s), 0.0, 1.0)
    w_jaw = np.where(lower_side & (np.abs(u) < 1.3), 1.0, smooth_between(0.0, 1.0, down))
    # the corners stay shut as the jaw opens: near the mouth line the weight follows the lens
    # of an opening mouth, further down the chin turns fully
    lens = across + (1 - across) * smooth_between(0.0, 0.22 * s, y_line - y)
    w_jaw = w_jaw * lens
    w_jaw = w_jaw * smooth_between(hinge[2] - 0.05 * s, hinge[2] + 0.25 * s, z)
    w_jaw = w_jaw * smooth_between(P["chin"][1] - 0.55 * s, P["chin"][1] - 0.2 * s, y)
    not_eyes = np.ones(len(p), dtype=bool)
    for tag, _ in SIDES:
        if f"{tag}_eyeball" in actor.regions:
            not_eyes[actor.regions[f"{tag}_eyeball"].indices] = False
    soft("jaw", w_jaw * below * not_eyes)
    # eyes, lids and brows
    for tag, side in SIDES:
        ball = actor.regions.get(f"{tag}_eyeball")
        if ball is None:
            guess = 0.5 * (P[f"{tag}_eye_inner"] + P[f"{tag}_eye_outer"])
            ball_idx = _eyeball_parts(actor, guess - np.array([0, 0, 0.1 * s]), s)
            if len(ball_idx):
                regions[f"{tag}_eyeball"] = Region(ball_idx, len(p), source={"method": "rig", "name": f"{tag}_eyeball"})
        inner, outer = P[f"{tag}_eye_inner"], P[f"{tag}_eye_outer"]
        e_mid = 0.5 * (inner[0] + outer[0])
        e_half = max(0.5 * abs(outer[0] - inner[0]), 1e-6)
        ue = (x - e_mid) / e_half
        e_line = np.interp(x, sorted([inner[0], outer[0]]),
                           [inner[1], outer[1]] if inner[0] < outer[0] else [outer[1], inner[1]])
        margins = lid_margins(actor, tag)
        if margins is None:
            d_u, d_l = _nearer(actor, marks[f"{tag}_upper_eyelid"], marks[f"{tag}_lower_eyelid"], 0.4 * s)
        else:
            # nearer one lid's whole margin than the other's: near the corners the two mid
            # points are about as far, and the lower margin's end went with the upper lid
            d_u, d_l = _nearer_paths(actor, *margins, 0.4 * s)
        near_eye = skin & not_eyes & (np.abs(ue) < 1.5) & (z > min(inner[2], outer[2]) - 0.12 * s)
        lid_across = 1 - smooth_between(1.0, 1.5, np.abs(ue))
        up_margin = e_line + (P[f"{tag}_upper_eyelid"][1] - e_line) * np.sqrt(np.clip(1 - ue * ue, 0, 1))
        lo_margin = e_line + (P[f"{tag}_lower_eyelid"][1] - e_line) * np.sqrt(np.clip(1 - ue * ue, 0, 1))
        h = 0.09 * s
        upper_side, lower_side = d_u < d_l, d_l < d_u
        if margins is not None:
            # the skin in front, between the corners, above the upper margin is upper lid and
            # below the lower margin lower lid, whichever margin it is nearer along the surface:
            # on an eye shut to a crease (Lee's, 2 mm open) the margins wander a vertex up or
            # down, and by distance alone a vertex above the upper margin went with the lower
            # lid, the two lids then tearing the skin apart between them
            (y_top, z_top), (y_bottom, z_bottom) = (_along_x(p, path, 0.03 * s) for path in margins)
            inside = (np.abs(ue) < 1.0) & (z > np.minimum(z_top, z_bottom) - 0.03 * s)
            upper_side = np.where(inside & (y > y_top), True, np.where(inside & (y < y_bottom), False, upper_side))
            lower_side = np.where(inside & (y < y_bottom), True, np.where(inside & (y > y_top), False, lower_side))
            # nor does the skin folded deep into a corner behind the upper margin move (Lee's
            # outer corners, where his lower margin too runs 3 mm back: it went 2 mm inwards
            # with the upper lid, a dark notch in the shut eye)
            deep = (np.abs(ue) < 1.2) & (z < z_top - 0.03 * s)
            upper_side, lower_side = upper_side & ~deep, lower_side & ~deep
        upper_lid = near_eye & upper_side & (y > e_line - 0.03 * s)
        lower_lid = near_eye & lower_side & (y < e_line + 0.03 * s)
        # the upper lid fades out below the brow (half way from the lid's margin to the brow
        # line at most): a lid region reaching the brow tore the brow's skin as the eye shut
        e_y = 0.5 * (inner[1] + outer[1])
        brow = np.array([P[f"{tag}_brow_{k}"] for k in ("inner", "middle", "outer")]) if f"{tag}_brow_middle" in P \
            else np.array([[e_mid - side * e_half, e_y + 0.14 * s, 0], [e_mid, e_y + 0.15 * s, 0],
                           [e_mid + side * e_half, e_y + 0.13 * s, 0]])
        order = np.argsort(brow[:, 0])
        by = np.interp(np.clip(x, brow[:, 0].min(), brow[:, 0].max()), brow[order, 0], brow[order, 1])
        h_up = np.clip(0.5 * (by - up_margin), 0.02 * s, h)
        w_upper = upper_lid * lid_across * (1 - smooth_between(0.0, h_up, y - up_margin))
        w_lower = lower_lid * lid_across * (1 - smooth_between(0.0, 0.6 * h, lo_margin - y))
        lashes = _lid_parts(p, labels, skin, ~skin & not_eyes, w_upper, w_lower, 0.35 * s)
        soft(f"{tag}_upper_eyelid", np.maximum(w_upper, lashes[0]))
        soft(f"{tag}_lower_eyelid", np.maximum(w_lower, lashes[1]))
        bx = np.clip(x, brow[:, 0].min(), brow[:, 0].max())
        dist_x = np.abs(x - bx)
        vert = y - by
        w = (1 - smooth_between(0.0, 0.8 * e_half, dist_x)) * np.where(
            vert >= 0, 1 - smooth_between(0.03 * s, 0.3 * s, vert), 1 - smooth_between(0.02 * s, 0.09 * s, -vert))
        w = w * smooth_between(0.01 * s, 0.12 * s, side * (x - mid_x))   # the two brows part softly
        soft(f"{tag}_brow", w * skin * (z > hinge[2]))
    # the head: everything above the jaw hinges' level less a bit, fading down the neck
    neck_top = P["chin"][1] - 0.15 * s
    soft("head", smooth_between(neck_top - 0.45 * s, neck_top, y))
    return regions
