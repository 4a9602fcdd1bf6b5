"""The network's numba drive loop against its plain-Python twin (NetworkBehavior under a
priority arbiter, through the control loop, on SimRobot): the same floats."""

import numpy as np
import pytest

from gpvac.robot.control import run_loop
from gpvac.robot.interface import SimRobot
from gpvac.robot.network import (NetworkShape, PreparedWorld, cycles_for, features_py, forward_py,
                                 network_arbiter)
from gpvac.robot.network import kernels as KN
from gpvac.sim.continuous import PIONEER1_BODY, ContinuousWorld
from gpvac.sim.rooms import load_room


def python_run(room, seed, start, shape, weights, minutes, **world):
    robot = SimRobot(room, seed=seed, start=start, **world)
    run_loop(robot, network_arbiter(shape, weights), duration=minutes * 60.0)
    w = robot.world
    curve = w.coverage_curve
    return w.coverage, sum(c for _, c in curve) / len(curve), w.collisions, w.distance


@pytest.mark.parametrize("recurrent", [True, False])
@pytest.mark.parametrize("noise", [True, False])
def test_kernel_and_simrobot_give_the_same_floats(recurrent, noise):
    room = load_room("empty_rectangle")
    shape = NetworkShape.for_body(PIONEER1_BODY, hidden=5, recurrent=recurrent)
    world = {} if noise else {"sonar_noise": 0.0, "odometry_error": (0.0, 0.0, 0.0)}
    rng = np.random.default_rng(7 + recurrent + 2 * noise)
    driven, touched = 0.0, 0
    for k in range(2):
        weights = rng.normal(0.0, 0.8, shape.n_weights)
        speed_row = shape.n_weights - 2 - 2 * shape.hidden
        weights[speed_row:speed_row + shape.hidden] *= 0.25  # mostly forward (bias 1.5), so walls and
        weights[-2] = 1.5                                      # stalls come into play; the turn reacts
        seed, start = 20 + k, k % len(room.starts)
        prepared = PreparedWorld(ContinuousWorld(room, seed=seed, start=start, **world))
        out = prepared.run(weights, shape, cycles_for(0.75))
        again = prepared.run(weights, shape, cycles_for(0.75))  # a run leaves the prepared world as it was
        cov, auc, coll, dist = python_run(room, seed, start, shape, weights, 0.75, **world)
        assert out[KN.R_COVERAGE] == cov and again[KN.R_COVERAGE] == cov
        assert out[KN.R_AUC] == auc
        assert out[KN.R_COLLISIONS] == coll
        assert out[KN.R_DISTANCE] == dist
        driven += dist
        touched += coll
    assert driven > 2.0 and touched >= 2  # the runs drove and hit walls: stalls and sonar echoes mattered


def test_forward_pass_twins_agree_on_random_inputs():
    rng = np.random.default_rng(3)
    for recurrent in (True, False):
        shape = NetworkShape(11, 6, recurrent)
        w = rng.normal(0, 1, shape.n_weights)
        h_k = np.zeros(shape.hidden)
        h_p = [0.0] * shape.hidden
        y = np.empty(2)
        for _ in range(20):
            x = rng.normal(0, 1, shape.inputs)
            KN.forward(w, shape.inputs, shape.hidden, shape.recurrent, x, h_k, y)
            h_p, y_p = forward_py(list(w), shape, list(x), h_p)
            assert list(h_k) == h_p and list(y) == y_p


def test_features_twins_agree():
    sonar = np.array([0.2, 4.335, 1.0, 3.0, 0.0, 4.0, 2.5])
    x = np.empty(18)
    KN.features(sonar, 4.335, 0b10100001, 8, True, 0.2, -0.5, 0.4, 1.745, x)
    assert list(x) == features_py(sonar, 4.335, 0b10100001, 8, True, 0.2, -0.5, 0.4, 1.745)
    assert x[1] == 0.0 and x[7] == 1.0 and x[15] == 1.0  # no echo reads 0; bit 0 lit; stall
