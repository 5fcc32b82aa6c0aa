"""A face's main landmarks for imported faces without any: detected, else guessed from geometry.

``estimate_landmarks`` and ``key_levels`` first detect the face (``facecore.face``: MediaPipe's
468 landmarks placed on the surface, in any orientation). Only when no face is found do they
fall back on the geometric estimate below, and log a warning that says so.

The geometric estimate: the face must look towards +Z with +Y up. Along the midline (vertices near the nose tip's x)
the front-most surface z(y) is read bin by bin: the nose tip is its maximum, the nasion the
deepest point between it and the brow, the mouth the deepest point between the two lips (the
most prominent bumps below the nose), the chin the lowest bump; the eye level lies just below
the nasion. A first heuristic: check the result (``key_levels``) on unusual scans.
"""
from __future__ import annotations

import logging

import numpy as np

from .actor import Actor, derived
from .errors import FaceError

log = logging.getLogger(__name__)


def _front_profile(points: np.ndarray, x0: float, width: float, bins: int = 120):
    """(bins,) y centres and the largest z of the midline vertices in each y bin (NaN if empty)."""
    mid = np.abs(points[:, 0] - x0) < 0.04 * width
    if mid.sum() < 10:
        mid = np.abs(points[:, 0] - x0) < 0.1 * width
    y, z = points[mid, 1], points[mid, 2]
    edges = np.linspace(points[:, 1].min(), points[:, 1].max(), bins + 1)
    which = np.clip(np.searchsorted(edges, y, side="right") - 1, 0, bins - 1)
    front = np.full(bins, -np.inf)
    np.maximum.at(front, which, z)
    front[~np.isfinite(front)] = np.nan
    return 0.5 * (edges[:-1] + edges[1:]), front


def detected_landmarks(actor: Actor) -> dict[str, int] | None:
    """The detected face's landmarks under facecore's names (``FaceLandmarks.rig_landmarks``:
    eye corners, lids, mouth corners, lips, nose tip, chin, menton, nasion, jaw, brows,
    pupils ...), or None, with a logged warning, when no face is found. Cached per actor."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")

    def compute():
        from .face.detect import detect_landmarks  # the face package builds on this layer

        try:
            return detect_landmarks(actor).rig_landmarks(actor)
        except FaceError as exc:
            log.warning("%s: %s; using the geometric estimate of the landmarks instead", actor.name or "actor", exc)
            return None

    marks = derived(actor, "detected_rig_landmarks", compute)
    return None if marks is None else dict(marks)


def estimate_landmarks(actor: Actor) -> dict[str, int]:
    """Vertex indices of nose_tip, nasion, mouth (on the midline at the mouth), chin and
    menton (the lowest front point): from the detected face (``detected_landmarks``; the mouth
    is the vertex nearest the inner lips' mid point), else, with a warning, from the
    geometry of a face looking towards +Z. Cached per actor (actors are immutable)."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    return dict(derived(actor, "estimated_landmarks", lambda: _detected_or_estimated(actor)))


def _detected_or_estimated(actor: Actor) -> dict[str, int]:
    marks = detected_landmarks(actor)
    if marks is None:
        return _estimate(actor)
    p = actor.points
    middle = 0.5 * (p[marks["upper_lip"]] + p[marks["lower_lip"]])
    mouth = int(np.argmin(((p - middle) ** 2).sum(axis=1)))
    return {"nose_tip": marks["nose_tip"], "nasion": marks["nasion"], "mouth": mouth, "chin": marks["chin"],
            "menton": marks["menton"]}


def _estimate(actor: Actor) -> dict[str, int]:
    p = actor.points
    width = float(np.ptp(p[:, 0]))
    height = float(np.ptp(p[:, 1]))
    if width <= 0 or height <= 0:
        raise FaceError(f"actor {actor.name!r} is flat: it has no face to find landmarks on")
    # the nose tip: the most forward vertex of the middle half of the face's width
    central = np.abs(p[:, 0] - np.median(p[:, 0])) < 0.25 * width
    tip = int(np.flatnonzero(central)[np.argmax(p[central, 2])])
    y_c, front = _front_profile(p, p[tip, 0], width)
    valid = np.isfinite(front)
    front = np.interp(y_c, y_c[valid], front[valid])
    raw = front.copy()  # the lips are only a few bins tall: find them unsmoothed
    kernel = np.ones(5) / 5
    front = np.convolve(np.pad(front, 2, mode="edge"), kernel, mode="valid")
    yt, zt = p[tip, 1], front[np.argmin(np.abs(y_c - p[tip, 1]))]
    # the face runs down from the tip until the surface falls back under the jaw
    below = np.flatnonzero(y_c < yt)[::-1]
    floor = np.nanmin(front)
    facial = front[below] > zt - 0.55 * (zt - floor)
    run = below[: np.argmin(facial)] if not facial.all() else below
    y_end = float(y_c[run[-1]]) if len(run) else float(y_c.min())
    span = max(yt - y_end, 1e-9)

    def extreme(lo, hi, best):
        window = (y_c >= lo) & (y_c <= hi)
        if not window.any():
            return 0.5 * (lo + hi)
        return float(y_c[np.flatnonzero(window)[best(front[window])]])

    # local maxima of the profile below the nose: the two lips, and lowest the chin
    bumps = np.flatnonzero((raw[1:-1] >= raw[:-2]) & (raw[1:-1] > raw[2:])) + 1
    bumps = bumps[(y_c[bumps] < yt - 0.12 * span) & (y_c[bumps] > y_end)]
    lips = bumps[y_c[bumps] > yt - 0.6 * span]
    if len(lips) >= 2:  # the mouth is the deepest point between the two most prominent lips
        upper, lower = sorted(lips[np.argsort(raw[lips])[-2:]], key=lambda k: -y_c[k])
        between = np.arange(lower, upper + 1)
        y_mouth = float(y_c[between[np.argmin(raw[between])]])
    else:
        y_mouth = extreme(yt - 0.6 * span, yt - 0.2 * span, np.argmin)
    lower_bumps = bumps[y_c[bumps] < y_mouth - 0.1 * span]
    y_chin = float(y_c[lower_bumps].min()) if len(lower_bumps) else 0.5 * (y_mouth + y_end)
    # the nasion: going up from the tip, where the (smoothed) profile stops receding
    above = np.flatnonzero(y_c > yt)
    rising = np.flatnonzero(np.diff(front[above]) > 0)
    y_nasion = float(y_c[above[rising[0]]]) if len(rising) else yt + 0.4 * span
    face_height = span

    def midline_vertex(y):
        near = np.abs(p[:, 0] - p[tip, 0]) < 0.05 * width
        candidates = np.flatnonzero(near & (np.abs(p[:, 1] - y) < 0.03 * face_height))
        if not len(candidates):
            candidates = np.flatnonzero(near)
        return int(candidates[np.argmax(p[candidates, 2] - 10 * np.abs(p[candidates, 1] - y))])

    menton = midline_vertex(y_end)
    return {"nose_tip": tip, "nasion": midline_vertex(y_nasion), "mouth": midline_vertex(y_mouth),
            "chin": midline_vertex(y_chin), "menton": menton}


def key_levels(actor: Actor) -> dict[str, float]:
    """Heights (y) used by band cuts and morph normalisation: eyes, nose tip, mouth, chin.

    From the actor's landmarks when it has them (eye corners, mouth corners, nose_tip, chin),
    else from the detected face (``detected_landmarks``), else from the geometric estimate.
    """
    marks = actor.landmarks
    p = actor.points
    needed = ("right_eye_inner", "left_eye_outer", "mouth_left", "nose_tip", "chin")
    if not all(k in marks for k in needed):
        marks = detected_landmarks(actor) or marks
    if all(k in marks for k in needed):
        eye = float(np.mean(p[[marks["right_eye_inner"], marks["right_eye_outer"], marks["left_eye_inner"],
                                marks["left_eye_outer"]], 1]))
        mouth = float(np.mean(p[[marks["mouth_left"], marks["mouth_right"]], 1]))
        nasion = float(p[marks["nasion"], 1]) if "nasion" in marks else eye + 0.1 * (eye - mouth)
        return {"eye": eye, "nasion": nasion, "nose": float(p[marks["nose_tip"], 1]), "mouth": mouth,
                "chin": float(p[marks["chin"], 1]), "menton": float(p[marks.get("menton", marks["chin"]), 1])}
    est = _estimate(actor)
    nasion, tip = float(p[est["nasion"], 1]), float(p[est["nose_tip"], 1])
    return {"eye": nasion - 0.15 * (nasion - tip), "nasion": nasion, "nose": tip,
            "mouth": float(p[est["mouth"], 1]), "chin": float(p[est["chin"], 1]),
            "menton": float(p[est["menton"], 1])}
