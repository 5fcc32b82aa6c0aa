"""Keys on a timeline and the inbetweening between them (design: script level).

A key fixes a pose at a time: an ``Expression``, the name of one (looked up in the library
when the script plays, so an actor's own version is used), or a dict of parameter values,
times the key's ``intensity``. A key is a whole pose of its track: a parameter it does not
name is at rest (0) there. Between two keys every parameter is inbetweened by the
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
from ..easing import smoothstep
from ..errors import FaceError
from .expression import Expression, expression_library

INTERPOLATIONS = ("linear", "ease", "step", "kb")


@dataclass(frozen=True)
class Key:
    """A pose at a time. ``value``: an Expression, a library expression's name, or
    {parameter: number}; ``values`` is the dict form of an Expression or dict value (empty
    for a name, which resolves when played)."""

    time: float
    value: object = field(default_factory=dict)
    interpolation: str = "linear"
    tension: float = 0.0
    continuity: float = 0.0
    bias: float = 0.0
    label: str | None = None
    intensity: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "time", v.number(self.time, "time"))
        value = self.value
        if isinstance(value, str):
            if not value or any(c.isspace() for c in value):
                raise FaceError(f"an expression name must be a word, got {value!r}")
            clean = {}
        elif isinstance(value, Expression):
            clean = dict(value.parameters)
        elif isinstance(value, Mapping):
            clean = {}
            for name, x in value.items():
                if not isinstance(name, str) or not name:
                    raise FaceError(f"parameter names must be non-empty strings, got {name!r}")
                clean[name] = v.number(x, f"value of {name!r}")
            value = MappingProxyType(clean)
        else:
            raise FaceError(f"a key's value must be an Expression, an expression name or a dict of "
                            f"parameter -> number, got {value!r}")
        object.__setattr__(self, "value", value)
        object.__setattr__(self, "_values", MappingProxyType(clean))
        if self.interpolation not in INTERPOLATIONS:
            raise FaceError(f"interpolation must be one of {', '.join(INTERPOLATIONS)}, got {self.interpolation!r}")
        for name in ("tension", "continuity", "bias"):
            object.__setattr__(self, name, v.number(getattr(self, name), name, -1.0, 1.0))
        object.__setattr__(self, "intensity", v.number(self.intensity, "intensity", -10.0, 10.0))

    @property
    def values(self) -> Mapping:
        """The key's parameter values {name: value} (read-only mapping)."""
        return self._values

    @property
    def expression(self) -> str | None:
        """The expression's name when the key names one (by name or as an Expression)."""
        if isinstance(self.value, str):
            return self.value
        return self.value.name if isinstance(self.value, Expression) else None

    def parameters(self, library: Mapping | None = None) -> dict:
        """{parameter: value * intensity}; a named expression is looked up in ``library`` (the
        default library when None)."""
        if isinstance(self.value, str):
            if library is None:
                library = expression_library()
            if self.value not in library:
                raise FaceError(f"key at {self.time:g} s names expression {self.value!r}, which the library "
                                f"does not have")
            base = library[self.value].parameters
        else:
            base = self._values
        return {k: x * self.intensity for k, x in base.items()}

    def with_changes(self, **changes) -> "Key":
        """A copy of the key with the given fields (time, value, interpolation, ...) replaced."""
        fields_ = {f: getattr(self, f) for f in ("time", "value", "interpolation", "tension", "continuity",
                                                 "bias", "label", "intensity")}
        fields_.update(changes)
        return Key(**fields_)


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


def evaluate_track(keys, time: float, library: Mapping | None = None) -> dict:
    """The parameter values at ``time`` on a track of keys (sorted by time here). A parameter
    a key does not name is 0 (at rest) at that key."""
    keys = sorted(keys, key=lambda k: k.time)
    if not keys:
        return {}
    time = v.number(time, "time")
    poses = [k.parameters(library) for k in keys]
    names = list(dict.fromkeys(n for pose in poses for n in pose))
    times = np.array([k.time for k in keys])
    if time <= times[0]:
        return {n: poses[0].get(n, 0.0) for n in names}
    if time >= times[-1]:
        return {n: poses[-1].get(n, 0.0) for n in names}
    i = int(np.searchsorted(times, time, side="right") - 1)
    k0, k1 = keys[i], keys[i + 1]
    span = k1.time - k0.time
    s = (time - k0.time) / span if span > 0 else 1.0
    result = {}
    for name in names:
        p0, p1 = poses[i].get(name, 0.0), poses[i + 1].get(name, 0.0)
        if k0.interpolation == "step":
            result[name] = p0
        elif k0.interpolation == "linear":
            result[name] = p0 + s * (p1 - p0)
        elif k0.interpolation == "ease":
            result[name] = p0 + smoothstep(s) * (p1 - p0)
        else:  # Kochanek-Bartels: cubic Hermite with the KB tangents
            prev = keys[i - 1] if i > 0 else None
            nxt = keys[i + 2] if i + 2 < len(keys) else None
            m0, m1 = _kb_tangents(poses[i - 1].get(name, 0.0) if prev else None, p0, p1,
                                  poses[i + 2].get(name, 0.0) if nxt else None,
                                  k0, k1, prev.time if prev else None, k0.time, k1.time, nxt.time if nxt else None)
            h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
            h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
            result[name] = h00 * p0 + h10 * span * m0 + h01 * p1 + h11 * span * m1
    return result
