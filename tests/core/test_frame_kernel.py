"""The rig's frame as one compiled call (``animation.frame_kernel``): its warm-up, and the plan's
layout where a rig's data would otherwise be read twice. That its frames are the numpy
evaluations' is ``test_same_results.test_apply_parameters_as_the_unplanned_evaluation``."""
import numpy as np

import facecore as fc
from facecore.animation import frame_plan
from facecore.animation.procedures import compiled_rig, parameter_ranges


def test_warm_up_compiles_what_the_frames_of_a_real_face_run():
    """The editor warms the kernel up in the background; a frame afterwards finds its compiled
    code loaded (numba compiles once per argument types: a type the warm-up missed would compile
    again on the first slider move, seconds on this machine)."""
    from facecore.animation import frame_kernel

    frame_plan.warm_up()
    assert len(frame_kernel.frame.signatures) == 1
    ada = fc.builtin_actor("ada")
    shapes = {"PUFF": np.where(np.arange(ada.n_vertices)[:, None] % 7 == 0, 0.5, 0.0) * np.ones(3)}
    for actor in (ada, ada.replace(targets=shapes), ada.with_basic_parameters(JAW_MAX=100.0)):
        for values in ({}, {"VERTICAL_JAW": 1.0, "LEFT_EYELID": 1.0, "RIGHT_EYELID": -0.5},
                       {"HEAD_TURN": 0.5, "MOVE_LEFT_EYE_HORIZONTAL": 0.3, "CLOSE_LOWER_LIP": 0.4},
                       {name: 0.6 * hi for name, (lo, hi) in parameter_ranges(actor).items()}):
            fc.apply_parameters(actor, values)
    assert len(frame_kernel.frame.signatures) == 1


def test_lift_rows_once_each_the_last_entry_kept():
    """A row twice in a lid's lift (in both lids' regions) was lifted once by numpy's fancy
    assignment, by its last entry; the kernel lifts each position it is given."""
    rows, data = frame_plan._once(np.array([5, 2, 5, 9, 2]), np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    assert rows.tolist() == [5, 9, 2] and data.tolist() == [3.0, 4.0, 5.0]


def test_sums_by_row_hold_every_field_of_a_row_in_field_order():
    """A sum of fields is laid out by row: each row of the block that a field moves once, its
    fields in order with their (3,) displacements, and the kernel's product M c is numpy's."""
    local = np.array([-1, 0, 1, 2, -1, 3])
    fields = [("a", np.array([1, 3]), np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])),
              ("b", np.array([3, 5]), np.array([[0.5, 0.0, -1.0], [7.0, 8.0, 9.0]])),
              ("c", np.array([1]), np.array([[-2.0, 0.25, 0.0]]))]
    starts, cols, data, positions = frame_plan._Sum(fields, local).arrays
    assert positions.tolist() == [0, 2, 3] and starts.tolist() == [0, 2, 4, 5]
    assert cols.tolist() == [0, 2, 0, 1, 1]
    assert data.tolist() == [[1, 2, 3], [-2, 0.25, 0], [4, 5, 6], [0.5, 0, -1], [7, 8, 9]]
    from facecore.animation import frame_kernel

    block, c = np.arange(12.0).reshape(4, 3), np.array([0.5, -3.0, 2.0])
    expected = block.copy()
    for (_, idx, unit), cj in zip(fields, c):
        expected[local[idx]] += unit * cj
    frame_kernel._sum_into(block, starts, cols, data, positions, c)
    np.testing.assert_allclose(block, expected, rtol=0, atol=1e-15)


def test_rows_codes_name_each_rows_source_and_turn():
    """Each row's position in the block (-1: the rest points) and how the head turns it (-2 not,
    -1 wholly, else the index of its own angle, after the other spans')."""
    ada = fc.builtin_actor("ada")
    plan = compiled_rig(ada).plan
    local, kind = plan.layout[2], plan.layout[3]
    assert (local[plan.support] == np.arange(len(plan.support))).all()
    assert (np.delete(local, plan.support) == -1).all()
    head = plan.head   # the rig's head: the rows it turns wholly and the fading ones
    assert (kind[head.full] == -1).all()
    assert kind[head.part].tolist() == list(range(plan.span_ptr[-2], plan.span_ptr[-1]))
    outside = np.setdiff1d(np.arange(ada.n_vertices), np.r_[head.full, head.part])
    assert (kind[outside] == -2).all()
