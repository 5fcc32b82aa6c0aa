"""One camera table for the editor and the videos, in the README's frame (+Z front, +X the
actor's left): the profile shows the actor's left side."""
import numpy as np
import pytest

import facecore as fc
from facecore.cameras import CAMERAS, camera_position, camera_preset


def test_presets_point_where_their_names_say():
    np.testing.assert_allclose(camera_preset("front").direction(), [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(camera_preset("profile").direction(), [1, 0, 0], atol=1e-12)   # the actor's left
    np.testing.assert_allclose(camera_preset("right").direction(), [-1, 0, 0], atol=1e-12)
    x, y, z = camera_preset("three-quarter").direction()
    assert x > 0 and y > 0 and z > x       # in front, turned a little to the left and raised
    for preset in CAMERAS.values():
        assert np.linalg.norm(preset.direction()) == pytest.approx(1.0)
    position, focal, up = camera_position("profile", [1.0, 2.0, 3.0], 100.0)
    np.testing.assert_allclose(position, [101.0, 2.0, 3.0], atol=1e-9)
    np.testing.assert_allclose(up, [0, 1, 0])
    with pytest.raises(fc.FaceError, match="unknown view 'top'; the views are front, three-quarter"):
        camera_preset("top")


def test_the_renderer_places_its_cameras_from_the_table(ada):
    pytest.importorskip("pyvista")
    from facecore.rendering import FrameRenderer

    views = list(CAMERAS)
    with FrameRenderer(ada, (48, 48), views) as renderer:
        for k, view in enumerate(views):
            renderer.plotter.subplot(0, k)
            camera = renderer.plotter.camera
            seen = np.asarray(camera.position) - np.asarray(camera.focal_point)
            np.testing.assert_allclose(seen / np.linalg.norm(seen), camera_preset(view).direction(), atol=1e-6)
            np.testing.assert_allclose(camera.up, [0, 1, 0], atol=1e-6)
