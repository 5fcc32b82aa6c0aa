"""facecore: the headless model of Human Factory.

Actors (face meshes), region selection, local transformations, edit history and project
files, the parametric head generator and the built-in actors (ICT-FaceKit's head, its face
space ``fc.FaceSpace``, the Lee Perry-Smith scan); shape interpolation (grids, morphs,
composition); facial animation (AMA parameters, expressions, scripts, speech, inbetween
actors, lip sync from recorded voice, ARKit captures, export). Rendering (``fc.render``) loads
VTK only when called. No Qt, no VTK: scriptable
and testable anywhere. ``import facecore as fc``.

Importing facecore first runs BLAS (OpenBLAS) on one thread unless OPENBLAS_NUM_THREADS is
already set: see ``_threads``.
"""
from . import _threads  # noqa: F401, I001  (before numpy loads OpenBLAS)
from ._lazy import lazy_exports

# Each name is imported from its module on first use (facecore._lazy.lazy_exports): the editor's
# window needs a few of them before it shows, and importing all of them (the correspondence,
# the face detection, speech, export) cost a third of its start. fc.<submodule> imports it too.
_EXPORTS = {
    ".actor": ("Actor",),
    ".animation.procedures": ("AMA_PROCEDURES", "apply_parameters", "basic_parameters"),
    ".animation.rig": ("BASIC_PARAMETERS", "RIG_LANDMARKS", "RIG_REGIONS", "RigProblem", "auto_rig",
                       "validate_rig"),
    ".animation.inbetween": ("ActorBlend", "inbetween_actor", "inbetween_script"),
    ".animation.expression": ("Expression", "expression_library"),
    ".animation.keys": ("Key",),
    ".animation.playback": ("Player", "render_frame"),
    ".animation.script": ("Script",),
    ".animation.sound": ("Sound",),
    ".animation.lipsync": ("speech_from_audio",),
    ".animation.speech": ("speech_track",),
    ".animation.arkit": ("ARKIT_BLENDSHAPES",),
    ".animation.export": ("export_gltf", "export_point_cache"),
    ".animation.livelink": ("import_arkit", "read_live_link_csv"),
    ".builtin": ("builtin_actor", "builtin_actors"),
    ".errors": ("FaceError",),
    ".face.detect": ("FaceLandmarks", "detect_landmarks"),
    ".face.frame": ("Similarity", "normalize_face"),
    ".face.head": ("crop_head", "head_region"),
    ".facespace": ("FaceSpace",),
    ".files.meshes": ("load_actor", "save_actor"),
    ".files.project": ("SUFFIX as PROJECT_SUFFIX", "Project", "load_project", "save_project"),
    ".generator": ("Conformation", "generate_face"),
    ".interpolation.bands": ("BANDS", "band_levels", "face_bands"),
    ".interpolation.correspondence": ("Correspondence", "correspond"),
    ".interpolation.grid": ("Grid", "generate_grid", "grid_error"),
    ".interpolation.grid_morph": ("GridMorph", "compose_grid", "correspondence", "inbetween"),
    ".interpolation.morph": ("Morph", "compose"),
    ".interpolation.planes": ("Plane", "parallel_planes", "radial_planes"),
    ".interpolation.profiles": ("Profile", "profiles"),
    ".landmarks": ("estimate_landmarks",),
    ".operations": ("Operation", "adapt_operation", "apply_operation", "apply_recipe", "apply_transform", "record",
                    "replay"),
    ".regions": ("Region",),
    ".selection": ("evaluate_selection", "grow_region", "mirror_region", "select_box", "select_circle",
                   "select_connected", "select_hue", "select_landmarks", "select_region", "select_sphere",
                   "select_vertices", "shrink_region", "soften", "symmetry_map"),
    ".transforms": ("TRANSFORMS", "ease", "guided_translation", "percentage_to_vertex", "scale_to_plane",
                    "variable_translation"),
}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__version__ = "0.1.0"


def render(subject, script, path, **options):
    """Render a script into a video, GIF or PNG sequence offscreen (see
    ``facecore.rendering.render``; VTK is loaded on the first call, never on import)."""
    from .rendering import render as _render

    return _render(subject, script, path, **options)


__all__ = [
    "ARKIT_BLENDSHAPES", "FaceSpace", "import_arkit", "read_live_link_csv",
    "AMA_PROCEDURES", "ActorBlend", "BASIC_PARAMETERS", "Expression", "Key", "Player", "RIG_LANDMARKS", "RIG_REGIONS",
    "Script", "Sound", "apply_parameters", "auto_rig", "basic_parameters", "export_gltf", "export_point_cache",
    "expression_library", "inbetween_actor", "inbetween_script", "render", "render_frame", "speech_from_audio", "speech_track",
    "RigProblem", "validate_rig",
    "BANDS", "Correspondence", "GridMorph", "PROJECT_SUFFIX", "band_levels", "compose_grid", "correspond",
    "Actor", "Conformation", "FaceError", "FaceLandmarks", "Similarity", "crop_head", "detect_landmarks",
    "head_region", "normalize_face", "Grid", "Morph", "Operation", "Plane", "Profile", "Project", "Region",
    "TRANSFORMS", "compose", "correspondence", "estimate_landmarks", "face_bands", "generate_grid", "grid_error",
    "inbetween", "parallel_planes", "profiles", "radial_planes",
    "adapt_operation", "apply_operation", "apply_recipe", "apply_transform", "builtin_actor", "builtin_actors",
    "ease", "evaluate_selection", "generate_face", "grow_region", "guided_translation", "load_actor",
    "load_project", "mirror_region", "percentage_to_vertex", "record", "replay", "save_actor", "save_project",
    "scale_to_plane", "select_box", "select_circle", "select_connected", "select_hue", "select_landmarks", "select_region",
    "select_sphere", "select_vertices", "shrink_region", "soften", "symmetry_map", "variable_translation",
]

