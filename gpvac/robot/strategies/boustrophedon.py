"""Boustrophedon: a map-based coverage planner, the strong modern baseline.

The plan (:mod:`gpvac.robot.strategies._boustrophedon_plan`) decomposes the known map's
free space into boustrophedon cells (Choset & Pignon), as the IPA coverage-planning
benchmark's boustrophedon explorer does, and sweeps each cell with back-and-forth lanes one
robot width apart; cells are visited nearest-first, joined by shortest paths. It is executed
like every other strategy: behaviors under one priority arbiter, through the same control
loop, on SimRobot, the emulator or a Pioneer:

- **Escape** (110): backs off and turns after repeated wheel stalls.
- **Avoid** (100): slows for obstacles ahead (sonar and light sensors), stopping short of them.
- **FollowPath** (50): goal seeking along the waypoints: turns in place toward the next one
  when facing far off it, otherwise drives on, steering back onto the line between the
  waypoints (but never toward a side whose light modules are lit: the estimate is off toward
  that wall) and slowing to stop at each turn. A waypoint counts when reached (within
  ``reach``), passed along its line, or given up (overdue, blocked ahead for 4 s, or the
  wheels stalled on the way: the map or the estimate is off there); when the list is done it is run
  again backwards, so what was missed gets another chance.

Uses the pose estimate (odometry corrected against the map by :mod:`gpvac.robot.localize`).
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.robot.behaviors import CRUISE, Avoid, Behavior, Desire, Escape, PriorityArbiter
from gpvac.robot.behaviors import STOP_CLEARANCE, stopping_speed, turn_rate_for
from gpvac.robot.behaviors import LIGHTS_LEFT, LIGHTS_RIGHT, LightMemory, wrap
from gpvac.robot.behaviors._sensing import LIGHTS_BACK
from gpvac.robot.strategies._boustrophedon_plan import LANE, plan


class FollowPath(Behavior):
    """Drive through ``waypoints`` in order (see the module docstring)."""

    def __init__(self, waypoints, start_xy, cruise: float = CRUISE, reach: float = 0.12,
                 face: float = 0.35, slack: float = 12.0, repeat: bool = True, line_gain: float = 1.5,
                 router=None, stuck: float = 5.0):
        self.router = router
        self.lights = LightMemory()
        self.goals = [tuple(map(float, g)) for g in waypoints]
        self.previous = tuple(map(float, start_xy))
        self.index = 0
        self.cruise = cruise
        self.reach = reach
        self.face = face
        self.slack = slack
        self.repeat = repeat and len(self.goals) > 1
        self.line_gain = line_gain
        self.deadline = math.inf
        self.skipped = 0
        self.laps = 0
        self._blocked = 0
        self._stalls = 0  # stall cycles on the way to this waypoint: it cannot be reached
        self._detours = 0  # routed detours in a row (reset when a waypoint is reached)
        self.stuck = stuck
        self._anchor = None  # (x, y, time) where the robot last made progress
        self._backing = None  # (x, y, time) where a back-off after being stuck began
        self.stucks = 0

    @property
    def done(self) -> bool:
        return self.index >= len(self.goals)

    @property
    def goal(self):
        return None if self.done else self.goals[self.index]

    def _arm(self, now: float, here) -> None:
        if not self.done:
            d = math.dist(here, self.goal)
            self.deadline = now + 2.5 * d / self.cruise + self.slack

    def _advance(self, now: float, here) -> None:
        self.previous = self.goal
        self.index += 1
        if self.done and self.repeat:
            self.goals.reverse()
            self.index = 1
            self.laps += 1
        self._blocked = 0
        self._stalls = 0
        self._arm(now, here)

    def _give_up(self, now: float, here) -> None:
        self.skipped += 1
        self._advance(now, here)
        self.previous = here
        if self.router is not None and not self.done and self._detours < 3:
            # the straight way to the next waypoint may be what failed: go round
            way = self.router.route(here, self.goal)
            self.goals[self.index:self.index + 1] = way
            self._detours += 1
            self._arm(now, here)

    def update(self, state) -> Desire:
        x, y, th = state.pose
        here = (x, y)
        self._stalls += any(state.stall)
        if self.deadline == math.inf:
            self._arm(state.time, here)
        while not self.done:
            gx, gy = self.goal
            px, py = self.previous
            sx, sy = gx - px, gy - py
            seg = math.hypot(sx, sy)
            passed = seg > 1e-6 and ((x - px) * sx + (y - py) * sy) / seg > seg + 0.03
            if math.dist(here, (gx, gy)) < self.reach or passed:
                self._advance(state.time, here)
                self._detours = 0
            elif state.time > self.deadline or self._blocked > 40 or self._stalls >= 3:
                self._give_up(state.time, here)
                break
            else:
                break
        if self.done:
            return Desire(speed=0.0, turn=0.0)
        # no progress for `stuck` seconds (held between an obstacle and the way to the
        # waypoint): give the waypoint up and back off before going on
        if self._anchor is None or math.dist(here, self._anchor[:2]) > 0.08:
            self._anchor = (x, y, state.time)
        elif self._backing is None and state.time - self._anchor[2] > self.stuck:
            self.stucks += 1
            self._give_up(state.time, here)
            self._backing = (x, y, state.time)
        if self._backing is not None:
            bx, by, bt = self._backing
            if (math.dist(here, (bx, by)) < 0.12 and state.time - bt < 2.0
                    and not state.lights & LIGHTS_BACK):
                return Desire(speed=-0.10, turn=0.0)
            self._backing = None
            self._anchor = (x, y, state.time)
            self.previous = here
            self._arm(state.time, here)
            if self.done:
                return Desire(speed=0.0, turn=0.0)
        gx, gy = self.goal
        px, py = self.previous
        dist = math.dist(here, (gx, gy))
        err = wrap(math.atan2(gy - y, gx - x) - th)
        if abs(err) > self.face:
            self._blocked = 0
            return Desire(speed=0.0, turn=turn_rate_for(err))
        # steer back onto the line previous -> goal
        sx, sy = gx - px, gy - py
        seg = math.hypot(sx, sy)
        if seg > 1e-6:
            cross = ((x - px) * (-sy) + (y - py) * sx) / seg  # + = left of the line
            want = wrap(math.atan2(sy, sx) - math.atan2(self.line_gain * cross, 0.5))
            if abs(wrap(want - th)) < 1.2:
                err = wrap(want - th)
        # a wall grazing one side (a light module there lit): the estimate is off toward it, so
        # never steer further into it
        if state.lights & LIGHTS_LEFT and err > -0.2:
            err = -0.2
        elif state.lights & LIGHTS_RIGHT and err < 0.2:
            err = 0.2
        speed = min(self.cruise, stopping_speed(dist, self.cruise)) * max(0.0, math.cos(err)) ** 2
        if self.lights.clearance(state) <= STOP_CLEARANCE + 0.01 or any(state.stall):
            self._blocked += 1  # something the map does not show (or a pose error) in the way
        else:
            self._blocked = 0
        return Desire(speed=speed, turn=max(-1.2, min(1.2, turn_rate_for(err) if abs(err) > 0.1 else 2.5 * err)))

    def is_finished(self) -> bool:
        return self.done


def boustrophedon(room, start_xy, *, start: int = 0, seed: int = 0, cruise: float = CRUISE,
                  lane: float = LANE, radius: float = 0.22, waypoints=None) -> PriorityArbiter:
    """The arbiter for the boustrophedon planner in ``room`` from ``start_xy`` (room frame).

    Raises :class:`gpvac.errors.GpvacError` when the map has no floor the robot can reach."""
    router = None
    if waypoints is None:
        waypoints, router = plan(room, start_xy, start=start, radius=radius, lane=lane, router=True)
    follow = FollowPath(waypoints, start_xy, cruise=cruise, router=router)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xB0]))
    arb = PriorityArbiter([(Escape(rng), 110), (Avoid(turn=False, cruise=cruise, lights=True, bumps=True), 100), (follow, 50)])
    arb.track = follow
    return arb
