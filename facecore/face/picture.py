"""A picture of detected landmarks drawn on the face (``facecore landmarks --picture``).

Rendered by the numpy rasteriser, so it needs no display. Points on the face are drawn in
green, points whose hit is not trustworthy (``on_face`` false) in red, the lid and lip
contours joined in yellow and the iris centres in cyan.
"""
from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from ..actor import Actor
from ..files.atomic import atomic_write
from .detect import FaceLandmarks, _Scene
from .raster import Camera

_CONTOURS = ("right_upper_lid", "right_lower_lid", "left_upper_lid", "left_lower_lid", "outer_upper_lip",
             "outer_lower_lip", "inner_upper_lip", "inner_lower_lip", "right_brow", "left_brow", "jaw_line",
             "nose_bridge")


def _dots(image: np.ndarray, pixels: np.ndarray, color, radius: float) -> None:
    size = image.shape[0]
    r = int(np.ceil(radius))
    offsets = np.array([(dx, dy) for dy in range(-r, r + 1) for dx in range(-r, r + 1) if dx * dx + dy * dy <= radius ** 2])
    spots = (np.floor(pixels).astype(np.int64)[:, None, :] + offsets[None]).reshape(-1, 2)
    spots = spots[(spots >= 0).all(axis=1) & (spots < size).all(axis=1)]
    image[spots[:, 1], spots[:, 0]] = color


def _lines(image: np.ndarray, pixels: np.ndarray, color) -> None:
    a, b = pixels[:-1], pixels[1:]
    steps = np.linspace(0.0, 1.0, 24)[None, :, None]
    _dots(image, (a[:, None] + steps * (b - a)[:, None]).reshape(-1, 2), color, 0.7)


def landmark_picture(actor: Actor, landmarks: FaceLandmarks, size: int = 768) -> np.ndarray:
    """(size, size, 3) uint8 RGB: the face as the detector saw it, with the landmarks drawn."""
    cam = landmarks.camera
    camera = Camera(cam.rotation, cam.center, cam.half_width, int(size))
    image = _Scene(actor, landmarks.rendered).render(camera).image.copy()
    scale = size / cam.size
    pixels = landmarks.pixels * scale
    for name in _CONTOURS:
        _lines(image, pixels[landmarks.groups[name]], (1.0, 0.9, 0.1))
    radius = max(1.0, size / 400)
    _dots(image, pixels[landmarks.on_face], (0.1, 0.9, 0.2), radius)
    _dots(image, pixels[~landmarks.on_face], (1.0, 0.1, 0.1), radius)
    _dots(image, camera.project(landmarks.iris)[:, :2], (0.1, 0.9, 1.0), 2.5 * radius)
    return np.round(np.clip(image, 0, 1) * 255).astype(np.uint8)


def png_bytes(image: np.ndarray) -> bytes:
    """A (H, W, 3) uint8 picture as PNG file bytes (no imaging library needed)."""
    h, w, _ = image.shape
    raw = b"".join(b"\x00" + image[row].tobytes() for row in range(h))  # filter 0 per row

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def save_landmark_picture(actor: Actor, landmarks: FaceLandmarks, path, size: int = 768) -> Path:
    """Write ``landmark_picture`` as a PNG file (atomically)."""
    return atomic_write(Path(path), png_bytes(landmark_picture(actor, landmarks, size)))
