"""As-rigid-as-possible deformation (facecore.interpolation.arap), the dense fit's fold-free relax."""
import numpy as np
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from facecore.interpolation.arap import best_similarities, deform
from facecore.interpolation.correspondence import _factorize
from facecore.topology import edges as mesh_edges

SPHERE = trimesh.creation.icosphere(subdivisions=3, radius=50.0)
EDGES = mesh_edges(SPHERE.faces)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2 ** 31 - 1), st.floats(0.6, 1.8))
def test_the_local_step_finds_a_known_similarity(seed, scale):
    turn = Rotation.random(random_state=seed).as_matrix()
    moved = SPHERE.vertices @ turn.T * scale + [3.0, -2.0, 7.0]
    found = best_similarities(SPHERE.vertices, moved, EDGES)
    np.testing.assert_allclose(found, np.broadcast_to(scale * turn, found.shape), atol=1e-9)
    rigid = best_similarities(SPHERE.vertices, moved, EDGES, scale=None)
    np.testing.assert_allclose(rigid, np.broadcast_to(turn, rigid.shape), atol=1e-9)


def test_a_mirrored_ring_gets_a_rotation_not_a_reflection():
    mirrored = SPHERE.vertices * [-1.0, 1.0, 1.0]
    found = best_similarities(SPHERE.vertices, mirrored, EDGES, scale=None)
    assert np.allclose(np.linalg.det(found), 1.0)


def test_a_freed_cap_returns_to_the_rigid_motion_of_its_surroundings():
    """Half the sphere turned and shifted rigidly, the other half (free, no data) crumpled: the
    global and local steps bring the free half back onto the same rigid motion (energy 0)."""
    rest = SPHERE.vertices
    turn = Rotation.from_euler("xyz", [20, -35, 50], degrees=True).as_matrix()
    goal = rest @ turn.T + [10.0, 0.0, -4.0]
    free = rest[:, 2] > 0.0
    start = goal.copy()
    start[free] += np.random.default_rng(1).normal(0.0, 1.0, (free.sum(), 3))

    out = deform(rest, start, free, EDGES, start[free], np.zeros(free.sum()), 1.0, 60, _factorize, scale=None)
    assert np.abs(out[~free] - goal[~free]).max() == 0.0          # held bit for bit
    assert np.abs(out - goal).max() < 1e-3 * 50.0


def test_the_data_term_pulls_free_vertices_onto_their_targets():
    rest = SPHERE.vertices
    free = rest[:, 2] > 20.0
    lifted = rest.copy()
    lifted[free] *= 1.0 + 0.1 * (rest[free, 2:] - 20.0) / 30.0      # a smooth bulge as the targets
    targets = lifted[free]
    out = deform(rest, rest, free, EDGES, targets, np.full(free.sum(), 100.0), 1.0, 10, _factorize)
    assert np.abs(out[free] - targets).max() < 0.05 * np.abs(targets - rest[free]).max()
