"""Playing a script on an actor: time -> deformed points (what the viewport, the renderer and
the exporters show).

Playing always clamps the summed parameters to their ranges. With a partner actor, the value
of ``l`` (keyed on a track named "actor", or given by an inbetween script) chooses the
inbetween actor of each frame.
"""
from __future__ import annotations

import numpy as np

from ..actor import Actor
from ..errors import FaceError
from .expression import expression_library
from .inbetween import ActorBlend, BlendedScript
from .procedures import apply_parameters, parameter_ranges
from .script import Script


class Player:
    """``actor`` playing ``script``; ``partner``: a second Actor or an ``ActorBlend``."""

    def __init__(self, actor: Actor, script, partner=None):
        if not isinstance(actor, Actor):
            raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
        if not isinstance(script, (Script, BlendedScript)):
            raise FaceError(f"script must be a Script, got {type(script).__name__}")
        self.actor, self.script = actor, script
        if isinstance(partner, Actor):
            partner = ActorBlend(actor, partner)
        if partner is not None and not isinstance(partner, ActorBlend):
            raise FaceError(f"partner must be an Actor or an ActorBlend, got {type(partner).__name__}")
        self.blend = partner
        self._libraries: dict[int, dict] = {}
        self._last_colors = self._last_shading = None

    @property
    def duration(self) -> float:
        """Seconds the script lasts."""
        return self.script.duration

    def _library(self, actor: Actor) -> dict:
        key = id(actor)
        if key not in self._libraries:
            if len(self._libraries) > 64:
                self._libraries.clear()
            self._libraries[key] = (actor, expression_library(actor))
        return self._libraries[key][1]

    def values_at(self, time: float, actor: Actor | None = None) -> tuple[dict, float]:
        """({parameter: value} clamped, l) at ``time``."""
        actor = actor or self.actor
        values = self.script.evaluate(time, parameter_ranges(actor), self._library(actor))
        l = float(values.pop("l", 0.0))
        return values, l

    def actor_at(self, time: float) -> Actor:
        """The actor playing at ``time`` (the inbetween actor at l(time) with a partner)."""
        if self.blend is None:
            return self.actor
        _, l = self.values_at(time)
        return self.blend.at(l)

    def points_at(self, time: float) -> np.ndarray:
        """(V, 3) the actor's points at ``time`` (s)."""
        return self.points_and_colors(time)[0]

    def points_and_colors(self, time: float):
        """((V, 3) points, (V, 3) colours as shown or None when unchanged since the last call)."""
        actor = self.actor_at(time)
        values, _ = self.values_at(time, actor)
        points = apply_parameters(actor, values, clamp=True)
        colors = None
        if self.blend is not None and (actor.colors is not self._last_colors or actor.shading is not self._last_shading):
            self._last_colors, self._last_shading = actor.colors, actor.shading
            colors = actor.shown_colors
        return points, colors


MAX_FRAMES = 1_000_000   # 11 hours at 25 fps


def frame_times(start: float, end: float, fps: float) -> np.ndarray:
    """(N,) the times of the frames from ``start`` to ``end`` (both included when on a frame)."""
    fps = float(fps)
    if not 1 <= fps <= 240:
        raise FaceError(f"fps must lie in [1, 240], got {fps}")
    if not (np.isfinite(start) and np.isfinite(end)):
        raise FaceError(f"the time range must be finite, got {start} to {end}")
    if end < start:
        raise FaceError(f"end ({end}) is before start ({start})")
    count = int(np.floor((end - start) * fps + 1e-9)) + 1
    if count > MAX_FRAMES:
        raise FaceError(f"{end - start:g} s at {fps:g} fps is {count} frames, more than the limit of {MAX_FRAMES} "
                        f"({MAX_FRAMES / fps / 3600:.1f} hours): is a key time wrong?")
    return start + np.arange(count) / fps


def render_frame(actor: Actor, script, time: float, partner=None) -> np.ndarray:
    """(V, 3) the actor's points at ``time`` of the script (values clamped to their ranges)."""
    return Player(actor, script, partner).points_at(time)
