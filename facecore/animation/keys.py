"""Keys on a timeline and the inbetweening between them (design: script level).

A key fixes parameter values at a time; between two keys every parameter is inbetweened by the
interpolation of the key that starts the span: "linear", "ease" (smooth in and out,
3s^2 - 2s^3), "step" (hold), or "kb": a Kochanek-Bartels spline through the neighbouring keys,
with tension, continuity and bias in [-1, 1] (all 0: Catmull-Rom). Before the first key and
after the last the values hold.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .. import _validate as v
from ..errors import FaceError

INTERPOLATIONS = ("linear", "ease", "step", "kb")


@dataclass(frozen=True)
class Key:
    """Parameter values at a time. ``values``: {parameter name: number}."""

    time: float
    values: Mapping = field(default_factory=dict)
    interpolation: str = "linear"
    tension: float = 0.0
    continuity: float = 0.0
    bias: float = 0.0
    label: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "time", v.number(self.time, "time"))
        if not isinstance(self.values, Mapping):
            raise FaceError(f"key values must be a mapping of parameter -> number, got {self.values!r}")
        clean = {}
        for name, value in self.values.items():
            if not isinstance(name, str) or not name:
                raise FaceError(f"parameter names must be non-empty strings, got {name!r}")
            clean[name] = v.number(value, f"value of {name!r}")
        object.__setattr__(self, "values", MappingProxyType(clean))
        if self.interpolation not in INTERPOLATIONS:
            raise FaceError(f"interpolation must be one of {', '.join(INTERPOLATIONS)}, got {self.interpolation!r}")
        for name in ("tension", "continuity", "bias"):
            object.__setattr__(self, name, v.number(getattr(self, name), name, -1.0, 1.0))


def _kb_tangents(p_prev, p0, p1, p_next, key: Key, next_key: Key, t_prev, t0, t1, t_next):
    """Outgoing tangent at key 0 and incoming tangent at key 1 (Kochanek-Bartels), scaled for
    uneven key spacing."""
    def tangent(pa, pb, pc, k, ta, tb, tc, outgoing):
        t, c, b = k.tension, k.continuity, k.bias
        if outgoing:
            wa, wb = (1 - t) * (1 + b) * (1 - c) / 2, (1 - t) * (1 - b) * (1 + c) / 2
        else:
            wa, wb = (1 - t) * (1 + b) * (1 + c) / 2, (1 - t) * (1 - b) * (1 - c) / 2
        d_in = (pb - pa) / max(tb - ta, 1e-12) if pa is not None else 0.0
        d_out = (pc - pb) / max(tc - tb, 1e-12) if pc is not None else 0.0
        if pa is None:
            d_in = d_out
        if pc is None:
            d_out = d_in
        return wa * d_in + wb * d_out

    m0 = tangent(p_prev, p0, p1, key, t_prev, t0, t1, outgoing=True)
    m1 = tangent(p0, p1, p_next, next_key, t0, t1, t_next, outgoing=False)
    return m0, m1


def evaluate_track(keys, time: float) -> dict:
    """The parameter values at ``time`` on a track of keys (sorted by time here).

    A parameter missing from a key is taken from the nearest key that has it (it holds)."""
    keys = sorted(keys, key=lambda k: k.time)
    if not keys:
        return {}
    time = v.number(time, "time")
    names = sorted({n for k in keys for n in k.values})
    result = {}
    for name in names:
        track = [k for k in keys if name in k.values]
        times = np.array([k.time for k in track])
        if time <= times[0]:
            result[name] = track[0].values[name]
            continue
        if time >= times[-1]:
            result[name] = track[-1].values[name]
            continue
        i = int(np.searchsorted(times, time, side="right") - 1)
        k0, k1 = track[i], track[i + 1]
        p0, p1 = k0.values[name], k1.values[name]
        span = k1.time - k0.time
        s = (time - k0.time) / span if span > 0 else 1.0
        if k0.interpolation == "step":
            result[name] = p0
        elif k0.interpolation == "linear":
            result[name] = p0 + s * (p1 - p0)
        elif k0.interpolation == "ease":
            result[name] = p0 + (s * s * (3 - 2 * s)) * (p1 - p0)
        else:  # Kochanek-Bartels: cubic Hermite with the KB tangents
            prev = track[i - 1] if i > 0 else None
            nxt = track[i + 2] if i + 2 < len(track) else None
            m0, m1 = _kb_tangents(prev.values[name] if prev else None, p0, p1, nxt.values[name] if nxt else None,
                                  k0, k1, prev.time if prev else None, k0.time, k1.time, nxt.time if nxt else None)
            h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
            h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
            result[name] = h00 * p0 + h10 * span * m0 + h01 * p1 + h11 * span * m1
    return result
