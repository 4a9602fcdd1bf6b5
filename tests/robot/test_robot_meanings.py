"""The primitive table's robot meanings are the truth: the numbers in its sentences are the
constants both executors use, and the robot does what the sentences say."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gpvac.primitives import VACUUM, VACUUM2, VACUUM7, parse_program
from gpvac.primitives import vacuum as V
from gpvac.robot.behaviors._basic import STOP_CLEARANCE
from gpvac.robot.control import run_loop
from gpvac.robot.interface import RobotState, SimRobot
from gpvac.robot.strategies.evolved import ProgramBehavior, program_strategy
from gpvac.sim.ascii_room import parse_ascii_room
from gpvac.sim.rooms import load_room
from gpvac.robot.situated._evaluator import program_params
from gpvac.robot.situated._reference import world_options

RADIUS = 0.22


def _state(th=0.0, sonar=(4.3,), poses=((RADIUS, 0.0, 0.0),)):
    return RobotState(time=0.0, pose=(1.0, 1.0, th), v=0.0, w=0.0, sonar=np.array(sonar, dtype=float),
                      sonar_poses=poses, radius=RADIUS, sonar_max_range=4.3)


def _sense(name, state, start=None):
    """The sensor ``name`` of a behavior started in ``start`` (default: ``state``), now in ``state``."""
    b = ProgramBehavior(parse_program("forward", VACUUM))
    b.initialize(start or state)
    b._state = state
    return b.sense(name)


def test_the_sentences_carry_the_executors_numbers():
    robot = {p.name: p.robot for p in VACUUM2.primitives}
    assert f"{V.AHEAD_CLEARANCE:.2f} m" in robot["if_obstacle_ahead"]
    assert f"{V.SIDE_GAP:.2f} m" in robot["if_obstacle_left"] and f"{V.SIDE_GAP:.2f} m" in robot["if_obstacle_right"]
    assert f"{math.degrees(V.NORTH_TOLERANCE):.0f} degrees of room-frame north" in robot["if_facing_north"]
    assert f"{V.ROBOT_CELL:.2f} m" in robot["forward"]
    for name in ("forward", "forward_until_obstacle"):  # where DriveDistance stops
        assert f"{STOP_CLEARANCE:.2f} m short" in robot[name]
    assert f"{V.RUN_CELLS} cells" in robot["forward_until_obstacle"]
    assert f"{math.degrees(V.RANDOM_TURN[0]):.0f} to {math.degrees(V.RANDOM_TURN[1]):.0f} degrees" in robot["turn_random"]
    for p in VACUUM.primitives:  # vacuum-1's sentences are vacuum-2's
        assert VACUUM2[p.name].robot == p.robot
    b = ProgramBehavior(parse_program("forward", VACUUM))
    assert (b.cell, b.settle, b.ahead, b.side) == (V.ROBOT_CELL, V.SETTLE_CYCLES, V.AHEAD_CLEARANCE, V.SIDE_GAP)
    k = program_params(True, True, None, None)  # the situated kernel's
    assert (k.cell, k.speed, k.settle, k.ahead, k.side_gap) == (b.cell, b.speed, b.settle, b.ahead, b.side)


@pytest.mark.parametrize("name,pose", [("if_obstacle_ahead", (RADIUS, 0.0, 0.0)),
                                       ("if_obstacle_left", (0.0, RADIUS, math.pi / 2)),
                                       ("if_obstacle_right", (0.0, -RADIUS, -math.pi / 2))])
def test_obstacle_sensors_switch_at_the_tables_clearance(name, pose):
    limit = V.AHEAD_CLEARANCE if name == "if_obstacle_ahead" else V.SIDE_GAP
    assert _sense(name, _state(sonar=(limit - 0.005,), poses=(pose,)))
    assert not _sense(name, _state(sonar=(limit + 0.005,), poses=(pose,)))


def test_facing_north_is_room_frame_north_whatever_the_start_heading():
    east = _state(th=0.0)
    for th, expected in ((math.pi / 2, True), (math.pi / 2 + V.NORTH_TOLERANCE - 0.01, True),
                         (math.pi / 2 - V.NORTH_TOLERANCE + 0.01, True),
                         (math.pi / 2 + V.NORTH_TOLERANCE + 0.01, False), (0.0, False), (-math.pi / 2, False)):
        assert _sense("if_facing_north", _state(th=th), start=east) is expected, th


def _run(text, seed=0, seconds=20.0, room="empty_rectangle", start=0, pset=VACUUM2):
    """One macro of ``text`` on SimRobot without noise: (start pose, end pose, behavior)."""
    robot = SimRobot(room if hasattr(room, "grid") else load_room(room), seed=seed, start=start,
                     **world_options(False))
    arb = program_strategy(parse_program(text, pset), seed=seed, max_actions=1)
    beh = arb.behaviors[-1][0]
    before = robot.world.true_pose
    run_loop(robot, arb, duration=seconds, should_stop=beh.is_finished)
    return before, robot.world.true_pose, beh, robot


def test_forward_drives_one_cell_and_the_turns_a_quarter_turn_to_the_next_axis():
    (x0, y0, _), (x1, y1, _), beh, _ = _run("forward")
    assert beh.actions == 1 and abs(math.hypot(x1 - x0, y1 - y0) - V.ROBOT_CELL) < 0.02
    for text, sign in (("turn_left", 1), ("turn_right", -1)):
        (_, _, a), (_, _, b), _, _ = _run(text)
        turned = math.atan2(math.sin(b - a), math.cos(b - a))
        assert abs(turned - sign * math.pi / 2) < 0.05


def test_turn_random_turns_90_to_180_degrees_to_either_side():
    turned = []
    for seed in range(12):
        (_, _, a), (_, _, b), beh, _ = _run("turn_random", seed=seed)
        assert beh.turns == 1
        turned.append(math.atan2(math.sin(b - a), math.cos(b - a)))
    lo, hi = V.RANDOM_TURN
    assert all(lo - 0.05 <= abs(t) <= hi + 0.05 for t in turned)
    assert any(t > 0 for t in turned) and any(t < 0 for t in turned)
    assert len({round(abs(t), 2) for t in turned}) > 6  # angles, not a few fixed turns


def test_forward_until_obstacle_drives_to_the_wall_one_action_per_cell():
    (x0, y0, _), (x1, y1, _), beh, robot = _run("forward_until_obstacle", seconds=60.0)
    driven = math.hypot(x1 - x0, y1 - y0)
    assert driven > 3 * V.ROBOT_CELL  # one continuous drive across the room
    assert beh.actions == min(V.RUN_CELLS, math.floor(driven / V.ROBOT_CELL))
    state = robot.wait_state()
    beh._state = state
    assert beh.sense("if_obstacle_ahead")  # it stopped where if_obstacle_ahead reads true
    assert robot.world.collisions == 0


#: a corridor along a wall with a door two cells wide (columns 6-7) into a second room
DOOR_ROOM = """
##############
#............#
#............#
######..######
#............#
#{east}..........{west}#
##############
"""


@pytest.mark.parametrize("east", [True, False], ids=["wall-on-the-left", "wall-on-the-right"])
def test_forward_to_opening_ends_beside_the_door_in_the_wall_it_passes(east):
    room = parse_ascii_room(DOOR_ROOM.format(east=">" if east else ".", west="." if east else "<"), "door")
    cell = room.cell_size
    (x0, y0, _), (x1, y1, _), beh, robot = _run("forward_to_opening", room=room, seconds=40.0, pset=VACUUM7)
    assert 6 * cell < x1 < 8 * cell  # it stopped with its centre in the door, on either side
    assert beh.actions == math.floor(abs(x1 - x0) / V.ROBOT_CELL) and robot.world.collisions == 0
    # forward_until_obstacle, in the same set, drives past the door to the far wall
    _, (x2, _, _), _, _ = _run("forward_until_obstacle", room=room, seconds=40.0, pset=VACUUM7)
    assert (x2 > 11 * cell) if east else (x2 < 3 * cell)


def test_forward_to_openings_sentence_carries_the_watchs_numbers():
    robot = VACUUM7["forward_to_opening"].robot
    for value in (f"{V.OPENING_WALL:.1f} m", f"{V.OPENING_WALL_FOR:.2f} m", f"{V.OPENING_GAP:.1f} m",
                  f"{V.OPENING_FOR:.2f} m"):
        assert value in robot
    for p in VACUUM2.primitives:  # everything else is vacuum-2's, meaning for meaning
        assert VACUUM7[p.name] == p


def test_flip_flips_the_bit_if_flag_reads_and_the_robot_stands_for_a_settle():
    robot = SimRobot(load_room("empty_rectangle"), seed=0, start=0, **world_options(False))
    arb = program_strategy(parse_program("prog2(flip, if_flag(turn_left, turn_right))", VACUUM7), seed=0,
                           max_actions=2)
    beh = arb.behaviors[-1][0]
    x0, y0, a = robot.world.true_pose
    run_loop(robot, arb, duration=20.0, should_stop=beh.is_finished)
    x1, y1, b = robot.world.true_pose
    assert beh.flag and beh.actions == 2 and beh.turns == 1  # the flip, then the branch the bit chose
    assert math.hypot(x1 - x0, y1 - y0) < 0.01
    assert abs(math.atan2(math.sin(b - a), math.cos(b - a)) - math.pi / 2) < 0.05  # turn_left
