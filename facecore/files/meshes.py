"""Reading and writing face meshes: OBJ (own reader), VTK legacy ``.vtk`` and XML ``.vtp`` (own
reader, ``vtk_formats``), PLY, STL, OFF, GLB/GLTF (trimesh).

Loading keeps the file's vertex numbering: OBJ and VTK through their readers, the others through
trimesh with ``process=False`` (no merging, no reordering). STL has no shared vertices,
so its exactly coincident corners are merged into one vertex each.
"""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..actor import DEFAULT_SKIN, Actor
from ..errors import FaceError
from . import mtl, obj_ply, vtk_formats
from .atomic import atomic_write
from .reading import as_path, read_regular_file

READ_FORMATS = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf", ".vtk", ".vtp")
WRITE_FORMATS = (".obj", ".ply", ".glb")


def _suffix(path: Path, allowed: tuple[str, ...], verb: str) -> str:
    suffix = path.suffix.lower()
    if suffix not in allowed:
        raise FaceError(f"cannot {verb} {path.name}: unknown mesh format {suffix or '(none)'!r}; "
                        f"use one of {', '.join(allowed)}")
    return suffix


def load_actor(path, name: str | None = None, normalize: bool = False, materials: bool = False) -> Actor:
    """Read a mesh file into an Actor, keeping the file's vertex numbering.

    normalize : also bring the face into the project frame, in millimetres
        (``fc.normalize_face``: the step is the actor's first history operation, so
        ``fc.replay(actor, 0)`` gives the file's points back); FaceError when no face is found.
    materials : colour the mesh from its materials where it has no vertex colours: an OBJ's MTL
        (diffuse colour times the diffuse texture at each corner's UV, averaged per vertex), a
        GLB's or PLY's texture at each vertex's UV. Off by default: face detection renders the
        colours, and the file's materials change what it finds (ICT's black lash strips and
        grey eye-occlusion cards move its lid contours by a vertex and weaken the blink), so
        the model's own loads stay on the plain skin; the editor's import turns them on.
    Colours: the file's vertex colours, else (``materials``) its materials, else the default skin.

    Raises FaceError for a missing, unreadable, non-regular or too large file (see
    ``reading.MAX_FILE_BYTES``), an empty mesh, non-finite coordinates or faces that reference
    missing vertices.
    """
    actor = _load(path, name, materials)
    if not normalize:
        return actor
    from ..face.frame import normalize_face  # face detection builds on the file layer

    return normalize_face(actor)[0]


def _load(path, name: str | None, materials: bool = False) -> Actor:
    path = as_path(path)
    suffix = _suffix(path, READ_FORMATS, "read")
    data = read_regular_file(path)
    try:
        if suffix == ".obj":
            points, colors, faces = obj_ply.read_obj(data)
            if materials and colors is None and b"usemtl" in data:  # colours on the v lines win
                colors = mtl.material_colors(path, mtl.read_obj_materials(data), faces, len(points),
                                             DEFAULT_SKIN)
        elif suffix == ".vtk":
            points, colors, faces = vtk_formats.read_legacy_vtk(data)
        elif suffix == ".vtp":
            points, colors, faces = vtk_formats.read_vtp(data)
        else:
            points, colors, faces = _read_with_trimesh(data, suffix, materials)
    except FaceError as exc:
        raise FaceError(f"cannot read {path.name}: {exc}") from None
    except MemoryError:
        raise FaceError(f"cannot read {path.name}: the mesh does not fit in memory") from None
    except RecursionError:
        raise FaceError(f"cannot read {path.name}: the file is nested too deeply") from None
    except Exception as exc:  # trimesh/numpy raise many types on malformed files
        raise FaceError(f"cannot read {path.name}: not a valid {suffix[1:].upper()} mesh ({exc})") from None
    if len(points) == 0:
        raise FaceError(f"cannot read {path.name}: the mesh has no vertices")
    if len(faces) == 0:
        raise FaceError(f"cannot read {path.name}: the mesh has no faces")
    try:
        return Actor(points, faces, colors, name=path.stem if name is None else name)
    except FaceError as exc:
        raise FaceError(f"cannot read {path.name}: {exc}") from None


def _read_with_trimesh(data: bytes, suffix: str, materials: bool = False):
    import trimesh

    kind = suffix[1:]
    loaded = trimesh.load(io.BytesIO(data), file_type=kind, process=False)
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)]
        if not meshes:
            raise FaceError("the file holds no triangle mesh")
        mesh = meshes[0] if len(meshes) == 1 else trimesh.util.concatenate(meshes)
    elif isinstance(loaded, trimesh.Trimesh):
        mesh = loaded
    else:
        raise FaceError(f"the file holds a {type(loaded).__name__}, not a triangle mesh")
    if suffix == ".stl":
        mesh.merge_vertices(merge_tex=True, merge_norm=True)
    points = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    colors = None
    visual = mesh.visual
    if getattr(visual, "kind", None) == "vertex":
        rgba = np.asarray(visual.vertex_colors)
        if len(rgba) == len(points):
            colors = rgba[:, :3].astype(np.float64) / 255.0
    elif materials and getattr(visual, "kind", None) == "texture" and getattr(visual, "uv", None) is not None:
        material = visual.material
        image = getattr(material, "baseColorTexture", None) or getattr(material, "image", None)
        if image is not None and len(visual.uv) == len(points):
            rgb = np.asarray(image.convert("RGB"), dtype=np.float64) / 255.0
            colors = mtl.sample_texture(rgb, np.asarray(visual.uv, dtype=np.float64))
    return points, colors, faces


def save_actor(actor: Actor, path) -> Path:
    """Write an actor's mesh (points, triangles, vertex colours) atomically as OBJ, PLY or GLB.

    The colours are written as shown (``Actor.shown_colors``: the paint under its baked light).
    Landmarks, regions and history do not fit these formats: save a project for those.
    """
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    path = as_path(path)
    suffix = _suffix(path, WRITE_FORMATS, "write")
    colors = actor.shown_colors     # other tools have no separate baked light
    if suffix == ".obj":
        data = obj_ply.write_obj(actor.points, actor.faces, colors, actor.name)
    elif suffix == ".ply":
        data = obj_ply.write_ply(actor.points, actor.faces, colors)
    else:
        import trimesh

        rgba = np.hstack([np.round(colors * 255), np.full((actor.n_vertices, 1), 255)]).astype(np.uint8)
        mesh = trimesh.Trimesh(actor.points, actor.faces, vertex_colors=rgba, process=False)
        data = mesh.export(file_type=suffix[1:])
    return atomic_write(path, data)
