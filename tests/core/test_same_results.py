"""The fast paths of issue 17 compute what the code computed before them.

``reference/`` holds the transforms, the compiled rig, the OBJ reader and the profiles and grid
as they stood before the performance work; each test runs both on the same inputs in the same
process. Equal means bitwise equal, except where the new code evaluates the same formula in
another order (a fused evaluator, a precomputed product): there within 1e-12 of the face's size.
"""
from __future__ import annotations

import numpy as np
import pytest
from reference import frame_plan_v2, grid_v0, obj_ply_v0, procedures_v0, procedures_v1, profiles_v0, transforms_v0

import facecore as fc
from facecore.animation.procedures import basic_parameters, check_values, compiled_rig, parameter_ranges
from facecore.files import obj_ply
from facecore.interpolation.grid import generate_grid
from facecore.interpolation.planes import parallel_planes, radial_planes
from facecore.interpolation.profiles import profiles


def close(new, old, scale=1.0, tol=1e-12):
    """Same shape and dtype, and equal to ``tol * scale`` (tol 0: bitwise)."""
    new, old = np.asarray(new), np.asarray(old)
    assert new.shape == old.shape and new.dtype == old.dtype
    if tol == 0:
        np.testing.assert_array_equal(new, old)
    else:
        np.testing.assert_allclose(new, old, rtol=0, atol=tol * scale)


# transforms --------------------------------------------------------------------------------
def wavy(side=90):
    i, j = np.meshgrid(np.arange(side, dtype=float), np.arange(side, dtype=float), indexing="ij")
    return np.stack([i.ravel(), j.ravel(), 5 * np.sin(i.ravel() / 9) * np.cos(j.ravel() / 13)], axis=1)


def regions_over(n, rng):
    some = np.sort(rng.choice(n, n // 10, replace=False))
    odd = np.sort(rng.choice(n, 131, replace=False))  # not a multiple of the row block
    return {
        "10%": fc.Region(some, n),
        "100%": fc.Region.full(n),
        "10% soft": fc.Region(some, n, rng.uniform(0.1, 1, len(some))),
        "100% soft": fc.Region(np.arange(n), n, rng.uniform(0.1, 1, n)),
        "131 soft": fc.Region(odd, n, rng.uniform(0.1, 1, len(odd))),
        "one": fc.Region([7], n),
        "empty": fc.Region([], n),
    }


TRANSFORM_CALLS = [
    ("percentage_to_vertex", (0, 0.3)), ("percentage_to_vertex", ([1.0, -2.0, 40.0], -0.7)),
    ("guided_translation", (0, 5, 0.5)), ("guided_translation", ([0, 0, 0], [3.0, 1.0, -2.0], -1.5)),
    ("scale_to_plane", (0, [0, 0, 1], 1.4)), ("scale_to_plane", ([5.0, 5.0, 0.0], [1, 2, -0.5], -0.6)),
    ("variable_translation", ([0, 0, 3], 0.8, 1.0)), ("variable_translation", ([1, -2, 3], 0.5, 0.0)),
    ("variable_translation", ([1, -2, 3], 1.0, -2.5)), ("variable_translation", ([0.5, 0, 0], 0.3, 3.7)),
    ("variable_translation", ([2, 1, -1], 0.7, 0.5)), ("variable_translation", ([2, 1, -1], 0.7, 1.0, [0.0, 0.0, 0.0])),
    ("variable_translation", ([0, 4, 0], 0.9, 10.0, 11)), ("variable_translation", ([0, 4, 0], 0.0, -10.0, [1, 2, 3])),
    ("similarity", ([0.1, -0.2, 0.3], 1.3, [1.0, 2.0, -3.0])),
]


@pytest.mark.parametrize("name,args", TRANSFORM_CALLS)
def test_transforms_as_before(name, args):
    rng = np.random.default_rng(5)
    for points in (wavy(), fc.builtin_actor("ada").points):
        scale = float(np.abs(points).max())
        for label, region in regions_over(len(points), rng).items():
            new = fc.TRANSFORMS[name](points, region, *args)
            old = transforms_v0.TRANSFORMS[name](points, region, *args)
            # dot products by column instead of BLAS: the last bit may differ
            close(new, old, scale, 1e-12 if name in ("variable_translation", "scale_to_plane", "similarity") else 0)
            assert not np.shares_memory(new, points), label


@pytest.mark.parametrize("name,args", TRANSFORM_CALLS[::2])
def test_transforms_in_small_chunks_as_before(monkeypatch, name, args):
    """A part of the mesh is gathered, moved and scattered CHUNK rows at a time: chunk
    boundaries (131 rows in chunks of 7, the last one short) change nothing."""
    from facecore import transforms

    monkeypatch.setattr(transforms, "CHUNK", 7)
    rng = np.random.default_rng(8)
    points = wavy(40)
    scale = float(np.abs(points).max())
    for label in ("10% soft", "131 soft", "10%"):
        region = regions_over(len(points), rng)[label]
        new = fc.TRANSFORMS[name](points, region, *args)
        old = transforms_v0.TRANSFORMS[name](points, region, *args)
        close(new, old, scale, 1e-12 if name in ("variable_translation", "scale_to_plane", "similarity") else 0)


def test_rig_sin_cos_as_numpy():
    """The rig's series sin and cos agree with numpy's to 4e-15 up to 1.5 rad, and are
    numpy's beyond."""
    from facecore.animation.turns import _sin_cos

    for x in (np.linspace(-1.5, 1.5, 30001), np.geomspace(1e-300, 1.5, 2000), np.zeros(3), np.zeros(0)):
        s, c = _sin_cos(x)
        close(s, np.sin(x), tol=4e-16)
        close(c, np.cos(x), tol=4e-15)
    wide = np.linspace(-4.0, 4.0, 101)
    s, c = _sin_cos(wide)
    close(s, np.sin(wide), tol=0)
    close(c, np.cos(wide), tol=0)


def test_ease_as_before():
    r = np.linspace(0, 1, 1001)
    for a in (-10, -2.5, -1, 0, 0.5, 1, 2, 3.7, 10):
        close(fc.transforms.ease(r, a), transforms_v0.ease(r, a), 1.0, 1e-15)


# the compiled rig ----------------------------------------------------------------------------
def parameter_sets(actor, rng):
    ranges = parameter_ranges(actor)
    yield {}
    yield {name: 0.6 * hi if hi > 0 else 0.0 for name, (lo, hi) in ranges.items()}
    for name, (lo, hi) in ranges.items():
        yield {name: hi}
        yield {name: lo if lo < 0 else 0.37 * hi}
    for _ in range(12):
        names = rng.choice(list(ranges), size=rng.integers(2, len(ranges)), replace=False)
        yield {str(n): float(rng.uniform(*ranges[n])) for n in names}


def with_targets(actor):
    """The actor with two procedures and one free parameter as shape targets."""
    rng = np.random.default_rng(3)
    targets = {}
    for name in ("HEAD_TURN", "LEFT_EYELID", "PUFF"):
        delta = np.zeros_like(actor.points)
        rows = rng.choice(actor.n_vertices, 300, replace=False)
        delta[rows] = rng.normal(0, 2.0, (300, 3))
        targets[name] = delta
    return actor.replace(targets=targets)


@pytest.mark.parametrize("which", ["ada", "bruno", "ada with targets", "bruno edited basics"])
def test_apply_parameters_as_before(which):
    actor = fc.builtin_actor(which.split()[0])
    # the reference predates the detected lid contours (the blink closing between them, the
    # lids meeting over the eyeball): without them both take the same lid profile
    actor = actor.replace(landmarks={k: i for k, i in actor.landmarks.items() if "_lid_" not in k})
    if "targets" in which:
        actor = with_targets(actor)
    if "basics" in which:
        actor = actor.with_basic_parameters(V_MAX=40.0, JAW_MAX=22.0, TURN_MAX=50.0, LIP_MAX=3.0)
    scale = float(np.abs(actor.points).max())
    rng = np.random.default_rng(11)
    for values in parameter_sets(actor, rng):
        new = fc.apply_parameters(actor, values)
        old = procedures_v0.apply_parameters(actor, values)
        close(new, old, scale)
        assert not np.shares_memory(new, actor.points)
    # clamped values as scripts give them
    wild = {name: 3.0 * (hi if hi else 1.0) for name, (lo, hi) in parameter_ranges(actor).items()}
    close(fc.apply_parameters(actor, wild, clamp=True), procedures_v0.apply_parameters(actor, wild, clamp=True), scale)


def with_arkit_targets(actor):
    """The actor with ICT/ARKit-named shapes driving its procedures (the jaw, the lips' closing,
    a blink and a wide eye, the eyes' looks, which also turn the eyeball)."""
    rng = np.random.default_rng(5)
    targets = {}
    for name in ("jawOpen", "mouthClose", "eyeBlink_L", "eyeWide_L", "eyeLookUp_L", "eyeLookDown_L"):
        delta = np.zeros_like(actor.points)
        rows = rng.choice(actor.n_vertices, 200, replace=False)
        delta[rows] = rng.normal(0, 1.0, (200, 3))
        targets[name] = delta
    return actor.replace(targets=targets)


def with_head(actor, kind):
    """The actor with another head region: one fading over the whole face (its moving rows turn
    by their own angles), or one over the top half only (not most of the mesh)."""
    y = actor.points[:, 1]
    if kind == "fading":
        weights = np.clip((y - y.min()) / np.ptp(y), 0.05, 0.97)
        head = fc.Region(np.arange(actor.n_vertices), actor.n_vertices, weights)
    else:
        top = np.flatnonzero(y > np.median(y))
        head = fc.Region(top, actor.n_vertices, np.where(y[top] > np.quantile(y, 0.75), 1.0, 0.5))
    return actor.replace(regions={**actor.regions, "head": head})


def blas_sums_with_fma() -> bool:
    """Whether this machine's BLAS multiplies by a 3x3 matrix as fma(a2, b2, fma(a1, b1, a0 b0))
    (OpenBLAS's kernels here), which the frame's kernel reproduces: then the kernel's frames are
    the numpy frame plan's bit for bit; elsewhere its 3x3 products differ in the last bit."""
    from fractions import Fraction

    rng = np.random.default_rng(2)
    m, x = rng.normal(size=(3, 3)), rng.normal(size=(3, 200)) * 100

    def fma(a, b, c):
        return float(Fraction(a) * Fraction(b) + Fraction(c))

    chain = [[fma(m[i, 2], x[2, k], fma(m[i, 1], x[1, k], m[i, 0] * x[0, k])) for k in range(200)] for i in range(3)]
    return np.array_equal(m @ x, np.array(chain)) and np.array_equal(x.T @ m.T, np.array(chain).T)


BITWISE_TURNS = blas_sums_with_fma()


@pytest.mark.parametrize("which", ["ada", "bruno", "ada with targets", "ada with arkit targets",
                                   "bruno with a fading head", "ada with half a head", "bruno with wide basics",
                                   "generated"])
def test_apply_parameters_as_the_unplanned_evaluation(which):
    """The frame's kernel computes what the rig's evaluation over the whole mesh computed, on the
    current compiled rig (detected lid contours, targets of every kind, heads of every layout,
    angles beyond the sine series'), and bit for bit what the numpy frame plan computed."""
    actor = fc.generate_face(vertices=6000, name="small") if which == "generated" else \
        fc.builtin_actor(which.split()[0])
    if "arkit" in which:
        actor = with_arkit_targets(actor)
    elif "targets" in which:
        actor = with_targets(actor)
    if "head" in which:
        actor = with_head(actor, "fading" if "fading" in which else "half")
    if "wide" in which:   # a wide-open jaw and lid turn beyond 1.5 rad: numpy's sines
        actor = actor.with_basic_parameters(JAW_MAX=100.0, TURN_MAX=120.0, EYELID_OPEN_MAX=95.0)
    scale = float(np.abs(actor.points).max())
    numpy_plan = frame_plan_v2.FramePlan(compiled_rig(actor))
    ranges, basics = parameter_ranges(actor), basic_parameters(actor)
    rng = np.random.default_rng(17)
    wild = {name: 3.0 * (hi if hi else 1.0) for name, (lo, hi) in ranges.items()}
    for values, clamp in [(values, False) for values in parameter_sets(actor, rng)] + [(wild, True)]:
        new = fc.apply_parameters(actor, values, clamp=clamp)
        close(new, procedures_v1.apply_parameters(actor, values, clamp=clamp), scale)
        close(new, numpy_plan.apply(check_values(values, ranges, clamp), basics), scale, 0 if BITWISE_TURNS else 1e-12)
        assert not np.shares_memory(new, actor.points)


# the OBJ reader ------------------------------------------------------------------------------
OBJ_TEXTS = {
    "plain": b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n",
    "quads, n-gons, slashes, negatives": (
        b"# made by hand\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 2 0.25\nv -1 -1 3e-2\n"
        b"vt 0 0\nvt 1 0\nvn 0 0 1\ng part\ns 1\nusemtl skin\n"
        b"f 1/1/1 2/2/1 3/1/1 4/2/1\nf 3//1 5//1 4//1\nf -1 -5 -4 -3 -2\nf\t1 2   6 \n"),
    "colours 0..1, CRLF, tabs": (
        b"v 0 0 0 0.1 0.2 0.3\r\nv\t1 0 0 1 0.5 0\r\nv 1 1 0 0 0 1\r\nv 0 1 0 0.25 0.25 0.25  \r\n"
        b"f 1 2 3 4\r\n"),
    "colours 0..255": b"v 0 0 0 10 20 255\nv 1 0 0 0 0 0\nv 0 1 0 128 64 32\nf 3 2 1\n",
    "some colours only": b"v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 0 1 0\nf 1 2 3\n",
    "exponents and signs": b"v +1.5e+2 -2.25E-3 .5\nv -0 1e308 -1e-308\nv 3 4 5\nf 1 2 3\n",
    "long polygon": b"".join(b"v %d %d 0\n" % (i, i * i) for i in range(9)) + b"f 1 2 3 4 5 6 7 8 9\n",
    "no final newline": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3",
    # the C readers (numpy's for a small block, Arrow's for a large one: CHUNK 64 and 7 below)
    # must round as Python does and hand back what they cannot read
    "hard-to-round digits": (b"v 0.1 0.30000000000000004 1.7976931348623157e308\n"
                             b"v 5e-324 2.2250738585072014e-308 -123456789.123456789012345\n"
                             b"v 9007199254740993 0.000000000000000000001 1\nf 1 2 3\nf 3 2 1\n"),
    "two spaces, a trailing blank": b"v 0  0 0\nv 1 0 0 \nv 0 1 0\nf 1 2 3\nf 1  3 2\nf 3 2 1 \n",
    "a slash after plain faces": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1 2 3\nf 1/1 3/1 2/1\n",
    "CRLF only": b"v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\nf 3 2 1\r\n",
    "more numbers later": b"v 0 0 0\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nf 1 2 3\nf 1 2 3 1\n",
    "kinds interleaved": (b"v 0 0 0\nvn 0 0 1\nf 1 2 3\nv 1 0 0\n# v 9 9 9\nv 0 1 0\nvt 0 0\nf 1/1 3/1 2/1\n"
                          b"v 1 1 1\ng x\n\nf 4 2 3\nvv 1 2 3\nff 1 2 3\n"),
}


@pytest.mark.parametrize("label", list(OBJ_TEXTS))
def test_obj_reader_as_before(label):
    data = OBJ_TEXTS[label]
    new, old = obj_ply.read_obj(data), obj_ply_v0.read_obj(data)
    for a, b in zip(new, old):
        if b is None:
            assert a is None
        else:
            close(a, b, tol=0)


@pytest.mark.parametrize("chunk", [obj_ply.CHUNK, 64, 7])
def test_obj_reader_in_small_passes_as_before(monkeypatch, chunk):
    """The reader works over the bytes in passes; lines cut across them read the same."""
    monkeypatch.setattr(obj_ply, "CHUNK", chunk)
    for data in OBJ_TEXTS.values():
        for a, b in zip(obj_ply.read_obj(data), obj_ply_v0.read_obj(data)):
            if b is None:
                assert a is None
            else:
                close(a, b, tol=0)


def test_obj_reader_on_a_written_face_as_before(ada, monkeypatch):
    data = obj_ply.write_obj(ada.points, ada.faces, ada.colors, "ada")
    for chunk in (obj_ply.CHUNK, 4096):
        monkeypatch.setattr(obj_ply, "CHUNK", chunk)
        for a, b in zip(obj_ply.read_obj(data), obj_ply_v0.read_obj(data)):
            close(a, b, tol=0)
    # without colours, quads with v/vt/vn corners
    quads = b"".join(b"v %.17g %.17g %.17g\n" % tuple(p) for p in ada.points[:400])
    quads += b"".join(b"f %d/%d/1 %d/%d/1 %d//1 %d\n" % (i, i, i + 1, i + 1, i + 21, i + 20) for i in range(1, 370))
    new, old = obj_ply.read_obj(quads), obj_ply_v0.read_obj(quads)
    assert new[1] is None and old[1] is None
    close(new[0], old[0], tol=0)
    close(new[2], old[2], tol=0)


BAD_OBJ = {
    "no vertices": b"f 1 2 3\n",
    "no faces": b"v 0 0 0\nv 1 0 0\nv 0 1 0\n",
    "two coordinates": b"v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n",
    "a word": b"v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n",
    "two corners": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n",
    "a bad index": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n",
}


@pytest.mark.parametrize("label", list(BAD_OBJ))
def test_obj_reader_refuses_as_before(label):
    with pytest.raises(fc.FaceError) as old:
        obj_ply_v0.read_obj(BAD_OBJ[label])
    with pytest.raises(fc.FaceError) as new:
        obj_ply.read_obj(BAD_OBJ[label])
    assert str(new.value).split(":")[0] == str(old.value).split(":")[0]


# profiles and the grid ---------------------------------------------------------------------------
def same_profiles(new, old):
    assert len(new) == len(old)
    for a, b in zip(new, old):
        assert a.plane == b.plane and a.closed == b.closed and len(a.pieces) == len(b.pieces)
        for field in ("pieces", "edges", "t"):
            for x, y in zip(getattr(a, field), getattr(b, field)):
                close(x, y, tol=0)


def same_grids(new, old):
    for field in ("points", "piece", "sources", "source_weights", "colors", "closed"):
        close(getattr(new, field), getattr(old, field), tol=0)
    assert new.region_weights.keys() == old.region_weights.keys()
    for name in new.region_weights:
        close(new.region_weights[name], old.region_weights[name], tol=0)


@pytest.mark.parametrize("which", ["ada", "bruno"])
def test_profiles_and_grids_as_before(which):
    actor = fc.builtin_actor(which)
    skin = actor.replace(regions={"skin": actor.regions["skin"]})
    lo, hi = actor.bounds()
    start = [lo[0], 0.5 * (lo[1] + hi[1]), lo[2]]
    centre = 0.5 * (lo + hi)
    series = [parallel_planes(actor, (0.2, 1, 0.1), 30), radial_planes(actor, centre, (0, 1, 0), 12)]
    for planes, spacing in zip(series, ("normalized", "spanning")):
        same_profiles(profiles(actor, planes, start, 5.0, "skin"), profiles_v0.profiles(actor, planes, start, 5.0,
                                                                                         "skin"))
        same_grids(generate_grid(skin, planes, 37, start, spacing=spacing, region="skin"),
                   grid_v0.generate_grid(skin, planes, 37, start, spacing=spacing, region="skin"))
    same_grids(generate_grid(actor, series[0], 50, start), grid_v0.generate_grid(actor, series[0], 50, start))  # paper


def test_profiles_of_an_inconsistently_wound_mesh_as_before():
    """Every seventh triangle turned over: the compiled linking reports the inconsistent winding
    and each plane is chained as an undirected graph, as before."""
    actor = fc.builtin_actor("ada")
    faces = np.array(actor.faces)
    faces[::7] = faces[::7, ::-1]
    flipped = fc.Actor(actor.points, faces, actor.colors, name="flipped")
    lo, hi = flipped.bounds()
    start = [lo[0], 0.5 * (lo[1] + hi[1]), lo[2]]
    planes = parallel_planes(flipped, (0.2, 1, 0.1), 30)
    same_profiles(profiles(flipped, planes, start), profiles_v0.profiles(flipped, planes, start))


# normals and the offscreen frame ---------------------------------------------------------------
def test_vertex_normals_as_before(ada):
    from reference import topology_v0

    from facecore.topology import face_incidence, vertex_normals

    faces = np.asarray(ada.faces)
    incidence = face_incidence(faces, ada.n_vertices)
    for values in ({}, {"VERTICAL_JAW": 0.8, "HEAD_TURN": 0.4, "LEFT_ZYGOMATIC": 1.0}):
        points = fc.apply_parameters(ada, values)
        old = topology_v0.vertex_normals(points, faces, incidence)
        close(vertex_normals(points, faces, incidence), old, tol=0)
        out = np.empty_like(points)
        assert vertex_normals(points, faces, None, out=out) is out
        close(out, old, tol=0)
    single = ada.points.astype(np.float32)  # computed in the points' own precision, as before
    close(vertex_normals(single, faces), topology_v0.vertex_normals(single, faces), tol=0)
    # an isolated vertex gets +Z, as before
    lonely = np.vstack([ada.points, [[0.0, 0.0, 0.0]]])
    close(vertex_normals(lonely, faces), topology_v0.vertex_normals(lonely, faces), tol=0)


def test_compiled_normals_as_before(ada):
    """``MeshNormals`` (the renderer's and the view's, compiled) computes numpy's normals bit for
    bit: real faces deformed, faces that name a corner twice or three times, an isolated vertex,
    and points and outputs of other types (converted, never compiled for again)."""
    from reference import topology_v0

    from facecore import _normals_kernel, mesh_normals

    mesh_normals.warm_up()
    signatures = list(_normals_kernel.vertex_normals.signatures)
    small = fc.generate_face(vertices=6000, name="small")
    for actor in (ada, fc.builtin_actor("bruno"), small):
        faces = np.asarray(actor.faces)
        normals = mesh_normals.MeshNormals(faces, actor.n_vertices)
        for values in ({}, {"VERTICAL_JAW": 0.8, "HEAD_TURN": 0.4, "LEFT_ZYGOMATIC": 1.0, "RIGHT_EYELID": 0.9}):
            points = fc.apply_parameters(actor, values)
            old = topology_v0.vertex_normals(points, faces)
            close(normals.into(points), old, tol=0)
            out = np.zeros((actor.n_vertices, 3))
            assert normals.into(points, out=out) is out
            close(out, old, tol=0)
    rng = np.random.default_rng(4)
    points = rng.normal(size=(40, 3))
    faces = rng.integers(0, 39, size=(90, 3)).astype(np.int32)   # vertex 39 in no face
    faces[:8, 1] = faces[:8, 0]
    faces[8:12, 2] = faces[8:12, 1]
    faces[12:14, 2] = faces[12:14, 0]
    faces[14:16] = faces[14:16, :1]
    old = topology_v0.vertex_normals(points, faces)
    assert (old[39] == [0.0, 0.0, 1.0]).all()
    normals = mesh_normals.MeshNormals(faces, 40)
    frozen = points.copy()
    frozen.flags.writeable = False
    fortran = np.zeros((40, 3), order="F")
    for given, out in ((points, None), (frozen, None), (points.T.copy().T, fortran), (points, np.zeros((40, 3)))):
        close(normals.into(given, out=out), old, tol=0)
    assert _normals_kernel.vertex_normals.signatures == signatures and len(signatures) == 1
    with pytest.raises(fc.FaceError, match="outside"):
        mesh_normals.MeshNormals(faces, 30)


def test_frame_with_normals_written_in_place_is_the_frame_as_before(ada):
    """The renderer computes the normals straight into VTK's array: the image is the one the
    copying renderer made."""
    pytest.importorskip("pyvista")
    from reference import topology_v0

    from facecore.rendering import FrameRenderer

    points = fc.apply_parameters(ada, {"VERTICAL_JAW": 0.8, "HEAD_TURN": 0.4, "LEFT_EYELID": 0.7})
    try:
        renderer = FrameRenderer(ada, (160, 120))
    except Exception as exc:  # no OpenGL context to be had
        pytest.skip(f"offscreen rendering unavailable: {exc}")
    with renderer:
        new = renderer.frame(points)
        for mesh in renderer.meshes:  # the old path: copy points and normals into VTK
            mesh.points[:] = points
            mesh.point_data["Normals"][:] = topology_v0.vertex_normals(points, np.asarray(ada.faces))
            mesh.GetPoints().Modified()
            mesh.GetPointData().GetNormals().Modified()
        old = renderer.frame()
    np.testing.assert_array_equal(new, old)


def test_edges_as_before(ada):
    """``topology.edges`` by sorted int64 keys gives the rows np.unique(axis=0) gave, in the same
    order and of the faces' integer type: a real mesh, its faces as int32, faces naming a
    corner twice, a single degenerate face and none."""
    from reference import topology_v0

    from facecore.topology import edges

    rng = np.random.default_rng(7)
    cases = [np.asarray(ada.faces), np.asarray(ada.faces).astype(np.int32), rng.integers(0, 40, (300, 3)),
             np.array([[0, 0, 0]]), np.zeros((0, 3), dtype=np.int64)]
    for faces in cases:
        ours, old = edges(faces), topology_v0.edges(faces)
        assert ours.dtype == old.dtype and ours.shape == old.shape and np.array_equal(ours, old)
