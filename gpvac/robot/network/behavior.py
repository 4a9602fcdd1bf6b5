"""The network controller as a behavior: the plain-Python twin of the numba kernels.

:class:`NetworkBehavior` reads the robot state of each cycle, computes the inputs and one
forward pass in plain Python (the same sums in the same order as :mod:`.kernels`, so the same
floats) and wants the network's speed and turn rate at full strength. Alone under a priority
arbiter (:func:`network_arbiter`) on SimRobot it is what the kernel's drive loop computes; on
the Pioneer (``gpvac deploy``) it is the same controller.
"""

from __future__ import annotations

import math

from gpvac.robot.behaviors import Behavior, Desire, PriorityArbiter
from gpvac.robot.network.shape import N_EXTRA_INPUTS, N_OUTPUTS, NetworkShape, check_weights
from gpvac.sim.continuous import PIONEER1_BODY

#: The network's priority in its arbiter (it is the only behavior).
PRIORITY = 50


def features_py(sonar, sonar_max: float, lights: int, n_lights: int, stall: bool, v: float, w: float,
                max_v: float, max_w: float) -> list[float]:
    """The input vector (the twin of ``kernels.features``)."""
    x = [1.0 - min(r, sonar_max) / sonar_max if r == r else 0.0 for r in map(float, sonar)]  # NaN: no echo
    x += [1.0 if (lights >> k) & 1 else 0.0 for k in range(n_lights)]
    x += [1.0 if stall else 0.0, v / max_v, w / max_w]
    return x


def forward_py(weights, shape: NetworkShape, x, h):
    """One step (the twin of ``kernels.forward``): (new hidden layer, outputs)."""
    n_in, n_h = shape.inputs, shape.hidden
    off_b1 = n_h * n_in
    off_u = off_b1 + n_h
    off_w2 = off_u + (n_h * n_h if shape.recurrent else 0)
    off_b2 = off_w2 + N_OUTPUTS * n_h
    new = []
    for j in range(n_h):
        s = 0.0
        for i in range(n_in):
            s += weights[j * n_in + i] * x[i]
        s += weights[off_b1 + j]
        if shape.recurrent:
            for i in range(n_h):
                s += weights[off_u + j * n_h + i] * h[i]
        new.append(math.tanh(s))
    out = []
    for o in range(N_OUTPUTS):
        s = 0.0
        for i in range(n_h):
            s += weights[off_w2 + o * n_h + i] * new[i]
        s += weights[off_b2 + o]
        out.append(math.tanh(s))
    return new, out


class NetworkBehavior(Behavior):
    """Drive by the network: every cycle, sensors in, (speed, turn rate) out."""

    name = "Network"

    def __init__(self, shape: NetworkShape, weights, body=None):
        self.shape = shape
        self.weights = [float(x) for x in check_weights(shape, weights)]
        self.body = body or PIONEER1_BODY
        self.hidden = [0.0] * shape.hidden
        self.cycles = 0

    def initialize(self, state) -> None:
        n_s, n_l = len(state.sonar), len(self.body.light_poses)
        if n_s + n_l + N_EXTRA_INPUTS != self.shape.inputs:
            from gpvac.errors import GpvacError

            raise GpvacError(f"the network has {self.shape.inputs} inputs, but this robot gives "
                             f"{n_s + n_l + N_EXTRA_INPUTS} ({n_s} sonars, {n_l} light modules, "
                             f"{N_EXTRA_INPUTS} more); run it on the robot model it was evolved for")
        self.hidden = [0.0] * self.shape.hidden

    def update(self, state) -> Desire:
        b = self.body
        x = features_py(state.sonar, state.sonar_max_range, int(state.lights), len(b.light_poses),
                        bool(state.stall[0] or state.stall[1]), float(state.v), float(state.w),
                        b.max_speed, b.max_rot_speed)
        self.hidden, y = forward_py(self.weights, self.shape, x, self.hidden)
        self.cycles += 1
        return Desire(speed=y[0] * b.max_speed, turn=y[1] * b.max_rot_speed)


def network_arbiter(shape: NetworkShape, weights, body=None) -> PriorityArbiter:
    """The network alone under a priority arbiter (what the kernel's drive loop runs)."""
    return PriorityArbiter([(NetworkBehavior(shape, weights, body), PRIORITY)])
