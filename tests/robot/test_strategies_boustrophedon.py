"""The boustrophedon planner (cells, lanes, refusal) and what North/South and boustrophedon do
on SimRobot that a user would notice."""

import math

import numpy as np
import pytest

from gpvac.cli import main
from gpvac.errors import GpvacError
from gpvac.robot.interface import default_start_pose
from gpvac.robot.strategies import build_strategy
from gpvac.robot.strategies._boustrophedon_route import plan
from gpvac.robot.strategies._boustrophedon_space import MARGIN, decompose
from gpvac.robot.strategies._grid_path import distance_field, distance_field_reference
from gpvac.robot.simulation import simulate
from gpvac.sim.ascii_room import parse_ascii_room
from gpvac.sim.rooms import load_room


def test_decomposition_splits_round_an_island_and_not_an_open_room():
    free = np.ones((20, 30), dtype=bool)
    assert len(decompose(free)) == 1
    free[8:12, 10:15] = False  # an island: below, above, and the cells before and after it
    assert len(decompose(free)) == 4


def test_the_distance_field_kernel_agrees_with_its_python_twin():
    rng = np.random.default_rng(7)
    for _ in range(20):
        allowed = rng.random((rng.integers(1, 25), rng.integers(1, 25))) < 0.7
        r, c = int(rng.integers(allowed.shape[0])), int(rng.integers(allowed.shape[1]))
        allowed[r, c] = True
        fast, slow = distance_field(allowed, r, c), distance_field_reference(allowed, r, c)
        assert fast.dtype == slow.dtype and np.array_equal(fast, slow)
    open_floor = np.ones((6, 9), dtype=bool)  # no obstacle: the steps are the Manhattan distance
    ii, jj = np.mgrid[0:6, 0:9]
    assert np.array_equal(distance_field(open_floor, 2, 3), np.abs(ii - 2) + np.abs(jj - 3))


def test_lanes_cover_an_open_room_at_most_a_robot_width_apart_and_stay_on_the_floor():
    room = load_room("empty_rectangle")
    pts = plan(room, default_start_pose(room)[:2])
    # the lanes run north-south or east-west: the other coordinate takes a value per lane
    xs, ys = (sorted({round(p[k], 3) for p in pts}) for k in (0, 1))
    across = max(xs, ys, key=len)
    gaps = np.diff(across)
    assert len(across) >= 10 and gaps.max() <= 0.40 + 1e-9
    floor_w, floor_h = 4.8, 4.0  # the floor spans x, y in [0.4, 5.2] x [0.4, 4.4]
    for x, y in pts:
        assert 0.4 + 0.22 <= x <= 0.4 + floor_w - 0.22 and 0.4 + 0.22 <= y <= 0.4 + floor_h - 0.22


def test_a_room_without_reachable_floor_is_refused_clearly(tmp_path, capsys):
    text = "######\n#^...#\n######\n"  # a corridor one cell (0.40 m) wide: the 0.44 m robot fits nowhere
    room = parse_ascii_room(text, name="corridor")
    with pytest.raises(GpvacError, match="no reachable floor"):
        build_strategy("boustrophedon", room=room)
    path = tmp_path / "corridor.txt"
    path.write_text(text)
    assert main(["compare", "boustrophedon", "--rooms", str(path), "--minutes", "1", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gpvac: error: ") and "no reachable floor" in err and err.count("\n") == 1


def test_boustrophedon_sweeps_an_open_room_within_twice_the_physical_limit():
    """90 % of the empty rectangle within 2x of area / (width x cruise speed) plus the turns
    (about 2.9 min), as the issue asks; seed 0 takes 3.5 min."""
    result, robot, plan_, _ = simulate("boustrophedon", load_room("empty_rectangle"), minutes=6.0, seed=0)
    area = robot.world.reachable_floor.sum() * robot.world.resolution ** 2
    lanes = 12
    limit = (area / (0.44 * 0.30) + lanes * 2 * (math.pi / 2) / 1.2) / 60.0
    assert result["minutes_to_90"] is not None and result["minutes_to_90"] <= 2 * limit
    assert result["collisions"] <= 8


def test_north_south_never_takes_a_wall_corner_for_a_passed_object():
    for seed in (0, 1):
        _, _, ns, _ = simulate("north-south", load_room("empty_rectangle"), minutes=4.0, seed=seed)
        assert "TraverseObstacle" not in ns.main.history, seed


def test_north_south_passes_the_door_and_sweeps_the_second_room():
    """The west room is 60 % of the floor: 70 % means the robot swept the east room too."""
    result, robot, ns, _ = simulate("north-south", load_room("two_rooms_door"), minutes=10.0, seed=0)
    assert "Door" in ns.main.history
    assert (robot.world.true_path[:, 0] > 4.8).any()  # the wall between the rooms is at x = 4.4..4.8
    assert result["coverage"] >= 0.70


def test_no_lane_runs_on_along_the_side_of_furniture():
    """A lane runs on toward the wall ahead by the margin at most: in l_shaped the lane south
    of the table used to continue north along its west face, 5 cm off it, where the robot stood
    for 17 minutes."""
    room = load_room("l_shaped")
    pts = plan(room, default_start_pose(room)[:2])
    table_west = 6 * 0.4  # the table's west face (x), between y = 2.0 and 3.2
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if abs(x0 - x1) < 1e-9 and x0 < table_west and min(y0, y1) < 3.2 and max(y0, y1) > 2.0:
            assert table_west - x0 >= 0.22 + MARGIN - 0.025, (x0, y0, y1)


def test_boustrophedon_keeps_sweeping_l_shaped_past_the_table():
    """Past the table (where a lane once ran on along its face and the robot stood for the rest
    of the run: docs/history.md) it gains more than 20 points from 2.5 to 5 minutes."""
    result, _, plan_, _ = simulate("boustrophedon", load_room("l_shaped"), minutes=5.0, seed=0)
    curve = dict(result["coverage_curve"])
    assert result["coverage"] >= 0.50 and result["coverage"] - curve[2.5] >= 0.20
    assert result["distance_m"] >= 45.0  # it keeps driving


def test_boustrophedon_covers_most_of_a_small_furnished_room():
    """kitchen_island, seed 1, 8 minutes: most of the floor, with the estimate a few cm off."""
    result, _, _, _ = simulate("boustrophedon", load_room("kitchen_island"), minutes=8.0, seed=1)
    assert result["coverage"] >= 0.84 and result["collisions"] <= 20
    assert result["pose_error_mean_m"] <= 0.06


def test_leftovers_are_the_floor_the_robot_believes_it_missed():
    room = load_room("empty_rectangle")
    _, router = plan(room, default_start_pose(room)[:2], router=True)
    swept = router.floor.copy()
    res = router.res
    swept[:, : int(1.2 / res)] = False  # a 0.8 m strip along the west wall (x 0.4..1.2) missed
    way = router.leftovers(swept, (3.0, 2.0))
    assert way and all(x < 1.2 + 0.25 for x, _ in way)
    assert router.leftovers(router.floor, (3.0, 2.0)) == []


def test_a_front_light_coming_on_at_a_wall_re_anchors_the_estimate_only_when_asked():
    """Boustrophedon's localizer (``contact=True``): driving east with the estimate 0.20 m
    short of the truth, the front lights come on at the east wall (x = 5.2 in empty_rectangle):
    the estimate moves half the way to "the light's range off the wall". The default
    localizer, which the other strategies use, leaves it."""
    from gpvac.robot.interface import RobotState
    from gpvac.robot.localize import Localizer

    room = load_room("empty_rectangle")
    at_wall = 5.2 - 0.22 - 0.1016  # the centre when a front light (4 in) comes on
    before = RobotState(time=0.0, pose=(at_wall - 0.20, 2.0, 0.0), v=0.3, w=0.0,
                        sonar=np.full(7, 5.0), sonar_poses=((0.0, 0.0, 0.0),) * 7)
    lit = RobotState(time=0.1, pose=(at_wall - 0.20, 2.0, 0.0), v=0.3, w=0.0,
                     sonar=np.full(7, 5.0), sonar_poses=((0.0, 0.0, 0.0),) * 7, lights=0b01)
    anchored, plain = Localizer(room, contact=True), Localizer(room)
    for loc in (anchored, plain):
        loc.correct(before)
    assert anchored.correct(lit).pose[0] == pytest.approx(at_wall - 0.10, abs=1e-6)
    assert plain.correct(lit).pose[0] == pytest.approx(at_wall - 0.20, abs=1e-6)


def test_a_corridor_is_swept_along_its_length():
    """A 12 x 1.6 m corridor: four east-west lanes, not thirty short north-south ones."""
    text = "#" * 32 + "\n" + "#^" + "." * 29 + "#\n" + ("#" + "." * 30 + "#\n") * 3 + "#" * 32 + "\n"
    room = parse_ascii_room(text, name="corridor")
    pts = plan(room, default_start_pose(room)[:2])
    assert len(pts) <= 12
    long_ = [(a, b) for a, b in zip(pts, pts[1:]) if math.dist(a, b) > 5.0]
    assert len(long_) >= 3 and all(abs(a[1] - b[1]) < 1e-9 for a, b in long_)


def test_ways_through_a_doorway_keep_to_its_middle():
    """corridor_offices: the office doors are 0.8 m wide (x 1.6..2.4 for the west one, in the
    wall at y 2.0..2.4); the way from the corridor into the office passes at least ``EDGE_DEPTH``
    fine cells inside the c-space's edges (within 12 cm of the door's middle; the 1 cm margin
    alone would allow 17): the robot keeps 6 of its 18 cm to spare on each side."""
    room = load_room("corridor_offices")
    _, router = plan(room, default_start_pose(room)[:2], router=True)
    way = [(2.6, 1.0)] + router.route((2.6, 1.0), (1.2, 3.4))
    inside = [(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
              for a, b in zip(way, way[1:]) for t in np.linspace(0.0, 1.0, 50)]
    in_door = [x for x, y in inside if 2.0 <= y <= 2.4]
    assert in_door and all(abs(x - 2.0) <= 0.12 for x in in_door)


def test_scan_matching_fixes_the_position_along_a_corridor_only_when_asked():
    """Driving east along corridor_offices with the estimate 0.25 m ahead of the truth: the
    corridor's walls say nothing about x, but the door frames do. Boustrophedon's localizer
    (``scan=True``) brings the error under 6 cm; the default one leaves it."""
    from gpvac.robot.interface import RobotState
    from gpvac.robot.localize import Localizer
    from gpvac.sim.continuous import ContinuousWorld

    room = load_room("corridor_offices")
    errors = {}
    for scan in (True, False):
        world = ContinuousWorld(room, start_pose=(1.0, 1.5, 0.0), odometry_error=(0.0, 0.0, 0.0))
        world.reset_odometry((1.25, 1.5, 0.0))
        loc = Localizer(room, scan=scan)
        world.set_command(0.3, 0.0)
        for k in range(1, 201):  # 20 s, past the west and the middle door
            world.step(0.1)
            v, w = world.velocity
            est = loc.correct(RobotState(time=world.time, pose=world.odom_pose, v=v, w=w, sonar=world.sonar(),
                                         sonar_poses=world.body.sonar_poses, cycle=k)).pose
        errors[scan] = abs(est[0] - world.true_pose[0])
    assert errors[True] < 0.06 and errors[False] > 0.2


def test_each_office_is_swept_in_one_visit():
    """corridor_offices: three offices north of the corridor (x 0.4..4.0, 4.4..8.0, 8.4..12.4,
    y above 2.4), joined to it by doors. Cells are chosen nearest by the way there, so the plan
    finishes an office before it leaves it; nearest as the crow flies, it left the east office
    half swept for the middle one (3 m away, through the wall) and came back at the end."""
    room = load_room("corridor_offices")
    pts = plan(room, default_start_pose(room)[:2])

    def where(p):
        return "corridor" if p[1] < 2.4 else f"office {int(p[0] // 4.2)}"

    visits = [where(p) for p in pts]
    visits = [v for k, v in enumerate(visits) if k == 0 or v != visits[k - 1]]
    offices = [v for v in visits if v != "corridor"]
    assert sorted(offices) == ["office 0", "office 1", "office 2"], visits


def test_a_lane_sweeps_along_the_wall_where_a_door_opens_into_a_room():
    """corridor_offices: a cell runs from the corridor through a door into an office, and its
    c-space widens there by 3 m at once. Lanes only evenly spaced left the 0.3 m strip along
    each office's south wall unswept (26 % of it swept, 6 % of the whole floor left for the
    leftover pass); a lane on the wide side of such a step sweeps it."""
    from gpvac.robot.strategies.boustrophedon import SweptMap

    room = load_room("corridor_offices")
    pts, router = plan(room, default_start_pose(room)[:2], router=True)
    swept = SweptMap(router.floor.shape, router.res, 0.22)
    for a, b in zip(pts, pts[1:]):
        swept.mark_line(a, b)
    rows = slice(int(2.4 / router.res), int(2.7 / router.res))
    strip = router.floor[rows]
    assert (swept.mask[rows] & strip).sum() / strip.sum() >= 0.9


def test_a_lane_along_a_wall_is_driven_without_stopping():
    """The 12 m corridor: the first lane runs 1 cm (by the plan) from the south wall, within
    the right light modules' range. With the lit side turning the robot 0.2 rad away, the lane
    was a saw-tooth: turned away until it had to stop and turn back, about every 3 s, at
    0.21 m/s on average; now it weaves gently (heading within 0.4 rad of the lane's) without a
    stop, at 0.26 m/s (cruise 0.30)."""
    text = "#" * 32 + "\n" + ("#" + "." * 30 + "#\n") * 3 + "#>" + "." * 29 + "#\n" + "#" * 32 + "\n"
    room = parse_ascii_room(text, name="corridor")
    _, robot, _, _ = simulate("boustrophedon", room, minutes=0.75, seed=0)
    path = np.asarray(robot.world.true_path)
    on_lane = np.flatnonzero((path[:, 0] > 1.5) & (path[:, 0] < 10.0) & (path[:, 1] < 0.8))
    assert len(on_lane) > 200  # the first lane, eastward along the south wall
    speed = np.hypot(*np.diff(path[:, :2], axis=0).T) / 0.1
    assert (speed[on_lane[:-1]] < 0.05).sum() == 0
    assert np.abs(np.angle(np.exp(1j * path[on_lane, 2]))).max() < 0.4
    mean_speed = (path[on_lane[-1], 0] - path[on_lane[0], 0]) / (0.1 * (on_lane[-1] - on_lane[0]))
    assert mean_speed >= 0.24


def test_half_light_costs_boustrophedon_no_coverage():
    """Under half light a side module is lit 1 ft from every wall the robot sweeps along, which
    is no graze; the side sonar's gap stands in for it there (as in keep_off), so half light
    costs no coverage (docs/results.md, section 3)."""
    room = load_room("two_rooms_door")
    std, _, _, _ = simulate("boustrophedon", room, minutes=10.0, seed=0)
    half, _, _, _ = simulate("boustrophedon", room, minutes=10.0, seed=0, lighting="half")
    assert half["coverage"] >= std["coverage"] - 0.02
    assert half["collisions"] <= std["collisions"] + 3
