"""The built-in actors: real people first (the ICT-FaceKit head, two people from its face space,
the Lee Perry-Smith scan), then the generator's stylised ada and bruno.

Everything is read from resources/ (``build_builtins`` writes it):

- ``actors/ict.hfp``: ICT's neutral head with its parts as regions, colours, rig and own
  expressions (no targets: the 57 expression shapes come from ``resources/ict/`` and are shared
  by every ICT actor, see ``facecore.ict``);
- ICT people (``ICT_PEOPLE``): the same head at fixed face-space weights, with their own skin
  and iris colours; their points are computed on loading;
- ``actors/lee.hfp``: the Lee Perry-Smith scan (CC BY 3.0, ``actors/LeePerrySmith_License.txt``);
- ``actors/ada.hfp``, ``actors/bruno.hfp``: ``generate_face(**PRESETS[name])``.
"""
from __future__ import annotations

import functools
import logging
from pathlib import Path

import numpy as np

from . import ict
from .actor import Actor, frozen
from .easing import smooth_between
from .errors import FaceError
from .files.project import Project, load_project, save_project
from .generator import generate_face
from .resources import resources_folder

log = logging.getLogger(__name__)

# what the built-ins owe (README and Help > About show it)
CREDITS_HTML = (
    "<p><b>ict</b>, <b>nora</b>, <b>omar</b>: the ICT-FaceKit face model, Copyright (c) 2020 USC Institute for "
    "Creative Technologies, MIT licence (resources/ict/LICENSE); Li, Bladin, Zhao et al., <i>Learning Formation of "
    "Physically-Based Face Attributes</i>, CVPR 2020.</p>"
    "<p><b>lee</b>: \"Infinite, 3D Head Scan\" by Lee Perry-Smith (Infinite-Realities, www.ir-ltd.net), licensed "
    "under a Creative Commons Attribution 3.0 Unported License; based on a work at www.triplegangers.com. "
    "Rescaled to millimetres, recentred and rigged here (resources/actors/LeePerrySmith_License.txt).</p>")

# conformation of each generated built-in actor; resources/actors/<name>.hfp is generate_face(**these)
PRESETS: dict[str, dict] = {
    "ada": dict(
        name="ada", vertices=8000, head_width=146.0, head_height=222.0, head_depth=188.0,
        jaw_width=0.85, chin_width=0.85, chin_prominence=0.9, cheekbones=1.25, cheek_fullness=1.1,
        brow_ridge=0.5, nose_length=47.0, nose_width=30.0, nose_projection=19.0, nose_bridge=0.8,
        eye_spacing=63.0, eye_size=1.08, eye_tilt=3.0, mouth_width=48.0, upper_lip=1.25, lower_lip=1.25,
        ear_size=0.9, neck_width=0.9, hair=1.0, jaw_max=21.0, eye_vertical_max=29.0, eye_horizontal_max=36.0,
        skin=(0.93, 0.76, 0.66), lips=(0.78, 0.30, 0.36), iris=(0.22, 0.48, 0.70),
        hair_color=(0.45, 0.26, 0.12), brow_color=(0.35, 0.20, 0.10),
    ),
    "bruno": dict(
        name="bruno", vertices=20000, head_width=158.0, head_height=238.0, head_depth=202.0,
        jaw_width=1.25, chin_width=1.2, chin_prominence=1.35, cheekbones=0.8, cheek_fullness=0.8,
        brow_ridge=1.7, nose_length=57.0, nose_width=38.0, nose_projection=25.0, nose_bridge=1.4,
        eye_spacing=66.0, eye_size=0.92, eye_tilt=0.5, mouth_width=54.0, upper_lip=0.8, lower_lip=0.95,
        ear_size=1.1, neck_width=1.15, hair=0.85, jaw_max=24.0, eye_vertical_max=34.0, eye_horizontal_max=40.0,
        skin=(0.72, 0.52, 0.40), lips=(0.58, 0.33, 0.30), iris=(0.36, 0.22, 0.10),
        hair_color=(0.10, 0.08, 0.07), brow_color=(0.10, 0.08, 0.07),
    ),
}

# ICT people: face-space weights {mode: weight in sigma} and colours (skin, lips, iris, brows)
ICT_PEOPLE: dict[str, dict] = {
    "ict": dict(weights={}),
    "nora": dict(weights={0: -1.8, 1: 1.4, 2: -1.0, 3: 1.1, 5: -0.9, 8: 1.0},
                 skin=(0.92, 0.75, 0.65), lips=(0.80, 0.45, 0.47), iris=(0.35, 0.50, 0.30), brows=(0.45, 0.30, 0.18)),
    "omar": dict(weights={0: 2.0, 1: -1.2, 2: 1.4, 4: 1.2, 6: -1.0, 7: 0.9},
                 skin=(0.62, 0.43, 0.32), lips=(0.60, 0.32, 0.30), iris=(0.25, 0.15, 0.08), brows=(0.10, 0.07, 0.05)),
}
SCANS = ("lee",)


def builtin_actors() -> list[str]:
    """Names of the built-in actors: the real people first."""
    return [*ICT_PEOPLE, *SCANS, *PRESETS]


def builtin_actor(name: str) -> Actor:
    """A built-in actor (see the module docstring)."""
    if name in ICT_PEOPLE:
        return _ict_person(name)
    if name not in PRESETS and name not in SCANS:
        raise FaceError(f"no built-in actor {name!r}; the built-in actors are {', '.join(builtin_actors())}")
    return _stored(name)


def _stored(name: str) -> Actor:
    path = resources_folder() / "actors" / f"{name}.hfp"
    if not path.exists():
        raise FaceError(f"built-in actor file {path} is missing: run 'python -m facecore build-builtins'")
    return load_project(path).actors[name]


@functools.lru_cache(maxsize=1)
def _ict_base() -> Actor:
    """The neutral ICT head with its targets (actors are immutable: safe to share)."""
    base = _stored("ict")
    return base.evolve(targets=ict.ict_targets())


@functools.lru_cache(maxsize=1)
def _ict_paint() -> dict:
    """The neutral's paint layers (``ict.paint_layers``), stored by ``build_builtins``."""
    path = ict.ict_folder() / "paint.npz"
    if path.exists():
        with np.load(path) as data:
            return {k: data[k] for k in data.files}
    return ict.paint_layers(_ict_base().points)


def _ict_person(name: str) -> Actor:
    base = _ict_base()
    person = ICT_PEOPLE[name]
    if not person["weights"]:
        return base
    modes = ict.identity_modes()
    weights = np.zeros(len(modes))
    for mode, w in person["weights"].items():
        weights[mode] = w
    points = frozen(ict.identity_points(base.points, weights))
    colors = frozen(ict.part_colors(layers=_ict_paint(), **{k: person[k] for k in ("skin", "lips", "iris", "brows")}))
    # the target arrays are shared, frozen and already checked: no copies
    return base.evolve(name=name, points=points, colors=colors)


# building resources/ -----------------------------------------------------------------------
def ict_mesh_and_paint(source: dict) -> tuple[np.ndarray, np.ndarray, dict]:
    """(points (V, 3) mm, faces (F, 3), paint layers): ICT's neutral mesh as the built-ins
    have it (eye shells tucked, mirrored exactly, lash cards facing forward) from
    ``ict.read_ict_source``'s dict, and its ``ict.paint_layers`` with the ambient occlusion,
    which every ICT person is painted with."""
    points = ict.symmetrised(ict.tucked_eye_shells(source["neutral"]))
    faces = ict.lashes_facing_forward(points, source["faces"])

    def shape(*names):
        offsets = np.zeros_like(points)
        for name in names:
            rows, deltas = source["expressions"][name]
            offsets[rows] += deltas
        return offsets

    # the mouth's inside is lit as the mouth at its widest shows it: jaw open, lips drawn off the
    # teeth (with the jaw alone the upper lip hides the upper teeth, which then went dark)
    wide = shape("jawOpen", "mouthUpperUp_L", "mouthUpperUp_R", "mouthLowerDown_L", "mouthLowerDown_R")
    return points, faces, ict.paint_layers(points, faces, wide, shape("eyeBlink_L", "eyeBlink_R"))


def build_ict_actor(source: dict) -> tuple[Actor, dict]:
    """The neutral ICT actor (no targets) from ``ict.read_ict_source``'s dict: parts as regions,
    colours and baked light (``ict.part_colors``, ``ict.part_shading``), landmarks (Multi-PIE
    ones where the rig wants them), the automatic rig, basic parameters measured on its shapes,
    and its own expressions on the targets; and its paint layers (``ict_mesh_and_paint``)."""
    from .animation.rig import auto_rig

    points, faces, layers = ict_mesh_and_paint(source)
    colors = ict.part_colors(layers=layers)
    lm = ict.landmark_vertex
    marks = {
        "nose_tip": lm(30), "chin": lm(8), "nasion": lm(27),
        "mouth_right": lm(48), "mouth_left": lm(54), "upper_lip": lm(62), "lower_lip": lm(66),
        "right_eye_outer": lm(36), "right_eye_inner": lm(39), "left_eye_inner": lm(42), "left_eye_outer": lm(45),
        # lid margins: Multi-PIE 37 / 41 and their mirror partners 44 / 46 (vertices of the margins)
        "right_upper_eyelid": lm(37), "right_lower_eyelid": lm(41),
        "left_upper_eyelid": lm(44), "left_lower_eyelid": lm(46),
        "right_brow_outer": lm(17), "right_brow_middle": lm(19), "right_brow_inner": lm(21),
        "left_brow_inner": lm(22), "left_brow_middle": lm(24), "left_brow_outer": lm(26),
    }
    for side in ("left", "right"):   # the pupil: the front-most vertex of the eyeball
        a, b = ict.PARTS[f"{side}_eyeball"]
        marks[f"{side}_pupil"] = int(a + np.argmax(points[a:b, 2]))
    regions = ict.part_regions()
    regions["lips"] = _region_from_weights(ict.lip_weights(points), "lips")
    actor = Actor(points, faces, colors, landmarks=marks, regions=regions, name="ict",
                  shading=ict.part_shading(layers))
    rigged = auto_rig(actor)
    rigged = rigged.replace(basic_parameters={**rigged.basic_parameters, **ict.ict_basic_parameters()},
                            expressions=ict.ict_expressions())
    return rigged, layers


def _region_from_weights(weights: np.ndarray, name: str):
    from .regions import Region

    return Region.from_weights(np.where(weights > 1e-3, weights, 0.0), {"method": "ict_lips", "name": name})


def build_lee_actor(glb_path: Path) -> Actor:
    """The Lee Perry-Smith scan in the project frame: millimetres (scaled so that the face
    measures 120 mm from nasion to menton, an adult's), x = 0 on the symmetry plane, y = 0 at
    eye level, its sealed mouth cut open with an inside (``_cut_lee_mouth``), rigged
    automatically."""
    from .animation.rig import auto_rig, face_scale
    from .files.meshes import load_actor
    from .landmarks import estimate_landmarks, key_levels
    from .regions import Region

    raw = load_actor(glb_path, name="lee")
    p = np.array(raw.points)
    p[:, 0] -= _mirror_offset(p)
    first = raw.with_points(p)
    scale = 120.0 / face_scale(first)
    p = p * scale
    scaled = raw.with_points(p)
    levels = key_levels(scaled)
    p[:, 1] -= levels["eye"]
    placed = raw.with_points(p)
    marks = estimate_landmarks(placed)
    # the detected outer lip contours (right to left corner), which the lip colour follows
    from .face.detect import detect_landmarks

    found = detect_landmarks(placed)
    for part in ("upper", "lower"):
        for k, index in enumerate(found.groups[f"outer_{part}_lip"]):
            marks[f"outer_{part}_lip_{k}"] = int(found.vertices[index])
    # the scan is symmetric: its nose tip is on the midline (the detector's is 3.6 mm off
    # it), the tip the most forward midline vertex near the detected one
    midline = np.flatnonzero(np.abs(p[:, 0]) < 1.0)
    tip = p[marks["nose_tip"]]
    near = midline[np.linalg.norm(p[midline, 1:] - tip[1:], axis=1) < 10.0]
    marks["nose_tip"] = int(near[np.argmax(p[near, 2])])
    marks.pop("mouth")
    # the mouth as the mesh has it (``facecore.scan_mouth``): open between the lips, each
    # rolling back into the mouth, a bag of its own behind them; the lip margins on the lips
    # the mesh puts them on, the bag painted as the mouth's inside, teeth added behind the lips
    inside, line = _lee_mouth(placed, found, marks)
    marks["upper_lip"], marks["lower_lip"] = line["upper_lip"], line["lower_lip"]
    # the detected rig landmarks are the scan's own (the rig detecting them again on the scan
    # with its teeth moved Lee's lid contours by a vertex or two)
    marks = {**found.rig_landmarks(placed), **marks}
    lee = auto_rig(inside.replace(landmarks=marks))
    # the teeth are rigid: the lower row (and the tongue) turns wholly with the jaw, the upper
    # row not at all
    jaw = lee.regions["jaw"].dense()
    jaw[lee.regions["upper_teeth"].indices] = 0.0
    jaw[lee.regions["lower_teeth"].indices] = jaw[lee.regions["tongue"].indices] = 1.0
    regions = {**lee.regions, "jaw": Region.from_weights(jaw, dict(lee.regions["jaw"].source))}
    colors = np.array(_scan_colors(lee))
    colors[line["painted"]] = line["colors"]
    return lee.replace(regions=regions, colors=colors)


SLIT_MM = 1.0   # the lips' inner walls nearer each other than this are shut at rest
INSIDE_MARGIN_MM = 1.5      # how far behind the skin in front of it the teeth lie, at least
LIP_WALL_DARK = 0.75        # how much darker than the lips their inner walls are, deep in the mouth
BAG_FADE_MM, BAG_BACK = 25.0, 0.12   # how fast a scan's mouth bag darkens behind the lips, and its darkest
TEETH_ARCH = (1.0, 16.0)   # the rows' half width (a share of the mouth's) and how far back their ends lie, mm
# the rows' biting edges above the lips' line: the upper row's just above it, behind the scan's
# lips (standing 0.1-0.3 mm apart at rest: at the generator's 2.5 mm below it, the front teeth
# showed through that slit as white specks between the shut lips)
TEETH_EDGES_MM = (-2.5, -3.5)
TEETH_SHADE, TEETH_FADE_MM = 0.3, 8.0   # the teeth's darkest behind the front ones, and how fast they get there
TONGUE_MM = (None, 5.0, 24.0)        # the tongue's half thickness and half length (its width the teeth's)


def _lee_mouth(placed: Actor, found, marks: dict) -> tuple[Actor, dict]:
    """(the scan with rows of teeth appended behind its lips and its mouth parts as regions
    (``mouth_socket`` the scan's own bag, ``upper_teeth``, ``lower_teeth``, ``teeth``), no paint
    yet (the rig's face detection then sees the scan as before); {"upper_lip", "lower_lip":
    the lips' margins on the midline, "painted": (N,) the vertices painted here, "colors":
    (N, 3) theirs}). ``found``: the detected landmarks on ``placed``; ``marks`` its landmarks.

    The teeth are the generator's (``mouth_inside``) on the lips' meeting line, pushed back
    until they lie ``INSIDE_MARGIN_MM`` behind the skin in front of them (the scan's lower lip
    recedes 6 mm behind the meeting line: at the generator's depth they showed through it).
    The bag goes from the socket's dark red behind the lips to near black in the throat; the
    lips' inner walls darken from the lips' colour the further they lie behind the skin in front."""
    from .animation.rig import face_scale
    from .generator.head import SOCKET_COLOR, TONGUE_COLOR, mouth_inside, tongue
    from .regions import Region
    from .scan_mouth import close_slit, front_depth, lip_margin_vertices, mouth_parts
    from scipy.sparse.csgraph import dijkstra

    from .topology import actor_components, actor_edge_graph

    p = np.asarray(placed.points)
    n = len(p)
    v = found.vertices
    s = face_scale(placed.replace(landmarks=marks))
    middle = 0.5 * (found.points[13] + found.points[14])
    graph = actor_edge_graph(placed)
    upper, lower = lip_margin_vertices(p, graph, int(v[0]), int(v[17]), middle, 0.05 * s)
    labels = actor_components(placed)
    tip, chin = p[marks["nose_tip"]], p[marks["chin"]]
    bag = mouth_parts(p, labels, int(labels[marks["nose_tip"]]),
                      np.array([-0.4 * s, chin[1] - 0.1 * s, -np.inf]), np.array([0.4 * s, tip[1], np.inf]),
                      float(p[upper, 2]))
    if not len(bag):
        raise FaceError("the scan has no mouth parts behind its lips")
    skin_faces = np.asarray(placed.faces)[(labels[np.asarray(placed.faces)] == labels[upper]).all(axis=1)]
    # the lips' inner walls: the skin inside the lip outline hidden behind other skin
    outline = np.r_[found.group("outer_upper_lip")[:, :2], found.group("outer_lower_lip")[::-1, :2]]
    lips = np.flatnonzero((labels == labels[upper]) & (polygon_distance(p[:, :2], outline) < 0.0))
    behind = front_depth(p, skin_faces, p[lips]) - p[lips, 2]
    walls = lips[behind > 0.3]
    # ... shut at rest where they stand a hair's breadth apart
    d_up, d_low = dijkstra(graph, indices=[int(v[0]), int(v[17])], limit=0.5 * s)
    p = close_slit(p, walls[d_up[walls] < d_low[walls]], walls[d_low[walls] < d_up[walls]], SLIT_MM)
    # (painted as they lie now)
    behind = front_depth(p, skin_faces, p[lips]) - p[lips, 2]
    walls = lips[behind > 0.3]
    dark = LIP_WALL_DARK * smooth_between(0.3, 0.05 * s, behind[behind > 0.3])
    wall_rgb = np.asarray(ict.LIP_COLOR) * (1.0 - dark[:, None])
    # the lips' meeting line, as the detector's inner lip contours have it (x increasing)
    inner = 0.5 * (found.group("inner_upper_lip") + found.group("inner_lower_lip"))
    line = inner[np.argsort(inner[:, 0])][:, :2]
    right, left = p[v[61]], p[v[291]]
    # the rows reach the mouth corners and curve back behind them (the generator's narrower
    # rows ended inside the opening, a white end seen from three-quarter)
    pieces = mouth_inside(0.5 * float(left[0] - right[0]), line, float(middle[1]), float(p[upper, 2]),
                          arch=TEETH_ARCH[0], arch_depth=TEETH_ARCH[1], edges=TEETH_EDGES_MM)
    points, faces, colors = [p], [np.asarray(placed.faces)], []
    regions, offset = {}, n
    for name in ("upper_teeth", "lower_teeth"):
        q, f, rgb = pieces[name]
        ahead = q[:, 2] - (front_depth(p, skin_faces, q) - INSIDE_MARGIN_MM)
        q = q - np.array([0.0, 0.0, max(float(ahead.max()), 0.0)])
        # the side teeth in the cheeks' shadow (lit as the front ones, the lower row's far end
        # showed through the opening in three-quarter view as a white hook)
        rgb = rgb * (TEETH_SHADE + (1 - TEETH_SHADE) * np.exp(-(q[:, 2].max() - q[:, 2]) / TEETH_FADE_MM))[:, None]
        regions[name] = np.arange(offset, offset + len(q))
        points.append(q)   # centred on x = 0, the scan's mirror plane
        faces.append(f + offset)
        colors.append(rgb)
        offset += len(q)
    regions["teeth"] = np.r_[regions["upper_teeth"], regions["lower_teeth"]]
    # the tongue, lying in the lower teeth's arch, its top a little below their biting edges
    low = points[-1]
    arch = 0.5 * np.ptp(low[:, 0])
    front = low[np.argmax(low[:, 2])]
    q, f = tongue(np.array([0.0, low[:, 1].max() - TONGUE_MM[1] - 1.0, front[2] - 2.0]),
                  (0.85 * arch, TONGUE_MM[1], TONGUE_MM[2]))
    regions["tongue"] = np.arange(offset, offset + len(q))
    deep = front[2] - q[:, 2]
    colors.append(np.asarray(TONGUE_COLOR) * (0.35 + 0.65 * np.exp(-deep / BAG_FADE_MM))[:, None])
    points.append(q)
    faces.append(f + offset)
    offset += len(q)
    regions["mouth_socket"] = bag
    # the bag: dark red just behind the lips, darker the deeper (it reaches 70 mm back, the
    # throat: over its whole depth, as the generator's shallow bag, it was black at the lips)
    deep = np.clip(p[upper, 2] - p[bag, 2], 0.0, None)
    bag_rgb = np.asarray(SOCKET_COLOR) * (BAG_BACK + (1 - BAG_BACK) * np.exp(-deep / BAG_FADE_MM))[:, None]
    total = offset
    inside = Actor(np.vstack(points), np.vstack(faces), name="lee",
                   regions={name: Region(idx, total, source={"method": "region", "name": name})
                            for name, idx in regions.items()})
    painted = np.r_[n + np.arange(total - n), bag, walls]
    return inside, {"upper_lip": upper, "lower_lip": lower, "painted": painted,
                    "colors": np.vstack([*colors, bag_rgb, wall_rgb])}


def _mirror_offset(points: np.ndarray, rounds: int = 8) -> float:
    """x of the plane x = c about which the points are most nearly mirror-symmetric (each round
    pairs every point with its nearest mirrored neighbour and moves c to their mean midpoint)."""
    from scipy.spatial import cKDTree

    c = 0.5 * (points[:, 0].min() + points[:, 0].max())
    tree = cKDTree(points)
    for _ in range(rounds):
        mirrored = points * (-1.0, 1.0, 1.0) + (2 * c, 0.0, 0.0)
        _, k = tree.query(mirrored)
        c = float(np.median(0.5 * (points[:, 0] + points[k, 0])))
    return c


OUTER_LIP_POINTS = 11   # points per detected outer lip contour (landmarks outer_{upper,lower}_lip_{0..10})
SCAN_SKIN = (0.85, 0.66, 0.55)


def lip_outline(actor: Actor) -> np.ndarray:
    """(2K, 2) x, y of the detected outer lip outline (the landmarks outer_upper_lip_{k},
    right to left corner, then outer_lower_lip_{k} back), a closed polygon seen from the front."""
    names = [f"outer_upper_lip_{k}" for k in range(OUTER_LIP_POINTS)] + \
            [f"outer_lower_lip_{k}" for k in reversed(range(OUTER_LIP_POINTS))]
    missing = [n for n in names if n not in actor.landmarks]
    if missing:
        raise FaceError(f"actor {actor.name!r} lacks the outer lip landmarks {', '.join(missing[:3])} ...")
    return actor.points[[actor.landmarks[n] for n in names], :2]


def polygon_distance(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """(V,) signed distance of the points (V, 2) from the closed polygon (K, 2): negative
    inside (crossing number), positive outside; the polygon's units."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    px, py = points[:, 0:1], points[:, 1:2]
    ab = b - a
    t = np.clip(((px - a[:, 0]) * ab[:, 0] + (py - a[:, 1]) * ab[:, 1]) / np.maximum((ab ** 2).sum(axis=1), 1e-12),
                0.0, 1.0)
    d = np.hypot(px - (a[:, 0] + t * ab[:, 0]), py - (a[:, 1] + t * ab[:, 1])).min(axis=1)
    crosses = (a[:, 1] > py) != (b[:, 1] > py)
    x_cross = a[:, 0] + (py - a[:, 1]) * ab[:, 0] / np.where(ab[:, 1] == 0, 1e-12, ab[:, 1])
    inside = (crosses & (px < x_cross)).sum(axis=1) % 2 == 1
    return np.where(inside, -d, d)


def _scan_colors(actor: Actor) -> np.ndarray:
    """(V, 3) skin with redder lips: inside the detected outer lip outline (``lip_outline``),
    on the front of the face, softened over 0.6 mm either side of the outline (the scan comes
    without its texture: the lip colour follows the lips' real outline, not a lens between the
    mouth corners)."""
    p, m = actor.points, actor.landmarks
    d = polygon_distance(p[:, :2], lip_outline(actor))
    front = p[:, 2] > p[m["upper_lip"], 2] - 15.0
    w = (1 - smooth_between(-0.6, 0.6, d)) * front
    w = w[:, None] * 0.8
    return np.asarray(SCAN_SKIN) * (1 - w) + np.asarray(ict.LIP_COLOR) * w


def repaint_ict_actor(stored: Actor, source: dict) -> tuple[Actor, dict]:
    """(the stored ICT actor with its colours and baked light painted again, its paint layers):
    its rig (landmarks, regions, basic parameters, expressions) kept as it is. ``stored`` must
    have the mesh ``ict_mesh_and_paint`` makes of ``source``."""
    points, faces, layers = ict_mesh_and_paint(source)
    if not (np.array_equal(stored.points, points) and np.array_equal(stored.faces, faces)):
        raise FaceError("the stored ICT actor's mesh is not the one its source makes: rebuild it whole")
    return stored.replace(colors=ict.part_colors(layers=layers), shading=ict.part_shading(layers)), layers


def build_builtins(folder: Path | None = None, ict_source: Path | None = None, lee_source: Path | None = None,
                   keep_ict_rig: bool = False) -> list[Path]:
    """Write every built-in actor into resources/actors/ (what ships in the repository):
    the generated ones always; ICT (and resources/ict/) and Lee when their source folders are
    given (ICT-FaceKit's folder, the Lee Perry-Smith GLB). ``keep_ict_rig``: the ict.hfp in
    ``folder`` is repainted (``repaint_ict_actor``), its rig kept, instead of rigged again."""
    folder = Path(folder) if folder else resources_folder() / "actors"
    folder.mkdir(parents=True, exist_ok=True)
    written = [save_project(Project([generate_face(**preset)]), folder / f"{name}.hfp")
               for name, preset in PRESETS.items()]
    if ict_source is not None:
        source = ict.read_ict_source(ict_source)
        written += ict.pack_ict(source, folder.parent / "ict")
        if keep_ict_rig:
            neutral, layers = repaint_ict_actor(load_project(folder / "ict.hfp").actors["ict"], source)
        else:
            neutral, layers = build_ict_actor(source)
        written.append(save_project(Project([neutral]), folder / "ict.hfp"))
        np.savez_compressed(folder.parent / "ict" / "paint.npz", **layers)
        written.append(folder.parent / "ict" / "paint.npz")
        _ict_base.cache_clear()
        _ict_paint.cache_clear()
    if lee_source is not None:
        lee_source = Path(lee_source)
        glb = lee_source if lee_source.suffix == ".glb" else lee_source / "LeePerrySmith.glb"
        written.append(save_project(Project([build_lee_actor(glb)]), folder / "lee.hfp"))
        licence = glb.parent / "LeePerrySmith_License.txt"
        if licence.exists():
            (folder / "LeePerrySmith_License.txt").write_text(licence.read_text())
            written.append(folder / "LeePerrySmith_License.txt")
    return written
