"""Facial animation, the design's three levels: parameters (AMA procedures on a rigged actor),
expressions (phonemes, emotions) and scripts (keys on tracks, inbetweened), plus actors
interpolated at every level, speech, and export."""
from .._lazy import lazy_exports

# imported on first use (facecore._lazy.lazy_exports): a slider panel needs the procedures'
# table, not the inbetweens, lip sync or export
__getattr__, __dir__ = lazy_exports(__name__, {
    ".expression": ("Expression", "arpabet_map", "blend", "expression_library"),
    ".inbetween": ("ActorBlend", "BlendedScript", "inbetween_actor", "inbetween_script"),
    ".keys": ("INTERPOLATIONS", "Key", "evaluate_track"),
    ".lipsync": ("Phone", "align", "phone_keys", "recognise", "speech_from_audio"),
    ".playback": ("Player", "render_frame"),
    ".procedures": ("AMA_PROCEDURES", "apply_parameters", "basic_parameters", "parameter_ranges"),
    ".rig": ("BASIC_PARAMETERS", "RIG_LANDMARKS", "RIG_REGIONS", "RigProblem", "auto_rig", "validate_rig"),
    ".script": ("Script", "script_from_json", "script_to_json"),
    ".sound": ("Sound", "envelope", "mix"),
    ".speech": ("phonemes", "speech_track"),
})

__all__ = ["AMA_PROCEDURES", "ActorBlend", "BASIC_PARAMETERS", "BlendedScript", "Expression", "INTERPOLATIONS",
           "Key", "Phone", "Player", "RIG_LANDMARKS", "RIG_REGIONS", "Script", "Sound", "align", "apply_parameters", "arpabet_map",
           "auto_rig", "basic_parameters", "blend", "envelope", "evaluate_track", "expression_library", "inbetween_actor",
           "inbetween_script", "mix", "parameter_ranges", "phone_keys", "phonemes", "recognise", "render_frame", "script_from_json", "script_to_json",
           "speech_from_audio", "speech_track", "validate_rig",
           "RigProblem"]
