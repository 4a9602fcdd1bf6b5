"""The numba grid kernels against the plain-Python reference interpreter, and determinism."""

import numpy as np
import pytest

from gpvac.primitives import (LAWNMOWER, VACUUM, VACUUM2, VACUUM3, VACUUM4, VACUUM6, VACUUM7, get_primitive_set,
                              parse_program)
from gpvac.primitives.encode import encode_programs
from gpvac.primitives.files import load_any_program
from gpvac.primitives.random_programs import random_program
from gpvac.sim.ascii_room import parse_ascii_room
from gpvac.sim.evaluate import GridEvaluator, LawnEvaluator, cases_for, run_program
from gpvac.sim.reference import ReferenceWorld, reference_case_seed, reference_lawnmower, reference_run

ROOMS = [
    parse_ascii_room("""
        ##########
        #........#
        #..##....#
        #...#..>.#
        #^.......#
        ##########""".replace("        ", ""), name="furnished"),
    parse_ascii_room("""
        #######
        #.....#
        #.###.#
        #.#v#.#
        #.#.#.#
        #^....#
        #######""".replace("        ", ""), name="ring"),
    parse_ascii_room("""
        ############
        #....#.....#
        #....#.....#
        #..........#
        #....#..##.#
        #<...#..##^#
        ############""".replace("        ", ""), name="two_rooms"),
]


def _reference(prog, case, budget, noise, seed, case_index):
    p = case.pose
    return reference_run(prog, case.room.grid, p.row, p.col, p.heading, budget, noise, seed, case_index)


@pytest.mark.parametrize("pset,n", [(VACUUM, 2000), (VACUUM2, 1000), (VACUUM3, 1000), (VACUUM4, 1000),
                                    (VACUUM6, 300), (VACUUM7, 1000)],
                         ids=lambda x: getattr(x, "id", str(x)))
def test_kernel_matches_reference_on_random_programs(pset, n):
    rng = np.random.default_rng(2024)
    cases = cases_for(ROOMS)
    programs = [random_program(pset, rng, max_height=int(rng.integers(1, 9))) for _ in range(n)]
    for noise, seed in ((0.0, 0), (0.1, 99)):
        ev = GridEvaluator(cases, noise=noise, seed=seed)
        res = ev.evaluate(programs)
        for k, prog in enumerate(programs):
            for j, case in enumerate(cases):
                ref = _reference(prog, case, int(ev.budgets[j]), noise, seed, j)
                got = (res.cleaned[k, j], res.actions[k, j], res.bumps[k, j], res.turns[k, j], res.auc[k, j])
                assert got == (len(ref.cleaned), ref.actions, ref.bumps, ref.turns, ref.auc), (str(prog), case.label)


@pytest.mark.parametrize("pset", [VACUUM, VACUUM2, VACUUM3, VACUUM4, VACUUM7], ids=lambda p: p.id)
def test_recorded_path_matches_reference_path(pset):
    rng = np.random.default_rng(5)
    for _ in range(300):
        prog = random_program(pset, rng, max_height=6)
        for room in ROOMS:
            for noise in (0.0, 0.2):
                run = run_program(prog, room, noise=noise, seed=3)
                ref = _reference(prog, cases_for([room])[0], run.budget, noise, 3, 0)
                assert [tuple(x) for x in run.path.tolist()] == ref.path
                assert set(map(tuple, np.argwhere(run.cleaned).tolist())) == ref.cleaned
                assert run.curve[-1] == len(ref.cleaned)


def test_lawnmower_kernel_matches_reference():
    rng = np.random.default_rng(11)
    programs = [random_program(LAWNMOWER, rng, max_height=int(rng.integers(1, 10))) for _ in range(2000)]
    for rows, cols, limit in ((8, 8, 100), (8, 4, 100), (6, 10, 30)):
        out = LawnEvaluator(rows, cols, limit, limit).evaluate(programs)
        for k, prog in enumerate(programs):
            assert tuple(out[k]) == reference_lawnmower(prog, rows, cols, limit, limit), str(prog)


def test_batch_split_and_repeat_give_identical_results():
    rng = np.random.default_rng(1)
    programs = [random_program(VACUUM, rng, max_height=7) for _ in range(200)]
    ev = GridEvaluator(cases_for(ROOMS), noise=0.05, seed=42)
    whole = ev.evaluate(programs)
    again = ev.evaluate(programs)
    halves = [ev.evaluate(programs[:77]), ev.evaluate(programs[77:])]
    assert np.array_equal(whole.cleaned, again.cleaned)
    assert np.array_equal(whole.auc, np.concatenate([h.auc for h in halves]))
    assert np.array_equal(whole.bumps, np.concatenate([h.bumps for h in halves]))


def test_noise_seed_changes_results_and_zero_noise_ignores_seed():
    rng = np.random.default_rng(3)
    programs = [random_program(VACUUM, rng, max_height=7) for _ in range(100)]
    cases = cases_for(ROOMS)
    a = GridEvaluator(cases, noise=0.2, seed=1).evaluate(programs)
    b = GridEvaluator(cases, noise=0.2, seed=2).evaluate(programs)
    assert not np.array_equal(a.cleaned, b.cleaned)
    c = GridEvaluator(cases, seed=1).evaluate(programs)
    d = GridEvaluator(cases, seed=2).evaluate(programs)
    assert np.array_equal(c.cleaned, d.cleaned)


def test_semantics_bump_turn_and_no_motor_pass():
    room = ROOMS[0]
    stuck = run_program(parse_program("prog2(turn_left, turn_left)", VACUUM), room, budget_factor=1.0)
    assert stuck.cells_cleaned == 1 and stuck.turns == stuck.actions == stuck.budget
    # start 0 (the south-west-most) faces north in the corner: forward runs into the north
    # wall, then bumps
    up = run_program(parse_program("forward", VACUUM), room, start=0)
    assert up.cells_cleaned == 4 and up.bumps == up.budget - 3 and up.actions == up.budget
    # start 1 faces east two cells from the east wall
    east = run_program(parse_program("forward", VACUUM), room, start=1)
    assert east.cells_cleaned == 2 and east.path[-1].tolist() == [3, 8]


def test_fitness_functions_rank_early_cleaning_higher():
    room = ROOMS[0]
    fast = parse_program("if_obstacle_ahead(turn_right, forward)", VACUUM)
    slow = parse_program("prog3(turn_left, turn_left, if_obstacle_ahead(turn_right, forward))", VACUUM)
    res = GridEvaluator(cases_for([room])).evaluate([fast, slow])
    assert res.fitness("auc")[0] > res.fitness("auc")[1]
    penalised = res.fitness("coverage", bump_penalty=1.0)
    assert np.all(penalised <= res.fitness("coverage"))
    with pytest.raises(Exception, match="unknown fitness function"):
        res.fitness("speed")


def test_encoder_rejects_mixed_sets_and_empty_batches():
    with pytest.raises(ValueError):
        encode_programs([])
    with pytest.raises(ValueError, match="lawnmower-1"):
        encode_programs([parse_program("forward", VACUUM), parse_program("mow", LAWNMOWER)])


@pytest.mark.parametrize("pset", [VACUUM, VACUUM2, VACUUM4, VACUUM7], ids=lambda p: p.id)
def test_cycle_skip_gives_identical_results_to_full_simulation(pset):
    rng = np.random.default_rng(77)
    programs = [random_program(pset, rng, max_height=8) for _ in range(1000)]
    cases = cases_for(ROOMS)
    fast = GridEvaluator(cases).evaluate(programs)
    full = GridEvaluator(cases, skip_cycles=False).evaluate(programs)
    for name in ("cleaned", "actions", "bumps", "turns", "auc"):
        assert np.array_equal(getattr(fast, name), getattr(full, name)), name


def test_the_bare_name_vacuum_is_the_papers_pool_and_vacuum2_extends_it():
    assert get_primitive_set("vacuum") is VACUUM is get_primitive_set("vacuum-1")
    assert get_primitive_set("vacuum-2") is VACUUM2
    for p in VACUUM.primitives:  # every vacuum-1 primitive, unchanged, in vacuum-2
        assert VACUUM2[p.name] == p
    assert set(VACUUM2.names()) - set(VACUUM.names()) == {"forward_until_obstacle", "turn_random"}


def test_forward_until_obstacle_runs_to_the_wall_one_action_per_cell():
    room = ROOMS[0]  # start 1 faces east two cells from the east wall; start 0 north in a corner
    east = run_program(parse_program("prog2(forward_until_obstacle, turn_left)", VACUUM2), room, start=1)
    # one cell to the wall, a turn, two cells north, a turn, then west along the top row
    assert [tuple(x) for x in east.path[:8].tolist()] == [(3, 7), (3, 8), (3, 8), (2, 8), (1, 8), (1, 8),
                                                          (1, 7), (1, 6)]
    # three cells north to the wall, then runs into the wall are bumps, as forward's are
    up = run_program(parse_program("forward_until_obstacle", VACUUM2), room, start=0, budget_factor=1.0)
    assert up.cells_cleaned == 4 and up.actions == up.budget and up.bumps == up.budget - 3
    # the same run as forwards: identical path while the run lasts
    fw = run_program(parse_program("forward", VACUUM2), room, start=0, budget_factor=1.0)
    assert np.array_equal(up.path, fw.path)


def test_turn_random_turns_left_right_and_around_from_the_case_stream():
    room = ROOMS[2]
    prog = parse_program("prog2(turn_random, forward_until_obstacle)", VACUUM2)
    a = run_program(prog, room, seed=1)
    b = run_program(prog, room, seed=1)
    c = run_program(prog, room, seed=2)
    assert np.array_equal(a.path, b.path) and not np.array_equal(a.path, c.path)
    assert a.turns > 0 and a.bumps < a.turns
    # left, right and around, a third each (the reference world draws as the kernel does)
    world = ReferenceWorld([[0] * 3] * 3, 1, 1, 0, 10**6, rng=reference_case_seed(5, 0))
    counts = [0, 0, 0, 0]
    for _ in range(3000):
        before = world.heading
        world.act("turn_random")
        counts[(world.heading - before) % 4] += 1
    assert counts[0] == 0 and all(900 < n < 1100 for n in counts[1:])


def test_forward_to_opening_stops_beside_an_opening_in_a_wall_it_passed():
    room = parse_ascii_room("""
        #########
        #.......#
        ####.####
        #.......#
        #^......#
        #########""".replace("        ", ""), name="door")
    # start: the south-west corner facing north. Turned east, the run passes the wall of the
    # upper row... here it first runs north: one cell, then the wall ahead
    east = parse_program("prog2(turn_right, forward_to_opening)", VACUUM7)
    run = run_program(east, room, start=0, budget_factor=1.0)
    # east along row 4: the cells beside (row 3, to the left) are floor, so no wall was passed
    # and the run goes to the east wall, as forward_until_obstacle does
    assert [tuple(x) for x in run.path[:9].tolist()] == [(4, 1), (4, 1), (4, 2), (4, 3), (4, 4), (4, 5), (4, 6),
                                                         (4, 7), (4, 7)]
    # in row 3, the wall (row 2) is on the left until the door at column 4: the run stops there
    world = ReferenceWorld([list(r) for r in room.grid], 3, 1, 1, 100)
    world.act("forward_to_opening")
    assert (world.row, world.col, world.actions) == (3, 4, 3)
    # then a turn to the left and on through the door to the far wall
    world.act("turn_left")
    world.act("forward_to_opening")
    assert (world.row, world.col) == (1, 4)
    # into an obstacle it is a bump, one action, as forward
    world.act("forward_to_opening")
    assert (world.row, world.col, world.bumps) == (1, 4, 1)
    assert set(VACUUM7.names()) - set(VACUUM2.names()) == {"forward_to_opening", "flip", "if_flag"}
    assert VACUUM7.guard == VACUUM2.guard == "sonar"


def test_flip_flips_the_bit_that_if_flag_reads_and_noise_never_does():
    world = ReferenceWorld([[0] * 3] * 3, 1, 1, 0, 100, noise=0.4, rng=reference_case_seed(7, 0))
    stream = world.rng
    assert not any(world.sense("if_flag") for _ in range(200)) and world.rng == stream  # no draw
    world.act("flip")
    assert world.sense("if_flag") and (world.row, world.col, world.heading) == (1, 1, 0)
    assert (world.actions, world.turns, world.bumps) == (1, 0, 0)
    # alternating U-turns from the bit: a lane sweep of a bare room, as the heading version does
    room = ROOMS[1]
    by_flag = parse_program("prog2(forward_until_obstacle, if_flag(prog3(turn_left, forward, prog2(turn_left, flip)), "
                            "prog3(turn_right, forward, prog2(turn_right, flip))))", VACUUM7)
    run = run_program(by_flag, room, start=0)
    assert run.cells_cleaned > 10 and run.turns > 4


def test_lane_forward_stops_at_cleaned_floor_and_walls_one_action_per_cell():
    room = ROOMS[0]  # start 0: the south-west corner facing north, three cells below the wall
    up = run_program(parse_program("lane_forward", VACUUM4), room, start=0, budget_factor=1.0)
    assert up.cells_cleaned == 4 and up.actions == up.budget and up.bumps == up.budget - 3
    # back and forth in one lane: after the turn the lane ahead is cleaned, so each
    # lane_forward is one cell (a forward), where forward_until_obstacle runs to the wall
    lane = run_program(parse_program("prog3(lane_forward, turn_left, turn_left)", VACUUM4), room, start=0)
    run = run_program(parse_program("prog3(forward_until_obstacle, turn_left, turn_left)", VACUUM2), room, start=0)
    assert [tuple(x) for x in lane.path[:8].tolist()] == [(4, 1), (3, 1), (2, 1), (1, 1), (1, 1), (1, 1),
                                                          (2, 1), (2, 1)]
    assert [tuple(x) for x in run.path[:8].tolist()] == [(4, 1), (3, 1), (2, 1), (1, 1), (1, 1), (1, 1),
                                                          (2, 1), (3, 1)]


def test_cleaned_side_sensors_and_a_composed_sweep_cover_the_room():
    room = ROOMS[0]
    world = ReferenceWorld([list(r) for r in room.grid], 2, 2, 0, 100)
    world.cleaned.add((2, 1))
    assert world.sense("if_cleaned_left") and not world.sense("if_cleaned_right")
    world.heading = 2  # facing south the cleaned cell is on the right
    assert world.sense("if_cleaned_right") and not world.sense("if_cleaned_left")
    # the hand-written compositions (experiments/programs) cover every reachable cell
    lanes = [load_any_program(f"experiments/programs/{n}_vacuum4.txt") for n in ("lane_goto", "lane_sweep")]
    goto = parse_program("goto_uncleaned", VACUUM4)
    cases = cases_for(ROOMS)
    res = GridEvaluator(cases, budget_factor=2.0).evaluate(lanes + [goto])
    assert (res.coverage[:2] == 1.0).all()
    # on the grid, lanes then the map move is the map move: its leg runs on through uncleaned
    # cells as lane_forward does (the two differ on the robot, where a lane is one drive)
    assert np.array_equal(res.auc[0], res.auc[2]) and not np.array_equal(res.auc[1], res.auc[2])
