"""Numba kernels of the network controller: the forward pass and the drive loop.

- :func:`features` and :func:`forward` are the controller (see :mod:`.shape` for the inputs,
  the layout of the weights and the outputs); :mod:`.behavior` is their plain-Python twin.
- :func:`run_network` is one network on one case, all in numba: it repeats, operation for
  operation, what ``NetworkBehavior`` under a priority arbiter does through gpvac's control
  loop on SimRobot (``gpvac simulate``): per 100 ms cycle the world steps under the last
  command (its odometry noise drawn from the world's own generator), the sonar is read with
  its noise and close-range dropouts (from the world's sonar generator), the light modules
  and the stall flag are read, the network computes the next command, and the command is
  clipped to the body's limits. The world's own kernels (``gpvac.sim.continuous.kernels``)
  move the body, cast the rays and sweep the floor. ``tests/robot/test_network_twin.py``
  checks that the two give the same floats.

Every kernel is a pure function of arrays, scalars and the generators it is given.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gpvac.sim.continuous import kernels as K

#: run_network's results vector
R_COVERAGE, R_AUC, R_COLLISIONS, R_DISTANCE, R_CYCLES = range(5)
N_RESULTS = 5


@njit(cache=True)
def features(sonar, sonar_max, lights, n_lights, stall, v, w, max_v, max_w, x):
    """Fill the input vector ``x`` (see :mod:`gpvac.robot.network.shape`)."""
    n_s = sonar.shape[0]
    for k in range(n_s):
        x[k] = 1.0 - min(sonar[k], sonar_max) / sonar_max
    for k in range(n_lights):
        x[n_s + k] = 1.0 if (lights >> k) & 1 else 0.0
    base = n_s + n_lights
    x[base] = 1.0 if stall else 0.0
    x[base + 1] = v / max_v
    x[base + 2] = w / max_w


@njit(cache=True)
def forward(weights, n_in, n_hidden, recurrent, x, h, out):
    """One step of the network: ``h`` (the hidden layer, the previous cycle's on entry when
    recurrent) is overwritten with the new one; ``out`` gets the two tanh outputs."""
    off_b1 = n_hidden * n_in
    off_u = off_b1 + n_hidden
    off_w2 = off_u + (n_hidden * n_hidden if recurrent else 0)
    off_b2 = off_w2 + 2 * n_hidden
    new = np.empty(n_hidden)
    for j in range(n_hidden):
        s = 0.0
        row = j * n_in
        for i in range(n_in):
            s += weights[row + i] * x[i]
        s += weights[off_b1 + j]
        if recurrent:
            row = off_u + j * n_hidden
            for i in range(n_hidden):
                s += weights[row + i] * h[i]
        new[j] = math.tanh(s)
    for j in range(n_hidden):
        h[j] = new[j]
    for o in range(2):
        s = 0.0
        row = off_w2 + o * n_hidden
        for i in range(n_hidden):
            s += weights[row + i] * h[i]
        s += weights[off_b2 + o]
        out[o] = math.tanh(s)


@njit(cache=True, nogil=True)
def run_network(weights, shape, world, sensors, odo, cleaned, count0, start, timing, rngs, out):
    """One network on one case; ``cleaned`` (the fine raster with the start already swept) is
    mutated; ``out`` gets the results (R_*). ``shape`` is (inputs, hidden, recurrent),
    ``world`` a :data:`~gpvac.sim.continuous.kernels.WorldArrays`, ``sensors`` a
    :data:`~gpvac.sim.continuous.kernels.SensorParams`, ``timing`` (control cycles, sub-steps
    per cycle, cycle length in s) and ``rngs`` (odometry, sonar) generators."""
    n_in, n_hidden, recurrent = shape
    n_cycles, nsub, dt = timing
    odo_rng, sonar_rng = rngs
    occp, res, floor_cells = world.occp, world.res, world.floor_cells
    body, sonar_poses, light_poses = sensors.body, sensors.sonar_poses, sensors.light_poses
    sonar_max, sonar_min_rel, sonar_noise = sensors.sonar_max, sensors.sonar_min_rel, sensors.sonar_noise
    light_range = sensors.light_range
    max_v = body[2]
    max_w = body[3]
    st = np.zeros(K.STATE_SIZE)
    st[K.S_X] = start[0]
    st[K.S_Y] = start[1]
    st[K.S_TH] = start[2]
    st[K.S_OX] = start[0]
    st[K.S_OY] = start[1]
    st[K.S_OTH] = start[2]
    count = count0
    auc_sum = 0.0
    n_curve = 0
    noise, true_s, reading, light_r = K.cycle_scratch(nsub, sensors)
    n_l = light_r.shape[0]
    x = np.empty(n_in)
    h = np.zeros(n_hidden)
    y = np.empty(2)
    cmd_v = 0.0
    cmd_w = 0.0
    for cyc in range(n_cycles + 1):
        if cyc > 0:
            count += K.advance_drawn(world, cleaned, st, body, odo, cmd_v, cmd_w, dt, noise, odo_rng)
            auc_sum += count / floor_cells
            n_curve += 1
        if cyc == n_cycles:
            break
        # the robot state, as SimRobot reads it
        K.sense_padded(occp, res, st[K.S_X], st[K.S_Y], st[K.S_TH], sonar_poses, sonar_max, true_s)
        K.sonar_readings(true_s, sonar_rng, sonar_max, sonar_min_rel, sonar_noise, reading, reading)
        K.sense_padded(occp, res, st[K.S_X], st[K.S_Y], st[K.S_TH], light_poses, light_range, light_r)
        lights = 0
        for k in range(n_l):
            if light_r[k] < light_range:
                lights |= 1 << k
        stall = st[K.S_STALL_L] > 0.5 or st[K.S_STALL_R] > 0.5
        # the network, then the world's clip of the command
        features(reading, sonar_max, lights, n_l, stall, st[K.S_V], st[K.S_W], max_v, max_w, x)
        forward(weights, n_in, n_hidden, recurrent, x, h, y)
        cmd_v = min(max(y[0] * max_v, -max_v), max_v)
        cmd_w = min(max(y[1] * max_w, -max_w), max_w)
    out[R_COVERAGE] = count / floor_cells
    out[R_AUC] = auc_sum / n_curve if n_curve > 0 else count / floor_cells
    out[R_COLLISIONS] = st[K.S_COLL]
    out[R_DISTANCE] = st[K.S_DIST]
    out[R_CYCLES] = n_cycles
