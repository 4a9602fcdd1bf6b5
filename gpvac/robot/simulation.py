"""One strategy or program on a simulated robot for a number of simulated minutes.

This is the run behind ``gpvac simulate`` and every cell of ``gpvac compare``: both call
:func:`simulate`, so a comparison's numbers are exactly what ``gpvac simulate --json`` prints
for the same strategy, room, start, seed, minutes and world. The world is gpvac's own
continuous world (SimRobot, the default) or the Pioneer in MuJoCo (MujocoRobot, the optional
``mujoco`` extra): :func:`make_robot` chooses.
"""

from __future__ import annotations

#: The simulated worlds a run can use (``--world``, the compare key ``world``).
WORLDS = ("continuous", "mujoco")
DEFAULT_WORLD = "continuous"
#: Each world's robot and what it is, as tables and plots name them.
WORLD_TITLES = {"continuous": ("SimRobot", "continuous world"), "mujoco": ("MujocoRobot", "the Pioneer in MuJoCo")}


def make_robot(world: str, room, *, seed: int = 0, start: int = 0, body=None, lighting: str = "standard",
               odometry_error=None, sonar_cone: float | None = None):
    """The simulated robot of ``world`` (one of WORLDS) in ``room``. ``odometry_error`` (scale,
    random, heading) replaces the world's: the continuous world's default is (0.01, 0.005,
    0.002); MuJoCo's is none (its odometry drifts from slip), and this adds the same model on
    top of its encoders. ``sonar_cone`` (half-angle, rad) overrides the world's sonar beam: the continuous
    world's default is a single ray (0), MuJoCo's a +-15 degree fan. SimError when the mujoco
    extra is missing."""
    from gpvac.errors import SimError

    if world == "continuous":
        from gpvac.robot.interface import SimRobot

        extra = {} if odometry_error is None else {"odometry_error": tuple(odometry_error)}
        if sonar_cone is not None:
            extra["sonar_cone"] = float(sonar_cone)
        return SimRobot(room, seed=seed, start=start, body=body, lighting=lighting, **extra)
    if world == "mujoco":
        from dataclasses import replace

        from gpvac.robot.mujoco import PIONEER1_PHYSICS, MujocoRobot

        extra = {} if sonar_cone is None else {"physics": replace(PIONEER1_PHYSICS, sonar_cone=float(sonar_cone))}
        if odometry_error is not None:
            extra["odometry_error"] = tuple(odometry_error)
        return MujocoRobot(room, seed=seed, start=start, body=body, lighting=lighting, **extra)
    raise SimError(f"unknown world {world!r}: choose one of {', '.join(WORLDS)}")


def simulate(what: str, room, *, minutes: float = 20.0, seed: int = 0, start: int = 0,
             model: str = "pioneer1", lighting: str = "standard", localize: bool = True,
             on_minute=None, odometry_error=None, world: str = DEFAULT_WORLD, sonar_cone: float | None = None):
    """Run ``what`` on the robot of ``world`` (SimRobot by default, see :func:`make_robot`) in
    ``room``; return (result dict, robot, plan, loop stats).

    The result dict is ``{"coverage", "minutes", "distance_m", "collisions", "minutes_to_90",
    "overlap", "path_length_m", "rotation_rad", "rotations", "pose_error_m",
    "pose_error_mean_m", "coverage_curve": [[minute, fraction], ...]}`` (the metrics:
    :mod:`gpvac.robot.metrics`) with one curve point every 10 s of robot time (and a last one
    at the end). ``on_minute(minute, coverage)`` is called every minute. ``odometry_error``
    (scale, random, heading; see ``ContinuousWorld``) replaces the world's default, and
    ``sonar_cone`` the world's sonar beam (see :func:`make_robot`).
    ``robot.estimate_path`` holds the corrected pose estimate, one row per cycle.
    """
    from gpvac.robot.control import run_loop
    from gpvac.robot.pioneer.models import get_model
    from gpvac.robot.strategies import build_strategy
    from gpvac.robot.metrics import run_metrics

    robot = make_robot(world, room, seed=seed, start=start, body=get_model(model).body(), lighting=lighting,
                       odometry_error=odometry_error, sonar_cone=sonar_cone)
    plan = build_strategy(what, room=room, start_pose=robot.start_pose, start=start, seed=seed,
                          localize=localize)
    curve = [[0.0, round(robot.world.coverage, 4)]]
    estimate = []  # row k: the corrected estimate after k + 1 world steps (true_path row k)

    def on_cycle(state, command):
        if state.cycle:
            estimate.append(state.pose)
        if state.cycle and state.cycle % 100 == 0:  # every 10 s of robot time
            curve.append([round(state.time / 60.0, 4), round(robot.world.coverage, 4)])
            if on_minute is not None and state.cycle % 600 == 0:
                on_minute(state.time / 60.0, robot.world.coverage)

    stats = run_loop(robot, plan.arbiter, duration=minutes * 60.0, localizer=plan.localizer,
                     on_cycle=on_cycle)
    w = robot.world
    if curve[-1][0] < stats.robot_time / 60.0 - 1e-9:
        curve.append([round(stats.robot_time / 60.0, 4), round(w.coverage, 4)])
    result = {"coverage": round(w.coverage, 4), "minutes": round(stats.robot_time / 60.0, 4),
              "distance_m": round(w.distance, 2), "collisions": w.collisions}
    robot.estimate_path = [tuple(p) for p in estimate]
    result.update(run_metrics(w, [p[:2] for p in estimate]))
    result["coverage_curve"] = curve
    return result, robot, plan, stats
