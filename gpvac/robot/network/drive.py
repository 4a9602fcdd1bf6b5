"""One world, many networks: :class:`PreparedWorld` runs the numba drive loop from a world.

It takes a fresh ``ContinuousWorld`` -- the very world SimRobot builds for a room, start and
seed -- and keeps copies of its rasters and of its two random generators in their initial
state, so every run starts where SimRobot starts, draws exactly what SimRobot would draw, and
is a pure function of (weights, world).
"""

from __future__ import annotations

import copy
import math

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
        from gpvac.sim.continuous.world import MAX_SUBSTEP

        if w.sonar_cone != 0.0 or w.time != 0.0:
            raise ValueError("PreparedWorld takes a fresh world with single-ray sonar (sonar_cone = 0)")
        m = w._map
        self.world = w
        self.occ, self.floor, self.res, self.floor_cells = m.occ, m.floor, w.resolution, m.floor_cells
        self.safe = KW.safe_raster(m.occ, w.resolution, w.body.radius)
        self.occp = KW.pad_raster(m.occ)
        self.rows = KW.row_counts(m.occ)
        self.cleaned0 = w._cleaned.copy()
        self.count0 = int(w._cleaned_count)
        s = w._state
        self.start = np.array([s[KW.S_X], s[KW.S_Y], s[KW.S_TH]])
        self.body = w._body_vec
        self.odo = w._odo.copy()
        self.odo_rng = copy.deepcopy(w._odo_rng)
        self.sonar_rng = copy.deepcopy(w._sonar_rng)
        self.sonar_poses = w._sonar_poses
        self.light_poses = w._light_poses
        b = w.body
        self.sonar_max, self.sonar_min_rel, self.sonar_noise = b.sonar_max_range, b.sonar_min_reliable, w.sonar_noise
        self.light_range = w.light_range
        self.dt = CYCLE
        self.nsub = max(1, int(math.ceil(self.dt / MAX_SUBSTEP - 1e-9)))

    def run(self, weights, shape: NetworkShape, n_cycles: int, out=None) -> np.ndarray:
        """One run of ``n_cycles`` control cycles; the results vector (``kernels.R_*``)."""
        out = np.zeros(KN.N_RESULTS) if out is None else out
        KN.run_network(weights, shape.inputs, shape.hidden, shape.recurrent, self.occ, self.occp, self.safe,
                       self.rows, self.floor, self.res, self.cleaned0.copy(), self.count0, self.floor_cells,
                       self.start, self.body, self.odo, self.sonar_poses, self.light_poses, self.sonar_max,
                       self.sonar_min_rel, self.sonar_noise, self.light_range, n_cycles, self.nsub, self.dt,
                       copy.deepcopy(self.odo_rng), copy.deepcopy(self.sonar_rng), out)
        return out
