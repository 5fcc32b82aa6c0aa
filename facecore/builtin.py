"""The built-in actors: faces made by the project's own generator, stored in resources/."""
from __future__ import annotations

from pathlib import Path

from .actor import Actor
from .errors import FaceError
from .files.project import Project, load_project, save_project
from .generator import generate_face
from .resources import resources_folder

# conformation of each built-in actor; resources/actors/<name>.hfp is generate_face(**these)
PRESETS: dict[str, dict] = {
    "ada": dict(
        name="ada", vertices=8000, head_width=146.0, head_height=222.0, head_depth=188.0,
        jaw_width=0.85, chin_width=0.85, chin_prominence=0.9, cheekbones=1.25, cheek_fullness=1.1,
        brow_ridge=0.5, nose_length=47.0, nose_width=30.0, nose_projection=19.0, nose_bridge=0.8,
        eye_spacing=63.0, eye_size=1.08, eye_tilt=3.0, mouth_width=48.0, upper_lip=1.25, lower_lip=1.25,
        ear_size=0.9, neck_width=0.9, hair=1.0, jaw_max=21.0, eye_vertical_max=29.0, eye_horizontal_max=36.0,
        skin=(0.93, 0.76, 0.66), lips=(0.78, 0.30, 0.36), iris=(0.22, 0.48, 0.70),
        hair_color=(0.45, 0.26, 0.12), brow_color=(0.35, 0.20, 0.10),
    ),
    "bruno": dict(
        name="bruno", vertices=20000, head_width=158.0, head_height=238.0, head_depth=202.0,
        jaw_width=1.25, chin_width=1.2, chin_prominence=1.35, cheekbones=0.8, cheek_fullness=0.8,
        brow_ridge=1.7, nose_length=57.0, nose_width=38.0, nose_projection=25.0, nose_bridge=1.4,
        eye_spacing=66.0, eye_size=0.92, eye_tilt=0.5, mouth_width=54.0, upper_lip=0.8, lower_lip=0.95,
        ear_size=1.1, neck_width=1.15, hair=0.85, jaw_max=24.0, eye_vertical_max=34.0, eye_horizontal_max=40.0,
        skin=(0.72, 0.52, 0.40), lips=(0.58, 0.33, 0.30), iris=(0.36, 0.22, 0.10),
        hair_color=(0.10, 0.08, 0.07), brow_color=(0.10, 0.08, 0.07),
    ),
}


def builtin_actors() -> list[str]:
    """Names of the built-in actors."""
    return list(PRESETS)


def builtin_actor(name: str) -> Actor:
    """A built-in actor, read from resources/actors/<name>.hfp."""
    if name not in PRESETS:
        raise FaceError(f"no built-in actor {name!r}; the built-in actors are {', '.join(PRESETS)}")
    path = resources_folder() / "actors" / f"{name}.hfp"
    if not path.exists():
        raise FaceError(f"built-in actor file {path} is missing: run 'python -m facecore build-builtins'")
    return load_project(path).actors[name]


def build_builtins(folder: Path | None = None) -> list[Path]:
    """Generate every built-in actor into resources/actors/ (what ships in the repository)."""
    folder = Path(folder) if folder else resources_folder() / "actors"
    folder.mkdir(parents=True, exist_ok=True)
    return [save_project(Project([generate_face(**preset)]), folder / f"{name}.hfp")
            for name, preset in PRESETS.items()]
