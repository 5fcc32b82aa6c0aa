"""Facial animation (design: parameters, expressions, scripts). Work in progress: keys, their
inbetweening, and scripts of tracks so far."""
from .keys import INTERPOLATIONS, Key, evaluate_track
from .script import Script

__all__ = ["INTERPOLATIONS", "Key", "Script", "evaluate_track"]
