"""The closing table's robot column: held-out rooms on the simulated Pioneer.

Every program (the evolved best, the grid baselines) and strategy (the paper's two and random
bounce) runs through :func:`gpvac.robot.simulation.simulate`, the run behind ``gpvac
simulate`` (SimRobot with sonar noise, odometry drift and the pose corrector), in worker
processes, on the same cases: each held-out room from its first start, one world seed per room
derived from ``[rooms] seed``, ``[rooms] held_out_robot_minutes`` simulated minutes. (The
situated kernel, which fitness uses, runs the corrector only with ``[fitness] robot_localize
= true``; this table always runs it, as the robot does.)
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

#: The robot strategies of the column (``gpvac simulate`` names) and their labels.
STRATEGIES = (("north-south", "North/South (robot)"), ("concentric-squares", "Concentric Squares"),
              ("random-bounce", "random bounce"))


def _strategy_coverage(what: str, room, minutes: float, seed: int, start: int) -> float:
    from gpvac.robot.simulation import simulate

    result, _robot, _plan, _stats = simulate(what, room, minutes=minutes, seed=seed, start=start)
    return float(result["coverage"])


def held_out_cases(rooms: Sequence, base_seed: int) -> list:
    from gpvac.robot.situated import situated_cases

    return situated_cases(list(rooms), 1, 1, base_seed=base_seed)


def robot_coverage(programs: dict, rooms: Sequence, minutes: float, base_seed: int,
                   workers: int = 1) -> dict[str, float]:
    """Mean final coverage over ``rooms`` of each program (label -> Program) and strategy."""
    cases = held_out_cases(rooms, base_seed)
    runs = list(programs.items()) + [(label, what) for what, label in STRATEGIES]
    jobs = [(what, c.room, minutes, c.seed, c.start) for _, what in runs for c in cases]
    if workers > 1 and len(jobs) > 1:
        # the evaluation workers of the run (loky's reusable executor, already warm) take every
        # job but each workers-th, which this process runs meanwhile; each job is independent
        from gpvac.evolve.evaluation.worker_processes import local_executor

        executor = local_executor(min(workers, len(jobs)) - 1)
        step = min(workers, len(jobs))
        futures = {k: executor.submit(_strategy_coverage, *job) for k, job in enumerate(jobs) if k % step}
        here = {k: _strategy_coverage(*job) for k, job in enumerate(jobs) if not k % step}
        values = [here[k] if k in here else futures[k].result() for k in range(len(jobs))]
    else:
        values = [_strategy_coverage(*job) for job in jobs]
    return {label: float(np.mean(values[i * len(cases):(i + 1) * len(cases)])) for i, (label, _) in enumerate(runs)}
