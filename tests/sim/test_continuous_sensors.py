"""Sonar and light sensors of the continuous world."""

import math

import numpy as np
import pytest

from gpvac.sim.ascii_room import parse_ascii_room
from gpvac.sim.continuous import LIGHT_NAMES, PIONEER1_BODY, ContinuousWorld

INCH = 0.0254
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
"""  # floor x 0.4..5.2, y 0.4..3.6
EAST_WALL, NORTH_WALL = 5.2, 3.6
FRONT = 3                                  # the Pioneer 1 sonar facing straight ahead


@pytest.fixture(scope="module")
def room():
    return parse_ascii_room(OPEN, name="open")


def bits(mask, names):
    return {LIGHT_NAMES[i] for i in range(8) if mask >> i & 1} == set(names)


def test_front_sonar_reads_two_metres_to_a_wall(room):
    sonar_x = PIONEER1_BODY.sonar_poses[FRONT][0]
    world = ContinuousWorld(room, start_pose=(EAST_WALL - 2.0 - sonar_x, 2.0, 0.0))
    assert world.true_sonar()[FRONT] == pytest.approx(2.0, abs=1e-9)
    reads = np.array([world.sonar()[FRONT] for _ in range(200)])
    assert np.mean(reads) == pytest.approx(2.0, abs=0.01)
    assert 0.005 < np.std(reads) < 0.05     # about 1 % noise
    side = world.true_sonar()[0]             # left side sonar looks north
    assert side == pytest.approx(NORTH_WALL - 2.0 - PIONEER1_BODY.sonar_poses[0][1], abs=1e-9)


def test_sonar_reads_max_range_when_nothing_is_in_reach():
    long_room = parse_ascii_room("#" * 16 + "\n#" + ">" + "." * 13 + "#\n#" + "." * 14 + "#\n" + "#" * 16)
    world = ContinuousWorld(long_room, start_pose=(0.65, 0.75, 0.0))  # 5.6 m to the east wall
    assert world.true_sonar()[FRONT] == PIONEER1_BODY.sonar_max_range
    assert world.sonar()[FRONT] == PIONEER1_BODY.sonar_max_range


def test_sonar_is_unreliable_within_a_foot(room):
    gap = 0.10
    sonar_x = PIONEER1_BODY.sonar_poses[FRONT][0]
    world = ContinuousWorld(room, start_pose=(EAST_WALL - gap - sonar_x, 2.0, 0.0))
    reads = np.array([world.sonar()[FRONT] for _ in range(400)])
    lost = np.mean(reads == PIONEER1_BODY.sonar_max_range)
    assert 0.4 < lost < 0.9                   # 1 - 0.10 / 0.30 = 2/3 of the echoes are lost
    assert np.all((reads == PIONEER1_BODY.sonar_max_range) | (np.abs(reads - gap) < 0.01))


def test_sonar_noise_is_seeded(room):
    a = ContinuousWorld(room, seed=11)
    b = ContinuousWorld(room, seed=11)
    c = ContinuousWorld(room, seed=12)
    ra, rb, rc = a.sonar(), b.sonar(), c.sonar()
    assert np.array_equal(ra, rb) and not np.array_equal(ra, rc)
    assert ra.shape == (7,)


def beside_north_wall(room, gap, lighting="standard"):
    # heading east, the robot's left side faces the north wall at ``gap`` from its edge
    y = NORTH_WALL - PIONEER1_BODY.radius - gap
    return ContinuousWorld(room, start_pose=(2.5, y, 0.0), lighting=lighting)


def test_side_lights_fire_within_four_inches_under_standard_light(room):
    assert bits(beside_north_wall(room, 3 * INCH).lights(), {"left-front", "left-back"})
    assert beside_north_wall(room, 8 * INCH).lights() == 0


def test_side_lights_reach_a_foot_under_half_light(room):
    assert bits(beside_north_wall(room, 8 * INCH, "half").lights(), {"left-front", "left-back"})
    assert beside_north_wall(room, 14 * INCH, "half").lights() == 0
    world = beside_north_wall(room, 8 * INCH)
    world.lighting = "half"                   # the lights can be dimmed mid-run
    assert world.lights() != 0


def test_front_lights_fire_when_pushing_into_a_wall(room):
    world = ContinuousWorld(room)
    world.set_command(0.4, 0.0)
    while not any(world.stalled):
        world.step(0.1)
    assert bits(world.lights(), {"front-left", "front-right"})
    world.set_command(0.0, math.radians(90))
    for _ in range(10):                       # turn a quarter left in place: now the right side faces the wall
        world.step(0.1)
    world.set_command(0.0, 0.0)
    for _ in range(10):
        world.step(0.1)
    assert bits(world.lights(), {"right-front", "right-back"})


def test_a_sonar_cone_sees_what_the_axis_ray_misses():
    room = parse_ascii_room("""
##############
#............#
#............#
#............#
#.>.......#..#
#............#
#............#
##############
""")
    # a pillar (x 4.0..4.4, y 1.2..1.6) whose near face is 2.87 m ahead of the front sonar,
    # its top edge 0.3 m right of the sonar's axis
    pose = (1.0, 1.9, 0.0)
    narrow = ContinuousWorld(room, start_pose=pose)
    wide = ContinuousWorld(room, start_pose=pose, sonar_cone=math.radians(15))
    assert narrow.true_sonar()[FRONT] > 3.5
    assert wide.true_sonar()[FRONT] == pytest.approx(2.87 / math.cos(math.radians(7.5)), abs=1e-6)
    assert wide.sonar().shape == (7,)
