"""One strategy or program on SimRobot for a number of simulated minutes.

This is the run behind ``gpvac simulate`` and every cell of ``gpvac compare``: both call
:func:`simulate`, so a comparison's numbers are exactly what ``gpvac simulate --json`` prints
for the same strategy, room, start, seed and minutes.
"""

from __future__ import annotations


def simulate(what: str, room, *, minutes: float = 20.0, seed: int = 0, start: int = 0,
             model: str = "pioneer1", lighting: str = "standard", localize: bool = True,
             on_minute=None, odometry_error=None):
    """Run ``what`` on SimRobot in ``room``; return (result dict, robot, plan, loop stats).

    The result dict is ``{"coverage", "minutes", "distance_m", "collisions", "minutes_to_90",
    "overlap", "path_length_m", "rotation_rad", "rotations", "pose_error_m",
    "pose_error_mean_m", "coverage_curve": [[minute, fraction], ...]}`` (the metrics:
    :mod:`gpvac.robot.metrics`) with one curve point every 10 s of robot time (and a last one
    at the end). ``on_minute(minute, coverage)`` is called every minute. ``odometry_error``
    (scale, random, heading; see ``ContinuousWorld``) replaces the world's default.
    ``robot.estimate_path`` holds the corrected pose estimate, one row per cycle.
    """
    from gpvac.robot.control import run_loop
    from gpvac.robot.interface import SimRobot
    from gpvac.robot.pioneer.models import get_model
    from gpvac.robot.strategies import build_strategy
    from gpvac.robot.metrics import run_metrics

    extra = {} if odometry_error is None else {"odometry_error": tuple(odometry_error)}
    robot = SimRobot(room, seed=seed, start=start, body=get_model(model).body(), lighting=lighting, **extra)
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
