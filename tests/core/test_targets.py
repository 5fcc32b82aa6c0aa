"""Sparse shape targets: what an actor keeps of a blendshape (the rows it moves)."""
import numpy as np
import pytest

import facecore as fc
from facecore.targets import SparseTargets


def test_sparse_targets_are_the_dense_ones(ada, tmp_path):
    rng = np.random.default_rng(1)
    dense = np.zeros((ada.n_vertices, 3))
    rows = np.sort(rng.choice(ada.n_vertices, 50, replace=False))
    dense[rows] = rng.normal(size=(50, 3))
    sparse = SparseTargets.from_dense({"bump": dense}, ada.n_vertices)
    np.testing.assert_array_equal(sparse.sparse("bump")[0], rows)
    np.testing.assert_array_equal(sparse["bump"], dense)
    actor = ada.replace(targets=sparse)
    assert actor.targets is sparse                                  # kept as it is, not densified
    np.testing.assert_allclose(fc.apply_parameters(actor, {"bump": 0.5}) - ada.points, 0.5 * dense)
    back = fc.load_project(fc.save_project(fc.Project([actor]), tmp_path / "t.hfp")).actors["ada"]
    np.testing.assert_array_equal(back.targets["bump"], dense)     # saved sparse, read back exactly


def test_a_loader_runs_on_first_use_only():
    calls = []

    def load():
        calls.append(1)
        return {"a": (np.array([1, 3]), np.ones((2, 3)))}

    targets = SparseTargets(5, load, names=["a"])
    assert list(targets) == ["a"] and "a" in targets and len(targets) == 1 and not calls
    assert targets["a"][3, 0] == 1.0 and targets["a"][0, 0] == 0.0 and calls == [1]
    targets.sparse("a")
    assert calls == [1]


@pytest.mark.parametrize("rows, deltas, message", [
    ([3, 1], np.zeros((2, 3)), "sorted unique"),
    ([0, 9], np.zeros((2, 3)), "sorted unique"),
    ([0, 1], np.zeros((2, 2)), r"deltas \(k, 3\)"),
    ([0, 1], np.full((2, 3), np.nan), "non-finite"),
])
def test_bad_sparse_targets(rows, deltas, message):
    with pytest.raises(fc.FaceError, match=message):
        SparseTargets(5, {"t": (np.array(rows), deltas)})
