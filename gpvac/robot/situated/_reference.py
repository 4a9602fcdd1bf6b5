"""The Python twin of the situated kernel: ProgramBehavior under ``program_strategy``'s
arbiter, through gpvac's control loop, on SimRobot -- exactly what ``gpvac simulate
PROGRAM`` runs (with ``localize=False``: ``--no-localize``; with True, the pose corrector
``gpvac simulate`` gives the program)."""

from __future__ import annotations

import math

#: The longest simulated run anything here accepts (minutes): a day.
MAX_MINUTES = 24 * 60


def world_options(noise: bool) -> dict:
    """ContinuousWorld keywords: noise off means no sonar noise and no odometry error (the
    close-range sonar dropouts are part of the body and stay)."""
    return {} if noise else {"sonar_noise": 0.0, "odometry_error": (0.0, 0.0, 0.0)}


def check_minutes(minutes: float) -> float:
    minutes = float(minutes)
    if not (math.isfinite(minutes) and 0 < minutes <= MAX_MINUTES):
        raise ValueError(f"minutes must be a positive number of simulated minutes, at most a day "
                         f"({MAX_MINUTES}), got {minutes!r}")
    return minutes


def reference_run(program, case, minutes: float = 10.0, *, lighting: str = "standard",
                  noise: bool = True, localize: bool = False, flow: bool = True,
                  predict: bool = True, guard: str | None = None) -> dict:
    """Run ``program`` on SimRobot for ``case``; the same fields as :class:`SituatedResults`.
    ``guard``: the speed guard (None: the program's primitive set's)."""
    from gpvac.robot.control import run_loop
    from gpvac.robot.interface import SimRobot
    from gpvac.robot.localize import Localizer
    from gpvac.robot.strategies import program_localizer_settings
    from gpvac.robot.strategies.evolved import program_strategy

    minutes = check_minutes(minutes)
    robot = SimRobot(case.room, seed=case.seed, start=case.start, lighting=lighting, **world_options(noise))
    arb = program_strategy(program, seed=case.seed, guard=guard, flow=flow, predict=predict, room=case.room)
    behavior = arb.behaviors[-1][0]
    loc = Localizer(case.room, **program_localizer_settings(program, case.room)) if localize else None
    run_loop(robot, arb, duration=minutes * 60.0, localizer=loc)
    w = robot.world
    curve = w.coverage_curve
    auc = sum(c for _, c in curve) / len(curve) if curve else w.coverage
    return {"coverage": w.coverage, "auc": auc, "collisions": w.collisions, "distance": w.distance,
            "actions": behavior.actions}
