"""Driving the continuous world: straight lines, turns, walls, limits, determinism."""

import math

import numpy as np
import pytest

from gpvac.errors import SimError
from gpvac.sim.ascii_room import parse_ascii_room
from gpvac.sim.continuous import PIONEER1_BODY, ContinuousWorld

OPEN = """
##############
#............#
#............#
#............#
#..>.........#
#............#
#............#
#............#
#............#
##############
"""  # 14 x 10 cells of 0.40 m: the floor spans x 0.4..5.2, y 0.4..3.6


@pytest.fixture(scope="module")
def room():
    return parse_ascii_room(OPEN, name="open")


def drive(world, v, w, seconds, dt=0.1):
    world.set_command(v, w)
    for _ in range(int(round(seconds / dt))):
        world.step(dt)


def test_start_pose_follows_room_grid(room):
    world = ContinuousWorld(room)
    x, y, th = world.true_pose
    assert (x, y) == pytest.approx((3.5 * 0.4, (10 - 1 - 4 + 0.5) * 0.4))
    assert th == pytest.approx(0.0)          # '>' faces east
    assert world.odom_pose == world.true_pose
    north = parse_ascii_room(OPEN.replace(">", "^"))
    assert ContinuousWorld(north).true_pose[2] == pytest.approx(math.pi / 2)


def test_driving_straight_one_metre(room):
    world = ContinuousWorld(room)
    x0, y0, _ = world.true_pose
    drive(world, 0.3, 0.0, 1 / 0.3)
    drive(world, 0.0, 0.0, 2.0)              # brake to a stop
    x, y, th = world.true_pose
    assert math.hypot(x - x0, y - y0) == pytest.approx(1.0, abs=0.02)
    assert y == pytest.approx(y0) and th == pytest.approx(0.0)
    assert world.velocity == (0.0, 0.0)
    assert world.distance == pytest.approx(1.0, abs=0.02)
    assert world.collisions == 0 and world.stalled == (False, False)


def test_turning_ninety_degrees(room):
    world = ContinuousWorld(room)
    x0, y0, _ = world.true_pose
    drive(world, 0.0, math.radians(45), 2.0)
    drive(world, 0.0, 0.0, 1.0)
    x, y, th = world.true_pose
    assert math.degrees(th) == pytest.approx(90.0, abs=1.0)
    assert (x, y) == pytest.approx((x0, y0))  # turning in place


def test_commands_are_clipped_and_acceleration_limited(room):
    world = ContinuousWorld(room)
    world.set_command(5.0, -9.0)
    assert world.command == (PIONEER1_BODY.max_speed, -PIONEER1_BODY.max_rot_speed)
    world.step(0.1)
    v, w = world.velocity
    assert v == pytest.approx(PIONEER1_BODY.accel * 0.1)
    assert w == pytest.approx(-PIONEER1_BODY.rot_accel * 0.1)
    left, right = world.wheel_velocities
    assert left > right                       # turning clockwise
    for _ in range(30):
        world.step(0.1)
    assert world.velocity[0] == pytest.approx(PIONEER1_BODY.max_speed)


def test_hitting_a_wall_stalls_and_does_not_penetrate(room):
    world = ContinuousWorld(room)
    drive(world, 0.4, 0.0, 15.0)              # east wall's inner face is at x = 5.2
    x, _, _ = world.true_pose
    assert x <= 5.2 - PIONEER1_BODY.radius + 1e-9
    assert x == pytest.approx(5.2 - PIONEER1_BODY.radius, abs=0.005)
    assert world.stalled == (True, True)
    assert world.velocity[0] == 0.0
    assert world.collisions == 1              # pushing for seconds is one stall event
    drive(world, -0.2, 0.0, 1.0)              # backing off frees the wheels
    assert world.stalled == (False, False)
    assert world.true_pose[0] < 5.2 - PIONEER1_BODY.radius - 0.05
    drive(world, 0.4, 0.0, 3.0)
    assert world.collisions == 2


def test_robot_never_overlaps_furniture():
    room = parse_ascii_room("""
##########
#........#
#..##....#
#..##..>.#
#........#
#...#....#
##########
""")
    world = ContinuousWorld(room, seed=3)
    rng = np.random.default_rng(1)
    occ = world.obstacle_raster[::-1]
    res = world.resolution
    cells = np.argwhere(occ)
    centres = (cells[:, ::-1] + 0.5) * res
    for _ in range(300):
        world.set_command(rng.uniform(0.1, 0.4), rng.uniform(-1.5, 1.5))
        world.step(0.1)
        x, y, _ = world.true_pose
        # nearest obstacle cell's nearest point is at least one radius away
        near = np.clip(np.array([x, y]), centres - res / 2, centres + res / 2)
        assert np.min(np.hypot(near[:, 0] - x, near[:, 1] - y)) >= PIONEER1_BODY.radius - 1e-9
    assert world.collisions > 0


def test_same_seed_same_commands_identical_floats(room):
    def run(seed):
        world = ContinuousWorld(room, seed=seed)
        rng = np.random.default_rng(7)
        for _ in range(200):
            world.set_command(rng.uniform(-0.1, 0.4), rng.uniform(-1, 1))
            world.step(0.1)
            world.sonar()
        return world

    a, b = run(5), run(5)
    assert np.array_equal(a.true_path, b.true_path)
    assert np.array_equal(a.odom_path, b.odom_path)
    assert a.coverage_curve == b.coverage_curve
    assert np.array_equal(a.sonar(), b.sonar())
    assert not np.array_equal(run(6).odom_path, a.odom_path)


def test_start_in_a_tight_spot_is_moved_to_where_the_disc_fits():
    room = parse_ascii_room("""
########
#>.....#
#......#
#......#
########
""")
    world = ContinuousWorld(room)
    x, y, _ = world.true_pose
    assert x >= 0.4 + PIONEER1_BODY.radius - 1e-9 and y <= 1.6 - PIONEER1_BODY.radius + 1e-9


def test_explicit_start_inside_a_wall_is_refused(room):
    with pytest.raises(SimError, match="does not fit"):
        ContinuousWorld(room, start_pose=(0.5, 0.5, 0.0))
    with pytest.raises(ValueError, match="lighting"):
        ContinuousWorld(room, lighting="dim")
    with pytest.raises(ValueError, match="dt"):
        ContinuousWorld(room).step(0.0)
