"""facecore: the headless model of Human Factory.

Actors (face meshes), region selection, local transformations, edit history and project
files, the parametric head generator and the built-in actors. No Qt, no VTK: scriptable
and testable anywhere. ``import facecore as fc``.
"""
from .actor import Actor
from .builtin import builtin_actor, builtin_actors
from .errors import FaceError
from .generator import Conformation, generate_face
from .grid import Grid, generate_grid, grid_error
from .landmarks import estimate_landmarks
from .meshio import load_actor, save_actor
from .morph import Morph, compose, correspondence, face_bands, inbetween
from .operations import (Operation, adapt_operation, apply_operation, apply_recipe, apply_transform, record,
                         replay)
from .planes import Plane, parallel_planes, radial_planes
from .profiles import Profile, profiles
from .project import Project, load_project, save_project
from .regions import Region
from .selection import (evaluate_selection, grow_region, mirror_region, select_box, select_circle, select_hue,
                        select_connected, select_landmarks, select_region, select_sphere, select_vertices, shrink_region,
                        symmetry_map)
from .transforms import (TRANSFORMS, ease, guided_translation, percentage_to_vertex, scale_to_plane,
                         variable_translation)

__version__ = "0.1.0"

__all__ = [
    "Actor", "Conformation", "FaceError", "Grid", "Morph", "Operation", "Plane", "Profile", "Project", "Region",
    "TRANSFORMS", "compose", "correspondence", "estimate_landmarks", "face_bands", "generate_grid", "grid_error",
    "inbetween", "parallel_planes", "profiles", "radial_planes",
    "adapt_operation", "apply_operation", "apply_recipe", "apply_transform", "builtin_actor", "builtin_actors",
    "ease", "evaluate_selection", "generate_face", "grow_region", "guided_translation", "load_actor",
    "load_project", "mirror_region", "percentage_to_vertex", "record", "replay", "save_actor", "save_project",
    "scale_to_plane", "select_box", "select_circle", "select_connected", "select_hue", "select_landmarks", "select_region",
    "select_sphere", "select_vertices", "shrink_region", "symmetry_map", "variable_translation",
]
