"""Export of animated actors: glTF 2.0 (GLB) morph targets and weight animation, and exact
per-frame point caches (PC2, or one OBJ a frame).

The GLB is in metres (glTF's unit; actors are in millimetres), with one primitive and one
material per part of the actor (ICT's parts, else the skin and the eyeballs); every primitive
shares the vertex arrays and the morph targets. A material's base colour is the part's
brightest vertex colour and COLOR_0 the vertex colour divided by it, so importers that read
vertex colours show them exactly and those that do not still show the part's colour.

Morph targets:

- an actor with ARKit targets (ICT's) exports them under ARKit's names (``eyeBlinkLeft``,
  ``browInnerUp`` = ICT's two halves together, ...; ``fc.ARKIT_BLENDSHAPES``) and its other
  targets under their own names; a script becomes a weights animation on them (the AMA
  procedures through ``arkit.PROCEDURE_TARGETS``, ICT's brow and cheek halves averaged). The
  eyeballs' turn and the head rotations are not targets: the point cache has them;
- any other actor: glTF morph targets are linear, the AMA procedures are not (the jaw and the
  eyes turn), so the GLB carries a documented linear approximation: one target per expression
  of the actor's library (``expr:NAME``) and one per procedure at +1 (``ama:NAME``) and, for
  signed ones, at -1 (``ama:NAME-``); a script becomes a weights animation on the procedure
  targets, sampled at the frame rate (each frame's weights are its parameter values).
  Rotations are thus replaced by their chords: fine for small angles, visibly off for a
  wide-open jaw.

The point caches are exact (and in the actor's millimetres).
"""
from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from ..actor import Actor
from ..errors import FaceError
from ..files.atomic import atomic_write
from ..files.obj_ply import write_obj
from ..topology import vertex_normals
from .expression import expression_library
from .playback import Player, frame_times
from .arkit import ARKIT_BLENDSHAPES, arkit_targets, has_arkit_targets, target_weights
from .procedures import AMA_PROCEDURES, apply_parameters, basic_parameters, parameter_ranges

M_PER_MM = 0.001


def morph_targets(actor: Actor) -> dict:
    """{target name: (V, 3) displacement}: the expressions, then the procedures (see module)."""
    rest = np.asarray(actor.points)
    targets = {}
    for name, expression in expression_library(actor).items():
        targets[f"expr:{name}"] = apply_parameters(actor, expression.parameters, clamp=True) - rest
    for name, (lo, hi) in parameter_ranges(actor).items():
        targets[f"ama:{name}"] = apply_parameters(actor, {name: hi}, clamp=True) - rest
        if lo < 0:
            targets[f"ama:{name}-"] = apply_parameters(actor, {name: lo}, clamp=True) - rest
    return targets


def arkit_morph_targets(actor: Actor) -> tuple[dict, dict]:
    """({target name: (V, 3) mm}, {actor target: (exported name, share)}) for an actor with ARKit
    targets: the ARKit shapes it has (halves summed), then its other targets."""
    targets, source = {}, {}
    for name in ARKIT_BLENDSHAPES:
        parts = arkit_targets(actor.targets, name)
        if parts:
            targets[name] = sum(np.asarray(actor.targets[p]) for p in parts)
            for p in parts:
                source[p] = (name, 1.0 / len(parts))
    for name in actor.targets:
        if name not in source:
            targets[name] = np.asarray(actor.targets[name])
            source[name] = (name, 1.0)
    return targets, source


def material_parts(actor: Actor) -> tuple[list, np.ndarray]:
    """(part names, (F,) part of each triangle): ICT's parts when the actor has them (each
    triangle in the part of its first vertex, the eyeballs split into sclera and iris), else the
    eyeball regions and the skin."""
    label = np.zeros(actor.n_vertices, dtype=np.int64)
    names = ["skin"]
    chosen = [n for n, r in actor.regions.items() if (r.source or {}).get("method") == "ict_part"]
    if not chosen:
        chosen = [n for n in ("right_eyeball", "left_eyeball") if n in actor.regions]
    for name in chosen:
        names.append(name)
        label[actor.regions[name].indices] = len(names) - 1
    face_label = label[np.asarray(actor.faces)[:, 0]]
    used = np.unique(face_label)
    remap = np.full(len(names), -1)
    remap[used] = np.arange(len(used))
    return [names[i] for i in used], remap[face_label]


def _frame_weights(actor: Actor, player, times, names: list, arkit_source: dict | None) -> np.ndarray:
    """(T, K) morph weights of each frame (module docstring)."""
    weights = np.zeros((len(times), len(names)), dtype=np.float32)
    column = {n: i for i, n in enumerate(names)}
    basics = basic_parameters(actor)
    for f, t in enumerate(times):
        values, _ = player.values_at(float(t))
        if arkit_source is not None:
            for name, x in values.items():
                shapes = [(name, x)] if name in actor.targets else \
                    (target_weights(name, x, actor.targets, basics, values) or [])
                for shape, w in shapes:
                    if shape in arkit_source:
                        exported, share = arkit_source[shape]
                        weights[f, column[exported]] += w * share
            continue
        for name, x in values.items():
            if name in AMA_PROCEDURES or f"ama:{name}" in column:
                if x >= 0:
                    weights[f, column[f"ama:{name}"]] = x
                elif f"ama:{name}-" in column:
                    weights[f, column[f"ama:{name}-"]] = -x
    return weights


def export_gltf(actor: Actor, path, script=None, fps: float = 25.0) -> Path:
    """Write a GLB in metres: the actor's mesh with a material per part and vertex colours, its
    morph targets (names in ``mesh.extras.targetNames``) and, with ``script``, a weights
    animation (module docstring)."""
    # pygltflib (with dataclasses_json and marshmallow) costs a second of the editor's start-up
    import pygltflib as g

    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    path = Path(path)
    if path.suffix.lower() != ".glb":
        raise FaceError(f"glTF export writes .glb files, got {path.name}")
    points = np.asarray(actor.points, dtype=np.float64) * M_PER_MM
    faces = np.asarray(actor.faces, dtype=np.uint32)
    normals = vertex_normals(np.asarray(actor.points), actor.faces).astype(np.float32)
    colors = np.asarray(actor.shown_colors, dtype=np.float64)
    arkit_source = None
    if has_arkit_targets(actor.targets):
        targets, arkit_source = arkit_morph_targets(actor)
    else:
        targets = morph_targets(actor)
    names = list(targets)
    part_names, face_part = material_parts(actor)
    blob = bytearray()
    views, accessors = [], []

    def add(array: np.ndarray, kind: str, component: int, target=None, bounds=False) -> int:
        data = np.ascontiguousarray(array).tobytes()
        while len(blob) % 4:
            blob.append(0)
        views.append(g.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(data), target=target))
        blob.extend(data)
        acc = g.Accessor(bufferView=len(views) - 1, componentType=component, count=len(array), type=kind)
        if bounds:
            acc.min = np.asarray(array).min(axis=0).tolist() if np.ndim(array) > 1 else [float(np.min(array))]
            acc.max = np.asarray(array).max(axis=0).tolist() if np.ndim(array) > 1 else [float(np.max(array))]
        accessors.append(acc)
        return len(accessors) - 1

    # a base colour per part (its brightest colour) and the vertex colours relative to it
    vertex_part = np.zeros(actor.n_vertices, dtype=np.int64)
    vertex_part[faces.reshape(-1)] = np.repeat(face_part, 3)
    base = np.ones((len(part_names), 3))
    for k in range(len(part_names)):
        rows = vertex_part == k
        if rows.any():
            base[k] = np.maximum(colors[rows].max(axis=0), 1e-3)
    relative = np.clip(colors / base[vertex_part], 0.0, 1.0).astype(np.float32)
    position = add(points.astype(np.float32), g.VEC3, g.FLOAT, g.ARRAY_BUFFER, bounds=True)
    normal = add(normals, g.VEC3, g.FLOAT, g.ARRAY_BUFFER)
    color = add(relative, g.VEC3, g.FLOAT, g.ARRAY_BUFFER)
    target_refs = [{"POSITION": add((targets[n] * M_PER_MM).astype(np.float32), g.VEC3, g.FLOAT, g.ARRAY_BUFFER,
                                    bounds=True)} for n in names]
    materials, primitives = [], []
    for k, part in enumerate(part_names):
        materials.append(g.Material(name=part, pbrMetallicRoughness=g.PbrMetallicRoughness(
            baseColorFactor=[*map(float, base[k]), 1.0], metallicFactor=0.0, roughnessFactor=0.6),
            doubleSided=part.endswith("eyelashes")))
        indices = add(faces[face_part == k].reshape(-1), g.SCALAR, g.UNSIGNED_INT, g.ELEMENT_ARRAY_BUFFER)
        primitives.append(g.Primitive(attributes=g.Attributes(POSITION=position, NORMAL=normal, COLOR_0=color),
                                      indices=indices, material=k, targets=target_refs))
    mesh = g.Mesh(name=actor.name or "actor", primitives=primitives, weights=[0.0] * len(names),
                  extras={"targetNames": names})
    animations = []
    if script is not None:
        player = Player(actor, script)
        times = frame_times(0.0, player.duration, fps)
        weights = _frame_weights(actor, player, times, names, arkit_source)
        t_acc = add(times.astype(np.float32), g.SCALAR, g.FLOAT, bounds=True)
        w_acc = add(weights.reshape(-1), g.SCALAR, g.FLOAT)
        animations.append(g.Animation(name="script", samplers=[g.AnimationSampler(input=t_acc, output=w_acc,
                                                                                  interpolation="LINEAR")],
                                      channels=[g.AnimationChannel(sampler=0, target=g.AnimationChannelTarget(
                                          node=0, path="weights"))]))
    gltf = g.GLTF2(asset=g.Asset(generator="Human Factory", version="2.0"), scene=0,
                   scenes=[g.Scene(nodes=[0])], nodes=[g.Node(mesh=0, name=actor.name or "actor")],
                   meshes=[mesh], materials=materials, accessors=accessors, bufferViews=views,
                   animations=animations, buffers=[g.Buffer(byteLength=len(blob))])
    gltf.set_binary_blob(bytes(blob))
    return atomic_write(path, b"".join(gltf.save_to_bytes()))


def export_point_cache(actor: Actor, script, path, fps: float = 25.0, partner=None) -> Path:
    """Exact per-frame points of the script: ``.pc2`` (Blender/Maya point cache: one file), or a
    folder path ending in ``/`` or without suffix for one OBJ a frame (frame_0000.obj, ...)."""
    player = Player(actor, script, partner)
    times = frame_times(0.0, player.duration, fps)
    path = Path(path)
    if path.suffix.lower() == ".pc2":
        frames = [player.points_at(float(t)).astype("<f4") for t in times]
        if len({len(f) for f in frames}) != 1:
            raise FaceError("a point cache needs the same vertex count in every frame")
        header = struct.pack("<12siiffi", b"POINTCACHE2\0", 1, len(frames[0]), 0.0, 1.0, len(frames))
        return atomic_write(path, header + b"".join(f.tobytes() for f in frames))
    if path.suffix:
        raise FaceError(f"point caches are .pc2 files or a folder of OBJs, got {path.name}")
    path.mkdir(parents=True, exist_ok=True)
    for k, t in enumerate(times):
        frame_actor = player.actor_at(float(t))
        data = write_obj(player.points_at(float(t)), np.asarray(frame_actor.faces), np.asarray(frame_actor.shown_colors),
                         f"{actor.name} frame {k}")
        atomic_write(path / f"frame_{k:04d}.obj", data)
    return path
