"""The closing table's robot column: held-out rooms on the simulated Pioneer.

The evolved best (and the grid baselines) run in the situated evaluator; the paper's
strategies and random bounce run through :func:`gpvac.science.simulation.simulate`, the run
behind ``gpvac simulate``, in worker processes. Every program and strategy gets the same
cases: each held-out room from its first start, one world seed per room derived from
``[rooms] seed``, ``[rooms] held_out_robot_minutes`` simulated minutes.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

#: The robot strategies of the column (``gpvac simulate`` names) and their labels.
STRATEGIES = (("north-south", "North/South (robot)"), ("concentric-squares", "Concentric Squares"),
              ("random-bounce", "random bounce"))


def _strategy_coverage(what: str, room, minutes: float, seed: int, start: int) -> float:
    from gpvac.science.simulation import simulate

    result, _robot, _plan, _stats = simulate(what, room, minutes=minutes, seed=seed, start=start)
    return float(result["coverage"])


def held_out_cases(rooms: Sequence, base_seed: int) -> list:
    from gpvac.sim.situated import situated_cases

    return situated_cases(list(rooms), 1, 1, base_seed=base_seed)


def robot_coverage(programs: dict, rooms: Sequence, minutes: float, base_seed: int,
                   workers: int = 1) -> dict[str, float]:
    """Mean final coverage over ``rooms`` of each program (label -> Program) and strategy."""
    from gpvac.sim.situated import SituatedEvaluator

    cases = held_out_cases(rooms, base_seed)
    out: dict[str, float] = {}
    if programs:
        res = SituatedEvaluator(cases, minutes=minutes).evaluate(list(programs.values()))
        for k, label in enumerate(programs):
            out[label] = float(np.mean(res.coverage[k]))
    jobs = [(what, c.room, minutes, c.seed, c.start) for what, _ in STRATEGIES for c in cases]
    if workers > 1:
        from joblib import Parallel, delayed

        values = Parallel(n_jobs=min(workers, len(jobs)), backend="loky")(
            delayed(_strategy_coverage)(*job) for job in jobs)
    else:
        values = [_strategy_coverage(*job) for job in jobs]
    for i, (_, label) in enumerate(STRATEGIES):
        out[label] = float(np.mean(values[i * len(cases):(i + 1) * len(cases)]))
    return out
