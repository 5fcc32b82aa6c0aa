"""Conformation parameters of the parametric head generator (in the spirit of Parke's).

Lengths are millimetres; the ``*_scale`` and prominence values are factors around 1.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from ..errors import FaceError


@dataclass(frozen=True)
class Conformation:
    """The parameters of a generated head: lengths in millimetres, shape factors where 1.0 is
    an average face, colours as RGB in 0..1, the animation maxima in degrees."""
    head_width: float = 152.0       # ear to ear at the temples
    head_height: float = 228.0      # chin to crown
    head_depth: float = 194.0       # brow to back of the head
    jaw_width: float = 1.0          # width at the jaw angles
    chin_width: float = 1.0
    chin_prominence: float = 1.0
    cheekbones: float = 1.0         # prominence of the zygomatic arches
    cheek_fullness: float = 1.0
    brow_ridge: float = 1.0
    forehead_slope: float = 1.0
    nose_length: float = 52.0       # nasion to the base of the nose
    nose_width: float = 34.0        # across the nostril wings
    nose_projection: float = 22.0   # how far the tip stands out of the face
    nose_bridge: float = 1.0        # height of the bridge between the eyes
    eye_spacing: float = 64.0       # between the pupils
    eye_size: float = 1.0
    eye_tilt: float = 2.0           # how much higher the outer corner is (mm)
    mouth_width: float = 50.0
    upper_lip: float = 1.0          # thickness factors
    lower_lip: float = 1.0
    ear_size: float = 1.0
    neck_width: float = 1.0
    hair: float = 1.0               # 0 = bald, 1 = a full head of hair
    skin: tuple = (0.87, 0.70, 0.58)
    lips: tuple = (0.72, 0.36, 0.38)
    iris: tuple = (0.25, 0.45, 0.65)
    hair_color: tuple = (0.25, 0.16, 0.10)
    brow_color: tuple = (0.22, 0.14, 0.09)
    jaw_max: float = 22.0           # animation maxima (basic parameters), degrees
    eye_vertical_max: float = 30.0
    eye_horizontal_max: float = 38.0
    vertices: int = 8000            # approximate vertex count of the skin
    name: str = "face"

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "name":
                if not isinstance(value, str):
                    raise FaceError(f"name must be a string, got {value!r}")
            elif f.type == "tuple" or isinstance(value, tuple):
                if len(value) != 3 or not all(isinstance(c, (int, float)) and 0 <= c <= 1 for c in value):
                    raise FaceError(f"{f.name} must be an RGB triple in [0, 1], got {value!r}")
                object.__setattr__(self, f.name, tuple(float(c) for c in value))
            elif f.name == "vertices":
                if not isinstance(value, int) or not 1500 <= value <= 2_000_000:
                    raise FaceError(f"vertices must be a whole number in [1500, 2000000], got {value!r}")
            else:
                if not isinstance(value, (int, float)) or isinstance(value, bool) or value != value:
                    raise FaceError(f"{f.name} must be a number, got {value!r}")
                low, high = LIMITS.get(f.name, (0.4, 2.0))
                if not low <= value <= high:
                    raise FaceError(f"{f.name} must lie in [{low}, {high}], got {value}")

    def as_dict(self) -> dict:
        """{field: value} of every parameter."""
        return asdict(self)

    def animation_maxima(self) -> dict:
        """The basic parameters this conformation sets (the rest default to the face's size)."""
        return {"JAW_MAX": self.jaw_max, "V_MAX": self.eye_vertical_max, "H_MAX": self.eye_horizontal_max}


LIMITS = {
    "head_width": (110.0, 200.0), "head_height": (170.0, 290.0), "head_depth": (150.0, 240.0),
    "nose_length": (36.0, 70.0), "nose_width": (24.0, 48.0), "nose_projection": (10.0, 34.0),
    "eye_spacing": (52.0, 76.0), "eye_tilt": (-4.0, 6.0), "mouth_width": (36.0, 64.0),
    "hair": (0.0, 1.0), "nose_bridge": (0.2, 2.0), "brow_ridge": (0.0, 2.5), "chin_prominence": (0.0, 2.5),
    "cheekbones": (0.0, 2.5), "cheek_fullness": (0.0, 2.5), "ear_size": (0.0, 1.6), "upper_lip": (0.3, 2.0),
    "lower_lip": (0.3, 2.0), "jaw_max": (5.0, 40.0), "eye_vertical_max": (10.0, 50.0),
    "eye_horizontal_max": (10.0, 60.0),
}
