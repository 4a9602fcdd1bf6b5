"""vacuum-5's full speed guard (Avoid with the front lights, the stall memory and Recall) in
both executors: the situated kernel gives SimRobot's floats, the guard is part of the
primitive set (nothing else to pass), and it keeps the same programs off obstacles."""

from __future__ import annotations

import numpy as np
import pytest

from gpvac.primitives import VACUUM4, VACUUM5, Program, get_primitive_set, parse_program
from gpvac.primitives.files import load_any_program
from gpvac.robot.situated import SituatedCase, SituatedEvaluator, reference_run
from gpvac.robot.strategies import build_strategy
from gpvac.robot.strategies.evolved import program_guard
from gpvac.sim.rooms import load_room
from tests.robot.test_situated_twin import FIELDS, _programs, assert_kernel_is_twin

LANE_BOUNCE = "prog2(lane_forward, if_cleaned_right(turn_left, if_obstacle_ahead(turn_random, turn_right)))"


def test_vacuum5_is_vacuum4_under_the_full_guard():
    assert VACUUM5.names() == VACUUM4.names()
    assert [p.opcode for p in VACUUM5.primitives] == [p.opcode for p in VACUUM4.primitives]
    assert (VACUUM4.guard, VACUUM5.guard) == ("sonar", "full")
    assert get_primitive_set("vacuum-5") is VACUUM5
    full = program_guard(parse_program("goto_uncleaned", VACUUM5))
    sonar = program_guard(parse_program("goto_uncleaned", VACUUM4))
    assert full.memory is not None and full.bumps and full.recall is not None and not full.turn
    assert sonar.memory is None and not sonar.bumps and sonar.recall is None and not sonar.turn


@pytest.mark.parametrize("localize", [False, True], ids=["odometry", "corrector"])
def test_kernel_equals_simrobot_under_the_full_guard_on_random_programs(localize, monkeypatch):
    monkeypatch.setenv("GPVAC_CORRECTOR", "numba")
    programs = _programs(20, 8, VACUUM5)
    cases, kernel = assert_kernel_is_twin(programs, 0.5, localize=localize)
    assert kernel.coverage.max() > 0.05 and kernel.actions.min() >= 1
    # the same programs under the sonar guard touch obstacles many times more often
    sonar = SituatedEvaluator(cases, minutes=0.5, localize=localize, guard="sonar").evaluate(programs)
    assert sonar.collisions.sum() >= 10 and kernel.collisions.sum() * 4 <= sonar.collisions.sum()


@pytest.mark.parametrize("source,room,minutes,options", [
    ("goto_uncleaned", "living_room", 4.0, {}),
    ("experiments/programs/lane_sweep_vacuum4.txt", "two_rooms_door", 3.0, {"localize": True}),
    (LANE_BOUNCE, "living_room", 2.0, {"lighting": "half", "flow": False}),
])
def test_kernel_equals_simrobot_under_the_full_guard_over_minutes(source, room, minutes, options, monkeypatch):
    """Minutes of light onsets, stall memories and recalled echoes: the same floats."""
    monkeypatch.setenv("GPVAC_CORRECTOR", "numba")
    if source.endswith(".txt"):
        program = Program(VACUUM5, load_any_program(source).nodes)  # the vacuum-4 file's tree in vacuum-5
    else:
        program = parse_program(source, VACUUM5)
    case = SituatedCase(load_room(room), 0, 5)
    k = SituatedEvaluator([case], minutes=minutes, **options).evaluate([program])
    ref = reference_run(program, case, minutes, **options)
    for f in FIELDS:
        assert getattr(k, f)[0, 0] == ref[f], f
    assert ref["coverage"] > 0.1 and ref["actions"] > 20


def test_the_guard_follows_the_program_and_can_be_overridden():
    """A vacuum-5 program runs under the full guard with nothing passed; an explicit guard
    wins; an encoded batch (no set) runs under the evaluator's guard."""
    from gpvac.primitives.encode import encode_programs

    case = SituatedCase(load_room("living_room"), 0, 5)
    v4 = parse_program("goto_uncleaned", VACUUM4)
    v5 = parse_program("goto_uncleaned", VACUUM5)
    ev = SituatedEvaluator([case], minutes=2.0)
    sonar, full = ev.evaluate([v4]), ev.evaluate([v5])
    assert sonar.collisions[0, 0] > full.collisions[0, 0]
    forced = SituatedEvaluator([case], minutes=2.0, guard="full").evaluate([v4])
    assert forced.distance[0, 0] == full.distance[0, 0]
    batch = SituatedEvaluator([case], minutes=2.0, guard="full").evaluate(encode_programs([v4]))
    assert batch.distance[0, 0] == full.distance[0, 0]
    assert ev.evaluate(encode_programs([v5])).distance[0, 0] == sonar.distance[0, 0]
    # what gpvac simulate / compare / deploy build for the program file's set
    plan = build_strategy("experiments/programs/goto_uncleaned.txt", room=load_room("living_room"))
    assert plan.arbiter.behaviors[1][0].recall is None


def test_a_bad_guard_is_refused_naming_the_choices():
    with pytest.raises(ValueError, match="'sonar', 'full'"):
        SituatedEvaluator([SituatedCase(load_room("bedroom"))], minutes=1.0, guard="lights")


def test_evolution_in_vacuum5_scores_fitness_under_the_full_guard(tmp_path):
    """[fitness] primitive_set = "vacuum-5": the workers' situated kernel runs the full guard
    (what gpvac simulate then runs for the best), and vacuum-4 runs keep their digest."""
    from gpvac.evolve import EvaluationPool, Problem
    from tests.evolve._tiny import tiny_config

    robot = ("fitness.world=robot", "fitness.robot_minutes=1.5", "fitness.robot_noise=true", "fitness.function=auc")
    v4 = Problem(tiny_config(tmp_path, "fitness.primitive_set=vacuum-4", *robot))
    v5 = Problem(tiny_config(tmp_path, "fitness.primitive_set=vacuum-5", *robot))
    assert v4.spec.robot.guard == "sonar" and "guard" not in repr(v4.spec.robot)
    assert v5.spec.robot.guard == "full" and "guard='full'" in repr(v5.spec.robot)
    prog = parse_program("prog2(goto_uncleaned, if_obstacle_ahead(turn_random, forward))", VACUUM5)
    cases = v5.spec.robot.cases(v5.train_rooms)
    want = SituatedEvaluator(cases, minutes=1.5).evaluate([prog]).fitness("auc")
    with EvaluationPool(v5.spec, 1) as pool:
        got = pool.evaluate([prog], 0, "robot")
    np.testing.assert_array_equal(got, want)
    with EvaluationPool(v4.spec, 1) as pool:
        assert pool.evaluate([Program(VACUUM4, prog.nodes)], 0, "robot")[0] != got[0]


def test_goto_lanes_through_a_two_cell_passage_run_near_its_middle():
    """goto_point: 0.06 m off a lone wall; under the full guard's door shift, 0.18 m towards
    the middle of a passage two cells wide; the map's margin makes two cells over safe to read."""
    from gpvac.primitives.goto_plan import goto_point
    from gpvac.primitives.vacuum import CELL, GOTO_DOOR_SHIFT, GOTO_OFFSET

    ny = 7
    wall = np.ones((5, ny), dtype=np.uint8)
    wall[1:4, 1:6] = 0          # free cells j = 1..5 in rows i = 1..3
    door = wall.copy()
    door[1:4, 3:6] = 1          # now j = 1, 2 free: a passage two cells wide
    start, unit = 1 * ny + 2, ny  # cell (1, 2), driving +i for two cells: the wall at j = 3 is on its +side
    centre = (2 + 0.5) * CELL   # y of the cell centre (margin 0)
    _, y = goto_point(door.ravel(), start, unit, 2, ny, 0, CELL, GOTO_OFFSET)
    assert y == pytest.approx(centre - GOTO_OFFSET)
    _, y = goto_point(door.ravel(), start, unit, 2, ny, 0, CELL, GOTO_OFFSET, GOTO_DOOR_SHIFT)
    assert y == pytest.approx(centre - GOTO_DOOR_SHIFT)
    _, y = goto_point(wall.ravel(), 1 * ny + 5, unit, 2, ny, 0, CELL, GOTO_OFFSET, GOTO_DOOR_SHIFT)
    assert y == pytest.approx((5 + 0.5) * CELL - GOTO_OFFSET)  # a lone wall: the plain offset


def test_under_the_full_guard_goto_gets_through_the_doors_of_a_home():
    """gen:home:7's doors are two cells wide: on the lane 0.04 m off one frame the full guard
    stops at every touch and half the home is never reached; near the door's middle it is."""
    case = SituatedCase(load_room("gen:home:7"), 0, 0)
    ev = SituatedEvaluator([case], minutes=20.0, localize=True)  # with the corrector, as gpvac simulate
    v5 = ev.evaluate([parse_program("goto_uncleaned", VACUUM5)])
    assert v5.coverage[0, 0] > 0.75 and v5.collisions[0, 0] <= 5
