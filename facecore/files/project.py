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
still load. An actor's ``shading`` (its baked light, optional) is one more array of schema 4:
readers that do not know it ignore it.

The archive comment holds a SHA-256 of all the bytes before it, so any damage to the file
(truncation, a flipped byte anywhere) is detected on load. Saving is atomic.

A forger can compute the checksum too, so loading trusts nothing else: the zip's end record,
then every member (``archive.ProjectArchive``: methods, encryption, declared sizes, ``.npy``
headers, JSON depth) is checked against the limits before it is read, and every exception a
damaged file can cause becomes a FaceError naming the file.
"""
from __future__ import annotations

import hashlib
import io
import json
import struct
import zipfile
import zlib
from pathlib import Path

import numpy as np

from ..actor import Actor
from ..errors import FaceError
from ..operations import Operation
from ..regions import Region
from ..targets import SparseTargets
from .archive import (
    MAX_JSON_DEPTH,
    MAX_MEMBERS,
    ArchiveError,
    ProjectArchive,
    json_depth,
)
from .atomic import atomic_write, clean_stale_temporaries
from .reading import as_path, read_regular_file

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
        if extras is not None and not isinstance(extras, dict):
            raise FaceError(f"extras must be a dict of JSON-able sections, got {type(extras).__name__}")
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
        and (a.shading is None) == (b.shading is None)
        and (a.shading is None or np.array_equal(a.shading, b.shading))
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
    if actor.shading is not None:
        arrays[key + ".shading"] = actor.shading
        entry["shading"] = key + ".shading"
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


def _unpack(value, archive: ProjectArchive):
    if isinstance(value, dict):
        if set(value) == {_BYTES} and isinstance(value[_BYTES], str):
            data = archive.raw(value[_BYTES])   # bounded like every member
            if "blobs/" + hashlib.sha256(data).hexdigest() != value[_BYTES]:
                raise ValueError(f"{value[_BYTES]} does not hold the bytes it names")
            return data
        return {k: _unpack(x, archive) for k, x in value.items()}
    if isinstance(value, list):
        return [_unpack(x, archive) for x in value]
    return value


def _json_value(value):
    """json.dumps's fallback: numpy scalars and small arrays become plain numbers and lists."""
    if isinstance(value, np.generic) and value.dtype.kind in "biuf":
        return value.item()
    if isinstance(value, np.ndarray) and value.dtype.kind in "biuf" and value.size <= 10_000:
        return value.tolist()
    raise TypeError(f"a {type(value).__module__}.{type(value).__name__} is not JSON data")


def _json_text(meta: dict) -> str:
    try:
        text = json.dumps(meta, indent=1, default=_json_value)
    except (TypeError, ValueError, RecursionError) as exc:
        raise FaceError(f"cannot save the project: its extras hold something that is not JSON data ({exc})") from None
    depth = json_depth(text.encode())
    if depth > MAX_JSON_DEPTH:   # it would save, and then never load
        raise FaceError(f"cannot save the project: its data nests {depth} levels deep (the limit is {MAX_JSON_DEPTH})")
    return text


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
        archive.writestr("project.json", _json_text(meta))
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
    return atomic_write(as_path(path), project_bytes(project))


# reading ----------------------------------------------------------------------------------
def _fail(path, why: str):
    raise FaceError(f"cannot open project {Path(path).name}: {why}")


def load_project(path) -> Project:
    """Read a project file; a damaged, truncated, newer, hostile or non-project file raises
    FaceError naming the file and the reason (see ``archive`` for the limits)."""
    path = as_path(path)
    data = read_regular_file(path, "project")
    clean_stale_temporaries(path)   # what a save killed mid-write left beside it
    return project_from_bytes(data, path)


def _check_directory(data: bytes, path) -> None:
    """The zip's end record, read before the zip module builds one object per member."""
    end = data[-_DIGEST_LENGTH - 22:-_DIGEST_LENGTH]
    if len(end) != 22 or not end.startswith(b"PK\x05\x06"):
        _fail(path, "the file is damaged (no zip directory before the checksum)")
    _, _, _, _, count, size, offset, comment = struct.unpack("<4s4H2LH", end)
    if comment != _DIGEST_LENGTH:
        _fail(path, "the file is damaged (the zip comment is not the checksum)")
    if count == 0xFFFF or offset == 0xFFFFFFFF or size == 0xFFFFFFFF:
        _fail(path, "it is a zip64 archive; projects are plain zip archives")
    if count > MAX_MEMBERS or offset + size > len(data):
        _fail(path, f"the zip directory declares {count} members in {size} bytes, which the file cannot hold")


def project_from_bytes(data: bytes, path="project") -> Project:
    """The Project stored in ``data`` (the bytes of a .hfp file); ``path`` names it in errors.
    Checks the checksum at its end and the zip directory before reading anything."""
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise FaceError(f"project data must be bytes, got {type(data).__name__}")
    data = bytes(data)
    if not data.startswith(b"PK"):
        _fail(path, "it is not a Human Factory project (not a zip archive)")
    tail = data[-_DIGEST_LENGTH:]
    if not tail.startswith(_DIGEST_TAG):
        _fail(path, "the file is truncated or damaged (no checksum at its end)")
    if hashlib.sha256(data[:-_DIGEST_LENGTH]).hexdigest().encode() != tail[len(_DIGEST_TAG):]:
        _fail(path, "the file is damaged (checksum mismatch)")
    _check_directory(data, path)
    try:
        archive = ProjectArchive(data)
        meta = archive.json("project.json")
        if not isinstance(meta, dict) or meta.get("format") != FORMAT:
            _fail(path, "it is not a Human Factory project")
        version = meta.get("version")
        if not isinstance(version, int) or isinstance(version, bool) or version < 1:
            _fail(path, f"unknown schema version {version!r}")
        if version > VERSION:
            _fail(path, f"it was written by a newer Human Factory (schema {version}; this one reads up to {VERSION})")
        actors = meta.get("actors")
        if not isinstance(actors, list):
            _fail(path, "its 'actors' is not a list")
        extras = meta.get("extras") or {}
        _check_extras(extras, path)
        extras = _unpack(extras, archive)
        reader = _Reader(archive)
        return Project([_actor_from(_mapping(entry, f"actor {i}"), reader) for i, entry in enumerate(actors)], extras)
    except FaceError as exc:
        if str(exc).startswith("cannot open project"):
            raise
        _fail(path, str(exc))
    except ArchiveError as exc:
        _fail(path, str(exc))
    except MemoryError:
        _fail(path, "it does not fit in memory")
    except RecursionError:
        _fail(path, "it is nested too deeply")
    except (KeyError, IndexError, ValueError, TypeError, AttributeError, OverflowError, RuntimeError,
            NotImplementedError, OSError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
        _fail(path, f"the file is damaged ({type(exc).__name__}: {exc})")


def _check_extras(extras, path) -> None:
    """The shape of the sections other subsystems read (their contents they check themselves)."""
    if not isinstance(extras, dict):
        _fail(path, f"its 'extras' must be a mapping, got {type(extras).__name__}")
    scripts = extras.get("scripts", {})
    if not isinstance(scripts, dict) or not all(isinstance(k, str) and isinstance(x, dict) for k, x in scripts.items()):
        _fail(path, "its 'extras.scripts' must map script names to scripts")


def _mapping(entry, what: str) -> dict:
    if not isinstance(entry, dict):
        raise FaceError(f"{what} must be a mapping, got {type(entry).__name__}")
    return entry


class _Reader:
    """Arrays of the archive by key, checked for the role they play."""

    def __init__(self, archive: ProjectArchive):
        self.archive = archive

    def _get(self, key, columns, kinds) -> np.ndarray:
        if not isinstance(key, str):
            raise FaceError(f"an array reference must be a string, got {type(key).__name__}")
        return self.archive.array(f"arrays/{key}.npy", columns, kinds)

    def points(self, key) -> np.ndarray:
        return self._get(key, 3, "fiu")

    def faces(self, key) -> np.ndarray:
        return self._get(key, 3, "iu")

    def indices(self, key) -> np.ndarray:
        return self._get(key, None, "iu")

    def weights(self, key) -> np.ndarray:
        return self._get(key, None, "f")

    def deltas(self, key) -> np.ndarray:
        return self._get(key, 3, "f")


def _region_from(entry, reader: _Reader) -> Region:
    entry = _mapping(entry, "a region")
    weights = reader.weights(entry["weights"]) if "weights" in entry else None
    n_vertices = entry["n_vertices"]
    if isinstance(n_vertices, bool) or not isinstance(n_vertices, int):
        raise FaceError(f"a region's n_vertices must be a whole number, got {n_vertices!r}")
    return Region(reader.indices(entry["indices"]), n_vertices, weights, entry.get("source"))


def _targets_from(entry: dict, reader: "_Reader", n: int):
    """Schema 4 keeps targets sparse {name: {rows, deltas}}; schema 2 and 3 dense {name: key}."""
    stored = _mapping(entry.get("targets", {}), "targets")
    if stored and all(isinstance(key, dict) for key in stored.values()):
        return SparseTargets(n, {name: (reader.indices(k.get("rows")), reader.deltas(k.get("deltas")))
                                 for name, k in stored.items()})
    return {name: reader.points(key) for name, key in stored.items()}


def _actor_from(entry: dict, reader: _Reader) -> Actor:
    history = [
        Operation(op["transform"], _mapping(op["params"], "an edit's params"), _region_from(op["region"], reader),
                  op["symmetric"], _mapping(op.get("anchor_points", {}), "an edit's anchor points"))
        for op in (_mapping(x, "an edit") for x in entry["history"])
    ]
    points = reader.points(entry["points"])
    return Actor(
        points, reader.faces(entry["faces"]), reader.points(entry["colors"]),
        landmarks=_mapping(entry["landmarks"], "landmarks"),
        regions={name: _region_from(r, reader) for name, r in _mapping(entry["regions"], "regions").items()},
        name=entry["name"], history=history,
        base_points=reader.points(entry["base_points"]) if "base_points" in entry else None,
        basic_parameters=_mapping(entry.get("basic_parameters") or {}, "basic_parameters"),
        targets=_targets_from(entry, reader, len(points)),
        expressions=_mapping(entry.get("expressions") or {}, "expressions"),
        shading=reader.weights(entry["shading"]) if "shading" in entry else None,
    )
