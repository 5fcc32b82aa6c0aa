"""Shown colours that follow the pose: the mouth's inside lit through the lips' opening, the
lashes fading into the lid as the eye shuts, a scan's stretched mouth line dark as an opening.

``Actor.shading`` is one baked light per vertex whatever the pose, and ``Actor.colors`` is the
paint that face detection reads. Three things a face shows depend on the pose instead:

- **The light in the mouth.** A mouth's inside is lit through the lips' opening. At rest ICT's
  lips stand 0.8 mm apart, and the front teeth seen through that slit are the ones that show
  white when the mouth opens, so a baked light drew a white line between closed lips. Here the
  mouth's inside (socket, gums and tongue, teeth) is dimmed by the lips' opening measured in
  each frame: the gap between pairs of inner-lip vertices across the mouth, each inside vertex
  lit by the openings near it (a 0.8 mm slit lets almost no light in).
- **The lashes over a shut eye.** Lash cards are hair: seen edge on (the eye open) a dense dark
  line, laid flat over the lower lid (the eye shut) mostly the skin through them. ICT's lashes
  fade into the skin towards their tips only so far (further, in the paint, moved ICT's detected
  landmarks); as the lids meet they fade further, into the lower lid's skin seen under them,
  and their normals turn to that skin's (``PoseColors.normals``), so they are lit as it is.
- **A scan's mouth line.** A scan with no cut between its lips: an open mouth stretches
  the skin along its shut line into a pink membrane. Where that skin stretches it is the
  mouth's opening, and goes the dark of a mouth's inside by how far it stretched. (Made for
  Lee when his mouth was taken for sealed; his mesh is open between the lips with a bag of
  its own, his ``mouth_socket``, and a mouth with an inside has no membrane.)

``pose_colors(actor)`` gives the layer (or None when the actor has none of these parts); the
renderer and the viewport ask it each frame for the rows it recolours and the lash normals;
``shown_colors_at`` is the whole picture's colours at a pose. Vectorised: a few (C,) gaps, a
(K, C) product and the areas of a few hundred triangles.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .actor import Actor, derived
from .easing import smooth_between

MOUTH_INSIDE = ("mouth_socket", "gums_and_tongue", "teeth")
LIP_COLUMNS = 15          # inner-lip vertex pairs across the mouth
COLUMN_SPREAD_MM = 6.0    # how far along the mouth an opening lights the inside (Gaussian sigma)
SHUT_LIGHT = 0.1          # the share of its light the mouth's inside keeps behind shut lips
OPEN_GAP_MM = (0.6, 5.0)  # the lips' opening (over its rest) from which light gets in, and fully
UNDER_LASHES_MM = 1.0     # how far under the shut lashes' lower edge the skin they fade into is
MEMBRANE_BAND_MM = 2.5    # how far from the line between a scan's closed lips its membrane lies
MEMBRANE_STRETCH = (2.0, 4.0)   # its area over its rest from which it starts to go dark, and is
MOUTH_DARK = (0.20, 0.06, 0.06)  # the inside of a mouth
TEETH_SHADOW = (1.0, 0.78, 0.66)  # the light on teeth deep in a mouth: bounced off its red walls
TEETH_LIT = 0.7            # the brightness (mean of R, G, B) from which teeth take the light as it is
BETWEEN_TEETH_MM = (1.0, 3.0)   # gum this near a second tooth is in the gap between two: dark
BETWEEN_TEETH_SHADE = 0.3  # the light the gum keeps deep in that gap
SHUT_LIDS = (0.15, 0.6)   # lid gap (share of its rest): lashes fully faded below, as painted above


def _lash_fade_shut(distance: np.ndarray) -> np.ndarray:
    """(K,) how far a lash vertex fades into the skin with the eye shut, by its distance (mm)
    from the skin: dark at the roots (the line where the lids meet), skin by 1.5 mm out."""
    return 0.95 * smooth_between(0.15, 1.5, distance)


@dataclass(frozen=True, eq=False)
class PoseColors:
    """The rows a pose recolours and how.

    rows : (K,) int, the vertices recoloured (the mouth's inside, then the lashes);
    mouth : (M,) int positions in ``rows`` of the mouth's inside; upper, lower : (C,) int
    inner-lip vertex pairs; rest_gap : (C,) mm; spread : (M, C) float, each inside vertex's
    weights over the pairs (rows sum to 1); teeth : (T,) int positions in ``rows`` of the
    teeth (``_teeth_in_shadow``); gum_shade : (M,) float, the light each inside vertex keeps
    in the gaps between teeth (1 but on the gum between two teeth);
    lashes : (L,) int positions in ``rows`` of the lash vertices; lash_side : (L,) int, which
    lid pair (index into lid_upper/lid_lower/lid_rest) each follows; lash_skin : (L,) int, the
    skin vertex each fades into (the lower lid's, seen just under the shut lashes);
    lash_fade : (L,) float, how far each has faded into that skin with the eye shut (its
    painted fade at least); lash_dark : (L, 3) the lashes' own colour, at their roots;
    lash_card : (L,) int, the card (connected strip of lash triangles) of each;
    lid_upper, lid_lower : (E,) int lid margin vertices, lid_rest : (E,) mm their gaps at rest;
    membrane : (B,) int positions in ``rows`` of the skin between closed lips of a mouth with no
    inside (a scan's); membrane_faces : (G, 3) int its triangles; membrane_incidence : (B, G)
    sparse, a third of each triangle's area to each of its corners; membrane_rest : (B,) mm^2
    the area so gathered at rest.
    """

    rows: np.ndarray
    mouth: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    rest_gap: np.ndarray
    spread: np.ndarray
    teeth: np.ndarray
    gum_shade: np.ndarray
    lashes: np.ndarray
    lash_side: np.ndarray
    lash_skin: np.ndarray
    lash_fade: np.ndarray
    lash_dark: np.ndarray
    lash_card: np.ndarray
    lid_upper: np.ndarray
    lid_lower: np.ndarray
    lid_rest: np.ndarray
    membrane: np.ndarray
    membrane_faces: np.ndarray
    membrane_incidence: object
    membrane_rest: np.ndarray

    def openings(self, points: np.ndarray) -> np.ndarray:
        """(C + E,) mm: the lips' gaps and the lids' gaps at ``points`` (V, 3): what the colours
        depend on (callers skip a frame whose openings did not change)."""
        p = np.asarray(points)
        return np.concatenate([np.linalg.norm(p[self.upper] - p[self.lower], axis=1),
                               np.linalg.norm(p[self.lid_upper] - p[self.lid_lower], axis=1),
                               self._stretch(p)[:1] if len(self.membrane) else np.zeros(0)])

    def _stretch(self, p: np.ndarray) -> np.ndarray:
        """(B,) the membrane's vertices' areas over their rest areas (its mean first)."""
        t = p[self.membrane_faces]
        area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
        ratio = (self.membrane_incidence @ area) / self.membrane_rest
        return np.concatenate([[ratio.mean()], ratio])

    def colors(self, points: np.ndarray, shown: np.ndarray, openings: np.ndarray | None = None) -> np.ndarray:
        """(K, 3) the colours of ``rows`` at ``points`` (V, 3), from the actor's colours as shown
        at rest ``shown`` (V, 3) in [0, 1] (``Actor.shown_colors``, or a morph's)."""
        gaps = self.openings(points) if openings is None else np.asarray(openings)
        shown = np.asarray(shown)
        out = np.empty((len(self.rows), 3))
        if len(self.mouth):
            lit = smooth_between(*OPEN_GAP_MM, gaps[:len(self.upper)] - self.rest_gap)
            light = SHUT_LIGHT + (1.0 - SHUT_LIGHT) * (self.spread @ lit)
            out[self.mouth] = shown[self.rows[self.mouth]] * (light * self.gum_shade)[:, None]
            out[self.teeth] = _teeth_in_shadow(out[self.teeth])
        if len(self.lashes):
            lids = gaps[len(self.upper):] / self.lid_rest
            shut = 1.0 - smooth_between(*SHUT_LIDS, lids)
            shut = shut[self.lash_side][:, None]
            faded = self.lash_dark * (1.0 - self.lash_fade[:, None]) + shown[self.lash_skin] * self.lash_fade[:, None]
            out[self.lashes] = shown[self.rows[self.lashes]] * (1.0 - shut) + faded * shut
        if len(self.membrane):
            # the skin between a scan's closed lips, stretched as its mouth opens, is where the
            # mouth's inside shows: dark as the inside of a mouth, by how far it stretched
            dark = smooth_between(*MEMBRANE_STRETCH, self._stretch(np.asarray(points))[1:])[:, None]
            out[self.membrane] = shown[self.rows[self.membrane]] * (1.0 - dark) + np.asarray(MOUTH_DARK) * dark
        return out

    def normals(self, normals: np.ndarray, openings: np.ndarray) -> None:
        """Turn the normals (V, 3) of the lash vertices, in place, towards their skin's as
        far as they have faded into it (``openings`` from ``openings``): laid over a shut eye
        the faded cards are lit as the lid under them, not as cards facing another way."""
        if not len(self.lashes):
            return
        lids = np.asarray(openings)[len(self.upper):] / self.lid_rest
        shut = 1.0 - smooth_between(*SHUT_LIDS, lids)
        if not (shut > 0).any():
            return   # open eyes: the cards' own normals
        share = (self.lash_fade * shut[self.lash_side])[:, None]
        rows = self.rows[self.lashes]
        own, skin = normals[rows], normals[self.lash_skin]
        # a card seen from behind is lit with its normal reversed: the skin's normal turned to
        # the card's side, so that seen from either side it is lit as the skin
        # (a card at a time: vertex by vertex, those lying across the skin's normal flipped sides
        # at random, and the normals between them went through zero: black specks)
        facing = np.bincount(self.lash_card, weights=(own * skin).sum(axis=1))
        side = np.where(facing < 0, -1.0, 1.0)[self.lash_card][:, None]
        turned = own * (1.0 - share) + side * skin * share
        normals[rows] = turned / np.maximum(np.linalg.norm(turned, axis=1, keepdims=True), 1e-12)


def _teeth_in_shadow(colors: np.ndarray) -> np.ndarray:
    """(T, 3) the teeth's colours (T, 3) as a mouth's inside lights them: the less light a tooth
    gets, the more of it is bounced off the mouth's red walls (``TEETH_SHADOW``). Dimmed alone,
    off-white went to a cold grey: ICT's side teeth, deep in the mouth, read from
    three-quarter view as a grey heap among the red of the mouth, not as its teeth."""
    lit = np.clip(colors.mean(axis=1, keepdims=True) / TEETH_LIT, 0.0, 1.0)
    return colors * (np.asarray(TEETH_SHADOW) * (1.0 - lit) + lit)


def _between_teeth(points: np.ndarray, teeth: np.ndarray, tooth: np.ndarray, gums: np.ndarray) -> np.ndarray:
    """(G,) the light each of the gum vertices ``gums`` (G,) keeps in the gaps between the teeth:
    ``BETWEEN_TEETH_SHADE`` on gum as near a second tooth as ``BETWEEN_TEETH_MM[0]``, 1 from
    ``BETWEEN_TEETH_MM[1]`` on (points (V, 3) mm; teeth (T,) vertices, tooth (T,) which tooth
    each is on). The gum between two front teeth, lit through the lips as the teeth are, drew
    a pink wedge up between ICT's lower incisors in O (nora's and omar's most)."""
    from scipy.spatial import cKDTree

    far = BETWEEN_TEETH_MM[1]
    distance, nearest = cKDTree(points[teeth]).query(points[gums], k=32, distance_upper_bound=far)
    found = np.isfinite(distance)
    which = np.where(found, tooth[np.minimum(nearest, len(teeth) - 1)], -1)
    # the nearest vertex of another tooth than the nearest one (query's answers come nearest first)
    second = np.where(found & (which != which[:, :1]), distance, np.inf).min(axis=1)
    gap = 1.0 - smooth_between(*BETWEEN_TEETH_MM, np.minimum(second, far))
    return 1.0 - (1.0 - BETWEEN_TEETH_SHADE) * gap


def pose_colors(actor: Actor) -> PoseColors | None:
    """The actor's pose-dependent colours (cached per actor), or None when it has neither a
    mouth inside behind lips (regions ``MOUTH_INSIDE`` and ``lips``, a ``jawOpen`` target to
    tell the lips apart), nor lashes on lids (``*_eyelashes`` regions, ``*_upper_eyelid`` /
    ``*_lower_eyelid`` landmarks, a ``face`` region to fade into), nor (with no mouth inside)
    the outer lip outline's landmarks of a scan (``outer_upper_lip_k`` / ``outer_lower_lip_k``)."""
    return derived(actor, "pose_colors", lambda: _build(actor))


def shown_colors_at(actor: Actor, points: np.ndarray | None = None) -> np.ndarray:
    """(V, 3) the actor's colours as shown at ``points`` (V, 3; None: its own): its
    ``shown_colors`` with the pose's light in the mouth and lashes."""
    layer = pose_colors(actor)
    shown = actor.shown_colors
    if layer is None:
        return shown
    out = np.array(shown)
    out[layer.rows] = layer.colors(actor.points if points is None else points, shown)
    return out


def _build(actor: Actor) -> PoseColors | None:
    empty = np.zeros(0, dtype=np.int64)
    mouth_rows, upper, lower, rest_gap, spread = _mouth(actor)
    teeth, gum_shade = _teeth_and_gums(actor, mouth_rows)
    lash_rows, side, skin, fade, dark, card, lid_up, lid_lo, lid_rest = _lashes(actor)
    band, band_faces, incidence, band_rest = _membrane(actor) if not len(mouth_rows) else _no_membrane()
    if not len(mouth_rows) and not len(lash_rows) and not len(band):
        return None
    rows = np.concatenate([mouth_rows, lash_rows, band]).astype(np.int64)
    return PoseColors(rows=rows, mouth=np.arange(len(mouth_rows)), upper=upper, lower=lower, rest_gap=rest_gap,
                      spread=spread, teeth=teeth, gum_shade=gum_shade,
                      lashes=len(mouth_rows) + np.arange(len(lash_rows)), lash_side=side,
                      lash_skin=skin, lash_fade=fade, lash_dark=dark, lash_card=card,
                      lid_upper=lid_up if len(lash_rows) else empty, lid_lower=lid_lo if len(lash_rows) else empty,
                      lid_rest=lid_rest, membrane=len(mouth_rows) + len(lash_rows) + np.arange(len(band)),
                      membrane_faces=band_faces, membrane_incidence=incidence, membrane_rest=band_rest)


def _no_membrane():
    return np.zeros(0, dtype=np.int64), np.zeros((0, 3), dtype=np.int64), None, np.zeros(0)


def _membrane(actor: Actor):
    """(band (B,), its triangles (G, 3), incidence (B, G), rest areas (B,)): the skin inside
    the outer lip outline (landmarks ``outer_upper_lip_k`` / ``outer_lower_lip_k``, a scan's
    lips), within ``MEMBRANE_BAND_MM`` of the line between its lips (the landmarks
    ``upper_lip`` and ``lower_lip`` at the middle, the outline's corners at the ends). None for
    a mouth with an inside of its own (a ``mouth_socket`` region: Lee's bag, found since): its
    open lips show that."""
    from scipy import sparse

    from .builtin import OUTER_LIP_POINTS, lip_outline, polygon_distance

    marks = actor.landmarks
    if "mouth_socket" in actor.regions or not {"upper_lip", "lower_lip", "outer_upper_lip_0"} <= set(marks) or any(
            f"outer_{part}_lip_{k}" not in marks for part in ("upper", "lower") for k in range(OUTER_LIP_POINTS)):
        return _no_membrane()
    p = actor.points
    outline = lip_outline(actor)
    right, left = outline[0], outline[OUTER_LIP_POINTS - 1]
    middle = 0.5 * (p[marks["upper_lip"]] + p[marks["lower_lip"]])
    # the mouth line: a parabola through the corners and the middle, as seen from the front
    line_y = np.interp(p[:, 0], [right[0], middle[0], left[0]], [right[1], middle[1], left[1]])
    front = p[:, 2] > middle[2] - 10.0
    band = np.flatnonzero((polygon_distance(p[:, :2], outline) < 0) & front
                          & (np.abs(p[:, 1] - line_y) < MEMBRANE_BAND_MM))
    if not len(band):
        return _no_membrane()
    faces = np.asarray(actor.faces)
    local = np.full(actor.n_vertices, -1, dtype=np.int64)
    local[band] = np.arange(len(band))
    touching = faces[(local[faces] >= 0).any(axis=1)]
    corners = local[touching]
    keep = corners >= 0
    incidence = sparse.csr_matrix((np.full(keep.sum(), 1.0 / 3.0), (corners[keep], np.nonzero(keep)[0])),
                                  shape=(len(band), len(touching)))
    t = p[touching]
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    return band, touching, incidence, np.maximum(incidence @ area, 1e-9)


def _mouth(actor: Actor):
    """(inside rows (M,), upper (C,), lower (C,), rest gaps (C,), spread (M, C)): the inner-lip
    pairs are, in each of ``LIP_COLUMNS`` strips across the mouth, the closest pair of an
    upper-lip and a lower-lip vertex (told apart by ``jawOpen``, which moves the lower lip)."""
    from scipy.spatial import cKDTree

    none = (np.zeros(0, dtype=np.int64),) * 3 + (np.zeros(0), np.zeros((0, 0)))
    regions = actor.regions
    if not all(name in regions for name in (*MOUTH_INSIDE, "lips")) or "jawOpen" not in actor.targets:
        return none
    p = actor.points
    lips = regions["lips"]
    lips = lips.indices[lips.weights > 0.5]
    move = np.linalg.norm(actor.targets["jawOpen"][lips], axis=1)
    if not len(lips) or move.max() <= 0:
        return none
    upper, lower = lips[move < 0.3 * move.max()], lips[move > 0.6 * move.max()]
    if not len(upper) or not len(lower):
        return none
    gap, nearest = cKDTree(p[upper]).query(p[lower])
    x = p[lower, 0]
    edges = np.linspace(x.min(), x.max(), LIP_COLUMNS + 1)
    column = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, LIP_COLUMNS - 1)
    # the closest pair in each strip: sort by (strip, gap), keep each strip's first
    order = np.lexsort((gap, column))
    first = order[np.r_[True, column[order][1:] != column[order][:-1]]]
    up, lo = upper[nearest[first]], lower[first]
    inside = np.unique(np.concatenate([regions[name].indices for name in MOUTH_INSIDE]))
    centre_x = 0.5 * (p[up, 0] + p[lo, 0])
    weight = np.exp(-0.5 * ((p[inside, 0][:, None] - centre_x[None, :]) / COLUMN_SPREAD_MM) ** 2)
    spread = weight / weight.sum(axis=1, keepdims=True)
    return inside, up.astype(np.int64), lo.astype(np.int64), gap[first], spread


def _teeth_and_gums(actor: Actor, inside: np.ndarray):
    """(teeth (T,) positions in ``inside`` (M,) of the mouth's inside vertices of the ``teeth``
    region, gum shade (M,): ``_between_teeth`` on the ``gums_and_tongue`` region's, 1 elsewhere),
    from the actor's own points (a face-space person's teeth and gums stand apart as its own)."""
    shade = np.ones(len(inside))
    regions = actor.regions
    if not len(inside) or "teeth" not in regions:
        return np.zeros(0, dtype=np.int64), shade
    teeth = regions["teeth"].indices
    position = np.full(actor.n_vertices, -1, dtype=np.int64)
    position[inside] = np.arange(len(inside))
    if "gums_and_tongue" in regions:
        gums = regions["gums_and_tongue"].indices
        shade[position[gums]] = _between_teeth(actor.points, teeth, _cards(actor.faces, teeth), gums)
    return position[teeth], shade


def _lashes(actor: Actor):
    """(lash rows (L,), lid pair of each (L,), skin under it shut (L,), fade shut (L,), own colour
    (L, 3), card of each (L,), lid upper (E,), lid lower (E,), lid rest gaps (E,))."""
    from scipy.spatial import cKDTree

    empty = np.zeros(0, dtype=np.int64)
    none = (empty, empty, empty, np.zeros(0), np.zeros((0, 3)), empty, empty, empty, np.zeros(0))
    marks, regions = actor.landmarks, actor.regions
    sides = [side for side in ("left", "right") if f"{side}_eyelashes" in regions
             and f"{side}_upper_eyelid" in marks and f"{side}_lower_eyelid" in marks]
    if not sides or "face" not in regions:
        return none
    p = actor.points
    skin_rows = regions["face"].indices
    tree = cKDTree(p[skin_rows])
    # the eye shut by the actor's blink shapes (at rest without them)
    shut_p = p + sum((actor.targets[name] for name in ("eyeBlink_L", "eyeBlink_R") if name in actor.targets),
                     np.zeros_like(p))
    shut_tree = cKDTree(shut_p[skin_rows])
    colors = actor.colors
    rows, side_of, skin, fades, darks = [], [], [], [], []
    for k, side in enumerate(sides):
        lash = regions[f"{side}_eyelashes"].indices
        distance, nearest = tree.query(p[lash])
        near = skin_rows[nearest]
        # the share of the way from the lash's paint to its skin's already painted, from the
        # paint itself: paint = dark (1 - f) + skin f, f solved along the dark-to-skin line
        dark = colors[lash][np.argmin(colors[lash].sum(axis=1))]
        span = colors[near] - dark
        painted = np.clip((span * (colors[lash] - dark)).sum(axis=1) / np.maximum((span * span).sum(axis=1), 1e-9), 0, 1)
        wanted = np.maximum(_lash_fade_shut(distance), painted)
        # shut, the lashes lie over the lower lid: each fades into the lid's skin seen just
        # under the lashes' lower edge at its x, as shown and lit there (its own nearest skin,
        # the lid margin in the lids' shadow, read as a dark strip; the paint unlit, a light one)
        q = shut_p[lash]
        column = np.floor(q[:, 0] - q[:, 0].min()).astype(np.int64)
        lowest = np.full(column.max() + 1, np.inf)
        np.minimum.at(lowest, column, q[:, 1])
        under = np.column_stack([q[:, 0], lowest[column] - UNDER_LASHES_MM, q[:, 2]])
        rows.append(lash)
        side_of.append(np.full(len(lash), k))
        skin.append(skin_rows[shut_tree.query(under)[1]])
        fades.append(wanted)
        darks.append(np.broadcast_to(dark, (len(lash), 3)))
    lid_up = np.array([marks[f"{s}_upper_eyelid"] for s in sides], dtype=np.int64)
    lid_lo = np.array([marks[f"{s}_lower_eyelid"] for s in sides], dtype=np.int64)
    rest = np.maximum(np.linalg.norm(p[lid_up] - p[lid_lo], axis=1), 1e-6)
    rows = np.concatenate(rows)
    return (rows, np.concatenate(side_of), np.concatenate(skin), np.concatenate(fades), np.concatenate(darks),
            _cards(actor.faces, rows), lid_up, lid_lo, rest)


def _cards(faces: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """(L,) int: the connected strip of triangles (all corners among ``rows`` (L,)) each of
    the vertices ``rows`` lies on."""
    from scipy import sparse
    from scipy.sparse import csgraph

    local = np.full(int(max(faces.max(), rows.max())) + 1, -1, dtype=np.int64)
    local[rows] = np.arange(len(rows))
    f = local[np.asarray(faces)]
    f = f[(f >= 0).all(axis=1)]
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    graph = sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(len(rows), len(rows)))
    return csgraph.connected_components(graph, directed=False)[1]
