"""The rig's frame as one compiled call (``animation.frame_kernel``): its warm-up, and the plan's
layout where a rig's data would otherwise be read twice. That its frames are the numpy
evaluations' is ``test_same_results.test_apply_parameters_as_the_unplanned_evaluation``."""
import numpy as np

import facecore as fc
from facecore.animation import frame_plan
from facecore.animation.procedures import parameter_ranges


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


def test_output_runs_cover_every_row_once_by_source_and_kind():
    local = np.array([-1, -1, 0, 1, 2, -1, 3, 4])
    kind = np.array([-2, -1, -1, 5, 6, 7, -2, -2])
    runs = frame_plan._runs(local, kind)
    assert runs.tolist() == [[0, 1, -1, -2], [1, 2, -1, -1], [2, 3, 0, -1], [3, 5, 1, 5], [5, 6, -1, 7],
                             [6, 8, 3, -2]]
    assert frame_plan._runs(local[:0], kind[:0]).shape == (0, 4)
