"""Dense correspondence: every vertex of face A mapped to a point on face B's surface.

Same mesh: the identity. Otherwise a landmark-guided non-rigid registration, as registration
tools (Wrap; Amberg et al.'s non-rigid ICP; 3D morphable-model pipelines) do it:

1. landmark pairs on both faces (the 468 detected Face Mesh points, or the actors' shared
   named landmarks, or given);
2. a similarity on the landmarks (Umeyama), trimmed of outliers;
3. a coarse warp of the whole of A by a thin-plate spline through the landmark pairs;
4. a fit of A's skin onto B: closest points on B's skin with normal compatibility and distance
   rejection, pulled against a Laplacian smoothness term whose stiffness goes from high to low,
   with the landmarks kept as soft constraints (a target much coarser than A, such as
   MediaPipe's 468-point mask, is matched on its triangles);
5. the patches that fold at some t of the morph, or tear an edge, let go of their matches and
   are solved exactly toward A's own shape carried by their surroundings, growing (up to a
   bound, so that they do not float off B) while they fold;
6. then they settle back onto B as rigidly as possible (``arap.py``: each one-ring turns and
   scales as B's surface asks, which a Laplacian term does not let it), round by round, a
   patch that would fold again keeping its place;
7. what still folds (a crumple in a crease of a coarse scan) is filled in harmonically and
   relaxed as rigidly as possible, a few rings at a time.

The skin (what is fitted) is the outer surface: a "skin" region when the actor has one, else
the parts of its largest connected piece that face outwards. Inner parts (mouth socket, a
scan's pockets) have no data term and follow the skin smoothly; separate parts (eyeballs,
teeth) move as rigid bodies with the skin around them; thin cards (eyelashes) follow it.
"""
from __future__ import annotations

import hashlib
import logging
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .._lazy import lazy_callable, lazy_module
from ..actor import Actor
from ..errors import Cancelled, FaceError
from ..face.detect import detect_landmarks
from ..face.mediapipe import GROUPS
from ..face.raster import Camera, rasterize
from ..topology import actor_adjacency, actor_components, border_vertices, vertex_normals
from .nearest import SurfaceIndex

# scipy is imported on first use (facecore._lazy): it is most of what importing facecore costs
sparse = lazy_module("scipy.sparse")
cKDTree = lazy_callable("scipy.spatial", "cKDTree")

log = logging.getLogger(__name__)

# (stiffness, iterations): high to low, so the fit settles globally before it follows detail
SCHEDULE = ((30.0, 3), (10.0, 3), (3.0, 3), (1.0, 3), (0.3, 4))
LANDMARK_WEIGHT = 10.0
NORMAL_COMPATIBILITY = 0.5   # cos 60°: a match whose normals differ more is rejected
NAMED_RADIUS = 0.08          # detected points this near a named landmark (x interocular) give way to it
# Openings that may be open on one face and closed on the other: (name, upper and lower contour
# groups, how far round it, in its widths, the fit leaves A's shape alone)
OPENINGS = (("the right eye", "right_upper_lid", "right_lower_lid", 0.75),
            ("the left eye", "left_upper_lid", "left_lower_lid", 0.75),
            ("the mouth", "inner_upper_lip", "inner_lower_lip", 0.35))
CLOSED = 0.6   # this much less open than on the other face counts as closed (a closed-eyed scan
#                reads about half as open as an open eye: the detector guesses the lids)
RELAX_PASSES, RELAX_RINGS = 12, 3   # folded patches (and 3 rings round them) are solved again ...
RELAX_GROW = 2                      # ... growing by 2 rings each pass they still fold, ...
RELAX_GROW_PASSES = 4               # ... for 4 passes at most (see _fit)
FOLLOW_STEPS = 10      # ARAP steps that carry the parts with no match (see _fit)
UNTANGLE_ROUNDS = 8    # rounds of the last fold repair (see _untangle) ...
UNTANGLE_STEPS = 10    # ... each a harmonic fill and this many ARAP steps
RELAX_COVER = 0.7                   # see the end of _fit
RELAX_STRETCH = 3.5                 # an edge this much longer than in A is torn: its patch is solved again
SETTLE_ROUNDS = 6      # the relaxed patches are pulled back onto B this many rounds (see _settle) ...
SETTLE_WEIGHT = 3.0    # ... by matches this strong against the as-rigid-as-possible term (stiffness 1),
SETTLE_RINGS = 5       # ... a fold letting go of the matches this many rings round it
SETTLE_STEPS = 6       # local/global steps of the ARAP solve per round
SETTLE_SCALE = (0.5, 2.0)   # how much a one-ring may shrink or grow as it turns
COARSE = 1.5   # a target whose edges are this much longer than A's is matched on its triangles


@dataclass(frozen=True)
class Correspondence:
    """Where every vertex of A lies on B.

    fitted : (V_A, 3) A's mesh fitted onto B, in B's frame and unit (what the morph reaches at 1)
    triangles : (V_A,) int, B's triangle under each fitted vertex
    barycentric : (V_A, 3) float, the point's weights of that triangle's corners
    points_on_b : (V_A, 3) the corresponding points on B's surface
    distance : (V_A,) |fitted - points_on_b| in B's unit
    covered : (V_A,) bool, True where the vertex found its counterpart on B: it was fitted onto a
        trusted match (compatible normals, not past B's border), or was re-solved (step 5)
        and settled on B's surface all the same (step 6), and ends within two of B's edge lengths of B's
        surface; False where B has no such part (a neck B lacks, the back of a mask's head, A's
        inner parts, lids open on A and closed on B)
    identity : True when A and B share one mesh (fitted is B's points, vertex by vertex)
    landmark_gaps : (K,) how far each landmark pair the fit used ends apart (B's unit), or None
    """

    fitted: np.ndarray
    triangles: np.ndarray
    barycentric: np.ndarray
    points_on_b: np.ndarray
    distance: np.ndarray
    covered: np.ndarray
    identity: bool = False
    landmark_gaps: np.ndarray | None = None

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The arrays a project file keeps (``from_arrays`` reads them back exactly)."""
        return {"fitted": self.fitted, "triangles": self.triangles, "barycentric": self.barycentric,
                "covered": self.covered, "identity": np.array(self.identity)}

    @classmethod
    def from_arrays(cls, arrays: dict, b: Actor) -> "Correspondence":
        """The correspondence onto ``b`` saved by ``to_arrays``."""
        try:
            tri = np.asarray(arrays["triangles"], dtype=np.int64)
            bary = np.asarray(arrays["barycentric"], dtype=np.float64)
            fitted = np.asarray(arrays["fitted"], dtype=np.float64)
            covered = np.asarray(arrays["covered"], dtype=bool)
            identity = bool(arrays["identity"])
        except KeyError as exc:
            raise FaceError(f"a saved correspondence lacks {exc}") from None
        if tri.size and (tri.min() < 0 or tri.max() >= len(b.faces)):
            raise FaceError(f"a saved correspondence names triangles that actor {b.name!r} does not have")
        on_b = surface_points(b, tri, bary)
        return cls(fitted, tri, bary, on_b, np.linalg.norm(fitted - on_b, axis=1), covered, identity)

    def to_record(self, a: Actor, b: Actor) -> dict:
        """The correspondence as a project keeps it: its arrays as raw bytes (the project file
        stores them as blobs) with the digest of both meshes, so that it is reused only while
        neither face has changed (``from_record``). Bytes for bytes the same every time."""
        return {"meshes": mesh_digest(a) + mesh_digest(b), "identity": bool(self.identity),
                "fitted": self.fitted.astype("<f8").tobytes(), "barycentric": self.barycentric.astype("<f8").tobytes(),
                "triangles": self.triangles.astype("<i4").tobytes(), "covered": np.packbits(self.covered).tobytes()}

    @classmethod
    def from_record(cls, record, a: Actor, b: Actor) -> "Correspondence | None":
        """The correspondence ``to_record`` kept, or None when the faces are not the ones it was
        made for (edited since: the morph is computed again). FaceError if it is damaged."""
        if not isinstance(record, dict) or record.get("meshes") != mesh_digest(a) + mesh_digest(b):
            return None
        n = a.n_vertices
        sizes = {"fitted": 24 * n, "barycentric": 24 * n, "triangles": 4 * n, "covered": (n + 7) // 8}
        for key, size in sizes.items():
            if not isinstance(record.get(key), (bytes, bytearray)) or len(record[key]) != size:
                raise FaceError(f"the saved correspondence of {a.name!r} onto {b.name!r} is damaged ({key})")
        arrays = {"fitted": np.frombuffer(record["fitted"], "<f8").reshape(n, 3),
                  "barycentric": np.frombuffer(record["barycentric"], "<f8").reshape(n, 3),
                  "triangles": np.frombuffer(record["triangles"], "<i4"),
                  "covered": np.unpackbits(np.frombuffer(record["covered"], np.uint8))[:n].astype(bool),
                  "identity": bool(record.get("identity", False))}
        if not (np.isfinite(arrays["fitted"]).all() and np.isfinite(arrays["barycentric"]).all()):
            raise FaceError(f"the saved correspondence of {a.name!r} onto {b.name!r} holds non-finite numbers")
        return cls.from_arrays(arrays, b)


def mesh_digest(actor: Actor) -> str:
    """SHA-256 (hex) of the actor's points and triangles: the same mesh, the same digest."""
    h = hashlib.sha256(np.ascontiguousarray(actor.points, dtype="<f8").tobytes())
    h.update(np.ascontiguousarray(actor.faces, dtype="<i8").tobytes())
    return h.hexdigest()


def same_mesh(a: Actor, b: Actor) -> bool:
    """Whether a and b share one mesh: the same vertex count and the same triangles."""
    return a.n_vertices == b.n_vertices and np.array_equal(a.faces, b.faces)


def surface_points(actor: Actor, triangles: np.ndarray, barycentric: np.ndarray, values=None) -> np.ndarray:
    """(N, 3) points (or ``values`` (V, C) per vertex) interpolated on the actor's triangles."""
    values = actor.points if values is None else np.asarray(values)
    corners = values[actor.faces[triangles]]                  # (N, 3, C)
    return np.einsum("nk,nkc->nc", barycentric, corners)


def correspond(a: Actor, b: Actor, landmarks=None, progress: Callable[[float], None] | None = None,
               cancel: Callable[[], bool] | None = None, follow: np.ndarray | None = None) -> Correspondence:
    """The dense correspondence of A onto B (see the module's docstring).

    landmarks : optional pair (points_a (K, 3), points_b (K, 3)) of corresponding surface points
        in each actor's own frame; by default the detected Face Mesh landmarks (see
        ``_landmark_pairs``), or the landmarks both actors name.
    follow : optional (V_A,) bool, A's skin vertices given no match on B: they follow the fitted
        skin around them smoothly, as inner parts do (the register job passes the template's
        pockets behind its face, ``coverage.face_pockets``), and are not covered.
    progress(fraction) is called as the fit advances; ``cancel()`` returning True stops it
    (raises ``Cancelled``); both are checked at least every 0.5 s.
    """
    for name, actor in (("a", a), ("b", b)):
        if not isinstance(actor, Actor):
            raise FaceError(f"{name} must be an Actor, got {type(actor).__name__}")
    if follow is not None:
        follow = np.asarray(follow, dtype=bool)
        if follow.shape != (a.n_vertices,):
            raise FaceError(f"follow must be a ({a.n_vertices},) mask of {a.name!r}'s vertices, got shape {follow.shape}")
    if same_mesh(a, b):
        fitted = b.points.copy()
        tri, bary = _vertex_barycentrics(b)
        return Correspondence(fitted, tri, bary, fitted.copy(), np.zeros(a.n_vertices), np.ones(a.n_vertices, bool),
                              identity=True)
    step = _Steps(progress, cancel)
    if landmarks is None:
        la, lb, untrusted = _landmark_pairs(a, b)
    else:
        la, lb = np.asarray(landmarks[0], float), np.asarray(landmarks[1], float)
        untrusted = np.zeros(a.n_vertices, dtype=bool)
    if la.shape != lb.shape or la.ndim != 2 or la.shape[1] != 3 or len(la) < 4:
        raise FaceError(f"the morph needs at least 4 landmark pairs on both faces, got {len(la)} "
                        f"(detect or place landmarks on {a.name!r} and {b.name!r})")
    step(0.02)
    scale, rotation, shift, kept = similarity(la, lb)
    start = a.points @ rotation.T * scale + shift               # A in B's frame
    la_moved = la @ rotation.T * scale + shift
    warped = _thin_plate_warp(start, la_moved[kept], lb[kept])
    step(0.05)
    skin_a = outer_skin(a, step.check)
    body = _body(a, skin_a)
    target = _target_surface(b, step.check)
    lm_rows = _landmark_rows(a, la[kept])
    if follow is not None:
        untrusted = untrusted | follow
    fitted, matched = _fit(a, start, warped, body, skin_a & ~untrusted, target, lm_rows, lb[kept], step,
                           skin_a & untrusted)
    fitted = _carry_parts(a, start, fitted, body)
    on_b, local, bary, distance = target.index.closest(fitted)
    covered = matched & (distance < _coverage_limit(b)) & ~_past_border(target, local, bary)
    tri = target.triangle_ids[local]
    inner = ~skin_a   # eyeballs, teeth, sockets: their counterpart is whatever part of B is nearest
    if inner.any():
        on_b[inner], tri[inner], bary[inner], distance[inner] = SurfaceIndex.build(b.points, b.faces).closest(
            fitted[inner])
    step(1.0)
    gaps = np.linalg.norm(lm_rows @ fitted - lb[kept], axis=1)
    return Correspondence(fitted, tri, bary, on_b, distance, covered, landmark_gaps=gaps)


class _Steps:
    def __init__(self, progress, cancel):
        self.progress, self.cancel = progress, cancel

    def __call__(self, fraction: float) -> None:
        self.check()
        if self.progress is not None:
            self.progress(float(fraction))

    def check(self) -> None:
        """Raise ``Cancelled`` if the cancel callback says so."""
        if self.cancel is not None and self.cancel():
            raise Cancelled("the correspondence was cancelled")


def similarity(source: np.ndarray, target: np.ndarray, rounds: int = 3) -> tuple[float, np.ndarray, np.ndarray,
                                                                                     np.ndarray]:
    """The similarity ``target ≈ scale · R · source + shift`` (Umeyama) over (K, 3) pairs,
    refitted ``rounds`` times without the pairs whose residual exceeds 3 median residuals.

    Returns (scale, R (3, 3), shift (3,), kept (K,) bool).
    """
    kept = np.ones(len(source), dtype=bool)
    for _ in range(rounds + 1):
        s, r, t = _umeyama(source[kept], target[kept])
        residual = np.linalg.norm(source @ r.T * s + t - target, axis=1)
        limit = 3.0 * np.median(residual[kept]) + 1e-12
        new = residual <= limit
        if new.sum() < 4 or np.array_equal(new, kept):
            break
        kept = new
    return s, r, t, kept


def _umeyama(src: np.ndarray, dst: np.ndarray):
    mu_s, mu_d = src.mean(axis=0), dst.mean(axis=0)
    xs, xd = src - mu_s, dst - mu_d
    u, sigma, vt = np.linalg.svd(xd.T @ xs / len(src))
    d = np.ones(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        d[-1] = -1.0
    rotation = u @ np.diag(d) @ vt
    var = (xs ** 2).sum() / len(src)
    scale = float((sigma * d).sum() / var) if var > 0 else 1.0
    return scale, rotation, mu_d - scale * rotation @ mu_s


def _thin_plate_warp(points: np.ndarray, source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(V, 3) points moved by the thin-plate spline that takes source (K, 3) to target (K, 3)."""
    from scipy.interpolate import (
        RBFInterpolator,  # scipy.interpolate costs 0.2 s to import; only morphs use it
    )

    size = float(np.ptp(target, axis=0).max())
    spline = RBFInterpolator(source, target - source, kernel="thin_plate_spline", smoothing=1e-3 * size)
    return points + spline(points)


@dataclass(frozen=True)
class _Target:
    index: SurfaceIndex
    triangle_ids: np.ndarray      # (F',) B's triangle numbers of the indexed skin triangles
    normals: np.ndarray           # (V_B, 3) B's vertex normals
    boundary: np.ndarray          # (V_B,) bool, vertices on B's open border
    vertex_ids: np.ndarray        # (S,) B's skin vertices
    vertex_tree: cKDTree          # of those vertices
    border_edges: np.ndarray      # (F', 3) bool, the edge opposite each corner is on B's open border


def _target_surface(b: Actor, check=None) -> _Target:
    skin = outer_skin(b, check)
    keep = skin[b.faces].all(axis=1)
    ids = np.flatnonzero(keep)
    if not len(ids):
        raise FaceError(f"actor {b.name!r} has no outer surface to fit onto")
    normals = vertex_normals(b.points, b.faces)
    vertex_ids = np.unique(b.faces[ids])
    return _Target(SurfaceIndex.build(b.points, b.faces[ids]), ids, normals, boundary_vertices(b), vertex_ids,
                   cKDTree(b.points[vertex_ids]), _border_edges(b)[ids])


def _border_edges(actor: Actor) -> np.ndarray:
    """(F, 3) bool: whether the edge opposite each triangle's corner k is used by this triangle only."""
    f = actor.faces
    e = np.sort(np.concatenate([f[:, [1, 2]], f[:, [2, 0]], f[:, [0, 1]]]), axis=1)   # opposite corners 0, 1, 2
    _, inverse, count = np.unique(e[:, 0] * actor.n_vertices + e[:, 1], return_inverse=True, return_counts=True)
    return (count[inverse] == 1).reshape(3, len(f)).T


def boundary_vertices(actor: Actor) -> np.ndarray:
    """(V,) bool, True on the mesh's open borders (edges used by one triangle only)."""
    return border_vertices(actor.faces, actor.n_vertices)


def _coverage_limit(b: Actor) -> float:
    """Matches farther than this (twice B's median edge) are not counted as covered."""
    return 2.0 * median_edge(b.points, b.faces)


def outer_skin(actor: Actor, check=None) -> np.ndarray:
    """(V,) bool: the outer surface that carries the face.

    The actor's "skin" region (or "face" with "head_and_neck") when it has one; else the
    vertices of its largest connected piece that some view from outside sees (so the mouth
    socket and eye sockets of a head with inner parts are not skin). ``check()`` is called between
    the views (it may raise to stop)."""
    regions = actor.regions
    if "skin" in regions:
        return regions["skin"].mask()
    if "face" in regions:
        mask = regions["face"].mask()
        if "head_and_neck" in regions:
            mask = mask | regions["head_and_neck"].mask()
        return mask
    labels = actor_components(actor)
    largest = labels == np.argmax(np.bincount(labels))
    return largest & ~_occluded(actor, largest, check=check)


def _occluded(actor: Actor, candidates: np.ndarray, size: int = 256, check=None) -> np.ndarray:
    """(V,) True for candidate vertices that no view sees: from each of 14 directions (the axes
    and the diagonals) a z-buffer of the mesh is drawn, and a vertex is seen when nothing lies
    in front of it there (a mouth socket, eye sockets, the inside of a part are never seen)."""
    points, faces = actor.points, actor.faces
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    radius = float(np.linalg.norm(points - centre, axis=1).max()) * 1.02
    tolerance = 0.01 * radius
    seen = np.zeros(actor.n_vertices, dtype=bool)
    idx = np.flatnonzero(candidates)
    axes = np.eye(3)
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) / np.sqrt(3)
    for towards in np.vstack([axes, -axes, corners]):   # 14 views, not vertices
        if check is not None:
            check()   # a view takes a fraction of a second: Cancel answers between them
        up = np.array([0.0, 1.0, 0.0]) if abs(towards[1]) < 0.9 else np.array([0.0, 0.0, 1.0])
        right = np.cross(up, towards)
        right /= np.linalg.norm(right)
        up = np.cross(towards, right)
        camera = Camera(np.stack([right, up, towards]), centre, radius, size)
        raster = rasterize(points, faces, camera, layers=False)
        uvz = camera.project(points[idx])
        col = np.clip(uvz[:, 0].astype(np.int64), 0, size - 1)
        row = np.clip(uvz[:, 1].astype(np.int64), 0, size - 1)
        front = raster.depth[row, col]
        seen[idx] |= ~np.isfinite(front) | (uvz[:, 2] >= front - tolerance)
    return candidates & ~seen


def _body(actor: Actor, skin: np.ndarray) -> np.ndarray:
    """(V,) bool: the connected pieces that hold skin (fitted together, inner parts included)."""
    labels = actor_components(actor)
    return np.isin(labels, np.unique(labels[skin]))


def _vertex_barycentrics(b: Actor) -> tuple[np.ndarray, np.ndarray]:
    """For each vertex of B, one triangle it is a corner of and its barycentric coordinates there."""
    tri = np.zeros(b.n_vertices, dtype=np.int64)
    corner = np.zeros(b.n_vertices, dtype=np.int64)
    for k in range(3):  # three corners, not vertices
        tri[b.faces[:, k]] = np.arange(len(b.faces))
        corner[b.faces[:, k]] = k
    bary = np.zeros((b.n_vertices, 3))
    bary[np.arange(b.n_vertices), corner] = 1.0
    return tri, bary


def _landmark_pairs(a: Actor, b: Actor) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Corresponding points on A and B ((K, 3) each) and A's (V,) vertices whose matches the fit
    must not trust.

    The detected Face Mesh landmarks where both faces have them on the face (468 points in one
    numbering); where one face has an eye or the mouth closed and the other open (a scan with
    closed eyes, a mouth at rest against a parted one), its contours are left out and A keeps
    its own shape around it: open lids or lips stay open, closed ones closed. The landmarks both actors name (the built-ins', or ones a
    designer placed or corrected) are pairs too, and the detected points near them give way;
    they are all there is when the detector does not read a face.
    """
    untrusted = np.zeros(a.n_vertices, dtype=bool)
    # the numbered contour points auto_rig records (right_upper_lid_3, ...) are the detector's,
    # which gives them again below; only single named landmarks are a designer's word
    shared = [k for k in a.landmarks if k in b.landmarks and not k.rsplit("_", 1)[-1].isdigit()]
    named = (a.points[[a.landmarks[k] for k in shared]].reshape(-1, 3),
             b.points[[b.landmarks[k] for k in shared]].reshape(-1, 3), untrusted)
    try:
        la, lb = detect_landmarks(a), detect_landmarks(b)
    except FaceError as exc:
        log.info("landmarks not detected (%s): using the named landmarks both faces have", exc)
        return named
    keep = la.on_face & lb.on_face
    if len(shared):   # named landmarks (a designer's, or corrected) win over detected ones near them
        near = cKDTree(named[0]).query(la.points, distance_upper_bound=NAMED_RADIUS * la.interocular())[0]
        keep &= ~np.isfinite(near)
    for feature, upper, lower, reach in OPENINGS:
        upper, lower = GROUPS[upper], GROUPS[lower]
        open_a, open_b = _opening(la, upper, lower), _opening(lb, upper, lower)
        if min(open_a, open_b) < CLOSED * max(open_a, open_b):
            keep[np.r_[upper, lower]] = False
            centre = la.points[np.r_[upper, lower]].mean(axis=0)
            width = np.linalg.norm(la.points[upper[0]] - la.points[upper[-1]])
            untrusted |= np.linalg.norm(a.points - centre, axis=1) < reach * width
            log.info("%s open on one face, closed on the other: %s's keeps its shape", feature, a.name)
    return np.vstack([la.points[keep], named[0]]), np.vstack([lb.points[keep], named[1]]), untrusted


def _opening(marks, upper: np.ndarray, lower: np.ndarray) -> float:
    """The gap between an opening's upper and lower contours (lids, inner lips), over its width."""
    gap = np.linalg.norm(marks.points[upper[1:-1]].mean(axis=0) - marks.points[lower[1:-1]].mean(axis=0))
    width = np.linalg.norm(marks.points[upper[0]] - marks.points[upper[-1]])
    return float(gap / max(width, 1e-12))


def _landmark_rows(a: Actor, points_a: np.ndarray) -> sparse.csr_matrix:
    """(K, V) rows that pick each landmark's point on A's surface (barycentric weights)."""
    index = SurfaceIndex.build(a.points, a.faces)
    _, tri, bary, _ = index.closest(points_a)
    cols = a.faces[tri].reshape(-1)
    rows = np.repeat(np.arange(len(points_a)), 3)
    return sparse.csr_matrix((bary.reshape(-1), (rows, cols)), shape=(len(points_a), a.n_vertices))


def _laplacian(actor: Actor, body: np.ndarray) -> sparse.csr_matrix:
    """(n, n) uniform graph Laplacian of the body's vertices (I - D^-1 A)."""
    adj = actor_adjacency(actor)[body][:, body].astype(np.float64)
    degree = np.asarray(adj.sum(axis=1)).ravel()
    inv = sparse.diags(1.0 / np.maximum(degree, 1.0))
    return (sparse.identity(adj.shape[0], format="csr") - inv @ adj).tocsr()


def _fit(a: Actor, start: np.ndarray, warped: np.ndarray, body: np.ndarray, skin: np.ndarray, target: _Target,
         landmark_rows: sparse.csr_matrix, landmark_targets: np.ndarray, step: _Steps,
         unmatched_skin: np.ndarray | None = None) -> np.ndarray:
    """(V, 3) the warped A with its body fitted onto B's skin (the rest as warped), and (V,) bool
    the vertices that end on B with a counterpart there; ``start`` is A rigidly in B's frame, the
    orientation no fitted triangle may turn against. ``unmatched_skin`` (V,) bool: A's outer skin
    given no match (lids open on A and closed on B, pockets the caller lets follow)."""
    idx = np.flatnonzero(body)
    n = len(idx)
    lap = _laplacian(a, body)
    ltl = (lap.T @ lap).tocsr()
    rows = landmark_rows[:, idx]
    rtr = (rows.T @ rows).tocsr()
    skin_ids = np.flatnonzero(skin[idx])
    x0 = warped[idx]   # the smoothness term keeps the warped shape's Laplacian coordinates
    x = x0.copy()
    size = float(np.ptp(target.index.points, axis=0).max())
    local_faces = np.full(a.n_vertices, -1)
    local_faces[idx] = np.arange(n)
    faces = local_faces[a.faces[body[a.faces].all(axis=1)]]
    total = sum(count for _, count in SCHEDULE)
    done = 0
    # a target much coarser than A (MediaPipe's 468-point mask) is matched on its triangles: the
    # tangent plane at its nearest vertex strays millimetres from its surface between vertices
    exact = median_edge(target.index.points, target.index.faces) > \
        COARSE * median_edge(start, a.faces[skin[a.faces].all(axis=1)])
    smooth_x0 = ltl @ x0
    for level, (stiffness, iterations) in enumerate(SCHEDULE):
        reject = size * (0.08 / (level + 1))   # matches farther than this are not trusted
        for _ in range(iterations):
            on_b = np.zeros_like(x)
            on_b[skin_ids], distance, normal_b, border = _matches(target, x[skin_ids], exact)
            normal_a = vertex_normals(x, faces)[skin_ids]
            ok = np.zeros(n, dtype=bool)
            ok[skin_ids] = (distance < reject) & ((normal_a * normal_b).sum(axis=1) > NORMAL_COMPATIBILITY) & ~border
            w = sparse.diags(ok.astype(np.float64))
            system = (stiffness ** 2) * ltl + w + (LANDMARK_WEIGHT ** 2) * rtr
            rhs = (stiffness ** 2) * smooth_x0 + ok[:, None] * on_b + (LANDMARK_WEIGHT ** 2) * (rows.T @ landmark_targets)
            step.check()
            x = conjugate_gradients(system.tocsr(), rhs, x)
            done += 1
            step(0.05 + 0.9 * done / total)
    # folds and torn edges come from matches B's surface cannot give A's detail (the wing of a nose
    # squeezed onto a narrower coarse one, lid rims over closed eyes, ear folds): the patches round
    # them let go of their matches and landmarks and are solved exactly, everything else held, so
    # that they take A's own shape carried by their surroundings (the thin-plate warp itself folds
    # a wide nose's wings onto a narrow nose's landmarks, so not the warped shape); a patch that still folds
    # grows by RELAX_GROW rings the next pass (conjugate gradients on the whole body barely move
    # such a patch: its error is the smoothest there is)
    ring = actor_adjacency(a)[body][:, body].astype(np.float64) + sparse.identity(n, format="csr")
    if unmatched_skin is not None and unmatched_skin[idx].any():
        # skin with no match (a closed-eyed scan's lids, the pockets behind A's face) and the inner
        # parts follow the fitted skin as rigidly as possible: laid along a surface that turns
        # (fran's smile, her closed lids) the Laplacian term's unrotated detail folded there (on
        # fran 98 of 155 folded triangles touched the pockets, 37 lay round the closed eyes)
        from ..topology import edges as mesh_edges
        from .arap import deform

        nodata = np.ones(n, dtype=bool)
        nodata[skin_ids] = False
        x = deform(start[idx], x, nodata, mesh_edges(faces), np.zeros((int(nodata.sum()), 3)),
                   np.zeros(int(nodata.sum())), 1.0, FOLLOW_STEPS, _factorize, SETTLE_SCALE)
    loose = np.zeros(n, dtype=bool)
    for relax_pass in range(RELAX_PASSES):
        bad = _bad_triangles(a.points[idx], start[idx], x, faces)
        if not bad.any():
            break
        grow = np.zeros(n)
        grow[faces[bad].reshape(-1)] = 1.0
        # the rings stop growing after RELAX_GROW_PASSES passes: grown on (to 21 rings round a
        # fold), the patches solved toward A's own shape floated off B (on fran 8,534 of ICT's
        # 14,062 body vertices let go, and her landmarks with them)
        for _ in range(RELAX_RINGS + RELAX_GROW * min(relax_pass, RELAX_GROW_PASSES)):   # rings, not vertices
            grow = ring @ grow
        if relax_pass and not (grow > 0)[~loose].any():
            break   # the same patches: solved again they come out the same
        loose |= grow > 0
        log.debug("relax pass %d: %d bad triangles, %d loose of %d", relax_pass, bad.sum(), loose.sum(), n)
        step.check()
        x = _solve_patch(lap, x, start[idx], loose)
        step(0.95)
    if loose.any():
        x = _settle(a, x, start[idx], loose, idx, faces, skin_ids, target, exact, reject, step)
    step.check()
    x, untangled = _untangle(a.points[idx], start[idx], x, faces, ring)
    loose |= untangled
    # a skin vertex that lies on B's surface at the end (within RELAX_COVER of A's median edge,
    # compatible normals, not past B's border) has its counterpart there: it counts as matched,
    # whether it was solved again (steps 5-7) or lost its match in the fit's last round (on a
    # coarse scan a vertex's closest point jumps between facets; on fran 170 such vertices)
    ok &= ~loose
    patch = np.flatnonzero(~ok & np.isin(np.arange(n), skin_ids))
    if len(patch):
        _, distance, normal_b, _ = _matches(target, x[patch], True)
        _, local, bary, _ = target.index.closest(x[patch])
        normal_a = vertex_normals(x, faces)[patch]
        near = distance < RELAX_COVER * median_edge(start, a.faces[skin[a.faces].all(axis=1)])
        ok[patch] = near & ((normal_a * normal_b).sum(axis=1) > NORMAL_COMPATIBILITY) & ~_past_border(
            target, local, bary)
    out = warped.copy()
    out[idx] = x
    matched = np.zeros(a.n_vertices, dtype=bool)
    matched[idx] = ok
    return out, matched


def _bad_triangles(home: np.ndarray, placed: np.ndarray, x: np.ndarray, faces: np.ndarray,
                   typical: float | None = None) -> np.ndarray:
    """(F,) bool: the triangles that turn over on the way from ``home`` (A's points) to ``x`` (the
    fit) at t = 0.25, 0.5, 0.75 or 1, against the same triangle on the way to ``placed`` (A
    rigidly in B's frame), or that have an edge longer than RELAX_STRETCH times its placed length
    (slivers' edges, under a tenth of the median, aside; ``typical``: that median, when ``faces``
    are a part of the mesh). All (n, 3) points, (F, 3) faces."""
    bad = np.zeros(len(faces), dtype=bool)
    tiny = 1e-10 * float(np.ptp(placed, axis=0).max()) ** 2   # A's own degenerate triangles have no side
    for t in (0.25, 0.5, 0.75, 1.0):   # four steps of the morph, not a loop over triangles
        moved, rigid = home + t * (x - home), home + t * (placed - home)
        reference = _triangle_normals(rigid, faces)
        live = np.linalg.norm(reference, axis=1) > tiny
        bad |= live & ((_triangle_normals(moved, faces) * reference).sum(axis=1) <= 0)
    rest = np.stack([np.linalg.norm(placed[faces[:, k]] - placed[faces[:, (k + 1) % 3]], axis=1) for k in range(3)], 1)
    now = np.stack([np.linalg.norm(x[faces[:, k]] - x[faces[:, (k + 1) % 3]], axis=1) for k in range(3)], 1)
    real = rest > 0.1 * (np.median(rest) if typical is None else typical)
    return bad | ((now > RELAX_STRETCH * rest) & real).any(axis=1)


def _settle(a: Actor, x: np.ndarray, rest: np.ndarray, loose: np.ndarray, idx: np.ndarray, faces: np.ndarray,
            skin_ids: np.ndarray, target: _Target, exact: bool, reject: float, step: _Steps) -> np.ndarray:
    """(n, 3) the fit ``x`` with its relaxed (``loose`` (n,)) patches pulled back onto B's skin as
    rigidly as possible (``arap.deform``, A's placed shape ``rest`` (n, 3) at rest, the rest of
    the body held), round by round, only as far as no triangle folds.

    Relaxed toward A's own shape, a nose's wing or a mouth's corner on a coarse mask stays
    millimetres off its surface. A Laplacian pull back folds it again (the detail cannot turn with
    the surface, and closest points on a coarse concave surface crowd together); the ARAP term
    turns and scales every one-ring as the surface asks. Each round matches the patches' skin
    again (compatible normals, within ``reject``, not on B's border) and solves; a loose piece
    (they are solved apart, their borders held) that folds a triangle at some t of the morph
    (``_bad_triangles``) keeps its previous place, and its matches SETTLE_RINGS rings round the
    fold are let go for the rounds after."""
    from scipy.sparse.csgraph import connected_components

    from ..topology import edges as mesh_edges
    from .arap import deform

    n = len(x)
    skin = np.zeros(n, dtype=bool)
    skin[skin_ids] = True
    patch = np.flatnonzero(loose)
    weight = np.where(skin[patch], SETTLE_WEIGHT, 0.0)
    adjacency = actor_adjacency(a)[idx][:, idx]
    ring = adjacency.astype(np.float64) + sparse.identity(n, format="csr")
    pieces = connected_components(adjacency[patch][:, patch], directed=False)[1]
    edges = mesh_edges(faces)
    home = a.points[idx]
    # only the triangles at the patches can change: they are the ones checked
    typical = float(np.median(np.linalg.norm(rest[faces] - rest[np.roll(faces, -1, axis=1)], axis=2)))
    faces = faces[loose[faces].any(axis=1)]
    folded_before = _bad_triangles(home, rest, x, faces, typical)   # what the relax left (none, mostly) may stay
    for _ in range(SETTLE_ROUNDS):   # rounds of matching, not a loop over vertices
        step.check()
        on_b, distance, normal_b, border = _matches(target, x[patch], exact)
        normal_a = vertex_normals(x, faces)[patch]
        good = (distance < reject) & ((normal_a * normal_b).sum(axis=1) > NORMAL_COMPATIBILITY) & ~border
        trial = deform(rest, x, loose, edges, on_b, weight * good, 1.0, SETTLE_STEPS, _factorize, SETTLE_SCALE)
        folded = _bad_triangles(home, rest, trial, faces, typical) & ~folded_before
        if folded.any():
            hit = np.zeros(n, dtype=bool)
            hit[faces[folded].reshape(-1)] = True
            back = np.isin(pieces, np.unique(pieces[hit[patch]]))
            trial[patch[back]] = x[patch[back]]
            near = hit.astype(np.float64)
            for _ in range(SETTLE_RINGS):   # rings, not vertices
                near = ring @ near
            weight[near[patch] > 0] = 0.0
        log.debug("settle: %d matched, %d folded", int((weight * good > 0).sum()), int(folded.sum()))
        x = trial
    return x


def _untangle(home: np.ndarray, rest: np.ndarray, x: np.ndarray, faces: np.ndarray,
              ring: sparse.csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """((n, 3) the fit ``x`` with what still folds (``_bad_triangles`` from ``home`` against
    ``rest``, (F, 3) ``faces``) repaired, (n,) bool the vertices moved).

    Each round the folded triangles and 1 + k rings round them (round k) are filled harmonically
    from their border (a membrane through it, which a crumple in a crease does not survive) and
    then relaxed toward A's shape as rigidly as possible (``arap.deform``, no data: the
    membrane's few rings are close to B). The round that leaves the fewest folds is kept.
    ``ring`` : (n, n) the adjacency plus the identity."""
    from ..topology import edges as mesh_edges
    from .arap import deform

    n = len(x)
    adjacency = (ring - sparse.identity(n, format="csr")).tocsr()
    lap = (sparse.diags(np.asarray(adjacency.sum(axis=1)).ravel()) - adjacency).tocsr()
    edges = mesh_edges(faces)
    moved = np.zeros(n, dtype=bool)
    best, best_moved, fewest = x, moved, None
    for k in range(UNTANGLE_ROUNDS + 1):   # rounds of repair, not a loop over vertices
        bad = _bad_triangles(home, rest, x, faces)
        if fewest is None or bad.sum() < fewest:
            best, best_moved, fewest = x, moved.copy(), int(bad.sum())
        if not bad.any() or k == UNTANGLE_ROUNDS:
            break
        grow = np.zeros(n)
        grow[faces[bad].reshape(-1)] = 1.0
        for _ in range(1 + k):   # rings, not vertices
            grow = ring @ grow
        region = grow > 0
        moved |= region
        ids, held = np.flatnonzero(region), np.flatnonzero(~region)
        x = x.copy()
        x[ids] = _factorize(lap[ids][:, ids])(-(lap[ids][:, held] @ x[held]))
        x = deform(rest, x, region, edges, np.zeros((len(ids), 3)), np.zeros(len(ids)), 1.0, UNTANGLE_STEPS,
                   _factorize, SETTLE_SCALE)
        log.debug("untangle round %d: %d folded, %d moved", k, bad.sum(), region.sum())
    return best, best_moved


def _solve_patch(lap: sparse.csr_matrix, x: np.ndarray, x0: np.ndarray, loose: np.ndarray) -> np.ndarray:
    """(n, 3) ``x`` with its ``loose`` (n,) vertices solved exactly for the Laplacian coordinates of
    ``x0``, every other vertex held: min |L x - L x0|^2 over the loose ones (a direct sparse solve;
    a tiny pull to where they are keeps a patch that is a whole piece determined)."""
    patch, rest = np.flatnonzero(loose), np.flatnonzero(~loose)
    lap = lap.tocsc()
    lp, lo = lap[:, patch], lap[:, rest]
    system = (lp.T @ lp + 1e-8 * sparse.identity(len(patch))).tocsc()
    rhs = lp.T @ (lap @ x0 - lo @ x[rest]) + 1e-8 * x[patch]
    out = x.copy()
    out[patch] = _factorize(system)(rhs)
    return out


def _matches(target: _Target, points: np.ndarray, exact: bool):
    """Matches on B's skin for (N, 3) points: (N, 3) the matched points, (N,) how far each is
    trusted to be (see below), (N, 3) B's unit normal there, (N,) bool on B's open border.

    exact: the closest points on B's triangles and their distance. Otherwise point-to-plane
    matches: the nearest skin vertex of B, projected on its tangent plane, and the distance from
    that vertex (as good as exact closest points on a target as fine as A, at a tenth of the cost)."""
    if exact:
        on_b, local, bary, distance = target.index.closest(points)
        normal = np.einsum("nk,nkc->nc", bary, target.normals[target.index.faces[local]])
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-12)
        return on_b, distance, normal, _on_border(target, on_b, local, bary)
    _, near = target.vertex_tree.query(points)
    near = target.vertex_ids[near]
    normal = target.normals[near]
    offset = points - target.index.points[near]
    on_b = points - (offset * normal).sum(axis=1, keepdims=True) * normal
    return on_b, np.linalg.norm(on_b - target.index.points[near], axis=1), normal, target.boundary[near]


def median_edge(points: np.ndarray, faces: np.ndarray) -> float:
    """The median length of the (F, 3) triangles' first edges on (V, 3) points (0 without any)."""
    if not len(faces):
        return 0.0
    return float(np.median(np.linalg.norm(points[faces[:, 0]] - points[faces[:, 1]], axis=1)))


def _triangle_normals(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(F, 3) unnormalised triangle normals (twice the area)."""
    return np.cross(points[faces[:, 1]] - points[faces[:, 0]], points[faces[:, 2]] - points[faces[:, 0]])


def _factorize(matrix: sparse.spmatrix) -> Callable[[np.ndarray], np.ndarray]:
    """The solver ``rhs (n, k) -> matrix⁻¹ rhs`` of an SPD (n, n) sparse matrix: SuperLU with a
    symmetric ordering and no pivoting (an SPD matrix needs none), which fills in a quarter
    less than the default column ordering and factors several times faster."""
    from scipy.sparse.linalg import splu

    lu = splu(sparse.csc_matrix(matrix), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
              options={"SymmetricMode": True})
    return lambda rhs: lu.solve(np.asarray(rhs, dtype=np.float64))


def conjugate_gradients(matrix: sparse.csr_matrix, rhs: np.ndarray, x: np.ndarray, rtol: float = 1e-5,
                        maxiter: int = 300) -> np.ndarray:
    """Solve ``matrix @ x = rhs`` for an SPD (n, n) matrix and (n, 3) right-hand sides at once,
    by Jacobi-preconditioned conjugate gradients from the guess ``x`` (n, 3): one sparse product
    serves every column, so the three coordinates cost little more than one. (Stopped at
    ``maxiter`` on the fit's stiffest bi-Laplacian systems, it leaves their smoothest error,
    millimetres: the fit was tuned so. Solved exactly there, by a factorisation per stiffness,
    the fit took a third of the time but folded more: ICT onto MediaPipe's mask covered 85 %
    instead of 92 %, and three of the batch's scans flipped over 0.1 % of their triangles.)
    Compiled (``_kernels.conjugate_gradients``): numpy's steps, in numpy's order, bit for bit,
    in half the time (the sparse product and three fused passes an iteration)."""
    from .. import _kernels   # numba: loaded with the first registration, not with facecore

    if rhs.ndim != 2 or rhs.shape[1] != 3 or x.shape != rhs.shape:
        raise FaceError(f"conjugate gradients solve (n, 3) systems; got rhs {rhs.shape} and x {x.shape}")
    diagonal = matrix.diagonal()
    limit = (rtol * np.linalg.norm(rhs, axis=0)) ** 2
    out = np.array(x, dtype=np.float64, order="C")
    _kernels.conjugate_gradients(matrix.indptr.astype(np.int64), matrix.indices.astype(np.int64),
                                 np.asarray(matrix.data, dtype=np.float64), 1.0 / np.where(diagonal > 0, diagonal, 1.0),
                                 np.ascontiguousarray(rhs, dtype=np.float64), out, limit, maxiter)
    return out


def _on_border(target: _Target, on_b: np.ndarray, triangles: np.ndarray, barycentric: np.ndarray) -> np.ndarray:
    """(N,) True where a closest point (on the indexed ``triangles``, at ``barycentric`` (N, 3))
    lies on B's open border (on a border edge, or near a border corner): B has no surface beyond
    it, so the match is not a counterpart."""
    on_edge = (target.border_edges[triangles] & (barycentric < 1e-9)).any(axis=1)
    corner_ids = target.index.faces[triangles]
    corners = target.index.points[corner_ids]
    border = target.boundary[corner_ids]
    if not border.any():
        return on_edge
    d = np.linalg.norm(corners - on_b[:, None, :], axis=2)
    d = np.where(border, d, np.inf).min(axis=1)
    edge = np.linalg.norm(corners[:, 0] - corners[:, 1], axis=1)
    return on_edge | (d < 0.3 * edge)


def _past_border(target: _Target, triangles: np.ndarray, barycentric: np.ndarray) -> np.ndarray:
    """(N,) True where closest points (on the indexed ``triangles``, at ``barycentric`` (N, 3))
    lie exactly on B's open border, on a border edge or at a border corner: where a point beyond
    the border lands (the rule the coverage measure, ``coverage.on_border``, applies). The fit's
    data term keeps a wider margin (``_on_border``)."""
    on_edge = (target.border_edges[triangles] & (barycentric < 1e-9)).any(axis=1)
    corner = (target.boundary[target.index.faces[triangles]] & (barycentric > 1 - 1e-9)).any(axis=1)
    return on_edge | corner


def _carry_parts(a: Actor, start: np.ndarray, fitted: np.ndarray, body: np.ndarray) -> np.ndarray:
    """The pieces that are not body (eyeballs, teeth, lashes) follow the body's displacement:
    closed pieces as rigid bodies (a similarity fitted to the followed points), open cards as
    they are carried unless that would fold them (then rigidly too)."""
    rest = np.flatnonzero(~body)
    if not len(rest):
        return fitted
    out = fitted.copy()
    body_idx = np.flatnonzero(body)
    tree = cKDTree(start[body_idx])
    d, near = tree.query(start[rest], k=8)
    w = 1.0 / np.maximum(d, 1e-9) ** 2
    w /= w.sum(axis=1, keepdims=True)
    shift = np.einsum("nk,nkc->nc", w, fitted[body_idx][near] - start[body_idx][near])
    followed = start[rest] + shift
    labels = actor_components(a)[rest]
    border = boundary_vertices(a)[rest]
    order = np.argsort(labels, kind="stable")
    starts = np.flatnonzero(np.r_[True, np.diff(labels[order]) != 0])
    for piece in np.split(order, starts[1:]):  # one pass per separate part (tens), not per vertex
        if border[piece].mean() > 0.05 and not _folds(a, rest[piece], start, followed[piece]):
            out[rest[piece]] = followed[piece]    # an open card (lashes) bends with the skin it sits on
            continue
        s, r, t = _umeyama(start[rest[piece]], followed[piece])
        out[rest[piece]] = start[rest[piece]] @ r.T * s + t
    return out


def _folds(a: Actor, piece: np.ndarray, start: np.ndarray, moved: np.ndarray) -> bool:
    """Whether moving the vertices ``piece`` (a separate part) to ``moved`` turns a triangle over."""
    local = np.full(a.n_vertices, -1)
    local[piece] = np.arange(len(piece))
    faces = local[a.faces[np.isin(a.faces, piece).all(axis=1)]]
    if not len(faces):
        return False
    return bool(((_triangle_normals(moved, faces) * _triangle_normals(start[piece], faces)).sum(axis=1) <= 0).any())
