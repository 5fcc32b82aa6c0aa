"""Ambient occlusion from depth maps (facecore.occlusion): known answers on spheres."""
import numpy as np
import pytest
import trimesh

import facecore as fc
from facecore.occlusion import ambient_occlusion, sphere_directions


def test_directions_are_unit_and_even():
    d = sphere_directions(200)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    assert np.abs(d.mean(axis=0)).max() < 0.02          # no side favoured


def test_a_convex_surface_sees_its_whole_sky_and_what_is_inside_none():
    outer = trimesh.creation.icosphere(subdivisions=3, radius=50.0)
    inner = trimesh.creation.icosphere(subdivisions=2, radius=10.0)
    points = np.vstack([outer.vertices, inner.vertices])
    faces = np.vstack([outer.faces, inner.faces + len(outer.vertices)])
    ao = ambient_occlusion(points, faces, directions=32, size=256)
    assert ao[: len(outer.vertices)].min() > 0.9
    assert ao[len(outer.vertices):].max() == 0.0
    alone = ambient_occlusion(inner.vertices, inner.faces, directions=32, size=256)
    assert alone.min() > 0.9
    # a shell that blocks no sky (``occluders``: hair cards): the inside sees all of it, as alone
    open_shell = ambient_occlusion(points, faces, directions=32, size=256,
                                   occluders=np.arange(len(faces)) >= len(outer.faces))
    assert open_shell.min() > 0.9


def test_the_bottom_of_a_pit_sees_less_than_its_rim():
    """A cylinder open at the top (a well): the sky of a point on its floor is the cone through
    the opening, cos-weighted sin^2 of the cone's half-angle, 1/5 for a well twice as deep as
    its radius (tan = r / depth = 1/2)."""
    well = trimesh.creation.cylinder(radius=10.0, height=20.0, sections=48)
    top = well.vertices[:, 2].max()
    keep = ~(well.vertices[well.faces][:, :, 2] > top - 1e-6).all(axis=1)   # lid off
    floor = trimesh.creation.box(extents=(200, 200, 2))
    floor.apply_translation((0, 0, top + 1.0))
    # a plate with a hole over the well, so that only the well's mouth lets light in
    plate = trimesh.creation.annulus(r_min=10.0, r_max=100.0, height=0.5, sections=48)
    plate.apply_translation((0, 0, top + 0.25))
    points = np.vstack([well.vertices, plate.vertices])
    faces = np.vstack([well.faces[keep], plate.faces + len(well.vertices)])
    normals = np.tile([0.0, 0.0, 1.0], (len(points), 1))
    ao = ambient_occlusion(points, faces, normals=normals, directions=160, size=160, tolerance=0.3)
    bottom = np.flatnonzero(np.isclose(well.vertices[:, 2], well.vertices[:, 2].min())
                            & (np.linalg.norm(well.vertices[:, :2], axis=1) < 1e-6))
    assert ao[bottom] == pytest.approx(0.2, abs=0.06)


def test_bad_input_is_refused():
    with pytest.raises(fc.FaceError, match="points must be"):
        ambient_occlusion(np.zeros((4, 2)), np.zeros((1, 3), int))
    with pytest.raises(fc.FaceError, match="directions must be"):
        ambient_occlusion(np.zeros((3, 3)), np.array([[0, 1, 2]]), directions=2)
    with pytest.raises(fc.FaceError, match="occluders"):
        ambient_occlusion(np.eye(3), np.array([[0, 1, 2]]), occluders=np.ones(2, dtype=bool))
