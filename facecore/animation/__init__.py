"""Facial animation (design: parameters, expressions, scripts). Work in progress: keys and
their inbetweening so far."""
from .keys import INTERPOLATIONS, Key, evaluate_track

__all__ = ["INTERPOLATIONS", "Key", "evaluate_track"]
