"""Dead-reckoning correction from sonar lines: line fits, map segments, and a robot whose
heading and position estimates are wrong being brought back by the walls it passes."""

import math

import numpy as np
import pytest

from gpvac.robot.behaviors import HoldHeading, PriorityArbiter
from gpvac.robot.control import run_loop
from gpvac.robot.interface import SimRobot
from gpvac.robot.localize import Localizer, cone_echo_offset, fit_line, map_segments
from gpvac.sim.ascii_room import parse_ascii_room

ROOM = parse_ascii_room("""
##########
#........#
#........#
#........#
#........#
#........#
#........#
#........#
#........#
#^.......#
##########
""", name="box")


def test_fit_line_drops_outliers_and_finds_the_direction():
    rng = np.random.default_rng(0)
    x = np.linspace(0, 2, 40)
    pts = np.column_stack((x, 0.5 + 0.1 * x + rng.normal(0, 0.003, 40)))
    pts[[5, 17, 30]] += (0.0, 0.3)
    centre, direction, inliers = fit_line(pts, max_rms=0.005, keep=0.75)
    assert abs(direction[1] / direction[0]) == pytest.approx(0.1, abs=0.01)
    assert len(inliers) <= 37
    assert fit_line(np.column_stack((x, np.abs(x - 1))), max_rms=0.005, keep=0.75) is None  # a corner


def test_map_segments_are_the_room_walls_with_their_free_side():
    segs = map_segments(ROOM)
    cs = ROOM.cell_size
    west = [s for s in segs if s[0] == 1 and s[1] == pytest.approx(cs)]
    assert len(west) == 1 and west[0][4] == +1  # floor east of it
    assert west[0][2] == pytest.approx(cs) and west[0][3] == pytest.approx(ROOM.rows * cs - cs)
    north = [s for s in segs if s[0] == 0 and s[1] == pytest.approx((ROOM.rows - 1) * cs)]
    assert len(north) == 1 and north[0][4] == -1  # floor south of it


def drive_north(localizer, heading_error_deg, x_error=0.0, seconds=10.0, cone=0.0):
    robot = SimRobot(ROOM, seed=1, odometry_error=(0.0, 0.0, 0.0), sonar_cone=cone)
    x, y, th = robot.world.true_pose
    robot.world.reset_odometry((x + x_error, y, th + math.radians(heading_error_deg)))
    arb = PriorityArbiter([(HoldHeading(math.pi / 2, 0.25), 1)])
    states = []
    run_loop(robot, arb, duration=seconds, localizer=localizer, on_cycle=lambda s, c: states.append(s))
    tx, ty, tth = robot.world.true_pose
    ex, ey, eth = states[-1].pose
    return math.degrees(math.atan2(math.sin(eth - tth), math.cos(eth - tth))), ex - tx


def test_a_wrong_heading_estimate_is_corrected_by_the_walls():
    err_without, _ = drive_north(None, 4.0)
    err_with, _ = drive_north(Localizer(None), 4.0)
    assert abs(err_without) > 3.5
    assert abs(err_with) < 1.0


def test_a_wrong_position_estimate_is_corrected_against_the_map():
    _, dx_without = drive_north(Localizer(None), 0.0, x_error=0.15)
    _, dx_with = drive_north(Localizer(ROOM), 0.0, x_error=0.15)
    assert abs(dx_without) > 0.12
    assert abs(dx_with) < 0.04


def test_a_cone_echo_comes_from_the_nearest_surface_in_the_beam_or_is_dropped():
    cone = math.radians(15)
    offsets = np.linspace(-cone, cone, 7)
    # with the map's ranges along the cone's rays: the nearest surface, if the range agrees with it
    predicted = np.array([2.0, 1.6, 1.3, 1.2, 1.0, 1.4, 2.0])
    assert cone_echo_offset(1.05, 0.3, offsets, predicted) == pytest.approx(offsets[4])
    assert cone_echo_offset(1.6, 0.3, offsets, predicted) is None  # nothing in the map explains it
    assert cone_echo_offset(0.9, 0.3, offsets, predicted[::-1]) == pytest.approx(offsets[2])
    # without a map, rectilinear walls: the foot of the perpendicular when an axis is in the beam
    assert cone_echo_offset(1.0, math.radians(10), offsets, None) == pytest.approx(math.radians(-10))
    assert cone_echo_offset(1.0, math.radians(80), offsets, None) == pytest.approx(math.radians(10))
    assert cone_echo_offset(1.0, math.radians(-175), offsets, None) == pytest.approx(math.radians(-5))
    assert cone_echo_offset(1.0, math.radians(30), offsets, None) is None  # an edge or a corner
    assert cone_echo_offset(1.0, math.radians(-45), offsets, None) is None


def test_with_a_sonar_cone_the_corrector_keeps_a_right_estimate_and_mends_a_wrong_one():
    """A +-15 degree cone: the diagonal sonars see the side wall on the beam's edge; placing
    those echoes on the axis put the wall 10 % too near and pulled a right estimate off."""
    cone = math.radians(15)
    _, dx_right = drive_north(Localizer(ROOM), 0.0, cone=cone)
    _, dx_wrong = drive_north(Localizer(ROOM), 0.0, x_error=0.15, cone=cone)
    heading, _ = drive_north(Localizer(None), 4.0, cone=cone)
    assert abs(dx_right) < 0.02
    assert abs(dx_wrong) < 0.04
    assert abs(heading) < 1.0
