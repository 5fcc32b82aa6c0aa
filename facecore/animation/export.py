"""Export of animated actors: glTF 2.0 (GLB) morph targets and weight animation, and exact
per-frame point caches (PC2, or one OBJ a frame).

glTF morph targets are linear, the AMA procedures are not (the jaw and the eyes turn), so the
GLB carries a documented linear approximation: one target per expression of the actor's
library (``expr:NAME``) and one per procedure at +1 (``ama:NAME``) and, for signed ones, at
-1 (``ama:NAME-``); a script becomes a weights animation on the procedure targets, sampled at
the frame rate (each frame's weights are its parameter values). Rotations are thus replaced by
their chords: fine for small angles, visibly off for a wide-open jaw. The point caches are
exact.
"""
from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pygltflib as g

from ..actor import Actor
from ..errors import FaceError
from ..files.atomic import atomic_write
from ..files.obj_ply import write_obj
from ..topology import vertex_normals
from .expression import expression_library
from .playback import Player, frame_times
from .procedures import AMA_PROCEDURES, apply_parameters, parameter_ranges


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


def export_gltf(actor: Actor, path, script=None, fps: float = 25.0) -> Path:
    """Write a GLB: the actor's mesh with vertex colours, its morph targets (names in
    ``mesh.extras.targetNames``) and, with ``script``, a weights animation (module docstring)."""
    if not isinstance(actor, Actor):
        raise FaceError(f"actor must be an Actor, got {type(actor).__name__}")
    path = Path(path)
    if path.suffix.lower() != ".glb":
        raise FaceError(f"glTF export writes .glb files, got {path.name}")
    points = np.asarray(actor.points, dtype=np.float32)
    faces = np.asarray(actor.faces, dtype=np.uint32)
    normals = vertex_normals(np.asarray(actor.points), actor.faces).astype(np.float32)
    colors = np.asarray(actor.colors, dtype=np.float32)
    targets = morph_targets(actor)
    names = list(targets)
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

    position = add(points, g.VEC3, g.FLOAT, g.ARRAY_BUFFER, bounds=True)
    normal = add(normals, g.VEC3, g.FLOAT, g.ARRAY_BUFFER)
    color = add(colors, g.VEC3, g.FLOAT, g.ARRAY_BUFFER)
    indices = add(faces.reshape(-1), g.SCALAR, g.UNSIGNED_INT, g.ELEMENT_ARRAY_BUFFER)
    target_refs = [{"POSITION": add(targets[n].astype(np.float32), g.VEC3, g.FLOAT, g.ARRAY_BUFFER, bounds=True)}
                   for n in names]
    primitive = g.Primitive(attributes=g.Attributes(POSITION=position, NORMAL=normal, COLOR_0=color),
                            indices=indices, targets=target_refs)
    mesh = g.Mesh(name=actor.name or "actor", primitives=[primitive], weights=[0.0] * len(names),
                  extras={"targetNames": names})
    animations = []
    if script is not None:
        player = Player(actor, script)
        times = frame_times(0.0, player.duration, fps)
        weights = np.zeros((len(times), len(names)), dtype=np.float32)
        column = {n: i for i, n in enumerate(names)}
        for f, t in enumerate(times):
            values, _ = player.values_at(float(t))
            for name, x in values.items():
                if name in AMA_PROCEDURES or f"ama:{name}" in column:
                    if x >= 0:
                        weights[f, column[f"ama:{name}"]] = x
                    elif f"ama:{name}-" in column:
                        weights[f, column[f"ama:{name}-"]] = -x
        t_acc = add(times.astype(np.float32), g.SCALAR, g.FLOAT, bounds=True)
        w_acc = add(weights.reshape(-1), g.SCALAR, g.FLOAT)
        animations.append(g.Animation(name="script", samplers=[g.AnimationSampler(input=t_acc, output=w_acc,
                                                                                  interpolation="LINEAR")],
                                      channels=[g.AnimationChannel(sampler=0, target=g.AnimationChannelTarget(
                                          node=0, path="weights"))]))
    gltf = g.GLTF2(asset=g.Asset(generator="Human Factory", version="2.0"), scene=0,
                   scenes=[g.Scene(nodes=[0])], nodes=[g.Node(mesh=0, name=actor.name or "actor")],
                   meshes=[mesh], accessors=accessors, bufferViews=views, animations=animations,
                   buffers=[g.Buffer(byteLength=len(blob))])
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
        data = write_obj(player.points_at(float(t)), np.asarray(frame_actor.faces), np.asarray(frame_actor.colors),
                         f"{actor.name} frame {k}")
        atomic_write(path / f"frame_{k:04d}.obj", data)
    return path
