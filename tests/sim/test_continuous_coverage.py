"""Odometry drift, vacuum coverage and saved traces of the continuous world."""

import json
import math

import numpy as np
import pytest
from PIL import Image

from gpvac.sim.ascii_room import parse_ascii_room
from gpvac.sim.continuous import ContinuousWorld

FURNISHED = """
################
#..............#
#..##......#...#
#..##......#...#
#..........#...#
#......>.......#
#..............#
#.....###......#
#..............#
################
"""


@pytest.fixture(scope="module")
def room():
    return parse_ascii_room(FURNISHED, name="furnished")


def wander(world, steps, seed=0):
    """Drive ahead; turn away (for a random while) when the front sonars see something close."""
    rng = np.random.default_rng(seed)
    turn = 0
    for _ in range(steps):
        near = world.sonar()[1:6].min()
        if turn > 0:
            turn -= 1
        elif near < 0.5 or any(world.stalled):
            turn = int(rng.integers(5, 20))
            world.set_command(0.0, math.radians(60) * rng.choice((-1, 1)))
        else:
            world.set_command(0.3, 0.0)
        world.step(0.1)
    return world


def test_odometry_drifts_but_the_same_seed_drifts_the_same(room):
    a = wander(ContinuousWorld(room, seed=4), 1500)
    b = wander(ContinuousWorld(room, seed=4), 1500)
    assert a.distance > 20
    err = np.hypot(*(a.odom_path[:, :2] - a.true_path[:, :2]).T)
    assert err[-1] > 0.05                    # dead reckoning is off by centimetres to metres
    assert err[:20].max() < err[-100:].max()  # and gets worse with distance
    assert np.array_equal(a.odom_path, b.odom_path)
    assert np.array_equal(a.true_path, b.true_path)


def test_perfect_odometry_matches_truth(room):
    world = wander(ContinuousWorld(room, odometry_error=(0.0, 0.0, 0.0)), 300)
    np.testing.assert_allclose(world.odom_path, world.true_path, atol=1e-9)


def test_systematic_scale_error_stretches_distance(room):
    world = ContinuousWorld(room, odometry_error=(0.05, 0.0, 0.0), seed=2)
    e, _ = world.odometry_bias
    x0 = world.true_pose[0]
    world.set_command(0.3, 0.0)
    for _ in range(20):
        world.step(0.1)
    true_d = world.true_pose[0] - x0
    odo_d = world.odom_pose[0] - x0
    assert odo_d == pytest.approx(true_d * (1 + e), rel=1e-9)


def test_coverage_rises_monotonically_within_bounds(room):
    world = ContinuousWorld(room, seed=1)
    start = world.coverage
    assert 0 < start < 0.1                   # the robot's own footprint at the start
    wander(world, 1200)
    curve = world.coverage_curve
    assert len(curve) == 1200 and curve[-1][0] == pytest.approx(120.0)
    fractions = [c for _, c in curve]
    assert all(b >= a for a, b in zip(fractions, fractions[1:]))
    assert 0 < world.coverage <= 1 and world.coverage > 2 * start
    assert world.true_path.shape == world.odom_path.shape == (1200, 3)


def test_reachable_floor_is_what_the_disc_can_sweep(room):
    world = ContinuousWorld(room)
    floor, occ = world.reachable_floor, world.obstacle_raster
    assert not (floor & occ).any()
    free = ~occ
    # the corners of the room are free but the disc cannot reach into them
    assert free[1 * 16, 1 * 16] and not floor[1 * 16, 1 * 16]
    # the floor between wall and table, wider than the robot, is sweepable
    assert floor[5 * 16 + 8, 2 * 16 + 8]
    assert 0.6 < floor.sum() / free.sum() < 1.0


def test_cleaned_cells_and_trace(room, tmp_path):
    world = wander(ContinuousWorld(room, seed=2), 400)
    cells = world.cleaned_cells()
    assert cells.shape == room.grid.shape and cells.dtype == bool
    assert cells[5, 7]                        # the start cell is vacuumed
    assert not (cells & room.grid).any()
    coarse = world.cleaned_cells(cell_size=0.8)
    assert coarse.shape == (5, 8)
    world.save_trace(tmp_path / "run.json", tmp_path / "run.png")
    data = json.loads((tmp_path / "run.json").read_text())
    assert len(data["true_path"]) == len(data["odom_path"]) == len(data["coverage_curve"]) == 400
    assert data["coverage"] == pytest.approx(world.coverage)
    with Image.open(tmp_path / "run.png") as img:
        assert img.size[0] > 300 and img.mode == "RGB"


def test_reset_odometry_and_pickling(room):
    import pickle

    world = wander(ContinuousWorld(room, seed=9), 200)
    assert world.odom_pose != world.true_pose
    world.reset_odometry()
    assert world.odom_pose == world.true_pose
    world.reset_odometry((0.0, 0.0, 0.0))
    assert world.odom_pose == (0.0, 0.0, 0.0)
    twin = pickle.loads(pickle.dumps(world))   # whole worlds travel to joblib workers
    for w in (world, twin):
        wander(w, 50, seed=3)
    assert np.array_equal(world.true_path, twin.true_path)
    assert np.array_equal(world.odom_path, twin.odom_path)
