"""NetworkEvaluator: network genomes x situated cases in the numba drive loop.

The cases are the situated evaluator's (:class:`gpvac.robot.situated.SituatedCase`: room,
start pose, world seed) and so are the results (:class:`~gpvac.robot.situated.SituatedResults`,
whose ``fitness`` is the one a GP run on the robot uses). Each case's world is built once, as
SimRobot builds it, and run by :class:`gpvac.robot.network.PreparedWorld`.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from gpvac.robot.network import NetworkShape, PreparedWorld, check_body, check_weights, cycles_for
from gpvac.robot.network import kernels as KN
from gpvac.sim.continuous import LIGHT_RANGES


def prepare_case(case, lighting: str = "standard", noise: bool = True) -> PreparedWorld:
    from gpvac.robot.situated import world_options
    from gpvac.sim.continuous import ContinuousWorld

    return PreparedWorld(ContinuousWorld(case.room, seed=case.seed, start=case.start, lighting=lighting,
                                         **world_options(noise)))


class NetworkEvaluator:
    """Scores network genomes on the simulated Pioneer: ``evaluate(weights)`` -> SituatedResults
    (arrays n_genomes x n_cases). ``weights`` is one genome or a (n_genomes, n_weights) array."""

    def __init__(self, cases: Sequence, shape: NetworkShape, minutes: float = 10.0,
                 lighting: str = "standard", noise: bool = True):
        from gpvac.robot.situated import check_minutes
        from gpvac.sim.continuous import PIONEER1_BODY

        self.cases = list(cases)
        if not self.cases:
            raise ValueError("NetworkEvaluator needs at least one case")
        if lighting not in LIGHT_RANGES:
            raise ValueError(f"lighting must be one of {', '.join(map(repr, LIGHT_RANGES))}, got {lighting!r}")
        check_body(shape, PIONEER1_BODY, "NetworkEvaluator")
        self.shape = shape
        self.minutes = check_minutes(minutes)
        self.lighting = lighting
        self.noise = bool(noise)
        self.n_cycles = cycles_for(self.minutes)
        self._prepared = None

    def __getstate__(self):
        d = dict(self.__dict__)
        d["_prepared"] = None  # rebuilt lazily where it is unpickled
        return d

    @property
    def n_cases(self) -> int:
        return len(self.cases)

    def evaluate(self, weights):
        from gpvac.robot.situated import SituatedResults

        w = np.asarray(weights, dtype=np.float64)
        if w.ndim == 1:
            w = w[None, :]
        rows = [check_weights(self.shape, row, f"genome {i}") for i, row in enumerate(w)]
        if self._prepared is None:
            self._prepared = [prepare_case(c, self.lighting, self.noise) for c in self.cases]
        res = np.zeros((len(rows), self.n_cases, KN.N_RESULTS))
        for j, prep in enumerate(self._prepared):
            for i, row in enumerate(rows):
                prep.run(row, self.shape, self.n_cycles, res[i, j])
        return SituatedResults(coverage=res[:, :, KN.R_COVERAGE], auc=res[:, :, KN.R_AUC],
                               collisions=res[:, :, KN.R_COLLISIONS].astype(np.int64),
                               distance=res[:, :, KN.R_DISTANCE],
                               actions=res[:, :, KN.R_CYCLES].astype(np.int64), minutes=self.minutes)
