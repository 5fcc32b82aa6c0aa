"""``synthesize``: faces drawn from ICT's face space, posed, pictured, with exact ground truth.

An item is identity i x one expression (a library expression, or one seeded draw from ARKit
weight ranges) x one view x one lighting. Identity i's weights are
``default_rng((seed, i)).standard_normal(M) * sigma``, so an item is reproducible on its own,
on any worker, in any order. Outputs, under the outputs folder:

- ``images/ID.png``: (H, W, 3) the picture;
- ``landmarks/ID.json``: the 468 MediaPipe Face Mesh points and the 68 Multi-PIE points, 3D
  (mm, world = the face frame) and 2D (pixels: u right, v down, (0, 0) the top-left corner),
  their depth and visibility, and the camera (``facecore.cameras.PinholeCamera.record``: the
  2D points are ``camera.project`` of the 3D ones);
- ``maps/ID.npz``: ``depth`` (H, W) float32 mm along the view axis (NaN: background) and
  ``normals`` (H, W, 3) float32 unit normals in camera coordinates (x right, y up, z forward),
  from the depth map's back-projected points, (0, 0, 0) on the background (no NaN: silhouette
  pixels get one-sided differences, see ``normals_from_depth``);
- ``weights/ID.json``: identity weights (M,) and the expression's parameters.

The landmarks are the ones detected once on ICT's neutral head (surface coordinates: triangle
and barycentric weights), carried to each face exactly: every face of the space shares ICT's mesh.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...cameras import CameraPreset, PinholeCamera
from ...errors import FaceError
from ...interpolation.correspondence import surface_points
from ..items import Item, write_json, write_npz, write_png
from ..shared import SharedSpace
from ..spec import Spec

# what every item is made from besides its parameters: the face space (mesh, modes, shapes),
# the expression library, and the landmark models run once on the neutral head (see ``shared``)
DATA = ("data:facespace", "data:expressions", "data:landmarks")
VISIBLE_MM = 1.5   # a landmark is visible when the depth map at its pixel is this close to its depth


def plan(spec: Spec) -> list[Item]:
    """Every item, in identity-major order; ARKit weights drawn here from (seed, i, range, sample)."""
    s = spec.job
    items = []
    for i in range(s.identities):
        poses = [(name, {"expression": name}) for name in s.expressions]
        for r, rng_spec in enumerate(s.arkit):
            for k in range(rng_spec.samples):
                rng = np.random.default_rng((s.seed, i, r, k, 1))
                weights = {name: round(float(lo + (hi - lo) * rng.random()), 6) for name, lo, hi in rng_spec.ranges}
                poses.append((f"{rng_spec.name}.{k}", {"arkit": weights}))
        for pose, pose_params in poses:
            for view in s.views:
                for light in s.lighting:
                    params = {"identity": i, "seed": s.seed, "sigma": s.sigma, "size": list(s.size),
                              "view": [view.azimuth, view.elevation], "lights": light.lights,
                              "distance": s.distance, "fov": s.fov, **pose_params}
                    items.append(Item(f"{i:06d}-{pose}-{view.name}-{light.name}", params, DATA))
    ids = [item.id for item in items]
    if len(set(ids)) != len(ids):
        raise FaceError("[synthesize]: two items get one id (a name with '-' meets another's parts): rename one")
    return items


def shared(spec: Spec) -> dict:
    """The face space (its neutral head: points, mesh, targets, rig) and the landmarks' surface
    coordinates on it: computed once, scattered to the workers once."""
    from ...face.detect import detect_landmarks
    from ...face.mediapipe import MULTIPIE_PAIRS
    from ...facespace import FaceSpace

    space = FaceSpace()
    found = detect_landmarks(space.mean, "+Z")
    focus = surface_points(space.mean, found.triangles, found.barycentric).mean(axis=0)
    return {"space": SharedSpace(), "triangles": np.asarray(found.triangles), "barycentric": np.asarray(found.barycentric),
            "multipie": np.asarray(MULTIPIE_PAIRS), "focus": focus}


def identity_weights(seed: int, i: int, n_modes: int, sigma: float) -> np.ndarray:
    """(M,) identity i's weights in standard deviations."""
    return np.random.default_rng((int(seed), int(i))).standard_normal(n_modes) * float(sigma)


_FACES: dict = {}


def _identity(space, seed: int, i: int, sigma: float):
    """(weights (M,), actor) of identity i, kept for the next items of this worker: an
    identity's poses, views and lightings are neighbours in the plan, and its rig compiles once."""
    key = (int(seed), int(i), float(sigma))
    if key not in _FACES:
        if len(_FACES) >= 4:
            _FACES.pop(next(iter(_FACES)))
        weights = identity_weights(seed, i, space.n_modes, sigma)
        _FACES[key] = (weights, space.at(weights, name=f"identity{int(i)}"))
    return _FACES[key]


def normals_from_depth(depth: np.ndarray, camera: PinholeCamera) -> np.ndarray:
    """(H, W, 3) float32 unit normals (camera coordinates, facing the camera: z < 0) of the
    surface whose depth map (H, W) mm is ``depth`` (NaN: background); background pixels are
    (0, 0, 0), so the map holds no NaN and ``|n| == 0`` marks the background as ``depth``'s NaN does.

    The surface's tangents along the rows and columns are differences of the back-projected
    pixel centres: central where both neighbours lie on the same surface; at a silhouette (a
    background neighbour) or an occlusion edge (one neighbour's depth jumps, more than twice the
    other's step plus a pixel's footprint z / f), the one-sided difference towards the neighbour
    nearer in depth. A face pixel with no face neighbour along an axis (a one-pixel sliver) gets
    the direction back to the camera.
    """
    h, w = depth.shape
    f = camera.focal_pixels
    u = np.arange(w) + 0.5 - w / 2
    v = np.arange(h) + 0.5 - h / 2
    z = depth.astype(np.float64)
    p = np.stack([u[None, :] * z / f, -v[:, None] * z / f, z], axis=2)
    face = np.isfinite(z)
    du, ok_u = _tangent(p, z, 1, z / f)
    dv, ok_v = _tangent(p, z, 0, z / f)
    n = np.cross(du, dv)    # columns go right (+x), rows down (-y): x cross -y = -z faces the camera
    length = np.linalg.norm(n, axis=2, keepdims=True)
    good = face & ok_u & ok_v & (length[..., 0] > 0)
    out = np.zeros((h, w, 3))
    out[good] = n[good] / length[good]
    sliver = face & ~good
    out[sliver] = -p[sliver] / np.linalg.norm(p[sliver], axis=1, keepdims=True)
    return out.astype(np.float32)


def _tangent(p: np.ndarray, z: np.ndarray, axis: int, footprint: np.ndarray):
    """((H, W, 3) difference of ``p`` along ``axis`` per the rule of ``normals_from_depth``,
    (H, W) bool where it has one)."""
    def shifted(a, k):   # a moved by k along axis, NaN where it runs off the picture
        out = np.full_like(a, np.nan)
        src = [slice(None)] * a.ndim
        dst = [slice(None)] * a.ndim
        src[axis], dst[axis] = (slice(None, -k), slice(k, None)) if k > 0 else (slice(-k, None), slice(None, k))
        out[tuple(dst)] = a[tuple(src)]
        return out

    forward = shifted(p, -1) - p          # p[i + 1] - p[i]
    backward = p - shifted(p, 1)          # p[i] - p[i - 1]
    jump_f = np.abs(forward[..., 2])
    jump_b = np.abs(backward[..., 2])
    jump_f[~np.isfinite(jump_f)] = np.inf
    jump_b[~np.isfinite(jump_b)] = np.inf
    small, large = np.minimum(jump_f, jump_b), np.maximum(jump_f, jump_b)
    with np.errstate(invalid="ignore"):
        central = np.isfinite(large) & (large <= 2.0 * small + footprint)
    one_side = np.where((jump_f <= jump_b)[..., None], forward, backward)
    tangent = np.where(central[..., None], 0.5 * (forward + backward), one_side)
    return tangent, np.isfinite(small)


def pose_points(face, params: dict) -> np.ndarray:
    """(V, 3) the face with the item's expression or ARKit weights."""
    from ...animation.arkit import arkit_to_parameters
    from ...animation.expression import expression_library
    from ...animation.procedures import apply_parameters

    if "arkit" in params:
        values = arkit_to_parameters(params["arkit"], face.targets)
    else:
        values = expression_library(face)[params["expression"]].scaled(1.0)
    return apply_parameters(face, values, clamp=True) if values else np.asarray(face.points)


def run(item: Item, shared: dict, output: Path) -> dict:
    """Pose, picture and label one item (see the module docstring for its outputs)."""
    from ..worker import renderer

    p = item.params
    space = shared["space"].get()
    weights, face = _identity(space, p["seed"], p["identity"], p["sigma"])
    points = pose_points(face, p)
    w, h = p["size"]
    camera = PinholeCamera.looking_at(CameraPreset(*p["view"]), shared["focus"], p["distance"], p["fov"], w, h)
    view = renderer("ict", space.mean, (w, h), exact_depth=True)
    view.set_lights(p["lights"])
    view.look_through(camera)
    image = view.frame(points)
    depth = view.depth()
    normals = normals_from_depth(depth, camera)

    mesh = face.evolve(points=points)
    marks3d = surface_points(mesh, shared["triangles"], shared["barycentric"])
    pairs = shared["multipie"]
    marks68 = 0.5 * (marks3d[pairs[:, 0]] + marks3d[pairs[:, 1]])
    record = {"camera": camera.record()}
    for name, pts in (("mediapipe_468", marks3d), ("multipie_68", marks68)):
        uvz = camera.project(pts)
        record[name] = {"points_3d": np.round(pts, 5).tolist(), "points_2d": np.round(uvz[:, :2], 4).tolist(),
                        "depth": np.round(uvz[:, 2], 4).tolist(), "visible": _visible(uvz, depth, camera.focal_pixels).tolist()}

    names = {"image": f"images/{item.id}.png", "landmarks": f"landmarks/{item.id}.json",
             "maps": f"maps/{item.id}.npz", "weights": f"weights/{item.id}.json"}
    write_png(output / names["image"], image)
    write_json(output / names["landmarks"], record)
    write_npz(output / names["maps"], depth=depth, normals=normals)
    pose = {"arkit": p["arkit"]} if "arkit" in p else {"expression": p["expression"]}
    write_json(output / names["weights"], {"identity": np.round(weights, 8).tolist(), "sigma": p["sigma"],
                                           "seed": p["seed"], "index": p["identity"], **pose})
    visible = record["mediapipe_468"]["visible"]
    return {"outputs": list(names.values()), "thumbnail": names["image"],
            "metrics": {"visible_landmarks": int(sum(visible)), "face_pixels": int(np.isfinite(depth).sum())}}


def _visible(uvz: np.ndarray, depth: np.ndarray, focal_pixels: float) -> np.ndarray:
    """(N,) bool: inside the picture and not hidden (the depth map at its pixel is within
    VISIBLE_MM, or two pixels' footprint z / f on a sloped surface, of the point's depth)."""
    h, w = depth.shape
    j = np.floor(uvz[:, 0]).astype(int)
    i = np.floor(uvz[:, 1]).astype(int)
    inside = (i >= 0) & (i < h) & (j >= 0) & (j < w)
    seen = np.full(len(uvz), np.nan)
    seen[inside] = depth[i[inside], j[inside]]
    tolerance = np.maximum(VISIBLE_MM, 2.0 * uvz[:, 2] / focal_pixels)
    with np.errstate(invalid="ignore"):
        return inside & (np.abs(seen - uvz[:, 2]) < tolerance)
