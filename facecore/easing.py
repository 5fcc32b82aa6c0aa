"""Easing curves: small pure functions shared by the brush falloffs, the rig's soft regions,
the head generator and the "ease" keys of scripts, so each curve is written once."""
from __future__ import annotations

import numpy as np


def smoothstep(t):
    """3t² − 2t³: 0 at t = 0, 1 at t = 1, flat at both ends. ``t`` (any shape, or a float) must
    already lie in [0, 1]; a float stays a float."""
    return t * t * (3.0 - 2.0 * t)


def smooth_between(edge0: float, edge1: float, x) -> np.ndarray:
    """``smoothstep`` of x's position between edge0 (0) and edge1 (1), clamped outside them."""
    return smoothstep(np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0))
