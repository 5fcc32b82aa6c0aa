"""The parameter level: abstract muscle action (AMA) procedures deforming an actor.

Each procedure is a local transformation of a rig region (see ``rig``), scaled by one of the
actor's basic parameters: a rotation of the jaw region about the hinge axis, weighted
translations of lip and mouth-corner regions (the weight is the variable translation's
falloff), rotations of the lids and of each eyeball about the eye's centre, a translation of
the brows, and a rotation of the head region about the top of the neck.

They are not independent, so they run in this fixed order (the order of ``AMA_PROCEDURES``):
the jaw first; then the lips, whose closing is measured on the opened jaw (CLOSE_*_LIP at 1
closes whatever gap the jaw left); then the mouth corners, lids, eyes and brows; the head
rotations last, carrying everything with them. A parameter the actor has as a shape target
(``actor.targets``) is that target, scaled by the value, in the same place of the order;
an actor with ICT/ARKit-named targets (``jawOpen``, ``eyeBlink_L``, ...) has its procedures
drive them by ``arkit.PROCEDURE_TARGETS`` (the basic parameters still scale them); any other
target is a parameter of its own (range 0..1) applied after the brows.

Signs, in the actor's frame (+X the actor's left, +Y up, +Z forward): VERTICAL_JAW opens;
*_EYELID 1 closes, -1 opens wide; MOVE_*_EYE_VERTICAL 1 looks up; MOVE_*_EYE_HORIZONTAL 1
looks towards the actor's left; MOVE_*_EYEBROW 1 raises; HEAD_NOD 1 nods down; HEAD_TURN 1
turns to the actor's left; HEAD_ROLL 1 tilts the top of the head to the actor's left.

``apply_parameters`` raises FaceError for a value outside its range; ``clamp=True`` (what
scripts use) clamps instead.
"""
from __future__ import annotations

import math
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .. import _validate as v
from ..actor import Actor, derived
from ..easing import smooth_between
from ..errors import FaceError
from ..targets import SparseTargets
from ..topology import border_vertices
from .frame_plan import FramePlan
from .rig import SIDES, default_basic_parameters, face_scale, lid_margins, sphere_centre
from .turns import _flat, _flat_by_coordinate, _rodrigues_terms, _turn_rows

_UNIT, _SIGNED = (0.0, 1.0), (-1.0, 1.0)
LID_BAND = math.radians(0.3)   # the angle (about the eye's centre) a shut eye's opening keeps
CORNER_TAPER = 0.005           # of the face's size: an eye's opening ends over this much at each corner
AMA_PROCEDURES = MappingProxyType({
    "VERTICAL_JAW": _UNIT, "CLOSE_UPPER_LIP": _UNIT, "CLOSE_LOWER_LIP": _UNIT, "COMPRESSED_LIP": _UNIT,
    "MOUTH_BEAK": _UNIT, "LEFT_LIP_RAISER": _UNIT, "RIGHT_LIP_RAISER": _UNIT,
    "LEFT_ZYGOMATIC": _UNIT, "RIGHT_ZYGOMATIC": _UNIT, "LEFT_RISORIUS": _UNIT, "RIGHT_RISORIUS": _UNIT,
    "LEFT_DEPRESSOR": _UNIT, "RIGHT_DEPRESSOR": _UNIT,
    "LEFT_EYELID": _SIGNED, "RIGHT_EYELID": _SIGNED,
    "MOVE_RIGHT_EYE_HORIZONTAL": _SIGNED, "MOVE_RIGHT_EYE_VERTICAL": _SIGNED,
    "MOVE_LEFT_EYE_HORIZONTAL": _SIGNED, "MOVE_LEFT_EYE_VERTICAL": _SIGNED,
    "MOVE_RIGHT_EYEBROW": _SIGNED, "MOVE_LEFT_EYEBROW": _SIGNED,
    "HEAD_NOD": _SIGNED, "HEAD_TURN": _SIGNED, "HEAD_ROLL": _SIGNED,
})

def basic_parameters(actor: Actor) -> dict:
    """The actor's basic parameters, with the defaults for its size where it sets none."""
    return {**derived(actor, "default_basics", lambda: default_basic_parameters(actor)), **actor.basic_parameters}


def parameter_ranges(actor: Actor | None = None) -> dict:
    """{parameter: (low, high)}: the AMA procedures, plus the actor's own target parameters."""
    ranges = dict(AMA_PROCEDURES)
    if actor is not None:
        ranges.update({name: _UNIT for name in actor.targets if name not in AMA_PROCEDURES})
    return ranges


class _Weighted:
    """A soft region split for speed: the rows at weight 1 and the others with their weights."""

    def __init__(self, region):
        full = region.weights >= 1.0 - 1e-12
        self.full = region.indices[full]
        self.part = region.indices[~full]
        self.part_w = region.weights[~full]
        self.indices, self.weights = region.indices, region.weights
        # the rows not at weight 1, for regions that are most of the mesh (the head): turning
        # everything and putting these back is cheaper than gathering the full rows
        self.mostly = len(self.full) > 0.6 * region.n_vertices
        if self.mostly:
            inside = np.zeros(region.n_vertices, dtype=bool)
            inside[self.indices] = True
            self.outside = np.flatnonzero(~inside)


# the compiled rig ---------------------------------------------------------------------------
class CompiledRig:
    """Per-actor data of every procedure, computed once (``compiled_rig``); basic parameters are
    read at each call, so editing V_MAX costs nothing."""

    def __init__(self, actor: Actor):
        p = actor.points
        marks, regions = actor.landmarks, actor.regions
        self.n = len(p)
        self.scale = face_scale(actor)
        self.marks = {k: int(i) for k, i in marks.items()}
        self.rest = p
        get = regions.get
        self.regions = {name: _Weighted(r) for name, r in regions.items() if len(r)}
        x_axis = np.array([1.0, 0.0, 0.0])
        if "jaw_right" in marks and "jaw_left" in marks:
            hinge = p[marks["jaw_left"]] - p[marks["jaw_right"]]
            self.hinge_axis = hinge / max(np.linalg.norm(hinge), 1e-12)
            self.hinge = 0.5 * (p[marks["jaw_left"]] + p[marks["jaw_right"]])
        else:
            self.hinge_axis, self.hinge = x_axis, None
        # eyes: centre from a sphere fit of the eyeball, else behind the eye corners
        self.eye_centre = {}
        for tag, _ in SIDES:
            ball = get(f"{tag}_eyeball")
            if ball is not None and len(ball) >= 4:
                self.eye_centre[tag] = sphere_centre(p[ball.indices])[0]
            elif f"{tag}_eye_inner" in marks and f"{tag}_eye_outer" in marks:
                mid = 0.5 * (p[marks[f"{tag}_eye_inner"]] + p[marks[f"{tag}_eye_outer"]])
                self.eye_centre[tag] = mid - np.array([0.0, 0.0, 0.09 * self.scale])
        self.lids = {tag: self._lid_angles(actor, tag) for tag, _ in SIDES}
        # closing lips move most in the middle of the mouth, not at the corners (where the gap
        # is nil and the skin beyond is not cut)
        self.closing = {}
        if all(k in marks for k in ("upper_lip", "lower_lip", "mouth_right", "mouth_left")):
            mid_x = 0.5 * (p[marks["mouth_right"], 0] + p[marks["mouth_left"], 0])
            half = max(0.5 * abs(p[marks["mouth_left"], 0] - p[marks["mouth_right"], 0]), 1e-9)
            for name in ("upper_lip", "lower_lip"):
                r = self.regions.get(name)
                if r is not None:
                    u = (p[r.indices, 0] - mid_x) / half
                    self.closing[name] = (r.indices, r.weights * np.sqrt(np.clip(1 - u * u, 0.0, 1.0)))
        self.fields = self._fields(actor)
        chin = p[marks["chin"]] if "chin" in marks else p[np.argmin(p[:, 1])]
        base = self.hinge if self.hinge is not None else chin
        self.pivot = np.array([base[0], chin[1] - 0.1 * self.scale, base[2] - 0.2 * self.scale])
        if isinstance(actor.targets, SparseTargets):
            self.targets = {name: actor.targets.sparse(name) for name in actor.targets}
        else:
            self.targets = {name: self._sparse(delta) for name, delta in actor.targets.items()}
        # a frame sums the translations before the lids (lips, mouth, corners, cheeks) in one
        # sparse product, and the brows (after the lids and eyes) in another
        closing = [((name, j), idx, _along_axis(0.5 * sign * weights, j))
                   for name, region, sign in (("CLOSE_UPPER_LIP", "upper_lip", 1.0),
                                              ("CLOSE_LOWER_LIP", "lower_lip", -1.0))
                   if region in self.closing for idx, weights in [self.closing[region]] for j in range(3)]
        brows = {f"MOVE_{tag.upper()}_EYEBROW" for tag, _ in SIDES}
        self.early_fields = closing + [(name, idx, unit) for name, (idx, unit, _) in self.fields.items()
                                       if name not in brows]
        self.late_fields = [(name, idx, unit) for name, (idx, unit, _) in self.fields.items() if name in brows]
        # the targets that are parameters of their own, applied after the brows
        self.free_targets = [name for name in self.targets if name not in AMA_PROCEDURES]
        # the jaw turns the rest shape (it runs first): its Rodrigues terms are fixed
        self.jaw = None
        if self.hinge is not None and "jaw" in self.regions:
            r = self.regions["jaw"]
            along, ortho, cross = _rodrigues_terms(p[r.indices].T - self.hinge[:, None], self.hinge_axis)
            along += self.hinge[:, None]
            self.jaw = (_flat_by_coordinate(r.indices), along, ortho, cross, r.weights)
        self.plan = FramePlan(self)

    @staticmethod
    def _sparse(delta: np.ndarray):
        rows = np.flatnonzero(np.abs(delta).max(axis=1) > 0)
        return rows, np.ascontiguousarray(delta[rows])

    def _lid_angles(self, actor: Actor, tag: str):
        """Per-vertex closing angles (radians at *_EYELID = 1) of the upper and lower lids."""
        p, marks = actor.points, actor.landmarks
        centre = self.eye_centre.get(tag)
        names = [f"{tag}_upper_eyelid", f"{tag}_lower_eyelid", f"{tag}_eye_inner", f"{tag}_eye_outer"]
        up_r, lo_r = self.regions.get(f"{tag}_upper_eyelid"), self.regions.get(f"{tag}_lower_eyelid")
        if centre is None or any(n not in marks for n in names) or up_r is None or lo_r is None:
            return None

        def phi(point):  # the angle above the eye's forward direction, about the x axis
            return np.arctan2(point[..., 1] - centre[1], point[..., 2] - centre[2])

        gap = float(phi(p[marks[names[0]]]) - phi(p[marks[names[1]]]))
        inner, outer = p[marks[names[2]]], p[marks[names[3]]]
        mid, half = 0.5 * (inner[0] + outer[0]), max(0.5 * abs(outer[0] - inner[0]), 1e-9)

        def profile(idx):
            u = (p[idx, 0] - mid) / half
            return np.sqrt(np.clip(1 - u * u, 0.0, 1.0))

        margins = lid_margins(actor, tag)
        if margins is not None:
            # the opening between the lid margins at each lid vertex's own x (the lids turn
            # about the x axis, so a vertex keeps its x), each margin interpolated on its own:
            # the k-th upper and k-th lower contour points are not above one another (the
            # upper lid's arc is higher and narrower), and the margins between the detector's
            # points curve (pairing its points, or joining them straight, left the blink open)
            lo_x, hi_x = sorted((inner[0], outer[0]))
            back = min(inner[2], outer[2]) - 0.03 * self.scale

            def along(idx):  # the margin's angle and distance from the turning axis, by x
                # (its vertices between the corners: a path that went round a corner, out and
                # back, read as a fold of the margin there, and moved Lee's corners by 2 mm)
                # nor its vertices deep behind the corners (Lee's lower margin runs through the
                # skin folded 5 mm back into his outer corners)
                idx = idx[(p[idx, 0] >= lo_x) & (p[idx, 0] <= hi_x) & (p[idx, 2] >= back)]
                q = p[idx[np.argsort(p[idx, 0], kind="stable")]]
                return q[:, 0], phi(q), np.hypot(q[:, 1] - centre[1], q[:, 2] - centre[2]), q[:, 2]

            (xu, fu, ru, zu), (xl, fl, rl, _) = along(margins[0]), along(margins[1])

            def opening(idx, share):
                """(closing angle, fraction of the opening closed, upper less lower distance
                from the axis) of the vertices idx of the lid that closes ``share`` of the
                opening (upper 3/4, lower 1/4)."""
                x = p[idx, 0]
                inside = (x > lo_x) & (x < hi_x)
                top, bottom = np.interp(x, xu, fu), np.interp(x, xl, fl)
                # the opening ends at the corners over TAPER of the face's size at least: at
                # Lee's inner corners a margin's path falls 4 degrees in the last 0.03 mm, and
                # skin around the caruncle turned 3 degrees beside skin outside the corner that
                # stayed, folding between
                corner = np.minimum(x - lo_x, hi_x - x)
                angle = np.where(inside, np.clip(top - bottom, 0.0, None), 0.0) * \
                    smooth_between(0.0, CORNER_TAPER * self.scale, corner)
                # a vertex between the margins (skin across the opening: a scan whose eye is
                # a closed crease, as Lee's) goes to where the margins meet, no further: its
                # lid's full turn carried it past the other lid's, folding the skin there and
                # stretching the edges to it several times over (the tears at Lee's corners)
                meet = top - 0.75 * angle
                here = phi(p[idx])
                between = inside & (here < top) & (here > bottom)
                # (either lid's: the lids' split across the opening need not be where they meet)
                to_meet = (here - meet) if share > 0.5 else (meet - here)
                closing = np.where(between, np.clip(to_meet, -angle, angle), share * angle)
                # ... and the opening shrinks to a thin band about where they meet rather than
                # to nothing (every vertex in it keeps its order across the lids: flattened onto
                # one angle, the skin of Lee's crease lay edge-on, its slivers facing either way
                # by rounding, and the back-facing ones showed as dark notches in the shut eye)
                kept = 1 - np.minimum(LID_BAND / np.maximum(angle, 1e-12), 0.25)
                # the upper lid's skin inside a shut eye's crease turns less the deeper it lies
                # behind the margin, not at all where the rig's lids end (``rig_regions`` leaves
                # out the skin 3 % of the face behind it): Lee's upper crease walls, 3.5 mm
                # deep, turned in full right up to the still skin at the crease's bottom, past
                # it, and folded (a dark notch near his inner corners)
                behind = np.interp(x, xu, zu) - p[idx, 2]
                fade = 1 - smooth_between(0.01 * self.scale, 0.03 * self.scale, behind) if share > 0.5 else 1.0
                closing = closing * kept * fade
                # in depth a lid moves as a whole, its share of the step between the margins
                # (its skin between them too: the strip of Lee's overhanging upper lid below
                # the detected margin stayed in front as the margin went back behind it, and
                # turned to face up, a dark notch)
                fraction = np.where(angle > 0, share * kept * fade, 0.0)
                # the step in depth between the margins is at most three times the opening's
                # own arc, plus 1 % of the face's size fading to nothing at the corners: near
                # Lee's outer corners one margin's path dips into the fold behind the corner,
                # and its depth there sent the skin 2 mm back where the opening is nil; between
                # the corners his upper lid overhangs the lower by up to a millimetre
                arc = 3.0 * np.interp(x, xu, ru) * angle + 0.01 * self.scale * profile(idx)
                step = np.clip(np.interp(x, xu, ru) - np.interp(x, xl, rl), -arc, arc)
                return closing, fraction, np.where(inside, step * cut, 0.0)

            # only an eye cut open (its margins the skin's border: ada's, bruno's) has a step
            # in depth to close; where skin bridges the margins (a scan shut to a crease, as
            # Lee's) the lids touch already, the upper one in front, and its detected margin
            # sits above the overhanging lid's edge: taken back to the lower margin's depth it
            # went behind that edge and the lower lid, folding the strip between (dark notches)
            cut = float(border_vertices(actor.faces, actor.n_vertices)[np.r_[margins[0], margins[1]]].mean())

            (c_up, f_up, d_up), (c_lo, f_lo, d_lo) = opening(up_r.indices, 0.75), opening(lo_r.indices, 0.25)
            upper, lower = up_r.weights * c_up, lo_r.weights * c_lo
            # the margins meet in depth too, the upper lid coming 3/4 of the way as in angle
            # (turning alone left the thicker upper lid a step in front, and a slit between)
            ball = self.regions.get(f"{tag}_eyeball")
            lift = self._lid_lift(p, None if ball is None else p[ball.indices], centre,
                                  (up_r.indices, upper, -f_up * up_r.weights * d_up),
                                  (lo_r.indices, -lower, f_lo * lo_r.weights * d_lo))
        else:
            upper = 0.75 * up_r.weights * profile(up_r.indices) * gap
            lower = 0.25 * lo_r.weights * profile(lo_r.indices) * gap
            lift = None
        return {"upper": (up_r.indices, upper, up_r.weights, _flat_by_coordinate(up_r.indices)),
                "lower": (lo_r.indices, lower, lo_r.weights, _flat_by_coordinate(lo_r.indices)),
                "centre": centre, "lift": lift}

    @staticmethod
    def _lid_lift(p: np.ndarray, ball: np.ndarray | None, centre: np.ndarray, *lids) -> tuple | None:
        """(rows (K,), stretch (K,), flat) or None: how much further from the turning axis (a
        fraction of their distance from it; x and the lid's angle kept) the lid vertices go
        at *_EYELID = 1.

        p (V, 3); ball (B, 3) the eyeball's points or None; centre (3,); lids: per lid
        (indices (K,), signed closing angles (K,) radians, change of distance from the axis
        (K,) mm). On top of the given change, a vertex that a full blink would leave inside
        the eyeball ends just outside it: a lid turns about the eye's centre and keeps its
        distance from it, and near the corners the lid skin at rest is tucked a little behind
        the eyeball's surface, which then showed through the shut eye. The surface is read in
        each vertex's final direction (the nearest directions of the eyeball's points), so a
        cornea's bulge counts."""
        from scipy.spatial import cKDTree

        if ball is not None:
            rel = ball - centre
            reach = np.linalg.norm(rel, axis=1)
            tree = cKDTree(rel / np.maximum(reach, 1e-12)[:, None])
        rows, stretch = [], []
        for idx, angles, change in lids:
            moving = (angles != 0) | (change != 0)
            idx, angles, change = idx[moving], angles[moving], change[moving]
            final = _turn_rows(p[idx], centre, np.array([1.0, 0.0, 0.0]), angles).T - centre
            rho = np.hypot(final[:, 1], final[:, 2])
            goal = np.maximum(rho + change, 0.0)
            if ball is not None:
                r = np.hypot(final[:, 0], goal)
                _, near = tree.query(np.c_[final[:, 0], final[:, 1:] * (goal / np.maximum(rho, 1e-12))[:, None]]
                                     / np.maximum(r, 1e-12)[:, None], k=min(4, len(ball)))
                surface = reach[near].max(axis=-1) if np.ndim(near) > 1 else reach[near]
                # a lid's skin is never nearer the eye than 2 % of its radius (0.25 mm on an adult)
                floor = surface + 0.02 * np.median(reach)
                goal = np.where(r < floor, np.sqrt(np.maximum(floor ** 2 - final[:, 0] ** 2, 0.0)), goal)
            k = goal / np.maximum(rho, 1e-12) - 1.0
            keep = np.abs(k) > 1e-12
            rows.append(idx[keep])
            stretch.append(k[keep])
        rows, stretch = np.concatenate(rows), np.concatenate(stretch)
        return (rows, stretch, _flat(rows)) if len(rows) else None

    def _fields(self, actor: Actor) -> dict:
        """Unit displacement fields (K, 3) of the translation procedures, to be scaled by the
        value times a basic parameter."""
        p, marks = actor.points, actor.landmarks
        out = {}

        def add(name, region_name, direction, basic):
            r = self.regions.get(region_name)
            if r is None:
                return
            d = np.broadcast_to(direction, (len(r.indices), 3)) if np.ndim(direction) == 1 else direction
            out[name] = (r.indices, np.ascontiguousarray(r.weights[:, None] * d), basic)

        if "upper_lip" in self.closing and "lower_lip" in self.closing:
            y_mouth = 0.5 * (p[marks["upper_lip"], 1] + p[marks["lower_lip"], 1])
            for name in ("upper_lip", "lower_lip"):
                # pressed lips thin towards the mouth line and go back (least at the corners)
                idx, weights = self.closing[name]
                d = np.zeros((len(idx), 3))
                d[:, 1] = -(p[idx, 1] - y_mouth) * 0.5 / max(self.scale * 0.03, 1e-9)
                d[:, 2] = -1.0
                out[f"COMPRESSED_LIP.{name}"] = (idx, weights[:, None] * d, "LIP_MAX")
        mouth, up = self.regions.get("mouth"), self.regions.get("upper_lip")
        if mouth is not None and "mouth_right" in marks and "mouth_left" in marks:
            mid_x = 0.5 * (p[marks["mouth_right"], 0] + p[marks["mouth_left"], 0])
            half = max(0.5 * abs(p[marks["mouth_left"], 0] - p[marks["mouth_right"], 0]), 1e-9)
            d = np.zeros((len(mouth.indices), 3))
            d[:, 2] = 1.0                               # forward, BEAK_MAX
            out["MOUTH_BEAK.push"] = (mouth.indices, mouth.weights[:, None] * d, "BEAK_MAX")
            d = np.zeros((len(mouth.indices), 3))
            d[:, 0] = -(p[mouth.indices, 0] - mid_x) / half  # narrow towards the midline, PUCKER of the half width
            out["MOUTH_BEAK.pucker"] = (mouth.indices, mouth.weights[:, None] * d * half, "PUCKER")
            if up is not None:
                for tag, side in SIDES:
                    u = side * (p[up.indices, 0] - mid_x) / half
                    w = up.weights * np.clip(0.5 + u, 0.0, 1.0)  # the raiser's own side, fading over the midline
                    d = np.tile([0.0, 1.0, 0.25], (len(up.indices), 1))
                    out[f"{tag.upper()}_LIP_RAISER"] = (up.indices, w[:, None] * d, "LIP_MAX")
        for tag, side in SIDES:
            add(f"{tag.upper()}_ZYGOMATIC", f"{tag}_mouth_corner", _unit([side * 0.55, 0.75, -0.3]), "SMILE_MAX")
            add(f"{tag.upper()}_ZYGOMATIC.cheek", f"{tag}_cheek", _unit([side * 0.2, 1.0, 0.35]) * 0.35, "SMILE_MAX")
            add(f"{tag.upper()}_RISORIUS", f"{tag}_mouth_corner", _unit([side * 1.0, -0.1, -0.4]), "RISORIUS_MAX")
            add(f"{tag.upper()}_DEPRESSOR", f"{tag}_mouth_corner", _unit([side * 0.3, -1.0, -0.1]), "DEPRESSOR_MAX")
            add(f"MOVE_{tag.upper()}_EYEBROW", f"{tag}_brow", np.array([0.0, 1.0, 0.0]), "BROW_MAX")
        return out

    # applying ---------------------------------------------------------------------------
    def apply(self, values: dict, basics: dict) -> np.ndarray:
        """(V, 3) float64 points of the rig at ``values`` {parameter: value} (the facial
        parameters, mostly 0..1), with ``basics`` {name: mm or degrees} scaling each procedure:
        the rest points plus the procedures' displacements, the early ones before the jaw and
        lid rotations and the late ones after (evaluated on the rows that move: ``FramePlan``)."""
        return self.plan.apply(values, basics)


def _along_axis(values: np.ndarray, axis: int) -> np.ndarray:
    """(K, 3) zeros with ``values`` (K,) in column ``axis``."""
    out = np.zeros((len(values), 3))
    out[:, axis] = values
    return out


def _unit(vector) -> np.ndarray:
    vector = np.asarray(vector, dtype=float)
    return vector / np.linalg.norm(vector)


def compiled_rig(actor: Actor) -> CompiledRig:
    """The actor's procedures, compiled once per actor (actors are immutable)."""
    return derived(actor, "compiled_rig", lambda: CompiledRig(actor))


def check_values(values: Mapping, ranges: Mapping, clamp: bool) -> dict:
    """Validated {parameter: float}; unknown names and (without ``clamp``) out-of-range values
    raise FaceError naming them."""
    if not isinstance(values, Mapping):
        raise FaceError(f"parameters must be a mapping of name -> value, got {type(values).__name__}")
    out = {}
    for name, value in values.items():
        if name not in ranges:
            raise FaceError(f"unknown facial parameter {name!r}; the parameters are {', '.join(ranges)}")
        lo, hi = ranges[name]
        x = v.number(value, name)
        if clamp:
            x = min(max(x, lo), hi)
        elif not lo <= x <= hi:
            raise FaceError(f"{name} must lie in [{lo:g}, {hi:g}], got {x:g}")
        out[name] = x
    return out


def apply_parameters(actor: Actor, values: Mapping, clamp: bool = False) -> np.ndarray:
    """(V, 3) the actor's points deformed by AMA procedure values {name: value}, applied in
    the fixed order (module docstring). Out-of-range values raise FaceError unless ``clamp``."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    clean = check_values(values, parameter_ranges(actor), clamp)
    return compiled_rig(actor).apply(clean, basic_parameters(actor))
