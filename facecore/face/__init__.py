"""Face understanding: where the face is on a mesh, which way it looks, and its size.

``detect_landmarks`` places MediaPipe Face Mesh's 468 landmarks on an actor's surface
(``detect``), rendering it with a numpy rasteriser (``raster``) and running MediaPipe's
TFLite models (``models``); ``mediapipe`` holds the documented index groups and the 68-point
map; ``picture`` draws the result.
"""
from .._lazy import lazy_exports

# imported on first use (facecore._lazy.lazy_exports): the detection's models and rasteriser
# load when a face is first looked for, not with facecore
__getattr__, __dir__ = lazy_exports(__name__, {
    ".detect": ("VIEWS", "FaceLandmarks", "detect_landmarks"),
    ".head": ("crop_head", "head_region"),
    ".frame": ("UNITS", "Similarity", "detect_unit", "face_similarity", "normalize_face"),
    ".mediapipe": ("GROUPS", "MULTIPIE_68"),
})

__all__ = ["GROUPS", "MULTIPIE_68", "UNITS", "VIEWS", "FaceLandmarks", "Similarity", "detect_landmarks", "detect_unit",
           "face_similarity", "normalize_face", "crop_head", "head_region"]
