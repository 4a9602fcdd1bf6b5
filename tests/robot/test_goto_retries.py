"""vacuum-6: ``goto_uncleaned`` tries the cells it was blocked at again before a new pass. Its
grid meaning is vacuum-5's, the situated kernel gives SimRobot's floats, and the retry is what
changes the robot's run."""

from __future__ import annotations

import numpy as np
import pytest

from gpvac.primitives import VACUUM5, VACUUM6, Program, get_primitive_set, parse_program
from gpvac.primitives.random_programs import random_program
from gpvac.primitives.vacuum import GOTO_RETRIES
from gpvac.robot.situated import SituatedCase, SituatedEvaluator, reference_run
from gpvac.robot.situated._evaluator import decode_batch
from gpvac.robot.strategies._program_maps import GridMaps
from gpvac.robot.strategies.evolved import goto_retries
from gpvac.sim.evaluate import GridEvaluator, cases_for
from gpvac.sim.rooms import load_room
from tests.robot.test_situated_twin import FIELDS
from tests.sim.test_grid_kernel import ROOMS


def test_vacuum6_is_vacuum5_with_its_own_goto_opcode():
    assert VACUUM6.names() == VACUUM5.names() and VACUUM6.guard == "full"
    changed = [(a.name, a.opcode, b.opcode) for a, b in zip(VACUUM5.primitives, VACUUM6.primitives)
               if a.opcode != b.opcode]
    assert changed == [("goto_uncleaned", 5, 7)]
    assert get_primitive_set("vacuum-6") is VACUUM6
    assert goto_retries(parse_program("goto_uncleaned", VACUUM6)) == GOTO_RETRIES > 0
    assert goto_retries(parse_program("goto_uncleaned", VACUUM5)) == 0


@pytest.mark.parametrize("skip_cycles", [True, False])
def test_on_the_grid_vacuum6_runs_exactly_as_vacuum5(skip_cycles):
    rng = np.random.default_rng(6)
    programs5 = [random_program(VACUUM5, rng, max_height=int(rng.integers(1, 8))) for _ in range(200)]
    programs6 = [Program(VACUUM6, p.nodes) for p in programs5]
    assert sum("goto_uncleaned" in str(p) for p in programs5) > 50
    ev = GridEvaluator(cases_for(ROOMS), noise=0.05, seed=3, skip_cycles=skip_cycles)
    a, b = ev.evaluate(programs5), ev.evaluate(programs6)
    for f in ("cleaned", "actions", "bumps", "turns", "auc"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), f)


def test_a_blocked_cell_is_retried_until_it_was_blocked_the_limit_and_a_new_pass_resets_it():
    free = np.ones((20, 20), dtype=np.bool_)
    maps = GridMaps(1.0, free=free, retries=2)
    x, y = 2.5, 2.5
    ij = maps._index(maps.key(x, y))
    assert ij is not None
    maps.block(x, y)
    assert maps.obstacle[ij] == 1 and maps.retry_blocked() and maps.obstacle[ij] == 0
    maps.block(x, y)
    maps.block(x, y)  # twice since the last new pass: it stays blocked
    assert not maps.retry_blocked() and maps.obstacle[ij] == 1
    maps.clear_cleaned((0.5, 0.5, 0.0))
    assert maps.obstacle[ij] == 0 and maps.blocked == {}
    assert not GridMaps(1.0, free=free).retry_blocked()  # vacuum-1..5: never


@pytest.mark.parametrize("room,minutes,seed", [("kitchen_island", 5.0, 0), ("narrow_gap", 5.0, 0)])
def test_kernel_equals_simrobot_when_goto_retries_and_the_run_changes(room, minutes, seed, monkeypatch):
    """Five minutes with a retry of a blocked cell: the same floats in both executors, and not
    those of vacuum-5's move."""
    monkeypatch.setenv("GPVAC_CORRECTOR", "numba")
    case = SituatedCase(load_room(room), 0, seed)
    six = parse_program("goto_uncleaned", VACUUM6)
    k = SituatedEvaluator([case], minutes=minutes, localize=True).evaluate([six])
    ref = reference_run(six, case, minutes, localize=True)
    for f in FIELDS:
        assert getattr(k, f)[0, 0] == ref[f], f
    five = SituatedEvaluator([case], minutes=minutes, localize=True).evaluate([parse_program("goto_uncleaned",
                                                                                             VACUUM5)])
    assert five.coverage[0, 0] != k.coverage[0, 0]


def test_an_encoded_vacuum6_batch_decodes_as_vacuum6():
    from gpvac.primitives.encode import encode_programs

    batch = encode_programs([parse_program("prog2(goto_uncleaned, turn_left)", VACUUM6)])
    assert decode_batch(batch)[0].pset is VACUUM6
    five = encode_programs([parse_program("prog2(goto_uncleaned, turn_left)", VACUUM5)])
    assert decode_batch(five)[0].pset.id in ("vacuum-3", "vacuum-4", "vacuum-5")


def test_evolution_in_vacuum6_scores_the_retrying_move(tmp_path):
    """[fitness] primitive_set = "vacuum-6": the workers' kernel runs the retrying goto under the
    full guard (an encoded batch carries the opcode), as gpvac simulate then runs the best."""
    from gpvac.evolve import EvaluationPool, Problem
    from tests.evolve._tiny import tiny_config

    robot = ("fitness.world=robot", "fitness.robot_minutes=5", "fitness.robot_noise=true",
             "fitness.robot_localize=true", "fitness.function=auc")
    v6 = Problem(tiny_config(tmp_path, "fitness.primitive_set=vacuum-6", "rooms.train=[\"kitchen_island\"]",
                             *robot))
    assert v6.spec.robot.guard == "full"
    prog = parse_program("goto_uncleaned", VACUUM6)
    cases = v6.spec.robot.cases(v6.train_rooms)
    want = SituatedEvaluator(cases, minutes=5, localize=True).evaluate([prog]).fitness("auc")
    with EvaluationPool(v6.spec, 1) as pool:
        got = pool.evaluate([prog], 0, "robot")
    np.testing.assert_array_equal(got, want)
    five = SituatedEvaluator(cases, minutes=5, localize=True).evaluate([Program(VACUUM5, prog.nodes)])
    assert five.fitness("auc")[0] != got[0]
