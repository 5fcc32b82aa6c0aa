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
from .actor import Actor
from .animation import (
    AMA_PROCEDURES,
    BASIC_PARAMETERS,
    RIG_LANDMARKS,
    RIG_REGIONS,
    ActorBlend,
    Expression,
    Key,
    Player,
    RigProblem,
    Script,
    Sound,
    apply_parameters,
    auto_rig,
    basic_parameters,
    expression_library,
    inbetween_actor,
    inbetween_script,
    render_frame,
    speech_from_audio,
    speech_track,
    validate_rig,
)
from .animation.arkit import ARKIT_BLENDSHAPES
from .animation.export import export_gltf, export_point_cache
from .animation.livelink import import_arkit, read_live_link_csv
from .builtin import builtin_actor, builtin_actors
from .errors import FaceError
from .face import FaceLandmarks, Similarity, crop_head, detect_landmarks, head_region, normalize_face
from .facespace import FaceSpace
from .files.meshes import load_actor, save_actor
from .files.project import SUFFIX as PROJECT_SUFFIX
from .files.project import Project, load_project, save_project
from .generator import Conformation, generate_face
from .interpolation.bands import BANDS, band_levels, face_bands
from .interpolation.correspondence import Correspondence, correspond
from .interpolation.grid import Grid, generate_grid, grid_error
from .interpolation.grid_morph import GridMorph, compose_grid, correspondence, inbetween
from .interpolation.morph import Morph, compose
from .interpolation.planes import Plane, parallel_planes, radial_planes
from .interpolation.profiles import Profile, profiles
from .landmarks import estimate_landmarks
from .operations import (
    Operation,
    adapt_operation,
    apply_operation,
    apply_recipe,
    apply_transform,
    record,
    replay,
)
from .regions import Region
from .selection import (
    evaluate_selection,
    grow_region,
    mirror_region,
    select_box,
    select_circle,
    select_connected,
    select_hue,
    select_landmarks,
    select_region,
    select_sphere,
    select_vertices,
    shrink_region,
    soften,
    symmetry_map,
)
from .transforms import (
    TRANSFORMS,
    ease,
    guided_translation,
    percentage_to_vertex,
    scale_to_plane,
    variable_translation,
)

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


def __getattr__(name):
    # fc.batch is imported on first use: the batch engine is not needed to use the model
    if name == "batch":
        import importlib

        return importlib.import_module(".batch", __name__)
    raise AttributeError(f"module 'facecore' has no attribute {name!r}")
