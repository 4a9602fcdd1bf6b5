"""Evolved programs on the robot: the prefix-walk interpreter has the grid semantics, the
primitive table is fully implemented, and programs vacuum on SimRobot."""

import itertools
import json

import numpy as np
import pytest

from gpvac.errors import ProgramError
from gpvac.primitives import LAWNMOWER, VACUUM, VACUUM2, VACUUM3, VACUUM4, VACUUM7, load_program_file, parse_program
from gpvac.primitives.random_programs import random_program
from gpvac.robot.strategies import build_strategy
from gpvac.robot.strategies.evolved import CONTROLS, MACROS, SENSORS, ProgramBehavior, actions
from gpvac.primitives.files import load_any_program
from gpvac.sim.reference import ReferenceWorld, reference_case_seed, reference_run
from gpvac.sim.rooms import load_room
from gpvac.cli._simulate import simulate


def test_every_vacuum_primitive_has_a_robot_meaning_and_an_implementation():
    assert set(VACUUM4.names()) | set(VACUUM7.names()) == set(MACROS) | set(SENSORS) | set(CONTROLS)
    assert set(VACUUM.names()) < set(VACUUM2.names()) < set(VACUUM3.names()) < set(VACUUM4.names())
    assert set(VACUUM2.names()) < set(VACUUM7.names())
    assert all(p.robot for p in VACUUM4.primitives + VACUUM7.primitives)
    # later pools keep the earlier pools' opcodes: a vacuum-1, -2 or -3 program means the same
    for old in (VACUUM, VACUUM2, VACUUM3):
        assert all(VACUUM4[p.name] == p for p in old.primitives)
    assert all(VACUUM7[p.name] == p for p in VACUUM2.primitives)


def test_goto_uncleaned_needs_the_room_map():
    program = parse_program("goto_uncleaned", VACUUM3)
    with pytest.raises(ProgramError, match="needs a room"):
        ProgramBehavior(program)


def test_a_lawnmower_program_is_refused():
    program = parse_program("progn2(mow, left)", LAWNMOWER)
    with pytest.raises(ProgramError, match="robot cannot run"):
        ProgramBehavior(program)


@pytest.mark.parametrize("seed", range(6))
def test_the_interpreter_walks_programs_with_the_grid_semantics(seed):
    """Driving the reference grid world with our interpreter gives the reference run."""
    room = load_room("living_room")
    p = room.starts[0]
    program = random_program(VACUUM, np.random.default_rng(seed), max_height=5)
    budget = 150
    ref = reference_run(program, room.grid, p.row, p.col, p.heading, budget)
    world = ReferenceWorld([list(r) for r in room.grid], p.row, p.col, p.heading, budget)
    for name in itertools.islice(actions(program, world.sense), budget):
        world.act(name)
    assert world.path == ref.path
    assert world.cleaned == ref.cleaned


def test_the_grid_kernel_runs_vacuum2_as_the_robots_walk_with_the_grid_world():
    """vacuum-2: the robot's walk (a run is one motor node, many actions) gives the kernel's path."""
    from gpvac.sim.evaluate import run_program

    room = load_room("living_room")
    p = room.starts[0]
    for seed in range(6):
        program = random_program(VACUUM2, np.random.default_rng(seed), max_height=5)
        kernel = run_program(program, room, seed=3)
        world = ReferenceWorld([list(r) for r in room.grid], p.row, p.col, p.heading, kernel.budget,
                               rng=reference_case_seed(3, 0))
        walk = actions(program, world.sense)
        while world.actions < kernel.budget:
            world.act(next(walk))
        assert world.path == [tuple(x) for x in kernel.path.tolist()]


def test_a_vacuum2_best_json_runs_like_its_program_and_needs_its_version(tmp_path):
    text = "prog2(forward_until_obstacle, if_obstacle_left(turn_random, turn_left))"
    best = tmp_path / "best.json"
    best.write_text(json.dumps({"program": text, "primitive_set": {"name": "vacuum", "version": 2}}))
    prog = tmp_path / "bounce.txt"
    prog.write_text("; primitive-set: vacuum-2\n" + text + "\n")
    a = simulate(str(best), load_room("bedroom"), minutes=1.0, seed=4)[0]
    b = simulate(str(prog), load_room("bedroom"), minutes=1.0, seed=4)[0]
    assert a == b and a["coverage"] > 0.1
    bare = tmp_path / "bare.json"  # the bare name is vacuum-1, which has no forward_until_obstacle
    bare.write_text(json.dumps({"program": text, "primitive_set": "vacuum"}))
    with pytest.raises(ProgramError, match="forward_until_obstacle"):
        load_any_program(bare)


def test_the_grid_north_south_program_vacuums_the_empty_rectangle():
    result, robot, plan, stats = simulate("experiments/programs/north_south.txt", load_room("empty_rectangle"),
                                          minutes=4.0, seed=0)
    assert result["coverage"] >= 0.70
    behavior = plan.main
    assert behavior.actions > 40 and behavior.turns > 10
    assert behavior.bumps >= 1  # it turns at walls
    assert len(behavior.maps.cleaned) > 40


def test_a_best_json_deploys_like_its_program(tmp_path):
    text = load_program_file("experiments/programs/wall_bounce.txt")
    best = tmp_path / "best.json"
    best.write_text(json.dumps({"program": str(text), "primitive_set": {"name": "vacuum", "version": 1}}))
    plan = build_strategy(str(best), room=load_room("empty_rectangle"))
    assert plan.name == "program best.json"
    a = simulate(str(best), load_room("bedroom"), minutes=1.0)[0]
    b = simulate("experiments/programs/wall_bounce.txt", load_room("bedroom"), minutes=1.0)[0]
    assert a == b and a["coverage"] > 0.1


def test_goto_uncleaned_sweeps_a_room_on_the_grid_and_on_the_robot():
    """vacuum-3's map-based move alone: every reachable cell on the grid, and on SimRobot
    (noise, drift, the corrector) nearly the whole open room in 5 minutes, far more than the
    reactive wall-bounce program, each leg one drive along a room axis."""
    from gpvac.sim.evaluate import run_program

    goto = load_any_program("experiments/programs/goto_uncleaned.txt")
    assert goto.pset.id == "vacuum-3"
    for name in ("living_room", "two_rooms_door", "corridor_offices"):
        assert run_program(goto, load_room(name)).coverage == 1.0, name
    room = load_room("empty_rectangle")
    result, robot, plan, stats = simulate("experiments/programs/goto_uncleaned.txt", room, minutes=5.0, seed=2)
    bounce = simulate("experiments/programs/wall_bounce.txt", room, minutes=5.0, seed=2)[0]
    assert result["coverage"] > 0.9 > bounce["coverage"] + 0.2
    assert result["collisions"] == 0 and result["pose_error_m"] < 0.15
    assert plan.main.turns < 40  # lanes, not stop-and-go cells
