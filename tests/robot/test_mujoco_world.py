"""The Pioneer in MuJoCo against its model: geometry, motion, odometry, sonar, lights, stalls,
and the bad input of issue 24 (no extra, a room too large, degenerate geometry)."""

import math
import subprocess
import sys

import numpy as np
import pytest

from gpvac.errors import SimError
from gpvac.robot.mujoco import check_boxes, merge_cells, room_boxes
from gpvac.sim.room import Pose, Room
from gpvac.sim.rooms import load_room

pytest.importorskip("mujoco")

from gpvac.robot.mujoco import SONAR_RAYS, MujocoRobot, MujocoWorld  # noqa: E402
from gpvac.sim.continuous import LIGHT_RANGES, PIONEER1_BODY  # noqa: E402

CS = 0.40


def box_room(rows: int = 12, cols: int = 12) -> Room:
    """A walled square: interior x, y in [0.4, (cols-1)*0.4] m."""
    grid = np.zeros((rows, cols), dtype=bool)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = True
    return Room("box", grid, (Pose(rows - 2, 1, 0),), CS)


# ------------------------------------------------------------------ geometry
@pytest.mark.parametrize("seed", range(5))
def test_merged_boxes_tile_the_obstacles_exactly(seed):
    grid = np.random.default_rng(seed).random((17, 23)) < 0.4
    cover = np.zeros(grid.shape, dtype=int)
    for r, c, h, w in merge_cells(grid):
        cover[r:r + h, c:c + w] += 1
    assert (cover == grid).all()  # every obstacle cell once, no floor cell


def test_a_furnished_room_becomes_few_boxes_inside_its_walls():
    room = load_room("living_room")
    boxes = room_boxes(room.grid, room.cell_size)
    assert len(boxes) < room.grid.sum() / 4
    area = (4 * boxes[:-4, 2] * boxes[:-4, 3]).sum()
    assert area == pytest.approx(room.grid.sum() * room.cell_size ** 2)
    # the four outer walls enclose the grid
    w, h = room.cols * room.cell_size, room.rows * room.cell_size
    assert boxes[-4:, 0].min() < 0 < w < boxes[-4:, 0].max() and boxes[-4:, 1].min() < 0 < h < boxes[-4:, 1].max()


def test_degenerate_geometry_is_refused_with_the_fix():
    with pytest.raises(SimError, match="no floor"):
        room_boxes(np.ones((5, 5), dtype=bool), CS, "solid.txt")
    with pytest.raises(SimError, match="degenerate"):
        room_boxes(np.zeros((5, 5), dtype=bool), 0.001, "tiny.txt")
    with pytest.raises(SimError, match="zero-area"):
        check_boxes(np.array([[1.0, 1.0, 0.2, 0.0]]))
    tiny = Room("tiny", box_room().grid, (Pose(5, 5, 0),), 0.001)
    with pytest.raises(SimError, match="degenerate"):
        MujocoWorld(tiny)


def test_a_room_too_large_for_the_memory_bound_is_refused(monkeypatch):
    monkeypatch.setenv("GPVAC_MEMORY_LIMIT", "0.02")  # 20 MiB
    with pytest.raises(SimError, match="MuJoCo world .* memory"):
        MujocoWorld(load_room("living_room"))


# ------------------------------------------------------------------ motion against the model
def drive(robot, v, w, seconds):
    robot.command(v, w)
    state = None
    for _ in range(int(round(seconds / robot.cycle_time))):
        state = robot.wait_state()
    return state


def test_a_straight_line_matches_the_model_in_distance_heading_and_odometry():
    robot = MujocoRobot(box_room(), start_pose=(1.0, 1.0, math.pi / 4))
    robot.wait_state()
    x0, y0, th0 = robot.world.true_pose
    v, a, t = 0.3, PIONEER1_BODY.accel, 8.0
    drive(robot, v, 0.0, t)
    state = drive(robot, 0.0, 0.0, 2.0)
    x, y, th = robot.world.true_pose
    # the firmware ramp: up to v in v/a seconds, then down again after the stop
    model = v * (t - v / a) + v * v / (2 * a) + v * v / (2 * a)
    assert math.hypot(x - x0, y - y0) == pytest.approx(model, rel=0.02)
    assert abs(math.remainder(th - th0, 2 * math.pi)) < math.radians(1.0)
    lateral = -(x - x0) * math.sin(th0) + (y - y0) * math.cos(th0)
    assert abs(lateral) < 0.02
    ox, oy, _ = state.pose
    assert math.hypot(ox - x, oy - y) < 0.01 * model  # encoder odometry within 1 % of the truth
    assert robot.world.collisions == 0 and state.v == pytest.approx(0.0, abs=1e-3)


def test_the_odometry_error_option_is_the_continuous_worlds_model_on_top_of_the_encoders():
    from gpvac.sim.continuous import ContinuousWorld

    error = (0.03, 0.0, 0.02)  # 3 % scale, 0.02 rad per metre of heading drift, no random walk
    room = box_room()
    ends = []
    for odometry_error in ((0.0, 0.0, 0.0), error, error):
        robot = MujocoRobot(room, seed=4, start_pose=(1.0, 1.0, math.pi / 4), odometry_error=odometry_error)
        robot.wait_state()
        drive(robot, 0.3, 0.0, 8.0)
        state = drive(robot, 0.0, 0.0, 2.0)
        ends.append((robot.world.true_pose, state.pose, robot.world.odometry_bias))
    (true0, odo0, bias0), (true1, odo1, bias1), again = ends
    assert bias0 == (0.0, 0.0) and again == ends[1]  # none by default; the same seed, the same run
    assert true1 == true0  # the error is in the counting, not in the physics
    # the same draw as the continuous world's for the same seed: one model
    assert bias1 == ContinuousWorld(room, seed=4, odometry_error=error).odometry_bias
    e, h = bias1
    travel = math.hypot(true1[0] - 1.0, true1[1] - 1.0)
    assert math.hypot(odo1[0] - 1.0, odo1[1] - 1.0) == pytest.approx((1 + e) * travel, abs=0.02)
    assert math.remainder(odo1[2] - odo0[2], 2 * math.pi) == pytest.approx(h * travel, abs=0.01)


def test_a_90_degree_turn_matches_the_model_in_heading_and_odometry():
    robot = MujocoRobot(box_room(), start_pose=(2.2, 2.2, 0.0))
    robot.wait_state()
    x0, y0, th0 = robot.world.true_pose
    w, alpha = math.radians(45), PIONEER1_BODY.rot_accel
    state = drive(robot, 0.0, w, 2.0)
    assert state.w == pytest.approx(w, rel=0.03)
    state = drive(robot, 0.0, 0.0, 1.5)
    model = w * 2.0  # ramp up and down at the same rate: the ramps cancel
    x, y, th = robot.world.true_pose
    turned = math.remainder(th - th0, 2 * math.pi)
    assert turned == pytest.approx(model, abs=math.radians(2.0))
    assert abs(math.remainder(state.pose[2] - th, 2 * math.pi)) < math.radians(1.0)
    assert math.hypot(x - x0, y - y0) < 0.02  # turning in place
    assert alpha > 0


def test_driving_into_a_wall_stalls_both_wheels_and_counts_one_collision():
    room = box_room()
    robot = MujocoRobot(room, start_pose=(1.0, 2.0, 0.0))
    wall = (room.cols - 1) * CS
    drive(robot, 0.3, 0.0, 14.0)
    x, _, _ = robot.world.true_pose
    assert wall - PIONEER1_BODY.radius - 0.01 < x < wall - PIONEER1_BODY.radius + 0.005
    assert robot.world.stalled == (True, True) and robot.wait_state().stall == (True, True)
    assert robot.world.collisions == 1 and robot.world.bumps == 1
    drive(robot, -0.2, 0.0, 1.0)  # backing off frees the wheels
    assert robot.world.stalled == (False, False)


# ------------------------------------------------------------------ sensors
@pytest.mark.parametrize("turn_deg", [0.0, 10.0])
def test_the_front_sonar_fan_returns_the_wall_distance_within_its_resolution(turn_deg):
    room = box_room()
    th = math.radians(turn_deg)
    world = MujocoWorld(room, start_pose=(1.5, 2.0, th), sonar_noise=0.0)
    sx, sy, sth = PIONEER1_BODY.sonar_poses[3]  # the front transducer, heading 0
    assert sth == 0.0
    x = 1.5 + sx * math.cos(th) - sy * math.sin(th)
    wall = (room.cols - 1) * CS
    d = wall - x  # the perpendicular distance from the transducer
    step = 2 * world.physics.sonar_cone / (SONAR_RAYS - 1)
    reading = world.true_sonar()[3]
    assert d - 0.002 <= reading <= d / math.cos(step / 2) + 0.002
    # with noise: within 4 sd of the relative 1 % noise
    noisy = MujocoWorld(room, start_pose=(1.5, 2.0, th), seed=4).sonar()[3]
    assert abs(noisy - reading) < 4 * 0.01 * reading


def test_sonar_range_limit_and_near_range_dropout_follow_the_continuous_world():
    big = Room("big", np.pad(np.zeros((30, 30), dtype=bool), 1, constant_values=True), (Pose(15, 15, 0),), CS)
    far = MujocoWorld(big, start_pose=(6.2, 6.2, 0.0))
    assert (far.true_sonar() == PIONEER1_BODY.sonar_max_range).sum() >= 3  # 5.8 m to every wall
    room = box_room()
    x = (room.cols - 1) * CS - PIONEER1_BODY.radius - 0.02  # the front transducer 11 cm from the wall
    near = [MujocoWorld(room, start_pose=(x, 2.0, 0.0), seed=s).sonar()[3] for s in range(40)]
    lost = sum(r == PIONEER1_BODY.sonar_max_range for r in near)
    assert 15 <= lost <= 35  # lost with probability 1 - 0.11/0.30, 25 of 40 expected


def test_light_modules_see_a_wall_within_the_lighting_range():
    room = box_room()
    wall = (room.cols - 1) * CS
    r = PIONEER1_BODY.radius
    gap = 0.2  # between 4 in (standard) and 12 in (half)
    for lighting, lit in (("standard", False), ("half", True)):
        world = MujocoWorld(room, start_pose=(wall - r - gap, 2.0, 0.0), lighting=lighting)
        mask = world.lights()
        assert bool(mask & 0b11) == lit, lighting  # the two front modules
        assert world.light_ranges()[0] == pytest.approx(gap if lit else LIGHT_RANGES["standard"], abs=0.003)
        assert not mask & 0b11110000  # the back and left ones see nothing near


# ------------------------------------------------------------------ runs, determinism, the CLI
def test_same_seed_same_run_and_the_result_has_simulate_keys():
    from gpvac.robot.simulation import simulate

    room = load_room("living_room")
    a = simulate("random-bounce", room, minutes=0.5, seed=3, world="mujoco")[0]
    b = simulate("random-bounce", room, minutes=0.5, seed=3, world="mujoco")[0]
    c = simulate("random-bounce", room, minutes=0.5, seed=3)[0]
    assert a == b
    assert set(a) == set(c) and a != c


def test_simulate_world_mujoco_writes_json_trace_and_picture(run_cli, tmp_path):
    import json

    trace, png = tmp_path / "t.json", tmp_path / "t.png"
    proc = run_cli("simulate", "north-south", "--room", "empty_rectangle", "--minutes", "0.5", "--world", "mujoco",
                   "--json", "--trace", trace, "--png", png, check=True)
    result = json.loads(proc.stdout)
    assert 0.05 < result["coverage"] < 1 and result["minutes"] == pytest.approx(0.5)
    data = json.loads(trace.read_text())
    assert len(data["true_path"]) == 300 and data["odometry_error"] == [0.0, 0.0, 0.0]
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_without_the_extra_world_mujoco_says_how_to_install_it(tmp_path):
    code = ("import sys; sys.modules['mujoco'] = None\n"
            "from gpvac.cli import main\n"
            "sys.exit(main(sys.argv[1:]))\n")
    out = tmp_path / "kept.json"
    out.write_text("{}")
    for args in (["simulate", "north-south", "--room", "empty_rectangle", "--world", "mujoco", "--trace", str(out)],
                 ["compare", "north-south", "--rooms", "empty_rectangle", "--world", "mujoco", "--minutes", "1"]):
        proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.startswith("gpvac: error:") and "pip install -e '.[mujoco]'" in proc.stderr
        assert "Traceback" not in proc.stderr
    assert out.read_text() == "{}"  # nothing lost


def test_compare_names_the_world_it_ran_in(run_cli):
    runs = {world: run_cli("compare", "north-south", "--rooms", "empty_rectangle", "--minutes", "0.2",
                           "--world", world, check=True).stdout for world in ("mujoco", "continuous")}
    assert runs["mujoco"].startswith("MujocoRobot (the Pioneer in MuJoCo), 0.2 simulated min")
    assert "SimRobot" not in runs["mujoco"].splitlines()[0]
    assert runs["continuous"].startswith("SimRobot (continuous world), 0.2 simulated min")


def test_compare_config_world_key_is_checked():
    from gpvac.errors import ConfigError
    from gpvac.science._compare_config import compare_config_from_dict
    from gpvac.science.compare import run_comparison

    assert compare_config_from_dict({"compare": {"world": "mujoco"}}).world == "mujoco"
    with pytest.raises(ConfigError, match="world .*must be one of continuous, mujoco"):
        compare_config_from_dict({"compare": {"world": "mujojo"}}, "c.toml")
    sweep = compare_config_from_dict({"compare": {"world": "mujoco", "odometry_error": [0, 2]}}, "s.toml")
    with pytest.raises(ConfigError, match="no odometry-error model"):
        run_comparison(sweep, progress=False)


def test_a_floor_plan_image_extrudes_and_its_walls_and_furniture_are_solid(tmp_path):
    from PIL import Image

    from gpvac.robot.simulation import simulate
    from gpvac.sim.continuous import kernels as K

    img = np.full((84, 124), 205, np.uint8)  # a ROS-style scan: unknown outside, a black wall
    img[2:82, 2:122] = 0
    img[4:80, 4:120] = 254
    img[30:50, 50:70] = 0  # a table in the middle
    path = tmp_path / "plan.png"
    Image.fromarray(img).save(path)
    room = load_room(path, resolution=0.05)
    result, robot, _, _ = simulate("random-bounce", room, minutes=1.5, seed=1, world="mujoco")
    w = robot.world
    assert len(w.boxes) < 20 and result["coverage"] > 0.15
    occ = np.ascontiguousarray(w.obstacle_raster[::-1])  # south row first, as the kernels read it
    for x, y, _ in w.true_path:
        assert not K.disc_collides(occ, w.resolution, x, y, PIONEER1_BODY.radius - 0.01)
