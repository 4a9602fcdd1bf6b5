"""Basic behaviors and the sensor helpers on synthetic robot states."""

import math

import numpy as np
import pytest

from gpvac.robot.behaviors import (Avoid, DriveDistance, Escape, PriorityArbiter, TurnBy, TurnTo,
                                   Wander, approach_speed)
from gpvac.robot.behaviors._sensing import (LIGHTS_FRONT, Recall, clearance_ahead, clearance_side,
                                            echo_points_world, keep_off, snap_heading)
from gpvac.robot.interface import RobotState
from gpvac.sim.continuous import PIONEER1_BODY

POSES = PIONEER1_BODY.sonar_poses  # 0 left side, 1 30 deg, 2 15 deg, 3 ahead, 4 -15, 5 -30, 6 right side
FAR = 4.3


def state(ranges=None, pose=(1.0, 1.0, math.pi / 2), t=0.0, lights=0, stall=(False, False), v=0.0, w=0.0):
    r = np.full(len(POSES), FAR) if ranges is None else np.asarray(ranges, dtype=float)
    return RobotState(time=t, pose=pose, v=v, w=w, sonar=r, sonar_poses=POSES, lights=lights, stall=stall)


def test_clearance_ahead_from_the_front_sonar_and_lights_and_stall():
    assert clearance_ahead(state()) == math.inf
    s = state([FAR, FAR, FAR, 0.50, FAR, FAR, FAR])
    # the echo is 0.13 + 0.50 m ahead of the centre; the disc front is 0.22 ahead
    assert clearance_ahead(s) == pytest.approx(0.63 - 0.22, abs=1e-6)
    lit = state(lights=LIGHTS_FRONT)
    assert clearance_ahead(lit) == pytest.approx(4 * 0.0254)  # standard light: 4 in
    half = RobotState(**{**lit.__dict__, "light_range": 12 * 0.0254})
    assert clearance_ahead(half) == pytest.approx(12 * 0.0254)  # half light: 1 ft
    assert clearance_side(RobotState(**{**half.__dict__, "lights": 0b10000000}), 1) == pytest.approx(0.3048)
    assert clearance_ahead(state(stall=(True, False))) == 0.0


def test_a_wall_beside_the_path_is_not_ahead_but_is_beside():
    s = state([0.14, FAR, FAR, FAR, FAR, FAR, FAR])  # left wall 0.24 m from the centre
    assert clearance_ahead(s) == math.inf
    assert clearance_side(s, 1) == pytest.approx(0.24 - 0.22, abs=1e-6)
    assert clearance_side(s, -1) == math.inf
    assert keep_off(state([0.10, FAR, FAR, FAR, FAR, FAR, FAR])) < 0  # steer right, away from it
    lit = state(lights=0b10000000)  # the left-front module lit, the sonar sees nothing
    assert keep_off(lit) < 0  # standard light: within 4 in, a graze
    assert keep_off(RobotState(**{**lit.__dict__, "light_range": 12 * 0.0254})) == 0.0  # 1 ft: not one


def test_echo_points_are_placed_with_the_pose():
    s = state([FAR, FAR, FAR, 1.0, FAR, FAR, FAR], pose=(2.0, 3.0, math.pi / 2))
    (x, y), = echo_points_world(s)
    assert (x, y) == (pytest.approx(2.0), pytest.approx(3.0 + 1.13))


def test_approach_speed_slows_with_clearance_and_stops():
    assert approach_speed(2.0) == pytest.approx(0.30)
    assert 0.08 <= approach_speed(0.15) < 0.30
    assert approach_speed(0.05) == 0.0


def test_avoid_limits_speed_near_obstacles_and_turns_away_from_the_nearer_side():
    avoid = Avoid()
    assert avoid.update(state()).channels() == ()
    near_right = state([FAR, FAR, FAR, 0.30, 0.28, 0.30, FAR])  # clearance ~0.2 ahead
    d = avoid.update(near_right)
    assert d.max_speed.value < 0.30 and d.turn is None  # slows, not yet turning
    close_right = state([FAR, FAR, 0.20, 0.17, 0.15, 0.20, FAR])
    d = avoid.update(close_right)
    assert d.turn.value > 0  # turns left, away from the right side
    assert avoid.active


def test_recall_keeps_an_obstacle_the_sonar_lost_for_two_seconds():
    # an echo 0.10 m ahead of the 15-degree sonar, then the sonar loses it (reads its maximum)
    seen = state([FAR, FAR, 0.10, FAR, FAR, FAR, FAR], t=0.0)
    lost = [state(t=0.1 * k) for k in range(1, 30)]
    plain, recall = Avoid(recall=False), Avoid(recall=True)
    assert plain.update(seen).max_speed.value < 0.30 and recall.update(seen).max_speed.value < 0.30
    assert plain.update(lost[0]).channels() == ()  # forgotten at once
    d = recall.update(lost[0])
    assert d.turn is not None and d.max_speed.value <= 0.08  # still there: turns, creeps
    assert recall.update(lost[18]).channels() != ()  # 1.9 s later
    assert recall.update(lost[21]).channels() == ()  # 2.2 s later: gone
    # a lit left-front module leaves a point beside the robot, pushing the turn to the right
    m = Recall()
    m.update(state(lights=0b10000000))
    left, right = m.pressure(state(t=0.1))
    assert left > 0.5 and right == 0.0
    assert m.clearance(state(t=0.1)) == math.inf  # beside, not ahead


def test_turn_by_finishes_at_the_target_heading():
    arb = PriorityArbiter([(TurnBy(math.pi / 2), 1)])
    th = 0.0
    for k in range(200):
        cmd = arb.step(state(pose=(0, 0, th), t=0.1 * k, w=0.0))
        th += cmd.w * 0.1
        if not len(arb):
            break
    assert len(arb) == 0
    assert th == pytest.approx(math.pi / 2, abs=0.05)


def test_turn_to_holds_speed_at_zero():
    d = TurnTo(0.0)
    d.initialize(state())
    out = d.update(state())
    assert out.speed.value == 0.0 and out.turn.value < 0


def test_drive_distance_reports_a_block():
    drive = DriveDistance(0.40, heading=math.pi / 2)
    s = state([FAR, FAR, FAR, 0.12, FAR, FAR, FAR], lights=LIGHTS_FRONT)
    drive.initialize(s)
    for k in range(5):
        drive.update(s)
    assert drive.is_finished() and drive.blocked


def test_escape_backs_up_then_turns_after_repeated_stalls():
    esc = Escape(np.random.default_rng(1))
    stalled = state(stall=(True, True))
    outs = [esc.update(stalled) for _ in range(3)]
    assert outs[-1].speed.value < 0  # backing up
    moved = state(pose=(1.0, 0.85, math.pi / 2), t=1.0)
    out = esc.update(moved)
    assert out.speed.value == 0.0 and abs(out.turn.value) > 0  # then turning in place


def test_wander_is_seeded():
    a = [Wander(np.random.default_rng(5)).update(state(t=0.1 * k)).turn.value for k in range(50)]
    b = [Wander(np.random.default_rng(5)).update(state(t=0.1 * k)).turn.value for k in range(50)]
    assert a == b


def test_snap_heading_to_room_axes():
    assert snap_heading(math.radians(87)) == pytest.approx(math.pi / 2)
    assert snap_heading(math.radians(-178)) == pytest.approx(math.pi)
