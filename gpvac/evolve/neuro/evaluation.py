"""Scoring network genomes on the training cases, in this process or in loky workers.

The spec a worker receives is small and picklable (the run's packed rooms and robot fitness
spec, as GP runs use them, plus the network shape); each worker builds its
:class:`~gpvac.robot.network.NetworkEvaluator` once per spec. Fitness is a pure function of
(spec, genome), so any split of a generation over any number of workers gives the same
numbers.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from gpvac.robot.network import NetworkShape


@dataclass(frozen=True)
class NeuroSpec:
    rooms: tuple          # PackedRoom, the training rooms of the run (gpvac.evolve.evaluation.problem)
    robot: object         # RobotSpec: minutes, seeds, starts, noise, function, bump penalty, base seed
    shape: NetworkShape

    @property
    def digest(self) -> str:
        return hashlib.sha256(repr(self).encode()).hexdigest()[:16]

    def evaluator(self):
        from gpvac.evolve.neuro.evaluator import NetworkEvaluator

        rooms = [r.unpack() for r in self.rooms]
        return NetworkEvaluator(self.robot.cases(rooms), self.shape, minutes=self.robot.minutes,
                                noise=self.robot.noise)


_EVALUATORS: dict = {}


def score(spec: NeuroSpec, genomes: np.ndarray) -> np.ndarray:
    """Fitness (higher is better) of each row of ``genomes``: the GP robot fitness."""
    ev = _EVALUATORS.get(spec.digest)
    if ev is None:
        ev = _EVALUATORS[spec.digest] = spec.evaluator()
    r = spec.robot
    return np.asarray(ev.evaluate(genomes).fitness(r.function, r.bump_penalty), dtype=np.float64)


class NeuroPool:
    """``map(genomes)`` -> fitness, over ``workers`` processes (1: this one)."""

    def __init__(self, spec: NeuroSpec, workers: int = 1):
        self.spec = spec
        self.workers = max(1, int(workers))

    def map(self, genomes: np.ndarray) -> np.ndarray:
        genomes = np.asarray(genomes, dtype=np.float64)
        if self.workers == 1 or genomes.shape[0] < 2:
            return score(self.spec, genomes)
        from joblib import Parallel, delayed

        from gpvac.evolve.evaluation.worker_processes import loky_backend

        chunks = [c for c in np.array_split(genomes, min(self.workers, genomes.shape[0])) if len(c)]
        parts = Parallel(n_jobs=len(chunks), backend=loky_backend())(delayed(score)(self.spec, c) for c in chunks)
        return np.concatenate(parts)
