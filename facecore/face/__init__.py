"""Face understanding: where the face is on a mesh, which way it looks, and its size.

``detect_landmarks`` places MediaPipe Face Mesh's 468 landmarks on an actor's surface
(``detect``), rendering it with a numpy rasteriser (``raster``) and running MediaPipe's
TFLite models (``models``); ``mediapipe`` holds the documented index groups and the 68-point
map; ``picture`` draws the result.
"""
from .detect import VIEWS, FaceLandmarks, detect_landmarks
from .head import crop_head, head_region
from .frame import UNITS, Similarity, detect_unit, face_similarity, normalize_face
from .mediapipe import GROUPS, MULTIPIE_68

__all__ = ["GROUPS", "MULTIPIE_68", "UNITS", "VIEWS", "FaceLandmarks", "Similarity", "detect_landmarks", "detect_unit",
           "face_similarity", "normalize_face", "crop_head", "head_region"]
