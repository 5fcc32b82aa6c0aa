"""Facial animation, the design's three levels: parameters (AMA procedures on a rigged actor),
expressions (phonemes, emotions) and scripts (keys on tracks, inbetweened), plus actors
interpolated at every level, speech, and export."""
from .expression import Expression, arpabet_map, blend, expression_library
from .inbetween import ActorBlend, BlendedScript, inbetween_actor, inbetween_script
from .keys import INTERPOLATIONS, Key, evaluate_track
from .lipsync import Phone, align, phone_keys, recognise, speech_from_audio
from .playback import Player, render_frame
from .procedures import (
           AMA_PROCEDURES,
           apply_parameters,
           basic_parameters,
           parameter_ranges,
)
from .rig import BASIC_PARAMETERS, RIG_LANDMARKS, RIG_REGIONS, RigProblem, auto_rig, validate_rig
from .script import Script, script_from_json, script_to_json
from .sound import Sound, envelope, mix
from .speech import phonemes, speech_track

__all__ = ["AMA_PROCEDURES", "ActorBlend", "BASIC_PARAMETERS", "BlendedScript", "Expression", "INTERPOLATIONS",
           "Key", "Phone", "Player", "RIG_LANDMARKS", "RIG_REGIONS", "Script", "Sound", "align", "apply_parameters", "arpabet_map",
           "auto_rig", "basic_parameters", "blend", "envelope", "evaluate_track", "expression_library", "inbetween_actor",
           "inbetween_script", "mix", "parameter_ranges", "phone_keys", "phonemes", "recognise", "render_frame", "script_from_json", "script_to_json",
           "speech_from_audio", "speech_track", "validate_rig",
           "RigProblem"]
