"""[fitness] robot_localize: robot fitness with the pose corrector running in the situated
kernel (as gpvac simulate and the robot run it), and nothing changed without the key."""

import numpy as np

from gpvac.evolve import EvaluationPool, Problem
from gpvac.primitives import parse_program
from gpvac.robot.situated import SituatedEvaluator
from tests.evolve._tiny import tiny_config

ROBOT = ("fitness.primitive_set=vacuum-3", "fitness.world=robot", "fitness.robot_minutes=1.5",
         "fitness.robot_noise=true", "fitness.function=auc")


def test_robot_localize_scores_programs_with_the_corrector_on(tmp_path):
    off = Problem(tiny_config(tmp_path, *ROBOT))
    on = Problem(tiny_config(tmp_path, *ROBOT, "fitness.robot_localize=true"))
    assert not off.spec.robot.localize and "localize" not in repr(off.spec.robot)  # old runs keep their digest
    assert on.spec.robot.localize and "localize=True" in repr(on.spec.robot)
    prog = parse_program("prog2(goto_uncleaned, if_obstacle_ahead(turn_random, forward))", on.config.primitive_set)
    cases = on.spec.robot.cases(on.train_rooms)
    want = SituatedEvaluator(cases, minutes=1.5, localize=True).evaluate([prog]).fitness("auc")
    with EvaluationPool(on.spec, 1) as pool:
        got_on = pool.evaluate([prog], 0, "robot")
    with EvaluationPool(off.spec, 1) as pool:
        got_off = pool.evaluate([prog], 0, "robot")
    np.testing.assert_array_equal(got_on, want)
    assert got_on[0] != got_off[0]  # drift corrected: a different run

