"""Actors interpolated at every level: shape (``fc.Morph``), basic parameters, rig,
expressions, and scripts.

An inbetween actor at l between A1 and A2 has the morph's inbetween shape, basic parameters
p = p1 + l (p2 - p1), rig region weights interpolated the same way (both rigs carried onto
the morph's grid), and every expression either actor knows interpolated at l. A script for
both is played as it is; two scripts S1, S2 give the inbetween script S_I whose parameters at
each time are S1's and S2's interpolated at l -- and l itself may be keyed over time.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from .. import _validate as v
from ..actor import Actor
from ..errors import FaceError
from ..interpolation.morph import Morph
from ..regions import Region
from .expression import clamp, expression_library, interpolate_values
from .keys import Key, evaluate_track
from .procedures import basic_parameters
from .rig import RIG_REGIONS, auto_rig
from .script import Script


class ActorBlend:
    """The family of inbetween actors between ``a1`` and ``a2`` (one ``fc.Morph``, built once);
    ``at(l)`` gives the inbetween actor, fully rigged, cached per l."""

    def __init__(self, a1: Actor, a2: Actor, morph=None, **morph_options):
        for name, actor in (("a1", a1), ("a2", a2)):
            if not isinstance(actor, Actor):
                raise FaceError(f"{name} must be an Actor, got {type(actor).__name__}")
        self.a1, self.a2 = a1, a2
        self.morph = morph if morph is not None else Morph(a1, a2, **morph_options)
        self.basics = (basic_parameters(a1), basic_parameters(a2))
        self.libraries = (expression_library(a1), expression_library(a2))
        self._cache: dict[float, Actor] = {}

    def at(self, l: float) -> Actor:
        """The inbetween actor at ``l`` (0 = A1, 1 = A2, -0.5..1.5 for caricatures), rigged, with
        its basic parameters and expressions interpolated; cached to 1e-4 steps of l."""
        l = round(v.number(l, "l", -0.5, 1.5), 4)   # 1e-4 steps: a keyed l reuses its actors
        if l not in self._cache:
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[l] = self._make(l)
        return self._cache[l]

    def _make(self, l: float) -> Actor:
        shape = self.morph.at(l, name=f"{self.a1.name}-{self.a2.name} {100 * l:.0f}%")
        n = shape.n_vertices
        regions = dict(shape.regions)
        for name in RIG_REGIONS:
            if name.endswith("_eyeball"):
                continue   # the eyeballs ride along as parts when both faces share their mesh
            wa, wb = self.morph.region_weights(name, n)
            if wa is None and wb is None:
                continue
            wa = wb if wa is None else wa
            wb = wa if wb is None else wb
            w = np.clip(wa + l * (wb - wa), 0.0, 1.0)
            regions[name] = Region.from_weights(np.where(w > 1e-3, w, 0.0), {"method": "rig", "name": name})
        b1, b2 = self.basics
        basics = interpolate_values(b1, b2, l)
        lib1, lib2 = self.libraries
        default = expression_library()
        own = {}
        for name in dict.fromkeys([*lib1, *lib2]):
            p1 = dict(lib1[name].parameters) if name in lib1 else dict(lib2[name].parameters)
            p2 = dict(lib2[name].parameters) if name in lib2 else p1
            mixed = interpolate_values(p1, p2, l)
            if name not in default or mixed != dict(default[name].parameters):   # only what differs
                own[name] = mixed
        actor = shape.replace(regions=regions, basic_parameters=basics, expressions=own)
        return auto_rig(actor)


def inbetween_actor(a1: Actor, a2: Actor, l: float, morph=None) -> Actor:
    """The inbetween actor at l (0 = a1, 1 = a2) with interpolated basic parameters, rig and
    expressions. Pass a prepared ``fc.Morph`` (or use ``ActorBlend`` for many l)."""
    return ActorBlend(a1, a2, morph).at(l)


def _l_track(l):
    """A number, or keys with values {"l": x}: -> function time -> l."""
    if isinstance(l, (list, tuple)):
        keys = list(l)
        if not keys or not all(isinstance(k, Key) for k in keys):
            raise FaceError("l must be a number or a list of Keys with values {'l': ...}")
        return lambda time: float(evaluate_track(keys, time).get("l", 0.0))
    value = v.number(l, "l", -0.5, 1.5)
    return lambda time: value


class BlendedScript:
    """S_I: at each time, S1's and S2's parameters interpolated at l(time) (``inbetween_script``).
    Plays wherever a Script plays."""

    def __init__(self, s1: Script, s2: Script, l):
        for name, s in (("s1", s1), ("s2", s2)):
            if not isinstance(s, (Script, BlendedScript)):
                raise FaceError(f"{name} must be a Script, got {type(s).__name__}")
        self.s1, self.s2 = s1, s2
        self.l_at = _l_track(l)
        self._l_keys = list(l) if isinstance(l, (list, tuple)) else None

    @property
    def duration(self) -> float:
        """Seconds: the longer of the two scripts, or the last key of the l track."""
        extra = max((k.time for k in self._l_keys), default=0.0) if self._l_keys else 0.0
        return max(self.s1.duration, self.s2.duration, extra)

    def evaluate(self, time: float, ranges: Mapping | None = None, library: Mapping | None = None) -> dict:
        """{parameter: value} at ``time`` (s): S1's and S2's values interpolated at l(time)."""
        a = self.s1.evaluate(time, ranges, library)
        b = self.s2.evaluate(time, ranges, library)
        a.pop("l", None)
        b.pop("l", None)
        values = interpolate_values(a, b, self.l_at(time))
        values = clamp(values, ranges or {})
        if self._l_keys is not None:
            values["l"] = self.l_at(time)
        return values


def inbetween_script(s1: Script, s2: Script, l) -> BlendedScript:
    """The inbetween script between S1 (for actor 1) and S2 (for actor 2) at l: a number, or a
    list of Keys {"l": x} so that l changes while the actor acts. At l = 0 it plays S1's
    values exactly, at l = 1 S2's."""
    return BlendedScript(s1, s2, l)
