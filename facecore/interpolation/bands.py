"""The seven horizontal bands of a face (design: shape interpolation), cut at its landmark heights.

Bands let a morph meet mouth rows with mouth rows, and let a designer select or compose a face
by parts (forehead ... neck). Depends only on landmarks, regions and planes.
"""
from __future__ import annotations

import numpy as np

from ..errors import FaceError
from ..landmarks import key_levels
from ..regions import Region
from .planes import Plane

BANDS = ("forehead", "brows", "eyes", "nose", "upper_lip", "chin", "neck")


def band_levels(actor) -> np.ndarray:
    """(6,) the heights (y, the actor's unit) of the borders between the 7 bands, top to bottom:
    brows, the eyes (eye corners lie on it), mid-nose, the nose tip, the mouth (its corners lie
    on it), the chin's lowest point. From landmarks, or estimated for a face without them."""
    k = key_levels(actor)
    eye, nose = k["eye"], k["nose"]
    levels = np.array([eye + 0.45 * (eye - nose), eye, 0.5 * (eye + nose), nose, k["mouth"], k["menton"]])
    if not np.all(np.diff(levels) < 0):
        raise FaceError(f"actor {actor.name!r}: its landmark heights are not in face order "
                        f"(brows, eyes, nose, mouth, chin): {np.round(levels, 3).tolist()}")
    return levels


def checked_levels(levels, name: str) -> np.ndarray:
    """``levels`` as (6,) float band borders, finite and strictly decreasing, or FaceError
    naming ``name``."""
    try:
        levels = np.asarray(levels, dtype=float)
    except (TypeError, ValueError):
        raise FaceError(f"{name} must be 6 band borders from top to bottom, got {levels!r}") from None
    if levels.shape != (6,) or not np.all(np.isfinite(levels)) or not np.all(np.diff(levels) < 0):
        raise FaceError(f"{name} must be 6 band borders from top to bottom, got {levels.tolist()}")
    return levels


def face_bands(actor, levels=None) -> dict[str, Region]:
    """The 7 bands of a face (forehead ... neck) as Regions cut by horizontal planes at
    ``levels`` ((6,) heights, top to bottom; default ``band_levels``)."""
    levels = band_levels(actor) if levels is None else checked_levels(levels, "levels")
    y = actor.points[:, 1]
    band = np.searchsorted(-levels, -y, side="left")  # 0 above the first level ... 6 below the last
    return {name: Region.from_mask(band == k, {"method": "band", "band": name}) for k, name in enumerate(BANDS)}


def band_planes(actor, levels: np.ndarray, counts: np.ndarray, region=None) -> tuple[list[Plane], np.ndarray]:
    """Horizontal planes, ``counts[k]`` ((7,) int) in band k, and the (P,) band of each plane.

    Each band's lower border is a plane shared with the next band (so the bands stitch without
    cracks); the two extremes (of ``region``, when given) are excluded.
    """
    y = actor.points[:, 1] if region is None else actor.points[region.indices, 1]
    top, bottom = float(y.max()), float(y.min())
    # landmark heights outside what is sliced (a cropped scan) move just inside it
    margin = 0.01 * (top - bottom)
    inner = np.clip(levels, bottom + margin * np.arange(6, 0, -1), top - margin * np.arange(1, 7))
    borders = np.r_[top, inner, bottom]
    heights, rows = [], []
    for k in range(7):  # seven bands, not vertices
        hi, lo, n = borders[k], borders[k + 1], int(counts[k])
        steps = np.arange(1, n + 1) / (n + 1 if k == 6 else n)
        heights.append(hi - (hi - lo) * steps)
        rows.append(np.full(n, k))
    y = np.concatenate(heights)
    return [Plane((0.0, float(h), 0.0), (0.0, 1.0, 0.0)) for h in y], np.concatenate(rows)
