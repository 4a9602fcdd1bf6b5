"""Random bounce (Roomba-like), the reference baseline.

Drive straight; when something is ahead (slowing on the sonar, stopping on the front light
sensors or a stall) turn in place by a random angle of 90 to 180 degrees to a random side,
then drive straight again. No map, no plan: coverage grows like 1 - exp(-swept area / floor
area), fast at first with a long tail (``shared/reference/coverage-planning.md`` 1.3).
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.body import TURN_RATE
from gpvac.robot.behaviors import CRUISE, Avoid, Behavior, Desire, Escape, PriorityArbiter
from gpvac.robot.behaviors import StuckWatch, approach_speed, turn_rate_for
from gpvac.robot.behaviors import clearance_ahead, heading_error, keep_off, wrap


class RandomBounce(Behavior):
    """Straight runs and random turns (see the module docstring); seeded."""

    name = "RandomBounce"

    def __init__(self, rng: np.random.Generator, speed: float = CRUISE,
                 turn_range: tuple[float, float] = (math.pi / 2, math.pi)):
        self.rng = rng
        self.speed = speed
        self.turn_range = turn_range
        self.heading = 0.0
        self.turning = False
        self.bounces = 0
        self._stuck = StuckWatch()

    def initialize(self, state) -> None:
        self.heading = state.pose[2]
        self.turning = False
        self._stuck.reset()

    def update(self, state) -> Desire:
        th = state.pose[2]
        if self.turning:
            err = heading_error(self.heading, th)
            if abs(err) < 0.05:
                self.turning = False
                self._stuck.reset()
            else:
                return Desire(speed=0.0, turn=turn_rate_for(err))
        v = approach_speed(clearance_ahead(state), self.speed)
        if v == 0.0 or self._stuck.update(state, True):
            self.bounces += 1
            sign = 1.0 if self.rng.random() < 0.5 else -1.0
            self.heading = wrap(th + sign * self.rng.uniform(*self.turn_range))
            self.turning = True
            return Desire(speed=0.0, turn=0.0)
        err = heading_error(self.heading + keep_off(state), th)
        return Desire(speed=v, turn=max(-TURN_RATE, min(TURN_RATE, 2.5 * err)))


def random_bounce(seed: int = 0, speed: float = CRUISE) -> PriorityArbiter:
    """The arbiter for random bounce: Escape and a speed guard above RandomBounce."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xB0]))
    return PriorityArbiter([(Escape(rng), 110), (Avoid(turn=False, cruise=max(speed, CRUISE)), 100),
                            (RandomBounce(rng, speed), 50)])
