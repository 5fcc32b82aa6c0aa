import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import facecore as fc

N = 12


def region(draw_weights):
    return st.dictionaries(st.integers(0, N - 1), draw_weights, max_size=N).map(
        lambda d: fc.Region(list(d), N, list(d.values()) if d else None))


hard = region(st.just(1.0))
soft = region(st.sampled_from([0.25, 0.5, 0.75, 1.0]))


def test_hand_computed_set_operations():
    a = fc.Region([1, 2, 3], 6, [1.0, 0.5, 0.25])
    b = fc.Region([2, 3, 4], 6, [0.25, 1.0, 1.0])
    union = a | b
    np.testing.assert_array_equal(union.indices, [1, 2, 3, 4])
    np.testing.assert_array_equal(union.weights, [1.0, 0.5, 1.0, 1.0])
    inter = a & b
    np.testing.assert_array_equal(inter.indices, [2, 3])
    np.testing.assert_array_equal(inter.weights, [0.25, 0.25])
    diff = a - b  # min(a, 1 - b)
    np.testing.assert_array_equal(diff.indices, [1, 2])
    np.testing.assert_array_equal(diff.weights, [1.0, 0.5])
    comp = ~a
    np.testing.assert_array_equal(comp.indices, [0, 2, 3, 4, 5])
    np.testing.assert_array_equal(comp.weights, [1.0, 0.5, 0.75, 1.0, 1.0])
    sym = fc.Region([1, 2], 6) ^ fc.Region([2, 3], 6)
    np.testing.assert_array_equal(sym.indices, [1, 3])


@given(hard, hard)
def test_hard_regions_follow_python_sets(a, b):
    sa, sb = set(a.indices.tolist()), set(b.indices.tolist())
    assert set((a | b).indices.tolist()) == sa | sb
    assert set((a & b).indices.tolist()) == sa & sb
    assert set((a - b).indices.tolist()) == sa - sb
    assert set((a ^ b).indices.tolist()) == sa ^ sb
    assert set((~a).indices.tolist()) == set(range(N)) - sa


@given(soft, soft)
def test_de_morgan_and_idempotence(a, b):
    assert ~(a | b) == (~a & ~b)
    assert ~(a & b) == (~a | ~b)
    assert a | a == a
    assert a & a == a
    assert (a | b) == (b | a) and (a & b) == (b & a)


@given(soft, soft, soft)
@settings(max_examples=50)
def test_associativity_and_distributivity(a, b, c):
    assert (a | b) | c == a | (b | c)
    assert (a & b) & c == a & (b & c)
    assert a & (b | c) == (a & b) | (a & c)


def test_region_validation():
    with pytest.raises(fc.FaceError, match="vertex 7"):
        fc.Region([7], 5)
    with pytest.raises(fc.FaceError, match=r"\(0, 1\]"):
        fc.Region([1], 5, [0.0])
    with pytest.raises(fc.FaceError, match="different meshes"):
        fc.Region([1], 5) | fc.Region([1], 6)
    with pytest.raises(AttributeError):
        fc.Region([1], 5).indices = None


def test_duplicates_keep_the_largest_weight():
    r = fc.Region([3, 1, 3], 5, [0.2, 0.5, 0.9])
    np.testing.assert_array_equal(r.indices, [1, 3])
    np.testing.assert_array_equal(r.weights, [0.5, 0.9])
    assert 3 in r and 2 not in r and len(r) == 2
