"""Programs scored in the robot world on a room set other than training (validation, or the
test rooms for the curve over evaluations), with the run's own fitness settings.

The scorer is a run config with its training rooms replaced by the room set and the world
forced to ``robot`` (the situated kernel: the run's minutes, world seeds, start poses and
noise); each program gets its fitness (as in training) and its collisions per simulated
minute, through the run's evaluation pool (``[parallel]``: local workers or dask).
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from gpvac.errors import ConfigError, GpvacError


def room_set_config(run_config, rooms, coverage: bool = False):
    """``run_config`` scoring on ``rooms`` in the robot world; with ``coverage`` its fitness is
    plain final coverage (no penalty), as a test curve reports it."""
    from gpvac.evolve import config_from_dict

    data = run_config.to_dict()
    if coverage:  # from start 0, where the SimRobot test starts (a room's later starts may not fit the robot)
        data["fitness"].update(function="coverage", robot_bump_penalty=0.0, robot_starts=1)
    data["rooms"].update(train=list(rooms), generated=0, held_out=[], held_out_generated=0,
                         random_starts=0)
    data["fitness"]["world"] = "robot"
    return config_from_dict(data, run_config.source)


class RoomSetScorer:
    """``score(texts) -> (fitness, collisions per minute)`` arrays, cached by program text."""

    def __init__(self, run_config, rooms, label: str, coverage: bool = False):
        from gpvac.evolve import Problem

        try:
            self.config = room_set_config(run_config, rooms, coverage)
            problem = Problem(self.config)
        except GpvacError as err:
            raise ConfigError(f"{label} rooms: {err}") from None
        # two columns from the robot: the run's fitness and collisions per minute
        self.spec = dataclasses.replace(problem.spec, robot=dataclasses.replace(problem.spec.robot, objectives=2))
        self.pset = run_config.primitive_set
        self.cache: dict[str, tuple[float, float]] = {}

    def score(self, texts) -> tuple[np.ndarray, np.ndarray]:
        from gpvac.evolve import EvaluationPool
        from gpvac.primitives import parse_program

        todo = [t for t in dict.fromkeys(texts) if t not in self.cache]
        if todo:
            par = self.config.parallel
            programs = [parse_program(t, self.pset) for t in todo]
            with EvaluationPool(self.spec, par.workers, par.backend, par.address) as pool:
                values = np.asarray(pool.evaluate(programs, 0, "robot")).reshape(len(todo), 2)
            for t, (f, c) in zip(todo, values.tolist()):
                self.cache[t] = (float(f), float(c))
        fit = np.array([self.cache[t][0] for t in texts], dtype=float)
        col = np.array([self.cache[t][1] for t in texts], dtype=float)
        return fit, col

    def save(self, path) -> None:
        from gpvac.evolve.run.checkpoint import write_atomic

        write_atomic(path, json.dumps({t: list(v) for t, v in sorted(self.cache.items())}, indent=0))

    def load(self, path) -> None:
        try:
            data = json.loads(path.read_text())
            self.cache.update({t: (float(v[0]), float(v[1])) for t, v in data.items()})
        except (OSError, ValueError, TypeError, IndexError):
            pass  # a missing or damaged cache is only recomputed


def pick_record(texts, fitness, collisions, budget: float) -> dict:
    """The validation-best of ``texts`` within ``budget`` collisions per minute (0 = none):
    {"program", "validation_fitness", "validation_collisions_per_min", "within_budget", "note"}.
    When none meets the budget, the one closest to it (fewest collisions) is taken and the
    note says so."""
    texts = list(texts)
    if not texts:
        raise ValueError("no candidates to pick a program of record from")
    order = sorted(range(len(texts)), key=lambda i: (-fitness[i], collisions[i], i))
    within = [i for i in order if budget <= 0 or collisions[i] <= budget]
    note = ""
    if within:
        k = within[0]
    else:
        k = min(range(len(texts)), key=lambda i: (collisions[i], -fitness[i], i))
        note = (f"no candidate meets the collision budget of {budget:g} per minute on the validation rooms; "
                f"the closest ({collisions[k]:.2f} per minute) is taken")
    return {"program": texts[k], "validation_fitness": float(fitness[k]),
            "validation_collisions_per_min": float(collisions[k]), "within_budget": bool(within), "note": note}
