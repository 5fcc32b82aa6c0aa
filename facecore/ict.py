"""The ICT-FaceKit head (USC Institute for Creative Technologies, MIT licence): its parts,
colours, expression shapes and identity modes, packed into resources/ict/.

ICT's model is in centimetres, +Y up, looking +Z, the actor's left at +X (its ``_L`` shapes
move +X vertices). The project's frame is the same but in millimetres with y = 0 at the eye
centres' level and x = 0 on the sagittal plane (ICT's is already): a point is
``10 * (p_ict - (0, EYE_LEVEL_CM, 0))``.

What ships (``pack_ict`` writes it from the ICT-FaceKit folder):

- ``resources/ict/ict.npz`` (uncompressed): the 57 expression shapes, sparse and concatenated
  (``expression_names`` (T,), ``counts`` (T,) moved vertices per shape, ``indices`` (N,) int32,
  ``deltas`` (N, 3) float16 mm: 0.02 mm worst rounding, on offsets up to 42 mm);
- ``resources/ict/identity_modes.npy``: (M, V, 3) float16 mm, the first M = 60 of ICT's 100
  identity modes (99.2 % of the summed squared offsets; each of modes 61-100 moves a vertex
  by at most ~0.6 mm at 1 sigma), stored uncompressed so that it is memory-mapped instead
  of inflated (16 MB of float16 inflate in 0.45 s; mapped, a face is a 60-term sum);
- ``resources/ict/LICENSE``: ICT's MIT notice.

The neutral head itself (points, faces, colours, parts as regions, rig) is
``resources/actors/ict.hfp``; its targets are attached on loading (``ict_targets``).
"""
from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np

from .errors import FaceError
from .regions import Region
from .resources import resources_folder
from .targets import SparseTargets

EYE_LEVEL_CM = 3.6158    # ICT's eyeball centres (sphere fit of the eyeball parts) are at this y
MM_PER_CM = 10.0
N_MODES_SHIPPED = 60
FIT_NOISE_MM = 2.0

# name -> [start, stop) vertex range, from ICT-FaceKit's README (same commit as the data)
PARTS = {
    "face": (0, 9409), "head_and_neck": (9409, 11248), "mouth_socket": (11248, 13294),
    "left_eye_socket": (13294, 13678), "right_eye_socket": (13678, 14062),
    "gums_and_tongue": (14062, 17039), "teeth": (17039, 21451),
    "left_eyeball": (21451, 23021), "right_eyeball": (23021, 24591),
    "left_lacrimal_fluid": (24591, 24795), "right_lacrimal_fluid": (24795, 24999),
    "left_eye_blend": (24999, 25023), "right_eye_blend": (25023, 25047),
    "left_eye_occlusion": (25047, 25199), "right_eye_occlusion": (25199, 25351),
    "left_eyelashes": (25351, 26035), "right_eyelashes": (26035, 26719),
    # the eyeballs' own parts (ICT's "Eyeball details")
    "left_sclera": (21451, 22221), "left_iris": (22221, 23021),
    "right_sclera": (23021, 23791), "right_iris": (23791, 24591),
}
N_VERTICES = 26719

# the vertex of each of ICT's 68 Multi-PIE landmarks (vertex_indices.json, idx_to_landmark_verts)
_MULTI_PIE = (1225, 1888, 1052, 367, 1719, 1722, 2199, 1447, 966, 3661, 4390, 3927, 3924, 2608, 3272, 4088, 3443,
              268, 493, 1914, 2044, 1401, 3615, 4240, 4114, 2734, 2509, 978, 4527, 4942, 4857, 1140, 2075, 1147,
              4269, 3360, 1507, 1542, 1537, 1528, 1518, 1511, 3742, 3751, 3756, 3721, 3725, 3732, 5708, 5695,
              2081, 0, 4275, 6200, 6213, 6346, 6461, 5518, 5957, 5841, 5702, 5711, 5533, 6216, 6207, 6470, 5517,
              5966)

# base colours of the parts (linear-ish RGB in [0, 1]); lips, pupils and irises are painted over
PART_COLORS = {
    "face": (0.86, 0.67, 0.56), "head_and_neck": (0.84, 0.65, 0.54),
    "mouth_socket": (0.55, 0.25, 0.25), "left_eye_socket": (0.62, 0.38, 0.36), "right_eye_socket": (0.62, 0.38, 0.36),
    "gums_and_tongue": (0.86, 0.47, 0.50), "teeth": (0.94, 0.91, 0.84),
    "left_sclera": (0.95, 0.94, 0.92), "right_sclera": (0.95, 0.94, 0.92),
    "left_iris": (0.30, 0.45, 0.55), "right_iris": (0.30, 0.45, 0.55),
    "left_lacrimal_fluid": (0.90, 0.62, 0.60), "right_lacrimal_fluid": (0.90, 0.62, 0.60),
    "left_eye_blend": (0.80, 0.60, 0.55), "right_eye_blend": (0.80, 0.60, 0.55),
    "left_eye_occlusion": (0.80, 0.60, 0.55), "right_eye_occlusion": (0.80, 0.60, 0.55),
    "left_eyelashes": (0.16, 0.11, 0.09), "right_eyelashes": (0.16, 0.11, 0.09),
}
LIP_COLOR = (0.72, 0.36, 0.38)
BROW_COLOR = (0.30, 0.21, 0.15)
PUPIL_COLOR = (0.04, 0.04, 0.05)
PUPIL_RADIUS_MM = 1.9
IRIS_RADIUS_MM = 5.9


def to_project_frame(points_cm: np.ndarray) -> np.ndarray:
    """(V, 3) ICT centimetres -> (V, 3) project millimetres (eye level y = 0)."""
    return (np.asarray(points_cm, dtype=np.float64) - (0.0, EYE_LEVEL_CM, 0.0)) * MM_PER_CM


def part_regions() -> dict:
    """{part name: hard Region} over ICT's 26,719 vertices, from the documented ranges."""
    return {name: Region(np.arange(a, b), N_VERTICES, source={"method": "ict_part", "name": name})
            for name, (a, b) in PARTS.items()}


def landmark_vertex(k: int) -> int:
    """ICT's vertex for Multi-PIE landmark k (0..67)."""
    return _MULTI_PIE[k]


# colours -----------------------------------------------------------------------------------
def _smooth(edge0, edge1, x):
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _polygon_distance(points_2d: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """(K,) signed distance of 2D points to a closed polygon (negative inside)."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    ab = b - a
    ap = points_2d[:, None, :] - a[None]
    t = np.clip((ap * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0, 1)
    d = np.linalg.norm(ap - t[..., None] * ab, axis=2).min(axis=1)
    # even-odd rule: a ray towards +x crosses the boundary an odd number of times from inside
    x, y = points_2d[:, 0:1], points_2d[:, 1:2]
    ya, yb = a[None, :, 1], b[None, :, 1]
    straddles = (ya > y) != (yb > y)
    x_cross = a[None, :, 0] + (y - ya) / np.where(yb == ya, 1e-12, yb - ya) * (b[None, :, 0] - a[None, :, 0])
    inside = (straddles & (x < x_cross)).sum(axis=1) % 2 == 1
    return np.where(inside, -d, d)


def brow_weights(points: np.ndarray) -> np.ndarray:
    """(V,) eyebrow paint 0..0.7 (ICT's head has no hair): along the Multi-PIE brow landmarks
    (17-21, 22-26), about 7 mm tall at the inner end thinning to 3 mm at the tail, faded at both ends."""
    a, b = PARTS["face"]
    p = points[a:b]
    w = np.zeros(len(points))
    for ks in (range(17, 22), range(22, 27)):
        line = points[[_MULTI_PIE[k] for k in ks]]
        order = np.argsort(np.abs(line[:, 0]))          # inner end first
        line = line[order]
        xs = np.abs(line[:, 0])
        side = np.sign(line[:, 0].mean())
        x = np.abs(p[:, 0])
        on_side = np.sign(p[:, 0]) == side
        t = np.clip((x - xs[0]) / (xs[-1] - xs[0]), -0.3, 1.3)
        centre_y = np.interp(x, xs, line[:, 1]) - 0.5
        half = 4.0 - 2.2 * np.clip(t, 0, 1)
        across = 1 - _smooth(0.6 * half, half, np.abs(p[:, 1] - centre_y))
        along = _smooth(-0.15, 0.05, t) * (1 - _smooth(0.95, 1.15, t))
        front = p[:, 2] > line[:, 2].min() - 12.0
        w[a:b] = np.maximum(w[a:b], 0.7 * across * along * front * on_side)
    return w


def lip_weights(points: np.ndarray) -> np.ndarray:
    """(V,) how much each vertex is lip (vermilion), 0..1: the face vertices inside the outer
    lip contour of the Multi-PIE landmarks 48-59, seen from the front, softened over 1 mm;
    the inner side of the lips (inside the inner contour, behind the margin) counts too."""
    a, b = PARTS["face"]
    p = points[a:b]
    contour = points[list(_MULTI_PIE[48:60]), :2]
    # the landmarks sit on the vermilion border; grow the polygon a little so the border itself is red
    centre = contour.mean(axis=0)
    contour = centre + (contour - centre) * 1.04
    d = _polygon_distance(p[:, :2], contour)
    front = p[:, 2] > points[_MULTI_PIE[48], 2] - 12.0
    w = np.zeros(len(points))
    w[a:b] = (1.0 - _smooth(-0.8, 0.6, d)) * front
    return w


MOUTH_PARTS = ("mouth_socket", "gums_and_tongue", "teeth")
OPEN_MOUTH_SEEN = 0.25   # ambient occlusion of the best-lit mouth inside, jaw open (its 99th percentile ~0.27)


def occlusion_layer(points: np.ndarray, faces: np.ndarray, jaw_open: np.ndarray | None = None,
                    blink: np.ndarray | None = None, directions: int = 64) -> np.ndarray:
    """(V,) ambient occlusion (``facecore.occlusion``, 1: open sky) to darken ICT's colours by.

    The lash cards block no sky (``lash_faces``). Skin and eyes take the largest of the neutral's, the open mouth's and the shut eyes' (a
    vertex seen in any of them is not in a hole: the inner lips show when the mouth opens, the
    lid's crease when the eye shuts); the mouth's inside (socket, gums and tongue, teeth),
    hidden behind closed lips, takes the open mouth's (``jaw_open``: the mouth at its widest), scaled so that its best-lit part (the
    front teeth) is 1, and fading with depth behind the front teeth (over 45 mm: the light of
    a head lit from the front falls off into the mouth), so the back of the mouth goes nearly
    black and the molars grey while the front teeth stay white.
    points (V, 3) mm, faces (F, 3); jaw_open, blink (V, 3) mm: offsets that open the mouth
    (ICT's jawOpen, mouthUpperUp and mouthLowerDown at 1) and shut the eyes (eyeBlink_L + _R)."""
    from .occlusion import ambient_occlusion

    # the lash cards are hair, which lets the light through: as occluders, the lids' skin under
    # them went dark (0.3 of its sky, against 0.7 without), and over a shut eye that skin,
    # showing between the lashes laid on it, was a mottled patch
    occluders = ~lash_faces(faces)
    out = ambient_occlusion(points, faces, directions=directions, occluders=occluders)
    if blink is not None:
        out = np.maximum(out, ambient_occlusion(points + blink, faces, directions=directions, occluders=occluders))
    if jaw_open is None:
        return out
    opened = ambient_occlusion(points + jaw_open, faces, directions=directions, occluders=occluders)
    out = np.maximum(out, opened)
    a, b = PARTS["teeth"]
    front = points[a:b, 2].max()
    for name in MOUTH_PARTS:
        a, b = PARTS[name]
        depth = _smooth(front - 45.0, front - 3.0, points[a:b, 2])
        out[a:b] = np.clip(opened[a:b] / OPEN_MOUTH_SEEN, 0.0, 1.0) * depth
    return teeth_in_shadow(out, points, faces)


def lash_faces(faces: np.ndarray) -> np.ndarray:
    """(F,) bool: ICT's lash cards' faces (all corners in an ``*_eyelashes`` part), faces (F, 3)."""
    faces = np.asarray(faces)
    out = np.zeros(len(faces), dtype=bool)
    for side in ("left", "right"):
        a, b = PARTS[f"{side}_eyelashes"]
        out |= ((faces >= a) & (faces < b)).all(axis=1)
    return out


TEETH_SMOOTHING = 6     # passes of neighbour averaging over the teeth's occlusion
TEETH_BEHIND = 0.4      # the share of it left on teeth 8 mm or more behind the front teeth


def teeth_in_shadow(occlusion: np.ndarray, points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(V,) the occlusion with the teeth behind the front ones in the cheeks' shadow: there their
    own (lit cusps beside unlit hollows, a jagged white heap from three-quarter view) gives
    way to its neighbour average, dimmed (``TEETH_SMOOTHING``, ``TEETH_BEHIND``), from 1.5 to
    8 mm behind the front teeth. points (V, 3) mm, faces (F, 3)."""
    out = np.array(occlusion, dtype=np.float64)
    a, b = PARTS["teeth"]
    z = points[a:b, 2]
    own = _smooth(z.max() - 8.0, z.max() - 1.5, z)
    out[a:b] = own * out[a:b] + (1 - own) * TEETH_BEHIND * _averaged(out, faces, a, b, TEETH_SMOOTHING)
    return out


def _averaged(values: np.ndarray, faces: np.ndarray, a: int, b: int, passes: int) -> np.ndarray:
    """(b - a,) ``values`` (V,) of vertices a..b-1 averaged with their neighbours among them
    ``passes`` times (over the triangles (F, 3) with all corners in the range)."""
    from scipy.sparse import coo_matrix, identity

    f = faces[((faces >= a) & (faces < b)).all(axis=1)] - a
    n = b - a
    rows, cols = np.r_[f[:, 0], f[:, 1], f[:, 2]], np.r_[f[:, 1], f[:, 2], f[:, 0]]
    adjacency = coo_matrix((np.ones(2 * len(rows)), (np.r_[rows, cols], np.r_[cols, rows])), shape=(n, n)).tocsr()
    adjacency.data[:] = 1.0
    step = adjacency + identity(n, format="csr")
    step = step.multiply(1.0 / np.asarray(step.sum(axis=1))).tocsr()
    out = values[a:b].astype(np.float64)
    for _ in range(passes):
        out = step @ out
    return out


def paint_layers(points: np.ndarray, faces: np.ndarray | None = None, jaw_open: np.ndarray | None = None,
                 blink: np.ndarray | None = None) -> dict:
    """Where each paint goes on ICT's mesh (points (V, 3) in the project frame): lip and brow
    weights (V,), per eye the iris mask, limbal ring and pupil weights over the eyeball's
    vertices, per lash the fade towards its tip and the skin vertex it fades into; with the
    faces (F, 3) (and jawOpen's, eyeBlink's offsets (V, 3)), the ambient occlusion
    ``occlusion_layer``.
    The same vertices are lips, iris, ... on every face of the space, so the neutral's layers
    serve all."""
    from scipy.spatial import cKDTree

    layers = {"lips": lip_weights(points), "brows": brow_weights(points)}
    if faces is not None:
        layers["occlusion"] = occlusion_layer(points, faces, jaw_open, blink).astype(np.float16)
    for side in ("left", "right"):
        a, b = PARTS[f"{side}_eyeball"]
        ball = points[a:b]
        sa, sb = PARTS[f"{side}_sclera"]
        centre = _sphere_centre(points[sa:sb])    # the sclera is round; the cornea bulges
        ia, ib = PARTS[f"{side}_iris"]
        front = points[ia:ib].mean(axis=0)
        axis = (front - centre) / np.linalg.norm(front - centre)
        rel = ball - centre
        radial = np.linalg.norm(rel - (rel @ axis)[:, None] * axis, axis=1)
        layers[f"{side}_iris"] = (rel @ axis > 0) & (radial < IRIS_RADIUS_MM)
        layers[f"{side}_ring"] = _smooth(IRIS_RADIUS_MM - 1.2, IRIS_RADIUS_MM, radial)
        layers[f"{side}_pupil"] = 1 - _smooth(PUPIL_RADIUS_MM - 0.3, PUPIL_RADIUS_MM + 0.3, radial)
    a, b = PARTS["face"]
    skin = cKDTree(points[a:b])
    for side in ("left", "right"):
        la, lb = PARTS[f"{side}_eyelashes"]
        d, nearest = skin.query(points[la:lb])
        lower = points[la:lb, 1] < points[la:lb, 1].mean()
        # how far each lash vertex fades into the skin: the lower lashes are sparse (their
        # card, 5 mm of solid colour over the lower lid, read as a bruise under the eye), the
        # upper ones dark at their roots, half skin by their tips (a solid card read as a thick
        # band of eyeliner). Fading them further (nearly skin 2 mm out: shut, they lay over the
        # lower lid as a brown strip) moved ICT's detected lid, lip and jaw landmarks (48 of
        # 468 by over 0.5 mm), which rig ICT and register it onto scans
        layers[f"{side}_lash_fade"] = np.where(lower, 0.55 + 0.4 * _smooth(0.2, 2.0, d), 0.5 * _smooth(0.3, 3.0, d))
        layers[f"{side}_lash_skin"] = a + nearest
    return layers


def part_colors(points: np.ndarray | None = None, skin=None, lips=None, iris=None, brows=None,
                layers: dict | None = None) -> np.ndarray:
    """(V, 3) believable vertex colours of ICT's parts (points (V, 3) in the project frame, or
    their ``paint_layers``); ``skin``, ``lips``, ``iris``, ``brows``: RGB in [0, 1] instead of
    the defaults. The paint alone, unlit: the baked light is ``part_shading``."""
    layers = paint_layers(points) if layers is None else layers
    base = dict(PART_COLORS)
    if skin is not None:
        skin = np.asarray(skin, dtype=float)
        base["face"], base["head_and_neck"] = tuple(skin), tuple(skin * 0.98)
    if iris is not None:
        base["left_iris"] = base["right_iris"] = tuple(iris)
    colors = np.empty((N_VERTICES, 3))
    for name, (a, b) in PARTS.items():
        if name in base:    # the eyeballs are painted by their sclera and iris parts
            colors[a:b] = base[name]
    lip = layers["lips"][:, None]
    colors = colors * (1 - lip) + np.asarray(LIP_COLOR if lips is None else lips) * lip
    for side in ("left", "right"):
        a, b = PARTS[f"{side}_eyeball"]
        # iris: a darker limbal ring outside, lighter towards the pupil; the pupil dark
        iris_rgb = np.asarray(base[f"{side}_iris"]) * (1.15 - 0.55 * layers[f"{side}_ring"][:, None])
        pupil = layers[f"{side}_pupil"][:, None]
        iris_rgb = iris_rgb * (1 - pupil) + np.asarray(PUPIL_COLOR) * pupil
        colors[a:b] = np.where(layers[f"{side}_iris"][:, None], iris_rgb, PART_COLORS[f"{side}_sclera"])
    # lashes: dark at the roots, fading into the skin towards the tips (vertex colours cannot be
    # ICT's alpha-textured cards; a solid dark card reads as a thick band of eyeliner)
    for side in ("left", "right"):
        la, lb = PARTS[f"{side}_eyelashes"]
        fade = layers[f"{side}_lash_fade"][:, None]
        colors[la:lb] = np.asarray(PART_COLORS[f"{side}_eyelashes"]) * (1 - fade) + colors[layers[f"{side}_lash_skin"]] * fade
    brow = layers["brows"][:, None]
    colors = colors * (1 - brow) + np.asarray(BROW_COLOR if brows is None else brows) * brow
    return np.clip(colors, 0.0, 1.0)


def part_shading(layers: dict) -> np.ndarray | None:
    """(V,) the light baked on ICT's parts (``Actor.shading``) from their ``paint_layers``: the
    ambient occlusion's ``occlusion_shade``; None without an occlusion layer. Kept apart from
    ``part_colors``: the face detection that rigs ICT and registers it onto scans reads the
    colours, and darker nostrils and mouth corners would move its landmarks."""
    if "occlusion" not in layers:
        return None
    return occlusion_shade(layers["occlusion"])


# how dark each part goes where it sees no sky: (floor, exponent) in floor + (1 - floor) ao^exponent.
# A real mouth's inside is dark red going to near black at the back; nostrils and the ears'
# folds dark; teeth greyer towards the molars; the eyes a little darker in their corners
OCCLUSION_SHADE = {"face": (0.3, 1.0), "head_and_neck": (0.3, 1.0), "mouth_socket": (0.05, 1.0),
                   "gums_and_tongue": (0.08, 1.2), "teeth": (0.12, 1.0), "left_eyeball": (0.7, 1.0),
                   "right_eyeball": (0.7, 1.0)}


def occlusion_shade(occlusion: np.ndarray) -> np.ndarray:
    """(V,) factor on the colours from the (V,) ambient occlusion (``OCCLUSION_SHADE``; 1 on the
    parts it names not). Skin counts as open from 0.9 on (a cheek or the brow's slope sees
    nearly all of its sky), the eyeballs from 0.7 (the lids hide the rest of their sky)."""
    ao = np.asarray(occlusion, dtype=np.float64)
    out = np.ones(len(ao))
    for name, (floor, power) in OCCLUSION_SHADE.items():
        a, b = PARTS[name]
        full = 0.7 if name.endswith("eyeball") else (0.9 if name in ("face", "head_and_neck") else 1.0)
        out[a:b] = floor + (1 - floor) * np.clip(ao[a:b] / full, 0.0, 1.0) ** power
    return out


def tucked_eye_shells(points: np.ndarray) -> np.ndarray:
    """(V, 3) the points with ICT's eye occlusion and eye blend shells moved just behind the
    eyeball's surface. ICT renders them as transparent shadows over the eye; with opaque vertex
    colours they would hide the eye, so each shell vertex goes to 0.92 of the eyeball's radius
    in its direction from the eyeball's centre (they keep their vertices, regions and offsets)."""
    from scipy.spatial import cKDTree

    out = np.array(points, dtype=np.float64, copy=True)
    for side in ("left", "right"):
        a, b = PARTS[f"{side}_eyeball"]
        ball = points[a:b]
        centre = _sphere_centre(ball)
        r_ball = np.linalg.norm(ball - centre, axis=1)
        tree = cKDTree((ball - centre) / r_ball[:, None])
        for part in (f"{side}_eye_occlusion", f"{side}_eye_blend"):
            sa, sb = PARTS[part]
            rel = points[sa:sb] - centre
            r = np.linalg.norm(rel, axis=1)
            _, k = tree.query(rel / r[:, None])
            out[sa:sb] = centre + rel * (0.92 * r_ball[k] / r)[:, None]
    return out


def lashes_facing_forward(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(F, 3) the faces with ICT's upper lash cards wound to face down and forward. ICT's upper
    lash cards face up, so a camera at eye level sees their backs (which the renderer draws
    dark, as the inside of the mouth). A card (a connected strip of lash triangles) turns
    whole, when it lies above the lashes' mean height and faces up on the whole (area-weighted):
    turning its triangles one by one left a few of each strip facing the other way, and the
    vertex normals where the two met pointed backwards (black specks on the lashes' tips).

    points (V, 3) in the project frame (+Y up)."""
    from scipy import sparse
    from scipy.sparse import csgraph

    faces = np.array(faces, copy=True)
    tri = points[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    for side in ("left", "right"):
        a, b = PARTS[f"{side}_eyelashes"]
        lash = np.flatnonzero((faces >= a).all(axis=1) & (faces < b).all(axis=1))
        if not len(lash):
            continue
        # triangles sharing a vertex are one card: components of (face-vertex)(vertex-face)
        incidence = sparse.csr_matrix((np.ones(3 * len(lash)), (np.repeat(np.arange(len(lash)), 3),
                                                                faces[lash].ravel() - a)), shape=(len(lash), b - a))
        _, card = csgraph.connected_components(incidence @ incidence.T, directed=False)
        up = np.bincount(card, weights=normal[lash, 1]) > 0
        high = np.bincount(card, weights=tri[lash, :, 1].mean(axis=1)) / np.bincount(card) > points[a:b, 1].mean()
        flip = lash[(up & high)[card]]
        faces[flip] = faces[flip][:, ::-1]
    return faces


def _sphere_centre(points: np.ndarray) -> np.ndarray:
    a = np.c_[2 * points, np.ones(len(points))]
    return np.linalg.lstsq(a, (points ** 2).sum(axis=1), rcond=None)[0][:3]


# the shipped data --------------------------------------------------------------------------
def ict_folder() -> Path:
    """The folder of ICT's shipped resources (targets, vertex ranges)."""
    return resources_folder() / "ict"


@functools.lru_cache(maxsize=1)
def ict_targets() -> SparseTargets:
    """{ICT expression name: (V, 3) float64 read-only offsets in mm}, sparse, shared by every
    ICT actor (expression offsets are the same on every identity, as in ICT's ``deform_mesh``)."""
    path = ict_folder() / "ict.npz"
    if not path.exists():
        raise FaceError(f"ICT data {path} is missing: run 'python -m facecore build-builtins --ict FOLDER'")
    with np.load(path) as data:
        names = [str(n) for n in data["expression_names"]]

    def load() -> dict:   # on first use (see SparseTargets)
        with np.load(path) as data:
            counts, indices = data["counts"], data["indices"]
            deltas = data["deltas"].astype(np.float32)   # float16 on disk; float32 to apply
        ends = np.cumsum(counts)
        return {name: (indices[end - count:end], deltas[end - count:end])
                for name, count, end in zip(names, counts, ends)}

    return SparseTargets(N_VERTICES, load, names)


@functools.lru_cache(maxsize=1)
def identity_modes() -> np.ndarray:
    """(M, V, 3) float16 mm: ICT's identity modes, memory-mapped (a face is
    neutral + sum_i w_i * mode_i with w_i ~ N(0, 1))."""
    path = ict_folder() / "identity_modes.npy"
    if not path.exists():
        raise FaceError(f"ICT data {path} is missing: run 'python -m facecore build-builtins --ict FOLDER'")
    return np.load(path, mmap_mode="r")


@functools.lru_cache(maxsize=1)
def _mode_matrix() -> np.ndarray:
    """(M, 3V) float32 of the shipped identity modes (converted once from float16)."""
    modes = identity_modes()
    return np.ascontiguousarray(modes.reshape(len(modes), -1), dtype=np.float32)


def identity_points(neutral: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """(V, 3) mm: ``neutral`` (V, 3) + sum_i weights_i * mode_i, weights (M,) in standard
    deviations."""
    w = np.asarray(weights, dtype=np.float64)
    used = np.flatnonzero(w)
    if len(used) <= 8:   # a few modes (the named people, one slider): read only those
        offset = np.tensordot(w[used], identity_modes()[used].astype(np.float64), axes=1)
    else:
        offset = (w.astype(np.float32) @ _mode_matrix()).reshape(-1, 3)
    return np.asarray(neutral, dtype=np.float64) + offset


def identity_fit(neutral: np.ndarray, points: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
    """(M,) least-squares weights of ``points`` (V, 3) over the modes, around ``neutral``; over the
    vertices ``rows`` (K,) only when given."""
    offset = np.asarray(points, dtype=np.float64) - neutral
    if rows is None:
        # the projection in float32, the modes' own precision: cast to float64 the (M, 3V) modes
        # took 0.08 s a fit (the editor fits on every edit of an ICT face); the weights move by
        # about 1e-5 sigma
        projection = _mode_matrix() @ offset.reshape(-1).astype(np.float32)
        return np.linalg.solve(_gram(), projection.astype(np.float64))
    # a part of the face, matched by a registration: ridge, as a N(0, 1) prior on the weights
    # against FIT_NOISE_MM of matching noise (plain least squares reaches 20 sigma on Lee)
    a = identity_modes()[:, rows].astype(np.float64).reshape(len(identity_modes()), -1)
    gram = a @ a.T + FIT_NOISE_MM ** 2 * np.eye(len(a))
    return np.linalg.solve(gram, a @ offset[rows].reshape(-1))


@functools.lru_cache(maxsize=1)
def _gram() -> np.ndarray:
    a = _mode_matrix().astype(np.float64)
    return a @ a.T


# packing from ICT-FaceKit ------------------------------------------------------------------
def read_ict_source(folder) -> dict:
    """Read ICT-FaceKit's files (``ict_facekit_shapes.npz``, ``generic_neutral_mesh.obj``,
    ``LICENSE``): neutral (V, 3) mm, faces (F, 3), expressions {name: (indices, deltas mm)},
    identity (100, V, 3) float16 mm, licence text."""
    from .files.obj_ply import read_obj

    folder = Path(folder)
    need = [folder / n for n in ("ict_facekit_shapes.npz", "generic_neutral_mesh.obj", "LICENSE")]
    missing = [p.name for p in need if not p.exists()]
    if missing:
        raise FaceError(f"{folder} is not an ICT-FaceKit folder: {', '.join(missing)} missing")
    data = np.load(need[0])
    _, _, faces = read_obj(need[1].read_bytes())
    neutral = to_project_frame(data["neutral"])
    expressions = {str(n): (data[f"expr/{n}/indices"].astype(np.int32),
                            data[f"expr/{n}/deltas"].astype(np.float64) * MM_PER_CM)
                   for n in data["expression_names"]}
    identity = (data["identity_deltas"].astype(np.float32) * MM_PER_CM).astype(np.float16)
    return {"neutral": neutral, "faces": faces, "expressions": expressions, "identity": identity,
            "licence": need[2].read_text()}


def pack_ict(source: dict, folder: Path | None = None, n_modes: int = N_MODES_SHIPPED) -> list[Path]:
    """Write resources/ict/ (see the module docstring) from ``read_ict_source``'s dict."""
    folder = Path(folder) if folder else ict_folder()
    folder.mkdir(parents=True, exist_ok=True)
    shapes = source["expressions"]
    # stored, not deflated: inflating costs more than reading the 6 MB (see load times in the tests)
    np.savez(folder / "ict.npz", expression_names=np.array(list(shapes)),
                        counts=np.array([len(i) for i, _ in shapes.values()], dtype=np.int32),
                        indices=np.concatenate([i for i, _ in shapes.values()]).astype(np.int32),
                        deltas=np.concatenate([d for _, d in shapes.values()]).astype(np.float16))
    np.save(folder / "identity_modes.npy", np.ascontiguousarray(source["identity"][:n_modes]))
    (folder / "LICENSE").write_text(source["licence"])
    (folder / "README.md").write_text(
        "ICT-FaceKit data (https://github.com/ICT-VGL/ICT-FaceKit, commit da5f95a), MIT licence: see LICENSE.\n"
        "Converted to millimetres, eye level at y = 0; expression offsets as float16, the first "
        f"{n_modes} of the 100 identity modes as float16 (see facecore/ict.py).\n"
        "Please cite Li, Bladin, Zhao et al., \"Learning Formation of Physically-Based Face Attributes\", CVPR 2020.\n")
    ict_targets.cache_clear()
    identity_modes.cache_clear()
    _mode_matrix.cache_clear()
    _gram.cache_clear()
    return [folder / "ict.npz", folder / "identity_modes.npy", folder / "LICENSE"]


def symmetrised(points: np.ndarray) -> np.ndarray:
    """(V, 3) the mesh made mirror-symmetric: each vertex averaged with the mirror image of its
    nearest mirrored neighbour, when that pairing is one-to-one (ICT's neutral is symmetric to
    0.3 mm; after this ``fc.symmetry_map``, which also weighs the edge neighbours, finds the
    exact mirror image for all but 86 vertices of the lips and eye shells, within 0.3 mm)."""
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=np.float64)
    _, partner = cKDTree(points).query(points * (-1.0, 1.0, 1.0))
    if not np.array_equal(partner[partner], np.arange(len(points))):
        return points
    return 0.5 * (points + points[partner] * (-1.0, 1.0, 1.0))


def load_vertex_indices(folder) -> dict:
    """{part: [first, last]} ICT's vertex ranges per part, from ``folder``/vertex_indices.json."""
    return json.loads((Path(folder) / "vertex_indices.json").read_text())


# animation ---------------------------------------------------------------------------------
def ict_basic_parameters() -> dict:
    """ICT's basic parameters: the maxima at which its shapes reach weight 1 (``arkit.REFERENCE``),
    so that a procedure at 1 is the artist's shape at 1."""
    from .animation.arkit import REFERENCE

    return dict(REFERENCE)


def _both(stem: str, value: float) -> dict:
    return {f"{stem}_L": value, f"{stem}_R": value}


# the ICT actors' own phonemes and emotions, on ICT's shapes (the Preston Blair mouths and the
# default library's emotions, as an artist would dial them on these shapes)
EXPRESSIONS = {
    "AI": {"jawOpen": 0.5, **_both("mouthStretch", 0.2), **_both("mouthUpperUp", 0.15), **_both("mouthLowerDown", 0.25)},
    "E": {"jawOpen": 0.2, **_both("mouthStretch", 0.45), **_both("mouthSmile", 0.2), **_both("mouthUpperUp", 0.25),
          **_both("mouthLowerDown", 0.3)},
    "O": {"jawOpen": 0.3, "mouthFunnel": 0.9, "mouthPucker": 0.5},
    "U": {"jawOpen": 0.1, "mouthPucker": 0.9, "mouthFunnel": 0.4},
    "etc": {"jawOpen": 0.2, **_both("mouthStretch", 0.25), **_both("mouthUpperUp", 0.1), **_both("mouthLowerDown", 0.2)},
    "FV": {"jawOpen": 0.08, "mouthRollLower": 0.6, **_both("mouthUpperUp", 0.3), "mouthShrugUpper": 0.2},
    "L": {"jawOpen": 0.35, **_both("mouthStretch", 0.1), **_both("mouthUpperUp", 0.15)},
    "MBP": {**_both("mouthPress", 0.6), "mouthRollUpper": 0.15, "mouthRollLower": 0.15},
    "WQ": {"jawOpen": 0.08, "mouthPucker": 1.0, "mouthFunnel": 0.2},
    "smile": {**_both("mouthSmile", 0.85), **_both("cheekSquint", 0.4), **_both("eyeSquint", 0.2),
              **_both("mouthDimple", 0.2)},
    "laugh": {"jawOpen": 0.45, **_both("mouthSmile", 1.0), **_both("cheekSquint", 0.7), **_both("eyeSquint", 0.5),
              **_both("mouthUpperUp", 0.3), **_both("mouthLowerDown", 0.3), "HEAD_NOD": -0.15},
    "cry": {"jawOpen": 0.15, **_both("mouthFrown", 0.9), **_both("mouthStretch", 0.4), **_both("browInnerUp", 0.9),
            **_both("eyeSquint", 0.5), **_both("mouthLowerDown", 0.3), "mouthShrugLower": 0.4, "HEAD_NOD": 0.2},
    "surprise": {"jawOpen": 0.5, **_both("eyeWide", 1.0), **_both("browInnerUp", 0.9), **_both("browOuterUp", 0.9),
                 "mouthFunnel": 0.2, "HEAD_NOD": -0.1},
    "anger": {**_both("browDown", 1.0), **_both("eyeSquint", 0.5), **_both("mouthPress", 0.6), **_both("noseSneer", 0.4),
              **_both("mouthFrown", 0.3), "HEAD_NOD": 0.15},
    "fear": {"jawOpen": 0.25, **_both("mouthStretch", 0.8), **_both("eyeWide", 0.9), **_both("browInnerUp", 1.0),
             **_both("browOuterUp", 0.4), **_both("mouthFrown", 0.2), "HEAD_NOD": -0.1},
    "disgust": {"noseSneer_L": 0.9, "noseSneer_R": 0.6, "mouthUpperUp_L": 0.7, "mouthUpperUp_R": 0.4,
                **_both("browDown", 0.5), **_both("eyeSquint", 0.4), "mouthShrugLower": 0.4, **_both("mouthFrown", 0.3),
                "HEAD_TURN": -0.1},
    "sadness": {**_both("mouthFrown", 0.8), **_both("browInnerUp", 0.8), **_both("eyeBlink", 0.25),
                "mouthShrugLower": 0.3, "MOVE_LEFT_EYE_VERTICAL": -0.35, "MOVE_RIGHT_EYE_VERTICAL": -0.35, "HEAD_NOD": 0.3},
    "loving": {**_both("mouthSmile", 0.45), **_both("eyeBlink", 0.3), **_both("browInnerUp", 0.3), "HEAD_ROLL": 0.3,
               "HEAD_NOD": 0.1},
    "blink": {**_both("eyeBlink", 1.0)},
}


def ict_expressions() -> dict:
    """{name: {parameter: value}} the ICT actors' own expressions (copies)."""
    return {name: dict(values) for name, values in EXPRESSIONS.items()}
