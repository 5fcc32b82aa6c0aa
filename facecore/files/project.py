"""Project files: several actors with their regions, landmarks, colours and history.

A project file is a zip archive:

- ``project.json``: human-readable metadata (format name, schema version, actors, their
  landmarks, region selections, edit history, basic parameters and own expressions);
- ``arrays/<key>.npy``: every array (points, faces, colours, region indices and weights,
  shape targets as the rows they move and their offsets);
- ``blobs/<sha256>``: every ``bytes`` value in the extras (a script's sound files), stored as
  they are and referred to from the JSON as ``{"$bytes": "blobs/<sha256>"}``.

Schema 2 added basic parameters, shape targets and expressions; schema 3 the blobs; schema 4
stores the targets sparse (the rows a target moves and their offsets). Files of schemas 1 to 3
still load.

The archive comment holds a SHA-256 of all the bytes before it, so any damage to the file
(truncation, a flipped byte anywhere) is detected on load. Saving is atomic.
"""
from __future__ import annotations

import hashlib
import io
import json
import zipfile
from pathlib import Path

import numpy as np

from ..actor import Actor
from ..errors import FaceError
from ..operations import Operation
from ..regions import Region
from ..targets import SparseTargets
from .atomic import atomic_write

FORMAT = "human-factory-project"
VERSION = 4
SUFFIX = ".hfp"
_BYTES = "$bytes"
_DIGEST_TAG = b"HF-SHA256:"
_DIGEST_LENGTH = len(_DIGEST_TAG) + 64


class Project:
    """Actors in order, by unique name.

    ``extras`` holds sections added by later subsystems (morphs, scripts) as JSON-able data,
    where ``bytes`` may stand for any value (kept in the file as a member of its own).
    """

    def __init__(self, actors=(), extras: dict | None = None):
        self.actors: dict[str, Actor] = {}
        for actor in actors:
            self.add(actor)
        self.extras = dict(extras or {})

    def add(self, actor: Actor, name: str | None = None) -> Actor:
        """Add an actor under ``name`` (default: its own name); names must be unique."""
        if not isinstance(actor, Actor):
            raise FaceError(f"a project holds Actors, got {type(actor).__name__}")
        name = actor.name if name is None else name
        if not name:
            raise FaceError("an actor in a project needs a name")
        if name in self.actors:
            raise FaceError(f"the project already has an actor named {name!r}")
        if actor.name != name:
            actor = actor.replace(name=name)
        self.actors[name] = actor
        return actor

    def __eq__(self, other):
        return isinstance(other, Project) and list(self.actors) == list(other.actors) and all(
            actors_equal(a, other.actors[n]) for n, a in self.actors.items()) and self.extras == other.extras

    def __repr__(self):
        return f"Project({', '.join(self.actors) or 'no actors'})"


def actors_equal(a: Actor, b: Actor) -> bool:
    """Exact equality of everything an actor holds."""
    return (
        a.name == b.name
        and np.array_equal(a.points, b.points)
        and np.array_equal(a.faces, b.faces)
        and np.array_equal(a.colors, b.colors)
        and dict(a.landmarks) == dict(b.landmarks)
        and list(a.regions) == list(b.regions)
        and all(a.regions[k] == b.regions[k] and a.regions[k].source == b.regions[k].source for k in a.regions)
        and np.array_equal(a.base_points, b.base_points)
        and dict(a.basic_parameters) == dict(b.basic_parameters)
        and {k: dict(x) for k, x in a.expressions.items()} == {k: dict(x) for k, x in b.expressions.items()}
        and list(a.targets) == list(b.targets)
        and all(np.array_equal(a.targets[k], b.targets[k]) for k in a.targets)
        and len(a.history) == len(b.history)
        and all(_op_json(x, {}, "") == _op_json(y, {}, "") and x.region == y.region
                for x, y in zip(a.history, b.history))
    )


# writing ----------------------------------------------------------------------------------
def _region_json(region: Region, arrays: dict, key: str) -> dict:
    arrays[key + ".indices"] = region.indices
    entry = {"indices": key + ".indices", "n_vertices": region.n_vertices, "source": region.source}
    if not region.is_hard:
        arrays[key + ".weights"] = region.weights
        entry["weights"] = key + ".weights"
    return entry


def _op_json(op: Operation, arrays: dict, key: str) -> dict:
    return {"transform": op.transform, "params": dict(op.params), "symmetric": op.symmetric,
            "anchor_points": dict(op.anchor_points), "region": _region_json(op.region, arrays, key + ".region")}


def _actor_json(actor: Actor, arrays: dict, key: str) -> dict:
    arrays[key + ".points"] = actor.points
    arrays[key + ".faces"] = actor.faces
    arrays[key + ".colors"] = actor.colors
    entry = {
        "name": actor.name,
        "points": key + ".points", "faces": key + ".faces", "colors": key + ".colors",
        "landmarks": dict(actor.landmarks),
        "regions": {name: _region_json(r, arrays, f"{key}.region{i}") for i, (name, r) in enumerate(actor.regions.items())},
        "history": [_op_json(op, arrays, f"{key}.op{i}") for i, op in enumerate(actor.history)],
    }
    if actor.history:
        arrays[key + ".base_points"] = actor.base_points
        entry["base_points"] = key + ".base_points"
    entry["basic_parameters"] = dict(actor.basic_parameters)
    entry["expressions"] = {name: dict(values) for name, values in actor.expressions.items()}
    entry["targets"] = {}
    sparse = SparseTargets.from_dense(actor.targets, actor.n_vertices)
    for i, name in enumerate(sparse):
        rows, deltas = sparse.sparse(name)
        arrays[f"{key}.target{i}.rows"], arrays[f"{key}.target{i}.deltas"] = rows, deltas
        entry["targets"][name] = {"rows": f"{key}.target{i}.rows", "deltas": f"{key}.target{i}.deltas"}
    return entry


def _pack(value, blobs: dict):
    """``value`` with every bytes in it replaced by a reference to ``blobs`` {member: bytes}
    (content-addressed: the same sound twice is stored once)."""
    if isinstance(value, (bytes, bytearray)):
        member = "blobs/" + hashlib.sha256(value).hexdigest()
        blobs[member] = bytes(value)
        return {_BYTES: member}
    if isinstance(value, dict):
        return {k: _pack(x, blobs) for k, x in value.items()}
    if isinstance(value, (list, tuple)):
        return [_pack(x, blobs) for x in value]
    return value


def _unpack(value, archive: zipfile.ZipFile):
    if isinstance(value, dict):
        if set(value) == {_BYTES} and isinstance(value[_BYTES], str):
            data = archive.read(value[_BYTES])
            if "blobs/" + hashlib.sha256(data).hexdigest() != value[_BYTES]:
                raise ValueError(f"{value[_BYTES]} does not hold the bytes it names")
            return data
        return {k: _unpack(x, archive) for k, x in value.items()}
    if isinstance(value, list):
        return [_unpack(x, archive) for x in value]
    return value


def project_bytes(project: Project) -> bytes:
    """The project file's bytes (see the module docstring for the layout)."""
    if not isinstance(project, Project):
        raise FaceError(f"project must be a Project, got {type(project).__name__}")
    arrays: dict[str, np.ndarray] = {}
    blobs: dict[str, bytes] = {}
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "actors": [_actor_json(a, arrays, f"actor{i}") for i, a in enumerate(project.actors.values())],
        "extras": _pack(project.extras, blobs),
    }
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as archive:
        archive.writestr("project.json", json.dumps(meta, indent=1))
        for key, array in arrays.items():
            payload = io.BytesIO()
            np.save(payload, np.ascontiguousarray(array), allow_pickle=False)
            archive.writestr(f"arrays/{key}.npy", payload.getvalue())
        for member, data in blobs.items():   # audio is compressed already: stored as it is
            archive.writestr(member, data, compress_type=zipfile.ZIP_STORED)
        archive.comment = b"\0" * _DIGEST_LENGTH
    data = bytearray(buffer.getvalue())
    body = bytes(data[:-_DIGEST_LENGTH])
    data[-_DIGEST_LENGTH:] = _DIGEST_TAG + hashlib.sha256(body).hexdigest().encode()
    return bytes(data)


def save_project(project: Project, path) -> Path:
    """Write the project atomically: a crash during save leaves the previous file intact."""
    return atomic_write(Path(path), project_bytes(project))


# reading ----------------------------------------------------------------------------------
def _fail(path, why: str):
    raise FaceError(f"cannot open project {Path(path).name}: {why}")


def load_project(path) -> Project:
    """Read a project file; a damaged, truncated, newer or non-project file raises FaceError."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise FaceError(f"cannot open project {path.name}: {exc.strerror or exc}") from None
    return project_from_bytes(data, path)


def project_from_bytes(data: bytes, path="project") -> Project:
    """The Project stored in ``data`` (the bytes of a .hfp file); ``path`` names it in errors.
    Checks the checksum at its end before reading anything."""
    if not data.startswith(b"PK"):
        _fail(path, "it is not a Human Factory project (not a zip archive)")
    tail = data[-_DIGEST_LENGTH:]
    if not tail.startswith(_DIGEST_TAG):
        _fail(path, "the file is truncated or damaged (no checksum at its end)")
    if hashlib.sha256(data[:-_DIGEST_LENGTH]).hexdigest().encode() != tail[len(_DIGEST_TAG):]:
        _fail(path, "the file is damaged (checksum mismatch)")
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            meta = json.loads(archive.read("project.json"))
            if not isinstance(meta, dict) or meta.get("format") != FORMAT:
                _fail(path, "it is not a Human Factory project")
            version = meta.get("version")
            if not isinstance(version, int) or version < 1:
                _fail(path, f"unknown schema version {version!r}")
            if version > VERSION:
                _fail(path, f"it was written by a newer Human Factory (schema {version}; this one reads up to {VERSION})")

            def array(key: str) -> np.ndarray:
                return np.load(io.BytesIO(archive.read(f"arrays/{key}.npy")), allow_pickle=False)

            actors = [_actor_from(entry, array) for entry in meta["actors"]]
            return Project(actors, _unpack(meta.get("extras") or {}, archive))
    except FaceError:
        raise
    except (zipfile.BadZipFile, KeyError, ValueError, TypeError, OSError, EOFError) as exc:
        _fail(path, f"the file is damaged ({type(exc).__name__}: {exc})")


def _region_from(entry: dict, array) -> Region:
    weights = array(entry["weights"]) if "weights" in entry else None
    return Region(array(entry["indices"]), entry["n_vertices"], weights, entry["source"])


def _targets_from(entry: dict, array, n: int):
    """Schema 3 keeps targets sparse {name: {rows, deltas}}; schema 2 dense {name: key}."""
    stored = entry.get("targets", {})
    if stored and all(isinstance(key, dict) for key in stored.values()):
        return SparseTargets(n, {name: (array(k["rows"]), array(k["deltas"])) for name, k in stored.items()})
    return {name: array(key) for name, key in stored.items()}


def _actor_from(entry: dict, array) -> Actor:
    history = [
        Operation(op["transform"], op["params"], _region_from(op["region"], array), op["symmetric"],
                  op["anchor_points"])
        for op in entry["history"]
    ]
    points = array(entry["points"])
    return Actor(
        points, array(entry["faces"]), array(entry["colors"]),
        landmarks=entry["landmarks"],
        regions={name: _region_from(r, array) for name, r in entry["regions"].items()},
        name=entry["name"], history=history,
        base_points=array(entry["base_points"]) if "base_points" in entry else None,
        basic_parameters=entry.get("basic_parameters"),
        targets=_targets_from(entry, array, len(points)),
        expressions=entry.get("expressions"),
    )
