"""The rig's frame as one compiled call (``animation.frame_kernel``): its warm-up, and the plan's
layout (the sums by classes of rows, the head's runs). That its frames are the numpy
evaluations' is ``test_same_results.test_apply_parameters_as_the_unplanned_evaluation``."""
import itertools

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


def test_sums_by_class_hold_every_field_of_a_row_in_field_order():
    """A sum of fields is laid out by classes of rows, the rows of a class moved by the same
    fields: each row that a field moves once, its fields in order with their (3,) displacements
    (field after field over the class's rows), and the kernel's product M c is numpy's."""
    fields = [("a", np.array([1, 3]), np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])),
              ("b", np.array([3, 5]), np.array([[0.5, 0.0, -1.0], [7.0, 8.0, 9.0]])),
              ("c", np.array([1]), np.array([[-2.0, 0.25, 0.0]]))]
    classes, rows, field_ptr, cols, units = frame_plan._Sum(fields, np.arange(6)).arrays
    # row 1: fields a, c; row 3: a, b; row 5: b, each its own class
    found = {int(rows[a]): (cols[field_ptr[g]:field_ptr[g + 1]].tolist(), b - a)
             for g, (a, b) in enumerate(itertools.pairwise(classes))}
    assert found == {1: ([0, 2], 1), 3: ([0, 1], 1), 5: ([1], 1)}
    assert sorted(rows.tolist()) == [1, 3, 5] and len(units) == 3 * 5
    from facecore.animation import frame_kernel

    points, c = np.arange(18.0).reshape(6, 3), np.array([0.5, -3.0, 2.0])
    expected = points.copy()
    for (_, idx, unit), cj in zip(fields, c):
        expected[idx] += unit * cj
    frame_kernel._sum_into(points, classes, rows, field_ptr, cols, units, c, np.empty(3))
    np.testing.assert_allclose(points, expected, rtol=0, atol=1e-15)


def test_sums_by_class_on_a_real_face():
    """The classes of a real rig's sums hold each of its rows once with every field that moves
    it, the fields in order, and each field's units where the rig has them."""
    rig = compiled_rig(fc.builtin_actor("bruno"))
    fields = rig.early_fields
    classes, rows, field_ptr, cols, units = frame_plan._Sum(fields, np.arange(rig.n)).arrays
    assert len(np.unique(rows)) == len(rows) == len(np.unique(np.concatenate([f[1] for f in fields])))
    offset = 0
    for g, (a, b) in enumerate(itertools.pairwise(classes)):
        class_rows, class_cols = rows[a:b], cols[field_ptr[g]:field_ptr[g + 1]]
        assert (np.diff(class_cols) > 0).all()
        for j in range(len(fields)):
            _, idx, unit = fields[j]
            inside = np.isin(class_rows, idx)
            assert inside.all() == (j in class_cols) and (inside.all() or not inside.any())
        for j in class_cols:
            _, idx, unit = fields[j]
            unit = np.asarray(unit).reshape(-1, 3)
            order = np.searchsorted(idx, class_rows) if (np.diff(idx) > 0).all() else \
                np.array([np.flatnonzero(idx == r)[0] for r in class_rows])
            assert np.array_equal(units[offset:offset + 3 * (b - a)].reshape(-1, 3), unit[order])
            offset += 3 * (b - a)
    assert offset == len(units)


def test_head_rows_name_each_rows_turn():
    """The block holds the rows any procedure moves; the head's turn is laid out as each block
    row's kind (-2 left, -1 turned wholly, else the index of its own angle: its weight's, each
    weight once after the other spans'), the runs [start, stop) of the rows it turns wholly and
    of those it leaves, and its fading rows outside the block with their angles."""
    ada = fc.builtin_actor("ada")
    plan = compiled_rig(ada).plan
    rest, rest_block, support, kind, full, still, fading, angle = plan.layout[:8]
    assert np.array_equal(rest_block, rest[support]) and (np.diff(support) > 0).all()
    head = plan.head   # the rig's head: the rows it turns wholly and the fading ones
    every = np.full(ada.n_vertices, -2)
    every[head.full] = -1
    every[head.part] = 0
    assert np.array_equal(kind < 0, every[support] < 0) and (kind[kind < 0] == every[support][kind < 0]).all()
    # a fading row's angle is its weight's (each weight once, after the other spans')
    fade = head.part[np.isin(head.part, support)]
    angles = kind[np.searchsorted(support, fade)]
    assert (angles >= plan.span_ptr[-2]).all() and (angles < plan.span_ptr[-1]).all()
    assert np.array_equal(plan.angle_sources[0, angles], head.part_w[np.isin(head.part, support)])
    assert plan.span_ptr[-1] - plan.span_ptr[-2] == len(np.unique(head.part_w))
    every[head.part] = np.searchsorted(np.unique(head.part_w), head.part_w) + plan.span_ptr[-2]

    def rows(runs):
        assert (runs[:, 0] < runs[:, 1]).all() and (runs[1:, 0] > runs[:-1, 1]).all()   # apart, in order
        return np.concatenate([np.arange(a, b) for a, b in runs])

    assert np.array_equal(rows(full), np.flatnonzero(every == -1))
    assert np.array_equal(rows(still), np.flatnonzero(every == -2))
    assert np.array_equal(fading, np.setdiff1d(head.part, support)) and np.array_equal(angle, every[fading])
    assert np.array_equal(kind, every[support])
