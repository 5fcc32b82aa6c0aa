"""The expression level: named combinations of facial parameters (phonemes, emotions).

An expression is a pose: {parameter: value}; a parameter it does not name is at rest (0).
Expressions combine as weighted sums of their parameters, clamped to each parameter's range.
The default library (resources/expressions.json) holds the Preston Blair mouth shapes for
speech with the map from ARPAbet phonemes onto them, and the emotions.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

from .. import _validate as v
from ..errors import FaceError
from ..resources import resources_folder
from .procedures import AMA_PROCEDURES


@dataclass(frozen=True)
class Expression:
    """A named pose: ``parameters`` {AMA procedure (or target) name: value}."""

    name: str
    parameters: Mapping = field(default_factory=dict)
    kind: str = "expression"      # "phoneme", "emotion" or "expression" (the library's grouping)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name or any(c.isspace() for c in self.name):
            raise FaceError(f"expression names must be non-empty words, got {self.name!r}")
        if not isinstance(self.parameters, Mapping):
            raise FaceError(f"expression {self.name!r}: parameters must be a mapping name -> value")
        clean = {}
        for name, value in self.parameters.items():
            if not isinstance(name, str) or not name:
                raise FaceError(f"expression {self.name!r}: parameter names must be non-empty strings, got {name!r}")
            clean[name] = v.number(value, f"expression {self.name!r}: {name}")
            if name in AMA_PROCEDURES:
                lo, hi = AMA_PROCEDURES[name]
                if not lo <= clean[name] <= hi:
                    raise FaceError(f"expression {self.name!r}: {name} must lie in [{lo:g}, {hi:g}], got {clean[name]:g}")
        object.__setattr__(self, "parameters", MappingProxyType(clean))

    def scaled(self, intensity: float) -> dict:
        """{parameter: value * intensity}."""
        return {k: x * intensity for k, x in self.parameters.items()}

    def renamed(self, name: str) -> "Expression":
        """The same expression (parameters and kind) under another name."""
        return Expression(name, self.parameters, self.kind)

    @classmethod
    def from_values(cls, name: str, values: Mapping, kind: str = "expression") -> "Expression":
        """An expression from current parameter values (e.g. the dials), dropping zeros."""
        return cls(name, {k: x for k, x in dict(values).items() if x != 0}, kind)

    def __eq__(self, other):
        return isinstance(other, Expression) and (self.name, dict(self.parameters), self.kind) == (
            other.name, dict(other.parameters), other.kind)

    def __hash__(self):
        return hash((self.name, tuple(sorted(self.parameters.items()))))


def clamp(values: Mapping, ranges: Mapping | None = None) -> dict:
    """Each value clamped to its range (AMA ranges by default; other names pass unchanged)."""
    ranges = AMA_PROCEDURES if ranges is None else ranges
    out = {}
    for name, x in values.items():
        if name in ranges:
            lo, hi = ranges[name]
            x = min(max(x, lo), hi)
        out[name] = x
    return out


def blend(weighted, name: str = "blend", ranges: Mapping | None = None) -> Expression:
    """The weighted sum of expressions, clamped: ``blend([(smile, 0.7), (surprise, 0.5)])``."""
    total: dict[str, float] = {}
    for expression, weight in weighted:
        if not isinstance(expression, Expression):
            raise FaceError(f"blend takes (Expression, weight) pairs, got {expression!r}")
        weight = v.number(weight, f"weight of {expression.name!r}")
        for k, x in expression.parameters.items():
            total[k] = total.get(k, 0.0) + weight * x
    return Expression(name, clamp(total, ranges))


def interpolate_values(a: Mapping, b: Mapping, l: float) -> dict:
    """{parameter: a + l (b - a)} over the parameters of either (absent = 0)."""
    names = list(dict.fromkeys([*a, *b]))
    return {k: a.get(k, 0.0) + l * (b.get(k, 0.0) - a.get(k, 0.0)) for k in names}


def _library_path():
    return resources_folder() / "expressions.json"


_LIBRARY: dict | None = None


def _load_library() -> dict:
    global _LIBRARY
    if _LIBRARY is None:
        path = _library_path()
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise FaceError(f"cannot read the expression library {path}: {exc}") from None
        try:
            expressions = {}
            for kind in ("phonemes", "emotions"):
                for name, params in data[kind].items():
                    expressions[name] = Expression(name, params, kind[:-1])
            arpabet = {k: str(x) for k, x in data["arpabet"].items()}
        except (KeyError, AttributeError, TypeError) as exc:
            raise FaceError(f"the expression library {path} is malformed ({exc})") from None
        unknown = sorted(set(arpabet.values()) - set(expressions))
        if unknown:
            raise FaceError(f"the expression library maps phonemes onto unknown expressions {unknown}")
        _LIBRARY = {"expressions": expressions, "arpabet": arpabet}
    return _LIBRARY


def expression_library(actor=None) -> dict:
    """{name: Expression}: the default library (a fresh dict), with an actor's own expressions
    (``actor.expressions``) added over it."""
    library = dict(_load_library()["expressions"])
    if actor is not None:
        for name, params in actor.expressions.items():
            kind = library[name].kind if name in library else "expression"
            library[name] = Expression(name, params, kind)
    return library


def arpabet_map() -> dict:
    """{ARPAbet phoneme (no stress digit): library mouth shape}."""
    return dict(_load_library()["arpabet"])
