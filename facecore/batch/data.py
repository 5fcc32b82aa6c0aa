"""The versions of facecore's own data an item uses, for the manifest's checksums.

An item's result depends on more than its input files: on the built-in template it is fitted
with, the face space it is drawn from, the expression library and the landmark models. Those
live in resources/ (``facecore.resources.resources_folder``) and change when the built-ins are
rebuilt, so an item names them among its inputs as ``data:NAME`` and the manifest records the
checksum of the files behind NAME: ``--resume`` redoes the items whose data changed, and only
those. The checksum covers the files' names (relative to resources/) and bytes, not where
resources/ is, so moving an installation does not redo a job.

Names: ``builtin:NAME`` (a built-in actor), ``facespace`` (ICT's face space), ``expressions``
(the expression library), ``landmarks`` (the face detector and landmark models).
"""
from __future__ import annotations

import hashlib
from pathlib import Path

from ..errors import FaceError
from ..resources import resources_folder
from .manifest import file_checksum

PREFIX = "data:"
_ICT = ("actors/ict.hfp", "ict/ict.npz")                       # the neutral head and its 57 shapes
_FACESPACE = _ICT + ("ict/identity_modes.npy",)
_ICT_PEOPLE = _FACESPACE + ("ict/paint.npz",)                  # nora, omar: weights and paint on ict
_LANDMARKS = ("models/mediapipe-face/face_detection_short_range.tflite", "models/mediapipe-face/face_landmark.tflite",
              "models/mediapipe-face/iris_landmark.tflite", "models/mediapipe-face/canonical_points.npy")


def data_files(name: str) -> tuple[str, ...]:
    """The files (relative to resources/) behind data NAME (see the module docstring)."""
    from ..builtin import ICT_PEOPLE, builtin_actors

    if name == "facespace":
        return _FACESPACE
    if name == "expressions":
        return ("expressions.json",)
    if name == "landmarks":
        return _LANDMARKS
    if name.startswith("builtin:"):
        actor = name.removeprefix("builtin:")
        if actor == "ict":
            return _ICT
        if actor in ICT_PEOPLE:
            return _ICT_PEOPLE
        if actor in builtin_actors():
            return (f"actors/{actor}.hfp",)
    raise FaceError(f"no facecore data named {name!r}")


def data_checksum(name: str) -> str:
    """sha256 over the names and bytes of the files behind data NAME."""
    root = resources_folder()
    digest = hashlib.sha256(name.encode())
    for relative in data_files(name):
        path = Path(root) / relative
        try:
            digest.update(f"\0{relative}\0{file_checksum(path)}".encode())
        except OSError as exc:
            raise FaceError(f"facecore data {relative} cannot be read ({exc.strerror or exc}): "
                            f"run 'python -m facecore build-builtins'") from None
    return digest.hexdigest()


def input_checksum(entry: str) -> str:
    """The checksum of one item input: ``data:NAME`` (facecore's data) or a file path."""
    if entry.startswith(PREFIX):
        return data_checksum(entry.removeprefix(PREFIX))
    try:
        return file_checksum(entry)
    except OSError as exc:
        raise FaceError(f"cannot read input {entry}: {exc.strerror or exc}") from None
