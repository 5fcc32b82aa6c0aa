"""Facial animation, the design's three levels: parameters (AMA procedures on a rigged actor),
expressions (phonemes, emotions) and scripts (keys on tracks, inbetweened), plus actors
interpolated at every level, speech, and export."""
from .expression import Expression, arpabet_map, blend, expression_library
from .inbetween import ActorBlend, BlendedScript, inbetween_actor, inbetween_script
from .keys import INTERPOLATIONS, Key, evaluate_track
from .playback import Player, render_frame
from .procedures import (
           AMA_PROCEDURES,
           apply_parameters,
           basic_parameters,
           parameter_ranges,
)
from .rig import BASIC_PARAMETERS, RIG_LANDMARKS, RIG_REGIONS, auto_rig, validate_rig
from .script import Script, script_from_json, script_to_json
from .speech import phonemes, speech_track

__all__ = ["AMA_PROCEDURES", "ActorBlend", "BASIC_PARAMETERS", "BlendedScript", "Expression", "INTERPOLATIONS",
           "Key", "Player", "RIG_LANDMARKS", "RIG_REGIONS", "Script", "apply_parameters", "arpabet_map",
           "auto_rig", "basic_parameters", "blend", "evaluate_track", "expression_library", "inbetween_actor",
           "inbetween_script", "parameter_ranges", "phonemes", "render_frame", "script_from_json", "script_to_json",
           "speech_track", "validate_rig"]
