"""One world, many networks: :class:`PreparedWorld` runs the numba drive loop from a world.

It takes a fresh ``ContinuousWorld`` -- the very world SimRobot builds for a room, start and
seed -- and keeps copies of its rasters and of its two random generators in their initial
state, so every run starts where SimRobot starts, draws exactly what SimRobot would draw, and
is a pure function of (weights, world).
"""

from __future__ import annotations

import copy

import numpy as np

from gpvac.robot.interface import CYCLE
from gpvac.robot.network import kernels as KN
from gpvac.robot.network.shape import NetworkShape
from gpvac.sim.continuous import kernels as KW


def cycles_for(minutes: float) -> int:
    """Control cycles the loop runs in ``minutes`` of robot time (as ``run_loop`` counts them)."""
    duration = minutes * 60.0
    n = 0
    while round(n * CYCLE, 9) < duration - 1e-9:
        n += 1
    return n


class PreparedWorld:
    """A fresh world's rasters, body and generators, kept for many runs (the world itself is
    left untouched)."""

    def __init__(self, w):
        if w.sonar_cone != 0.0 or w.time != 0.0:
            raise ValueError("PreparedWorld takes a fresh world with single-ray sonar (sonar_cone = 0)")
        self.world = w
        self.arrays = w.arrays()
        self.sensors = w.sensors()
        self.cleaned0 = w.cleaned_fine
        self.count0 = w.cleaned_count
        s = w.state_vector
        self.start = np.array([s[KW.S_X], s[KW.S_Y], s[KW.S_TH]])
        self.odo = w.odometry_vector
        self.rngs = w.generators()
        self.dt = CYCLE
        self.nsub = w.substeps(self.dt)

    def run(self, weights, shape: NetworkShape, n_cycles: int, out=None) -> np.ndarray:
        """One run of ``n_cycles`` control cycles; the results vector (``kernels.R_*``)."""
        out = np.zeros(KN.N_RESULTS) if out is None else out
        KN.run_network(weights, (shape.inputs, shape.hidden, shape.recurrent), self.arrays, self.sensors,
                       self.odo, self.cleaned0.copy(), self.count0, self.start, (n_cycles, self.nsub, self.dt),
                       copy.deepcopy(self.rngs), out)
        return out
