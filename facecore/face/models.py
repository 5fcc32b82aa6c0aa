"""The three MediaPipe face models (TFLite, run with LiteRT), as functions over pictures.

``resources/models/mediapipe-face/`` holds the files (Apache-2.0, see its LICENSE and
SOURCE.md). Each interpreter is built once per process, on first use, with one thread (the
machine's other core stays free; a call takes a few milliseconds).

- ``detect_faces(image)``: BlazeFace short range on a (128, 128, 3) picture;
- ``face_mesh(image)``: Face Mesh on a (192, 192, 3) face crop: 468 points and a presence score;
- ``iris(image)``: the iris model on a (64, 64, 3) crop of one eye: 71 eye-contour points and
  5 iris points (centre first).

Pictures are float RGB in [0, 1], row 0 at the top; coordinates come back in the picture's
pixels (u right, v down).
"""
from __future__ import annotations

import functools
import logging
import threading
from pathlib import Path

import numpy as np

from ..errors import FaceError
from ..resources import resources_folder

log = logging.getLogger(__name__)

_LOCK = threading.Lock()  # an interpreter is not thread-safe; the app detects in a worker thread
MODELS = {"landmark": "face_landmark.tflite", "detector": "face_detection_short_range.tflite",
          "iris": "iris_landmark.tflite"}


def models_folder() -> Path:
    """resources/models/mediapipe-face."""
    return resources_folder() / "models" / "mediapipe-face"


@functools.lru_cache(maxsize=None)
def _interpreter(kind: str):
    path = models_folder() / MODELS[kind]
    if not path.exists():
        raise FaceError(f"the face model {path} is missing: reinstall Human Factory's resources")
    try:
        from ai_edge_litert.interpreter import Interpreter
    except ImportError as exc:  # a dependency of the project; say what to install
        raise FaceError("face detection needs the 'ai-edge-litert' package (pip install ai-edge-litert)") from exc
    interpreter = Interpreter(model_path=str(path), num_threads=1)
    interpreter.allocate_tensors()
    return interpreter


def _run(kind: str, image: np.ndarray) -> dict[str, np.ndarray]:
    """Outputs by name of one model call on a (1, S, S, 3) float32 input."""
    with _LOCK:
        interpreter = _interpreter(kind)
        interpreter.set_tensor(interpreter.get_input_details()[0]["index"], image[None].astype(np.float32))
        interpreter.invoke()
        return {d["name"]: np.array(interpreter.get_tensor(d["index"])) for d in interpreter.get_output_details()}


def _check(image: np.ndarray, size: int, name: str) -> np.ndarray:
    image = np.asarray(image, dtype=np.float32)
    if image.shape != (size, size, 3):
        raise FaceError(f"{name} takes a ({size}, {size}, 3) picture, got {image.shape}")
    return image


@functools.lru_cache(maxsize=1)
def _anchors() -> np.ndarray:
    """(896, 2) BlazeFace anchor centres in [0, 1]: MediaPipe's SSD scheme for the short-range
    model (strides 8, 16, 16, 16; two anchors per cell and layer; fixed size 1)."""
    centres = []
    for stride, per_cell in ((8, 2), (16, 6)):  # layers of equal stride share their grid
        cells = 128 // stride
        y, x = np.meshgrid(np.arange(cells), np.arange(cells), indexing="ij")
        grid = np.stack([(x.ravel() + 0.5) / cells, (y.ravel() + 0.5) / cells], axis=1)
        centres.append(np.repeat(grid, per_cell, axis=0))
    return np.concatenate(centres)


def detect_faces(image: np.ndarray, min_score: float = 0.5) -> list[dict]:
    """Faces on a (128, 128, 3) picture, best first, after non-maximum suppression.

    Each is a dict: ``score`` float in (0, 1); ``box`` (4,) u_min, v_min, u_max, v_max in
    pixels; ``keypoints`` (6, 2) pixels: the person's right eye, left eye, nose tip, mouth,
    right ear, left ear.
    """
    image = _check(image, 128, "the face detector")
    out = _run("detector", image * 2.0 - 1.0)
    raw = out["regressors"][0]
    logits = np.clip(out["classificators"][0, :, 0].astype(np.float64), -100, 100)
    score = 1.0 / (1.0 + np.exp(-logits))
    anchors = _anchors() * 128.0
    centre = raw[:, :2] + anchors
    half = 0.5 * raw[:, 2:4]
    boxes = np.concatenate([centre - half, centre + half], axis=1)
    keypoints = raw[:, 4:16].reshape(-1, 6, 2) + anchors[:, None, :]
    passing = np.flatnonzero(score >= min_score)
    order = passing[np.argsort(-score[passing])]
    found = []
    for k in order:  # at most a few candidates pass the score: suppression is over those only
        if all(_iou(boxes[k], f["box"]) < 0.3 for f in found):
            found.append({"score": float(score[k]), "box": boxes[k], "keypoints": keypoints[k]})
    return found


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    lo = np.maximum(a[:2], b[:2])
    hi = np.minimum(a[2:], b[2:])
    inter = float(np.prod(np.clip(hi - lo, 0, None)))
    union = float(np.prod(a[2:] - a[:2]) + np.prod(b[2:] - b[:2])) - inter
    return inter / union if union > 0 else 0.0


def face_mesh(image: np.ndarray) -> tuple[np.ndarray, float]:
    """Face Mesh on a (192, 192, 3) crop: (468, 3) points (u, v pixels of the crop, z relative
    depth in the same scale, smaller = nearer the camera) and the face-presence probability."""
    image = _check(image, 192, "the face landmark model")
    out = _run("landmark", image)
    points = out["conv2d_21"].reshape(468, 3).astype(np.float64)
    presence = 1.0 / (1.0 + np.exp(-float(np.clip(out["conv2d_31"].ravel()[0], -100, 100))))
    return points, presence


def iris(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The iris model on a (64, 64, 3) eye crop: (71, 3) eye contour and brow points and (5, 3)
    iris points (centre first), u, v in the crop's pixels."""
    image = _check(image, 64, "the iris model")
    out = _run("iris", image)
    return (out["output_eyes_contours_and_brows"].reshape(71, 3).astype(np.float64),
            out["output_iris"].reshape(5, 3).astype(np.float64))
