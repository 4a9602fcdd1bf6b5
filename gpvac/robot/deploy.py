"""Running a strategy or evolved program on a robot: connect, run, always stop, log.

``deploy()`` is what ``gpvac deploy`` calls; the CLI only parses arguments and prints.
"""

from __future__ import annotations

import math
import signal
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from gpvac.robot.control import LoopStats, run_loop
from gpvac.robot.interface import PioneerRobot, default_start_pose
from gpvac.robot.pioneer.models import get_model
from gpvac.robot.runlog import CoverageEstimate, RunLog
from gpvac.robot.strategies import build_strategy


@dataclass
class Deployment:
    """What a deployment did: the loop's statistics, the coverage estimate, the run log."""

    stats: LoopStats | None
    estimate: CoverageEstimate | None
    log_path: Path
    label: str

    @property
    def interrupted(self) -> bool:
        return self.stats is None or self.stats.reason == "interrupted"


def default_log_path(what: str) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in Path(what).stem)
    path, k = Path(f"deploy-{safe}-{stamp}.jsonl"), 1
    while path.exists():  # two deploys in one second: never the other's log
        k += 1
        path = Path(f"deploy-{safe}-{stamp}-{k}.jsonl")
    return path


def deploy(what: str, port: str, *, model: str, room=None, start: int = 0, minutes: float = 20.0,
           seed: int = 0, localize: bool = True, log_path: Path | None = None, lighting: str = "standard",
           sonar_cone: float | None = None, on_progress: Callable | None = None,
           on_start: Callable[[str], None] | None = None) -> Deployment:
    """Connect to the robot at ``port``, run ``what`` for ``minutes`` of robot time or until
    Ctrl-C, stop the robot, and write a JSON-lines run log (commands, poses, sonar).

    ``on_progress(state, distance_m, coverage_or_None, final)`` is called every cycle. The
    robot must stand at the room's start pose ``start`` (its odometry is mapped onto it).
    ``lighting`` ("standard" / "half") tells the behaviors the light sensors' range, and
    ``sonar_cone`` the pose corrector the sonar beam's half-angle (rad; default the model's).
    A Ctrl-C while connecting returns a Deployment with ``stats=None``.
    """
    robot_model = get_model(model)
    estimate = CoverageEstimate(room, robot_model.body(), start) if room is not None else None
    start_pose = estimate.start_pose if estimate is not None else default_start_pose()
    plan = build_strategy(what, room=room, start_pose=start_pose, start=start, seed=seed, localize=localize)
    log_path = Path(log_path) if log_path else default_log_path(what)
    interrupts = {"n": 0}

    def on_sigint(signum, frame):  # the first Ctrl-C ends the run; more are ignored until stopped
        interrupts["n"] += 1
        if interrupts["n"] == 1:
            raise KeyboardInterrupt

    old = signal.signal(signal.SIGINT, on_sigint)
    try:
        robot = PioneerRobot(port, model=model, start_pose=start_pose, lighting=lighting, sonar_cone=sonar_cone)
    except KeyboardInterrupt:
        signal.signal(signal.SIGINT, old)
        return Deployment(None, estimate, log_path, plan.label)
    log = None
    stats = None
    poses, curve = [], []
    try:
        if on_start is not None:
            on_start(f"deploy  {plan.label} on {robot.driver!r} for {minutes:g} min; Ctrl-C stops")
        log = RunLog(log_path, {"what": what, "strategy": plan.name, "port": port, "model": robot_model.name,
                                "room": room.name if room else None, "start_pose": list(start_pose),
                                "minutes": minutes, "seed": seed, "lighting": lighting,
                                "sonar_cone": robot.sonar_cone})
        distance = {"m": 0.0, "last": None}

        def on_cycle(state, command):
            log.cycle(state, command)
            poses.append(state.pose)
            if estimate is not None:
                curve.append((state.time, estimate.coverage))
            if distance["last"] is not None:
                distance["m"] += math.hypot(state.pose[0] - distance["last"][0], state.pose[1] - distance["last"][1])
            distance["last"] = state.pose[:2]
            if estimate is not None:
                estimate.add(state.pose[0], state.pose[1])
            if on_progress is not None:
                on_progress(state, distance["m"], estimate.coverage if estimate else None, False)

        stats = run_loop(robot, plan.arbiter, duration=minutes * 60.0, localizer=plan.localizer,
                         on_cycle=on_cycle)
        if on_progress is not None:
            on_progress(robot.state(), stats.distance, estimate.coverage if estimate else None, True)
    finally:
        robot.close()  # stops the motors, then CLOSE; idempotent
        signal.signal(signal.SIGINT, old)
        if log is not None:
            from gpvac.robot.metrics import estimate_metrics

            metrics = estimate_metrics(poses, robot_model.body().radius, curve)
            log.close({**metrics,"reason": stats.reason if stats else "error",
                       "robot_time_s": round(stats.robot_time, 2) if stats else None,
                       "wall_time_s": round(stats.wall_time, 2) if stats else None,
                       "distance_m": round(stats.distance, 2) if stats else None,
                       "estimated_coverage": round(estimate.coverage, 4) if estimate else None,
                       "cycles": stats.cycles if stats else None,
                       "overruns": stats.overruns if stats else None})
    return Deployment(stats, estimate, log_path, plan.label)
