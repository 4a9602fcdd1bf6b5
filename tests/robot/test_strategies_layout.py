"""Concentric Squares goals from the room map, and the North/South modes on a furnished room."""

import math

import numpy as np
import pytest

from gpvac.robot.control import run_loop
from gpvac.robot.interface import SimRobot
from gpvac.robot.localize import Localizer
from gpvac.robot.strategies._layout import concentric_goals, islands, rect_box, rectangles, spiral
from gpvac.robot.strategies.concentric_squares import GoalTrack
from gpvac.robot.strategies.north_south import north_south
from gpvac.sim.ascii_room import parse_ascii_room
from gpvac.sim.rooms import load_room

BLOCK = parse_ascii_room("""
##############
#............#
#............#
#............#
#............#
#...####.....#
#...####.....#
#............#
#............#
#............#
#^...........#
##############
""", name="block")


def test_spiral_rings_are_one_lane_apart_and_stay_inside_the_box():
    box = (0.4, 0.4, 5.2, 4.4)
    pts = spiral(box, corner=0)
    assert pts[0] == pytest.approx((0.65, 0.65))
    assert pts[1] == pytest.approx((0.65, 4.15))  # first leg north along the west side
    for x, y in pts:
        assert 0.4 + 0.25 - 1e-9 <= x <= 5.2 - 0.25 + 1e-9 and 0.4 + 0.25 - 1e-9 <= y <= 4.4 - 0.25 + 1e-9
    # successive west legs step inward by one lane
    wests = sorted({round(x, 6) for x, _ in pts if x < 2.0})
    assert np.diff(wests) == pytest.approx([0.4] * (len(wests) - 1))
    # every leg is axis-aligned
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        assert abs(x1 - x0) < 1e-9 or abs(y1 - y0) < 1e-9


def test_spiral_from_another_corner_is_mirrored():
    box = (0.0, 0.0, 4.0, 3.0)
    ne = spiral(box, corner=2)
    assert ne[0] == pytest.approx((3.75, 2.75))


def test_free_standing_furniture_is_an_island_and_walls_are_not():
    isl = islands(np.asarray(BLOCK.grid))
    assert isl.sum() == 8 and isl[5, 4] and not isl[0, 0]
    # the island is not part of the structure: the empty box is one rectangle
    assert rectangles(BLOCK) == [(1, 1, 10, 12)]


def test_rectangles_cover_the_l_shaped_room_and_goals_start_near_the_robot():
    room = load_room("l_shaped")
    rects = rectangles(room)
    assert len(rects) >= 2
    grid = np.asarray(room.grid)
    structure = grid & ~islands(grid)
    for r0, c0, r1, c1 in rects:
        assert r1 - r0 + 1 >= 2 and c1 - c0 + 1 >= 2
        assert not structure[r0:r1 + 1, c0:c1 + 1].any()  # only floor and free-standing furniture
    goals = concentric_goals(room, (0.64, 0.64))
    assert math.dist(goals[0], (0.64, 0.64)) < 0.2
    boxes = [rect_box(room, r) for r in rects]
    for x, y in goals:
        assert any(b[0] <= x <= b[2] and b[1] <= y <= b[3] for b in boxes)


def test_goal_track_moves_on_when_reached_passed_or_late():
    track = GoalTrack([(1.0, 0.0), (1.0, 1.0)], (0.0, 0.0), repeat=False)
    track.check(0.0, (0.5, 0.0))
    assert track.index == 0
    track.check(1.0, (1.2, 0.02))  # passed along the line
    assert track.index == 1
    track.check(1000.0, (1.0, 0.2))  # overdue
    assert track.done and track.skipped == 1


@pytest.mark.xfail(strict=True, reason="issue 9: the passed-object trigger needs the object within "
                   "0.25 m of the robot's edge; in this room the North lane beside the block's east face "
                   "(its edge 1-2 cm off the face) touches the block's corner and ends blocked, and the next "
                   "North lane passes 0.93 m from it, so the trigger does not fire. A trigger reaching two "
                   "lanes passes this test but loses coverage in gen:room:11 (docs/history.md, North/South round 3)")
def test_north_south_traverses_behind_furniture_and_sweeps_north_of_it():
    robot = SimRobot(BLOCK, seed=0)
    arb = north_south()
    ns = arb.behaviors[1][0]
    run_loop(robot, arb, duration=240.0, localizer=Localizer(None))
    assert "TraverseObstacle" in ns.history
    north_of_block = robot.world.cleaned_cells()[1:5, 4:8]
    assert north_of_block.mean() > 0.9
    # without the traverse the lanes stop at the block and leave that area for later
    robot2 = SimRobot(BLOCK, seed=0)
    run_loop(robot2, north_south(traverse=False), duration=240.0, localizer=Localizer(None))
    assert robot2.world.cleaned_cells()[1:5, 4:8].mean() < 0.2
